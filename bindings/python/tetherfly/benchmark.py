"""The tetherfly benchmark protocol: fixed scenario suites, reward-free metrics, ``evaluate``.

A *suite* is a list of named scenarios; a scenario is one or more groups of (task options, fixed
seeds), one episode per seed. The protocol's version is a semantic version plus a content hash of
the suite definitions and of the metric definitions' version, so that any change to a suite
changes the version string (``protocol_version()``). The definitions and the formulas are in
``docs/benchmark.md``.

The metric functions (``success``, ``cycles_per_minute``, ``altitude_errors``, ...) are pure numpy
functions on arrays, so they can be checked on hand-made trajectories; ``episode_metrics`` applies
all of them to one logged episode (an :class:`EpisodeLog`).

>>> from tetherfly.benchmark import evaluate
>>> results = evaluate("reference", suite="paper")  # doctest: +SKIP
>>> results["total"]["success_rate"]  # doctest: +SKIP
1.0
"""

from __future__ import annotations

import copy
import csv
import hashlib
import json
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tetherfly import _core
from tetherfly._core import ParameterError
from tetherfly.envs import FIGURE_EIGHT_ID, TAKEOFF_FIGURE_EIGHT_ID
from tetherfly.vector import task_config_json

#: Semantic version of the protocol: bump the major version when a suite or a metric changes
#: meaning, the minor one when one is added. The content hash in ``protocol_version()`` changes
#: with any edit of the suite definitions whatever this says.
PROTOCOL_SEMVER = "1.0.0"
#: Version of the metric definitions (docs/benchmark.md); part of the hashed content.
METRICS_VERSION = 1

TASKS = {"figure-eight": FIGURE_EIGHT_ID, "takeoff": TAKEOFF_FIGURE_EIGHT_ID}
#: Phase code of the figure-of-eight (after the transition's first target switch).
PHASE_FIGURE_EIGHT = _core.PHASE_NAMES.index("figure_eight")

# -- scenario suites ---------------------------------------------------------------------------


def _wind(
    speed_m_s: float,
    from_rad: float,
    *,
    turbulence: bool = True,
    intensity: float = 0.1,
    gusts_per_min: float = 0.0,
    gust_m_s: tuple[float, float] = (3.0, 4.0),
) -> dict[str, Any]:
    """An explicit ``WindParams`` object (docs/tasks.md "Options"; env-core/src/wind.rs)."""
    return {
        "mean_speed_m_s": speed_m_s,
        "reference_height_m": 6.0,
        "direction_from_rad": from_rad,
        "roughness_length_m": 0.03,
        "turbulence": {"enabled": turbulence, "intensity_factor": intensity},
        "gusts": {
            "rate_per_min": gusts_per_min,
            "amplitude_min_m_s": gust_m_s[0],
            "amplitude_max_m_s": gust_m_s[1],
            "duration_min_s": 2.0,
            "duration_max_s": 4.0,
            "reference_height_m": 50.0,
        },
    }


#: The heavier 2 mm tether (model-parameters.md 7.2; ``TetherParams::two_mm`` in the core).
TETHER_2MM = {
    "diameter_m": 0.002,
    "axial_stiffness_n": 155000.0,
    "unit_damping_n_s": 118.0,
    "linear_density_kg_m": 0.00305,
}


def _aircraft(mass_kg: float, cm0: float, cl_da: float) -> dict[str, Any]:
    """An override of ``params`` varying the aircraft within docs/model.md's ranges (mass within
    +-10 % of Table I's 1.2 kg, Cm0 in [0.045, 0.06] (calibration), Cl_da in [0.165, 0.25]
    (model-parameters.md 2.2)) on the 2 mm tether."""
    return {
        "sim": {
            "aircraft": {
                "airframe": {"mass_kg": mass_kg},
                "aero": {"cm0": cm0, "cl_da": cl_da},
            },
            "tether": dict(TETHER_2MM),
        }
    }


def _seeds(start: int, n: int = 14) -> list[int]:
    return list(range(start, start + n))


