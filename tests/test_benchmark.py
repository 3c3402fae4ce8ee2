"""The benchmark protocol (tetherfly.benchmark, docs/benchmark.md): metrics on hand-made
trajectories, the protocol version, the evaluate pipeline, and `tetherfly evaluate`."""

from __future__ import annotations

import importlib.util
import json
import math
import time
from pathlib import Path

import numpy as np
import pytest

from tetherfly import benchmark as bm
from tetherfly.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[1]


def test_the_metrics_are_the_cores_flight_metrics_of_each_episode():
    """The benchmark defines no metric of its own: every column is a flight metric of the
    core's (``_core.FLIGHT_METRIC_NAMES``), and an episode's row is the core's episode summary
    (a batch with ``record_episodes``) of the same seed and policy."""
    from tetherfly import _core

    assert {m.key for m in bm.METRICS} <= set(_core.FLIGHT_METRIC_NAMES)
    options = {"wind": "calm", "episode_duration_s": 80.0}  # the pattern window: one cycle
    seeds = [3, 4]
    logs = bm.run_group(bm.TASKS["figure-eight"], options, seeds, None)
    config = bm.run_config(bm.TASKS["figure-eight"], options)
    core = _core.BatchEnv(config, 2, 0, 1, "NextStep", None, True)
    core.reset(np.asarray(seeds, dtype=np.uint64))
    state, start, episodes = None, np.ones(2, bool), {}
    while len(episodes) < 2:
        actions, state = core.predict_reference(core.obs.copy(), state, start)
        start = np.zeros(2, bool)
        core.step(actions)
        for ep in core.take_episodes():
            episodes.setdefault(ep["env_index"], ep)
    for i, log in enumerate(logs):
        row = bm.episode_row(episodes[i])
        assert row.keys() == log.metrics.keys()
        for k, v in row.items():
            same = v == log.metrics[k] or (v != v and log.metrics[k] != log.metrics[k])
            assert same, (k, v, log.metrics[k])
        assert log.metrics["success"] and log.metrics["cycles_per_min"] > 0
        assert log.metrics["duration_s"] == pytest.approx(log.t_s[-1] - log.t_s[0])
        # The path the figures draw: one point per decision, the reset's state first.
        assert log.position_m.shape == (log.t_s.size, 3) and log.t_s.size == 801


def test_an_episode_row_has_nan_where_the_flight_did_not_get_that_far():
    summary = {
        "success": False,
        "termination": "crash",
        "metrics": {"cycles_per_min": None, "crashed": True, "tension_mean_n": 2.5},
    }
    row = bm.episode_row(summary)
    assert row["success"] is False and row["termination"] == "crash" and row["crashed"] is True
    assert math.isnan(row["cycles_per_min"]) and row["tension_mean_n"] == 2.5
    failed = {"scenario": "a", **{m.key: 1.0 for m in bm.METRICS}, **row}
    good = {"scenario": "a", "success": True, "termination": None}
    good.update({m.key: 3.0 for m in bm.METRICS})
    _, total = bm.summarize([good, failed], ["a"], reps=200)
    assert total["success_rate"] == 0.5 and total["successes"] == 1
    # The failed episode's values do not enter the flight-quality IQM.
    assert total["metrics"]["altitude_rms_error_m"]["iqm"] == pytest.approx(3.0)
    assert total["metrics"]["altitude_rms_error_m"]["n"] == 1
    assert total["terminations"] == {"crash": 1}


def test_suites_are_valid_task_options():
    from tetherfly._config import task_config

    assert [sc["name"] for sc in bm.SUITES["paper"]] == ["calm", "front", "side", "gusty"]
    for suite in bm.SUITES.values():
        for sc in suite:
            assert sum(len(g["seeds"]) for g in sc["groups"]) == 14
            for g in sc["groups"]:
                task_config(bm.TASKS["figure-eight"], g["options"])


TINY_SUITE = [
    {
        "name": "calm-short",
        "groups": [{"options": {"wind": "calm", "episode_duration_s": 20.0}, "seeds": [0, 1]}],
    }
]


def test_train_ppo_then_evaluate_pipeline(tmp_path):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("yaml")
    # Not imported: importing rl_zoo3 replaces gymnasium's TimeLimit in this process (train.py
    # runs the zoo in a child process).
    if importlib.util.find_spec("rl_zoo3") is None:
        pytest.skip("needs rl_zoo3 (the zoo extra)")
    spec = importlib.util.spec_from_file_location("train", ROOT / "baselines" / "train.py")
    assert spec is not None and spec.loader is not None
    train = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(train)
    args = train.build_parser().parse_args(
        [
            "--algo",
            "ppo",
            "--env",
            "tetherfly/FigureEight-v1",
            "--timesteps",
            "4096",
            "--seed",
            "0",
            "--out",
            str(tmp_path / "ppo"),
            "--no-progress",
        ]
    )
    model_path = train.train(args)
    assert model_path.exists()
    record = json.loads((tmp_path / "ppo" / "train.json").read_text())
    assert record["timesteps"] == 4096
    versions = record["versions"]
    assert versions["model_version"] == bm.model_version()
    assert versions["protocol"] == bm.protocol_version()
    assert versions["versions"]["stable_baselines3"] and versions["package"]["version"]
    results = bm.evaluate(str(model_path), suite=TINY_SUITE, algo="ppo")
    assert results["total"]["episodes"] == 2
    assert results["policy"].startswith("ppo:")
    assert set(results["episodes"][0]) >= {"success", "cycles_per_min", "tension_p95_n"}
    written = bm.write_results(results, tmp_path / "out" / "results.json")
    assert all(p.exists() for p in written)


