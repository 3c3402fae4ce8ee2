//! Derived checks of a mission: can the configured system fly the paper's launch and climb?
//!
//! Each field has its own range (the subsystems' `validate`); these checks relate fields of
//! several subsystems, as the physics of the launch does, so that a configuration the model
//! cannot fly is refused when it is built, naming every field the check read, instead of a
//! reset that fails with "the reference take-off crashed" (issue 11, items 2 and 7). They are
//! necessary conditions, stated in the quantities an engineer would check first (wing loading
//! against the launch speed, thrust against weight, drive force against the planned
//! acceleration, line speed and length against the flight), each with the measurement behind
//! its bound; a configuration that passes them can still fail to take off, and then the reset
//! says which parameters differ from the paper's (`task::TaskEnv::reset`).
//!
//! Paths are relative to [`MissionParams`] (`sim.aircraft.airframe.mass_kg`,
//! `controller.high.safe_altitude_m`). docs/python.md ("Parameters the model can fly") lists
//! the checks with their bounds and measurements.

use crate::aircraft::PlantKind;
use crate::controller::LowLevelController;
use crate::error::ParamError;
use crate::frames::G_M_S2;
use crate::ground_station::MAX_SUBSTEP_S;
use crate::mission::MissionParams;

/// Aspect ratio b^2 / S range (1): from low-aspect wings (2) to high-performance gliders
/// (40). The 6-DOF model takes span, chord and area as independent reference lengths; outside
/// this range they describe no aircraft, and the roll damping (about b^2) of a long span on
/// the default inertia diverges in one 1 ms step (span x 10: positions of 5.6e25 m).
pub const ASPECT_RATIO_RANGE: [f64; 2] = [2.0, 40.0];

/// Largest angle of attack of the reference climb (rad): measured at 50 Hz between lift-off
/// and the safe altitude over 12 flights (calm, front, side, gusty winds, 3 seeds each), 0.13
/// rad in calm air and up to 0.176 rad in the winds; the stall angle must lie above it (0.161
/// rad crashes every seed, 0.196 climbs).
pub const CLIMB_ALPHA_RAD: f64 = 0.18;

/// Lightest tensioner carriage (kg): the carriage couples to the line's axial stiffness through
/// the step; 2e-4 kg crashed every take-off, 2e-3 kg flies (the default is 0.2 kg).
pub const MIN_CARRIAGE_MASS_KG: f64 = 1e-3;

/// Thrust the reference climb needs, as a fraction of the weight (1): the climb at eq. 19's
/// pitch (0.69 rad, a flight path of about 0.5 rad) takes W (sin gamma + cos gamma / (L/D)),
/// about 0.6 W; measured with the propeller's thrust at the stall speed, 0.74 W and more climb,
/// 0.49 W crashes.
pub const CLIMB_THRUST_TO_WEIGHT: f64 = 0.7;

/// The pitch loop's gains (eq. 14d-e, pole placement on the design model of eq. 6) that the
/// 6-DOF glider's climb tolerates: K_e_theta in (0, 0.75] (a mis-identified b_theta scales it
/// as 1 / b_theta: 0.56 climbs, 0.93 crashes) and K_edot_theta >= -0.35 s (a negative
/// derivative gain cancels part of the airframe's own pitch damping: -0.27 s climbs, -0.43 s
/// crashes). The paper's values give 0.28 and 0.038 s.
pub const PITCH_GAIN_RANGE: [f64; 2] = [0.0, 0.75];
/// See [`PITCH_GAIN_RANGE`] (s).
pub const MIN_PITCH_RATE_GAIN_S: f64 = -0.35;

/// The airspeed at which the rotational damping must be resolved by the step (m/s): the
/// propeller's zero-thrust speed, beyond the fastest the reference controller flies (about 20
/// m/s).
pub const DAMPING_AIRSPEED_M_S: f64 = 30.0;

/// Every derived check of `m` (see the module docs); the first that fails.
pub fn check(m: &MissionParams) -> Result<(), ParamError> {
    check_wing(m)?;
    check_rotational_damping(m)?;
    check_pitch_loop(m)?;
    check_launch_speed_and_thrust(m)?;
    check_slide_drive(m)?;
    check_line(m)?;
    check_climb_command(m)?;
    check_takeoff_detection(m)
}

