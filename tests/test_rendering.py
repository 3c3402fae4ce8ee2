"""Frames everywhere (issue 16, item 2): gymnasium's vector RecordVideo over ``gym.make_vec``,
SB3's VecVideoRecorder over the native SB3 VecEnv, what a frame shows, and a clean exit for an
environment that was never closed."""

from __future__ import annotations

import textwrap
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import tetherfly
from tests.subprocesses import run_python
from tetherfly.render import Renderer, wind_text

QUICK = {"plant": "simplified", "wind": "calm", "episode_duration_s": 3.0}


def _video(path: Path) -> tuple[int, tuple[int, int]]:
    """(frames, (width, height)) of an mp4 written by moviepy (what both recorders use), as
    ffmpeg counts them."""
    import imageio_ffmpeg

    frames, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    reader.close()
    return frames, tuple(meta["size"])


def _rendering_vector_env(n: int, **options: object) -> gym.vector.VectorEnv:
    return gym.make_vec(
        tetherfly.FIGURE_EIGHT_ID,
        num_envs=n,
        vectorization_mode="vector_entry_point",
        render_mode="rgb_array",
        num_threads=1,
        **options,
    )


def test_vector_record_video_records_every_sub_env(tmp_path: Path) -> None:
    pytest.importorskip("moviepy")
    pytest.importorskip("imageio_ffmpeg")
    from gymnasium.wrappers.vector import RecordVideo

    n = 3
    envs = _rendering_vector_env(n, **QUICK)
    with pytest.raises(tetherfly.TetherflyError, match="reset"):
        envs.render()  # nothing to draw before the first reset
    recorder = RecordVideo(
        envs, str(tmp_path / "videos"), episode_trigger=lambda e: e == 0, video_length=8
    )
    recorder.reset(seed=0)
    for _ in range(10):
        recorder.step(np.zeros((n, 3), dtype=np.float32))
    recorder.close()
    (video,) = (tmp_path / "videos").glob("*.mp4")
    # The reset's frame and video_length steps' (gymnasium stops after more than
    # video_length); the three 800 x 400 frames side by side.
    assert _video(video) == (9, (3 * 800, 400))
    # render() gives one distinct frame per sub-env (three seeds, three scenes).
    envs = _rendering_vector_env(n, plant="simplified")
    envs.reset(seed=[0, 1, 2])
    for _ in range(5):
        envs.step(np.zeros((n, 3), dtype=np.float32))
    frames = envs.render()
    assert isinstance(frames, tuple) and len(frames) == n
    assert not np.array_equal(frames[0], frames[1]) and not np.array_equal(frames[1], frames[2])
    envs.close()


