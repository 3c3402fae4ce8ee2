//! [`Wind`]: the wind field the simulation advances: the mean wind (log-law shear), the Dryden
//! turbulence held between filter updates, and the active gusts.
//!
//! Randomness: `Wind` owns no generator; the simulation passes its one `SimRng` in, and the draw
//! order is fixed (see [`Wind::new`] and [`Wind::advance`]), so a seed gives bitwise the same wind.
//!
//! Cost: [`Wind::advance`] is called every physics step. It does three comparisons unless a
//! turbulence update (every `update_period_s`) or a gust event is due; it never allocates.

use rand::Rng;
use rand_distr::StandardNormal;

use super::dryden::{
    DRYDEN_MIN_AIRSPEED_M_S, DrydenScales, TwoStateStep, dryden_scales, stationary_two_state,
    two_state_output,
};
use super::gusts::{Gust, GustSchedule};
use super::params::WindParams;
use crate::error::ParamError;
use crate::frames::Vec3;
use crate::rng::SimRng;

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
    gusts: GustSchedule,
    /// The log law's constants, so that an evaluation takes one logarithm, ln(h / z0): the
    /// mean speed per unit of it, U_ref / ln(h_ref / z0) (m/s), and the gusts' factor per
    /// unit, 1 / ln(h_g / z0).
    mean_speed_per_log_m_s: f64,
    gust_factor_per_log: f64,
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
        let gusts = GustSchedule::new(&params.gusts, u_axis_ne, rng);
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
            gusts,
            mean_speed_per_log_m_s: params.mean_speed_m_s
                / params.log_height(params.reference_height_m),
            gust_factor_per_log: 1.0 / params.log_height(params.gusts.reference_height_m),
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
        self.advance_at(t_s, dt_s, || (altitude_m, airspeed_m_s), rng);
    }

    /// [`Wind::advance`] with the aircraft's altitude and airspeed (m, m/s) from
    /// `altitude_and_airspeed`, called only when a turbulence update is due (one physics step in
    /// ten by default: the airspeed costs a rotation into body axes).
    #[inline]
    pub fn advance_at(
        &mut self,
        t_s: f64,
        dt_s: f64,
        altitude_and_airspeed: impl FnOnce() -> (f64, f64),
        rng: &mut SimRng,
    ) {
        self.since_update_s += dt_s;
        if self.since_update_s >= self.update_threshold_s {
            let (altitude_m, airspeed_m_s) = altitude_and_airspeed();
            self.update_turbulence(altitude_m, airspeed_m_s, rng);
        }
        self.gusts.advance(t_s, dt_s, rng);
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

    /// Total wind velocity in NED at time `t_s` (s) and altitude (m), m/s: mean log-law shear
    /// (zero at or below z0) + turbulence held from the last update + active gusts.
    // Inlined into `Simulation::step`, the hot loop: left to itself the compiler stopped
    // inlining it when the physics step was reorganised (docs/performance.md).
    #[inline(always)]
    pub fn velocity_ned_m_s(&self, t_s: f64, altitude_m: f64) -> Vec3 {
        let log_height = self.params.log_height(altitude_m);
        self.mean_from_log(log_height)
            + self.turb_ned_m_s
            + self.gusts_from_log(t_s, altitude_m, log_height)
    }

    /// Mean wind velocity in NED at the altitude (m), m/s: log law, horizontal, blowing away from
    /// `direction_from_rad`.
    #[inline]
    pub fn mean_velocity_ned_m_s(&self, altitude_m: f64) -> Vec3 {
        self.mean_from_log(self.params.log_height(altitude_m))
    }

    #[inline]
    fn mean_from_log(&self, log_height: f64) -> Vec3 {
        let speed = self.mean_speed_per_log_m_s * log_height;
        if speed == 0.0 {
            return Vec3::zeros();
        }
        Vec3::new(speed * self.u_axis_ne[0], speed * self.u_axis_ne[1], 0.0)
    }

    /// Sum of the active gusts in NED at time `t_s` and altitude (m), m/s: zero below the gusts'
    /// minimum altitude; each scaled by the log-law factor relative to the gust reference height.
    pub fn gust_ned_m_s(&self, t_s: f64, altitude_m: f64) -> Vec3 {
        self.gusts_from_log(t_s, altitude_m, self.params.log_height(altitude_m))
    }

    #[inline]
    fn gusts_from_log(&self, t_s: f64, altitude_m: f64, log_height: f64) -> Vec3 {
        let g = &self.params.gusts;
        if self.gusts.active().is_empty() || altitude_m.is_nan() || altitude_m < g.min_altitude_m {
            return Vec3::zeros();
        }
        let scale = log_height * self.gust_factor_per_log;
        let (n, e) = self.gusts.sum_ne_m_s(t_s);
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
        self.gusts.active()
    }

    /// Gusts that have arrived so far, including dropped ones.
    pub fn gusts_started(&self) -> u64 {
        self.gusts.started()
    }

    /// Gusts dropped because [`MAX_ACTIVE_GUSTS`] were already active.
    pub fn gusts_dropped(&self) -> u64 {
        self.gusts.dropped()
    }

    /// The parameters this wind was built from.
    pub fn params(&self) -> &WindParams {
        &self.params
    }
}
