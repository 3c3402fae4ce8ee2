//! [`Recorder`]: the flight metrics accumulated sample by sample, storing only what the
//! percentiles and the pattern's shape need, so that a batch can record every episode as it
//! steps. [`FlightMetrics::from_log`] feeds a mission log through the same code.

use super::pulls::Pulls;
use super::shape::{mean_of, percentile, self_crossings};
use super::turns::SettledTurns;
use super::twist::TwistCounter;
use super::{
    CLIMB_SETTLE_S, CROSSING_PATH_PERIOD_S, END_STOP_MARGIN_M, FREE_TENSION_N, FlightMetrics,
    IMPULSE_THRESHOLD_N, MIN_PATTERN_SAMPLES, SETTLE_AFTER_FIRST_SWITCH_S, STRAIGHT_ROLL_DEG,
    STRAIGHT_ROLL_REF_DEG, SWING_HIGH_SHARE, SWING_LOW_SHARE,
};
use crate::controller::Phase;
use crate::mission::{MissionEvents, MissionParams};
use crate::telemetry::Record;

/// Impulses of a force signal above [`IMPULSE_THRESHOLD_N`]: (start sample, end sample, peak).
#[derive(Debug, Clone, Default)]
struct Impulses {
    open: Option<(usize, f64)>,
    closed: Vec<(usize, usize, f64)>,
}

/// What one sample did to an impulse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Edge {
    Started,
    Ended,
    None,
}

impl Impulses {
    fn push(&mut self, k: usize, force_n: f64) -> Edge {
        match (self.open, force_n > IMPULSE_THRESHOLD_N) {
            (None, true) => {
                self.open = Some((k, force_n.max(0.0)));
                Edge::Started
            }
            (Some((start, peak)), true) => {
                self.open = Some((start, peak.max(force_n)));
                Edge::None
            }
            (Some((start, peak)), false) => {
                self.closed.push((start, k, peak));
                self.open = None;
                Edge::Ended
            }
            (None, false) => Edge::None,
        }
    }

    /// Count, median peak, largest peak and median duration.
    fn figures(&self, dt_s: f64) -> (usize, Option<f64>, Option<f64>, Option<f64>) {
        let peaks: Vec<f64> = self.closed.iter().map(|c| c.2).collect();
        let max = peaks.iter().copied().reduce(f64::max);
        let durations = self
            .closed
            .iter()
            .map(|&(a, b, _)| (b - a) as f64 * dt_s)
            .collect();
        (
            self.closed.len(),
            percentile(peaks, 0.5),
            max,
            percentile(durations, 0.5),
        )
    }
}

/// What the pattern window accumulates.
#[derive(Debug, Clone, Default)]
struct Window {
    start_s: f64,
    n: usize,
    t0_s: f64,
    /// The sample period: the time between the window's first two samples (s).
    dt_s: Option<f64>,
    alt_err_sum: f64,
    alt_err_sq_sum: f64,
    max_drop_m: f64,
    turns: SettledTurns,
    /// theta - theta_ref on the straights away from pulls (deg).
    pitch_errors_straight_deg: Vec<f64>,
    roll_deg: Vec<f64>,
    roll_sq_sum: f64,
    roll_peak_deg: f64,
    aileron_deg: Vec<f64>,
    aileron_sq_sum: f64,
    aileron_within_10: usize,
    aileron_saturated: usize,
    aileron_peak_deg: f64,
    airspeed_err_free: Vec<f64>,
    tension_n: Vec<f64>,
    tension: Impulses,
    spring: Impulses,
    pulls: Pulls,
    /// Full-range winch swings: the reference has been low since the last swing; the count.
    winch_ref_low: bool,
    winch_swings: usize,
    last_target: i8,
    /// The switch points (XY) per new target (index = target code).
    switch_points: [Vec<[f64; 2]>; 2],
    /// Switches to p^II: the cycle boundaries (time, s).
    first_cycle_start_s: Option<f64>,
    last_cycle_start_s: Option<f64>,
    cycles: usize,
    crossings: usize,
    energy_j: f64,
    /// The cycle in progress: its start sample, XY path and propulsive work.
    cycle: Option<(usize, Vec<[f64; 2]>, f64)>,
}

