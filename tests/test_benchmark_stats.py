"""The benchmark's statistics (tetherfly.benchmark.stats): rliable's estimates and intervals,
Wilson intervals for success, and the handling of failed episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tetherfly import benchmark as bm
from tetherfly.benchmark import stats

rliable_library = pytest.importorskip("rliable.library")
rliable_metrics = pytest.importorskip("rliable.metrics")


def test_wilson_interval_of_the_issues_example():
    lo, hi = bm.wilson_interval(30, 42)  # the hard suite's reference at commit 19fa004
    assert (round(100 * lo), round(100 * hi)) == (56, 83)
    lo, hi = bm.wilson_interval(14, 14)
    assert hi == pytest.approx(1.0) and 0.75 < lo < 0.8
    assert all(math.isnan(v) for v in bm.wilson_interval(0, 0))


def test_iqm_is_rliables_and_its_interval_agrees_with_rliables_bootstrap():
    rng = np.random.default_rng(1)
    strata = [rng.normal(5.0, 1.0, 14), rng.normal(7.0, 2.0, 14), rng.lognormal(1.0, 0.5, 9)]
    got = bm.iqm_interval(strata, reps=20_000, seed=3)
    assert got["iqm"] == pytest.approx(rliable_metrics.aggregate_iqm(np.concatenate(strata)))
    assert got["n"] == 37
    cols = [s.reshape(-1, 1) for s in strata]

    def iqm(*arrays):
        return np.array([rliable_metrics.aggregate_iqm(np.concatenate(arrays))])

    np.random.seed(0)  # noqa: NPY002 (rliable's bootstrap draws from the global generator)
    _, ci = rliable_library.get_interval_estimates({"x": cols}, iqm, reps=5000)
    lo, hi = np.asarray(ci["x"]).ravel()
    width = hi - lo
    # The same stratified bootstrap: endpoints within the Monte-Carlo error of 5000 replications.
    assert got["ci"][0] == pytest.approx(lo, abs=0.1 * width)
    assert got["ci"][1] == pytest.approx(hi, abs=0.1 * width)
    assert bm.iqm_interval([np.array([])])["iqm"] is None


def test_the_bootstrap_resamples_within_each_stratum():
    # Two strata far apart: every replication keeps 3 values of each, so the pooled IQM cannot
    # leave the band a within-stratum resampling allows.
    strata = [np.array([0.0, 0.0, 0.0]), np.array([10.0, 10.0, 10.0])]
    got = bm.iqm_interval(strata, reps=2000)
    assert got["iqm"] == pytest.approx(5.0) and got["ci"] == pytest.approx([5.0, 5.0])
    rng = np.random.default_rng(0)
    (res,) = stats.stratified_resamples([np.arange(5.0)], 100, rng)
    assert res.shape == (100, 5) and set(np.unique(res)) <= set(range(5))


def test_probability_of_improvement_is_rliables():
    rng = np.random.default_rng(2)
    x = [rng.normal(1.0, 1.0, 14), rng.normal(0.0, 1.0, 14)]
    y = [rng.normal(0.0, 1.0, 14), rng.normal(0.0, 1.0, 14)]
    got = bm.probability_of_improvement(x, y, reps=2000)
    expected = rliable_metrics.probability_of_improvement(np.stack(x, 1), np.stack(y, 1))
    assert got["p"] == pytest.approx(expected)
    assert got["ci"][0] < got["p"] < got["ci"][1]
    same = bm.probability_of_improvement([np.ones(5)], [np.ones(5)], reps=100)
    assert same["p"] == 0.5 and same["ci"] == [0.5, 0.5]


def test_intervals_are_reproducible_and_leave_the_global_rng_alone():
    np.random.seed(123)  # noqa: NPY002 (the global generator must stay untouched)
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    a = bm.iqm_interval([np.arange(20.0)], reps=500)
    b = bm.iqm_interval([np.arange(20.0)], reps=500)
    assert a == b
    np.testing.assert_array_equal(np.random.get_state()[1], before)  # noqa: NPY002


def _episode(scenario, success, **metrics):
    base = {m.key: 1.0 for m in bm.METRICS}
    return {"scenario": scenario, "success": success, "termination": None if success else "crash",
            **base, **metrics}  # fmt: skip


def test_failed_episodes_are_excluded_from_iqms_and_rank_last():
    # A policy that fails but "drops" less than the reference flew: its failures must not win.
    ref = [_episode("a", True, altitude_max_drop_m=8.0 + 0.1 * k) for k in range(14)]
    bad = [_episode("a", False, altitude_max_drop_m=0.5) for _ in range(12)]
    bad += [_episode("a", True, altitude_max_drop_m=20.0) for _ in range(2)]
    _, total = bm.summarize(bad, ["a"], reps=500)
    drop = total["metrics"]["altitude_max_drop_m"]
    assert drop["n"] == 2 and drop["iqm"] == pytest.approx(20.0)
    imp = bm.improvement_over(bad, ref, ["a"], reps=500)
    assert imp["altitude_max_drop_m"]["p"] == 0.0
    assert imp["success"]["p"] == pytest.approx((2 / 14) * 0.5)  # ties count one half
    # A metric undefined in a successful episode (no cycle) ranks below the defined ones too.
    scores = stats.ranked_scores(
        bm.METRICS_BY_KEY["crossings_per_cycle"], np.array([1.0, np.nan, 0.0]), np.ones(3, bool)
    )
    assert scores.tolist() == [0.0, -np.inf, -1.0]


def test_every_metric_column_is_the_same_aggregate():
    eps = [_episode("a", True, altitude_rms_error_m=float(k)) for k in range(8)]
    eps += [_episode("b", True, altitude_rms_error_m=float(k)) for k in range(8, 16)]
    rows, total = bm.summarize(eps, ["a", "b"], reps=300)
    assert set(total["metrics"]) == {m.key for m in bm.METRICS}
    for row in [*rows, total]:
        for stat in row["metrics"].values():
            assert set(stat) == {"iqm", "ci", "n"}
    assert total["metrics"]["altitude_rms_error_m"]["iqm"] == pytest.approx(7.5)  # IQM of 0..15
    assert rows[0]["metrics"]["altitude_rms_error_m"]["iqm"] == pytest.approx(3.5)
    assert "tension_peak_max_n" not in total  # no column of another aggregation


def test_performance_profile_is_rliables_score_distribution():
    strata = [np.array([1.0, 2.0, -np.inf]), np.array([3.0, 4.0])]
    taus = np.array([0.0, 1.5, 3.5])
    got = bm.performance_profile(strata, taus, reps=500)
    np.testing.assert_allclose(got["profile"], [4 / 5, 3 / 5, 1 / 5])
    pooled = np.concatenate(strata)
    np.testing.assert_allclose(got["profile"], rliable_library.score_distributions(pooled, taus))
    assert np.all(got["lo"] <= got["profile"]) and np.all(got["profile"] <= got["hi"])
