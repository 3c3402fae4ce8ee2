"""The cost of states (docs/performance.md, "States"): ``get_state``, ``set_state`` from the
in-process copy, the pickled size, and ``set_state`` from a pickle (the episode's log replayed),
at three instants of a FigureEight episode flown by the reference policy. Not collected by
pytest; run ``python tests/bench_state.py``."""

from __future__ import annotations

import pickle
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import tetherfly


def median_s(f: Callable[[], object], repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    env = gym.make(tetherfly.FIGURE_EIGHT_ID, wind="front")
    policy = tetherfly.ReferencePolicy(env.unwrapped.config_json)
    obs, _ = env.reset(seed=0)
    marks = {}
    policy_state = None
    for step in range(1, 1200):
        start = np.array([step == 1])
        actions, policy_state = policy.predict(obs[None], policy_state, start)
        obs, _, terminated, truncated, _ = env.step(actions[0])
        if terminated or truncated:
            break
        if step in (100, 600, 1199):
            marks[step] = env.unwrapped.get_state()
    twin = gym.make(tetherfly.FIGURE_EIGHT_ID, wind="front").unwrapped
    for step, state in marks.items():
        blob = pickle.dumps(state)
        get = median_s(env.unwrapped.get_state)
        copied = median_s(lambda s=state: twin.set_state(s))
        replayed = median_s(lambda b=blob: twin.set_state(pickle.loads(b)))
        print(
            f"step {step:5d} ({step * 0.1:5.1f} s): get_state {get * 1e3:.3f} ms, set_state "
            f"copy {copied * 1e3:.3f} ms, pickled {len(blob) / 1024:.1f} KiB, set_state "
            f"replay {replayed * 1e3:.1f} ms"
        )


if __name__ == "__main__":
    main()
