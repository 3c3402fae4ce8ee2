"""simulate(), Trajectory, metrics() and the CSV."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import tetherfly
from tetherfly import _core

DURATION_S = 20.0

VECTOR_FIELDS = ["position_m", "velocity_m_s", "wind_m_s"]
SCALAR_FIELDS = [
    "t_s",
    "roll_rad",
    "roll_ref_rad",
    "pitch_rad",
    "pitch_ref_rad",
    "course_rad",
    "course_ref_rad",
    "airspeed_m_s",
    "airspeed_ref_m_s",
    "aileron_rad",
    "elevator_rad",
    "thrust_n",
    "tether_tension_n",
    "tether_length_m",
    "spring_compression_m",
    "slack_length_m",
    "winch_speed_m_s",
    "slide_position_m",
    "slide_speed_m_s",
    "altitude_ref_m",
    "distance_m",
    "winch_speed_ref_m_s",
]


@pytest.fixture(scope="module")
def traj() -> tetherfly.Trajectory:
    return tetherfly.simulate(duration_s=DURATION_S, wind="calm", seed=0)


def test_arrays_have_the_right_shapes(traj: tetherfly.Trajectory) -> None:
    n = len(traj)
    assert abs(n - DURATION_S * 50) <= 1
    for name in SCALAR_FIELDS:
        values = getattr(traj, name)
        assert isinstance(values, np.ndarray) and values.shape == (n,), name
        assert np.all(np.isfinite(values)), name
    for name in VECTOR_FIELDS:
        assert getattr(traj, name).shape == (n, 3), name
    assert traj.phase.shape == (n,) and traj.phase.dtype.kind == "U"
    assert set(traj.phase) <= {"waiting_on_slide", "climb", "transition", "figure_eight"}
    assert traj.phase[0] == "waiting_on_slide"
    np.testing.assert_allclose(np.diff(traj.t_s), 1.0 / 50.0, rtol=1e-9)
    assert isinstance(traj.events, dict) and "liftoff_s" in traj.events


def test_mission_takes_off_and_climbs(traj: tetherfly.Trajectory) -> None:
    assert traj.events["liftoff_s"] is not None
    assert traj.position_m[:, 2].max() > 15.0  # Z is the altitude
    assert np.all(traj.tether_tension_n >= 0.0)


def test_metrics_are_the_cores_for_the_same_seed(traj: tetherfly.Trajectory) -> None:
    config = _core.mission_config(json.dumps({"duration_s": DURATION_S, "wind": "calm"}))
    core = _core.simulate(config, 0)
    assert tetherfly.metrics(traj) == core["metrics"]
    np.testing.assert_array_equal(traj.position_m, core["columns"]["position_xyz_m"])
    assert traj.events == core["events"]


def test_same_seed_same_trajectory_and_seeds_differ_in_gusts() -> None:
    a = tetherfly.simulate(duration_s=10.0, wind="gusty", seed=1)
    b = tetherfly.simulate(duration_s=10.0, wind="gusty", seed=1)
    c = tetherfly.simulate(duration_s=10.0, wind="gusty", seed=2)
    np.testing.assert_array_equal(a.position_m, b.position_m)
    assert not np.array_equal(a.wind_m_s, c.wind_m_s)


def test_simplified_plant_runs() -> None:
    t = tetherfly.simulate(duration_s=10.0, plant="simplified")
    assert t.config["sim"]["plant"] in ("simplified", "Simplified")


def test_to_csv_writes_a_header_with_units(traj: tetherfly.Trajectory, tmp_path) -> None:
    path = tmp_path / "traj.csv"
    traj.to_csv(path)
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert header[0] == "t_s [s]"
    assert "position_z_m [m]" in header and "tether_tension_n [N]" in header
    assert "phase [-]" in header
    assert len(rows) == len(traj) + 1
    col = header.index("position_z_m [m]")
    np.testing.assert_allclose(
        [float(r[col]) for r in rows[1:]], traj.position_m[:, 2], rtol=0, atol=0
    )
