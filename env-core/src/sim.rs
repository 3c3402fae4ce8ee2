//! The whole system advanced together: aircraft (6-DOF or the paper's model), tether, ground
//! station and wind, on one fixed step with one RNG.
//!
//! Integration: semi-implicit (symplectic) Euler on one fixed step for every subsystem: all
//! forces are evaluated on the state at the start of the step, then every velocity is updated,
//! then every position. The stiffest mode is the tensioner carriage (0.2 kg) on the tether:
//! the carriage sees 4 EA / L (two strands, twice the displacement); with the 2 m ground path and
//! a 0.3 m free line at launch that is about 70 kN/m, omega = 590 rad/s, and omega dt = 0.59 at
//! the default 1 ms step (symplectic Euler is stable below 2); the line between aircraft and
//! station, the winch (1 kg of equivalent line mass) and the servos (40 rad/s) are slower.
//!
//! The aircraft is a [`Plant`] (either model behind one interface); while it rides on the
//! slide the [`Launcher`]'s cradle holds it and decides the lift-off; after lift-off, touching
//! the ground is a crash.

pub use crate::aircraft::PlantKind;
pub use crate::ground_station::LauncherParams;

use crate::aircraft::{AirframeState, Plant, PlantLoads, SixDofAircraft};
use crate::error::{Error, ParamError};
use crate::frames::{Vec3, xyz_from_ned};
use crate::ground_station::{GroundStation, Launcher, SlideLoad};
use crate::measurements::{ControlInputs, GroundMeasurements, OnboardMeasurements};
use crate::navigation::VerticalFilterParams;
use crate::rng::{SimRng, sim_rng};
use crate::sensors::Sensors;
use crate::tether::{Tether, TetherEnds, TetherLoads};
use crate::touchdown::{Landing, LandingLink};
use crate::trim::Trim;
use crate::wind::Wind;
use serde::{Deserialize, Serialize};

mod cradle;
mod params;
mod template;

pub use params::{MAX_PLAUSIBLE_DISTANCE_M, MAX_PLAUSIBLE_SPEED_M_S, SimParams};
pub use template::SimTemplate;

/// Where the aircraft is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Contact {
    OnSlide,
    Flying,
    Crashed,
}

/// First occurrence of each event (simulated time, s).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Events {
    /// Slide launch start.
    pub launch_s: Option<f64>,
    /// The aircraft left the cradle.
    pub liftoff_s: Option<f64>,
    /// Slide travel at lift-off (m).
    pub liftoff_slide_travel_m: Option<f64>,
    /// Ground contact after lift-off.
    pub crash_s: Option<f64>,
    /// Angle of attack past the stall (stall blend > 1/2) in flight: the first instant.
    pub stall_s: Option<f64>,
    /// Total time spent past the stall in flight (s): a momentary stall in a gust or a tether
    /// snap shows as a fraction of a second, a departure from controlled flight as much more.
    pub stall_duration_s: f64,
    /// Longest contiguous time past the stall in flight (s): one episode, where
    /// `stall_duration_s` adds them all.
    pub stall_longest_s: f64,
    /// All the tether paid out.
    pub tether_limit_s: Option<f64>,
}

/// The clock of a fixed step `dt_s`, its rate worked out once (the physics step reads it three
/// times).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepClock {
    dt_s: f64,
    /// 1 / dt_s when that is an integer (to 1e-12 relative), else `None`.
    rate_hz: Option<f64>,
}

impl StepClock {
    pub fn new(dt_s: f64) -> Self {
        let rate_hz = (1.0 / dt_s).round();
        Self {
            dt_s,
            rate_hz: ((rate_hz * dt_s - 1.0).abs() < 1e-12).then_some(rate_hz),
        }
    }

    /// The time after `steps` steps (s). When `dt_s` is the inverse of an integer rate (the
    /// default 1 ms is), `steps / rate`: the correctly rounded quotient, so that 3680 steps read
    /// 3.68 s exactly as printed (a running sum of 0.001 read 3.6799999999997057, and
    /// `steps * 0.001` misses the shortest decimal in about one case in eight).
    #[inline]
    pub fn at(&self, steps: u64) -> f64 {
        match self.rate_hz {
            Some(rate_hz) => steps as f64 / rate_hz,
            None => steps as f64 * self.dt_s,
        }
    }
}

