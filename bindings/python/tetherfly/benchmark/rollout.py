"""Running a suite: one native batch per scenario group, one episode per seed, each episode's
flight metrics from the core's episode log and its path for the figures (:func:`run_group`);
their statistics for one policy of one or several training runs (:func:`evaluate`) and for
several policies against the reference (:func:`compare`).

The core computes the metrics as the batch steps (``record_episodes=True``,
``take_episodes()``); the rollout reads only the time and the position of every sub-env, in one
``telemetry`` call per step, for the figures.
"""

from __future__ import annotations

import copy
import json
import sys
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from tetherfly import _core
from tetherfly._config import task_config, task_spec
from tetherfly._core import ParameterError
from tetherfly.benchmark.metrics import EpisodeLog, episode_row
from tetherfly.benchmark.policies import LoadedPolicy, check_actions, load_policy
from tetherfly.benchmark.provenance import provenance_record
from tetherfly.benchmark.stats import BOOTSTRAP_SEED, CONFIDENCE, DEFAULT_REPS, improvement_over
from tetherfly.benchmark.stats import summarize as summarize_episodes
from tetherfly.benchmark.suites import (
    METRICS_VERSION,
    PROTOCOL_SEMVER,
    SUITE_TASKS,
    TASKS,
    get_suite,
    model_version,
    protocol_version,
)
from tetherfly.policy import BatchPolicy


def run_config(task_id: str, options: dict[str, Any]) -> str:
    """The configuration a suite's episodes run with: the scenario's ``options`` plus
    ``observe_ground_station`` (for the tether length; a policy of fewer inputs sees the first
    ones)."""
    return task_config(task_id, {**copy.deepcopy(options), "observe_ground_station": True})


def run_group(
    task_id: str,
    options: dict[str, Any],
    seeds: Sequence[int],
    policy: BatchPolicy | None,
    num_threads: int | None = None,
    on_step: Callable[[], None] | None = None,
    label: str = "policy",
) -> list[EpisodeLog]:
    """One episode per seed of ``task_id`` with ``options`` (plus ``observe_ground_station``;
    a policy of fewer inputs sees the first ones) on one native batch (``policy`` None: the
    core's reference policy), until every episode has ended. Each log has the episode's row of
    metrics (the core's episode summary, :func:`~.metrics.episode_row`) and its path at each
    decision. Actions of another shape than the task's raise
    :class:`tetherfly.ParameterError` naming ``label``."""
    config_json = run_config(task_id, options)
    config = json.loads(config_json)
    spec = task_spec(config_json)
    n = len(seeds)
    core = _core.BatchEnv(config_json, n, 0, num_threads, "NextStep", None, True)
    core.reset(np.asarray(seeds, dtype=np.uint64))
    path = ["t_s", "position_xyz_m", "phase", "roll_rad", "tether_tension_n"]
    recorded: dict[str, list[np.ndarray]] = {name: [] for name in path}
    summaries: list[dict[str, Any] | None] = [None] * n
    alive = np.ones(n, dtype=bool)
    length = np.full(n, core.max_episode_steps + 1, dtype=int)
    state: Any = None
    start = np.ones(n, dtype=bool)

    def record() -> None:
        now = core.telemetry(path)
        for name in path:
            recorded[name].append(now[name])

    obs = core.obs.copy()
    record()
    for k in range(1, core.max_episode_steps + 1):
        if policy is None:
            actions, state = core.predict_reference(obs, state, start)
        else:
            actions, state = policy(obs, state, start)
            actions = check_actions(label, actions, n, spec)
        start = np.zeros(n, dtype=bool)
        core.step(np.ascontiguousarray(actions, dtype=np.float32))
        obs = core.obs.copy()
        record()
        for ep in core.take_episodes():
            i = ep["env_index"]
            if summaries[i] is None:  # what a sub-env does after its episode is discarded
                summaries[i] = ep
                length[i] = k + 1
                alive[i] = False
        if on_step is not None:
            on_step()
        if not alive.any():
            break
    t_s, pos = np.stack(recorded["t_s"]), np.stack(recorded["position_xyz_m"])
    phase, roll = np.stack(recorded["phase"]), np.stack(recorded["roll_rad"])
    tension = np.stack(recorded["tether_tension_n"])
    targets = np.asarray(spec.targets_xyz_m, dtype=float)
    logs = []
    for i, ep in enumerate(summaries):
        if ep is None:
            raise _core.SimulationError(f"sub-env {i}: its episode did not end at the time limit")
        m = int(length[i])
        logs.append(
            EpisodeLog(
                t_s=t_s[:m, i],
                position_m=pos[:m, i],
                phase=phase[:m, i],
                roll_rad=roll[:m, i],
                tension_n=tension[:m, i],
                terminated=bool(ep["terminated"]),
                termination=ep["termination"],
                z_ref_m=float(targets[:, 2].mean()),
                targets_xyz_m=targets,
                metrics=episode_row(ep),
                meta={"seed": int(seeds[i]), "wind": config["wind"]},
            )
        )
    return logs


