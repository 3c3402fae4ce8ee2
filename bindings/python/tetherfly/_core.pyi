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
    "BatchEnv",
    "PHASE_NAMES",
    "AUTORESET_MODES",
]

TASK_IDS: list[str]
REWARD_TERM_NAMES: list[str]
TERMINATION_CAUSES: list[str]
PHASE_NAMES: list[str]
AUTORESET_MODES: list[str]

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

@final
class BatchEnv:
    """N task environments stepped in one call on a dedicated thread pool.

    Sub-env i is seeded ``seed + i``; ``autoreset_mode`` is ``"NextStep"``, ``"SameStep"`` or
    ``"Disabled"`` (gymnasium's ``AutoresetMode`` values). The output arrays (``obs``,
    ``rewards``, ...) are allocated once and overwritten by every ``reset``/``step``: copy what
    must outlive the next call. Pickles as its constructor arguments (a fresh batch).
    """

    def __new__(
        cls,
        config_json: str,
        num_envs: int,
        seed: int,
        num_threads: int | None = None,
        autoreset_mode: str = "NextStep",
        max_episode_steps: int | None = None,
    ) -> BatchEnv: ...
    def reset(
        self,
        seed: int | npt.NDArray[np.uint64] | None = None,
        mask: npt.NDArray[np.bool_] | None = None,
    ) -> None:
        """Resets the sub-envs where `mask` is true (all if None) and writes their first
        observations into `obs`. `seed`: an int (sub-env i gets `seed + i`), a uint64 array
        (n,) of per-env seeds, or None (each continues its own seed sequence)."""
    def step(
        self,
        actions: npt.NDArray[np.float32] | npt.NDArray[np.float64],
        reset_seeds: npt.NDArray[np.uint64] | None = None,
    ) -> None:
        """Steps every sub-env with its row of `actions` (float32 or float64, shape (n, 3)) and
        writes the results into the output arrays. `reset_seeds` (uint64 (n,)), if given,
        seeds this step's autoresets."""
    def predict_reference(
        self,
        obs: npt.NDArray[np.float32],
        state: npt.NDArray[np.float64] | None = None,
        episode_start: npt.NDArray[np.bool_] | None = None,
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float64]]:
        """The reference policy of this task for observations float32 (m, obs_dim), on the batch's
        thread pool; as `ReferencePolicy.predict`: (actions float32 (m, 3), state float64 (m, 3))."""
    def render_state(self, index: int) -> dict[str, Any]:
        """What a viewer needs to draw sub-env `index` (as `TaskEnv.render_state()`)."""
    @property
    def obs(self) -> npt.NDArray[np.float32]:
        """(n, obs_dim): the observations after the last call (reset ones where autoreset)."""
    @property
    def rewards(self) -> npt.NDArray[np.float64]: ...
    @property
    def terminated(self) -> npt.NDArray[np.bool_]: ...
    @property
    def truncated(self) -> npt.NDArray[np.bool_]: ...
    @property
    def reward_terms(self) -> npt.NDArray[np.float64]:
        """(n, len(REWARD_TERM_NAMES)), in that order; zeros on a NextStep reset step."""
    @property
    def termination(self) -> npt.NDArray[np.int8]:
        """Index in TERMINATION_CAUSES, -1 for none."""
    @property
    def t_s(self) -> npt.NDArray[np.float64]: ...
    @property
    def phase(self) -> npt.NDArray[np.uint8]:
        """Phase code (0 waiting_on_slide, 1 climb, 2 transition, 3 figure_eight)."""
    @property
    def active_zone(self) -> npt.NDArray[np.int8]: ...
    @property
    def autoreset(self) -> npt.NDArray[np.bool_]:
        """NextStep: reset in this step (action ignored, no infos); SameStep: ended in this step
        and reset (`final_obs` valid); Disabled: always False."""
    @property
    def final_obs(self) -> npt.NDArray[np.float32]:
        """(n, obs_dim), SameStep: the last observation of the episodes that ended this step."""
    @property
    def num_envs(self) -> int: ...
    @property
    def num_threads(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def autoreset_mode(self) -> str:
        """One of "NextStep", "SameStep", "Disabled" (gymnasium's `AutoresetMode` values)."""
    @property
    def max_episode_steps(self) -> int:
        """The truncation step: the task's, or the constructor's `max_episode_steps` if earlier."""
    def config(self) -> str:
        """The validated TaskParams JSON."""
    def __getnewargs__(self) -> tuple[str, int, int, int | None, str, int | None]: ...
    def __getstate__(self) -> tuple[str, int, int, int | None, str, int | None]: ...
    def __setstate__(self, state: tuple[str, int, int, int | None, str, int | None]) -> None: ...
