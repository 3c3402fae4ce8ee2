"""The benchmark's figures: every policy's flights per scenario (:func:`plot_comparison`) and the
performance profiles (:func:`plot_profiles`), one colour per policy in both
(:func:`policy_colors`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tetherfly.benchmark.metrics import METRICS_BY_KEY, EpisodeLog
from tetherfly.benchmark.stats import DEFAULT_REPS, performance_profile, ranked_scores

#: Markers of the end of a failed episode, by termination cause (docs/tasks.md).
END_MARKERS = {"crash": "X", "stall": "v", "tether_limit": "s", "envelope": "D", "numerical": "*"}
#: The metrics whose performance profiles are drawn (each lower-is-better).
PROFILE_METRICS = (
    "altitude_rms_error_m",
    "altitude_max_drop_m",
    "tension_p95_n",
    "thrust_energy_per_cycle_j",
)
_PALETTE = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def policy_colors(labels: Sequence[str]) -> dict[str, Any]:
    """One colour per policy: the reference black, the others in order of ``labels`` (pass the
    same labels, in the same order, to every figure)."""
    colors: dict[str, Any] = {}
    others = iter(_PALETTE * (1 + len(labels) // len(_PALETTE)))
    for label in labels:
        colors[label] = "black" if label == "reference" else next(others)
    return colors


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _wind_params(wind: Any) -> dict[str, Any] | None:
    if isinstance(wind, dict):
        return wind
    if isinstance(wind, str) and wind != "random":
        from tetherfly.benchmark.suites import preset_wind

        return preset_wind(wind)
    return None


def _wind_text(w: dict[str, Any]) -> str:
    speed = float(w["mean_speed_m_s"])
    if speed <= 0.0:
        return "no mean wind"
    return f"{speed:.1f} m/s at {w['reference_height_m']:g} m"


def _draw_winds(ax: Any, winds: list[dict[str, Any]]) -> None:
    """An arrow per distinct mean wind in the top right corner, pointing where the wind blows,
    in the (Y, X) axes."""
    for j, w in enumerate(winds):
        if float(w["mean_speed_m_s"]) <= 0.0:
            continue
        to = float(w["direction_from_rad"]) + math.pi
        dx, dy = math.sin(to), math.cos(to)  # horizontal axis Y, vertical X
        ax.annotate(
            "",
            xy=(0.93 - 0.12 * j, 0.9),
            xycoords="axes fraction",
            xytext=(-20 * dx, -20 * dy),
            textcoords="offset points",
            arrowprops={"arrowstyle": "-|>", "color": "tab:cyan", "lw": 1.8},
        )


def plot_comparison(
    logs: dict[str, dict[str, list[EpisodeLog]]],
    path: str | Path,
    colors: dict[str, Any] | None = None,
) -> Path:
    """:func:`comparison_figure` saved to ``path``."""
    return _save(comparison_figure(logs, colors), path)


def comparison_figure(
    logs: dict[str, dict[str, list[EpisodeLog]]], colors: dict[str, Any] | None = None
) -> Any:
    """The matplotlib figure: one column per scenario, the (X, Y) pattern (top) and the altitude
    (bottom) of every episode of each policy (``logs[label][scenario]``), with the ground
    station, the targets and the altitude reference of the episodes' configuration, an arrow
    per mean wind, and a marker where a failed episode ended, by cause."""
    plt = _pyplot()
    labels = list(logs)
    colors = colors or policy_colors(labels)
    scenarios = list(dict.fromkeys(sc for label in labels for sc in logs[label]))
    fig, axes = plt.subplots(2, len(scenarios), figsize=(3.8 * len(scenarios), 7.4), squeeze=False)
    handles: dict[str, Any] = {}
    for j, sc in enumerate(scenarios):
        ax_xy, ax_z = axes[0, j], axes[1, j]
        targets: dict[tuple[float, ...], tuple[np.ndarray, float]] = {}
        winds: dict[str, dict[str, Any]] = {}
        for label in labels:
            for lg in logs[label].get(sc, []):
                c = colors[label]
                (line,) = ax_xy.plot(lg.position_m[:, 1], lg.position_m[:, 0], lw=0.6, color=c)
                ax_z.plot(lg.t_s, lg.position_m[:, 2], lw=0.6, color=c, alpha=0.8)
                handles.setdefault(label, line)
                if lg.terminated and lg.termination is not None:
                    mk = END_MARKERS.get(lg.termination, "o")
                    end = lg.position_m[-1]
                    ax_xy.plot(end[1], end[0], mk, color=c, ms=6, mec="k", mew=0.5)
                    ax_z.plot(lg.t_s[-1], end[2], mk, color=c, ms=6, mec="k", mew=0.5)
                    handles.setdefault(
                        f"end: {lg.termination}",
                        plt.Line2D([], [], ls="", marker=mk, color="grey", mec="k", mew=0.5),
                    )
                if lg.targets_xyz_m is not None:
                    targets[(*lg.targets_xyz_m.ravel(), lg.z_ref_m)] = (
                        lg.targets_xyz_m,
                        lg.z_ref_m,
                    )
                w = _wind_params(lg.meta.get("wind"))
                if w is not None:
                    winds[repr(sorted((k, str(v)) for k, v in w.items()))] = w
        gs = ax_xy.plot(0.0, 0.0, "o", color="k", mfc="white", ms=7)[0]
        handles.setdefault("ground station", gs)
        for xyz, z_ref in targets.values():
            tg = ax_xy.plot(xyz[:, 1], xyz[:, 0], "^", color="tab:olive", ms=8, mec="k")[0]
            for name, p in zip(("p$^{I}$", "p$^{II}$"), xyz, strict=False):
                ax_xy.annotate(name, (p[1], p[0]), textcoords="offset points", xytext=(5, 4))
            handles.setdefault(
                "targets p$^{I}$, p$^{II}$ ("
                + ", ".join(f"({p[0]:g}, {p[1]:g}, {p[2]:g}) m" for p in xyz)
                + ")",
                tg,
            )
            ref = ax_z.axhline(z_ref, color="tab:olive", lw=0.8, ls=":")
            handles.setdefault(f"target altitude {z_ref:g} m", ref)
        _draw_winds(ax_xy, list(winds.values()))
        texts = list(dict.fromkeys(_wind_text(w) for w in winds.values()))
        ax_xy.set_title(f"{sc}\nwind {', '.join(texts)}" if texts else sc, fontsize=9)
        if any(float(w["mean_speed_m_s"]) > 0.0 for w in winds.values()):
            handles.setdefault(
                "mean wind (where it blows)",
                plt.Line2D([], [], color="tab:cyan", marker=">", lw=1.8),
            )
        ax_xy.set_xlabel("Y (m)")
        ax_xy.set_ylabel("X (m)")
        ax_xy.set_aspect("equal", adjustable="datalim")
        ax_z.set_xlabel("t (s)")
        ax_z.set_ylabel("Z (m)")
    fig.legend(
        list(handles.values()),
        list(handles),
        loc="lower center",
        ncol=min(4, len(handles)),
        fontsize=8,
        frameon=False,
    )
    fig.tight_layout(rect=(0, 0.06 + 0.025 * (len(handles) // 4), 1, 1))
    return fig


def _save(fig: Any, path: str | Path) -> Path:
    plt = _pyplot()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _strata(res: dict[str, Any], key: str) -> list[np.ndarray]:
    names = [row["scenario"] for row in res["scenarios"]]
    metric = METRICS_BY_KEY[key]
    out = []
    for sc in names:
        eps = [e for e in res["episodes"] if e["scenario"] == sc]
        values = np.asarray([e[key] for e in eps], dtype=float)
        ok = np.asarray([bool(e["success"]) for e in eps], dtype=bool)
        out.append(ranked_scores(metric, values, ok))
    return out


def plot_profiles(
    comparison: dict[str, Any],
    path: str | Path,
    metrics: Sequence[str] = PROFILE_METRICS,
    colors: dict[str, Any] | None = None,
    reps: int = DEFAULT_REPS,
) -> Path:
    """:func:`profiles_figure` saved to ``path``."""
    return _save(profiles_figure(comparison, metrics, colors, reps), path)


def profiles_figure(
    comparison: dict[str, Any],
    metrics: Sequence[str] = PROFILE_METRICS,
    colors: dict[str, Any] | None = None,
    reps: int = DEFAULT_REPS,
) -> Any:
    """Performance profiles (rliable): for each metric, the fraction of all episodes (training
    runs x episodes) that succeeded with a value below tau, against tau, with 95 % stratified
    bootstrap bands, one curve per policy of ``comparison`` (:func:`tetherfly.benchmark.compare`).
    """
    from rliable import plot_utils

    plt = _pyplot()
    policies = comparison["policies"]
    colors = colors or policy_colors(list(policies))
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.2 * len(metrics), 3.8), squeeze=False)
    for ax, key in zip(axes[0], metrics, strict=True):
        m = METRICS_BY_KEY[key]
        strata = {label: _strata(res, key) for label, res in policies.items()}
        finite = np.concatenate([np.concatenate(s) for s in strata.values()])
        finite = -finite[np.isfinite(finite)]
        top = float(np.max(finite)) * 1.05 if finite.size else 1.0
        taus = np.linspace(0.0, top, 101)
        profiles, bands = {}, {}
        for label, s in strata.items():
            p = performance_profile(s, -taus, reps=reps)
            profiles[label], bands[label] = p["profile"], (p["lo"], p["hi"])
        plot_utils.plot_performance_profiles(
            profiles,
            taus,
            performance_profile_cis=bands,
            colors=colors,
            ax=ax,
            xlabel=f"{m.name}, threshold τ ({m.unit})",
            ylabel="fraction of episodes below τ (1)",
            labelsize="medium",
            ticklabelsize="small",
        )
        ax.set_ylim(0.0, 1.02)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(4, len(labels)), frameon=False)
    fig.suptitle(
        "Performance profiles: successful episodes with a value below τ "
        "(failed ones never count), 95 % stratified bootstrap bands",
        fontsize=9,
    )
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig
