"""The whole cycle with a landing (issue 17): take-off and the figure-of-eight by the paper's
controller, the landing order, the reference landing controller onto the slide's cradle
(``docs/controller.md``, "Reference landing controller"; the core's ``landing::run_cycle``).

:func:`simulate_cycle` flies it and returns the 50 Hz :class:`~tetherfly.simulate.Trajectory`
with the core's landing report; :func:`plot_approaches` draws the approaches of one or more
cycles (top and side views near the station, with the rails, the deck and the glide path);
:func:`landing_lines` is the report as text.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tetherfly import _core
from tetherfly.simulate import Trajectory, _mission_config_json, _trajectory_from_core

#: Phase names of the landing (``Trajectory.phase`` values from the landing order on).
LANDING_PHASES = tuple(p for p in _core.PHASE_NAMES if p.startswith("landing_"))


def simulate_cycle(
    duration_s: float = 180.0,
    wind: str | dict[str, Any] = "calm",
    seed: int = 0,
    plant: str = "6dof",
    landing_order_after_s: float = 60.0,
    **options: Any,
) -> tuple[Trajectory, dict[str, Any]]:
    """Flies the whole cycle and returns its trajectory and the landing report.

    The options are :func:`tetherfly.simulate.simulate`'s; the landing is ordered at the first
    switch to p^I after ``landing_order_after_s`` (s), and the run ends one second after the
    landing's outcome. The report holds ``outcome`` (``landed``, ``hard_landing``,
    ``missed_landing`` or None), ``cause``, ``events`` (``order_s``, ``touchdown`` and
    ``latch`` states: ``along_m``, ``across_m``, ``sink_speed_m_s``,
    ``speed_relative_to_slide_m_s``, ``roll_rad``, ``pitch_rad``, ``heading_error_rad``, ...;
    ``peak_normal_n``, ``side_strike_s``), ``time_to_land_s`` and the approach's tension and
    slack figures. Only the 6-DOF plant feels the landing deck.
    """
    config_json = _mission_config_json(duration_s, wind, seed, plant, options)
    result = _core.simulate_cycle(config_json, int(seed), float(landing_order_after_s))
    traj = _trajectory_from_core(result, json.loads(config_json), int(seed))
    return traj, dict(result["landing"])


def landing_lines(report: dict[str, Any]) -> list[str]:
    """The landing report as text lines."""
    ev = report["events"]
    outcome = report["outcome"] or "undecided"
    cause = f" ({report['cause']})" if report.get("cause") else ""
    lines = ["", f"Landing: {outcome}{cause}"]
    if ev.get("order_s") is not None:
        lines.append(f"  landing order                       {ev['order_s']:.2f} s")
    for label, key in (("first contact", "touchdown"), ("latch", "latch")):
        s = ev.get(key)
        if s is None:
            continue
        lines.append(
            f"  {label:<36}{s['t_s']:.2f} s: along {s['along_m']:+.2f} m, across "
            f"{s['across_m']:+.2f} m, sink {s['sink_speed_m_s']:.2f} m/s, "
            f"{s['speed_relative_to_slide_m_s']:.2f} m/s to the slide, roll "
            f"{np.degrees(s['roll_rad']):+.1f} deg, pitch {np.degrees(s['pitch_rad']):+.1f} deg, "
            f"heading {np.degrees(s['heading_error_rad']):+.1f} deg"
        )
    if report.get("time_to_land_s") is not None:
        lines.append(f"  time to land (order to latch)       {report['time_to_land_s']:.1f} s")
    p50, p95 = report.get("approach_tension_p50_n"), report.get("approach_tension_p95_n")
    if p50 is not None and p95 is not None:
        lines.append(
            f"  approach tension p50 / p95 / max    {p50:.2f} / {p95:.2f} / "
            f"{report['approach_tension_max_n']:.1f} N"
        )
    if report.get("approach_slack_max_m") is not None:
        lines.append(
            f"  slack max (approach / final)        {report['approach_slack_max_m']:.1f} / "
            f"{report['final_slack_max_m']:.1f} m"
        )
    lines.append(f"  deck's peak normal force            {ev['peak_normal_n']:.1f} N")
    return lines


def plot_approaches(
    flights: Sequence[tuple[str, Trajectory, dict[str, Any]]],
    *,
    reach_m: float = 120.0,
) -> Figure:
    """Top view (lateral offset vs distance along the rails) and side view (height vs distance)
    of each flight's landing, from its order to its end, within ``reach_m`` of the station,
    with the rails' deck and the glide path of the first flight's configuration."""
    fig = Figure(figsize=(10, 7), layout="constrained")
    FigureCanvasAgg(fig)
    top, side = fig.subplots(2, 1, sharex=True)
    for label, traj, report in flights:
        order = report["events"].get("order_s")
        if order is None:
            continue
        sel = traj.t_s >= order
        p = traj.position_xyz_m[sel]
        near = np.hypot(p[:, 0], p[:, 1]) <= reach_m
        x, y, z = (np.where(near, p[:, i], np.nan) for i in range(3))
        outcome = report["outcome"] or "undecided"
        (line,) = top.plot(x, y, lw=1.0, label=f"{label}: {outcome}")
        side.plot(x, z, lw=1.0, color=line.get_color())
        td = report["events"].get("touchdown")
        if td is not None:
            i = int(np.searchsorted(traj.t_s, td["t_s"]))
            i = min(i, len(traj) - 1)
            q = traj.position_xyz_m[i]
            top.plot(q[0], q[1], "x", color=line.get_color())
            side.plot(q[0], q[2], "x", color=line.get_color())
    if flights:
        cfg = flights[0][1].config
        rails_m = cfg["sim"]["ground_station"]["slide"]["rail_length_m"]
        launcher = cfg["sim"]["launcher"]
        deck_m = launcher["rail_height_m"] + launcher["cradle_offset_m"][1]
        half_w = cfg["sim"]["deck"]["half_width_m"]
        for ax in (top, side):
            ax.axvspan(0.0, rails_m, color="0.85", label="rails" if ax is top else None)
        top.fill_between([0.0, rails_m], -half_w, half_w, color="0.5", label="deck")
        side.axhline(deck_m, color="0.5", lw=0.8, label="deck height")
    top.set_ylabel("across the rails Y (m)")
    top.set_title("Landing approaches: top view (toward the station, left to right)")
    top.legend(loc="upper right", fontsize=7)
    side.set_xlabel("along the rails X (m)")
    side.set_ylabel("altitude Z (m)")
    side.set_title("side view")
    side.legend(loc="upper right", fontsize=7)
    for ax in (top, side):
        ax.set_xlim(reach_m, -10.0)
        ax.grid(True, alpha=0.3)
    return fig
