//! The winch speed reference: the paper's spring-zone integral law (Sec. II-C, the unnumbered
//! equation `E:fbck_winch`) and the take-off feed-forward that latches the winch speed to the
//! slide speed (a reconstruction of the paper's description: docs/model.md, "Ground station" 6
//! and "Sources of the parameters").
//!
//! Zones of the measured spring compression x_s(k):
//!
//! ```text
//! a: 0 <= x_s < x^I        xbar = (x_s - x^I) / (x^{I,a} - x^I)            (>= 0)
//!                          ref(k) = min(0, max(ref_min, ref(k-1) + Ts acc_a xbar))
//! b: x^I <= x_s < x^II     ref(k) = ref(k-1)
//! c: x^II <= x_s <= x_max  xbar = (x_s - x^II) / (x^{II,c} - x^II)         (>= 0)
//!                          ref(k) = max(0, min(ref_max, ref(k-1) + Ts acc_c xbar))
//! ```
//!
//! with acc_a, ref_min < 0 and acc_c, ref_max > 0, all in rad/s and rad/s^2 at the drum. The
//! scaling xbar is 1 at x^{I,a} (resp. x^{II,c}) and grows further out, so the reference moves
//! faster the farther the spring is from zone b; the outer min(0, .) / max(0, .) make the
//! reference reel in (resp. out) at once on entering zone a (resp. c). A compression outside
//! [0, x_max] (impossible with the end stops, kept for robustness) counts as zone a below 0 and
//! zone c above x_max.
//!
//! The law above is the *feedback contribution* to the winch reference (the paper's Fig. 4 is
//! captioned "the feedback contribution", and its bounds carry the superscript fbck). The total
//! reference adds the take-off feed-forward (Sec. II-C: "a feed-forward term during the take-off
//! transient, in order to latch the winch speed to the slide speed"):
//!
//! ```text
//! ref_total(k) = ff(k) + ref(k)
//! ff(k) = v_slide / r_w                 while the slide accelerates,
//!       = ff(k-1) exp(-Ts / tau_ff)     after it (latched at the speed reached, then fading),
//! ```
//!
//! so that the winch pays out what the slide's forward motion adds to the ground path, keeps
//! paying out at the take-off speed while the aircraft climbs away, and leaves the spring-zone
//! law alone once the take-off transient is over. The fade time tau_ff is an estimate: the
//! companion paper that defines the end of the feed-forward was not available.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_negative, check_positive, check_range};

/// The spring zone of the winch law (a, b, c: a band of the tensioner's compression; not the
/// pattern's turn zones, which are its targets, `controller::Target`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SpringZone {
    /// Spring practically uncompressed: decrease the speed and eventually reel in.
    A,
    /// Low force: hold the speed.
    B,
    /// Large force: increase the speed, reel out.
    C,
}

/// Which law sets the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum WinchControlMode {
    /// The spring-zone integral law (before the launch and after the latch).
    Feedback,
    /// The take-off feed-forward ref = v_slide / r_w, while the slide accelerates.
    FeedForward,
}

