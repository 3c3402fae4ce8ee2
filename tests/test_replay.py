"""The 3-D replay in the browser (issue 16, item 8): the episode data (a trajectory, its CSV, a
benchmark episode), the self-contained page, the command line, and the page in a real
headless Chromium: no console error, a drawn scene, the slider's frames and play."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

import tetherfly
from tetherfly import replay
from tetherfly.cli import main as cli_main

pytest.importorskip("plotly")

from tests.chromium_cdp import Browser, find_chromium

# Random actions pay out the whole line in calm air (the episodes end early: the end markers
# and their cause); the side-wind episode runs to its time limit.
TINY_SUITE = [
    {
        "name": "calm",
        "groups": [{"options": {"wind": "calm", "episode_duration_s": 20.0}, "seeds": [0, 1]}],
    },
    {
        "name": "side",
        "groups": [{"options": {"wind": "side", "episode_duration_s": 20.0}, "seeds": [3]}],
    },
]


@pytest.fixture(scope="module")
def flight() -> tetherfly.Trajectory:
    return tetherfly.simulate(duration_s=60.0, wind="calm", seed=0)


def test_a_trajectory_and_its_csv_give_the_same_episode(flight, tmp_path: Path) -> None:
    episode = replay.from_trajectory(flight, "calm")
    flight.to_csv(tmp_path / "trajectory.csv")
    (again,) = replay.load(tmp_path)  # a fly run directory
    assert again.name == tmp_path.name
    for key in ("t_s", "position_xyz_m", "roll_rad", "tension_n", "targets_xyz_m", "pulley_xyz_m"):
        np.testing.assert_array_equal(getattr(again, key), getattr(episode, key), err_msg=key)
    assert list(again.phase) == list(episode.phase)
    assert set(episode.phase) == {"waiting_on_slide", "climb", "transition", "figure_eight"}
    assert episode.termination is None


def test_the_line_is_the_records_nodes_or_a_straight_line_from_the_station(flight) -> None:
    episode = replay.from_trajectory(flight)
    nodes = replay.line_nodes(episode)
    assert nodes.shape == (len(flight), 2, 3)
    np.testing.assert_array_equal(nodes[:, 0], flight.pulley_xyz_m)  # from the pulley
    np.testing.assert_array_equal(nodes[:, 1], flight.position_m)
    episode.pulley_xyz_m = None  # a benchmark episode's record: from the station
    np.testing.assert_array_equal(replay.line_nodes(episode)[:, 0], 0.0)
    # A lumped line (k nodes per sample) is drawn through its nodes, ground end first.
    k = 5
    weights = np.linspace(0.0, 1.0, k)[None, :, None]
    episode.tether_nodes_xyz_m = weights * flight.position_m[:, None, :]
    assert replay.line_nodes(episode).shape == (len(flight), k, 3)
    figure = replay.build_figure([episode])
    line = next(t for t in figure.frames[10].data if t.name == "tether (now)")
    assert len(line.x) == k + 1  # k nodes and the gap after them


def test_the_page_is_self_contained_with_one_frame_per_slider_step(flight, tmp_path) -> None:
    path = replay.write_html([replay.from_trajectory(flight)], tmp_path / "r.html")
    html = path.read_text()
    # No external script or stylesheet: plotly.js is inlined (the browser test also checks
    # that the page requests nothing but itself).
    assert "<script src=" not in html and "<link" not in html
    assert len(html) > 3_000_000
    figure = replay.build_figure([replay.from_trajectory(flight)])
    assert len(figure.frames) == 121  # 60 s at 0.5 s
    assert len(figure.layout.sliders[0].steps) == len(figure.frames)
    assert [b.label for b in figure.layout.updatemenus[0].buttons] == ["Play", "Pause"]
    for axis in ("xaxis", "yaxis", "zaxis"):
        assert "(m)" in figure.layout.scene[axis].title.text
    titles = [figure.layout[f"yaxis{k}"].title.text for k in ("", "2", "3")]
    assert titles == ["altitude Z (m)", "roll (deg)", "tether tension (N)"]
    long = replay.build_figure([replay.from_trajectory(flight)], frame_period_s=0.01)
    assert len(long.frames) == replay.MAX_FRAMES
    with pytest.raises(tetherfly.ParameterError, match="frame_period_s"):
        replay.build_figure([replay.from_trajectory(flight)], frame_period_s=-1.0)


def test_an_evaluation_writes_every_episode_and_replays_them_overlaid(tmp_path: Path) -> None:
    from tetherfly import benchmark

    results = benchmark.evaluate("random", suite=TINY_SUITE, keep_logs=True)
    index, page = replay.write_evaluation(results["logs"], tmp_path, title="random")
    assert page == tmp_path / "replay.html" and page.is_file()
    entries = json.loads(index.read_text())["episodes"]
    assert [e["name"] for e in entries] == ["calm seed 0", "calm seed 1", "side seed 3"]
    episodes = replay.load(tmp_path)
    assert [e.name for e in episodes] == [e["name"] for e in entries]
    logs = [lg for scenario in results["logs"].values() for lg in scenario]
    for episode, log in zip(episodes, logs, strict=True):
        np.testing.assert_array_equal(episode.position_xyz_m, log.position_m)
        assert episode.termination == (log.termination if log.terminated else None)
    assert any(e.termination for e in episodes), "the random policy should fail somewhere"


def test_bad_input_is_one_line_naming_it(tmp_path: Path, capsys) -> None:
    (tmp_path / "bad.csv").write_text("t_s [s],position_x_m [m]\n0,1\n")
    with pytest.raises(tetherfly.ParameterError, match=r"lacks the column.*position_y_m"):
        replay.load(tmp_path / "bad.csv")
    (tmp_path / "empty").mkdir()
    with pytest.raises(tetherfly.ParameterError, match=r"neither trajectory\.csv"):
        replay.load(tmp_path / "empty")
    assert cli_main(["replay", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("tetherfly replay: error: ") and "no such file" in err
    assert "\n" not in err


def test_fly_writes_a_replay_and_replay_rewrites_it(tmp_path: Path, capsys) -> None:
    out = tmp_path / "fly"
    code = cli_main(["fly", "--seconds", "20", "--no-figures", "--replay", "--out", str(out)])
    assert code == 0 and (out / "replay.html").is_file()
    (out / "replay.html").unlink()
    assert cli_main(["replay", str(out)]) == 0
    assert (out / "replay.html").is_file()
    assert cli_main(["replay", str(out / "trajectory.csv"), "--out", str(tmp_path / "x.html")]) == 0
    assert (tmp_path / "x.html").is_file()


# -- in a real browser ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def lumped_flight() -> tetherfly.Trajectory:
    return tetherfly.simulate(
        duration_s=24.0, wind="calm", seed=0, sim={"tether": {"model": "lumped"}}
    )


def test_a_lumped_flight_records_its_nodes_in_the_trajectory_and_the_csv(
    lumped_flight, tmp_path: Path
) -> None:
    nodes = lumped_flight.tether_nodes_xyz_m
    n, k, _ = nodes.shape
    assert n == len(lumped_flight) and k > 3
    np.testing.assert_array_equal(nodes[:, 0], lumped_flight.pulley_xyz_m)  # the ground end
    counts = np.isfinite(nodes).all(axis=2).sum(axis=1)
    last = nodes[np.arange(n), counts - 1]
    np.testing.assert_array_equal(last, lumped_flight.position_m)  # the aircraft
    assert counts.min() < counts.max(), "the free line's node count follows its length"
    # Sagging below the chord: the nodes are the line's, not a straight interpolation.
    i = int(np.argmax(counts))
    chord = np.linspace(nodes[i, 0], last[i], counts[i])
    assert np.abs(nodes[i, : counts[i]] - chord).max() > 0.05
    assert tetherfly.simulate(duration_s=1.0).tether_nodes_xyz_m is None  # the catenary rung
    lumped_flight.to_csv(tmp_path / "trajectory.csv")
    (again,) = replay.load(tmp_path)
    np.testing.assert_array_equal(again.tether_nodes_xyz_m, nodes)  # NaN padding included
    figure = replay.build_figure([again])
    line = next(t for t in figure.frames[20].data if t.name == "tether (now)")
    j = int(np.searchsorted(lumped_flight.t_s, 10.0, side="right")) - 1
    assert len(line.x) == counts[j] + 1  # the nodes at that instant and the gap after them


# Without chromium the browser tests skip locally; in CI (.ci/run installs Debian's chromium)
# a missing browser is a failure.
needs_chromium = pytest.mark.skipif(
    find_chromium() is None and os.environ.get("CI") != "true",
    reason="needs Debian's chromium (apt-get install chromium; .ci/run installs it)",
)

_READY = """new Promise((resolve, reject) => {
  const start = Date.now();
  const check = () => {
    const gd = document.querySelector('.plotly-graph-div');
    if (gd && gd._fullLayout && gd.querySelector('.gl-container canvas')) {
      resolve({traces: gd.data.length, frames: gd._transitionData._frames.length,
               slider: gd._fullLayout.sliders[0].active});
    } else if (Date.now() - start > 30000) { reject(new Error('plotly did not render')); }
    else { setTimeout(check, 100); }
  };
  check();
})"""


def _pixels(path: Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as image:
        return np.asarray(image.convert("RGB")).astype(np.int64)


def _near(image: np.ndarray, color: str, tolerance: int = 40) -> np.ndarray:
    """The mask of pixels within ``tolerance`` (per channel) of a ``#rrggbb`` colour."""
    rgb = np.array([int(color[i : i + 2], 16) for i in (1, 3, 5)])
    return (np.abs(image - rgb) <= tolerance).all(axis=2)


