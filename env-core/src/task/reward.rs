//! The reward: named terms that sum to it. Formulas and weights in `docs/tasks.md`.
//!
//! Per decision step of length T (s), with the 50 Hz control ticks k of the step (dt = 0.02 s):
//!
//! ```text
//! progress      = w_p  * sum_k (d_{k-1} - d_k)        d: horizontal distance to the active target (m)
//! zone_bonus    = w_z  * (number of zone switches, eq. 29)
//! altitude      = -w_a * sum_k |Z_k - Z_ref| dt       Z_ref: the active target's Z (m)
//! tension       = -w_t * sum_k tension_k dt           tension at the ground station (N)
//! tether_length = -w_l * sum_k max(0, L_k - D) dt     L: free tether length, D: |targets' centre| (m)
//! bank          = -w_b * sum_k max(0, |phi_k| - phi_0) dt
//! twist         = -w_tw * sum_k max(0, |n_k| - n_0) dt  n: tether twist (turns), n_0 its free allowance
//! termination   = -w_end on the step that terminates (not on truncation)
//! cross_track   = -w_ct * sum_k min(|y_k|, Y_max) dt       landing tasks, within the final
//! landing       = +w_land on the step of the landing (latched within the touchdown box)
//! ```
//!
//! From the landing order on (the landing tasks), `progress` counts toward the cradle's holding
//! point (the 3-D distance to it), `altitude` is the error to the glide path
//! (`Z_ref = min(Z_app, Z_deck + |x| tan gamma_gs)`, the landing guidance's), `zone_bonus` is
//! zero, and `cross_track` penalises the distance y across the rails' axis within the final's
//! along-rails distance |x| <= D_final (task/landing.rs, docs/tasks.md "Landing").
//!
//! The rate terms are integrated over time, so that the return does not depend on the decision
//! period; the progress term is a length, so flying a leg earns the same whatever the speed.
//!
//! Bounded by construction: each tick's integrand is clipped to what a flight can produce
//! ([`MAX_PROGRESS_SPEED_M_S`] dt of progress, [`MAX_ALTITUDE_ERROR_M`],
//! [`MAX_TENSION_N`], [`MAX_EXCESS_LINE_M`], [`MAX_EXCESS_TWIST_TURNS`]; the bank excess is at
//! most pi), so that no step's
//! reward exceeds [`RewardParams::step_bound`] in magnitude, whatever the state does (a
//! diverging simulation ends the episode as `numerical` on the tick it leaves the plausible
//! state, `sim::Simulation::step`). No real flight comes near the clips.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_range};

/// Largest rate of progress toward the target counted (m/s): the observation's speed bound,
/// three times the cruise ground speed in the strongest preset wind.
pub const MAX_PROGRESS_SPEED_M_S: f64 = 60.0;
/// Largest altitude error counted (m): the observation's position bound.
pub const MAX_ALTITUDE_ERROR_M: f64 = 200.0;
/// Largest ground-station tension counted (N): about the breaking load of the paper's 1 mm
/// line (the paper's flights peak near 10 N).
pub const MAX_TENSION_N: f64 = 1000.0;
/// Largest excess free line counted (m): the observation's tether-length bound.
pub const MAX_EXCESS_LINE_M: f64 = 200.0;
/// Largest cross-track distance counted (m): the observation's bound.
pub const MAX_CROSS_TRACK_M: f64 = 200.0;
/// Largest twist beyond the allowance counted (turns): the observation's twist bound.
pub const MAX_EXCESS_TWIST_TURNS: f64 = super::observation::MAX_OBSERVED_TWIST_TURNS as f64;

/// Reward weights; every term is documented in `docs/tasks.md`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardParams {
    /// Weight of the progress toward the active target (1/m): reward per metre of horizontal
    /// distance gained. (default: 0.1)
    pub progress_per_m: f64,
    /// Bonus each time the aircraft reaches the active turn zone (the eq. 29 switch).
    /// (default: 2.0)
    pub zone_bonus: f64,
    /// Altitude-error penalty (1/(m s)): per metre of |Z - Z_ref| per second. (default: 0.02)
    pub altitude_per_m_s: f64,
    /// Tether-tension penalty (1/(N s)): per newton at the ground station per second.
    /// (default: 0.01)
    pub tension_per_n_s: f64,
    /// Tether-length penalty (1/(m s)): per metre of free line beyond the distance from the
    /// station to the targets' centre, per second. (default: 0.01)
    pub tether_length_per_m_s: f64,
    /// Bank penalty (1/(rad s)): per radian of |roll| beyond `bank_threshold_rad`, per second.
    /// (default: 0.5)
    pub bank_per_rad_s: f64,
    /// Bank angle below which no bank penalty applies (rad). (default: 45 deg = 0.7854 rad)
    pub bank_threshold_rad: f64,
    /// Tether-twist penalty (1/(turn s)): per turn of |twist| beyond `twist_free_turns`, per
    /// second: a policy that circles pays more the longer it winds the line. (default: 1.0, the
    /// issue-15 trial's 0.1 per 0.1 s step)
    pub twist_per_turn_s: f64,
    /// |Net twist| below which no twist penalty applies (turns). (default: 1.5: the reference's
    /// transition loop winds about one turn and its eights cancel, so that it stays within 1.35
    /// turns over the 112 paper flights and pays nothing; docs/model.md, "Tether twist")
    pub twist_free_turns: f64,
    /// Penalty on the terminating step (crash, stall, tether limit, envelope, numerical, a
    /// hard or missed landing). (default: 50)
    pub termination_penalty: f64,
    /// Landing tasks: cross-track penalty within the final (1/(m s)): per metre across the
    /// rails' axis per second. (default: 0.05: 1 m off for the final's 4 s costs 0.2, what 2 m
    /// of progress earn)
    pub cross_track_per_m_s: f64,
    /// Landing tasks: the bonus on the step of the landing (latched in the touchdown box, the
    /// slide at rest). (default: 100: twice the termination penalty)
    pub landing_bonus: f64,
}

