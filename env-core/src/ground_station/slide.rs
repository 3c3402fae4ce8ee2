//! The slide launcher: a carriage on horizontal rails, driven through a pulley by a servomotor
//! that follows a take-off speed profile; the aircraft rides on it until it lifts off.
//!
//! ```text
//! (m_s + J_d / r_s^2 + m_load) s'' = tau / r_s + F_load - mu (m_s + m_load) g sgn(s') - c s'
//! tau = sat(r_s m_nom (a_ref + (v_ref - s') / tau_v)),   m_nom = m_s + J_d / r_s^2
//! ```
//!
//! The drive's speed loop is tuned on the empty slide (m_nom): with the acceleration
//! feed-forward the closed loop tracks v_ref with a first-order lag tau_v, and what the drive does
//! not know (the aircraft's mass and forces, friction) shows up as a small speed error. The torque
//! is clamped to the motor's limit (peak, or continuous after the I²t foldback) and the drive does
//! not push beyond the rated speed (r_s omega_rated = 10.4 m/s with the defaults).
//!
//! Launch profile (paper Sec. II-A and IV: less than 2 m of rails to take off, an initial peak of
//! about 40 m/s^2, about 3.5 m to reach about 9 m/s and brake),
//! with tau = t - t_launch:
//!
//! ```text
//! accelerate, 0 <= tau < T_a:   a_ref = a_pk sin(pi tau / T_a),  T_a = pi v / (2 a_pk)
//!                               v_ref = a_pk T_a / pi (1 - cos(pi tau / T_a))
//!                               distance d_a = pi v^2 / (4 a_pk)      (1.59 m)
//! brake, 0 <= tau - T_a < T_b:  a_ref = -b_pk sin(pi (tau - T_a) / T_b),  T_b = pi v / (2 b_pk)
//!                               distance d_b = pi v^2 / (4 b_pk)      (1.41 m)
//! hold:                         v_ref = k_hold (s_hold - s), a_ref = 0
//! ```
//!
//! The half-sine pulses start and end at zero acceleration, so the reference acceleration is
//! continuous; the take-off speed is reached at the end of the acceleration pulse, where the
//! braking begins (and with it the winch latch). Before the launch the slide holds its start
//! position with the same hold law; after the profile it holds where it stopped.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use super::motor::{MotorParams, MotorThermal, speed_limited_torque};
use crate::error::{ParamError, check_positive, check_range};
use crate::frames::G_M_S2;

/// Parameters of the slide and its launch profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SlideParams {
    /// Slide (carriage) mass m_s (kg). Default 9 [PAPER Table I].
    pub mass_kg: f64,
    /// Rail length: the travel available from the start position s = 0 (m). Default 4.5
    /// [PAPER Table I]; the slide's own length is not known and taken as included.
    pub rail_length_m: f64,
    /// Radius r_s of the drive pulley (m). Default 0.05 [EST, docs/model.md "Sources of the
    /// parameters": 10.4 m/s at rated speed, 520 N at peak torque].
    pub pulley_radius_m: f64,
    /// Rotating inertia of the drive at the motor shaft, rotor plus pulley and belt (kg m^2);
    /// it adds J_d / r_s^2 to the moving mass. Default 0.002, i.e. 0.8 kg [EST:
    /// 0.5-1 kg reflected, docs/model.md "Sources of the parameters"].
    pub drive_inertia_kg_m2: f64,
    /// The slide motor. Default 13 / 26 N m, 208 rad/s [PAPER Table I].
    pub motor: MotorParams,
    /// Time constant tau_v of the drive's closed speed loop (s). Default 0.0075 [EST: a
    /// typical servo drive, 5-10 ms].
    pub speed_loop_time_constant_s: f64,
    /// Coulomb friction coefficient mu of the rails on the normal load (-). Default 0.03 [EST:
    /// 0.02-0.05].
    pub friction_coefficient: f64,
    /// Viscous rail friction c (N s/m). Default 0.5 [EST: "small", 4.5 N at 9 m/s].
    pub viscous_friction_n_s_m: f64,
    /// Take-off speed v of the profile (m/s). Default 9 [PAPER Sec. II-A].
    pub target_speed_m_s: f64,
    /// Peak acceleration a_pk of the profile (m/s^2). Default 40 [PAPER Sec. IV: initial peak of
    /// about 40 m/s^2].
    pub peak_accel_m_s2: f64,
    /// Peak braking deceleration b_pk of the profile, positive (m/s^2). Default 45 [DERIVED:
    /// 9 m/s to rest over the last 0.8-1.0 m of rails takes 40-51 m/s^2].
    pub braking_decel_m_s2: f64,
    /// Gain k_hold of the position hold before and after the profile (1/s). Default 10 [EST:
    /// a 0.1 s position loop, slow against the 7.5 ms speed loop].
    pub hold_gain_1_s: f64,
}

