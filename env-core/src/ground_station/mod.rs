//! The ground station: slide launcher (with the aircraft's cradle), winch, mass-spring
//! tensioner and the winch controller
//! (paper Sec. II-A and II-C, Table I; the estimates in docs/model.md, "Sources of the
//! parameters"). The equations,
//! signs and sources are in `docs/model.md, "Ground station"`.
//!
//! Tether path on the ground. From the drum the tether runs through an internal path of length
//! `internal_path_m` (measured with the spring uncompressed), around the tensioner pulley (180
//! degree wrap: the spring sees 2 T), along the rails to the pulley on the slide, and from there
//! to the aircraft. The tension pulls the pulley in the direction that shortens the loop, so
//! compressing the spring by x_s gives 2 x_s of line to the aircraft: that is how the tensioner
//! softens a pull (the virtual work T dL = 2T dx balances). Moving the slide forward by s
//! lengthens the ground path by s. The free length from the slide pulley is therefore
//!
//! ```text
//! L_free = L_out - internal_path_m + 2 x_s - s,   L_free' = r_w omega + 2 x_s' - s'
//! ```
//!
//! (The opposite sign, `L_free = L_unreeled - 2 x_s`, with x_s the compression makes the
//! tensioner a negative stiffness in series with the line, which is unstable.)
//!
//! The tether itself is not modelled here: the integrator computes the tension T from the
//! geometry (L_free against the distance from the slide pulley to the aircraft) and passes it to
//! [`GroundStation::step`], with the load that rides on the slide.
//!
//! ```
//! use tetherfly_core::ground_station::{GroundStation, GroundStationParams, SlideLoad};
//!
//! let params = GroundStationParams::default();
//! let mut gs = GroundStation::new(&params, 0.5)?;
//! let dt = 1e-3;
//! for i in 0..2000 {
//!     let t = i as f64 * dt;
//!     // The spring's rest tension; a real run computes it from the tether.
//!     let load = SlideLoad { mass_kg: 1.2, force_along_rail_n: 0.0 };
//!     gs.step(t, dt, gs.equilibrium_tension_n(), load);
//! }
//! assert!(gs.slide_position_m() > 2.0 && gs.slide_position_m() < 4.2);
//! # Ok::<(), tetherfly_core::ParamError>(())
//! ```

mod deck;
mod landing;
mod launcher;
mod motor;
mod slide;
mod tensioner;
mod winch;
mod winch_control;

pub use deck::{Deck, DeckContact, DeckParams, DeckPosition};
pub use landing::{CatchPhase, LandingStationParams, RailsApproach};
pub use launcher::{Cradle, Launcher, LauncherParams};
pub use motor::{FOLDBACK_RELEASE_FRACTION, MotorParams};
pub use slide::{LaunchPhase, SlideLoad, SlideParams};
pub use tensioner::TensionerParams;
pub use winch::WinchParams;
pub use winch_control::{SpringZone, WinchControlMode, WinchControlParams, WinchLawRad};

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_range};
use crate::measurements::GroundMeasurements;
use landing::LandingStation;
use slide::{LaunchProfile, Slide};
use tensioner::Tensioner;
use winch::Winch;
use winch_control::WinchController;

/// Internal integration step: a longer `dt_s` is split into equal substeps no longer than this
/// (s). The stiffest ground-station mode is the winch speed loop (150 rad/s), for which explicit
/// steps stay accurate well below 1/150 s.
pub const MAX_SUBSTEP_S: f64 = 1e-3;
/// Longest step [`GroundStation::step`] accepts (s); longer ones are rejected as invalid input.
pub const MAX_STEP_S: f64 = 1.0;
/// Bound applied to the magnitude of the tension and of the slide load's force (N), far beyond
/// anything physical (the tether's breaking load is about 1.3 kN), so that a runaway upstream
/// cannot overflow the ground station's arithmetic.
pub const MAX_INPUT_FORCE_N: f64 = 1.0e6;
/// Bound applied to the slide load's mass (kg).
pub const MAX_LOAD_MASS_KG: f64 = 1.0e3;

