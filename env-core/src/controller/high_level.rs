//! High-level strategy (paper Sec. III-B-3, eqs. 17-31): the roll, pitch and airspeed
//! references, by phase, from the on-board measurements only.
//!
//! Phases and their switches, in order:
//!
//! | phase | references | leaves when |
//! |---|---|---|
//! | [`Phase::WaitingOnSlide`] | none: the low level is passive (zero inputs) | eq. 17: forward acceleration >= threshold |
//! | [`Phase::Climb`] | v_ref,to (eq. 18), theta_ref,to (eq. 19), course hold on gamma_to (eqs. 20-21, 25) | eq. 26: pZ >= Z_min; the farthest target becomes active |
//! | [`Phase::Transition`] | v_ref,flight; course toward the active target (eqs. 28, 21, 25); altitude law (eq. 30) | the first target switch (eq. 29) |
//! | [`Phase::FigureEight`] | as in the transition, with the turn rule at every switch | never |
//!
//! Course angles are measured as the plant's yaw: from X toward Y, positive clockwise seen from
//! above, so that a positive (right-wing-down) roll increases the course (eq. 4). A positive
//! course error therefore asks for a right turn.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use serde::{Deserialize, Serialize};

use super::References;
use super::pattern::{Pattern, Target, TurnSense};
use crate::error::{ParamError, check_positive, check_range};
use crate::frames::{G_M_S2, wrap_pi};
use crate::measurements::OnboardMeasurements;

/// The Alternating turn rule holds its turn sense until the wrapped course error is below this
/// (rad): 90 degrees (DESIGN.md, "Reference controller").
pub const TURN_LATCH_RELEASE_RAD: f64 = FRAC_PI_2;

/// Sanity bounds of the validation (not physical limits).
const MAX_GAIN_1_S: f64 = 100.0;
const MAX_ACCELERATION_M_S2: f64 = 1.0e3;
const MAX_AIRSPEED_M_S: f64 = 100.0;
const MAX_CLIMB_PITCH_RAD: f64 = 1.5;
const MAX_DISTANCE_M: f64 = 1.0e4;
/// The ground-speed floor must stay well below any flight speed so that it never acts in flight
/// (the glider stalls below about 8 m/s).
const MAX_GROUND_SPEED_FLOOR_M_S: f64 = 5.0;

/// Operating phase of the mission. Codes (`code()`) and names (`name()`) are stable, for logs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// On the slide, waiting passively for the launch (code 0).
    #[default]
    WaitingOnSlide = 0,
    /// Take-off and straight climb along the rails' course (code 1).
    Climb = 1,
    /// From the safe altitude to the first target switch (code 2).
    Transition = 2,
    /// The two-point figure-of-eight pattern (code 3).
    FigureEight = 3,
    /// Landing, the leg out to the turn-in point ([`super::landing`]) (code 4).
    LandingOutbound = 4,
    /// Landing, the turn onto the rails' axis and the approach on it (code 5).
    LandingApproach = 5,
    /// Landing, the final on the glide path (code 6).
    LandingFinal = 6,
    /// Landing, the flare to the touchdown sink (code 7).
    LandingFlare = 7,
    /// Landing, on the deck: wings level, no thrust, until the latch (code 8).
    LandingRollout = 8,
}

/// The number of phases.
pub const PHASE_COUNT: usize = 9;

impl Phase {
    /// Every phase, in mission order.
    pub const ALL: [Phase; PHASE_COUNT] = [
        Phase::WaitingOnSlide,
        Phase::Climb,
        Phase::Transition,
        Phase::FigureEight,
        Phase::LandingOutbound,
        Phase::LandingApproach,
        Phase::LandingFinal,
        Phase::LandingFlare,
        Phase::LandingRollout,
    ];

    /// Stable integer code: 0 waiting on slide, 1 climb, 2 transition, 3 figure-eight, 4-8 the
    /// landing's outbound, approach, final, flare and roll-out.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The phase of a code, `None` for an unknown code.
    pub fn from_code(code: u8) -> Option<Phase> {
        Phase::ALL.get(usize::from(code)).copied()
    }

