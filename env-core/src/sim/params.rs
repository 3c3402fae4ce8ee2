//! [`SimParams`]: everything that defines a simulation, and its validation.

use serde::{Deserialize, Serialize};

use crate::aircraft::{AircraftParams, PlantKind, SimplifiedParams};
use crate::error::{ParamError, check_range};
use crate::ground_station::{DeckParams, GroundStationParams, LauncherParams};
use crate::sensors::SensorParams;
use crate::tether::TetherParams;
use crate::wind::WindParams;

/// Farthest plausible position from the ground station (m): the line is at most 150 m long;
/// after a release the glider cannot glide 10 km in a simulated mission.
pub const MAX_PLAUSIBLE_DISTANCE_M: f64 = 1.0e4;
/// Fastest plausible speed over ground (m/s): the glider dives at about 40 m/s and the
/// strongest wind is tens of m/s; 200 m/s is reached only by a diverging integration.
pub const MAX_PLAUSIBLE_SPEED_M_S: f64 = 200.0;

/// Everything that defines a simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimParams {
    /// Physics step (s); see the module docs for the stability margin. (default: 0.001)
    pub dt_s: f64,
    /// The aircraft model. (default: 6-DOF)
    pub plant: PlantKind,
    pub aircraft: AircraftParams,
    pub simplified: SimplifiedParams,
    pub tether: TetherParams,
    pub ground_station: GroundStationParams,
    pub wind: WindParams,
    pub sensors: SensorParams,
    pub launcher: LauncherParams,
    /// The landing deck and its latch, active from the landing order on.
    pub deck: DeckParams,
    /// Direction of the rails, gamma_to (rad, from X toward Y). (default: 0)
    pub takeoff_course_rad: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt_s: 0.001,
            plant: PlantKind::SixDof,
            aircraft: AircraftParams::default(),
            simplified: SimplifiedParams::default(),
            tether: TetherParams::default(),
            ground_station: GroundStationParams::default(),
            wind: WindParams::calm(),
            sensors: SensorParams::default(),
            launcher: LauncherParams::default(),
            deck: DeckParams::default(),
            takeoff_course_rad: 0.0,
        }
    }
}

impl SimParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range(
            "dt_s",
            self.dt_s,
            1e-5,
            0.002,
            "s (the tensioner mode needs dt <= 2 ms)",
        )?;
        check_range(
            "takeoff_course_rad",
            self.takeoff_course_rad,
            -std::f64::consts::PI,
            std::f64::consts::PI,
            "rad",
        )?;
        self.aircraft.validate()?;
        self.simplified.validate()?;
        self.tether.validate()?;
        self.ground_station
            .validate()
            .map_err(|e| e.within("ground_station"))?;
        self.wind.validate()?;
        self.sensors.validate()?;
        self.launcher.validate()?;
        self.deck.validate()?;
        self.check_line_at_rest()
    }

    /// The line paid out from the drum at rest ([`Simulation::new`]: the internal path, less
    /// the tensioner loop at its mid-zone compression, plus the free line from the slide
    /// pulley to the aircraft on the cradle) must lie within the winch's
    /// [min_tether_out_m, max_tether_out_m]: checked here, naming the fields, rather than when
    /// a reset builds the ground station.
    fn check_line_at_rest(&self) -> Result<(), ParamError> {
        let gs = &self.ground_station;
        let [forward_m, up_m] = self.launcher.cradle_offset_m;
        let free_m = forward_m.hypot(up_m);
        let x_s0 = gs.initial_spring_compression_m();
        let out_m = gs.internal_path_m - 2.0 * x_s0 + free_m;
        let (lo, hi) = (gs.winch.min_tether_out_m, gs.winch.max_tether_out_m);
        if (lo..=hi).contains(&out_m) {
            return Ok(());
        }
        let (field, value) = if out_m < lo {
            ("ground_station.winch.min_tether_out_m", lo)
        } else {
            ("ground_station.winch.max_tether_out_m", hi)
        };
        Err(ParamError::derived(
            field,
            value,
            format!(
                "{} the line out at rest, {out_m:.3} m = internal_path_m - 2 x_s0 + the {free_m:.3} \
                 m from the slide pulley to the cradle (x_s0 = (x_s_i_m + x_s_ii_m) / 2 = \
                 {x_s0:.3} m)",
                if out_m < lo { "at most" } else { "at least" }
            ),
            &[
                ("ground_station.internal_path_m", gs.internal_path_m),
                ("ground_station.control.x_s_i_m", gs.control.x_s_i_m),
                ("ground_station.control.x_s_ii_m", gs.control.x_s_ii_m),
                ("launcher.cradle_offset_m[0]", forward_m),
                ("launcher.cradle_offset_m[1]", up_m),
            ],
        ))
    }
}
