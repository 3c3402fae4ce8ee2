//! The soft mass-spring tether tensioner ("dancer").
//!
//! The tether wraps 180 degrees around a pulley on a spring-loaded carriage (paper Sec. II-A and
//! II-C), so both strands pull on it and the spring sees twice the tether tension:
//!
//! ```text
//! m_p x_s'' = 2 T - k x_s - c x_s',   0 <= x_s <= x_max        [EST structure, PAPER k]
//! c = 2 zeta sqrt(k m_p)
//! ```
//!
//! x_s is the spring compression (what the potentiometer measures), positive as the tether pulls;
//! the loop around the pulley stores 2 x_s of tether. The end stops are inelastic: the position is
//! clamped and the velocity component into the stop is removed.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_positive, check_range};

/// Parameters of the tensioner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TensionerParams {
    /// Spring stiffness k (N/m). Default 60 [PAPER Table I].
    pub stiffness_n_m: f64,
    /// Maximum spring compression x_max (m), the travel between the end stops. Default 0.32
    /// [PAPER Table I].
    pub travel_m: f64,
    /// Moving mass m_p of the pulley carriage (kg). Default 0.1 [EST: a 40-60 mm pulley with
    /// its bearing (30-50 g), a linear slider (50-100 g) and a third of the spring's mass; the
    /// low end of 0.1-0.3 kg. Measured: 0.1 kg instead of 0.2 halves the pulls at the end stop
    /// and the pull peaks (docs/model.md "Ground station")].
    pub carriage_mass_kg: f64,
    /// Damping ratio zeta of the carriage on its spring (-). Default 0.2 [EST,
    /// docs/model.md "Sources of the parameters"].
    pub damping_ratio: f64,
}

impl Default for TensionerParams {
    fn default() -> Self {
        Self {
            stiffness_n_m: 60.0,
            travel_m: 0.32,
            carriage_mass_kg: 0.1,
            damping_ratio: 0.2,
        }
    }
}

impl TensionerParams {
    /// Checks every field; `prefix` is the dotted path of this struct.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        check_positive(
            &format!("{prefix}.stiffness_n_m"),
            self.stiffness_n_m,
            1.0e5,
            "N/m",
        )?;
        check_positive(&format!("{prefix}.travel_m"), self.travel_m, 5.0, "m")?;
        check_positive(
            &format!("{prefix}.carriage_mass_kg"),
            self.carriage_mass_kg,
            100.0,
            "kg",
        )?;
        check_range(
            &format!("{prefix}.damping_ratio"),
            self.damping_ratio,
            0.0,
            10.0,
            "",
        )
    }

    /// Viscous damping coefficient c = 2 zeta sqrt(k m_p) (N s/m) [DERIVED].
    pub fn damping_n_s_m(&self) -> f64 {
        2.0 * self.damping_ratio * (self.stiffness_n_m * self.carriage_mass_kg).sqrt()
    }

    /// Static compression under a tether tension, k x_s = 2 T, clamped to the travel (m).
    pub fn static_compression_m(&self, tension_n: f64) -> f64 {
        (2.0 * tension_n / self.stiffness_n_m).clamp(0.0, self.travel_m)
    }
}

/// State of the tensioner carriage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tensioner {
    pub(crate) position_m: f64,
    pub(crate) speed_m_s: f64,
    /// The implicit damping's divisor 1 + dt c / m and the step length it is for (0 before the
    /// first step): it depends on the parameters and dt only, and every step needs it.
    damping_divisor: f64,
    damping_divisor_dt_s: f64,
}

impl Tensioner {
    pub(crate) fn at_rest(position_m: f64) -> Self {
        Self {
            position_m,
            speed_m_s: 0.0,
            damping_divisor: 1.0,
            damping_divisor_dt_s: 0.0,
        }
    }

