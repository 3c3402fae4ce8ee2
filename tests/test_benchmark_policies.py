"""Every kind of policy ``tetherfly.benchmark.evaluate`` takes (docs/benchmark.md "Policies"):
SB3 models as objects and paths with their observation statistics wherever the training tools
put them, callables, torch modules, ``module:function``, ``--action-mode``, and the refusal of a
policy whose spaces do not fit the task."""

from __future__ import annotations

import json
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from tetherfly import ParameterError
from tetherfly import benchmark as bm
from tetherfly.cli import main as cli_main

sb3 = pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "baselines" / "models" / "ppo_figure_eight.zip"
STATS = MODEL.with_name("ppo_figure_eight_vecnormalize.pkl")
# The calm scenario, where the shipped PPO with its statistics succeeds and without them does
# not: two held-out seeds, 25 s.
SHORT = [
    {
        "name": "calm-short",
        "groups": [
            {
                "options": {
                    **bm.SUITES["paper"][0]["groups"][0]["options"],
                    "episode_duration_s": 25.0,
                },
                "seeds": bm.SUITES["paper"][0]["groups"][0]["seeds"][:2],
            }
        ],
    }
]


def _metrics(res: dict) -> list[dict]:
    return [{k: v for k, v in e.items() if k != "run"} for e in res["episodes"]]


@pytest.fixture(scope="module")
def by_path() -> dict:
    return bm.evaluate(str(MODEL), suite=SHORT, reps=100)


def _copy(dst_model: Path, dst_stats: Path | None) -> Path:
    dst_model.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(MODEL, dst_model)
    if dst_stats is not None:
        dst_stats.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(STATS, dst_stats)
    return dst_model


def test_shipped_model_by_path_uses_the_statistics_beside_it(by_path):
    (run,) = by_path["runs"]
    assert any(str(STATS) in n and "beside the model" in n for n in run["notes"])
    assert not run["warnings"]


@pytest.mark.parametrize(
    ("layout", "rule"),
    [
        ("checkpoint", "SB3 CheckpointCallback naming"),
        ("rl-zoo", "rl-zoo's layout"),
        ("train-best", "baselines/train.py's run directory"),
    ],
)
def test_statistics_are_found_in_the_training_tools_layouts(tmp_path, by_path, layout, rule):
    if layout == "checkpoint":
        model = _copy(tmp_path / "ppo_5000_steps.zip", tmp_path / "ppo_vecnormalize_5000_steps.pkl")
    elif layout == "rl-zoo":
        run = tmp_path / "logs" / "ppo" / "tetherfly-FigureEight-v1_1"
        model = _copy(run / "best_model.zip", run / "tetherfly-FigureEight-v1" / "vecnormalize.pkl")
    else:
        model = _copy(tmp_path / "best_model.zip", tmp_path / "final_model_vecnormalize.pkl")
    assert bm.find_vecnormalize(model)[1].startswith(rule)
    res = bm.evaluate(str(model), suite=SHORT, reps=100)
    assert any(rule in n for n in res["runs"][0]["notes"])
    assert _metrics(res) == _metrics(by_path)


def test_a_normalised_model_as_object_and_as_file_agree(by_path):
    from stable_baselines3.common.vec_env import VecNormalize

    from tetherfly.sb3 import make_vec_env

    venv = VecNormalize.load(str(STATS), make_vec_env("tetherfly/FigureEight-v1", 1, seed=0))
    model = sb3.PPO.load(str(MODEL), env=venv, device="cpu")
    res = bm.evaluate(model, suite=SHORT, reps=100)
    assert any("get_vec_normalize_env" in n for n in res["runs"][0]["notes"])
    assert _metrics(res) == _metrics(by_path)
    # A bare PPO.load object with the statistics given explicitly: the same flights.
    bare = sb3.PPO.load(str(MODEL), device="cpu")
    res = bm.evaluate(bare, suite=SHORT, vecnormalize=STATS, reps=100)
    assert _metrics(res) == _metrics(by_path)
    assert by_path["total"]["successes"] == 2


def test_missing_statistics_are_reported_and_warned(tmp_path, by_path):
    bare = sb3.PPO.load(str(MODEL), device="cpu")
    with pytest.warns(UserWarning, match="normalised"):
        res = bm.evaluate(bare, suite=SHORT, reps=100)
    assert "observation statistics: none (raw observations)" in res["runs"][0]["notes"]
    assert _metrics(res) != _metrics(by_path)  # raw observations: other flights
    alone = _copy(tmp_path / "alone" / "model.zip", None)
    (alone.parent / "train.json").write_text(json.dumps({"hyperparams": {"normalize": True}}))
    with pytest.warns(UserWarning, match="normalize: true"):
        bm.evaluate(str(alone), suite=SHORT, reps=100)


