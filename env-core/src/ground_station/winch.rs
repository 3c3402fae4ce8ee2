//! The winch: drum, inertia and the speed-controlled, torque-limited motor.
//!
//! ```text
//! J omega' = tau_m + T r_w - b omega         (positive omega pays out)
//! L_out'   = r_w omega,   L_min <= L_out <= L_max
//! tau_m    = sat(K_p (omega_ref - omega)),   K_p = J omega_bw
//! ```
//!
//! The inner loop is the paper's "standard proportional controller" on the motor current
//! (Sec. II-C); with torque proportional to current it is a proportional speed loop on the
//! torque. Its gain places the closed-loop pole of the unsaturated loop at `-omega_bw`
//! (`K_p / J = omega_bw`, neglecting the small b). The reference is clamped to the rated speed;
//! the torque is clamped to the drive's current limit (peak, or continuous after the I²t
//! foldback, see [`super::motor`]) and the drive never drives the motor beyond the rated speed.

use serde::{Deserialize, Serialize};

use super::motor::{MotorParams, MotorThermal, speed_limited_torque};
use crate::error::{ParamError, check_positive, check_range};

/// Parameters of the winch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WinchParams {
    /// Drum radius r_w (m). Default 0.10 [EST, docs/model.md "Sources of the parameters": 20.8 m/s at rated
    /// speed, 130 N continuous line force].
    pub drum_radius_m: f64,
    /// Total inertia J at the motor shaft, drum plus rotor, direct drive (kg m^2). Default 0.01
    /// [EST: rotor and aluminium drum, docs/model.md "Sources of the parameters"].
    pub inertia_kg_m2: f64,
    /// Viscous friction b at the shaft (N m s/rad). Default 0.001 [EST: 0.2 N m at rated speed].
    pub viscous_friction_n_m_s_rad: f64,
    /// The winch motor. Default 13 / 26 N m, 208 rad/s [PAPER Table I].
    pub motor: MotorParams,
    /// Bandwidth omega_bw of the inner proportional speed loop (rad/s): K_p = J omega_bw.
    /// Default 150 [EST: 100-200 rad/s, typical current-loop-limited servo speed loop].
    pub speed_loop_bandwidth_rad_s: f64,
    /// Minimum tether unwound from the drum L_min (m): the line cannot be reeled in past the
    /// drum attachment. Default 2.0 [EST: the internal path].
    pub min_tether_out_m: f64,
    /// Maximum tether unwound from the drum L_max (m): the whole tether. Default 150
    /// [PAPER Table I].
    pub max_tether_out_m: f64,
}

impl Default for WinchParams {
    fn default() -> Self {
        Self {
            drum_radius_m: 0.10,
            inertia_kg_m2: 0.01,
            viscous_friction_n_m_s_rad: 0.001,
            motor: MotorParams::default(),
            speed_loop_bandwidth_rad_s: 150.0,
            min_tether_out_m: 2.0,
            max_tether_out_m: 150.0,
        }
    }
}

impl WinchParams {
    /// Checks every field; `prefix` is the dotted path of this struct.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check_positive(
            &format!("{prefix}.drum_radius_m"),
            self.drum_radius_m,
            2.0,
            "m",
        )?;
        check_positive(
            &format!("{prefix}.inertia_kg_m2"),
            self.inertia_kg_m2,
            100.0,
            "kg m^2",
        )?;
        check_range(
            &format!("{prefix}.viscous_friction_n_m_s_rad"),
            self.viscous_friction_n_m_s_rad,
            0.0,
            10.0,
            "N m s/rad",
        )?;
        self.motor.validate(&format!("{prefix}.motor"))?;
        check_positive(
            &format!("{prefix}.speed_loop_bandwidth_rad_s"),
            self.speed_loop_bandwidth_rad_s,
            1.0e4,
            "rad/s",
        )?;
        check_range(
            &format!("{prefix}.min_tether_out_m"),
            self.min_tether_out_m,
            0.0,
            100.0,
            "m",
        )?;
        check_range(
            &format!("{prefix}.max_tether_out_m"),
            self.max_tether_out_m,
            self.min_tether_out_m + 1.0,
            10_000.0,
            "m",
        )
    }

    /// Reel speeds the winch can command at the line (m/s): +- rated speed x r_w [DERIVED].
    pub fn reel_speed_range_m_s(&self) -> [f64; 2] {
        let v = self.motor.rated_speed_rad_s * self.drum_radius_m;
        [-v, v]
    }

    /// Proportional gain K_p = J omega_bw of the speed loop (N m s/rad) [DERIVED].
    pub fn speed_gain_n_m_s_rad(&self) -> f64 {
        self.inertia_kg_m2 * self.speed_loop_bandwidth_rad_s
    }
}