/// All ground-station parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GroundStationParams {
    /// Slide and launch profile.
    pub slide: SlideParams,
    /// Winch drum and motor.
    pub winch: WinchParams,
    /// Mass-spring tensioner.
    pub tensioner: TensionerParams,
    /// Winch speed controller (spring-zone law and take-off feed-forward).
    pub control: WinchControlParams,
    /// Tether length from the drum to the tensioner and on to the rails, excluding the
    /// tensioner loop and the rails (m). Default 2.0 [EST].
    pub internal_path_m: f64,
    /// Time at which the slide starts the launch (s). Default 1.0 [EST: the paper's ground
    /// station starts on its own].
    pub launch_time_s: f64,
    /// The landing mode (tension law, slide catch), inactive until [`GroundStation::begin_landing`].
    pub landing: LandingStationParams,
}

impl Default for GroundStationParams {
    fn default() -> Self {
        Self {
            slide: SlideParams::default(),
            winch: WinchParams::default(),
            tensioner: TensionerParams::default(),
            control: WinchControlParams::default(),
            internal_path_m: 2.0,
            launch_time_s: 1.0,
            landing: LandingStationParams::default(),
        }
    }
}

impl GroundStationParams {
    /// Checks every field; errors name the dotted path (`slide.mass_kg`).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.slide.validate("slide")?;
        self.winch.validate("winch")?;
        self.tensioner.validate("tensioner")?;
        self.control.validate("control", self.tensioner.travel_m)?;
        check_range("internal_path_m", self.internal_path_m, 0.0, 100.0, "m")?;
        check_range("launch_time_s", self.launch_time_s, 0.0, 1.0e6, "s")?;
        self.landing.validate(
            "landing",
            self.tensioner.stiffness_n_m,
            self.tensioner.travel_m,
            self.slide.rail_length_m,
        )
    }

    /// Spring compression at rest, mid zone b: x_s0 = (x_s^I + x_s^II) / 2 (m) [DERIVED].
    pub fn initial_spring_compression_m(&self) -> f64 {
        0.5 * (self.control.x_s_i_m + self.control.x_s_ii_m)
    }
}

/// What one step returns.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StepOutput {
    /// Mean acceleration of the slide over the step, (v_end - v_start) / dt (m/s^2): the
    /// acceleration of the aircraft while it sits on the slide.
    pub slide_acceleration_m_s2: f64,
    /// True when the inputs were rejected (non-finite tension, load or time, or a step outside
    /// (0, [`MAX_STEP_S`]]): the state was left untouched. The caller should stop with an error
    /// ([`crate::Error::Diverged`]) rather than go on.
    pub input_rejected: bool,
}

/// The ground station's state.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundStation {
    params: GroundStationParams,
    slide: Slide,
    winch: Winch,
    tensioner: Tensioner,
    controller: WinchController,
    /// A reel-speed reference from outside the station (a coordinated controller, over a
    /// communication link) that replaces the spring-zone law's while set (rad/s at the drum).
    reel_command_rad_s: Option<f64>,
    /// The landing mode, once commanded.
    landing: Option<LandingStation>,
    /// The landing link's report for the next step: the aircraft's distance from the slide's
    /// pulley and its rate (m, m/s) ([`GroundStation::set_landing_link`]).
    landing_link: Option<(f64, f64)>,
    /// The landing link's along-rails report: the aircraft's offset from the cradle's holding
    /// point along the rails and its rate relative to the slide (m, m/s)
    /// ([`GroundStation::set_landing_along`]).
    landing_along: Option<(f64, f64)>,
    last_slide_acceleration_m_s2: f64,
    rejected_inputs: u64,
    substeps: Substeps,
    launch: LaunchProfile,
}

/// How [`GroundStation::step`] divides a step: worked out once per step length (a simulation
/// keeps one, and the physics step runs it every step).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Substeps {
    dt_s: f64,
    count: u32,
    length_s: f64,
}

