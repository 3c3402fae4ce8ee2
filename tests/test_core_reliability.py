"""Issue 11 at the core's surface (``tetherfly._core`` and every path built on it): counts
bounded before any allocation (item 1), thread counts capped (item 11), arguments that cannot
be written or that alias an output (item 5), the full u64 seed range (item 10), pickled core
envs that continue their seed sequences (item 13) and one env used from two threads (item 14).
"""

from __future__ import annotations

import copy
import os
import pickle
import threading
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import tetherfly
from tetherfly import _core
from tetherfly._config import task_config
from tetherfly.vector import FigureEightVectorEnv

ENV_ID = tetherfly.FIGURE_EIGHT_ID
QUICK = {"plant": "simplified", "wind": "calm"}
CONFIG = task_config(ENV_ID, QUICK)
TAKEOFF = task_config(tetherfly.TAKEOFF_FIGURE_EIGHT_ID, {"plant": "simplified"})
CORES = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
HUGE_COUNTS = [10**8, 4 * 10**18, 10**19, 2**70, _core.MAX_NUM_ENVS + 1]


# -- item 1: num_envs bounded before any allocation, in every path -----------------------------


@pytest.mark.parametrize("num_envs", [*HUGE_COUNTS, 0, -1, 4e18, 2.0, "8", True])
def test_num_envs_outside_its_range_is_a_parameter_error_naming_it_in_every_path(
    num_envs: Any,
) -> None:
    allowed = rf"num_envs.*allowed an integer in \[1, {_core.MAX_NUM_ENVS}\]"
    with pytest.raises(tetherfly.ParameterError, match=allowed):
        _core.BatchEnv(CONFIG, num_envs, 0)
    with pytest.raises(tetherfly.ParameterError, match="num_envs"):
        gym.make_vec(ENV_ID, num_envs=num_envs, **QUICK)
    with pytest.raises(tetherfly.ParameterError, match="num_envs"):
        FigureEightVectorEnv(num_envs=num_envs, **QUICK)
    pytest.importorskip("stable_baselines3")
    from tetherfly.sb3 import make_vec_env

    with pytest.raises(tetherfly.ParameterError, match="num_envs"):
        make_vec_env(ENV_ID, num_envs, **QUICK)


@pytest.mark.parametrize("num_envs", [10**8, 0])
def test_rllib_s_env_creator_and_config_name_the_count(num_envs: int) -> None:
    from tetherfly import rllib

    with pytest.raises(tetherfly.ParameterError, match="num_envs"):
        rllib.make_env(ENV_ID, {"num_envs": num_envs, **QUICK})
    pytest.importorskip("ray.rllib")
    with pytest.raises(tetherfly.ParameterError, match="num_envs_per_env_runner"):
        rllib.ppo_config(ENV_ID, dict(QUICK), num_envs_per_env_runner=num_envs)


# -- item 11: num_threads capped at the useful count --------------------------------------------


@pytest.mark.parametrize(("num_envs", "num_threads"), [(16, 1000), (16, 2000), (3, 2**64 - 1)])
def test_num_threads_is_capped_at_the_sub_envs_and_the_cores(num_envs, num_threads) -> None:
    core = _core.BatchEnv(CONFIG, num_envs, 0, num_threads)
    assert core.num_threads == min(num_envs, CORES)
    vec = FigureEightVectorEnv(num_envs=num_envs, num_threads=num_threads, **QUICK)
    assert vec.num_threads == min(num_envs, CORES)
    vec.reset(seed=0)
    for _ in range(10):  # 2000 threads never finished ten steps before the cap
        vec.step(np.zeros((num_envs, 3), dtype=np.float32))
    vec.close()


@pytest.mark.parametrize("num_threads", [0, -3, 2**64, 1.5, "2", True])
def test_a_bad_thread_count_is_a_parameter_error_naming_it(num_threads: Any) -> None:
    with pytest.raises(tetherfly.ParameterError, match="num_threads"):
        _core.BatchEnv(CONFIG, 2, 0, num_threads)


