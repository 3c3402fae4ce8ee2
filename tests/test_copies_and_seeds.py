"""Issue 11, items 13 and 10 (Python part): copies continue the original's seed sequence and,
mid-episode, its episode; every seed in [0, 2**64 - 1] works on every path and anything else is
a ParameterError naming the seed."""

from __future__ import annotations

import copy
import pickle
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import tetherfly
from tetherfly import ParameterError

QUICK = {"plant": "simplified", "episode_duration_s": 3.0}
COPIES: dict[str, Callable[[Any], Any]] = {
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "deepcopy": copy.deepcopy,
}


def _rollout(env: gym.Env, actions: np.ndarray) -> list[np.ndarray]:
    out = []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)
        out.append(np.r_[obs, reward, terminated, truncated])
        if terminated or truncated:
            out.append(env.reset()[0])  # seedless: from np_random
    return out


@pytest.mark.parametrize("how", list(COPIES))
@pytest.mark.parametrize("wrapped", [True, False])
def test_a_mid_episode_copy_continues_the_episode_and_the_seed_sequence(
    how: str, wrapped: bool
) -> None:
    made = gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK)
    env = made if wrapped else made.unwrapped
    env.reset(seed=11)
    rng = np.random.default_rng(0)
    _rollout(env, rng.uniform(-0.3, 0.3, (7, 3)).astype(np.float32))
    twin = COPIES[how](env)
    actions = rng.uniform(-0.3, 0.3, (80, 3)).astype(np.float32)  # past 2 more episode ends
    a, b = _rollout(env, actions), _rollout(twin, actions)
    assert len(a) == len(b) > len(actions)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    made.close()
    twin.close()


@pytest.mark.parametrize("how", list(COPIES))
def test_a_copy_between_episodes_draws_the_same_seeds(how: str) -> None:
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK)
    env.reset(seed=3)
    twin = COPIES[how](env)
    for _ in range(3):
        np.testing.assert_array_equal(env.reset()[0], twin.reset()[0])
    # Different from another seed's sequence (so the check above is not vacuous).
    other = gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK)
    other.reset(seed=4)
    assert not np.array_equal(env.reset()[0], other.reset()[0])


@pytest.mark.parametrize("how", list(COPIES))
def test_a_vector_env_copy_continues_every_sub_env_and_the_seed_streams(how: str) -> None:
    vec = gym.make_vec(
        tetherfly.FIGURE_EIGHT_ID, 3, vectorization_mode="vector_entry_point", **QUICK
    )
    vec.reset(seed=5)
    vec.step(np.zeros((3, 3), dtype=np.float32))
    twin = COPIES[how](vec)
    actions = np.random.default_rng(0).uniform(-1, 1, (40, 3, 3)).astype(np.float32)
    for a in actions:  # through the end of the episodes and the autoresets' seeds
        for x, y in zip(vec.step(a)[:4], twin.step(a)[:4], strict=True):
            np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(vec.reset()[0], twin.reset()[0])


@pytest.mark.parametrize("seed", [0, 2**63, 2**64 - 1, np.uint64(2**64 - 1), np.int64(7)])
def test_every_u64_seed_works_in_the_single_env(seed: Any) -> None:
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK)
    obs, _ = env.reset(seed=seed)
    assert np.all(np.isfinite(obs))
    np.testing.assert_array_equal(obs, env.reset(seed=int(seed))[0])


@pytest.mark.parametrize("seed", [-1, 2**64, 2**70, 1.5, True, "3", [1]])
def test_a_seed_outside_u64_is_a_parameter_error(seed: Any) -> None:
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK)
    with pytest.raises(ParameterError, match="seed"):
        env.reset(seed=seed)
    vec = gym.make_vec(tetherfly.FIGURE_EIGHT_ID, 2, vectorization_mode="vector_entry_point")
    with pytest.raises(ParameterError, match="seed"):
        vec.reset(seed=seed)
    with pytest.raises(ParameterError, match=r"seed\[1\]"):
        vec.reset(seed=[0, seed])


def test_a_vector_seed_wraps_modulo_2_64() -> None:
    """Sub-env i gets (seed + i) mod 2**64, so seed = 2**64 - 1 works for any batch."""
    vec = gym.make_vec(
        tetherfly.FIGURE_EIGHT_ID, 3, vectorization_mode="vector_entry_point", **QUICK
    )
    obs, _ = vec.reset(seed=2**64 - 1)
    single = gym.make(tetherfly.FIGURE_EIGHT_ID, **QUICK)
    for i, s in enumerate([2**64 - 1, 0, 1]):
        np.testing.assert_array_equal(obs[i], single.reset(seed=s)[0])
