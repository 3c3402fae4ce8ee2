//! The wind's parameters ([`WindParams`]: mean wind, [`TurbulenceParams`], [`GustParams`]),
//! the paper's test conditions as named presets, and the mean wind's log-law shear.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_positive, check_range};
use crate::frames::wrap_pi;

/// Height of W20, the "wind at 20 ft" of MIL-F-8785C's intensity rule (m). 20 ft = 6.096 m,
/// rounded to the 6 m used throughout the project (docs/model.md, "Wind") so that with the default
/// reference height W20 is exactly the configured mean speed.
pub const W20_HEIGHT_M: f64 = 6.0;
/// The paper's test conditions, in table order (docs/model.md, "Wind"): the names the tasks
/// take and [`WindParams::preset`] accepts.
pub const PRESET_NAMES: [&str; 4] = ["calm", "front", "side", "gusty"];
/// Winds beyond the paper's (the `hard` benchmark suite), also accepted by
/// [`WindParams::preset`].
pub const STRONG_PRESET_NAMES: [&str; 3] = ["front_strong", "side_strong", "gusty_strong"];
/// The mean wind of the paper's tests at the target altitude (m/s): the pilots' "of the order
/// of 3-4 m/s" at 50 m (Sec. IV-B), its midpoint. [PAPER]
pub const PAPER_WIND_AT_50M_M_S: f64 = 3.5;
/// The height the presets give their mean speed at (m): the paper's target altitude, the only
/// height the paper gives a wind figure for aloft. [PAPER]
pub const PAPER_REFERENCE_HEIGHT_M: f64 = 50.0;
/// `front_strong` at 50 m (m/s): 4.5 m/s at 6 m (the paper's ground-level "4-5 m/s" read as a
/// mean) on the log law with z0 = 0.03 m. [DERIVED]
pub const FRONT_STRONG_AT_50M_M_S: f64 = 6.3;
/// `side_strong` at 50 m (m/s): 3.5 m/s at 6 m (the ground-level "3-4 m/s") likewise.
/// [DERIVED]
pub const SIDE_STRONG_AT_50M_M_S: f64 = 4.9;

/// Dryden turbulence (MIL-F-8785C low altitude).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TurbulenceParams {
    /// Turbulence on or off; off gives exactly zero turbulence and draws no random numbers
    /// (default: true).
    pub enabled: bool,
    /// Intensity rule sigma_w = k W20, with W20 the mean wind at 6 m (dimensionless; default 0.1,
    /// MIL-F-8785C; allowed [0, 1]).
    pub intensity_factor: f64,
    /// If set, sigma_w in m/s, replacing the rule k W20, e.g. to have turbulence without mean wind
    /// (default: None; allowed [0, 10] m/s).
    pub sigma_w_override_m_s: Option<f64>,
    /// Time between filter updates (s); the held value is used in between. The discretisation is
    /// exact, so the statistics do not depend on it; it only sets the highest frequency
    /// represented (default 0.01 s; allowed [1e-4, 0.1] s).
    pub update_period_s: f64,
}

impl Default for TurbulenceParams {
    fn default() -> Self {
        Self {
            enabled: true,
            intensity_factor: 0.1,
            sigma_w_override_m_s: None,
            update_period_s: 0.01,
        }
    }
}

/// Which horizontal direction a discrete gust blows toward.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GustDirection {
    /// Uniformly random in [0, 2 pi), drawn per gust (default): the paper gives no direction, and
    /// a random one exercises the controller in every direction.
    #[default]
    Uniform,
    /// Along the mean wind velocity (a gust strengthens the wind); +X if there is no mean wind.
    AlongMeanWind,
}

