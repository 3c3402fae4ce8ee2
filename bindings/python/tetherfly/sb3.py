"""A native Stable-Baselines3 ``VecEnv`` over ``tetherfly._core.BatchEnv``.

>>> from stable_baselines3 import PPO
>>> from tetherfly.sb3 import make_vec_env
>>> venv = make_vec_env("tetherfly/FigureEight-v0", 8, seed=0)
>>> model = PPO("MlpPolicy", venv).learn(2048)  # doctest: +SKIP

The batch steps in one Rust call with the GIL released, with same-step autoreset (SB3's
semantics: a finished sub-env's observation is already the reset one, its last one is in
``infos[i]["terminal_observation"]``). Every array returned is a fresh copy: SB3 keeps the last
observations across steps and adds to the rewards in place, so the core's reused buffers must
never reach it. Seeding reproduces ``DummyVecEnv`` over ``gym.make`` environments.

This module imports ``stable_baselines3``; ``import tetherfly`` does not.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from tetherfly import _core
from tetherfly._core import ParameterError
from tetherfly.vector import SeedStreams, predict_reference, task_config_json

try:
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor
    from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices
except ImportError as err:  # pragma: no cover - depends on the installation
    raise ImportError(
        "tetherfly.sb3 needs stable-baselines3: pip install 'tetherfly[baselines]'"
    ) from err

__all__ = ["TetherflyVecEnv", "make_vec_env"]


class TetherflyVecEnv(VecEnv):
    """N tetherfly environments of ``env_id`` as one SB3 ``VecEnv`` (spaces: the single env's).

    ``get_attr``/``set_attr``/``env_method`` act on the batch, whose attributes all sub-envs
    share (``config_json``, ``env_id``, ``render_mode``, ...): ``get_attr`` returns the value
    once per requested index, ``set_attr`` sets it for all sub-envs at once.
    """

    def __init__(
        self,
        env_id: str,
        num_envs: int,
        *,
        num_threads: int | None = None,
        max_episode_steps: int | None = None,
        **options: Any,
    ) -> None:
        self.env_id = env_id
        #: The full task configuration (``TaskParams`` JSON), as the single env's.
        self.config_json: str = task_config_json(env_id, options)
        self._core = _core.BatchEnv(
            self.config_json, num_envs, 0, num_threads, "SameStep", max_episode_steps
        )
        self.num_threads: int = self._core.num_threads
        self.max_episode_steps: int = self._core.max_episode_steps
        # VecEnv.__init__ reads it through get_attr.
        self.render_mode: str | None = None
        probe = _core.TaskEnv(self.config_json, 0)
        observation_space = spaces.Box(
            low=probe.observation_low(), high=probe.observation_high(), dtype=np.float32
        )
        action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        super().__init__(self._core.num_envs, observation_space, action_space)
        self._streams = SeedStreams(self.num_envs)
        self._actions = np.zeros((self.num_envs, 3), dtype=np.float32)

    def reset(self) -> np.ndarray:
        """Resets every sub-env, with the seeds of ``seed()`` if it was called since the last
        reset (sub-env i: ``seed + i``), else each from its own generator."""
        if any(self._options):
            raise ParameterError(
                "reset options are not accepted: configure the task with keyword options of "
                "make_vec_env"
            )
        mask = np.ones(self.num_envs, dtype=np.bool_)
        self._core.reset(self._streams.seeds_for_reset(self._seeds, mask))
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._core.obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        a = np.asarray(actions, dtype=np.float32)
        if a.shape != (self.num_envs, 3):
            raise ValueError(f"expected actions of shape ({self.num_envs}, 3), got {a.shape}")
        self._actions = a

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        core = self._core
        core.step(self._actions, self._streams.next_seeds)
        self._streams.consumed(core.autoreset)
        terminated, truncated = core.terminated, core.truncated
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{"TimeLimit.truncated": False} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            info = infos[i]
            info["terminal_observation"] = core.final_obs[i].copy()
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            code = int(core.termination[i])
            info["termination"] = _core.TERMINATION_CAUSES[code] if code >= 0 else None
            self.reset_infos[i] = {}
        # astype and | allocate: fresh arrays every step.
        return core.obs.copy(), core.rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        """Nothing to release (the batch's threads end with the object)."""

    def predict_reference(
        self,
        obs: np.ndarray,
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The paper's controller for a batch of observations, on this env's thread pool:
        ``(actions (n, 3), state (n, 3))`` as ``tetherfly.ReferencePolicy.predict``."""
        return predict_reference(self._core, obs, state, episode_start)

    # -- attribute access (the sub-envs share the batch's attributes) --------------------------

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        if sorted(self._indices(indices)) != list(range(self.num_envs)):
            raise ParameterError(
                f"set_attr({attr_name!r}): the sub-envs share their attributes; set it for all "
                "(indices=None)"
            )
        setattr(self, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        method = getattr(self, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[Any], indices: VecEnvIndices = None) -> list[bool]:
        # The sub-envs are not gymnasium objects: no gymnasium wrapper sits on them.
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]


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
    ``make_vec_env``). ``num_threads``: the batch's thread pool (default: the machine's cores).
    ``env_options``: the task options of ``gym.make``; the time limit is the registered
    ``max_episode_steps`` unless given.
    """
    import gymnasium

    spec = gymnasium.spec(env_id)
    env_options.setdefault("max_episode_steps", spec.max_episode_steps)
    venv = TetherflyVecEnv(env_id, n_envs, num_threads=num_threads, **env_options)
    if seed is not None:
        venv.seed(seed)
    return VecMonitor(venv, **(monitor_kwargs or {}))
