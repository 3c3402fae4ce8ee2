"""Domain randomisation (issue 15): the episode distribution's draws, its defaults derived from
the benchmark's definitions, its input checks, and the SB3 callback that applies it."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import tetherfly
from tetherfly import ParameterError
from tetherfly.benchmark import suites
from tetherfly.randomization import AIRCRAFT_RANGES, RANGE_BOUNDS, EpisodeDistribution
from tetherfly.sb3 import TetherflySB3VecEnv
from tetherfly.zoo import DomainRandomization

RANGES = tuple(RANGE_BOUNDS)


def test_the_defaults_span_the_paper_to_the_hard_suite() -> None:
    d = EpisodeDistribution()
    # Every range field is bounded, and every bound is a physical one.
    assert set(RANGES) == {f for f in d.__dataclass_fields__ if not f.endswith("share")}
    assert RANGE_BOUNDS["wind_speed_m_s"][0] == 0.0 and RANGE_BOUNDS["mass_kg"][0] == 0.0
    strongest = max(suites.preset_wind(p)["mean_speed_m_s"] for p in suites.HARD_PRESETS.values())
    assert d.wind_speed_m_s == (0.0, strongest) and strongest > 6.0
    f = suites.HARD_WIND_FACTORS
    assert d.turbulence_factor == (1.0, f["turbulence_intensity"])
    assert d.gust_amplitude_factor == (1.0, f["gust_amplitude_m_s"])
    assert d.gust_rate_factor == (1.0, f["gust_rate_per_min"])
    # Every aircraft of the hard suite is a point of the ranges the draws cover.
    seen = 0
    for scenario in suites.SUITES["hard"]:
        for group in scenario["groups"]:
            aircraft = group["options"]["params"]["sim"]["aircraft"]
            values = {
                "mass_kg": aircraft["airframe"]["mass_kg"],
                "cm0": aircraft["aero"]["cm0"],
                "cl_da": aircraft["aero"]["cl_da"],
            }
            for name, v in values.items():
                lo, hi = AIRCRAFT_RANGES[name]
                assert lo <= v <= hi, (scenario["name"], name, v)
            seen += 1
    assert seen == 5


def test_draws_cover_the_ranges_and_the_core_accepts_every_one() -> None:
    d = EpisodeDistribution(share=1.0)
    rng = np.random.default_rng(7)
    draws = [d.draw(rng) for _ in range(200)]
    assert all(o is not None for o in draws)
    speeds = [o["wind"]["mean_speed_m_s"] for o in draws]
    assert min(speeds) >= 0.0 and max(speeds) <= d.wind_speed_m_s[1]
    assert max(speeds) > 0.8 * d.wind_speed_m_s[1] and min(speeds) < 0.2 * d.wind_speed_m_s[1]
    front = suites.preset_wind("front")["direction_from_rad"]
    offsets = [
        math.degrees(math.remainder(o["wind"]["direction_from_rad"] - front, 2 * math.pi))
        for o in draws
    ]
    assert -90.0 <= min(offsets) < -60.0 and 60.0 < max(offsets) <= 90.0
    masses = [o["params"]["sim"]["aircraft"]["airframe"]["mass_kg"] for o in draws]
    assert AIRCRAFT_RANGES["mass_kg"][0] <= min(masses) <= max(masses) <= 1.32
    two_mm = sum("tether" in o["params"]["sim"] for o in draws)
    proto = sum(o["sensors"] == "prototype" for o in draws)
    assert 70 < two_mm < 130 and 70 < proto < 130
    env = gym.make(tetherfly.FIGURE_EIGHT_ID)
    for k, o in enumerate(draws[:12]):
        obs, _ = env.reset(seed=k, options=o)
        assert np.all(np.isfinite(obs))
    env.close()


def test_the_share_and_the_seed_decide_the_draws() -> None:
    rng = np.random.default_rng(0)
    assert all(EpisodeDistribution(share=0.0).draw(rng) is None for _ in range(50))
    half = [EpisodeDistribution(share=0.5).draw(rng) is None for _ in range(400)]
    assert 150 < sum(half) < 250
    a = [EpisodeDistribution().draw(np.random.default_rng(3)) for _ in range(3)]
    b = [EpisodeDistribution().draw(np.random.default_rng(3)) for _ in range(3)]
    assert a == b


@pytest.mark.parametrize("name", RANGES)
def test_a_bad_range_names_its_field(name: str) -> None:
    for bad in [(1.0,), (2.0, 1.0), (0.0, math.nan), "ab", (0.0, math.inf)]:
        with pytest.raises(ParameterError, match=name):
            EpisodeDistribution(**{name: bad})


@settings(max_examples=40, derandomize=True, deadline=None)
@given(
    name=st.sampled_from(RANGES),
    lo=st.floats(allow_nan=True, allow_infinity=True),
    hi=st.floats(allow_nan=True, allow_infinity=True),
    share=st.one_of(st.floats(allow_nan=True), st.integers(-2, 2)),
)
def test_any_range_or_share_is_accepted_and_drawn_from_or_refused_by_name(
    name: str, lo: float, hi: float, share: float
) -> None:
    lo_ok, hi_ok = RANGE_BOUNDS[name]
    if math.isfinite(lo) and math.isfinite(hi) and lo_ok <= lo <= hi <= hi_ok:
        drawn = EpisodeDistribution(**{name: (lo, hi)}, share=1.0).draw(np.random.default_rng(0))
        assert drawn is not None
    else:
        with pytest.raises(ParameterError, match=name):
            EpisodeDistribution(**{name: (lo, hi)})
    if 0.0 <= share <= 1.0:
        assert EpisodeDistribution(share=share).share == share
    else:
        with pytest.raises(ParameterError, match="share"):
            EpisodeDistribution(share=share)


class _Spy(TetherflySB3VecEnv):
    """The native VecEnv recording what ``set_options`` was given (and applying it)."""

    calls: list[list[Any]]

    def set_options(self, options: Any = None) -> None:
        self.calls.append(list(options))
        super().set_options(options)


def test_the_callback_redraws_each_ended_episode_on_the_native_batch() -> None:
    venv = _Spy(tetherfly.FIGURE_EIGHT_ID, 2, plant="simplified", episode_duration_s=1.0)
    venv.calls = []
    model = PPO("MlpPolicy", VecNormalize(venv), n_steps=40, batch_size=40, n_epochs=1, seed=5)
    callback = DomainRandomization(share=1.0, wind_speed_m_s=(2.0, 3.0))
    model.learn(total_timesteps=80, callback=callback)
    # One call at the start, then one per step where an episode ended: both sub-envs' episodes
    # (10 decisions of 0.1 s) end together, at steps 10, 20, 30 and 40.
    assert len(venv.calls) == 1 + 4
    assert all(a != b for a, b in zip(venv.calls, venv.calls[1:], strict=False))
    for options in venv.calls:
        assert len(options) == 2
        assert all(2.0 <= o["wind"]["mean_speed_m_s"] <= 3.0 for o in options)

    # Reproducible from the model's seed; another seed draws otherwise.
    def first_draws(seed: int) -> list[Any]:
        v = _Spy(tetherfly.FIGURE_EIGHT_ID, 2, plant="simplified", episode_duration_s=1.0)
        v.calls = []
        PPO("MlpPolicy", v, n_steps=40, batch_size=40, n_epochs=1, seed=seed).learn(
            total_timesteps=40, callback=DomainRandomization(share=1.0)
        )
        return v.calls[0]

    assert first_draws(5) == first_draws(5) != first_draws(6)


def test_the_callback_refuses_other_envs_and_unknown_ranges() -> None:
    with pytest.raises(ParameterError, match="wind_speed_m_s"):
        DomainRandomization(wind_speeds=(0.0, 1.0))
    dummy = DummyVecEnv([lambda: gym.make(tetherfly.FIGURE_EIGHT_ID, plant="simplified")])
    model = PPO("MlpPolicy", dummy, n_steps=16, batch_size=16, n_epochs=1)
    with pytest.raises(ParameterError, match="native SB3 VecEnv"):
        model.learn(total_timesteps=16, callback=DomainRandomization())
