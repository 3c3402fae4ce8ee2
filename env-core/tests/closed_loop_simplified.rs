//! The paper's closed-loop analysis on its own control-design model (the simplified plant):
//! a course step is followed like a first-order system with time constant 1/K_phi (eq. 24) and
//! an altitude step like one with 1/K_theta (eq. 31).
//!
//! Eq. 24 assumes the roll loop much faster than the course loop. With the roll loop in the
//! cascade the course loop is of third order, s (s^2 + 5.8 s + 8.37) + 8.37 K_phi = 0 for Table
//! II's values, whose dominant pair has omega_n = 1.4 rad/s and zeta = 0.54: the course reaches
//! 63.2 % of a step after 1.37 s, not the 1.0 s of eq. 24. Table II's inner eigenvalues (-2.7,
//! -3.1) satisfy the paper's tuning rule (eq. 32: |lambda| > K_phi) by a factor of 2.7 only, too
//! little for the first-order model to hold within 15 %. This is a property of the paper's
//! analysis, not of the plant, so the tests check (1) that with Table II's gains the simulated
//! response is the cascade's exact linear response, and (2) that eq. 24 holds within 15 % once
//! the inner loop is fast enough for its assumption (eigenvalues four times Table II's). The
//! altitude loop's inner loop is thirty times faster than K_theta and eq. 31 holds directly.
#![allow(clippy::unwrap_used)]

use tetherfly_core::controller::{
    CONTROL_PERIOD_S, ControllerParams, HighLevelState, Phase, ReferenceController, Target,
};
use tetherfly_core::sim::{PlantKind, SimParams, Simulation};
use tetherfly_core::trim::trim_straight_flight;

/// A simplified-plant simulation in straight flight along X at 50 m and 13 m/s, with the
/// controller in its figure-of-eight phase steering toward a target 10 km away at `bearing_rad`
/// and altitude `target_altitude_m` (so that the references are steps).
fn setup(
    bearing_rad: f64,
    target_altitude_m: f64,
    roll_eigenvalues_1_s: [f64; 2],
) -> (Simulation, ReferenceController) {
    let params = SimParams {
        plant: PlantKind::Simplified,
        ..SimParams::default()
    };
    let mut sim = Simulation::new(&params, 0).unwrap();
    // The simplified plant ignores the trim's alpha; only the airspeed matters.
    let trim = trim_straight_flight(&params.aircraft, 13.0, 0.0).unwrap();
    sim.start_in_flight(&trim).unwrap();
    sim.detach_tether();
    let mut cp = ControllerParams::default();
    cp.low.roll_eigenvalues_1_s = roll_eigenvalues_1_s;
    cp.high.target_1_xyz_m = [
        10_000.0 * bearing_rad.cos(),
        10_000.0 * bearing_rad.sin(),
        target_altitude_m,
    ];
    cp.high.target_2_xyz_m = [-10_000.0, 0.0, target_altitude_m];
    let mut c = ReferenceController::new(&cp).unwrap();
    c.high_mut().set_state(HighLevelState {
        phase: Phase::FigureEight,
        active_target: Some(Target::P1),
        turn_latch: None,
    });
    (sim, c)
}

/// Flies `seconds` and returns (t, course, altitude) at the control rate.
fn fly(sim: &mut Simulation, c: &mut ReferenceController, seconds: f64) -> Vec<(f64, f64, f64)> {
    let steps = (CONTROL_PERIOD_S / sim.params().dt_s).round() as usize;
    let mut out = Vec::new();
    for k in 0..(seconds / CONTROL_PERIOD_S) as usize {
        let m = sim.sample_measurements();
        out.push((k as f64 * CONTROL_PERIOD_S, m.course_rad(), m.altitude_m()));
        let (u, _) = c.update(&m, CONTROL_PERIOD_S);
        sim.set_inputs(u);
        for _ in 0..steps {
            sim.step().unwrap();
        }
    }
    out
}

/// Time at which `signal` first covers 63.2 % of the way from its start to `target`.
fn time_constant(trace: &[(f64, f64)], target: f64) -> f64 {
    let start = trace[0].1;
    let level = start + (1.0 - (-1.0f64).exp()) * (target - start);
    trace
        .iter()
        .find(|(_, v)| (v - level) * (target - start).signum() >= 0.0)
        .map(|(t, _)| *t)
        .unwrap()
}

