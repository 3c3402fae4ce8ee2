"""Type stub of the compiled module ``tetherfly._core`` (crate ``bindings/``).

The contract is ``docs/bindings-api.md``; the task rules are in the Rust core
(``env-core/src/task``) and described in ``docs/tasks.md``. The batch outputs below are the
core's declaration ``BATCH_OUTPUTS`` (``tests/test_core_schema.py`` checks the two agree).
"""

from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "TetherflyError",
    "ParameterError",
    "SimulationError",
    "TASK_IDS",
    "TASK_OPTION_KEYS",
    "EPISODE_OPTION_KEYS",
    "MISSION_OPTION_KEYS",
    "REWARD_TERM_NAMES",
    "TERMINATION_CAUSES",
    "PHASE_NAMES",
    "ACTION_MODES",
    "PLANTS",
    "WIND_PRESETS",
    "SENSOR_PRESETS",
    "POLICY_STATE_DIM",
    "LANDING_METRIC_NAMES",
    "DEFAULT_MAX_EPISODE_STEPS",
    "TETHER_PRESETS",
    "TELEMETRY_SIGNALS",
    "LINE_SIGNAL",
    "RENDER_SIGNALS",
    "FLIGHT_METRIC_NAMES",
    "MODEL_VERSION",
    "AUTORESET_MODES",
    "MAX_NUM_ENVS",
    "BATCH_OUTPUTS",
    "task_config",
    "task_spec",
    "mission_config",
    "simulate",
    "measure_overhead",
    "simulate_cycle",
    "TaskEnv",
    "TaskState",
    "ReferencePolicy",
    "BatchEnv",
]

#: Registered task ids, in registration order.
TASK_IDS: list[str]
#: The keyword options of the environments (``task_config``'s options).
TASK_OPTION_KEYS: list[str]
#: The options a reset can change for its episode (``TaskEnv.set_episode_options``).
EPISODE_OPTION_KEYS: list[str]
#: The keyword options of ``simulate()`` (``mission_config``'s options).
MISSION_OPTION_KEYS: list[str]
#: The reward terms, in summation order.
REWARD_TERM_NAMES: list[str]
#: Termination causes, by code (``BatchEnv.termination``).
TERMINATION_CAUSES: list[str]
#: Phase names, by code.
PHASE_NAMES: list[str]
#: The values of the ``action_mode`` option.
ACTION_MODES: list[str]
#: The values of the ``plant`` option.
PLANTS: list[str]
#: The wind presets (the ``wind`` option also takes ``"random"`` for the tasks, or a dict).
WIND_PRESETS: list[str]
#: The sensor presets (the ``sensors`` option also takes a dict).
SENSOR_PRESETS: list[str]
#: Columns of the reference policy's state per env.
POLICY_STATE_DIM: int
#: The landing tasks' numeric metrics (``info["landing"]``, the batch's episode summaries).
LANDING_METRIC_NAMES: list[str]
#: The truncation step of each task id with its default options.
DEFAULT_MAX_EPISODE_STEPS: dict[str, int]
#: Named tether presets as overrides of the default ``TetherParams`` (``"2mm"``: the paper's
#: heavier 2 mm line).
TETHER_PRESETS: dict[str, dict[str, float]]
#: The telemetry schema: one dict per signal with ``name``, ``unit``, ``shape`` (``()`` or
#: ``(3,)``), ``kind`` (``"float"``, ``"bool"``, ``"phase"``, ``"target"``), ``doc`` and
#: ``components`` (the component names of a vector).
TELEMETRY_SIGNALS: list[dict[str, Any]]
#: The line's polyline signal (``tether_nodes_xyz_m``, shape ``("k", 3)``).
LINE_SIGNAL: dict[str, Any]
#: The signals of ``render_state()``.
RENDER_SIGNALS: list[str]
#: The flight metrics' names, sorted (keys of ``simulate()["metrics"]``).
FLIGHT_METRIC_NAMES: list[str]
#: The version of the model's numbers (physics, controller, tasks).
MODEL_VERSION: int
#: gymnasium's ``AutoresetMode`` values.
AUTORESET_MODES: list[str]
#: The most sub-envs of one ``BatchEnv`` (``num_envs`` is refused above it).
MAX_NUM_ENVS: int
#: The batch outputs: one dict per output with ``name``, ``dtype`` (numpy's name), ``shape``
#: per sub-env (``()``, ``("obs_dim",)`` or ``(len(REWARD_TERM_NAMES),)``) and ``doc``.
BATCH_OUTPUTS: list[dict[str, Any]]