    /// Stable snake_case name (the serde name).
    pub fn name(self) -> &'static str {
        match self {
            Phase::WaitingOnSlide => "waiting_on_slide",
            Phase::Climb => "climb",
            Phase::Transition => "transition",
            Phase::FigureEight => "figure_eight",
            Phase::LandingOutbound => "landing_outbound",
            Phase::LandingApproach => "landing_approach",
            Phase::LandingFinal => "landing_final",
            Phase::LandingFlare => "landing_flare",
            Phase::LandingRollout => "landing_rollout",
        }
    }

    /// True in the phases that fly toward a target (eqs. 28-30).
    fn is_pattern(self) -> bool {
        matches!(self, Phase::Transition | Phase::FigureEight)
    }

    /// True in the landing's phases ([`super::landing`]).
    pub fn is_landing(self) -> bool {
        self.code() >= Phase::LandingOutbound.code()
    }
}

/// How the course error of eq. 21 is measured in the pattern; it decides between a
/// figure-of-eight and an oval (DESIGN.md, "Reference controller"; `docs/controller.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TurnRule {
    /// At each target switch, turn in the sense that [`TurnRule::Literal`] gives on the straight
    /// line between the targets, and hold it until the wrapped error is below 90 degrees; the
    /// shorter turn otherwise. Flies a figure-of-eight robustly.
    #[default]
    Alternating,
    /// Always the shorter turn: error wrapped to [-pi, pi). Flies an oval.
    Wrapped,
    /// Eq. 21 on atan2 angles taken relative to gamma_to, without wrapping the difference: the
    /// branch cut lies behind the take-off course; the aircraft loops when its course crosses it.
    Literal,
}

/// Parameters of the high level; `Default` is Table II (with gamma_to = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HighLevelParams {
    /// Course gain K_phi of eq. 21 (1/s): course time constant 1/K_phi (eq. 24) (default: 1).
    pub k_phi_1_s: f64,
    /// Altitude gain K_theta of eq. 30 (1/s): altitude time constant 1/K_theta (eq. 31)
    /// (default: 0.1).
    pub k_theta_1_s: f64,
    /// Take-off threshold on the forward acceleration along body x, eq. 17 (m/s^2) (default: 20;
    /// Table II prints m s^-1 and the text N/m^2, both meaning m/s^2).
    pub takeoff_acceleration_threshold_m_s2: f64,
    /// Airspeed reference of the climb v_a,ref,to, eq. 18 (m/s) (default: 16, full thrust).
    pub airspeed_ref_takeoff_m_s: f64,
    /// Pitch reference of the climb theta_ref,to, eq. 19 (rad) (default: 0.69).
    pub pitch_ref_takeoff_rad: f64,
    /// Safe altitude Z_min that ends the climb, eq. 26 (m) (default: 20).
    pub safe_altitude_m: f64,
    /// Minimum turn radius R_min of eq. 25 (m) (default: 20).
    pub min_turn_radius_m: f64,
    /// Airspeed reference in the transition and pattern v_a,ref,flight (m/s) (default: 13).
    pub airspeed_ref_flight_m_s: f64,
    /// Target point p^I (X, Y, Z) (m); Z is the altitude reference Z_ref while it is active
    /// (default: [30, 55, 50]).
    pub target_1_xyz_m: [f64; 3],
    /// Target point p^II (X, Y, Z) (m) (default: [-30, 40, 50]).
    pub target_2_xyz_m: [f64; 3],
    /// Switching tolerance delta_X of eq. 29 (m) (default: 0.5).
    pub switch_tolerance_m: f64,
    /// Take-off course gamma_to, the rails' direction in (X, Y) (rad), in [-pi, pi] (default: 0).
    /// The paper estimates it on board from the yaw before the launch; here it is an input.
    pub takeoff_course_rad: f64,
    /// How the course error is measured at the switches (default: [`TurnRule::Alternating`]).
    pub turn_rule: TurnRule,
    /// Floor on the ground speed |p'| used in eqs. 21, 25 and 30 (m/s) (default: 1). A guard for
    /// the first samples after the launch is detected, when the aircraft is still nearly at rest
    /// (eq. 30 divides by |p'|); it does not act in flight, where |p'| is above 8 m/s.
    pub min_ground_speed_m_s: f64,
}

