"""The landing tasks ``tetherfly/Landing-v1`` and ``tetherfly/TakeoffFlyLand-v1`` (issue 17) from
Python: the reference policy lands in calm air through every path (single env, the native
vector env's ``predict_reference`` state, the SB3 VecEnv), the landing's figures come in the last
step's info, the ``landing`` option's bad values are named, and the episodes are deterministic.
The cycle's own reproduction is the core's test (env-core/tests/task_landing.rs)."""

from __future__ import annotations

import copy
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import tetherfly
from tetherfly import _core
from tetherfly.sb3 import make_vec_env

LANDING_IDS = [tetherfly.LANDING_ID, tetherfly.TAKEOFF_FLY_LAND_ID]
#: The final over the rails' end: on the default take-off-course final the reference pays out
#: more than the drum's 150 m on its outbound leg in calm air, which the task ends as
#: ``tether_limit`` (docs/benchmark.md "Landing suite").
RAILS_END = {"params": {"sim": {"ground_station": {"landing": {"approach": "rails_end"}}}}}


def _fly_reference(env: gym.Env, seed: int) -> dict[str, Any]:
    policy = tetherfly.ReferencePolicy(env)
    obs, _ = env.reset(seed=seed)
    state, start = None, np.array([True])
    while True:
        action, state = policy.predict(obs[None], state, start)
        start = np.array([False])
        obs, _, terminated, truncated, info = env.step(action[0])
        if terminated or truncated:
            return info


@pytest.mark.parametrize("action_mode", ["guidance", "surfaces"])
@pytest.mark.parametrize("env_id", LANDING_IDS)
def test_the_reference_lands_in_calm_air(env_id: str, action_mode: str) -> None:
    env = gym.make(env_id, wind="calm", action_mode=action_mode, **RAILS_END)
    info = _fly_reference(env, 1)
    landing = info["landing"]
    assert info["is_success"] and landing["outcome"] == "landed", landing
    assert info["termination"] is None and info["reward_terms"]["landing"] > 0
    assert set(_core.LANDING_METRIC_NAMES) <= landing.keys()
    assert landing["lateral_error_m"] < 0.1
    assert 0 < landing["time_to_land_s"] < 60
    assert landing["approach_tension_p95_n"] >= landing["approach_tension_p50_n"]


def test_a_hard_or_missed_landing_names_its_cause() -> None:
    env = gym.make(tetherfly.LANDING_ID, wind="front")
    infos = (_fly_reference(env, seed) for seed in range(10))
    info = next(i for i in infos if i["termination"] in ("hard_landing", "missed_landing"))
    landing = info["landing"]
    assert info["termination"] in ("hard_landing", "missed_landing")
    assert landing["outcome"] == info["termination"] and landing["cause"]
    assert not info["is_success"] and landing["landed"] == 0.0


def test_the_vector_envs_reference_state_lands_like_the_single_env() -> None:
    n = 2
    vec = gym.make_vec(
        tetherfly.LANDING_ID,
        num_envs=n,
        vectorization_mode="vector_entry_point",
        wind="calm",
        **RAILS_END,
    )
    obs, _ = vec.reset(seed=[1, 2])
    state, start = None, np.ones(n, dtype=np.bool_)
    landed = np.zeros(n, dtype=np.bool_)
    for _ in range(3000):
        actions, state = vec.unwrapped.predict_reference(obs, state, start)
        assert state.shape == (n, _core.POLICY_STATE_DIM)
        obs, _, terminated, truncated, info = vec.step(actions)
        if "is_success" in info:
            landed |= info["_is_success"] & info["is_success"]
        start = terminated | truncated
        if landed.all():
            break
    assert landed.all()


