"""Train a Stable-Baselines3 agent on a tetherfly task with rl-baselines3-zoo, and export it
for ``tetherfly evaluate``.

    python baselines/train.py --algo ppo --env tetherfly/FigureEight-v1 \
        --timesteps 300000 --seed 0 --out runs/ppo-f8-0

The training is rl-zoo's (``pip install ".[zoo]"``): this script runs

    python -m rl_zoo3.train --algo ALGO --env ENV --gym-packages tetherfly \
        --conf-file baselines/hyperparams/ALGO.yml -f OUT/zoo -tb OUT/tb ...

with the hyperparameters of ``baselines/hyperparams/<algo>.yml`` or of ``--hyperparams FILE``
(rl-zoo's format; the native batch through ``tetherfly.zoo.native_vec_env``), the zoo's
evaluation (``EvalCallback``, every ``--eval-freq`` steps), checkpoints (``--save-freq``),
``VecNormalize`` and SB3's progress bar.
What the zoo does not do, this script adds, and nothing else:

- one torch thread by default (``--torch-threads``): a small MLP gains nothing from more, and
  torch's spinning OpenMP threads take the cores from the batch's threads
  (docs/performance.md); the zoo keeps torch's default;
- the thread count of the native batch (``--num-threads``, into the wrapper's arguments);
- the export of the final model to the layout ``tetherfly evaluate`` and
  ``baselines/compare.py`` read: ``OUT/final_model.zip`` with
  ``OUT/final_model_vecnormalize.pkl`` beside it (the zoo writes ``<run>/<env>.zip`` and
  ``<run>/<env>/vecnormalize.pkl``), and ``OUT/train.json`` (command, seed, wall time,
  hyperparameters, the zoo's run directory, and the versions: tetherfly's package, commit,
  model version and benchmark protocol, and the libraries' of ``provenance_record``).

Arguments after ``--`` go to ``rl_zoo3.train`` as they are (e.g. ``-- --env-kwargs
plant:"'simplified'"`` or ``-- -params learning_rate:1e-4``).
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import yaml

HYPERPARAMS = Path(__file__).resolve().parent / "hyperparams"
ALGOS = ("ppo", "sac")
#: rl-zoo passes --seed to numpy.random.seed (stable_baselines3's set_random_seed).
ZOO_SEED_LIMIT = 2**32


def hyperparams_file(algo: str, path: Path | None = None) -> Path:
    """``path``, or the shipped ``hyperparams/<algo>.yml``."""
    return HYPERPARAMS / f"{algo}.yml" if path is None else path


def load_hyperparams(algo: str, env_id: str, path: Path | None = None) -> dict[str, Any]:
    """The YAML entry of ``env_id`` in ``path`` (default: ``hyperparams/<algo>.yml``)."""
    path = hyperparams_file(algo, path)
    with open(path) as f:
        table = yaml.safe_load(f)
    if env_id not in table:
        raise SystemExit(f"train.py: no entry for {env_id!r} in {path} (have: {sorted(table)})")
    return dict(table[env_id])


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--algo", choices=ALGOS, required=True)
    p.add_argument("--env", required=True, help="env id, e.g. tetherfly/FigureEight-v1")
    p.add_argument("--timesteps", type=int, default=None, help="default: the YAML's n_timesteps")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--hyperparams",
        type=Path,
        default=None,
        help="the zoo's hyperparameter file (default: baselines/hyperparams/<algo>.yml)",
    )
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument(
        "--num-threads", type=int, default=None, help="threads of the native batch (default: all)"
    )
    p.add_argument(
        "--torch-threads",
        type=int,
        default=1,
        help="torch intra-op threads (default 1, see the module doc; 0 keeps torch's default)",
    )
    p.add_argument(
        "--eval-freq", type=int, default=25_000, help="steps between evaluations (default 25000)"
    )
    p.add_argument("--eval-episodes", type=int, default=4, help="episodes per evaluation")
    p.add_argument(
        "--save-freq", type=int, default=100_000, help="steps between checkpoints (default 1e5)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("zoo_args", nargs="*", help="after --: more arguments of rl_zoo3.train")
    return p


def zoo_command(args: argparse.Namespace) -> list[str]:
    """The ``python -m rl_zoo3.train`` command line of ``args``."""
    out: Path = args.out
    cmd = [
        sys.executable,
        "-m",
        "rl_zoo3.train",
        "--algo",
        args.algo,
        "--env",
        args.env,
        "--gym-packages",
        "tetherfly",
        "--conf-file",
        str(hyperparams_file(args.algo, args.hyperparams)),
        "--seed",
        str(args.seed),
        "-f",
        str(out / "zoo"),
        "-tb",
        str(out / "tb"),
        "--eval-freq",
        str(args.eval_freq),
        "--eval-episodes",
        str(args.eval_episodes),
        "--save-freq",
        str(args.save_freq),
        "--num-threads",
        str(args.torch_threads if args.torch_threads > 0 else -1),
    ]
    if args.timesteps is not None:
        cmd += ["-n", str(args.timesteps)]
    if args.num_threads is not None:
        wrapper = [{"tetherfly.zoo.native_vec_env": {"num_threads": args.num_threads}}]
        cmd += ["-params", f"vec_env_wrapper:{wrapper!r}"]
    if not args.no_progress:
        cmd.append("--progress")
    return cmd + list(args.zoo_args)


def latest_run(log_folder: Path, algo: str, env_id: str) -> Path:
    """The zoo's newest run directory ``<log_folder>/<algo>/<env name>_<n>`` (the largest n).

    Found by listing, not with ``rl_zoo3.utils``: importing ``rl_zoo3`` replaces gymnasium's
    ``TimeLimit`` for the whole process (``rl_zoo3.gym_patches``), which would break pickling
    the environments made before it in a caller's process."""
    from huggingface_sb3 import EnvironmentName

    name = str(EnvironmentName(env_id))
    runs = [
        (int(suffix), path)
        for path in (log_folder / algo).glob(f"{name}_*")
        if (suffix := path.name.removeprefix(f"{name}_")).isdigit()
    ]
    if not runs:
        raise SystemExit(f"train.py: rl_zoo3.train wrote no run into {log_folder / algo}")
    return max(runs)[1]


