"""Figures of a simulated mission, laid out like the paper's (Fagiano et al. 2017):

- :func:`plot_pattern`: the flight pattern in the (X, Y) plane with the targets and the ground
  station (Fig. 10a);
- :func:`plot_turning`: course, roll and aileron vs time with their references (Fig. 11);
- :func:`plot_altitude`: altitude, pitch, and distance / tether length / spring compression /
  slack (Fig. 12);
- :func:`plot_airspeed`: airspeed with its reference, and thrust (Fig. 13);
- :func:`plot_tether_transient`: a tether pull: airspeed, winch speed and its reference, spring
  compression and tether force (Fig. 5).

Each function returns a ``matplotlib.figure.Figure`` drawn on an Agg canvas (no pyplot, no
display needed); :func:`save_figures` writes all of them as PNG files. Angles are in degrees in
the plots. The (X, Y) plots are drawn as a map: Y (east) to the right, X (north) up, so that a
right-bank turn is clockwise on the page.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tetherfly.simulate import Trajectory

#: File names written by :func:`save_figures`, by figure.
FIGURE_FILES = {
    "pattern": "fig10_pattern_xy.png",
    "turning": "fig11_course_roll_aileron.png",
    "altitude": "fig12_altitude_pitch_tether.png",
    "airspeed": "fig13_airspeed_thrust.png",
    "tether_transient": "fig05_tether_transient.png",
}

_DPI = 120


def _figure(width_in: float, height_in: float) -> Figure:
    fig = Figure(figsize=(width_in, height_in), dpi=_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _events_lines(ax: Axes, traj: Trajectory) -> None:
    """Dotted vertical lines at the mission's phase events."""
    for key in ("liftoff_s", "safe_altitude_s", "figure_eight_s"):
        t = traj.events.get(key)
        if t is not None:
            ax.axvline(float(t), color="0.6", lw=0.7, ls=":")


def _finish(axes: np.ndarray, traj: Trajectory, legend_loc: str) -> None:
    """The time-series panels' common dress: event lines, grid, legend, and the run's title."""
    for ax in axes:
        _events_lines(ax, traj)
        ax.grid(True, alpha=0.3)
        ax.legend(loc=legend_loc, fontsize=8)
    axes[0].set_title(_title(traj), fontsize=9)


def _title(traj: Trajectory) -> str:
    wind = traj.config.get("sim", {}).get("wind", {})
    plant = traj.config.get("sim", {}).get("plant", "")
    speed = wind.get("speed_m_s", wind.get("mean_speed_m_s"))
    wind_txt = f", wind {speed:.1f} m/s" if isinstance(speed, (int, float)) else ""
    return f"tetherfly mission (plant {plant}{wind_txt}, seed {traj.seed})"


