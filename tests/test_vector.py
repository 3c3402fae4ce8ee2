"""The native vector envs: ``gym.make_vec`` (tetherfly.vector) and the SB3 VecEnv (tetherfly.sb3)
against loops of single ``gym.make`` environments, their infos, buffers and errors."""

from __future__ import annotations

import pickle
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import tetherfly

from .conftest import FAST_PLANT

ENV_IDS = list(tetherfly._core.TASK_IDS)
VECTOR_CLASSES = {
    tetherfly.FIGURE_EIGHT_ID: "tetherfly.vector:FigureEightVectorEnv",
    tetherfly.TAKEOFF_FIGURE_EIGHT_ID: "tetherfly.vector:TakeoffFigureEightVectorEnv",
    tetherfly.COORDINATED_FIGURE_EIGHT_ID: "tetherfly.vector:CoordinatedFigureEightVectorEnv",
    tetherfly.LANDING_ID: "tetherfly.vector:LandingVectorEnv",
    tetherfly.TAKEOFF_FLY_LAND_ID: "tetherfly.vector:TakeoffFlyLandVectorEnv",
}
# Random surfaces leave the envelope within about 2 s; 2 s episodes also truncate (20 steps of
# 0.1 s, the landing tasks' too).
QUICK = {"action_mode": "surfaces", "plant": "simplified", "episode_duration_s": 2.0}


# From standstill the 6-DOF glider stays in the envelope longer than 2 s: a tighter roll limit
# ends its flights after the lift-off.
LONGER = {
    tetherfly.TAKEOFF_FLY_LAND_ID: {
        "episode_duration_s": 4.0,
        "envelope": {"max_abs_roll_rad": 0.3},
    }
}


def quick(env_id: str) -> dict[str, Any]:
    """QUICK for `env_id`: its fastest plant, 0.1 s decisions (the landing tasks' too)."""
    return {
        **QUICK,
        "plant": FAST_PLANT[env_id],
        "decision_period_s": 0.1,
        **LONGER.get(env_id, {}),
    }


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_registration_names_the_native_vector_env(env_id: str) -> None:
    assert gym.registry[env_id].vector_entry_point == VECTOR_CLASSES[env_id]


def make_vec(env_id: str, n: int, **kwargs: Any) -> gym.vector.VectorEnv:
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def assert_same(a: Any, b: Any, where: str) -> None:
    """Deep equality of infos: dicts, arrays (dtype too), object arrays of arrays or None."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{where}: {a.keys()} != {b.keys()}"
        for k in a:
            assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, np.ndarray) and a.dtype == object:
        assert isinstance(b, np.ndarray) and b.dtype == object and a.shape == b.shape, where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype, f"{where}: {a.dtype} vs {b}"
        np.testing.assert_array_equal(a, b, err_msg=where)
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("mode", list(AutoresetMode))
def test_make_vec_equals_single_envs(env_id: str, mode: AutoresetMode) -> None:
    """Observations, rewards, flags and infos (with their ``_key`` masks, final_obs/final_info)
    equal SyncVectorEnv over gym.make envs, over episodes ending by termination and by
    truncation, including the autoreset episodes (seeded from the single envs' np_random)."""
    n = 3
    vec = make_vec(env_id, n, num_threads=2, autoreset_mode=mode, **quick(env_id))
    ref = gym.vector.SyncVectorEnv(
        [lambda: gym.make(env_id, **quick(env_id)) for _ in range(n)], autoreset_mode=mode
    )
    assert vec.metadata["autoreset_mode"] is mode
    obs, info = vec.reset(seed=7)
    ref_obs, ref_info = ref.reset(seed=7)
    assert_same(obs, ref_obs, "reset obs")
    assert_same(info, ref_info, "reset info")
    rng = np.random.default_rng(0)
    ends = {"terminated": 0, "truncated": 0}
    for k in range(60):
        actions = rng.uniform(-1.0, 1.0, vec.action_space.shape).astype(np.float32)
        if actions.shape[1] == 4:
            # A coordinated task: sub-env 0 pays out about as fast as the aircraft flies
            # (12.5 m/s); a random reel speed snaps the line within the 2 s, so only it
            # truncates.
            actions[0, 3] = 0.6
        if env_id in LONGER:
            # Sub-env 0 holds neutral surfaces, within the tighter roll limit: it truncates.
            actions[0] = 0.0
        out, ref_out = vec.step(actions), ref.step(actions)
        for name, a, b in zip(
            ("obs", "reward", "term", "trunc", "info"), out, ref_out, strict=True
        ):
            assert_same(a, b, f"step {k} {name}")
        ends["terminated"] += int(out[2].sum())
        ends["truncated"] += int(out[3].sum())
        if mode == AutoresetMode.DISABLED and (done := out[2] | out[3]).any():
            obs, _ = vec.reset(options={"reset_mask": done})
            ref_obs, _ = ref.reset(options={"reset_mask": done.copy()})
            assert_same(obs, ref_obs, f"step {k} masked reset")
    assert ends["terminated"] > 0 and ends["truncated"] > 0, ends
    # A second seeded reset starts over identically.
    assert_same(vec.reset(seed=7)[0], ref.reset(seed=7)[0], "second reset")
    vec.close()
    ref.close()


def test_vector_env_spaces_masks_and_render() -> None:
    vec = make_vec(tetherfly.FIGURE_EIGHT_ID, 4, render_mode="rgb_array", num_threads=1, **QUICK)
    single = gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK)
    assert vec.single_observation_space == single.observation_space
    assert vec.single_action_space == single.action_space
    assert vec.observation_space.shape == (4, *single.observation_space.shape)
    assert vec.action_space.shape == (4, 3)
    assert vec.max_episode_steps == 20  # the task's 2 s, before the registered 1200
    obs, _ = vec.reset(seed=0)
    assert vec.observation_space.contains(obs)
    # Ending sub-envs 1 and 3 only (through the time limit), to see the masks of a NEXT_STEP
    # reset step: no infos for them.
    vec = make_vec(tetherfly.FIGURE_EIGHT_ID, 2, max_episode_steps=2, **QUICK)
    vec.reset(seed=0)
    zeros = np.zeros((2, 3), dtype=np.float32)
    for _ in range(2):
        _, _, _, truncated, info = vec.step(zeros)
    assert truncated.all() and info["_termination"].all()
    _, reward, _, truncated, info = vec.step(zeros)
    assert info == {} and not truncated.any() and not reward.any()
    vec = make_vec(tetherfly.FIGURE_EIGHT_ID, 2, render_mode="rgb_array", **QUICK)
    vec.reset(seed=0)
    frames = vec.render()
    assert isinstance(frames, tuple) and len(frames) == 2
    for frame in frames:
        assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    vec.close()
    single.close()


