"""Ray RLlib (new API stack) on tetherfly's native vector environment.

Each RLlib env runner steps one native batch (``tetherfly.vector``: M sub-envs in one Rust call,
on a thread pool sized to the runner's CPUs) instead of RLlib's own vectorisation of M single
environments: ``gym_env_vectorize_mode="vector_entry_point"``, NEXT_STEP autoreset (what RLlib's
``SingleAgentEnvRunner`` expects).

>>> import ray
>>> from tetherfly import rllib
>>> ray.init()  # doctest: +SKIP
>>> config = rllib.ppo_config(env_config={"wind": "calm"}, num_env_runners=2)  # doctest: +SKIP
>>> algo = config.build_algo()  # doctest: +SKIP
>>> result = algo.train()  # doctest: +SKIP

``env_config`` holds the task options of ``gym.make`` (validated on the driver by
:func:`validate_env_config`, with ``gym.make``'s error) plus ``num_threads``, the Rust thread
pool of each runner (:func:`ppo_config` sets it to ``num_cpus_per_env_runner`` unless given).

Seeds: RLlib resets env runner w (1..K; 0 is the driver's local runner) once, with the seed
``config.seed + w`` (``EnvRunner.__init__``; evaluation runners add 10**6), and lets later
episodes follow from that reset. The native batch would give its sub-env i the seed
``seed + i``, so runner 1's sub-env 1 and runner 2's sub-env 0 would draw the same seed and,
episode after episode, the same winds and starts. The env this module builds therefore resets
its M sub-envs with ``(config.seed + w) * M + i`` (:func:`batch_seed`): disjoint across runners,
and reproducible with ``gym.make_vec(..., num_envs=M).reset(seed=(config.seed + w) * M)``.

Ray is an optional dependency (``pip install "tetherfly[rllib]"``); this module imports without
it and raises an ``ImportError`` naming the extra when a function that needs Ray is called.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper

from tetherfly import _core
from tetherfly._config import (
    COORDINATED_FIGURE_EIGHT_ID,
    FIGURE_EIGHT_ID,
    TAKEOFF_FIGURE_EIGHT_ID,
    task_config,
)
from tetherfly._core import ParameterError
from tetherfly.policy import BatchPolicy

if TYPE_CHECKING:
    from ray.rllib.algorithms.ppo import PPOConfig

#: The ids registered with Ray's env registry (under the same names as in gymnasium's).
ENV_IDS = (FIGURE_EIGHT_ID, TAKEOFF_FIGURE_EIGHT_ID, COORDINATED_FIGURE_EIGHT_ID)
#: The message of the :class:`MissingExtraError` raised when Ray RLlib is missing.
RAY_MISSING = (
    'tetherfly.rllib needs Ray RLlib, which is not installed: pip install "tetherfly[rllib]"'
)
#: ``env_config`` keys that configure each runner's batch rather than the task.
RUNNER_KEYS = ("num_threads",)
#: ``env_config`` keys that RLlib or this module set: a user's value would be ignored or break
#: the sampler, so they are rejected.
RESERVED_KEYS = {
    "num_envs": "set by num_envs_per_env_runner",
    "autoreset_mode": "RLlib's sampler needs NEXT_STEP, the only mode used here",
    "max_episode_steps": "episodes end at episode_duration_s; change it (or decision_period_s)",
}
#: Marker file of an RLlib checkpoint directory (``Checkpointable.save_to_path``).
CHECKPOINT_MARKER = "rllib_checkpoint.json"


class MissingExtraError(ImportError):
    """Ray RLlib is not installed (the ``rllib`` extra)."""


def _require_ray() -> None:
    try:
        import ray.rllib  # noqa: F401
    except ImportError as err:
        raise MissingExtraError(RAY_MISSING) from err


# -- env_config and the env creator ------------------------------------------------------------


def split_env_config(env_config: dict[str, Any] | None) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(task options, runner options)`` of an ``env_config``; a reserved key raises
    :class:`tetherfly.ParameterError`."""
    config = dict(env_config or {})
    for key, why in RESERVED_KEYS.items():
        if key in config:
            raise ParameterError(f"env_config: {key!r} cannot be set ({why})")
    runner = {k: config.pop(k) for k in RUNNER_KEYS if k in config}
    threads = runner.get("num_threads")
    if threads is not None and (
        not isinstance(threads, int) or isinstance(threads, bool) or threads < 1
    ):
        raise ParameterError(f"env_config: num_threads must be a positive int, got {threads!r}")
    return config, runner


