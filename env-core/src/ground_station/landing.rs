//! The ground station's landing mode (issue 17): the winch reels in under a tension law, and the
//! slide runs back along the rails to meet the aircraft and catch it on its cradle
//! (docs/model.md, "Ground station in landing mode").
//!
//! The mode is entered on one command, the landing order that the aircraft receives at the same
//! moment (the only communication: the station measures, as in the paper's decoupled design,
//! its spring, its line and its slide, never the aircraft).
//!
//! Winch: a PI law on the spring compression x_s around x_ref = 2 T_ref / k (the tension T_ref
//! "slight", after Nguyen-Van et al. 2016, arXiv 1510.01088), in place of the spring-zone law:
//!
//! ```text
//! e = x_s - x_ref,  v_ref = sat(K_p e + I),  I(k) = sat(I(k-1) + Ts K_i e)     (line, m/s)
//! ```
//!
//! Quasi-statically the free line follows the distance d to the aircraft, so
//! 2 x_s' = d' - L_out' + s': the spring integrates the mismatch between the aircraft's radial
//! speed and the reel speed with gain 1/2. The proportional part closes that integrator with the
//! bandwidth K_p / 2; the integral part removes the steady error of a constant approach speed
//! (without it, 10 m/s of reel-in would leave e = 10 / K_p, beyond the spring's travel).
//!
//! Slide (the catch): it first moves to `wait_position_m` near the rails' end, where the
//! aircraft arrives (it approaches toward the station, along the rails' reversed course); when
//! the free line is shorter than `engage_length_m` it follows the aircraft by the line:
//!
//! ```text
//! v_air = L_free' + s'                 the aircraft's speed along the rails (taut line along them)
//! s'_ref = v_air + K_L (L_free - L_target)
//! ```
//!
//! which drives the free line to the length it has with the aircraft on the cradle, i.e. the
//! cradle under the aircraft, moving with it. With `catch_on_link` the aircraft's distance from
//! the pulley and its rate, sent over the landing link, take the free line's place (under slack
//! the free line is longer than the distance). The reference is bounded so that the slide can
//! always brake to rest within the rails at its braking deceleration. When the latch closes the
//! slide brakes to rest at that deceleration and holds there.

use serde::{Deserialize, Serialize};

use super::slide::{Slide, SlideParams};
use crate::error::{ParamError, check_positive, check_range};

/// Which end of the rails the final approach comes over: the course of the final.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RailsApproach {
    /// Over the winch and the rails' start, on the take-off course, the slide catching the
    /// aircraft running forward as at the launch: into the wind the rails are laid against
    /// (the paper's front wind, Sec. IV-B, is a head wind on this final).
    #[default]
    TakeoffCourse,
    /// Over the rails' end toward the winch, on the take-off course reversed, the slide
    /// running back toward the winch: the paper's front wind is a tail wind on this final.
    RailsEnd,
}

impl RailsApproach {
    /// +1 when the final flies against the rails' direction (toward the winch), -1 along it.
    pub fn sign(self) -> f64 {
        match self {
            RailsApproach::RailsEnd => 1.0,
            RailsApproach::TakeoffCourse => -1.0,
        }
    }

    /// The course of the final for the take-off course `takeoff_course_rad` (rad).
    pub fn final_course_rad(self, takeoff_course_rad: f64) -> f64 {
        crate::frames::wrap_pi(match self {
            RailsApproach::RailsEnd => takeoff_course_rad + std::f64::consts::PI,
            RailsApproach::TakeoffCourse => takeoff_course_rad,
        })
    }
}