def test_sb3_vec_video_recorder_records_the_tiled_frames(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("moviepy")
    pytest.importorskip("imageio_ffmpeg")
    from stable_baselines3.common.vec_env import VecVideoRecorder

    from tetherfly.sb3 import make_vec_env

    venv = make_vec_env(
        tetherfly.FIGURE_EIGHT_ID, 4, seed=0, num_threads=1, render_mode="rgb_array", **QUICK
    )
    venv.reset()
    tiled = venv.render()
    assert tiled is not None and tiled.ndim == 3 and tiled.dtype == np.uint8
    height, width = tiled.shape[:2]
    one = venv.get_images()[0]
    assert (height, width) == (2 * one.shape[0], 2 * one.shape[1])  # SB3 tiles 4 as 2 x 2
    recorder = VecVideoRecorder(
        venv, str(tmp_path / "videos"), record_video_trigger=lambda step: step == 0, video_length=6
    )
    recorder.reset()
    for _ in range(8):
        recorder.step(np.zeros((4, 3), dtype=np.float32))
    recorder.close()
    (video,) = (tmp_path / "videos").glob("*.mp4")
    assert _video(video) == (6, (width, height))


def _state(wind_xyz_m_s: tuple[float, float, float]) -> dict:
    return {
        "position_xyz_m": np.array([20.0, 30.0, 45.0]),
        "roll_rad": 0.6,
        "pitch_rad": 0.05,
        "yaw_rad": 1.2,
        "pulley_xyz_m": np.array([3.0, 0.0, 1.0]),
        "tether_slack_m": 0.0,
        "tether_tension_n": 4.2,
        "targets_xyz_m": np.array([[30.0, 55.0, 50.0], [-30.0, 40.0, 50.0]]),
        "active_zone": 1,
        "t_s": 12.34,
        "wind_xyz_m_s": np.array(wind_xyz_m_s),
    }


@pytest.mark.parametrize(
    ("wind", "text"),
    [
        ((-4.5, 0.0, 0.0), "wind 4.5 m/s from N"),  # the front preset at gamma_to = 0
        ((0.0, -3.0, 0.0), "wind 3.0 m/s from E"),
        ((2.0, 2.0, 0.3), "wind 2.8 m/s from SW"),
        ((0.0, 0.0, 0.0), "wind calm"),
    ],
)
def test_wind_text_names_the_direction_the_wind_comes_from(wind, text) -> None:
    assert wind_text(np.array(wind)) == text


def test_a_frame_shows_time_phase_wind_and_the_line() -> None:
    renderer = Renderer()
    north = renderer.draw(_state((-4.5, 0.0, 0.0)), [], "figure_eight")
    caption = renderer.caption
    for part in ("t   12.3 s", "figure_eight", "Z  45.0 m", "tension   4.2 N", "from N"):
        assert part in caption, (part, caption)
    east = Renderer().draw(_state((0.0, -4.5, 0.0)), [], "figure_eight")
    calm = Renderer().draw(_state((0.0, 0.0, 0.0)), [], "figure_eight")
    # The wind arrow sits in the top view's upper right corner: it turns with the wind and
    # is absent in calm air; the rest of the top view is the same.
    corner = (slice(40, 140), slice(260, 400))
    assert not np.array_equal(north[corner], east[corner])
    assert not np.array_equal(north[corner], calm[corner])
    # The line from the pulley to the aircraft: dark pixels between the two in the top view.
    without_line = _state((-4.5, 0.0, 0.0))
    without_line["pulley_xyz_m"] = without_line["position_xyz_m"]
    no_line = Renderer().draw(without_line, [], "figure_eight")
    assert np.abs(north.astype(int) - no_line.astype(int)).sum() > 0
    renderer.close()
    renderer.close()
    assert renderer.draw(_state((0.0, 0.0, 0.0)), [], None).shape == north.shape
    assert "   -   " in renderer.caption  # no phase before the first step


def test_sb3_human_mode_warns_once_without_a_display(monkeypatch) -> None:
    pytest.importorskip("stable_baselines3")
    from tetherfly.sb3 import make_vec_env

    monkeypatch.setattr("tetherfly.render.display_available", lambda: False)
    venv = make_vec_env(
        tetherfly.FIGURE_EIGHT_ID, 2, seed=0, num_threads=1, render_mode="human", **QUICK
    )
    venv.reset()
    with pytest.warns(UserWarning, match="no display available") as record:
        for _ in range(3):
            venv.step(np.zeros((2, 3), dtype=np.float32))
        assert venv.render(mode="human") is None
    assert len([w for w in record if "no display available" in str(w.message)]) <= 2
    venv.close()


SCRIPTS = {
    "gymnasium vector env": """
        import gymnasium as gym, numpy as np, tetherfly
        envs = gym.make_vec("tetherfly/FigureEight-v1", num_envs=2, num_threads=1,
                            vectorization_mode="vector_entry_point", render_mode="rgb_array",
                            plant="simplified")
        envs.reset(seed=0)
        envs.step(np.zeros((2, 3), dtype=np.float32))
        envs.render()
        envs.unwrapped.cycle = envs  # collected at shutdown, as a traceback's frames would be
    """,
    "SB3 VecEnv": """
        import numpy as np
        from tetherfly.sb3 import make_vec_env
        venv = make_vec_env("tetherfly/FigureEight-v1", 2, seed=0, num_threads=1,
                            render_mode="rgb_array", plant="simplified")
        venv.reset()
        venv.render()
        venv.unwrapped.cycle = venv
    """,
    "single env": """
        import gymnasium as gym, tetherfly
        env = gym.make("tetherfly/FigureEight-v1", render_mode="rgb_array", plant="simplified")
        env.reset(seed=0)
        env.render()
        env.unwrapped.cycle = env
    """,
}


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_an_unclosed_rendering_env_exits_without_a_traceback(name: str, tmp_path: Path) -> None:
    proc = run_python("-c", textwrap.dedent(SCRIPTS[name]), cwd=tmp_path, timeout_s=300)
    assert "Traceback" not in proc.stderr and "Exception ignored" not in proc.stderr, proc.stderr