/// Parameters of the winch speed controller. Speeds and accelerations are given at the line
/// (m/s, m/s^2) and converted to the drum by r_w; the paper's law works in rad/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WinchControlParams {
    /// Sample time Ts of the ground-station controller (s). Default 0.01 [EST; measured: 0.02 s
    /// doubles the pulls at the end stop, 0.05 s stalls half the paper flights, docs/model.md
    /// "Ground station" 6].
    pub sample_time_s: f64,
    /// Threshold x_s^I between zones a and b (m). Default 0.05, i.e. T = 1.5 N [EST; it must
    /// sit above the sag tension at the slack one tolerates, or zone b holds a reel-out after
    /// each pull while the sag keeps the spring in it: at 0.02 m (0.6 N) the slack ratchets to
    /// 60-80 m (measured)].
    pub x_s_i_m: f64,
    /// Threshold x_s^II between zones b and c (m). Default 0.10, i.e. T = 3 N [EST, measured:
    /// 0.10 instead of 0.15 halves the pulls that reach the end stop, the zone-c ramp starting
    /// with more line in store].
    pub x_s_ii_m: f64,
    /// Zone-a scaling point x_s^{I,a} < x_s^I (m), where xbar = 1. Default 0.025 = x_s^I / 2
    /// [PAPER Sec. II-C guideline, EST value].
    pub x_s_ia_m: f64,
    /// Zone-c scaling point x_s^{II,c} > x_s^II (m), where xbar = 1. Default 0.21 =
    /// (x_max + x_s^II) / 2 [PAPER Sec. II-C guideline, EST value].
    pub x_s_iic_m: f64,
    /// Zone-a reference acceleration at the line, acc_a r_w (m/s^2), negative. Default -5.0
    /// [EST; -15 measured equivalent].
    pub zone_a_accel_m_s2: f64,
    /// Zone-c reference acceleration at the line, acc_c r_w (m/s^2), positive. Default 150
    /// [EST, measured: the lowest rate with which no paper flight stalls; below 100 m/s^2 the
    /// winch falls behind the climbing aircraft and the downwind legs, the spring hits its stop
    /// and the snap stalls the glider; the drive can give 260 m/s^2].
    pub zone_c_accel_m_s2: f64,
    /// Minimum feedback reference at the line, ref_min r_w (m/s), negative (a reel-in), as the
    /// paper requires. Default -5.0 [EST, measured: a faster reel-in shortens the slack the
    /// pattern makes; -8 m/s arrives faster at the next pull and loses more altitude].
    pub min_speed_m_s: f64,
    /// Maximum feedback reference at the line, ref_max r_w (m/s). Default 20.0 [EST,
    /// measured: the aircraft recedes at up to 16 m/s downwind, and 15 m/s leaves the spring at
    /// its stop there; 20.8 m/s at the rated speed].
    pub max_speed_m_s: f64,
    /// Time constant with which the latched take-off feed-forward fades out after the slide
    /// brakes (s): the paper's feed-forward acts "during the take-off transient" only, and the
    /// companion paper that defines its end was not available. Default 3.0 [EST, calibrated:
    /// the climb to the safe altitude takes 3-4 s].
    pub feed_forward_fade_s: f64,
}

impl Default for WinchControlParams {
    fn default() -> Self {
        Self {
            sample_time_s: 0.01,
            x_s_i_m: 0.05,
            x_s_ii_m: 0.10,
            x_s_ia_m: 0.025,
            x_s_iic_m: 0.21,
            zone_a_accel_m_s2: -5.0,
            zone_c_accel_m_s2: 150.0,
            min_speed_m_s: -5.0,
            max_speed_m_s: 20.0,
            feed_forward_fade_s: 3.0,
        }
    }
}

impl WinchControlParams {
    /// Checks every field against the others and the spring travel `travel_m`; `prefix` is the
    /// dotted path of this struct.
    pub fn validate(&self, prefix: &str, travel_m: f64) -> Result<(), ParamError> {
        // The zone bounds are checked against the travel: a failure names it too.
        let travel = |e: ParamError| e.with_input("tensioner.travel_m", travel_m);
        check_positive(
            &format!("{prefix}.sample_time_s"),
            self.sample_time_s,
            1.0,
            "s",
        )?;
        check_range(
            &format!("{prefix}.x_s_i_m"),
            self.x_s_i_m,
            1e-6,
            travel_m,
            "m (within the spring travel)",
        )
        .map_err(travel)?;
        check_range(
            &format!("{prefix}.x_s_ii_m"),
            self.x_s_ii_m,
            self.x_s_i_m + 1e-6,
            travel_m,
            "m (above x_s_i_m, within the travel)",
        )
        .map_err(travel)?;
        check_range(
            &format!("{prefix}.x_s_ia_m"),
            self.x_s_ia_m,
            0.0,
            self.x_s_i_m - 1e-6,
            "m (below x_s_i_m)",
        )?;
        check_range(
            &format!("{prefix}.x_s_iic_m"),
            self.x_s_iic_m,
            self.x_s_ii_m + 1e-6,
            10.0 * travel_m,
            "m (above x_s_ii_m)",
        )
        .map_err(travel)?;
        check_negative(
            &format!("{prefix}.zone_a_accel_m_s2"),
            self.zone_a_accel_m_s2,
            -1000.0,
            "m/s^2",
        )?;
        check_positive(
            &format!("{prefix}.zone_c_accel_m_s2"),
            self.zone_c_accel_m_s2,
            1000.0,
            "m/s^2",
        )?;
        check_negative(
            &format!("{prefix}.min_speed_m_s"),
            self.min_speed_m_s,
            -100.0,
            "m/s",
        )?;
        check_positive(
            &format!("{prefix}.max_speed_m_s"),
            self.max_speed_m_s,
            100.0,
            "m/s",
        )?;
        check_positive(
            &format!("{prefix}.feed_forward_fade_s"),
            self.feed_forward_fade_s,
            600.0,
            "s",
        )
    }
}