def _task_id(task: str | None, suite: str | list[dict[str, Any]]) -> str:
    """The id of ``task`` (a name of ``TASKS`` or an id); None: the suite's own task
    (``SUITE_TASKS``), else ``figure-eight``."""
    if task is None:
        task = SUITE_TASKS.get(suite, "figure-eight") if isinstance(suite, str) else "figure-eight"
    task_id = TASKS.get(task, task)
    if task_id not in _core.TASK_IDS:
        raise ParameterError(f"task: unknown value {task!r}; allowed: {', '.join(TASKS)}")
    return task_id


def protocol_record() -> dict[str, Any]:
    """The protocol part of a results file (docs/benchmark.md "Version")."""
    return {
        "name": "tetherfly-benchmark",
        "version": protocol_version(),
        "semver": PROTOCOL_SEMVER,
        "metrics_version": METRICS_VERSION,
        "model_version": model_version(),
    }


def statistics_record(reps: int) -> dict[str, Any]:
    """How the intervals were computed (tetherfly.benchmark.stats)."""
    return {
        "library": "rliable",
        "aggregate": "IQM over successful episodes (training runs x episodes)",
        "interval": "stratified bootstrap by scenario, percentile",
        "success_interval": "Wilson score",
        "confidence": CONFIDENCE,
        "reps": reps,
        "bootstrap_seed": BOOTSTRAP_SEED,
    }


def _load_runs(
    policy: Any,
    task_id: str,
    options: dict[str, Any],
    seed: int,
    algo: str | None,
    vecnormalize: Any,
) -> list[LoadedPolicy]:
    runs = list(policy) if isinstance(policy, list) else [policy]
    if not runs:
        raise ParameterError("policy: an empty list of runs")
    if vecnormalize is not None and len(runs) > 1:
        raise ParameterError("vecnormalize: one statistics file cannot serve several runs")
    config_json = run_config(task_id, options)
    spec = task_spec(config_json)
    own = task_spec(task_config(task_id, copy.deepcopy(options))).obs_dim
    raw = None
    if any(not isinstance(p, str) or p not in ("reference", "random") for p in runs):
        raw = np.asarray(_core.TaskEnv(config_json, seed).reset(), dtype=float)
    return [
        load_policy(p, spec, own, algo=algo, vecnormalize=vecnormalize, seed=i, raw_obs=raw)
        for i, p in enumerate(runs)
    ]


