"""The declarations ``tetherfly._core`` exports (telemetry signals, batch outputs, the task spec,
constants) agree with what its functions return and with the stub; the one action check."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest

import tetherfly
from tetherfly import _core

FIGURE_EIGHT = "tetherfly/FigureEight-v1"
TAKEOFF = "tetherfly/TakeoffFigureEight-v1"
STUB = Path(_core.__file__).with_name("_core.pyi")


def test_the_batch_outputs_are_the_declared_ones_with_their_dtype_and_shape():
    cfg = _core.task_config(FIGURE_EIGHT, json.dumps({"observe_ground_station": True}))
    batch = _core.BatchEnv(cfg, 3, 0)
    batch.reset(0)
    batch.step(np.zeros((3, 3), dtype=np.float32))
    widths = {(): (), ("obs_dim",): (batch.obs_dim,)}
    for out in _core.BATCH_OUTPUTS:
        a = getattr(batch, out["name"])
        assert a.dtype == np.dtype(out["dtype"]), out["name"]
        per_env = widths.get(out["shape"], out["shape"])
        assert a.shape == (3, *per_env), out["name"]
        assert out["doc"], out["name"]
    assert _core.BATCH_OUTPUTS[4]["shape"] == (len(_core.REWARD_TERM_NAMES),)


def test_the_stub_declares_every_batch_output_as_a_property_of_its_dtype():
    tree = ast.parse(STUB.read_text())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "BatchEnv")
    props = {
        f.name: ast.unparse(f.returns)
        for f in cls.body
        if isinstance(f, ast.FunctionDef)
        and any(ast.unparse(d) == "property" for d in f.decorator_list)
    }
    numpy_names = {"float32": "float32", "float64": "float64", "bool": "bool_", "int8": "int8"}
    numpy_names["uint8"] = "uint8"
    for out in _core.BATCH_OUTPUTS:
        assert props.get(out["name"]) == f"npt.NDArray[np.{numpy_names[out['dtype']]}]", out


def test_telemetry_signals_name_every_simulate_column_and_render_state_key():
    result = _core.simulate(_core.mission_config(json.dumps({"duration_s": 2.0})), 0)
    names = [s["name"] for s in _core.TELEMETRY_SIGNALS]
    assert list(result["columns"]) == names
    n = len(result["columns"]["t_s"])
    for s in _core.TELEMETRY_SIGNALS:
        col = result["columns"][s["name"]]
        assert col.shape == (n, *s["shape"]) and col.dtype == np.float64, s["name"]
        assert s["kind"] in {"float", "bool", "phase", "target"} and s["doc"]
        assert len(s["components"]) == (3 if s["shape"] else 1)
    env = _core.TaskEnv(_core.task_config(FIGURE_EIGHT, "{}"), 0)
    env.reset(0)
    state = env.render_state()
    assert set(_core.RENDER_SIGNALS) <= set(state)
    assert set(env.telemetry()) == set(names)
    assert state["tether_slack_m"] == state["slack_length_m"]
    assert state["active_zone"] == (1 if state["active_target"] == 0 else -1)
    assert state["targets_xyz_m"].shape == (2, 3)


def test_batch_telemetry_is_every_sub_envs_record_in_one_call():
    cfg = _core.task_config(FIGURE_EIGHT, json.dumps({"plant": "simplified"}))
    batch = _core.BatchEnv(cfg, 2, 0)
    assert np.isnan(batch.telemetry(["t_s"])["t_s"]).all(), "no episode yet"
    batch.reset(0)
    batch.step(np.zeros((2, 3)))
    t = batch.telemetry(["position_xyz_m", "tether_tension_n", "active_target"])
    assert t["position_xyz_m"].shape == (2, 3) and t["tether_tension_n"].shape == (2,)
    for i in range(2):
        np.testing.assert_array_equal(
            t["position_xyz_m"][i], batch.render_state(i)["position_xyz_m"]
        )
    np.testing.assert_array_equal(t["active_target"], batch.active_target)
    assert set(batch.telemetry()) == {s["name"] for s in _core.TELEMETRY_SIGNALS}
    with pytest.raises(tetherfly.ParameterError, match='unknown signal "speed"'):
        batch.telemetry(["speed"])
    np.testing.assert_array_equal(batch.active_zone, np.where(batch.active_target == 1, -1, 1))


@pytest.mark.parametrize(
    ("task_id", "options"),
    [
        (FIGURE_EIGHT, {}),
        (TAKEOFF, {"observe_ground_station": True, "action_mode": "surfaces"}),
        (FIGURE_EIGHT, {"decision_period_s": 0.04, "episode_duration_s": 300.0}),
    ],
)
def test_the_task_spec_is_what_an_env_has(task_id, options):
    cfg = _core.task_config(task_id, json.dumps(options))
    spec = _core.task_spec(cfg)
    env = _core.TaskEnv(cfg, 0)
    assert spec["obs_dim"] == env.obs_dim == len(spec["observation"]["names"])
    assert list(zip(spec["observation"]["names"], spec["observation"]["units"], strict=True)) == [
        tuple(c) for c in env.observation_names()
    ]
    np.testing.assert_array_equal(spec["observation"]["low"], env.observation_low())
    np.testing.assert_array_equal(spec["observation"]["high"], env.observation_high())
    assert spec["observation"]["low"].dtype == np.float32
    assert [tuple(c) for c in env.action_names()] == list(
        zip(spec["action"]["names"], spec["action"]["units"], strict=True)
    )
    assert spec["max_episode_steps"] == env.max_episode_steps
    assert spec["reward_terms"] == _core.REWARD_TERM_NAMES
    assert spec["termination_causes"] == _core.TERMINATION_CAUSES
    assert spec["phase_names"] == _core.PHASE_NAMES
    env.reset(0)
    assert _core.PHASE_NAMES[int(env.telemetry()["phase"])] == spec["reset_phase"]
    assert spec["action_mode"] in _core.ACTION_MODES
    with pytest.raises(tetherfly.ParameterError, match="decision_period_s"):
        _core.task_spec(json.dumps({**json.loads(cfg), "decision_period_s": 0.03}))


def test_the_constants_are_the_cores_values():
    for task_id in _core.TASK_IDS:
        spec = _core.task_spec(_core.task_config(task_id, "{}"))
        assert _core.DEFAULT_MAX_EPISODE_STEPS[task_id] == spec["max_episode_steps"]
    assert _core.WIND_PRESETS == ["calm", "front", "side", "gusty"]
    assert _core.PLANTS == ["6dof", "simplified"]
    assert _core.ACTION_MODES == ["guidance", "surfaces"]
    assert _core.SENSOR_PRESETS == ["ideal", "prototype", "prototype_rtk"]
    assert _core.POLICY_STATE_DIM == 17
    assert "time_to_land_s" in _core.LANDING_METRIC_NAMES
    assert isinstance(_core.MODEL_VERSION, int)
    for name in [*_core.WIND_PRESETS, "random"]:
        _core.task_config(FIGURE_EIGHT, json.dumps({"wind": name}))
    for name in _core.SENSOR_PRESETS:
        _core.task_config(FIGURE_EIGHT, json.dumps({"sensors": name}))
    # The 2 mm tether is an override of the default line that the configuration accepts.
    options = {"params": {"sim": {"tether": _core.TETHER_PRESETS["2mm"]}}}
    cfg = json.loads(_core.task_config(FIGURE_EIGHT, json.dumps(options)))
    assert cfg["mission"]["sim"]["tether"]["diameter_m"] == 0.002
    assert set(_core.TASK_OPTION_KEYS) >= {"wind", "plant", "params", "reward"}
    assert {"sim", "controller"} <= set(_core.MISSION_OPTION_KEYS)


def test_one_action_check_reads_the_callers_values_before_any_cast():
    cfg = _core.task_config(FIGURE_EIGHT, json.dumps({"plant": "simplified", "wind": "calm"}))
    env, twin = _core.TaskEnv(cfg, 0), _core.TaskEnv(cfg, 0)
    env.reset(0)
    twin.reset(0)
    # A finite float64 beyond float32's range is clipped, as 1.0 is.
    a = env.step(np.array([1e39, -1e39, 0.5]))
    b = twin.step(np.array([1.0, -1.0, 0.5], dtype=np.float32))
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1]
    with pytest.raises(ValueError, match=r"expected a finite action, got \[0\.5, NaN, 1e39\]"):
        env.step(np.array([0.5, np.nan, 1e39]))
    with pytest.raises(ValueError, match=r"got \[0\.0, inf, 0\.0\]"):
        env.step([0.0, float("inf"), 0.0])
    with pytest.raises(ValueError, match=r"expected action of shape \(3,\), got \(2,\)"):
        env.step(np.zeros(2))
    batch = _core.BatchEnv(cfg, 2, 0)
    batch.reset(0)
    batch.step(np.full((2, 3), 1e39))
    bad = np.zeros((2, 3))
    bad[1, 0] = -np.inf
    with pytest.raises(ValueError, match=r"sub-env 1: expected a finite action, got \[-inf"):
        batch.step(bad)


def test_a_read_only_output_array_is_a_value_error_naming_it():
    batch = _core.BatchEnv(_core.task_config(FIGURE_EIGHT, "{}"), 2, 0)
    batch.reset(0)
    batch.rewards.flags.writeable = False
    with pytest.raises(ValueError, match="`rewards` cannot be written"):
        batch.step(np.zeros((2, 3), dtype=np.float32))
