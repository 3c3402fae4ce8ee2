//! [`SimTemplate`]: the simulations of one set of parameters, built without validating or
//! constructing their wind-independent parts again (issue 14, item 2: a reset at the cost of
//! its physics).

use super::{SimParams, Simulation};
use crate::error::ParamError;
use crate::rng::sim_rng;
use crate::sensors::Sensors;
use crate::wind::{Wind, WindParams};

/// Validated parameters and the system they build at standstill, to start simulations from.
/// [`SimTemplate::instantiate`] with a wind and a seed gives, bit for bit, what
/// [`Simulation::new`] builds from the parameters with that wind and seed (tested in
/// `tests/sim_template.rs`): the aircraft on the cradle, the ground station with its line paid
/// out, the tether and the launcher are copied; the wind, the sensors and the RNG are drawn
/// from the seed; the line is laid in the new wind.
#[derive(Debug, Clone)]
pub struct SimTemplate {
    standstill: Simulation,
}

impl SimTemplate {
    /// Validates `params` once (the wind included, though each instance brings its own).
    pub fn new(params: &SimParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            standstill: Simulation::at_standstill(params, 0)?,
        })
    }

    /// The parameters, with the wind they were validated with.
    pub fn params(&self) -> &SimParams {
        &self.standstill.p
    }

    /// The simulation of these parameters with `wind` in place of theirs, seeded `seed`. Only
    /// the wind is validated (it is the instance's own).
    pub fn instantiate(&self, wind: &WindParams, seed: u64) -> Result<Simulation, ParamError> {
        let mut sim = self.standstill.clone();
        let mut rng = sim_rng(seed);
        // The order of Simulation::at_standstill's draws.
        sim.wind = Wind::new(wind, &mut rng)?;
        sim.sensors = Sensors::draw(&sim.p.sensors, &mut rng);
        sim.rng = rng;
        sim.p.wind = wind.clone();
        sim.lay_line();
        Ok(sim)
    }
}
