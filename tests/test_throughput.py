"""The throughput benchmark (``tetherfly bench``): its output, its memory profile and the PPO
settings it reports the env share for."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tetherfly import throughput

ROOT = Path(__file__).resolve().parents[1]


def test_bench_prints_a_row_per_path_and_the_memory_profile(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = (
        "--sizes 3 --threads 1 --steps 12 --overhead-episodes 0 --ppo-timesteps 0 "
        "--memory-steps 600"
    )
    throughput.main(args.split())
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.strip().startswith("3 ")]
    paths = {r[2] for r in rows}
    assert {"core", "gym-vector", "gym-sync"} <= paths, out
    for r in rows:
        assert float(r[3]) > 0.0 and float(r[5]) > 0.0, r
    assert "RSS growth after the first step" in out


def test_memory_profile_counts_steps_and_episodes_and_reads_the_rss() -> None:
    # Uniform random actions end episodes within a few hundred steps.
    rows = throughput.memory_profile(total_steps=4 * 400, num_envs=4, threads=1, samples=4)
    assert [r["steps"] for r in rows] == [4.0, 400.0, 800.0, 1200.0, 1600.0]
    assert rows[-1]["episodes"] > 0
    assert all(r["rss_mib"] > 10.0 for r in rows)
    assert [r["wall_s"] for r in rows] == sorted(r["wall_s"] for r in rows)


def test_the_env_share_run_uses_the_projects_ppo_settings() -> None:
    yaml = pytest.importorskip("yaml")
    zoo = yaml.safe_load((ROOT / "baselines/hyperparams/ppo.yml").read_text())
    trained = zoo["tetherfly/FigureEight-v1"]
    for key, value in throughput.PPO_SETTINGS["baselines-ppo.yml"].items():
        assert trained[key] == value, key


def test_the_overhead_ratios_are_measured_against_the_plant_in_one_run() -> None:
    figures = throughput.overhead(episodes=1, rounds=1)
    # Timings are not asserted (docs/performance.md has the figures); the reference must be
    # the episode's own flight, and every ratio a measured one.
    assert figures["same_start_episodes"] == 1.0
    for name in (
        "task_over_plant",
        "reset_over_plant",
        "batch_over_plant_2t",
        "batch_over_plant_2t_64",
        "batch_scaling_2t_64",
        "batch_scaling_2t_256",
    ):
        assert math.isfinite(figures[name]) and figures[name] > 0.0, (name, figures)


def test_the_vector_ratio_reads_the_rows_from_64_envs() -> None:
    rows = [
        {"path": "gym-vector", "num_envs": 16, "ratio_to_core": 0.5},
        {"path": "gym-vector", "num_envs": 64, "ratio_to_core": 0.97},
        {"path": "gym-vector", "num_envs": 256, "ratio_to_core": 0.99},
        {"path": "core", "num_envs": 256, "ratio_to_core": 1.0},
    ]
    assert throughput.vector_over_core_min(rows) == 0.97
    assert throughput.vector_over_core_min(rows[:1]) is None
