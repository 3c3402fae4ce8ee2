//! [`TaskEnv::reset`]: the episode's start (the FigureEight's reference take-off, the
//! take-off task's standstill).

use rand::{Rng, SeedableRng};

use super::{Episode, EpisodeLog, TaskEnv};
use crate::controller::{LowLevelController, Phase, Target};
use crate::landing::landing_order_due;
use crate::measurements::OnboardMeasurements;
use crate::metrics::{Recorder, TwistCounter};
use crate::mission::{ClosedLoop, MissionEvents, SampledSystem};
use crate::rng::SimRng;
use crate::sim::Contact;
use crate::task::TaskError;
use crate::task::landing::LandingEpisode;
use crate::task::params::TaskKind;
use crate::telemetry::Record;

/// The most decisions the action log reserves at a reset (64 kB of actions); the default
/// episodes' 1 200 fit.
const ACTION_LOG_RESERVE: u64 = 4096;

/// Attempts at a FigureEight reset before giving up: each failed take-off (crash, divergence,
/// no safe altitude within [`MAX_TAKEOFF_S`]) redraws the episode with the next seed.
pub const MAX_RESET_ATTEMPTS: u32 = 5;
/// A FigureEight reset fails if the reference controller has not reached the safe altitude
/// after this long (s); it does so in about 4 s in the paper's conditions.
pub const MAX_TAKEOFF_S: f64 = 60.0;

