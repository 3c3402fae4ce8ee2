//! A classical coordinated winch law: the reel-speed reference from the aircraft's velocity
//! projected on the line, plus tension feedback to a set point and a slack term, saturated to
//! the winch's speed range. It is what the paper's Sec. II-C says a coordinated design would
//! need ("the aircraft velocity vector and the tether length and speed, but also the relative
//! angle between the aircraft velocity and the tether") and leaves to further research; its
//! structure is the speed loop with force limiters of tension-regulating winches (Fechner's
//! KiteControllers, docs/controller.md "Coordinated ground station").
//!
//! With p the aircraft's position, p_w the slide pulley (on the rails at the slide's travel s,
//! at the rail height), e = (p - p_w) / |p - p_w| the line's direction and the free length
//! L_free (all in the paper's frame X, Y, Z up):
//!
//! ```text
//! v_ff  = (p' - s' e_rail) . e + s'                         the line the geometry asks for
//! v_T   = sat(K_T (T - T_ref), +- v_T,max)                  tension feedback
//! v_L   = -min(K_L max(L_free - |p - p_w| - L_s, 0), v_L,max)  reel in the slack beyond L_s
//! v_ref = sat(v_ff + v_T + v_L, winch range)                m/s at the line, + paying out
//! ```
//!
//! The first term pays out what the aircraft's motion relative to the pulley takes (its
//! velocity projected on the line) plus what the slide's forward travel adds to the line's path
//! on the ground (s': the take-off's own feed-forward, Sec. II-C, here from the communicated
//! slide speed). The tension term pays out when the line pulls harder than the set point and
//! reels in when it pulls less; the slack term takes up line that lies beyond the straight
//! distance (the sag the tension term alone would leave at a low set point). The law is
//! memoryless: it runs at the agent's decision rate on the observation alone.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_positive, check_range};

/// Parameters of the coordinated law; every default has its measured reason in
/// docs/controller.md, "Coordinated ground station".
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CoordinatedWinchParams {
    /// Tension set point T_ref at the station (N). (default: 1.0 [EST, measured on the
    /// `coordinated` suite's paper winds: 0.5, 1.0 and 1.5 N give the same largest drop within
    /// its interval; the tension's 95th percentile grows with it, 3.0 / 3.1 / 3.3 N at 3 m of
    /// allowed slack; 1 N is the sag tension the spring-zone law's x^I stands for)]
    pub tension_set_point_n: f64,
    /// Tension gain K_T (m/s per N). (default: 0.5 [DERIVED, measured]: with the tensioner's
    /// line-side stiffness k / 4 = 15 N/m the loop's time constant is 1 / (15 K_T) = 0.13 s,
    /// and at a 0.1 s hold the discrete loop factor 1 - 15 K_T 0.1 = 0.25 is well inside the
    /// unit circle; 0.25 and 1.0 measured within 0.2 m of slack, 0.1 N and 0.2 m of drop)
    pub tension_gain_m_s_n: f64,
    /// Bound on the tension term |v_T| (m/s). (default: 5.0 [EST, measured]: at the spring's end
    /// stop the line itself (hundreds of N/m) carries the pull, where the unbounded gain would
    /// overshoot by tens of m/s in one hold)
    pub max_tension_correction_m_s: f64,
    /// Slack tolerated before the slack term acts, L_s (m). (default: 6.0 [measured on the
    /// `coordinated` suite's paper winds: 0 / 3 / 6 / 10 m give a mean slack of 1.0 / 3.2 /
    /// 5.4 / 8.0 m, a tension 95th percentile of 4.8 / 3.1 / 2.5 / 2.2 N and a largest drop of
    /// 9.7 (gusty) / 5.0 / 4.3 / 4.0 m: a straight line pulls the aircraft down in the turns;
    /// 6 m is the knee, where the spring-zone law leaves 15 m on average])
    pub slack_allowance_m: f64,
    /// Slack gain K_L (1/s). (default: 1.0 [EST]: a metre of slack beyond the allowance is
    /// taken up in about a second, slower than the tension loop so that the two do not fight)
    pub slack_gain_1_s: f64,
    /// Bound on the slack term (m/s). (default: 3.0 [EST]: the spring-zone law's reel-in is
    /// 5 m/s; the feed-forward already follows the aircraft's approach)
    pub max_slack_correction_m_s: f64,
}

impl Default for CoordinatedWinchParams {
    fn default() -> Self {
        Self {
            tension_set_point_n: 1.0,
            tension_gain_m_s_n: 0.5,
            max_tension_correction_m_s: 5.0,
            slack_allowance_m: 6.0,
            slack_gain_1_s: 1.0,
            max_slack_correction_m_s: 3.0,
        }
    }
}

