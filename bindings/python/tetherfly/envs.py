"""Gymnasium environments of tetherfly: thin Python views of ``tetherfly._core.TaskEnv``.

The task (observation, action, reward, termination) and the action check are computed in Rust;
this module builds the configuration (``tetherfly._config``), converts to the types Gymnasium
and Stable-Baselines3 check for (float32 arrays, Python ``float`` rewards, Python ``bool``
flags), draws frames (``tetherfly.render``) and provides the registered entry points, which wrap
each environment in the ``TimeLimit`` of its own options.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import TimeLimit

from tetherfly import _core
from tetherfly._config import (
    COORDINATED_FIGURE_EIGHT_ID,
    FIGURE_EIGHT_ID,
    LANDING_ID,
    TAKEOFF_FIGURE_EIGHT_ID,
    TAKEOFF_FLY_LAND_ID,
    check_seed,
    draw_seed,
    generator_from_state,
    generator_state,
    options_json,
    task_config,
    task_spec,
)
from tetherfly._core import ParameterError
from tetherfly.render import HumanWindow, PathTrace, Renderer

__all__ = [
    "COORDINATED_FIGURE_EIGHT_ID",
    "EPISODE_OPTION_KEYS",
    "FIGURE_EIGHT_ID",
    "LANDING_ID",
    "TAKEOFF_FIGURE_EIGHT_ID",
    "TAKEOFF_FLY_LAND_ID",
    "CoordinatedFigureEightEnv",
    "EnvFactory",
    "EnvState",
    "FigureEightEnv",
    "TakeoffFigureEightEnv",
    "TetherflyEnv",
    "make_coordinated_figure_eight",
    "make_figure_eight",
    "make_takeoff_figure_eight",
]


#: The options ``reset(options=...)`` takes (the core's ``EPISODE_OPTION_KEYS``).
EPISODE_OPTION_KEYS: tuple[str, ...] = tuple(_core.EPISODE_OPTION_KEYS)


def episode_options_json(options: Any, name: str = "options") -> str:
    """Per-episode ``options`` (a mapping or None) as the JSON the core validates."""
    if options is None:
        return "{}"
    if not isinstance(options, Mapping):
        raise ParameterError(
            f"{name}: expected a dict of per-episode options ({', '.join(EPISODE_OPTION_KEYS)}) "
            f"or None, got {options!r} ({type(options).__name__})"
        )
    return options_json(options)


@dataclass(frozen=True)
class EnvState:
    """The state of a :class:`TetherflyEnv` (``get_state()``), opaque to its user: the core's
    ``TaskState`` (seed sequence, per-episode options, the episode in progress), the
    generator of the seedless resets and what the frames draw. Picklable; ``set_state`` sets
    it back exactly."""

    core: _core.TaskState
    np_random: dict[str, Any] | None
    np_random_seed: int | None
    phase: str | None
    path: PathTrace


class TetherflyEnv(gym.Env[np.ndarray, np.ndarray]):
    """Base class of the tetherfly environments (one per registered id; see the subclasses).

    Keyword options (all optional; ``None`` takes the core's default; they are passed as JSON to
    ``tetherfly._core.task_config``, which validates them and raises
    :class:`tetherfly.ParameterError` naming an unknown option or a bad value; numpy scalars
    are accepted):

    - ``action_mode``: ``"guidance"`` (default; roll, pitch and airspeed references tracked by the
      paper's low-level loops) or ``"surfaces"`` (aileron, elevator, thrust directly);
    - ``plant``: ``"6dof"`` (default) or ``"simplified"`` (the paper's control-design model);
    - ``wind``: ``"calm"``, ``"front"``, ``"side"``, ``"gusty"``, ``"random"`` (default: a new
      wind each episode) or a dict of ``WindParams`` fields;
    - ``decision_period_s``: agent period, a multiple of the 0.02 s control period in
      [0.02, 1.0] (default 0.1);
    - ``observe_ground_station``: add tether length and speed and spring compression to the
      observation (default False);
    - ``coordinated``: the coordinated system (default False; True for
      ``CoordinatedFigureEight-v1``): a fourth action entry, the winch's reel-speed reference,
      and the ground station's state in the observation (see :class:`CoordinatedFigureEightEnv`);
    - ``reel_speed_action``: with ``coordinated``, ``"commanded"`` (default: the winch tracks
      the reel-speed entry) or ``"ignored"`` (the station's spring-zone law drives the winch: the
      paper's decoupled system in the coordinated spaces);
    - ``coordinated_law``: a dict of the coordinated reference law's gains
      (``CoordinatedWinchParams``, docs/controller.md);
    - ``episode_duration_s``: simulated time per episode (default 120 s / 150 s);
    - ``sensors``: ``"ideal"``, ``"prototype"`` or a dict of ``SensorParams`` fields;
    - ``params``: a deep override of the mission parameters, e.g.
      ``{"sim": {"aircraft": {"aero": {"cm0": 0.05}}}}``;
    - ``reward``: a dict of ``RewardParams`` fields;
    - ``envelope``: a dict of ``Envelope`` fields (termination limits, e.g. ``max_twist_turns``).

    Any other keyword is passed on to the core too, which rejects an unknown one by name.

    Per-episode options: ``reset(options={"wind": ..., "sensors": ..., "params": ...})``
    (:data:`EPISODE_OPTION_KEYS`) configure the episode that reset starts, on top of the
    constructor's options, validated as those are (the core's checks; errors name the field);
    a reset without options flies the constructor's configuration. The others (``plant``,
    ``action_mode``, anything that changes the spaces, the clock or the reward's bound) are
    refused by name. The hook for curricula and domain randomisation (docs/python.md).

    States: ``get_state()`` returns an :class:`EnvState` that ``set_state(state)`` sets back
    exactly (the continuation is bit for bit the original's); copies (``pickle``,
    ``copy.deepcopy``) continue the original the same way, mid-episode too.
    """

    TASK_ID: ClassVar[str] = ""
    metadata: ClassVar[dict[str, Any]] = {  # type: ignore[misc]
        "render_modes": ["rgb_array", "human"],
        "render_fps": 10,
    }

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        action_mode: str | None = None,
        plant: str | None = None,
        wind: str | dict[str, Any] | None = None,
        decision_period_s: float | None = None,
        observe_ground_station: bool | None = None,
        episode_duration_s: float | None = None,
        sensors: str | dict[str, Any] | None = None,
        params: dict[str, Any] | None = None,
        reward: dict[str, Any] | None = None,
        **other_options: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ParameterError(
                f"render_mode: unknown value {render_mode!r}; "
                f"allowed: None, {', '.join(repr(m) for m in self.metadata['render_modes'])}"
            )
        self.render_mode = render_mode
        options = {
            "action_mode": action_mode,
            "plant": plant,
            "wind": wind,
            "decision_period_s": decision_period_s,
            "observe_ground_station": observe_ground_station,
            "episode_duration_s": episode_duration_s,
            "sensors": sensors,
            "params": params,
            "reward": reward,
            # Anything else goes to the core as well, which rejects an unknown option by name
            # (ParameterError) and accepts options added to the core later.
            **other_options,
        }
        #: The keyword options given (without the ``None`` ones): what pickling rebuilds from.
        self.options: dict[str, Any] = {k: v for k, v in options.items() if v is not None}
        #: The full task configuration (``TaskParams`` JSON) with the options applied.
        self.config_json: str = task_config(self.TASK_ID, self.options)
        self.config: dict[str, Any] = _json_object(self.config_json)
        self._core = _core.TaskEnv(self.config_json, 0)

        spec = task_spec(self.config_json)
        self.observation_space = spec.observation_space()
        self.action_space = spec.action_space()
        #: Names of the observation entries, in order (units in ``observation_units``).
        self.observation_names: list[str] = list(spec.observation_names)
        #: Units of the observation entries, in order.
        self.observation_units: list[str] = list(spec.observation_units)
        #: Names and units of the action entries (normalized to [-1, 1]).
        self.action_names: list[str] = list(spec.action_names)
        self.action_units: list[str] = list(spec.action_units)
        #: Decisions per episode before the task truncates it (the registered entry points'
        #: ``TimeLimit``): ceil(episode_duration_s / decision_period_s).
        self.max_episode_steps: int = spec.max_episode_steps
        #: No step's |reward| exceeds it: every reward term is clipped to a documented bound
        #: (docs/tasks.md), whatever the weights and the state.
        self.reward_bound: float = spec.reward_bound
        # Per instance: render_fps follows the decision period.
        self.metadata = {**type(self).metadata, "render_fps": spec.render_fps}  # type: ignore[misc]

        self._path = PathTrace()
        self._renderer: Renderer | None = None
        self._window: HumanWindow | None = None
        # The mission phase of the last step (drawn in the frames; None before the first step).
        self._phase: str | None = None

    # -- Gymnasium API -------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts a new episode.

        ``seed`` (an int in [0, 2**64 - 1], else :class:`tetherfly.ParameterError`) seeds both
        ``self.np_random`` and the simulation's RNG; without it the simulation's seed is drawn
        from ``self.np_random``, so that one seeded reset fixes every later episode.
        ``options``: this episode's per-episode options (:data:`EPISODE_OPTION_KEYS`: ``wind``,
        ``sensors``, ``params``, as the constructor's keywords), applied on top of the
        constructor's; None or ``{}``: the constructor's configuration. Validated before
        anything changes (:class:`tetherfly.ParameterError` naming the field).
        """
        seed = check_seed(seed)
        self._core.set_episode_options(episode_options_json(options))
        super().reset(seed=seed)
        core_seed = seed if seed is not None else draw_seed(self.np_random)
        obs = self._core.reset(core_seed)
        self._phase = None
        if self.render_mode is not None:
            self._path.record(self._core.render_state(), new_episode=True)
        if self.render_mode == "human":
            self.render()
        return obs, {}

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Advances one decision period.

        ``action``: shape (3,), finite (else ``ValueError``, raised by the core, which quotes
        the value); finite values outside [-1, 1] are clipped to the action space (documented
        behaviour, no error).
        """
        obs, reward, terminated, truncated, info = self._core.step(action)
        self._phase = info["phase"]
        if self.render_mode is not None:
            self._path.record(self._core.render_state())
        if self.render_mode == "human":
            self.render()
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self) -> np.ndarray | None:
        """Draws the scene (``tetherfly.render.Renderer``): top view (Y east to the right, X
        north up) and side view (horizontal distance from the ground station, altitude), with
        aircraft, tether, ground station, both targets (the active one filled), the recent
        path and the wind; the time, phase, altitude, roll, tension and wind as text.

        ``rgb_array``: returns an H x W x 3 uint8 frame. ``human``: shows it in a window when a
        display is available (otherwise warns once and does nothing); returns None.
        """
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode; pass render_mode='rgb_array' or 'human' "
                "to gym.make"
            )
            return None
        if self._renderer is None:
            self._renderer = Renderer()
        frame = self._renderer.draw(self._core.render_state(), self._path.points, self._phase)
        if self.render_mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = HumanWindow(float(self.metadata["render_fps"]))
        self._window.show(frame)
        return None

    def close(self) -> None:
        """Releases the figures; safe to call more than once."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._window is not None:
            self._window.close()
            self._window = None

    # -- states and copies (pickle, deepcopy, SubprocVecEnv, multiprocessing) -----------------

    def get_state(self) -> EnvState:
        """The state now (:class:`EnvState`): ``set_state`` on this env, or on another of the
        same configuration, continues from here bit for bit (observations, rewards, infos and
        the seeds of the seedless resets). Cheap in process (a copy of the episode); pickled,
        the episode is replayed from its log at ``set_state`` (docs/performance.md)."""
        return EnvState(
            core=self._core.get_state(),
            np_random=generator_state(self._np_random),
            np_random_seed=self._np_random_seed,
            phase=self._phase,
            path=copy.deepcopy(self._path),
        )

    def set_state(self, state: EnvState) -> None:
        """Sets a :meth:`get_state` state back. Anything but an :class:`EnvState`, or a state
        of another configuration or model version, raises :class:`tetherfly.ParameterError`
        and leaves this env unchanged."""
        if not isinstance(state, EnvState):
            raise ParameterError(
                f"state: expected an EnvState of get_state(), got {type(state).__name__}"
            )
        self._core.set_state(state.core)
        self._np_random = generator_from_state(state.np_random)
        self._np_random_seed = state.np_random_seed
        self._phase = state.phase
        self._path = copy.deepcopy(state.path)

    def __getstate__(self) -> dict[str, Any]:
        return {
            "render_mode": self.render_mode,
            "options": self.options,
            "state": self.get_state(),
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        type(self).__init__(self, render_mode=state["render_mode"], **state["options"])
        self.set_state(state["state"])


def _json_object(text: str) -> dict[str, Any]:
    value = json.loads(text)
    assert isinstance(value, dict)
    return value


class FigureEightEnv(TetherflyEnv):
    """The guidance task ``tetherfly/FigureEight-v1``: fly the paper's two-point figure-of-eight.

    ## Description

    A small glider on a tether flies a figure-of-eight between two target points downwind of a
    ground station (Fagiano et al., IEEE TCST 2017). Each episode starts where the paper's
    transition begins: the paper's controller has taken off from the slide and climbed to the
    safe altitude (20 m) in the episode's wind; from there the agent guides the aircraft.

    ## Action Space

    ``Box(-1, 1, (3,), float32)``. In the default ``action_mode="guidance"`` the actions are the
    high-level references that the paper's low-level loops track; in ``"surfaces"`` they are the
    plant inputs. Each is mapped linearly from [-1, 1] to its range (``env.unwrapped.
    action_names`` lists them with units). Finite values outside [-1, 1] are clipped; a wrong
    shape or a NaN/inf raises ``ValueError``.

    | Num | guidance         | surfaces         |
    |-----|------------------|------------------|
    | 0   | roll reference   | aileron          |
    | 1   | pitch reference  | elevator         |
    | 2   | airspeed ref.    | thrust           |

    ## Observation Space

    ``Box(low, high, (25,), float32)`` (28 with ``observe_ground_station=True``), finite bounds;
    values are clipped to them. What the aircraft measures on board at 50 Hz plus the pattern
    relative to the aircraft and the tether twist (names: ``env.unwrapped.observation_names``,
    units: ``observation_units``; frames: inertial X north, Y east, Z altitude; body FRD):

    | Num   | Observation                                       | Unit   | Min    | Max   |
    |-------|---------------------------------------------------|--------|--------|-------|
    | 0-2   | position X, Y, Z relative to the ground station   | m      | -200   | 200   |
    | 3-5   | velocity over ground X', Y', Z'                   | m/s    | -60    | 60    |
    | 6     | roll phi                                          | rad    | -pi    | pi    |
    | 7     | pitch theta                                       | rad    | -pi/2  | pi/2  |
    | 8, 9  | sin psi, cos psi (yaw)                            | 1      | -1     | 1     |
    | 10-12 | Euler rates phi', theta', psi'                    | rad/s  | -20    | 20    |
    | 13    | pitot airspeed                                    | m/s    | -20    | 60    |
    | 14-16 | body specific force (IMU, FRD)                    | m/s^2  | -200   | 200   |
    | 17-19 | p^I - position                                    | m      | -400   | 400   |
    | 20-22 | p^II - position                                   | m      | -400   | 400   |
    | 23    | active turn zone: +1 toward p^I, -1 toward p^II   | 1      | -1     | 1     |
    | 24    | tether twist since the launch (+ clockwise)       | turns  | -10    | 10    |
    | 25    | (ground station) free tether length               | m      | 0      | 200   |
    | 26    | (ground station) tether speed, + paying out       | m/s    | -50    | 50    |
    | 27    | (ground station) spring compression               | m      | 0      | 0.5   |

    ## Rewards

    The sum of the named terms returned in ``info["reward_terms"]`` (they add up to the reward):
    ``progress`` along the pattern between its two turn zones, ``zone_bonus`` for reaching the
    active zone, and penalties ``altitude`` (error to the target altitude), ``tension`` (tether
    force), ``tether_length``, ``bank``, ``twist`` (tether twist beyond 1.5 turns) and
    ``termination``. Weights: the ``reward`` option
    (``RewardParams``). See ``docs/tasks.md``.

    ## Starting State

    After the paper's take-off and climb to the safe altitude, in the episode's wind (a random
    preset-like wind each episode by default, from the seed).

    ## Episode End

    Terminated on crash, stall, tether at full length (150 m), leaving the flight envelope or a
    tether twisted 2.5 turns (``twist_limit``; ``info["termination"]`` names the cause,
    ``info["twist_turns"]`` is the twist). Truncated after ``episode_duration_s`` (default
    120 s, i.e. 1200 steps at the default 0.1 s decision period).

    ## Arguments

    ``gym.make("tetherfly/FigureEight-v1", render_mode=None, **options)`` with the keyword
    options of :class:`TetherflyEnv`.
    """

    TASK_ID = FIGURE_EIGHT_ID


class TakeoffFigureEightEnv(TetherflyEnv):
    """The whole mission ``tetherfly/TakeoffFigureEight-v1``: take off, climb and fly the eight.

    ## Description

    As ``tetherfly/FigureEight-v1``, but each episode starts with the aircraft at standstill on
    the slide of the ground station. The ground station starts the launch on its own (as in the
    paper: no communication with the aircraft); the agent must detect it, climb and fly the
    pattern. Until lift-off the aircraft rides on the slide whatever the agent commands.

    ## Action Space

    ``Box(-1, 1, (3,), float32)``, as in ``FigureEight-v1`` (guidance references or control
    surfaces, by ``action_mode``).

    | Num | guidance         | surfaces         |
    |-----|------------------|------------------|
    | 0   | roll reference   | aileron          |
    | 1   | pitch reference  | elevator         |
    | 2   | airspeed ref.    | thrust           |

    ## Observation Space

    As in ``FigureEight-v1`` (the table there): 25 on-board measurements, pattern entries and
    the twist, 28 with ``observe_ground_station=True``; float32 with finite bounds. On the
    slide, before the launch, the aircraft measures standstill and gravity only.

    ## Rewards

    The sum of the named terms in ``info["reward_terms"]``; see ``docs/tasks.md``.

    ## Starting State

    Standstill on the slide at the start of the rails, before the launch.

    ## Episode End

    Terminated on crash, stall, tether at full length, leaving the flight envelope or a
    twisted tether; truncated after ``episode_duration_s`` (default 150 s, 1500 steps at 0.1 s).

    ## Arguments

    ``gym.make("tetherfly/TakeoffFigureEight-v1", render_mode=None, **options)`` with the
    keyword options of :class:`TetherflyEnv`.
    """

    TASK_ID = TAKEOFF_FIGURE_EIGHT_ID


class CoordinatedFigureEightEnv(TetherflyEnv):
    """The coordinated figure-of-eight ``tetherfly/CoordinatedFigureEight-v1``: fly the pattern
    and drive the winch.

    ## Description

    As ``tetherfly/FigureEight-v1`` (the episode starts at the safe altitude after the paper's
    take-off), but the aircraft and the ground station are controlled together: the agent also
    commands the winch's reel speed and observes the station's state, what a communication link
    between the two would give. The paper (Sec. II-C) chose a decoupled system, paying for it in
    pattern repeatability and tolerance to wind, and names coordinated control as further
    research. The reference policy is a classical coordinated law (reel speed from the aircraft's
    velocity projected on the line, tension feedback to a set point, a slack term;
    docs/controller.md); with ``reel_speed_action="ignored"`` the station runs the paper's
    spring-zone law and the reference is the paper's decoupled system.

    ## Action Space

    ``Box(-1, 1, (4,), float32)``: the three entries of ``FigureEight-v1`` (by ``action_mode``)
    and the reel-speed reference, mapped linearly onto the winch's range (+- its rated speed
    times the drum radius, +-20.8 m/s at the line; positive pays out) and tracked by the winch's
    speed loop within its torque limits, held for the decision period.

    | Num | guidance         | surfaces         |
    |-----|------------------|------------------|
    | 0   | roll reference   | aileron          |
    | 1   | pitch reference  | elevator         |
    | 2   | airspeed ref.    | thrust           |
    | 3   | reel-speed ref.  | reel-speed ref.  |

    ## Observation Space

    ``Box(low, high, (30,), float32)``: the 27 entries of ``FigureEight-v1`` with
    ``observe_ground_station=True`` (the table there), then:

    | Num | Observation                                       | Unit   | Min    | Max   |
    |-----|---------------------------------------------------|--------|--------|-------|
    | 27  | tether tension at the station                     | N      | 0      | 500   |
    | 28  | slide travel from its start                       | m      | -1     | 20    |
    | 29  | slide speed                                       | m/s    | -30    | 30    |

    ## Rewards

    As ``FigureEight-v1``; see ``docs/tasks.md``.

    ## Starting State

    As ``FigureEight-v1``: after the paper's take-off and climb (flown with its spring-zone law).

    ## Episode End

    As ``FigureEight-v1``.

    ## Arguments

    ``gym.make("tetherfly/CoordinatedFigureEight-v1", render_mode=None, **options)`` with the
    keyword options of :class:`TetherflyEnv`; ``TakeoffFigureEight-v1`` with
    ``coordinated=True`` is the same system from standstill on the slide.
    """

    TASK_ID = COORDINATED_FIGURE_EIGHT_ID


class LandingEnv(TetherflyEnv):
    """The landing ``tetherfly/Landing-v1``: fly back from the figure-of-eight and land on the
    slide's cradle (issue 17).

    ## Description

    The paper (Fagiano et al., IEEE TCST 2017) ends with the landing as "the next major
    technical bottleneck". Each episode starts at the landing order: the paper's controller has
    taken off and flown the figure-of-eight for ``landing={"order_after_s": 60}`` seconds, and
    at its next switch toward p^I the ground station enters its landing mode (the winch reels
    in under its tension law, the slide catches the aircraft: the station's, not the agent's)
    and the agent takes over. It must fly the approach and touch down on the rails' deck so that
    the cradle's latch closes within the touchdown box. The reference policy is the reference
    landing controller (docs/controller.md, "Reference landing controller").

    ## Action Space

    As ``FigureEight-v1``: ``Box(-1, 1, (3,), float32)``, guidance references or surfaces by
    ``action_mode``.

    ## Observation Space

    ``Box(low, high, (39,), float32)``: the 31 entries of ``CoordinatedFigureEight-v1`` (the
    station's tether length, speed, spring compression, tension and the slide's travel and
    speed included), then the aircraft in the rails' frame:

    | Num | Observation                                                  | Unit | Min  | Max |
    |-----|--------------------------------------------------------------|------|------|-----|
    | 31  | along the rails from the cradle's holding point              | m    | -300 | 300 |
    | 32  | across the rails' axis (+ right of the rails' direction)     | m    | -300 | 300 |
    | 33  | height above the deck                                        | m    | -5   | 200 |
    | 34  | velocity relative to the slide, along the rails              | m/s  | -60  | 60  |
    | 35  | velocity relative to the slide, across the rails             | m/s  | -60  | 60  |
    | 36  | climb rate                                                   | m/s  | -60  | 60  |
    | 37  | heading: yaw less the rails' course (pi: against the rails)  | rad  | -pi  | pi  |
    | 38  | landing ordered (1 from the order on)                        | 1    | 0    | 1   |

    ## Rewards

    The named terms of ``info["reward_terms"]``: ``progress`` toward the cradle, ``altitude``
    (the error to the reference glide path), ``cross_track`` (within the final), ``tension``,
    ``tether_length``, ``bank``, ``twist``, ``termination`` and the ``landing`` bonus on the
    latch. See ``docs/tasks.md``.

    ## Episode End

    Terminated when the landing is decided: landed (latched within the touchdown box, the
    slide at rest; ``info["is_success"]``), ``hard_landing`` or ``missed_landing``
    (``info["termination"]``, the sub-cause in ``info["landing"]["cause"]``), or by the flight
    terminations (stall, envelope, tether limit, twist limit) in the air. Truncated after
    ``episode_duration_s`` (default 90 s). On the last step ``info["landing"]`` holds the
    landing's metrics (``_core.LANDING_METRIC_NAMES``).

    ## Arguments

    ``gym.make("tetherfly/Landing-v1", render_mode=None, **options)`` with the keyword options
    of :class:`TetherflyEnv` and ``landing``: a dict of ``LandingTaskParams`` fields
    (``order_after_s``, ``touchdown_box``, ``guidance``).
    """

    TASK_ID = LANDING_ID


class TakeoffFlyLandEnv(TetherflyEnv):
    """The whole cycle ``tetherfly/TakeoffFlyLand-v1``: take off, fly the eight, land.

    ## Description

    From standstill on the slide, as ``TakeoffFigureEight-v1``; at the first switch toward p^I
    after ``landing={"order_after_s": 60}`` seconds the landing is ordered and the episode goes
    on as ``Landing-v1``. The reference policy is the paper's controller, then the reference
    landing controller.

    ## Spaces, rewards, episode end

    As ``Landing-v1`` (39 observation entries; before the order the figure-of-eight's reward
    terms, after it the landing's). Truncated after ``episode_duration_s`` (default 180 s).

    ## Arguments

    ``gym.make("tetherfly/TakeoffFlyLand-v1", render_mode=None, **options)`` with the keyword
    options of :class:`LandingEnv`.
    """

    TASK_ID = TAKEOFF_FLY_LAND_ID


_ENV_CLASSES: dict[str, type[TetherflyEnv]] = {
    FIGURE_EIGHT_ID: FigureEightEnv,
    TAKEOFF_FIGURE_EIGHT_ID: TakeoffFigureEightEnv,
    COORDINATED_FIGURE_EIGHT_ID: CoordinatedFigureEightEnv,
    LANDING_ID: LandingEnv,
    TAKEOFF_FLY_LAND_ID: TakeoffFlyLandEnv,
}


class _TimeLimitedEntryPoint:
    """A registered entry point: the environment of ``env_class`` in a ``TimeLimit`` of its own
    ``max_episode_steps`` (from ``episode_duration_s`` and ``decision_period_s``), so that
    ``gym.make`` ends episodes where the options say, whatever the decision period."""

    def __init__(self, env_class: type[TetherflyEnv]) -> None:
        self.env_class = env_class
        #: Read by ``gym.make`` (its render-mode checks), as a class's would be.
        self.metadata = env_class.metadata

    def __call__(self, **kwargs: Any) -> gym.Env[np.ndarray, np.ndarray]:
        env = self.env_class(**kwargs)
        return TimeLimit(env, max_episode_steps=env.max_episode_steps)

    def __repr__(self) -> str:
        return f"<entry point of {self.env_class.__name__} with its TimeLimit>"


#: The entry point of ``tetherfly/FigureEight-v1``.
make_figure_eight = _TimeLimitedEntryPoint(FigureEightEnv)
#: The entry point of ``tetherfly/TakeoffFigureEight-v1``.
make_takeoff_figure_eight = _TimeLimitedEntryPoint(TakeoffFigureEightEnv)
#: The entry point of ``tetherfly/CoordinatedFigureEight-v1``.
make_coordinated_figure_eight = _TimeLimitedEntryPoint(CoordinatedFigureEightEnv)
#: The entry point of ``tetherfly/Landing-v1``.
make_landing = _TimeLimitedEntryPoint(LandingEnv)
#: The entry point of ``tetherfly/TakeoffFlyLand-v1``.
make_takeoff_fly_land = _TimeLimitedEntryPoint(TakeoffFlyLandEnv)


class EnvFactory:
    """A picklable ``() -> gym.Env`` for ``SubprocVecEnv`` and other process pools.

    ``EnvFactory("tetherfly/FigureEight-v1", plant="simplified")()`` is
    ``gym.make("tetherfly/FigureEight-v1", plant="simplified")``. Because this class lives in the
    ``tetherfly`` package, unpickling it in a spawned worker imports ``tetherfly`` and so registers
    the ids there (a bare ``functools.partial(gym.make, id)`` does not).

    ``wrapper`` is an optional callable applied to the made environment (e.g.
    ``stable_baselines3.common.monitor.Monitor``); it must be picklable too.
    """

    def __init__(
        self,
        env_id: str = FIGURE_EIGHT_ID,
        *,
        wrapper: Any = None,
        **kwargs: Any,
    ) -> None:
        if env_id not in _ENV_CLASSES:
            raise ParameterError(
                f"env_id: unknown id {env_id!r}; registered: {', '.join(sorted(_ENV_CLASSES))}"
            )
        self.env_id = env_id
        self.wrapper = wrapper
        self.kwargs = kwargs

    def __call__(self) -> gym.Env[np.ndarray, np.ndarray]:
        env = gym.make(self.env_id, **self.kwargs)
        return self.wrapper(env) if self.wrapper is not None else env

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.kwargs.items())
        return f"EnvFactory({self.env_id!r}{', ' + args if args else ''})"
