"""The paper's controller as a policy with the Stable-Baselines3 ``predict`` signature.

The controller runs in Rust (``tetherfly._core.ReferencePolicy``) on the task's observation only:
it sees what the agent sees, nothing of the simulator's internal state. Its high level keeps a
small state per environment (phase, active target, turn latch; in the landing tasks the landing
guidance's memory too), carried in the ``state`` array that ``predict`` takes and returns, like
a recurrent SB3 policy's hidden state.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from tetherfly import _core
from tetherfly._core import ParameterError

__all__ = ["STATE_DIM", "BatchPolicy", "ReferencePolicy"]

#: Width of the controller state per environment: the paper's high level (phase code, target
#: code, turn-latch code), then the landing guidance's memory (zeros before a landing order).
STATE_DIM = _core.POLICY_STATE_DIM

#: A batched policy, as the benchmark and the RLlib adapter run them: ``(obs (n, obs_dim),
#: state, episode_start (n,)) -> (actions (n, 3), state)``; ``state`` is the policy's own (None
#: at the start), ``episode_start[i]`` true where sub-env i starts an episode.
BatchPolicy = Callable[[np.ndarray, Any, np.ndarray], tuple[np.ndarray, Any]]


def _config_json_of(env: Any) -> str:
    """The task configuration JSON of an environment, a VecEnv, or a JSON string."""
    if isinstance(env, str):
        return env
    unwrapped = getattr(env, "unwrapped", None)
    config = getattr(unwrapped, "config_json", None)
    if isinstance(config, str):
        return config
    # Stable-Baselines3 VecEnv (DummyVecEnv, SubprocVecEnv, VecMonitor, ...): ask sub-env 0.
    get_attr = getattr(env, "get_attr", None)
    if callable(get_attr):
        configs = get_attr("config_json")
        if len(set(configs)) != 1:
            raise ParameterError("env: the sub-environments have different configurations")
        return str(configs[0])
    raise ParameterError(
        f"env: expected a tetherfly environment, a VecEnv of them or a config JSON string, "
        f"got {type(env).__name__}"
    )


class ReferencePolicy:
    """The paper's hierarchical controller (Sec. III-B, Table II) as a policy.

    ``ReferencePolicy(env)`` takes the environment's configuration (action mode, decision
    period, targets, controller parameters) from ``env`` (a tetherfly ``gym.Env``, wrapped or not,
    or an SB3 VecEnv of them). Use it like an SB3 model::

        policy = ReferencePolicy(env)
        obs, _ = env.reset(seed=0)
        state = None
        action, state = policy.predict(obs, state)

    or with ``stable_baselines3.common.evaluation.evaluate_policy(policy, env)``.
    """

    def __init__(self, env: Any) -> None:
        self.config_json = _config_json_of(env)
        self._core = _core.ReferencePolicy(self.config_json)

    def predict(
        self,
        observation: np.ndarray,
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Actions for one observation (shape ``(obs_dim,)``) or a batch (``(n, obs_dim)``).

        Returns ``(actions, state)``: actions of shape ``(k,)`` or ``(n, k)`` (k = 3, or 4 in a
        coordinated task; float32, in [-1, 1]) and the controller state ``(n, 3)`` (``(1, 3)``
        for one observation) to pass back on the next call. ``state=None`` or
        ``episode_start[i]`` true starts env ``i``'s controller afresh. The controller is
        deterministic; ``deterministic`` is accepted for compatibility and ignored.
        """
        del deterministic
        obs = np.asarray(observation, dtype=np.float32)
        single = obs.ndim == 1
        batch = np.ascontiguousarray(obs[None, :] if single else obs)
        if batch.ndim != 2:
            raise ValueError(
                f"expected observation of shape (obs_dim,) or (n, obs_dim), got shape {obs.shape}"
            )
        n = batch.shape[0]
        core_state = None
        if state is not None:
            core_state = np.ascontiguousarray(
                np.asarray(state, dtype=np.float64).reshape(n, STATE_DIM)
            )
        starts = None
        if episode_start is not None:
            starts = np.ascontiguousarray(np.asarray(episode_start, dtype=bool).reshape(n))
        actions, new_state = self._core.predict(batch, core_state, starts)
        actions = np.asarray(actions, dtype=np.float32)
        return (actions[0] if single else actions), np.asarray(new_state, dtype=np.float64)

    def __repr__(self) -> str:
        return "ReferencePolicy(<the paper's controller>)"
