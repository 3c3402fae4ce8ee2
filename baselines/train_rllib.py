"""Train Ray RLlib PPO (new API stack) on a tetherfly task, on a local Ray instance or a cluster.

    python baselines/train_rllib.py --env tetherfly/FigureEight-v1 \
        --num-env-runners 2 --envs-per-runner 8 --iterations 50 --out runs/rllib-f8-0

Each env runner steps one native batch of ``--envs-per-runner`` sub-envs on a Rust thread pool
of ``--cpus-per-runner`` threads (``tetherfly.rllib.ppo_config``); the learner runs in this
process. Hyperparameters come from ``baselines/hyperparams/rllib_ppo.yml`` (keyed by env id);
``--env-config`` / ``--env-option`` add task options, validated here before Ray starts anything.
Without ``--address`` a local Ray instance is started; ``--address auto`` joins the cluster this
machine belongs to (run it on the head node), ``--address ray://HEAD:10001`` connects through
Ray Client (docs/scaling.md).

Writes ``OUT/results.jsonl`` (one line per iteration: env steps sampled, steps per second,
episode return and length), checkpoints ``OUT/checkpoints/iter_NNNNNN`` every
``--checkpoint-every`` iterations and ``OUT/checkpoints/final``, and ``OUT/train.json``
(command, arguments, hyperparameters, Ray version, wall time, and ``env_runner_nodes``: how
many env runners Ray placed on each node); prints the ``tetherfly evaluate`` command of the
final checkpoint. ``OUT`` defaults to ``runs/rllib-<env name>-seed<seed>``; relative paths
work (the checkpoints are written through ``tetherfly.rllib``'s PPO, which makes them
absolute for RLlib's pyarrow filesystem).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from tetherfly._args import positive_int

HYPERPARAMS = Path(__file__).resolve().parent / "hyperparams" / "rllib_ppo.yml"


def load_hyperparams(env_id: str) -> dict[str, Any]:
    """The YAML entry of ``env_id`` in ``hyperparams/rllib_ppo.yml``."""
    with open(HYPERPARAMS) as f:
        table = yaml.safe_load(f)
    if env_id not in table:
        raise SystemExit(
            f"train_rllib.py: no entry for {env_id!r} in {HYPERPARAMS} (have: {sorted(table)})"
        )
    return dict(table[env_id])


def _env_option(text: str) -> tuple[str, Any]:
    """``key=value`` with a JSON value (a bare word is taken as a string)."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


def _json_object(text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise argparse.ArgumentTypeError(f"not JSON: {err}") from err
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"expected a JSON object, got {text!r}")
    return value


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--env", default="tetherfly/FigureEight-v1", help="env id")
    p.add_argument("--num-env-runners", type=positive_int, default=2, help="K env runners")
    p.add_argument(
        "--envs-per-runner", type=positive_int, default=8, help="M sub-envs in each runner"
    )
    p.add_argument(
        "--cpus-per-runner",
        type=positive_int,
        default=1,
        help="Ray CPUs of each runner, and the threads of its Rust batch (default: 1)",
    )
    p.add_argument("--iterations", type=positive_int, default=10, help="training iterations")
    p.add_argument("--seed", type=int, default=0, help="RLlib's config.seed (default: 0)")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output directory (default: runs/rllib-<env name>-seed<seed>, e.g. "
        "runs/rllib-FigureEight-v1-seed0)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster to join: 'auto' or ray://HOST:PORT (default: start a local instance)",
    )
    p.add_argument(
        "--env-config", type=_json_object, default={}, help="task options as a JSON object"
    )
    p.add_argument(
        "--env-option",
        type=_env_option,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="one task option (JSON value), e.g. wind=calm or episode_duration_s=60; repeatable",
    )
    p.add_argument(
        "--checkpoint-every",
        type=positive_int,
        default=10,
        help="iterations between checkpoints (default: 10; the final one is always written)",
    )
    p.add_argument(
        "--training",
        type=_json_object,
        default={},
        help="overrides of the YAML's PPOConfig.training() arguments, as a JSON object",
    )
    return p


def _finite_or_none(x: Any) -> float | None:
    return float(x) if x is not None and math.isfinite(float(x)) else None


def iteration_row(result: dict[str, Any], steps_before: int) -> dict[str, Any]:
    """The results.jsonl line of one ``algo.train()`` result."""
    runners = result.get("env_runners", {})
    steps = int(result["num_env_steps_sampled_lifetime"])
    wall_s = float(result["timers"]["training_iteration"])
    sample_s = float(result["timers"]["env_runner_sampling_timer"])
    return {
        "iteration": int(result["training_iteration"]),
        "env_steps_sampled": steps,
        "iteration_s": round(wall_s, 3),
        "sampling_s": round(sample_s, 3),
        "env_steps_per_s": round((steps - steps_before) / wall_s, 1),
        "sampling_env_steps_per_s": round((steps - steps_before) / sample_s, 1),
        "episodes": int(runners.get("num_episodes_lifetime", 0)),
        "episode_return_mean": _finite_or_none(runners.get("episode_return_mean")),
        "episode_len_mean": _finite_or_none(runners.get("episode_len_mean")),
    }