def evaluate(
    policy: Any = "reference",
    suite: str | list[dict[str, Any]] = "paper",
    task: str | None = None,
    *,
    algo: str | None = None,
    action_mode: str | None = None,
    vecnormalize: Any = None,
    label: str | None = None,
    num_threads: int | None = None,
    progress: bool = False,
    keep_logs: bool = False,
    reps: int = DEFAULT_REPS,
) -> dict[str, Any]:
    """Runs ``suite`` (a name of ``SUITES`` or a list of scenarios) on ``task``
    (a name of ``TASKS`` or an env id; default: the suite's, ``SUITE_TASKS``, else
    ``"figure-eight"``) with ``policy``: one policy (any kind of
    :func:`tetherfly.benchmark.load_policy`) or a list of them, the training runs (seeds) of
    one algorithm. ``action_mode`` overrides the task's (default: the one the model's training
    recorded, else the task's); ``vecnormalize``: the observation statistics of an SB3 model.

    Returns the protocol, the provenance, the statistics per scenario and in total
    (:mod:`.stats`), every episode's metrics and, with ``keep_logs``, the ``EpisodeLog``
    objects under ``"logs"`` (not JSON)."""
    task_id = _task_id(task, suite)
    scenarios = get_suite(suite)
    groups = [g for sc in scenarios for g in sc["groups"]]
    if not groups:
        raise ParameterError("suite: no scenario group to run")
    first = {**groups[0]["options"], **({"action_mode": action_mode} if action_mode else {})}
    runs = _load_runs(policy, task_id, first, int(groups[0]["seeds"][0]), algo, vecnormalize)
    recorded = {r.action_mode for r in runs if r.action_mode is not None}
    if action_mode is None and len(recorded) > 1:
        raise ParameterError(f"action_mode: the runs were trained in {sorted(recorded)}; give one")
    mode = action_mode or (recorded.pop() if recorded else None)
    if action_mode is not None and recorded and recorded != {action_mode}:
        warnings.warn(
            f"action_mode: {action_mode!r} given, but the model was trained in {sorted(recorded)}",
            UserWarning,
            stacklevel=2,
        )
    for r in runs:
        for w in r.warnings:
            warnings.warn(w, UserWarning, stacklevel=2)
    overrides = {"action_mode": mode} if mode else {}
    label = label or runs[0].label
    steps = [task_spec(run_config(task_id, {**g["options"], **overrides})) for g in groups]
    bar = None
    if progress:
        from tqdm import tqdm

        total = len(runs) * sum(s.max_episode_steps for s in steps)
        bar = tqdm(total=total, desc=f"evaluate {label}", unit="step", file=sys.stderr)
    start_wall = time.perf_counter()
    episodes: list[dict[str, Any]] = []
    logs: dict[str, list[EpisodeLog]] = {}
    for k, run in enumerate(runs):
        for sc in scenarios:
            for g in sc["groups"]:
                opts = {**g["options"], **overrides}
                group_logs = run_group(
                    task_id,
                    opts,
                    g["seeds"],
                    run.act,
                    num_threads,
                    on_step=(lambda: bar.update(1)) if bar is not None else None,
                    label=run.label,
                )
                for lg in group_logs:
                    lg.meta["run"] = k
                    episodes.append(
                        {"scenario": sc["name"], "run": k, "seed": lg.meta["seed"], **lg.metrics}
                    )
                if k == 0:
                    logs.setdefault(sc["name"], []).extend(group_logs)
    if bar is not None:
        bar.close()
    wall_s = time.perf_counter() - start_wall
    rows, total = summarize_episodes(episodes, [sc["name"] for sc in scenarios], reps)
    results: dict[str, Any] = {
        "protocol": protocol_record(),
        "provenance": provenance_record(),
        "statistics": statistics_record(reps),
        "policy": label,
        "runs": [{"label": r.label, "notes": r.notes, "warnings": r.warnings} for r in runs],
        "suite": suite if isinstance(suite, str) else "custom",
        "task": task_id,
        "action_mode": json.loads(run_config(task_id, {**groups[0]["options"], **overrides}))[
            "action_mode"
        ],
        "wall_s": wall_s,
        "scenarios": rows,
        "total": total,
        "episodes": episodes,
    }
    if keep_logs:
        results["logs"] = logs
    return results


def compare(
    policies: Mapping[str, Any] | Sequence[Any],
    suite: str | list[dict[str, Any]] = "paper",
    task: str | None = None,
    *,
    reference: Any = "reference",
    keep_logs: bool = False,
    reps: int = DEFAULT_REPS,
    **kwargs: Any,
) -> dict[str, Any]:
    """:func:`evaluate` of the ``reference`` and of each of ``policies`` (label -> a policy or
    a list of runs) on ``suite``, with each policy's probability of improvement over the
    reference (:func:`tetherfly.benchmark.stats.improvement_over`). ``kwargs`` go to
    :func:`evaluate` (``algo``, ``action_mode``, ``vecnormalize`` apply to ``policies`` only).
    ``policies`` may also be a sequence of policies or of ``(label, policy)`` pairs, a None
    label (or none) meaning the one :func:`evaluate` gives."""
    common = {k: kwargs.pop(k) for k in ("num_threads", "progress") if k in kwargs}
    if isinstance(policies, Mapping):
        items = list(policies.items())
    else:
        items = [p if isinstance(p, tuple) and len(p) == 2 else (None, p) for p in policies]
    # The policies first: one that cannot load or does not fit fails before the reference runs.
    results: list[dict[str, Any]] = []
    for given, policy in items:
        res = evaluate(
            policy, suite, task, label=given, keep_logs=keep_logs, reps=reps, **common, **kwargs
        )
        results.append(res)
    ref = evaluate(reference, suite, task, keep_logs=keep_logs, reps=reps, **common)
    out: dict[str, dict[str, Any]] = {ref["policy"]: ref}
    improvement: dict[str, Any] = {}
    names = [sc["name"] for sc in get_suite(suite)]
    for res in results:
        label = res["policy"]
        if label in out:
            raise ParameterError(f"policy: the label {label!r} is used twice")
        out[label] = res
        improvement[label] = improvement_over(res["episodes"], ref["episodes"], names, reps)
    return {
        "protocol": ref["protocol"],
        "provenance": provenance_record(),
        "statistics": ref["statistics"],
        "suite": ref["suite"],
        "task": ref["task"],
        "reference": ref["policy"],
        "policies": out,
        "improvement": improvement,
    }