HALF_PI = math.pi / 2
#: Scenario suites: name -> list of scenarios {"name", "groups": [{"options", "seeds"}]}.
SUITES: dict[str, list[dict[str, Any]]] = {
    # The paper's test conditions (Sec. IV), 14 episodes each like its 14 flights.
    "paper": [
        {"name": "calm", "groups": [{"options": {"wind": "calm"}, "seeds": _seeds(1000)}]},
        {
            "name": "front",
            "groups": [
                {"options": {"wind": _wind(4.0, 0.0)}, "seeds": _seeds(2000, 7)},
                {"options": {"wind": _wind(5.0, 0.0)}, "seeds": _seeds(2007, 7)},
            ],
        },
        {
            "name": "side",
            "groups": [
                {"options": {"wind": _wind(3.0, HALF_PI)}, "seeds": _seeds(3000, 7)},
                {"options": {"wind": _wind(4.0, -HALF_PI)}, "seeds": _seeds(3007, 7)},
            ],
        },
        {
            "name": "gusty",
            "groups": [
                {
                    "options": {"wind": _wind(2.5, math.pi / 4, gusts_per_min=2.0)},
                    "seeds": _seeds(4000),
                }
            ],
        },
    ],
    # Stronger mean wind and turbulence, the prototype's sensor noise, varied aircraft, 2 mm line.
    "hard": [
        {
            "name": "front-strong",
            "groups": [
                {
                    "options": {
                        "wind": _wind(6.0, 0.0, intensity=0.2),
                        "sensors": "prototype",
                        "params": _aircraft(1.32, 0.06, 0.24),
                    },
                    "seeds": _seeds(5000, 7),
                },
                {
                    "options": {
                        "wind": _wind(6.0, 0.0, intensity=0.2),
                        "sensors": "prototype",
                        "params": _aircraft(1.08, 0.045, 0.165),
                    },
                    "seeds": _seeds(5007, 7),
                },
            ],
        },
        {
            "name": "side-strong",
            "groups": [
                {
                    "options": {
                        "wind": _wind(5.0, HALF_PI, intensity=0.2),
                        "sensors": "prototype",
                        "params": _aircraft(1.2, 0.05, 0.2),
                    },
                    "seeds": _seeds(6000, 7),
                },
                {
                    "options": {
                        "wind": _wind(5.0, -HALF_PI, intensity=0.2),
                        "sensors": "prototype",
                        "params": _aircraft(1.32, 0.045, 0.25),
                    },
                    "seeds": _seeds(6007, 7),
                },
            ],
        },
        {
            "name": "gusty-strong",
            "groups": [
                {
                    "options": {
                        "wind": _wind(
                            4.0, math.pi / 4, intensity=0.2, gusts_per_min=4.0, gust_m_s=(4.0, 6.0)
                        ),
                        "sensors": "prototype",
                        "params": _aircraft(1.08, 0.055, 0.2),
                    },
                    "seeds": _seeds(7000),
                }
            ],
        },
    ],
}