/// Discrete "1-cosine" gusts arriving as a Poisson process.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GustParams {
    /// Mean arrival rate (1/min); 0 disables gusts (default 0; allowed [0, 30] /min).
    pub rate_per_min: f64,
    /// Smallest peak gust speed at `reference_height_m` (m/s; default 3, the paper's "3-4 m/s";
    /// allowed [0, 15] m/s).
    pub amplitude_min_m_s: f64,
    /// Largest peak gust speed at `reference_height_m` (m/s; default 4; allowed
    /// [amplitude_min_m_s, 15] m/s). The amplitude is drawn uniformly in [min, max].
    pub amplitude_max_m_s: f64,
    /// Shortest gust duration (s; default 2 [EST]; allowed [0.1, 20] s).
    pub duration_min_s: f64,
    /// Longest gust duration (s; default 4 [EST]; allowed [duration_min_s, 20] s). The duration is
    /// drawn uniformly in [min, max].
    pub duration_max_s: f64,
    /// Direction rule (default: uniformly random).
    pub direction: GustDirection,
    /// Height at which the amplitude is as drawn (m); elsewhere it scales with the log-law profile
    /// ln(h/z0)/ln(h_ref/z0) (default 50 m, the paper's target altitude; allowed
    /// [2 z0, 300] m).
    pub reference_height_m: f64,
    /// Gusts act only at or above this altitude (m; default 0; allowed [0, 300] m).
    pub min_altitude_m: f64,
}

impl Default for GustParams {
    fn default() -> Self {
        Self {
            rate_per_min: 0.0,
            amplitude_min_m_s: 3.0,
            amplitude_max_m_s: 4.0,
            duration_min_s: 2.0,
            duration_max_s: 4.0,
            direction: GustDirection::Uniform,
            reference_height_m: 50.0,
            min_altitude_m: 0.0,
        }
    }
}

impl GustParams {
    /// The paper's gusts: "always present, of the order of 3-4 m/s" at 50 m (Sec. IV-B),
    /// 2 per minute, 2-4 s long, in random directions [EST: the paper gives no rate, duration
    /// or direction].
    pub fn paper() -> Self {
        Self {
            rate_per_min: 2.0,
            ..Self::default()
        }
    }
}

/// The wind model's parameters. `Default` is no mean wind, turbulence on (which is zero without
/// mean wind under the k W20 rule) and no gusts; the paper's test conditions are the presets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindParams {
    /// Mean wind speed at `reference_height_m` (m/s; default 0; allowed [0, 25] m/s).
    pub mean_speed_m_s: f64,
    /// Height of `mean_speed_m_s` (m; default 6 m, MIL-F-8785C's 20 ft; allowed [max(1, 2 z0),
    /// 300] m).
    pub reference_height_m: f64,
    /// Direction the wind comes FROM in the paper's (X, Y) plane, measured like the course: 0 =
    /// from +X, pi/2 = from +Y (rad; default 0; allowed [-2 pi, 2 pi]).
    pub direction_from_rad: f64,
    /// Log-law roughness length z0 (m; default 0.03, open grassland, a textbook roughness class; allowed (0, 2] m).
    pub roughness_length_m: f64,
    /// Dryden turbulence.
    pub turbulence: TurbulenceParams,
    /// Discrete gusts.
    pub gusts: GustParams,
}

impl Default for WindParams {
    fn default() -> Self {
        Self {
            mean_speed_m_s: 0.0,
            reference_height_m: W20_HEIGHT_M,
            direction_from_rad: 0.0,
            roughness_length_m: 0.03,
            turbulence: TurbulenceParams::default(),
            gusts: GustParams::default(),
        }
    }
}

impl WindParams {
    /// No wind at all: no mean wind, turbulence off, no gusts. Exactly zero everywhere.
    pub fn calm() -> Self {
        Self {
            turbulence: TurbulenceParams {
                enabled: false,
                ..TurbulenceParams::default()
            },
            ..Self::default()
        }
    }

    /// The wind the paper's pilots estimated at the 50 m target altitude in every test (Sec.
    /// IV-B: "a moderate wind and wind gusts were always present, of the order of 3-4 m/s"):
    /// [`PAPER_WIND_AT_50M_M_S`] at 50 m on the log law (2.5 m/s at 6 m), coming from
    /// `direction_from_rad`, with MIL-F-8785C turbulence (sigma_w = 0.1 W20) and the paper's
    /// gusts ([`GustParams::paper`]). One monotonic profile cannot also make the ground-level
    /// figures means (docs/model.md, "Wind", 4). Units: m/s, rad.
    fn paper_aloft(speed_at_50m_m_s: f64, direction_from_rad: f64) -> Self {
        Self {
            mean_speed_m_s: speed_at_50m_m_s,
            reference_height_m: PAPER_REFERENCE_HEIGHT_M,
            direction_from_rad: wrap_pi(direction_from_rad),
            gusts: GustParams::paper(),
            ..Self::default()
        }
    }