/// The 6-DOF wing: an aspect ratio within [`ASPECT_RATIO_RANGE`].
fn check_wing(m: &MissionParams) -> Result<(), ParamError> {
    if m.sim.plant != PlantKind::SixDof {
        return Ok(());
    }
    let f = &m.sim.aircraft.airframe;
    let ar = f.span_m * f.span_m / f.wing_area_m2;
    let [ar_lo, ar_hi] = ASPECT_RATIO_RANGE;
    if !(ar_lo..=ar_hi).contains(&ar) {
        return Err(ParamError::derived(
            "sim.aircraft.airframe.span_m",
            f.span_m,
            format!(
                "an aspect ratio span_m^2 / wing_area_m2 in [{ar_lo}, {ar_hi}] (it is {ar:.3})"
            ),
            &[("sim.aircraft.airframe.wing_area_m2", f.wing_area_m2)],
        ));
    }
    Ok(())
}

/// The 6-DOF airframe's damping rates, rho V S / 4 b^2 |Cl_p| / Ixx (roll), rho V S / 4 c^2
/// |Cm_q| / Iyy (pitch), rho V S / 4 b^2 |Cn_r| / Izz (yaw) at [`DAMPING_AIRSPEED_M_S`] (the
/// damping terms of `aircraft::aero`), must be resolved by the physics step: lambda dt <= 1.
/// The explicit rate update is unstable beyond 2; a tenth of the default roll inertia already
/// diverged in a take-off. The default airframe has 0.06, 0.03 and 0.01.
fn check_rotational_damping(m: &MissionParams) -> Result<(), ParamError> {
    if m.sim.plant != PlantKind::SixDof {
        return Ok(());
    }
    let a = &m.sim.aircraft;
    let f = &a.airframe;
    let c = &a.aero;
    let k = f.air_density_kg_m3 * DAMPING_AIRSPEED_M_S * f.wing_area_m2 / 4.0;
    let dt = m.sim.dt_s;
    let p = "sim.aircraft";
    for (axis, length_m, length_name, derivative, derivative_name, inertia, inertia_name) in [
        (
            "roll",
            f.span_m,
            "airframe.span_m",
            c.cl_p,
            "aero.cl_p",
            f.ixx_kg_m2,
            "airframe.ixx_kg_m2",
        ),
        (
            "pitch",
            f.chord_m,
            "airframe.chord_m",
            c.cm_q,
            "aero.cm_q",
            f.iyy_kg_m2,
            "airframe.iyy_kg_m2",
        ),
        (
            "yaw",
            f.span_m,
            "airframe.span_m",
            c.cn_r,
            "aero.cn_r",
            f.izz_kg_m2,
            "airframe.izz_kg_m2",
        ),
    ] {
        let rate = k * length_m * length_m * derivative.abs() / inertia;
        if rate * dt > 1.0 {
            return Err(ParamError::derived(
                format!("{p}.{inertia_name}"),
                inertia,
                format!(
                    "at least {:.3e} kg m^2: the {axis} damping rate at {DAMPING_AIRSPEED_M_S} \
                     m/s, {rate:.0} 1/s, times the step dt_s must be at most 1",
                    inertia * rate * dt
                ),
                &[
                    (format!("{p}.{length_name}"), length_m),
                    (format!("{p}.{derivative_name}"), derivative),
                    (format!("{p}.airframe.wing_area_m2"), f.wing_area_m2),
                    (
                        format!("{p}.airframe.air_density_kg_m3"),
                        f.air_density_kg_m3,
                    ),
                    ("sim.dt_s".to_owned(), dt),
                ],
            ));
        }
    }
    Ok(())
}