impl Substeps {
    fn of(dt_s: f64) -> Self {
        // dt / MAX_SUBSTEP_S <= 1000 here; the small slack keeps a 1 ms step one substep.
        let count = ((dt_s / MAX_SUBSTEP_S) - 1e-9).ceil().max(1.0) as u32;
        Self {
            dt_s,
            count,
            length_s: dt_s / f64::from(count),
        }
    }
}

impl GroundStation {
    /// A station at rest before the launch: slide at its start, winch stopped, the spring at
    /// x_s0 = (x_s^I + x_s^II) / 2 (mid zone b, tension k x_s0 / 2 = 3 N with the defaults) and
    /// L_out such that the free length is `initial_free_length_m`.
    ///
    /// Units: `initial_free_length_m` in m, at least 0, with L_out within the winch's
    /// [min_tether_out_m, max_tether_out_m].
    pub fn new(
        params: &GroundStationParams,
        initial_free_length_m: f64,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        let x_s0 = params.initial_spring_compression_m();
        let l_fixed = params.internal_path_m - 2.0 * x_s0;
        let (l_min, l_max) = (params.winch.min_tether_out_m, params.winch.max_tether_out_m);
        let lo = (l_min - l_fixed).max(0.0);
        let hi = l_max - l_fixed;
        check_range("initial_free_length_m", initial_free_length_m, lo, hi, "m")?;
        let law = WinchLawRad::new(
            &params.control,
            params.winch.drum_radius_m,
            params.tensioner.travel_m,
        );
        Ok(Self {
            params: params.clone(),
            slide: Slide::at_start(),
            winch: Winch::at_rest(initial_free_length_m + l_fixed),
            tensioner: Tensioner::at_rest(x_s0),
            controller: WinchController::new(law, x_s0),
            reel_command_rad_s: None,
            landing: None,
            landing_link: None,
            landing_along: None,
            last_slide_acceleration_m_s2: 0.0,
            rejected_inputs: 0,
            substeps: Substeps::of(MAX_SUBSTEP_S),
            launch: LaunchProfile::new(&params.slide),
        })
    }