# -- item 5: no panic from an output that cannot be written or an aliased argument ---------------


@pytest.fixture
def batch() -> _core.BatchEnv:
    core = _core.BatchEnv(CONFIG, 3, 0, 1)
    core.reset(0)
    return core


@pytest.mark.parametrize("name", [o["name"] for o in _core.BATCH_OUTPUTS])
def test_a_read_only_output_is_a_value_error_naming_it(batch, name: str) -> None:
    getattr(batch, name).setflags(write=False)
    actions = np.zeros((3, 3), dtype=np.float32)
    with pytest.raises(ValueError, match=f"output array `{name}` cannot be written"):
        batch.step(actions)
    if name == "obs":
        with pytest.raises(ValueError, match="output array `obs` cannot be written"):
            batch.reset(0)
    getattr(batch, name).setflags(write=True)
    batch.step(actions)


def test_arguments_that_alias_the_outputs_are_value_errors_naming_them(batch) -> None:
    zeros = np.zeros((3, 3), dtype=np.float32)
    # A mask that is a view of an output array the call writes.
    with pytest.raises(ValueError, match="`obs` cannot be written"):
        batch.reset(0, mask=batch.obs.view(np.bool_)[:, 0])
    # The actions and the seeds are copied before the outputs are written: no conflict.
    batch.step(batch.obs[:, :3].astype(np.float32))
    batch.step(zeros, reset_seeds=batch.t_s.view(np.uint64))
    batch.step(zeros, reset_seeds=batch.obs.reshape(-1)[:6].view(np.uint64))
    with pytest.raises(ValueError, match="reset_seeds"):  # of another length than num_envs
        batch.step(zeros, reset_seeds=batch.obs.reshape(-1)[:8].view(np.uint64))
    with pytest.raises(ValueError, match="mask"):
        batch.reset(0, mask=batch.terminated[:2])
    batch.reset(0, mask=batch.autoreset | True)


# -- item 10: the full u64 seed range at the core --------------------------------------------------


@pytest.mark.parametrize("seed", [0, 2**63, 2**64 - 1, np.uint64(2**64 - 1), np.int64(7)])
def test_every_u64_seed_works_in_the_core(seed: Any) -> None:
    env = _core.TaskEnv(CONFIG, seed)
    env.reset(seed)
    core = _core.BatchEnv(CONFIG, 3, seed, 1)
    core.reset(seed)  # sub-env i: seed + i modulo 2**64
    core.reset(np.full(3, seed, dtype=np.uint64))
    _core.simulate(_core.mission_config('{"duration_s": 0.1}'), seed)


@pytest.mark.parametrize("seed", [-1, 2**64, 2**70, 1.0, "3", True, np.int64(-2)])
def test_a_seed_outside_u64_is_a_parameter_error_naming_it_at_the_core(seed: Any) -> None:
    with pytest.raises(tetherfly.ParameterError, match=r"seed.*\[0, 2\*\*64 - 1\]"):
        _core.TaskEnv(CONFIG, seed)
    env = _core.TaskEnv(CONFIG, 0)
    with pytest.raises(tetherfly.ParameterError, match="seed"):
        env.reset(seed)
    with pytest.raises(tetherfly.ParameterError, match="seed"):
        _core.BatchEnv(CONFIG, 2, seed)
    core = _core.BatchEnv(CONFIG, 2, 0)
    with pytest.raises(tetherfly.ParameterError, match="seed"):
        core.reset(seed)
    with pytest.raises(tetherfly.ParameterError, match="seed"):
        _core.simulate(_core.mission_config("{}"), seed)


def test_a_batch_seed_wraps_modulo_2_64() -> None:
    core = _core.BatchEnv(TAKEOFF, 3, 2**64 - 2, 1)
    core.reset()
    seeds = [(2**64 - 2 + i) % 2**64 for i in range(3)]
    for i, s in enumerate(seeds):
        env = _core.TaskEnv(TAKEOFF, s)
        np.testing.assert_array_equal(env.reset(), core.obs[i])


