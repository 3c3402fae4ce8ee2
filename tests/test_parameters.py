"""Issue 11, items 2, 7 and 8: parameters are checked when the env is built, and the error names
the fields the user gave (``options.params.<path>``), every field a derived check read, or
the task option that holds a setting; a combination that passes the checks and still fails to
take off names the mission fields that differ from the paper's. docs/python.md, "Parameters
the model can fly", lists the checks."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import pytest

import tetherfly
from tetherfly import ParameterError

ENV_ID = tetherfly.FIGURE_EIGHT_ID


def _params(path: str, value: Any) -> dict[str, Any]:
    out: Any = value
    for key in reversed(path.split(".")):
        out = {key: out}
    return out


@pytest.mark.parametrize(
    ("path", "value", "named"),
    [
        # Item 7: these failed at reset naming `initial_free_length_m` or another field.
        ("sim.ground_station.internal_path_m", 0.0, ["internal_path_m", "min_tether_out_m"]),
        ("sim.ground_station.internal_path_m", 1.5, ["internal_path_m", "min_tether_out_m"]),
        ("sim.ground_station.winch.min_tether_out_m", 4.0, ["min_tether_out_m", "internal_path"]),
        ("sim.ground_station.slide.rail_length_m", 2.25, ["rail_length_m", "braking_decel"]),
        ("sim.ground_station.slide.pulley_radius_m", 0.04, ["pulley_radius_m", "target_speed"]),
        ("sim.ground_station.slide.motor.continuous_torque_n_m", 40.0, ["continuous_torque"]),
        ("sim.ground_station.tensioner.travel_m", 0.03, ["travel_m", "x_s_i_m"]),
        # Item 7: "take-off crashed" naming no field.
        ("sim.aircraft.airframe.mass_kg", 2.4, ["mass_kg", "wing_area_m2", "target_speed_m_s"]),
        # Item 2: accepted spans diverged in one step; a tiny roll inertia in the take-off.
        ("sim.aircraft.airframe.span_m", 16.8, ["span_m", "wing_area_m2"]),
        ("sim.aircraft.airframe.span_m", 20.0, ["span_m", "wing_area_m2"]),
        ("sim.aircraft.airframe.ixx_kg_m2", 0.00025, ["ixx_kg_m2", "span_m", "dt_s"]),
        ("controller.high.takeoff_acceleration_threshold_m_s2", 60.0, ["peak_accel_m_s2"]),
        ("controller.high.airspeed_ref_takeoff_m_s", 8.0, ["airspeed_ref_takeoff", "k_m_kg_m"]),
        ("controller.high.safe_altitude_m", 140.0, ["safe_altitude_m", "pitch_ref_takeoff"]),
        ("sim.ground_station.winch.drum_radius_m", 0.03, ["drum_radius_m", "rated_speed"]),
    ],
)
def test_a_parameter_the_model_cannot_fly_is_refused_at_construction_naming_its_fields(
    path: str, value: float, named: list[str]
) -> None:
    with pytest.raises(ParameterError) as err:
        gym.make(ENV_ID, params=_params(path, value))
    message = str(err.value)
    assert f"options.params.{path}" in message or path.split(".")[-1] in message, message
    for name in named:
        assert name in message, (name, message)


@pytest.mark.parametrize(
    ("params", "path", "pointer"),
    [
        ({"sim": {"wind": {"mean_speed_m_s": 20}}}, "params.sim.wind.mean_speed_m_s", "wind"),
        ({"sim": {"plant": "simplified"}}, "params.sim.plant", "plant"),
        ({"sim": {"sensors": {"airspeed_noise_m_s": 1.0}}}, "params.sim.sensors", "sensors"),
        ({"duration_s": 30}, "params.duration_s", "episode_duration_s"),
    ],
)
def test_the_missions_own_wind_plant_sensors_and_duration_point_to_the_tasks_option(
    params, path, pointer
) -> None:
    """Item 8: accepted and ignored before (the config reported a 20 m/s wind the aircraft
    never felt); one place for each setting."""
    with pytest.raises(ParameterError, match=rf"{path}.*`{pointer}` option"):
        gym.make(ENV_ID, params=params)


@pytest.mark.parametrize(
    ("params", "path"),
    [
        ({"sim": {"dt_s": "1.0"}}, "options.params.sim.dt_s"),
        (
            {"sim": {"tether": {"lumped_segments": 1.5}}},
            "options.params.sim.tether.lumped_segments",
        ),
        ({"controller": {"high": {"turn_rule": 3}}}, "options.params.controller.high.turn_rule"),
        ({"sim": {"aircraft": {"aero": {"cl0": None}}}}, "options.params.sim.aircraft.aero.cl0"),
    ],
)
def test_a_value_of_the_wrong_type_names_its_field(params, path) -> None:
    """Item 8: named only `options.params` before."""
    with pytest.raises(ParameterError, match=path.replace(".", r"\.")):
        gym.make(ENV_ID, params=params)


def test_the_papers_mission_and_the_benchmarks_variations_pass_the_checks() -> None:
    from tetherfly import benchmark

    for suite in benchmark.SUITES.values():
        for scenario in suite:
            for group in scenario["groups"]:
                gym.make(ENV_ID, **group["options"]).close()
    gym.make(ENV_ID).close()
    gym.make(tetherfly.TAKEOFF_FIGURE_EIGHT_ID, plant="simplified").close()


def test_a_failed_take_off_names_the_mission_fields_that_differ_from_the_papers() -> None:
    """Each field valid alone, a combination can still keep the reference controller from
    taking off (here with a 9 m/s tail wind): the reset's error lists what was changed."""
    env = gym.make(
        ENV_ID,
        wind={"mean_speed_m_s": 9.0, "direction_from_rad": 3.14},
        params={"sim": {"aircraft": {"aero": {"cm0": 0.05}}}},
    )

    def reset_every_seed() -> None:
        for seed in range(20):
            env.reset(seed=seed)

    with pytest.raises(
        tetherfly.SimulationError, match=r"mission\.sim\.aircraft\.aero\.cm0 = 0\.05"
    ):
        reset_every_seed()
    env.close()
