"""The mission figures a reader takes in at a glance (issue 16, item 7): units on every axis,
one unit per axis, labelled events, fig. 11's course without +-180 deg jumps, fig. 5 as one
tether pull."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import tetherfly
from tetherfly import plots

UNIT = re.compile(r"\(([^()]+)\)\s*$")


@pytest.fixture(scope="module")
def flight() -> tetherfly.Trajectory:
    # Front wind: the course crosses +-180 deg.
    return tetherfly.simulate(duration_s=120.0, wind="front", seed=3)


MAKERS = {
    "pattern": plots.plot_pattern,
    "turning": plots.plot_turning,
    "altitude": plots.plot_altitude,
    "airspeed": plots.plot_airspeed,
    "tether_transient": plots.plot_tether_transient,
}


@pytest.mark.parametrize("name", sorted(MAKERS))
def test_every_axis_has_one_unit_and_a_legend(flight, name: str) -> None:
    fig = MAKERS[name](flight)
    for ax in fig.axes:
        for label in (ax.get_ylabel(), ax.get_xlabel() or "time (s)"):
            assert UNIT.search(label), f"{name}: axis label {label!r} names no unit"
        assert ax.get_legend() is not None, f"{name}: {ax.get_ylabel()} has no legend"
        # One unit per axis: no line of the axis names another unit in its legend label.
        unit = UNIT.search(ax.get_ylabel()).group(1)
        for line in ax.get_lines():
            other = UNIT.search(line.get_label())
            assert other is None or other.group(1) == unit, (name, line.get_label(), unit)
    fig.clear()


def test_the_course_has_no_jump_and_the_switches_stay_steps(flight) -> None:
    assert np.abs(np.diff(flight.course_rad)).max() > np.pi  # atan2 wraps in this flight
    course, ref = plots.unwrapped_course_rad(flight)
    assert np.abs(np.diff(course)).max() < np.radians(20.0)
    # The reference steps at the target switches, by less than a full turn, and the course
    # ends each leg near its reference (no 360 deg offset between the two).
    steps = np.abs(np.diff(ref))
    assert 4 <= (steps > np.radians(20.0)).sum() <= 30 and steps.max() < 2 * np.pi
    legs = np.flatnonzero(steps > np.radians(20.0))
    assert np.all(np.abs(course[legs] - ref[legs]) < np.pi)
    fig = plots.plot_turning(flight)
    drawn = fig.axes[0].get_lines()[1].get_ydata()
    np.testing.assert_allclose(drawn, np.degrees(course))
    fig.clear()


def test_the_event_lines_are_labelled() -> None:
    # The strong front wind (model version 1's): the glider stalls briefly in a turn at 27 s,
    # an event drawn in red (the paper's 3.5 m/s winds no longer stall).
    flight = tetherfly.simulate(duration_s=60.0, wind="front_strong", seed=1)
    fig = plots.plot_altitude(flight)
    texts = " ".join(t.get_text() for t in fig.axes[0].texts)
    for label in ("lift-off", "safe altitude", "figure-of-eight", "stall"):
        assert label in texts, (label, texts)
    stall = next(t for t in fig.axes[0].texts if "stall" in t.get_text())
    assert stall.get_color() == "tab:red"
    # One dotted line per event in every panel.
    events = [k for k, _, _ in plots.EVENT_MARKS if flight.events.get(k) is not None]
    for ax in fig.axes:
        assert sum(1 for line in ax.get_lines() if line.get_linestyle() == ":") >= len(events)
    fig.clear()


def test_fig05_shows_one_pull_on_three_axes(flight) -> None:
    t0, t1 = plots.tether_transient_window(flight)
    pulls = plots.tether_pulls(flight)
    inside = [p for p in pulls if p[0] < t1 and p[1] > t0]
    assert len(inside) == 1, (t0, t1, inside)
    # Shorter than one cycle of the pattern (about 27 s here), after the eight began.
    assert t1 - t0 < 20.0 and inside[0][0] >= flight.events["figure_eight_s"]
    fig = plots.plot_tether_transient(flight)
    units = [UNIT.search(ax.get_ylabel()).group(1) for ax in fig.axes]
    assert units == ["m/s", "cm", "N"]
    xlim = fig.axes[0].get_lines()[0].get_xdata()
    assert xlim.min() >= t0 and xlim.max() <= t1
    fig.clear()


def test_save_figures_writes_the_five(flight, tmp_path: Path) -> None:
    paths = plots.save_figures(flight, tmp_path)
    assert sorted(paths) == sorted(plots.FIGURE_FILES)
    assert all(p.stat().st_size > 10_000 for p in paths.values())