/// The mission's constants that enter the definitions.
#[derive(Debug, Clone, Copy)]
struct Definitions {
    /// R_min of eq. 25 (m).
    min_turn_radius_m: f64,
    /// The low level's aileron limit (deg).
    aileron_saturation_deg: f64,
    /// k / 2 of the tensioner (N/m): the paper's tension reading k x_s / 2.
    half_spring_stiffness_n_m: f64,
    /// Compression that counts as the spring's end stop (m).
    end_stop_m: f64,
    /// The winch law's largest reel-out reference (m/s).
    winch_max_speed_m_s: f64,
}

/// The climb from [`CLIMB_SETTLE_S`] after lift-off to the safe altitude (the controller's
/// climb phase): sums of the climb rate and its square, and the largest pitch.
#[derive(Debug, Clone, Copy, Default)]
struct Climb {
    liftoff_s: Option<f64>,
    n: usize,
    rate_sum: f64,
    rate_sq_sum: f64,
    pitch_max_deg: f64,
}

impl Climb {
    fn push(&mut self, r: &Record) {
        if self.liftoff_s.is_none() && !r.on_slide && r.phase == Phase::Climb.code() {
            self.liftoff_s = Some(r.t_s);
        }
        let settled = self
            .liftoff_s
            .is_some_and(|t| r.t_s >= t + CLIMB_SETTLE_S - 1e-9);
        if settled && r.phase == Phase::Climb.code() {
            let vz = r.velocity_xyz_m_s[2];
            self.n += 1;
            self.rate_sum += vz;
            self.rate_sq_sum += vz * vz;
            self.pitch_max_deg = if self.n == 1 {
                r.pitch_rad.to_degrees()
            } else {
                self.pitch_max_deg.max(r.pitch_rad.to_degrees())
            };
        }
    }

    fn fill(&self, m: &mut FlightMetrics) {
        let Some(mean) = mean_of(self.rate_sum, self.n) else {
            return;
        };
        let var = (self.rate_sq_sum / self.n as f64 - mean * mean).max(0.0);
        m.climb_rate_mean_m_s = Some(mean);
        m.climb_rate_cv = (mean.abs() > 1e-9).then(|| var.sqrt() / mean.abs());
        m.climb_pitch_max_deg = Some(self.pitch_max_deg);
    }
}

/// The flight metrics of one flight, fed one telemetry record per 50 Hz sample in time order.
#[derive(Debug, Clone)]
pub struct Recorder {
    defs: Definitions,
    n: usize,
    t_first_s: f64,
    t_last_s: f64,
    tension_sum: f64,
    tension: Vec<f64>,
    tension_peak_n: f64,
    tether_out_max_m: f64,
    tether_length_max_m: f64,
    distance_max_m: f64,
    slack_sum: f64,
    slack_max_m: f64,
    /// The twist at the launch, to restart from on [`Recorder::clear`].
    twist_at_launch: TwistCounter,
    twist: TwistCounter,
    climb: Climb,
    window: Option<Window>,
}

impl Recorder {
    /// A recorder for flights of the mission `params` (its turn radius, aileron limit and
    /// tensioner stiffness enter the definitions).
    pub fn new(params: &MissionParams) -> Self {
        let gs = &params.sim.ground_station;
        let twist_at_launch = TwistCounter::new(params.sim.takeoff_course_rad);
        Self {
            defs: Definitions {
                min_turn_radius_m: params.controller.high.min_turn_radius_m,
                aileron_saturation_deg: params.controller.low.aileron_limits_rad[1]
                    .abs()
                    .to_degrees(),
                half_spring_stiffness_n_m: 0.5 * gs.tensioner.stiffness_n_m,
                end_stop_m: gs.tensioner.travel_m - END_STOP_MARGIN_M,
                winch_max_speed_m_s: gs.control.max_speed_m_s,
            },
            n: 0,
            t_first_s: 0.0,
            t_last_s: 0.0,
            tension_sum: -0.0,
            tension: Vec::new(),
            tension_peak_n: 0.0,
            tether_out_max_m: 0.0,
            tether_length_max_m: 0.0,
            distance_max_m: 0.0,
            slack_sum: -0.0,
            slack_max_m: 0.0,
            twist_at_launch,
            twist: twist_at_launch,
            climb: Climb::default(),
            window: None,
        }
    }

    /// Back to no samples, keeping the allocated storage.
    pub fn clear(&mut self) {
        self.n = 0;
        self.tension_sum = -0.0;
        self.tension.clear();
        self.tension_peak_n = 0.0;
        self.tether_out_max_m = 0.0;
        self.tether_length_max_m = 0.0;
        self.distance_max_m = 0.0;
        self.slack_sum = -0.0;
        self.slack_max_m = 0.0;
        self.twist = self.twist_at_launch;
        self.climb = Climb::default();
        self.window = None;
    }

    /// The first target switch happened at `t_s`: the pattern window starts
    /// [`SETTLE_AFTER_FIRST_SWITCH_S`] later. Later calls are ignored.
    pub fn note_first_switch(&mut self, t_s: f64) {
        if self.window.is_none() {
            self.window = Some(Window {
                start_s: t_s + SETTLE_AFTER_FIRST_SWITCH_S,
                alt_err_sum: -0.0,
                alt_err_sq_sum: -0.0,
                roll_sq_sum: -0.0,
                aileron_sq_sum: -0.0,
                ..Window::default()
            });
        }
    }

    /// One sample.
    pub fn push(&mut self, r: &Record) {
        if self.n == 0 {
            self.t_first_s = r.t_s;
        }
        self.n += 1;
        self.t_last_s = r.t_s;
        self.tension_sum += r.tether_tension_n;
        self.tension.push(r.tether_tension_n);
        self.tension_peak_n = self.tension_peak_n.max(r.tether_tension_n);
        self.tether_out_max_m = self.tether_out_max_m.max(r.tether_out_m);
        self.tether_length_max_m = self.tether_length_max_m.max(r.tether_length_m);
        self.distance_max_m = self.distance_max_m.max(r.distance_m);
        self.slack_sum += r.slack_length_m;
        self.slack_max_m = self.slack_max_m.max(r.slack_length_m);
        self.twist.push(r.yaw_rad);
        self.climb.push(r);
        let defs = self.defs;
        if let Some(w) = self.window.as_mut().filter(|w| r.t_s >= w.start_s) {
            w.push(r, &defs);
        }
    }

    /// The metrics of the samples so far, with the flight's `events` (the plant's and the
    /// guidance's).
    pub fn metrics(&self, events: &MissionEvents) -> FlightMetrics {
        let ev = &events.plant;
        let mut m = FlightMetrics {
            liftoff_s: ev.liftoff_s,
            liftoff_slide_travel_m: ev.liftoff_slide_travel_m,
            safe_altitude_s: events.safe_altitude_s,
            figure_eight_s: events.figure_eight_s,
            crashed: ev.crash_s.is_some(),
            stalled: ev.stall_s.is_some(),
            stall_duration_s: ev.stall_duration_s,
            stall_longest_s: ev.stall_longest_s,
            tether_limit_reached: ev.tether_limit_s.is_some(),
            duration_s: if self.n > 0 {
                self.t_last_s - self.t_first_s
            } else {
                0.0
            },
            tension_mean_n: mean_of(self.tension_sum, self.n),
            tension_p95_n: percentile(self.tension.clone(), 0.95),
            tension_peak_n: self.tension_peak_n,
            tether_out_max_m: self.tether_out_max_m,
            tether_length_max_m: self.tether_length_max_m,
            distance_max_m: self.distance_max_m,
            slack_mean_m: mean_of(self.slack_sum, self.n),
            slack_max_m: self.slack_max_m,
            twist_net_turns: self.twist.turns(),
            twist_max_abs_turns: self.twist.max_abs_turns(),
            ..FlightMetrics::default()
        };
        self.climb.fill(&mut m);
        if let Some(w) = self.window.as_ref().filter(|w| w.n >= MIN_PATTERN_SAMPLES) {
            w.fill(&mut m);
        }
        m
    }
}

