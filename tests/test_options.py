"""Options reach the core as JSON on every path (``tetherfly._config``): numpy scalars are
accepted (issue 11, item 8, Python part) and a value JSON cannot hold is refused naming it."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import tetherfly
from tetherfly import ParameterError, _config


def test_numpy_scalars_are_accepted_as_their_python_values() -> None:
    plain = {
        "decision_period_s": 0.2,
        "episode_duration_s": 30,
        "observe_ground_station": True,
        "params": {"sim": {"aircraft": {"aero": {"cm0": 0.05}}}},
    }
    numpy = {
        "decision_period_s": np.float32(0.2),
        "episode_duration_s": np.int64(30),
        "observe_ground_station": np.bool_(True),
        "params": {"sim": {"aircraft": {"aero": {"cm0": np.float64(0.05)}}}},
    }
    want = _config.task_config(tetherfly.FIGURE_EIGHT_ID, plain)
    got = _config.task_config(tetherfly.FIGURE_EIGHT_ID, numpy)
    # float32(0.2) is taken as 0.2 (its shortest decimal), not 0.20000000298023224.
    assert json.loads(got) == json.loads(want)
    assert (
        _config.options_json({"x": np.arange(3, dtype=np.float32) / 10}) == '{"x": [0.0, 0.1, 0.2]}'
    )
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, **numpy)
    assert env.observation_space.shape == (28,)
    env.close()


@pytest.mark.parametrize(
    ("options", "path"),
    [
        ({"wind": object()}, "options.wind"),
        ({"reward": {"progress": float("nan")}}, "options.reward.progress"),
        ({"params": {"sim": {"aircraft": [1, float("inf")]}}}, r"options.params.sim.aircraft\[1\]"),
        ({"sensors": {1: 2}}, "options.sensors"),
    ],
)
def test_a_value_json_cannot_hold_is_refused_naming_its_option(options, path) -> None:
    with pytest.raises(ParameterError, match=path):
        gym.make(tetherfly.FIGURE_EIGHT_ID, **options)
    with pytest.raises(ParameterError, match=path):
        gym.make_vec(
            tetherfly.FIGURE_EIGHT_ID, 2, vectorization_mode="vector_entry_point", **options
        )