impl CoordinatedWinchParams {
    /// Checks every field; errors name `<prefix>.<field>`.
    pub fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        let f = |name: &str| format!("{prefix}.{name}");
        check_range(
            &f("tension_set_point_n"),
            self.tension_set_point_n,
            0.0,
            100.0,
            "N",
        )?;
        check_range(
            &f("tension_gain_m_s_n"),
            self.tension_gain_m_s_n,
            0.0,
            10.0,
            "m/s per N",
        )?;
        check_positive(
            &f("max_tension_correction_m_s"),
            self.max_tension_correction_m_s,
            50.0,
            "m/s",
        )?;
        check_range(
            &f("slack_allowance_m"),
            self.slack_allowance_m,
            0.0,
            200.0,
            "m",
        )?;
        check_range(&f("slack_gain_1_s"), self.slack_gain_1_s, 0.0, 20.0, "1/s")?;
        check_positive(
            &f("max_slack_correction_m_s"),
            self.max_slack_correction_m_s,
            50.0,
            "m/s",
        )
    }
}

/// What the law reads: the aircraft's state as the on-board sensors give it and the ground
/// station's over the link.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinkSignals {
    /// Aircraft position (X, Y, Z up) relative to the ground station (m).
    pub position_xyz_m: [f64; 3],
    /// Aircraft velocity over ground (m/s).
    pub velocity_xyz_m_s: [f64; 3],
    /// Free tether length from the slide pulley (m).
    pub free_length_m: f64,
    /// Tether tension at the station (N).
    pub tension_n: f64,
    /// Slide travel from its start (m) and speed (m/s), forward positive.
    pub slide_position_m: f64,
    pub slide_speed_m_s: f64,
}

/// Below this distance from the pulley (m) the line's direction is undefined (the aircraft on
/// the cradle, 0.27 m from it): the law then follows the slide alone.
const MIN_LINE_DIRECTION_M: f64 = 1.0;

/// The law with the station's geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinatedWinchLaw {
    params: CoordinatedWinchParams,
    /// Unit vector of the rails (X, Y): the take-off course.
    rail_dir_xy: [f64; 2],
    rail_height_m: f64,
    reel_speed_range_m_s: [f64; 2],
}

/// The terms of one evaluation (m/s at the line, positive paying out), for inspection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinatedWinchTerms {
    pub feed_forward_m_s: f64,
    pub tension_m_s: f64,
    pub slack_m_s: f64,
    /// The saturated sum.
    pub reference_m_s: f64,
}

impl CoordinatedWinchLaw {
    /// The law for rails along `takeoff_course_rad` at `rail_height_m`, saturated to
    /// `reel_speed_range_m_s` (the winch's: `WinchParams::reel_speed_range_m_s`).
    pub fn new(
        params: &CoordinatedWinchParams,
        takeoff_course_rad: f64,
        rail_height_m: f64,
        reel_speed_range_m_s: [f64; 2],
    ) -> Self {
        Self {
            params: *params,
            rail_dir_xy: [takeoff_course_rad.cos(), takeoff_course_rad.sin()],
            rail_height_m,
            reel_speed_range_m_s,
        }
    }

    /// The reel-speed reference (m/s at the line) and its terms.
    pub fn evaluate(&self, s: &LinkSignals) -> CoordinatedWinchTerms {
        let p = &self.params;
        let [ex, ey] = self.rail_dir_xy;
        let pulley = [
            ex * s.slide_position_m,
            ey * s.slide_position_m,
            self.rail_height_m,
        ];
        let r: [f64; 3] = std::array::from_fn(|i| s.position_xyz_m[i] - pulley[i]);
        let distance_m = r.iter().map(|c| c * c).sum::<f64>().sqrt();
        let v_pulley = [ex * s.slide_speed_m_s, ey * s.slide_speed_m_s, 0.0];
        let radial_m_s = if distance_m > MIN_LINE_DIRECTION_M {
            (0..3)
                .map(|i| (s.velocity_xyz_m_s[i] - v_pulley[i]) * r[i])
                .sum::<f64>()
                / distance_m
        } else {
            0.0
        };
        let feed_forward_m_s = radial_m_s + s.slide_speed_m_s;
        let bound_t = p.max_tension_correction_m_s;
        let tension_m_s =
            (p.tension_gain_m_s_n * (s.tension_n - p.tension_set_point_n)).clamp(-bound_t, bound_t);
        let slack = (s.free_length_m - distance_m - p.slack_allowance_m).max(0.0);
        let slack_m_s = -(p.slack_gain_1_s * slack).min(p.max_slack_correction_m_s);
        let [lo, hi] = self.reel_speed_range_m_s;
        let sum = feed_forward_m_s + tension_m_s + slack_m_s;
        CoordinatedWinchTerms {
            feed_forward_m_s,
            tension_m_s,
            slack_m_s,
            // A non-finite signal (never from a checked observation) holds the line.
            reference_m_s: if sum.is_finite() {
                sum.clamp(lo, hi)
            } else {
                0.0
            },
        }
    }