impl Default for SlideParams {
    fn default() -> Self {
        Self {
            mass_kg: 9.0,
            rail_length_m: 4.5,
            pulley_radius_m: 0.05,
            drive_inertia_kg_m2: 0.002,
            motor: MotorParams::default(),
            speed_loop_time_constant_s: 0.0075,
            friction_coefficient: 0.03,
            viscous_friction_n_s_m: 0.5,
            target_speed_m_s: 9.0,
            peak_accel_m_s2: 40.0,
            braking_decel_m_s2: 45.0,
            hold_gain_1_s: 10.0,
        }
    }
}

impl SlideParams {
    /// Checks every field and that the planned profile fits the motor and the rails; `prefix`
    /// is the dotted path of this struct.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check_positive(&format!("{prefix}.mass_kg"), self.mass_kg, 1000.0, "kg")?;
        check_positive(
            &format!("{prefix}.rail_length_m"),
            self.rail_length_m,
            100.0,
            "m",
        )?;
        check_positive(
            &format!("{prefix}.pulley_radius_m"),
            self.pulley_radius_m,
            1.0,
            "m",
        )?;
        check_range(
            &format!("{prefix}.drive_inertia_kg_m2"),
            self.drive_inertia_kg_m2,
            0.0,
            10.0,
            "kg m^2",
        )?;
        self.motor.validate(&format!("{prefix}.motor"))?;
        check_positive(
            &format!("{prefix}.speed_loop_time_constant_s"),
            self.speed_loop_time_constant_s,
            1.0,
            "s",
        )?;
        check_range(
            &format!("{prefix}.friction_coefficient"),
            self.friction_coefficient,
            0.0,
            1.0,
            "",
        )?;
        check_range(
            &format!("{prefix}.viscous_friction_n_s_m"),
            self.viscous_friction_n_s_m,
            0.0,
            1000.0,
            "N s/m",
        )?;
        let v_max = self.max_speed_m_s();
        check_positive(
            &format!("{prefix}.target_speed_m_s"),
            self.target_speed_m_s,
            v_max,
            "m/s (the rated speed at the pulley, r_s omega_rated)",
        )
        .map_err(|e| {
            e.with_input(format!("{prefix}.pulley_radius_m"), self.pulley_radius_m)
                .with_input(
                    format!("{prefix}.motor.rated_speed_rad_s"),
                    self.motor.rated_speed_rad_s,
                )
        })?;
        check_positive(
            &format!("{prefix}.peak_accel_m_s2"),
            self.peak_accel_m_s2,
            1000.0,
            "m/s^2",
        )?;
        check_positive(
            &format!("{prefix}.braking_decel_m_s2"),
            self.braking_decel_m_s2,
            1000.0,
            "m/s^2",
        )?;
        let stop = self.planned_stop_m();
        if stop > self.rail_length_m {
            let v2 = self.target_speed_m_s * self.target_speed_m_s;
            let min_b = PI * v2 / (4.0 * (self.rail_length_m - self.accel_distance_m()));
            return Err(ParamError::derived(
                format!("{prefix}.braking_decel_m_s2"),
                self.braking_decel_m_s2,
                if self.accel_distance_m() < self.rail_length_m {
                    format!(
                        "at least {min_b:.3} m/s^2, so that the planned stop lies within the {} m \
                         rails (planned stop at {stop:.3} m)",
                        self.rail_length_m
                    )
                } else {
                    format!(
                        "none: the acceleration alone needs {:.3} m of the {} m rails; raise \
                         peak_accel_m_s2",
                        self.accel_distance_m(),
                        self.rail_length_m
                    )
                },
                &[
                    (format!("{prefix}.rail_length_m"), self.rail_length_m),
                    (format!("{prefix}.target_speed_m_s"), self.target_speed_m_s),
                    (format!("{prefix}.peak_accel_m_s2"), self.peak_accel_m_s2),
                ],
            ));
        }
        check_positive(
            &format!("{prefix}.hold_gain_1_s"),
            self.hold_gain_1_s,
            1.0 / self.speed_loop_time_constant_s,
            "1/s (slower than the speed loop)",
        )
        .map_err(|e| {
            e.with_input(
                format!("{prefix}.speed_loop_time_constant_s"),
                self.speed_loop_time_constant_s,
            )
        })
    }

    /// Speed at the rated motor speed, r_s omega_rated (m/s) [DERIVED].
    pub fn max_speed_m_s(&self) -> f64 {
        self.pulley_radius_m * self.motor.rated_speed_rad_s
    }

    /// Mass the drive is tuned for: the empty slide plus the reflected drive inertia (kg)
    /// [DERIVED].
    pub fn nominal_mass_kg(&self) -> f64 {
        self.mass_kg + self.drive_inertia_kg_m2 / (self.pulley_radius_m * self.pulley_radius_m)
    }

    /// Duration T_a = pi v / (2 a_pk) of the acceleration pulse (s) [DERIVED].
    pub fn accel_duration_s(&self) -> f64 {
        PI * self.target_speed_m_s / (2.0 * self.peak_accel_m_s2)
    }

    /// Duration T_b = pi v / (2 b_pk) of the braking pulse (s) [DERIVED].
    pub fn braking_duration_s(&self) -> f64 {
        PI * self.target_speed_m_s / (2.0 * self.braking_decel_m_s2)
    }

    /// Planned travel at the end of the acceleration, pi v^2 / (4 a_pk) (m) [DERIVED].
    pub fn accel_distance_m(&self) -> f64 {
        PI * self.target_speed_m_s * self.target_speed_m_s / (4.0 * self.peak_accel_m_s2)
    }

    /// Planned stop position, pi v^2 / 4 (1/a_pk + 1/b_pk) (m) [DERIVED].
    pub fn planned_stop_m(&self) -> f64 {
        self.accel_distance_m()
            + PI * self.target_speed_m_s * self.target_speed_m_s / (4.0 * self.braking_decel_m_s2)
    }

    /// The profile at `tau_s` after the launch: phase, reference speed (m/s) and reference
    /// acceleration (m/s^2). In the hold phases the speed reference comes from the hold law.
    pub fn profile(&self, tau_s: f64) -> (LaunchPhase, f64, f64) {
        LaunchProfile::new(self).at(tau_s)
    }
}