def protocol_version(suites: dict[str, list[dict[str, Any]]] | None = None) -> str:
    """``"<semver>+<hash>"``: the semantic version and the first 12 hex digits of the SHA-256 of
    the canonical JSON of the suites and the metrics version (any edit of a suite changes it)."""
    content = {"suites": SUITES if suites is None else suites, "metrics": METRICS_VERSION}
    text = json.dumps(content, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return f"{PROTOCOL_SEMVER}+{hashlib.sha256(text.encode()).hexdigest()[:12]}"


def get_suite(suite: str | list[dict[str, Any]]) -> list[dict[str, Any]]:
    """A suite by name (a key of ``SUITES``) or a list of scenarios as given."""
    if isinstance(suite, str):
        if suite not in SUITES:
            raise ParameterError(f"suite: unknown value {suite!r}; allowed: {', '.join(SUITES)}")
        return SUITES[suite]
    return list(suite)


# -- metrics: pure functions on arrays ---------------------------------------------------------


def success(terminated: bool) -> bool:
    """An episode succeeds when it reaches the time limit without termination."""
    return not bool(terminated)


def zone_switches(active_zone: np.ndarray) -> np.ndarray:
    """Indices k where the active zone changes (``zone[k] != zone[k - 1]``)."""
    z = np.asarray(active_zone)
    return np.flatnonzero(z[1:] != z[:-1]) + 1


def cycles_per_minute(t_s: np.ndarray, active_zone: np.ndarray) -> float:
    """Figure-of-eight cycles per minute: half the number of zone switches (a cycle turns at
    both targets) over the logged duration in minutes."""
    t = np.asarray(t_s, dtype=float)
    duration_min = (t[-1] - t[0]) / 60.0 if t.size > 1 else 0.0
    if duration_min <= 0.0:
        return 0.0
    return 0.5 * zone_switches(active_zone).size / duration_min


def altitude_errors(z_m: np.ndarray, z_ref_m: float | np.ndarray, mask: np.ndarray) -> tuple:
    """(RMS of Z - Z_ref, largest drop max(Z_ref - Z, 0)) in m over the samples in ``mask``
    (the figure-of-eight after the transition); (nan, nan) without samples."""
    z = np.asarray(z_m, dtype=float)
    ref = np.broadcast_to(np.asarray(z_ref_m, dtype=float), z.shape)
    m = np.asarray(mask, dtype=bool)
    if not m.any():
        return math.nan, math.nan
    err = z[m] - ref[m]
    return float(np.sqrt(np.mean(err**2))), float(max(0.0, np.max(-err)))


def tension_stats(tension_n: np.ndarray) -> tuple[float, float, float]:
    """(mean, 95th percentile (numpy's linear interpolation), peak) of the tether tension, N."""
    x = np.asarray(tension_n, dtype=float)
    return float(np.mean(x)), float(np.percentile(x, 95.0)), float(np.max(x))


def rms_and_peak(x: np.ndarray) -> tuple[float, float]:
    """(RMS, largest absolute value) of a signal."""
    a = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(a**2))), float(np.max(np.abs(a)))


def share_within(x: np.ndarray, bound: float) -> float:
    """Fraction of samples with |x| <= bound."""
    a = np.asarray(x, dtype=float)
    return float(np.mean(np.abs(a) <= bound))


def thrust_energy_per_cycle(
    thrust_n: np.ndarray, airspeed_m_s: np.ndarray, dt_s: float, cycles: float
) -> float:
    """Propulsive work per figure-of-eight cycle, J: sum_k max(T_k, 0) max(v_a,k, 0) dt over the
    samples, divided by the number of cycles (nan without a complete cycle)."""
    if cycles < 1.0:
        return math.nan
    power = np.maximum(np.asarray(thrust_n, float), 0.0) * np.maximum(
        np.asarray(airspeed_m_s, float), 0.0
    )
    return float(np.sum(power) * dt_s / cycles)


def turn_point_spread(position_m: np.ndarray, active_zone: np.ndarray) -> float:
    """Pattern repeatability, m: the turn points are the (X, Y) positions at the zone switches
    after the first one (which ends the transition), grouped by the zone that becomes active; the
    spread is the RMS distance of the turn points to their group's mean over both groups (groups
    of at least 2 points; nan if none)."""
    idx = zone_switches(active_zone)[1:]
    if idx.size == 0:
        return math.nan
    xy = np.asarray(position_m, dtype=float)[idx, :2]
    z = np.asarray(active_zone)[idx]
    sq: list[np.ndarray] = []
    for zone in np.unique(z):
        pts = xy[z == zone]
        if len(pts) >= 2:
            sq.append(np.sum((pts - pts.mean(axis=0)) ** 2, axis=1))
    if not sq:
        return math.nan
    return float(np.sqrt(np.mean(np.concatenate(sq))))


