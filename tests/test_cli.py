"""The ``tetherfly`` command end to end, and its handling of bad input."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tetherfly.plots import FIGURE_FILES


def _run(*args: str, cwd=None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "tetherfly.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
        check=False,
    )


def test_fly_runs_end_to_end(tmp_path) -> None:
    out = tmp_path / "tmp"
    result = _run("fly", "--seconds", "20", "--out", str(out))
    assert result.returncode == 0, result.stderr
    text = result.stdout
    for phrase in ("lift-off", "safe altitude", "figure-of-eight", "paper", "simulated"):
        assert phrase in text
    for name in FIGURE_FILES.values():
        assert (out / name).stat().st_size > 10_000, name
    assert (out / "trajectory.csv").stat().st_size > 10_000
    assert (out / "metrics.json").is_file()


def test_console_script_is_installed() -> None:
    import shutil

    exe = shutil.which("tetherfly")
    if exe is None:
        pytest.skip("console script not on PATH (package not installed with pip)")
    result = subprocess.run([exe, "--help"], capture_output=True, text=True, check=False)
    assert result.returncode == 0 and "fly" in result.stdout


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["fly", "--wind", "hurricane", "--seconds", "1"], "hurricane"),
        (["fly", "--plant", "4dof", "--seconds", "1"], "4dof"),
        (["fly", "--seconds", "-3"], "--seconds"),
        (["fly", "--seconds", "abc"], "--seconds"),
        (["fly", "--seed", "-1"], "--seed"),
        (["fly", "--bogus"], "--bogus"),
    ],
)
def test_bad_input_exits_nonzero_with_a_message_and_no_traceback(
    tmp_path, args: list[str], needle: str
) -> None:
    result = _run(*args, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert result.returncode != 0
    assert needle in result.stderr
    assert "Traceback" not in result.stderr


def test_unwritable_out_dir_is_a_user_error(tmp_path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    result = _run("fly", "--seconds", "1", "--no-figures", "--out", str(blocker / "sub"))
    assert result.returncode == 2
    assert "cannot write" in result.stderr and "Traceback" not in result.stderr