def default_out(env_id: str, seed: int) -> Path:
    """The default output directory, named after the run: ``runs/rllib-<env>-seed<seed>``."""
    return Path("runs") / f"rllib-{env_id.rpartition('/')[2]}-seed{seed}"


def runner_nodes(algo: Any) -> dict[str, int]:
    """Ray node id -> number of the algorithm's remote env runners on it (where Ray placed
    them: on a cluster, the nodes that sample)."""
    import ray

    nodes = algo.env_runner_group.foreach_env_runner(
        lambda runner: ray.get_runtime_context().get_node_id(), local_env_runner=False
    )
    counts: dict[str, int] = {}
    for node in nodes:
        counts[node] = counts.get(node, 0) + 1
    return counts


def train(args: argparse.Namespace) -> Path:
    import ray

    import tetherfly
    from tetherfly import rllib
    from tetherfly.benchmark.seeds import check_training_seeds

    hp = load_hyperparams(args.env)
    # Runner w of M sub-envs seeds them (seed + w) * M + i; evaluation runners add 10**6 to w
    # (tetherfly.rllib): all below the benchmark's held-out evaluation seeds.
    m = args.envs_per_runner
    check_training_seeds(args.seed * m, (args.num_env_runners + 1 + 10**6) * m, "--seed")
    env_config = {**(hp.get("env_config") or {}), **args.env_config, **dict(args.env_option)}
    # ppo_config validates env_config: bad options fail here, with gym.make's message, before
    # Ray starts a worker.
    config = rllib.ppo_config(
        args.env,
        env_config,
        num_env_runners=args.num_env_runners,
        num_envs_per_env_runner=args.envs_per_runner,
        num_cpus_per_env_runner=args.cpus_per_runner,
        seed=args.seed,
        model_config=hp.get("model_config"),
        training={**(hp.get("training") or {}), **args.training},
    )
    if args.address is None:
        # The runners need K x C logical CPUs; the learner runs in this driver process, outside
        # Ray's accounting. On a machine with fewer cores Ray would wait for CPUs forever, so
        # the local instance declares at least that many (the cores are then shared).
        needed = args.num_env_runners * args.cpus_per_runner
        ray.init(num_cpus=max(os.cpu_count() or 1, needed), include_dashboard=False)
    else:
        ray.init(address=args.address)

    out: Path = args.out if args.out is not None else default_out(args.env, args.seed)
    ckpt_dir = out / "checkpoints"
    ckpt_dir.mkdir(parents=True, exist_ok=True)
    algo = config.build_algo()
    placement = runner_nodes(algo)
    start = time.perf_counter()
    steps = 0
    final = ckpt_dir / "final"
    try:
        with open(out / "results.jsonl", "w") as f:
            for it in range(1, args.iterations + 1):
                row = iteration_row(algo.train(), steps)
                steps = row["env_steps_sampled"]
                f.write(json.dumps(row, allow_nan=False) + "\n")
                f.flush()
                ret = row["episode_return_mean"]
                print(
                    f"iteration {it}/{args.iterations}: {steps} env steps, "
                    f"{row['env_steps_per_s']:.0f} steps/s (sampling "
                    f"{row['sampling_env_steps_per_s']:.0f}), episode return "
                    f"{'-' if ret is None else f'{ret:.2f}'}",
                    flush=True,
                )
                if it % args.checkpoint_every == 0 and it != args.iterations:
                    algo.save_to_path(ckpt_dir / f"iter_{it:06d}")
        algo.save_to_path(final)
    finally:
        algo.stop()
        ray.shutdown()
    wall_s = time.perf_counter() - start
    with open(out / "train.json", "w") as f:
        json.dump(
            {
                "command": " ".join(["python", *sys.argv]),
                "env": args.env,
                "seed": args.seed,
                "num_env_runners": args.num_env_runners,
                "envs_per_runner": args.envs_per_runner,
                "cpus_per_runner": args.cpus_per_runner,
                "iterations": args.iterations,
                "address": args.address,
                "env_config": env_config,
                "hyperparams": hp,
                "training_overrides": args.training,
                "env_steps": steps,
                "wall_s": round(wall_s, 1),
                "ray_version": ray.__version__,
                "env_runner_nodes": placement,
                "tetherfly_version": tetherfly.__version__,
                "final_checkpoint": str(final),
            },
            f,
            indent=2,
        )
    print(f"trained PPO on {args.env}: {steps} env steps in {wall_s:.1f} s")
    print(f"final checkpoint: {final}")
    print(f"evaluate it: tetherfly evaluate --policy {final} --algo rllib --suite paper")
    return final


def main(argv: list[str] | None = None) -> int:
    train(build_parser().parse_args(argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
