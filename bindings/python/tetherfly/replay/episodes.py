"""The flights a replay shows: :class:`ReplayEpisode` and where it comes from (a
``Trajectory``, a trajectory CSV, a benchmark episode log, a run directory)."""

from __future__ import annotations

import csv
import json
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tetherfly import _core
from tetherfly._core import ParameterError
from tetherfly.simulate import line_column_names

#: The file name of the replay in a run directory.
REPLAY_FILE = "replay.html"
#: Where ``tetherfly evaluate --replay`` puts the per-episode trajectories, and their index.
EPISODES_DIR = "episodes"
INDEX_FILE = "index.json"


@dataclass
class ReplayEpisode:
    """One flight to replay: N samples, SI units, the paper's inertial frame (X north, Y east,
    Z the altitude) fixed to the ground station."""

    name: str
    t_s: np.ndarray  # [s] (N,)
    position_xyz_m: np.ndarray  # [m] (N, 3)
    phase: np.ndarray  # [-] (N,) phase names
    roll_rad: np.ndarray  # [rad] (N,)
    tension_n: np.ndarray  # [N] (N,)
    targets_xyz_m: np.ndarray  # [m] (2, 3): p^I, p^II
    #: Why the episode ended early (None: it ran to its time limit).
    termination: str | None = None
    #: The line's nodes (N, k, 3), ground end first, when the record has them (a lumped
    #: tether; NaN points after the aircraft where a sample has fewer); None: a straight line
    #: (see :func:`line_nodes`).
    tether_nodes_xyz_m: np.ndarray | None = None
    #: The ground end of the line (N, 3), the pulley on the slide, when the record has it.
    pulley_xyz_m: np.ndarray | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = self.t_s.shape[0]
        if n == 0:
            raise ParameterError(f"replay: episode {self.name!r} has no samples")
        for key in ("position_xyz_m", "phase", "roll_rad", "tension_n"):
            value = getattr(self, key)
            if value.shape[0] != n:
                raise ParameterError(
                    f"replay: episode {self.name!r}: {key} has {value.shape[0]} samples, "
                    f"t_s has {n}"
                )


def line_nodes(episode: ReplayEpisode) -> np.ndarray:
    """The line at every sample as (N, k, 3) nodes from the ground end to the aircraft: the
    record's ``tether_nodes_xyz_m`` when it has them (a lumped tether), else a straight line
    from the pulley (``pulley_xyz_m``; the ground station's origin for a record without it,
    such as a benchmark episode: the pulley sits within the slide's 4.5 m of it)."""
    if episode.tether_nodes_xyz_m is not None:
        return episode.tether_nodes_xyz_m
    ground = (
        episode.pulley_xyz_m
        if episode.pulley_xyz_m is not None
        else np.zeros_like(episode.position_xyz_m)
    )
    return np.stack([ground, episode.position_xyz_m], axis=1)


# -- inputs ------------------------------------------------------------------------------------


def from_trajectory(traj: Any, name: str | None = None) -> ReplayEpisode:
    """The replay of a :class:`tetherfly.Trajectory` (``tetherfly.simulate``)."""
    ended = [k for k in ("crash_s", "stall_s", "tether_limit_s") if traj.events.get(k) is not None]
    return ReplayEpisode(
        name=name or f"seed {traj.seed}",
        t_s=np.asarray(traj.t_s, dtype=np.float64),
        position_xyz_m=np.asarray(traj.position_m, dtype=np.float64),
        phase=np.asarray(traj.phase, dtype=object),
        roll_rad=np.asarray(traj.roll_rad, dtype=np.float64),
        tension_n=np.asarray(traj.tether_tension_n, dtype=np.float64),
        targets_xyz_m=np.asarray(traj.targets_xyz_m, dtype=np.float64),
        termination=ended[0].removesuffix("_s") if ended else None,
        tether_nodes_xyz_m=traj.tether_nodes_xyz_m,
        pulley_xyz_m=np.asarray(traj.pulley_xyz_m, dtype=np.float64),
        meta={"seed": traj.seed},
    )


def from_episode_log(log: Any, name: str) -> ReplayEpisode:
    """The replay of a benchmark episode (``tetherfly.benchmark``'s ``EpisodeLog``: phases
    as the core's phase codes, sampled at each decision)."""
    phase = np.asarray(log.phase)
    if phase.dtype != object:
        phase = np.asarray(_core.PHASE_NAMES, dtype=object)[phase.astype(np.int64)]
    targets = log.targets_xyz_m if log.targets_xyz_m is not None else _default_targets()
    return ReplayEpisode(
        name=name,
        t_s=np.asarray(log.t_s, dtype=np.float64),
        position_xyz_m=np.asarray(log.position_m, dtype=np.float64),
        phase=phase,
        roll_rad=np.asarray(log.roll_rad, dtype=np.float64),
        tension_n=np.asarray(log.tension_n, dtype=np.float64),
        targets_xyz_m=np.asarray(targets, dtype=np.float64),
        termination=log.termination if log.terminated else None,
        meta=dict(log.meta),
    )