impl Default for RewardParams {
    fn default() -> Self {
        Self {
            progress_per_m: 0.1,
            zone_bonus: 2.0,
            altitude_per_m_s: 0.02,
            tension_per_n_s: 0.01,
            tether_length_per_m_s: 0.01,
            bank_per_rad_s: 0.5,
            bank_threshold_rad: 45f64.to_radians(),
            twist_per_turn_s: 1.0,
            twist_free_turns: 1.5,
            termination_penalty: 50.0,
            cross_track_per_m_s: 0.05,
            landing_bonus: 100.0,
        }
    }
}

impl RewardParams {
    /// The largest |reward| of one decision of `ticks` control ticks of `dt_s` (s): every
    /// term at its clip (see the module docs), the zone bonus at one switch per tick; the
    /// landing's terms with `lands` (the landing tasks).
    pub fn step_bound(&self, ticks: u32, dt_s: f64, lands: bool) -> f64 {
        let t = f64::from(ticks) * dt_s;
        self.progress_per_m * MAX_PROGRESS_SPEED_M_S * t
            + self.zone_bonus * f64::from(ticks)
            + self.altitude_per_m_s * MAX_ALTITUDE_ERROR_M * t
            + self.tension_per_n_s * MAX_TENSION_N * t
            + self.tether_length_per_m_s * MAX_EXCESS_LINE_M * t
            + self.bank_per_rad_s * std::f64::consts::PI * t
            + self.twist_per_turn_s * MAX_EXCESS_TWIST_TURNS * t
            + self.termination_penalty
            + if lands {
                self.cross_track_per_m_s * MAX_CROSS_TRACK_M * t + self.landing_bonus
            } else {
                0.0
            }
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [
            ("progress_per_m", self.progress_per_m),
            ("zone_bonus", self.zone_bonus),
            ("altitude_per_m_s", self.altitude_per_m_s),
            ("tension_per_n_s", self.tension_per_n_s),
            ("tether_length_per_m_s", self.tether_length_per_m_s),
            ("bank_per_rad_s", self.bank_per_rad_s),
            ("twist_per_turn_s", self.twist_per_turn_s),
            ("twist_free_turns", self.twist_free_turns),
            ("termination_penalty", self.termination_penalty),
            ("cross_track_per_m_s", self.cross_track_per_m_s),
            ("landing_bonus", self.landing_bonus),
        ] {
            check_range(&format!("reward.{name}"), v, 0.0, 1.0e6, "")?;
        }
        check_range(
            "reward.bank_threshold_rad",
            self.bank_threshold_rad,
            0.0,
            std::f64::consts::PI,
            "rad",
        )
    }
}

/// Names of the reward terms, in the order in which they are summed (a new term is appended).
pub const REWARD_TERM_NAMES: [&str; 10] = [
    "progress",
    "zone_bonus",
    "altitude",
    "tension",
    "tether_length",
    "bank",
    "twist",
    "termination",
    "cross_track",
    "landing",
];

/// The terms of one step's reward (signed: penalties are negative).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RewardTerms {
    pub progress: f64,
    pub zone_bonus: f64,
    pub altitude: f64,
    pub tension: f64,
    pub tether_length: f64,
    pub bank: f64,
    pub twist: f64,
    pub termination: f64,
    pub cross_track: f64,
    pub landing: f64,
}

impl RewardTerms {
    /// The terms in [`REWARD_TERM_NAMES`] order.
    pub fn as_array(&self) -> [f64; 10] {
        [
            self.progress,
            self.zone_bonus,
            self.altitude,
            self.tension,
            self.tether_length,
            self.bank,
            self.twist,
            self.termination,
            self.cross_track,
            self.landing,
        ]
    }