    /// The paper's front-wind tests (Sec. IV-B, "front wind of about 4-5 m/s" at the ground):
    /// the paper's wind aloft (3.5 m/s at 50 m, turbulence, gusts) blowing against the
    /// take-off direction, i.e. coming from `takeoff_course_rad`. Units: rad.
    pub fn front(takeoff_course_rad: f64) -> Self {
        Self::paper_aloft(PAPER_WIND_AT_50M_M_S, takeoff_course_rad)
    }

    /// The paper's side-wind tests ("side wind of about 3-4 m/s" at the ground): the paper's
    /// wind aloft coming from the right of the take-off direction (from gamma_to + pi/2).
    /// Units: rad.
    pub fn side(takeoff_course_rad: f64) -> Self {
        Self::paper_aloft(PAPER_WIND_AT_50M_M_S, takeoff_course_rad + FRAC_PI_2)
    }

    /// The paper's wind aloft from 45 degrees right of the take-off course, between the front
    /// and side cases [EST]. Units: rad.
    pub fn gusty(takeoff_course_rad: f64) -> Self {
        Self::paper_aloft(PAPER_WIND_AT_50M_M_S, takeoff_course_rad + FRAC_PI_4)
    }

    /// Stronger than the paper's conditions (the `hard` benchmark suite): the front wind of
    /// the first presets, 4.5 m/s at 6 m read as a mean, i.e. [`FRONT_STRONG_AT_50M_M_S`] at
    /// 50 m, with turbulence and the paper's gusts. Units: rad.
    pub fn front_strong(takeoff_course_rad: f64) -> Self {
        Self::paper_aloft(FRONT_STRONG_AT_50M_M_S, takeoff_course_rad)
    }

    /// The side wind of the first presets, 3.5 m/s at 6 m read as a mean
    /// ([`SIDE_STRONG_AT_50M_M_S`] at 50 m), from the right, with turbulence and gusts.
    /// Units: rad.
    pub fn side_strong(takeoff_course_rad: f64) -> Self {
        Self::paper_aloft(SIDE_STRONG_AT_50M_M_S, takeoff_course_rad + FRAC_PI_2)
    }

    /// [`SIDE_STRONG_AT_50M_M_S`] from the gusty preset's quartering direction [EST].
    /// Units: rad.
    pub fn gusty_strong(takeoff_course_rad: f64) -> Self {
        Self::paper_aloft(SIDE_STRONG_AT_50M_M_S, takeoff_course_rad + FRAC_PI_4)
    }

