//! The aircraft's vertical navigation filter (issue 17): the altitude and the climb rate fused
//! from the GNSS altitude and the accelerometer, as an autopilot's navigation filter gives them,
//! for the landing, where the raw GNSS altitude's scatter (the prototype's 0.5 m against a
//! 0.3 m deck) trips the flare and the rollout above the deck.
//!
//! Structure: the third-order complementary filter of ArduPilot's `AP_InertialNav` (its `TC_Z`
//! altitude channel: the earth-frame vertical acceleration integrated twice, corrected by the
//! altitude error e with the gains k1 = 3/tau, k2 = 3/tau^2, k3 = 1/tau^3, a triple pole at
//! -1/tau, the third state an accelerometer offset), sampled at the sensors' 50 Hz (paper Sec.
//! II-B). With Z, w the altitude and climb rate, b the acceleration correction, dt the period:
//!
//! ```text
//! a_k   = -(R(phi, theta, psi) f_b)_D - g          up, from the specific force f_b rotated
//!                                                  by the measured attitude (ZYX)
//! Z-    = Z + dt w + dt^2/2 (a_(k-1) + b)          prediction over the period
//! w-    = w + dt (a_(k-1) + b)
//! e     = Z_gnss - Z-                              correction by the GNSS altitude
//! Z = Z- + dt k1 e,  w = w- + dt k2 e,  b = b + dt k3 e
//! ```
//!
//! Below the crossover 1/tau the estimate follows the GNSS, above it the accelerometer: the
//! filter is complementary (a constant acceleration offset and a constant climb leave no steady
//! error). The GNSS's vertical speed is not fused (as in `AP_InertialNav`): the filter's climb
//! rate is better than the prototype's 0.1 m/s ([`predicted_error_sd`]).
//!
//! The time constant ([`VerticalFilterParams::for_sensors`]): the tau that minimises the
//! predicted steady scatter of Z for the sensors' white GNSS altitude noise sigma_z and white
//! accelerometer noise sigma_a, from the discrete filter's error covariance (a long tau averages
//! more of the GNSS's noise, a short one integrates less of the accelerometer's): the steady
//! Kalman filter's trade (Brown and Hwang, "Introduction to Random Signals and Applied Kalman
//! Filtering", ch. 8, complementary filters) within this one-parameter family. Left out: the
//! attitude noise's share of a_k (g tan(phi) sigma_phi: zero wings level, as in the final, 0.02
//! m/s^2 at 30 degrees of bank), a time-correlated GNSS error (the sensors' model has none; a
//! real single-point GNSS drifts by metres over minutes, which no fusion with an IMU removes),
//! a barometer (the paper's prototype lists none, Sec. II-B and Fig. 2).

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_range};
use crate::frames::G_M_S2;
use crate::measurements::OnboardMeasurements;
use crate::sensors::SensorParams;

/// The sensors' sample period (s): the prototype's 50 Hz (paper Sec. II-B).
pub const SAMPLE_PERIOD_S: f64 = 0.02;

/// The range [`VerticalFilterParams::for_sensors`] searches for the time constant (s): below
/// 0.2 s the correction's gain dt k1 passes 0.3 and the discrete filter leaves the continuous
/// design; beyond 20 s it no longer follows a GNSS at all.
pub const TIME_CONSTANT_RANGE_S: [f64; 2] = [0.2, 20.0];

/// The filter's design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerticalFilterParams {
    /// Time constant tau of the triple pole (s). [DERIVED: [`Self::for_sensors`]]
    pub time_constant_s: f64,
}

impl VerticalFilterParams {
    /// The filter for the sensors `s`: `None` when the GNSS altitude is exact (ideal sensors,
    /// nothing to filter: the measurement passes unchanged), else the time constant that
    /// minimises the predicted altitude scatter ([`predicted_error_sd`]) over a logarithmic
    /// grid of [`TIME_CONSTANT_RANGE_S`].
    pub fn for_sensors(s: &SensorParams) -> Option<Self> {
        if s.position_noise_m <= 0.0 {
            return None;
        }
        let [lo, hi] = TIME_CONSTANT_RANGE_S;
        let n = 60;
        let tau = (0..=n)
            .map(|i| lo * (hi / lo).powf(f64::from(i) / f64::from(n)))
            .map(|tau| {
                let sd = predicted_error_sd(tau, s.position_noise_m, s.accel_noise_m_s2)[0];
                (tau, sd)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(lo, |(tau, _)| tau);
        Some(Self {
            time_constant_s: tau,
        })
    }

    /// `prefix` is the field's dotted path.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        let [lo, hi] = TIME_CONSTANT_RANGE_S;
        check_range(
            &format!("{prefix}.time_constant_s"),
            self.time_constant_s,
            lo,
            hi,
            "s",
        )
    }

    /// The correction's gains (k1, k2, k3) (1/s, 1/s^2, 1/s^3).
    fn gains(&self) -> [f64; 3] {
        let p = 1.0 / self.time_constant_s;
        [3.0 * p, 3.0 * p * p, p * p * p]
    }
}

/// The filter's state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct VerticalEstimate {
    /// Altitude Z (m).
    pub altitude_m: f64,
    /// Climb rate Z' (m/s).
    pub climb_rate_m_s: f64,
    /// The acceleration correction b (m/s^2).
    pub accel_correction_m_s2: f64,
    /// The vertical acceleration a of the last sample (m/s^2), for the next prediction.
    pub accel_up_m_s2: f64,
}

