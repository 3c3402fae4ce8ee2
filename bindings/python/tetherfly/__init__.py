"""tetherfly: simulator and RL benchmark of the tethered take-off and figure-of-eight flight of a
small glider (Fagiano et al., IEEE TCST 2017).

Importing the package registers the Gymnasium environments:

- ``tetherfly/FigureEight-v1``: the guidance task; each episode starts at the safe altitude, after
  the paper's controller has taken off and climbed;
- ``tetherfly/TakeoffFigureEight-v1``: the whole mission from standstill on the slide;
- ``tetherfly/CoordinatedFigureEight-v1``: the guidance task with the winch's reel speed in the
  action and the ground station's state in the observation (the option ``coordinated=True`` of
  the others does the same);
- ``tetherfly/Landing-v1``: the landing on the slide's cradle from the landing order, after the
  paper's controller has taken off and flown the figure-of-eight;
- ``tetherfly/TakeoffFlyLand-v1``: the whole cycle: take-off, figure-of-eight, landing.

>>> import gymnasium as gym
>>> import tetherfly
>>> env = gym.make("tetherfly/FigureEight-v1", plant="simplified", wind="calm")
>>> obs, info = env.reset(seed=0)

The simulation is in Rust (``tetherfly._core``); this package is the Python front: environments,
the paper's controller as a policy, :func:`simulate`, :func:`metrics`, plots and the CLI.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

import gymnasium

from tetherfly._config import (
    COORDINATED_FIGURE_EIGHT_ID,
    FIGURE_EIGHT_ID,
    LANDING_ID,
    TAKEOFF_FIGURE_EIGHT_ID,
    TAKEOFF_FLY_LAND_ID,
)
from tetherfly._core import ParameterError, SimulationError, TetherflyError
from tetherfly.policy import ReferencePolicy
from tetherfly.simulate import Trajectory, metrics, simulate
from tetherfly.task_envs import (
    CoordinatedFigureEightEnv,
    EnvFactory,
    FigureEightEnv,
    LandingEnv,
    TakeoffFigureEightEnv,
    TakeoffFlyLandEnv,
)

try:
    __version__ = version("tetherfly")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
    __version__ = "0.0.0"

__all__ = [
    "COORDINATED_FIGURE_EIGHT_ID",
    "FIGURE_EIGHT_ID",
    "LANDING_ID",
    "TAKEOFF_FIGURE_EIGHT_ID",
    "TAKEOFF_FLY_LAND_ID",
    "CoordinatedFigureEightEnv",
    "EnvFactory",
    "FigureEightEnv",
    "LandingEnv",
    "ParameterError",
    "ReferencePolicy",
    "SimulationError",
    "TakeoffFigureEightEnv",
    "TakeoffFlyLandEnv",
    "TetherflyError",
    "Trajectory",
    "__version__",
    "metrics",
    "simulate",
]

# The entry points wrap each environment in a TimeLimit of its own options (episode_duration_s /
# decision_period_s): no max_episode_steps here, which gym.make would apply on top whatever the
# options, and make_vec would pass to the vector env.
for _env_id, _entry_point, _vector_entry_point in (
    (
        FIGURE_EIGHT_ID,
        "tetherfly.task_envs:make_figure_eight",
        "tetherfly.vector:FigureEightVectorEnv",
    ),
    (
        TAKEOFF_FIGURE_EIGHT_ID,
        "tetherfly.task_envs:make_takeoff_figure_eight",
        "tetherfly.vector:TakeoffFigureEightVectorEnv",
    ),
    (
        COORDINATED_FIGURE_EIGHT_ID,
        "tetherfly.task_envs:make_coordinated_figure_eight",
        "tetherfly.vector:CoordinatedFigureEightVectorEnv",
    ),
    (LANDING_ID, "tetherfly.task_envs:make_landing", "tetherfly.vector:LandingVectorEnv"),
    (
        TAKEOFF_FLY_LAND_ID,
        "tetherfly.task_envs:make_takeoff_fly_land",
        "tetherfly.vector:TakeoffFlyLandVectorEnv",
    ),
):
    if _env_id not in gymnasium.registry:  # importlib.reload must not register twice
        gymnasium.register(
            id=_env_id, entry_point=_entry_point, vector_entry_point=_vector_entry_point
        )
