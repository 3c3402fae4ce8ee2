"""Sampling throughput of RLlib env runners on tetherfly against the native vector env.

    python baselines/rllib_throughput.py --runners 1 2 --envs-per-runner 8 --repeats 5

For each K in ``--runners``: a PPO algorithm of ``tetherfly.rllib.ppo_config`` with K runners of
M sub-envs (1 CPU and 1 Rust thread each) and the network of ``hyperparams/rllib_ppo.yml``, on a
local Ray instance; each repeat has every runner
sample ``--steps-per-runner`` env steps at once (``EnvRunner.sample``, exploring, as in
training) and counts env steps (sub-env steps) per second of wall time. Then, on the same cores,
the native vector env (``gym.make_vec``, K x M sub-envs, K threads) stepped with pre-drawn
random actions, and the same vector env stepped with actions of the algorithm's RLModule (its
inference pass and Gaussian sample, one batch per step, one torch thread, in this process): the
difference to the RLlib figure is RLlib's per-step work (connectors, episode bookkeeping, Ray),
the difference between the native figures the policy's inference. Prints one line
per configuration with the median and all repeats, and writes them as JSON with ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

ENV_ID = "tetherfly/FigureEight-v1"


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", default=ENV_ID)
    p.add_argument("--runners", type=int, nargs="+", default=[1, 2], help="K values")
    p.add_argument("--envs-per-runner", type=int, default=8, help="M (default: 8)")
    p.add_argument(
        "--steps-per-runner", type=int, default=8192, help="env steps per runner and repeat"
    )
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument(
        "--env-config", type=json.loads, default={}, help="task options as a JSON object"
    )
    p.add_argument("--out", type=Path, default=None, help="write the figures as JSON")
    return p


def _line(name: str, rates: list[float]) -> dict[str, Any]:
    med = statistics.median(rates)
    print(
        f"{name:<44} {med:>9.0f} env steps/s (median of {len(rates)}: "
        f"{', '.join(f'{r:.0f}' for r in rates)})",
        flush=True,
    )
    return {"name": name, "median_steps_per_s": med, "repeats_steps_per_s": rates}


def rllib_sampling(args: argparse.Namespace, k: int) -> tuple[list[float], Any]:
    """Env steps/s of K runners sampling at once, and the algorithm's RLModule."""
    import ray
    from train_rllib import load_hyperparams  # this directory's training script

    from tetherfly import rllib

    config = rllib.ppo_config(
        args.env,
        args.env_config,
        num_env_runners=k,
        num_envs_per_env_runner=args.envs_per_runner,
        num_cpus_per_env_runner=1,
        seed=0,
        model_config=load_hyperparams(args.env).get("model_config"),
    )
    ray.init(num_cpus=max(os.cpu_count() or 1, k), include_dashboard=False, log_to_driver=False)
    algo = config.build_algo()
    try:
        group = algo.env_runner_group
        steps = args.steps_per_runner

        def sample(runner: Any) -> int:
            return sum(len(e) for e in runner.sample(num_timesteps=steps))

        group.foreach_env_runner(sample, local_env_runner=False)  # warm-up
        rates = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            done = sum(group.foreach_env_runner(sample, local_env_runner=False))
            rates.append(done / (time.perf_counter() - start))
        module = algo.get_module()
    finally:
        algo.stop()
        ray.shutdown()
    return rates, module


def native(args: argparse.Namespace, k: int, module: Any | None) -> list[float]:
    """Env steps/s of the native vector env of K x M sub-envs on K threads, stepped with random
    actions (``module=None``) or with the module's exploring actions (one torch thread)."""
    import tetherfly  # noqa: F401  (registers the ids)

    n = k * args.envs_per_runner
    env = gym.make_vec(
        args.env, num_envs=n, vectorization_mode="vector_entry_point", num_threads=k,
        **args.env_config,
    )  # fmt: skip
    steps = max(k * args.steps_per_runner // n, 1)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, size=(steps, n, 3)).astype(np.float32)
    act = None
    if module is not None:
        import torch
        from ray.rllib.core.columns import Columns

        # One torch thread, as in an env runner (Ray sets OMP_NUM_THREADS to its 1 CPU).
        torch.set_num_threads(1)
        dist_cls = module.get_exploration_action_dist_cls()

        def act(obs: np.ndarray) -> np.ndarray:
            with torch.no_grad():
                out = module.forward_exploration({Columns.OBS: torch.from_numpy(obs)})
                return dist_cls.from_logits(out[Columns.ACTION_DIST_INPUTS]).sample().numpy()

    obs, _ = env.reset(seed=0)
    rates = []
    for _ in range(args.repeats + 1):  # the first is a warm-up
        start = time.perf_counter()
        for t in range(steps):
            obs, *_ = env.step(actions[t] if act is None else act(obs))
        rates.append(steps * n / (time.perf_counter() - start))
    env.close()
    return rates[1:]


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    m = args.envs_per_runner
    print(f"{args.env}, env_config {args.env_config}, M = {m} sub-envs per runner, 1 CPU each")
    rows = []
    for k in args.runners:
        rates, module = rllib_sampling(args, k)
        rows.append(_line(f"RLlib, {k} runner(s) x {m} envs", rates))
        rows.append(_line(f"native vector env, {k * m} envs, {k} thread(s)", native(args, k, None)))
        rows.append(
            _line(f"native + RLModule actions, {k * m} envs, {k} thr.", native(args, k, module))
        )
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"argv": sys.argv, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
