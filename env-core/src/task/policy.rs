//! The paper's controller as a policy on the task's observation: [`ReferencePolicy`] (the same
//! name as the Python class that binds it, `tetherfly._core.ReferencePolicy`, and the SB3-style
//! wrapper `tetherfly.ReferencePolicy`). [`crate::controller::ReferenceController`] is the same
//! controller on the measurements, as the mission flies it.
//!
//! It reads nothing but the observation: it rebuilds the on-board measurements from it
//! ([`measurements_from_observation`]: position = p^I minus its relative vector, yaw from its
//! sine and cosine, body rates from the Euler rates), runs the paper's high level (eqs. 17-31)
//! from the per-environment memory [`HighLevelState`], and
//! - in guidance mode normalises the references into [-1, 1] with the task's ranges
//!   (saturating: a reference outside the range is clipped to it);
//! - in surfaces mode runs the low level (eqs. 10-15) too and normalises its inputs.
//!
//! In a coordinated task (`coordinated`) the policy's fourth component is the reel speed: with
//! `reel_speed_action = commanded` the coordinated law ([`CoordinatedWinchLaw`]) on the
//! observation's link signals, normalised with the winch's range; with `ignored` 0 (the
//! station's spring-zone law drives the winch: the paper's decoupled system).
//!
//! In a landing task, from the observation's `landing_ordered` flag on, the policy is the
//! reference landing guidance ([`LandingGuidance`], `landing::Cycle`'s) on the same
//! measurements, its memory ([`LandingGuidanceState`]) in the policy's state: in guidance mode
//! its references, in surfaces mode the low level's inputs on them.
//!
//! The low level is memoryless with the default `reference_rate = disturbance`; with
//! `backward_difference` the policy's low level has no previous reference (rate term zero),
//! because the policy's state is only the high level's memory.

use super::action::{IDX_REEL_SPEED, MAX_ACTION_DIM, action_dim};
use super::observation::{
    IDX_LANDING_ORDERED, ObservationLayout, link_signals_from_observation,
    measurements_from_observation, obs_dim,
};
use super::params::{ActionMode, GuidanceRanges, SurfaceRanges, TaskKind, TaskParams};
use super::{TaskError, range_to_normalized};
use crate::controller::{
    CONTROL_PERIOD_S, CoordinatedWinchLaw, HighLevelController, HighLevelState, LandingGuidance,
    LandingGuidanceState, LowLevelController, Phase, Target, TurnSense,
};
use crate::measurements::ControlInputs;
use crate::navigation::VerticalEstimate;

/// Size of the encoded state of one environment ([`encode_state`]): the paper's high level
/// (phase code, active target code, latch code), then the landing guidance's (active, phase
/// code, captured, side, lateral integral, vertical integral present, vertical integral, last
/// pitch reference, flight-path integral, then its vertical navigation filter's: present,
/// altitude, climb rate, acceleration correction, last vertical acceleration).
pub const POLICY_STATE_DIM: usize = 17;

/// The reference policy's memory for one environment.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PolicyState {
    /// The paper's high level.
    pub high: HighLevelState,
    /// The landing guidance's, from the landing order on (landing tasks).
    pub landing: Option<LandingGuidanceState>,
}

/// One action of the policy: the task's width of components (3, or 4 with `coordinated`),
/// read as a slice (`env.step(&action)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolicyAction {
    values: [f32; MAX_ACTION_DIM],
    len: usize,
}

impl std::ops::Deref for PolicyAction {
    type Target = [f32];

    fn deref(&self) -> &[f32] {
        &self.values[..self.len]
    }
}

/// The reference policy for one task configuration.
#[derive(Debug, Clone)]
pub struct ReferencePolicy {
    kind: TaskKind,
    mode: ActionMode,
    guidance: GuidanceRanges,
    surfaces: SurfaceRanges,
    high: HighLevelController,
    low: LowLevelController,
    /// The coordinated law and the winch's range, when the policy commands the reel speed.
    winch: Option<(CoordinatedWinchLaw, [f64; 2])>,
    /// The landing guidance before its first sample (landing tasks).
    landing: Option<LandingGuidance>,
    dim: usize,
    action_dim: usize,
}

