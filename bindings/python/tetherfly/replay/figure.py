"""The replay's page: a plotly figure of 3-D scene, time series and animation frames, written as
one self-contained HTML file."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tetherfly import _core
from tetherfly._core import ParameterError
from tetherfly.replay.episodes import ReplayEpisode, line_nodes

#: Colour of each mission phase (the core's ``PHASE_NAMES``, in order): the paper's four, then
#: the landing's five (outbound, approach, final, flare, roll-out) in greens.
PHASE_COLORS = (
    "#8c8c8c",
    "#ff7f0e",
    "#9467bd",
    "#1f77b4",
    "#c7e9c0",
    "#a1d99b",
    "#74c476",
    "#31a354",
    "#006d2c",
)
#: Colours of the episodes' time series (cycled).
EPISODE_COLORS = (
    "#1f77b4",
    "#d62728",
    "#2ca02c",
    "#ff7f0e",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#17becf",
    "#bcbd22",
    "#7f7f7f",
)
#: Colour of the line from the ground station to the aircraft at the slider's instant.
LINE_COLOR = "#a0522d"
#: Colour of the aircraft (and of the time cursors) at the slider's instant.
NOW_COLOR = "#d62728"
#: Most animation frames a page holds; longer flights get a coarser frame period.
MAX_FRAMES = 300
#: Samples per second kept of each path and time series (the records are at 50 Hz).
PATH_RATE_HZ = 10.0
_PHASE_INDEX = {name: i for i, name in enumerate(_core.PHASE_NAMES)}


class MissingExtraError(ImportError):
    """plotly is not installed (the ``replay`` extra)."""


def require_plotly() -> Any:
    """``plotly.graph_objects``, or :class:`MissingExtraError` naming the extra."""
    try:
        import plotly.graph_objects as go
    except ImportError as err:
        raise MissingExtraError(
            'the replay needs plotly, which is not installed: pip install "tetherfly[replay]"'
        ) from err
    return go


def write_html(
    episodes: Sequence[ReplayEpisode],
    path: str | os.PathLike[str],
    title: str = "",
    frame_period_s: float | None = None,
) -> Path:
    """Writes the replay of ``episodes`` as one self-contained HTML file at ``path``
    (plotly's JavaScript inlined); returns the path. ``frame_period_s``: simulated time
    between animation frames (default: 0.5 s, coarser if the flights would need more than
    :data:`MAX_FRAMES` frames)."""
    if not episodes:
        raise ParameterError("replay: no episode to replay")
    figure = build_figure(episodes, title, frame_period_s)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.write_html(
        path,
        include_plotlyjs=True,
        full_html=True,
        auto_play=False,
        config={"displaylogo": False, "responsive": True},
    )
    return path


def _frame_times(episodes: Sequence[ReplayEpisode], period_s: float | None) -> np.ndarray:
    t0 = min(float(e.t_s[0]) for e in episodes)
    t1 = max(float(e.t_s[-1]) for e in episodes)
    if period_s is None:
        period_s = max(0.5, (t1 - t0) / (MAX_FRAMES - 1))
    elif not (math.isfinite(period_s) and period_s > 0.0):
        raise ParameterError(f"replay: frame_period_s must be > 0, got {period_s!r}")
    count = min(MAX_FRAMES - 1, math.floor((t1 - t0) / period_s) + 1)
    times = t0 + period_s * np.arange(count)
    # The last frame is the last instant, where the longest flight ends.
    return np.append(times, t1) if t1 > times[-1] + 1e-9 else times


def _thin(episode: ReplayEpisode, rate_hz: float) -> np.ndarray:
    """Indices of the samples kept for the paths and series: about ``rate_hz``, evenly
    spaced, and the last one (where a path ends)."""
    t = episode.t_s
    if t.shape[0] < 2:
        return np.arange(t.shape[0])
    dt = float(np.median(np.diff(t)))
    step = max(1, round(1.0 / (rate_hz * dt))) if dt > 0 else 1
    keep = np.arange(0, t.shape[0], step)
    return keep if keep[-1] == t.shape[0] - 1 else np.append(keep, t.shape[0] - 1)


def _phase_codes(phase: np.ndarray) -> np.ndarray:
    return np.asarray([_PHASE_INDEX.get(str(p), 0) for p in phase], dtype=np.int64)


def _phase_colorscale() -> list[list[Any]]:
    """A stepwise colour scale over the phase codes 0..P-1 (cmin -0.5, cmax P - 0.5)."""
    count = len(PHASE_COLORS)
    scale: list[list[Any]] = []
    for k, color in enumerate(PHASE_COLORS):
        scale += [[k / count, color], [(k + 1) / count, color]]
    return scale


def build_figure(
    episodes: Sequence[ReplayEpisode], title: str = "", frame_period_s: float | None = None
) -> Any:
    """The replay's ``plotly.graph_objects.Figure`` (what :func:`write_html` writes)."""
    go = require_plotly()
    from plotly.subplots import make_subplots

    fig = make_subplots(
        rows=3,
        cols=2,
        column_widths=[0.6, 0.4],
        specs=[
            [{"type": "scene", "rowspan": 3}, {"type": "xy"}],
            [None, {"type": "xy"}],
            [None, {"type": "xy"}],
        ],
        shared_xaxes=True,
        vertical_spacing=0.06,
        horizontal_spacing=0.08,
    )
    series = (
        ("altitude Z (m)", lambda e: e.position_xyz_m[:, 2]),
        ("roll (deg)", lambda e: np.degrees(e.roll_rad)),
        ("tether tension (N)", lambda e: e.tension_n),
    )
    several = len(episodes) > 1
    # Many episodes (a suite) at half the rate: the page stays around 10 MB for 56 of 120 s.
    rate_hz = PATH_RATE_HZ if len(episodes) <= 10 else PATH_RATE_HZ / 2
    for k, episode in enumerate(episodes):
        keep = _thin(episode, rate_hz)
        p = episode.position_xyz_m[keep]
        color = EPISODE_COLORS[k % len(EPISODE_COLORS)]
        group = f"episode-{k}"
        label = episode.name + (f" ({episode.termination})" if episode.termination else "")
        fig.add_trace(
            go.Scatter3d(
                x=p[:, 1],
                y=p[:, 0],
                z=p[:, 2],
                mode="lines",
                line={
                    "color": _phase_codes(episode.phase[keep]),
                    "colorscale": _phase_colorscale(),
                    "cmin": -0.5,
                    "cmax": len(PHASE_COLORS) - 0.5,
                    "width": 4,
                },
                name=label,
                legendgroup=group,
                showlegend=False,
                hovertemplate=f"{episode.name}<br>"
                "Y %{x:.1f} m, X %{y:.1f} m, Z %{z:.1f} m<extra></extra>",
            ),
            row=1,
            col=1,
        )
        if several:
            # The episode's legend entry in its time series' colour (the path's colours are
            # the phases'); a click shows or hides the path, the end marker and the series.
            fig.add_trace(_legend_entry(go, label, color, group), row=1, col=1)
        if episode.termination:
            end = episode.position_xyz_m[-1]
            fig.add_trace(
                go.Scatter3d(
                    x=[end[1]],
                    y=[end[0]],
                    z=[end[2]],
                    mode="markers+text",
                    marker={"symbol": "x", "size": 8, "color": NOW_COLOR},
                    text=[f"{episode.termination} at {episode.t_s[-1]:.1f} s"],
                    textposition="top center",
                    name=f"{episode.name}: end",
                    legendgroup=group,
                    showlegend=False,
                ),
                row=1,
                col=1,
            )
        for row, (axis_title, values) in enumerate(series, start=1):
            fig.add_trace(
                go.Scatter(
                    x=episode.t_s[keep],
                    y=values(episode)[keep],
                    mode="lines",
                    line={"color": color if several else "#1f77b4", "width": 1.2},
                    name=label,
                    legendgroup=group,
                    showlegend=False,
                    hovertemplate=f"{episode.name}<br>t %{{x:.1f}} s: %{{y:.2f}}<extra></extra>",
                ),
                row=row,
                col=2,
            )
            fig.update_yaxes(title_text=axis_title, row=row, col=2)
    _add_static_scene(fig, go, episodes)
    for name, color in zip(_core.PHASE_NAMES, PHASE_COLORS, strict=True):
        # Legend entries of the path's colours.
        label = f"phase: {name.replace('_', ' ')}"
        fig.add_trace(_legend_entry(go, label, color, "phases"), row=1, col=1)
    times = _frame_times(episodes, frame_period_s)
    ranges = [_range(np.concatenate([values(e) for e in episodes])) for _, values in series]
    dynamic_start = len(fig.data)
    # The line and the aircraft in the scene, then one time cursor per series.
    places = [(1, 1), (1, 1), *((row, 2) for row in range(1, len(series) + 1))]
    initial = _dynamic_traces(go, episodes, float(times[0]), ranges)
    for trace, (row, col) in zip(initial, places, strict=True):
        fig.add_trace(trace, row=row, col=col)
    dynamic = list(range(dynamic_start, len(fig.data)))
    fig.frames = [
        go.Frame(
            name=f"{t:.2f}",
            data=_dynamic_traces(go, episodes, float(t), ranges),
            traces=dynamic,
        )
        for t in times
    ]
    _layout(fig, episodes, title, times, ranges)
    return fig


def _legend_entry(go: Any, name: str, color: str, group: str) -> Any:
    """A legend entry of a line colour that draws nothing (its one point is undefined)."""
    return go.Scatter3d(
        x=[None],
        y=[None],
        z=[None],
        mode="lines",
        line={"color": color, "width": 6},
        name=name,
        legendgroup=group,
        hoverinfo="skip",
    )


def _range(values: np.ndarray) -> tuple[float, float]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return (0.0, 1.0)
    lo, hi = float(finite.min()), float(finite.max())
    pad = 0.05 * (hi - lo) if hi > lo else 1.0
    return (lo - pad, hi + pad)


def _add_static_scene(fig: Any, go: Any, episodes: Sequence[ReplayEpisode]) -> None:
    """The ground station and the targets (each distinct target set once)."""
    fig.add_trace(
        go.Scatter3d(
            x=[0.0],
            y=[0.0],
            z=[0.0],
            mode="markers+text",
            marker={"symbol": "square", "size": 6, "color": "black"},
            text=["ground station"],
            textposition="bottom right",
            name="ground station",
        ),
        row=1,
        col=1,
    )
    seen: list[np.ndarray] = []
    for episode in episodes:
        t = episode.targets_xyz_m
        if any(np.array_equal(t, s) for s in seen):
            continue
        seen.append(t)
        fig.add_trace(
            go.Scatter3d(
                x=t[:, 1],
                y=t[:, 0],
                z=t[:, 2],
                mode="markers+text",
                marker={"symbol": "diamond", "size": 6, "color": "#2ca02c"},
                text=["p<sup>I</sup>", "p<sup>II</sup>"],
                textposition="top center",
                name="targets p<sup>I</sup>, p<sup>II</sup>",
                showlegend=len(seen) == 1,
                legendgroup="targets",
            ),
            row=1,
            col=1,
        )


def _sample_at(episode: ReplayEpisode, t: float) -> int:
    """The index of the last sample at or before ``t`` (the first before the start; an ended
    episode holds its last sample)."""
    i = int(np.searchsorted(episode.t_s, t, side="right")) - 1
    return min(max(i, 0), episode.t_s.shape[0] - 1)


def _dynamic_traces(
    go: Any, episodes: Sequence[ReplayEpisode], t: float, ranges: list[tuple[float, float]]
) -> list[Any]:
    """The traces each frame replaces: the aircraft, the line and the three time cursors."""
    idx = [_sample_at(e, t) for e in episodes]
    aircraft = np.asarray([e.position_xyz_m[i] for e, i in zip(episodes, idx, strict=True)])
    line_x: list[float | None] = []
    line_y: list[float | None] = []
    line_z: list[float | None] = []
    for episode, i in zip(episodes, idx, strict=True):
        nodes = line_nodes(episode)[i]
        nodes = nodes[np.isfinite(nodes).all(axis=1)]  # a lumped line's padding
        line_x += [*nodes[:, 1].tolist(), None]
        line_y += [*nodes[:, 0].tolist(), None]
        line_z += [*nodes[:, 2].tolist(), None]
    traces = [
        go.Scatter3d(
            x=line_x,
            y=line_y,
            z=line_z,
            mode="lines",
            line={"color": LINE_COLOR, "width": 3},
            name="tether (now)",
            legendgroup="now",
        ),
        go.Scatter3d(
            x=aircraft[:, 1],
            y=aircraft[:, 0],
            z=aircraft[:, 2],
            mode="markers",
            marker={"size": 5, "color": NOW_COLOR, "symbol": "circle"},
            name="aircraft (now)",
            legendgroup="now",
            text=[e.name for e in episodes],
            hovertemplate="%{text}<extra></extra>",
        ),
    ]
    for lo, hi in ranges:
        traces.append(
            go.Scatter(
                x=[t, t],
                y=[lo, hi],
                mode="lines",
                line={"color": NOW_COLOR, "width": 1.5, "dash": "dot"},
                showlegend=False,
                hoverinfo="skip",
            )
        )
    return traces


def _layout(
    fig: Any,
    episodes: Sequence[ReplayEpisode],
    title: str,
    times: np.ndarray,
    ranges: list[tuple[float, float]],
) -> None:
    play = {"frame": {"duration": 100, "redraw": True}, "fromcurrent": True, "transition": {}}
    pause = {"frame": {"duration": 0, "redraw": False}, "mode": "immediate", "transition": {}}
    steps = [
        {
            "method": "animate",
            "label": f"{t:.1f}",
            "args": [
                [f"{t:.2f}"],
                {"frame": {"duration": 0, "redraw": True}, "mode": "immediate", "transition": {}},
            ],
        }
        for t in times
    ]
    ended = sum(1 for e in episodes if e.termination)
    subtitle = (
        f"{len(episodes)} episodes, {ended} ended early"
        if len(episodes) > 1
        else episodes[0].name + (f", {episodes[0].termination}" if episodes[0].termination else "")
    )
    fig.update_layout(
        title={"text": f"{title or 'tetherfly replay'} <sup>{subtitle}</sup>", "x": 0.01},
        height=760,
        margin={"l": 10, "r": 10, "t": 60, "b": 10},
        legend={"x": 0.0, "y": 1.0, "bgcolor": "rgba(255,255,255,0.7)", "font": {"size": 10}},
        scene={
            # Right of the legend.
            "domain": {"x": [0.15, 0.6], "y": [0.0, 1.0]},
            "xaxis": {"title": {"text": "Y east (m)"}},
            "yaxis": {"title": {"text": "X north (m)"}},
            "zaxis": {"title": {"text": "Z altitude (m)"}},
            "aspectmode": "data",
            "camera": {"eye": {"x": -1.5, "y": -1.75, "z": 0.95}},
        },
        updatemenus=[
            {
                "type": "buttons",
                "direction": "left",
                "x": 0.0,
                "y": -0.02,
                "xanchor": "left",
                "yanchor": "top",
                "pad": {"t": 0, "r": 8},
                "buttons": [
                    {"label": "Play", "method": "animate", "args": [None, play]},
                    {"label": "Pause", "method": "animate", "args": [[None], pause]},
                ],
            }
        ],
        sliders=[
            {
                "active": 0,
                "x": 0.12,
                "y": -0.02,
                "len": 0.86,
                "xanchor": "left",
                "yanchor": "top",
                "currentvalue": {"prefix": "t = ", "suffix": " s", "font": {"size": 12}},
                # The step labels would overlap: only the current value is shown.
                "font": {"color": "rgba(0,0,0,0)"},
                "tickcolor": "rgba(0,0,0,0)",
                "steps": steps,
            }
        ],
    )
    for row, (lo, hi) in enumerate(ranges, start=1):
        fig.update_yaxes(range=[lo, hi], row=row, col=2)
    fig.update_xaxes(title_text="time (s)", row=3, col=2)