/// The simulated system.
#[derive(Clone)]
pub struct Simulation {
    p: SimParams,
    /// Steps taken: the clock is [`StepClock::at`] of it, not a sum of `dt_s` (which drifts).
    steps: u64,
    clock: StepClock,
    rng: SimRng,
    plant: Plant,
    gs: GroundStation,
    launcher: Launcher,
    wind: Wind,
    tether: Tether,
    sensors: Sensors,
    inputs: ControlInputs,
    contact: Contact,
    events: Events,
    /// Time past the stall since the current stall episode began (s); 0 in attached flow.
    stall_run_s: f64,
    last_tether: TetherLoads,
    last_wind_ned_m_s: Vec3,
    tether_attached: bool,
    /// From the landing order on ([`Simulation::begin_landing`]).
    landing: Option<Landing>,
    /// The last sensor sample (measured, true): the landing link's first report.
    last_sample: Option<(OnboardMeasurements, OnboardMeasurements)>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("t_s", &self.time_s())
            .field("contact", &self.contact)
            .field("events", &self.events)
            .finish_non_exhaustive()
    }
}

impl Simulation {
    /// The system at rest on the launcher, ready for the ground station's launch.
    pub fn new(params: &SimParams, seed: u64) -> Result<Self, ParamError> {
        params.validate()?;
        let mut sim = Self::at_standstill(params, seed)?;
        sim.lay_line();
        Ok(sim)
    }

    /// [`Simulation::new`] before the line is laid, of validated parameters. The seed's RNG
    /// draws the wind's state, then the sensors' biases, and nothing else
    /// ([`SimTemplate::instantiate`] relies on it).
    fn at_standstill(params: &SimParams, seed: u64) -> Result<Self, ParamError> {
        let mut rng = sim_rng(seed);
        let wind = Wind::new(&params.wind, &mut rng)?;
        let sensors = Sensors::new(&params.sensors, &mut rng)?;
        let tether = Tether::new(&params.tether)?;
        let launcher = Launcher::new(&params.launcher, params.takeoff_course_rad);
        let l = &params.launcher;
        let pulley = -Vec3::z() * l.rail_height_m;
        let cg = launcher.cradle_position_ned_m(pulley);
        let gs = Self::station_with_taut_line(params, (cg - pulley).norm())?;
        let plant = Plant::at_rest(
            params.plant,
            &params.aircraft,
            &params.simplified,
            params.dt_s,
            cg,
            l.cradle_pitch_rad,
            params.takeoff_course_rad,
        )?;
        Ok(Self {
            p: params.clone(),
            steps: 0,
            clock: StepClock::new(params.dt_s),
            rng,
            plant,
            gs,
            launcher,
            wind,
            tether,
            sensors,
            inputs: ControlInputs::default(),
            contact: Contact::OnSlide,
            events: Events::default(),
            stall_run_s: 0.0,
            last_tether: TetherLoads::default(),
            last_wind_ned_m_s: Vec3::zeros(),
            tether_attached: true,
            landing: None,
            last_sample: None,
        })
    }

    /// Lays the line straight from the pulley to the aircraft in the wind at t = 0 and
    /// evaluates its loads: the last part of [`Simulation::new`].
    fn lay_line(&mut self) {
        self.last_wind_ned_m_s = self.wind.velocity_ned_m_s(0.0, self.altitude_m());
        let ends = self.tether_ends(&self.last_wind_ned_m_s);
        self.tether.lay_straight(&ends);
        self.last_tether = self.tether.loads_now(&ends);
    }

    /// Puts the aircraft in trimmed straight flight along the rails, 30 m downrange at 50 m
    /// altitude, with the free tether as long as the distance to the pulley (taut, unloaded).
    /// For benchmarks and open-loop tests that skip the take-off.
    pub fn start_in_flight(&mut self, trim: &Trim) -> Result<(), ParamError> {
        let r = self.launcher.rail_dir_ned();
        let position = r * 30.0 - Vec3::z() * 50.0;
        let gamma = trim.flight_path_rad;
        let velocity = (r * gamma.cos() - Vec3::z() * gamma.sin()) * trim.airspeed_m_s
            + self.last_wind_ned_m_s;
        self.gs = Self::station_with_taut_line(&self.p, (position - self.pulley_ned_m()).norm())?;
        self.plant.place_in_flight(
            position,
            velocity,
            trim.airspeed_m_s,
            gamma,
            trim.alpha_rad,
            self.p.takeoff_course_rad,
            &self.last_wind_ned_m_s,
        );
        self.contact = Contact::Flying;
        let ends = self.tether_ends(&self.last_wind_ned_m_s);
        self.tether.lay_straight(&ends);
        Ok(())
    }