class TetherflyError(ValueError):
    """Base of every tetherfly error (a ValueError)."""

class ParameterError(TetherflyError):
    """A parameter or option outside its allowed values; the message names field, value and range."""

class SimulationError(TetherflyError):
    """A numerical failure of the simulation (or an internal error)."""

def task_config(task_id: str, options_json: str) -> str:
    """The full TaskParams JSON of a registered id with the keyword options applied, validated."""

def task_spec(config_json: str) -> dict[str, Any]:
    """The spaces and limits of a TaskParams JSON, validated, without building an env: kind,
    action_mode, obs_dim, observation {names, units, low, high}, action {names, units, low,
    high}, max_episode_steps, decision_period_s, episode_duration_s, control_period_s,
    reward_terms, reward_bound (the largest |reward| of a step), termination_causes,
    phase_names, reset_phase, targets_xyz_m."""

def mission_config(options_json: str) -> str:
    """The full MissionParams JSON with simulate()'s options applied, validated."""

def simulate(config_json: str, seed: int) -> dict[str, Any]:
    """The paper's mission in closed loop: columns (the telemetry signals, float64 (N,) or
    (N, 3)), phase_names, events, metrics."""

def measure_overhead(
    config_json: str,
    episodes: int = 7,
    batch_envs: list[int] = ...,
    rounds: int = 5,
    env_steps_per_round: int = 8192,
) -> list[tuple[str, float]]:
    """The task step's, the reset's and the batch's cost against the plant alone, measured in
    one run (``tetherfly_core::bench``): ``[(name, value)]`` with ``task_over_plant``,
    ``reset_over_plant``, ``batch_over_plant_2t`` (256 sub-envs), ``batch_scaling_2t_<n>``,
    the rates and ``same_start_episodes``. ``batch_envs`` defaults to ``[64, 256]``."""

@final
class TaskState:
    """The state of a ``TaskEnv`` (``get_state()``), opaque: its seed sequence, per-episode
    options and episode. In process a copy of the episode; pickled, its log (replayed bit for
    bit by ``set_state``)."""

    def __new__(cls, state_json: str) -> TaskState: ...
    @property
    def has_episode(self) -> bool:
        """Whether the state has an episode (in progress or just ended)."""
    @property
    def steps(self) -> int:
        """Decisions taken in the state's episode (0 without one)."""
    def __reduce__(self) -> tuple[type[TaskState], tuple[str]]: ...
    def to_json(self) -> str:
        """The serialised form (JSON), as pickling writes it."""
    def __copy__(self) -> TaskState: ...
    def __deepcopy__(self, memo: Any, /) -> TaskState: ...

def simulate_cycle(config_json: str, seed: int, landing_order_after_s: float) -> dict[str, Any]:
    """The whole cycle with a landing: as simulate(), plus "landing", the landing report."""

