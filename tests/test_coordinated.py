"""The coordinated ground station (issue 17): the task's spaces, its two references and the
``coordinated`` benchmark suites (the flights themselves are tested in the core,
env-core/src/task/tests_coordinated.rs)."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np

import tetherfly
from tetherfly.benchmark import evaluate
from tetherfly.benchmark.suites import COORDINATED_SEED_OFFSET, SUITES

SHORT = {"episode_duration_s": 40.0}


def test_the_spaces_extend_the_figure_eights_with_the_reel_speed_and_the_link() -> None:
    env = gym.make(tetherfly.COORDINATED_FIGURE_EIGHT_ID, wind="calm")
    plain = gym.make(tetherfly.FIGURE_EIGHT_ID, wind="calm", observe_ground_station=True)
    u, p = env.unwrapped, plain.unwrapped
    assert u.action_names == [*p.action_names, "reel_speed_ref"]
    assert u.observation_names[:28] == p.observation_names
    assert u.observation_names[28:] == ["station_tension", "slide_position", "slide_speed"]
    assert u.observation_units[28:] == ["N", "m", "m/s"]
    obs, _ = env.reset(seed=0)
    action, _ = tetherfly.ReferencePolicy(env).predict(obs)
    assert action.shape == (4,) and np.all(np.abs(action) <= 1.0)
    # The decoupled reference leaves the ignored reel speed at 0.
    ignored = gym.make(tetherfly.COORDINATED_FIGURE_EIGHT_ID, reel_speed_action="ignored")
    assert tetherfly.ReferencePolicy(ignored).predict(obs)[0][3] == 0.0
    # The take-off task's option is the same system.
    takeoff = gym.make(tetherfly.TAKEOFF_FIGURE_EIGHT_ID, coordinated=True)
    assert takeoff.action_space.shape == (4,) and takeoff.observation_space.shape == (31,)


def test_the_suites_fly_the_paper_and_hard_winds_on_their_own_seeds() -> None:
    both = SUITES["paper"] + SUITES["hard"]
    for name, action in (("coordinated", "commanded"), ("coordinated-decoupled", "ignored")):
        suite = SUITES[name]
        assert [s["name"] for s in suite] == [s["name"] for s in both]
        for sc, ref in zip(suite, both, strict=True):
            for g, r in zip(sc["groups"], ref["groups"], strict=True):
                assert g["options"] == {
                    **r["options"],
                    "coordinated": True,
                    "reel_speed_action": action,
                }
                assert g["seeds"] == [s + COORDINATED_SEED_OFFSET for s in r["seeds"]]
    seeds = {s for sc in both for g in sc["groups"] for s in g["seeds"]}
    assert not seeds & {s for sc in SUITES["coordinated"] for g in sc["groups"] for s in g["seeds"]}


def _one_group(suite: str, scenario: int) -> list[dict]:
    sc = copy.deepcopy(SUITES[suite][scenario])
    group = sc["groups"][0]
    group["seeds"] = group["seeds"][:2]
    group["options"].update(SHORT)
    return [{"name": sc["name"], "groups": [group]}]


def test_the_decoupled_reference_reproduces_the_figure_eight_references_numbers() -> None:
    decoupled = _one_group("coordinated-decoupled", 1)
    plain = copy.deepcopy(decoupled)
    for key in ("coordinated", "reel_speed_action"):
        del plain[0]["groups"][0]["options"][key]
    a = evaluate("reference", suite=decoupled, task="coordinated", reps=200)
    b = evaluate("reference", suite=plain, task="figure-eight", reps=200)
    assert len(a["episodes"]) == 2
    for ea, eb in zip(a["episodes"], b["episodes"], strict=True):
        assert ea["success"] and ea.keys() == eb.keys()
        for key in ea.keys() - {"scenario"}:
            np.testing.assert_equal(ea[key], eb[key], err_msg=key)


def test_the_coordinated_suite_runs_with_the_benchmarks_metrics() -> None:
    res = evaluate("reference", suite=_one_group("coordinated", 3), task="coordinated", reps=200)
    assert res["total"]["successes"] == 2
    for key in ("slack_mean_m", "tension_p95_n", "altitude_max_drop_m"):
        assert np.isfinite(res["total"]["metrics"][key]["iqm"]), key
    # The coordinated law keeps the line short: under 10 m of slack on average (the
    # spring-zone law leaves about 15 m in these winds, docs/benchmark.md).
    assert res["total"]["metrics"]["slack_mean_m"]["iqm"] < 10.0
