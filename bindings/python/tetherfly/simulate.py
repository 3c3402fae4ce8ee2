"""The paper's mission in closed loop: :func:`simulate` returns a :class:`Trajectory` at 50 Hz.

The mission (slide launch, take-off, climb, transition, figure-of-eight, flown by the paper's
controller from the on-board measurements, the ground station launching on its own) runs in Rust
in one call; this module names the recorded columns and writes them out.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import os
from typing import Any

import numpy as np

from tetherfly import _core
from tetherfly._core import ParameterError

#: Recording rate of a trajectory (Hz), the sensors' and controller's rate.
SAMPLE_RATE_HZ = 50.0

# Trajectory attribute -> (core column, unit). Vector columns are (N, 3) in the paper's inertial
# frame: X, Y horizontal (north, east), Z the altitude.
_COLUMNS: dict[str, tuple[str, str]] = {
    "t_s": ("t_s", "s"),
    "position_m": ("position_xyz_m", "m"),
    "velocity_m_s": ("velocity_xyz_m_s", "m/s"),
    "roll_rad": ("roll_rad", "rad"),
    "roll_ref_rad": ("roll_ref_rad", "rad"),
    "pitch_rad": ("pitch_rad", "rad"),
    "pitch_ref_rad": ("pitch_ref_rad", "rad"),
    "course_rad": ("course_rad", "rad"),
    "course_ref_rad": ("course_ref_rad", "rad"),
    "altitude_ref_m": ("altitude_ref_m", "m"),
    "airspeed_m_s": ("airspeed_m_s", "m/s"),
    "airspeed_ref_m_s": ("airspeed_ref_m_s", "m/s"),
    "alpha_rad": ("alpha_rad", "rad"),
    "aileron_rad": ("aileron_rad", "rad"),
    "elevator_rad": ("elevator_rad", "rad"),
    "thrust_n": ("thrust_n", "N"),
    "thrust_cmd_n": ("thrust_cmd_n", "N"),
    "distance_m": ("distance_m", "m"),
    "tether_length_m": ("tether_length_m", "m"),
    "tether_out_m": ("tether_out_m", "m"),
    "spring_compression_m": ("spring_compression_m", "m"),
    "slack_length_m": ("slack_length_m", "m"),
    "tether_tension_n": ("tether_tension_n", "N"),
    "winch_speed_m_s": ("winch_speed_m_s", "m/s"),
    "winch_speed_ref_m_s": ("winch_speed_ref_m_s", "m/s"),
    "slide_position_m": ("slide_position_m", "m"),
    "slide_speed_m_s": ("slide_speed_m_s", "m/s"),
    "wind_m_s": ("wind_xyz_m_s", "m/s"),
    "active_target": ("active_target", "-"),
    "on_slide": ("on_slide", "-"),
}


@dataclasses.dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated mission, sampled at 50 Hz (N samples). SI units; angles in rad.

    Vectors are (N, 3) arrays in the paper's inertial frame (X, Y, Z) fixed to the ground
    station: X, Y horizontal (north, east), Z the altitude. ``phase`` holds the controller's phase
    names (``waiting_on_slide``, ``climb``, ``transition``, ``figure_eight``); ``active_target`` is
    0 or 1 for p^I or p^II (-1 when none is active). ``events`` maps event names (``launch_s``,
    ``liftoff_s``, ``takeoff_detected_s``, ``safe_altitude_s``, ``figure_eight_s``, ``crash_s``,
    ...) to their time in s (or the value with its unit suffix), None if it did not happen.
    """

    t_s: np.ndarray  # [s]
    position_m: np.ndarray  # [m] (N, 3)
    velocity_m_s: np.ndarray  # [m/s] (N, 3), over ground
    roll_rad: np.ndarray  # [rad]
    roll_ref_rad: np.ndarray  # [rad]
    pitch_rad: np.ndarray  # [rad]
    pitch_ref_rad: np.ndarray  # [rad]
    course_rad: np.ndarray  # [rad], atan2(Y', X')
    course_ref_rad: np.ndarray  # [rad]
    altitude_ref_m: np.ndarray  # [m]
    airspeed_m_s: np.ndarray  # [m/s], pitot, along body x
    airspeed_ref_m_s: np.ndarray  # [m/s]
    alpha_rad: np.ndarray  # [rad], angle of attack
    aileron_rad: np.ndarray  # [rad], u_phi
    elevator_rad: np.ndarray  # [rad], u_theta
    thrust_n: np.ndarray  # [N], propeller thrust
    thrust_cmd_n: np.ndarray  # [N], u_m
    distance_m: np.ndarray  # [m], |p| from the ground station
    tether_length_m: np.ndarray  # [m], free length
    tether_out_m: np.ndarray  # [m], paid out from the drum
    spring_compression_m: np.ndarray  # [m]
    slack_length_m: np.ndarray  # [m]
    tether_tension_n: np.ndarray  # [N]
    winch_speed_m_s: np.ndarray  # [m/s]
    winch_speed_ref_m_s: np.ndarray  # [m/s]
    slide_position_m: np.ndarray  # [m]
    slide_speed_m_s: np.ndarray  # [m/s]
    wind_m_s: np.ndarray  # [m/s] (N, 3), at the aircraft
    active_target: np.ndarray  # [-] int
    on_slide: np.ndarray  # [-] bool
    phase: np.ndarray  # [-] str
    events: dict[str, float | None]
    #: The core's flight figures (:func:`metrics` returns a copy).
    flight_metrics: dict[str, Any]
    #: The full mission configuration (``MissionParams`` JSON, parsed).
    config: dict[str, Any]
    seed: int

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    @property
    def altitude_m(self) -> np.ndarray:
        """Z, the altitude (m)."""
        return self.position_m[:, 2]

    @property
    def targets_xyz_m(self) -> np.ndarray:
        """The two target points p^I, p^II as a (2, 3) array (m)."""
        high = self.config["controller"]["high"]
        return np.array([high["target_1_xyz_m"], high["target_2_xyz_m"]], dtype=np.float64)

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Writes every 50 Hz column to a CSV file; each header cell is ``name [unit]``.

        Vector columns are split into ``_x``, ``_y``, ``_z`` (``position_x_m [m]``, ...).
        """
        headers: list[str] = []
        columns: list[np.ndarray] = []
        for name, (_, unit) in _COLUMNS.items():
            values = getattr(self, name)
            if values.ndim == 2:
                stem, suffix = _split_unit_suffix(name)
                for i, axis in enumerate("xyz"):
                    headers.append(f"{stem}_{axis}{suffix} [{unit}]")
                    columns.append(values[:, i])
            else:
                headers.append(f"{name} [{unit}]")
                columns.append(values)
        headers.append("phase [-]")
        columns.append(self.phase)
        with open(path, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(headers)
            for row in zip(*(c.tolist() for c in columns), strict=True):
                writer.writerow(_format_cell(v) for v in row)


def _split_unit_suffix(name: str) -> tuple[str, str]:
    for suffix in ("_m_s", "_m", "_n", "_rad", "_s"):
        if name.endswith(suffix):
            return name[: -len(suffix)], suffix
    return name, ""


def _format_cell(v: Any) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def simulate(
    duration_s: float = 120.0,
    wind: str | dict[str, Any] = "calm",
    seed: int = 0,
    plant: str = "6dof",
    **options: Any,
) -> Trajectory:
    """Flies the paper's mission and returns its 50 Hz trajectory.

    ``wind`` is a preset (``"calm"``, ``"front"``, ``"side"``, ``"gusty"``) or a dict of
    ``WindParams`` fields; ``plant`` is ``"6dof"`` or ``"simplified"``; further keyword options
    are passed to ``tetherfly._core.mission_config`` (nested overrides of the mission parameters,
    e.g. ``sim={"aircraft": {"aero": {"cm0": 0.05}}}``). The same seed gives bitwise the same
    trajectory. Unknown options or bad values raise :class:`tetherfly.ParameterError`.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed: expected a non-negative integer, got {seed!r}")
    opts = {"duration_s": duration_s, "wind": wind, "plant": plant, **options}
    try:
        options_json = json.dumps(opts, allow_nan=False)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"options are not JSON-serialisable: {err}") from err
    config_json = _core.mission_config(options_json)
    result = _core.simulate(config_json, int(seed))
    return _trajectory_from_core(result, json.loads(config_json), int(seed))


def _trajectory_from_core(result: dict[str, Any], config: dict[str, Any], seed: int) -> Trajectory:
    cols = result["columns"]
    fields: dict[str, Any] = {}
    for name, (core_name, _) in _COLUMNS.items():
        fields[name] = np.asarray(cols[core_name])
    fields["active_target"] = fields["active_target"].astype(np.int64)
    fields["on_slide"] = fields["on_slide"].astype(bool)
    names = np.asarray(result["phase_names"], dtype=object)
    fields["phase"] = names[np.asarray(cols["phase"]).astype(np.int64)].astype(str)
    return Trajectory(
        **fields,
        events=dict(result["events"]),
        flight_metrics=dict(result["metrics"]),
        config=config,
        seed=seed,
    )


def metrics(trajectory: Trajectory) -> dict[str, Any]:
    """The flight figures of a trajectory, as the core computes them (``FlightMetrics``).

    Lift-off time and slide travel, altitude error (mean, RMS, largest drop) and roll in the
    turns over the settled pattern, aileron use, airspeed error away from tether pulls, tether
    force impulses, and the pattern's shape (cycles, self-crossings per cycle: 1 for an eight).
    Fields are None where the flight did not get far enough.
    """
    return dict(trajectory.flight_metrics)
