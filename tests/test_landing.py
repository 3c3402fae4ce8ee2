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
