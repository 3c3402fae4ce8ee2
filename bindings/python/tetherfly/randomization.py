"""Domain randomisation for training: per-episode options drawn from ranges that span the
benchmark's conditions, from the paper's winds to beyond the ``hard`` suite's.

:class:`EpisodeDistribution` draws the ``reset(options=...)`` of one episode (the hook of
docs/python.md "Per-episode options"): a share of the episodes fly the constructor's options
(``None``: the task's ``wind="random"``, the paper's conditions), the others a wind, an
aircraft, a line and sensors drawn from the ranges. Every range's default derives from the
benchmark's own definitions (:mod:`tetherfly.benchmark.suites`): the mean wind up to the
strongest ``hard`` preset's, the turbulence and gust factors up to ``HARD_WIND_FACTORS``, the
aircraft within :data:`AIRCRAFT_RANGES` (the ranges the ``hard`` suite's aircraft are taken
from), the 2 mm line, the prototype's sensors. The draws never reuse an evaluation seed: they
set options, and the episodes' seeds stay the training's.

``tetherfly.zoo.DomainRandomization`` applies it in an SB3 / rl-zoo training (a callback).
"""

from __future__ import annotations

import copy
import dataclasses
import math
from typing import Any

import numpy as np

from tetherfly import _core
from tetherfly._core import ParameterError
from tetherfly.benchmark import suites

__all__ = ["AIRCRAFT_RANGES", "RANGE_BOUNDS", "EpisodeDistribution"]

#: The aircraft's documented uncertainty (docs/model.md): the mass within +-10 % of Table I's
#: 1.2 kg, Cm0 over its calibration range, Cl_da over model-parameters.md 2.2's range. The
#: ``hard`` suite's aircraft are points of these ranges (``tests/test_randomization.py``).
AIRCRAFT_RANGES = {
    "mass_kg": (1.08, 1.32),
    "cm0": (0.045, 0.06),
    "cl_da": (0.165, 0.25),
}


#: What each range of :class:`EpisodeDistribution` must lie within: the physical signs (a
#: speed, factors and a mass not negative) and a direction within a half turn of the front's.
RANGE_BOUNDS = {
    "wind_speed_m_s": (0.0, math.inf),
    "wind_direction_deg": (-180.0, 180.0),
    "turbulence_factor": (0.0, math.inf),
    "gust_amplitude_factor": (0.0, math.inf),
    "gust_rate_factor": (0.0, math.inf),
    "mass_kg": (0.0, math.inf),
    "cm0": (-math.inf, math.inf),
    "cl_da": (-math.inf, math.inf),
}
_HARD = suites.HARD_WIND_FACTORS


def _strongest_hard_wind_m_s() -> float:
    return max(suites.preset_wind(p)["mean_speed_m_s"] for p in suites.HARD_PRESETS.values())


@dataclasses.dataclass(frozen=True)
class EpisodeDistribution:
    """Ranges ``(low, high)`` (uniform draws) and shares (probabilities) of the episodes'
    options. Raises :class:`tetherfly.ParameterError` naming the field for a range that is not
    two finite numbers with ``low <= high`` within the field's bounds, or a share outside
    [0, 1]."""

    #: Share of the episodes drawn from the ranges; the others fly the constructor's options.
    share: float = 0.6
    #: Mean wind at the presets' 50 m reference height (m/s).
    wind_speed_m_s: tuple[float, float] = (0.0, _strongest_hard_wind_m_s())
    #: Where the wind blows from, relative to the front wind's direction (deg; +-90: side).
    wind_direction_deg: tuple[float, float] = (-90.0, 90.0)
    #: Factors on the presets' turbulence intensity and gusts' amplitude and rate.
    turbulence_factor: tuple[float, float] = (1.0, suites.HARD_WIND_FACTORS["turbulence_intensity"])
    gust_amplitude_factor: tuple[float, float] = (
        1.0,
        suites.HARD_WIND_FACTORS["gust_amplitude_m_s"],
    )
    gust_rate_factor: tuple[float, float] = (1.0, suites.HARD_WIND_FACTORS["gust_rate_per_min"])
    mass_kg: tuple[float, float] = AIRCRAFT_RANGES["mass_kg"]
    cm0: tuple[float, float] = AIRCRAFT_RANGES["cm0"]
    cl_da: tuple[float, float] = AIRCRAFT_RANGES["cl_da"]
    #: Share of the drawn episodes on the 2 mm line (``TETHER_PRESETS["2mm"]``, the ``hard``
    #: suite's) instead of the default one.
    tether_2mm_share: float = 0.5
    #: Share of the drawn episodes with the prototype's sensors (the suites'), else ideal ones.
    prototype_sensors_share: float = 0.5

    def __post_init__(self) -> None:
        for name, (lo_ok, hi_ok) in RANGE_BOUNDS.items():
            value = getattr(self, name)
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"{name}: expected a range (low, high) of two numbers, got {value!r}"
                ) from None
            if not (math.isfinite(lo) and math.isfinite(hi) and lo_ok <= lo <= hi <= hi_ok):
                raise ParameterError(
                    f"{name}: expected finite low <= high within [{lo_ok}, {hi_ok}], got {value!r}"
                )
            # Frozen: the normalised tuple is set through object.__setattr__.
            object.__setattr__(self, name, (lo, hi))
        for name in ("share", "tether_2mm_share", "prototype_sensors_share"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and 0.0 <= value <= 1.0):
                raise ParameterError(f"{name}: expected a share in [0, 1], got {value!r}")

    def draw(self, rng: np.random.Generator) -> dict[str, Any] | None:
        """The options of one episode (``None``: the constructor's), from ``rng``."""
        if rng.random() >= self.share:
            return None

        def uniform(name: str) -> float:
            lo, hi = getattr(self, name)
            return float(rng.uniform(lo, hi))

        wind = copy.deepcopy(_FRONT)
        wind["mean_speed_m_s"] = uniform("wind_speed_m_s")
        d = wind["direction_from_rad"] + math.radians(uniform("wind_direction_deg"))
        wind["direction_from_rad"] = math.atan2(math.sin(d), math.cos(d))
        wind["turbulence"]["intensity_factor"] *= uniform("turbulence_factor")
        gusts = wind["gusts"]
        amplitude = uniform("gust_amplitude_factor")
        gusts["amplitude_min_m_s"] *= amplitude
        gusts["amplitude_max_m_s"] *= amplitude
        gusts["rate_per_min"] *= uniform("gust_rate_factor")
        sim: dict[str, Any] = {
            "aircraft": {
                "airframe": {"mass_kg": uniform("mass_kg")},
                "aero": {"cm0": uniform("cm0"), "cl_da": uniform("cl_da")},
            }
        }
        if rng.random() < self.tether_2mm_share:
            sim["tether"] = dict(_core.TETHER_PRESETS["2mm"])
        sensors = "prototype" if rng.random() < self.prototype_sensors_share else "ideal"
        return {"wind": wind, "sensors": sensors, "params": {"sim": sim}}


#: The front preset: its turbulence and gusts (the paper's, in every windy preset) are the base
#: the draws scale; its direction is the take-off course's.
_FRONT = suites.preset_wind("front")
