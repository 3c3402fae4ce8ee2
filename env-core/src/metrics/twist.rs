//! Tether twist: the line's net twist in turns since the launch, counted as the aircraft's
//! unwrapped heading (yaw psi) relative to the launch course, over 2 pi. One lap of a circle or
//! an oval is +-1 turn (positive clockwise seen from above: psi increases from X, north, toward
//! Y, east, in a right turn); a cycle of a figure-of-eight is 0, its two turns cancelling. Why the heading rather
//! than the body's rotation about the line: `docs/model.md`, "Tether twist" (the comparison is
//! `cargo run --release -p tetherfly-core --example twist`).
//!
//! [`TwistCounter`] is the one definition, streamed one 50 Hz sample at a time: the task (its
//! observation, reward, `twist_limit` termination and `info["twist_turns"]`) feeds it the true
//! yaw at every control tick, [`super::Recorder`] the recorded one, so the two agree sample for
//! sample. Between two samples the heading is taken to have turned by the wrapped difference,
//! in [-pi, pi): exact as long as |psi'| stays below pi / 0.02 s = 157 rad/s (the observation's
//! yaw-rate bound is 20 rad/s).

use std::f64::consts::TAU;

use crate::frames::wrap_pi;

/// The net twist of a flight so far and its largest magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwistCounter {
    /// The heading at the last finite sample (rad).
    last_heading_rad: f64,
    /// Net twist (turns).
    turns: f64,
    /// Largest |turns| so far.
    max_abs_turns: f64,
}

impl TwistCounter {
    /// No twist at the launch, where the aircraft points along `launch_course_rad` (the
    /// slide's course, `SimParams::takeoff_course_rad`).
    pub fn new(launch_course_rad: f64) -> Self {
        Self {
            last_heading_rad: launch_course_rad,
            turns: 0.0,
            max_abs_turns: 0.0,
        }
    }

    /// One sample of the heading (rad, any branch). A non-finite heading is skipped: the
    /// twist holds its last value (the task ends such an episode as `numerical` anyway).
    pub fn push(&mut self, heading_rad: f64) {
        if !heading_rad.is_finite() {
            return;
        }
        self.turns += wrap_pi(heading_rad - self.last_heading_rad) / TAU;
        self.last_heading_rad = heading_rad;
        self.max_abs_turns = self.max_abs_turns.max(self.turns.abs());
    }

    /// Net twist since the launch (turns), positive clockwise seen from above.
    pub fn turns(&self) -> f64 {
        self.turns
    }

    /// The largest |net twist| so far (turns).
    pub fn max_abs_turns(&self) -> f64 {
        self.max_abs_turns
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{FRAC_PI_2, PI};

    use super::*;

    /// The twist of a closed XY path flown `laps` times, sampled at 50 Hz at 13 m/s: the heading
    /// is the path's tangent (psi = atan2(Y', X')), the launch course the first tangent.
    fn twist_of(path: impl Fn(f64) -> [f64; 2], period_s: f64, laps: f64) -> TwistCounter {
        let tangent = |t: f64| {
            let (a, b) = (path(t - 1e-4), path(t + 1e-4));
            (b[1] - a[1]).atan2(b[0] - a[0])
        };
        let mut c = TwistCounter::new(tangent(0.0));
        let n = (laps * period_s / 0.02).round() as usize;
        for k in 1..=n {
            c.push(tangent(k as f64 * 0.02));
        }
        c
    }

    #[test]
    fn a_circle_is_one_turn_per_lap_in_its_direction() {
        let r = 40.0;
        let period = 2.0 * PI * r / 13.0;
        let w = 2.0 * PI / period;
        // Clockwise from above (X north, Y east): the heading increases.
        let cw = twist_of(|t| [r * (w * t).cos(), r * (w * t).sin()], period, 3.0);
        let ccw = twist_of(|t| [r * (w * t).cos(), -r * (w * t).sin()], period, 3.0);
        // Within the 20 ms of the last sample's rounding: 1e-3 turn of a 19 s lap.
        assert!((cw.turns() - 3.0).abs() < 2e-3, "{}", cw.turns());
        assert!((ccw.turns() + 3.0).abs() < 2e-3, "{}", ccw.turns());
        assert!((cw.max_abs_turns() - cw.turns()).abs() < 1e-12);
        let half = twist_of(|t| [r * (w * t).cos(), r * (w * t).sin()], period, 2.5);
        assert!((half.turns() - 2.5).abs() < 2e-3, "{}", half.turns());
    }

    #[test]
    fn an_oval_is_one_turn_per_lap() {
        // A stadium: two 60 m straights joined by half circles of 20 m, at 13 m/s, flown with
        // the heading increasing (clockwise from above).
        let (l, r, v) = (60.0, 20.0, 13.0);
        let half = PI * r;
        let period = (2.0 * l + 2.0 * half) / v;
        let stadium = move |t: f64| {
            let s = (t * v).rem_euclid(2.0 * l + 2.0 * half);
            if s < l {
                [s, -r]
            } else if s < l + half {
                let a = -FRAC_PI_2 + (s - l) / r;
                [l + r * a.cos(), r * a.sin()]
            } else if s < 2.0 * l + half {
                [l - (s - l - half), r]
            } else {
                let a = FRAC_PI_2 + (s - 2.0 * l - half) / r;
                [r * a.cos(), r * a.sin()]
            }
        };
        let c = twist_of(stadium, period, 4.0);
        assert!((c.turns() - 4.0).abs() < 2e-3, "{}", c.turns());
    }

    #[test]
    fn an_eight_winds_nothing_per_cycle() {
        // The lemniscate of Gerono, 60 m across, one cycle in 20 s.
        let (a, period) = (30.0, 20.0);
        let w = 2.0 * PI / period;
        let eight = |t: f64| [a * (w * t).sin(), a * (w * t).sin() * (w * t).cos()];
        for cycles in [1.0, 2.0, 5.0] {
            let c = twist_of(eight, period, cycles);
            assert!(c.turns().abs() < 1e-9, "{cycles}: {}", c.turns());
            // Within a cycle each lobe's turn winds a little over half a turn, then unwinds.
            assert!(c.max_abs_turns() > 0.5 && c.max_abs_turns() < 1.0);
        }
    }

    #[test]
    fn a_non_finite_heading_holds_the_twist() {
        let mut c = TwistCounter::new(0.0);
        c.push(3.0);
        c.push(f64::NAN);
        c.push(f64::INFINITY);
        assert!((c.turns() - 3.0 / TAU).abs() < 1e-15);
        // The next finite sample continues from the last finite one (any branch).
        c.push(3.0 + 2.0 * TAU);
        assert!((c.turns() - 3.0 / TAU).abs() < 1e-12);
    }
}