    /// Advances the station from `t_s` by `dt_s` (s) under the tether tension `tension_n` (N)
    /// and the slide load, with semi-implicit Euler (velocities from the forces at the current
    /// state, then positions with the new velocities), in substeps of at most
    /// [`MAX_SUBSTEP_S`]. The winch controller samples on its own clock every Ts of `t_s`.
    ///
    /// Inputs: a negative tension counts as 0 (the tether only pulls); the tension and the
    /// load's force are bounded by [`MAX_INPUT_FORCE_N`], the load mass to
    /// [0, [`MAX_LOAD_MASS_KG`]]. A non-finite input, or `dt_s` outside (0, [`MAX_STEP_S`]],
    /// leaves the state untouched and sets [`StepOutput::input_rejected`]; the count is in
    /// [`GroundStation::rejected_input_count`]. No allocation, no panic.
    // Inlined into `Simulation::step`, the hot loop: left to itself the compiler stopped
    // inlining it when the physics step was reorganised (docs/performance.md).
    #[inline(always)]
    pub fn step(&mut self, t_s: f64, dt_s: f64, tension_n: f64, load: SlideLoad) -> StepOutput {
        let valid = t_s.is_finite()
            && dt_s.is_finite()
            && dt_s > 0.0
            && dt_s <= MAX_STEP_S
            && tension_n.is_finite()
            && load.mass_kg.is_finite()
            && load.force_along_rail_n.is_finite();
        if !valid {
            self.rejected_inputs = self.rejected_inputs.saturating_add(1);
            return StepOutput {
                slide_acceleration_m_s2: self.last_slide_acceleration_m_s2,
                input_rejected: true,
            };
        }
        let tension = tension_n.clamp(0.0, MAX_INPUT_FORCE_N);
        let load = SlideLoad {
            mass_kg: load.mass_kg.clamp(0.0, MAX_LOAD_MASS_KG),
            force_along_rail_n: load
                .force_along_rail_n
                .clamp(-MAX_INPUT_FORCE_N, MAX_INPUT_FORCE_N),
        };
        if self.substeps.dt_s != dt_s {
            self.substeps = Substeps::of(dt_s);
        }
        let (n, h) = (self.substeps.count, self.substeps.length_s);
        let p = &self.params;
        let v0 = self.slide.speed_m_s;
        for i in 0..n {
            let t = t_s + f64::from(i) * h;
            let tau = t - p.launch_time_s;
            // The controller sees the state at the start of the substep, as a sampled
            // controller would; the feed-forward uses the measured slide speed.
            let winch_ref_rad_s = if let Some(landing) = &mut self.landing {
                let free_m = self.winch.tether_out_m - ground_path(p, &self.tensioner, &self.slide);
                let free_rate_m_s = p.winch.drum_radius_m * self.winch.speed_rad_s
                    + 2.0 * self.tensioner.speed_m_s
                    - self.slide.speed_m_s;
                // The line the winch must pay out: the aircraft's radial speed plus the ground
                // path's lengthening as the slide moves away from the winch.
                let radial_m_s = self
                    .landing_link
                    .map(|(_, rate)| rate + self.slide.speed_m_s);
                landing.maybe_sample_winch(t, self.tensioner.position_m, free_m, radial_m_s);
                let (catch_m, catch_rate_m_s) = match self.landing_link {
                    Some(link) if p.landing.catch_on_link => link,
                    _ => (free_m, free_rate_m_s),
                };
                let along = self.landing_along.filter(|_| p.landing.catch_along_rails);
                let v_ref = landing.slide_reference_m_s(
                    &p.slide,
                    &self.slide,
                    (catch_m, catch_rate_m_s),
                    along,
                    h,
                );
                self.slide.drive(&p.slide, v_ref, 0.0, load, h);
                landing.line_ref_m_s / p.winch.drum_radius_m
            } else {
                let profile = self.launch.at(tau);
                let feed_forward = (profile.0 == LaunchPhase::Accelerating)
                    .then(|| self.slide.speed_m_s / p.winch.drum_radius_m);
                self.controller
                    .maybe_sample(t, self.tensioner.position_m, feed_forward);
                self.slide.step(&p.slide, profile, load, h);
                self.reel_command_rad_s
                    .unwrap_or(self.controller.reference_rad_s)
            };
            self.winch.step(&p.winch, winch_ref_rad_s, tension, h);
            self.tensioner.step(&p.tensioner, tension, h);
        }
        let a = (self.slide.speed_m_s - v0) / dt_s;
        self.last_slide_acceleration_m_s2 = a;
        StepOutput {
            slide_acceleration_m_s2: a,
            input_rejected: false,
        }
    }

    /// The landing link's report: the aircraft's straight distance from the slide's pulley and
    /// its rate (m, m/s), for the catch of the next steps (with
    /// `landing.catch_on_link`); `None` falls back to the free line.
    pub fn set_landing_link(&mut self, report: Option<(f64, f64)>) {
        self.landing_link = report.filter(|(d, r)| d.is_finite() && r.is_finite());
    }

    /// The landing link's along-rails report: the aircraft's offset from the cradle's holding
    /// point along the rails (positive in the rails' direction) and its rate relative to the
    /// slide (m, m/s), for the catch of the next steps (with `landing.catch_along_rails`).
    pub fn set_landing_along(&mut self, report: Option<(f64, f64)>) {
        self.landing_along = report.filter(|(e, r)| e.is_finite() && r.is_finite());
    }

    /// Enters the landing mode at `t_s` (the landing order): from the next step the winch
    /// follows the tension law and the slide the catch ([`landing`]). A second call does
    /// nothing.
    pub fn begin_landing(&mut self, t_s: f64) {
        if self.landing.is_none() {
            let p = &self.params;
            self.landing = Some(LandingStation::new(
                &p.landing,
                p.tensioner.stiffness_n_m,
                p.control.sample_time_s,
                t_s,
                self.tether_out_rate_m_s(),
            ));
        }
    }

    /// The cradle's latch closed on the aircraft: the slide brakes to rest.
    pub fn close_latch(&mut self) {
        let v = self.slide.speed_m_s;
        if let Some(landing) = &mut self.landing {
            landing.latch(v);
        }
    }