    /// (name, value) pairs in summation order.
    pub fn named(&self) -> [(&'static str, f64); 10] {
        let v = self.as_array();
        std::array::from_fn(|i| (REWARD_TERM_NAMES[i], v[i]))
    }

    /// The reward: the terms summed left to right in f64 (summing the `named()` values in
    /// order reproduces it bit for bit).
    pub fn total(&self) -> f64 {
        self.as_array().iter().fold(0.0, |acc, t| acc + t)
    }

    /// Replaces every non-finite term by 0: a numerical failure must not leak NaN into the
    /// reward (the termination term still carries the penalty).
    pub(crate) fn sanitize(&mut self) {
        for t in [
            &mut self.progress,
            &mut self.zone_bonus,
            &mut self.altitude,
            &mut self.tension,
            &mut self.tether_length,
            &mut self.bank,
            &mut self.twist,
            &mut self.termination,
            &mut self.cross_track,
            &mut self.landing,
        ] {
            if !t.is_finite() {
                *t = 0.0;
            }
        }
    }
}

/// The per-tick accumulation of the rate terms (before weights).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RewardAccumulator {
    /// Sum of distance reductions toward the active target (m).
    pub progress_m: f64,
    /// Zone switches.
    pub switches: u32,
    /// Integral of |Z - Z_ref| (m s).
    pub altitude_error_m_s: f64,
    /// Integral of the ground-station tension (N s).
    pub tension_n_s: f64,
    /// Integral of the excess free line (m s).
    pub excess_line_m_s: f64,
    /// Integral of the bank excess (rad s).
    pub bank_excess_rad_s: f64,
    /// Integral of the twist beyond the allowance (turn s).
    pub twist_excess_turn_s: f64,
    /// Integral of the cross-track distance within the final (m s).
    pub cross_track_m_s: f64,
    /// The landing succeeded in this step.
    pub landed: bool,
}

impl RewardAccumulator {
    /// The weighted terms; `failed` (a termination other than the landing) adds the
    /// termination penalty.
    pub fn terms(&self, w: &RewardParams, failed: bool) -> RewardTerms {
        let mut t = RewardTerms {
            progress: w.progress_per_m * self.progress_m,
            zone_bonus: w.zone_bonus * f64::from(self.switches),
            altitude: -w.altitude_per_m_s * self.altitude_error_m_s,
            tension: -w.tension_per_n_s * self.tension_n_s,
            tether_length: -w.tether_length_per_m_s * self.excess_line_m_s,
            bank: -w.bank_per_rad_s * self.bank_excess_rad_s,
            twist: -w.twist_per_turn_s * self.twist_excess_turn_s,
            termination: if failed { -w.termination_penalty } else { 0.0 },
            cross_track: -w.cross_track_per_m_s * self.cross_track_m_s,
            landing: if self.landed { w.landing_bonus } else { 0.0 },
        };
        t.sanitize();
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_are_weighted_and_sum_to_the_total() {
        let acc = RewardAccumulator {
            progress_m: 3.0,
            switches: 1,
            altitude_error_m_s: 2.0,
            tension_n_s: 10.0,
            excess_line_m_s: 4.0,
            bank_excess_rad_s: 0.1,
            twist_excess_turn_s: 0.3,
            cross_track_m_s: 2.0,
            landed: true,
        };
        let w = RewardParams::default();
        let t = acc.terms(&w, true);
        assert!((t.progress - 0.3).abs() < 1e-15);
        assert_eq!(t.zone_bonus, 2.0);
        assert!((t.altitude + 0.04).abs() < 1e-15);
        assert!((t.tension + 0.1).abs() < 1e-15);
        assert!((t.tether_length + 0.04).abs() < 1e-15);
        assert!((t.bank + 0.05).abs() < 1e-15);
        assert!((t.twist + 0.3).abs() < 1e-15);
        assert_eq!(t.termination, -50.0);
        assert!((t.cross_track + 0.1).abs() < 1e-15);
        assert_eq!(t.landing, 100.0);
        let by_name = t.named().iter().fold(0.0, |a, (_, v)| a + v);
        assert_eq!(by_name.to_bits(), t.total().to_bits());
        assert_eq!(acc.terms(&w, false).termination, 0.0);
    }

    #[test]
    fn non_finite_terms_become_zero() {
        let acc = RewardAccumulator {
            progress_m: f64::NAN,
            tension_n_s: f64::INFINITY,
            ..Default::default()
        };
        let t = acc.terms(&RewardParams::default(), true);
        assert!(t.total().is_finite());
        assert_eq!(t.total(), -50.0);
    }

    #[test]
    fn negative_weight_is_rejected_by_name() {
        let w = RewardParams {
            tension_per_n_s: -1.0,
            ..Default::default()
        };
        assert_eq!(w.validate().unwrap_err().field, "reward.tension_per_n_s");
    }
}