    /// A ground station at rest whose line, `distance_m` from the pulley to the aircraft, is
    /// stretched just enough to carry the tensioner's equilibrium tension: the system then
    /// starts in equilibrium instead of with a jerk.
    fn station_with_taut_line(p: &SimParams, distance_m: f64) -> Result<GroundStation, ParamError> {
        let probe = GroundStation::new(&p.ground_station, distance_m)?;
        let stretch =
            probe.equilibrium_tension_n() * probe.tether_out_m() / p.tether.axial_stiffness_n;
        GroundStation::new(&p.ground_station, distance_m - stretch)
    }

    /// Releases the tether at the aircraft (the prototype's detach mechanism): from now on the
    /// line exerts no force on the aircraft and the station sees no tension.
    pub fn detach_tether(&mut self) {
        self.tether_attached = false;
    }

    pub fn tether_attached(&self) -> bool {
        self.tether_attached
    }

    pub fn params(&self) -> &SimParams {
        &self.p
    }

    /// Simulated time (s): `steps * dt_s`, from the integer step count ([`StepClock::at`]).
    pub fn time_s(&self) -> f64 {
        self.clock.at(self.steps)
    }

    pub fn contact(&self) -> Contact {
        self.contact
    }

    pub fn events(&self) -> &Events {
        &self.events
    }

    pub fn ground_station(&self) -> &GroundStation {
        &self.gs
    }

