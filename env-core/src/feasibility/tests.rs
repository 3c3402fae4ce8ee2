//! Each derived check refuses what the scan of one field at a time (0 to 10 times its
//! default, `tests/test_properties.py`) found the model cannot fly, names every field it read,
//! and lets the paper's mission and the benchmark's variations through.

use super::*;

fn with(edit: impl FnOnce(&mut MissionParams)) -> Result<(), ParamError> {
    let mut m = MissionParams::default();
    edit(&mut m);
    m.validate()
}

/// The error's message names every field in `names` (by its leaf).
fn names(e: &ParamError, leaves: &[&str]) {
    let msg = e.to_string();
    for leaf in leaves {
        assert!(msg.contains(leaf), "{leaf} not in {msg}");
    }
}

#[test]
fn the_papers_mission_and_the_hard_suites_aircraft_pass() {
    assert!(check(&MissionParams::default()).is_ok());
    for (mass, cm0, cl_da) in [(1.32, 0.06, 0.24), (1.08, 0.045, 0.165), (1.8, 0.06, 0.24)] {
        let ok = with(|m| {
            m.sim.aircraft.airframe.mass_kg = mass;
            m.sim.aircraft.aero.cm0 = cm0;
            m.sim.aircraft.aero.cl_da = cl_da;
        });
        assert!(ok.is_ok(), "{mass} kg: {ok:?}");
    }
    let mut simplified = MissionParams::default();
    simplified.sim.plant = PlantKind::Simplified;
    assert!(simplified.validate().is_ok());
}

#[test]
fn a_launch_below_the_stall_speed_names_the_wing_loading_and_the_launch() {
    for edit in [
        (|m: &mut MissionParams| m.sim.aircraft.airframe.mass_kg = 2.4) as fn(&mut _),
        |m| m.sim.aircraft.airframe.wing_area_m2 = 0.1,
        |m| m.sim.ground_station.slide.target_speed_m_s = 2.7,
        |m| m.sim.aircraft.aero.cl_alpha = 1.0,
    ] {
        let e = with(edit).unwrap_err();
        assert_eq!(e.field, "sim.aircraft.airframe.mass_kg", "{e}");
        names(
            &e,
            &[
                "wing_area_m2",
                "cl_alpha",
                "stall_alpha_rad",
                "target_speed_m_s",
            ],
        );
    }
}

/// An edit of the paper's mission, the field its error names, leaves its message must name.
type Case = (
    fn(&mut MissionParams),
    &'static str,
    &'static [&'static str],
);

#[test]
fn each_check_names_its_fields() {
    let cases: [Case; 14] = [
        (
            |m| m.sim.ground_station.control.feed_forward_fade_s = 0.0117,
            "sim.ground_station.control.feed_forward_fade_s",
            &["zone_c_accel_m_s2", "target_speed_m_s"],
        ),
        (
            |m| m.sim.aircraft.airframe.ixx_kg_m2 = 0.00025,
            "sim.aircraft.airframe.ixx_kg_m2",
            &["span_m", "cl_p", "dt_s"],
        ),
        (
            |m| m.controller.low.b_theta_1_s2 = 9.0,
            "controller.low.b_theta_1_s2",
            &["a_theta_1_s", "pitch_eigenvalues_1_s"],
        ),
        (
            |m| m.sim.aircraft.airframe.span_m = 16.8,
            "sim.aircraft.airframe.span_m",
            &["wing_area_m2"],
        ),
        (
            |m| m.sim.aircraft.aero.stall_alpha_rad = 0.161,
            "sim.aircraft.aero.stall_alpha_rad",
            &[],
        ),
        (
            |m| m.sim.aircraft.propulsion.static_thrust_n = 6.0,
            "sim.aircraft.propulsion.static_thrust_n",
            &["max_power_w", "zero_thrust_speed_m_s", "mass_kg"],
        ),
        (
            |m| m.sim.ground_station.slide.mass_kg = 27.0,
            "sim.ground_station.slide.peak_accel_m_s2",
            &["slide.mass_kg", "pulley_radius_m", "peak_torque_n_m"],
        ),
        (
            |m| m.sim.ground_station.slide.motor.continuous_torque_n_m = 2.6,
            "sim.ground_station.slide.motor.continuous_torque_n_m",
            &["thermal_time_constant_s"],
        ),
        (
            |m| m.sim.ground_station.slide.speed_loop_time_constant_s = 0.000375,
            "sim.ground_station.slide.speed_loop_time_constant_s",
            &["dt_s"],
        ),
        (
            |m| m.sim.ground_station.winch.drum_radius_m = 0.03,
            "sim.ground_station.winch.drum_radius_m",
            &["rated_speed_rad_s", "target_speed_m_s"],
        ),
        (
            |m| m.sim.ground_station.tensioner.stiffness_n_m = 600.0,
            "sim.ground_station.tensioner.stiffness_n_m",
            &["x_s_i_m", "x_s_ii_m"],
        ),
        (
            |m| m.sim.ground_station.winch.max_tether_out_m = 30.0,
            "sim.ground_station.winch.max_tether_out_m",
            &["target_1_xyz_m", "internal_path_m"],
        ),
        (
            |m| m.controller.high.safe_altitude_m = 140.0,
            "controller.high.safe_altitude_m",
            &["pitch_ref_takeoff_rad", "max_tether_out_m"],
        ),
        (
            |m| m.controller.high.takeoff_acceleration_threshold_m_s2 = 60.0,
            "controller.high.takeoff_acceleration_threshold_m_s2",
            &["peak_accel_m_s2", "cradle_pitch_rad"],
        ),
    ];
    for (edit, field, leaves) in cases {
        let e = with(edit).unwrap_err();
        assert_eq!(e.field, field, "{e}");
        names(&e, leaves);
    }
    for v_ref in [8.0, 4.8] {
        let e = with(|m| m.controller.high.airspeed_ref_takeoff_m_s = v_ref).unwrap_err();
        assert_eq!(e.field, "controller.high.airspeed_ref_takeoff_m_s", "{e}");
        names(&e, &["k_m_kg_m", "target_speed_m_s"]);
    }
    let e = with(|m| m.controller.low.k_m_kg_m = 0.025).unwrap_err();
    names(&e, &["k_m_kg_m"]);
}