/// The launch profile of [`SlideParams::profile`] with its durations worked out once: the
/// ground station reads it every substep, and in flight (the hold after the profile) the phase
/// test was all it needed of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LaunchProfile {
    accel_s: f64,
    braking_s: f64,
    peak_accel_m_s2: f64,
    braking_decel_m_s2: f64,
    target_speed_m_s: f64,
}

impl LaunchProfile {
    pub(crate) fn new(p: &SlideParams) -> Self {
        Self {
            accel_s: p.accel_duration_s(),
            braking_s: p.braking_duration_s(),
            peak_accel_m_s2: p.peak_accel_m_s2,
            braking_decel_m_s2: p.braking_decel_m_s2,
            target_speed_m_s: p.target_speed_m_s,
        }
    }

    /// [`SlideParams::profile`] at `tau_s` after the launch.
    #[inline]
    pub(crate) fn at(&self, tau_s: f64) -> (LaunchPhase, f64, f64) {
        let (t_a, t_b) = (self.accel_s, self.braking_s);
        if tau_s < 0.0 {
            (LaunchPhase::Waiting, 0.0, 0.0)
        } else if tau_s < t_a {
            let (sin, cos) = (PI * tau_s / t_a).sin_cos();
            let a = self.peak_accel_m_s2;
            (
                LaunchPhase::Accelerating,
                a * t_a / PI * (1.0 - cos),
                a * sin,
            )
        } else if tau_s < t_a + t_b {
            let (sin, cos) = (PI * (tau_s - t_a) / t_b).sin_cos();
            let b = self.braking_decel_m_s2;
            let v = self.target_speed_m_s - b * t_b / PI * (1.0 - cos);
            (LaunchPhase::Braking, v, -b * sin)
        } else {
            (LaunchPhase::Holding, 0.0, 0.0)
        }
    }
}

