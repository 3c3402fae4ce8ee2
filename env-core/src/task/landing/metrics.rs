//! [`LandingMetrics`]: a landing episode's figures, flat, from the cycle's
//! [`LandingReport`]: what the landing tasks' last step puts in `info["landing"]` and the
//! benchmark's `landing` suite aggregates (docs/benchmark.md, "Landing suite").

use serde::Serialize;

use crate::landing::{LandingOutcome, LandingReport};

/// The numeric landing metrics, in order (each `None` where the episode did not get there).
pub const LANDING_METRIC_NAMES: [&str; 13] = [
    "landed",
    "lateral_error_m",
    "longitudinal_error_m",
    "sink_speed_m_s",
    "relative_speed_m_s",
    "touchdown_roll_rad",
    "touchdown_pitch_rad",
    "touchdown_heading_error_rad",
    "approach_tension_p50_n",
    "approach_tension_p95_n",
    "approach_tension_max_n",
    "approach_slack_max_m",
    "time_to_land_s",
];

/// A landing's figures. The touchdown's are the first contact's with the deck (undefined
/// after a strike on the deck's side, which is no touchdown).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LandingMetrics {
    /// "landed", "hard_landing", "missed_landing"; `None` while undecided (a truncated or
    /// otherwise terminated episode).
    pub outcome: Option<&'static str>,
    /// The hard or missed landing's cause (a touchdown-box limit, `ground_contact`,
    /// `side_strike`, `overrun`, `unlatched_rest`).
    pub cause: Option<String>,
    /// 1 landed, else 0.
    pub landed: Option<f64>,
    /// |across the rails' axis| at the first contact (m).
    pub lateral_error_m: Option<f64>,
    /// Along the rails from the cradle's holding point at the first contact (m, + in the
    /// rails' direction: short of the cradle on the reference's approach).
    pub longitudinal_error_m: Option<f64>,
    pub sink_speed_m_s: Option<f64>,
    /// Speed relative to the slide at the first contact (m/s).
    pub relative_speed_m_s: Option<f64>,
    pub touchdown_roll_rad: Option<f64>,
    pub touchdown_pitch_rad: Option<f64>,
    /// Yaw less the approach heading at the first contact (rad).
    pub touchdown_heading_error_rad: Option<f64>,
    /// Line tension at the station from the order to the first contact (N).
    pub approach_tension_p50_n: Option<f64>,
    pub approach_tension_p95_n: Option<f64>,
    pub approach_tension_max_n: Option<f64>,
    /// Largest slack from the order to the first contact (m).
    pub approach_slack_max_m: Option<f64>,
    /// From the order to the latch (s), landed episodes only.
    pub time_to_land_s: Option<f64>,
}

impl LandingMetrics {
    pub fn of(r: &LandingReport) -> Self {
        let ev = &r.events;
        let td = ev
            .touchdown
            .filter(|td| ev.side_strike_s.is_none_or(|s| s > td.t_s));
        let landed = r.outcome == Some(LandingOutcome::Landed);
        Self {
            outcome: r.outcome.map(LandingOutcome::name),
            cause: r.cause.clone(),
            landed: ev.order_s.map(|_| f64::from(u8::from(landed))),
            lateral_error_m: td.map(|t| t.across_m.abs()),
            longitudinal_error_m: td.map(|t| t.along_m),
            sink_speed_m_s: td.map(|t| t.sink_speed_m_s),
            relative_speed_m_s: td.map(|t| t.speed_relative_to_slide_m_s),
            touchdown_roll_rad: td.map(|t| t.roll_rad),
            touchdown_pitch_rad: td.map(|t| t.pitch_rad),
            touchdown_heading_error_rad: td.map(|t| t.heading_error_rad),
            approach_tension_p50_n: r.approach_tension_p50_n,
            approach_tension_p95_n: r.approach_tension_p95_n,
            approach_tension_max_n: r.approach_tension_max_n,
            approach_slack_max_m: r.approach_slack_max_m,
            time_to_land_s: r.time_to_land_s.filter(|_| landed),
        }
    }

    /// The numeric metrics in [`LANDING_METRIC_NAMES`] order.
    pub fn values(&self) -> [Option<f64>; 13] {
        [
            self.landed,
            self.lateral_error_m,
            self.longitudinal_error_m,
            self.sink_speed_m_s,
            self.relative_speed_m_s,
            self.touchdown_roll_rad,
            self.touchdown_pitch_rad,
            self.touchdown_heading_error_rad,
            self.approach_tension_p50_n,
            self.approach_tension_p95_n,
            self.approach_tension_max_n,
            self.approach_slack_max_m,
            self.time_to_land_s,
        ]
    }
}
