"""The whole cycle with a landing (issue 17): take-off and the figure-of-eight by the paper's
controller, the landing order, the reference landing controller onto the slide's cradle
(``docs/controller.md``, "Reference landing controller"; the core's ``landing::run_cycle``).

:func:`simulate_cycle` flies it and returns the 50 Hz :class:`~tetherfly.simulate.Trajectory`
with the core's landing report; :func:`plot_approaches` draws the approaches of one or more
cycles (top and side views near the station, with the rails, the deck and the glide path);
:func:`landing_lines` is the report as text. :func:`touchdown_table` gives the touchdown figures
of many cycles per wind with the benchmark's statistics, and ``python -m tetherfly.landing``
prints that table (markdown) and writes the approaches' figure (docs/benchmark.md, "Landing").
"""

from __future__ import annotations

import argparse
import json
import math
from collections import Counter
from collections.abc import Callable, Sequence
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
    zoom_m: float | None = None,
) -> Figure:
    """Top view (lateral offset vs distance along the rails) and side view (height vs distance)
    of each flight's landing, from its order to its end, within ``reach_m`` of the station,
    with the rails' deck and the glide path of the first flight's configuration. With
    ``zoom_m``, a second column shows the last ``zoom_m`` metres at the deck's scale (1 m
    either side of the axis, the height up to 3 m above the deck)."""
    cols = 1 if zoom_m is None else 2
    fig = Figure(figsize=(10 if cols == 1 else 15, 7), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, cols, squeeze=False)
    views = [(axes[0][c], axes[1][c]) for c in range(cols)]
    for label, traj, report in flights:
        order = report["events"].get("order_s")
        if order is None:
            continue
        sel = traj.t_s >= order
        p = traj.position_xyz_m[sel]
        near = np.hypot(p[:, 0], p[:, 1]) <= reach_m
        x, y, z = (np.where(near, p[:, i], np.nan) for i in range(3))
        outcome = report["outcome"] or "undecided"
        td = report["events"].get("touchdown")
        q = None
        if td is not None:
            i = min(int(np.searchsorted(traj.t_s, td["t_s"])), len(traj) - 1)
            q = traj.position_xyz_m[i]
        color = None
        for top, side in views:
            (line,) = top.plot(x, y, lw=1.0, color=color, label=f"{label}: {outcome}")
            color = line.get_color()
            side.plot(x, z, lw=1.0, color=color)
            if q is not None:
                top.plot(q[0], q[1], "x", color=color)
                side.plot(q[0], q[2], "x", color=color)
    deck_m = None
    # The final comes over the winch on the take-off course (from -X) or over the rails' end
    # (from +X); the views put the approach on the left either way.
    rails_m, over_end = 4.5, False
    if flights:
        cfg = flights[0][1].config
        rails_m = cfg["sim"]["ground_station"]["slide"]["rail_length_m"]
        over_end = cfg["sim"]["ground_station"]["landing"]["approach"] == "rails_end"
        launcher = cfg["sim"]["launcher"]
        deck_m = launcher["rail_height_m"] + launcher["cradle_offset_m"][1]
        half_w = cfg["sim"]["deck"]["half_width_m"]
        for k, (top, side) in enumerate(views):
            first = k == 0
            for ax in (top, side):
                ax.axvspan(
                    0.0, rails_m, color="0.85", label="rails" if ax is top and first else None
                )
            top.fill_between(
                [0.0, rails_m], -half_w, half_w, color="0.5", label="deck" if first else None
            )
            side.axhline(deck_m, color="0.5", lw=0.8, label="deck height" if first else None)
    for k, (top, side) in enumerate(views):
        top.set_ylabel("across the rails Y (m)")
        side.set_xlabel("along the rails X (m)")
        side.set_ylabel("altitude Z (m)")
        if k == 0:
            top.set_title("Landing approaches: top view (toward the station, left to right)")
            side.set_title("side view")
            top.legend(loc="upper right", fontsize=7)
            side.legend(loc="upper right", fontsize=7)
            for ax in (top, side):
                ax.set_xlim(*((reach_m, -10.0) if over_end else (-reach_m, rails_m + 10.0)))
        else:
            top.set_title(f"the last {zoom_m:g} m, at the deck's scale")
            side.set_title("the last metres: height")
            for ax in (top, side):
                ax.set_xlim(*((zoom_m, -2.0) if over_end else (rails_m - zoom_m, rails_m + 2.0)))
            top.set_ylim(-1.0, 1.0)
            if deck_m is not None:
                side.set_ylim(deck_m - 0.5, deck_m + 3.0)
        for ax in (top, side):
            ax.grid(True, alpha=0.3)
    return fig


#: The touchdown table's figures: (column, unit, value of a report, or None where undefined).
#: The first-contact figures come from the core's touchdown state, the approach's tension from
#: its line statistics (``LandingReport``), the time to land from the order to the latch.
TOUCHDOWN_FIGURES: tuple[tuple[str, str, Callable[[dict[str, Any]], float | None]], ...] = (
    ("lateral error (abs, across)", "m", lambda r: _touchdown(r, "across_m", abs)),
    ("longitudinal error along", "m", lambda r: _touchdown(r, "along_m")),
    ("sink speed", "m/s", lambda r: _touchdown(r, "sink_speed_m_s")),
    ("speed relative to the slide", "m/s", lambda r: _touchdown(r, "speed_relative_to_slide_m_s")),
    ("roll (abs)", "deg", lambda r: _touchdown(r, "roll_rad", lambda v: abs(math.degrees(v)))),
    ("pitch", "deg", lambda r: _touchdown(r, "pitch_rad", math.degrees)),
    (
        "heading error (abs)",
        "deg",
        lambda r: _touchdown(r, "heading_error_rad", lambda v: abs(math.degrees(v))),
    ),
    ("approach tension p50", "N", lambda r: r.get("approach_tension_p50_n")),
    ("approach tension p95", "N", lambda r: r.get("approach_tension_p95_n")),
    ("approach tension max", "N", lambda r: r.get("approach_tension_max_n")),
    ("time to land", "s", lambda r: r.get("time_to_land_s") if r["outcome"] == "landed" else None),
)