    /// One semi-implicit Euler step under the tether tension `tension_n` (N).
    ///
    /// The damping term is taken at the new velocity (implicit), which costs nothing here and
    /// keeps the step stable for any dt; the spring term uses the current position, then the
    /// position moves with the new velocity (symplectic Euler).
    pub(crate) fn step(&mut self, p: &TensionerParams, tension_n: f64, dt_s: f64) {
        let m = p.carriage_mass_kg;
        if dt_s != self.damping_divisor_dt_s {
            self.damping_divisor_dt_s = dt_s;
            self.damping_divisor = 1.0 + dt_s * p.damping_n_s_m() / m;
        }
        let force = 2.0 * tension_n - p.stiffness_n_m * self.position_m;
        let mut v = (self.speed_m_s + dt_s * force / m) / self.damping_divisor;
        let mut x = self.position_m + dt_s * v;
        if x >= p.travel_m {
            x = p.travel_m;
            v = v.min(0.0);
        } else if x <= 0.0 {
            x = 0.0;
            v = v.max(0.0);
        }
        self.position_m = x;
        self.speed_m_s = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(t: &mut Tensioner, p: &TensionerParams, tension_n: f64, seconds: f64) {
        let dt = 1e-3;
        for _ in 0..(seconds / dt).round() as usize {
            t.step(p, tension_n, dt);
        }
    }

    #[test]
    fn static_equilibrium_is_k_x_equal_two_t() {
        let p = TensionerParams::default();
        // zeta 0.2, omega_n = sqrt(60 / 0.2) = 17.3 rad/s: settles in about 1/(zeta omega_n) =
        // 0.29 s per e-fold; 6 s is 20 e-folds.
        for tension in [0.5, 3.0, 4.5, 9.0] {
            let mut t = Tensioner::at_rest(0.0);
            run(&mut t, &p, tension, 6.0);
            let expected = 2.0 * tension / 60.0;
            assert!(
                (t.position_m - expected).abs() < 1e-6,
                "T = {tension}: x = {}, expected {expected}",
                t.position_m
            );
            assert!(t.speed_m_s.abs() < 1e-5);
        }
        assert_eq!(p.static_compression_m(3.0), 0.1);
    }

    #[test]
    fn saturates_at_full_compression_under_a_large_tension() {
        let p = TensionerParams::default();
        let mut t = Tensioner::at_rest(0.1);
        // 50 N of tension is 100 N on the spring, far beyond k x_max = 19.2 N.
        for _ in 0..2000 {
            t.step(&p, 50.0, 1e-3);
            assert!(t.position_m <= 0.32);
        }
        assert_eq!(t.position_m, 0.32);
        assert_eq!(t.speed_m_s, 0.0, "no velocity into the stop");
        // Released, it leaves the stop at once.
        t.step(&p, 0.0, 1e-3);
        assert!(t.speed_m_s < 0.0 && t.position_m < 0.32);
    }

    #[test]
    fn saturates_at_zero_when_the_tether_is_slack() {
        let p = TensionerParams::default();
        let mut t = Tensioner::at_rest(0.3);
        for _ in 0..2000 {
            t.step(&p, 0.0, 1e-3);
            assert!(t.position_m >= 0.0);
        }
        assert_eq!(t.position_m, 0.0);
        assert_eq!(t.speed_m_s, 0.0);
        // Just below the stop, it stays (no preload): the spring force vanishes at x = 0.
        t.step(&p, 0.0, 1e-3);
        assert_eq!(t.position_m, 0.0);
    }

    #[test]
    fn free_oscillation_has_the_damped_natural_frequency() {
        // A period check catches a wrong factor on k, m_p or the wrap: omega_d =
        // omega_n sqrt(1 - zeta^2) with omega_n = sqrt(k / m_p).
        let p = TensionerParams::default();
        let omega_n = (p.stiffness_n_m / p.carriage_mass_kg).sqrt();
        let omega_d = omega_n * (1.0f64 - 0.04).sqrt();
        let mut t = Tensioner::at_rest(0.1);
        let dt = 1e-4;
        let mut last_crossing = None;
        let mut periods = Vec::new();
        let mut prev = t.position_m - 0.05;
        // Tension 1.5 N: equilibrium 0.05 m; start displaced at 0.1.
        for i in 0..20_000 {
            t.step(&p, 1.5, dt);
            let d = t.position_m - 0.05;
            if prev < 0.0 && d >= 0.0 {
                let now = i as f64 * dt;
                if let Some(l) = last_crossing {
                    periods.push(now - l);
                }
                last_crossing = Some(now);
            }
            prev = d;
        }
        let period = periods[0];
        let expected = 2.0 * std::f64::consts::PI / omega_d;
        assert!(
            (period - expected).abs() < 0.01 * expected,
            "{period} vs {expected}"
        );
    }
}
