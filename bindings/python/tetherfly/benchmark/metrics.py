"""The benchmark's reward-free metrics (docs/benchmark.md): the core's flight metrics of each
episode, one definition for ``simulate``, ``tetherfly fly`` and the benchmark.

The core accumulates them as the batch steps (``_core.BatchEnv(record_episodes=True)``,
``take_episodes()``; ``env-core/src/metrics/``); :func:`episode_row` turns one of its episode
summaries into the benchmark's per-episode row and :data:`METRICS` declares how the statistics
(:mod:`.stats`) treat each column. :class:`EpisodeLog` keeps what the figures draw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def episode_row(summary: dict[str, Any]) -> dict[str, Any]:
    """The benchmark's row of one episode from the core's summary (``take_episodes()``):
    ``success`` (reached the time limit without termination; in a landing task, landed),
    ``termination`` and every flight metric, an undefined one (the flight did not get that
    far) as NaN; in a landing task also ``landing_outcome``, ``landing_cause`` and the landing
    metrics (:data:`LANDING_METRICS`, NaN where undefined)."""
    metrics = {k: (math.nan if v is None else v) for k, v in summary["metrics"].items()}
    row = {"success": bool(summary["success"]), "termination": summary["termination"], **metrics}
    landing = summary.get("landing")
    if landing is not None:
        row["landing_outcome"] = landing["outcome"]
        row["landing_cause"] = landing["cause"]
        row.update({m.key: float(landing[m.key]) for m in LANDING_METRICS})
    return row


@dataclass
class EpisodeLog:
    """One episode as the figures draw it, at each decision step (index 0: the reset's state):
    the time and the position (X, Y, Z) in the paper's frame, the phase, roll and line
    tension, how it ended, the pattern's
    targets and altitude, and its row of metrics (:func:`episode_row`)."""

    t_s: np.ndarray
    position_m: np.ndarray
    #: The core's phase codes (``_core.PHASE_NAMES``), the roll and the line tension at the
    #: station, for the replay (``tetherfly.replay``).
    phase: np.ndarray
    roll_rad: np.ndarray
    tension_n: np.ndarray
    terminated: bool
    termination: str | None
    z_ref_m: float = 50.0
    #: The pattern's targets p^I, p^II (2, 3) as X, Y, Z in m (from the task's configuration).
    targets_xyz_m: np.ndarray | None = None
    metrics: dict[str, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Metric:
    """A per-episode metric as the statistics see it: its key (a flight metric of the core's,
    ``_core.FLIGHT_METRIC_NAMES``), its table header and unit, and which way is better
    (``"lower"``, ``"higher"``, ``"one"`` for closest to 1, ``"zero"`` for closest to 0, or
    None where no direction is right, e.g. the cycle rate)."""

    key: str
    name: str
    header: str
    unit: str
    fmt: str
    better: str | None = None

    def score(self, values: np.ndarray) -> np.ndarray:
        """The values oriented so that higher is better (nan stays nan); ValueError without a
        direction."""
        x = np.asarray(values, dtype=float)
        if self.better == "lower":
            return -x
        if self.better == "higher":
            return x
        if self.better == "one":
            return -np.abs(x - 1.0)
        if self.better == "zero":
            return -np.abs(x)
        raise ValueError(f"metric {self.key!r} has no direction")


#: Every aggregated metric, in table order (the success column is separate: a proportion). The
#: keys are the core's flight metrics (docs/bindings-api.md, "Flight metrics").
METRICS = (
    Metric("cycles_per_min", "cycles per minute", "cyc/min", "1/min", "{:.2f}"),
    Metric("altitude_rms_error_m", "altitude RMS error", "alt RMS m", "m", "{:.1f}", "lower"),
    Metric("altitude_max_drop_m", "largest altitude drop", "drop m", "m", "{:.1f}", "lower"),
    Metric("tension_mean_n", "mean tension", "T mean N", "N", "{:.1f}", "lower"),
    Metric("tension_p95_n", "tension, 95th percentile", "T p95 N", "N", "{:.1f}", "lower"),
    Metric("tension_peak_n", "peak tension", "T peak N", "N", "{:.0f}", "lower"),
    Metric("slack_mean_m", "mean slack", "slack m", "m", "{:.1f}"),
    Metric("slack_max_m", "largest slack", "slack max m", "m", "{:.1f}"),
    Metric("tether_length_max_m", "longest free line", "line m", "m", "{:.0f}"),
    Metric("roll_rms_deg", "roll RMS", "roll RMS deg", "deg", "{:.0f}"),
    Metric("roll_peak_deg", "peak roll", "roll pk deg", "deg", "{:.0f}"),
    Metric("aileron_rms_deg", "aileron RMS", "ail RMS deg", "deg", "{:.1f}", "lower"),
    Metric("aileron_peak_deg", "peak aileron", "ail pk deg", "deg", "{:.0f}", "lower"),
    Metric(
        "aileron_within_10deg_share",
        "aileron share within 10 deg",
        "ail<=10deg",
        "1",
        "{:.2f}",
        "higher",
    ),
    Metric(
        "thrust_energy_per_cycle_j", "propulsive work per cycle", "E/cyc J", "J", "{:.0f}", "lower"
    ),
    Metric("turn_point_spread_m", "turn-point spread", "spread m", "m", "{:.1f}", "lower"),
    Metric("crossings_per_cycle", "self-crossings per cycle", "X/cyc", "1", "{:.2f}", "one"),
    Metric("twist_net_turns", "net tether twist", "twist turns", "turns", "{:+.2f}", "zero"),
    Metric(
        "twist_max_abs_turns", "largest |tether twist|", "|twist| max", "turns", "{:.2f}", "lower"
    ),
)
#: The landing tasks' metrics (the core's ``LANDING_METRIC_NAMES`` but ``landed``, which is the
#: success column), from the core's landing report. The statistics aggregate each over every
#: episode where it is defined (the touchdown's figures: every episode that touched the deck;
#: the time to land: the landed ones), not over the successes only: in the winds where the
#: reference seldom lands, how it fails is the point.
LANDING_METRICS = (
    Metric("lateral_error_m", "|lateral error| at touchdown", "lat m", "m", "{:.2f}", "lower"),
    Metric(
        "longitudinal_error_m", "longitudinal error at touchdown", "long m", "m", "{:+.2f}", "zero"
    ),
    Metric("sink_speed_m_s", "sink speed at touchdown", "sink m/s", "m/s", "{:.2f}", "lower"),
    Metric(
        "relative_speed_m_s", "speed relative to the slide", "v rel m/s", "m/s", "{:.1f}", "lower"
    ),
    Metric("touchdown_roll_rad", "roll at touchdown", "roll rad", "rad", "{:+.3f}", "zero"),
    Metric("touchdown_pitch_rad", "pitch at touchdown", "pitch rad", "rad", "{:+.3f}"),
    Metric(
        "touchdown_heading_error_rad",
        "heading error at touchdown",
        "hdg rad",
        "rad",
        "{:+.3f}",
        "zero",
    ),
    Metric("approach_tension_p50_n", "approach tension, median", "T50 N", "N", "{:.1f}", "lower"),
    Metric("approach_tension_p95_n", "approach tension, p95", "T95 N", "N", "{:.1f}", "lower"),
    Metric("approach_tension_max_n", "approach tension, max", "Tmax N", "N", "{:.0f}", "lower"),
    Metric("approach_slack_max_m", "largest approach slack", "slack m", "m", "{:.1f}"),
    Metric("time_to_land_s", "time from the order to the latch", "t land s", "s", "{:.1f}"),
)
METRICS_BY_KEY = {m.key: m for m in (*METRICS, *LANDING_METRICS)}