/// Where the slide is in its launch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LaunchPhase {
    /// Before `launch_time_s`: holding the start position.
    Waiting,
    /// Accelerating to the take-off speed; the winch follows by feed-forward.
    Accelerating,
    /// Braking to a stop; the winch reference is latched and the feedback law runs.
    Braking,
    /// Stopped, holding where the profile ended.
    Holding,
}

/// What rides on the slide, as the integrator sees it for this step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SlideLoad {
    /// Mass carried by the slide (kg): the aircraft's while it sits on the slide, 0 after
    /// lift-off.
    pub mass_kg: f64,
    /// Sum of the external forces on the load along the rail, positive forward (N): aerodynamic
    /// force, thrust, gravity component, and the tether force on the aircraft and on the slide
    /// pulley.
    pub force_along_rail_n: f64,
}

impl SlideLoad {
    /// Nothing on the slide.
    pub const NONE: SlideLoad = SlideLoad {
        mass_kg: 0.0,
        force_along_rail_n: 0.0,
    };
}

/// State of the slide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Slide {
    pub(crate) position_m: f64,
    pub(crate) speed_m_s: f64,
    pub(crate) torque_n_m: f64,
    pub(crate) phase: LaunchPhase,
    /// Position held before and after the profile (m).
    pub(crate) hold_position_m: f64,
    pub(crate) thermal: MotorThermal,
}

impl Slide {
    pub(crate) fn at_start() -> Self {
        Self {
            position_m: 0.0,
            speed_m_s: 0.0,
            torque_n_m: 0.0,
            phase: LaunchPhase::Waiting,
            hold_position_m: 0.0,
            thermal: MotorThermal::default(),
        }
    }

    /// One semi-implicit Euler step on the launch `profile` of the instant ([`LaunchProfile::at`]):
    /// speed from the forces at the current state, then the position with the new speed.
    pub(crate) fn step(
        &mut self,
        p: &SlideParams,
        profile: (LaunchPhase, f64, f64),
        load: SlideLoad,
        dt_s: f64,
    ) {
        let (phase, v_profile, a_ref) = profile;
        if phase == LaunchPhase::Holding && self.phase != LaunchPhase::Holding {
            self.hold_position_m = self.position_m;
        }
        self.phase = phase;
        let v_ref = match phase {
            LaunchPhase::Waiting | LaunchPhase::Holding => {
                p.hold_gain_1_s * (self.hold_position_m - self.position_m)
            }
            LaunchPhase::Accelerating | LaunchPhase::Braking => v_profile,
        };
        self.drive(p, v_ref, a_ref, load, dt_s);
    }