def test_the_sb3_vec_env_reports_the_landing() -> None:
    venv = make_vec_env(tetherfly.LANDING_ID, 2, seed=1, wind="calm", **RAILS_END)
    obs = venv.reset()
    state, start = None, np.ones(2, dtype=np.bool_)
    outcomes: list[str] = []
    for _ in range(3000):
        actions, state = venv.predict_reference(obs, state, start)
        obs, _, dones, infos = venv.step(actions)
        outcomes += [i["landing"]["outcome"] for i, d in zip(infos, dones, strict=True) if d]
        start = dones
        if len(outcomes) >= 2:
            break
    assert outcomes[:2] == ["landed", "landed"]


@pytest.mark.parametrize("env_id", LANDING_IDS)
def test_same_seed_same_landing_episode(env_id: str) -> None:
    runs = []
    for _ in range(2):
        env = gym.make(env_id, wind="gusty", sensors="prototype")
        obs, _ = env.reset(seed=11)
        rng = np.random.default_rng(0)
        trace = [obs]
        for _ in range(200):
            obs, reward, terminated, truncated, _ = env.step(
                rng.uniform(-0.2, 0.2, 3).astype(np.float32)
            )
            trace.append(np.append(obs, reward))
            if terminated or truncated:
                break
        runs.append(np.concatenate(trace))
    np.testing.assert_array_equal(runs[0], runs[1])


@given(
    field=st.sampled_from(["order_after_s", "touchdown_box.max_sink_m_s"]),
    value=st.one_of(
        st.floats(allow_nan=True, allow_infinity=True).filter(
            lambda v: not (0 < v <= 20) or math.isnan(v)
        ),
        st.text(max_size=3),
    ),
)
def test_bad_landing_options_name_the_field_value_and_allowed(field: str, value: Any) -> None:
    top, _, leaf = field.partition(".")
    options = {top: {leaf: value}} if leaf else {top: value}
    if field == "order_after_s" and isinstance(value, float) and 0 <= value <= 3600:
        return  # valid
    with pytest.raises(tetherfly.ParameterError) as e:
        gym.make(tetherfly.LANDING_ID, landing=options)
    message = str(e.value)
    assert f"landing.{field}" in message or "options.landing" in message, message
    assert any(w in message for w in ("allowed", "not a finite number", "invalid type")), message


@pytest.mark.parametrize("bad", [{"plant": "simplified"}, {"coordinated": True}])
def test_the_landing_tasks_refuse_what_cannot_land(bad: dict[str, Any]) -> None:
    with pytest.raises(tetherfly.ParameterError, match=next(iter(bad))):
        gym.make(tetherfly.LANDING_ID, **bad)


def test_the_landing_suite_reports_the_landing_metrics() -> None:
    from tetherfly import benchmark as bm

    suite = bm.SUITES["landing"]
    assert [sc["name"] for sc in suite] == [
        *(sc["name"] for sc in bm.SUITES["paper"]),
        *(sc["name"] for sc in bm.SUITES["hard"]),
    ]
    # Four calm episodes with ideal sensors (the paper's calm has gusts aloft).
    calm = copy.deepcopy(suite[0])
    calm["groups"][0]["seeds"] = calm["groups"][0]["seeds"][:4]
    calm["groups"][0]["options"].update(sensors="ideal", **RAILS_END)
    res = bm.evaluate("reference", [calm], "landing", reps=200)
    assert res["task"] == tetherfly.LANDING_ID
    total, eps = res["total"], res["episodes"]
    assert sum(total["landing_outcomes"].values()) == total["episodes"] == len(eps) == 4
    landed = [e for e in eps if e["landing_outcome"] == "landed"]
    assert total["successes"] == len(landed) == total["landing_outcomes"].get("landed", 0) > 0
    for key, stat in total["landing_metrics"].items():
        values = [e[key] for e in eps if math.isfinite(e[key])]
        assert stat["n"] == len(values), key
    assert total["landing_metrics"]["time_to_land_s"]["n"] == len(landed)
    assert total["landing_metrics"]["lateral_error_m"]["iqm"] < 0.1
    table = bm.format_table(res)
    assert "lat m" in table and "cyc/min" not in table