/// The law's constants at the drum, in the paper's rad/s units [DERIVED: line values / r_w].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WinchLawRad {
    pub sample_time_s: f64,
    pub x_s_i_m: f64,
    pub x_s_ii_m: f64,
    pub x_s_ia_m: f64,
    pub x_s_iic_m: f64,
    /// Maximum spring compression x_max (m): the upper edge of zone c.
    pub travel_m: f64,
    /// acc_a (rad/s^2), negative.
    pub accel_a_rad_s2: f64,
    /// acc_c (rad/s^2), positive.
    pub accel_c_rad_s2: f64,
    /// ref_min (rad/s), negative.
    pub min_rad_s: f64,
    /// ref_max (rad/s), positive.
    pub max_rad_s: f64,
    /// Factor exp(-Ts / tau_ff) by which the latched feed-forward fades at each sample.
    pub feed_forward_fade: f64,
}

impl WinchLawRad {
    pub fn new(p: &WinchControlParams, drum_radius_m: f64, travel_m: f64) -> Self {
        Self {
            sample_time_s: p.sample_time_s,
            x_s_i_m: p.x_s_i_m,
            x_s_ii_m: p.x_s_ii_m,
            x_s_ia_m: p.x_s_ia_m,
            x_s_iic_m: p.x_s_iic_m,
            travel_m,
            accel_a_rad_s2: p.zone_a_accel_m_s2 / drum_radius_m,
            accel_c_rad_s2: p.zone_c_accel_m_s2 / drum_radius_m,
            min_rad_s: p.min_speed_m_s / drum_radius_m,
            max_rad_s: p.max_speed_m_s / drum_radius_m,
            feed_forward_fade: (-p.sample_time_s / p.feed_forward_fade_s).exp(),
        }
    }

    /// The zone of a spring compression (m).
    pub fn zone(&self, x_s_m: f64) -> SpringZone {
        if x_s_m < self.x_s_i_m {
            SpringZone::A
        } else if x_s_m < self.x_s_ii_m {
            SpringZone::B
        } else {
            SpringZone::C
        }
    }

    /// One update of `E:fbck_winch`: ref(k) from ref(k-1) and x_s(k), both in rad/s.
    pub fn update(&self, prev_ref_rad_s: f64, x_s_m: f64) -> (f64, SpringZone) {
        let zone = self.zone(x_s_m);
        let r = match zone {
            SpringZone::A => {
                let xbar = (x_s_m - self.x_s_i_m) / (self.x_s_ia_m - self.x_s_i_m);
                let integrated = prev_ref_rad_s + self.sample_time_s * self.accel_a_rad_s2 * xbar;
                integrated.max(self.min_rad_s).min(0.0)
            }
            SpringZone::B => prev_ref_rad_s,
            SpringZone::C => {
                let xbar = (x_s_m - self.x_s_ii_m) / (self.x_s_iic_m - self.x_s_ii_m);
                let integrated = prev_ref_rad_s + self.sample_time_s * self.accel_c_rad_s2 * xbar;
                integrated.min(self.max_rad_s).max(0.0)
            }
        };
        (r, zone)
    }
}

/// State of the winch controller: its own sample clock, the reference it holds between samples,
/// the zone of the last sample and the latch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WinchController {
    pub(crate) law: WinchLawRad,
    /// Index of the next sample: it falls due at `next_sample * Ts`.
    next_sample: u64,
    /// Total reference ff + fb, held between samples (rad/s).
    pub(crate) reference_rad_s: f64,
    /// The spring-zone law's state, its feedback contribution (rad/s).
    pub(crate) feedback_rad_s: f64,
    /// The take-off feed-forward contribution (rad/s).
    pub(crate) feed_forward_rad_s: f64,
    pub(crate) zone: SpringZone,
    pub(crate) mode: WinchControlMode,
    /// The feed-forward at the moment the slide stopped accelerating (rad/s).
    pub(crate) latched_rad_s: Option<f64>,
}