impl TaskEnv {
    /// Starts a new episode and returns its first observation. `Some(seed)` restarts the seed
    /// sequence from `seed`; `None` continues it.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<&[f32], TaskError> {
        if let Some(s) = seed {
            self.seed_seq = SimRng::seed_from_u64(s);
        }
        let log_start = self.seed_seq.clone();
        // Cloned only when changed: a reset of unchanged parameters allocates nothing.
        if self.next_params != self.episode_params {
            self.set_episode_params(self.next_params.clone())?;
        }
        // The recorder's and the action log's storage are reused from episode to episode.
        let (mut recorder, mut actions) = match self.episode.take() {
            Some(e) => (e.recorder, e.log.actions),
            None => (None, Vec::new()),
        };
        let mut last = String::new();
        let attempts = match self.episode_params.kind {
            TaskKind::FigureEight | TaskKind::Landing => MAX_RESET_ATTEMPTS,
            // From standstill nothing can fail before the agent acts.
            TaskKind::TakeoffFigureEight | TaskKind::TakeoffFlyLand => 1,
        };
        for _ in 0..attempts {
            let episode_seed: u64 = self.seed_seq.random();
            match self.start_episode(episode_seed)? {
                Ok(mut ep) => {
                    actions.clear();
                    // The log's storage grows once, in the first episode, not while it is
                    // flown (bounded: a long episode's log still grows as it needs).
                    actions.reserve(
                        usize::try_from(self.max_steps.min(ACTION_LOG_RESERVE)).unwrap_or(0),
                    );
                    ep.log = EpisodeLog {
                        seed_sequence: log_start,
                        options: self.episode_options.clone(),
                        actions,
                    };
                    if self.recording {
                        let mut rec = recorder.take().unwrap_or_else(|| {
                            Box::new(Recorder::new(&self.episode_params.mission))
                        });
                        rec.clear();
                        rec.push(&Record::capture(
                            ep.system.sim(),
                            &Self::guidance(&self.pattern, &ep),
                        ));
                        ep.recorder = Some(rec);
                    }
                    // A take-off that ends in a non-finite state has failed above already.
                    Self::write_obs(
                        &mut self.obs[..self.dim],
                        &self.episode_params,
                        &self.pattern,
                        &ep,
                    );
                    self.episode = Some(ep);
                    return Ok(self.observation());
                }
                Err(cause) => last = cause,
            }
        }
        let changes = self.episode_params.mission_changes(6);
        if !changes.is_empty() {
            last.push_str(&format!(
                "; the mission (the options' `params`) differs from the paper's in {}",
                changes.join(", ")
            ));
        }
        Err(TaskError::ResetFailed {
            attempts,
            cause: last,
        })
    }

    /// Builds the episode of `episode_seed`. The outer error is a parameter error; the inner
    /// one a failed take-off (FigureEight), to be retried with another seed.
    fn start_episode(&self, episode_seed: u64) -> Result<Result<Episode, String>, TaskError> {
        let mut rng = SimRng::seed_from_u64(episode_seed);
        let wind = self
            .episode_params
            .wind
            .draw(&mut rng, self.episode_params.mission.sim.takeoff_course_rad)?;
        let sim_seed: u64 = rng.random();
        let sim = self.start.sim.instantiate(&wind, sim_seed)?;
        let controller = &self.start.controller;
        let params = &self.episode_params;
        let course = params.mission.sim.takeoff_course_rad;
        let mut twist = TwistCounter::new(course);
        let (mut system, low, handed_over, events, measured) = match params.kind {
            TaskKind::TakeoffFigureEight | TaskKind::TakeoffFlyLand => (
                SampledSystem::new(sim),
                controller.low().clone(),
                None,
                MissionEvents::default(),
                None,
            ),
            TaskKind::FigureEight => {
                match Self::reference_takeoff(ClosedLoop::with_controller(sim, controller.clone()))
                {
                    Ok((system, low, target, events)) => (system, low, target, events, None),
                    Err(cause) => return Ok(Err(cause)),
                }
            }
            TaskKind::Landing => {
                match Self::reference_until_order(
                    ClosedLoop::with_controller(sim, controller.clone()),
                    params.landing.order_after_s,
                    &mut twist,
                ) {
                    Ok((system, low, events, meas)) => {
                        (system, low, Some(Target::P1), events, Some(meas))
                    }
                    Err(cause) => return Ok(Err(cause)),
                }
            }
        };
        let phase = params.kind.reset_phase();
        // The Landing reset hands over at the order's sample, whose measurement the reference
        // controller has used already: the agent's first observation is that sample's.
        let meas = measured.unwrap_or_else(|| system.measure());
        let true_meas = system.sim().true_measurements();
        let truth = true_meas.position_xyz_m;
        // The target the reference controller chose at the switch (eq. 26), or the farthest.
        let target = handed_over.unwrap_or_else(|| self.pattern.farthest(truth));
        // The reference's take-off climbs straight along the slide's course, so the twist at
        // the hand-over is the heading's change since the launch, within half a turn (the
        // Landing reset has counted it through the figure-of-eight).
        twist.push(true_meas.yaw_rad);
        let mut landing = params
            .kind
            .lands()
            .then(|| Box::new(LandingEpisode::new(params)));
        if params.kind == TaskKind::Landing {
            system.begin_landing();
            if let Some(l) = landing.as_deref_mut() {
                l.begin(system.sim(), &true_meas);
            }
        }
        Ok(Ok(Episode {
            low,
            meas,
            refs: None,
            phase,
            target,
            target_distance_m: self.pattern.horizontal_distance_m(target, truth),
            stalled_s: 0.0,
            twist,
            events,
            recorder: None,
            steps: 0,
            episode_return: 0.0,
            done: false,
            start_t_s: system.sim().time_s(),
            system,
            wind,
            episode_seed,
            sim_seed,
            log: EpisodeLog::default(),
            landing,
        }))
    }

    /// The Landing start: the reference controller takes off and flies the figure-of-eight
    /// until the landing order's sample (the cycle's rule, [`landing_order_due`], after
    /// `order_after_s`), counting the twist; returns the system before that sample's hold, the
    /// low level, the events and the sample's measurement. The error is why the flight failed.
    fn reference_until_order(
        mut cl: ClosedLoop,
        order_after_s: f64,
        twist: &mut TwistCounter,
    ) -> Result<
        (
            SampledSystem,
            LowLevelController,
            MissionEvents,
            OnboardMeasurements,
        ),
        String,
    > {
        // The order comes at the first p^II -> p^I switch after `order_after_s`: within one
        // eight (about 20 s) of it, unless the pattern never switches.
        let give_up_s = order_after_s.max(MAX_TAKEOFF_S) + MAX_TAKEOFF_S;
        loop {
            let before = cl.controller().high().state().active_target;
            let (meas, inputs) = cl.decide();
            let after = cl.controller().high().state().active_target;
            if landing_order_due(before, after, cl.sim().time_s(), order_after_s) {
                let events = *cl.events();
                let (system, controller) = cl.into_parts();
                return Ok((system, controller.low().clone(), events, meas));
            }
            if let Err(e) = cl.hold(inputs) {
                return Err(format!("the reference flight diverged: {e}"));
            }
            if cl.sim().contact() == Contact::Crashed {
                return Err(format!(
                    "the reference flight crashed at t = {:.2} s",
                    cl.sim().time_s()
                ));
            }
            if cl.sim().contact() == Contact::Flying {
                twist.push(cl.sim().true_measurements().yaw_rad);
            }
            if cl.sim().time_s() > give_up_s {
                return Err(format!(
                    "the reference flight gave no landing order (a switch to p^I after \
                     {order_after_s} s) within {give_up_s} s"
                ));
            }
        }
    }

    /// The FigureEight start: the reference controller flies until the safe-altitude switch
    /// (eq. 26), and the agent takes over where the paper's transition begins, with the
    /// controller's low-level loops (their memory, if any), its active target and its events;
    /// the high level is dropped. The error is why the take-off failed.
    fn reference_takeoff(
        mut cl: ClosedLoop,
    ) -> Result<
        (
            SampledSystem,
            LowLevelController,
            Option<Target>,
            MissionEvents,
        ),
        String,
    > {
        loop {
            if let Err(e) = cl.sample() {
                return Err(format!("take-off diverged: {e}"));
            }
            if cl.sim().contact() == Contact::Crashed {
                return Err(format!(
                    "the reference take-off crashed at t = {:.2} s",
                    cl.sim().time_s()
                ));
            }
            if cl.controller().high().state().phase == Phase::Transition {
                break;
            }
            if cl.sim().time_s() > MAX_TAKEOFF_S {
                return Err(format!(
                    "the reference take-off did not reach the safe altitude in {MAX_TAKEOFF_S} s"
                ));
            }
        }
        let events = *cl.events();
        let (system, controller) = cl.into_parts();
        let target = controller.high().state().active_target;
        Ok((system, controller.low().clone(), target, events))
    }
}
