"""Each bad input raises the stated exception and names the offending thing."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tetherfly
from tetherfly import ParameterError, TetherflyError

from .conftest import ENV_IDS


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_unknown_option(env_id: str) -> None:
    with pytest.raises(ParameterError, match="no_such_option"):
        gym.make(env_id, no_such_option=1)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_unknown_wind_preset(env_id: str) -> None:
    with pytest.raises(ParameterError, match="hurricane"):
        gym.make(env_id, wind="hurricane")


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("action_mode", "telepathy"),
        ("plant", "4dof"),
        ("decision_period_s", 5.0),
        ("decision_period_s", 0.03),
        ("sensors", "psychic"),
    ],
)
def test_bad_option_value(option: str, value: object) -> None:
    with pytest.raises(ParameterError, match=option):
        gym.make(tetherfly.FIGURE_EIGHT_ID, **{option: value})


def test_unknown_nested_parameter() -> None:
    with pytest.raises(ParameterError, match="no_such_field"):
        gym.make(tetherfly.FIGURE_EIGHT_ID, params={"sim": {"no_such_field": 1.0}})


def test_unknown_render_mode() -> None:
    with pytest.raises(TetherflyError, match="render_mode"):
        tetherfly.FigureEightEnv(render_mode="ascii")
    # gym.make only warns about a mode outside metadata["render_modes"]; the env raises.
    with (
        pytest.warns(UserWarning, match="render_mode"),
        pytest.raises(TetherflyError, match="render_mode"),
    ):
        gym.make(tetherfly.FIGURE_EIGHT_ID, render_mode="ascii")


def test_non_json_option() -> None:
    with pytest.raises(ParameterError, match="JSON"):
        gym.make(tetherfly.FIGURE_EIGHT_ID, wind=object())


@pytest.mark.parametrize("shape", [(2,), (4,), (1, 3), ()])
def test_wrong_action_shape(shape: tuple[int, ...]) -> None:
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, plant="simplified").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected action of shape \(3,\)"):
        env.step(np.zeros(shape, np.float32))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action(bad: float) -> None:
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, plant="simplified").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.0, bad, 0.0], np.float32))


def test_reset_options_that_cannot_change_per_episode_are_rejected() -> None:
    # The per-episode ones: tests/test_episode_options_and_states.py.
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, plant="simplified").unwrapped
    with pytest.raises(ParameterError, match="plant"):
        env.reset(seed=0, options={"plant": "6dof"})


def test_simulate_rejects_bad_input() -> None:
    with pytest.raises(ParameterError, match="hurricane"):
        tetherfly.simulate(duration_s=1.0, wind="hurricane")
    with pytest.raises(ParameterError, match="4dof"):
        tetherfly.simulate(duration_s=1.0, plant="4dof")
    with pytest.raises(ParameterError, match="no_such_option"):
        tetherfly.simulate(duration_s=1.0, no_such_option=3)
    with pytest.raises(ParameterError, match="duration_s"):
        tetherfly.simulate(duration_s=-5.0)
    with pytest.raises(ParameterError, match="seed"):
        tetherfly.simulate(duration_s=1.0, seed=-1)
