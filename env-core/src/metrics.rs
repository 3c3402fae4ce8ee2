//! Flight figures of a recorded mission, the ones the paper reports (Sec. IV-B): lift-off
//! travel, altitude tracking and drops, roll in the turns, aileron use, airspeed error away from
//! tether pulls, tether force impulses, and the shape of the pattern (self-crossings per cycle,
//! spread of the turn points).

use crate::mission::{MissionLog, MissionRecord};
use serde::{Deserialize, Serialize};

/// Settling time after the first target switch before the "steady pattern" figures (s): the
/// paper's figures are read on the settled pattern (e.g. 45-60 s in Fig. 12).
pub const SETTLE_AFTER_FIRST_SWITCH_S: f64 = 10.0;
/// Tension below which the aircraft counts as "away from tether pulls" (N).
pub const FREE_TENSION_N: f64 = 1.0;
/// Tension above which a force impulse starts (N); it ends when the tension falls below it.
pub const IMPULSE_THRESHOLD_N: f64 = 1.5;

/// The figures of one flight. Fields are `None` where the flight did not get far enough.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FlightMetrics {
    pub liftoff_s: Option<f64>,
    pub liftoff_slide_travel_m: Option<f64>,
    pub safe_altitude_s: Option<f64>,
    pub figure_eight_s: Option<f64>,
    pub crashed: bool,
    pub stalled: bool,
    /// Total time past the stall in flight (s).
    pub stall_duration_s: f64,
    pub tether_limit_reached: bool,
    /// Start of the window of the steady-pattern figures (s).
    pub window_start_s: Option<f64>,
    /// Altitude error Z - Z_ref over the window: mean, RMS and the largest drop below (m).
    pub altitude_mean_error_m: Option<f64>,
    pub altitude_rms_error_m: Option<f64>,
    pub altitude_max_drop_m: Option<f64>,
    /// Mean |roll| (deg) while the roll reference sits at the eq. 25 bound (the turns), and the
    /// 95th percentile of |roll| over the window.
    pub turn_roll_mean_deg: Option<f64>,
    pub roll_p95_deg: Option<f64>,
    /// Aileron: share of the window within 10 deg, 99th percentile and peak |u_phi| (deg), share
    /// at the saturation.
    pub aileron_within_10deg_share: Option<f64>,
    pub aileron_p99_deg: Option<f64>,
    pub aileron_peak_deg: Option<f64>,
    pub aileron_saturated_share: Option<f64>,
    /// Median |v_a - v_ref| with the tether below FREE_TENSION_N (m/s).
    pub airspeed_error_free_median_m_s: Option<f64>,
    /// Tether force impulses over the window: count, median and largest peak (N), median
    /// duration (s).
    pub impulse_count: usize,
    pub impulse_peak_median_n: Option<f64>,
    pub impulse_peak_max_n: Option<f64>,
    pub impulse_duration_median_s: Option<f64>,
    pub tension_peak_n: f64,
    /// The same impulses seen as the paper measures them: the spring compression scaled by
    /// k / 2 (Sec. II-C), which cannot exceed k x_max / 2 = 9.6 N. Median and largest peak (N),
    /// median duration (s), count.
    pub spring_impulse_count: usize,
    pub spring_impulse_peak_median_n: Option<f64>,
    pub spring_impulse_peak_max_n: Option<f64>,
    pub spring_impulse_duration_median_s: Option<f64>,
    /// Figure-of-eight cycles completed in the window, and self-crossings of the XY path per
    /// cycle (1 for an eight, 0 for an oval).
    pub cycles: usize,
    pub crossings_per_cycle: Option<f64>,
    /// Spread (RMS distance to their mean) of the XY points where the target switches, across
    /// cycles (m): how periodic the pattern is.
    pub turn_point_spread_m: Option<f64>,
    /// Longest tether paid out (m), largest distance from the station (m), largest slack (m).
    pub tether_out_max_m: f64,
    pub distance_max_m: f64,
    pub slack_max_m: f64,
}