def plot_pattern(traj: Trajectory, *, from_s: float | None = None) -> Figure:
    """Flight pattern in the (X, Y) plane, ground station 'o', targets p^I, p^II '^' (Fig. 10a).

    ``from_s`` drops the samples before that time (e.g. the take-off and transition, as in the
    paper's Fig. 16).
    """
    fig = _figure(6.0, 5.5)
    ax = fig.add_subplot()
    keep = slice(None) if from_s is None else traj.t_s >= from_s
    p = traj.position_m[keep]
    ax.plot(p[:, 1], p[:, 0], color="tab:blue", lw=1.0, label="aircraft path")
    ax.plot([0.0], [0.0], "o", color="k", mfc="none", ms=9, label="ground station")
    targets = traj.targets_xyz_m
    ax.plot(targets[:, 1], targets[:, 0], "^", color="tab:green", ms=10, label="targets")
    for name, t in zip(("p$^{I}$", "p$^{II}$"), targets, strict=True):
        ax.annotate(name, (t[1], t[0]), textcoords="offset points", xytext=(6, 6))
    ax.set_xlabel("Y, east (m)")
    ax.set_ylabel("X, north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(_title(traj), fontsize=9)
    return fig


def plot_turning(traj: Trajectory) -> Figure:
    """(a) course and its reference, (b) roll and its reference, (c) aileron (Fig. 11)."""
    fig = _figure(8.0, 7.0)
    axes = fig.subplots(3, 1, sharex=True)
    t = traj.t_s
    deg = np.degrees
    axes[0].plot(t, deg(traj.course_ref_rad), color="k", lw=1.0, label=r"$\gamma_{ref}$")
    axes[0].plot(t, deg(traj.course_rad), color="tab:blue", lw=1.0, ls="--", label=r"$\gamma$")
    axes[0].set_ylabel("course (deg)")
    axes[1].plot(t, deg(traj.roll_ref_rad), color="k", lw=1.0, label=r"$\varphi_{ref}$")
    axes[1].plot(t, deg(traj.roll_rad), color="tab:blue", lw=1.0, ls="--", label=r"$\varphi$")
    axes[1].set_ylabel("roll (deg)")
    axes[2].plot(t, deg(traj.aileron_rad), color="tab:blue", lw=1.0, label=r"$u_\varphi$")
    axes[2].set_ylabel("aileron (deg)")
    axes[2].set_xlabel("time (s)")
    _finish(axes, traj, "upper right")
    return fig


def plot_altitude(traj: Trajectory) -> Figure:
    """(a) altitude and its reference, (b) pitch and its reference, (c) distance from the
    station, tether length, spring compression (x 100, cm) and slack length (Fig. 12)."""
    fig = _figure(8.0, 7.0)
    axes = fig.subplots(3, 1, sharex=True)
    t = traj.t_s
    axes[0].plot(t, traj.altitude_ref_m, color="k", lw=1.0, ls=":", label=r"$p_{Z,ref}$")
    axes[0].plot(t, traj.altitude_m, color="tab:blue", lw=1.0, ls="--", label=r"$p_Z$")
    axes[0].set_ylabel("altitude (m)")
    axes[1].plot(t, np.degrees(traj.pitch_ref_rad), color="k", lw=1.0, label=r"$\theta_{ref}$")
    axes[1].plot(
        t, np.degrees(traj.pitch_rad), color="tab:blue", lw=1.0, ls="-.", label=r"$\theta$"
    )
    axes[1].set_ylabel("pitch (deg)")
    axes[2].plot(t, traj.distance_m, color="k", lw=1.0, label=r"$\|p\|$ (m)")
    axes[2].plot(t, traj.tether_length_m, color="tab:blue", lw=1.0, ls="--", label="tether (m)")
    axes[2].plot(
        t,
        100.0 * traj.spring_compression_m,
        color="tab:orange",
        lw=1.0,
        ls=":",
        label="spring compression (cm)",
    )
    axes[2].plot(t, traj.slack_length_m, color="tab:red", lw=1.0, ls="-.", label="slack length (m)")
    axes[2].set_xlabel("time (s)")
    _finish(axes, traj, "upper left")
    return fig


def plot_airspeed(traj: Trajectory) -> Figure:
    """Airspeed with its reference (upper) and propeller thrust (lower) (Fig. 13)."""
    fig = _figure(8.0, 5.0)
    axes = fig.subplots(2, 1, sharex=True)
    t = traj.t_s
    axes[0].plot(t, traj.airspeed_ref_m_s, color="k", lw=1.0, label=r"$v_{a,ref}$")
    axes[0].plot(t, traj.airspeed_m_s, color="tab:blue", lw=1.0, ls="--", label=r"$v_a$")
    axes[0].set_ylabel("airspeed (m/s)")
    axes[1].plot(t, traj.thrust_n, color="tab:blue", lw=1.0, label=r"thrust $u_m$")
    axes[1].set_ylabel("thrust (N)")
    axes[1].set_xlabel("time (s)")
    _finish(axes, traj, "upper right")
    return fig


def tether_transient_window(traj: Trajectory, half_width_s: float = 3.0) -> tuple[float, float]:
    """The time window of :func:`plot_tether_transient`: around the largest tension peak after
    lift-off (the whole trajectory if the aircraft never lifted off)."""
    start = traj.events.get("liftoff_s")
    mask = traj.t_s >= (float(start) if start is not None else traj.t_s[0])
    if not np.any(mask):
        return float(traj.t_s[0]), float(traj.t_s[-1])
    idx = np.flatnonzero(mask)
    peak = idx[int(np.argmax(traj.tether_tension_n[idx]))]
    t_peak = float(traj.t_s[peak])
    return max(float(traj.t_s[0]), t_peak - half_width_s), min(
        float(traj.t_s[-1]), t_peak + half_width_s
    )


def plot_tether_transient(traj: Trajectory, window_s: tuple[float, float] | None = None) -> Figure:
    """A tether pull (Fig. 5): airspeed, winch speed and its reference, spring compression
    (x 10, dm) and the tether force, around the largest tension peak after lift-off."""
    t0, t1 = window_s if window_s is not None else tether_transient_window(traj)
    keep = (traj.t_s >= t0) & (traj.t_s <= t1)
    t = traj.t_s[keep]
    fig = _figure(8.0, 4.5)
    ax = fig.add_subplot()
    ax.plot(t, traj.airspeed_m_s[keep], color="k", lw=1.2, label="airspeed (m/s)")
    ax.plot(t, traj.winch_speed_m_s[keep], color="tab:blue", ls="--", label="winch speed (m/s)")
    ax.plot(
        t,
        traj.winch_speed_ref_m_s[keep],
        color="tab:blue",
        ls=":",
        label="winch speed ref. (m/s)",
    )
    ax.plot(
        t,
        10.0 * traj.spring_compression_m[keep],
        color="tab:orange",
        ls="-.",
        label="spring compression (dm)",
    )
    ax.plot(
        t,
        traj.tether_tension_n[keep],
        color="tab:red",
        lw=0.8,
        ls="-.",
        label="tether force (N)",
    )
    ax.set_xlabel("time (s)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"tether pull, {t0:.1f}-{t1:.1f} s", fontsize=9)
    return fig


def save_figures(traj: Trajectory, out_dir: str | os.PathLike[str]) -> dict[str, Path]:
    """Writes the five figures as PNG files into ``out_dir`` (created if needed); returns the
    paths by figure name (the keys of :data:`FIGURE_FILES`)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    makers = {
        "pattern": plot_pattern,
        "turning": plot_turning,
        "altitude": plot_altitude,
        "airspeed": plot_airspeed,
        "tether_transient": plot_tether_transient,
    }
    paths: dict[str, Path] = {}
    for name, make in makers.items():
        fig = make(traj)
        path = out / FIGURE_FILES[name]
        fig.savefig(path)
        fig.clear()
        paths[name] = path
    return paths
