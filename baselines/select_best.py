"""Choose an algorithm's default model among its training seeds, on a selection suite of
training-range seeds (never the benchmark's held-out ones), and export it:

    python baselines/select_best.py 'baselines/models/runs/ppo-*/final_model.zip' \
        --export baselines/models/ppo_figure_eight

The selection suite is every scenario of the ``paper`` and ``hard`` suites (their winds,
sensors, tether and aircraft), ``SELECTION_EPISODES`` episodes each, on seeds from
``SELECTION_SEED_START`` (checked below the held-out range by
``tetherfly.benchmark.check_training_seeds``; the zoo's training and evaluation envs use seeds
below 20 000). A model's rank: its success over the suite, ties broken by the IQM of the
altitude RMS error over its successful episodes (lower is better). ``--export PREFIX`` copies
the best run's ``final_model.zip``, ``final_model_vecnormalize.pkl`` and ``train.json`` to
``PREFIX.zip``, ``PREFIX_vecnormalize.pkl`` and ``PREFIX_train.json`` and writes every run's
figures to ``PREFIX_selection.json``.
"""

from __future__ import annotations

import argparse
import copy
import glob
import json
import shutil
import sys
from pathlib import Path
from typing import Any

from tetherfly import benchmark as bm

#: First seed of the selection suite: training range, far from the zoo's (below 20 000).
SELECTION_SEED_START = 1_000_000
#: Episodes per scenario of the selection suite.
SELECTION_EPISODES = 6


def selection_suite() -> list[dict[str, Any]]:
    """The ``paper`` and ``hard`` scenarios with their groups' options, on training-range seeds
    (each group keeps its share of the scenario's episodes, at least one)."""
    scenarios = copy.deepcopy(bm.get_suite("paper") + bm.get_suite("hard"))
    seed = SELECTION_SEED_START
    for sc in scenarios:
        per_group = max(1, SELECTION_EPISODES // len(sc["groups"]))
        for g in sc["groups"]:
            g["seeds"] = list(range(seed, seed + per_group))
            seed += per_group
    bm.check_training_seeds(SELECTION_SEED_START, seed - SELECTION_SEED_START, "selection seeds")
    return scenarios


def score(model: str, suite: list[dict[str, Any]]) -> dict[str, Any]:
    """A model's figures on ``suite``: success and the IQMs the README table shows."""
    total = bm.evaluate(model, suite=suite)["total"]
    metrics = total["metrics"]
    return {
        "model": model,
        "episodes": total["episodes"],
        "successes": total["successes"],
        "success_rate": total["success_rate"],
        "terminations": total["terminations"],
        **{key: metrics[key]["iqm"] for key in bm.README_METRICS},
    }


def _repository_path(path: str) -> str:
    """``path`` relative to the repository where it lies inside it, else absolute."""
    resolved = Path(path).resolve()
    root = Path(__file__).resolve().parents[1]
    return str(resolved.relative_to(root)) if resolved.is_relative_to(root) else str(resolved)


def rank_key(row: dict[str, Any]) -> tuple[float, float]:
    rms = row["altitude_rms_error_m"]
    return (-row["success_rate"], rms if rms is not None else float("inf"))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("models", nargs="+", help="model zips or quoted globs (one algorithm's runs)")
    p.add_argument("--export", type=Path, default=None, help="path prefix of the default model")
    args = p.parse_args(argv)
    models = sorted({m for spec in args.models for m in glob.glob(spec)})
    if not models:
        raise SystemExit(f"select_best.py: no model matches {args.models}")
    suite = selection_suite()
    rows = []
    for model in models:
        row = score(model, suite)
        rows.append(row)
        print(
            f"{model}: {row['successes']}/{row['episodes']} succeeded "
            f"({row['terminations']}); altitude RMS IQM {row['altitude_rms_error_m']}",
            flush=True,
        )
    best = min(rows, key=rank_key)
    print(f"best: {best['model']}")
    if args.export is not None:
        run = Path(best["model"]).parent
        prefix = args.export
        shutil.copyfile(run / "final_model.zip", f"{prefix}.zip")
        shutil.copyfile(run / "final_model_vecnormalize.pkl", f"{prefix}_vecnormalize.pkl")
        shutil.copyfile(run / "train.json", f"{prefix}_train.json")
        record = {
            "rule": "success over the selection suite, then the altitude RMS IQM (lower)",
            "suite": {
                "scenarios": [sc["name"] for sc in suite],
                "seed_start": SELECTION_SEED_START,
                "episodes_per_scenario": SELECTION_EPISODES,
            },
            "protocol": bm.protocol_version(),
            "best": _repository_path(best["model"]),
            "runs": [{**row, "model": _repository_path(row["model"])} for row in rows],
        }
        Path(f"{prefix}_selection.json").write_text(json.dumps(record, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