def train(args: argparse.Namespace) -> Path:
    """Runs the zoo, exports the final model; returns the path of ``final_model.zip``."""
    from huggingface_sb3 import EnvironmentName

    from tetherfly import ParameterError
    from tetherfly.benchmark import model_version, protocol_version
    from tetherfly.benchmark.provenance import provenance_record, source_commit
    from tetherfly.benchmark.seeds import check_training_seeds

    hp = load_hyperparams(args.algo, args.env, args.hyperparams)
    # The zoo seeds the training envs (and its evaluation env) seed + i: they stay below the
    # benchmark's held-out evaluation seeds; later resets draw below them by construction.
    check_training_seeds(args.seed, int(hp.get("n_envs", 1)), "--seed")
    if args.seed >= ZOO_SEED_LIMIT:
        raise ParameterError(
            f"--seed: rl-zoo seeds numpy's global generator, which takes seeds below 2**32, "
            f"got {args.seed}"
        )
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    cmd = zoo_command(args)
    # Recorded before the run: the checkout may move while a long training runs.
    versions = provenance_record()
    # The trainer's own checkout, where the installed package cannot tell (a wheel install).
    versions["trainer_commit"] = source_commit(Path(__file__).resolve().parent)
    versions["model_version"] = model_version()
    versions["protocol"] = protocol_version()
    start = time.perf_counter()
    try:
        subprocess.run(cmd, check=True)
    except subprocess.CalledProcessError as err:
        raise SystemExit(f"train.py: rl_zoo3.train failed (exit code {err.returncode})") from err
    wall_s = time.perf_counter() - start
    run = latest_run(out / "zoo", args.algo, args.env)
    name = str(EnvironmentName(args.env))
    model = out / "final_model.zip"
    shutil.copyfile(run / f"{name}.zip", model)
    stats = run / name / "vecnormalize.pkl"
    if stats.exists():
        shutil.copyfile(stats, out / "final_model_vecnormalize.pkl")
    timesteps = int(args.timesteps if args.timesteps is not None else hp["n_timesteps"])
    with open(out / "train.json", "w") as f:
        json.dump(
            {
                "command": shlex.join(["python", *sys.argv]),
                "zoo_command": shlex.join(["python", *cmd[1:]]),
                "zoo_run": str(run),
                "algo": args.algo,
                "env": args.env,
                "seed": args.seed,
                "timesteps": timesteps,
                "wall_s": round(wall_s, 1),
                "hyperparams": hp,
                "versions": versions,
            },
            f,
            indent=2,
        )
    print(f"trained {args.algo} on {args.env}: {timesteps} steps in {wall_s:.1f} s -> {model}")
    return model


def main(argv: list[str] | None = None) -> int:
    train(build_parser().parse_args(argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
