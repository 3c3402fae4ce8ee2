"""The core's episode log: ``BatchEnv(record_episodes=True)`` keeps every ended episode's
summary and flight metrics, with no per-step polling from Python."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

from tetherfly import _core

FIGURE_EIGHT = "tetherfly/FigureEight-v1"
SUMMARY_KEYS = {
    "env_index",
    "reset_seed",
    "episode_seed",
    "steps",
    "return",
    "terminated",
    "truncated",
    "termination",
    "success",
    "start_s",
    "end_s",
    "metrics",
    "landing",
}


def config(**options: object) -> str:
    return _core.task_config(FIGURE_EIGHT, json.dumps({"plant": "simplified", **options}))


def fly_reference(batch: _core.BatchEnv, seeds: list[int], steps: int) -> None:
    """The batch's reference policy for `steps` decisions from a reset with `seeds`."""
    batch.reset(np.asarray(seeds, dtype=np.uint64))
    state, start = None, np.ones(batch.num_envs, dtype=bool)
    for _ in range(steps):
        actions, state = batch.predict_reference(batch.obs.copy(), state, start)
        start[:] = False
        batch.step(actions)


@pytest.fixture(scope="module")
def reference_log() -> tuple[list[dict], int]:
    cfg = config(wind="calm", episode_duration_s=70.0)
    batch = _core.BatchEnv(cfg, 3, 0, 2, "NextStep", None, True)
    fly_reference(batch, [1000, 1001, 1002], batch.max_episode_steps)
    return batch.take_episodes(), batch.max_episode_steps


def test_every_ended_episode_is_summarised_with_its_seed_length_and_metrics(reference_log):
    log, max_steps = reference_log
    assert [e["env_index"] for e in log] == [0, 1, 2]
    for e, seed in zip(log, [1000, 1001, 1002], strict=True):
        assert set(e) == SUMMARY_KEYS
        assert e["reset_seed"] == seed and isinstance(e["episode_seed"], int)
        assert e["steps"] == max_steps and e["truncated"] and not e["terminated"]
        assert e["success"] and e["termination"] is None
        # Only the landing tasks' episodes carry a landing's figures.
        assert e["landing"] is None
        assert math.isclose(e["end_s"] - e["start_s"], 70.0, abs_tol=1e-6)
        m = e["metrics"]
        assert sorted(m) == _core.FLIGHT_METRIC_NAMES
        # The paper's controller flies a figure-of-eight: one self-crossing per cycle.
        assert m["cycles"] >= 1 and m["crossings_per_cycle"] == 1.0
        assert m["window_start_s"] == pytest.approx(m["figure_eight_s"] + 10.0)
        assert 0.0 < m["altitude_rms_error_m"] < 10.0
        for key, value in m.items():
            assert value is None or isinstance(value, (bool, int, float)), key
            assert not (isinstance(value, float) and not math.isfinite(value)), key


def test_the_log_is_bitwise_the_same_on_any_thread_count(reference_log):
    log, max_steps = reference_log
    cfg = config(wind="calm", episode_duration_s=70.0)
    batch = _core.BatchEnv(cfg, 3, 0, 1, "NextStep", None, True)
    fly_reference(batch, [1000, 1001, 1002], max_steps)
    assert batch.take_episodes() == log


def test_terminations_are_logged_with_their_cause_and_taking_empties_the_log():
    cfg = config(action_mode="surfaces", wind="calm", episode_duration_s=5.0)
    batch = _core.BatchEnv(cfg, 4, 3, 2, "SameStep", 30, True)
    batch.reset(3)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(150):
        batch.step(rng.uniform(-1.0, 1.0, size=(4, 3)))
        ends += int(np.count_nonzero(batch.terminated | batch.truncated))
    log = batch.take_episodes()
    assert len(log) == ends
    assert batch.take_episodes() == []
    assert {e["termination"] for e in log if e["terminated"]} <= set(_core.TERMINATION_CAUSES)
    assert any(e["terminated"] for e in log) and any(e["truncated"] for e in log)
    for e in log:
        assert e["success"] == (not e["terminated"])
        if e["truncated"]:
            assert e["steps"] == 30  # the batch's time limit
    # Autoresets continue the sub-env's seed sequence: no reset seed.
    assert any(e["reset_seed"] is None for e in log)


def test_not_recording_keeps_no_log_and_pickling_keeps_the_setting():
    off = _core.BatchEnv(config(), 2, 0)
    assert not off.record_episodes
    off.reset(0)
    off.step(np.zeros((2, 3), dtype=np.float32))
    assert off.take_episodes() == []
    on = pickle.loads(pickle.dumps(_core.BatchEnv(config(), 2, 0, None, "NextStep", None, True)))
    assert on.record_episodes


def test_simulate_and_the_episode_log_share_one_metric_definition():
    mission = _core.simulate(_core.mission_config(json.dumps({"duration_s": 5.0})), 0)
    assert sorted(mission["metrics"]) == _core.FLIGHT_METRIC_NAMES