impl Default for HighLevelParams {
    fn default() -> Self {
        Self {
            k_phi_1_s: 1.0,
            k_theta_1_s: 0.1,
            takeoff_acceleration_threshold_m_s2: 20.0,
            airspeed_ref_takeoff_m_s: 16.0,
            pitch_ref_takeoff_rad: 0.69,
            safe_altitude_m: 20.0,
            min_turn_radius_m: 20.0,
            airspeed_ref_flight_m_s: 13.0,
            target_1_xyz_m: [30.0, 55.0, 50.0],
            target_2_xyz_m: [-30.0, 40.0, 50.0],
            switch_tolerance_m: 0.5,
            takeoff_course_rad: 0.0,
            turn_rule: TurnRule::Alternating,
            min_ground_speed_m_s: 1.0,
        }
    }
}

impl HighLevelParams {
    /// Checks every field; the error names it as `controller.high.<field>`.
    ///
    /// Beyond the ranges, eq. 29 needs p^I ahead of p^II along the take-off course by more than
    /// 2 delta_X, or both switching conditions could hold at once.
    pub fn validate(&self) -> Result<(), ParamError> {
        let p = "controller.high";
        let f = |name: &str| format!("{p}.{name}");
        check_positive(&f("k_phi_1_s"), self.k_phi_1_s, MAX_GAIN_1_S, "1/s")?;
        check_positive(&f("k_theta_1_s"), self.k_theta_1_s, MAX_GAIN_1_S, "1/s")?;
        check_positive(
            &f("takeoff_acceleration_threshold_m_s2"),
            self.takeoff_acceleration_threshold_m_s2,
            MAX_ACCELERATION_M_S2,
            "m/s^2",
        )?;
        check_positive(
            &f("airspeed_ref_takeoff_m_s"),
            self.airspeed_ref_takeoff_m_s,
            MAX_AIRSPEED_M_S,
            "m/s",
        )?;
        check_positive(
            &f("pitch_ref_takeoff_rad"),
            self.pitch_ref_takeoff_rad,
            MAX_CLIMB_PITCH_RAD,
            "rad",
        )?;
        check_positive(
            &f("safe_altitude_m"),
            self.safe_altitude_m,
            MAX_DISTANCE_M,
            "m",
        )?;
        check_positive(
            &f("min_turn_radius_m"),
            self.min_turn_radius_m,
            MAX_DISTANCE_M,
            "m",
        )?;
        check_positive(
            &f("airspeed_ref_flight_m_s"),
            self.airspeed_ref_flight_m_s,
            MAX_AIRSPEED_M_S,
            "m/s",
        )?;
        for (name, t) in [
            ("target_1_xyz_m", self.target_1_xyz_m),
            ("target_2_xyz_m", self.target_2_xyz_m),
        ] {
            for (i, c) in t.iter().enumerate() {
                let lo = if i == 2 { 0.0 } else { -MAX_DISTANCE_M };
                check_range(&format!("{p}.{name}[{i}]"), *c, lo, MAX_DISTANCE_M, "m")?;
            }
        }
        check_positive(
            &f("switch_tolerance_m"),
            self.switch_tolerance_m,
            MAX_DISTANCE_M,
            "m",
        )?;
        check_range(
            &f("takeoff_course_rad"),
            self.takeoff_course_rad,
            -PI,
            PI,
            "rad",
        )?;
        check_positive(
            &f("min_ground_speed_m_s"),
            self.min_ground_speed_m_s,
            MAX_GROUND_SPEED_FLOOR_M_S,
            "m/s",
        )?;
        let gap_m = self.pattern().projected_gap_m();
        if gap_m <= 2.0 * self.switch_tolerance_m {
            return Err(ParamError::new(
                f("target_1_xyz_m"),
                format!("{:?} (ahead of target_2 by {gap_m} m)", self.target_1_xyz_m),
                format!(
                    "ahead of target_2_xyz_m along takeoff_course_rad by more than \
                     2 switch_tolerance_m = {} m (eq. 29)",
                    2.0 * self.switch_tolerance_m
                ),
            ));
        }
        Ok(())
    }

    /// The pattern these parameters define (targets, eq. 29 tolerance, take-off course).
    pub fn pattern(&self) -> Pattern {
        Pattern::new(
            [self.target_1_xyz_m, self.target_2_xyz_m],
            self.switch_tolerance_m,
            self.takeoff_course_rad,
        )
    }
}