    /// The slide's phase in the landing mode; `None` before the landing order.
    pub fn catch_phase(&self) -> Option<CatchPhase> {
        self.landing.as_ref().map(|l| l.catch)
    }

    /// The parameters the station was built with.
    pub fn params(&self) -> &GroundStationParams {
        &self.params
    }

    /// Tether length from the drum to the tensioner and the rails (m).
    pub fn internal_path_m(&self) -> f64 {
        self.params.internal_path_m
    }

    /// Tension at which the spring rests at its initial compression, k x_s0 / 2 (N): the
    /// pre-tension for a quiet start.
    pub fn equilibrium_tension_n(&self) -> f64 {
        0.5 * self.params.tensioner.stiffness_n_m * self.params.initial_spring_compression_m()
    }

    /// Slide travel s from its start (m), forward positive.
    pub fn slide_position_m(&self) -> f64 {
        self.slide.position_m
    }

    /// Slide speed s' (m/s).
    pub fn slide_speed_m_s(&self) -> f64 {
        self.slide.speed_m_s
    }

    /// Mean slide acceleration over the last step (m/s^2).
    pub fn slide_acceleration_m_s2(&self) -> f64 {
        self.last_slide_acceleration_m_s2
    }

    /// Slide motor torque over the last substep (N m), positive forward.
    pub fn slide_torque_n_m(&self) -> f64 {
        self.slide.torque_n_m
    }

    /// RMS torque of the slide motor's I²t filter (N m).
    pub fn slide_rms_torque_n_m(&self) -> f64 {
        self.slide.thermal.rms_torque_n_m()
    }

    /// Phase of the launch at the last step.
    pub fn launch_phase(&self) -> LaunchPhase {
        self.slide.phase
    }

    /// True once the launch has started (the last step was at or after `launch_time_s`).
    pub fn launched(&self) -> bool {
        self.slide.phase != LaunchPhase::Waiting
    }

    /// Spring compression x_s (m), 0 ..= travel.
    pub fn spring_compression_m(&self) -> f64 {
        self.tensioner.position_m
    }

    /// Spring compression rate x_s' (m/s).
    pub fn spring_speed_m_s(&self) -> f64 {
        self.tensioner.speed_m_s
    }

    /// Tether unwound from the drum, L_out (m).
    pub fn tether_out_m(&self) -> f64 {
        self.winch.tether_out_m
    }

    /// L_out' = r_w omega (m/s), positive paying out.
    pub fn tether_out_rate_m_s(&self) -> f64 {
        self.params.winch.drum_radius_m * self.winch.speed_rad_s
    }

    /// Free tether length from the slide pulley, L_out - internal_path + 2 x_s - s (m).
    pub fn free_length_m(&self) -> f64 {
        self.winch.tether_out_m - self.ground_path_m()
    }

    /// L_free' = r_w omega + 2 x_s' - s' (m/s), with the velocities that moved the positions in
    /// the last step.
    pub fn free_length_rate_m_s(&self) -> f64 {
        self.tether_out_rate_m_s() - self.ground_path_rate_m_s()
    }

    /// Length of the line's path from the drum to the slide pulley, internal_path - 2 x_s + s (m).
    pub fn ground_path_m(&self) -> f64 {
        ground_path(&self.params, &self.tensioner, &self.slide)
    }

    /// Rate of [`Self::ground_path_m`] (m/s).
    pub fn ground_path_rate_m_s(&self) -> f64 {
        -2.0 * self.tensioner.speed_m_s + self.slide.speed_m_s
    }

    /// Winch (drum) speed omega (rad/s), positive paying out.
    pub fn winch_speed_rad_s(&self) -> f64 {
        self.winch.speed_rad_s
    }

    /// Reference winch speed the speed loop tracks (rad/s): the landing tension law's once
    /// landing, else the external reel-speed command while one is set
    /// ([`Self::set_reel_speed_command`]), else the spring-zone law's, held between samples.
    pub fn winch_speed_ref_rad_s(&self) -> f64 {
        match &self.landing {
            Some(l) => l.line_ref_m_s / self.params.winch.drum_radius_m,
            None => self
                .reel_command_rad_s
                .unwrap_or(self.controller.reference_rad_s),
        }
    }

