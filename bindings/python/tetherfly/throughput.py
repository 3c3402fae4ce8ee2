"""Throughput benchmark: ``python -m tetherfly.throughput`` (the CLI's ``tetherfly bench``).

Env steps per second and the real-time factor (simulated seconds per wall-clock second, summed
over the sub-envs) of ``tetherfly/FigureEight-v1`` (6-DOF, random wind, 0.1 s decisions) for:

- ``core``: ``_core.BatchEnv.step`` alone (the native batch, GIL released);
- ``gym-vector``: ``tetherfly.vector.FigureEightVectorEnv`` (``gym.make_vec``'s native env);
- ``sb3-vecenv``: ``tetherfly.sb3.TetherflySB3VecEnv`` (without VecMonitor);
- ``gym-sync``: gymnasium's ``SyncVectorEnv`` over ``gym.make`` single envs, for comparison;

for N in {1, 16, 64, 256, 1024} sub-envs and 1 or 2 threads, with each Python path's ratio to
the core. First, the core's own ratios to the plant alone (``_core.measure_overhead``, the same
figures as ``cargo run --release -p tetherfly-core --example overhead``): ``task_over_plant``,
``reset_over_plant``, ``batch_over_plant_2t`` and the batch's 1 -> 2 thread scaling; the vector
env's ratio to the core batch at 64 or more sub-envs follows the table
(``vector_over_core_min``). The table's actions are constant (level flight), so episodes rarely
end: its figures are the stepping cost, resets excluded. Then short PPO runs on
``tetherfly.sb3.make_vec_env`` (8 envs) report the env's share of PPO's wall time, with SB3's
default PPO settings and with the project's own (``baselines/hyperparams/ppo.yml``);
``--memory-steps`` steps the Gymnasium vector env with random actions (so with many resets) and
reports its resident memory along the way.
"""

from __future__ import annotations

import json
import os
import resource
import sys
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from tetherfly import _args, _core
from tetherfly._config import FIGURE_EIGHT_ID
from tetherfly.vector import FigureEightVectorEnv

#: Env steps measured per repeat of a configuration (fewer calls at large N), at least
#: MIN_CALLS calls; the best of REPEATS repeats is reported, the paths taking turns within each
#: repeat (the cores are shared: the best is the least disturbed, and a disturbance hits
#: every path alike).
STEPS_PER_CONFIG = 8192
MIN_CALLS = 8
REPEATS = 3