/// The pitch loop's gains within [`PITCH_GAIN_RANGE`] and above [`MIN_PITCH_RATE_GAIN_S`].
fn check_pitch_loop(m: &MissionParams) -> Result<(), ParamError> {
    let low = &m.controller.low;
    let gains = LowLevelController::new(low)?.gains();
    let [lo, hi] = PITCH_GAIN_RANGE;
    let (k_e, k_edot) = (gains.k_e_theta, gains.k_edot_theta_s);
    if k_e > lo && k_e <= hi && k_edot >= MIN_PITCH_RATE_GAIN_S {
        return Ok(());
    }
    Err(ParamError::derived(
        "controller.low.b_theta_1_s2",
        low.b_theta_1_s2,
        format!(
            "pitch gains (eq. 14d-e) K_e = l1 l2 / b_theta in ({lo}, {hi}] and K_edot = \
             (a_theta - l1 - l2) / b_theta >= {MIN_PITCH_RATE_GAIN_S} s, the range the 6-DOF \
             climb tolerates (they are {k_e:.3} and {k_edot:.3} s)"
        ),
        &[
            ("controller.low.a_theta_1_s", low.a_theta_1_s.to_string()),
            (
                "controller.low.pitch_eigenvalues_1_s",
                format!("{:?}", low.pitch_eigenvalues_1_s),
            ),
        ],
    ))
}

/// The aircraft's mass (kg) in the plant that flies, and its path.
fn aircraft_mass_kg(m: &MissionParams) -> (f64, &'static str) {
    match m.sim.plant {
        PlantKind::SixDof => (
            m.sim.aircraft.airframe.mass_kg,
            "sim.aircraft.airframe.mass_kg",
        ),
        PlantKind::Simplified => (m.sim.simplified.mass_kg, "sim.simplified.mass_kg"),
    }
}

/// The thrust the plant can give near the stall speed (N): the 6-DOF propeller's at that
/// speed, or the simplified plant's (the low level's upper thrust limit).
fn thrust_available_n(m: &MissionParams) -> f64 {
    match m.sim.plant {
        PlantKind::SixDof => {
            let p = &m.sim.aircraft.propulsion;
            let v = stall_speed_m_s(m);
            let ratio = v / p.zero_thrust_speed_m_s;
            (p.static_thrust_n * (1.0 - ratio * ratio))
                .max(0.0)
                .min(p.max_power_w / v)
        }
        PlantKind::Simplified => m.controller.low.thrust_limits_n[1],
    }
}

/// The 6-DOF glider's stall speed sqrt(2 m g / (rho S CL_max)) (m/s), CL_max = cl0 + cl_alpha
/// alpha_stall.
fn stall_speed_m_s(m: &MissionParams) -> f64 {
    let a = &m.sim.aircraft;
    let cl_max = a.aero.cl0 + a.aero.cl_alpha * a.aero.stall_alpha_rad;
    let (f, s) = (&a.airframe, a.airframe.wing_area_m2);
    (2.0 * f.mass_kg * G_M_S2 / (f.air_density_kg_m3 * s * cl_max.max(1e-9))).sqrt()
}

/// The 6-DOF aircraft: a launch that is wing-borne (the
/// slide's target speed at least the stall speed: the cradle releases the aircraft when the
/// slide brakes, at that speed and the cradle's pitch), a stall angle above the climb's angle
/// of attack, and the thrust the climb needs at the stall speed.
fn check_launch_speed_and_thrust(m: &MissionParams) -> Result<(), ParamError> {
    if m.sim.plant != PlantKind::SixDof {
        return Ok(());
    }
    let a = &m.sim.aircraft;
    let f = &a.airframe;
    if a.aero.stall_alpha_rad < CLIMB_ALPHA_RAD {
        return Err(ParamError::new(
            "sim.aircraft.aero.stall_alpha_rad",
            a.aero.stall_alpha_rad,
            format!(
                "at least {CLIMB_ALPHA_RAD} rad: the reference climb flies at angles of attack \
                 up to 0.176 rad"
            ),
        ));
    }
    let v_launch = m.sim.ground_station.slide.target_speed_m_s;
    let v_stall = stall_speed_m_s(m);
    if v_launch < v_stall {
        return Err(ParamError::derived(
            "sim.aircraft.airframe.mass_kg",
            f.mass_kg,
            format!(
                "a stall speed sqrt(2 m g / (rho S CL_max)) = {v_stall:.2} m/s at most the \
                 launch speed {v_launch} m/s (CL_max = cl0 + cl_alpha stall_alpha_rad): the \
                 cradle releases the aircraft at the launch speed"
            ),
            &[
                ("sim.aircraft.airframe.wing_area_m2", f.wing_area_m2),
                (
                    "sim.aircraft.airframe.air_density_kg_m3",
                    f.air_density_kg_m3,
                ),
                ("sim.aircraft.aero.cl0", a.aero.cl0),
                ("sim.aircraft.aero.cl_alpha", a.aero.cl_alpha),
                ("sim.aircraft.aero.stall_alpha_rad", a.aero.stall_alpha_rad),
                ("sim.ground_station.slide.target_speed_m_s", v_launch),
            ],
        ));
    }
    let weight_n = f.mass_kg * G_M_S2;
    let thrust_n = thrust_available_n(m);
    if thrust_n < CLIMB_THRUST_TO_WEIGHT * weight_n {
        let p = &a.propulsion;
        return Err(ParamError::derived(
            "sim.aircraft.propulsion.static_thrust_n",
            p.static_thrust_n,
            format!(
                "a thrust at the stall speed ({v_stall:.2} m/s) of at least \
                 {CLIMB_THRUST_TO_WEIGHT} of the weight, {:.2} N, for the reference climb (eq. \
                 19); it is {thrust_n:.2} N",
                CLIMB_THRUST_TO_WEIGHT * weight_n
            ),
            &[
                (
                    "sim.aircraft.propulsion.zero_thrust_speed_m_s",
                    p.zero_thrust_speed_m_s,
                ),
                ("sim.aircraft.propulsion.max_power_w", p.max_power_w),
                ("sim.aircraft.airframe.mass_kg", f.mass_kg),
            ],
        ));
    }
    Ok(())
}