impl ReferencePolicy {
    pub fn new(params: &TaskParams) -> Result<Self, TaskError> {
        let params = params.checked()?;
        let c = &params.mission.controller;
        Ok(Self {
            kind: params.kind,
            mode: params.action_mode,
            guidance: params.guidance,
            surfaces: params.surfaces,
            high: HighLevelController::new(&c.high)?,
            low: LowLevelController::new(&c.low)?,
            winch: params.commands_reel_speed().then(|| {
                let sim = &params.mission.sim;
                let range = params.reel_speed_range_m_s();
                let law = CoordinatedWinchLaw::new(
                    &params.coordinated_law,
                    sim.takeoff_course_rad,
                    sim.launcher.rail_height_m,
                    range,
                );
                (law, range)
            }),
            landing: if params.kind.lands() {
                let g = params.landing.guidance_params(&params.mission.sim);
                Some(LandingGuidance::new(&g, &c.low)?)
            } else {
                None
            },
            dim: obs_dim(ObservationLayout::of(&params)),
            action_dim: action_dim(params.coordinated),
        })
    }

    pub fn obs_dim(&self) -> usize {
        self.dim
    }

    /// The action's width (4 in a coordinated task).
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }

    /// The memory at an episode's first observation: waiting on the slide for the take-off
    /// tasks; for FigureEight, the transition toward the observed active zone (where the
    /// reference controller was when it handed over); for Landing, the landing guidance not
    /// yet begun (it begins at the first observation, as the cycle's at the order).
    pub fn initial_state(&self, obs: &[f32]) -> PolicyState {
        let high = match self.kind {
            TaskKind::TakeoffFigureEight | TaskKind::TakeoffFlyLand => HighLevelState::default(),
            TaskKind::FigureEight | TaskKind::Landing => {
                let (_, zone) =
                    measurements_from_observation(obs, self.high.pattern().targets_xyz_m());
                HighLevelState {
                    phase: if self.kind == TaskKind::Landing {
                        Phase::FigureEight
                    } else {
                        Phase::Transition
                    },
                    active_target: Some(zone),
                    turn_latch: None,
                }
            }
        };
        PolicyState {
            high,
            landing: None,
        }
    }

    /// The action for one observation ([`Self::action_dim`] components); updates `state`.
    pub fn act(&self, obs: &[f32], state: &mut PolicyState) -> PolicyAction {
        let targets = self.high.pattern().targets_xyz_m();
        let (meas, _) = measurements_from_observation(obs, targets);
        // A copy of the configured controller per call: the policy itself holds no episode
        // state, so one instance serves any number of environments (and threads).
        let ordered = obs.get(IDX_LANDING_ORDERED).is_some_and(|&f| f > 0.5);
        let out = match &self.landing {
            Some(template) if ordered => {
                let mut g = template.clone();
                match state.landing {
                    Some(s) => g.set_state(s),
                    None => g.begin(&meas),
                }
                let refs = g.update(&meas).refs;
                state.landing = Some(g.state());
                Decision {
                    refs,
                    passive: false,
                }
            }
            _ => {
                let mut high = self.high.clone();
                high.set_state(state.high);
                let out = high.update(&meas);
                state.high = high.state();
                Decision {
                    refs: out.refs,
                    passive: out.passive,
                }
            }
        };
        let flight = match self.mode {
            ActionMode::Guidance => {
                let g = &self.guidance;
                [
                    range_to_normalized(out.refs.roll_rad, g.roll_ref_rad),
                    range_to_normalized(out.refs.pitch_rad, g.pitch_ref_rad),
                    range_to_normalized(out.refs.airspeed_m_s, g.airspeed_ref_m_s),
                ]
            }
            ActionMode::Surfaces => {
                let u = if out.passive {
                    ControlInputs::default()
                } else {
                    self.low.clone().update(&out.refs, &meas, CONTROL_PERIOD_S)
                };
                let s = &self.surfaces;
                [
                    range_to_normalized(u.aileron_rad, s.aileron_rad),
                    range_to_normalized(u.elevator_rad, s.elevator_rad),
                    range_to_normalized(u.thrust_n, s.thrust_n),
                ]
            }
        };
        let mut values = [0.0f32; MAX_ACTION_DIM];
        values[..3].copy_from_slice(&flight);
        if let Some((law, range)) = &self.winch {
            let link = link_signals_from_observation(obs, targets);
            values[IDX_REEL_SPEED] = range_to_normalized(law.reel_speed_m_s(&link), *range);
        }
        PolicyAction {
            values,
            len: self.action_dim,
        }
    }

    /// Actions for `n = obs.len() / obs_dim` observations (row-major). `states[i]` is env i's
    /// memory; it is reset to [`ReferencePolicy::initial_state`] where `episode_start[i]`.
    pub fn predict(
        &self,
        obs: &[f32],
        states: &mut [PolicyState],
        episode_start: Option<&[bool]>,
        actions: &mut [f32],
    ) -> Result<(), TaskError> {
        let n = states.len();
        let check = |what: &'static str, expected: usize, got: usize| {
            if expected == got {
                Ok(())
            } else {
                Err(TaskError::Shape {
                    what,
                    expected,
                    got,
                })
            }
        };
        check("observations", n * self.dim, obs.len())?;
        let width = self.action_dim;
        check("actions", n * width, actions.len())?;
        if let Some(starts) = episode_start {
            check("episode_start", n, starts.len())?;
        }
        for (i, state) in states.iter_mut().enumerate() {
            let o = &obs[i * self.dim..(i + 1) * self.dim];
            if episode_start.is_some_and(|s| s[i]) {
                *state = self.initial_state(o);
            }
            let a = self.act(o, state);
            actions[i * width..(i + 1) * width].copy_from_slice(&a);
        }
        Ok(())
    }
}

