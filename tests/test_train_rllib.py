"""baselines/train_rllib.py on its own local Ray instance: results, checkpoints, and a bad
option rejected before Ray starts. (A separate module from test_rllib.py, whose module-scoped
Ray instance is shut down before this one runs: ray.init twice in one process fails.)"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
from types import ModuleType

import pytest

from tetherfly import ParameterError, rllib

ROOT = Path(__file__).resolve().parents[1]
HAVE_RAY = importlib.util.find_spec("ray") is not None
pytestmark = pytest.mark.skipif(
    not HAVE_RAY,
    reason='Ray RLlib is not installed (pip install ".[test,rllib]"; .ci/run installs it)',
)
EPISODE_STEPS = 30
TINY_PPO = {"train_batch_size_per_learner": 256, "minibatch_size": 64, "num_epochs": 1}


def load_script() -> ModuleType:
    path = ROOT / "baselines" / "train_rllib.py"
    spec = importlib.util.spec_from_file_location("train_rllib", path)
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    return script


@pytest.mark.slow
def test_train_rllib_writes_results_and_checkpoints(tmp_path: Path) -> None:
    import ray

    script = load_script()
    out = tmp_path / "run"
    args = script.build_parser().parse_args(
        [
            "--num-env-runners", "1", "--envs-per-runner", "2", "--iterations", "2",
            "--checkpoint-every", "1", "--out", str(out),
            "--env-option", f"episode_duration_s={EPISODE_STEPS * 0.1}",
            "--training", json.dumps(TINY_PPO),
        ]
    )  # fmt: skip
    final = script.train(args)
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [1, 2]
    assert rows[-1]["env_steps_sampled"] >= 2 * TINY_PPO["train_batch_size_per_learner"]
    assert all(r["env_steps_per_s"] > 0 and r["sampling_env_steps_per_s"] > 0 for r in rows)
    assert all(0 < r["episode_len_mean"] <= EPISODE_STEPS for r in rows)
    assert rllib.is_checkpoint(final) and rllib.is_checkpoint(out / "checkpoints" / "iter_000001")
    meta = json.loads((out / "train.json").read_text())
    assert meta["final_checkpoint"] == str(final)
    assert meta["env_config"]["episode_duration_s"] == EPISODE_STEPS * 0.1
    assert not ray.is_initialized()


def test_train_rllib_rejects_a_bad_option_before_starting_ray(tmp_path: Path) -> None:
    import ray

    script = load_script()
    args = script.build_parser().parse_args(["--out", str(tmp_path), "--env-option", "windd=calm"])
    with pytest.raises(ParameterError, match="windd"):
        script.train(args)
    assert not ray.is_initialized()
