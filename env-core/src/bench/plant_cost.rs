//! The plant's cost in a real flight: the paper's controller flies the mission and its inputs are
//! recorded; the plant alone (aircraft, tether, ground station, wind) then replays them from the
//! same state, timed. With ideal sensors nothing draws from the simulation's generator between
//! the physics steps, so the replay is the flight itself, bitwise (checked: [`PlantRun`]'s
//! `replayed_exactly`). The reference of every cost ratio (`examples/throughput.rs`,
//! `examples/overhead.rs`, `tetherfly bench`).

use std::time::Instant;

use crate::Error;
use crate::measurements::ControlInputs;
use crate::mission::{ClosedLoop, MissionParams};
use crate::sim::{Contact, Simulation};

/// A recorded stretch of a closed-loop flight: the simulation at its start and the inputs held
/// over each controller sample.
#[derive(Debug, Clone)]
pub struct Flight {
    pub start: Simulation,
    pub inputs: Vec<ControlInputs>,
    pub steps_per_sample: u64,
    /// The flight's end: the closed loop's simulation after the last sample.
    pub end: Simulation,
    /// Lowest and highest altitude over the stretch, at the controller's samples (m).
    pub altitude_range_m: [f64; 2],
}

impl Flight {
    /// Simulated seconds of the recorded stretch.
    pub fn seconds(&self) -> f64 {
        self.end.time_s() - self.start.time_s()
    }

    /// The stretch ends in flight (no ground contact).
    pub fn airborne(&self) -> bool {
        self.end.contact() == Contact::Flying
    }
}

/// Flies the mission `params` with `seed` for `skip_s` (untimed: the launch, the climb and the
/// transition), then records the next `seconds` of closed-loop flight.
pub fn record_flight(
    params: &MissionParams,
    seed: u64,
    skip_s: f64,
    seconds: f64,
) -> Result<Flight, Error> {
    let mut cl = ClosedLoop::new(params, seed)?;
    while cl.sim().time_s() < skip_s - 1e-9 {
        cl.sample()?;
    }
    let start = cl.sim().clone();
    let steps_per_sample = (crate::controller::CONTROL_PERIOD_S / params.sim.dt_s).round() as u64;
    let mut inputs = Vec::new();
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    while cl.sim().time_s() < skip_s + seconds - 1e-9 {
        cl.sample()?;
        inputs.push(cl.sim().inputs());
        let h = cl.sim().altitude_m();
        range = [range[0].min(h), range[1].max(h)];
    }
    Ok(Flight {
        start,
        inputs,
        steps_per_sample,
        end: cl.sim().clone(),
        altitude_range_m: range,
    })
}

/// This thread's time on the CPU (s), from Linux's `/proc/thread-self/schedstat` (its first
/// field, in ns); `None` elsewhere. On a shared machine the wall time also counts the time the
/// thread waited for a core.
pub fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// A timed replay of a flight by the plant alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantRun {
    /// Wall-clock seconds of the replay.
    pub wall_s: f64,
    /// Seconds on the CPU of the replay (`None` where the platform does not say).
    pub cpu_s: Option<f64>,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Simulated seconds per second on the CPU (`None` where the platform does not say).
    pub cpu_real_time_factor: Option<f64>,
    /// The replay ends bitwise where the flight did.
    pub replayed_exactly: bool,
}

/// Replays `flight`'s inputs on a copy of its starting simulation, timing only the physics
/// steps: the plant's cost of that flight.
pub fn time_plant(flight: &Flight) -> Result<PlantRun, Error> {
    let mut sim = flight.start.clone();
    let cpu_started = thread_cpu_s();
    let started = Instant::now();
    for u in &flight.inputs {
        sim.set_inputs(*u);
        for _ in 0..flight.steps_per_sample {
            sim.step()?;
        }
    }
    let wall_s = started.elapsed().as_secs_f64();
    let cpu_s = thread_cpu_s().zip(cpu_started).map(|(b, a)| b - a);
    let (a, b) = (sim.true_measurements(), flight.end.true_measurements());
    let replayed_exactly = a
        .position_xyz_m
        .iter()
        .chain(&a.velocity_xyz_m_s)
        .zip(b.position_xyz_m.iter().chain(&b.velocity_xyz_m_s))
        .all(|(x, y)| x.to_bits() == y.to_bits());
    Ok(PlantRun {
        wall_s,
        cpu_s,
        real_time_factor: flight.seconds() / wall_s,
        cpu_real_time_factor: cpu_s.filter(|s| *s > 0.0).map(|s| flight.seconds() / s),
        replayed_exactly,
    })
}