/// Parameters of the landing mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LandingStationParams {
    /// Line tension T_ref the winch keeps with a long line, beyond `far_length_m` (N). [EST:
    /// "a slight tension" (arXiv 1510.01088); 2 N is a sixth of the glider's weight and
    /// inside zone b of the take-off law (1.5-3 N); measured: 0.6 N let the catenary's sag
    /// ratchet the line out to its 150 m on the outbound leg] (default: 2.0)
    pub tension_n: f64,
    /// Line tension near the station, below `near_length_m` (N), reached linearly from
    /// `tension_n` between the two lengths. [DERIVED: toward the station the line pulls the
    /// aircraft forward, so its steepest steady descent without thrust is
    /// sin(gamma) = (D - T) / W; with D = 1.6 N and W = 11.8 N a 4.6 degree glide path
    /// leaves T <= 0.65 N; measured: 1.2 N at 40 m held the glider 2 m above the path at
    /// 12.6 m/s without thrust] (default: 0.4)
    pub near_tension_n: f64,
    /// Free line length below which the near tension holds (m). [DERIVED: the glide path's
    /// length, 68 m from the approach altitude] (default: 70)
    pub near_length_m: f64,
    /// Free line length beyond which `tension_n` holds (m). [EST: beyond the turn-in point's
    /// 94 m, where the turn onto the axis must not leave slack] (default: 110)
    pub far_length_m: f64,
    /// Proportional gain K_p of the tension law (m/s of line per m of spring) (1/s).
    /// [DERIVED: the spring-speed loop's bandwidth K_p / 2 = 10 rad/s, below the carriage's
    /// 24 rad/s mode] (default: 20)
    pub tension_kp_1_s: f64,
    /// Integral gain K_i of the tension law (1/s^2). [DERIVED: the PI zero at K_i / K_p =
    /// 5 rad/s, half the bandwidth] (default: 100)
    pub tension_ki_1_s2: f64,
    /// Reel-in authority on the slack side at zero compression: the integral's rate
    /// (m/s^2). [EST, measured: with the tension side's K_i the reel-in ramps at K_i x_ref,
    /// 2-7 m/s^2, slower than the radial speed turns in the turn onto the axis (about
    /// 5 m/s^2), and 40 m of slack built up; the paper's zone a scales the same way, by
    /// xbar] (default: 30)
    pub slack_accel_m_s2: f64,
    /// The proportional part on the slack side at zero compression (m/s). [EST] (default: 3)
    pub slack_speed_m_s: f64,
    /// Slowest (fastest reel-in) line speed of the tension law, negative (m/s). [EST,
    /// measured: the aircraft closes at 10-13 m/s; at -18 m/s the slack left by a turn ended
    /// against a winch 7 m/s faster than the aircraft, which the spring's 0.64 m of line cannot
    /// absorb: an 845 N snap] (default: -14)
    pub min_speed_m_s: f64,
    /// Fastest reel-out line speed of the tension law (m/s). [EST: the flight law's 20 m/s]
    /// (default: 20)
    pub max_speed_m_s: f64,
    /// Which end of the rails the final comes over (see [`RailsApproach`]). [DERIVED,
    /// measured: over the rails' end the paper's front wind is a tail wind, 13-14 m/s over the
    /// ground at the deck, and the slide's drive tops out at 10.4 m/s (Table I's 208 rad/s on
    /// the 0.05 m pulley) with the latch taking 3 m/s more: 13 of 30 front-wind cycles touched
    /// down and ran off the rails unlatched; on the take-off course the same wind takes 3-4 m/s
    /// off (9.5 m/s over the ground at the deck), docs/controller.md] (default: takeoff_course)
    pub approach: RailsApproach,
    /// Rails the catch has ahead of the waiting slide (m): the slide waits this far from the
    /// end of the rails it runs toward, i.e. at slide travel `wait_position_m` for the final
    /// over the rails' end and `rail_length_m - wait_position_m` on the take-off course.
    /// [EST: 0.3 m from the rails' approach end, so that the catch has 4.2 m of rails]
    /// (default: 4.2)
    pub wait_position_m: f64,
    /// Speed at which the slide moves to its waiting position (m/s). [EST, measured: the hold
    /// law's own 12 m/s over the 1.2 m from the launch's stop paid out the line's ground path
    /// faster than the tension law reels, a 150 N snap; at 0.5 m/s the tension law absorbs it]
    /// (default: 0.5)
    pub reposition_speed_m_s: f64,
    /// Free line length below which the slide starts to follow the aircraft (m). [DERIVED: the
    /// slide needs about 1.3 m to match 10 m/s at 40 m/s^2] (default: 4.0)
    pub engage_length_m: f64,
    /// Free line length the catch drives to (m): the line from the slide pulley to the
    /// aircraft just above the cradle. [DERIVED: the cradle's 0.1 m forward and 0.25 m up, plus
    /// 0.05 m of height] (default: 0.32)
    pub target_length_m: f64,
    /// Gain K_L of the catch on the line length (1/s). [EST: a 0.2 s approach to the cradle,
    /// slow against the drive's 7.5 ms speed loop] (default: 5)
    pub catch_gain_1_s: f64,
    /// Margin kept from each rail end when braking (m). [EST] (default: 0.1)
    pub end_margin_m: f64,
    /// The catch follows the aircraft by its distance from the slide's pulley and that
    /// distance's rate, sent over the landing link (the link that carries the landing order),
    /// instead of by the free line's length and rate. [EST, measured: in the front wind's tail
    /// wind the winch at `min_speed_m_s` leaves 4-14 m of slack in the final, the free line
    /// overstates the distance by as much, and the slide started too late in 14 of 30 landings
    /// (touchdown past the cradle, the slide at rest)] (default: true)
    pub catch_on_link: bool,
    /// The tension law adds the aircraft's radial speed d', sent over the landing link, and the
    /// slide's speed s' (the ground path's rate) as a feed-forward: v_ref = d' + s' + K_p e + I,
    /// so that the PI trims the tension instead of
    /// carrying the approach speed (the coordinated law's structure, docs/controller.md). [EST,
    /// measured: on the take-off course the legs before the final fly toward the station and
    /// away from it again; without the feed-forward the slack of the inbound leg ended against
    /// a winch still reeling in at 10 m/s while the aircraft flew away, a snap that stalled it
    /// (calm air, 30 of 30 cycles lost before the final); with the feed-forward every cycle
    /// reaches the deck, and the approach's largest tension is 5-14 N (IQM per wind) against
    /// 37-300 N. Over the rails' end it costs the calm landings (30 of 30 overran), so that
    /// final wants it off] (default: true)
    pub winch_on_link: bool,
    /// Once following, the catch puts the cradle's holding point under the aircraft by the
    /// aircraft's signed offset along the rails and its rate, sent over the landing link:
    /// s'_ref = v_air + K_L e, with e the aircraft's offset ahead of the holding point. The
    /// unsigned distance from the pulley cannot tell an aircraft above or ahead of the cradle
    /// from one behind it, so it slows the slide when the aircraft is over the cradle. [EST,
    /// measured on the take-off course, 30 seeds a wind: front-wind landings 3 -> 11 of 30]
    /// (default: true)
    pub catch_along_rails: bool,
    /// Latency of the landing link's reports (s): the aircraft's estimate of its position
    /// and velocity reaches the station this late, and the station extrapolates its position
    /// over it with its velocity (`touchdown::link`). [EST: a small UAV's telemetry radio,
    /// e.g. a 433/915 MHz SiK radio (ArduPilot's "SiK Radio - Advanced Configuration": a
    /// half-duplex, frequency-hopping time-division link, each end sending in its own window),
    /// delivers a report within one window pair; no measured figure found, 0.1 s taken, the
    /// pessimistic end of the 50-100 ms usually quoted for such links] (default: 0.1)
    pub link_latency_s: f64,
}

impl Default for LandingStationParams {
    fn default() -> Self {
        Self {
            tension_n: 2.0,
            near_tension_n: 0.4,
            near_length_m: 70.0,
            far_length_m: 110.0,
            tension_kp_1_s: 20.0,
            tension_ki_1_s2: 100.0,
            slack_accel_m_s2: 30.0,
            slack_speed_m_s: 3.0,
            min_speed_m_s: -14.0,
            max_speed_m_s: 20.0,
            approach: RailsApproach::default(),
            wait_position_m: 4.2,
            reposition_speed_m_s: 0.5,
            engage_length_m: 4.0,
            target_length_m: 0.32,
            catch_gain_1_s: 5.0,
            end_margin_m: 0.1,
            catch_on_link: true,
            winch_on_link: true,
            catch_along_rails: true,
            link_latency_s: 0.1,
        }
    }
}

impl LandingStationParams {
    /// Checks every field against the spring's stiffness and travel and the rails' length;
    /// `prefix` is the dotted path of this struct.
    pub fn validate(
        &self,
        prefix: &str,
        stiffness_n_m: f64,
        travel_m: f64,
        rail_length_m: f64,
    ) -> Result<(), ParamError> {
        let f = |name: &str| format!("{prefix}.{name}");
        // The bound is derived from the tensioner's fields: the message names them.
        let measurable = format!(
            "N (within what the spring measures: tensioner.stiffness_n_m = {stiffness_n_m} x \
             tensioner.travel_m = {travel_m} / 2)"
        );
        for (name, value) in [
            ("tension_n", self.tension_n),
            ("near_tension_n", self.near_tension_n),
        ] {
            check_range(
                &f(name),
                value,
                0.0,
                0.5 * stiffness_n_m * travel_m,
                &measurable,
            )?;
        }
        check_positive(&f("near_length_m"), self.near_length_m, 150.0, "m")?;
        check_range(
            &f("far_length_m"),
            self.far_length_m,
            self.near_length_m + 1.0,
            1000.0,
            "m (beyond near_length_m by 1 m at least)",
        )?;
        check_positive(&f("tension_kp_1_s"), self.tension_kp_1_s, 200.0, "1/s")?;
        check_range(
            &f("tension_ki_1_s2"),
            self.tension_ki_1_s2,
            0.0,
            1.0e4,
            "1/s^2",
        )?;
        check_positive(
            &f("slack_accel_m_s2"),
            self.slack_accel_m_s2,
            1000.0,
            "m/s^2",
        )?;
        check_positive(&f("slack_speed_m_s"), self.slack_speed_m_s, 100.0, "m/s")?;
        check_range(&f("min_speed_m_s"), self.min_speed_m_s, -100.0, 0.0, "m/s")?;
        check_range(&f("max_speed_m_s"), self.max_speed_m_s, 0.0, 100.0, "m/s")?;
        check_range(&f("link_latency_s"), self.link_latency_s, 0.0, 1.0, "s")?;
        check_range(
            &f("end_margin_m"),
            self.end_margin_m,
            0.0,
            0.25 * rail_length_m,
            "m (a quarter of the rails at most)",
        )?;
        check_range(
            &f("wait_position_m"),
            self.wait_position_m,
            self.end_margin_m,
            rail_length_m - self.end_margin_m,
            "m (on the rails, within the end margins, end_margin_m, of its ends)",
        )?;
        check_positive(
            &f("reposition_speed_m_s"),
            self.reposition_speed_m_s,
            20.0,
            "m/s",
        )?;
        check_positive(&f("target_length_m"), self.target_length_m, 5.0, "m")?;
        check_range(
            &f("engage_length_m"),
            self.engage_length_m,
            self.target_length_m,
            50.0,
            "m (above target_length_m)",
        )?;
        check_positive(&f("catch_gain_1_s"), self.catch_gain_1_s, 100.0, "1/s")
    }
}

impl LandingStationParams {
    /// The slide travel at which the slide waits, on rails `rail_length_m` long (m).
    pub fn wait_travel_m(&self, rail_length_m: f64) -> f64 {
        match self.approach {
            RailsApproach::RailsEnd => self.wait_position_m,
            RailsApproach::TakeoffCourse => rail_length_m - self.wait_position_m,
        }
    }
}

/// What the slide does in the landing mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CatchPhase {
    /// Moving to, then holding, the waiting position.
    Waiting,
    /// Following the aircraft by the free line's length.
    Following,
    /// The latch closed: braking to rest, then holding.
    Braking,
}

/// The state of the landing mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LandingStation {
    params: LandingStationParams,
    /// The spring's stiffness k (N/m): x_ref = 2 T_ref / k.
    stiffness_n_m: f64,
    sample_time_s: f64,
    next_sample: u64,
    /// The tension law's integral I (m/s of line).
    integral_m_s: f64,
    /// Whether the last sample had the link's feed-forward (for a bumpless start).
    had_feed_forward: bool,
    /// The winch speed reference at the line (m/s), held between samples.
    pub(crate) line_ref_m_s: f64,
    pub(crate) catch: CatchPhase,
    /// The slide's speed reference while braking (m/s), ramped to 0.
    brake_ref_m_s: f64,
    hold_position_m: f64,
}

