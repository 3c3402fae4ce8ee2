"""Learning curves of baselines/train.py runs: the zoo's evaluations (``EvalCallback``) against
env steps and against wall-clock time, every training seed as a thin line and the IQM across
seeds as a thick one, one colour per algorithm:

    python baselines/learning_curves.py 'baselines/models/runs/*' \
        --out docs/figures/learning_curves.png
    python baselines/learning_curves.py --ship runs/ppo-1 [--models] --to baselines/models/runs

A run directory holds ``evaluations.npz`` and ``train.json``. ``--ship`` makes one from a
train.py output directory (``OUT`` of ``train.py --out OUT``): it copies the zoo's
``evaluations.npz`` (``timesteps``, ``results``, ``ep_lengths``: one row per evaluation, one
column per episode) with one array added, ``wall_s``, the wall-clock seconds of each evaluation
since the learner started (the tensorboard event times of ``eval/mean_reward``, from the event
file's first event; the zoo's imports and env creation before it, a few seconds, are not
counted), and ``train.json`` (command, seed, steps, wall time, hyperparameters, versions) into
``TO/<algo>-<seed>/``: a few KB per run, from which the figure regenerates; with ``--models``
also the model (``final_model.zip`` and ``final_model_vecnormalize.pkl``, train.py's export,
which ``tetherfly evaluate`` loads as a pair).

An evaluation episode succeeded when it reached the task's time limit (``ep_lengths`` equal to
the task's ``max_episode_steps``; the benchmark's success rule, docs/benchmark.md "Metrics").
The IQM across seeds is rliable's ``aggregate_iqm`` of the seeds' mean evaluation return (or
success rate) at each evaluation; against wall-clock time each seed is interpolated linearly
onto a common grid from the latest of the seeds' first evaluations to the earliest of their
last ones, so that every seed counts at every point.
"""

from __future__ import annotations

import argparse
import glob
import json
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np

#: Points of the common wall-clock grid of the IQM.
TIME_GRID_POINTS = 200
_COLORS = {"ppo": "tab:blue", "sac": "tab:orange"}


