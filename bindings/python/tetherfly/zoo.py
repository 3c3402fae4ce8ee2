"""rl-baselines3-zoo on tetherfly's native batch.

rl-zoo trains from hyperparameter files keyed by env id, with its own callbacks (evaluation,
checkpoints, SB3's progress bar), ``VecNormalize`` statistics, tensorboard and optuna:

    python -m rl_zoo3.train --algo ppo --env tetherfly/FigureEight-v1 \\
        --gym-packages tetherfly --conf-file baselines/hyperparams/ppo.yml
    python -m rl_zoo3.enjoy --algo ppo --env tetherfly/FigureEight-v1 \\
        --gym-packages tetherfly -f logs --no-render

The zoo builds its environments as a ``DummyVecEnv`` of ``gym.make`` environments (its
``--vec-env`` offers dummy and subproc only). tetherfly's hyperparameter files name
:func:`native_vec_env` as the ``vec_env_wrapper``, the zoo's hook applied right after that
``DummyVecEnv`` is built, for training, evaluation and ``enjoy`` alike: it replaces the
``DummyVecEnv`` by the native SB3 VecEnv (``tetherfly.sb3``: all sub-envs in one Rust call)
with the same id, task options, number of environments, seeds and monitor file, so the rest of
the zoo (``VecNormalize``, callbacks, saving) runs on the native batch unchanged. Thread count
of the batch: ``vec_env_wrapper: [{tetherfly.zoo.native_vec_env: {num_threads: 2}}]``.

Domain randomisation in a zoo training: the hyperparameter entry's ``callback:
[{tetherfly.zoo.DomainRandomization: {share: 0.6, ...}}]`` (:class:`DomainRandomization`).

This module imports ``stable_baselines3``; ``import tetherfly`` does not.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecMonitor

from tetherfly._core import ParameterError
from tetherfly.envs import TetherflyEnv
from tetherfly.randomization import EpisodeDistribution
from tetherfly.sb3 import TetherflySB3VecEnv

__all__ = ["DomainRandomization", "native_vec_env"]

#: Wrappers that ``gym.make`` and the zoo's ``make_vec_env`` put on each environment, which the
#: native batch does itself (time limit, order checks) or :func:`native_vec_env` carries over
#: (``Monitor`` -> ``VecMonitor``), as (module, class name). By name, because importing
#: ``rl_zoo3`` replaces ``gymnasium.wrappers.TimeLimit`` by a subclass of its own
#: (``rl_zoo3.gym_patches``): an environment made before that import has the original.
_TIME_LIMIT = ("gymnasium.wrappers.common", "TimeLimit")
_REPLACED_WRAPPERS = {
    _TIME_LIMIT,
    ("gymnasium.wrappers.common", "OrderEnforcing"),
    ("gymnasium.wrappers.common", "PassiveEnvChecker"),
    (Monitor.__module__, Monitor.__qualname__),
}


def _is_one_of(layer: Any, classes: set[tuple[str, str]]) -> bool:
    return any((c.__module__, c.__qualname__) in classes for c in type(layer).__mro__)


def native_vec_env(venv: VecEnv, num_threads: int | None = None) -> VecEnv:
    """The native SB3 VecEnv that stands for ``venv``, a ``DummyVecEnv`` of tetherfly
    environments made by rl-zoo (or SB3's ``make_vec_env``), which is closed.

    Carried over: the env id, the task options and render mode of ``gym.make`` (the zoo's
    ``env_kwargs``), the number of environments, a shorter ``max_episode_steps`` if one was
    given, the seeds stored for the first reset (``seed + i``), and each sub-env's
    ``Monitor`` as one ``VecMonitor`` writing rank 0's monitor file with the same
    ``info_keywords`` (the other ranks' files, which hold no episode yet, are removed).
    ``num_threads``: the batch's Rust threads (default: the machine's cores).

    Raises :class:`tetherfly.ParameterError` for a ``venv`` it cannot stand for: not a
    ``DummyVecEnv`` (the native batch replaces worker processes, so use ``--vec-env dummy``,
    the zoo's default), environments that are not tetherfly's or differ in configuration, or
    a wrapper other than ``gym.make``'s and ``Monitor`` (a zoo ``env_wrapper``: the native
    batch has no per-env wrappers; wrap the VecEnv with a ``vec_env_wrapper`` after this one).
    """
    if not isinstance(venv, DummyVecEnv):
        raise ParameterError(
            f"native_vec_env: expected the DummyVecEnv the zoo builds, got "
            f"{type(venv).__name__}; use --vec-env dummy (the native batch steps every "
            "sub-env in one Rust call, no worker process)"
        )
    envs: list[gym.Env[Any, Any]] = list(venv.envs)
    monitors = [_check_wrappers(env, rank) for rank, env in enumerate(envs)]
    first = envs[0].unwrapped
    assert isinstance(first, TetherflyEnv)
    for rank, env in enumerate(envs[1:], start=1):
        other = env.unwrapped
        assert isinstance(other, TetherflyEnv)
        if other.config_json != first.config_json or other.render_mode != first.render_mode:
            raise ParameterError(
                f"native_vec_env: sub-env {rank} is configured differently from sub-env 0; "
                "the native batch runs one configuration"
            )
    env_id = first.spec.id if first.spec is not None else first.TASK_ID
    native = TetherflySB3VecEnv(
        env_id,
        len(envs),
        num_threads=num_threads,
        # gym.make's own TimeLimit is the task's; a max_episode_steps given to gym.make adds
        # a shorter one, which the batch applies as its own.
        max_episode_steps=min(_time_limits(envs[0]), default=None),
        render_mode=first.render_mode,
        **first.options,
    )
    # The seeds that make_vec_env stored for the first reset (VecEnv.seed: seed + i).
    native._seeds = list(venv._seeds)
    filenames = [
        m.results_writer.file_handler.name if m is not None and m.results_writer else None
        for m in monitors
    ]
    info_keywords = monitors[0].info_keywords if monitors[0] is not None else ()
    venv.close()
    for name in filenames[1:]:
        if name is not None and _holds_no_episode(name):
            os.remove(name)
    return VecMonitor(native, filename=filenames[0], info_keywords=info_keywords)


def _check_wrappers(env: gym.Env[Any, Any], rank: int) -> Monitor | None:
    """The ``Monitor`` around sub-env ``rank`` (None without one); raises for any wrapper the
    native batch cannot stand for, or an environment that is not tetherfly's."""
    monitor = None
    layer: Any = env
    while isinstance(layer, gym.Wrapper):
        if not _is_one_of(layer, _REPLACED_WRAPPERS):
            raise ParameterError(
                f"native_vec_env: sub-env {rank} is wrapped in {type(layer).__name__}, which "
                "the native batch cannot apply per sub-env; drop the zoo's env_wrapper or use "
                "a vec_env_wrapper after native_vec_env"
            )
        if isinstance(layer, Monitor):
            monitor = layer
        layer = layer.env
    if not isinstance(layer, TetherflyEnv):
        raise ParameterError(
            f"native_vec_env: sub-env {rank} is a {type(layer).__name__}, not a tetherfly "
            "environment"
        )
    return monitor


def _time_limits(env: gym.Env[Any, Any]) -> list[int]:
    """The ``max_episode_steps`` of every ``TimeLimit`` around ``env``."""
    steps = []
    layer: Any = env
    while isinstance(layer, gym.Wrapper):
        if _is_one_of(layer, {_TIME_LIMIT}):
            steps.append(int(layer._max_episode_steps))
        layer = layer.env
    return steps


def _holds_no_episode(path: str) -> bool:
    """Whether a monitor file has its two header lines only."""
    with open(path) as f:
        return sum(1 for _ in f) <= 2


class DomainRandomization(BaseCallback):
    """An SB3 callback that gives each sub-env of the native batch a new episode's options,
    drawn from an :class:`tetherfly.randomization.EpisodeDistribution` (its fields are this
    callback's keywords), whenever one of its episodes ends.

    The batch has already autoreset a sub-env when the step that ended its episode returns, so
    a draw applies from the episode after that one (``set_options`` holds for the next resets):
    each episode still flies one independent draw. The first episodes fly the constructor's
    options. The draws come from a generator seeded by ``seed`` (default: the model's seed), so
    a training run is reproducible from its seed. The training env must be tetherfly's native
    SB3 VecEnv (the zoo's ``native_vec_env``), possibly under ``VecNormalize``/``VecMonitor``.
    """

    def __init__(self, seed: int | None = None, verbose: int = 0, **ranges: Any) -> None:
        super().__init__(verbose)
        try:
            self.distribution = EpisodeDistribution(**ranges)
        except TypeError as e:
            fields = ", ".join(f.name for f in dataclasses.fields(EpisodeDistribution))
            raise ParameterError(f"DomainRandomization: {e}; the ranges are: {fields}") from None
        self.seed = seed

    def _on_training_start(self) -> None:
        venv = self.training_env.unwrapped
        if not isinstance(venv, TetherflySB3VecEnv):
            raise ParameterError(
                "DomainRandomization: the training env must be tetherfly's native SB3 VecEnv "
                f"(tetherfly.zoo.native_vec_env), got {type(venv).__name__}"
            )
        self._venv = venv
        seed = self.seed if self.seed is not None else self.model.seed
        # A stream of its own, apart from the episodes' seeds (seed + i) and SB3's.
        self._rng = np.random.default_rng([0 if seed is None else int(seed), _STREAM])
        self._options = [self.distribution.draw(self._rng) for _ in range(venv.num_envs)]
        venv.set_options(self._options)

    def _on_step(self) -> bool:
        done = np.flatnonzero(self.locals["dones"])
        if done.size:
            for i in done:
                self._options[i] = self.distribution.draw(self._rng)
            self._venv.set_options(self._options)
        return True


#: The draws' stream id, next to the seed (numpy's SeedSequence entropy).
_STREAM = 0xD0_4A1