/// The slide's drive must carry out the planned launch: its peak force accelerates the slide,
/// its reflected inertia and the aircraft at the planned peak acceleration against friction;
/// the launch pulse does not trip its I²t foldback; its speed loop is resolved by the ground
/// station's substep.
fn check_slide_drive(m: &MissionParams) -> Result<(), ParamError> {
    let s = &m.sim.ground_station.slide;
    let (aircraft_kg, aircraft_path) = aircraft_mass_kg(m);
    let mass_kg = s.nominal_mass_kg() + aircraft_kg;
    let accel = s.peak_accel_m_s2 + s.friction_coefficient * G_M_S2;
    let viscous_n = s.viscous_friction_n_s_m * s.target_speed_m_s;
    let force_n = s.motor.peak_torque_n_m / s.pulley_radius_m;
    let p = "sim.ground_station.slide";
    if mass_kg * accel + viscous_n > force_n {
        return Err(ParamError::derived(
            format!("{p}.peak_accel_m_s2"),
            s.peak_accel_m_s2,
            format!(
                "at most what the drive's peak force peak_torque_n_m / pulley_radius_m = \
                 {force_n:.1} N gives the {mass_kg:.2} kg it moves (slide, reflected inertia \
                 and aircraft) against the friction (dry, and viscous at the target speed): \
                 {:.2} m/s^2",
                (force_n - viscous_n) / mass_kg - s.friction_coefficient * G_M_S2
            ),
            &[
                (format!("{p}.mass_kg"), s.mass_kg),
                (format!("{p}.pulley_radius_m"), s.pulley_radius_m),
                (format!("{p}.drive_inertia_kg_m2"), s.drive_inertia_kg_m2),
                (
                    format!("{p}.motor.peak_torque_n_m"),
                    s.motor.peak_torque_n_m,
                ),
                (format!("{p}.friction_coefficient"), s.friction_coefficient),
                (
                    format!("{p}.viscous_friction_n_s_m"),
                    s.viscous_friction_n_s_m,
                ),
                (aircraft_path.to_owned(), aircraft_kg),
            ],
        ));
    }
    // The filtered mean square torque after the pulse tau_pk sin(pi t / T_a), short against
    // the I²t window: tau_pk^2 T_a / (2 tau_th), at most the continuous rating squared.
    let torque = mass_kg * accel * s.pulley_radius_m;
    let t_a = s.accel_duration_s();
    let mean_square = torque * torque * t_a / (2.0 * s.motor.thermal_time_constant_s);
    let cont = s.motor.continuous_torque_n_m;
    if mean_square > cont * cont {
        return Err(ParamError::derived(
            format!("{p}.motor.continuous_torque_n_m"),
            cont,
            format!(
                "at least {:.2} N m, the RMS torque of the {t_a:.3} s launch pulse of \
                 {torque:.2} N m in the I²t window: below it the drive folds back to the \
                 continuous torque during the launch",
                mean_square.sqrt()
            ),
            &[
                (
                    format!("{p}.motor.thermal_time_constant_s"),
                    s.motor.thermal_time_constant_s,
                ),
                (format!("{p}.peak_accel_m_s2"), s.peak_accel_m_s2),
                (format!("{p}.target_speed_m_s"), s.target_speed_m_s),
            ],
        ));
    }
    let substep = m.sim.dt_s.min(MAX_SUBSTEP_S);
    if s.speed_loop_time_constant_s < substep {
        return Err(ParamError::derived(
            format!("{p}.speed_loop_time_constant_s"),
            s.speed_loop_time_constant_s,
            format!(
                "at least the ground station's substep min(dt_s, {MAX_SUBSTEP_S}) = {substep} \
                 s: the explicit loop oscillates and diverges below it"
            ),
            &[("sim.dt_s", m.sim.dt_s)],
        ));
    }
    Ok(())
}

