//! A reset's simulation from the template (`SimTemplate::instantiate`, issue 14 item 2) is the
//! simulation `Simulation::new` builds, bit for bit: the paper's mission flown from each for
//! 15 s (launch, climb, transition) gives the same sensor samples and ground-station signals at
//! every 50 Hz sample, over the wind presets, both sensor models, both tethers, both plants and
//! several seeds, from one template per configuration.

// Helpers outside #[test] functions are not covered by clippy.toml's allow-unwrap-in-tests.
#![allow(clippy::unwrap_used)]

use rayon::prelude::*;
use tetherfly_core::aircraft::PlantKind;
use tetherfly_core::controller::ReferenceController;
use tetherfly_core::mission::{ClosedLoop, MissionParams};
use tetherfly_core::sensors::SensorParams;
use tetherfly_core::sim::SimTemplate;
use tetherfly_core::tether::TetherModel;
use tetherfly_core::wind::{PRESET_NAMES, WindParams};

const SAMPLES: usize = 750;

/// Every sample's measurements (on board and ground), as bits, of the mission `cl`.
fn flight_bits(mut cl: ClosedLoop) -> Vec<String> {
    (0..SAMPLES)
        .map(|_| {
            cl.sample().unwrap();
            format!(
                "{:?} {:?} {:?}",
                cl.sim().true_measurements(),
                cl.sim().ground_measurements(),
                cl.sim().tether_points_xyz_m()
            )
        })
        .collect()
}

fn check(mission: &MissionParams) {
    let template = SimTemplate::new(&mission.sim).unwrap();
    let controller = ReferenceController::new(&mission.controller).unwrap();
    let cases: Vec<(&str, u64)> = PRESET_NAMES
        .iter()
        .flat_map(|&p| [(p, 3u64), (p, 11u64)])
        .collect();
    cases.par_iter().for_each(|&(preset, seed)| {
        let wind = WindParams::preset(preset, mission.sim.takeoff_course_rad).unwrap();
        let mut direct = mission.clone();
        direct.sim.wind = wind.clone();
        let expected = flight_bits(ClosedLoop::new(&direct, seed).unwrap());
        let sim = template.instantiate(&wind, seed).unwrap();
        assert_eq!(
            sim.params(),
            &direct.sim,
            "{preset} seed {seed}: the parameters"
        );
        let got = flight_bits(ClosedLoop::with_controller(sim, controller.clone()));
        let first = expected.iter().zip(&got).position(|(a, b)| a != b);
        assert_eq!(
            first, None,
            "{preset} seed {seed}: the template's flight departs at sample {first:?}"
        );
    });
}

#[test]
fn the_template_builds_the_simulation_of_new_with_prototype_sensors() {
    let mut m = MissionParams::default();
    m.sim.sensors = SensorParams::prototype();
    check(&m);
}

#[test]
fn the_template_builds_the_simulation_of_new_with_ideal_sensors_and_the_lumped_line() {
    let mut m = MissionParams::default();
    m.sim.sensors = SensorParams::default();
    m.sim.tether.model = TetherModel::Lumped;
    check(&m);
}

#[test]
fn the_template_builds_the_simulation_of_new_on_the_papers_model() {
    let mut m = MissionParams::default();
    m.sim.plant = PlantKind::Simplified;
    m.sim.sensors = SensorParams::prototype();
    check(&m);
}

#[test]
fn a_template_refuses_a_wind_out_of_range_by_name() {
    let template = SimTemplate::new(&MissionParams::default().sim).unwrap();
    let mut wind = WindParams::calm();
    wind.mean_speed_m_s = 40.0;
    let err = template.instantiate(&wind, 0).unwrap_err().to_string();
    assert!(err.contains("wind.mean_speed_m_s"), "{err}");
    assert!(err.contains("40"), "{err}");
}
