"""Shared fixtures of the Python tests, and a summary of the measured returns at the end."""

from __future__ import annotations

import os
from collections.abc import Iterator

import gymnasium as gym
import pytest
from hypothesis import HealthCheck, settings

import tetherfly
import tetherfly._config

ENV_IDS = list(tetherfly._core.TASK_IDS)
ACTION_MODES = list(tetherfly._core.ACTION_MODES)
PLANTS = list(tetherfly._core.PLANTS)
WIND_PRESETS = list(tetherfly._core.WIND_PRESETS)


def _accepts(env_id: str, **options: object) -> bool:
    try:
        tetherfly._config.task_config(env_id, options)
    except tetherfly.ParameterError:
        return False
    return True


#: The plants each id accepts (the landing tasks need the 6-DOF model: the paper's
#: control-design model cannot feel the deck), and the (id, plant) pairs to test.
PLANTS_OF = {i: [p for p in PLANTS if _accepts(i, plant=p)] for i in ENV_IDS}
ID_PLANTS = [(i, p) for i in ENV_IDS for p in PLANTS_OF[i]]
#: The fastest plant of each id.
FAST_PLANT = {i: "simplified" if "simplified" in PLANTS_OF[i] else "6dof" for i in ENV_IDS}

# Lines reported after the test run (mean returns of the reference and random policies).
REPORT: list[str] = []


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    if REPORT:
        terminalreporter.section("tetherfly: measured figures")
        for line in REPORT:
            terminalreporter.write_line(line)


@pytest.fixture
def make_env() -> Iterator[object]:
    """``make_env(id, **kwargs)``: gym.make that closes every env it made at teardown."""
    made: list[gym.Env] = []

    def _make(env_id: str = tetherfly.FIGURE_EIGHT_ID, **kwargs: object) -> gym.Env:
        env = gym.make(env_id, **kwargs)
        made.append(env)
        return env

    yield _make
    for env in made:
        env.close()


# Hypothesis: a fixed example budget and derandomised examples, so that every run (CI
# included) tries the same cases; HYPOTHESIS_PROFILE=thorough explores more.
settings.register_profile(
    "tetherfly",
    max_examples=40,
    derandomize=True,
    deadline=None,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
settings.register_profile("thorough", parent=settings.get_profile("tetherfly"), max_examples=400)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "tetherfly"))