/// Slack in the sample clock, as in the take-off law.
const CLOCK_EPS_S: f64 = 1e-9;

impl LandingStation {
    /// Enters the landing mode with the winch's current line speed `line_speed_m_s` (m/s) as
    /// the law's initial integral, so that the reference does not jump.
    pub(crate) fn new(
        p: &LandingStationParams,
        stiffness_n_m: f64,
        sample_time_s: f64,
        t_s: f64,
        line_speed_m_s: f64,
    ) -> Self {
        let integral = line_speed_m_s.clamp(p.min_speed_m_s, p.max_speed_m_s);
        Self {
            params: *p,
            stiffness_n_m,
            sample_time_s,
            next_sample: ((t_s - CLOCK_EPS_S) / sample_time_s).ceil().max(0.0) as u64,
            integral_m_s: integral,
            had_feed_forward: false,
            line_ref_m_s: integral,
            catch: CatchPhase::Waiting,
            brake_ref_m_s: 0.0,
            hold_position_m: 0.0,
        }
    }

    /// The tension reference at the free line length `free_length_m` (N).
    pub(crate) fn tension_ref_n(&self, free_length_m: f64) -> f64 {
        let p = &self.params;
        let share = ((free_length_m - p.near_length_m) / (p.far_length_m - p.near_length_m))
            .clamp(0.0, 1.0);
        p.near_tension_n + share * (p.tension_n - p.near_tension_n)
    }

    /// One sample of the tension law, if one is due at `t_s`, on the spring compression
    /// `x_s_m` with the free line `free_length_m` long and, with `winch_on_link`, the
    /// aircraft's radial speed `radial_m_s` from the landing link as a feed-forward.
    pub(crate) fn maybe_sample_winch(
        &mut self,
        t_s: f64,
        x_s_m: f64,
        free_length_m: f64,
        radial_m_s: Option<f64>,
    ) {
        let ts = self.sample_time_s;
        if t_s + CLOCK_EPS_S < self.next_sample as f64 * ts {
            return;
        }
        let feed_forward = radial_m_s.filter(|_| self.params.winch_on_link);
        // Bumpless: the integral hands the speed it carried over to the feed-forward (and
        // takes it back if the link drops).
        match (self.had_feed_forward, feed_forward) {
            (false, Some(v)) => self.integral_m_s -= v,
            (true, None) => self.integral_m_s = self.line_ref_m_s,
            _ => {}
        }
        self.had_feed_forward = feed_forward.is_some();
        let ff = feed_forward.unwrap_or(0.0);
        self.next_sample = ((t_s + CLOCK_EPS_S) / ts).floor().max(0.0) as u64 + 1;
        let p = &self.params;
        let (lo, hi) = (p.min_speed_m_s, p.max_speed_m_s);
        let x_ref = 2.0 * self.tension_ref_n(free_length_m) / self.stiffness_n_m;
        let e = x_s_m - x_ref;
        // Tension side: the PI in m/s per m of spring; slack side: scaled by x_ref (xbar in
        // [-1, 0]) so that the reel-in authority does not shrink with the tension reference.
        let (rate, prop) = if e >= 0.0 || x_ref <= 0.0 {
            (p.tension_ki_1_s2 * e, p.tension_kp_1_s * e)
        } else {
            let xbar = (e / x_ref).max(-1.0);
            (p.slack_accel_m_s2 * xbar, p.slack_speed_m_s * xbar)
        };
        // With the feed-forward the integral only trims: bounded to the slack side's speed, so
        // that when slack runs out the winch moves at most that much faster than the aircraft.
        let trim = if feed_forward.is_some() {
            p.slack_speed_m_s
        } else {
            f64::INFINITY
        };
        self.integral_m_s = (self.integral_m_s + ts * rate)
            .clamp(lo - ff, hi - ff)
            .clamp(-trim, trim);
        self.line_ref_m_s = (ff + prop + self.integral_m_s).clamp(lo, hi);
    }

