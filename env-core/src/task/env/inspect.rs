//! Read access to a [`TaskEnv`]'s episode: its phase, seeds, simulation, metrics, telemetry.

use super::TaskEnv;
use crate::controller::{Pattern, Phase, Target};
use crate::landing::LandingReport;
use crate::metrics::FlightMetrics;
use crate::mission::MissionEvents;
use crate::rng::SimRng;
use crate::sim::Simulation;
use crate::task::LandingMetrics;
use crate::telemetry::Record;
use crate::wind::WindParams;

impl TaskEnv {
    /// The task's phase, named as the controller's: `waiting_on_slide` on the slide, `climb`
    /// in flight below the safe altitude, `transition` from the safe altitude (where the
    /// FigureEight episodes start) to the first zone switch, `figure_eight` after it.
    pub fn phase(&self) -> Option<Phase> {
        self.episode.as_ref().map(|e| e.phase)
    }

    /// The active target, `None` before the first reset.
    pub fn active_target(&self) -> Option<Target> {
        self.episode.as_ref().map(|e| e.target)
    }

    /// The task's pattern (targets, switching rule).
    pub fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    /// True once the episode has terminated or been truncated (or before the first reset).
    pub fn is_done(&self) -> bool {
        self.episode.as_ref().is_none_or(|e| e.done)
    }

    /// Decisions taken in this episode.
    pub fn steps(&self) -> u64 {
        self.episode.as_ref().map_or(0, |e| e.steps)
    }

    /// The sum of this episode's rewards so far (0 before the first reset).
    pub fn episode_return(&self) -> f64 {
        self.episode.as_ref().map_or(0.0, |e| e.episode_return)
    }

    /// Simulated time (s) since standstill; 0 before the first reset.
    pub fn time_s(&self) -> f64 {
        self.episode
            .as_ref()
            .map_or(0.0, |e| e.system.sim().time_s())
    }

    /// The tether's net twist (turns) since the launch, None before the first reset.
    pub fn twist_turns(&self) -> Option<f64> {
        self.episode.as_ref().map(|ep| ep.twist.turns())
    }

    /// Simulated time (s) at which the agent took over.
    pub fn episode_start_s(&self) -> Option<f64> {
        self.episode.as_ref().map(|e| e.start_t_s)
    }

    /// The seed of the current episode (drawn from the seed sequence).
    pub fn episode_seed(&self) -> Option<u64> {
        self.episode.as_ref().map(|e| e.episode_seed)
    }

    /// The seed of the current episode's simulation (`Simulation::new`, `run_mission`).
    pub fn sim_seed(&self) -> Option<u64> {
        self.episode.as_ref().map(|e| e.sim_seed)
    }

    /// The wind of the current episode.
    pub fn wind(&self) -> Option<&WindParams> {
        self.episode.as_ref().map(|e| &e.wind)
    }

    /// The simulation of the current episode (read access: its state, for tests and viewers;
    /// a policy must not read it).
    pub fn simulation(&self) -> Option<&Simulation> {
        self.episode.as_ref().map(|e| e.system.sim())
    }

    /// The seed sequence now: where the next seedless reset draws its episode seed.
    pub fn seed_sequence(&self) -> &SimRng {
        &self.seed_seq
    }

    /// Records the flight metrics of every episode from the next reset on (off by default: it
    /// costs a telemetry record per 50 Hz tick and the storage of the pattern window's samples).
    pub fn set_recording(&mut self, on: bool) {
        self.recording = on;
    }

    /// The flight metrics of the current episode so far ([`crate::metrics`]: the episode
    /// window from its first observation), `None` before the first reset or when not recording.
    pub fn episode_metrics(&self) -> Option<FlightMetrics> {
        let ep = self.episode.as_ref()?;
        let events = MissionEvents {
            plant: *ep.system.sim().events(),
            ..ep.events
        };
        Some(ep.recorder.as_ref()?.metrics(&events))
    }

    /// Every declared signal now ([`crate::telemetry`]); `None` before the first reset. The
    /// guidance signals are the task's: the last action's references (NaN in surfaces mode and
    /// before the first step), the course toward the active target (eq. 28, from the true
    /// position) and its altitude, the task's phase and target.
    pub fn telemetry(&self) -> Option<Record> {
        let ep = self.episode.as_ref()?;
        Some(Record::capture(
            ep.system.sim(),
            &Self::guidance(&self.pattern, ep),
        ))
    }

    /// A landing task's figures so far (the cycle's [`LandingReport`], from the core's landing
    /// events and the task's verdict); `None` before the first reset and in the other tasks.
    pub fn landing_report(&self) -> Option<LandingReport> {
        let ep = self.episode.as_ref()?;
        Some(ep.landing.as_ref()?.judge.report(ep.system.sim()))
    }

    /// A landing task's metrics so far ([`LandingMetrics`] of [`Self::landing_report`]).
    pub fn landing_metrics(&self) -> Option<LandingMetrics> {
        self.landing_report().map(|r| LandingMetrics::of(&r))
    }
}
