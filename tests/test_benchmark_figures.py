"""The evaluate figures (issue 16 item 7): every seed of every group, the ground station, a wind
arrow, the targets from the configuration in the legend, where and why failed episodes ended,
one colour per policy across figures, a unit on every axis."""

from __future__ import annotations

import re

import matplotlib
import numpy as np
import pytest

from tetherfly import benchmark as bm

matplotlib.use("Agg")
pytest.importorskip("rliable")

TARGETS = [[35.0, 50.0, 45.0], [-35.0, 45.0, 45.0]]
HIGH = {"controller": {"high": {"target_1_xyz_m": TARGETS[0], "target_2_xyz_m": TARGETS[1]}}}
WIND = bm.SUITES["paper"][2]["groups"]  # the side wind from the right and from the left
SUITE = [
    {
        "name": "two-sides",
        "groups": [
            {
                "options": {**g["options"], "params": HIGH, "episode_duration_s": 60.0},
                "seeds": g["seeds"][:2],
            }
            for g in WIND
        ],
    }
]


@pytest.fixture(scope="module")
def comparison():
    return bm.compare(["random"], suite=SUITE, keep_logs=True, reps=200)


def _units_ok(label: str) -> bool:
    return re.fullmatch(r"[^()]+ \(([^(),]+)\)", label) is not None


def test_the_flights_figure_shows_every_episode_and_what_it_needs(comparison):
    logs = {label: res["logs"] for label, res in comparison["policies"].items()}
    colors = bm.policy_colors(list(logs))
    assert colors["reference"] == "black" and colors["random"] != "black"
    fig = bm.plots.comparison_figure(logs, colors)
    ax_xy, ax_z = fig.axes[0], fig.axes[1]
    for label, res in comparison["policies"].items():
        episodes = res["total"]["episodes"]
        assert episodes == 4  # both groups, both seeds
        drawn = [
            ln
            for ln in ax_xy.lines
            if ln.get_color() == colors[label] and ln.get_linestyle() == "-"
        ]
        assert len(drawn) == episodes
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "ground station" in texts
    assert any("(35, 50, 45) m" in t and "(-35, 45, 45) m" in t for t in texts)  # from the config
    assert "target altitude 45 m" in texts
    causes = {e["termination"] for e in comparison["policies"]["random"]["episodes"]} - {None}
    assert causes and all(f"end: {c}" in texts for c in causes)
    markers = [
        ln
        for ln in ax_xy.lines
        if ln.get_linestyle() in ("None", "") and ln.get_color() == colors["random"]
    ]
    assert len(markers) == sum(
        1 for e in comparison["policies"]["random"]["episodes"] if not e["success"]
    )
    arrows = [a for a in ax_xy.texts if getattr(a, "arrow_patch", None) is not None]
    assert len(arrows) == 2  # one per mean wind: from the right and from the left
    assert "3.5 m/s at 50 m" in ax_xy.get_title()
    for ax in (ax_xy, ax_z):
        assert _units_ok(ax.get_xlabel()) and _units_ok(ax.get_ylabel())


def test_the_profiles_figure_keeps_the_colours_and_has_units(comparison):
    colors = bm.policy_colors(list(comparison["policies"]))
    fig = bm.plots.profiles_figure(comparison, colors=colors, reps=200)
    assert len(fig.axes) == len(bm.plots.PROFILE_METRICS)
    for ax in fig.axes:
        curves = {ln.get_label(): ln.get_color() for ln in ax.lines}
        assert curves == colors
        assert _units_ok(ax.get_xlabel()) and _units_ok(ax.get_ylabel())
        # Every episode of the random policy failed: its profile stays at 0.
        (random_line,) = [ln for ln in ax.lines if ln.get_label() == "random"]
        assert np.all(random_line.get_ydata() == 0.0)