def test_reset_takes_one_seed_per_sub_env() -> None:
    seeds = [11, None, 5]
    vec = make_vec(tetherfly.FIGURE_EIGHT_ID, 3, num_threads=1, **QUICK)
    obs, _ = vec.reset(seed=seeds)
    for i in (0, 2):
        single = gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK)
        np.testing.assert_array_equal(obs[i], single.reset(seed=seeds[i])[0])
        single.close()
    with pytest.raises(ValueError, match="expected 3 seeds"):
        vec.reset(seed=[1, 2])
    vec.close()


def test_vector_env_pickles_and_reference_policy_accepts_it() -> None:
    vec = make_vec(tetherfly.FIGURE_EIGHT_ID, 2, plant="simplified", wind="calm")
    copy = pickle.loads(pickle.dumps(vec))
    assert copy.config_json == vec.config_json and copy.num_envs == 2
    obs, _ = vec.reset(seed=1)
    policy = tetherfly.ReferencePolicy(vec)
    actions, state = policy.predict(obs)
    pooled, pooled_state = vec.unwrapped.predict_reference(obs)
    np.testing.assert_array_equal(actions, pooled)
    np.testing.assert_array_equal(state, pooled_state)
    assert actions.shape == (2, 3) and np.abs(actions).max() <= 1.0


def test_vector_env_bad_inputs() -> None:
    vec = make_vec(tetherfly.FIGURE_EIGHT_ID, 2, **QUICK)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected actions of shape \(2, 3\), got \(3,\)"):
        vec.step(np.zeros(3, dtype=np.float32))
    bad = np.zeros((2, 3), dtype=np.float32)
    bad[1, 2] = np.inf
    with pytest.raises(
        ValueError, match=r"sub-env 1: expected a finite action, got \[0\.0, 0\.0, inf\]"
    ):
        vec.step(bad)
    with pytest.raises(tetherfly.ParameterError, match="num_envs"):
        make_vec(tetherfly.FIGURE_EIGHT_ID, 0)
    with pytest.raises(tetherfly.ParameterError, match="num_threads"):
        make_vec(tetherfly.FIGURE_EIGHT_ID, 2, num_threads=0)
    with pytest.raises(tetherfly.ParameterError, match="autoreset_mode"):
        make_vec(tetherfly.FIGURE_EIGHT_ID, 2, autoreset_mode="sometimes")
    with pytest.raises(tetherfly.ParameterError, match=r"options\.bogus"):
        make_vec(tetherfly.FIGURE_EIGHT_ID, 2, bogus=1)
    disabled = make_vec(tetherfly.FIGURE_EIGHT_ID, 2, autoreset_mode="Disabled", **QUICK)
    disabled.reset(seed=0)
    zeros = np.zeros((2, 3), dtype=np.float32)
    while not (out := disabled.step(zeros))[3].all():
        assert not out[2].any()
    with pytest.raises(tetherfly.TetherflyError, match="sub-env 0: the episode has ended"):
        disabled.step(zeros)


