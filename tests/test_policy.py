"""The paper's controller as a policy: SB3 signature, single and batched use, and its flights
in every wind preset against a random policy (evaluate_policy)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import tetherfly
from tetherfly import ReferencePolicy
from tetherfly.policy import STATE_DIM

from .conftest import PLANTS, REPORT, WIND_PRESETS

N_EPISODES = 2

# Presets in which the reference controller does not finish its episodes, for a physical reason
# the core reports in info["termination"]: {(wind, plant): reason}. Strict xfails: a fix in the
# core makes them XPASS, which fails the run until the entry is removed here.
# (Model version 1's 6.3 m/s front wind at 50 m took the simplified plant out of the envelope;
# with the paper's 3.5 m/s aloft every preset flies to the time limit.)
KNOWN_FAILURES: dict[tuple[str, str], str] = {}

PRESET_CASES = [
    pytest.param(
        wind,
        plant,
        id=f"{wind}-{plant}",
        marks=(
            [pytest.mark.xfail(reason=KNOWN_FAILURES[(wind, plant)], strict=True)]
            if (wind, plant) in KNOWN_FAILURES
            else []
        ),
    )
    for wind in WIND_PRESETS
    for plant in PLANTS
]


class RandomPolicy:
    """Uniform random actions, with the SB3 predict signature."""

    def __init__(self, action_space: gym.spaces.Box, seed: int) -> None:
        self.space = action_space
        self.rng = np.random.default_rng(seed)

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        n = obs.shape[0]
        a = self.rng.uniform(self.space.low, self.space.high, size=(n, *self.space.shape))
        return a.astype(np.float32), state


def test_predict_single_and_batch_agree() -> None:
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, plant="simplified", wind="calm")
    policy = ReferencePolicy(env)
    obs, _ = env.reset(seed=0)
    action, state = policy.predict(obs)
    assert action.shape == (3,) and action.dtype == np.float32
    assert np.all(np.abs(action) <= 1.0)
    assert state.shape == (1, STATE_DIM)
    batch = np.stack([obs, obs])
    actions, states = policy.predict(batch, None, np.array([True, True]))
    assert actions.shape == (2, 3) and states.shape == (2, STATE_DIM)
    np.testing.assert_array_equal(actions[0], action)
    np.testing.assert_array_equal(actions[1], action)
    # The state is carried: stepping with it is what a rollout does.
    obs, *_ = env.step(action)
    action2, state2 = policy.predict(obs, state, np.array([False]))
    assert action2.shape == (3,) and state2.shape == (1, STATE_DIM)
    env.close()


def test_policy_takes_its_config_from_a_vec_env() -> None:
    factory = tetherfly.EnvFactory(tetherfly.FIGURE_EIGHT_ID, plant="simplified")
    vec = DummyVecEnv([factory, factory])
    policy = ReferencePolicy(vec)
    assert policy.config_json == vec.envs[0].unwrapped.config_json
    vec.close()


def test_policy_rejects_a_foreign_object() -> None:
    with pytest.raises(tetherfly.ParameterError, match="env"):
        ReferencePolicy(object())


def _evaluate(policy, env, n: int) -> tuple[list[float], list[int]]:
    returns, lengths = evaluate_policy(
        policy, env, n_eval_episodes=n, deterministic=True, return_episode_rewards=True
    )
    return list(returns), list(lengths)


@pytest.mark.slow
@pytest.mark.parametrize(("wind", "plant"), PRESET_CASES)
def test_reference_policy_flies_to_the_time_limit_and_random_does_not(
    wind: str, plant: str
) -> None:
    terminations: list[str] = []

    def make() -> gym.Env:
        env = gym.make(tetherfly.FIGURE_EIGHT_ID, plant=plant, wind=wind)
        return Monitor(env)

    vec = DummyVecEnv([make])
    vec.seed(2024)
    policy = ReferencePolicy(vec)
    ref_returns, ref_lengths = _evaluate(policy, vec, N_EPISODES)
    max_steps = vec.get_attr("spec")[0].max_episode_steps  # the TimeLimit of the options

    random_vec = DummyVecEnv([make])
    random_vec.seed(2024)
    rnd_returns, rnd_lengths = _evaluate(
        RandomPolicy(random_vec.action_space, 0), random_vec, N_EPISODES
    )
    REPORT.append(
        f"FigureEight-v1 wind={wind:<6} plant={plant:<10} reference mean return "
        f"{np.mean(ref_returns):9.2f} (lengths {ref_lengths}); random {np.mean(rnd_returns):9.2f} "
        f"(lengths {rnd_lengths})"
    )
    if any(n < max_steps for n in ref_lengths):
        # Find out why, to report it.
        env = gym.make(tetherfly.FIGURE_EIGHT_ID, plant=plant, wind=wind)
        obs, _ = env.reset(seed=2024)
        state, start = None, np.array([True])
        for _ in range(max_steps):
            action, state = policy.predict(obs, state, start)
            start = np.array([False])
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                terminations.append(str(info.get("termination")))
                break
        env.close()
    assert all(n == max_steps for n in ref_lengths), (
        f"reference policy ended early in wind={wind}, plant={plant}: lengths {ref_lengths}, "
        f"termination {terminations}"
    )
    assert any(n < max_steps for n in rnd_lengths), "a random policy flew to the time limit"
    assert np.mean(ref_returns) > np.mean(rnd_returns)
    vec.close()
    random_vec.close()