    /// The preset named `name` (one of [`PRESET_NAMES`] or [`STRONG_PRESET_NAMES`]) for the
    /// given take-off course (rad).
    pub fn preset(name: &str, takeoff_course_rad: f64) -> Result<Self, ParamError> {
        let p = match name {
            "calm" => Self::calm(),
            "front" => Self::front(takeoff_course_rad),
            "side" => Self::side(takeoff_course_rad),
            "gusty" => Self::gusty(takeoff_course_rad),
            "front_strong" => Self::front_strong(takeoff_course_rad),
            "side_strong" => Self::side_strong(takeoff_course_rad),
            "gusty_strong" => Self::gusty_strong(takeoff_course_rad),
            _ => {
                return Err(ParamError::new(
                    "wind.preset",
                    format!("{name:?}"),
                    format!(
                        "one of {}, {}",
                        PRESET_NAMES.join(", "),
                        STRONG_PRESET_NAMES.join(", ")
                    ),
                ));
            }
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks every field; the error names the field by its dotted path, e.g.
    /// `wind.mean_speed_m_s`, with the value and the allowed range.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("wind.mean_speed_m_s", self.mean_speed_m_s, 0.0, 25.0, "m/s")?;
        check_positive("wind.roughness_length_m", self.roughness_length_m, 2.0, "m")?;
        let z0 = self.roughness_length_m;
        // The log law is meaningless near z0 (and negative below it): ask the reference heights
        // to sit at least a factor 2 above it.
        check_range(
            "wind.reference_height_m",
            self.reference_height_m,
            (2.0 * z0).max(1.0),
            300.0,
            "m (at least 1 m and 2 x wind.roughness_length_m)",
        )?;
        check_range(
            "wind.direction_from_rad",
            self.direction_from_rad,
            -TAU,
            TAU,
            "rad",
        )?;

        let t = &self.turbulence;
        check_range(
            "wind.turbulence.intensity_factor",
            t.intensity_factor,
            0.0,
            1.0,
            "",
        )?;
        if let Some(s) = t.sigma_w_override_m_s {
            check_range("wind.turbulence.sigma_w_override_m_s", s, 0.0, 10.0, "m/s")?;
        }
        check_range(
            "wind.turbulence.update_period_s",
            t.update_period_s,
            1e-4,
            0.1,
            "s",
        )?;

        let g = &self.gusts;
        check_range(
            "wind.gusts.rate_per_min",
            g.rate_per_min,
            0.0,
            30.0,
            "1/min",
        )?;
        check_range(
            "wind.gusts.amplitude_min_m_s",
            g.amplitude_min_m_s,
            0.0,
            15.0,
            "m/s",
        )?;
        check_range(
            "wind.gusts.amplitude_max_m_s",
            g.amplitude_max_m_s,
            g.amplitude_min_m_s,
            15.0,
            "m/s (at least wind.gusts.amplitude_min_m_s)",
        )?;
        check_range(
            "wind.gusts.duration_min_s",
            g.duration_min_s,
            0.1,
            20.0,
            "s",
        )?;
        check_range(
            "wind.gusts.duration_max_s",
            g.duration_max_s,
            g.duration_min_s,
            20.0,
            "s (at least wind.gusts.duration_min_s)",
        )?;
        check_range(
            "wind.gusts.reference_height_m",
            g.reference_height_m,
            (2.0 * z0).max(1.0),
            300.0,
            "m (at least 1 m and 2 x wind.roughness_length_m)",
        )?;
        check_range(
            "wind.gusts.min_altitude_m",
            g.min_altitude_m,
            0.0,
            300.0,
            "m",
        )?;
        Ok(())
    }

    /// ln(h / z0) of the log law; zero at or below z0 (and for NaN heights), where the law
    /// has no meaning and the air is taken as still.
    #[inline]
    pub(crate) fn log_height(&self, altitude_m: f64) -> f64 {
        let z0 = self.roughness_length_m;
        if altitude_m > z0 {
            (altitude_m / z0).ln()
        } else {
            0.0
        }
    }

    /// Log-law factor ln(h/z0)/ln(h_ref/z0) (zero at or below z0).
    fn log_factor(&self, altitude_m: f64, reference_height_m: f64) -> f64 {
        self.log_height(altitude_m) / (reference_height_m / self.roughness_length_m).ln()
    }

    /// Mean wind speed at the given altitude (m/s), log law U(h) = U_ref ln(h/z0)/ln(h_ref/z0).
    pub fn mean_speed_at_m_s(&self, altitude_m: f64) -> f64 {
        self.mean_speed_m_s * self.log_factor(altitude_m, self.reference_height_m)
    }

    /// W20, the mean wind at 6 m ([`W20_HEIGHT_M`]) from the shear law (m/s).
    pub fn w20_m_s(&self) -> f64 {
        self.mean_speed_at_m_s(W20_HEIGHT_M)
    }

    /// The vertical turbulence intensity sigma_w (m/s): the override, or k W20
    /// (MIL-F-8785C); zero when turbulence is disabled.
    pub fn sigma_w_m_s(&self) -> f64 {
        let t = &self.turbulence;
        if !t.enabled {
            0.0
        } else {
            t.sigma_w_override_m_s
                .unwrap_or(t.intensity_factor * self.w20_m_s())
        }
    }
}
