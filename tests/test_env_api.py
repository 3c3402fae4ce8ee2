"""Behaviour of the single environments: reward terms, determinism, rendering, pickling,
SubprocVecEnv, closing."""

from __future__ import annotations

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

import tetherfly

from .conftest import ACTION_MODES, ENV_IDS, FAST_PLANT, ID_PLANTS

N_STEPS = 100


def _rollout(env: gym.Env, seed: int, actions: np.ndarray) -> tuple[list, list, list]:
    obs, _ = env.reset(seed=seed)
    observations, rewards, infos = [obs], [], []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        observations.append(obs)
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            break
    return observations, rewards, infos


def _actions(seed: int, n: int = N_STEPS, width: int = 3) -> np.ndarray:
    """``n`` small random actions of ``width`` entries (4 for a coordinated task)."""
    return np.random.default_rng(seed).uniform(-0.3, 0.3, size=(n, width)).astype(np.float32)


def _width(env_id: str) -> int:
    return int(gym.spec(env_id).make().action_space.shape[0])


@pytest.mark.parametrize("action_mode", ACTION_MODES)
@pytest.mark.parametrize(("env_id", "plant"), ID_PLANTS)
def test_reward_is_the_sum_of_its_terms_and_types_are_python(
    make_env, env_id: str, action_mode: str, plant: str
) -> None:
    env = make_env(env_id, action_mode=action_mode, plant=plant)
    obs, info = env.reset(seed=3)
    assert isinstance(info, dict)
    assert obs.dtype == np.float32 and obs.shape == env.observation_space.shape
    for a in _actions(3, width=env.action_space.shape[0]):
        obs, reward, terminated, truncated, info = env.step(a)
        assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
        assert obs.dtype == np.float32 and np.all(np.isfinite(obs))
        assert obs in env.observation_space
        terms = info["reward_terms"]
        assert terms and all(isinstance(v, float) for v in terms.values())
        assert math.isclose(reward, sum(terms.values()), rel_tol=1e-9, abs_tol=1e-9)
        if terminated or truncated:
            break


@pytest.mark.parametrize(("env_id", "plant"), ID_PLANTS)
def test_same_seed_and_actions_give_identical_observations(
    make_env, env_id: str, plant: str
) -> None:
    actions = _actions(7, width=_width(env_id))
    run_a = _rollout(make_env(env_id, plant=plant), 42, actions)
    run_b = _rollout(make_env(env_id, plant=plant), 42, actions)
    assert len(run_a[0]) == len(run_b[0])
    for oa, ob in zip(run_a[0], run_b[0], strict=True):
        np.testing.assert_array_equal(oa, ob)
    assert run_a[1] == run_b[1]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_without_seed_continues_deterministically(make_env, env_id: str) -> None:
    plant = FAST_PLANT[env_id]
    env_a, env_b = make_env(env_id, plant=plant), make_env(env_id, plant=plant)
    env_a.reset(seed=5)
    env_b.reset(seed=5)
    np.testing.assert_array_equal(env_a.reset()[0], env_b.reset()[0])


@pytest.mark.parametrize(("env_id", "plant"), ID_PLANTS)
def test_different_seeds_give_different_rollouts(make_env, env_id: str, plant: str) -> None:
    # The default wind is "random": a new wind (and turbulence) per seed.
    actions = _actions(7, 50, _width(env_id))
    obs_a = np.array(_rollout(make_env(env_id, plant=plant), 1, actions)[0])
    obs_b = np.array(_rollout(make_env(env_id, plant=plant), 2, actions)[0])
    n = min(len(obs_a), len(obs_b))
    assert not np.array_equal(obs_a[:n], obs_b[:n])


def test_observation_names_match_the_space(make_env) -> None:
    env = make_env().unwrapped
    assert len(env.observation_names) == env.observation_space.shape[0]
    assert len(set(env.observation_names)) == len(env.observation_names)
    assert len(env.action_names) == 3
    assert np.all(np.isfinite(env.observation_space.low))
    assert np.all(np.isfinite(env.observation_space.high))
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (3,), np.float32)