    /// The closing of the latch: the slide brakes from now on.
    pub(crate) fn latch(&mut self, slide_speed_m_s: f64) {
        if self.catch != CatchPhase::Braking {
            self.catch = CatchPhase::Braking;
            self.brake_ref_m_s = slide_speed_m_s;
        }
    }

    /// The slide's speed reference (m/s) for a substep of `dt_s`, from the free line's length
    /// and rate (m, m/s) measured at the substep's start (or the link's distance and rate)
    /// and, with `catch_along_rails`, the link's along-rails offset and rate.
    pub(crate) fn slide_reference_m_s(
        &mut self,
        sp: &SlideParams,
        slide: &Slide,
        (free_length_m, free_length_rate_m_s): (f64, f64),
        along: Option<(f64, f64)>,
        dt_s: f64,
    ) -> f64 {
        let p = self.params;
        let (s, v) = (slide.position_m, slide.speed_m_s);
        if self.catch == CatchPhase::Waiting && free_length_m <= p.engage_length_m {
            self.catch = CatchPhase::Following;
        }
        let b = sp.braking_decel_m_s2;
        // The aircraft lies on the approach side of the pulley: the rails' end side (+1) or
        // the winch side (-1); the line's length grows away from the pulley on that side.
        let side = p.approach.sign();
        match self.catch {
            CatchPhase::Waiting => {
                self.hold_position_m = p.wait_travel_m(sp.rail_length_m);
                (sp.hold_gain_1_s * (self.hold_position_m - s))
                    .clamp(-p.reposition_speed_m_s, p.reposition_speed_m_s)
            }
            CatchPhase::Following => {
                let wanted = match along {
                    Some((e, e_rate)) => v + e_rate + p.catch_gain_1_s * e,
                    None => {
                        let v_air = side * free_length_rate_m_s + v;
                        v_air + side * p.catch_gain_1_s * (free_length_m - p.target_length_m)
                    }
                };
                // Never faster than what can still stop within the rails' margins.
                let back = (2.0 * b * (s - p.end_margin_m).max(0.0)).sqrt();
                let ahead = (2.0 * b * (sp.rail_length_m - p.end_margin_m - s).max(0.0)).sqrt();
                let v_max = sp.max_speed_m_s();
                wanted.clamp(-back.min(v_max), ahead.min(v_max))
            }
            CatchPhase::Braking => {
                if self.brake_ref_m_s != 0.0 {
                    let step = b * dt_s;
                    self.brake_ref_m_s = if self.brake_ref_m_s.abs() <= step {
                        self.hold_position_m = s;
                        0.0
                    } else {
                        self.brake_ref_m_s - step * self.brake_ref_m_s.signum()
                    };
                    self.brake_ref_m_s
                } else {
                    sp.hold_gain_1_s * (self.hold_position_m - s)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The landing mode over the rails' end, on the spring alone.
    fn station() -> LandingStation {
        let p = LandingStationParams {
            approach: RailsApproach::RailsEnd,
            winch_on_link: false,
            ..LandingStationParams::default()
        };
        LandingStation::new(&p, 60.0, 0.01, 0.0, 0.0)
    }

    #[test]
    fn tension_law_is_a_pi_on_the_spring_around_the_tension_reference() {
        let mut l = station();
        // A long line: x_ref = 2 * 2 N / 60 N/m = 0.0667 m: at it, the reference stays at its
        // integral 0.
        let x_ref = 4.0 / 60.0;
        let far = 150.0;
        l.maybe_sample_winch(0.0, x_ref, far, None);
        assert!(l.line_ref_m_s.abs() < 1e-12);
        // 0.05 m too little compression (slack coming), xbar = -0.05 / x_ref = -0.75: reel in
        // at 3 xbar + 0.01 30 xbar.
        l.maybe_sample_winch(0.01, x_ref - 0.05, far, None);
        let xbar = -0.05 / x_ref;
        assert!((l.line_ref_m_s - (3.0 * xbar + 0.3 * xbar)).abs() < 1e-12);
        // Too much: K_p e + I on the tension side.
        let mut m = station();
        m.maybe_sample_winch(0.0, x_ref + 0.05, far, None);
        let expected = 20.0 * 0.05 + 0.01 * 100.0 * 0.05;
        assert!(
            (m.line_ref_m_s - expected).abs() < 1e-12,
            "{} vs {expected}",
            m.line_ref_m_s
        );
        // Off-grid: held.
        let held = l.line_ref_m_s;
        l.maybe_sample_winch(0.015, 0.3, far, None);
        assert_eq!(l.line_ref_m_s, held);
        // A spring at its stop for long saturates at the reel-out limit, and the integral with
        // it (anti-windup): coming back to x_ref the reference is the integral, 20 m/s.
        for k in 2..200 {
            l.maybe_sample_winch(f64::from(k) * 0.01, 0.32, far, None);
        }
        assert_eq!(l.line_ref_m_s, 20.0);
        l.maybe_sample_winch(2.0, x_ref, far, None);
        assert!((l.line_ref_m_s - 20.0).abs() < 1e-12);
        // The tension reference: 2 N far, 0.4 N near, linear between 70 and 110 m.
        assert_eq!(l.tension_ref_n(120.0), 2.0);
        assert_eq!(l.tension_ref_n(5.0), 0.4);
        assert!((l.tension_ref_n(90.0) - 1.2).abs() < 1e-12);
    }

    #[test]
    fn catch_waits_follows_the_line_within_the_braking_envelope_then_brakes() {
        let sp = SlideParams::default();
        let mut l = station();
        let mut slide = Slide::at_start();
        slide.position_m = 3.0;
        // Far away: toward the waiting position, k_hold (4.2 - 3.0) = 12 m/s bounded to 0.5.
        let v = l.slide_reference_m_s(&sp, &slide, (30.0, -10.0), None, 1e-3);
        assert_eq!(l.catch, CatchPhase::Waiting);
        assert!((v - 0.5).abs() < 1e-12);
        // Within the engage length: follow. At 4.2 m, at rest, line 2 m long closing at
        // 10 m/s: v_air = -10, wanted = -10 + 5 (2 - 0.32) = -1.6 m/s.
        slide.position_m = 4.2;
        let v = l.slide_reference_m_s(&sp, &slide, (2.0, -10.0), None, 1e-3);
        assert_eq!(l.catch, CatchPhase::Following);
        assert!((v + 1.6).abs() < 1e-12);
        // Near the rails' start the braking envelope bounds it: at 0.6 m, sqrt(2 45 0.5).
        slide.position_m = 0.6;
        slide.speed_m_s = -9.0;
        let v = l.slide_reference_m_s(&sp, &slide, (0.32, 0.0), None, 1e-3);
        assert!((v + (2.0f64 * 45.0 * 0.5).sqrt()).abs() < 1e-12, "{v}");
        // The latch: brake at b from the slide's speed, 45 mm/s per ms, then hold.
        l.latch(-9.0);
        let v = l.slide_reference_m_s(&sp, &slide, (0.32, 0.0), None, 1e-3);
        assert!((v + 9.0 - 0.045).abs() < 1e-12);
        for _ in 0..300 {
            l.slide_reference_m_s(&sp, &slide, (0.32, 0.0), None, 1e-3);
        }
        assert_eq!(l.catch, CatchPhase::Braking);
        assert!(
            l.slide_reference_m_s(&sp, &slide, (0.32, 0.0), None, 1e-3)
                .abs()
                < 1e-12
        );
    }

    #[test]
    fn catch_on_the_takeoff_course_mirrors_the_catch_over_the_rails_end() {
        let sp = SlideParams::default();
        let p = LandingStationParams {
            approach: RailsApproach::TakeoffCourse,
            ..LandingStationParams::default()
        };
        assert!((p.wait_travel_m(4.5) - 0.3).abs() < 1e-12);
        assert!((RailsApproach::TakeoffCourse.final_course_rad(0.3) - 0.3).abs() < 1e-12);
        assert!(
            (RailsApproach::RailsEnd.final_course_rad(0.0).abs() - std::f64::consts::PI).abs()
                < 1e-12
        );
        let mut l = LandingStation::new(&p, 60.0, 0.01, 0.0, 0.0);
        let mut slide = Slide::at_start();
        slide.position_m = 1.0;
        // Far away: back toward the waiting travel 0.3 m, bounded to the 0.5 m/s.
        let v = l.slide_reference_m_s(&sp, &slide, (30.0, -10.0), None, 1e-3);
        assert!((v + 0.5).abs() < 1e-12, "{v}");
        // The aircraft 2 m behind the pulley closing at 10 m/s: it flies +X at 10 m/s, and the
        // slide backs toward it at 5 (2 - 0.32) - 10 = 1.6 m/s, the mirror of the rails'-end case.
        slide.position_m = 0.3;
        let v = l.slide_reference_m_s(&sp, &slide, (2.0, -10.0), None, 1e-3);
        assert_eq!(l.catch, CatchPhase::Following);
        assert!((v - 1.6).abs() < 1e-12, "{v}");
        // On the along-rails report the catch puts the holding point under the aircraft: the
        // aircraft 0.2 m ahead of it, closing on the slide at 1 m/s, the slide at 5 m/s:
        // 5 + 1 + 5 0.2 = 7 m/s, whatever the distance says.
        slide.position_m = 2.0;
        slide.speed_m_s = 5.0;
        let v = l.slide_reference_m_s(&sp, &slide, (0.4, -1.0), Some((0.2, 1.0)), 1e-3);
        assert!((v - 7.0).abs() < 1e-12, "{v}");
        // The braking envelope bounds it toward the rails' end: at 4.0 m, sqrt(2 45 0.4).
        slide.position_m = 4.0;
        slide.speed_m_s = 9.0;
        let v = l.slide_reference_m_s(&sp, &slide, (0.32, 0.0), None, 1e-3);
        assert!((v - (2.0f64 * 45.0 * 0.4).sqrt()).abs() < 1e-12, "{v}");
    }

    #[test]
    fn link_feed_forward_carries_the_radial_speed_and_starts_bumpless() {
        let p = LandingStationParams {
            winch_on_link: true,
            ..LandingStationParams::default()
        };
        // Entering with the winch reeling in at 8 m/s: the integral holds -8.
        let mut l = LandingStation::new(&p, 60.0, 0.01, 0.0, -8.0);
        let x_ref = 4.0 / 60.0;
        // The first sample with the link (aircraft closing at 8 m/s): the reference stays at
        // -8 m/s, now all feed-forward, the integral at 0.
        l.maybe_sample_winch(0.0, x_ref, 150.0, Some(-8.0));
        assert!((l.line_ref_m_s + 8.0).abs() < 1e-12 && l.integral_m_s.abs() < 1e-12);
        // The aircraft turns away at 5 m/s: the reference follows at once, no integral needed.
        l.maybe_sample_winch(0.01, x_ref, 150.0, Some(5.0));
        assert!((l.line_ref_m_s - 5.0).abs() < 1e-12);
        // The link drops: the integral takes the speed back, no jump.
        l.maybe_sample_winch(0.02, x_ref, 150.0, None);
        assert!((l.line_ref_m_s - 5.0).abs() < 1e-12 && (l.integral_m_s - 5.0).abs() < 1e-12);
        // Without `winch_on_link` the link is ignored.
        let mut m = station();
        m.maybe_sample_winch(0.0, x_ref, 150.0, Some(-8.0));
        assert!(m.line_ref_m_s.abs() < 1e-12);
    }
}