    /// The aircraft.
    /// Sets or clears the winch's external reel-speed reference (m/s at the line):
    /// [`GroundStation::set_reel_speed_command`].
    pub fn set_reel_speed_command(
        &mut self,
        reel_speed_m_s: Option<f64>,
    ) -> Result<(), ParamError> {
        self.gs.set_reel_speed_command(reel_speed_m_s)
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The inputs held until the next call (the controller's zero-order hold).
    pub fn set_inputs(&mut self, inputs: ControlInputs) {
        self.inputs = inputs;
    }

    pub fn inputs(&self) -> ControlInputs {
        self.inputs
    }

    pub fn altitude_m(&self) -> f64 {
        -self.plant.position_ned_m().z
    }

    /// The slide pulley, where the free tether leaves the ground station, in the paper's frame
    /// (X, Y, Z up) (m): for drawing the line.
    pub fn pulley_xyz_m(&self) -> [f64; 3] {
        xyz_from_ned(&self.pulley_ned_m()).into()
    }

    fn pulley_ned_m(&self) -> Vec3 {
        self.launcher.pulley_ned_m(self.gs.slide_position_m())
    }

    /// The free line's ends and lengths now; `wind_ned_m_s` is the wind at the aircraft.
    fn tether_ends(&self, wind_ned_m_s: &Vec3) -> TetherEnds {
        let gs = &self.gs;
        TetherEnds {
            pulley_ned_m: self.pulley_ned_m(),
            pulley_velocity_ned_m_s: self.launcher.rail_dir_ned() * gs.slide_speed_m_s(),
            attach_ned_m: self.plant.position_ned_m(),
            attach_velocity_ned_m_s: self.plant.velocity_ned_m_s(),
            ground_path_m: gs.ground_path_m(),
            ground_path_rate_m_s: gs.ground_path_rate_m_s(),
            unwound_m: gs.tether_out_m(),
            unwound_rate_m_s: gs.tether_out_rate_m_s(),
            wind_ned_m_s: *wind_ned_m_s,
        }
    }

    /// The tether's loads over the step from `t_s`, advancing the lumped line's nodes in the
    /// wind field at their heights.
    // Inlined into `Simulation::step`, the hot loop: left to itself the compiler stopped
    // inlining it when the physics step was reorganised (docs/performance.md).
    #[inline(always)]
    fn tether_loads(&mut self, t_s: f64, wind_ned_m_s: &Vec3) -> TetherLoads {
        if !self.tether_attached {
            return TetherLoads::default();
        }
        let ends = self.tether_ends(wind_ned_m_s);
        let wind = &self.wind;
        self.tether.step(&ends, self.p.dt_s, |altitude_m| {
            wind.velocity_ned_m_s(t_s, altitude_m)
        })
    }

    /// The line's shape in the paper's frame (X, Y, Z up) (m), from the slide pulley to the
    /// aircraft: the lumped line's nodes, or the chord for the quasi-static rungs; empty once
    /// the line is released. For drawing and replay.
    pub fn tether_points_xyz_m(&self) -> Vec<[f64; 3]> {
        if !self.tether_attached {
            return Vec::new();
        }
        std::iter::once(self.pulley_ned_m())
            .chain(self.tether.nodes_ned_m().rev())
            .chain(std::iter::once(self.plant.position_ned_m()))
            .map(|p| xyz_from_ned(&p).into())
            .collect()
    }

    /// Advances the whole system by one step `dt_s`.
    pub fn step(&mut self) -> Result<(), Error> {
        let dt = self.p.dt_s;
        let t = self.time_s();
        if self.contact == Contact::Crashed {
            // The wreck stays where it is; time goes on so that callers can keep a fixed clock.
            self.steps += 1;
            return Ok(());
        }
        let wind = self.wind.velocity_ned_m_s(t, self.altitude_m());
        let tether = self.tether_loads(t, &wind);
        let inputs = self.inputs;
        let mass = self.plant.mass_kg();
        // Aerodynamic and propulsive force (NED, no gravity) and moment (body).
        let (f_air, m_air) = self.plant.air_loads(&inputs, &wind, dt);
        let flying = self.contact == Contact::Flying;
        let deck = match &mut self.landing {
            Some(l) if flying => l.contact(
                t,
                &self.launcher,
                &self.gs,
                &self.plant.position_ned_m(),
                &self.plant.velocity_ned_m_s(),
            ),
            _ => Default::default(),
        };
        let loads = PlantLoads {
            non_gravitational_ned_n: f_air + tether.force_on_aircraft_ned_n + deck.force_ned_n,
            tether_ned_n: tether.force_on_aircraft_ned_n,
            moment_body_n_m: m_air,
        };
        // The ground station steps with the load of the aircraft riding on the slide, if it does.
        let on_slide = self.contact == Contact::OnSlide;
        let launched_before = self.gs.launched();
        let (f_ext, load) = if on_slide {
            self.launcher.slide_load(
                mass,
                &loads.non_gravitational_ned_n,
                tether.tension_n,
                &tether.direction_ned,
            )
        } else {
            let rubbing = SlideLoad {
                mass_kg: 0.0,
                force_along_rail_n: deck.slide_force_along_rail_n,
            };
            (Vec3::zeros(), rubbing)
        };
        let deck_along_m = self.deck_position().map(|d| d.along_m);
        if let (Some(landing), Some(along_m)) = (&mut self.landing, deck_along_m) {
            // The landing link: the aircraft's distance from the pulley and its rate, and its
            // offset along the rails from the cradle's holding point with its rate, while it
            // flies (before the landing order the station never has one), as the aircraft's
            // report says them ([`LandingLink`]).
            let link = landing.link.get_or_insert_with(|| {
                LandingLink::new(
                    VerticalFilterParams::for_sensors(&self.p.sensors).as_ref(),
                    self.p.ground_station.landing.link_latency_s,
                    dt,
                    self.last_sample.as_ref(),
                )
            });
            let (p_air, v_air) = (self.plant.position_ned_m(), self.plant.velocity_ned_m_s());
            let offset = link.offset(&p_air, &v_air);
            let rail = self.launcher.rail_dir_ned();
            let slide_v = rail * self.gs.slide_speed_m_s();
            let (link, along) = match offset {
                None => (
                    (
                        tether.distance_m,
                        (v_air - slide_v).dot(&tether.direction_ned),
                    ),
                    (along_m, v_air.dot(&rail) - self.gs.slide_speed_m_s()),
                ),
                Some([dp, dv]) => {
                    // The line's chord from the pulley to the reported attachment point.
                    let chord = tether.direction_ned * tether.distance_m + dp;
                    let d = chord.norm();
                    let v = v_air + dv;
                    let rate = if d > 0.0 {
                        (v - slide_v).dot(&chord) / d
                    } else {
                        0.0
                    };
                    (
                        (d, rate),
                        (
                            along_m + dp.dot(&rail),
                            v.dot(&rail) - self.gs.slide_speed_m_s(),
                        ),
                    )
                }
            };
            self.gs.set_landing_link(flying.then_some(link));
            self.gs.set_landing_along(flying.then_some(along));
        }
        let accel = self
            .gs
            .step(t, dt, tether.tension_n, load)
            .slide_acceleration_m_s2;
        if on_slide {
            let cradle = if self.latched() {
                self.launcher.holding(&self.gs, accel)
            } else {
                self.launcher
                    .cradle(&self.gs, mass, &f_ext, accel, launched_before)
            };
            self.ride_cradle(t, cradle, &wind);
        }
        if self.contact == Contact::Flying {
            self.plant.integrate(&inputs, &wind, &loads, dt);
            let now_s = self.clock.at(self.steps + 1);
            self.check_flight_events(now_s);
            self.check_latch(now_s, deck.normal_n > 0.0);
        }
        if self.events.launch_s.is_none() && self.gs.launched() {
            self.events.launch_s = Some(t);
        }
        if self.events.tether_limit_s.is_none()
            && self.gs.tether_out_m() >= self.p.tether.max_length_m
        {
            self.events.tether_limit_s = Some(self.clock.at(self.steps + 1));
        }
        let plant = &self.plant;
        let altitude_and_airspeed = || (-plant.position_ned_m().z, plant.airspeed_m_s(&wind));
        self.wind
            .advance_at(t, dt, altitude_and_airspeed, &mut self.rng);
        self.last_tether = tether;
        self.last_wind_ned_m_s = wind;
        self.steps += 1;
        self.check_finite()
    }

    fn check_flight_events(&mut self, t: f64) {
        if self.altitude_m() < self.p.launcher.crash_height_m {
            self.contact = Contact::Crashed;
            self.events.crash_s.get_or_insert(t);
        }
        if self.plant.stalled() {
            self.events.stall_s.get_or_insert(t);
            self.events.stall_duration_s += self.p.dt_s;
            self.stall_run_s += self.p.dt_s;
            self.events.stall_longest_s = self.events.stall_longest_s.max(self.stall_run_s);
        } else {
            self.stall_run_s = 0.0;
        }
    }

    /// The state must be finite and plausible: within [`MAX_PLAUSIBLE_DISTANCE_M`] of the
    /// station and slower than [`MAX_PLAUSIBLE_SPEED_M_S`]. A diverging integration grows by a
    /// bounded factor per step (about 2 for a wing whose roll damping the step cannot
    /// resolve), so it stops here within a step of leaving the plausible state, before an
    /// absurd value reaches an observation, a reward or a record.
    fn check_finite(&self) -> Result<(), Error> {
        let p = self.plant.position_ned_m();
        let v = self.plant.velocity_ned_m_s();
        // False for a NaN or an infinity too: one comparison per vector checks both.
        let plausible = p.norm_squared() <= MAX_PLAUSIBLE_DISTANCE_M * MAX_PLAUSIBLE_DISTANCE_M
            && v.norm_squared() <= MAX_PLAUSIBLE_SPEED_M_S * MAX_PLAUSIBLE_SPEED_M_S;
        if plausible
            && self.gs.tether_out_m().is_finite()
            && self.gs.spring_compression_m().is_finite()
        {
            Ok(())
        } else {
            let finite = p.iter().chain(v.iter()).all(|x| x.is_finite());
            Err(Error::Diverged {
                t_s: self.time_s(),
                what: format!(
                    "{} state (position {p} m, velocity {v} m/s)",
                    if finite { "implausible" } else { "non-finite" }
                ),
            })
        }
    }

    /// The true on-board signals (no sensor noise).
    pub fn true_measurements(&self) -> OnboardMeasurements {
        self.plant.true_measurements(&self.last_wind_ned_m_s)
    }

    /// What the on-board sensors report now (draws the sensor noise from the simulation's RNG:
    /// call it once per controller sample).
    pub fn sample_measurements(&mut self) -> OnboardMeasurements {
        let truth = self.true_measurements();
        let mut m = truth;
        self.sensors.apply(&mut m, &mut self.rng);
        if let Some(link) = self.landing.as_mut().and_then(|l| l.link.as_mut()) {
            link.sample(&m, &truth);
        }
        self.last_sample = Some((m, truth));
        m
    }

    /// The vertical navigation filter's estimate the landing link's last report carried
    /// (`None` before the order's first step or without a filter).
    pub fn landing_link_estimate(&self) -> Option<crate::navigation::VerticalEstimate> {
        self.landing.as_ref()?.link.as_ref()?.estimate()
    }

    pub fn ground_measurements(&self) -> GroundMeasurements {
        self.gs.measurements()
    }

    /// Wind at the aircraft at the last step (NED, m/s).
    pub fn wind_ned_m_s(&self) -> Vec3 {
        self.last_wind_ned_m_s
    }

    /// Tether loads at the last step.
    pub fn tether(&self) -> &TetherLoads {
        &self.last_tether
    }

    /// Flow angles and actuator positions at the last step.
    pub fn airframe_state(&self) -> AirframeState {
        self.plant.airframe_state(&self.inputs)
    }

    /// The 6-DOF aircraft, when that is the plant.
    pub fn six_dof(&self) -> Option<&SixDofAircraft> {
        self.plant.six_dof()
    }

    /// Mutable access to the 6-DOF aircraft (tests and trim searches set states directly).
    pub fn six_dof_mut(&mut self) -> Option<&mut SixDofAircraft> {
        self.plant.six_dof_mut()
    }
}