def self_crossings(xy: np.ndarray) -> int:
    """Number of proper crossings of the polyline ``xy`` (N, 2) with itself (non-adjacent
    segments that intersect at one interior point of both)."""
    p = np.asarray(xy, dtype=float)
    if len(p) < 4:
        return 0
    a, b = p[:-1], p[1:]
    d = b - a
    count = 0
    for i in range(len(a) - 2):
        c, e = a[i + 2 :], b[i + 2 :]
        # Orientation signs of (c, e) against segment i and of (a_i, b_i) against each segment j.
        o1 = d[i, 0] * (c[:, 1] - a[i, 1]) - d[i, 1] * (c[:, 0] - a[i, 0])
        o2 = d[i, 0] * (e[:, 1] - a[i, 1]) - d[i, 1] * (e[:, 0] - a[i, 0])
        dj = e - c
        o3 = dj[:, 0] * (a[i, 1] - c[:, 1]) - dj[:, 1] * (a[i, 0] - c[:, 0])
        o4 = dj[:, 0] * (b[i, 1] - c[:, 1]) - dj[:, 1] * (b[i, 0] - c[:, 0])
        count += int(np.count_nonzero((o1 * o2 < 0) & (o3 * o4 < 0)))
    return count


def crossings_per_cycle(position_m: np.ndarray, active_zone: np.ndarray) -> float:
    """Pattern shape: the mean number of self-crossings of the (X, Y) path within each cycle
    after the transition (cycle k: from zone switch 2k to switch 2k + 2, k = 0, 1, ...): 1 for
    a figure-of-eight, 0 for an oval (nan without a complete cycle)."""
    idx = zone_switches(active_zone)
    n_cycles = (idx.size - 1) // 2
    if n_cycles < 1:
        return math.nan
    xy = np.asarray(position_m, dtype=float)[:, :2]
    counts = [self_crossings(xy[idx[2 * k] : idx[2 * k + 2]]) for k in range(n_cycles)]
    return float(np.mean(counts))


@dataclass
class EpisodeLog:
    """One episode logged at each decision step (index 0: the reset's state; arrays of length T).

    ``aileron_rad`` and ``thrust_n`` are the plant inputs at the first control tick of each
    decision (guidance: the low-level law of the sample, reconstructed; surfaces: the action);
    their last entry repeats the previous one (no action follows the final state).
    """

    t_s: np.ndarray
    position_m: np.ndarray
    roll_rad: np.ndarray
    airspeed_m_s: np.ndarray
    aileron_rad: np.ndarray
    thrust_n: np.ndarray
    tension_n: np.ndarray
    slack_m: np.ndarray
    tether_length_m: np.ndarray
    active_zone: np.ndarray
    phase: np.ndarray
    terminated: bool
    termination: str | None
    z_ref_m: float = 50.0
    meta: dict[str, Any] = field(default_factory=dict)


def episode_metrics(log: EpisodeLog, dt_s: float) -> dict[str, Any]:
    """Every protocol metric of one episode (docs/benchmark.md)."""
    after = np.asarray(log.phase) == PHASE_FIGURE_EIGHT
    alt_rms, alt_drop = altitude_errors(log.position_m[:, 2], log.z_ref_m, after)
    t_mean, t_p95, t_peak = tension_stats(log.tension_n)
    roll_rms, roll_peak = rms_and_peak(log.roll_rad)
    ail_rms, ail_peak = rms_and_peak(log.aileron_rad)
    cpm = cycles_per_minute(log.t_s, log.active_zone)
    cycles = 0.5 * zone_switches(log.active_zone).size
    return {
        "success": success(log.terminated),
        "termination": log.termination,
        "duration_s": float(log.t_s[-1] - log.t_s[0]),
        "cycles_per_min": float(cpm),
        "altitude_rms_m": alt_rms,
        "altitude_max_drop_m": alt_drop,
        "tension_mean_n": t_mean,
        "tension_p95_n": t_p95,
        "tension_peak_n": t_peak,
        "slack_mean_m": float(np.mean(log.slack_m)),
        "slack_max_m": float(np.max(log.slack_m)),
        "tether_out_max_m": float(np.max(log.tether_length_m)),
        "roll_rms_deg": math.degrees(roll_rms),
        "roll_peak_deg": math.degrees(roll_peak),
        "aileron_rms_deg": math.degrees(ail_rms),
        "aileron_peak_deg": math.degrees(ail_peak),
        "aileron_within_10deg": share_within(log.aileron_rad, math.radians(10.0)),
        "thrust_energy_per_cycle_j": thrust_energy_per_cycle(
            log.thrust_n, log.airspeed_m_s, dt_s, cycles
        ),
        "turn_point_spread_m": turn_point_spread(log.position_m, log.active_zone),
        "crossings_per_cycle": crossings_per_cycle(log.position_m, log.active_zone),
    }