# -- item 13: a pickled core env continues the original's seed sequence ------------------------


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_copied_task_env_continues_the_seed_sequence(how: str) -> None:
    env = _core.TaskEnv(TAKEOFF, 11)
    env.reset()
    env.step(np.zeros(3))
    twin = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    # The copy continues the episode exactly (issue 16, state snapshots), then the seeds.
    for _ in range(5):
        a = np.full(3, 0.3)
        np.testing.assert_array_equal(twin.step(a)[0], env.step(a)[0])
        assert twin.telemetry()["t_s"] == env.telemetry()["t_s"]
    for _ in range(3):
        np.testing.assert_array_equal(twin.reset(), env.reset())
        assert twin.telemetry()["t_s"] == env.telemetry()["t_s"]
    with pytest.raises(tetherfly.ParameterError, match=r"state\.format"):
        env.__setstate__('{"format": 99, "seed_sequence": {"state": 1, "increment": 1}}')


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_copied_batch_continues_every_sub_env_s_seed_sequence(how: str) -> None:
    core = _core.BatchEnv(TAKEOFF, 3, 5, 1)
    core.reset()
    core.reset(mask=np.array([True, False, True]))
    twin = pickle.loads(pickle.dumps(core)) if how == "pickle" else copy.deepcopy(core)
    # Every sub-env's episode is copied (issue 16), then the seed streams continue.
    assert not twin.without_episode().any()
    actions = np.full((3, 3), -0.2, dtype=np.float32)
    twin.step(actions)
    core.step(actions)
    np.testing.assert_array_equal(twin.obs, core.obs)
    for _ in range(2):
        core.reset()
        twin.reset()
        np.testing.assert_array_equal(twin.obs, core.obs)


# -- item 14: one env from two threads -----------------------------------------------------------


def _race(call_in_thread, call_here) -> list[BaseException]:
    """Runs ``call_in_thread`` repeatedly in a thread while calling ``call_here`` here; the
    exceptions ``call_here`` raised."""
    stop = threading.Event()
    errors: list[BaseException] = []

    def loop() -> None:
        while not stop.is_set():
            call_in_thread()

    worker = threading.Thread(target=loop)
    worker.start()
    try:
        for _ in range(3000):
            try:
                call_here()
            except BaseException as err:  # the test inspects every class
                errors.append(err)
            if len(errors) > 5:
                break
    finally:
        stop.set()
        worker.join()
    return errors


def test_a_task_env_in_use_by_another_thread_is_a_tetherfly_error_saying_so() -> None:
    env = _core.TaskEnv(CONFIG, 0)
    env.reset(0)
    other = _core.TaskEnv(CONFIG, 0)
    errors = _race(lambda: env.reset(1), lambda: env.telemetry())
    assert errors, "the calls never overlapped"
    for err in errors:
        assert type(err) is tetherfly.TetherflyError, repr(err)
        assert "in use by another thread" in str(err)
    # Reading the configuration never waits for the lock.
    assert not _race(lambda: env.reset(1), lambda: (env.obs_dim, env.config()))
    # Two envs in two threads are fine.
    assert not _race(lambda: env.reset(1), lambda: other.reset(2))


def test_a_batch_in_use_by_another_thread_is_a_tetherfly_error_saying_so() -> None:
    core = _core.BatchEnv(CONFIG, 8, 0, 1)
    core.reset(0)
    zeros = np.zeros((8, 3), dtype=np.float32)
    errors = _race(lambda: core.reset(1), lambda: core.step(zeros))
    assert errors, "the calls never overlapped"
    for err in errors:
        assert type(err) is tetherfly.TetherflyError and "in use by another thread" in str(err)
    # The sizes and the output arrays are read without the lock.
    assert not _race(lambda: core.reset(1), lambda: (core.num_envs, core.obs.shape, core.t_s[0]))
