"""Issue 11, item 3 (Python part): a failed autoreset neither loses the step's results nor
wedges the batch. In a 4.5 m/s tail wind (at 6 m) the FigureEight take-off fails for some of
the seeds (after the core's own 5 attempts; seeds 31-35 take off; the lift-off airspeed is then
near the stall speed); the vector envs redraw such a sub-env with the next seed of its stream
and report it in that step's infos."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import tetherfly
from tetherfly import _batch

TAIL_WIND = {
    "wind": {"mean_speed_m_s": 4.5, "direction_from_rad": 3.14},
    "episode_duration_s": 1.0,  # an autoreset every 10 steps
}
N = 5


def _run(mode: AutoresetMode, steps: int = 120):
    vec = gym.make_vec(
        tetherfly.FIGURE_EIGHT_ID,
        N,
        vectorization_mode="vector_entry_point",
        autoreset_mode=mode,
        num_threads=1,
        **TAIL_WIND,
    )
    vec.reset(seed=31)
    zeros = np.zeros((N, 3), dtype=np.float32)
    redrawn = 0
    for _ in range(steps):
        obs, rewards, terminated, truncated, infos = vec.step(zeros)
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(rewards))
        if "reset_redrawn" in infos:
            hit = infos["_reset_redrawn"]
            assert hit.any() and not infos["reset_failed"][hit].any()
            assert all("reset failed" in str(infos["reset_error"][i]) for i in np.flatnonzero(hit))
            if mode == AutoresetMode.NEXT_STEP:
                # A reset step, as a successful one: reward 0, flags false.
                assert not rewards[hit].any() and not (terminated | truncated)[hit].any()
            redrawn += int(hit.sum())
    vec.close()
    return redrawn


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_a_failed_autoreset_is_redrawn_and_reported_in_the_steps_infos(mode) -> None:
    assert _run(mode) > 0, "no autoreset failed: the scenario no longer exercises the path"


def test_the_sb3_vec_env_reports_redrawn_sub_envs_too() -> None:
    pytest.importorskip("stable_baselines3")
    from tetherfly.sb3 import TetherflySB3VecEnv

    venv = TetherflySB3VecEnv(tetherfly.FIGURE_EIGHT_ID, N, num_threads=1, **TAIL_WIND)
    venv.seed(31)
    venv.reset()
    seen = 0
    for _ in range(120):
        obs, rewards, _, infos = venv.step(np.zeros((N, 3), dtype=np.float32))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(rewards))
        seen += sum(bool(info.get("reset_redrawn")) for info in infos)
    assert seen > 0


def test_a_sub_env_whose_every_redraw_fails_is_reported_then_named(monkeypatch) -> None:
    """With no redraw allowed, the step still returns, reports ``reset_failed``, and the next
    step names the sub-env before stepping anything."""
    monkeypatch.setattr(_batch, "RESET_REDRAWS", 0)
    vec = gym.make_vec(
        tetherfly.FIGURE_EIGHT_ID, N, vectorization_mode="vector_entry_point", **TAIL_WIND
    )
    vec.reset(seed=31)
    zeros = np.zeros((N, 3), dtype=np.float32)
    for _ in range(200):
        *_, infos = vec.step(zeros)
        if "reset_failed" in infos and infos["reset_failed"].any():
            break
    else:
        pytest.fail("no autoreset failed in 200 steps")
    i = int(np.flatnonzero(infos["reset_failed"])[0])
    with pytest.raises(tetherfly.SimulationError, match=f"sub-env {i}: .*nothing was stepped"):
        vec.step(zeros)
    # A reset with seeds that take off restores the batch.
    vec.reset(seed=31)
    vec.step(zeros)