def eval_wall_times(tb_dir: Path, n_evals: int) -> np.ndarray:
    """Seconds since the learner's first tensorboard event at each of the run's ``n_evals``
    evaluations (the wall times of ``eval/mean_reward``)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    files = sorted(tb_dir.rglob("events.out.tfevents.*"))
    if len(files) != 1:
        raise SystemExit(f"learning_curves.py: expected one event file under {tb_dir}, got {files}")
    events = EventAccumulator(str(files[0]), size_guidance={"scalars": 0})
    events.Reload()
    evals = events.Scalars("eval/mean_reward")
    if len(evals) != n_evals:
        raise SystemExit(
            f"learning_curves.py: {files[0]} has {len(evals)} evaluations, "
            f"evaluations.npz {n_evals}"
        )
    return np.array([e.wall_time for e in evals]) - events.FirstEventTimestamp()


#: train.py's export of a model (the zoo's final model and its observation statistics).
MODEL_FILES = ("final_model.zip", "final_model_vecnormalize.pkl")


def ship(train_out: Path, to: Path, models: bool = False) -> Path:
    """``TO/<algo>-<seed>/`` with the curve data of the train.py output ``train_out`` (and,
    with ``models``, its exported model)."""
    record = json.loads((train_out / "train.json").read_text())
    zoo_run = Path(record["zoo_run"])
    with np.load(zoo_run / "evaluations.npz") as npz:
        arrays = {k: npz[k] for k in ("timesteps", "results", "ep_lengths")}
    arrays["wall_s"] = eval_wall_times(train_out / "tb", len(arrays["timesteps"]))
    dest = to / f"{record['algo']}-{record['seed']}"
    dest.mkdir(parents=True, exist_ok=True)
    np.savez(dest / "evaluations.npz", **arrays)
    for name in ("train.json", *(MODEL_FILES if models else ())):
        shutil.copyfile(train_out / name, dest / name)
    return dest


def max_episode_steps(record: dict[str, Any]) -> int:
    """The time limit (steps) of the task the run was trained on."""
    from tetherfly._config import task_config, task_spec

    options = dict(record["hyperparams"].get("env_kwargs", {}))
    return int(task_spec(task_config(record["env"], options)).max_episode_steps)


def load_run(path: Path) -> dict[str, Any]:
    """One shipped run: its record and per evaluation the steps, wall time, mean return and
    success rate."""
    record = json.loads((path / "train.json").read_text())
    with np.load(path / "evaluations.npz") as npz:
        limit = max_episode_steps(record)
        return {
            "algo": record["algo"],
            "env": record["env"],
            "seed": record["seed"],
            "wall_s_total": record["wall_s"],
            "steps": npz["timesteps"].astype(float),
            "wall_s": npz["wall_s"].astype(float),
            "return": npz["results"].mean(axis=1),
            "success": (npz["ep_lengths"] >= limit).mean(axis=1),
        }


def iqm_curves(runs: list[dict[str, Any]], key: str) -> dict[str, np.ndarray]:
    """The IQM across ``runs`` of ``key`` against steps and against wall-clock time."""
    from rliable import metrics

    n = min(len(r["steps"]) for r in runs)
    by_step = np.stack([r[key][:n] for r in runs])
    start = max(r["wall_s"][0] for r in runs)
    grid = np.linspace(start, min(r["wall_s"][-1] for r in runs), TIME_GRID_POINTS)
    by_time = np.stack([np.interp(grid, r["wall_s"], r[key]) for r in runs])
    return {
        "steps": runs[0]["steps"][:n],
        "by_step": np.array([metrics.aggregate_iqm(by_step[:, i]) for i in range(n)]),
        "time": grid,
        "by_time": np.array([metrics.aggregate_iqm(by_time[:, i]) for i in range(len(grid))]),
    }


def plot(runs: list[dict[str, Any]], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharey="row", constrained_layout=True)
    algos = sorted({r["algo"] for r in runs})
    for algo in algos:
        group = [r for r in runs if r["algo"] == algo]
        color = _COLORS.get(algo)
        for row, key in enumerate(("return", "success")):
            iqm = iqm_curves(group, key)
            for r in group:
                axes[row, 0].plot(r["steps"] / 1e6, r[key], color=color, lw=0.6, alpha=0.5)
                axes[row, 1].plot(r["wall_s"] / 60.0, r[key], color=color, lw=0.6, alpha=0.5)
            label = f"{algo.upper()}: IQM of {len(group)} seeds"
            axes[row, 0].plot(iqm["steps"] / 1e6, iqm["by_step"], color=color, lw=2.5, label=label)
            axes[row, 1].plot(iqm["time"] / 60.0, iqm["by_time"], color=color, lw=2.5, label=label)
    axes[0, 0].set_ylabel("mean evaluation return")
    axes[1, 0].set_ylabel("evaluation success rate (1)")
    for ax in axes[1]:
        ax.set_ylim(-0.05, 1.05)
    for ax in axes[:, 0]:
        ax.set_xlabel("env steps (millions)")
    for ax in axes[:, 1]:
        ax.set_xlabel("wall-clock time since the learner's start (min)")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="lower right")
    envs = ", ".join(sorted({r["env"] for r in runs}))
    fig.suptitle(
        f"Learning curves on {envs} (the zoo's EvalCallback; thin: one training seed, "
        "thick: IQM across seeds)"
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="*", help="run directories or quoted globs of them")
    p.add_argument("--out", type=Path, default=Path("docs/figures/learning_curves.png"))
    p.add_argument("--ship", nargs="+", type=Path, help="train.py output directories to ship")
    p.add_argument("--to", type=Path, default=Path(__file__).resolve().parent / "models" / "runs")
    p.add_argument("--models", action="store_true", help="with --ship: the models too")
    args = p.parse_args(argv)
    if args.ship:
        for out in args.ship:
            print(f"shipped {out} -> {ship(out, args.to, args.models)}")
        if not args.runs:
            return 0
    paths = sorted({Path(m) for spec in args.runs for m in glob.glob(spec)})
    if not paths:
        raise SystemExit(f"learning_curves.py: no run directory matches {args.runs}")
    runs = [load_run(path) for path in paths]
    for r in runs:
        print(
            f"{r['algo']}-{r['seed']}: {len(r['steps'])} evaluations, last at "
            f"{r['steps'][-1]:.0f} steps / {r['wall_s'][-1]:.0f} s: return {r['return'][-1]:.1f}, "
            f"success {r['success'][-1]:.2f}; best return {r['return'].max():.1f}"
        )
    print(f"wrote {plot(runs, args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
