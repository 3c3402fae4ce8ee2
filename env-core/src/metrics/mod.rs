//! The flight metrics: one definition of the figures of a flight, computed from the declared
//! telemetry signals ([`crate::telemetry::Record`], one per 50 Hz sample) by [`Recorder`], and
//! used by every front end: the mission (`simulate`, `tetherfly fly`), the task episodes
//! (`TaskEnv::episode_metrics`) and the batch's episode log (`BatchEnv::take_episodes`, the
//! benchmark's source).
//!
//! Two windows (the table in `docs/bindings-api.md` lists every field with its window):
//!
//! - the **episode**: every sample recorded, from the mission's t = 0 or the task episode's
//!   first observation (after the FigureEight reset's take-off) to the last;
//! - the **pattern**: the samples from [`SETTLE_AFTER_FIRST_SWITCH_S`] after the first target
//!   switch (the paper's figures are read on the settled pattern, e.g. 45-60 s in Fig. 12), if
//!   at least [`MIN_PATTERN_SAMPLES`] of them; otherwise every pattern field is `None`
//!   (`impulse_count`, `spring_impulse_count` and `cycles` 0).
//!
//! Cycles: a cycle runs from one switch to p^II to the next (within the pattern window).
//! Percentiles are nearest-rank: the sorted sample at index round((n - 1) q).

mod pulls;
mod recorder;
pub(crate) mod shape;
mod turns;
mod twist;

use serde::{Deserialize, Serialize};

pub use recorder::Recorder;
pub use shape::self_crossings;
pub use twist::TwistCounter;

use crate::mission::MissionLog;

/// Settling time after the first target switch before the pattern window (s).
pub const SETTLE_AFTER_FIRST_SWITCH_S: f64 = 10.0;
/// Fewest samples of a pattern window (1 s at 50 Hz).
pub const MIN_PATTERN_SAMPLES: usize = 50;
/// Tension below which the aircraft counts as "away from tether pulls" (N).
pub const FREE_TENSION_N: f64 = 1.0;
/// Tension above which a force impulse starts (N); it ends when the tension falls below it.
pub const IMPULSE_THRESHOLD_N: f64 = 1.5;
/// Sampling of the XY path for the self-crossings (s): one point per 0.1 s.
pub const CROSSING_PATH_PERIOD_S: f64 = 0.1;
/// A sample is in a turn when its roll reference is at least this share of eq. 25's bound
/// |p'|^2 / (g R_min) (within 5 %: the bound moves with the measured ground speed).
pub const TURN_BOUND_SHARE: f64 = 0.95;
/// Gaps shorter than this within a turn are bridged (s): a noisy ground speed makes the
/// reference flicker about the bound.
pub const TURN_GAP_S: f64 = 0.5;
/// Shortest turn whose plateau counts (s).
pub const TURN_MIN_S: f64 = 2.0;
/// The roll-in excluded from each turn's plateau (s).
pub const TURN_ROLL_IN_S: f64 = 1.0;
/// The straights: |phi_ref| and |phi| below these (deg).
pub const STRAIGHT_ROLL_REF_DEG: f64 = 5.0;
pub const STRAIGHT_ROLL_DEG: f64 = 10.0;
/// A pull's aftermath (s): its tension peak and airspeed dip are taken over the pull and this
/// long after it.
pub const PULL_AFTERMATH_S: f64 = 0.5;
/// The spring counts as at its end stop within this of its travel (m).
pub const END_STOP_MARGIN_M: f64 = 5e-4;
/// A full-range winch swing: the reference from at most this share of the reel-out limit ...
pub const SWING_LOW_SHARE: f64 = 0.1;
/// ... to at least this share of it.
pub const SWING_HIGH_SHARE: f64 = 0.9;
/// The climb's figures start this long after lift-off (s): the rotation off the cradle.
pub const CLIMB_SETTLE_S: f64 = 1.0;