/// Eq. 15's thrust law at the lift-off, k_m (v_ref^2 - v_a^2) with the climb's reference
/// (eq. 18) and the launch speed, clipped to the low level's limit, must give the climb's
/// thrust: with a reference at or below the launch speed it commands none.
fn check_climb_command(m: &MissionParams) -> Result<(), ParamError> {
    let (low, high) = (&m.controller.low, &m.controller.high);
    let v_launch = m.sim.ground_station.slide.target_speed_m_s;
    let v_ref = high.airspeed_ref_takeoff_m_s;
    let command_n =
        (low.k_m_kg_m * (v_ref * v_ref - v_launch * v_launch)).min(low.thrust_limits_n[1]);
    let (aircraft_kg, aircraft_path) = aircraft_mass_kg(m);
    let needed_n = CLIMB_THRUST_TO_WEIGHT * aircraft_kg * G_M_S2;
    if command_n < needed_n {
        return Err(ParamError::derived(
            "controller.high.airspeed_ref_takeoff_m_s",
            v_ref,
            format!(
                "a climb thrust command k_m_kg_m (v_ref^2 - v_launch^2) (eq. 15), clipped to \
                 thrust_limits_n, at the lift-off of at least {CLIMB_THRUST_TO_WEIGHT} of the \
                 weight, {needed_n:.2} N (it is {command_n:.2} N)"
            ),
            &[
                ("controller.low.k_m_kg_m", low.k_m_kg_m),
                ("controller.low.thrust_limits_n[1]", low.thrust_limits_n[1]),
                ("sim.ground_station.slide.target_speed_m_s", v_launch),
                (aircraft_path, aircraft_kg),
            ],
        ));
    }
    Ok(())
}

/// Eq. 17 detects the take-off by the forward specific force: the threshold must lie below
/// what the launch gives on the cradle, a_pk cos(theta_c) + g sin(theta_c).
fn check_takeoff_detection(m: &MissionParams) -> Result<(), ParamError> {
    let s = &m.sim.ground_station.slide;
    let pitch = m.sim.launcher.cradle_pitch_rad;
    let launch = s.peak_accel_m_s2 * pitch.cos() + G_M_S2 * pitch.sin();
    let threshold = m.controller.high.takeoff_acceleration_threshold_m_s2;
    if threshold >= launch {
        return Err(ParamError::derived(
            "controller.high.takeoff_acceleration_threshold_m_s2",
            threshold,
            format!(
                "below the launch's forward specific force on the cradle, peak_accel_m_s2 \
                 cos(cradle_pitch_rad) + g sin(cradle_pitch_rad) = {launch:.2} m/s^2 (eq. 17 \
                 would never see the launch)"
            ),
            &[
                (
                    "sim.ground_station.slide.peak_accel_m_s2",
                    s.peak_accel_m_s2,
                ),
                ("sim.launcher.cradle_pitch_rad", pitch),
            ],
        ));
    }
    Ok(())
}

mod line;

use line::check_line;

#[cfg(test)]
mod tests;