/// What the policy's high level (the paper's or the landing's) decided.
struct Decision {
    refs: crate::controller::References,
    passive: bool,
}

/// (phase code, active target: -1 none / 0 p^I / 1 p^II, latch: 0 none / 1 right / -1 left),
/// then the landing guidance's (see [`POLICY_STATE_DIM`]; zeros before the order).
pub fn encode_state(s: &PolicyState) -> [f64; POLICY_STATE_DIM] {
    let h = &s.high;
    let l = s.landing.map_or([0.0; 14], |l| {
        let v = l.vertical_estimate;
        let e = v.unwrap_or_default();
        [
            1.0,
            f64::from(l.phase.code()),
            f64::from(u8::from(l.captured)),
            l.side,
            l.lateral_integral_m_s,
            f64::from(u8::from(l.vertical_integral_m_s.is_some())),
            l.vertical_integral_m_s.unwrap_or(0.0),
            l.last_pitch_ref_rad,
            l.path_integral_rad,
            f64::from(u8::from(v.is_some())),
            e.altitude_m,
            e.climb_rate_m_s,
            e.accel_correction_m_s2,
            e.accel_up_m_s2,
        ]
    });
    [
        f64::from(h.phase.code()),
        h.active_target.map_or(-1.0, |t| t.index() as f64),
        match h.turn_latch {
            None => 0.0,
            Some(TurnSense::Right) => 1.0,
            Some(TurnSense::Left) => -1.0,
        },
        l[0],
        l[1],
        l[2],
        l[3],
        l[4],
        l[5],
        l[6],
        l[7],
        l[8],
        l[9],
        l[10],
        l[11],
        l[12],
        l[13],
    ]
}

/// The inverse of [`encode_state`]; any other code is an error naming the component.
pub fn decode_state(code: &[f64; POLICY_STATE_DIM]) -> Result<PolicyState, TaskError> {
    let high = decode_high(code)?;
    let bad = |index: usize, allowed: &'static str| TaskError::InvalidPolicyState {
        index,
        value: code[index],
        allowed,
    };
    let flag = |i: usize| match code[i] {
        0.0 => Ok(false),
        1.0 => Ok(true),
        _ => Err(bad(i, "0 or 1")),
    };
    if !flag(3)? {
        return Ok(PolicyState {
            high,
            landing: None,
        });
    }
    let phase = (code[4].fract() == 0.0 && (4.0..=8.0).contains(&code[4]))
        .then(|| Phase::from_code(code[4] as u8))
        .flatten()
        .ok_or(bad(4, "a landing phase code 4 to 8"))?;
    let side = match code[6] {
        1.0 => 1.0,
        -1.0 => -1.0,
        _ => return Err(bad(6, "1 (right) or -1 (left)")),
    };
    for i in [7, 9, 10, 11, 13, 14, 15, 16] {
        if !code[i].is_finite() {
            return Err(bad(i, "a finite number"));
        }
    }
    Ok(PolicyState {
        high,
        landing: Some(LandingGuidanceState {
            phase,
            captured: flag(5)?,
            side,
            lateral_integral_m_s: code[7],
            vertical_integral_m_s: flag(8)?.then_some(code[9]),
            last_pitch_ref_rad: code[10],
            path_integral_rad: code[11],
            vertical_estimate: flag(12)?.then_some(VerticalEstimate {
                altitude_m: code[13],
                climb_rate_m_s: code[14],
                accel_correction_m_s2: code[15],
                accel_up_m_s2: code[16],
            }),
        }),
    })
}

