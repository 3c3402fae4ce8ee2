"""rl-baselines3-zoo as the training front end (issue 16, item 1): the hyperparameter files in
the zoo's own format, ``python -m rl_zoo3.train`` and ``rl_zoo3.enjoy`` on the native batch
(``tetherfly.zoo.native_vec_env``), and that hook's checks."""

from __future__ import annotations

import argparse
import importlib.util
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import tetherfly

# Not imported here: importing rl_zoo3 replaces gymnasium's TimeLimit for the whole process
# (rl_zoo3.gym_patches); the zoo runs in subprocesses, and in-process under a fixture that
# puts gymnasium's class back.
pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("rl_zoo3") is None, reason="needs rl_zoo3 (the zoo extra)"
)

from stable_baselines3.common.env_util import make_vec_env  # noqa: E402

from tests.subprocesses import run_python  # noqa: E402
from tetherfly.sb3 import TetherflySB3VecEnv  # noqa: E402
from tetherfly.zoo import native_vec_env  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
HYPERPARAMS = ROOT / "baselines" / "hyperparams"
QUICK = {"plant": "simplified", "episode_duration_s": 10.0}


@pytest.fixture
def experiment_manager() -> Iterator[Any]:
    """rl-zoo's ExperimentManager, with gymnasium's TimeLimit restored afterwards."""
    import gymnasium.envs.registration
    import gymnasium.wrappers.common

    places = [gymnasium.wrappers, gymnasium.wrappers.common, gymnasium.envs.registration]
    saved = [getattr(module, "TimeLimit", None) for module in places]
    from rl_zoo3.exp_manager import ExperimentManager

    yield ExperimentManager
    for module, cls in zip(places, saved, strict=True):
        if cls is None:
            module.__dict__.pop("TimeLimit", None)
        else:
            module.TimeLimit = cls


def _manager(experiment_manager, algo: str, env_id: str, config: Path, tmp_path: Path) -> Any:
    """The zoo's ExperimentManager of ``config``'s entry for ``env_id``, 1000 steps."""
    return experiment_manager(
        argparse.Namespace(env_kwargs=None),
        algo,
        env_id,
        str(tmp_path),
        config=str(config),
        n_timesteps=1000,
        seed=0,
        verbose=0,
        device="cpu",
    )


@pytest.mark.parametrize(
    ("algo", "env_id"),
    [
        *(
            (algo, env_id)
            for algo in ("ppo", "sac")
            for env_id in (tetherfly.FIGURE_EIGHT_ID, tetherfly.TAKEOFF_FIGURE_EIGHT_ID)
        ),
        # The coordinated task's bounded PPO attempt (issue 17; docs/benchmark.md).
        ("ppo", tetherfly.COORDINATED_FIGURE_EIGHT_ID),
    ],
)
def test_the_zoo_builds_each_entry_on_the_native_batch(
    tmp_path: Path, experiment_manager, algo, env_id
) -> None:
    """The zoo reads every entry (its own keys only: no unknown algorithm argument) and
    builds the model on the native SB3 VecEnv with the entry's number of environments."""
    manager = _manager(experiment_manager, algo, env_id, HYPERPARAMS / f"{algo}.yml", tmp_path)
    result = manager.setup_experiment()
    assert result is not None
    model, saved = result
    native = model.get_env().unwrapped
    assert isinstance(native, TetherflySB3VecEnv)
    assert native.num_envs == saved["n_envs"] and native.env_id == env_id
    assert native.options == saved["env_kwargs"]
    model.get_env().close()


def test_the_randomized_entry_is_ppo_yml_with_the_domain_randomization_callback(
    tmp_path: Path, experiment_manager
) -> None:
    """baselines/hyperparams/ppo_randomized.yml: the zoo builds it on the native batch with
    tetherfly.zoo.DomainRandomization as its callback, and every other key is ppo.yml's."""
    import yaml

    from tetherfly.zoo import DomainRandomization

    def entry(name: str) -> dict[str, Any]:
        with open(HYPERPARAMS / name) as f:
            return dict(yaml.safe_load(f)[tetherfly.FIGURE_EIGHT_ID])

    randomized, shipped = entry("ppo_randomized.yml"), entry("ppo.yml")
    callback = randomized.pop("callback")
    assert callback == [{"tetherfly.zoo.DomainRandomization": {"share": 0.6}}]
    randomized.pop("n_timesteps"), shipped.pop("n_timesteps")
    assert randomized == shipped
    manager = _manager(
        experiment_manager,
        "ppo",
        tetherfly.FIGURE_EIGHT_ID,
        HYPERPARAMS / "ppo_randomized.yml",
        tmp_path,
    )
    result = manager.setup_experiment()
    assert result is not None
    model, _ = result
    assert isinstance(model.get_env().unwrapped, TetherflySB3VecEnv)
    # Besides the zoo's own (evaluation, checkpoints).
    ours = [c for c in manager.callbacks if isinstance(c, DomainRandomization)]
    assert len(ours) == 1 and ours[0].distribution.share == 0.6
    model.get_env().close()


