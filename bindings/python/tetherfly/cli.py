"""Command line: ``tetherfly fly`` flies the paper's mission and reports it; ``tetherfly
evaluate`` runs a benchmark suite (``tetherfly.benchmark``).

``tetherfly fly [--wind W] [--seconds S] [--seed N] [--plant P] [--out DIR]`` simulates the whole
mission (slide launch, take-off, climb, transition, figure-of-eight), prints the phases with their
times and the paper's figures next to the simulated ones, and writes the paper-like PNG figures,
the 50 Hz CSV and the figures as JSON into DIR (default ``runs/fly-<wind>-<seed>``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from tetherfly import __version__, _args
from tetherfly._core import PLANTS, WIND_PRESETS, TetherflyError

#: The missions ``tetherfly fly --mission`` flies.
MISSIONS = ("figure-eight", "takeoff-fly-land")
#: The approach figure of ``--mission takeoff-fly-land``.
APPROACH_FIGURE = "landing_approach.png"


class UserError(Exception):
    """Bad input from the command line: reported as one line, exit code 2, no traceback."""


def build_parser() -> argparse.ArgumentParser:
    parser = _args.OneLineParser(
        prog="tetherfly",
        description="Simulator and RL benchmark of the tethered take-off and figure-of-eight "
        "flight of a small glider (Fagiano et al., IEEE TCST 2017).",
    )
    parser.add_argument("--version", action="version", version=f"tetherfly {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = False
    sub.add_parser(
        "bench",
        help="throughput of the core batch, the vector envs and SB3 (tetherfly bench --help)",
        add_help=False,
    )
    sub.add_parser(
        "replay",
        help="3-D replay of a flight or an evaluation in the browser (tetherfly replay --help)",
        add_help=False,
    )
    fly = sub.add_parser(
        "fly",
        help="fly the paper's mission and compare it with the paper",
        description="Fly the paper's mission (launch, take-off, climb, figure-of-eight) with the "
        "paper's controller; print the phases and the paper's figures next to the simulated "
        "ones; write PNG figures and a CSV.",
    )
    fly.add_argument(
        "--wind",
        default="calm",
        help=f"wind preset: {', '.join(WIND_PRESETS)} (default: calm)",
    )
    fly.add_argument(
        "--mission",
        choices=MISSIONS,
        default="figure-eight",
        help="figure-eight: the paper's mission; takeoff-fly-land: the whole cycle, the "
        "figure-of-eight for --land-after s, then the reference landing onto the slide "
        "(docs/controller.md) (default: figure-eight)",
    )
    fly.add_argument(
        "--land-after",
        type=_args.positive_seconds,
        default=60.0,
        help="takeoff-fly-land: earliest landing order in s (default: 60)",
    )
    fly.add_argument(
        "--seconds",
        type=_args.positive_seconds,
        default=None,
        help="simulated duration in s (default: 120, or 180 with takeoff-fly-land)",
    )
    fly.add_argument(
        "--seed", type=_args.seed, default=0, help="random seed in [0, 2**64 - 1] (default: 0)"
    )
    fly.add_argument(
        "--plant",
        default="6dof",
        help=f"aircraft model: {', '.join(PLANTS)} (default: 6dof)",
    )
    fly.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output directory (default: runs/fly-<wind>-<seed>)",
    )
    fly.add_argument(
        "--no-figures", action="store_true", help="skip the PNG figures (CSV and JSON only)"
    )
    fly.add_argument(
        "--replay",
        action="store_true",
        help="also write replay.html, the 3-D replay in the browser (needs plotly)",
    )
    ev = sub.add_parser(
        "evaluate",
        help="run a benchmark suite with policies against the reference (docs/benchmark.md)",
        description="Run a benchmark suite (fixed scenarios on held-out seeds, one episode per "
        "seed) with the reference and each policy on the native vector env; print the success "
        "rates with Wilson intervals, the IQM of each metric with stratified bootstrap "
        "intervals and each policy's probability of improvement over the reference; write "
        "JSON, CSV, markdown and the figures.",
    )
    ev.add_argument(
        "--policy",
        action="append",
        default=None,
        metavar="POLICY",
        help="repeatable: 'reference', 'random', an SB3 model zip, an RLlib checkpoint "
        "directory, 'module:function' (a callable obs -> action, a BatchPolicy, a torch module "
        "or an SB3 model; the current directory is on the path), or a quoted glob of models "
        "that are the training runs of one algorithm, e.g. 'runs/ppo-*/final_model.zip' "
        "(default: reference)",
    )
    ev.add_argument(
        "--algo",
        choices=("ppo", "sac", "td3", "a2c", "rllib"),
        default=None,
        help="algorithm of the models (default: from the file; rllib: an RLlib checkpoint)",
    )
    ev.add_argument(
        "--vecnormalize",
        type=Path,
        default=None,
        metavar="PATH",
        help="observation statistics (an SB3 VecNormalize .pkl) of the one model given "
        "(default: found beside the model: docs/benchmark.md)",
    )
    ev.add_argument(
        "--action-mode",
        choices=("guidance", "surfaces"),
        default=None,
        help="the policies' action mode (default: the one their training recorded, else the "
        "task's, guidance)",
    )
    ev.add_argument(
        "--suite",
        default="paper",
        help="suite: paper, hard, coordinated, coordinated-decoupled or landing (default: paper)",
    )
    ev.add_argument(
        "--task",
        default=None,
        choices=("figure-eight", "takeoff", "coordinated", "landing", "takeoff-fly-land"),
        help="task (default: the suite's: landing for the landing suite, else figure-eight)",
    )
    ev.add_argument(
        "--out",
        type=Path,
        default=None,
        help="results JSON (default: runs/eval-<policies>-<suite>/results.json); the CSV, the "
        "markdown tables and the figures are written next to it",
    )
    ev.add_argument(
        "--threads", type=_args.positive_int, default=None, help="batch threads (default: all)"
    )
    ev.add_argument(
        "--reps",
        type=_args.positive_int,
        default=None,
        help="bootstrap replications of the intervals (default: 10000)",
    )
    ev.add_argument("--markdown", action="store_true", help="print the tables as markdown")
    ev.add_argument("--no-figures", action="store_true", help="skip the figures")
    ev.add_argument(
        "--replay",
        action="store_true",
        help="also write each policy's episodes and their 3-D replay in the browser "
        "(replay-<policy>/replay.html beside the results; needs plotly)",
    )
    return parser


def _slug(spec: str) -> str:
    """A directory-name form of a policy: its path without suffix and without a leading
    ``runs``, parts joined by underscores."""
    parts = [p for p in Path(spec).with_suffix("").parts if p not in ("runs", "/", ".", "..")]
    text = "_".join(parts) or "policy"
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in text)


def evaluate(args: argparse.Namespace) -> int:
    from tetherfly import benchmark
    from tetherfly.rllib import MissingExtraError

    if args.suite not in benchmark.SUITES:
        raise UserError(
            f"--suite: unknown suite {args.suite!r}; allowed: {', '.join(benchmark.SUITES)}"
        )
    try:
        entries = benchmark.policy_entries(args.policy or ["reference"])
    except TetherflyError as err:
        raise UserError(f"--{err}") from err
    if args.vecnormalize is not None and (len(entries) != 1 or isinstance(entries[0][1], list)):
        raise UserError("--vecnormalize: give exactly one model with it")
    if args.vecnormalize is not None and not args.vecnormalize.is_file():
        raise UserError(f"--vecnormalize: no such file: {args.vecnormalize}")
    name = "+".join(_slug(p if isinstance(p, str) else label) for label, p in entries)[:80]
    name = name or "reference"
    out = (
        args.out
        if args.out is not None
        else Path("runs") / f"eval-{name}-{args.suite}" / "results.json"
    )
    _check_writable(out)
    if args.replay:
        _require_replay()
    kwargs: dict[str, Any] = {
        "algo": args.algo,
        "action_mode": args.action_mode,
        "vecnormalize": args.vecnormalize,
        "num_threads": args.threads,
        "progress": sys.stderr.isatty(),
    }
    reps = {} if args.reps is None else {"reps": args.reps}
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            comparison = benchmark.compare(
                entries,
                suite=args.suite,
                task=args.task,
                keep_logs=not args.no_figures or args.replay,
                **reps,
                **kwargs,
            )
    except MissingExtraError as err:
        raise UserError(str(err)) from err
    for w in caught:
        print(f"tetherfly evaluate: warning: {w.message}", file=sys.stderr)
    try:
        written = benchmark.write_results(comparison, out)
        md = out.with_suffix(".md")
        md.write_text(benchmark.format_comparison(comparison, markdown=True) + "\n")
        written.append(md)
        if not args.no_figures:
            policies = comparison["policies"]
            colors = benchmark.policy_colors(list(policies))
            logs = {label: res["logs"] for label, res in policies.items()}
            stem = out.with_name(out.stem)
            written.append(benchmark.plot_comparison(logs, f"{stem}_xy_z.png", colors=colors))
            written.append(
                benchmark.plot_profiles(comparison, f"{stem}_profiles.png", colors=colors, **reps)
            )
        if args.replay:
            from tetherfly import replay

            for label, res in comparison["policies"].items():
                title = f"{label} on the {args.suite} suite"
                folder = out.parent / f"replay-{_slug(label)}"
                written += replay.write_evaluation(res["logs"], folder, title=title)
    except OSError as err:
        raise UserError(f"--out: cannot write to {out}: {err.strerror or err}") from err
    proto = comparison["protocol"]
    print(
        f"tetherfly evaluate: suite {args.suite}, task {comparison['task']}, protocol "
        f"{proto['version']} (model {proto['model_version']}), commit "
        f"{comparison['provenance']['commit']['value'] or 'unknown'}"
    )
    for label, res in comparison["policies"].items():
        notes = sorted({n for run in res["runs"] for n in run["notes"]})
        extra = f"; {'; '.join(notes)}" if notes else ""
        print(
            f"  {label}: {len(res['runs'])} run(s), action mode {res['action_mode']}, "
            f"{res['wall_s']:.1f} s wall{extra}"
        )
    print()
    print(benchmark.format_comparison(comparison, markdown=args.markdown))
    print()
    print(f"Wrote {', '.join(str(p) for p in written)}")
    return 0


def _require_replay() -> None:
    """Raises :class:`UserError` naming ``--replay`` unless plotly is installed: checked
    before any work."""
    from tetherfly import replay

    try:
        replay.require_plotly()
    except replay.MissingExtraError as err:
        raise UserError(f"--replay: {err}") from err


def _check_writable(out: Path) -> None:
    """Raises :class:`UserError` naming ``--out`` unless ``out`` can be written (its directory
    created if needed): checked before any work."""
    existed = out.exists()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with open(out, "a"):
            pass
    except OSError as err:
        raise UserError(f"--out: cannot write to {out}: {err.strerror or err}") from err
    if not existed:
        out.unlink()


def _fmt(value: Any, unit: str = "", digits: int = 1, scale: float = 1.0) -> str:
    if value is None:
        return "-"
    return f"{float(value) * scale:.{digits}f}{(' ' + unit) if unit else ''}"


def summary_lines(traj: Any, m: dict[str, Any], wall_s: float) -> list[str]:
    """The human-readable report of a flight."""
    ev = traj.events
    cfg = traj.config
    safe_alt = cfg.get("controller", {}).get("high", {}).get("safe_altitude_m")
    lines = [
        f"tetherfly fly: plant {cfg.get('sim', {}).get('plant', '?')}, seed {traj.seed}, "
        f"{traj.t_s[-1]:.1f} s simulated in {wall_s:.2f} s wall",
        "",
        "Phases                                time",
    ]
    safe_name = f"safe altitude ({safe_alt:g} m)" if safe_alt is not None else "safe altitude"
    for label, key in (
        ("launch (slide starts)", "launch_s"),
        ("lift-off", "liftoff_s"),
        ("take-off detected (on board)", "takeoff_detected_s"),
        (safe_name, "safe_altitude_s"),
        ("figure-of-eight start (1st switch)", "figure_eight_s"),
    ):
        t = ev.get(key)
        lines.append(f"  {label:<36}{_fmt(t, 's', 2) if t is not None else 'not reached'}")
    for label, key in (
        ("crash", "crash_s"),
        ("stall", "stall_s"),
        ("tether at full length", "tether_limit_s"),
    ):
        if ev.get(key) is not None:
            lines.append(f"  {label:<36}{_fmt(ev[key], 's', 2)}   <-- ")

    crossings = m.get("crossings_per_cycle")
    cycles = m.get("cycles", 0)
    if crossings is None:
        shape = "no full cycle"
    else:
        kind = "figure-of-eight" if crossings >= 0.5 else "oval"
        shape = f"{kind}: {crossings:.2f} crossings/cycle, {cycles} cycles"
    within = m.get("aileron_within_10deg_share")
    # The paper estimates the tether force from the spring compression (k x_s / 2, Sec. II-C),
    # which cannot exceed 9.6 N; the simulated line tension is reported beside it.
    spring = (
        f"{m.get('spring_impulse_count', 0)} pulls, median "
        f"{_fmt(m.get('spring_impulse_peak_median_n'), 'N')},"
        f" {_fmt(m.get('spring_impulse_duration_median_s'), 's', 2)}"
    )
    line = (
        f"median {_fmt(m.get('impulse_peak_median_n'), 'N')}"
        f" (max {_fmt(m.get('impulse_peak_max_n'), 'N')}),"
        f" {_fmt(m.get('impulse_duration_median_s'), 's', 2)}"
    )
    climb = m.get("climb_rate_mean_m_s")
    climb_cv = m.get("climb_rate_cv")
    rows = [
        (
            "lift-off slide travel",
            "within 2 m of the rails",
            _fmt(m.get("liftoff_slide_travel_m"), "m", 2),
        ),
        (
            "climb rate (its variation)",
            "constant (Fig. 12a)",
            f"{_fmt(climb, 'm/s', 1)} ({_fmt(climb_cv, '%', 0, 100.0)})",
        ),
        ("longest stall", "none", _fmt(m.get("stall_longest_s"), "s", 2)),
        ("altitude error RMS", "3-4 m", _fmt(m.get("altitude_rms_error_m"), "m")),
        ("largest altitude drop", "< 10 m", _fmt(m.get("altitude_max_drop_m"), "m")),
        ("mean altitude error", "-", _fmt(m.get("altitude_mean_error_m"), "m")),
        (
            "settled turn bank (plateau)",
            "about 35 deg",
            f"{_fmt(m.get('turn_bank_plateau_deg'), 'deg', 0)} median, "
            f"{_fmt(m.get('turn_bank_plateau_max_deg'), 'deg', 0)} largest turn",
        ),
        (
            "pitch error straights / turns",
            "-",
            f"{_fmt(m.get('pitch_error_straight_deg'), 'deg', 1)} / "
            f"{_fmt(m.get('pitch_error_turn_deg'), 'deg', 1)}",
        ),
        (
            "aileron",
            "mostly within 10 deg, peaks ~15",
            f"{_fmt(within, '%', 0, 100.0)} within 10 deg, peak "
            f"{_fmt(m.get('aileron_peak_deg'), 'deg', 0)}",
        ),
        (
            "airspeed error, no tether pull",
            "about 0.5 m/s",
            _fmt(m.get("airspeed_error_free_median_m_s"), "m/s", 2),
        ),
        ("tether impulses (spring x k/2)", "3-8 N, 0.3-0.7 s", spring),
        (
            "pulls at the spring's end stop",
            "none (peaks below its 9.6 N)",
            _fmt(m.get("spring_end_stop_share"), "%", 0, 100.0),
        ),
        (
            "airspeed dip in pulls (p90)",
            "under 1 m/s",
            _fmt(m.get("pull_airspeed_dip_p90_m_s"), "m/s", 2),
        ),
        (
            "winch swings 0 <-> max",
            "none (settles, Fig. 5)",
            _fmt(m.get("winch_full_swings_per_min"), "/min", 1),
        ),
        ("line tension impulses (true)", "not measured", line),
        (
            "tension p99 / pull peak p90",
            "not measured",
            f"{_fmt(m.get('tension_settled_p99_n'), 'N')} / "
            f"{_fmt(m.get('pull_tension_peak_p90_n'), 'N')}",
        ),
        ("pattern", "a figure-of-eight", shape),
    ]
    window = m.get("window_start_s")
    lines += [
        "",
        f"Flight figures (settled pattern from {_fmt(window, 's') if window is not None else '-'})",
        f"  {'':<32}{'paper':<34}simulated",
    ]
    lines += [f"  {name:<32}{paper:<34}{sim}" for name, paper, sim in rows]
    lines.append(
        f"  {'peak tension / longest tether':<32}{'-':<34}"
        f"{_fmt(m.get('tension_peak_n'), 'N')} / {_fmt(m.get('tether_out_max_m'), 'm')}"
    )
    return lines


def fly(args: argparse.Namespace) -> int:
    from tetherfly.simulate import metrics, simulate

    landing = args.mission == "takeoff-fly-land"
    seconds = args.seconds if args.seconds is not None else (180.0 if landing else 120.0)
    stem = "fly-land" if landing else "fly"
    out = args.out if args.out is not None else Path("runs") / f"{stem}-{args.wind}-{args.seed}"
    _check_writable(out / "metrics.json")
    if args.replay:
        _require_replay()
    steps = 2 if args.no_figures else 3
    progress = tqdm(total=steps, desc="tetherfly fly", disable=not sys.stderr.isatty(), leave=False)
    with progress:
        progress.set_postfix_str("simulating")
        start = time.perf_counter()
        report = None
        if landing:
            from tetherfly.landing import simulate_cycle

            traj, report = simulate_cycle(
                duration_s=seconds,
                wind=args.wind,
                seed=args.seed,
                plant=args.plant,
                landing_order_after_s=args.land_after,
            )
        else:
            traj = simulate(duration_s=seconds, wind=args.wind, seed=args.seed, plant=args.plant)
        wall_s = time.perf_counter() - start
        m = metrics(traj)
        progress.update()
        try:
            progress.set_postfix_str("writing CSV")
            traj.to_csv(out / "trajectory.csv")
            with open(out / "metrics.json", "w") as f:
                record = {"events": traj.events, "metrics": m}
                if report is not None:
                    record["landing"] = report
                json.dump(record, f, indent=2)
            progress.update()
            written = ["trajectory.csv", "metrics.json"]
            if not args.no_figures:
                from tetherfly.plots import save_figures

                progress.set_postfix_str("drawing figures")
                written += [p.name for p in save_figures(traj, out).values()]
                if report is not None:
                    from tetherfly.landing import plot_approaches

                    fig = plot_approaches([(f"{args.wind} seed {args.seed}", traj, report)])
                    fig.savefig(out / APPROACH_FIGURE)
                    written.append(APPROACH_FIGURE)
                progress.update()
            if args.replay:
                from tetherfly import replay

                episode = replay.from_trajectory(traj, f"{args.wind} seed {args.seed}")
                title = f"tetherfly fly --wind {args.wind} --seed {args.seed} --plant {args.plant}"
                written.append(replay.write_html([episode], out / replay.REPLAY_FILE, title).name)
        except OSError as err:
            raise UserError(f"--out: cannot write to {out}: {err.strerror or err}") from err
    for line in summary_lines(traj, m, wall_s):
        print(line)
    if report is not None:
        from tetherfly.landing import landing_lines

        for line in landing_lines(report):
            print(line)
    print()
    print(f"Wrote {', '.join(written)} to {out}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args, rest = parser.parse_known_args(argv)
    if args.command == "bench":
        # The benchmark has its own options (tetherfly bench --help).
        from tetherfly.throughput import main as bench_main

        bench_main(rest)
        return 0
    if args.command == "replay":
        # The replay has its own options (tetherfly replay --help).
        from tetherfly import replay

        try:
            return replay.main(rest)
        except (TetherflyError, replay.MissingExtraError, OSError) as err:
            print(f"tetherfly replay: error: {err}", file=sys.stderr)
            return 2
    if rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.command is None:
        parser.print_help()
        return 2
    try:
        if args.command == "fly":
            return fly(args)
        if args.command == "evaluate":
            return evaluate(args)
    except (TetherflyError, UserError) as err:
        print(f"tetherfly {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    parser.error(f"unknown command {args.command!r}")
    return 2  # pragma: no cover - parser.error exits


if __name__ == "__main__":
    sys.exit(main())