def validate_env_config(env_id: str, env_config: dict[str, Any] | None) -> str:
    """The validated task configuration (``TaskParams`` JSON) of ``env_config``: raises
    :class:`tetherfly.ParameterError` with ``gym.make``'s message for an unknown option or a bad
    value. Call it on the driver, before building an algorithm, so that the error does not
    surface inside a remote env runner's traceback (:func:`ppo_config` does)."""
    if env_id not in ENV_IDS:
        raise ParameterError(f"env: unknown id {env_id!r}; allowed: {', '.join(ENV_IDS)}")
    options, _ = split_env_config(env_config)
    return task_config(env_id, options)


def batch_seed(runner_seed: int, num_envs: int) -> int:
    """The seed of the native batch of a runner that RLlib resets with ``runner_seed``: its
    sub-env i gets ``runner_seed * num_envs + i`` (the batch's ``seed + i`` rule)."""
    return runner_seed * num_envs


class RunnerSeeds(VectorWrapper):
    """Maps RLlib's per-runner reset seed to disjoint sub-env seeds (:func:`batch_seed`)."""

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        if seed is not None:
            seed = batch_seed(int(seed), self.num_envs)
        return self.env.reset(seed=seed, options=options)


def make_env(env_id: str, env_config: dict[str, Any]) -> VectorEnv:
    """The env creator registered with Ray: the native vector env of ``env_id`` with
    ``env_config["num_envs"]`` sub-envs (RLlib adds the key), built by ``gym.make_vec`` in
    NEXT_STEP autoreset mode; episodes end where ``episode_duration_s`` and
    ``decision_period_s`` say, as ``gym.make``'s TimeLimit. (Unpickling
    it in a worker imports ``tetherfly``, which registers the gymnasium ids there.)"""
    config = dict(env_config)
    # The batch checks the count (an int in [1, _core.MAX_NUM_ENVS], named num_envs).
    num_envs = config.pop("num_envs", 1)
    options, runner = split_env_config(config)
    env = gym.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode=AutoresetMode.NEXT_STEP,
        **runner,
        **options,
    )
    return RunnerSeeds(env)


def register(env_ids: tuple[str, ...] = ENV_IDS) -> None:
    """Registers ``env_ids`` with Ray's env registry (``ray.tune.registry.register_env``) under
    the gymnasium names: gymnasium's registry does not reach Ray's worker processes."""
    _require_ray()
    from ray.tune.registry import register_env

    for env_id in env_ids:
        if env_id not in ENV_IDS:
            raise ParameterError(f"env: unknown id {env_id!r}; allowed: {', '.join(ENV_IDS)}")
        register_env(env_id, functools.partial(make_env, env_id))


# -- the PPO configuration ---------------------------------------------------------------------


def ppo_config(
    env_id: str = FIGURE_EIGHT_ID,
    env_config: dict[str, Any] | None = None,
    *,
    num_env_runners: int = 2,
    num_envs_per_env_runner: int = 8,
    num_cpus_per_env_runner: int = 1,
    seed: int | None = 0,
    model_config: dict[str, Any] | None = None,
    training: dict[str, Any] | None = None,
) -> PPOConfig:
    """A PPO configuration (new API stack) on ``env_id``'s native vector env: ``env_config``
    validated here (:func:`validate_env_config`), K runners of M sub-envs each, the Rust thread
    pool of each runner sized to its ``num_cpus_per_env_runner``, ``seed`` as RLlib's
    ``config.seed`` (see the module doc), ``model_config`` for ``DefaultModelConfig`` (e.g.
    ``{"fcnet_hiddens": [64, 64]}``) and ``training`` for ``PPOConfig.training``.

    Actions are neither normalised nor clipped by RLlib (``normalize_actions=False``,
    ``clip_actions=False``): the action space is [-1, 1] already, so normalising is the identity
    up to float rounding, and the env clips finite actions itself; this way the actions stored
    in RLlib's episodes are exactly those the env received, and episodes can be replayed.

    The algorithm is RLlib's PPO with relative checkpoint paths made absolute
    (``tetherfly._rllib_ppo``: ``algo.save_to_path("runs/ckpt")`` works; RLlib's own refuses
    a path without a URI scheme).
    """
    _require_ray()
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    from tetherfly._rllib_ppo import PPO

    validate_env_config(env_id, env_config)
    n = num_envs_per_env_runner
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= _core.MAX_NUM_ENVS:
        raise ParameterError(
            f"num_envs_per_env_runner: expected an int in [1, {_core.MAX_NUM_ENVS}] (the "
            f"num_envs of each runner's native batch), got {n!r}"
        )
    if num_cpus_per_env_runner < 1:
        raise ParameterError(
            f"num_cpus_per_env_runner must be >= 1, got {num_cpus_per_env_runner!r}"
        )
    register((env_id,))
    env_config = {"num_threads": num_cpus_per_env_runner, **(env_config or {})}
    config = (
        PPOConfig(algo_class=PPO)
        .environment(env_id, env_config=env_config, normalize_actions=False, clip_actions=False)
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs_per_env_runner,
            num_cpus_per_env_runner=num_cpus_per_env_runner,
            gym_env_vectorize_mode="vector_entry_point",
        )
        .debugging(seed=seed)
    )
    if model_config:
        config = config.rl_module(model_config=DefaultModelConfig(**model_config))
    if training:
        config = config.training(**training)
    return config