def test_evaluate_reference_is_deterministic_on_a_tiny_suite():
    a = bm.evaluate("reference", suite=TINY_SUITE)
    b = bm.evaluate("reference", suite=TINY_SUITE)
    assert a["episodes"] == b["episodes"]
    assert a["total"]["success_rate"] == 1.0


@pytest.mark.slow
def test_cli_evaluate_reference_paper_suite_succeeds_and_random_is_worse(tmp_path, capsys):
    start = time.perf_counter()
    out = tmp_path / "cmp" / "results.json"
    argv = ["evaluate", "--policy", "random", "--suite", "paper", "--out", str(out)]
    assert cli_main([*argv, "--reps", "500"]) == 0
    wall = time.perf_counter() - start
    assert wall < 120.0
    text = capsys.readouterr().out
    assert "total" in text and "calm" in text and "P(better than reference)" in text
    doc = json.loads(out.read_text())
    assert doc["protocol"]["version"] == bm.protocol_version()
    ref, rnd = doc["policies"]["reference"], doc["policies"]["random"]
    assert ref["total"]["episodes"] == 56
    assert all(e["success"] for e in ref["episodes"])
    for suffix in (".csv", ".md"):
        assert out.with_suffix(suffix).exists()
    assert (out.parent / "results_xy_z.png").exists()
    assert (out.parent / "results_profiles.png").exists()
    assert rnd["total"]["success_rate"] <= 0.1
    # Its failed episodes' small "largest drop" (it climbs away) wins nothing: no IQM from
    # failures, and in the rank statistics a failure ranks below every success.
    assert rnd["total"]["metrics"]["altitude_max_drop_m"]["n"] == rnd["total"]["successes"]
    assert doc["improvement"]["random"]["altitude_max_drop_m"]["p"] <= 0.1


def test_episode_logs_and_the_comparison_plot_take_the_targets_from_the_configuration(tmp_path):
    targets = [[35.0, 50.0, 45.0], [-35.0, 45.0, 45.0]]
    options = {
        "wind": "calm",
        "episode_duration_s": 2.0,
        "params": {
            "controller": {"high": {"target_1_xyz_m": targets[0], "target_2_xyz_m": targets[1]}}
        },
    }
    (log,) = bm.run_group(bm.TASKS["figure-eight"], options, [0], None)
    np.testing.assert_array_equal(log.targets_xyz_m, targets)
    assert log.z_ref_m == 45.0
    path = bm.plot_comparison({"reference": {"calm": [log]}}, tmp_path / "cmp.png")
    assert path.stat().st_size > 10_000


@pytest.mark.slow
def test_the_readme_table_is_reproduced_from_the_shipped_files():
    """README.md's and docs/benchmark.md's tables are what `python baselines/compare.py
    --random --write-docs` writes from the shipped PPO and SAC seeds: rerun it when the
    protocol version moves."""
    pytest.importorskip("stable_baselines3")
    spec = importlib.util.spec_from_file_location("compare", ROOT / "baselines" / "compare.py")
    assert spec is not None and spec.loader is not None
    compare = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(compare)
    comparisons = compare.run([*compare.shipped_policies(), "random"], list(bm.README_SUITES))
    table = bm.readme_table(comparisons)
    for path in compare.TABLE_FILES:
        assert compare.documented_table(path) == table, (
            f"{path.name}'s table is stale: regenerate it with "
            "python baselines/compare.py --random --write-docs"
        )


@pytest.mark.slow
def test_the_domain_randomised_experiment_scores_its_documented_hard_suite():
    """baselines/models/README.md "Tried: domain randomisation": the one shipped seed trained
    with tetherfly.zoo.DomainRandomization succeeds in 37 of the hard suite's 42 episodes (the
    reference: 13), failing only at the tether limit."""
    pytest.importorskip("stable_baselines3")
    model = ROOT / "baselines" / "models" / "experiments" / "ppo-randomized-0" / "final_model.zip"
    result = bm.evaluate(str(model), suite="hard", reps=200)
    assert result["total"]["successes"] == 37
    failures = {e["termination"] for e in result["episodes"] if not e["success"]}
    assert failures == {"tether_limit"}
