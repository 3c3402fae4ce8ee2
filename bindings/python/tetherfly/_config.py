"""The task configuration every Python entry point shares: keyword options to the core's JSON,
the task's spec (names, units, bounds, episode length, spaces: the core's ``task_spec``) and the
seeds.

``tetherfly.envs``, ``tetherfly.vector``, ``tetherfly.sb3``, ``tetherfly.benchmark`` and
``tetherfly.rllib`` build their configurations here, so that an option, a seed or a space means
the same on every path. The constants (presets, plants, the policy state's width, ...) are the
core's exports (``tetherfly._core``); nothing here copies them.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding

from tetherfly import _core
from tetherfly._core import ParameterError

FIGURE_EIGHT_ID = "tetherfly/FigureEight-v1"
TAKEOFF_FIGURE_EIGHT_ID = "tetherfly/TakeoffFigureEight-v1"
COORDINATED_FIGURE_EIGHT_ID = "tetherfly/CoordinatedFigureEight-v1"
LANDING_ID = "tetherfly/Landing-v1"
TAKEOFF_FLY_LAND_ID = "tetherfly/TakeoffFlyLand-v1"

# -- options -----------------------------------------------------------------------------------


def _plain(value: Any) -> Any:
    """``json.dumps``'s fallback: numpy scalars and arrays as the Python values they hold; a
    float32 (or float16) as its shortest decimal, the number its user wrote (``np.float32(0.2)``
    is 0.2, not 0.20000000298023224, which no control period divides)."""
    if isinstance(value, np.floating) and value.itemsize < 8:
        return float(str(value))
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return [_plain(v) for v in value]
    raise TypeError(f"a {type(value).__name__} is not a JSON value")


def _first_bad(value: Any, path: str) -> tuple[str, str] | None:
    """``(dotted path, reason)`` of the first leaf of ``value`` that JSON cannot hold."""
    if isinstance(value, Mapping):
        for k, v in value.items():
            if not isinstance(k, str):
                return path, f"key {k!r} is not a string"
            found = _first_bad(v, f"{path}.{k}")
            if found:
                return found
        return None
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            found = _first_bad(v, f"{path}[{i}]")
            if found:
                return found
        return None
    if isinstance(value, (np.generic, np.ndarray)):
        return _first_bad(_plain(value), path)
    if value is None or isinstance(value, (bool, int, str)):
        return None
    if isinstance(value, float):
        return None if math.isfinite(value) else (path, f"{value!r} is not a finite number")
    return path, f"a {type(value).__name__} is not a JSON value"


def options_json(options: Mapping[str, Any]) -> str:
    """The keyword ``options`` as the JSON object the core reads: ``None`` values dropped (the
    core's default), numpy scalars and arrays as Python numbers and lists; a value JSON cannot
    hold (an object, NaN, inf) raises :class:`tetherfly.ParameterError` naming its option."""
    given = {k: v for k, v in options.items() if v is not None}
    try:
        return json.dumps(given, allow_nan=False, default=_plain)
    except (TypeError, ValueError) as err:
        path, reason = _first_bad(given, "options") or ("options", str(err))
        raise ParameterError(f"{path}: {reason} (options must be JSON values)") from None


def task_config(task_id: str, options: Mapping[str, Any]) -> str:
    """The validated ``TaskParams`` JSON of ``task_id`` with the keyword ``options`` (the core
    names an unknown option or a bad value in its :class:`tetherfly.ParameterError`)."""
    return _core.task_config(task_id, options_json(options))


# -- the task's spec ---------------------------------------------------------------------------


@dataclass(frozen=True)
class TaskSpec:
    """What a configured task looks like from outside (the core's ``task_spec``): the
    observation and action entries (names, units, bounds), the episode length, the decision
    period, the phase a reset leaves the task in and the pattern's targets."""

    observation_names: tuple[str, ...]
    observation_units: tuple[str, ...]
    observation_low: np.ndarray
    observation_high: np.ndarray
    action_names: tuple[str, ...]
    action_units: tuple[str, ...]
    #: Decisions per episode before truncation: ceil(episode_duration_s / decision_period_s).
    max_episode_steps: int
    decision_period_s: float
    episode_duration_s: float
    #: The phase a reset leaves the task in (a name of ``_core.PHASE_NAMES``).
    reset_phase: str
    #: p^I, p^II as rows (X, Y, Z) (m).
    targets_xyz_m: np.ndarray
    #: The largest |reward| of one step with the task's weights (every term is clipped).
    reward_bound: float

    @property
    def obs_dim(self) -> int:
        return len(self.observation_names)

    @property
    def action_dim(self) -> int:
        return len(self.action_names)

    def observation_space(self) -> spaces.Box:
        return spaces.Box(self.observation_low, self.observation_high, dtype=np.float32)

    def action_space(self) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, shape=(self.action_dim,), dtype=np.float32)

    def observation_index(self, name: str) -> int:
        """The position of the observation entry ``name`` (``ValueError`` if it is absent)."""
        try:
            return self.observation_names.index(name)
        except ValueError:
            raise ValueError(
                f"observation {name!r} is not part of this task's observation; "
                f"it has {', '.join(self.observation_names)}"
            ) from None

    @property
    def render_fps(self) -> float:
        """One frame per decision (an int when the period divides a second)."""
        fps = 1.0 / self.decision_period_s
        return round(fps) if fps >= 1 else fps


def _frozen(values: Any, dtype: type) -> np.ndarray:
    a = np.array(values, dtype=dtype)
    a.setflags(write=False)
    return a


@functools.lru_cache(maxsize=64)
def task_spec(config_json: str) -> TaskSpec:
    """The spec of the task configured by ``config_json`` (a ``TaskParams`` JSON), from the
    core's ``task_spec`` (no environment is built)."""
    spec = _core.task_spec(config_json)
    obs, act = spec["observation"], spec["action"]
    return TaskSpec(
        observation_names=tuple(obs["names"]),
        observation_units=tuple(obs["units"]),
        observation_low=_frozen(obs["low"], np.float32),
        observation_high=_frozen(obs["high"], np.float32),
        action_names=tuple(act["names"]),
        action_units=tuple(act["units"]),
        max_episode_steps=int(spec["max_episode_steps"]),
        decision_period_s=float(spec["decision_period_s"]),
        episode_duration_s=float(spec["episode_duration_s"]),
        reset_phase=str(spec["reset_phase"]),
        targets_xyz_m=_frozen(spec["targets_xyz_m"], np.float64),
        reward_bound=float(spec["reward_bound"]),
    )


# -- seeds -------------------------------------------------------------------------------------

#: The core takes unsigned 64-bit seeds.
SEED_LIMIT = 2**64
#: The core seeds of seedless resets are drawn uniformly in [0, 2**63 - 1) from the env's
#: ``np_random`` (the single env and every vector sub-env alike).
DRAWN_SEED_BOUND = 2**63 - 1


def check_seed(seed: Any, name: str = "seed") -> int | None:
    """``seed`` as a Python int in [0, 2**64 - 1] (or None); anything else (a bool, a float, a
    negative or larger int) raises :class:`tetherfly.ParameterError` naming ``name``."""
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ParameterError(
            f"{name}: expected None or an int in [0, 2**64 - 1], got {seed!r} "
            f"({type(seed).__name__})"
        )
    value = int(seed)
    if not 0 <= value < SEED_LIMIT:
        raise ParameterError(f"{name}: expected an int in [0, 2**64 - 1], got {value}")
    return value


def draw_seed(rng: np.random.Generator) -> int:
    """The core seed of a seedless reset, drawn from the env's generator."""
    return int(rng.integers(0, DRAWN_SEED_BOUND))


def sub_env_seed(seed: int, index: int) -> int:
    """Sub-env ``index``'s seed under a vector seed ``seed``: ``seed + index``, wrapping modulo
    2**64 (so every seed in the u64 range works for any batch size)."""
    return (seed + index) % SEED_LIMIT


class SeedStreams:
    """Per-sub-env seeding that reproduces N single environments.

    Sub-env i's generator is seeded as the single environment's ``np_random``
    (:func:`sub_env_seed`); each reset consumes one draw (:func:`draw_seed`), taken in advance
    (``next_seeds``) so that the core can reset a finished sub-env inside its step without
    calling back into Python. Pickles with its generators' states: a copy continues the seed
    sequences.
    """

    def __init__(self, num_envs: int) -> None:
        self.num_envs = num_envs
        self.rngs: list[np.random.Generator | None] = [None] * num_envs
        #: The core seed of each sub-env's next reset (uint64, passed to ``BatchEnv.step``).
        self.next_seeds = np.zeros(num_envs, dtype=np.uint64)

    def per_env(self, seed: Any) -> list[int | None]:
        """Gymnasium's ``VectorEnv.reset`` seed (None, an int, or one seed or None per sub-env)
        as one checked seed per sub-env."""
        n = self.num_envs
        if seed is None:
            return [None] * n
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)):
            base = check_seed(seed)
            assert base is not None
            return [sub_env_seed(base, i) for i in range(n)]
        if isinstance(seed, (str, bytes)) or not isinstance(seed, Sequence | np.ndarray):
            raise ParameterError(
                f"seed: expected None, an int in [0, 2**64 - 1] or a list of {n} of them, "
                f"got {seed!r}"
            )
        per_env = list(seed)
        if len(per_env) != n:
            raise ParameterError(f"seed: expected {n} seeds (one per sub-env), got {len(per_env)}")
        return [check_seed(s, f"seed[{i}]") for i, s in enumerate(per_env)]

    def seeds_for_reset(self, seed: Any, mask: np.ndarray) -> np.ndarray:
        """The core seeds of a reset of the sub-envs in ``mask``; ``seed`` as in
        :meth:`per_env`. Sub-envs without a seed and without a generator get one from OS
        entropy, as a single env's first seedless reset does."""
        per_env = self.per_env(seed)
        seeds = self.next_seeds.copy()
        for i in np.flatnonzero(mask):
            s = per_env[i]
            if s is not None:
                self.rngs[i] = seeding.np_random(s)[0]
                seeds[i] = s
            elif self.rngs[i] is None:
                rng = seeding.np_random(None)[0]
                self.rngs[i] = rng
                seeds[i] = draw_seed(rng)
            self._draw_next(int(i))
        return seeds

    def consumed(self, reset_mask: np.ndarray) -> None:
        """The sub-envs in ``reset_mask`` were just reset with ``next_seeds``: draw anew."""
        for i in np.flatnonzero(reset_mask):
            self._draw_next(int(i))

    def _draw_next(self, i: int) -> None:
        rng = self.rngs[i]
        if rng is not None:
            self.next_seeds[i] = draw_seed(rng)


def generator_state(rng: np.random.Generator | None) -> dict[str, Any] | None:
    """A generator's bit-generator state (pickled with an env so a copy draws the same)."""
    return None if rng is None else rng.bit_generator.state


def generator_from_state(state: dict[str, Any] | None) -> np.random.Generator | None:
    """The generator of :func:`generator_state` (gymnasium's generators are PCG64)."""
    if state is None:
        return None
    bit_generator = getattr(np.random, state["bit_generator"])()
    bit_generator.state = state
    return np.random.Generator(bit_generator)