# -- checkpoints as policies of the benchmark --------------------------------------------------


def is_checkpoint(path: str | Path) -> bool:
    """Whether ``path`` is an RLlib checkpoint directory (no Ray needed to tell)."""
    return (Path(path) / CHECKPOINT_MARKER).is_file()


def module_path(checkpoint: str | Path) -> Path:
    """The RLModule inside an algorithm checkpoint: the learner's ``default_policy``."""
    return Path(checkpoint) / "learner_group" / "learner" / "rl_module" / "default_policy"


def load_policy(checkpoint: str | Path) -> tuple[BatchPolicy, str]:
    """``(batched policy, label)`` of an RLlib algorithm checkpoint (``save_to_path`` of an
    algorithm of :func:`ppo_config`), for ``tetherfly.benchmark``: the deterministic action
    (the mean of PPO's Gaussian) of the module's inference pass, on the observation entries the
    module was trained on (the benchmark observes the ground station too; the policy sees the
    first ones, as for SB3 models). The configuration of :func:`ppo_config` has no observation
    connectors, so the raw observation is the module's input."""
    # Absolute: RLlib's pyarrow filesystem refuses a relative path ("URI has empty scheme").
    path = Path(checkpoint).resolve()
    if not is_checkpoint(path) or not module_path(path).is_dir():
        raise ParameterError(
            f"policy: {str(path)!r} is not an RLlib algorithm checkpoint (expected "
            f"{CHECKPOINT_MARKER} and learner_group/learner/rl_module/default_policy in it)"
        )
    _require_ray()
    import torch
    from ray.rllib.core.columns import Columns
    from ray.rllib.core.rl_module.rl_module import RLModule

    module = RLModule.from_checkpoint(module_path(path))
    module.eval()
    obs_dim = int(module.observation_space.shape[0])
    dist_cls = module.get_inference_action_dist_cls()

    def act(obs: np.ndarray, state: Any, start: np.ndarray) -> tuple[np.ndarray, Any]:
        batch = {Columns.OBS: torch.from_numpy(np.ascontiguousarray(obs[:, :obs_dim]))}
        with torch.no_grad():
            out = module.forward_inference(batch)
            dist = dist_cls.from_logits(out[Columns.ACTION_DIST_INPUTS]).to_deterministic()
            actions = dist.sample().numpy()
        return np.asarray(actions, dtype=np.float32), state

    # The module's spaces, for the benchmark's check that they fit the task.
    act.observation_space = module.observation_space  # type: ignore[attr-defined]
    act.action_space = module.action_space  # type: ignore[attr-defined]
    return act, f"rllib:{run_name(path)}"


def run_name(checkpoint: str | Path) -> str:
    """A name of a checkpoint that tells runs apart: ``<run>-<checkpoint>`` for the
    ``<run>/checkpoints/<checkpoint>`` layout of ``baselines/train_rllib.py`` (every run's
    last one is ``final``), the directory's name otherwise."""
    path = Path(checkpoint).resolve()
    if path.parent.name == "checkpoints" and path.parent.parent.name:
        return f"{path.parent.parent.name}-{path.name}"
    return path.name
