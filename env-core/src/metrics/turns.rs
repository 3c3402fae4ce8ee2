//! The settled turns of the pattern: the runs of samples whose roll reference sits at eq. 25's
//! bound, and each turn's bank plateau after the roll-in.
//!
//! A sample is "at the bound" when |phi_ref| >= [`TURN_BOUND_SHARE`] |p'|^2 / (g R_min). A turn
//! is a run of such samples in which gaps shorter than [`TURN_GAP_S`] are bridged (a noisy ground
//! speed makes the reference flicker about the bound), at least [`TURN_MIN_S`] long from its
//! first to its last sample at the bound. Its plateau is the median |roll| over the turn after
//! the first [`TURN_ROLL_IN_S`] (the roll-in after the switch, which a mean over the whole turn
//! would include). The pitch error theta - theta_ref is collected over the same settled samples
//! away from tether pulls.

use super::shape::percentile;
use super::{FREE_TENSION_N, TURN_BOUND_SHARE, TURN_GAP_S, TURN_MIN_S, TURN_ROLL_IN_S};
use crate::frames::G_M_S2;
use crate::telemetry::Record;

/// One sample of a turn in progress.
#[derive(Debug, Clone, Copy)]
struct TurnSample {
    t_s: f64,
    roll_deg: f64,
    /// theta - theta_ref (deg), NaN under a tether pull or without a pitch reference.
    pitch_error_deg: f64,
}

/// The turns found so far and the one in progress.
#[derive(Debug, Clone, Default)]
pub(super) struct SettledTurns {
    /// Samples since the current turn's first sample at the bound (gap samples included).
    current: Vec<TurnSample>,
    /// Time of the current turn's last sample at the bound (s).
    last_at_bound_s: Option<f64>,
    /// Plateau of each complete turn (deg).
    pub(super) plateaus_deg: Vec<f64>,
    /// Pitch errors over the settled part of every complete turn, away from pulls (deg).
    pub(super) pitch_errors_deg: Vec<f64>,
}

/// Is the roll reference at eq. 25's bound |p'|^2 / (g R_min)? False without a reference.
pub(super) fn at_roll_bound(r: &Record, min_turn_radius_m: f64) -> bool {
    let v2: f64 = r.velocity_xyz_m_s.iter().map(|v| v * v).sum();
    r.roll_ref_rad.abs() >= TURN_BOUND_SHARE * v2 / (G_M_S2 * min_turn_radius_m)
}

impl SettledTurns {
    pub(super) fn push(&mut self, r: &Record, min_turn_radius_m: f64) {
        let at_bound = at_roll_bound(r, min_turn_radius_m);
        if let Some(last) = self.last_at_bound_s
            && !at_bound
            && r.t_s - last > TURN_GAP_S
        {
            self.close();
        }
        if !at_bound && self.last_at_bound_s.is_none() {
            return;
        }
        let pitch_error_deg = if r.tether_tension_n < FREE_TENSION_N {
            (r.pitch_rad - r.pitch_ref_rad).to_degrees()
        } else {
            f64::NAN
        };
        self.current.push(TurnSample {
            t_s: r.t_s,
            roll_deg: r.roll_rad.abs().to_degrees(),
            pitch_error_deg,
        });
        if at_bound {
            self.last_at_bound_s = Some(r.t_s);
        }
    }

    /// The turns with the one in progress ended at the last sample.
    pub(super) fn finished(&self) -> Self {
        let mut turns = self.clone();
        turns.close();
        turns
    }

    /// Ends the turn in progress at its last sample at the bound; keeps it if long enough.
    fn close(&mut self) {
        let Some(last) = self.last_at_bound_s.take() else {
            return;
        };
        let start = self.current.first().map_or(last, |s| s.t_s);
        let period = match self.current.as_slice() {
            [a, b, ..] => b.t_s - a.t_s,
            _ => 0.0,
        };
        // Duration from the first to the last sample at the bound, each counting one period.
        if last - start + period >= TURN_MIN_S - 1e-9 {
            let settled = self
                .current
                .iter()
                .filter(|s| s.t_s <= last && s.t_s >= start + TURN_ROLL_IN_S - 1e-9);
            let rolls: Vec<f64> = settled.clone().map(|s| s.roll_deg).collect();
            if let Some(p) = percentile(rolls, 0.5) {
                self.plateaus_deg.push(p);
            }
            self.pitch_errors_deg
                .extend(settled.map(|s| s.pitch_error_deg).filter(|e| e.is_finite()));
        }
        self.current.clear();
    }
}
