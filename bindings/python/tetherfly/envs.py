"""Gymnasium environments of tetherfly: thin Python views of ``tetherfly._core.TaskEnv``.

The task (observation, action, reward, termination) is computed in Rust; this module builds the
configuration from keyword options, converts to the types Gymnasium and Stable-Baselines3 check
for (float32 arrays, Python ``float`` rewards, Python ``bool`` flags), validates actions, and draws
``rgb_array`` frames with matplotlib.
"""

from __future__ import annotations

import collections
import json
import math
import os
import sys
import warnings
from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from tetherfly import _core
from tetherfly._core import ParameterError, TetherflyError

FIGURE_EIGHT_ID = "tetherfly/FigureEight-v0"
TAKEOFF_FIGURE_EIGHT_ID = "tetherfly/TakeoffFigureEight-v0"

#: Number of past positions the renderer draws as the recent path (at one per decision step:
#: 60 s at the default 0.1 s decision period).
RENDER_PATH_LENGTH = 600
#: Frame size of ``render()`` in ``rgb_array`` mode (pixels): width, height.
RENDER_SIZE_PX = (800, 400)

_ACTION_SHAPE = (3,)


class TetherflyEnv(gym.Env[np.ndarray, np.ndarray]):
    """Base class of the tetherfly environments (one per registered id; see the subclasses).

    Keyword options (all optional; ``None`` takes the core's default; they are passed as JSON to
    ``tetherfly._core.task_config``, which validates them and raises
    :class:`tetherfly.ParameterError` naming an unknown option or a bad value):

    - ``action_mode``: ``"guidance"`` (default; roll, pitch and airspeed references tracked by the
      paper's low-level loops) or ``"surfaces"`` (aileron, elevator, thrust directly);
    - ``plant``: ``"6dof"`` (default) or ``"simplified"`` (the paper's control-design model);
    - ``wind``: ``"calm"``, ``"front"``, ``"side"``, ``"gusty"``, ``"random"`` (default: a new
      wind each episode) or a dict of ``WindParams`` fields;
    - ``decision_period_s``: agent period, a multiple of the 0.02 s control period in
      [0.02, 1.0] (default 0.1);
    - ``observe_ground_station``: add tether length and speed and spring compression to the
      observation (default False);
    - ``episode_duration_s``: simulated time per episode (default 120 s / 150 s);
    - ``sensors``: ``"ideal"``, ``"prototype"`` or a dict of ``SensorParams`` fields;
    - ``params``: a deep override of the mission parameters, e.g.
      ``{"sim": {"aircraft": {"aero": {"cm0": 0.05}}}}``;
    - ``reward``: a dict of ``RewardParams`` fields.

    Any other keyword is passed on to the core too, which rejects an unknown one by name.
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
        try:
            options_json = json.dumps(self.options, allow_nan=False)
        except (TypeError, ValueError) as err:
            raise ParameterError(f"options are not JSON-serialisable: {err}") from err
        #: The full task configuration (``TaskParams`` JSON) with the options applied.
        self.config_json: str = _core.task_config(self.TASK_ID, options_json)
        self.config: dict[str, Any] = json.loads(self.config_json)
        self._core = _core.TaskEnv(self.config_json, 0)

        low = np.asarray(self._core.observation_low(), dtype=np.float32)
        high = np.asarray(self._core.observation_high(), dtype=np.float32)
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise TetherflyError("the core returned non-finite observation bounds")
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self.action_space = spaces.Box(low=-1.0, high=1.0, shape=_ACTION_SHAPE, dtype=np.float32)
        #: Names of the observation entries, in order (units in ``observation_units``).
        self.observation_names: list[str] = [n for n, _ in self._core.observation_names()]
        #: Units of the observation entries, in order.
        self.observation_units: list[str] = [u for _, u in self._core.observation_names()]
        #: Names and units of the action entries (normalized to [-1, 1]).
        self.action_names: list[str] = [n for n, _ in self._core.action_names()]
        self.action_units: list[str] = [u for _, u in self._core.action_names()]

        decision_period = float(self.config.get("decision_period_s", 0.1))
        fps = 1.0 / decision_period
        self.metadata = {  # type: ignore[misc]  # per instance: render_fps follows the period
            **type(self).metadata,
            "render_fps": round(fps) if fps >= 1 else fps,
        }

        self._path_xyz_m: collections.deque[np.ndarray] = collections.deque(
            maxlen=RENDER_PATH_LENGTH
        )
        self._renderer: _Renderer | None = None
        self._human_window: Any = None
        self._human_warned = False
        self._closed = False

    # -- Gymnasium API -------------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts a new episode.

        ``seed`` seeds both ``self.np_random`` and the simulation's RNG; without it the
        simulation's seed is drawn from ``self.np_random``, so that one seeded reset fixes every
        later episode. ``options`` is accepted for API compatibility and must be empty (the
        task is configured at construction).
        """
        super().reset(seed=seed)
        if options:
            raise ParameterError(
                f"reset options: unknown key(s) {sorted(options)}; configure the task with "
                "keyword options of gym.make instead"
            )
        core_seed = seed if seed is not None else int(self.np_random.integers(0, 2**63 - 1))
        obs = self._core.reset(core_seed)
        self._path_xyz_m.clear()
        if self.render_mode is not None:
            self._record_path()
        if self.render_mode == "human":
            self.render()
        return obs, {}

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Advances one decision period.

        ``action`` must have shape (3,) and finite entries (else ``ValueError``); finite values
        outside [-1, 1] are clipped to the action space (documented behaviour, no error).
        """
        a = np.asarray(action, dtype=np.float32)
        if a.shape != _ACTION_SHAPE:
            raise ValueError(f"expected action of shape {_ACTION_SHAPE}, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"expected a finite action, got {a.tolist()}")
        obs, reward, terminated, truncated, info = self._core.step(np.clip(a, -1.0, 1.0))
        if self.render_mode is not None:
            self._record_path()
        if self.render_mode == "human":
            self.render()
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self) -> np.ndarray | None:
        """Draws the scene: top view (Y east to the right, X north up) and side view (horizontal
        distance from the ground station, altitude), with aircraft, tether, ground station, both
        targets (the active one filled) and the recent path.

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
            self._renderer = _Renderer()
        state = self._core.render_state()
        frame = self._renderer.draw(state, self._path_xyz_m, self.config)
        if self.render_mode == "rgb_array":
            return frame
        self._show_human(frame)
        return None

    def close(self) -> None:
        """Releases the figures; safe to call more than once."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._human_window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._human_window[0])
            self._human_window = None
        self._closed = True

    # -- pickling (SubprocVecEnv, multiprocessing) ---------------------------------------------

    def __getstate__(self) -> dict[str, Any]:
        # A pickled environment is rebuilt from its constructor arguments: the copy is a fresh
        # environment with the same configuration (not the same episode state); reset it.
        return {"render_mode": self.render_mode, "options": self.options}

    def __setstate__(self, state: dict[str, Any]) -> None:
        type(self).__init__(self, render_mode=state["render_mode"], **state["options"])

    # -- helpers -------------------------------------------------------------------------------

    def _record_path(self) -> None:
        state = self._core.render_state()
        self._path_xyz_m.append(np.asarray(state["position_xyz_m"], dtype=np.float64))

    def _show_human(self, frame: np.ndarray) -> None:
        if not _display_available():
            if not self._human_warned:
                warnings.warn(
                    "render_mode='human': no display available (DISPLAY is not set); "
                    "nothing is shown. Use render_mode='rgb_array' to get frames.",
                    UserWarning,
                    stacklevel=3,
                )
                self._human_warned = True
            return
        import matplotlib.pyplot as plt

        if self._human_window is None:
            plt.ion()
            fig, ax = plt.subplots(figsize=(frame.shape[1] / 100, frame.shape[0] / 100), dpi=100)
            ax.set_axis_off()
            fig.subplots_adjust(0, 0, 1, 1)
            image = ax.imshow(frame)
            self._human_window = (fig, image)
        else:
            self._human_window[1].set_data(frame)
        plt.pause(1.0 / float(self.metadata["render_fps"]))


def _display_available() -> bool:
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class FigureEightEnv(TetherflyEnv):
    """The guidance task ``tetherfly/FigureEight-v0``: fly the paper's two-point figure-of-eight.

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

    ``Box(low, high, (24,), float32)`` (27 with ``observe_ground_station=True``), finite bounds;
    values are clipped to them. What the aircraft measures on board at 50 Hz plus the pattern
    relative to the aircraft (names: ``env.unwrapped.observation_names``, units:
    ``observation_units``; frames: inertial X north, Y east, Z altitude; body FRD):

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
    | 24    | (ground station) free tether length               | m      | 0      | 200   |
    | 25    | (ground station) tether speed, + paying out       | m/s    | -50    | 50    |
    | 26    | (ground station) spring compression               | m      | 0      | 0.5   |

    ## Rewards

    The sum of the named terms returned in ``info["reward_terms"]`` (they add up to the reward):
    ``progress`` along the pattern between its two turn zones, ``zone_bonus`` for reaching the
    active zone, and penalties ``altitude`` (error to the target altitude), ``tension`` (tether
    force), ``tether_length``, ``bank`` and ``termination``. Weights: the ``reward`` option
    (``RewardParams``). See ``docs/tasks.md``.

    ## Starting State

    After the paper's take-off and climb to the safe altitude, in the episode's wind (a random
    preset-like wind each episode by default, from the seed).

    ## Episode End

    Terminated on crash, stall, tether at full length (150 m) or leaving the flight envelope
    (``info["termination"]`` names the cause). Truncated after ``episode_duration_s`` (default
    120 s, i.e. 1200 steps at the default 0.1 s decision period).

    ## Arguments

    ``gym.make("tetherfly/FigureEight-v0", render_mode=None, **options)`` with the keyword
    options of :class:`TetherflyEnv`.
    """

    TASK_ID = FIGURE_EIGHT_ID


class TakeoffFigureEightEnv(TetherflyEnv):
    """The whole mission ``tetherfly/TakeoffFigureEight-v0``: take off, climb and fly the eight.

    ## Description

    As ``tetherfly/FigureEight-v0``, but each episode starts with the aircraft at standstill on
    the slide of the ground station. The ground station starts the launch on its own (as in the
    paper: no communication with the aircraft); the agent must detect it, climb and fly the
    pattern. Until lift-off the aircraft rides on the slide whatever the agent commands.

    ## Action Space

    ``Box(-1, 1, (3,), float32)``, as in ``FigureEight-v0`` (guidance references or control
    surfaces, by ``action_mode``).

    | Num | guidance         | surfaces         |
    |-----|------------------|------------------|
    | 0   | roll reference   | aileron          |
    | 1   | pitch reference  | elevator         |
    | 2   | airspeed ref.    | thrust           |

    ## Observation Space

    As in ``FigureEight-v0`` (the table there): 24 on-board measurements and pattern entries,
    27 with ``observe_ground_station=True``; float32 with finite bounds. On the slide, before the
    launch, the aircraft measures standstill and gravity only.

    ## Rewards

    The sum of the named terms in ``info["reward_terms"]``; see ``docs/tasks.md``.

    ## Starting State

    Standstill on the slide at the start of the rails, before the launch.

    ## Episode End

    Terminated on crash, stall, tether at full length or leaving the flight envelope;
    truncated after ``episode_duration_s`` (default 150 s, 1500 steps at 0.1 s).

    ## Arguments

    ``gym.make("tetherfly/TakeoffFigureEight-v0", render_mode=None, **options)`` with the
    keyword options of :class:`TetherflyEnv`.
    """

    TASK_ID = TAKEOFF_FIGURE_EIGHT_ID


_ENV_CLASSES: dict[str, type[TetherflyEnv]] = {
    FIGURE_EIGHT_ID: FigureEightEnv,
    TAKEOFF_FIGURE_EIGHT_ID: TakeoffFigureEightEnv,
}


class EnvFactory:
    """A picklable ``() -> gym.Env`` for ``SubprocVecEnv`` and other process pools.

    ``EnvFactory("tetherfly/FigureEight-v0", plant="simplified")()`` is
    ``gym.make("tetherfly/FigureEight-v0", plant="simplified")``. Because this class lives in the
    ``tetherfly`` package, unpickling it in a spawned worker imports ``tetherfly`` and so registers
    the ids there (a bare ``functools.partial(gym.make, id)`` does not).

    ``wrappers`` is an optional callable applied to the made environment (e.g.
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


class _Renderer:
    """One matplotlib figure (Agg canvas, no pyplot), built once and updated per frame."""

    def __init__(self) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        width_px, height_px = RENDER_SIZE_PX
        dpi = 100
        self.fig = Figure(figsize=(width_px / dpi, height_px / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax_top = self.fig.add_axes((0.07, 0.11, 0.40, 0.76))
        self.ax_side = self.fig.add_axes((0.57, 0.11, 0.40, 0.76))
        self._artists: dict[str, Any] | None = None
        self._limits: tuple[float, ...] | None = None
        self._background: Any = None

    def _build(self, config: dict[str, Any], targets_xyz_m: np.ndarray) -> dict[str, Any]:
        top, side = self.ax_top, self.ax_side
        top.set_title("top view", fontsize=9)
        top.set_xlabel("Y east (m)", fontsize=8)
        top.set_ylabel("X north (m)", fontsize=8)
        top.set_aspect("equal", adjustable="box")
        side.set_title("side view", fontsize=9)
        side.set_xlabel("horizontal distance from station (m)", fontsize=8)
        side.set_ylabel("altitude Z (m)", fontsize=8)
        for ax in (top, side):
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
        a: dict[str, Any] = {}
        a["top_path"] = top.plot([], [], color="tab:blue", lw=1.0, alpha=0.6)[0]
        a["side_path"] = side.plot([], [], color="tab:blue", lw=1.0, alpha=0.6)[0]
        a["top_tether"] = top.plot([], [], color="0.3", lw=0.8)[0]
        a["side_tether"] = side.plot([], [], color="0.3", lw=0.8)[0]
        top.plot([0.0], [0.0], "o", color="k", mfc="none", ms=8)  # ground station
        side.plot([0.0], [0.0], "o", color="k", mfc="none", ms=8)
        a["top_targets"] = top.plot(
            targets_xyz_m[:, 1], targets_xyz_m[:, 0], "^", color="tab:green", mfc="none", ms=9
        )[0]
        d = np.hypot(targets_xyz_m[:, 0], targets_xyz_m[:, 1])
        a["side_targets"] = side.plot(
            d, targets_xyz_m[:, 2], "^", color="tab:green", mfc="none", ms=9
        )[0]
        a["top_active"] = top.plot([], [], "^", color="tab:green", ms=9)[0]
        a["side_active"] = side.plot([], [], "^", color="tab:green", ms=9)[0]
        a["top_aircraft"] = top.plot([], [], marker=(3, 0, 0), color="tab:red", ms=11)[0]
        a["side_aircraft"] = side.plot([], [], "o", color="tab:red", ms=6)[0]
        a["text"] = self.fig.text(0.01, 0.985, "", fontsize=8, family="monospace", va="top")
        a["animated"] = [
            a[k]
            for k in (
                "top_path",
                "side_path",
                "top_tether",
                "side_tether",
                "top_active",
                "side_active",
                "top_aircraft",
                "side_aircraft",
                "text",
            )
        ]
        reach = max(60.0, float(np.max(np.abs(targets_xyz_m[:, :2]))) + 30.0)
        a["top_box"] = (-reach, reach, -reach, reach)
        a["side_box"] = (-5.0, max(80.0, float(np.max(d)) + 30.0), -2.0, 80.0)
        return a

    def draw(
        self,
        state: dict[str, Any],
        path_xyz_m: collections.deque[np.ndarray],
        config: dict[str, Any],
    ) -> np.ndarray:
        targets = np.asarray(state["targets_xyz_m"], dtype=np.float64).reshape(2, 3)
        if self._artists is None:
            self._artists = self._build(config, targets)
        a = self._artists
        p = np.asarray(state["position_xyz_m"], dtype=np.float64)
        pulley = np.asarray(state["pulley_xyz_m"], dtype=np.float64)
        path = np.asarray(path_xyz_m) if path_xyz_m else p[None, :]
        dist = np.hypot(path[:, 0], path[:, 1])

        a["top_path"].set_data(path[:, 1], path[:, 0])
        a["side_path"].set_data(dist, path[:, 2])
        slack = float(state["tether_slack_m"])
        style = "--" if slack > 0.0 else "-"
        a["top_tether"].set_data([pulley[1], p[1]], [pulley[0], p[0]])
        a["top_tether"].set_linestyle(style)
        a["side_tether"].set_data(
            [math.hypot(pulley[0], pulley[1]), math.hypot(p[0], p[1])], [pulley[2], p[2]]
        )
        a["side_tether"].set_linestyle(style)
        # active_zone is the observation's code: +1 toward p^I, -1 toward p^II (0: none).
        zone = int(state["active_zone"])
        if zone != 0:
            t = targets[0 if zone > 0 else 1]
            a["top_active"].set_data([t[1]], [t[0]])
            a["side_active"].set_data([math.hypot(t[0], t[1])], [t[2]])
        else:
            a["top_active"].set_data([], [])
            a["side_active"].set_data([], [])
        # Heading marker: matplotlib's marker angle is counter-clockwise from the screen's up; on
        # this map (north up, east right) a yaw psi (clockwise from north) is an angle of -psi.
        yaw_deg = math.degrees(float(state["yaw_rad"]))
        a["top_aircraft"].set_marker((3, 0, -yaw_deg))
        a["top_aircraft"].set_data([p[1]], [p[0]])
        a["side_aircraft"].set_data([math.hypot(p[0], p[1])], [p[2]])
        a["text"].set_text(
            f"t {float(state['t_s']):6.1f} s   Z {p[2]:5.1f} m   "
            f"roll {math.degrees(float(state['roll_rad'])):+5.0f} deg   "
            f"tension {float(state['tether_tension_n']):4.1f} N   slack {slack:4.1f} m"
        )

        # Fixed limits (redrawn only when the path leaves them), so that most frames only blit
        # the moving artists onto a cached background.
        x0, x1, y0, y1 = a["top_box"]
        lo = min(x0, y0, float(path[:, :2].min()) - 10.0)
        hi = max(x1, y1, float(path[:, :2].max()) + 10.0)
        s0, s1, z0, z1 = a["side_box"]
        limits = (lo, hi, s0, max(s1, float(dist.max()) + 10.0), z0, max(z1, path[:, 2].max() + 10))
        if limits != self._limits:
            self._limits = limits
            self.ax_top.set_xlim(lo, hi)
            self.ax_top.set_ylim(lo, hi)
            self.ax_side.set_xlim(limits[2], limits[3])
            self.ax_side.set_ylim(limits[4], limits[5])
            for artist in a["animated"]:
                artist.set_visible(False)
            self.canvas.draw()
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)
            for artist in a["animated"]:
                artist.set_visible(True)
        self.canvas.restore_region(self._background)
        for artist in a["animated"]:
            self.fig.draw_artist(artist)
        rgba = np.asarray(self.canvas.buffer_rgba())
        return np.array(rgba[:, :, :3])

    def close(self) -> None:
        self.fig.clear()
        self._artists = None
        self._limits = None
        self._background = None