def _touchdown(
    report: dict[str, Any], key: str, f: Callable[[float], float] = float
) -> float | None:
    """``f`` of the first contact's ``key``; None without a first contact on the deck's top (a
    contact after a strike on its side or end is the wreck's, not a touchdown)."""
    ev = report["events"]
    td, strike = ev.get("touchdown"), ev.get("side_strike_s")
    if td is None or (strike is not None and strike <= td["t_s"]):
        return None
    return f(td[key])


def _outcome_key(report: dict[str, Any]) -> str:
    outcome = report["outcome"] or "undecided"
    return f"{outcome}:{report['cause']}" if report.get("cause") else outcome


def touchdown_table(
    reports: dict[str, Sequence[dict[str, Any]]], reps: int = 10_000
) -> list[dict[str, Any]]:
    """One row per wind of ``reports`` (wind -> the landing reports of its seeds): ``landed``
    (count, of ``n``, with the 95 % Wilson interval), ``outcomes`` (counts by outcome and
    cause), and for each of :data:`TOUCHDOWN_FIGURES` the interquartile mean with its 95 %
    bootstrap interval (``tetherfly.benchmark.stats.iqm_interval``, the benchmark's
    statistics) over the cycles where the figure is defined: the first-contact figures over
    every cycle that touched the deck's top, landed or not (what a miss looked like is the point
    of a touchdown table), the time to land over the landed ones."""
    from tetherfly.benchmark.stats import iqm_interval, wilson_interval

    rows = []
    for wind, rs in reports.items():
        landed = sum(r["outcome"] == "landed" for r in rs)
        row: dict[str, Any] = {
            "wind": wind,
            "n": len(rs),
            "landed": landed,
            "landed_ci": wilson_interval(landed, len(rs)),
            "outcomes": dict(Counter(_outcome_key(r) for r in rs)),
        }
        for name, _unit, value in TOUCHDOWN_FIGURES:
            vals = [v for v in (value(r) for r in rs) if v is not None and math.isfinite(v)]
            row[name] = iqm_interval([np.asarray(vals)], reps=reps)
        rows.append(row)
    return rows


def _cell(stat: dict[str, Any]) -> str:
    if stat["iqm"] is None:
        return "-"
    lo, hi = stat["ci"]
    return f"{stat['iqm']:.2f} [{lo:.2f}, {hi:.2f}]"


def table_markdown(rows: Sequence[dict[str, Any]]) -> str:
    """:func:`touchdown_table`'s rows as two markdown tables: outcomes, and the figures."""
    out = ["| wind | landed | 95 % | outcomes |", "|---|---|---|---|"]
    for r in rows:
        lo, hi = r["landed_ci"]
        causes = ", ".join(f"{k} {v}" for k, v in sorted(r["outcomes"].items()))
        out.append(f"| {r['wind']} | {r['landed']}/{r['n']} | [{lo:.2f}, {hi:.2f}] | {causes} |")
    out += ["", "| figure | " + " | ".join(r["wind"] for r in rows) + " |"]
    out.append("|---|" + "---|" * len(rows))
    for name, unit, _ in TOUCHDOWN_FIGURES:
        cells = " | ".join(f"{_cell(r[name])} (n {r[name]['n']})" for r in rows)
        out.append(f"| {name} ({unit}) | {cells} |")
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m tetherfly.landing``: the touchdown table of seeds 1..N per wind (markdown on
    stdout) and, with ``--figure``, the approaches of the first ``--plotted`` seeds of each of
    ``--figure-winds``."""
    parser = argparse.ArgumentParser(prog="python -m tetherfly.landing", description=main.__doc__)
    parser.add_argument("--seeds", type=int, default=10, help="seeds 1..N per wind (default 10)")
    parser.add_argument(
        "--winds",
        nargs="+",
        default=["calm", "front", "side", "gusty", "front_strong", "side_strong", "gusty_strong"],
        help="wind presets (default: calm, the paper's three and the three strong ones)",
    )
    parser.add_argument("--figure", help="write the approaches' figure (PNG) here")
    parser.add_argument("--plotted", type=int, default=3, help="seeds per wind in the figure")
    parser.add_argument(
        "--figure-winds",
        nargs="+",
        default=["calm", "front", "side", "gusty"],
        help="the winds drawn in the figure (default: calm and the paper's three)",
    )
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.plotted < 0:
        parser.error("--seeds must be at least 1 and --plotted at least 0")
    reports: dict[str, list[dict[str, Any]]] = {}
    flights = []
    for wind in args.winds:
        reports[wind] = []
        for seed in range(1, args.seeds + 1):
            traj, report = simulate_cycle(wind=wind, seed=seed)
            reports[wind].append(report)
            if seed <= args.plotted and wind in args.figure_winds:
                flights.append((f"{wind} {seed}", traj, report))
    print(table_markdown(touchdown_table(reports)))
    if args.figure:
        plot_approaches(flights, zoom_m=40.0).savefig(args.figure, dpi=100)


if __name__ == "__main__":
    main()