def test_sb3_vec_env_semantics_and_fresh_arrays() -> None:
    """Observations, rewards, dones and every info (the single env's ``reward_terms``,
    ``termination``, ``t_s``, ``phase``, ``active_zone``, SB3's ``TimeLimit.truncated`` and
    ``terminal_observation``, VecMonitor's ``episode``) equal DummyVecEnv over gym.make envs."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    from tetherfly.sb3 import make_vec_env

    n = 3
    venv = make_vec_env(tetherfly.FIGURE_EIGHT_ID, n, seed=3, num_threads=2, **QUICK)
    ref = VecMonitor(
        DummyVecEnv([lambda: gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK) for _ in range(n)])
    )
    ref.seed(3)
    obs, ref_obs = venv.reset(), ref.reset()
    np.testing.assert_array_equal(obs, ref_obs)
    assert venv.reset_infos == ref.reset_infos
    kept = []
    rng = np.random.default_rng(1)
    dones_seen = 0
    for k in range(30):
        actions = rng.uniform(-1.0, 1.0, (n, 3)).astype(np.float32)
        venv.step_async(actions)
        ref.step_async(actions)
        obs, rewards, dones, infos = venv.step_wait()
        ref_obs, ref_rewards, ref_dones, ref_infos = ref.step_wait()
        np.testing.assert_array_equal(obs, ref_obs)
        np.testing.assert_array_equal(rewards, ref_rewards)
        assert rewards.dtype == ref_rewards.dtype
        np.testing.assert_array_equal(dones, ref_dones)
        for i in range(n):
            ours_i, ref_i = dict(infos[i]), dict(ref_infos[i])
            if dones[i]:
                dones_seen += 1
                # VecMonitor's wall-clock time differs; return and length must not.
                episode, ref_episode = ours_i.pop("episode"), ref_i.pop("episode")
                assert (episode["r"], episode["l"]) == (ref_episode["r"], ref_episode["l"])
            assert_same(ours_i, ref_i, f"step {k} info[{i}]")
            assert {"reward_terms", "phase", "t_s", "active_zone"} <= ours_i.keys()
        assert venv.reset_infos == ref.reset_infos
        kept.append((obs, obs.copy(), rewards, rewards.copy()))
    assert dones_seen > 0
    # Arrays handed out earlier were not overwritten by later steps.
    for obs, obs_copy, rewards, rewards_copy in kept:
        np.testing.assert_array_equal(obs, obs_copy)
        np.testing.assert_array_equal(rewards, rewards_copy)
    assert venv.get_attr("render_mode") == [None] * n
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * n
    assert len(set(venv.get_attr("config_json"))) == 1
    policy = tetherfly.ReferencePolicy(venv)
    assert policy.predict(obs)[0].shape == (n, 3)


@pytest.mark.slow
def test_ppo_trains_on_the_sb3_vec_env() -> None:
    """PPO runs a few thousand steps with no adapter code (about a minute on 2 cores)."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from tetherfly.sb3 import make_vec_env

    venv = make_vec_env("tetherfly/FigureEight-v1", 8, seed=0, plant="simplified")
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=4096)
    assert model.num_timesteps >= 4096


@pytest.mark.slow
def test_sac_trains_on_the_sb3_vec_env() -> None:
    """SAC (off-policy, several envs per step) runs on the same VecEnv without adapter code;
    VecMonitor records the episodes that ended."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import SAC

    from tetherfly.sb3 import make_vec_env

    venv = make_vec_env("tetherfly/FigureEight-v1", 4, seed=0, plant="simplified")
    model = SAC("MlpPolicy", venv, learning_starts=200, batch_size=64, seed=0, device="cpu")
    model.learn(total_timesteps=1200)
    assert model.num_timesteps >= 1200
    assert model.replay_buffer.size() * 4 >= 1200
    assert len(model.ep_info_buffer) > 0, "no episode ended in 300 steps per env"