    /// The reel-speed reference (m/s at the line), positive paying out.
    pub fn reel_speed_m_s(&self, s: &LinkSignals) -> f64 {
        self.evaluate(s).reference_m_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> CoordinatedWinchLaw {
        CoordinatedWinchLaw::new(&CoordinatedWinchParams::default(), 0.0, 1.0, [-20.8, 20.8])
    }

    /// Aircraft 60 m out along X at 51 m altitude: the line from the pulley (0, 0, 1) points
    /// at (0.6, 0, 0.8).
    fn at(velocity: [f64; 3], tension_n: f64, free_length_m: f64) -> LinkSignals {
        LinkSignals {
            position_xyz_m: [60.0, 0.0, 81.0],
            velocity_xyz_m_s: velocity,
            free_length_m,
            tension_n,
            slide_position_m: 0.0,
            slide_speed_m_s: 0.0,
        }
    }

    #[test]
    fn it_pays_out_as_the_aircraft_recedes_and_reels_in_as_it_approaches() {
        let l = law();
        let t_ref = CoordinatedWinchParams::default().tension_set_point_n;
        // At the set point and without slack only the projection acts: 10 m/s along X is
        // 6 m/s along the line.
        let out = l.evaluate(&at([10.0, 0.0, 0.0], t_ref, 100.0));
        assert!((out.feed_forward_m_s - 6.0).abs() < 1e-12, "{out:?}");
        assert_eq!((out.tension_m_s, out.slack_m_s), (0.0, 0.0));
        assert!((out.reference_m_s - 6.0).abs() < 1e-12);
        let back = l.reel_speed_m_s(&at([-10.0, 0.0, 0.0], t_ref, 100.0));
        assert!((back + 6.0).abs() < 1e-12, "{back}");
        // Across the line (Y) nothing is paid out.
        assert!(l.reel_speed_m_s(&at([0.0, 12.0, 0.0], t_ref, 100.0)).abs() < 1e-12);
    }

    #[test]
    fn tension_above_the_set_point_pays_out_below_it_reels_in_bounded() {
        let l = law();
        let p = CoordinatedWinchParams::default();
        let up = l.evaluate(&at([0.0; 3], p.tension_set_point_n + 2.0, 100.0));
        assert!((up.tension_m_s - 2.0 * p.tension_gain_m_s_n).abs() < 1e-12);
        let down = l.evaluate(&at([0.0; 3], 0.0, 100.0));
        assert!(down.tension_m_s < 0.0);
        let stop = l.evaluate(&at([0.0; 3], 500.0, 100.0));
        assert_eq!(stop.tension_m_s, p.max_tension_correction_m_s);
    }

    #[test]
    fn slack_is_reeled_in_and_the_sum_saturates_at_the_winch_range() {
        let l = law();
        let p = CoordinatedWinchParams::default();
        let t_ref = p.tension_set_point_n;
        let taut = l.evaluate(&at([0.0; 3], t_ref, 99.0));
        assert_eq!(
            taut.slack_m_s, 0.0,
            "a stretched line is the tension's business"
        );
        let allowed = l.evaluate(&at([0.0; 3], t_ref, 100.0 + p.slack_allowance_m));
        assert_eq!(allowed.slack_m_s, 0.0, "the allowance is tolerated");
        let slack = l.evaluate(&at([0.0; 3], t_ref, 101.0 + p.slack_allowance_m));
        assert!(
            (slack.slack_m_s + p.slack_gain_1_s).abs() < 1e-9,
            "{slack:?}"
        );
        let lots = l.evaluate(&at([0.0; 3], t_ref, 150.0));
        assert_eq!(lots.slack_m_s, -p.max_slack_correction_m_s);
        let fast = l.reel_speed_m_s(&at([60.0, 0.0, 0.0], 500.0, 100.0));
        assert_eq!(fast, 20.8);
    }

    #[test]
    fn on_the_slide_it_pays_out_the_slide_speed() {
        let l = law();
        let t_ref = CoordinatedWinchParams::default().tension_set_point_n;
        // Aircraft on the cradle moving with the slide: the path on the ground grows by s'.
        let s = LinkSignals {
            position_xyz_m: [2.1, 0.0, 1.25],
            velocity_xyz_m_s: [8.0, 0.0, 0.0],
            free_length_m: 0.2,
            tension_n: t_ref,
            slide_position_m: 2.0,
            slide_speed_m_s: 8.0,
        };
        assert!((l.reel_speed_m_s(&s) - 8.0).abs() < 1e-12);
        // Just off the cradle and climbing away from the pulley at 3 m/s along the line.
        let s = LinkSignals {
            position_xyz_m: [6.0, 0.0, 1.0 + 8.0],
            velocity_xyz_m_s: [9.0, 0.0, 3.0],
            free_length_m: 10.0 + CoordinatedWinchParams::default().slack_allowance_m,
            slide_position_m: 0.0,
            slide_speed_m_s: 0.0,
            ..s
        };
        let expected = (9.0 * 6.0 + 3.0 * 8.0) / 10.0;
        assert!((l.reel_speed_m_s(&s) - expected).abs() < 1e-12);
    }
}
