"""The landing's sensors (issue 17): the prototype's single-point GNSS, read through the
landing guidance's vertical navigation filter (model version 6), lands about half of the
reference's calm cycles on its 0.3 m deck, the RTK fix of ``SensorParams::prototype_rtk`` (the
``landing`` suite's sensors) all of them; the preset reaches the cycle and the tasks through the
``sensors`` option."""

from __future__ import annotations

import gymnasium as gym
import pytest

import tetherfly
from tetherfly import ParameterError, _core
from tetherfly.benchmark import suites
from tetherfly.landing import simulate_cycle

#: Calm cycles the RTK fix lands and the prototype's GNSS misses (measured on model version 6:
#: seeds 1-30 all land with the fix, 14 with the prototype's GNSS; seeds 4, 7, 9 overrun).
CALM_SEEDS = (4, 7, 9)
#: Calm cycles the prototype's GNSS lands through the vertical navigation filter (read raw, in
#: version 5, it landed 1 of seeds 1-30).
CALM_SEEDS_LANDED = (2, 3)


def test_the_rtk_preset_is_the_prototype_with_a_centimetre_fix() -> None:
    rtk, proto = suites.preset_sensors("prototype_rtk"), suites.preset_sensors("prototype")
    assert rtk["position_noise_m"] == 0.015
    assert rtk["velocity_noise_m_s"] == 0.05
    gnss = {"position_noise_m", "velocity_noise_m_s"}
    assert {k for k in rtk if rtk[k] != proto[k]} == gnss
    assert "prototype_rtk" in _core.SENSOR_PRESETS


@pytest.mark.parametrize("seed", CALM_SEEDS)
def test_the_prototype_gnss_overruns_where_the_rtk_fix_lands(seed: int) -> None:
    # The prototype's 0.5 m of position noise is more than the deck's 0.3 m width: the filter
    # brings the flare's height to the RTK fix's, but the lateral loop and the catch read the
    # horizontal position raw (seeds 1-30: 14 landed, 10 overruns, 4 strikes, 2 hard).
    _, proto = simulate_cycle(wind="calm", seed=seed, sensors="prototype")
    assert proto["outcome"] == "missed_landing", proto
    _, rtk = simulate_cycle(wind="calm", seed=seed, sensors="prototype_rtk")
    assert rtk["outcome"] == "landed", rtk
    assert abs(rtk["events"]["touchdown"]["across_m"]) < 0.1


@pytest.mark.parametrize("seed", CALM_SEEDS_LANDED)
def test_through_the_navigation_filter_the_prototype_gnss_lands_calm_cycles(seed: int) -> None:
    _, proto = simulate_cycle(wind="calm", seed=seed, sensors="prototype")
    assert proto["outcome"] == "landed", proto
    assert abs(proto["events"]["touchdown"]["across_m"]) < 0.15


def test_the_landing_task_takes_the_preset_and_names_a_wrong_one() -> None:
    env = gym.make(tetherfly.LANDING_ID, sensors="prototype_rtk")
    assert env.unwrapped.config["sensors"] == suites.preset_sensors("prototype_rtk")
    env.close()
    with pytest.raises(ParameterError, match=r"options\.sensors.*prototype_rtk"):
        gym.make(tetherfly.LANDING_ID, sensors="rtk")