/// 63.2 % time of the linear cascade of eqs. 1, 4, 11, 21 and 24's derivation: roll loop with
/// the given eigenvalues (its DC gain is one) feeding gamma' = K_phi phi_ref-error dynamics.
fn cascade_time_constant(a: f64, b: f64, eigenvalues: [f64; 2], k_phi: f64) -> f64 {
    let (k_e, k_edot) = (
        eigenvalues[0] * eigenvalues[1] / b,
        (eigenvalues[0] + eigenvalues[1] - a) / -b,
    );
    let dt = 1e-5;
    let (mut phi, mut phi_rate, mut course, mut t) = (0.0, 0.0, 0.0, 0.0);
    // Normalised: phi is g phi / V, so that the course rate is phi itself (eq. 4).
    while course < 1.0 - (-1.0f64).exp() {
        let phi_ref = k_phi * (1.0 - course);
        let u = k_e * (phi_ref - phi) - k_edot * phi_rate;
        phi_rate += (a * phi_rate + b * u) * dt;
        phi += phi_rate * dt;
        course += phi * dt;
        t += dt;
    }
    t
}

#[test]
fn course_step_with_table_ii_gains_is_the_cascade_s_linear_response() {
    let step = 10f64.to_radians();
    let p = ControllerParams::default();
    let (mut sim, mut c) = setup(step, 50.0, p.low.roll_eigenvalues_1_s);
    let trace = fly(&mut sim, &mut c, 10.0);
    let course: Vec<(f64, f64)> = trace.iter().map(|&(t, g, _)| (t, g)).collect();
    let tau = time_constant(&course, step);
    let linear = cascade_time_constant(
        p.low.a_phi_1_s,
        p.low.b_phi_1_s2,
        p.low.roll_eigenvalues_1_s,
        p.high.k_phi_1_s,
    );
    eprintln!(
        "course step, Table II gains: 63 % after {tau:.3} s (linear cascade {linear:.3} s, eq. 24: 1 s)"
    );
    // 20 ms sampling and zero-order hold add about one sample.
    assert!(
        (tau - linear).abs() < 0.05,
        "simulated 63 % time {tau} s, linear cascade {linear} s"
    );
    // The deviation from eq. 24, recorded: 1.37 s against 1 / K_phi = 1 s (see the module docs).
    assert!((1.3..1.45).contains(&tau), "{tau}");
    let final_course = course.last().unwrap().1;
    assert!(
        (final_course - step).abs() < 0.01,
        "settles on the reference: {final_course}"
    );
}

#[test]
fn course_step_follows_eq_24_when_the_roll_loop_is_fast_enough_for_its_assumption() {
    let step = 10f64.to_radians();
    let p = ControllerParams::default();
    let fast = [
        4.0 * p.low.roll_eigenvalues_1_s[0],
        4.0 * p.low.roll_eigenvalues_1_s[1],
    ];
    let (mut sim, mut c) = setup(step, 50.0, fast);
    let course: Vec<(f64, f64)> = fly(&mut sim, &mut c, 10.0)
        .iter()
        .map(|&(t, g, _)| (t, g))
        .collect();
    let tau = time_constant(&course, step);
    let k_phi = p.high.k_phi_1_s;
    eprintln!(
        "course step, roll eigenvalues x4: 63 % after {tau:.3} s (eq. 24: {} s)",
        1.0 / k_phi
    );
    assert!(
        (tau - 1.0 / k_phi).abs() / (1.0 / k_phi) < 0.15,
        "63 % of the course step after {tau} s, eq. 24 predicts {}",
        1.0 / k_phi
    );
}

#[test]
fn altitude_step_follows_eq_31_with_time_constant_one_over_k_theta() {
    let step_m = 5.0;
    let (mut sim, mut c) = setup(
        0.0,
        50.0 + step_m,
        ControllerParams::default().low.roll_eigenvalues_1_s,
    );
    let trace = fly(&mut sim, &mut c, 60.0);
    let altitude: Vec<(f64, f64)> = trace.iter().map(|&(t, _, z)| (t, z)).collect();
    let tau = time_constant(&altitude, 50.0 + step_m);
    let k_theta = ControllerParams::default().high.k_theta_1_s;
    eprintln!(
        "altitude step: 63 % after {tau:.3} s (eq. 31: {} s)",
        1.0 / k_theta
    );
    assert!(
        (tau - 1.0 / k_theta).abs() / (1.0 / k_theta) < 0.15,
        "63 % of the altitude step after {tau} s, eq. 31 predicts {}",
        1.0 / k_theta
    );
}
