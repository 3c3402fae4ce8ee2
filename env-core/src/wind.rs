//! Wind: mean wind with log-law shear, Dryden turbulence (MIL-F-8785C, low altitude) and
//! discrete "1-cosine" gusts arriving as a Poisson process.
//!
//! Derivations, sources and the preset table are in `docs/model.md` ("Wind"); section numbers below
//! ("MP 4.2") refer to `model-parameters.md`.
//!
//! Frames and signs:
//! - Velocities are returned in NED (north, east, down). Heights are altitudes above the ground
//!   station, Z = -D, in metres.
//! - The wind direction `direction_from_rad` is where the wind comes FROM, measured in the paper's
//!   (X, Y) = (N, E) plane like the course (eq. 20): 0 = from +X, pi/2 = from +Y. The mean wind
//!   velocity therefore points along -(cos chi, sin chi, 0).
//! - Turbulence axes: u along the mean wind's horizontal velocity (+X if there is no mean wind),
//!   v horizontal, 90 degrees clockwise from u seen from above (to u's right), w along +D; (u, v, w)
//!   is right-handed like NED.
//!
//! Randomness: `Wind` owns no generator; the simulation passes its one `SimRng` in, and the draw
//! order is fixed (see [`Wind::new`] and [`Wind::advance`]), so a seed gives bitwise the same wind.
//!
//! Cost: [`Wind::advance`] is called every physics step (about 1 ms). It does three comparisons
//! unless a turbulence update (every `update_period_s`) or a gust event is due; it never
//! allocates.

use crate::error::{ParamError, check_positive, check_range};
use crate::frames::{Vec3, wrap_pi};
use crate::rng::SimRng;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};

/// One foot (m), for MIL-F-8785C's formulas, which are written in feet.
const FT_M: f64 = 0.3048;
/// Height of W20, the "wind at 20 ft" of MIL-F-8785C's intensity rule (m). 20 ft = 6.096 m,
/// rounded to the 6 m used throughout the project (MP 4.1, 7.4) so that with the default
/// reference height W20 is exactly the configured mean speed.
pub const W20_HEIGHT_M: f64 = 6.0;
/// Lowest height at which the Dryden low-altitude formulas are used (10 ft, MP 4.2); below it the
/// scales are held at their 10 ft values (L_w = h would go to zero on the ground).
pub const DRYDEN_MIN_HEIGHT_M: f64 = 10.0 * FT_M;
/// Upper end of the low-altitude model's validity (1000 ft); above it the scales are held.
pub const DRYDEN_MAX_HEIGHT_M: f64 = 1000.0 * FT_M;
/// Airspeed floor of the turbulence filters (m/s, MP 4.2 and 7.4): the frozen-field hypothesis
/// (distance flown = V t) breaks down at the low speeds of the slide phase and at standstill, where
/// the filters would otherwise freeze.
pub const DRYDEN_MIN_AIRSPEED_M_S: f64 = 5.0;
/// Most gusts that can be active at once. With the allowed rates and durations the mean number of
/// overlapping gusts is at most 10, so reaching 32 is a ~1e-8 event per arrival; a gust arriving
/// then is dropped (and counted, [`Wind::gusts_dropped`]) rather than allocating.
pub const MAX_ACTIVE_GUSTS: usize = 32;
/// Names accepted by [`WindParams::preset`], in table order (docs/model.md, "Wind").
pub const PRESET_NAMES: [&str; 4] = ["calm", "front", "side", "gusty"];

