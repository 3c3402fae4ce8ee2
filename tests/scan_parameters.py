"""Every numeric mission parameter, varied alone, is refused by name or flies (docs/python.md,
"Parameters the model can fly"): the exhaustive form of the property
``test_properties.py::test_a_numeric_parameter_override_...`` over fixed scale factors.

    python tests/scan_parameters.py                       # 0 to 10 times each default, seed 0
    python tests/scan_parameters.py --factors 1e-4,0.01,100,1e4,-1 --seeds 0,1,2

For each of the 151 numeric leaves of the FigureEight task's mission parameters and each
factor, ``gym.make(params=...)`` either raises a ``TetherflyError`` naming the field (its leaf
or its path) or builds an env whose seeded reset and 20 zero-action steps give observations in
the space and rewards within ``reward_bound``. Prints every case that does neither and the
counts; exits 1 if there is one. Not collected by pytest (minutes of flights).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import tetherfly

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.test_properties import ENV_ID, NUMERIC_LEAVES, _nested

DEFAULT_FACTORS = "0,0.05,0.1,0.2,0.3,0.5,0.7,0.85,1.2,1.5,2,3,4,5,7,10"


def check(path: tuple[str, ...], value: float, seeds: list[int]) -> str | None:
    """None if the case is refused by name or flies; otherwise what went wrong."""
    name = ".".join(path)
    try:
        env = gym.make(ENV_ID, params=_nested(path, value))
    except ValueError as err:
        named = path[-1] in str(err) or name in str(err)
        if isinstance(err, tetherfly.TetherflyError) and named:
            return None
        return f"refused without naming it: {type(err).__name__}: {err}"
    try:
        for seed in seeds:
            env.reset(seed=seed)
            for _ in range(20):
                obs, reward, terminated, truncated, _ = env.step(np.zeros(3, np.float32))
                if not env.observation_space.contains(obs):
                    return f"seed {seed}: observation outside the space"
                if not abs(reward) <= env.unwrapped.reward_bound:
                    return f"seed {seed}: reward {reward} beyond the bound"
                if terminated or truncated:
                    break
    except Exception as err:  # a failed reset is what the scan looks for
        return f"{type(err).__name__}: {err}"
    finally:
        env.close()
    return None


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--factors", default=DEFAULT_FACTORS, help="comma-separated scale factors")
    p.add_argument("--seeds", default="0", help="comma-separated reset seeds")
    args = p.parse_args(argv)
    factors = [float(f) for f in args.factors.split(",")]
    seeds = [int(s) for s in args.seeds.split(",")]
    bad = 0
    for path, default in NUMERIC_LEAVES:
        for f in factors:
            value = default * f if default else f
            problem = check(path, value, seeds)
            if problem is not None:
                bad += 1
                print(f"{'.'.join(path)} = {value!r} (x{f}): {problem}")
    cases = len(NUMERIC_LEAVES) * len(factors)
    print(f"{cases} cases ({len(NUMERIC_LEAVES)} fields x {len(factors)} factors), {bad} failed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