def test_ground_station_option_adds_observations(make_env) -> None:
    base = make_env(plant="simplified").unwrapped
    more = make_env(plant="simplified", observe_ground_station=True).unwrapped
    assert more.observation_space.shape[0] > base.observation_space.shape[0]


def test_out_of_range_actions_are_clipped(make_env) -> None:
    env_a, env_b = make_env(plant="simplified"), make_env(plant="simplified")
    env_a.reset(seed=0)
    env_b.reset(seed=0)
    big = np.array([5.0, -7.0, 3.0], dtype=np.float32)
    obs_a = env_a.step(big)[0]
    obs_b = env_b.step(np.clip(big, -1, 1))[0]
    np.testing.assert_array_equal(obs_a, obs_b)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_render_returns_uint8_frames(make_env, env_id: str) -> None:
    env = make_env(env_id, render_mode="rgb_array", plant=FAST_PLANT[env_id])
    env.reset(seed=0)
    for a in _actions(0, 20, env.action_space.shape[0]):
        if any(env.step(a)[2:4]):
            break
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[0] > 100 and frame.shape[1] > 100
    assert frame.std() > 0  # something was drawn
    frame2 = env.render()
    assert frame2.shape == frame.shape and frame2 is not frame


def test_human_render_without_display_warns_once(make_env, monkeypatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("tetherfly.render.display_available", lambda: False)
    env = make_env(render_mode="human", plant="simplified")
    with pytest.warns(UserWarning, match="no display available") as record:
        env.reset(seed=0)
        env.step(np.zeros(3, np.float32))
        env.step(np.zeros(3, np.float32))
    assert sum("no display available" in str(w.message) for w in record) == 1


def test_close_is_idempotent(make_env) -> None:
    env = make_env(render_mode="rgb_array", plant="simplified")
    env.reset(seed=0)
    env.render()
    env.close()
    env.close()


def test_env_pickles_to_a_fresh_env_with_the_same_config(make_env) -> None:
    env = make_env(plant="simplified", wind="calm").unwrapped
    env.reset(seed=0)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.config_json == env.config_json
    np.testing.assert_array_equal(clone.reset(seed=9)[0], env.reset(seed=9)[0])


def test_factory_pickles_and_makes_the_env() -> None:
    factory = tetherfly.EnvFactory(tetherfly.FIGURE_EIGHT_ID, plant="simplified", wind="calm")
    env = pickle.loads(pickle.dumps(factory))()
    try:
        assert env.unwrapped.options == {"plant": "simplified", "wind": "calm"}
        assert env.spec is not None and env.spec.max_episode_steps is not None
    finally:
        env.close()


@pytest.mark.parametrize("start_method", ["spawn", "forkserver"])
def test_subproc_vec_env_runs_two_envs(start_method: str) -> None:
    from stable_baselines3.common.vec_env import SubprocVecEnv

    factory = tetherfly.EnvFactory(tetherfly.FIGURE_EIGHT_ID, plant="simplified")
    vec = SubprocVecEnv([factory, factory], start_method=start_method)
    try:
        vec.seed(10)
        obs = vec.reset()
        assert obs.shape == (2, *vec.observation_space.shape)
        assert not np.array_equal(obs[0], obs[1])  # seeds 10 and 11
        for _ in range(20):
            obs, rewards, dones, infos = vec.step(np.zeros((2, 3), np.float32))
        assert rewards.shape == (2,) and dones.shape == (2,)
        assert all("reward_terms" in info for info in infos)
        # A single env with seed 10 gives sub-env 0's rollout.
        single = factory()
        o, _ = single.reset(seed=10)
        for _ in range(20):
            o = single.step(np.zeros(3, np.float32))[0]
        single.close()
        np.testing.assert_array_equal(o, obs[0])
    finally:
        vec.close()
