"""A native Stable-Baselines3 ``VecEnv`` over ``tetherfly._core.BatchEnv``.

>>> from stable_baselines3 import PPO
>>> from tetherfly.sb3 import make_vec_env
>>> venv = make_vec_env("tetherfly/FigureEight-v1", 8, seed=0)
>>> model = PPO("MlpPolicy", venv).learn(2048)  # doctest: +SKIP

The batch steps in one Rust call with the GIL released, with same-step autoreset (SB3's
semantics: a finished sub-env's observation is already the reset one, its last one is in
``infos[i]["terminal_observation"]``). Every array returned is a fresh copy: SB3 keeps the last
observations across steps and adds to the rewards in place, so the core's reused buffers must
never reach it. Seeding reproduces ``DummyVecEnv`` over ``gym.make`` environments, and so do
``get_attr``, ``set_attr`` and ``env_method``, index by index (each sub-env is a
:class:`SubEnv` view of its slot in the batch).

This module imports ``stable_baselines3``; ``import tetherfly`` does not.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from tetherfly import _core
from tetherfly._batch import (
    BatchStepper,
    SubEnvState,
    as_actions,
    predict_reference,
)
from tetherfly._config import SeedStreams, task_config, task_spec
from tetherfly._core import ParameterError
from tetherfly.envs import episode_options_json
from tetherfly.render import HumanWindow, PathTrace, Renderer

try:
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor
    from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices
except ImportError as err:  # pragma: no cover - depends on the installation
    raise ImportError(
        "tetherfly.sb3 needs stable-baselines3: pip install 'tetherfly[baselines]'"
    ) from err

__all__ = ["SubEnv", "TetherflySB3VecEnv", "make_vec_env"]

_TERM_NAMES = tuple(_core.REWARD_TERM_NAMES)
_CAUSES = tuple(_core.TERMINATION_CAUSES)
_PHASES = tuple(_core.PHASE_NAMES)


class SubEnv:
    """Sub-env ``index`` of a :class:`TetherflySB3VecEnv`, as ``get_attr``, ``set_attr`` and
    ``env_method`` see it: the single environment's attributes (read-only ones as on
    ``gym.make``'s wrappers, ``set_attr`` of a new name on this sub-env only) and its methods
    ``reset(seed=None, options=None)`` (this sub-env only; ``options``: per-episode options,
    which stay for its autoresets), ``get_state()``, ``set_state(state)``, ``render()`` and
    ``close()``."""

    def __init__(self, venv: TetherflySB3VecEnv, index: int) -> None:
        self._venv = venv
        self._index = index

    @property
    def render_mode(self) -> str | None:
        return self._venv.render_mode

    @property
    def observation_space(self) -> gym.spaces.Box:
        return self._venv.observation_space  # type: ignore[return-value]

    @property
    def action_space(self) -> gym.spaces.Box:
        return self._venv.action_space  # type: ignore[return-value]

    @property
    def spec(self) -> gym.envs.registration.EnvSpec:
        return gym.spec(self._venv.env_id)

    @property
    def unwrapped(self) -> SubEnv:
        return self

    @property
    def np_random(self) -> np.random.Generator | None:
        """The generator of this sub-env's seeds (None before its first reset)."""
        return self._venv._streams.rngs[self._index]

    def __getattr__(self, name: str) -> Any:
        # The batch's task attributes (config_json, config, options, env_id, observation_names,
        # max_episode_steps, ...), shared by the sub-envs; private names are never forwarded.
        if not name.startswith("_") and name in self._venv.SHARED_ATTRIBUTES:
            return getattr(self._venv, name)
        raise AttributeError(f"sub-env {self._index} has no attribute {name!r}")

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Resets this sub-env only (``seed`` as a single env's), as ``DummyVecEnv``'s
        ``env_method("reset", indices=[i])`` resets sub-env i; ``options`` (per-episode
        options, None: the constructor's) configure this episode and its autoresets'."""
        self._venv._set_options([options], [self._index])
        return self._venv._reset_one(self._index, seed), {}

    def get_state(self) -> SubEnvState:
        """This sub-env's state (``TetherflySB3VecEnv.get_state``)."""
        return self._venv.get_state(self._index)

    def set_state(self, state: SubEnvState) -> None:
        """Sets this sub-env's state back (``TetherflySB3VecEnv.set_state``)."""
        self._venv.set_state(self._index, state)

    def render(self) -> np.ndarray | None:
        """``rgb_array``: this sub-env's frame; ``human``: shows it in this sub-env's window
        (warns once without a display) and returns None, as a single env does."""
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode; pass render_mode='rgb_array' or "
                "'human' to make_vec_env"
            )
            return None
        if self.render_mode == "human":
            self._venv._show(self._index)
            return None
        return self._venv._frame(self._index)

    def close(self) -> None:
        """Nothing to release (the batch's threads end with the VecEnv)."""


class TetherflySB3VecEnv(VecEnv):
    """N tetherfly environments of ``env_id`` as one SB3 ``VecEnv`` (spaces: the single env's).

    ``render_mode``: None, ``"rgb_array"`` (``render()`` tiles the sub-envs' frames, as SB3
    does; ``VecVideoRecorder`` records them) or ``"human"`` (each sub-env shows its frames in
    a window on every step, as a single env in human mode does). ``max_episode_steps``:
    truncation at the earlier of it and the task's ``episode_duration_s`` (default: the
    task's).

    Infos: ``infos[i]`` is what ``DummyVecEnv`` over ``gym.make`` environments gives (tested
    equal): the single env's step info (``reward_terms``, ``termination``, ``t_s``,
    ``phase``, ``active_target``, ``active_zone``) and ``TimeLimit.truncated``; for a finished
    sub-env the info of its last step with ``terminal_observation``. After a failed autoreset
    also ``reset_redrawn``/``reset_failed``/``reset_error`` (see ``tetherfly.vector``).

    Per-episode options: ``set_options(options)`` (SB3's API; a dict for every sub-env or a
    list of one per sub-env, keys :data:`tetherfly.envs.EPISODE_OPTION_KEYS`) applies them
    from each sub-env's next reset on, the autoresets included, until set again (None: the
    constructor's). ``DummyVecEnv`` applies options at its next ``reset()`` only, and SB3's
    algorithms call ``reset()`` once: here a curriculum's callback reaches every following
    episode. Validated before anything changes (errors name the field).

    States: ``get_state(i)`` / ``set_state(i, state)`` (also through ``env_method("get_state",
    indices=[i])``) take and set back sub-env i exactly, as the Gymnasium vector env's.
    """

    #: The batch's attributes a :class:`SubEnv` shows as its own (``get_attr``).
    SHARED_ATTRIBUTES = frozenset(
        {
            "config",
            "config_json",
            "env_id",
            "options",
            "observation_names",
            "action_names",
            "max_episode_steps",
            "metadata",
        }
    )

    def __init__(
        self,
        env_id: str,
        num_envs: int,
        *,
        num_threads: int | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        **options: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array", "human"):
            raise ParameterError(
                f"render_mode: unknown value {render_mode!r}; allowed: None, 'rgb_array', 'human'"
            )
        self.env_id = env_id
        #: The keyword task options given (without the ``None`` ones).
        self.options: dict[str, Any] = {k: v for k, v in options.items() if v is not None}
        #: The full task configuration (``TaskParams`` JSON), as the single env's.
        self.config_json: str = task_config(env_id, self.options)
        self.config: dict[str, Any] = json.loads(self.config_json)
        self._core = _core.BatchEnv(
            self.config_json, num_envs, 0, num_threads, "SameStep", max_episode_steps
        )
        self.num_threads: int = self._core.num_threads
        self.max_episode_steps: int = self._core.max_episode_steps
        spec = task_spec(self.config_json)
        self.observation_names: list[str] = list(spec.observation_names)
        self.action_names: list[str] = list(spec.action_names)
        self._streams = SeedStreams(self._core.num_envs)
        self._stepper = BatchStepper(self._core, self._streams)
        # Validates per-episode options before any sub-env takes them (one env, no episode).
        self._check = _core.TaskEnv(self.config_json, 0)
        self._render_mode = render_mode
        # VecEnv.__init__ reads render_mode through get_attr: the views must exist.
        self._sub_envs = [SubEnv(self, i) for i in range(self._core.num_envs)]
        self._renderers: dict[int, Renderer] = {}
        self._windows: dict[int, HumanWindow] = {}
        self._paths = [PathTrace() for _ in range(self._core.num_envs)]
        self._render_fps = float(spec.render_fps)
        super().__init__(self._core.num_envs, spec.observation_space(), spec.action_space())
        self._actions = np.zeros((self.num_envs, spec.action_dim), dtype=np.float32)

    @property
    def render_mode(self) -> str | None:  # type: ignore[override]
        return self._render_mode

    @render_mode.setter
    def render_mode(self, value: str | None) -> None:
        # VecEnv.__init__ assigns the sub-envs' common value: the constructor's.
        if value != self._render_mode:
            raise AttributeError("render_mode is fixed at construction (make_vec_env's argument)")

    def reset(self) -> np.ndarray:
        """Resets every sub-env, with the seeds of ``seed()`` if it was called since the last
        reset (sub-env i: ``seed + i``; an int in [0, 2**64 - 1] each, else
        :class:`tetherfly.ParameterError`), else each from its own generator, and the
        per-episode options of ``set_options``."""
        mask = np.ones(self.num_envs, dtype=np.bool_)
        self._stepper.reset(self._streams.seeds_for_reset(self._seeds, mask), None)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self._record_paths(mask)
        return self._core.obs.copy()

    def set_options(self, options: list[dict[str, Any]] | dict[str, Any] | None = None) -> None:
        """Per-episode options (the class doc) for every sub-env's next resets, autoresets
        included: one dict (or None) for all, or a list of one per sub-env."""
        if isinstance(options, list):
            if len(options) != self.num_envs:
                raise ParameterError(
                    f"options: expected one dict or a list of {self.num_envs} (one per "
                    f"sub-env), got a list of {len(options)}"
                )
            self._set_options(options, range(self.num_envs))
        else:
            self._set_options([options] * self.num_envs, range(self.num_envs))

    def _set_options(self, options: Sequence[Any], indices: Sequence[int] | range) -> None:
        # Each sub-env's options as the core's JSON, validated for all before any is set.
        per_env = [episode_options_json(o) for o in options]
        for o in per_env:
            self._check.set_episode_options(o)
        for i, o in zip(indices, per_env, strict=True):
            self._core.set_episode_options(int(i), o)

    def get_state(self, index: int) -> SubEnvState:
        """Sub-env ``index``'s state: ``set_state`` continues from it bit for bit."""
        return SubEnvState.of(self._core, self._streams, self._paths, index)

    def set_state(self, index: int, state: SubEnvState) -> None:
        """Sets sub-env ``index``'s state back (refused by name for another configuration, and
        for anything but a ``get_state`` state; this env unchanged)."""
        SubEnvState.check(state).apply(self._core, self._streams, self._paths, index)
        self._stepper.took_state(index, state)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = as_actions(actions)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        core = self._core
        report = self._stepper.step(self._actions)
        terminated, truncated = core.terminated, core.truncated
        dones = terminated | truncated
        infos = self._step_infos()
        for i in np.flatnonzero(dones):
            info = infos[i]
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            info["terminal_observation"] = core.final_obs[i].copy()
            landing = core.ended_landing(int(i))
            if landing is not None:
                info["is_success"] = landing["outcome"] == "landed"
                info["landing"] = landing
            self.reset_infos[i] = {}
        if report is not None:
            for i in np.flatnonzero(report.redrawn | report.failed):
                infos[i]["reset_redrawn"] = bool(report.redrawn[i])
                infos[i]["reset_failed"] = bool(report.failed[i])
                infos[i]["reset_error"] = report.errors[i]
        self._record_paths(core.autoreset)
        if self.render_mode == "human":
            for i in range(self.num_envs):
                self._show(i)
        # astype and | allocate: fresh arrays every step.
        return core.obs.copy(), core.rewards.astype(np.float32), dones, infos

    def _step_infos(self) -> list[dict[str, Any]]:
        """Each sub-env's step info as the single env returns it (Python scalars), with
        ``TimeLimit.truncated`` False; built from the batch's arrays in a few list
        conversions rather than element by element."""
        core = self._core
        terms = core.reward_terms.tolist()
        codes = core.termination.tolist()
        times = core.t_s.tolist()
        twists = core.twist_turns.tolist()
        phases = core.phase.tolist()
        targets = core.active_target.tolist()
        zones = core.active_zone.tolist()
        return [
            {
                "reward_terms": dict(zip(_TERM_NAMES, terms[i], strict=True)),
                "termination": _CAUSES[codes[i]] if codes[i] >= 0 else None,
                "t_s": times[i],
                "twist_turns": twists[i],
                "phase": _PHASES[phases[i]],
                "active_target": targets[i],
                "active_zone": zones[i],
                "TimeLimit.truncated": False,
            }
            for i in range(self.num_envs)
        ]

    def close(self) -> None:
        """Releases the renderers and windows (the batch's threads end with the object)."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()
        for window in self._windows.values():
            window.close()
        self._windows.clear()

    def predict_reference(
        self,
        obs: np.ndarray,
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The paper's controller for a batch of observations, on this env's thread pool:
        ``(actions (n, 3), state (n, 3))`` as ``tetherfly.ReferencePolicy.predict``."""
        return predict_reference(self._core, obs, state, episode_start)

    # -- the sub-envs, index by index (DummyVecEnv's semantics) ---------------------------------

    def _targets(self, indices: VecEnvIndices) -> list[SubEnv]:
        # A list lookup, as DummyVecEnv's: out-of-range indices raise IndexError.
        return [self._sub_envs[i] for i in self._get_indices(indices)]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(env, attr_name) for env in self._targets(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for env in self._targets(indices):
            setattr(env, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        return [
            getattr(env, method_name)(*method_args, **method_kwargs)
            for env in self._targets(indices)
        ]

    def env_is_wrapped(self, wrapper_class: type[Any], indices: VecEnvIndices = None) -> list[bool]:
        # The sub-envs are views of the batch: no gymnasium wrapper sits on them (the time
        # limit is the batch's own).
        return [False for _ in self._targets(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            warnings.warn(
                f"The render mode is {self.render_mode}, but this method assumes it is "
                "`rgb_array` to obtain images.",
                stacklevel=2,
            )
            return [None for _ in range(self.num_envs)]
        return [self._frame(i) for i in range(self.num_envs)]

    def _reset_one(self, index: int, seed: int | None) -> np.ndarray:
        mask = np.zeros(self.num_envs, dtype=np.bool_)
        mask[index] = True
        per_env: list[int | None] = [None] * self.num_envs
        per_env[index] = seed
        self._stepper.reset(self._streams.seeds_for_reset(per_env, mask), mask)
        self._record_paths(mask)
        return self._core.obs[index].copy()

    def _frame(self, index: int) -> np.ndarray:
        renderer = self._renderers.setdefault(index, Renderer())
        phase = _PHASES[int(self._core.phase[index])]
        return renderer.draw(self._core.render_state(index), self._paths[index].points, phase)

    def _show(self, index: int) -> None:
        window = self._windows.setdefault(index, HumanWindow(self._render_fps))
        window.show(self._frame(index))

    def _record_paths(self, reset: np.ndarray) -> None:
        if self.render_mode is None:
            return
        for i, path in enumerate(self._paths):
            path.record(self._core.render_state(i), new_episode=bool(reset[i]))


def __getattr__(name: str) -> Any:
    # The class's name before issue 12 (it was in __all__): importable, with a warning.
    if name == "TetherflyVecEnv":
        warnings.warn(
            "tetherfly.sb3.TetherflyVecEnv is now TetherflySB3VecEnv",
            DeprecationWarning,
            stacklevel=2,
        )
        return TetherflySB3VecEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def make_vec_env(
    env_id: str,
    n_envs: int = 1,
    seed: int | None = None,
    num_threads: int | None = None,
    monitor_kwargs: dict[str, Any] | None = None,
    **env_options: Any,
) -> VecMonitor:
    """``n_envs`` tetherfly environments of ``env_id`` as a native SB3 VecEnv wrapped in
    ``VecMonitor`` (episode returns and lengths in ``infos[i]["episode"]``).

    ``seed``: sub-env i is seeded ``seed + i`` at the first reset (as SB3's own
    ``make_vec_env``). ``n_envs``: at most ``_core.MAX_NUM_ENVS``. ``num_threads``: the batch's
    thread pool (default: the machine's cores; capped at ``n_envs`` and the cores).
    ``env_options``: the task options of ``gym.make`` plus ``render_mode`` and
    ``max_episode_steps``; episodes end where ``episode_duration_s`` and
    ``decision_period_s`` say (as ``gym.make``'s TimeLimit), or earlier at
    ``max_episode_steps``.
    """
    venv = TetherflySB3VecEnv(env_id, n_envs, num_threads=num_threads, **env_options)
    if seed is not None:
        venv.seed(seed)
    return VecMonitor(venv, **(monitor_kwargs or {}))
