"""Single-environment step cost through ``gym.make`` (all wrappers), in microseconds per step.

    python tests/bench_step.py [--steps 2000] [--repeats 5]

Prints the median over the repeats for each id and plant (guidance actions, default options).
Not collected by pytest (no ``test_`` prefix).
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import tetherfly


def time_steps(env_id: str, plant: str, steps: int, seed: int = 0) -> float:
    env = gym.make(env_id, plant=plant, wind="calm")
    env.reset(seed=seed)
    action = np.zeros(3, dtype=np.float32)
    elapsed = 0.0
    done = 0
    while done < steps:
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        elapsed += time.perf_counter() - start
        done += 1
        if terminated or truncated:
            env.reset()  # not timed
    env.close()
    return elapsed / steps * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    for env_id in (tetherfly.FIGURE_EIGHT_ID, tetherfly.TAKEOFF_FIGURE_EIGHT_ID):
        for plant in ("6dof", "simplified"):
            runs = [time_steps(env_id, plant, args.steps) for _ in range(args.repeats)]
            print(
                f"{env_id:<34} plant={plant:<10} median {statistics.median(runs):8.1f} us/step "
                f"(runs: {', '.join(f'{r:.1f}' for r in runs)})"
            )


if __name__ == "__main__":
    main()
