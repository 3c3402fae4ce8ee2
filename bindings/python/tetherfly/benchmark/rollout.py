"""Running a suite: one native batch per scenario group, one episode per seed, the episodes
logged at each decision (:func:`run_group`); their metrics and statistics for one policy of one
or several training runs (:func:`evaluate`) and for several policies against the reference
(:func:`compare`).

The rollout reads the observation by the names the core gives (``observation_names``) and the
batch's state through ``render_state`` per sub-env and step; the latter, and the plant inputs
of :mod:`._plant_inputs`, give way to the core's batch-aggregated episode metrics once they
exist (issue 12, item 3).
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
from tetherfly.benchmark._plant_inputs import PlantInputs
from tetherfly.benchmark.metrics import EpisodeLog, episode_metrics
from tetherfly.benchmark.policies import LoadedPolicy, check_actions, load_policy
from tetherfly.benchmark.provenance import provenance_record
from tetherfly.benchmark.stats import BOOTSTRAP_SEED, CONFIDENCE, DEFAULT_REPS, improvement_over
from tetherfly.benchmark.stats import summarize as summarize_episodes
from tetherfly.benchmark.suites import (
    METRICS_VERSION,
    PROTOCOL_SEMVER,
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
    """One episode per seed of ``task_id`` with ``options`` (plus ``observe_ground_station``,
    for the tether length; a policy of fewer inputs sees the first ones) on one native batch
    (``policy`` None: the core's reference policy). Actions of another shape than the task's
    raise :class:`tetherfly.ParameterError` naming ``label``."""
    config_json = run_config(task_id, options)
    config = json.loads(config_json)
    spec = task_spec(config_json)
    n = len(seeds)
    core = _core.BatchEnv(config_json, n, 0, num_threads, "NextStep", None)
    core.reset(np.asarray(seeds, dtype=np.uint64))
    inputs = PlantInputs(config, spec)
    airspeed = spec.observation_index("airspeed")
    tether_length = spec.observation_index("tether_length")
    active_zone = spec.observation_index("active_zone")
    t_max = core.max_episode_steps + 1
    cols: dict[str, list[np.ndarray]] = {
        k: []
        for k in ("t", "pos", "roll", "va", "ail", "thr", "ten", "slack", "len", "zone", "phase")
    }
    alive = np.ones(n, dtype=bool)
    length = np.full(n, t_max, dtype=int)
    terminated = np.zeros(n, dtype=bool)
    causes: list[str | None] = [None] * n
    state: Any = None
    start = np.ones(n, dtype=bool)

    def record(obs: np.ndarray) -> None:
        rs = [core.render_state(i) for i in range(n)]
        cols["t"].append(np.asarray([r["t_s"] for r in rs]))
        cols["pos"].append(np.stack([r["position_xyz_m"] for r in rs]))
        cols["roll"].append(np.asarray([r["roll_rad"] for r in rs]))
        cols["va"].append(obs[:, airspeed].astype(float))
        cols["ten"].append(np.asarray([r["tether_tension_n"] for r in rs]))
        cols["slack"].append(np.asarray([r["tether_slack_m"] for r in rs]))
        cols["len"].append(obs[:, tether_length].astype(float))
        # The observation's zone and the batch's phase (the phase is not set by a reset).
        cols["zone"].append(np.sign(obs[:, active_zone]).astype(np.int8))
        cols["phase"].append(core.phase.copy() if cols["phase"] else np.full(n, phase0, np.uint8))

    phase0 = _core.PHASE_NAMES.index(spec.reset_phase)
    obs = core.obs.copy()
    record(obs)
    for k in range(1, t_max):
        if policy is None:
            actions, state = core.predict_reference(obs, state, start)
        else:
            actions, state = policy(obs, state, start)
            actions = check_actions(label, actions, n, spec)
        actions = np.ascontiguousarray(np.clip(actions, -1.0, 1.0), dtype=np.float32)
        ail, thr = inputs(obs, actions)
        cols["ail"].append(ail)
        cols["thr"].append(thr)
        start = np.zeros(n, dtype=bool)
        core.step(actions)
        obs = core.obs.copy()
        record(obs)
        done = alive & (core.terminated | core.truncated)
        for e in np.flatnonzero(done).tolist():
            length[e] = k + 1
            terminated[e] = bool(core.terminated[e])
            code = int(core.termination[e])
            causes[e] = _core.TERMINATION_CAUSES[code] if code >= 0 else None
        alive &= ~done
        if on_step is not None:
            on_step()
        if not alive.any():
            break
    cols["ail"].append(cols["ail"][-1])
    cols["thr"].append(cols["thr"][-1])
    arr = {k: np.stack(v, axis=0) for k, v in cols.items()}
    high = config["mission"]["controller"]["high"]
    targets = np.asarray([high["target_1_xyz_m"], high["target_2_xyz_m"]], dtype=float)
    z_ref = float(targets[:, 2].mean())
    logs = []
    for i in range(n):
        m = int(length[i])
        logs.append(
            EpisodeLog(
                t_s=arr["t"][:m, i],
                position_m=arr["pos"][:m, i],
                roll_rad=arr["roll"][:m, i],
                airspeed_m_s=arr["va"][:m, i],
                aileron_rad=arr["ail"][:m, i],
                thrust_n=arr["thr"][:m, i],
                tension_n=arr["ten"][:m, i],
                slack_m=arr["slack"][:m, i],
                tether_length_m=arr["len"][:m, i],
                active_zone=arr["zone"][:m, i],
                phase=arr["phase"][:m, i],
                terminated=bool(terminated[i]),
                termination=causes[i],
                z_ref_m=z_ref,
                targets_xyz_m=targets,
                meta={"seed": int(seeds[i]), "wind": config["wind"]},
            )
        )
    return logs


def _task_id(task: str) -> str:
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
    task: str = "figure-eight",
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
    (``"figure-eight"``, ``"takeoff"`` or an env id) with ``policy``: one policy (any kind of
    :func:`tetherfly.benchmark.load_policy`) or a list of them, the training runs (seeds) of
    one algorithm. ``action_mode`` overrides the task's (default: the one the model's training
    recorded, else the task's); ``vecnormalize``: the observation statistics of an SB3 model.

    Returns the protocol, the provenance, the statistics per scenario and in total
    (:mod:`.stats`), every episode's metrics and, with ``keep_logs``, the ``EpisodeLog``
    objects under ``"logs"`` (not JSON)."""
    task_id = _task_id(task)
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
                dt = task_spec(run_config(task_id, opts)).decision_period_s
                for lg in group_logs:
                    lg.meta["run"] = k
                    m = episode_metrics(lg, dt)
                    episodes.append(
                        {"scenario": sc["name"], "run": k, "seed": lg.meta["seed"], **m}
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
    task: str = "figure-eight",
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