impl Window {
    fn push(&mut self, r: &Record, defs: &Definitions) {
        let k = self.n;
        match k {
            0 => self.t0_s = r.t_s,
            1 => self.dt_s = Some(r.t_s - self.t0_s),
            _ => {}
        }
        self.n += 1;

        let e = r.position_xyz_m[2] - r.altitude_ref_m;
        self.alt_err_sum += e;
        self.alt_err_sq_sum += e * e;
        self.max_drop_m = self.max_drop_m.max(-e);

        let roll_deg = r.roll_rad.abs().to_degrees();
        self.turns.push(r, defs.min_turn_radius_m);
        if r.roll_ref_rad.abs() < STRAIGHT_ROLL_REF_DEG.to_radians()
            && roll_deg < STRAIGHT_ROLL_DEG
            && r.tether_tension_n < FREE_TENSION_N
            && r.pitch_ref_rad.is_finite()
        {
            self.pitch_errors_straight_deg
                .push((r.pitch_rad - r.pitch_ref_rad).to_degrees());
        }
        self.roll_deg.push(roll_deg);
        self.roll_sq_sum += roll_deg * roll_deg;
        self.roll_peak_deg = self.roll_peak_deg.max(roll_deg);

        let ail = r.aileron_rad.abs().to_degrees();
        self.aileron_deg.push(ail);
        self.aileron_sq_sum += ail * ail;
        self.aileron_within_10 += usize::from(ail <= 10.0);
        self.aileron_saturated += usize::from(ail >= 0.99 * defs.aileron_saturation_deg);
        self.aileron_peak_deg = self.aileron_peak_deg.max(ail);

        if r.tether_tension_n < FREE_TENSION_N && r.airspeed_ref_m_s.is_finite() {
            self.airspeed_err_free
                .push((r.airspeed_m_s - r.airspeed_ref_m_s).abs());
        }
        self.tension_n.push(r.tether_tension_n);
        self.tension.push(k, r.tether_tension_n);
        let edge = self
            .spring
            .push(k, defs.half_spring_stiffness_n_m * r.spring_compression_m);
        self.pulls.push(
            r,
            edge == Edge::Started,
            edge == Edge::Ended,
            defs.end_stop_m,
        );
        let v_max = defs.winch_max_speed_m_s;
        if r.winch_speed_ref_m_s <= SWING_LOW_SHARE * v_max {
            self.winch_ref_low = true;
        } else if r.winch_speed_ref_m_s >= SWING_HIGH_SHARE * v_max && self.winch_ref_low {
            self.winch_swings += 1;
            self.winch_ref_low = false;
        }

        let xy = [r.position_xyz_m[0], r.position_xyz_m[1]];
        let switched = k > 0 && r.active_target != self.last_target;
        self.last_target = r.active_target;
        if switched
            && let Some(points) = usize::try_from(r.active_target)
                .ok()
                .and_then(|i| self.switch_points.get_mut(i))
        {
            points.push(xy);
        }
        if switched && r.active_target == 1 {
            if let Some((_, path, energy)) = self.cycle.take() {
                self.cycles += 1;
                self.crossings += self_crossings(&path);
                self.energy_j += energy;
                self.last_cycle_start_s = Some(r.t_s);
            } else {
                self.first_cycle_start_s = Some(r.t_s);
            }
            self.cycle = Some((k, Vec::new(), 0.0));
        }
        let dt = self.dt_s.unwrap_or(0.0);
        if let Some((start, path, energy)) = self.cycle.as_mut() {
            let stride = ((CROSSING_PATH_PERIOD_S / dt).round() as usize).max(1);
            if (k - *start).is_multiple_of(stride) {
                path.push(xy);
            }
            *energy += r.thrust_n.max(0.0) * r.airspeed_m_s.max(0.0) * dt;
        }
    }

