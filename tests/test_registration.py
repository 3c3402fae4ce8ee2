"""Registration at import time and the registered episode lengths."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest

import tetherfly
from tetherfly import _core

from .conftest import ENV_IDS


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_ids_are_registered_with_entry_points_that_bring_their_time_limit(env_id: str) -> None:
    """No fixed max_episode_steps in the registry (gym.make would apply it whatever the
    options); the entry point's TimeLimit is the core's default episode length."""
    spec = gym.spec(env_id)
    assert spec.entry_point.startswith("tetherfly.task_envs:make_")
    assert spec.max_episode_steps is None
    config = json.loads(_core.task_config(env_id, "{}"))
    steps = round(config["episode_duration_s"] / config["decision_period_s"])
    env = gym.make(env_id)
    assert env.spec is not None and env.spec.max_episode_steps == steps
    env.close()


def test_errors_are_reexported_and_are_value_errors() -> None:
    assert issubclass(tetherfly.TetherflyError, ValueError)
    assert issubclass(tetherfly.ParameterError, tetherfly.TetherflyError)
    assert issubclass(tetherfly.SimulationError, tetherfly.TetherflyError)
    assert tetherfly.TetherflyError is _core.TetherflyError


def test_version_is_set() -> None:
    assert tetherfly.__version__ != "0.0.0"


def test_package_ships_its_type_markers() -> None:
    from importlib.resources import files

    assert files("tetherfly").joinpath("py.typed").is_file()
    assert files("tetherfly").joinpath("_core.pyi").is_file()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_v0_ids_point_at_v1(env_id: str) -> None:
    """Issue 15 item 2: the tasks changed (model version 2's physics, the twist), so the ids are
    -v1; the old -v0 ids raise Gymnasium's own DeprecatedEnv naming the new id."""
    assert env_id.endswith("-v1")
    old = env_id.removesuffix("-v1") + "-v0"
    with pytest.raises(gym.error.DeprecatedEnv, match=env_id):
        gym.make(old)