#: Metrics averaged over episodes in the summaries (nan-ignoring); tension peak also as max.
SUMMARY_KEYS = (
    "cycles_per_min",
    "altitude_rms_m",
    "altitude_max_drop_m",
    "tension_mean_n",
    "tension_p95_n",
    "tension_peak_n",
    "slack_mean_m",
    "tether_out_max_m",
    "roll_rms_deg",
    "roll_peak_deg",
    "aileron_rms_deg",
    "aileron_peak_deg",
    "aileron_within_10deg",
    "thrust_energy_per_cycle_j",
    "turn_point_spread_m",
    "crossings_per_cycle",
)


def summarize(episodes: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Success rate, the mean of each metric over the episodes (nan-ignoring; None if all are
    nan) and the causes of termination."""
    out: dict[str, Any] = {
        "episodes": len(episodes),
        "success_rate": float(np.mean([e["success"] for e in episodes])) if episodes else 0.0,
    }
    for key in SUMMARY_KEYS:
        vals = np.asarray([e[key] for e in episodes], dtype=float)
        finite = vals[np.isfinite(vals)]
        out[key] = float(np.mean(finite)) if finite.size else None
    peaks = [e["tension_peak_n"] for e in episodes]
    out["tension_peak_max_n"] = float(np.max(peaks)) if peaks else None
    causes: dict[str, int] = {}
    for e in episodes:
        if e["termination"] is not None:
            causes[e["termination"]] = causes.get(e["termination"], 0) + 1
    out["terminations"] = causes
    return out


# -- policies ----------------------------------------------------------------------------------

#: A batched policy: (obs (n, obs_dim), state, episode_start (n,)) -> (actions (n, 3), state).
BatchPolicy = Callable[[np.ndarray, Any, np.ndarray], tuple[np.ndarray, Any]]


def _sb3_policy(path: str | Path, algo: str | None) -> tuple[BatchPolicy, str]:
    import stable_baselines3 as sb3

    path = Path(path)
    if not path.exists() and path.with_suffix(".zip").exists():
        path = path.with_suffix(".zip")
    if not path.exists():
        raise ParameterError(f"policy: no such model file {str(path)!r}")
    algos = [algo] if algo else ["ppo", "sac", "td3", "a2c"]
    model = None
    for name in algos:
        try:
            model = getattr(sb3, name.upper()).load(str(path), device="cpu")
            break
        except Exception:  # a model of another algorithm: try the next
            if algo:
                raise
    if model is None:
        raise ParameterError(f"policy: {str(path)!r} is not a PPO, SAC, TD3 or A2C model")
    obs_dim = int(model.observation_space.shape[0])
    norm = None
    stats = path.with_name(path.stem + "_vecnormalize.pkl")
    if stats.exists():
        import pickle

        with open(stats, "rb") as f:
            vn = pickle.load(f)
        norm = (vn.obs_rms.mean, np.sqrt(vn.obs_rms.var + vn.epsilon), vn.clip_obs)

    def act(obs: np.ndarray, state: Any, start: np.ndarray) -> tuple[np.ndarray, Any]:
        o = obs[:, :obs_dim]
        if norm is not None:
            mean, std, clip = norm
            o = np.clip((o - mean) / std, -clip, clip).astype(np.float32)
        a, _ = model.predict(o, deterministic=True)
        return np.asarray(a, dtype=np.float32), state

    return act, f"{type(model).__name__.lower()}:{path.name}"


def make_policy(
    policy: Any, algo: str | None = None, seed: int = 0
) -> tuple[BatchPolicy | None, str]:
    """``(batched policy, label)``; ``None`` means the batch's reference policy. ``policy``:
    ``"reference"``, ``"random"`` (uniform actions, seeded), a path of an SB3 model zip (a
    ``<stem>_vecnormalize.pkl`` next to it normalises the observations), an RLlib checkpoint
    directory (or ``algo="rllib"``; ``tetherfly.rllib.load_policy``), an SB3 model, or a
    callable ``BatchPolicy``."""
    if isinstance(policy, str) and policy == "reference":
        return None, "reference"
    if isinstance(policy, str) and policy == "random":
        rng = np.random.default_rng(seed)

        def rand(obs: np.ndarray, state: Any, start: np.ndarray) -> tuple[np.ndarray, Any]:
            return rng.uniform(-1.0, 1.0, size=(obs.shape[0], 3)).astype(np.float32), state

        return rand, "random"
    if isinstance(policy, (str, Path)):
        from tetherfly import rllib

        if algo == "rllib" or rllib.is_checkpoint(policy):
            return rllib.load_policy(policy)
        return _sb3_policy(policy, algo)
    if hasattr(policy, "predict") and hasattr(policy, "observation_space"):
        model = policy
        obs_dim = int(model.observation_space.shape[0])

        def act(obs: np.ndarray, state: Any, start: np.ndarray) -> tuple[np.ndarray, Any]:
            a, _ = model.predict(obs[:, :obs_dim], deterministic=True)
            return np.asarray(a, dtype=np.float32), state

        return act, type(model).__name__.lower()
    if callable(policy):
        return policy, getattr(policy, "__name__", "callable")
    raise ParameterError(
        f"policy: expected 'reference', 'random', a model path or a callable, "
        f"got {type(policy).__name__}"
    )


# -- rollouts ----------------------------------------------------------------------------------


def _denormalize(a: np.ndarray, lo_hi: Sequence[float]) -> np.ndarray:
    lo, hi = float(lo_hi[0]), float(lo_hi[1])
    return lo + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (hi - lo)


class _Inputs:
    """The plant inputs of a decision sample: the action (surfaces) or the low-level law of the
    sample (guidance: eqs. 10-15 with Table II's pole placement, as env-core's low level)."""

    def __init__(self, config: dict[str, Any]) -> None:
        self.mode = config["action_mode"]
        self.ranges = config.get(self.mode, {})
        low = config["mission"]["controller"]["low"]
        self.ail_lim = low["aileron_limits_rad"]
        self.thr_lim = low["thrust_limits_n"]
        self.k_m = low["k_m_kg_m"]
        a, b = low["a_phi_1_s"], low["b_phi_1_s2"]
        l1, l2 = low["roll_eigenvalues_1_s"]
        self.k_e = l1 * l2 / b
        self.k_edot = (a - l1 - l2) / b

    def __call__(self, obs: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        a = np.asarray(actions, dtype=float)
        if self.mode == "surfaces":
            return (
                _denormalize(a[:, 0], self.ranges["aileron_rad"]),
                _denormalize(a[:, 2], self.ranges["thrust_n"]),
            )
        roll_ref = _denormalize(a[:, 0], self.ranges["roll_ref_rad"])
        v_ref = _denormalize(a[:, 2], self.ranges["airspeed_ref_m_s"])
        roll, roll_rate, v_a = obs[:, 6], obs[:, 10], obs[:, 13]
        ail = np.clip(self.k_e * (roll_ref - roll) - self.k_edot * roll_rate, *self.ail_lim)
        thr = np.clip(self.k_m * (v_ref**2 - v_a.astype(float) ** 2), *self.thr_lim)
        return ail, thr


def run_group(
    task_id: str,
    options: dict[str, Any],
    seeds: Sequence[int],
    policy: BatchPolicy | None,
    num_threads: int | None = None,
    on_step: Callable[[], None] | None = None,
) -> list[EpisodeLog]:
    """One episode per seed of ``task_id`` with ``options`` (plus ``observe_ground_station``,
    for the tether length; a policy of fewer inputs sees the first ones) on one native batch."""
    opts = {**copy.deepcopy(options), "observe_ground_station": True}
    config_json = task_config_json(task_id, opts)
    config = json.loads(config_json)
    n = len(seeds)
    core = _core.BatchEnv(config_json, n, 0, num_threads, "NextStep", None)
    core.reset(np.asarray(seeds, dtype=np.uint64))
    inputs = _Inputs(config)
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
        cols["va"].append(obs[:, 13].astype(float))
        cols["ten"].append(np.asarray([r["tether_tension_n"] for r in rs]))
        cols["slack"].append(np.asarray([r["tether_slack_m"] for r in rs]))
        cols["len"].append(obs[:, 24].astype(float))
        # The observation's zone and the batch's phase (the phase is not set by a reset).
        cols["zone"].append(np.sign(obs[:, 23]).astype(np.int8))
        cols["phase"].append(core.phase.copy() if cols["phase"] else np.full(n, phase0, np.uint8))

    phase0 = _core.PHASE_NAMES.index(
        "transition" if task_id == FIGURE_EIGHT_ID else "waiting_on_slide"
    )
    obs = core.obs.copy()
    record(obs)
    for k in range(1, t_max):
        if policy is None:
            actions, state = core.predict_reference(obs, state, start)
        else:
            actions, state = policy(obs, state, start)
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
    z_ref = 0.5 * (high["target_1_xyz_m"][2] + high["target_2_xyz_m"][2])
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
                meta={"seed": int(seeds[i])},
            )
        )
    return logs


def evaluate(
    policy: Any = "reference",
    suite: str | list[dict[str, Any]] = "paper",
    task: str = "figure-eight",
    *,
    algo: str | None = None,
    action_mode: str | None = None,
    num_threads: int | None = None,
    progress: bool = False,
    keep_logs: bool = False,
) -> dict[str, Any]:
    """Runs ``suite`` (a name of ``SUITES`` or a list of scenarios) with ``policy`` (see
    ``make_policy``) on ``task`` (``"figure-eight"`` or ``"takeoff"``, or an env id) and returns
    the results: protocol version, per-scenario summaries, the total, every episode's metrics
    (and, with ``keep_logs``, the ``EpisodeLog`` objects under ``"logs"``, not JSON)."""
    import time

    task_id = TASKS.get(task, task)
    if task_id not in _core.TASK_IDS:
        raise ParameterError(f"task: unknown value {task!r}; allowed: {', '.join(TASKS)}")
    scenarios = get_suite(suite)
    act, label = make_policy(policy, algo)
    total_steps = 0
    for sc in scenarios:
        for g in sc["groups"]:
            probe = _core.TaskEnv(task_config_json(task_id, g["options"]), 0)
            total_steps += probe.max_episode_steps
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total_steps, desc=f"evaluate {label}", unit="step", file=sys.stderr)
    start_wall = time.perf_counter()
    episodes: list[dict[str, Any]] = []
    rows: list[dict[str, Any]] = []
    logs: dict[str, list[EpisodeLog]] = {}
    for sc in scenarios:
        sc_eps: list[dict[str, Any]] = []
        for g in sc["groups"]:
            opts = dict(g["options"])
            if action_mode is not None:
                opts["action_mode"] = action_mode
            cfg = json.loads(task_config_json(task_id, opts))
            group_logs = run_group(
                task_id,
                opts,
                g["seeds"],
                act,
                num_threads,
                on_step=(lambda: bar.update(1)) if bar is not None else None,
            )
            logs.setdefault(sc["name"], []).extend(group_logs)
            for lg in group_logs:
                m = episode_metrics(lg, float(cfg["decision_period_s"]))
                m = {"scenario": sc["name"], "seed": lg.meta["seed"], **m}
                sc_eps.append(m)
        episodes.extend(sc_eps)
        rows.append({"scenario": sc["name"], **summarize(sc_eps)})
    if bar is not None:
        bar.close()
    results: dict[str, Any] = {
        "protocol": {
            "name": "tetherfly-benchmark",
            "version": protocol_version(),
            "semver": PROTOCOL_SEMVER,
        },
        "policy": label,
        "suite": suite if isinstance(suite, str) else "custom",
        "task": task_id,
        "wall_s": time.perf_counter() - start_wall,
        "scenarios": rows,
        "total": {"scenario": "total", **summarize(episodes)},
        "episodes": episodes,
    }
    if keep_logs:
        results["logs"] = logs
    return results


# -- reports -----------------------------------------------------------------------------------

TABLE_COLUMNS = (
    ("scenario", "scenario", "{}"),
    ("success_rate", "success", "{:.0%}"),
    ("cycles_per_min", "cyc/min", "{:.2f}"),
    ("altitude_rms_m", "alt RMS m", "{:.1f}"),
    ("altitude_max_drop_m", "drop m", "{:.1f}"),
    ("tension_mean_n", "T mean N", "{:.1f}"),
    ("tension_p95_n", "T p95 N", "{:.1f}"),
    ("tension_peak_max_n", "T peak N", "{:.0f}"),
    ("tether_out_max_m", "line m", "{:.1f}"),
    ("roll_rms_deg", "roll RMS", "{:.0f}"),
    ("roll_peak_deg", "roll pk", "{:.0f}"),
    ("aileron_rms_deg", "ail RMS", "{:.1f}"),
    ("thrust_energy_per_cycle_j", "E/cyc J", "{:.0f}"),
    ("turn_point_spread_m", "spread m", "{:.1f}"),
    ("crossings_per_cycle", "X/cyc", "{:.2f}"),
)


def _cell(value: Any, fmt: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return fmt.format(value)


def table_rows(results: dict[str, Any]) -> list[list[str]]:
    """The table's cells: a header, one row per scenario, the total."""
    out = [[head for _, head, _ in TABLE_COLUMNS]]
    for row in [*results["scenarios"], results["total"]]:
        out.append([_cell(row.get(key), fmt) for key, _, fmt in TABLE_COLUMNS])
    return out


def format_table(results: dict[str, Any], markdown: bool = False) -> str:
    """The results as a text (or markdown) table."""
    rows = table_rows(results)
    if markdown:
        lines = ["| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
        lines += ["| " + " | ".join(r) + " |" for r in rows[1:]]
        return "\n".join(lines)
    widths = [max(len(r[j]) for r in rows) for j in range(len(rows[0]))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in rows)


def write_results(results: dict[str, Any], out: str | Path) -> list[Path]:
    """Writes ``out`` (JSON, without the logs) and the per-episode CSV next to it."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    data = {k: v for k, v in results.items() if k != "logs"}
    with open(out, "w") as f:
        json.dump(_json_safe(data), f, indent=2)
    csv_path = out.with_suffix(".csv")
    eps = results["episodes"]
    with open(csv_path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(eps[0]) if eps else ["scenario"])
        writer.writeheader()
        writer.writerows(eps)
    return [out, csv_path]


def _json_safe(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def plot_comparison(
    logs: dict[str, dict[str, list[EpisodeLog]]], path: str | Path, episode: int = 0
) -> Path:
    """One column per scenario: the (X, Y) pattern (top) and the altitude (bottom) of episode
    ``episode`` of each policy (``logs[label][scenario]``), overlaid."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(logs)
    scenarios = list(logs[labels[0]])
    fig, axes = plt.subplots(2, len(scenarios), figsize=(3.6 * len(scenarios), 6.4), squeeze=False)
    for j, sc in enumerate(scenarios):
        ax_xy, ax_z = axes[0, j], axes[1, j]
        for label in labels:
            eps = logs[label].get(sc, [])
            if len(eps) <= episode:
                continue
            lg = eps[episode]
            ax_xy.plot(lg.position_m[:, 1], lg.position_m[:, 0], lw=0.8, label=label)
            ax_z.plot(lg.t_s, lg.position_m[:, 2], lw=0.8, label=label)
        ax_xy.plot([55, 40], [30, -30], "k+", ms=8)
        ax_xy.set_title(sc)
        ax_xy.set_xlabel("Y (m)")
        ax_xy.set_ylabel("X (m)")
        ax_xy.set_aspect("equal", adjustable="datalim")
        ax_z.axhline(50.0, color="k", lw=0.5, ls=":")
        ax_z.set_xlabel("t (s)")
        ax_z.set_ylabel("Z (m)")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
