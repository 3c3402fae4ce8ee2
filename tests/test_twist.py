"""Issue 15 item 1 through Gymnasium: the tether twist is observed, reported in ``info``,
penalised beyond its free allowance and bounded by the ``twist_limit`` termination; a policy
that circles fails within one 120 s episode (the reference's side: tests/task_twist.rs)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tetherfly
from tetherfly import _core

#: A constant right turn at 0.4 rad of roll reference, a little nose down, cruise speed.
CIRCLE = np.array([0.4, -0.25, 0.0], dtype=np.float32)


def _fly(env, action, steps=None):
    """(infos, rewards terms, terminated, observations) of an episode of a constant action."""
    obs, _ = env.reset(seed=3)
    observations, infos = [obs], []
    terminated = truncated = False
    while not (terminated or truncated) and (steps is None or len(infos) < steps):
        obs, _, terminated, truncated, info = env.step(action)
        observations.append(obs)
        infos.append(info)
    return infos, terminated, np.array(observations)


def test_the_twist_is_an_observation_component_of_both_tasks():
    for task_id in (tetherfly.FIGURE_EIGHT_ID, tetherfly.TAKEOFF_FIGURE_EIGHT_ID):
        for ground in (False, True):
            env = gym.make(task_id, observe_ground_station=ground)
            names = env.unwrapped.observation_names
            i = names.index("twist")
            assert i == 24 and env.unwrapped.observation_units[i] == "turns"
            assert env.observation_space.shape == (28 if ground else 25,)
            assert env.observation_space.low[i] == -10 and env.observation_space.high[i] == 10
            env.close()
    assert "twist" in _core.REWARD_TERM_NAMES and "twist_limit" in _core.TERMINATION_CAUSES


def test_a_circling_policy_is_terminated_by_the_twist_limit_within_one_episode():
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, wind="calm")
    infos, terminated, observations = _fly(env, CIRCLE)
    t_s = len(infos) * env.unwrapped.config["decision_period_s"]
    assert terminated and infos[-1]["termination"] == "twist_limit", infos[-1]["termination"]
    assert t_s < 120.0
    twist = np.array([i["twist_turns"] for i in infos])
    assert twist[-1] >= env.unwrapped.config["envelope"]["max_twist_turns"]
    # A right turn winds clockwise: positive and growing once rolled in (2 s), observed as
    # reported.
    assert np.all(np.diff(twist[20:]) > 0.0)
    np.testing.assert_allclose(observations[1:, 24], twist.astype(np.float32))
    assert all(env.observation_space.contains(o) for o in observations)
    # The penalty: none within the free allowance, then negative and at most its weight times
    # the excess over the 0.1 s step.
    terms = np.array([i["reward_terms"]["twist"] for i in infos])
    free = env.unwrapped.config["reward"]["twist_free_turns"]
    weight = env.unwrapped.config["reward"]["twist_per_turn_s"]
    assert np.all(terms[twist < free - 0.01] == 0.0)
    assert np.all(terms[twist > free + 0.01] < 0.0)
    assert np.all(terms >= -weight * (twist - free + 0.02).clip(0) * 0.1 - 1e-12)
    env.close()


def test_the_twist_limit_is_an_option_and_the_left_turn_winds_negative():
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, wind="calm", envelope={"max_twist_turns": 1000})
    infos, terminated, _ = _fly(env, CIRCLE * np.array([-1, 1, 1], dtype=np.float32), steps=500)
    assert not terminated
    assert infos[-1]["twist_turns"] < -2.5
    env.close()
    with pytest.raises(tetherfly.ParameterError, match=r"envelope\.max_twist_turns"):
        gym.make(tetherfly.FIGURE_EIGHT_ID, envelope={"max_twist_turns": -1})