def _reddish(image: np.ndarray) -> np.ndarray:
    """Pixels of the (antialiased) red time cursors: red well above green and blue."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return (r - g > 80) & (r - b > 80)


def _settle(browser: Browser) -> None:
    # Two animation frames, so that the WebGL scene has been drawn after the last change.
    browser.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


@needs_chromium
def test_the_page_in_headless_chromium_draws_the_scene_and_animates(flight, tmp_path) -> None:
    page = replay.write_html([replay.from_trajectory(flight, "calm seed 0")], tmp_path / "r.html")
    with Browser() as browser:
        browser.open(page)
        state = browser.evaluate(_READY)
        assert state["frames"] == 121 and state["slider"] == 0
        _settle(browser)
        first = _pixels(browser.screenshot(tmp_path / "t0.png"))
        width = first.shape[1]
        scene = first[:, : int(0.6 * width)]
        series = first[:, int(0.62 * width) :]
        # The path in each phase's colour, the targets, the time series.
        phases = zip(tetherfly._core.PHASE_NAMES, replay.PHASE_COLORS, strict=True)
        # The short wait on the slide is not drawn; the landing's phases are not flown here.
        for phase, color in list(phases)[1:4]:
            assert _near(scene, color, 25).sum() > 150, phase
        assert _near(scene, "#2ca02c", 25).sum() > 40  # the targets' markers
        assert _near(series, replay.PHASE_COLORS[3], 40).sum() > 1000
        # The slider's frame at 40 s: the aircraft trace holds the flight's position then,
        # the line from the station shows, and the time cursors moved right.
        moved = browser.evaluate(
            """(async () => {
              const gd = document.querySelector('.plotly-graph-div');
              await Plotly.animate(gd, ['40.00'], {frame: {duration: 0, redraw: true},
                                                    mode: 'immediate', transition: {duration: 0}});
              // _fullData: the decoded arrays (gd.data keeps plotly's base64 form).
              const plane = gd._fullData.find(t => t.name === 'aircraft (now)');
              return [plane.x[0], plane.y[0], plane.z[0]];
            })()"""
        )
        k = int(np.searchsorted(flight.t_s, 40.0, side="right")) - 1
        expected = flight.position_m[k]
        np.testing.assert_allclose(moved, [expected[1], expected[0], expected[2]], rtol=1e-9)
        _settle(browser)
        later = _pixels(browser.screenshot(tmp_path / "t40.png"))
        assert _near(later[:, : int(0.6 * width)], replay.LINE_COLOR, 30).sum() > 30
        # The cursors' columns in the series panel: at its left edge at 0 s (possibly under
        # the axis), at about two thirds of its plot area at 40 s of 60.
        red0 = np.flatnonzero(_reddish(series).any(0))
        red40 = np.flatnonzero(_reddish(later[:, int(0.62 * width) :]).any(0))
        assert red40.size > 0 and red40.min() > 0.5 * series.shape[1], red40
        assert red0.size == 0 or red0.max() < 0.25 * series.shape[1], red0
        # Play runs the frames and moves the slider with them; Pause stops them.
        active = browser.evaluate(
            """(async () => {
              const gd = document.querySelector('.plotly-graph-div');
              Plotly.animate(gd, null, {frame: {duration: 20, redraw: true},
                                        fromcurrent: true, transition: {duration: 0}});
              await new Promise(r => setTimeout(r, 1500));
              await Plotly.animate(gd, [null], {mode: 'immediate', frame: {duration: 0}});
              return gd._fullLayout.sliders[0].active;
            })()"""
        )
        assert active > 81, active  # past the 40 s frame (index 80)
        assert browser.errors() == [], browser.errors()
        assert browser.requests == [page.resolve().as_uri()]  # no network


@needs_chromium
def test_a_lumped_replay_draws_the_lines_nodes_in_headless_chromium(
    lumped_flight, tmp_path
) -> None:
    episode = replay.from_trajectory(lumped_flight, "lumped")
    page = replay.write_html([episode], tmp_path / "lumped.html")
    nodes = lumped_flight.tether_nodes_xyz_m
    j = int(np.searchsorted(lumped_flight.t_s, 20.0, side="right")) - 1
    expected = nodes[j][np.isfinite(nodes[j]).all(axis=1)]
    with Browser() as browser:
        browser.open(page)
        browser.evaluate(_READY)
        drawn = browser.evaluate(
            """(async () => {
              const gd = document.querySelector('.plotly-graph-div');
              await Plotly.animate(gd, ['20.00'], {frame: {duration: 0, redraw: true},
                                                    mode: 'immediate', transition: {duration: 0}});
              const line = gd._fullData.find(t => t.name === 'tether (now)');
              return [Array.from(line.x), Array.from(line.y), Array.from(line.z)];
            })()"""
        )
        # The frame's line is the record's nodes then (plotly's x is east, Y; y north, X).
        xs, ys, zs = (np.asarray(v[:-1], dtype=np.float64) for v in drawn)
        np.testing.assert_allclose(np.stack([ys, xs, zs], axis=1), expected, rtol=1e-9)
        _settle(browser)
        shot = _pixels(browser.screenshot(tmp_path / "lumped.png"))
        assert _near(shot[:, : int(0.6 * shot.shape[1])], replay.LINE_COLOR, 30).sum() > 30
        assert browser.errors() == [], browser.errors()
        assert browser.requests == [page.resolve().as_uri()]


@needs_chromium
def test_an_evaluation_page_loads_without_errors_in_headless_chromium(tmp_path) -> None:
    from tetherfly import benchmark

    results = benchmark.evaluate("random", suite=TINY_SUITE, keep_logs=True)
    _, page = replay.write_evaluation(results["logs"], tmp_path, title="random policy")
    with Browser() as browser:
        browser.open(page)
        state = browser.evaluate(_READY)
        assert state["frames"] > 10
        names = browser.evaluate(
            "document.querySelector('.plotly-graph-div').data.map(t => t.name)"
        )
        # One legend entry per episode, with the cause where it ended early.
        episodes = [n for n in names if n and n.split(" (")[0] in ("calm seed 0", "calm seed 1")]
        assert len(episodes) == 2 * 5  # path, legend entry, three time series
        assert "side seed 3" in names and "calm seed 0 (tether_limit)" in names
        _settle(browser)
        image = _pixels(browser.screenshot(tmp_path / "evaluation.png"))
        assert _near(image[:, : int(0.6 * image.shape[1])], replay.PHASE_COLORS[2], 25).sum() > 150
        assert browser.errors() == [], browser.errors()
        assert browser.requests == [page.resolve().as_uri()]


@pytest.mark.slow
def test_evaluate_replay_writes_one_replay_per_policy(tmp_path: Path) -> None:
    out = tmp_path / "eval" / "results.json"
    argv = ["evaluate", "--policy", "reference", "--suite", "paper", "--reps", "200"]
    assert cli_main([*argv, "--no-figures", "--replay", "--out", str(out)]) == 0
    folder = out.parent / "replay-reference"
    assert (folder / "replay.html").is_file()
    episodes = replay.load(folder)
    assert len(episodes) == 56 and not any(e.termination for e in episodes)
    assert cli_main(["replay", str(folder), "--out", str(tmp_path / "again.html")]) == 0