/// The vertical navigation filter (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalFilter {
    gains: [f64; 3],
    /// `None` before the first sample.
    state: Option<VerticalEstimate>,
}

impl VerticalFilter {
    /// A filter of validated parameters, before its first sample.
    pub fn new(p: &VerticalFilterParams) -> Self {
        Self {
            gains: p.gains(),
            state: None,
        }
    }

    /// The estimate of the last sample.
    pub fn state(&self) -> Option<VerticalEstimate> {
        self.state
    }

    /// Restores [`Self::state`] (`None`: the next sample starts the filter afresh).
    pub fn set_state(&mut self, s: Option<VerticalEstimate>) {
        self.state = s;
    }

    /// One sample of the measurements `m`: the first starts from the GNSS's altitude and
    /// climb rate; the rest predict and correct (module docs).
    pub fn update(&mut self, m: &OnboardMeasurements) -> VerticalEstimate {
        let a = accel_up_m_s2(m);
        let z = m.position_xyz_m[2];
        let next = match self.state {
            None => VerticalEstimate {
                altitude_m: z,
                climb_rate_m_s: m.velocity_xyz_m_s[2],
                accel_correction_m_s2: 0.0,
                accel_up_m_s2: a,
            },
            Some(s) => {
                let dt = SAMPLE_PERIOD_S;
                let acc = s.accel_up_m_s2 + s.accel_correction_m_s2;
                let z_pred = s.altitude_m + dt * s.climb_rate_m_s + 0.5 * dt * dt * acc;
                let w_pred = s.climb_rate_m_s + dt * acc;
                let e = z - z_pred;
                let [k1, k2, k3] = self.gains;
                VerticalEstimate {
                    altitude_m: z_pred + dt * k1 * e,
                    climb_rate_m_s: w_pred + dt * k2 * e,
                    accel_correction_m_s2: s.accel_correction_m_s2 + dt * k3 * e,
                    accel_up_m_s2: a,
                }
            }
        };
        self.state = Some(next);
        next
    }

    /// `m` with its altitude and climb rate replaced by the filter's after one sample of it.
    pub fn filtered(&mut self, m: &OnboardMeasurements) -> OnboardMeasurements {
        let e = self.update(m);
        let mut out = *m;
        out.position_xyz_m[2] = e.altitude_m;
        out.velocity_xyz_m_s[2] = e.climb_rate_m_s;
        out
    }
}

/// The vertical acceleration (up) from the accelerometer's specific force rotated to NED by
/// the measured roll, pitch and yaw (ZYX): a_up = -(R f_b)_D - g (m/s^2); zero at rest.
pub fn accel_up_m_s2(m: &OnboardMeasurements) -> f64 {
    let (sp, cp) = m.roll_rad.sin_cos();
    let (st, ct) = m.pitch_rad.sin_cos();
    let [fx, fy, fz] = m.specific_force_body_m_s2;
    // The third row of R_ned_from_body does not depend on the yaw.
    let f_down = -st * fx + sp * ct * fy + cp * ct * fz;
    -f_down - G_M_S2
}

type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn transpose(a: &M3) -> M3 {
    let mut t = [[0.0; 3]; 3];
    for (i, row) in a.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            t[j][i] = *v;
        }
    }
    t
}

/// The filter's predicted steady error scatter [altitude (m), climb rate (m/s)] for time
/// constant `tau_s` under white GNSS altitude noise `gnss_sd_m` and white accelerometer noise
/// `accel_sd_m_s2` per 50 Hz sample: the steady covariance P of the error recursion
/// x_k = A x_(k-1) + (I - K H) G w + K n, A = (I - K H) F, summed in closed form by doubling
/// (P = sum A^i Q A^i', 2^40 terms).
pub fn predicted_error_sd(tau_s: f64, gnss_sd_m: f64, accel_sd_m_s2: f64) -> [f64; 2] {
    let dt = SAMPLE_PERIOD_S;
    let k = VerticalFilterParams {
        time_constant_s: tau_s,
    }
    .gains()
    .map(|g| g * dt);
    let f: M3 = [[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]];
    // I - K H, H = [1 0 0].
    let mut ikh: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for (row, ki) in ikh.iter_mut().zip(k) {
        row[0] -= ki;
    }
    let a = mul(&ikh, &f);
    let g = [0.5 * dt * dt, dt, 0.0];
    let ig: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| ikh[i][j] * g[j]).sum());
    let mut q = [[0.0; 3]; 3];
    for (i, row) in q.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = accel_sd_m_s2.powi(2) * ig[i] * ig[j] + gnss_sd_m.powi(2) * k[i] * k[j];
        }
    }
    let (mut p, mut m) = (q, a);
    for _ in 0..40 {
        let mpm = mul(&mul(&m, &p), &transpose(&m));
        for (row, add) in p.iter_mut().zip(mpm) {
            for (v, d) in row.iter_mut().zip(add) {
                *v += d;
            }
        }
        m = mul(&m, &m);
    }
    [p[0][0].sqrt(), p[1][1].sqrt()]
}

#[cfg(test)]
mod tests;