/// Slack in the sample clock, so that a step that lands on a sample time up to rounding takes it.
const CLOCK_EPS_S: f64 = 1e-9;

impl WinchController {
    pub(crate) fn new(law: WinchLawRad, x_s_m: f64) -> Self {
        Self {
            law,
            next_sample: 0,
            reference_rad_s: 0.0,
            feedback_rad_s: 0.0,
            feed_forward_rad_s: 0.0,
            zone: law.zone(x_s_m),
            mode: WinchControlMode::Feedback,
            latched_rad_s: None,
        }
    }

    /// Takes a sample if one is due at `t_s`. `feed_forward_rad_s` is `Some(v_slide / r_w)`
    /// while the slide accelerates, `None` otherwise. The reference is held between samples.
    pub(crate) fn maybe_sample(&mut self, t_s: f64, x_s_m: f64, feed_forward_rad_s: Option<f64>) {
        let ts = self.law.sample_time_s;
        if t_s + CLOCK_EPS_S < self.next_sample as f64 * ts {
            return;
        }
        // Catch up after a step longer than Ts (or a caller whose clock jumped) without a
        // loop: one sample now, the next one on the grid after t_s.
        self.next_sample = ((t_s + CLOCK_EPS_S) / ts).floor().max(0.0) as u64 + 1;
        let (fb, zone) = self.law.update(self.feedback_rad_s, x_s_m);
        self.feedback_rad_s = fb;
        self.zone = zone;
        match feed_forward_rad_s {
            Some(ff) => {
                self.feed_forward_rad_s = ff;
                self.mode = WinchControlMode::FeedForward;
            }
            None => {
                if self.mode == WinchControlMode::FeedForward {
                    self.latched_rad_s = Some(self.feed_forward_rad_s);
                    self.mode = WinchControlMode::Feedback;
                }
                self.feed_forward_rad_s *= self.law.feed_forward_fade;
            }
        }
        self.reference_rad_s = self.feed_forward_rad_s + self.feedback_rad_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> WinchLawRad {
        // Round hand-check numbers (the defaults are estimates and may move): thresholds 0.05
        // and 0.15 m, 10 m/s^2 and 15 m/s at the line in zone c, -5 m/s^2 and -2 m/s in a.
        let p = WinchControlParams {
            x_s_i_m: 0.05,
            x_s_ii_m: 0.15,
            x_s_ia_m: 0.025,
            x_s_iic_m: 0.235,
            zone_a_accel_m_s2: -5.0,
            zone_c_accel_m_s2: 10.0,
            min_speed_m_s: -2.0,
            max_speed_m_s: 15.0,
            ..WinchControlParams::default()
        };
        WinchLawRad::new(&p, 0.1, 0.32)
    }

    #[test]
    fn defaults_in_rad_s() {
        let l = law();
        assert!((l.accel_a_rad_s2 + 50.0).abs() < 1e-12);
        assert!((l.accel_c_rad_s2 - 100.0).abs() < 1e-12);
        assert!((l.min_rad_s + 20.0).abs() < 1e-12);
        assert!((l.max_rad_s - 150.0).abs() < 1e-12);
    }

    #[test]
    fn zone_boundaries_follow_the_paper() {
        let l = law();
        // a: [0, x^I), b: [x^I, x^II), c: [x^II, x_max].
        assert_eq!(l.zone(0.0), SpringZone::A);
        assert_eq!(l.zone(0.0499), SpringZone::A);
        assert_eq!(l.zone(0.05), SpringZone::B);
        assert_eq!(l.zone(0.1499), SpringZone::B);
        assert_eq!(l.zone(0.15), SpringZone::C);
        assert_eq!(l.zone(0.32), SpringZone::C);
    }

    #[test]
    fn zone_b_holds_the_reference() {
        let l = law();
        for prev in [-20.0, 0.0, 37.5, 150.0] {
            assert_eq!(l.update(prev, 0.1).0, prev);
            assert_eq!(l.update(prev, 0.05).0, prev);
        }
    }

    #[test]
    fn zone_a_reels_in_at_once_and_ramps_with_the_scaled_rate() {
        let l = law();
        // Entering zone a while paying out at 90 rad/s: the reference drops to <= 0 at once.
        let (r, z) = l.update(90.0, 0.04);
        assert_eq!(z, SpringZone::A);
        assert_eq!(r, 0.0);
        // From 0, one sample at x_s = x^{I,a} (xbar = 1): 0.01 * -50 * 1 = -0.5 rad/s.
        assert!((l.update(0.0, 0.025).0 + 0.5).abs() < 1e-12);
        // At x_s = 0: xbar = (0 - 0.05) / (0.025 - 0.05) = 2: twice the rate.
        assert!((l.update(0.0, 0.0).0 + 1.0).abs() < 1e-12);
        // At x_s = 0.04: xbar = 0.4.
        assert!((l.update(-3.0, 0.04).0 - (-3.0 - 0.01 * 50.0 * 0.4)).abs() < 1e-12);
        // It saturates at the minimum, -2 m/s / 0.1 m = -20 rad/s, after 20/1 = 20 samples at 0.
        let mut r = 0.0;
        for k in 1..=25 {
            r = l.update(r, 0.0).0;
            if k < 20 {
                assert!((r + k as f64).abs() < 1e-9, "k = {k}: {r}");
            }
        }
        assert_eq!(r, -20.0);
    }

    #[test]
    fn zone_c_reels_out_at_once_and_ramps_with_the_scaled_rate() {
        let l = law();
        // Entering zone c while reeling in at -20 rad/s: >= 0 at once.
        let (r, z) = l.update(-20.0, 0.16);
        assert_eq!(z, SpringZone::C);
        assert_eq!(r, 0.0);
        // xbar = 1 at x^{II,c} = 0.235: 0.01 * 100 * 1 = 1 rad/s per sample.
        assert!((l.update(10.0, 0.235).0 - 11.0).abs() < 1e-12);
        // At the stop, xbar = (0.32 - 0.15) / 0.085 = 2.
        assert!((l.update(10.0, 0.32).0 - 12.0).abs() < 1e-12);
        // At 0.17: xbar = 0.02 / 0.085.
        let expected = 10.0 + 0.01 * 100.0 * 0.02 / 0.085;
        assert!((l.update(10.0, 0.17).0 - expected).abs() < 1e-12);
        // Saturates at 15 m/s / 0.1 m = 150 rad/s.
        let mut r = 0.0;
        for _ in 0..200 {
            r = l.update(r, 0.32).0;
        }
        assert_eq!(r, 150.0);
        // A latched reference above the maximum comes down to it in zone c.
        assert_eq!(l.update(180.0, 0.2).0, 150.0);
    }

    #[test]
    fn controller_samples_on_its_own_clock_and_latches_the_feed_forward() {
        let mut c = WinchController::new(law(), 0.1);
        let dt = 1e-3;
        let mut samples_ff = 0;
        for i in 0..100 {
            let t = i as f64 * dt;
            let before = c.reference_rad_s;
            // Feed-forward for the first 50 ms, with a ramping slide speed.
            let ff = (t < 0.05).then_some(1000.0 * t);
            c.maybe_sample(t, 0.1, ff);
            // The reference changes only on the 10 ms grid.
            if i % 10 != 0 {
                assert_eq!(c.reference_rad_s, before, "changed off-grid at i = {i}");
            } else if ff.is_some() {
                samples_ff += 1;
                assert!((c.reference_rad_s - 1000.0 * t).abs() < 1e-9);
            }
        }
        assert_eq!(samples_ff, 5);
        // Latched at the last feed-forward sample (t = 40 ms: 40 rad/s); zone b holds the
        // feedback part at 0, and the feed-forward fades by exp(-Ts / tau_ff) per sample.
        let latched = c.latched_rad_s.expect("latched at the hand-over");
        assert!((latched - 40.0).abs() < 1e-9, "{latched}");
        assert_eq!(c.feedback_rad_s, 0.0);
        let fade = (-0.01f64 / WinchControlParams::default().feed_forward_fade_s).exp();
        assert!(
            (c.reference_rad_s - 40.0 * fade.powi(5)).abs() < 1e-9,
            "{}",
            c.reference_rad_s
        );
        assert_eq!(c.mode, WinchControlMode::Feedback);
    }
}
