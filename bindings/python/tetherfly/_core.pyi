"""Type stub of the compiled module ``tetherfly._core`` (crate ``bindings/``).

The contract is ``docs/bindings-api.md``; the task rules are in the Rust core
(``env-core/src/task``) and described in ``docs/tasks.md``.
"""

from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "TetherflyError",
    "ParameterError",
    "SimulationError",
    "TASK_IDS",
    "REWARD_TERM_NAMES",
    "TERMINATION_CAUSES",
    "task_config",
    "mission_config",
    "simulate",
    "TaskEnv",
    "ReferencePolicy",
]

TASK_IDS: list[str]
REWARD_TERM_NAMES: list[str]
TERMINATION_CAUSES: list[str]

class TetherflyError(ValueError):
    """Base of every tetherfly error (a ValueError)."""

class ParameterError(TetherflyError):
    """A parameter or option outside its allowed values; the message names field, value and range."""

class SimulationError(TetherflyError):
    """A numerical failure of the simulation (or an internal error)."""

def task_config(task_id: str, options_json: str) -> str:
    """The full TaskParams JSON of a registered id with the keyword options applied, validated."""

def mission_config(options_json: str) -> str:
    """The full MissionParams JSON with simulate()'s options applied, validated."""

def simulate(config_json: str, seed: int) -> dict[str, Any]:
    """The paper's mission in closed loop: columns, phase_names, events, metrics."""

@final
class TaskEnv:
    """One environment instance (its RNG and its simulation).

    Pickles as (config, seed): unpickling builds a fresh instance, so the episode in progress
    restarts at the next reset().
    """

    def __new__(cls, config_json: str, seed: int) -> TaskEnv: ...
    def reset(self, seed: int | None = None) -> npt.NDArray[np.float32]:
        """Starts a new episode; ``seed=None`` continues the instance's seed sequence."""
    def step(
        self, action: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """One decision: (obs, reward, terminated, truncated, info)."""
    def observation_names(self) -> list[tuple[str, str]]:
        """(name, unit) of each observation component, in order."""
    def observation_low(self) -> npt.NDArray[np.float32]: ...
    def observation_high(self) -> npt.NDArray[np.float32]: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def max_episode_steps(self) -> int:
        """Decisions per episode before truncation: ceil(episode_duration_s / decision_period_s)."""
    def action_names(self) -> list[tuple[str, str]]:
        """(name, unit) of the three action components (the physical values -1..1 maps to)."""
    def render_state(self) -> dict[str, Any]:
        """What a viewer needs to draw the current instant."""
    def config(self) -> str:
        """The validated TaskParams JSON."""
    def __getnewargs__(self) -> tuple[str, int]: ...
    def __getstate__(self) -> tuple[str, int]: ...
    def __setstate__(self, state: tuple[str, int]) -> None: ...

@final
class ReferencePolicy:
    """The paper's controller as a policy on the task's observation."""

    def __new__(cls, config_json: str) -> ReferencePolicy: ...
    @property
    def obs_dim(self) -> int: ...
    def predict(
        self,
        obs: npt.NDArray[np.float32],
        state: npt.NDArray[np.float64] | None = None,
        episode_start: npt.NDArray[np.bool_] | None = None,
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float64]]:
        """(actions float32 (N, 3), state float64 (N, 3)) for observations float32 (N, obs_dim)."""