/// The paper's high level's part of [`decode_state`].
fn decode_high(code: &[f64; POLICY_STATE_DIM]) -> Result<HighLevelState, TaskError> {
    let bad = |index: usize, allowed: &'static str| TaskError::InvalidPolicyState {
        index,
        value: code[index],
        allowed,
    };
    // Exact small integers: compare as integers after checking integrality.
    let int = |i: usize| {
        let c = code[i];
        (c.fract() == 0.0 && c.abs() <= 8.0).then_some(c as i8)
    };
    let phase = match int(0) {
        Some(c @ 0..=3) => Phase::from_code(c as u8).ok_or(bad(0, "a phase code 0, 1, 2 or 3"))?,
        _ => return Err(bad(0, "a phase code 0, 1, 2 or 3")),
    };
    let active_target = match int(1) {
        Some(-1) => None,
        Some(0) => Some(Target::P1),
        Some(1) => Some(Target::P2),
        _ => return Err(bad(1, "-1 (none), 0 (p^I) or 1 (p^II)")),
    };
    let turn_latch = match int(2) {
        Some(0) => None,
        Some(1) => Some(TurnSense::Right),
        Some(-1) => Some(TurnSense::Left),
        _ => return Err(bad(2, "0 (none), 1 (right) or -1 (left)")),
    };
    Ok(HighLevelState {
        phase,
        active_target,
        turn_latch,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn code(head: [f64; 3]) -> [f64; POLICY_STATE_DIM] {
        let mut c = [0.0; POLICY_STATE_DIM];
        c[..3].copy_from_slice(&head);
        c
    }

    #[test]
    fn state_codes_round_trip_and_reject_garbage() {
        let landing = LandingGuidanceState {
            phase: Phase::LandingFinal,
            captured: true,
            lateral_integral_m_s: -0.25,
            vertical_integral_m_s: Some(1.5),
            last_pitch_ref_rad: 0.05,
            side: -1.0,
            path_integral_rad: 0.01,
            vertical_estimate: Some(VerticalEstimate {
                altitude_m: 1.6,
                climb_rate_m_s: -0.7,
                accel_correction_m_s2: 0.02,
                accel_up_m_s2: -0.1,
            }),
        };
        // The paper's controller's phases; the landing's belong to the landing guidance.
        for phase in Phase::ALL.into_iter().filter(|p| !p.is_landing()) {
            for active_target in [None, Some(Target::P1), Some(Target::P2)] {
                for turn_latch in [None, Some(TurnSense::Right), Some(TurnSense::Left)] {
                    for landing in [
                        None,
                        Some(landing),
                        Some(LandingGuidanceState {
                            vertical_integral_m_s: None,
                            vertical_estimate: None,
                            ..landing
                        }),
                    ] {
                        let s = PolicyState {
                            high: HighLevelState {
                                phase,
                                active_target,
                                turn_latch,
                            },
                            landing,
                        };
                        assert_eq!(decode_state(&encode_state(&s)).unwrap(), s);
                    }
                }
            }
        }
        assert!(decode_state(&code([4.0, -1.0, 0.0])).is_err());
        assert!(decode_state(&code([1.5, -1.0, 0.0])).is_err());
        assert!(decode_state(&code([1.0, f64::NAN, 0.0])).is_err());
        assert!(decode_state(&code([1.0, 0.0, 2.0])).is_err());
        let good = encode_state(&PolicyState {
            high: HighLevelState::default(),
            landing: Some(landing),
        });
        for (index, value) in [
            (3, 0.5),
            (4, 3.0),
            (5, 2.0),
            (6, 0.0),
            (7, f64::NAN),
            (8, -1.0),
            (12, 0.5),
            (14, f64::INFINITY),
        ] {
            let mut c = good;
            c[index] = value;
            let e = decode_state(&c).unwrap_err();
            assert!(
                matches!(e, TaskError::InvalidPolicyState { index: i, .. } if i == index),
                "{index}: {e}"
            );
        }
    }
}
