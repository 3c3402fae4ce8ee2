"""The tasks' Gymnasium environments (one ``TetherflyEnv`` subclass per registered id, with
Gymnasium's documentation sections), their registered entry points (each environment in the
``TimeLimit`` of its own options) and ``EnvFactory``, the picklable maker for process pools.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import TimeLimit

from tetherfly._config import (
    COORDINATED_FIGURE_EIGHT_ID,
    FIGURE_EIGHT_ID,
    LANDING_ID,
    TAKEOFF_FIGURE_EIGHT_ID,
    TAKEOFF_FLY_LAND_ID,
)
from tetherfly._core import ParameterError
from tetherfly.envs import TetherflyEnv

__all__ = [
    "CoordinatedFigureEightEnv",
    "EnvFactory",
    "FigureEightEnv",
    "LandingEnv",
    "TakeoffFigureEightEnv",
    "TakeoffFlyLandEnv",
    "make_coordinated_figure_eight",
    "make_figure_eight",
    "make_landing",
    "make_takeoff_figure_eight",
    "make_takeoff_fly_land",
]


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