def test_the_action_mode_recorded_by_training_is_used(tmp_path):
    model = _copy(
        tmp_path / "run" / "final_model.zip", tmp_path / "run" / "final_model_vecnormalize.pkl"
    )
    record = {"hyperparams": {"normalize": True, "env_kwargs": {"action_mode": "surfaces"}}}
    (model.parent / "train.json").write_text(json.dumps(record))
    assert bm.evaluate(str(model), suite=SHORT, reps=100)["action_mode"] == "surfaces"
    with pytest.warns(UserWarning, match="trained in"):
        res = bm.evaluate(str(model), suite=SHORT, action_mode="guidance", reps=100)
    assert res["action_mode"] == "guidance"


def test_training_runs_of_one_algorithm_pool_their_episodes(tmp_path, by_path):
    runs = [
        _copy(tmp_path / f"seed{k}" / "m.zip", tmp_path / f"seed{k}" / "m_vecnormalize.pkl")
        for k in range(2)
    ]
    res = bm.evaluate([str(r) for r in runs], suite=SHORT, label="ppo x2", reps=100)
    assert res["policy"] == "ppo x2" and len(res["runs"]) == 2
    assert res["total"]["episodes"] == 2 * by_path["total"]["episodes"]
    assert sorted({e["run"] for e in res["episodes"]}) == [0, 1]


def _zero_per_obs(obs):
    assert obs.shape == (25,)  # the task's own observation
    return np.zeros(3)


class _Zero(torch.nn.Module):
    def __init__(self, inputs: int = 25) -> None:
        super().__init__()
        self.layer = torch.nn.Linear(inputs, 3)
        torch.nn.init.zeros_(self.layer.weight)
        torch.nn.init.zeros_(self.layer.bias)

    def forward(self, x):
        return self.layer(x)


def test_callables_batched_or_not_batch_policies_and_torch_modules_fly_alike():
    def batch_policy(obs, state, start):
        return np.zeros((len(obs), 3), np.float32), state

    kinds = {
        "per observation": _zero_per_obs,
        "batched": lambda obs: np.zeros((len(obs), 3)),
        "BatchPolicy": batch_policy,
        "torch": _Zero(),
    }
    results = {k: bm.evaluate(p, suite=SHORT, reps=100) for k, p in kinds.items()}
    first = _metrics(results["per observation"])
    assert all(_metrics(r) == first for r in results.values())
    assert "torch module on the first 25" in results["torch"]["runs"][0]["notes"][0]


def test_mismatched_spaces_fail_at_once_naming_both(tmp_path):
    pendulum = sb3.PPO("MlpPolicy", "Pendulum-v1", n_steps=64, device="cpu")
    with pytest.raises(ParameterError) as err:
        bm.evaluate(pendulum, suite=SHORT)
    msg = str(err.value)
    assert "Box([-1. -1. -8.], [1. 1. 8.], (3,), float32)" in msg
    assert "Box(-2.0, 2.0, (1,), float32)" in msg
    assert "observation Box of shape (28,)" in msg and "Box(-1.0, 1.0, (3,), float32)" in msg
    with pytest.raises(ParameterError, match="first layer takes 40 inputs"):
        bm.evaluate(_Zero(40), suite=SHORT)
    with pytest.raises(ParameterError, match=r"returned actions of shape \(2, 2\).*\(2, 3\)"):
        bm.evaluate(lambda obs: np.zeros((len(obs), 2)), suite=SHORT)


def test_cli_takes_module_function_and_action_mode(tmp_path, monkeypatch, capsys):
    (tmp_path / "my_policies.py").write_text(
        "import numpy as np\n\ndef level(obs):\n    return np.array([0.0, 0.2, 0.6])\n"
    )
    monkeypatch.chdir(tmp_path)
    monkeypatch.delitem(sys.modules, "my_policies", raising=False)
    out = tmp_path / "ev" / "results.json"
    argv = ["evaluate", "--policy", "my_policies:level", "--action-mode", "surfaces"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the CLI prints warnings itself
        code = cli_main([*argv, "--out", str(out), "--no-figures", "--reps", "100"])
    assert code == 0
    doc = json.loads(out.read_text())
    res = doc["policies"]["my_policies:level"]
    assert (
        res["action_mode"] == "surfaces"
        and doc["policies"]["reference"]["action_mode"] == "guidance"
    )
    assert "callable obs -> action" in capsys.readouterr().out
    assert cli_main(["evaluate", "--policy", "my_policies:nothing", "--no-figures"]) == 2
    assert "cannot import" in capsys.readouterr().err