/// The high level's memory: all a caller needs to start an episode mid-mission.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct HighLevelState {
    /// Current phase.
    pub phase: Phase,
    /// Active target p^a (only in the transition and the pattern). In those phases, `None` makes
    /// the next update choose the farthest target, as at the safe-altitude switch.
    pub active_target: Option<Target>,
    /// Held turn sense of [`TurnRule::Alternating`], `None` when no turn is held.
    pub turn_latch: Option<TurnSense>,
}

/// What the high level issues at one sample, with the signals worth logging.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HighLevelOutput {
    /// References for the low level.
    pub refs: References,
    /// Phase after this sample's switches.
    pub phase: Phase,
    /// Measured course gamma = atan2(pY', pX'), eq. 20 (rad).
    pub course_rad: f64,
    /// Course reference (rad): gamma_to on the slide and in the climb, eq. 28 in the pattern.
    pub course_ref_rad: f64,
    /// The course error fed to eq. 21 after the turn rule (rad), in (-2 pi, 2 pi); 0 while
    /// passive.
    pub course_error_rad: f64,
    /// Altitude reference (m): Z_min (the climb's goal, eq. 26) on the slide and in the climb,
    /// the active target's Z (eq. 30) in the pattern.
    pub altitude_ref_m: f64,
    /// Active target; `None` before the safe altitude.
    pub active_target: Option<Target>,
    /// True while waiting on the slide: the low level must command zero surfaces and thrust.
    pub passive: bool,
}

/// The paper's high-level controller.
#[derive(Debug, Clone)]
pub struct HighLevelController {
    params: HighLevelParams,
    pattern: Pattern,
    state: HighLevelState,
}