/// Dryden turbulence (MIL-F-8785C low altitude, MP 4.2).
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
    /// Log-law roughness length z0 (m; default 0.03, open grassland, MP 4.1; allowed (0, 2] m).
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

    /// The paper's front-wind tests (Sec. IV-B, "front wind of about 4-5 m/s"): 4.5 m/s at 6 m
    /// blowing against the take-off direction, i.e. coming from `takeoff_course_rad`, with
    /// MIL-F-8785C turbulence. Units: rad.
    pub fn front(takeoff_course_rad: f64) -> Self {
        Self {
            mean_speed_m_s: 4.5,
            direction_from_rad: wrap_pi(takeoff_course_rad),
            ..Self::default()
        }
    }

    /// The paper's side-wind tests ("side wind of about 3-4 m/s"): 3.5 m/s at 6 m coming from the
    /// right of the take-off direction (from gamma_to + pi/2), with MIL-F-8785C turbulence.
    /// Units: rad.
    pub fn side(takeoff_course_rad: f64) -> Self {
        Self {
            mean_speed_m_s: 3.5,
            direction_from_rad: wrap_pi(takeoff_course_rad + FRAC_PI_2),
            ..Self::default()
        }
    }

    /// The conditions the paper reports at the 50 m target altitude ("a moderate wind and wind
    /// gusts ... of the order of 3-4 m/s", estimated by pilots): 2.5 m/s at 6 m (3.5 m/s at 50 m
    /// with z0 = 0.03 m) from 45 degrees right of the take-off course, between the paper's front
    /// and side cases [EST]; MIL-F-8785C turbulence; gusts of 3-4 m/s at 50 m, 2 per minute,
    /// 2-4 s long, random directions [EST]. Units: rad.
    pub fn gusty(takeoff_course_rad: f64) -> Self {
        Self {
            mean_speed_m_s: 2.5,
            direction_from_rad: wrap_pi(takeoff_course_rad + FRAC_PI_4),
            gusts: GustParams {
                rate_per_min: 2.0,
                ..GustParams::default()
            },
            ..Self::default()
        }
    }

    /// The preset named `name` (one of [`PRESET_NAMES`]) for the given take-off course (rad).
    pub fn preset(name: &str, takeoff_course_rad: f64) -> Result<Self, ParamError> {
        let p = match name {
            "calm" => Self::calm(),
            "front" => Self::front(takeoff_course_rad),
            "side" => Self::side(takeoff_course_rad),
            "gusty" => Self::gusty(takeoff_course_rad),
            _ => {
                return Err(ParamError::new(
                    "wind.preset",
                    format!("{name:?}"),
                    format!("one of {}", PRESET_NAMES.join(", ")),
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

    /// Log-law factor ln(h/z0)/ln(h_ref/z0) (MP 4.1); zero at or below z0 (and for NaN heights),
    /// where the law has no meaning and the air is taken as still.
    fn log_factor(&self, altitude_m: f64, reference_height_m: f64) -> f64 {
        let z0 = self.roughness_length_m;
        if altitude_m > z0 {
            (altitude_m / z0).ln() / (reference_height_m / z0).ln()
        } else {
            0.0
        }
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

/// Dryden intensities and scale lengths at one height (MIL-F-8785C low altitude, MP 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrydenScales {
    /// Longitudinal intensity sigma_u (m/s).
    pub sigma_u_m_s: f64,
    /// Lateral intensity sigma_v = sigma_u (m/s).
    pub sigma_v_m_s: f64,
    /// Vertical intensity sigma_w (m/s).
    pub sigma_w_m_s: f64,
    /// Longitudinal scale length L_u (m).
    pub length_u_m: f64,
    /// Lateral scale length L_v = L_u (m; MIL-F-8785C form, not MIL-HDBK-1797's 2 L_v = L_u).
    pub length_v_m: f64,
    /// Vertical scale length L_w = h (m).
    pub length_w_m: f64,
}

/// Dryden scales at `altitude_m` for vertical intensity `sigma_w_m_s` (MIL-F-8785C low altitude,
/// MP 4.2): with h in ft and d = 0.177 + 0.000823 h, L_w = h, L_u = L_v = h / d^1.2,
/// sigma_u = sigma_v = sigma_w / d^0.4. The height is clamped to [10, 1000] ft, the formulas'
/// range. Since L/h depends on h only through d, the lengths are computed in metres directly.
pub fn dryden_scales(sigma_w_m_s: f64, altitude_m: f64) -> DrydenScales {
    // max/min rather than clamp: a NaN altitude then falls to the floor instead of poisoning the
    // filter state for the rest of the run.
    #[allow(clippy::manual_clamp)]
    let h_m = altitude_m.max(DRYDEN_MIN_HEIGHT_M).min(DRYDEN_MAX_HEIGHT_M);
    let d = 0.177 + 0.000823 * (h_m / FT_M);
    let ln_d = d.ln();
    let length_uv_m = h_m * (-1.2 * ln_d).exp();
    let sigma_uv_m_s = sigma_w_m_s * (-0.4 * ln_d).exp();
    DrydenScales {
        sigma_u_m_s: sigma_uv_m_s,
        sigma_v_m_s: sigma_uv_m_s,
        sigma_w_m_s,
        length_u_m: length_uv_m,
        length_v_m: length_uv_m,
        length_w_m: h_m,
    }
}

/// Exact one-step coefficients of the two-state Dryden transverse filter over r = ds/L
/// (MP 4.2): x <- Phi x + C n, Phi = e^-r [[1, 0], [r, 1]], C C^T = Q = P - Phi P Phi^T,
/// P = [[1, 1/2], [1/2, 1/2]].
#[derive(Debug, Clone, Copy, PartialEq)]
struct TwoStateStep {
    /// e^-r.
    a: f64,
    /// r e^-r.
    ar: f64,
    /// Cholesky factor of Q: [[c11, 0], [c21, c22]].
    c11: f64,
    c21: f64,
    c22: f64,
}

impl TwoStateStep {
    fn new(r: f64) -> Self {
        let a = (-r).exp();
        // 1 - e^-2r through exp_m1: for the r ~ 1e-3 of a 10 ms update, 1 - a*a would lose three
        // digits to cancellation.
        let e = -(-2.0 * r).exp_m1();
        // Phi P Phi^T = a^2 [[1, r + 1/2], [r + 1/2, r^2 + r + 1/2]], written with a^2 = 1 - e.
        let q11 = e;
        let q12 = e * (r + 0.5) - r;
        let q22 = e * (r * r + r + 0.5) - r * (r + 1.0);
        let c11 = q11.sqrt();
        let c21 = if c11 > 0.0 { q12 / c11 } else { 0.0 };
        // The conditional variance is ~r^3/6, at round-off level for tiny r; clamping its
        // round-off to zero removes an O(1e-16) variance per step, which is negligible.
        let c22 = (q22 - c21 * c21).max(0.0).sqrt();
        Self {
            a,
            ar: a * r,
            c11,
            c21,
            c22,
        }
    }

    #[inline]
    fn apply(&self, x: &mut [f64; 2], n1: f64, n2: f64) {
        let x1 = self.a * x[0] + self.c11 * n1;
        let x2 = self.ar * x[0] + self.a * x[1] + self.c21 * n1 + self.c22 * n2;
        *x = [x1, x2];
    }
}

/// Output of the two-state transverse filter for unit intensity: (sqrt3 x1 + (1 - sqrt3) x2)/sqrt2
/// (MP 4.2), which has unit variance under P.
#[inline]
fn two_state_output(x: &[f64; 2]) -> f64 {
    const SQRT3: f64 = 1.732_050_807_568_877_2;
    (SQRT3 * x[0] + (1.0 - SQRT3) * x[1]) * std::f64::consts::FRAC_1_SQRT_2
}

/// One discrete gust, active over [start_t_s, start_t_s + duration_s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gust {
    /// Arrival time (s).
    pub start_t_s: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Peak speed at the gust reference height (m/s).
    pub amplitude_m_s: f64,
    /// Unit horizontal direction the gust blows toward, (north, east).
    pub direction_ne: [f64; 2],
}

impl Gust {
    const NONE: Gust = Gust {
        start_t_s: 0.0,
        duration_s: 1.0,
        amplitude_m_s: 0.0,
        direction_ne: [0.0, 0.0],
    };

    /// Gust speed at the reference height at time `t_s` (m/s): the "1-cosine" shape
    /// (A/2)(1 - cos(2 pi (t - t0)/T)) inside the gust, zero outside.
    pub fn speed_at_m_s(&self, t_s: f64) -> f64 {
        let tau = (t_s - self.start_t_s) / self.duration_s;
        if (0.0..=1.0).contains(&tau) {
            0.5 * self.amplitude_m_s * (1.0 - (TAU * tau).cos())
        } else {
            0.0
        }
    }

    fn end_t_s(&self) -> f64 {
        self.start_t_s + self.duration_s
    }
}

/// The wind's state: turbulence filters, held turbulence and the gust schedule.
#[derive(Debug, Clone)]
pub struct Wind {
    params: WindParams,
    /// Unit horizontal (north, east) direction of u: along the mean wind velocity, or +X.
    u_axis_ne: [f64; 2],
    /// sigma_w (m/s); zero with turbulence off.
    sigma_w_m_s: f64,
    /// A turbulence update is due once this much time has accumulated (s): the update period
    /// shortened by 1e-9 relative, so that physics steps whose f64 sum falls a hair short of the
    /// period (100 x 0.1 ms = 0.009999999999999995) still make one period instead of slipping
    /// one step late every time, which would slow the turbulence down (by 1 % in that example).
    update_threshold_s: f64,
    /// Time since the last update (s).
    since_update_s: f64,
    /// Normalised filter states: u (first order), v and w (two states each).
    x_u: f64,
    x_v: [f64; 2],
    x_w: [f64; 2],
    /// Turbulence held since the last update, in (u, v, w) axes and in NED (m/s).
    turb_uvw_m_s: Vec3,
    turb_ned_m_s: Vec3,
    turbulence_updates: u64,
    /// Gust arrival rate (1/s); zero disables.
    gust_rate_per_s: f64,
    next_gust_t_s: f64,
    /// Earliest end of an active gust (s), infinity if none: lets `advance` skip the clean-up.
    next_gust_end_t_s: f64,
    gusts: [Gust; MAX_ACTIVE_GUSTS],
    active_gusts: usize,
    gusts_started: u64,
    gusts_dropped: u64,
}

impl Wind {
    /// Validates `params`, draws the turbulence filter states from their stationary
    /// distribution (so that the statistics are stationary from t = 0) and draws the first gust
    /// arrival after t = 0. Time is taken to start at t = 0.
    ///
    /// Draw order: if turbulence is on, five standard normals (u; v1, v2; w1, w2); then, if
    /// gusts are on, one uniform for the first inter-arrival time.
    pub fn new(params: &WindParams, rng: &mut SimRng) -> Result<Wind, ParamError> {
        params.validate()?;
        let u_axis_ne = if params.mean_speed_m_s > 0.0 {
            let (s, c) = params.direction_from_rad.sin_cos();
            [-c, -s]
        } else {
            [1.0, 0.0]
        };
        let enabled = params.turbulence.enabled;
        let (mut x_u, mut x_v, mut x_w) = (0.0, [0.0; 2], [0.0; 2]);
        if enabled {
            x_u = rng.sample(StandardNormal);
            x_v = stationary_two_state(rng);
            x_w = stationary_two_state(rng);
        }
        let gust_rate_per_s = params.gusts.rate_per_min / 60.0;
        let next_gust_t_s = exponential(rng, gust_rate_per_s);
        let period = params.turbulence.update_period_s;
        Ok(Wind {
            params: params.clone(),
            u_axis_ne,
            sigma_w_m_s: params.sigma_w_m_s(),
            update_threshold_s: if enabled {
                period * (1.0 - 1e-9)
            } else {
                f64::INFINITY
            },
            // Due at once: the first `advance` turns the stationary states into a held output at
            // the actual height. Advancing a stationary state by the extra period keeps it
            // stationary, so this costs nothing statistically.
            since_update_s: period,
            x_u,
            x_v,
            x_w,
            turb_uvw_m_s: Vec3::zeros(),
            turb_ned_m_s: Vec3::zeros(),
            turbulence_updates: 0,
            gust_rate_per_s,
            next_gust_t_s,
            next_gust_end_t_s: f64::INFINITY,
            gusts: [Gust::NONE; MAX_ACTIVE_GUSTS],
            active_gusts: 0,
            gusts_started: 0,
            gusts_dropped: 0,
        })
    }

    /// Advances the wind over the physics step [t_s, t_s + dt_s] at the aircraft's altitude (m)
    /// and airspeed (m/s). Turbulence updates once `update_period_s` has accumulated, by the exact
    /// discretisation over the distance ds = V x (time since the last update), V floored at
    /// 5 m/s; gusts arriving in the step are started at their exact arrival times.
    ///
    /// Draw order per turbulence update: five standard normals (u; v1, v2; w1, w2). Per gust
    /// arrival: amplitude, duration, direction (if uniform), next inter-arrival time, each one
    /// uniform.
    #[inline]
    pub fn advance(
        &mut self,
        t_s: f64,
        dt_s: f64,
        altitude_m: f64,
        airspeed_m_s: f64,
        rng: &mut SimRng,
    ) {
        self.since_update_s += dt_s;
        if self.since_update_s >= self.update_threshold_s {
            self.update_turbulence(altitude_m, airspeed_m_s, rng);
        }
        if t_s >= self.next_gust_end_t_s {
            self.expire_gusts(t_s);
        }
        if self.next_gust_t_s < t_s + dt_s {
            self.start_gusts(t_s + dt_s, rng);
        }
    }

    #[cold]
    fn update_turbulence(&mut self, altitude_m: f64, airspeed_m_s: f64, rng: &mut SimRng) {
        // max() also maps a NaN airspeed to the floor.
        let ds_m = airspeed_m_s.max(DRYDEN_MIN_AIRSPEED_M_S) * self.since_update_s;
        self.since_update_s = 0.0;
        self.turbulence_updates += 1;
        let s = dryden_scales(self.sigma_w_m_s, altitude_m);

        // u: first-order Gauss-Markov, exact: rho = e^(-ds/L), innovation sqrt(1 - rho^2).
        let r_u = ds_m / s.length_u_m;
        let n_u: f64 = rng.sample(StandardNormal);
        self.x_u = (-r_u).exp() * self.x_u + (-(-2.0 * r_u).exp_m1()).sqrt() * n_u;
        // v, w: two-state exact form.
        let (n1, n2): (f64, f64) = (rng.sample(StandardNormal), rng.sample(StandardNormal));
        TwoStateStep::new(ds_m / s.length_v_m).apply(&mut self.x_v, n1, n2);
        let (n1, n2): (f64, f64) = (rng.sample(StandardNormal), rng.sample(StandardNormal));
        TwoStateStep::new(ds_m / s.length_w_m).apply(&mut self.x_w, n1, n2);

        let u = s.sigma_u_m_s * self.x_u;
        let v = s.sigma_v_m_s * two_state_output(&self.x_v);
        let w = s.sigma_w_m_s * two_state_output(&self.x_w);
        let [cn, ce] = self.u_axis_ne;
        self.turb_uvw_m_s = Vec3::new(u, v, w);
        // v is u turned 90 degrees clockwise seen from above: (-ce, cn).
        self.turb_ned_m_s = Vec3::new(u * cn - v * ce, u * ce + v * cn, w);
    }

    #[cold]
    fn expire_gusts(&mut self, t_s: f64) {
        let mut i = 0;
        let mut next_end = f64::INFINITY;
        while i < self.active_gusts {
            let end = self.gusts[i].end_t_s();
            if end <= t_s {
                self.active_gusts -= 1;
                self.gusts[i] = self.gusts[self.active_gusts];
            } else {
                next_end = next_end.min(end);
                i += 1;
            }
        }
        self.next_gust_end_t_s = next_end;
    }

    #[cold]
    fn start_gusts(&mut self, before_t_s: f64, rng: &mut SimRng) {
        let g = &self.params.gusts;
        while self.next_gust_t_s < before_t_s {
            let amplitude_m_s = uniform(rng, g.amplitude_min_m_s, g.amplitude_max_m_s);
            let duration_s = uniform(rng, g.duration_min_s, g.duration_max_s);
            let direction_ne = match g.direction {
                GustDirection::Uniform => {
                    let (s, c) = uniform(rng, 0.0, TAU).sin_cos();
                    [c, s]
                }
                GustDirection::AlongMeanWind => self.u_axis_ne,
            };
            let gust = Gust {
                start_t_s: self.next_gust_t_s,
                duration_s,
                amplitude_m_s,
                direction_ne,
            };
            self.gusts_started += 1;
            if self.active_gusts < MAX_ACTIVE_GUSTS {
                self.gusts[self.active_gusts] = gust;
                self.active_gusts += 1;
                self.next_gust_end_t_s = self.next_gust_end_t_s.min(gust.end_t_s());
            } else {
                self.gusts_dropped += 1;
            }
            self.next_gust_t_s += exponential(rng, self.gust_rate_per_s);
        }
    }

    /// Total wind velocity in NED at time `t_s` (s) and altitude (m), m/s: mean log-law shear
    /// (zero at or below z0) + turbulence held from the last update + active gusts.
    #[inline]
    pub fn velocity_ned_m_s(&self, t_s: f64, altitude_m: f64) -> Vec3 {
        self.mean_velocity_ned_m_s(altitude_m)
            + self.turb_ned_m_s
            + self.gust_ned_m_s(t_s, altitude_m)
    }

    /// Mean wind velocity in NED at the altitude (m), m/s: log law, horizontal, blowing away from
    /// `direction_from_rad`.
    #[inline]
    pub fn mean_velocity_ned_m_s(&self, altitude_m: f64) -> Vec3 {
        let speed = self.params.mean_speed_at_m_s(altitude_m);
        if speed == 0.0 {
            return Vec3::zeros();
        }
        Vec3::new(speed * self.u_axis_ne[0], speed * self.u_axis_ne[1], 0.0)
    }

    /// Sum of the active gusts in NED at time `t_s` and altitude (m), m/s: zero below the gusts'
    /// minimum altitude; each scaled by the log-law factor relative to the gust reference height.
    pub fn gust_ned_m_s(&self, t_s: f64, altitude_m: f64) -> Vec3 {
        let g = &self.params.gusts;
        if self.active_gusts == 0 || altitude_m.is_nan() || altitude_m < g.min_altitude_m {
            return Vec3::zeros();
        }
        let scale = self.params.log_factor(altitude_m, g.reference_height_m);
        let (mut n, mut e) = (0.0, 0.0);
        for gust in &self.gusts[..self.active_gusts] {
            let s = gust.speed_at_m_s(t_s);
            n += s * gust.direction_ne[0];
            e += s * gust.direction_ne[1];
        }
        Vec3::new(scale * n, scale * e, 0.0)
    }

    /// The turbulence held since the last update, in NED (m/s).
    pub fn turbulence_ned_m_s(&self) -> Vec3 {
        self.turb_ned_m_s
    }

    /// The turbulence held since the last update in (u, v, w) axes (m/s).
    pub fn turbulence_uvw_m_s(&self) -> Vec3 {
        self.turb_uvw_m_s
    }

    /// Dryden intensities and scale lengths at the altitude (m), for this wind's sigma_w (the
    /// intensities are zero with turbulence off).
    pub fn turbulence_scales(&self, altitude_m: f64) -> DrydenScales {
        dryden_scales(self.sigma_w_m_s, altitude_m)
    }

    /// Number of turbulence updates so far.
    pub fn turbulence_updates(&self) -> u64 {
        self.turbulence_updates
    }

    /// The currently stored gusts (those that have not yet been cleaned up after their end).
    pub fn active_gusts(&self) -> &[Gust] {
        &self.gusts[..self.active_gusts]
    }

    /// Gusts that have arrived so far, including dropped ones.
    pub fn gusts_started(&self) -> u64 {
        self.gusts_started
    }

    /// Gusts dropped because [`MAX_ACTIVE_GUSTS`] were already active.
    pub fn gusts_dropped(&self) -> u64 {
        self.gusts_dropped
    }

    /// The parameters this wind was built from.
    pub fn params(&self) -> &WindParams {
        &self.params
    }
}

/// Two-state filter state drawn from its stationary covariance P = [[1, 1/2], [1/2, 1/2]],
/// whose Cholesky factor is [[1, 0], [1/2, 1/2]].
fn stationary_two_state(rng: &mut SimRng) -> [f64; 2] {
    let n1: f64 = rng.sample(StandardNormal);
    let n2: f64 = rng.sample(StandardNormal);
    [n1, 0.5 * (n1 + n2)]
}

/// Uniform in [lo, hi] (one draw).
fn uniform(rng: &mut SimRng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// Exponential waiting time (s) at `rate_per_s` (one draw); infinity (no draw) at rate 0.
fn exponential(rng: &mut SimRng, rate_per_s: f64) -> f64 {
    if rate_per_s > 0.0 {
        // random() is in [0, 1), so 1 - u is in (0, 1] and the log is finite.
        -(1.0 - rng.random::<f64>()).ln() / rate_per_s
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // a failed unwrap is a failed test
mod tests {
    use super::*;
    use crate::rng::sim_rng;

    fn wind(p: &WindParams, seed: u64) -> (Wind, SimRng) {
        let mut rng = sim_rng(seed);
        let w = Wind::new(p, &mut rng).unwrap();
        (w, rng)
    }

    fn assert_vec_close(a: &Vec3, b: &Vec3, tol: f64) {
        assert!((a - b).norm() <= tol, "{a} vs {b}");
    }

    // ---- Mean wind -------------------------------------------------------------------------

    #[test]
    fn mean_shear_follows_log_law_and_reproduces_the_reference() {
        let p = WindParams {
            mean_speed_m_s: 5.0,
            reference_height_m: 10.0,
            direction_from_rad: 0.3,
            roughness_length_m: 0.1,
            ..WindParams::calm()
        };
        let (w, _) = wind(&p, 1);
        // Wind from 0.3 rad blows toward 0.3 + pi.
        let toward = Vec3::new(-(0.3f64.cos()), -(0.3f64.sin()), 0.0);
        for &h in &[0.2, 1.0, 2.0, 6.0, 10.0, 50.0, 150.0] {
            let expected = 5.0 * (h / 0.1f64).ln() / (10.0f64 / 0.1).ln();
            assert_vec_close(&w.mean_velocity_ned_m_s(h), &(expected * toward), 1e-12);
        }
        assert!((w.mean_velocity_ned_m_s(10.0).norm() - 5.0).abs() < 1e-12);
        for &h in &[0.1, 0.05, 0.0, -3.0, f64::NAN] {
            assert_eq!(w.mean_velocity_ned_m_s(h), Vec3::zeros(), "h = {h}");
        }
        // The total equals the mean with turbulence and gusts off.
        assert_eq!(w.velocity_ned_m_s(3.0, 40.0), w.mean_velocity_ned_m_s(40.0));
    }

    #[test]
    fn shear_ratios_match_the_hand_table() {
        // MP 4.1, "log, z0 = 0.03" row, U(z)/U(6 m) to two decimals.
        let p = WindParams {
            mean_speed_m_s: 1.0,
            ..WindParams::calm()
        };
        for &(h, ratio) in &[(2.0, 0.79), (10.0, 1.10), (50.0, 1.40), (150.0, 1.61)] {
            let r = p.mean_speed_at_m_s(h);
            assert!((r - ratio).abs() < 0.006, "h = {h}: {r} vs {ratio}");
        }
    }

    // ---- Dryden scales ---------------------------------------------------------------------

    #[test]
    fn dryden_scales_match_hand_values() {
        // MP 4.2: at 50 m, L_u = 202 m and sigma_u/sigma_w = 1.59; at the 10 ft floor 23 m and
        // 1.96; L_w = h.
        let s = dryden_scales(1.0, 50.0);
        assert!((s.length_u_m - 202.0).abs() < 1.0, "{s:?}");
        assert_eq!(s.length_v_m, s.length_u_m);
        assert_eq!(s.length_w_m, 50.0);
        assert!((s.sigma_u_m_s - 1.593).abs() < 0.002, "{s:?}");
        assert_eq!(s.sigma_v_m_s, s.sigma_u_m_s);
        assert_eq!(s.sigma_w_m_s, 1.0);
        for &h in &[3.048, 1.0, 0.0, -5.0, f64::NAN] {
            let s = dryden_scales(1.0, h);
            assert!((s.length_u_m - 23.05).abs() < 0.05, "h = {h}: {s:?}");
            assert!((s.sigma_u_m_s - 1.963).abs() < 0.002, "h = {h}: {s:?}");
            assert_eq!(s.length_w_m, DRYDEN_MIN_HEIGHT_M);
        }
        // Held above 1000 ft.
        assert_eq!(dryden_scales(1.0, 500.0), dryden_scales(1.0, 304.8));
        // Feet vs metres: computing in feet and converting back must agree.
        let h_ft = 100.0 / FT_M;
        let lu_ft = h_ft / (0.177 + 0.000823 * h_ft).powf(1.2);
        assert!((dryden_scales(1.0, 100.0).length_u_m - lu_ft * FT_M).abs() < 1e-9);
    }

    #[test]
    fn intensity_rule_uses_w20_from_the_shear_law_and_the_override() {
        let p = WindParams {
            mean_speed_m_s: 8.0,
            ..WindParams::default()
        };
        assert!((p.sigma_w_m_s() - 0.8).abs() < 1e-12);
        // Reference at 50 m: W20 is the log-law speed at 6 m.
        let p = WindParams {
            mean_speed_m_s: 8.0,
            reference_height_m: 50.0,
            ..WindParams::default()
        };
        let w20 = 8.0 * (6.0f64 / 0.03).ln() / (50.0f64 / 0.03).ln();
        assert!((p.w20_m_s() - w20).abs() < 1e-12);
        assert!((p.sigma_w_m_s() - 0.1 * w20).abs() < 1e-12);
        // Override without mean wind.
        let mut p = WindParams::default();
        p.turbulence.sigma_w_override_m_s = Some(0.7);
        let (w, _) = wind(&p, 3);
        assert_eq!(w.turbulence_scales(50.0).sigma_w_m_s, 0.7);
        p.turbulence.enabled = false;
        assert_eq!(p.sigma_w_m_s(), 0.0);
    }

    #[test]
    fn two_state_step_preserves_the_stationary_covariance() {
        // Phi P Phi^T + C C^T = P for every r: the step is exact and Q's factor is right.
        let p = [[1.0, 0.5], [0.5, 0.5]];
        for &r in &[1e-7, 1e-4, 2.6e-3, 0.043, 0.5, 3.0, 40.0] {
            let s = TwoStateStep::new(r);
            let phi = [[s.a, 0.0], [s.ar, s.a]];
            let c = [[s.c11, 0.0], [s.c21, s.c22]];
            for i in 0..2 {
                for j in 0..2 {
                    let mut v = 0.0;
                    for k in 0..2 {
                        for l in 0..2 {
                            v += phi[i][k] * p[k][l] * phi[j][l];
                        }
                        v += c[i][k] * c[j][k];
                    }
                    assert!((v - p[i][j]).abs() < 1e-12, "r = {r}, ({i},{j}): {v}");
                }
            }
        }
        // Output has unit variance under P.
        let (a, b) = (3f64.sqrt() / 2f64.sqrt(), (1.0 - 3f64.sqrt()) / 2f64.sqrt());
        assert!((a * a + b * b * 0.5 + 2.0 * a * b * 0.5 - 1.0).abs() < 1e-12);
    }

    // ---- Dryden statistics -----------------------------------------------------------------

    const H_M: f64 = 50.0;
    const V_M_S: f64 = 13.0;
    /// Sample spacing of the recorded series (s): 1.3 m of flight, L/155 for u and v.
    const SAMPLE_S: f64 = 0.1;

    struct Series {
        u: Vec<f64>,
        v: Vec<f64>,
        w: Vec<f64>,
    }

    fn record(period_s: f64, seed: u64, hours: f64) -> Series {
        let mut p = WindParams {
            mean_speed_m_s: 8.0,
            ..WindParams::default()
        };
        p.turbulence.update_period_s = period_s;
        let (mut w, mut rng) = wind(&p, seed);
        let every = (SAMPLE_S / period_s).round() as usize;
        let n = (hours * 3600.0 / SAMPLE_S) as usize;
        let mut s = Series {
            u: Vec::with_capacity(n),
            v: Vec::with_capacity(n),
            w: Vec::with_capacity(n),
        };
        let mut t = 0.0;
        for k in 0..n * every {
            // One update per call: the scheduling is tested separately.
            w.advance(t, period_s, H_M, V_M_S, &mut rng);
            t += period_s;
            if k % every == 0 {
                let x = w.turbulence_uvw_m_s();
                s.u.push(x.x);
                s.v.push(x.y);
                s.w.push(x.z);
            }
        }
        s
    }

    /// Pooled variance (known zero mean) and normalised autocorrelation at `lag` samples.
    fn variance(series: &[&Vec<f64>]) -> f64 {
        let (sum, n) = series.iter().fold((0.0, 0usize), |(s, n), x| {
            (s + x.iter().map(|v| v * v).sum::<f64>(), n + x.len())
        });
        sum / n as f64
    }

    fn acf(series: &[&Vec<f64>], lag: usize, var: f64) -> f64 {
        let (sum, n) = series.iter().fold((0.0, 0usize), |(s, n), x| {
            let c: f64 = x.iter().zip(&x[lag..]).map(|(a, b)| a * b).sum();
            (s + c, n + x.len() - lag)
        });
        sum / n as f64 / var
    }

    /// Length L solving (1 - xi/2L) e^(-xi/L) = rho (Dryden transverse autocorrelation), by
    /// bisection on [xi/2.9, 100 xi] where it increases with L.
    fn dryden_transverse_length(xi: f64, rho: f64) -> f64 {
        let f = |l: f64| (1.0 - xi / (2.0 * l)) * (-xi / l).exp() - rho;
        let (mut lo, mut hi) = (xi / 2.9, 100.0 * xi);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    fn check_dryden_statistics(period_s: f64) {
        // Six seeds x 4 h = 24 h, 1120 km of flight: about 5500 L_u. Expected scatter of the
        // estimates (Bartlett): ~1 % on sigma, ~2.5 % on L_u and L_v, less for w; a factor 2
        // error is far outside.
        let runs: Vec<Series> = [11, 12, 13, 14, 15, 16]
            .iter()
            .map(|&seed| record(period_s, seed, 4.0))
            .collect();
        let spec = dryden_scales(0.8, H_M);
        let ds = V_M_S * SAMPLE_S;
        let comps: [(&str, Vec<&Vec<f64>>, f64, f64); 3] = [
            (
                "u",
                runs.iter().map(|r| &r.u).collect(),
                spec.sigma_u_m_s,
                spec.length_u_m,
            ),
            (
                "v",
                runs.iter().map(|r| &r.v).collect(),
                spec.sigma_v_m_s,
                spec.length_v_m,
            ),
            (
                "w",
                runs.iter().map(|r| &r.w).collect(),
                spec.sigma_w_m_s,
                spec.length_w_m,
            ),
        ];
        for (name, series, sigma, length) in &comps {
            let var = variance(series);
            let sigma_hat = var.sqrt();
            let length_hat = if *name == "u" {
                // Exponential autocorrelation: it falls to 1/e at lag L.
                let target = (-1.0f64).exp();
                let mut prev = 1.0;
                let mut crossing = f64::NAN;
                for lag in 1..2000 {
                    let r = acf(series, lag, var);
                    if r < target {
                        crossing = (lag - 1) as f64 + (prev - target) / (prev - r);
                        break;
                    }
                    prev = r;
                }
                crossing * ds
            } else {
                // Dryden transverse autocorrelation (1 - xi/2L) e^(-xi/L): at xi = L it is
                // 0.5/e; invert the measured value at lag L for an equivalent length.
                let lag = (length / ds).round() as usize;
                let rho = acf(series, lag, var);
                dryden_transverse_length(lag as f64 * ds, rho)
            };
            eprintln!(
                "period {period_s} s, {name}: sigma {sigma_hat:.4} (spec {sigma:.4}), \
                 L {length_hat:.1} m (spec {length:.1} m)"
            );
            assert!(
                (sigma_hat / sigma - 1.0).abs() < 0.1,
                "{name}: sigma {sigma_hat} vs {sigma}"
            );
            assert!(
                (length_hat / length - 1.0).abs() < 0.1,
                "{name}: L {length_hat} vs {length}"
            );
        }
        // Shape check for the transverse components: at lag L/4 the Dryden value is
        // (7/8) e^(-1/4) = 0.681, a first-order filter's would be e^(-1/4) = 0.779.
        for (name, series, _, length) in &comps[1..] {
            let var = variance(series);
            let lag = (length / 4.0 / ds).round() as usize;
            let xi = lag as f64 * ds;
            let dryden = (1.0 - xi / (2.0 * length)) * (-xi / length).exp();
            let rho = acf(series, lag, var);
            assert!(
                (rho - dryden).abs() < 0.03,
                "{name}: rho(L/4) {rho} vs {dryden}"
            );
        }
    }

    #[test]
    fn dryden_statistics_match_the_spec_at_10_ms_updates() {
        check_dryden_statistics(0.01);
    }

    #[test]
    fn dryden_statistics_match_the_spec_at_50_ms_updates() {
        check_dryden_statistics(0.05);
    }

    #[test]
    fn turbulence_is_stationary_from_t0() {
        // The first held value over many seeds already has the stationary variance.
        let p = WindParams {
            mean_speed_m_s: 10.0,
            ..WindParams::default()
        };
        let n = 4000;
        let mut sum2 = Vec3::zeros();
        for seed in 0..n {
            let (mut w, mut rng) = wind(&p, seed);
            w.advance(0.0, 0.001, 20.0, 13.0, &mut rng);
            sum2 += w
                .turbulence_uvw_m_s()
                .component_mul(&w.turbulence_uvw_m_s());
        }
        let s = w_scales(&p, 20.0);
        let expected = Vec3::new(s.sigma_u_m_s, s.sigma_v_m_s, s.sigma_w_m_s);
        for i in 0..3 {
            let sd = (sum2[i] / n as f64).sqrt();
            assert!(
                (sd / expected[i] - 1.0).abs() < 0.08,
                "axis {i}: {sd} vs {}",
                expected[i]
            );
        }
    }

    fn w_scales(p: &WindParams, h: f64) -> DrydenScales {
        dryden_scales(p.sigma_w_m_s(), h)
    }

    /// Steps `a` with physics steps of `dt_s` and `b` with one call per 10 ms update period
    /// (same draws, same distances): the held turbulence must agree and change exactly once per
    /// period. a's updates end at dt, dt + 10 ms, ... (the first call updates at once).
    fn check_update_schedule(dt_s: f64, steps_per_update: usize) {
        let p = WindParams {
            mean_speed_m_s: 6.0,
            ..WindParams::default()
        };
        let (mut a, mut rng_a) = wind(&p, 5);
        let (mut b, mut rng_b) = wind(&p, 5);
        let mut t = 0.0;
        let mut held = Vec3::zeros();
        let n = steps_per_update;
        for k in 0..1000 * n {
            a.advance(t, dt_s, 30.0, 12.0, &mut rng_a);
            t += dt_s;
            if k % n == 0 {
                if k == 0 {
                    b.advance(0.0, dt_s, 30.0, 12.0, &mut rng_b);
                } else {
                    b.advance((k + 1 - n) as f64 * dt_s, 0.01, 30.0, 12.0, &mut rng_b);
                }
                assert_vec_close(&a.turbulence_ned_m_s(), &b.turbulence_ned_m_s(), 1e-9);
                assert_ne!(a.turbulence_ned_m_s(), held, "k = {k}: no update");
                held = a.turbulence_ned_m_s();
            } else {
                assert_eq!(a.turbulence_ned_m_s(), held, "k = {k}: early update");
            }
        }
        assert_eq!(a.turbulence_updates(), 1000);
        assert_eq!(b.turbulence_updates(), 1000);
    }

    #[test]
    fn updates_happen_once_per_period_with_1ms_steps() {
        check_update_schedule(0.001, 10);
    }

    #[test]
    fn updates_happen_once_per_period_when_steps_sum_short_of_it() {
        // 100 x 0.1 ms sums to 0.009999999999999995 in f64: without the tolerance in the
        // threshold the update would slip to the 101st step, 1 % slow turbulence.
        check_update_schedule(0.0001, 100);
    }

    #[test]
    fn turbulence_axes_follow_the_mean_wind() {
        let p = WindParams {
            mean_speed_m_s: 6.0,
            direction_from_rad: FRAC_PI_2, // from +Y (east): u points west.
            ..WindParams::default()
        };
        let (mut w, mut rng) = wind(&p, 9);
        for k in 0..100 {
            w.advance(k as f64 * 0.01, 0.01, 30.0, 12.0, &mut rng);
            let uvw = w.turbulence_uvw_m_s();
            // u = (0, -1, 0), v = u turned clockwise = (1, 0, 0) (north), w = down.
            assert_vec_close(
                &w.turbulence_ned_m_s(),
                &Vec3::new(uvw.y, -uvw.x, uvw.z),
                1e-12,
            );
        }
    }

    // ---- Presets and validation ------------------------------------------------------------

    #[test]
    fn front_wind_blows_against_the_takeoff_course() {
        let (w, _) = wind(&WindParams::front(0.0), 1);
        assert_vec_close(
            &w.mean_velocity_ned_m_s(6.0),
            &Vec3::new(-4.5, 0.0, 0.0),
            1e-12,
        );
        for &g in &[0.7, -2.0, 3.0] {
            let (w, _) = wind(&WindParams::front(g), 1);
            let course = Vec3::new(g.cos(), g.sin(), 0.0);
            assert!((w.mean_velocity_ned_m_s(6.0).dot(&course) + 4.5).abs() < 1e-12);
        }
    }

    #[test]
    fn side_wind_comes_from_the_right() {
        let (w, _) = wind(&WindParams::side(0.0), 1);
        // Flying north, the right is east: the wind comes from the east and blows west.
        assert_vec_close(
            &w.mean_velocity_ned_m_s(6.0),
            &Vec3::new(0.0, -3.5, 0.0),
            1e-12,
        );
        for &g in &[0.7, -2.0, 3.0] {
            let (w, _) = wind(&WindParams::side(g), 1);
            let right = Vec3::new(-g.sin(), g.cos(), 0.0);
            let v = w.mean_velocity_ned_m_s(6.0);
            assert!((v.dot(&right) + 3.5).abs() < 1e-12, "{v}");
        }
    }

    #[test]
    fn gusty_preset_has_the_papers_50m_conditions() {
        let p = WindParams::gusty(0.0);
        let at50 = p.mean_speed_at_m_s(50.0);
        assert!((3.0..=4.0).contains(&at50), "{at50}");
        assert!(p.sigma_w_m_s() > 0.0);
        assert_eq!(p.gusts.rate_per_min, 2.0);
        assert_eq!(
            (p.gusts.amplitude_min_m_s, p.gusts.amplitude_max_m_s),
            (3.0, 4.0)
        );
        assert_eq!(p.gusts.reference_height_m, 50.0);
    }

    #[test]
    fn calm_is_exactly_zero_everywhere() {
        let (mut w, mut rng) = wind(&WindParams::calm(), 4);
        let mut t = 0.0;
        for k in 0..5000 {
            let h = k as f64 * 0.03 - 5.0;
            w.advance(t, 0.001, h, 13.0, &mut rng);
            t += 0.001;
            assert_eq!(w.velocity_ned_m_s(t, h), Vec3::zeros());
        }
        assert_eq!(w.turbulence_updates(), 0);
    }

    #[test]
    fn preset_names_round_trip() {
        for name in PRESET_NAMES {
            let g = 0.4;
            let p = WindParams::preset(name, g).unwrap();
            let direct = match name {
                "calm" => WindParams::calm(),
                "front" => WindParams::front(g),
                "side" => WindParams::side(g),
                "gusty" => WindParams::gusty(g),
                _ => unreachable!(),
            };
            assert_eq!(p, direct, "{name}");
            p.validate().unwrap();
            // serde round trip too. serde_json's default float parser may be 1 ulp off (exact
            // round trips need its `float_roundtrip` feature), so the angle is compared apart.
            let json = serde_json::to_string(&p).unwrap();
            let mut back = serde_json::from_str::<WindParams>(&json).unwrap();
            assert!((back.direction_from_rad - p.direction_from_rad).abs() < 1e-15);
            back.direction_from_rad = p.direction_from_rad;
            assert_eq!(back, p);
        }
        let e = WindParams::preset("stormy", 0.0).unwrap_err();
        assert_eq!(e.field, "wind.preset");
        let msg = e.to_string();
        assert!(
            msg.contains("stormy") && msg.contains("calm, front, side, gusty"),
            "{msg}"
        );
    }

    #[test]
    fn bad_parameters_are_rejected_with_the_field_named() {
        type Break = fn(&mut WindParams);
        let cases: Vec<(&str, Break)> = vec![
            ("wind.mean_speed_m_s", |p| p.mean_speed_m_s = -1.0),
            ("wind.mean_speed_m_s", |p| p.mean_speed_m_s = 30.0),
            ("wind.roughness_length_m", |p| p.roughness_length_m = 0.0),
            ("wind.reference_height_m", |p| p.reference_height_m = 0.5),
            ("wind.reference_height_m", |p| {
                p.roughness_length_m = 1.5;
                p.reference_height_m = 2.0;
            }),
            ("wind.direction_from_rad", |p| {
                p.direction_from_rad = f64::NAN
            }),
            ("wind.turbulence.intensity_factor", |p| {
                p.turbulence.intensity_factor = -0.1
            }),
            ("wind.turbulence.sigma_w_override_m_s", |p| {
                p.turbulence.sigma_w_override_m_s = Some(-1.0)
            }),
            ("wind.turbulence.update_period_s", |p| {
                p.turbulence.update_period_s = 0.0
            }),
            ("wind.gusts.rate_per_min", |p| p.gusts.rate_per_min = -2.0),
            ("wind.gusts.amplitude_max_m_s", |p| {
                p.gusts.amplitude_max_m_s = 2.0
            }),
            ("wind.gusts.duration_min_s", |p| {
                p.gusts.duration_min_s = 0.0
            }),
            ("wind.gusts.duration_max_s", |p| {
                p.gusts.duration_max_s = 1.0
            }),
            ("wind.gusts.reference_height_m", |p| {
                p.gusts.reference_height_m = 0.0
            }),
            ("wind.gusts.min_altitude_m", |p| {
                p.gusts.min_altitude_m = f64::INFINITY
            }),
        ];
        for (field, modify) in cases {
            let mut p = WindParams::default();
            modify(&mut p);
            let e = p.validate().unwrap_err();
            assert_eq!(e.field, field);
            let mut rng = sim_rng(0);
            assert_eq!(Wind::new(&p, &mut rng).unwrap_err(), e);
            assert!(e.to_string().contains(field), "{e}");
        }
        WindParams::default().validate().unwrap();
        // Unknown fields in a config are a typo, not something to ignore.
        assert!(serde_json::from_str::<WindParams>(r#"{"mean_speed": 3.0}"#).is_err());
        // Partial configs take the defaults.
        let p: WindParams = serde_json::from_str(r#"{"mean_speed_m_s": 3.0}"#).unwrap();
        assert_eq!(p.roughness_length_m, 0.03);
    }

    // ---- Gusts -----------------------------------------------------------------------------

    fn gust_only(rate_per_min: f64) -> WindParams {
        WindParams {
            gusts: GustParams {
                rate_per_min,
                ..GustParams::default()
            },
            ..WindParams::calm()
        }
    }

    /// Runs until the first gust has started and returns it.
    fn first_gust(w: &mut Wind, rng: &mut SimRng) -> Gust {
        let mut t = 0.0;
        while w.active_gusts().is_empty() {
            w.advance(t, 0.01, 50.0, 13.0, rng);
            t += 0.01;
        }
        w.active_gusts()[0]
    }

    #[test]
    fn gust_peak_equals_its_amplitude_at_the_reference_height() {
        let (mut w, mut rng) = wind(&gust_only(2.0), 21);
        let g = first_gust(&mut w, &mut rng);
        assert!((3.0..=4.0).contains(&g.amplitude_m_s) && (2.0..=4.0).contains(&g.duration_s));
        let dir = Vec3::new(g.direction_ne[0], g.direction_ne[1], 0.0);
        assert!((dir.norm() - 1.0).abs() < 1e-12);
        let at = |frac: f64, h: f64| w.velocity_ned_m_s(g.start_t_s + frac * g.duration_s, h);
        // 1-cosine: 0, A/2, A, A/2, 0 at 0, 1/4, 1/2, 3/4, 1 of the duration; along its direction.
        let a = g.amplitude_m_s;
        for &(frac, value) in &[
            (0.0, 0.0),
            (0.25, 0.5 * a),
            (0.5, a),
            (0.75, 0.5 * a),
            (1.0, 0.0),
        ] {
            assert_vec_close(&at(frac, 50.0), &(value * dir), 1e-9);
        }
        assert_eq!(at(-0.01, 50.0), Vec3::zeros());
        assert_eq!(at(1.01, 50.0), Vec3::zeros());
        // Log-law scaling: at 10 m the peak is A ln(10/z0)/ln(50/z0).
        let scale = (10.0f64 / 0.03).ln() / (50.0f64 / 0.03).ln();
        assert!((at(0.5, 10.0).norm() - a * scale).abs() < 1e-9);
        assert_eq!(at(0.5, 0.02), Vec3::zeros());
    }

    #[test]
    fn gusts_arrive_at_the_configured_rate_with_drawn_values_in_range() {
        // 2 per minute for 30 h: 3600 expected, Poisson scatter 1.7 %.
        let (mut w, mut rng) = wind(&gust_only(2.0), 33);
        let dt = 0.05;
        let mut seen = 0u64;
        let mut dir_sum = Vec3::zeros();
        let steps = (30.0 * 3600.0 / dt) as usize;
        for k in 0..steps {
            w.advance(k as f64 * dt, dt, 50.0, 13.0, &mut rng);
            let started = w.gusts_started();
            let new = (started - seen) as usize;
            let active = w.active_gusts();
            for g in &active[active.len() - new..] {
                assert!((3.0..=4.0).contains(&g.amplitude_m_s), "{g:?}");
                assert!((2.0..=4.0).contains(&g.duration_s), "{g:?}");
                dir_sum += Vec3::new(g.direction_ne[0], g.direction_ne[1], 0.0);
            }
            seen = started;
        }
        let expected = 2.0 * 30.0 * 60.0;
        let n = w.gusts_started() as f64;
        eprintln!("gusts: {n} in 30 h, expected {expected}");
        assert!((n / expected - 1.0).abs() < 0.06, "{n} vs {expected}");
        assert_eq!(w.gusts_dropped(), 0);
        // Uniform directions: the mean direction vector is ~ 1/sqrt(n) = 0.017 long.
        assert!(dir_sum.norm() / n < 0.06, "{}", dir_sum.norm() / n);
    }

    #[test]
    fn no_gusts_below_the_minimum_altitude() {
        let mut p = gust_only(20.0);
        p.gusts.min_altitude_m = 20.0;
        p.gusts.direction = GustDirection::AlongMeanWind;
        let (mut w, mut rng) = wind(&p, 8);
        let mut t = 0.0;
        let mut felt_above = 0.0f64;
        for _ in 0..60_000 {
            w.advance(t, 0.01, 50.0, 13.0, &mut rng);
            t += 0.01;
            assert_eq!(w.velocity_ned_m_s(t, 19.99), Vec3::zeros());
            assert_eq!(w.velocity_ned_m_s(t, 5.0), Vec3::zeros());
            let above = w.velocity_ned_m_s(t, 20.0);
            // Along the mean wind with no mean wind: +X.
            assert_eq!(above.y, 0.0);
            felt_above = felt_above.max(above.x);
        }
        assert!(felt_above > 1.0, "{felt_above}");
    }

    #[test]
    fn disabled_gusts_draw_nothing_and_never_arrive() {
        let (mut w, mut rng) = wind(&WindParams::calm(), 2);
        let mut fresh = sim_rng(2);
        for k in 0..1000 {
            w.advance(k as f64, 1.0, 50.0, 13.0, &mut rng);
        }
        assert_eq!(w.gusts_started(), 0);
        assert_eq!(rng.random::<u64>(), fresh.random::<u64>());
    }

    // ---- Determinism -----------------------------------------------------------------------

    fn trace(seed: u64) -> Vec<u64> {
        let (mut w, mut rng) = wind(&WindParams::gusty(0.3), seed);
        let mut out = Vec::new();
        let mut t = 0.0;
        for k in 0..60_000 {
            // A climb with varying airspeed, so every code path is hit.
            let h = 0.5 + k as f64 * 0.001;
            let v = 3.0 + (k as f64 * 1e-3).sin().abs() * 12.0;
            w.advance(t, 0.001, h, v, &mut rng);
            t += 0.001;
            if k % 7 == 0 {
                let x = w.velocity_ned_m_s(t, h);
                out.extend([x.x.to_bits(), x.y.to_bits(), x.z.to_bits()]);
            }
        }
        assert!(w.gusts_started() > 0);
        out
    }

    #[test]
    fn same_seed_gives_bitwise_equal_wind_and_different_seeds_differ() {
        let a = trace(42);
        assert_eq!(a, trace(42));
        let b = trace(43);
        assert_ne!(a, b);
        let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
        assert!(same < a.len() / 100, "{same} of {} equal", a.len());
    }
}