/// State of the winch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Winch {
    pub(crate) speed_rad_s: f64,
    pub(crate) tether_out_m: f64,
    /// Motor torque applied over the last step (N m).
    pub(crate) torque_n_m: f64,
    pub(crate) thermal: MotorThermal,
}

impl Winch {
    pub(crate) fn at_rest(tether_out_m: f64) -> Self {
        Self {
            speed_rad_s: 0.0,
            tether_out_m,
            torque_n_m: 0.0,
            thermal: MotorThermal::default(),
        }
    }

    /// One semi-implicit Euler step: torque and speed from the current state, then L_out with
    /// the new speed.
    pub(crate) fn step(
        &mut self,
        p: &WinchParams,
        speed_ref_rad_s: f64,
        tension_n: f64,
        dt_s: f64,
    ) {
        let w_max = p.motor.rated_speed_rad_s;
        let w_ref = speed_ref_rad_s.clamp(-w_max, w_max);
        let limit = self.thermal.torque_limit_n_m(&p.motor);
        let w = self.speed_rad_s;
        let other = tension_n * p.drum_radius_m - p.viscous_friction_n_m_s_rad * w;
        let command = (p.speed_gain_n_m_s_rad() * (w_ref - w)).clamp(-limit, limit);
        let torque = speed_limited_torque(command, limit, w, w_max, p.inertia_kg_m2, other, dt_s);
        let mut w_new = w + dt_s * (torque + other) / p.inertia_kg_m2;
        let mut l_new = self.tether_out_m + dt_s * p.drum_radius_m * w_new;
        // The ends of the line are hard stops: the drum stops dead there.
        if l_new <= p.min_tether_out_m {
            l_new = p.min_tether_out_m;
            w_new = w_new.max(0.0);
        } else if l_new >= p.max_tether_out_m {
            l_new = p.max_tether_out_m;
            w_new = w_new.min(0.0);
        }
        self.thermal.update(&p.motor, torque, dt_s);
        self.torque_n_m = torque;
        self.speed_rad_s = w_new;
        self.tether_out_m = l_new;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_loop_settles_with_the_proportional_offset() {
        // Unsaturated P loop: steady state K_p (w_ref - w) + T r_w - b w = 0, so
        // w = (K_p w_ref + T r_w) / (K_p + b).
        let p = WinchParams::default();
        let mut w = Winch::at_rest(50.0);
        for _ in 0..1000 {
            w.step(&p, 50.0, 3.0, 1e-3);
        }
        let kp = p.speed_gain_n_m_s_rad();
        let expected = (kp * 50.0 + 3.0 * 0.1) / (kp + 0.001);
        assert!((w.speed_rad_s - expected).abs() < 1e-6, "{}", w.speed_rad_s);
    }

    #[test]
    fn speed_loop_time_constant_is_one_over_the_bandwidth() {
        let p = WinchParams::default();
        let mut w = Winch::at_rest(50.0);
        // A 1 rad/s step stays far from saturation; after 1/omega_bw it is at 1 - 1/e.
        let steps = (1.0 / 150.0 / 1e-4f64).round() as usize;
        for _ in 0..steps {
            w.step(&p, 1.0, 0.0, 1e-4);
        }
        assert!(
            (w.speed_rad_s - (1.0 - (-1.0f64).exp())).abs() < 0.01,
            "{}",
            w.speed_rad_s
        );
    }

    #[test]
    fn torque_and_speed_limits_hold_under_an_extreme_reference() {
        let p = WinchParams::default();
        let mut w = Winch::at_rest(10.0);
        let mut max_speed: f64 = 0.0;
        let mut max_torque: f64 = 0.0;
        // 1e4 rad/s asked, with the tensioner's maximum 9.6 N pulling out as well.
        for _ in 0..3000 {
            w.step(&p, 1.0e4, 9.6, 1e-3);
            max_speed = max_speed.max(w.speed_rad_s);
            max_torque = max_torque.max(w.torque_n_m.abs());
        }
        assert!(max_speed <= 208.0, "{max_speed}");
        assert!(
            w.speed_rad_s > 207.9,
            "reaches the rated speed: {}",
            w.speed_rad_s
        );
        assert_eq!(max_torque, 26.0, "accelerates at the peak torque");
        // The same in reel-in.
        let mut w = Winch::at_rest(140.0);
        for _ in 0..3000 {
            w.step(&p, -1.0e4, 0.0, 1e-3);
            assert!(w.speed_rad_s >= -208.0 && w.torque_n_m.abs() <= 26.0);
        }
        // Short of -208 by the P-loop offset against the viscous friction: b 208 / K_p.
        assert!(
            (w.speed_rad_s + 208.0 - 0.001 * 208.0 / 1.5).abs() < 1e-3,
            "{}",
            w.speed_rad_s
        );
    }

    #[test]
    fn torque_folds_back_to_continuous_after_long_saturation() {
        let p = WinchParams::default();
        // The whole line is out and 300 N (30 N m) pull on it; the reel-in reference keeps the
        // motor saturated against the drum's end stop: 26 N m until the I²t foldback, then 13.
        let mut w = Winch::at_rest(150.0);
        let mut folded_at = None;
        for i in 0..20_000 {
            // The limit of a step is the one in force at its start.
            let folded_before = w.thermal.folded_back();
            w.step(&p, -100.0, 300.0, 1e-3);
            assert!(w.torque_n_m.abs() <= 26.0);
            assert_eq!(w.tether_out_m, 150.0);
            if w.thermal.folded_back() && folded_at.is_none() {
                folded_at = Some(i);
            }
            if folded_before {
                assert!(w.torque_n_m.abs() <= 13.0, "{}", w.torque_n_m);
            } else {
                assert_eq!(w.torque_n_m, -26.0);
            }
        }
        // 26 N m from cold: RMS > 13 after 5 ln(4/3) = 1.438 s.
        let i = folded_at.expect("the foldback engages");
        assert!((1430..1445).contains(&i), "{i}");
        assert_eq!(w.torque_n_m, -13.0);
    }

    #[test]
    fn the_drive_brakes_a_pulling_tether_at_the_rated_speed() {
        // 200 N (20 N m) pull with the reference at the rated speed: the drive brakes so that
        // the drum does not exceed 208 rad/s, within its peak torque (before the foldback;
        // beyond the available torque the tether overspeeds the drum, which is physical).
        let p = WinchParams::default();
        let mut w = Winch::at_rest(10.0);
        for _ in 0..1000 {
            w.step(&p, 1.0e4, 200.0, 1e-3);
            assert!(w.speed_rad_s <= 208.0, "{}", w.speed_rad_s);
            assert!(w.torque_n_m.abs() <= 26.0);
        }
        assert!(w.speed_rad_s > 207.99);
        assert!(
            (w.torque_n_m + 20.0 - 0.001 * 208.0).abs() < 1e-6,
            "{}",
            w.torque_n_m
        );
    }

    #[test]
    fn the_line_cannot_be_reeled_in_past_the_floor() {
        let p = WinchParams::default();
        let mut w = Winch::at_rest(2.5);
        for _ in 0..2000 {
            w.step(&p, -208.0, 0.0, 1e-3);
            assert!(w.tether_out_m >= 2.0);
        }
        assert_eq!(w.tether_out_m, 2.0);
        assert_eq!(w.speed_rad_s, 0.0);
    }
}
