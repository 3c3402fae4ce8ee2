//! The line's checks: the winch's speed and the line's length against the launch and the
//! pattern, the tensioner's pull at rest against the thrust.

use super::{MIN_CARRIAGE_MASS_KG, thrust_available_n};
use crate::error::ParamError;
use crate::mission::MissionParams;

/// The line: the winch pays out as fast as the slide launches (the take-off feed-forward
/// latches the winch to the slide); the tensioner's pull at rest is less than the thrust near
/// the stall speed; the line reaches the pattern's farther target and the safe altitude along
/// a climb no steeper than eq. 19's pitch.
pub(super) fn check_line(m: &MissionParams) -> Result<(), ParamError> {
    let gs = &m.sim.ground_station;
    let v_launch = gs.slide.target_speed_m_s;
    let w = &gs.winch;
    let line_speed = w.motor.rated_speed_rad_s * w.drum_radius_m;
    if line_speed < v_launch {
        return Err(ParamError::derived(
            "sim.ground_station.winch.drum_radius_m",
            w.drum_radius_m,
            format!(
                "a line speed rated_speed_rad_s drum_radius_m = {line_speed:.2} m/s at least the \
                 launch speed {v_launch} m/s: the winch pays out as fast as the slide runs"
            ),
            &[
                (
                    "sim.ground_station.winch.motor.rated_speed_rad_s",
                    w.motor.rated_speed_rad_s,
                ),
                ("sim.ground_station.slide.target_speed_m_s", v_launch),
            ],
        ));
    }
    // The drum follows the slide's acceleration through the feed-forward (the line's inertia
    // aside): J a_pk / r_w plus the viscous torque at the launch speed, within the peak torque.
    let torque = w.inertia_kg_m2 * gs.slide.peak_accel_m_s2 / w.drum_radius_m
        + w.viscous_friction_n_m_s_rad * v_launch / w.drum_radius_m;
    if torque > w.motor.peak_torque_n_m {
        return Err(ParamError::derived(
            "sim.ground_station.winch.inertia_kg_m2",
            w.inertia_kg_m2,
            format!(
                "a torque to follow the launch, inertia_kg_m2 peak_accel_m_s2 / drum_radius_m + \
                 viscous_friction_n_m_s_rad target_speed_m_s / drum_radius_m = {torque:.1} N m, \
                 within the winch's peak torque"
            ),
            &[
                (
                    "sim.ground_station.winch.viscous_friction_n_m_s_rad",
                    w.viscous_friction_n_m_s_rad,
                ),
                ("sim.ground_station.winch.drum_radius_m", w.drum_radius_m),
                (
                    "sim.ground_station.winch.motor.peak_torque_n_m",
                    w.motor.peak_torque_n_m,
                ),
                (
                    "sim.ground_station.slide.peak_accel_m_s2",
                    gs.slide.peak_accel_m_s2,
                ),
            ],
        ));
    }
    let c = &gs.control;
    let pulse_s = gs.slide.accel_duration_s();
    if c.sample_time_s > pulse_s {
        return Err(ParamError::derived(
            "sim.ground_station.control.sample_time_s",
            c.sample_time_s,
            format!(
                "at most the launch's acceleration pulse, {pulse_s:.3} s: the winch controller \
                 must see the launch"
            ),
            &[
                ("sim.ground_station.slide.target_speed_m_s", v_launch),
                (
                    "sim.ground_station.slide.peak_accel_m_s2",
                    gs.slide.peak_accel_m_s2,
                ),
            ],
        ));
    }
    if gs.tensioner.carriage_mass_kg < MIN_CARRIAGE_MASS_KG {
        return Err(ParamError::new(
            "sim.ground_station.tensioner.carriage_mass_kg",
            gs.tensioner.carriage_mass_kg,
            format!(
                "at least {MIN_CARRIAGE_MASS_KG} kg: a lighter carriage makes its coupling to \
                 the line unstable at the physics step"
            ),
        ));
    }
    let takeover_s = v_launch / c.zone_c_accel_m_s2;
    if c.feed_forward_fade_s < takeover_s {
        return Err(ParamError::derived(
            "sim.ground_station.control.feed_forward_fade_s",
            c.feed_forward_fade_s,
            format!(
                "at least {takeover_s:.3} s, the time the spring-zone law takes to bring the \
                 winch to the launch speed (target_speed_m_s / zone_c_accel_m_s2): a faster \
                 fade stops the winch under the climbing aircraft and snaps the line"
            ),
            &[
                (
                    "sim.ground_station.control.zone_c_accel_m_s2",
                    c.zone_c_accel_m_s2,
                ),
                ("sim.ground_station.slide.target_speed_m_s", v_launch),
            ],
        ));
    }
    let t = &gs.tensioner;
    let x_s0 = gs.initial_spring_compression_m();
    let pull_n = t.stiffness_n_m * x_s0 / 2.0;
    let thrust_n = thrust_available_n(m);
    if pull_n > thrust_n {
        return Err(ParamError::derived(
            "sim.ground_station.tensioner.stiffness_n_m",
            t.stiffness_n_m,
            format!(
                "a line pull at rest k x_s0 / 2 = {pull_n:.2} N (x_s0 = (x_s_i_m + x_s_ii_m) / \
                 2) at most the aircraft's thrust near the stall speed, {thrust_n:.2} N"
            ),
            &[
                ("sim.ground_station.control.x_s_i_m", gs.control.x_s_i_m),
                ("sim.ground_station.control.x_s_ii_m", gs.control.x_s_ii_m),
            ],
        ));
    }
    let fixed_m = gs.internal_path_m - 2.0 * x_s0;
    let (drum_m, tether_m) = (w.max_tether_out_m, m.sim.tether.max_length_m);
    let reach_m = drum_m.min(tether_m) - fixed_m;
    let (field, value) = if drum_m <= tether_m {
        ("sim.ground_station.winch.max_tether_out_m", drum_m)
    } else {
        ("sim.tether.max_length_m", tether_m)
    };
    let h = &m.controller.high;
    let pulley = [0.0, 0.0, m.sim.launcher.rail_height_m];
    let distance = |t: &[f64; 3]| {
        t.iter()
            .zip(pulley)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    };
    let far_m = distance(&h.target_1_xyz_m).max(distance(&h.target_2_xyz_m));
    if reach_m < far_m {
        return Err(ParamError::derived(
            field,
            value,
            format!(
                "a free line of at least the {far_m:.1} m from the slide pulley to the farther \
                 target (it is {reach_m:.1} m: the smaller of winch.max_tether_out_m and \
                 tether.max_length_m, less the internal path)"
            ),
            &[
                (
                    "controller.high.target_1_xyz_m",
                    format!("{:?}", h.target_1_xyz_m),
                ),
                (
                    "controller.high.target_2_xyz_m",
                    format!("{:?}", h.target_2_xyz_m),
                ),
                (
                    "sim.ground_station.internal_path_m",
                    gs.internal_path_m.to_string(),
                ),
            ],
        ));
    }
    let climb_m = h.safe_altitude_m / h.pitch_ref_takeoff_rad.sin();
    if climb_m > reach_m {
        return Err(ParamError::derived(
            "controller.high.safe_altitude_m",
            h.safe_altitude_m,
            format!(
                "a climb of safe_altitude_m / sin(pitch_ref_takeoff_rad) = {climb_m:.1} m of line \
                 (the climb's path is no steeper than eq. 19's pitch) within the {reach_m:.1} m \
                 the line reaches"
            ),
            &[
                (
                    "controller.high.pitch_ref_takeoff_rad",
                    h.pitch_ref_takeoff_rad,
                ),
                (field, value),
            ],
        ));
    }
    Ok(())
}