@final
class TaskEnv:
    """One environment instance (its RNG and its simulation).

    Pickles as its constructor arguments and its state (``get_state()``): a copy continues
    the original exactly, mid-episode too. A call while another thread's call on the same env
    runs raises ``TetherflyError``.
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
    def telemetry(self) -> dict[str, Any]:
        """Every telemetry signal now (TELEMETRY_SIGNALS), with the task's guidance."""
    def config(self) -> str:
        """The validated TaskParams JSON."""
    def __getnewargs__(self) -> tuple[str, int]: ...
    def __getstate__(self) -> str:
        """The state (JSON: the episode as its log)."""
    def __setstate__(self, state: str) -> None:
        """Takes over a state of ``__getstate__`` (the episode replayed)."""
    def __deepcopy__(self, memo: Any, /) -> TaskEnv:
        """A copy continuing exactly where this one is (the episode copied)."""
    def get_state(self) -> TaskState:
        """The state now; ``set_state`` sets it back exactly."""
    def set_state(self, state: TaskState) -> None:
        """Sets a ``get_state()`` state back (ParameterError for another configuration, model
        version or format, or anything but a ``TaskState``; this env unchanged)."""
    def set_episode_options(self, options_json: str) -> None:
        """Sets the per-episode options (JSON object of ``EPISODE_OPTION_KEYS``) of the next
        resets, until set again; validated as the constructor's options."""
    def episode_options(self) -> str:
        """The per-episode options in effect for the next resets (JSON)."""
    def episode_config(self) -> str:
        """The parameters of the episode in progress (TaskParams JSON)."""

@final
class ReferencePolicy:
    """The paper's controller as a policy on the task's observation."""

    def __new__(cls, config_json: str) -> ReferencePolicy: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def action_dim(self) -> int:
        """The action's width (4 in a coordinated task)."""
    def predict(
        self,
        obs: npt.NDArray[np.float32],
        state: npt.NDArray[np.float64] | None = None,
        episode_start: npt.NDArray[np.bool_] | None = None,
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float64]]:
        """(actions float32 (N, action_dim), state float64 (N, 3)) for observations float32
        (N, obs_dim)."""