    fn fill(&self, m: &mut FlightMetrics) {
        let n = self.n as f64;
        let dt = self.dt_s.unwrap_or(0.0);
        m.window_start_s = Some(self.start_s);
        m.altitude_mean_error_m = mean_of(self.alt_err_sum, self.n);
        m.altitude_rms_error_m = mean_of(self.alt_err_sq_sum, self.n).map(f64::sqrt);
        m.altitude_max_drop_m = Some(self.max_drop_m);
        let turns = self.turns.finished();
        m.turn_count = turns.plateaus_deg.len();
        m.turn_bank_plateau_deg = percentile(turns.plateaus_deg.clone(), 0.5);
        m.turn_bank_plateau_max_deg = turns.plateaus_deg.iter().copied().reduce(f64::max);
        m.pitch_error_turn_deg = percentile(turns.pitch_errors_deg, 0.5);
        m.pitch_error_straight_deg = percentile(self.pitch_errors_straight_deg.clone(), 0.5);
        m.roll_rms_deg = mean_of(self.roll_sq_sum, self.n).map(f64::sqrt);
        m.roll_p95_deg = percentile(self.roll_deg.clone(), 0.95);
        m.roll_peak_deg = Some(self.roll_peak_deg);
        m.aileron_within_10deg_share = Some(self.aileron_within_10 as f64 / n);
        m.aileron_rms_deg = mean_of(self.aileron_sq_sum, self.n).map(f64::sqrt);
        m.aileron_saturated_share = Some(self.aileron_saturated as f64 / n);
        m.aileron_peak_deg = Some(self.aileron_peak_deg);
        m.aileron_p99_deg = percentile(self.aileron_deg.clone(), 0.99);
        m.airspeed_error_free_median_m_s = percentile(self.airspeed_err_free.clone(), 0.5);
        (
            m.impulse_count,
            m.impulse_peak_median_n,
            m.impulse_peak_max_n,
            m.impulse_duration_median_s,
        ) = self.tension.figures(dt);
        (
            m.spring_impulse_count,
            m.spring_impulse_peak_median_n,
            m.spring_impulse_peak_max_n,
            m.spring_impulse_duration_median_s,
        ) = self.spring.figures(dt);
        let pulls = self.pulls.finished();
        let pull_count = pulls.tension_peaks_n.len();
        m.spring_end_stop_share =
            (pull_count > 0).then(|| pulls.end_stop_count as f64 / pull_count as f64);
        m.pull_tension_peak_p90_n = percentile(pulls.tension_peaks_n, 0.9);
        m.pull_airspeed_dip_p90_m_s = percentile(pulls.airspeed_dips_m_s.clone(), 0.9);
        m.pull_airspeed_dip_max_m_s = pulls.airspeed_dips_m_s.iter().copied().reduce(f64::max);
        m.tension_settled_p99_n = percentile(self.tension_n.clone(), 0.99);
        m.winch_full_swings_per_min = Some(60.0 * self.winch_swings as f64 / (n * dt));
        m.cycles = self.cycles;
        if self.cycles > 0 {
            let c = self.cycles as f64;
            m.crossings_per_cycle = Some(self.crossings as f64 / c);
            m.thrust_energy_per_cycle_j = Some(self.energy_j / c);
            if let (Some(a), Some(b)) = (self.first_cycle_start_s, self.last_cycle_start_s) {
                m.cycles_per_min = Some(60.0 * c / (b - a));
            }
        }
        let spread = |pts: &[[f64; 2]]| {
            if pts.len() < 2 {
                return None;
            }
            let len = pts.len() as f64;
            let c = [
                pts.iter().map(|p| p[0]).sum::<f64>() / len,
                pts.iter().map(|p| p[1]).sum::<f64>() / len,
            ];
            let sq: f64 = pts
                .iter()
                .map(|p| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2))
                .sum();
            Some((sq / len).sqrt())
        };
        m.turn_point_spread_m = match (
            spread(&self.switch_points[0]),
            spread(&self.switch_points[1]),
        ) {
            (Some(a), Some(b)) => Some(0.5 * (a + b)),
            (a, b) => a.or(b),
        };
    }
}