def _paths(n: int, threads: int, steps: int) -> dict[str, float]:
    """Env steps per second of each path for ``n`` sub-envs on ``threads`` threads."""
    config = _core.task_config(FIGURE_EIGHT_ID, "{}")
    actions = np.zeros((n, 3), dtype=np.float32)
    steppers: dict[str, Callable[[], Any]] = {}
    closers: list[Callable[[], Any]] = []

    core = _core.BatchEnv(config, n, 0, threads, "NextStep")
    core.reset(0)
    steppers["core"] = lambda: core.step(actions)

    vec = FigureEightVectorEnv(num_envs=n, num_threads=threads)
    vec.reset(seed=0)
    steppers["gym-vector"] = lambda: vec.step(actions)
    closers.append(vec.close)

    try:
        from tetherfly.sb3 import TetherflySB3VecEnv
    except ImportError:
        pass
    else:
        venv = TetherflySB3VecEnv(FIGURE_EIGHT_ID, n, num_threads=threads)
        venv.reset()
        steppers["sb3-vecenv"] = lambda: venv.step(actions)

    # One process, one thread: the single envs step one after the other.
    if threads == 1 and n <= 256:
        sync = gym.vector.SyncVectorEnv([lambda: gym.make(FIGURE_EIGHT_ID) for _ in range(n)])
        sync.reset(seed=0)
        steppers["gym-sync"] = lambda: sync.step(actions)
        closers.append(sync.close)

    calls = max(MIN_CALLS, steps // n)
    rates = dict.fromkeys(steppers, 0.0)
    for step in steppers.values():  # warm-up
        step()
    for _ in range(REPEATS):
        for path, step in steppers.items():
            start = time.perf_counter()
            for _ in range(calls):
                step()
            rates[path] = max(rates[path], calls * n / (time.perf_counter() - start))
    for close in closers:
        close()
    return rates


def overhead(episodes: int = 7, rounds: int = 5) -> dict[str, float]:
    """The core's cost ratios to the plant alone, measured in one run on the default
    ``tetherfly/FigureEight-v1`` (``tetherfly_core::bench``; names as the ``overhead`` example
    prints them)."""
    config = _core.task_config(FIGURE_EIGHT_ID, "{}")
    return dict(_core.measure_overhead(config, episodes, [64, 256], rounds))


def vector_over_core_min(rows: list[dict[str, Any]], min_envs: int = 64) -> float | None:
    """The lowest ratio of the Gymnasium vector env to the core batch over the rows with at
    least ``min_envs`` sub-envs (None without such rows)."""
    ratios = [
        r["ratio_to_core"] for r in rows if r["path"] == "gym-vector" and r["num_envs"] >= min_envs
    ]
    return min(ratios) if ratios else None


def throughput(
    sizes: tuple[int, ...] = (1, 16, 256, 1024),
    threads: tuple[int, ...] = (1, 2),
    steps: int = STEPS_PER_CONFIG,
) -> list[dict[str, Any]]:
    """One row per (N, threads, path): env steps/s, real-time factor and ratio to the core."""
    decision_period_s = json.loads(_core.task_config(FIGURE_EIGHT_ID, "{}"))["decision_period_s"]
    rows = []
    for n in sizes:
        for t in threads:
            rates = _paths(n, t, steps)
            for path, rate in rates.items():
                rows.append(
                    {
                        "num_envs": n,
                        "threads": t,
                        "path": path,
                        "steps_per_s": rate,
                        "real_time_factor": rate * decision_period_s,
                        "ratio_to_core": rate / rates["core"],
                    }
                )
    return rows


#: The PPO settings of the env-share runs: SB3's defaults (n_steps 2048, batch 64, 10 epochs)
#: and the project's training settings for FigureEight (baselines/hyperparams/ppo.yml, tested to
#: agree), both on 8 envs. More SGD per sample lowers the env's share.
PPO_SETTINGS: dict[str, dict[str, Any]] = {
    "sb3-defaults": {},
    "baselines-ppo.yml": {
        "n_steps": 256,
        "batch_size": 256,
        "n_epochs": 5,
        "gamma": 0.99,
        "gae_lambda": 0.95,
        "learning_rate": 3.0e-4,
        "clip_range": 0.2,
        "ent_coef": 0.0,
    },
}


def ppo_env_share(
    total_timesteps: int = 16384, n_envs: int = 8, torch_threads: int = 1, **ppo_kwargs: Any
) -> dict[str, float]:
    """Wall time of a short PPO run (MlpPolicy, CPU) and the share spent in the env
    (``reset`` and ``step_wait``, VecMonitor included). ``torch_threads``: torch's intra-op
    threads during the run (0: torch's default, one per core; its OpenMP threads spin after each
    operation and take the cores from the batch's threads). ``ppo_kwargs`` go to ``PPO``."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecEnvWrapper

    from tetherfly.sb3 import make_vec_env

    class _Timed(VecEnvWrapper):
        """Accumulates the time spent in the wrapped env's reset and step_wait."""

        def __init__(self, venv: Any) -> None:
            super().__init__(venv)
            self.env_s = 0.0

        def reset(self) -> Any:
            start = time.perf_counter()
            out = self.venv.reset()
            self.env_s += time.perf_counter() - start
            return out

        def step_wait(self) -> Any:
            start = time.perf_counter()
            out = self.venv.step_wait()
            self.env_s += time.perf_counter() - start
            return out

    default_threads = torch.get_num_threads()
    threads = torch_threads if torch_threads > 0 else (os.cpu_count() or 1)
    torch.set_num_threads(threads)
    try:
        venv = _Timed(make_vec_env(FIGURE_EIGHT_ID, n_envs, seed=0))
        model = PPO("MlpPolicy", venv, seed=0, device="cpu", verbose=0, **ppo_kwargs)
        start = time.perf_counter()
        model.learn(total_timesteps=total_timesteps)
        wall_s = time.perf_counter() - start
    finally:
        torch.set_num_threads(default_threads)
    return {
        "torch_threads": float(threads),
        "timesteps": float(model.num_timesteps),
        "wall_s": wall_s,
        "env_s": venv.env_s,
        "env_share": venv.env_s / wall_s,
    }


def resident_memory_mib() -> float:
    """This process's resident set size (MiB): VmRSS on Linux, else the peak from getrusage."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    # Without /proc only the peak is available; ru_maxrss is in bytes on macOS, KiB elsewhere.
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024.0 * 1024.0) if sys.platform == "darwin" else peak / 1024.0


def memory_profile(
    total_steps: int, num_envs: int = 256, threads: int = 2, samples: int = 10, seed: int = 0
) -> list[dict[str, float]]:
    """Resident memory while the Gymnasium vector env steps ``total_steps`` env steps (summed
    over the sub-envs) with uniform random actions, which end episodes often and so exercise
    the autoreset path: one row at the start (after the first step) and ``samples`` more."""
    vec = FigureEightVectorEnv(num_envs=num_envs, num_threads=threads)
    vec.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1.0, 1.0, size=(64, num_envs, 3)).astype(np.float32)
    calls = max(1, total_steps // num_envs)
    marks = {max(1, round(calls * k / samples)) for k in range(1, samples + 1)}
    rows: list[dict[str, float]] = []
    episodes = 0
    start = time.perf_counter()
    for call in range(1, calls + 1):
        _, _, terminated, truncated, _ = vec.step(actions[call % len(actions)])
        episodes += int(np.count_nonzero(terminated | truncated))
        if call == 1 or call in marks:
            rows.append(
                {
                    "steps": float(call * num_envs),
                    "episodes": float(episodes),
                    "rss_mib": resident_memory_mib(),
                    "wall_s": time.perf_counter() - start,
                }
            )
    vec.close()
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = _args.OneLineParser(prog="tetherfly bench", description=__doc__.split("\n")[0])
    parser.add_argument(
        "--sizes", type=_args.positive_int, nargs="+", default=[1, 16, 64, 256, 1024]
    )
    parser.add_argument("--threads", type=_args.positive_int, nargs="+", default=[1, 2])
    parser.add_argument(
        "--steps", type=_args.positive_int, default=STEPS_PER_CONFIG, help="env steps per row"
    )
    parser.add_argument(
        "--overhead-episodes",
        type=_args.non_negative_int,
        default=7,
        help="episodes of the task-over-plant ratios (each against the plant alone); 0 skips",
    )
    parser.add_argument(
        "--ppo-timesteps",
        type=_args.non_negative_int,
        default=16384,
        help="steps of each PPO run; 0 skips them",
    )
    parser.add_argument(
        "--torch-threads",
        type=_args.non_negative_int,
        default=1,
        help="torch threads in the PPO runs (0: one per core, torch's default)",
    )
    parser.add_argument(
        "--memory-steps",
        type=_args.non_negative_int,
        default=0,
        help="env steps of the memory profile (256 envs, 2 threads; docs use 10000000); 0 skips",
    )
    args = parser.parse_args(argv)

    if args.overhead_episodes > 0:
        for name, value in overhead(args.overhead_episodes).items():
            print(f"{name}: {value:.3f}", flush=True)
    print(f"{'N':>5} {'thr':>3} {'path':<11} {'steps/s':>10} {'RTF':>8} {'vs core':>8}")
    rows = throughput(tuple(args.sizes), tuple(args.threads), args.steps)
    for r in rows:
        print(
            f"{r['num_envs']:>5} {r['threads']:>3} {r['path']:<11} {r['steps_per_s']:>10.0f} "
            f"{r['real_time_factor']:>8.0f} {r['ratio_to_core']:>8.2f}",
            flush=True,
        )
    vector = vector_over_core_min(rows)
    if vector is not None:
        print(f"vector_over_core_min: {vector:.3f}  (gym-vector over core, 64 or more envs)")
    if args.ppo_timesteps > 0:
        for name, settings in PPO_SETTINGS.items():
            try:
                ppo = ppo_env_share(
                    args.ppo_timesteps, torch_threads=args.torch_threads, **settings
                )
            except ImportError:
                print("PPO runs skipped: stable-baselines3 is not installed")
                break
            print(
                f"PPO {name} ({ppo['timesteps']:.0f} steps, 8 envs, torch "
                f"{ppo['torch_threads']:.0f} thread(s)): {ppo['wall_s']:.1f} s wall, "
                f"env {ppo['env_s']:.2f} s = {100 * ppo['env_share']:.1f} % (target <= 10 %)",
                flush=True,
            )
    if args.memory_steps > 0:
        print(f"{'steps':>10} {'episodes':>9} {'RSS MiB':>8} {'wall s':>7}")
        rows = memory_profile(args.memory_steps)
        for r in rows:
            print(
                f"{r['steps']:>10.0f} {r['episodes']:>9.0f} {r['rss_mib']:>8.1f} "
                f"{r['wall_s']:>7.1f}",
                flush=True,
            )
        growth_mib = rows[-1]["rss_mib"] - rows[0]["rss_mib"]
        print(f"RSS growth after the first step: {growth_mib:+.1f} MiB")


if __name__ == "__main__":
    main()