/// The figures of one flight. Fields are `None` where the flight did not get far enough.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FlightMetrics {
    // -- events --------------------------------------------------------------------------------
    pub liftoff_s: Option<f64>,
    pub liftoff_slide_travel_m: Option<f64>,
    pub safe_altitude_s: Option<f64>,
    /// The first target switch: the figure-of-eight starts.
    pub figure_eight_s: Option<f64>,
    pub crashed: bool,
    pub stalled: bool,
    /// Total time past the stall in flight (s).
    pub stall_duration_s: f64,
    /// Longest contiguous time past the stall in flight (s).
    pub stall_longest_s: f64,
    pub tether_limit_reached: bool,
    // -- climb ---------------------------------------------------------------------------------
    /// The climb from [`CLIMB_SETTLE_S`] after lift-off to the safe altitude (the controller's
    /// climb phase): mean climb rate Z' (m/s), its coefficient of variation (standard deviation
    /// over the mean: 0 for the paper's constant rate) and the largest pitch (deg). `None`
    /// without a climb (a task episode that starts after it).
    pub climb_rate_mean_m_s: Option<f64>,
    pub climb_rate_cv: Option<f64>,
    pub climb_pitch_max_deg: Option<f64>,
    // -- episode window ------------------------------------------------------------------------
    /// Time from the first to the last sample (s).
    pub duration_s: f64,
    /// Tether tension at the ground station: mean, 95th percentile and largest (N).
    pub tension_mean_n: Option<f64>,
    pub tension_p95_n: Option<f64>,
    pub tension_peak_n: f64,
    /// Longest tether paid out from the drum (m), longest free length (m), largest distance
    /// from the station (m), mean and largest slack (m).
    pub tether_out_max_m: f64,
    pub tether_length_max_m: f64,
    pub distance_max_m: f64,
    pub slack_mean_m: Option<f64>,
    pub slack_max_m: f64,
    /// Tether twist ([`TwistCounter`], turns since the launch, positive counter-clockwise seen
    /// from above): at the last sample, and the largest |twist| over the window.
    pub twist_net_turns: f64,
    pub twist_max_abs_turns: f64,
    // -- pattern window ------------------------------------------------------------------------
    /// Start of the pattern window (s).
    pub window_start_s: Option<f64>,
    /// Altitude error Z - Z_ref: mean, RMS and the largest drop below (m).
    pub altitude_mean_error_m: Option<f64>,
    pub altitude_rms_error_m: Option<f64>,
    pub altitude_max_drop_m: Option<f64>,
    /// Settled turns (runs at eq. 25's bound, [`TURN_MIN_S`] long at least; module `turns`):
    /// their number, the median over them of each turn's bank plateau (median |roll| after the
    /// [`TURN_ROLL_IN_S`] roll-in) and the largest plateau (deg): the paper's "about 35 deg"
    /// is a plateau (Fig. 11b). `None` without settled turns (or without roll references).
    pub turn_count: usize,
    pub turn_bank_plateau_deg: Option<f64>,
    pub turn_bank_plateau_max_deg: Option<f64>,
    /// Median pitch error theta - theta_ref (deg), away from pulls (tension below
    /// [`FREE_TENSION_N`]): on the straights (|phi_ref| < [`STRAIGHT_ROLL_REF_DEG`], |phi| <
    /// [`STRAIGHT_ROLL_DEG`]) and over the settled turns' plateaus.
    pub pitch_error_straight_deg: Option<f64>,
    pub pitch_error_turn_deg: Option<f64>,
    /// |roll| (deg): RMS, 95th percentile, largest.
    pub roll_rms_deg: Option<f64>,
    pub roll_p95_deg: Option<f64>,
    pub roll_peak_deg: Option<f64>,
    /// Aileron |u_phi| (deg): share of samples within 10 deg, RMS, 99th percentile, largest,
    /// share at the saturation (>= 99 % of the low level's limit).
    pub aileron_within_10deg_share: Option<f64>,
    pub aileron_rms_deg: Option<f64>,
    pub aileron_p99_deg: Option<f64>,
    pub aileron_peak_deg: Option<f64>,
    pub aileron_saturated_share: Option<f64>,
    /// Median |v_a - v_ref| over the samples with the tension below [`FREE_TENSION_N`] and a
    /// finite reference (m/s).
    pub airspeed_error_free_median_m_s: Option<f64>,
    /// Tether force impulses (tension above [`IMPULSE_THRESHOLD_N`]): count, median and largest
    /// peak (N), median duration (s); an impulse still open at the end is not counted.
    pub impulse_count: usize,
    pub impulse_peak_median_n: Option<f64>,
    pub impulse_peak_max_n: Option<f64>,
    pub impulse_duration_median_s: Option<f64>,
    /// The same impulses seen as the paper measures them: the spring compression scaled by
    /// k / 2 (Sec. II-C), which cannot exceed k x_max / 2 = 9.6 N. Count, median and largest
    /// peak (N), median duration (s).
    pub spring_impulse_count: usize,
    pub spring_impulse_peak_median_n: Option<f64>,
    pub spring_impulse_peak_max_n: Option<f64>,
    pub spring_impulse_duration_median_s: Option<f64>,
    /// The pulls (the spring impulses) seen through: the share whose compression reached the
    /// end stop (within [`END_STOP_MARGIN_M`]); the 90th percentile of each pull's largest true
    /// line tension (N) and of its airspeed dip, v_a at its start minus the lowest v_a (m/s),
    /// and the largest dip, each over the pull and the [`PULL_AFTERMATH_S`] after it.
    pub spring_end_stop_share: Option<f64>,
    pub pull_tension_peak_p90_n: Option<f64>,
    pub pull_airspeed_dip_p90_m_s: Option<f64>,
    pub pull_airspeed_dip_max_m_s: Option<f64>,
    /// 99th percentile of the line tension at the station over the pattern's samples (N).
    pub tension_settled_p99_n: Option<f64>,
    /// Full-range winch swings per minute: the winch reference from at most
    /// [`SWING_LOW_SHARE`] of the law's reel-out limit to at least [`SWING_HIGH_SHARE`] of it.
    pub winch_full_swings_per_min: Option<f64>,
    /// Complete figure-of-eight cycles, their frequency (cycles per minute over the time from
    /// the first to the last switch to p^II) and the self-crossings of the XY path per cycle
    /// (sampled every [`CROSSING_PATH_PERIOD_S`]; 1 for an eight, 0 for an oval).
    pub cycles: usize,
    pub cycles_per_min: Option<f64>,
    pub crossings_per_cycle: Option<f64>,
    /// Propulsive work per cycle, sum of max(T, 0) max(v_a, 0) dt over the complete cycles
    /// divided by their number (J).
    pub thrust_energy_per_cycle_j: Option<f64>,
    /// Spread of the XY points where the target switches, across cycles (m): per new target,
    /// the RMS distance of its switch points to their mean (at least two points), averaged over
    /// the two targets: how periodic the pattern is.
    pub turn_point_spread_m: Option<f64>,
}

impl FlightMetrics {
    /// The figures of a recorded mission.
    pub fn from_log(log: &MissionLog) -> Self {
        let mut rec = Recorder::new(&log.params);
        if let Some(t) = log.events.figure_eight_s {
            rec.note_first_switch(t);
        }
        for r in &log.records {
            rec.push(r);
        }
        rec.metrics(&log.events)
    }
}

#[cfg(test)]
mod tests;
