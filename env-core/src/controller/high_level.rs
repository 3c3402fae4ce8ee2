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
}

impl Phase {
    /// Every phase, in mission order.
    pub const ALL: [Phase; 4] = [
        Phase::WaitingOnSlide,
        Phase::Climb,
        Phase::Transition,
        Phase::FigureEight,
    ];

    /// Stable integer code: 0 waiting on slide, 1 climb, 2 transition, 3 figure-eight.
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
        }
    }

    /// True in the phases that fly toward a target (eqs. 28-30).
    fn is_pattern(self) -> bool {
        matches!(self, Phase::Transition | Phase::FigureEight)
    }
}

/// One of the two target points of eq. 27.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Target {
    /// p^I, index 0: the target ahead along the take-off course.
    #[serde(rename = "p1")]
    P1 = 0,
    /// p^II, index 1: the target behind.
    #[serde(rename = "p2")]
    P2 = 1,
}

impl Target {
    /// 0 for p^I, 1 for p^II.
    pub fn index(self) -> usize {
        self as usize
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

/// The held turn sense of [`TurnRule::Alternating`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TurnSense {
    /// Course increasing (clockwise seen from above), positive roll: error in (0, 2 pi).
    Right,
    /// Course decreasing, negative roll: error in (-2 pi, 0).
    Left,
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
        let u = unit_vector(self.takeoff_course_rad);
        let gap_m = project(u, self.target_1_xyz_m) - project(u, self.target_2_xyz_m);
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
}

/// The take-off direction (cos gamma_to, sin gamma_to) in (X, Y).
fn unit_vector(course_rad: f64) -> [f64; 2] {
    [course_rad.cos(), course_rad.sin()]
}

/// s = u . p_XY: the projection of eq. 29 on the take-off direction (m).
fn project(u: [f64; 2], p: [f64; 3]) -> f64 {
    u[0] * p[0] + u[1] * p[1]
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
    /// Active target: 0 = p^I, 1 = p^II; `None` before the safe altitude.
    pub active_target: Option<usize>,
    /// True while waiting on the slide: the low level must command zero surfaces and thrust.
    pub passive: bool,
}

/// The paper's high-level controller.
#[derive(Debug, Clone)]
pub struct HighLevelController {
    params: HighLevelParams,
    /// Targets indexed by [`Target::index`].
    targets_xyz_m: [[f64; 3]; 2],
    /// Take-off direction (cos gamma_to, sin gamma_to).
    takeoff_dir: [f64; 2],
    /// s(p^I), s(p^II): the targets projected on the take-off direction (m), eq. 29.
    targets_projected_m: [f64; 2],
    /// Alternating rule: the sense to hold after switching to target i (index), computed once.
    sense_toward: [TurnSense; 2],
    state: HighLevelState,
}

impl HighLevelController {
    /// Validates the parameters; starts waiting on the slide.
    pub fn new(params: &HighLevelParams) -> Result<Self, ParamError> {
        params.validate()?;
        let targets_xyz_m = [params.target_1_xyz_m, params.target_2_xyz_m];
        let takeoff_dir = unit_vector(params.takeoff_course_rad);
        let targets_projected_m = [
            project(takeoff_dir, targets_xyz_m[0]),
            project(takeoff_dir, targets_xyz_m[1]),
        ];
        let gto = params.takeoff_course_rad;
        // The Literal rule's sense on the straight line between the targets: after passing the
        // old target the aircraft flies along the line (old <- new), its reference is the line
        // (new <- old); both taken relative to gamma_to, unwrapped difference (+-pi).
        let sense = |old: [f64; 3], new: [f64; 3]| {
            let line_new_from_old = (new[1] - old[1]).atan2(new[0] - old[0]);
            let line_old_from_new = (old[1] - new[1]).atan2(old[0] - new[0]);
            if wrap_pi(line_new_from_old - gto) - wrap_pi(line_old_from_new - gto) > 0.0 {
                TurnSense::Right
            } else {
                TurnSense::Left
            }
        };
        let sense_toward = [
            sense(targets_xyz_m[1], targets_xyz_m[0]),
            sense(targets_xyz_m[0], targets_xyz_m[1]),
        ];
        Ok(Self {
            params: *params,
            targets_xyz_m,
            takeoff_dir,
            targets_projected_m,
            sense_toward,
            state: HighLevelState::default(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &HighLevelParams {
        &self.params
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
                let t = self.targets_xyz_m[target.index()];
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
                    active_target: Some(target.index()),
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
                    s.active_target = Some(self.farthest_target(meas));
                    s.turn_latch = None;
                }
            }
            Phase::Transition | Phase::FigureEight => match s.active_target {
                None => s.active_target = Some(self.farthest_target(meas)),
                Some(active) => {
                    let next = self.switched_target(active, meas);
                    if next != active {
                        s.active_target = Some(next);
                        s.phase = Phase::FigureEight;
                        s.turn_latch = match self.params.turn_rule {
                            TurnRule::Alternating => Some(self.sense_toward[next.index()]),
                            TurnRule::Wrapped | TurnRule::Literal => None,
                        };
                    }
                }
            },
        }
        self.state = s;
    }

    /// The target farthest from the aircraft in (X, Y) (p^I on a tie).
    fn farthest_target(&self, meas: &OnboardMeasurements) -> Target {
        let [x, y, _] = meas.position_xyz_m;
        let d2 = |t: [f64; 3]| (t[0] - x).powi(2) + (t[1] - y).powi(2);
        if d2(self.targets_xyz_m[1]) > d2(self.targets_xyz_m[0]) {
            Target::P2
        } else {
            Target::P1
        }
    }

    /// Eq. 29 along any take-off course: with s = u . p_XY,
    /// p^I if s < s(p^II) + delta_X; p^II if s > s(p^I) - delta_X; else keep.
    fn switched_target(&self, active: Target, meas: &OnboardMeasurements) -> Target {
        let s = project(self.takeoff_dir, meas.position_xyz_m);
        let [s1, s2] = self.targets_projected_m;
        let tol = self.params.switch_tolerance_m;
        if s < s2 + tol {
            Target::P1
        } else if s > s1 - tol {
            Target::P2
        } else {
            active
        }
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
mod tests {
    use super::*;
    use crate::rng::sim_rng;
    use rand::Rng;

    /// A measurement at `pos` flying horizontally on course `course_rad` at `speed_m_s`.
    fn flying(pos: [f64; 3], course_rad: f64, speed_m_s: f64) -> OnboardMeasurements {
        OnboardMeasurements {
            position_xyz_m: pos,
            velocity_xyz_m_s: [
                speed_m_s * course_rad.cos(),
                speed_m_s * course_rad.sin(),
                0.0,
            ],
            airspeed_m_s: speed_m_s,
            ..Default::default()
        }
    }

    fn controller(f: impl FnOnce(&mut HighLevelParams)) -> HighLevelController {
        let mut p = HighLevelParams::default();
        f(&mut p);
        HighLevelController::new(&p).expect("valid params")
    }

    fn in_phase(c: &mut HighLevelController, phase: Phase, target: Option<Target>) {
        c.set_state(HighLevelState {
            phase,
            active_target: target,
            turn_latch: None,
        });
    }

    /// On the slide, pitched up 0.1 rad: the IMU reads g sin(theta) along body x at rest.
    fn on_slide(forward_acc_m_s2: f64) -> OnboardMeasurements {
        OnboardMeasurements {
            pitch_rad: 0.1,
            specific_force_body_m_s2: [forward_acc_m_s2, 0.0, -G_M_S2],
            ..Default::default()
        }
    }

    #[test]
    fn takeoff_fires_on_a_launch_like_acceleration() {
        let mut c = controller(|_| ());
        let mut rng = sim_rng(17);
        let rest = G_M_S2 * 0.1_f64.sin();
        for _ in 0..100 {
            let out = c.update(&on_slide(rest + rng.random_range(-5.0..5.0)));
            assert!(out.passive && out.phase == Phase::WaitingOnSlide);
        }
        // Slide launch at 50 Hz: ramp to a 40 m/s^2 peak, hold, then brake / leave the slide.
        let launch = [
            8.0, 16.0, 24.0, 32.0, 40.0, 40.0, 40.0, 30.0, 10.0, -20.0, -30.0, 0.0,
        ];
        let mut fired_at = None;
        for (k, a) in launch.iter().enumerate() {
            let out = c.update(&on_slide(*a));
            if fired_at.is_none() && !out.passive {
                fired_at = Some(k);
            }
            if fired_at.is_some() {
                // Once launched, the climb latches: braking does not bring back the wait.
                assert_eq!(out.phase, Phase::Climb, "sample {k}");
                assert!(!out.passive);
            }
        }
        assert_eq!(
            fired_at,
            Some(2),
            "first sample with a >= 20 m/s^2 (eq. 17)"
        );
    }

    #[test]
    fn no_takeoff_on_gusts_and_vibrations_while_waiting() {
        let mut c = controller(|_| ());
        let mut rng = sim_rng(4);
        let rest = G_M_S2 * 0.1_f64.sin();
        for k in 0..1500 {
            let spike = match k {
                700 => 8.0,
                701 => -8.0,
                900 => 19.99 - rest,
                _ => 0.0,
            };
            let meas =
                on_slide(rest + spike + rng.random_range(-5.0_f64..5.0).min(19.99 - rest - spike));
            let out = c.update(&meas);
            assert!(out.passive, "sample {k}");
            assert_eq!(out.phase, Phase::WaitingOnSlide);
            assert_eq!(out.refs.roll_rad, 0.0);
            assert_eq!(out.refs.pitch_rad, meas.pitch_rad);
            assert_eq!(out.refs.airspeed_m_s, 0.0);
            assert_eq!(out.active_target, None);
        }
        // The threshold itself fires (eq. 17 is >=).
        assert_eq!(c.update(&on_slide(20.0)).phase, Phase::Climb);
    }

    #[test]
    fn climb_holds_the_take_off_course_with_full_thrust_and_constant_pitch() {
        let mut c = controller(|_| ());
        in_phase(&mut c, Phase::Climb, None);
        let v = 12.0;
        for course in [0.1, -0.1, 0.3] {
            let out = c.update(&flying([5.0, 0.0, 5.0], course, v));
            assert_eq!(out.phase, Phase::Climb);
            assert_eq!(out.refs.airspeed_m_s, 16.0); // eq. 18
            assert_eq!(out.refs.pitch_rad, 0.69); // eq. 19
            assert_eq!(out.course_ref_rad, 0.0);
            // Eq. 21 with the raw ground speed (the 1 m/s floor does not act at 12 m/s);
            // course right of the rails -> roll left.
            let want = 1.0 * v / G_M_S2 * (0.0 - course);
            assert!((out.refs.roll_rad - want).abs() < 1e-12, "{out:?}");
        }
        // Course error wrapped across the branch cut: rails at 3.0 rad, course -3.0 rad is
        // 0.283 rad clockwise of them: a small left turn, not a 6 rad right one.
        let mut c = controller(|p| {
            p.takeoff_course_rad = 3.0;
            p.target_1_xyz_m = [30.0 * 3.0_f64.cos(), 30.0 * 3.0_f64.sin(), 50.0];
            p.target_2_xyz_m = [-30.0 * 3.0_f64.cos(), -30.0 * 3.0_f64.sin(), 50.0];
        });
        in_phase(&mut c, Phase::Climb, None);
        let out = c.update(&flying([0.0, 0.0, 5.0], -3.0, v));
        let err = 6.0 - TAU;
        assert!((out.course_error_rad - err).abs() < 1e-12);
        assert!((out.refs.roll_rad - v / G_M_S2 * err).abs() < 1e-12);
    }

    #[test]
    fn roll_reference_respects_the_minimum_radius_bound_eq_25() {
        let mut rng = sim_rng(25);
        for rule in [TurnRule::Alternating, TurnRule::Wrapped, TurnRule::Literal] {
            let mut c = controller(|p| p.turn_rule = rule);
            for _ in 0..2000 {
                let phase =
                    [Phase::Climb, Phase::Transition, Phase::FigureEight][rng.random_range(0..3)];
                let target = [Target::P1, Target::P2][rng.random_range(0..2)];
                c.set_state(HighLevelState {
                    phase,
                    active_target: Some(target),
                    turn_latch: [None, Some(TurnSense::Left), Some(TurnSense::Right)]
                        [rng.random_range(0..3)],
                });
                let speed = rng.random_range(0.0..30.0);
                let pos = [
                    rng.random_range(-80.0..80.0),
                    rng.random_range(-80.0..80.0),
                    rng.random_range(0.0..19.0),
                ];
                let out = c.update(&flying(pos, rng.random_range(-PI..PI), speed));
                let v = f64::max(speed, 1.0);
                let bound = v * v / (G_M_S2 * 20.0);
                assert!(out.refs.roll_rad.abs() <= bound * (1.0 + 1e-12), "{out:?}");
            }
        }
        // A large error at 13 m/s saturates at exactly the bound: 169 / (9.80665 * 20) rad.
        let mut c = controller(|_| ());
        in_phase(&mut c, Phase::Climb, None);
        let out = c.update(&flying([0.0, 0.0, 5.0], 2.0, 13.0));
        assert!((out.refs.roll_rad + 169.0 / (G_M_S2 * 20.0)).abs() < 1e-12);
    }

    #[test]
    fn safe_altitude_switch_makes_the_farthest_target_active() {
        for (pos_xy, want) in [([24.0, 0.0], Target::P2), ([-10.0, 60.0], Target::P1)] {
            let mut c = controller(|_| ());
            in_phase(&mut c, Phase::Climb, None);
            let below = c.update(&flying([pos_xy[0], pos_xy[1], 19.99], 0.0, 14.0));
            assert_eq!(below.phase, Phase::Climb);
            let out = c.update(&flying([pos_xy[0], pos_xy[1], 20.0], 0.0, 14.0)); // eq. 26
            assert_eq!(out.phase, Phase::Transition);
            assert_eq!(out.active_target, Some(want.index()));
            let t = [[30.0, 55.0], [-30.0, 40.0]][want.index()];
            let course_ref = (t[1] - pos_xy[1]).atan2(t[0] - pos_xy[0]); // eq. 28
            assert!((out.course_ref_rad - course_ref).abs() < 1e-12);
            assert_eq!(out.refs.airspeed_m_s, 13.0);
            assert_eq!(out.altitude_ref_m, 50.0);
            assert!((out.refs.pitch_rad - 0.1 / 14.0 * 30.0).abs() < 1e-12); // eq. 30
            assert_eq!(c.state().turn_latch, None);
        }
    }

    /// (position along the take-off course s (m), expected active target after the sample).
    /// Table II: s(p^I) = 30, s(p^II) = -30, delta_X = 0.5.
    const EQ29_WALK: [(f64, Target); 12] = [
        (0.0, Target::P1),         // start: P1 active, inside: keep
        (29.0, Target::P1),        // keep
        (29.5, Target::P1),        // s > 29.5 is strict: keep
        (29.500_001, Target::P2),  // passed p^I - delta_X: switch
        (29.9, Target::P2),        // keep (hysteresis, not back to P1)
        (35.0, Target::P2),        // keep
        (0.0, Target::P2),         // keep
        (-29.5, Target::P2),       // s < -29.5 is strict: keep
        (-29.500_001, Target::P1), // switch
        (-40.0, Target::P1),       // keep
        (-29.0, Target::P1),       // keep
        (31.0, Target::P2),        // switch
    ];

    fn walk_eq29(takeoff_course_rad: f64) {
        let rot = |x: f64, y: f64| {
            let (s, c) = takeoff_course_rad.sin_cos();
            [x * c - y * s, x * s + y * c]
        };
        let t1 = rot(30.0, 55.0);
        let t2 = rot(-30.0, 40.0);
        let mut c = controller(|p| {
            p.takeoff_course_rad = takeoff_course_rad;
            p.target_1_xyz_m = [t1[0], t1[1], 50.0];
            p.target_2_xyz_m = [t2[0], t2[1], 50.0];
        });
        in_phase(&mut c, Phase::Transition, Some(Target::P1));
        let mut rng = sim_rng(29);
        let mut switches = 0;
        for (k, (s, want)) in EQ29_WALK.iter().enumerate() {
            // Any offset across the take-off course leaves the decision unchanged.
            let xy = rot(*s, rng.random_range(-60.0..60.0));
            let before = c.state().active_target;
            let out = c.update(&flying([xy[0], xy[1], 50.0], 0.0, 13.0));
            assert_eq!(out.active_target, Some(want.index()), "step {k}, s = {s}");
            if before != Some(*want) {
                switches += 1;
            }
            // The first switch ends the transition.
            let phase = if switches == 0 {
                Phase::Transition
            } else {
                Phase::FigureEight
            };
            assert_eq!(out.phase, phase, "step {k}");
        }
        assert_eq!(switches, 3);
    }

    #[test]
    fn target_switching_follows_eq_29() {
        walk_eq29(0.0);
    }

    #[test]
    fn target_switching_follows_eq_29_along_a_rotated_take_off_course() {
        walk_eq29(0.8);
        walk_eq29(-2.5);
    }

    /// Switches from `from` at `pos` on course `course`; returns the output of that sample.
    fn switch_with(rule: TurnRule, from: Target, pos: [f64; 3], course: f64) -> HighLevelOutput {
        let mut c = controller(|p| p.turn_rule = rule);
        in_phase(&mut c, Phase::FigureEight, Some(from));
        let out = c.update(&flying(pos, course, 13.0));
        assert_ne!(
            out.active_target,
            Some(from.index()),
            "the sample must switch"
        );
        out
    }

    #[test]
    fn turn_after_passing_p1_goes_left_under_alternating() {
        // Just past p^I; course toward p^II is atan2(-15, -59.6) = -2.896 rad.
        let pos = [29.6, 55.0, 50.0];
        // Course 0.5 rad: the shorter turn to p^II is to the right (+2.887 rad).
        let alt = switch_with(TurnRule::Alternating, Target::P1, pos, 0.5);
        let wrp = switch_with(TurnRule::Wrapped, Target::P1, pos, 0.5);
        let lit = switch_with(TurnRule::Literal, Target::P1, pos, 0.5);
        let raw = (-15.0_f64).atan2(-59.6) - 0.5;
        assert!((alt.course_error_rad - raw).abs() < 1e-12, "{alt:?}");
        assert!((lit.course_error_rad - raw).abs() < 1e-12, "{lit:?}");
        assert!(
            (wrp.course_error_rad - (raw + TAU)).abs() < 1e-12,
            "{wrp:?}"
        );
        assert!(alt.refs.roll_rad < 0.0 && lit.refs.roll_rad < 0.0 && wrp.refs.roll_rad > 0.0);
        // Course 0: all three turn left.
        for rule in [TurnRule::Alternating, TurnRule::Wrapped, TurnRule::Literal] {
            assert!(
                switch_with(rule, Target::P1, pos, 0.0).refs.roll_rad < 0.0,
                "{rule:?}"
            );
        }
    }

    #[test]
    fn turn_after_passing_p2_goes_right_under_alternating_across_the_branch_cut() {
        // Just past p^II, flying about along -X: course near +-pi, the atan2 branch cut.
        // The course toward p^I is atan2(15, 59.6) = 0.246 rad.
        let pos = [-29.6, 40.0, 50.0];
        let course_ref = 15.0_f64.atan2(59.6);
        for course in [PI - 0.1, -PI + 0.1] {
            let wrapped = wrap_pi(course_ref - course);
            let alt = switch_with(TurnRule::Alternating, Target::P2, pos, course);
            assert!(
                (alt.course_error_rad - (wrapped + TAU)).abs() < 1e-12,
                "{alt:?}"
            );
            assert!(alt.refs.roll_rad > 0.0, "alternating turns right: {alt:?}");
            let wrp = switch_with(TurnRule::Wrapped, Target::P2, pos, course);
            assert_eq!(wrp.course_error_rad, wrapped);
            assert!(
                wrp.refs.roll_rad < 0.0,
                "wrapped takes the shorter (left) turn"
            );
        }
        // Literal: gamma' and gamma'_ref relative to gamma_to = 0, unwrapped difference: the sense
        // flips when the course crosses the cut behind the take-off course (the loop hazard).
        let lit_left = switch_with(TurnRule::Literal, Target::P2, pos, PI - 0.1);
        let lit_right = switch_with(TurnRule::Literal, Target::P2, pos, -PI + 0.1);
        assert!((lit_left.course_error_rad - (course_ref - (PI - 0.1))).abs() < 1e-12);
        assert!((lit_right.course_error_rad - (course_ref + PI - 0.1)).abs() < 1e-12);
        assert!(lit_left.refs.roll_rad < 0.0 && lit_right.refs.roll_rad > 0.0);
    }

    #[test]
    fn alternating_latch_holds_the_sense_through_the_cut_and_releases_below_90_degrees() {
        let mut c = controller(|_| ());
        in_phase(&mut c, Phase::FigureEight, Some(Target::P2));
        let pos = [-29.6, 40.0, 50.0];
        let course_ref = 15.0_f64.atan2(59.6);
        let mut course = PI - 0.1;
        let first = c.update(&flying(pos, course, 13.0));
        assert_eq!(c.state().turn_latch, Some(TurnSense::Right));
        let mut prev_err = first.course_error_rad;
        let mut released = false;
        for _ in 0..200 {
            course = wrap_pi(course + 0.05); // turning right, through +-pi
            let out = c.update(&flying(pos, course, 13.0));
            let wrapped = wrap_pi(course_ref - course);
            if !released && wrapped.abs() >= TURN_LATCH_RELEASE_RAD {
                assert_eq!(c.state().turn_latch, Some(TurnSense::Right));
                assert!(out.course_error_rad > 0.0);
                // Continuous through the branch cut: the error shrinks by the course step.
                assert!((prev_err - out.course_error_rad - 0.05).abs() < 1e-9);
            } else {
                released = true;
                assert_eq!(c.state().turn_latch, None);
                assert!((out.course_error_rad - wrapped).abs() < 1e-12);
            }
            prev_err = out.course_error_rad;
            if (course - course_ref).abs() < 0.03 {
                break;
            }
        }
        assert!(released);
        // Once released, a large error takes the shorter turn again (straight legs).
        let out = c.update(&flying(pos, PI - 0.1, 13.0));
        assert!(out.course_error_rad < 0.0);
    }

    #[test]
    fn latch_is_not_engaged_when_the_switch_needs_less_than_90_degrees() {
        let pos = [29.6, 55.0, 50.0];
        let course_ref = (-15.0_f64).atan2(-59.6);
        let mut c = controller(|_| ());
        in_phase(&mut c, Phase::FigureEight, Some(Target::P1));
        let out = c.update(&flying(pos, wrap_pi(course_ref - 0.3), 13.0));
        assert_eq!(c.state().turn_latch, None);
        assert!((out.course_error_rad - 0.3).abs() < 1e-12);
    }

    #[test]
    fn transition_turn_is_the_shorter_one_under_alternating() {
        let mut c = controller(|_| ());
        in_phase(&mut c, Phase::Climb, None);
        // (24, 0): p^II is farthest; course ref atan2(40, -54) = 2.504 rad; flying on course -1
        // the shorter turn is left (2.504 + 1 = 3.504 > pi).
        let out = c.update(&flying([24.0, 0.0, 20.0], -1.0, 14.0));
        assert_eq!(out.phase, Phase::Transition);
        assert_eq!(c.state().turn_latch, None);
        assert!((out.course_error_rad - wrap_pi(40.0_f64.atan2(-54.0) + 1.0)).abs() < 1e-12);
        assert!(out.course_error_rad < 0.0);
    }

    #[test]
    fn altitude_law_pitches_up_below_the_target_eq_30() {
        let mut c = controller(|_| ());
        in_phase(&mut c, Phase::FigureEight, Some(Target::P1));
        let below = c.update(&flying([0.0, 0.0, 40.0], 0.0, 13.0));
        assert!((below.refs.pitch_rad - 0.1 / 13.0 * 10.0).abs() < 1e-12);
        let above = c.update(&flying([0.0, 0.0, 60.0], 0.0, 13.0));
        assert!((above.refs.pitch_rad + 0.1 / 13.0 * 10.0).abs() < 1e-12);
        // At rest the floor keeps eq. 30 finite: K_theta / 1 m/s * 10 m.
        let rest = c.update(&flying([0.0, 0.0, 40.0], 0.0, 0.0));
        assert!((rest.refs.pitch_rad - 1.0).abs() < 1e-12);
        assert!(rest.refs.roll_rad.abs() <= 1.0 / (G_M_S2 * 20.0));
    }

    #[test]
    fn state_round_trip_and_mid_mission_start() {
        let mut c = controller(|_| ());
        let s = HighLevelState {
            phase: Phase::FigureEight,
            active_target: Some(Target::P2),
            turn_latch: Some(TurnSense::Left),
        };
        c.set_state(s);
        assert_eq!(c.state(), s);
        // A pattern phase without a target: the farthest one is chosen.
        in_phase(&mut c, Phase::FigureEight, None);
        let out = c.update(&flying([20.0, 50.0, 50.0], 0.0, 13.0));
        assert_eq!(out.active_target, Some(Target::P2.index()));
        assert_eq!(out.phase, Phase::FigureEight);
        // Before the pattern, target and latch are cleared.
        c.set_state(HighLevelState {
            phase: Phase::Climb,
            ..s
        });
        assert_eq!(c.state().active_target, None);
        assert_eq!(c.state().turn_latch, None);
        c.reset();
        assert_eq!(c.state(), HighLevelState::default());
        assert_eq!(c.state().phase, Phase::WaitingOnSlide);
    }

    #[test]
    fn phase_codes_and_names_are_stable() {
        let codes: Vec<u8> = Phase::ALL.iter().map(|p| p.code()).collect();
        assert_eq!(codes, [0, 1, 2, 3]);
        let names: Vec<&str> = Phase::ALL.iter().map(|p| p.name()).collect();
        assert_eq!(
            names,
            ["waiting_on_slide", "climb", "transition", "figure_eight"]
        );
        for p in Phase::ALL {
            assert_eq!(Phase::from_code(p.code()), Some(p));
            let json = serde_json::to_string(&p).expect("serialize");
            assert_eq!(json, format!("\"{}\"", p.name()));
        }
        assert_eq!(Phase::from_code(4), None);
    }

    #[test]
    fn validation_names_the_field() {
        let bad = |f: fn(&mut HighLevelParams)| {
            let mut p = HighLevelParams::default();
            f(&mut p);
            HighLevelController::new(&p).expect_err("invalid").field
        };
        assert_eq!(bad(|p| p.k_phi_1_s = 0.0), "controller.high.k_phi_1_s");
        assert_eq!(
            bad(|p| p.takeoff_course_rad = 4.0),
            "controller.high.takeoff_course_rad"
        );
        assert_eq!(
            bad(|p| p.min_ground_speed_m_s = 8.0),
            "controller.high.min_ground_speed_m_s"
        );
        assert_eq!(
            bad(|p| p.target_2_xyz_m[2] = -1.0),
            "controller.high.target_2_xyz_m[2]"
        );
        // Targets swapped along the take-off course: eq. 29 would be ill-posed.
        assert_eq!(
            bad(|p| std::mem::swap(&mut p.target_1_xyz_m, &mut p.target_2_xyz_m)),
            "controller.high.target_1_xyz_m"
        );
        assert_eq!(
            bad(|p| p.takeoff_course_rad = PI),
            "controller.high.target_1_xyz_m"
        );
    }

    /// The pattern on the paper's kinematic model with a fast roll loop: course rate
    /// gamma' = g phi / |p'| (eqs. 4, 23), roll a first-order lag of phi_ref, altitude
    /// pZ' = |p'| theta_ref (eq. 7), constant speed. Returns the net course change of each
    /// turn (between one switch and the next), in order.
    fn fly_pattern(rule: TurnRule, wind_xy_m_s: [f64; 2]) -> Vec<f64> {
        const DT_S: f64 = 0.02;
        const ROLL_LAG_S: f64 = 0.3;
        let mut c = controller(|p| p.turn_rule = rule);
        in_phase(&mut c, Phase::Climb, None);
        let airspeed = 13.0;
        let (mut x, mut y, mut z, mut heading, mut roll) = (20.0, 0.0, 19.0, 0.0_f64, 0.0);
        let mut turns = Vec::new();
        let mut turned = 0.0;
        let mut last_target = None;
        let mut last_phase = Phase::Climb;
        for _ in 0..(240.0 / DT_S) as usize {
            let vx = airspeed * heading.cos() + wind_xy_m_s[0];
            let vy = airspeed * heading.sin() + wind_xy_m_s[1];
            let mut meas = flying([x, y, z], 0.0, 0.0);
            meas.velocity_xyz_m_s = [vx, vy, 0.0];
            let out = c.update(&meas);
            if out.phase == Phase::FigureEight && out.active_target != last_target {
                // The first switch ends the transition leg, which is not a pattern turn.
                if last_phase == Phase::FigureEight {
                    turns.push(turned);
                }
                turned = 0.0;
            }
            last_target = out.active_target;
            last_phase = out.phase;
            let speed = (vx * vx + vy * vy).sqrt();
            roll += DT_S / ROLL_LAG_S * (out.refs.roll_rad - roll);
            let rate = G_M_S2 * roll / speed;
            heading += rate * DT_S;
            turned += rate * DT_S;
            x += vx * DT_S;
            y += vy * DT_S;
            z += speed * out.refs.pitch_rad.clamp(-0.5, 0.5) * DT_S;
        }
        turns
    }

    #[test]
    fn alternating_flies_a_figure_eight_and_wrapped_an_oval() {
        for wind in [[0.0, 0.0], [-4.0, 0.0], [4.0, 0.0], [0.0, 3.5]] {
            let eight = fly_pattern(TurnRule::Alternating, wind);
            assert!(eight.len() >= 4, "{wind:?}: {eight:?}");
            for pair in eight.windows(2) {
                // Each leg from one switch to the next turns opposite to the previous one.
                assert!(pair[0] * pair[1] < 0.0, "{wind:?}: {eight:?}");
            }
            for t in &eight {
                assert!(t.abs() < 1.6 * PI, "no loop-around: {wind:?}: {eight:?}");
            }
        }
        let oval = fly_pattern(TurnRule::Wrapped, [0.0, 0.0]);
        assert!(oval.len() >= 4, "{oval:?}");
        let sense = oval[0].signum();
        assert!(oval.iter().all(|t| t.signum() == sense), "{oval:?}");
    }
}
