"""baselines/learning_curves.py: the curve data shipped from a train.py output directory (the
zoo's evaluations with their wall-clock times) and the figure's IQM across seeds."""

from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rliable")
pytest.importorskip("tensorboard")

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location(
    "learning_curves", ROOT / "baselines" / "learning_curves.py"
)
assert _spec is not None and _spec.loader is not None
lc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lc)

STEPS = np.array([25_000, 50_000, 75_000])
#: Seconds after the event file's creation at which each evaluation is logged.
EVAL_AT_S = np.array([10.0, 25.0, 40.0])


def fake_train_out(root: Path, seed: int, value: float, eval_at_s: np.ndarray) -> Path:
    """A train.py output directory: train.json, the zoo's evaluations.npz, a tensorboard file."""
    from torch.utils.tensorboard import SummaryWriter

    out = root / f"out-{seed}"
    zoo_run = out / "zoo" / "ppo" / "tetherfly-FigureEight-v1_1"
    zoo_run.mkdir(parents=True)
    # Every episode of seed `seed`'s evaluations returns `value`; the last evaluation's episodes
    # all reach the 1200-step time limit, the first's none, the second's half.
    lengths = np.array([[300] * 4, [1200, 1200, 500, 500], [1200] * 4])
    np.savez(
        zoo_run / "evaluations.npz",
        timesteps=STEPS,
        results=np.full((3, 4), value),
        ep_lengths=lengths,
    )
    record = {
        "algo": "ppo",
        "env": "tetherfly/FigureEight-v1",
        "seed": seed,
        "wall_s": 50.0,
        "zoo_run": str(zoo_run),
        "hyperparams": {"env_kwargs": {"action_mode": "guidance", "wind": "random"}},
    }
    (out / "train.json").write_text(json.dumps(record))
    writer = SummaryWriter(str(out / "tb" / "tetherfly-FigureEight-v1" / "PPO_1"))
    start = time.time()
    writer.add_scalar("rollout/ep_rew_mean", 0.0, 0, walltime=start)
    for step, at in zip(STEPS, eval_at_s, strict=True):
        writer.add_scalar("eval/mean_reward", value, int(step), walltime=start + float(at))
    writer.close()
    return out


def test_ship_adds_the_evaluations_wall_times_and_reads_success_from_the_time_limit(tmp_path):
    out = fake_train_out(tmp_path, 3, 7.0, EVAL_AT_S)
    dest = lc.ship(out, tmp_path / "shipped")
    assert dest == tmp_path / "shipped" / "ppo-3"
    assert sorted(p.name for p in dest.iterdir()) == ["evaluations.npz", "train.json"]
    with np.load(dest / "evaluations.npz") as npz:
        np.testing.assert_array_equal(npz["timesteps"], STEPS)
        # Seconds from the file's first event (its creation, just before `start`).
        np.testing.assert_allclose(npz["wall_s"], EVAL_AT_S, atol=1.0)
        assert np.all(npz["wall_s"] >= EVAL_AT_S)
    run = lc.load_run(dest)
    np.testing.assert_array_equal(run["success"], [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(run["return"], [7.0, 7.0, 7.0])


def test_ship_refuses_a_run_whose_event_file_disagrees_with_its_evaluations(tmp_path):
    out = fake_train_out(tmp_path, 0, 1.0, EVAL_AT_S)
    with np.load(next(out.rglob("evaluations.npz"))) as npz:
        arrays = {k: npz[k][:2] for k in npz.files}
    np.savez(next(out.rglob("evaluations.npz")), **arrays)
    with pytest.raises(SystemExit, match=r"3 evaluations, evaluations\.npz 2"):
        lc.ship(out, tmp_path / "shipped")


def test_the_iqm_across_seeds_drops_the_outer_quartiles_by_steps_and_by_time(tmp_path):
    # Five seeds, constant returns 1, 2, 3, 4 and 100: the IQM is the mean of 2, 3 and 4.
    # The last seed's evaluations come later: the time grid ends at the earliest last one.
    runs = []
    for seed, value in enumerate([1.0, 2.0, 3.0, 4.0, 100.0]):
        at = EVAL_AT_S * (2.0 if seed == 4 else 1.0)
        runs.append(lc.load_run(lc.ship(fake_train_out(tmp_path, seed, value, at), tmp_path)))
    iqm = lc.iqm_curves(runs, "return")
    np.testing.assert_allclose(iqm["by_step"], 3.0)
    np.testing.assert_allclose(iqm["by_time"], 3.0)
    assert iqm["time"][-1] == pytest.approx(min(r["wall_s"][-1] for r in runs))
    assert iqm["time"][-1] < runs[4]["wall_s"][-1]
    png = lc.plot(runs, tmp_path / "curves.png")
    assert png.stat().st_size > 20_000