def _zoo(module: str, *args: str, cwd: Path) -> str:
    """``python -m MODULE --algo ppo --env FigureEight --gym-packages tetherfly ARGS``."""
    common = ["--algo", "ppo", "--env", tetherfly.FIGURE_EIGHT_ID, "--gym-packages", "tetherfly"]
    return run_python("-m", module, *common, *args, cwd=cwd).stdout


def test_rl_zoo_trains_and_enjoys_on_the_native_batch(tmp_path: Path) -> None:
    """A few thousand steps of ``rl_zoo3.train`` with our file, then ``rl_zoo3.enjoy`` of the
    result: both on the native batch (one VecMonitor file, not one per sub-env)."""
    env_kwargs = ["--env-kwargs", "plant:'simplified'", "episode_duration_s:10.0"]
    out = _zoo(
        "rl_zoo3.train",
        "--conf-file",
        str(HYPERPARAMS / "ppo.yml"),
        "-n",
        "4096",
        "--seed",
        "0",
        "-f",
        str(tmp_path / "logs"),
        "--eval-freq",
        "4096",
        "--eval-episodes",
        "2",
        "--num-threads",
        "1",
        *env_kwargs,
        cwd=tmp_path,
    )
    assert "Eval num_timesteps=4096" in out
    run = tmp_path / "logs" / "ppo" / "tetherfly-FigureEight-v1_1"
    assert (run / "tetherfly-FigureEight-v1.zip").is_file()
    assert (run / "tetherfly-FigureEight-v1" / "vecnormalize.pkl").is_file()
    assert (run / "best_model.zip").is_file() and (run / "evaluations.npz").is_file()
    monitors = sorted(p.name for p in run.glob("*.monitor.csv"))
    assert monitors == ["0.monitor.csv"]  # VecMonitor of the batch, not 16 Monitors
    lines = (run / "0.monitor.csv").read_text().splitlines()
    # 4096 steps of 16 sub-envs of 100-step episodes: every sub-env finished some.
    assert len(lines) - 2 >= 16
    out = _zoo(
        "rl_zoo3.enjoy",
        "-f",
        str(tmp_path / "logs"),
        "--exp-id",
        "1",
        "-n",
        "250",
        "--no-render",
        "--num-threads",
        "1",
        cwd=tmp_path,
    )
    assert out.count("Episode Reward:") >= 2 and "Mean reward:" in out


def test_native_vec_env_carries_over_id_options_seeds_and_time_limit() -> None:
    """The native batch that stands for SB3's make_vec_env of gym.make envs steps as it."""
    options = {**QUICK, "wind": "side"}
    dummy = make_vec_env(
        tetherfly.FIGURE_EIGHT_ID, n_envs=3, seed=5, env_kwargs={**options, "max_episode_steps": 7}
    )
    ref = make_vec_env(
        tetherfly.FIGURE_EIGHT_ID, n_envs=3, seed=5, env_kwargs={**options, "max_episode_steps": 7}
    )
    native = native_vec_env(dummy, num_threads=1)
    inner = native.unwrapped
    assert isinstance(inner, TetherflySB3VecEnv)
    assert inner.options == options and inner.max_episode_steps == 7 and inner.num_threads == 1
    np.testing.assert_array_equal(native.reset(), ref.reset())
    actions = np.zeros((3, 3), dtype=np.float32)
    for _ in range(7):
        obs, rewards, dones, infos = native.step(actions)
        ref_obs, ref_rewards, ref_dones, _ = ref.step(actions)
        np.testing.assert_array_equal(obs, ref_obs)
        np.testing.assert_array_equal(rewards, ref_rewards)
        np.testing.assert_array_equal(dones, ref_dones)
    assert dones.all() and all(i["TimeLimit.truncated"] for i in infos)
    assert all("episode" in i for i in infos)  # the VecMonitor that replaced the Monitors


def test_native_vec_env_refuses_what_it_cannot_stand_for() -> None:
    from stable_baselines3.common.vec_env import DummyVecEnv

    with pytest.raises(tetherfly.ParameterError, match="not a tetherfly environment"):
        native_vec_env(DummyVecEnv([lambda: gym.make("CartPole-v1")]))
    wrapped = make_vec_env(
        tetherfly.FIGURE_EIGHT_ID,
        n_envs=2,
        env_kwargs=QUICK,
        wrapper_class=gym.wrappers.ClipAction,
    )
    with pytest.raises(tetherfly.ParameterError, match="ClipAction"):
        native_vec_env(wrapped)
    mixed = DummyVecEnv(
        [
            lambda: gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK),
            lambda: gym.make(tetherfly.FIGURE_EIGHT_ID, **{**QUICK, "wind": "calm"}),
        ]
    )
    with pytest.raises(tetherfly.ParameterError, match="sub-env 1 is configured differently"):
        native_vec_env(mixed)
    with pytest.raises(tetherfly.ParameterError, match="--vec-env dummy"):
        native_vec_env(TetherflySB3VecEnv(tetherfly.FIGURE_EIGHT_ID, 2, **QUICK))
