"""Shared fixtures of the Python tests, and a summary of the measured returns at the end."""

from __future__ import annotations

import os
from collections.abc import Iterator

import gymnasium as gym
import pytest
from hypothesis import HealthCheck, settings

import tetherfly

ENV_IDS = list(tetherfly._core.TASK_IDS)
ACTION_MODES = list(tetherfly._core.ACTION_MODES)
PLANTS = list(tetherfly._core.PLANTS)
WIND_PRESETS = list(tetherfly._core.WIND_PRESETS)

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
