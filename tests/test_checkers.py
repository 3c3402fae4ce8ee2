"""Gymnasium's and Stable-Baselines3's environment checkers, for every registered id, both action
modes and both plants (the landing tasks: the 6-DOF one), with no warning left except the
documented no-display one."""

from __future__ import annotations

import warnings

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from .conftest import ACTION_MODES, ENV_IDS, FAST_PLANT, ID_PLANTS

# The one warning a headless machine may see: check_env makes the env with render_mode="human".
ALLOWED = ("no display available",)


def _unexpected(caught: list[warnings.WarningMessage]) -> list[str]:
    return [
        f"{w.category.__name__}: {w.message}"
        for w in caught
        if not any(a in str(w.message) for a in ALLOWED)
    ]


@pytest.mark.parametrize("action_mode", ACTION_MODES)
@pytest.mark.parametrize(("env_id", "plant"), ID_PLANTS)
def test_gymnasium_checker_passes(env_id: str, action_mode: str, plant: str) -> None:
    env = gym.make(env_id, action_mode=action_mode, plant=plant)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            gym_check_env(env.unwrapped)
        assert _unexpected(caught) == []
    finally:
        env.close()


@pytest.mark.parametrize("action_mode", ACTION_MODES)
@pytest.mark.parametrize(("env_id", "plant"), ID_PLANTS)
def test_sb3_checker_passes(env_id: str, action_mode: str, plant: str) -> None:
    env = gym.make(env_id, action_mode=action_mode, plant=plant)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            sb3_check_env(env, warn=True, skip_render_check=False)
        assert _unexpected(caught) == []
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_checker_passes_in_rgb_array_mode(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array", plant=FAST_PLANT[env_id])
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            gym_check_env(env.unwrapped)
        assert _unexpected(caught) == []
    finally:
        env.close()
