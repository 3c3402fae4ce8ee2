"""baselines/select_best.py: the default model is chosen on training-range seeds with the
benchmark's scenarios, never on the held-out evaluation seeds."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from tetherfly import benchmark as bm
from tetherfly.benchmark.seeds import HELD_OUT_SEED_START

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("select_best", ROOT / "baselines" / "select_best.py")
assert _spec is not None and _spec.loader is not None
sb = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(sb)


def test_the_selection_suite_flies_the_benchmarks_scenarios_on_training_seeds():
    suite = sb.selection_suite()
    benchmark = bm.get_suite("paper") + bm.get_suite("hard")
    assert [sc["name"] for sc in suite] == [sc["name"] for sc in benchmark]
    seeds = [s for sc in suite for g in sc["groups"] for s in g["seeds"]]
    assert len(seeds) == len(set(seeds)) == sb.SELECTION_EPISODES * len(suite)
    assert all(sb.SELECTION_SEED_START <= s < HELD_OUT_SEED_START for s in seeds)
    held_out = {s for sc in benchmark for g in sc["groups"] for s in g["seeds"]}
    assert not held_out & set(seeds)
    for mine, theirs in zip(suite, benchmark, strict=True):
        assert [g["options"] for g in mine["groups"]] == [g["options"] for g in theirs["groups"]]
    # The benchmark's own suites are untouched by the copy.
    assert bm.get_suite("paper")[0]["groups"][0]["seeds"][0] >= HELD_OUT_SEED_START


def test_the_rank_is_success_first_then_the_altitude_error():
    rows = [
        {"model": "a", "success_rate": 0.9, "altitude_rms_error_m": 2.0},
        {"model": "b", "success_rate": 0.95, "altitude_rms_error_m": 3.0},
        {"model": "c", "success_rate": 0.95, "altitude_rms_error_m": 2.5},
        {"model": "d", "success_rate": 0.95, "altitude_rms_error_m": None},
    ]
    assert min(rows, key=sb.rank_key)["model"] == "c"
    assert sorted(rows, key=sb.rank_key)[-1]["model"] == "a"