fn percentile(mut v: Vec<f64>, q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let idx = ((v.len() - 1) as f64 * q).round() as usize;
    Some(v[idx])
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Do segments ab and cd properly intersect?
fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Self-crossings of a polyline (non-adjacent segments only).
pub fn self_crossings(path: &[[f64; 2]]) -> usize {
    let n = path.len();
    let mut count = 0;
    for i in 0..n.saturating_sub(1) {
        for j in (i + 2)..n.saturating_sub(1) {
            if segments_cross(path[i], path[i + 1], path[j], path[j + 1]) {
                count += 1;
            }
        }
    }
    count
}

/// Impulses (start index, end index) of a force signal above the threshold.
fn impulses(force_n: &[f64]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, f) in force_n.iter().enumerate() {
        match (start, *f > IMPULSE_THRESHOLD_N) {
            (None, true) => start = Some(i),
            (Some(s), false) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// Count, median peak, largest peak and median duration of a force signal's impulses.
fn impulse_figures(force_n: &[f64], dt_s: f64) -> (usize, Option<f64>, Option<f64>, Option<f64>) {
    let imp = impulses(force_n);
    let peaks: Vec<f64> = imp
        .iter()
        .map(|&(a, b)| force_n[a..b].iter().copied().fold(0.0, f64::max))
        .collect();
    let max = peaks.iter().copied().reduce(f64::max);
    let durations = imp.iter().map(|&(a, b)| (b - a) as f64 * dt_s).collect();
    (
        imp.len(),
        percentile(peaks, 0.5),
        max,
        percentile(durations, 0.5),
    )
}

impl FlightMetrics {
    /// Computes the figures of a recorded mission.
    pub fn from_log(log: &MissionLog) -> Self {
        let rec = &log.records;
        let ev = &log.events;
        let mut m = FlightMetrics {
            liftoff_s: ev.plant.liftoff_s,
            liftoff_slide_travel_m: ev.plant.liftoff_slide_travel_m,
            safe_altitude_s: ev.safe_altitude_s,
            figure_eight_s: ev.figure_eight_s,
            crashed: ev.plant.crash_s.is_some(),
            stalled: ev.plant.stall_s.is_some(),
            stall_duration_s: ev.plant.stall_duration_s,
            tether_limit_reached: ev.plant.tether_limit_s.is_some(),
            tension_peak_n: rec.iter().map(|r| r.tether_tension_n).fold(0.0, f64::max),
            tether_out_max_m: rec.iter().map(|r| r.tether_out_m).fold(0.0, f64::max),
            distance_max_m: rec.iter().map(|r| r.distance_m).fold(0.0, f64::max),
            slack_max_m: rec.iter().map(|r| r.slack_length_m).fold(0.0, f64::max),
            ..Default::default()
        };
        let Some(first_switch) = ev.figure_eight_s else {
            return m;
        };
        let start = first_switch + SETTLE_AFTER_FIRST_SWITCH_S;
        let w: Vec<&MissionRecord> = rec.iter().filter(|r| r.t_s >= start).collect();
        if w.len() < 50 {
            return m;
        }
        m.window_start_s = Some(start);
        let dt = w[1].t_s - w[0].t_s;

        let alt_err: Vec<f64> = w
            .iter()
            .map(|r| r.position_xyz_m[2] - r.altitude_ref_m)
            .collect();
        m.altitude_mean_error_m = mean(&alt_err);
        m.altitude_rms_error_m =
            mean(&alt_err.iter().map(|e| e * e).collect::<Vec<_>>()).map(f64::sqrt);
        m.altitude_max_drop_m = Some(alt_err.iter().map(|e| -e).fold(0.0, f64::max));

        let r_min = log.params.controller.high.min_turn_radius_m;
        let turn_roll: Vec<f64> = w
            .iter()
            .filter(|r| {
                let v2: f64 = r.velocity_xyz_m_s.iter().map(|v| v * v).sum();
                r.roll_ref_rad.abs() >= 0.98 * v2 / (crate::frames::G_M_S2 * r_min)
            })
            .map(|r| r.roll_rad.abs().to_degrees())
            .collect();
        m.turn_roll_mean_deg = mean(&turn_roll);
        m.roll_p95_deg = percentile(
            w.iter().map(|r| r.roll_rad.abs().to_degrees()).collect(),
            0.95,
        );

        let ail: Vec<f64> = w.iter().map(|r| r.aileron_rad.abs().to_degrees()).collect();
        let n = ail.len() as f64;
        m.aileron_within_10deg_share = Some(ail.iter().filter(|a| **a <= 10.0).count() as f64 / n);
        let sat = log.params.controller.low.aileron_limits_rad[1]
            .abs()
            .to_degrees();
        m.aileron_saturated_share =
            Some(ail.iter().filter(|a| **a >= 0.99 * sat).count() as f64 / n);
        m.aileron_peak_deg = Some(ail.iter().copied().fold(0.0, f64::max));
        m.aileron_p99_deg = percentile(ail, 0.99);

        m.airspeed_error_free_median_m_s = percentile(
            w.iter()
                .filter(|r| r.tether_tension_n < FREE_TENSION_N)
                .map(|r| (r.airspeed_m_s - r.airspeed_ref_m_s).abs())
                .collect(),
            0.5,
        );

        let tension: Vec<f64> = w.iter().map(|r| r.tether_tension_n).collect();
        let (n, peak_median, peak_max, duration_median) = impulse_figures(&tension, dt);
        (
            m.impulse_count,
            m.impulse_peak_median_n,
            m.impulse_peak_max_n,
            m.impulse_duration_median_s,
        ) = (n, peak_median, peak_max, duration_median);
        let half_k = 0.5 * log.params.sim.ground_station.tensioner.stiffness_n_m;
        let spring: Vec<f64> = w.iter().map(|r| half_k * r.spring_compression_m).collect();
        let (n, peak_median, peak_max, duration_median) = impulse_figures(&spring, dt);
        (
            m.spring_impulse_count,
            m.spring_impulse_peak_median_n,
            m.spring_impulse_peak_max_n,
            m.spring_impulse_duration_median_s,
        ) = (n, peak_median, peak_max, duration_median);

        // Cycles: from one switch to p^II to the next one.
        let switches: Vec<usize> = (1..w.len())
            .filter(|&i| w[i].active_target != w[i - 1].active_target)
            .collect();
        let to_second: Vec<usize> = switches
            .iter()
            .copied()
            .filter(|&i| w[i].active_target == 1)
            .collect();
        m.cycles = to_second.len().saturating_sub(1);
        if m.cycles > 0 {
            let stride = ((0.1 / dt).round() as usize).max(1);
            let crossings: usize = to_second
                .windows(2)
                .map(|c| {
                    let path: Vec<[f64; 2]> = w[c[0]..c[1]]
                        .iter()
                        .step_by(stride)
                        .map(|r| [r.position_xyz_m[0], r.position_xyz_m[1]])
                        .collect();
                    self_crossings(&path)
                })
                .sum();
            m.crossings_per_cycle = Some(crossings as f64 / m.cycles as f64);
        }
        let spread = |target: i8| {
            let pts: Vec<[f64; 2]> = switches
                .iter()
                .filter(|&&i| w[i].active_target == target)
                .map(|&i| [w[i].position_xyz_m[0], w[i].position_xyz_m[1]])
                .collect();
            if pts.len() < 2 {
                return None;
            }
            let c = [
                pts.iter().map(|p| p[0]).sum::<f64>() / pts.len() as f64,
                pts.iter().map(|p| p[1]).sum::<f64>() / pts.len() as f64,
            ];
            mean(
                &pts.iter()
                    .map(|p| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2))
                    .collect::<Vec<_>>(),
            )
            .map(f64::sqrt)
        };
        m.turn_point_spread_m = match (spread(0), spread(1)) {
            (Some(a), Some(b)) => Some(0.5 * (a + b)),
            (a, b) => a.or(b),
        };
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_eight_crosses_itself_once_and_an_oval_never() {
        // One lap of a lemniscate, started away from its crossing point.
        let eight: Vec<[f64; 2]> = (0..=200)
            .map(|i| {
                let t = 0.3 + i as f64 / 200.0 * 2.0 * std::f64::consts::PI;
                [30.0 * t.sin(), 15.0 * (2.0 * t).sin()]
            })
            .collect();
        assert_eq!(self_crossings(&eight), 1);
        let oval: Vec<[f64; 2]> = (0..200)
            .map(|i| {
                let t = i as f64 / 200.0 * 2.0 * std::f64::consts::PI;
                [30.0 * t.cos(), 15.0 * t.sin()]
            })
            .collect();
        assert_eq!(self_crossings(&oval), 0);
    }

    /// 70 s of a hand-made pattern at 50 Hz: a lemniscate of period 10 s, the altitude swinging
    /// 3 m around 50 m, a 5 N, 0.5 s tether pull every 10 s, the active target switching at each
    /// end of the eight.
    fn hand_made_log() -> MissionLog {
        use crate::mission::{MissionEvents, MissionParams};
        let dt = 0.02;
        let records = (0..3500)
            .map(|k| {
                let t = k as f64 * dt;
                let w = 2.0 * std::f64::consts::PI / 10.0;
                let phase_in_cycle = (t % 10.0) / 10.0;
                MissionRecord {
                    t_s: t,
                    position_xyz_m: [
                        30.0 * (w * t).sin(),
                        45.0 + 15.0 * (2.0 * w * t).sin(),
                        50.0 + 3.0 * (w * t).sin(),
                    ],
                    velocity_xyz_m_s: [13.0, 0.0, 0.0],
                    altitude_ref_m: 50.0,
                    tether_tension_n: if (2.0..2.5).contains(&(t % 10.0)) {
                        5.0
                    } else {
                        0.0
                    },
                    // p^II after passing X = +30 (quarter cycle), p^I after X = -30.
                    active_target: if (0.25..0.75).contains(&phase_in_cycle) {
                        1
                    } else {
                        0
                    },
                    ..Default::default()
                }
            })
            .collect();
        let events = MissionEvents {
            figure_eight_s: Some(0.0),
            ..Default::default()
        };
        MissionLog {
            records,
            events,
            params: MissionParams::default(),
            seed: 0,
        }
    }

    #[test]
    fn figures_of_a_hand_made_pattern_have_the_known_values() {
        let m = FlightMetrics::from_log(&hand_made_log());
        assert_eq!(m.window_start_s, Some(SETTLE_AFTER_FIRST_SWITCH_S));
        // 3 sin: RMS 3 / sqrt(2), mean 0, largest drop 3 m (over whole periods).
        assert!(
            (m.altitude_rms_error_m.unwrap() - 3.0 / 2f64.sqrt()).abs() < 1e-3,
            "{:?}",
            m.altitude_rms_error_m
        );
        assert!(m.altitude_mean_error_m.unwrap().abs() < 1e-3);
        assert!((m.altitude_max_drop_m.unwrap() - 3.0).abs() < 1e-3);
        // Six pulls in the 60 s window, 5 N, 0.5 s each.
        assert_eq!(m.impulse_count, 6);
        assert_eq!(m.impulse_peak_max_n, Some(5.0));
        assert!((m.impulse_duration_median_s.unwrap() - 0.5).abs() < 0.021);
        // One switch to p^II per 10 s: six in the window, five whole cycles, one crossing each.
        assert_eq!(m.cycles, 5);
        assert_eq!(m.crossings_per_cycle, Some(1.0));
        // The pattern repeats exactly: the turn points do not spread.
        assert!(m.turn_point_spread_m.unwrap() < 1e-6);
    }

    #[test]
    fn percentile_and_mean() {
        assert_eq!(percentile(vec![3.0, 1.0, 2.0], 0.5), Some(2.0));
        assert_eq!(percentile(vec![], 0.5), None);
        assert_eq!(mean(&[1.0, 3.0]), Some(2.0));
    }
}