def _default_targets() -> np.ndarray:
    """The targets of the default mission (``tetherfly fly`` has no option that moves them)."""
    high = json.loads(_core.mission_config("{}"))["controller"]["high"]
    return np.asarray([high["target_1_xyz_m"], high["target_2_xyz_m"]], dtype=np.float64)


_HEADER = re.compile(r"^(?P<name>[^\[]+?)\s*\[(?P<unit>[^\]]*)\]$")
#: The columns a replay reads from a trajectory CSV (``Trajectory.to_csv``'s header names).
_CSV_COLUMNS = {
    "t_s": "t_s",
    "x": "position_x_m",
    "y": "position_y_m",
    "z": "position_z_m",
    "roll_rad": "roll_rad",
    "tension_n": "tether_tension_n",
    "phase": "phase",
}


#: The pulley's columns of a trajectory CSV (optional: a benchmark episode has none).
_PULLEY_COLUMNS = ("pulley_x_m", "pulley_y_m", "pulley_z_m")


def read_csv(
    path: str | os.PathLike[str],
    name: str | None = None,
    targets_xyz_m: Sequence[Sequence[float]] | None = None,
    termination: str | None = None,
) -> ReplayEpisode:
    """The replay of a trajectory CSV (``Trajectory.to_csv``: header cells ``name [unit]``;
    the per-episode files of :func:`write_evaluation` have the same columns). Targets: the
    given ones, else the default mission's."""
    path = Path(path)
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise ParameterError(f"replay: {path} is empty") from None
        rows = list(reader)
    names = [m.group("name") if (m := _HEADER.match(h.strip())) else h.strip() for h in header]
    where = {n: i for i, n in enumerate(names)}
    missing = [c for c in _CSV_COLUMNS.values() if c not in where]
    if missing:
        raise ParameterError(
            f"replay: {path} lacks the column(s) {', '.join(missing)} (a trajectory CSV of "
            "tetherfly fly or tetherfly evaluate --replay has them)"
        )
    if not rows:
        raise ParameterError(f"replay: {path} has no samples")

    def column(key: str) -> np.ndarray:
        i = where[_CSV_COLUMNS.get(key, key)]
        return np.asarray([float(r[i]) for r in rows], dtype=np.float64)

    pulley = _PULLEY_COLUMNS
    has_pulley = all(c in where for c in pulley)
    points = 0
    while all(c in where for c in line_column_names(points + 1)[-3:]):
        points += 1
    nodes = None
    if points:
        flat = np.stack([column(c) for c in line_column_names(points)], axis=1)
        nodes = flat.reshape(len(rows), points, 3)

    return ReplayEpisode(
        name=name or path.parent.name or path.stem,
        t_s=column("t_s"),
        position_xyz_m=np.stack([column("x"), column("y"), column("z")], axis=1),
        phase=np.asarray([r[where["phase"]] for r in rows], dtype=object),
        roll_rad=column("roll_rad"),
        tension_n=column("tension_n"),
        targets_xyz_m=np.asarray(
            targets_xyz_m if targets_xyz_m is not None else _default_targets(), dtype=np.float64
        ),
        termination=termination,
        tether_nodes_xyz_m=nodes,
        pulley_xyz_m=np.stack([column(c) for c in pulley], axis=1) if has_pulley else None,
    )


def load(path: str | os.PathLike[str]) -> list[ReplayEpisode]:
    """The episodes of ``path``: a trajectory CSV, a ``tetherfly fly`` run directory (its
    ``trajectory.csv``) or an evaluation's directory (``episodes/index.json`` of
    ``tetherfly evaluate --replay``)."""
    path = Path(path)
    if path.is_dir():
        index = path / EPISODES_DIR / INDEX_FILE
        if index.is_file():
            return _load_index(index)
        if (path / "trajectory.csv").is_file():
            return [read_csv(path / "trajectory.csv", name=path.name)]
        raise ParameterError(
            f"replay: {path} holds neither trajectory.csv (tetherfly fly) nor "
            f"{EPISODES_DIR}/{INDEX_FILE} (tetherfly evaluate --replay)"
        )
    if path.is_file():
        return [read_csv(path)]
    raise ParameterError(f"replay: no such file or directory: {path}")


def _load_index(index: Path) -> list[ReplayEpisode]:
    entries = json.loads(index.read_text())["episodes"]
    return [
        read_csv(
            index.parent / e["file"],
            name=e["name"],
            targets_xyz_m=e["targets_xyz_m"],
            termination=e.get("termination"),
        )
        for e in entries
    ]


def write_csv(episode: ReplayEpisode, path: Path) -> None:
    p = episode.position_xyz_m
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(
            [
                "t_s [s]",
                "position_x_m [m]",
                "position_y_m [m]",
                "position_z_m [m]",
                "roll_rad [rad]",
                "tether_tension_n [N]",
                "phase [-]",
            ]
        )
        for i in range(episode.t_s.shape[0]):
            writer.writerow(
                [
                    repr(float(episode.t_s[i])),
                    repr(float(p[i, 0])),
                    repr(float(p[i, 1])),
                    repr(float(p[i, 2])),
                    repr(float(episode.roll_rad[i])),
                    repr(float(episode.tension_n[i])),
                    str(episode.phase[i]),
                ]
            )