    /// The range of reel speeds the winch can command at the line (m/s): plus or minus the
    /// motor's rated speed times the drum radius (the speed loop clamps its reference there).
    pub fn reel_speed_range_m_s(&self) -> [f64; 2] {
        self.params.winch.reel_speed_range_m_s()
    }

    /// Sets (`Some`, m/s at the line, positive paying out) or clears (`None`) a reel-speed
    /// reference from outside the station: while set, the winch's speed loop (with its torque
    /// limits and the foldback) tracks it instead of the spring-zone law's reference, which
    /// keeps sampling so that clearing the command hands back to it. A command beyond
    /// [`Self::reel_speed_range_m_s`] is saturated to it; a non-finite one is refused by name.
    pub fn set_reel_speed_command(
        &mut self,
        reel_speed_m_s: Option<f64>,
    ) -> Result<(), ParamError> {
        let r_w = self.params.winch.drum_radius_m;
        self.reel_command_rad_s = match reel_speed_m_s {
            None => None,
            Some(v) if v.is_finite() => {
                let [lo, hi] = self.reel_speed_range_m_s();
                Some(v.clamp(lo, hi) / r_w)
            }
            Some(v) => {
                return Err(ParamError::new(
                    "reel_speed_command_m_s",
                    v,
                    "a finite reel speed (m/s), positive paying out",
                ));
            }
        };
        Ok(())
    }

    /// The external reel-speed command now (m/s at the line), if one is set.
    pub fn reel_speed_command_m_s(&self) -> Option<f64> {
        self.reel_command_rad_s
            .map(|w| w * self.params.winch.drum_radius_m)
    }

    /// Winch motor torque over the last substep (N m), positive paying out.
    pub fn winch_torque_n_m(&self) -> f64 {
        self.winch.torque_n_m
    }

    /// Current torque limit of the winch motor (N m): peak, or continuous after the foldback.
    pub fn winch_torque_limit_n_m(&self) -> f64 {
        self.winch
            .thermal
            .torque_limit_n_m(&self.params.winch.motor)
    }

    /// True while the winch motor's I²t foldback limits it to its continuous torque.
    pub fn winch_foldback_active(&self) -> bool {
        self.winch.thermal.folded_back()
    }

    /// RMS torque of the winch motor's I²t filter (N m).
    pub fn winch_rms_torque_n_m(&self) -> f64 {
        self.winch.thermal.rms_torque_n_m()
    }

    /// Spring zone at the controller's last sample.
    pub fn spring_zone(&self) -> SpringZone {
        self.controller.zone
    }

    /// Whether the feed-forward or the feedback law set the reference at the last sample.
    pub fn winch_control_mode(&self) -> WinchControlMode {
        self.controller.mode
    }

    /// The reference at which the take-off feed-forward handed over to the feedback (rad/s),
    /// once it has.
    pub fn latched_speed_rad_s(&self) -> Option<f64> {
        self.controller.latched_rad_s
    }

    /// Steps rejected for invalid input so far.
    pub fn rejected_input_count(&self) -> u64 {
        self.rejected_inputs
    }

    /// The ground-station signals as the sensors report them (ideal; noise belongs to the
    /// sensor model).
    pub fn measurements(&self) -> GroundMeasurements {
        GroundMeasurements {
            spring_compression_m: self.spring_compression_m(),
            tether_length_m: self.free_length_m(),
            tether_speed_m_s: self.tether_out_rate_m_s(),
            winch_speed_rad_s: self.winch_speed_rad_s(),
        }
    }
}

/// internal_path - 2 x_s + s (m): the line from the drum to the slide pulley.
fn ground_path(p: &GroundStationParams, tensioner: &Tensioner, slide: &Slide) -> f64 {
    p.internal_path_m - 2.0 * tensioner.position_m + slide.position_m
}

#[cfg(test)]
mod tests;
