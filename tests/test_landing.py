"""The whole cycle with a landing from Python (issue 17): ``tetherfly.landing`` and
``tetherfly fly --mission takeoff-fly-land``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.test_cli import _run
from tetherfly import ParameterError
from tetherfly.landing import LANDING_PHASES, landing_lines, plot_approaches, simulate_cycle


def test_calm_cycle_lands_on_the_cradle() -> None:
    traj, report = simulate_cycle(wind="calm", seed=0)
    assert report["outcome"] == "landed", report
    ev = report["events"]
    assert ev["order_s"] >= 60.0
    assert ev["latch"]["speed_relative_to_slide_m_s"] <= 3.0
    assert abs(ev["touchdown"]["across_m"]) < 0.15
    # The landing's phases are in the trajectory, the aircraft ends on the slide.
    assert set(LANDING_PHASES) >= {"landing_final", "landing_flare", "landing_rollout"}
    assert "landing_final" in set(traj.phase.tolist())
    assert bool(traj.on_slide[-1])
    assert any("Landing: landed" in line for line in landing_lines(report))
    fig = plot_approaches([("calm", traj, report)])
    assert len(fig.axes) == 2
    zoomed = plot_approaches([("calm", traj, report)], zoom_m=30.0)
    # The final comes over the winch on the take-off course (from -X): the approach on the
    # left, the 4.5 m rails and 2 m beyond on the right.
    assert len(zoomed.axes) == 4 and zoomed.axes[1].get_xlim() == (4.5 - 30.0, 4.5 + 2.0)


def test_the_simplified_plant_is_refused_by_name() -> None:
    with pytest.raises(ParameterError, match=r"mission\.sim\.plant"):
        simulate_cycle(plant="simplified")


def test_fly_takeoff_fly_land_writes_the_report_and_the_approach_figure(tmp_path) -> None:
    out = tmp_path / "cycle"
    result = _run("fly", "--mission", "takeoff-fly-land", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "Landing: landed" in result.stdout
    assert (out / "landing_approach.png").stat().st_size > 10_000
    record = json.loads((out / "metrics.json").read_text())
    assert record["landing"]["outcome"] == "landed"
    assert np.isfinite(record["landing"]["time_to_land_s"])


def _report(outcome: str | None, cause: str | None, touchdown: dict | None, **extra) -> dict:
    return {
        "outcome": outcome,
        "cause": cause,
        "events": {"touchdown": touchdown, "side_strike_s": extra.get("strike_s")},
        "approach_tension_p50_n": extra.get("p50"),
        "approach_tension_p95_n": None,
        "approach_tension_max_n": None,
        "time_to_land_s": extra.get("time_to_land_s"),
    }


def _touchdown(across_m: float, sink_m_s: float) -> dict:
    return {
        "t_s": 90.0,
        "across_m": across_m,
        "along_m": 0.1,
        "sink_speed_m_s": sink_m_s,
        "speed_relative_to_slide_m_s": 2.0,
        "roll_rad": -0.1,
        "pitch_rad": 0.05,
        "heading_error_rad": 0.02,
    }


def test_touchdown_table_counts_outcomes_and_takes_first_contacts_of_misses_too() -> None:
    pytest.importorskip("rliable")
    from tetherfly.landing import table_markdown, touchdown_table

    reports = {
        "w": [
            _report("landed", None, _touchdown(-0.05, 0.4), p50=0.7, time_to_land_s=30.0),
            _report("hard_landing", "sink_speed", _touchdown(0.12, 1.3), p50=0.9),
            _report("missed_landing", "side_strike", None, p50=1.1),
            # The wreck's contact after a strike is no touchdown; its latch no landing.
            _report("missed_landing", "side_strike", _touchdown(3.0, 5.0), strike_s=89.0),
            _report("hard_landing", "pitch", None, time_to_land_s=40.0),
            _report(None, None, None),
        ]
    }
    (row,) = touchdown_table(reports, reps=200)
    assert (row["n"], row["landed"]) == (6, 1)
    lo, hi = row["landed_ci"]
    assert 0.0 < lo < 1 / 6 < hi < 1.0
    assert row["outcomes"] == {
        "landed": 1,
        "hard_landing:sink_speed": 1,
        "hard_landing:pitch": 1,
        "missed_landing:side_strike": 2,
        "undecided": 1,
    }
    # |across| over the two first contacts (a miss's included), the time to land over the one
    # landing, the tension over the three that report it; nothing where nothing is defined.
    lateral = row["lateral error (abs, across)"]
    assert lateral["n"] == 2 and lateral["iqm"] == pytest.approx(0.085)
    assert row["sink speed"]["iqm"] == pytest.approx(0.85)
    assert row["roll (abs)"]["iqm"] == pytest.approx(np.degrees(0.1))
    assert row["time to land"]["n"] == 1 and row["time to land"]["iqm"] == 30.0
    assert row["approach tension p50"]["n"] == 3
    assert row["approach tension p95"] == {"iqm": None, "ci": [None, None], "n": 0}
    md = table_markdown([row])
    assert "| w | 1/6 |" in md and "missed_landing:side_strike 2" in md
    assert "| approach tension p95 (N) | - (n 0) |" in md


def test_landing_module_prints_the_table_and_writes_the_figure(tmp_path, capsys) -> None:
    pytest.importorskip("rliable")
    from tetherfly.landing import main

    fig = tmp_path / "approaches.png"
    main(["--seeds", "1", "--winds", "calm", "--figure", str(fig), "--plotted", "1"])
    out = capsys.readouterr().out
    assert "| calm | 1/1 |" in out and "| lateral error (abs, across) (m) |" in out
    assert fig.stat().st_size > 10_000
    with pytest.raises(SystemExit):
        main(["--seeds", "0"])