@final
class BatchEnv:
    """N task environments stepped in one call on a dedicated thread pool.

    Sub-env i is seeded ``seed + i``; ``autoreset_mode`` is ``"NextStep"``, ``"SameStep"`` or
    ``"Disabled"`` (gymnasium's ``AutoresetMode`` values). The output arrays (``obs``,
    ``rewards``, ...: ``BATCH_OUTPUTS``) are allocated once and overwritten by every
    ``reset``/``step``: copy what must outlive the next call. With ``record_episodes`` every
    ended episode's summary and flight metrics are kept for ``take_episodes``. ``num_envs`` is
    at most 65536; ``num_threads`` is capped at the sub-envs and the machine's cores. A failed
    autoreset is reported per sub-env (``reset_failed``, ``reset_errors()``), not raised.
    Pickles as its constructor arguments and the sub-envs' seed sequences (a fresh batch that
    continues them). A call while another thread's call on the same batch runs raises
    ``TetherflyError``.
    """

    def __new__(
        cls,
        config_json: str,
        num_envs: int,
        seed: int,
        num_threads: int | None = None,
        autoreset_mode: str = "NextStep",
        max_episode_steps: int | None = None,
        record_episodes: bool = False,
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
        """Steps every sub-env with its row of `actions` (float32 or float64, shape (n, 3); the
        core checks the values as given: NaN or inf is a ValueError quoting them, finite values
        outside [-1, 1] are clipped) and writes the results into the output arrays.
        `reset_seeds` (uint64 (n,)), if given, seeds this step's autoresets."""
    def take_episodes(self) -> list[dict[str, Any]]:
        """The summaries of the episodes that ended since the last call (sub-env by sub-env, each
        in the order they ended); empty unless the batch was built with `record_episodes=True`."""
    def ended_landing(self, i: int) -> dict[str, Any] | None: ...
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
    def reset_errors(self) -> list[tuple[int, str]]:
        """The resets that failed in the last call (`reset` or an autoreset of `step`): a list of
        (sub-env, the core's message), by sub-env. Those sub-envs have no episode."""
    def without_episode(self) -> npt.NDArray[np.bool_]:
        """bool (n,): the sub-envs without an episode (never reset, or their last reset failed);
        stepping the batch is refused until each is reset."""
    def telemetry(self, signals: list[str] | None = None) -> dict[str, npt.NDArray[np.float64]]:
        """The telemetry signals named in `signals` (all of TELEMETRY_SIGNALS if None) of every
        sub-env now, in one call: {name: float64 (n,) or (n, 3)}; NaN rows for sub-envs without
        an episode."""
    @property
    def obs(self) -> npt.NDArray[np.float32]:
        """n x d: each sub-env's observation after the step (the reset one where `autoreset`)."""
    @property
    def rewards(self) -> npt.NDArray[np.float64]:
        """The step's reward (0 on a NEXT_STEP reset step)."""
    @property
    def terminated(self) -> npt.NDArray[np.bool_]:
        """The episode terminated in this step."""
    @property
    def truncated(self) -> npt.NDArray[np.bool_]:
        """The episode reached its time limit in this step without terminating."""
    @property
    def reward_terms(self) -> npt.NDArray[np.float64]:
        """n x len(REWARD_TERM_NAMES): the reward's terms in that order (zeros on a NEXT_STEP
        reset step)."""
    @property
    def termination(self) -> npt.NDArray[np.int8]:
        """Index in TERMINATION_CAUSES of the step's termination, -1 for none."""
    @property
    def t_s(self) -> npt.NDArray[np.float64]:
        """Simulated time (s) since standstill after the step."""
    @property
    def twist_turns(self) -> npt.NDArray[np.float64]:
        """The tether's net twist in turns since the launch after the step."""
    @property
    def phase(self) -> npt.NDArray[np.uint8]:
        """Phase code after the step (names in PHASE_NAMES)."""
    @property
    def active_target(self) -> npt.NDArray[np.int8]:
        """Active target after the step: 0 p^I, 1 p^II."""
    @property
    def autoreset(self) -> npt.NDArray[np.bool_]:
        """NextStep: reset in this step (action ignored, no infos); SameStep: ended in this step
        and reset (`final_obs` valid); Disabled: always False."""
    @property
    def final_obs(self) -> npt.NDArray[np.float32]:
        """n x d, SameStep only: the last observation of the episodes that ended in this step."""
    @property
    def reset_failed(self) -> npt.NDArray[np.bool_]:
        """The autoreset of this step failed (the FigureEight take-off failed for every seed
        tried): the sub-env has no episode, its obs row is its last observation; reset it (the
        message is in reset_errors())."""
    @property
    def active_zone(self) -> npt.NDArray[np.int8]:
        """Deprecated: the active target as the observation's sign code (+1 p^I, -1 p^II)."""
    @property
    def num_envs(self) -> int: ...
    @property
    def num_threads(self) -> int:
        """The threads used: the constructor's `num_threads` (default: the machine's cores),
        capped at the sub-envs and the machine's available parallelism."""
    @property
    def obs_dim(self) -> int: ...
    @property
    def autoreset_mode(self) -> str:
        """One of "NextStep", "SameStep", "Disabled" (gymnasium's `AutoresetMode` values)."""
    @property
    def max_episode_steps(self) -> int:
        """The truncation step: the task's, or the constructor's `max_episode_steps` if earlier."""
    @property
    def record_episodes(self) -> bool:
        """Whether ended episodes are logged for `take_episodes`."""
    def config(self) -> str:
        """The validated TaskParams JSON."""
    def __getnewargs__(self) -> tuple[str, int, int, int | None, str, int | None, bool]: ...
    def __getstate__(self) -> str:
        """The sub-envs' states (a JSON list): seed sequences, per-episode options, episodes."""
    def __setstate__(self, state: str) -> None: ...
    def get_state(self, index: int) -> TaskState:
        """Sub-env ``index``'s state (as ``TaskEnv.get_state()``)."""
    def set_state(self, index: int, state: TaskState) -> None:
        """Sets sub-env ``index``'s state back (exact; refused as ``TaskEnv.set_state``)."""
    def set_episode_options(self, index: int, options_json: str) -> None:
        """Sets sub-env ``index``'s per-episode options for its next resets, autoresets
        included."""
