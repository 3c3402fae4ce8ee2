"""Compare trained models with the reference policy on the benchmark suites; regenerates the
README's benchmark table from the shipped files:

    python baselines/compare.py --random --write-docs # the shipped seeds: README, benchmark.md
    python baselines/compare.py                       # the shipped seeds, both suites
    python baselines/compare.py MODEL [MODEL...] ['runs/ppo-*/final_model.zip'] \
        [--suite paper --suite hard] [--task figure-eight] [--random] [--out runs/compare]

Each argument is a policy as ``tetherfly evaluate --policy`` takes it (a quoted glob is the
training runs of one algorithm). Without policies, each shipped algorithm's training seeds
(``baselines/models/runs/<algo>-*/final_model.zip``, PPO and SAC) are one policy, its
statistics over training seeds x episodes. Runs ``tetherfly.benchmark.compare`` per suite and writes
``OUT/comparison.md`` (the README table, then each suite's full tables),
``OUT/<suite>.json``/``.csv`` and the figures ``OUT/<suite>_xy_z.png`` and
``OUT/<suite>_profiles.png``.
"""

from __future__ import annotations

import argparse
import glob
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tetherfly import benchmark as bm

MODELS = Path(__file__).resolve().parent / "models"
#: The algorithms whose shipped training seeds (baselines/models/README.md) are the table's
#: learned rows, one policy per algorithm: ``runs/<algo>-<seed>/final_model.zip``.
SHIPPED_ALGOS = ("ppo", "sac")
ROOT = Path(__file__).resolve().parents[1]
#: The files whose table between these markers is the shipped comparison (the slow test
#: ``tests/test_benchmark.py::test_the_readme_table_...`` checks both).
TABLE_FILES = (ROOT / "README.md", ROOT / "docs" / "benchmark.md")
TABLE_BEGIN, TABLE_END = "<!-- benchmark-table:begin -->\n", "<!-- benchmark-table:end -->"


def documented_table(path: Path) -> str:
    """The table between the markers of ``path``."""
    return path.read_text().split(TABLE_BEGIN)[1].split(TABLE_END)[0]


def write_table(path: Path, table: str) -> None:
    """Replaces the table between the markers of ``path``."""
    head, rest = path.read_text().split(TABLE_BEGIN)
    tail = rest.split(TABLE_END, 1)[1]
    path.write_text(head + TABLE_BEGIN + table + TABLE_END + tail)


def shipped_policies() -> list[tuple[str, list[str]]]:
    """``(label, runs)`` of each algorithm's shipped seeds, for :func:`run`."""
    policies = []
    for algo in SHIPPED_ALGOS:
        pattern = str(MODELS / "runs" / f"{algo}-*" / "final_model.zip")
        runs = sorted(glob.glob(pattern))
        if not runs:
            raise SystemExit(f"compare.py: no shipped model matches {pattern}")
        policies.append((f"{algo} ({len(runs)} seeds)", runs))
    return policies


def run(
    policies: Sequence[str | tuple[str, Any]],
    suites: list[str],
    task: str = "figure-eight",
    reps: int = bm.DEFAULT_REPS,
    algo: str | None = None,
    figures_dir: Path | None = None,
) -> dict[str, dict]:
    """The comparison of each suite (``tetherfly.benchmark.compare``), keyed by suite; with
    ``figures_dir``, its JSON, CSV and figures are written there. ``policies``: specs as the
    command line takes them, or ``(label, policy)`` pairs (e.g. :func:`shipped_policies`)."""
    # One policy_entries call for every spec, so that it can tell apart two of one file name;
    # "reference" always runs (policy_entries leaves it out).
    policies = [p for p in policies if p != "reference"]
    named = iter(bm.policy_entries([p for p in policies if isinstance(p, str)]))
    entries = [p if isinstance(p, tuple) else next(named) for p in policies]
    out: dict[str, dict] = {}
    for suite in suites:
        comparison = bm.compare(
            entries, suite, task, algo=algo, reps=reps, keep_logs=figures_dir is not None
        )
        out[suite] = comparison
        if figures_dir is not None:
            bm.write_results(comparison, figures_dir / f"{suite}.json")
            colors = bm.policy_colors(list(comparison["policies"]))
            logs = {label: res["logs"] for label, res in comparison["policies"].items()}
            bm.plot_comparison(logs, figures_dir / f"{suite}_xy_z.png", colors=colors)
            bm.plot_profiles(comparison, figures_dir / f"{suite}_profiles.png", colors=colors)
        for label, res in comparison["policies"].items():
            print(f"{suite}: {label}: {bm.report.format_success(res['total'])}", file=sys.stderr)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "policies", nargs="*", default=None, help="policies (default: the shipped seeds)"
    )
    p.add_argument("--algo", choices=("ppo", "sac", "td3", "a2c", "rllib"), default=None)
    p.add_argument("--suite", action="append", default=None, help="repeatable (default: both)")
    p.add_argument("--task", default="figure-eight", choices=tuple(bm.TASKS))
    p.add_argument("--random", action="store_true", help="add a uniform random policy")
    p.add_argument("--reps", type=int, default=bm.DEFAULT_REPS, help="bootstrap replications")
    p.add_argument("--out", type=Path, default=Path("runs/compare"))
    p.add_argument(
        "--write-docs",
        action="store_true",
        help="write the table into README.md and docs/benchmark.md (the shipped comparison)",
    )
    args = p.parse_args(argv)
    policies: list[str | tuple[str, Any]] = list(args.policies) or [*shipped_policies()]
    if args.random:
        policies.append("random")
    args.out.mkdir(parents=True, exist_ok=True)
    comparisons = run(
        policies, args.suite or list(bm.README_SUITES), args.task, args.reps, args.algo, args.out
    )
    table = bm.report.readme_table(comparisons)
    if args.write_docs:
        for path in TABLE_FILES:
            write_table(path, table)
    parts = ["# Benchmark comparison", "", table]
    for suite, comparison in comparisons.items():
        parts += [f"## Suite `{suite}`", "", bm.format_comparison(comparison, markdown=True), ""]
    text = "\n".join(parts)
    (args.out / "comparison.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