impl HighLevelController {
    /// Validates the parameters; starts waiting on the slide.
    pub fn new(params: &HighLevelParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            params: *params,
            pattern: params.pattern(),
            state: HighLevelState::default(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &HighLevelParams {
        &self.params
    }

    /// The pattern it flies.
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// The current memory (phase, active target, turn latch).
    pub fn state(&self) -> HighLevelState {
        self.state
    }

    /// Starts from a given memory, e.g. mid-mission. Before the pattern (waiting, climb) the
    /// active target and the latch are meaningless and are cleared.
    pub fn set_state(&mut self, state: HighLevelState) {
        self.state = if state.phase.is_pattern() {
            state
        } else {
            HighLevelState {
                phase: state.phase,
                active_target: None,
                turn_latch: None,
            }
        };
    }

    /// Back to waiting on the slide.
    pub fn reset(&mut self) {
        self.state = HighLevelState::default();
    }

    /// One sample: first the phase switches (eqs. 17, 26, 29), then the references of the phase.
    pub fn update(&mut self, meas: &OnboardMeasurements) -> HighLevelOutput {
        self.switch_phase_and_target(meas);

        let course_rad = meas.course_rad(); // eq. 20
        // Guarded ground speed for eqs. 21, 25, 30 (inactive in flight).
        let speed_m_s = meas
            .ground_speed_m_s()
            .max(self.params.min_ground_speed_m_s);
        let p = self.params;

        match (self.state.phase, self.state.active_target) {
            (Phase::WaitingOnSlide, _) => HighLevelOutput {
                // Passive: hold the current attitude as reference, no thrust (see module doc).
                refs: References {
                    roll_rad: 0.0,
                    pitch_rad: meas.pitch_rad,
                    airspeed_m_s: 0.0,
                },
                phase: Phase::WaitingOnSlide,
                course_rad,
                course_ref_rad: p.takeoff_course_rad,
                course_error_rad: 0.0,
                altitude_ref_m: p.safe_altitude_m,
                active_target: None,
                passive: true,
            },
            // (A pattern phase without a target cannot occur: the switch above has chosen one.)
            (phase @ Phase::Climb, _) | (phase, None) => {
                // Eqs. 18-21, 25: full thrust, constant pitch, hold the rails' course.
                let course_ref_rad = p.takeoff_course_rad;
                let course_error_rad = self.course_error(course_ref_rad, course_rad);
                HighLevelOutput {
                    refs: References {
                        roll_rad: self.roll_ref(course_error_rad, speed_m_s),
                        pitch_rad: p.pitch_ref_takeoff_rad, // eq. 19
                        airspeed_m_s: p.airspeed_ref_takeoff_m_s, // eq. 18
                    },
                    phase,
                    course_rad,
                    course_ref_rad,
                    course_error_rad,
                    altitude_ref_m: p.safe_altitude_m,
                    active_target: None,
                    passive: false,
                }
            }
            (phase, Some(target)) => {
                let t = self.pattern.target_xyz_m(target);
                let [x, y, z] = meas.position_xyz_m;
                let course_ref_rad = (t[1] - y).atan2(t[0] - x); // eq. 28
                let course_error_rad = self.course_error(course_ref_rad, course_rad);
                let altitude_ref_m = t[2];
                HighLevelOutput {
                    refs: References {
                        roll_rad: self.roll_ref(course_error_rad, speed_m_s),
                        // Eq. 30: theta_ref = K_theta / |p'| (Z_ref - pZ).
                        pitch_rad: p.k_theta_1_s / speed_m_s * (altitude_ref_m - z),
                        airspeed_m_s: p.airspeed_ref_flight_m_s,
                    },
                    phase,
                    course_rad,
                    course_ref_rad,
                    course_error_rad,
                    altitude_ref_m,
                    active_target: Some(target),
                    passive: false,
                }
            }
        }
    }

    /// The phase and target switches of this sample; at most one phase step per sample.
    fn switch_phase_and_target(&mut self, meas: &OnboardMeasurements) {
        let mut s = self.state;
        match s.phase {
            Phase::WaitingOnSlide => {
                // Eq. 17: the slide's acceleration, as the IMU reads it along body x.
                if meas.forward_acceleration_m_s2()
                    >= self.params.takeoff_acceleration_threshold_m_s2
                {
                    s.phase = Phase::Climb;
                }
            }
            Phase::Climb => {
                // Eq. 26: safe altitude; the farthest target becomes active. Eq. 29 applies from
                // the next sample on.
                if meas.altitude_m() >= self.params.safe_altitude_m {
                    s.phase = Phase::Transition;
                    s.active_target = Some(self.pattern.farthest(meas.position_xyz_m));
                    s.turn_latch = None;
                }
            }
            Phase::Transition | Phase::FigureEight => match s.active_target {
                None => s.active_target = Some(self.pattern.farthest(meas.position_xyz_m)),
                Some(active) => {
                    let next = self.pattern.switched(active, meas.position_xyz_m);
                    if next != active {
                        s.active_target = Some(next);
                        s.phase = Phase::FigureEight;
                        s.turn_latch = match self.params.turn_rule {
                            TurnRule::Alternating => Some(self.pattern.turn_sense_toward(next)),
                            TurnRule::Wrapped | TurnRule::Literal => None,
                        };
                    }
                }
            },
            // The landing's phases belong to the landing guidance, which this level hands over
            // to: nothing switches here.
            Phase::LandingOutbound
            | Phase::LandingApproach
            | Phase::LandingFinal
            | Phase::LandingFlare
            | Phase::LandingRollout => {}
        }
        self.state = s;
    }

    /// The course error of eq. 21 under the turn rule; releases the Alternating latch.
    fn course_error(&mut self, course_ref_rad: f64, course_rad: f64) -> f64 {
        let wrapped = wrap_pi(course_ref_rad - course_rad);
        match self.params.turn_rule {
            TurnRule::Wrapped => wrapped,
            TurnRule::Literal => {
                let gto = self.params.takeoff_course_rad;
                wrap_pi(course_ref_rad - gto) - wrap_pi(course_rad - gto)
            }
            TurnRule::Alternating => match self.state.turn_latch {
                Some(_) if wrapped.abs() < TURN_LATCH_RELEASE_RAD => {
                    self.state.turn_latch = None;
                    wrapped
                }
                Some(TurnSense::Right) if wrapped < 0.0 => wrapped + TAU,
                Some(TurnSense::Left) if wrapped > 0.0 => wrapped - TAU,
                _ => wrapped,
            },
        }
    }

    /// Eq. 21 bounded by eq. 25: phi_ref = K_phi |p'| / g * error, |phi_ref| <= |p'|^2 / (g R_min).
    fn roll_ref(&self, course_error_rad: f64, speed_m_s: f64) -> f64 {
        let p = &self.params;
        let unbounded = p.k_phi_1_s * speed_m_s / G_M_S2 * course_error_rad; // eq. 21
        let bound = speed_m_s * speed_m_s / (G_M_S2 * p.min_turn_radius_m); // eq. 25
        unbounded.clamp(-bound, bound)
    }
}

#[cfg(test)]
mod tests;