    /// One semi-implicit Euler step of the drive following the speed reference `v_ref` (m/s)
    /// with the acceleration feed-forward `a_ref` (m/s^2): the launch profile's, or the landing
    /// catch's ([`super::landing`]).
    pub(crate) fn drive(
        &mut self,
        p: &SlideParams,
        v_ref: f64,
        a_ref: f64,
        load: SlideLoad,
        dt_s: f64,
    ) {
        let v = self.speed_m_s;
        let r = p.pulley_radius_m;
        let mass = p.nominal_mass_kg() + load.mass_kg;
        let coulomb = p.friction_coefficient * (p.mass_kg + load.mass_kg) * G_M_S2;
        let external = load.force_along_rail_n - p.viscous_friction_n_s_m * v;

        let limit = self.thermal.torque_limit_n_m(&p.motor);
        let command =
            (r * p.nominal_mass_kg() * (a_ref + (v_ref - v) / p.speed_loop_time_constant_s))
                .clamp(-limit, limit);
        let moving_friction = if v > 0.0 {
            -coulomb
        } else if v < 0.0 {
            coulomb
        } else {
            0.0
        };
        let torque = speed_limited_torque(
            command,
            limit,
            v / r,
            p.motor.rated_speed_rad_s,
            mass * r * r,
            (external + moving_friction) * r,
            dt_s,
        );
        let applied = torque / r + external;

        // Coulomb friction: kinetic while moving (a speed crossing zero stops the slide, the
        // next step decides whether it breaks away again), static up to mu N at rest.
        let mut v_new = if v != 0.0 {
            let v_next = v + dt_s * (applied + moving_friction) / mass;
            if v_next * v < 0.0 { 0.0 } else { v_next }
        } else if applied.abs() <= coulomb {
            0.0
        } else {
            dt_s * (applied - coulomb * applied.signum()) / mass
        };
        let mut s_new = self.position_m + dt_s * v_new;
        // The rail ends are hard, inelastic stops.
        if s_new <= 0.0 {
            s_new = 0.0;
            v_new = v_new.max(0.0);
        } else if s_new >= p.rail_length_m {
            s_new = p.rail_length_m;
            v_new = v_new.min(0.0);
        }
        self.thermal.update(&p.motor, torque, dt_s);
        self.torque_n_m = torque;
        self.speed_m_s = v_new;
        self.position_m = s_new;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planned_profile_matches_the_closed_forms() {
        let p = SlideParams::default();
        // T_a = pi 9 / 80 = 0.3534 s, d_a = pi 81 / 160 = 1.590 m, d_b = pi 81 / 180 = 1.414 m.
        assert!((p.accel_duration_s() - 0.353_429).abs() < 1e-5);
        assert!((p.accel_distance_m() - 1.590_431).abs() < 1e-5);
        assert!((p.planned_stop_m() - (1.590_431 + 1.413_717)).abs() < 1e-5);
        // Integrating the reference reproduces the distances and the end speed.
        let dt = 1e-5;
        let (mut s, mut tau, mut peak_a) = (0.0, 0.0, 0.0f64);
        while tau < p.accel_duration_s() {
            let (_, v, a) = p.profile(tau);
            s += v * dt;
            peak_a = peak_a.max(a);
            tau += dt;
        }
        assert!((s - p.accel_distance_m()).abs() < 1e-3, "{s}");
        assert!((peak_a - 40.0).abs() < 1e-6);
        let (phase, v, a) = p.profile(p.accel_duration_s());
        assert_eq!(phase, LaunchPhase::Braking);
        assert!((v - 9.0).abs() < 1e-12 && a.abs() < 1e-12);
        while tau < p.accel_duration_s() + p.braking_duration_s() {
            s += p.profile(tau).1 * dt;
            tau += dt;
        }
        assert!((s - p.planned_stop_m()).abs() < 1e-3, "{s}");
        assert_eq!(p.profile(tau).0, LaunchPhase::Holding);
        assert_eq!(p.profile(-1e-9).0, LaunchPhase::Waiting);
    }

    #[test]
    fn stiction_holds_a_small_force_and_breaks_away_from_a_large_one() {
        let p = SlideParams {
            hold_gain_1_s: 1e-9,
            ..SlideParams::default()
        };
        let load = SlideLoad {
            mass_kg: 1.2,
            force_along_rail_n: 2.0,
        };
        // mu N = 0.03 10.2 g = 3.0 N > 2 N: the slide must not creep, even with the hold loop
        // nearly off (it would otherwise oppose the force).
        let mut s = Slide::at_start();
        for _ in 0..1000 {
            s.step(&p, p.profile(-1.0), load, 1e-3);
        }
        assert_eq!(s.position_m, 0.0);
        assert_eq!(s.speed_m_s, 0.0);
        // 10 N beats mu N: it breaks away; the speed loop then holds the creep at
        // (10 - 3.0) tau_v / m_nom = 5.4 mm/s.
        let load = SlideLoad {
            force_along_rail_n: 10.0,
            ..load
        };
        for _ in 0..1000 {
            s.step(&p, p.profile(-1.0), load, 1e-3);
        }
        let creep = (10.0 - 0.03 * 10.2 * G_M_S2) * 0.0075 / 9.8;
        assert!(
            (s.speed_m_s - creep).abs() < 1e-4,
            "{} vs {creep}",
            s.speed_m_s
        );
        assert!(s.position_m > 0.0);
    }
}
