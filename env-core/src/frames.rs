//! Frames, rotations and angle helpers.
//!
//! Conventions (see `docs/model.md`):
//! - The dynamics are integrated in NED (north, east, down) with the body frame FRD (forward,
//!   right, down) and ZYX Euler angles (yaw psi, pitch theta, roll phi): the usual aerospace
//!   conventions, in which a positive (right-wing-down) roll turns the aircraft clockwise seen
//!   from above, i.e. increases the yaw and the course.
//! - The paper's inertial frame (X, Y, Z) is presented as (X, Y, Z) = (N, E, -D): Z is the
//!   altitude, and the course gamma = atan2(pY', pX') (eq. 20) turns the same way as the yaw, as
//!   eq. 4 requires. The ground station sits at the origin.
//! - `q_ned_from_body` rotates body-frame vectors into NED: `v_ned = q * v_body`.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::f64::consts::PI;

pub type Vec3 = Vector3<f64>;
pub type Quat = UnitQuaternion<f64>;

/// Standard gravity (m/s^2).
pub const G_M_S2: f64 = 9.80665;

/// Paper frame (X, Y, Z up) from NED.
#[inline]
pub fn xyz_from_ned(v_ned: &Vec3) -> Vec3 {
    Vec3::new(v_ned.x, v_ned.y, -v_ned.z)
}

/// NED from the paper frame (X, Y, Z up).
#[inline]
pub fn ned_from_xyz(v_xyz: &Vec3) -> Vec3 {
    Vec3::new(v_xyz.x, v_xyz.y, -v_xyz.z)
}

/// Attitude `q_ned_from_body` from ZYX Euler angles (roll, pitch, yaw), radians.
pub fn q_ned_from_body_euler(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Quat {
    UnitQuaternion::from_euler_angles(roll_rad, pitch_rad, yaw_rad)
}

/// ZYX Euler angles (roll, pitch, yaw) in radians of `q_ned_from_body`; yaw in (-pi, pi].
#[inline]
pub fn euler_from_q_ned_from_body(q: &Quat) -> (f64, f64, f64) {
    q.euler_angles()
}

/// Euler angle rates (roll', pitch', yaw') from body rates (p, q, r) at the given roll and pitch.
/// Singular at pitch = +-90 degrees; the pitch is clamped 1e-6 rad short of it.
pub fn euler_rates_from_body_rates(roll_rad: f64, pitch_rad: f64, omega_body_rad_s: &Vec3) -> Vec3 {
    let (p, q, r) = (omega_body_rad_s.x, omega_body_rad_s.y, omega_body_rad_s.z);
    let (s_phi, c_phi) = roll_rad.sin_cos();
    let theta = pitch_rad.clamp(-PI / 2.0 + 1e-6, PI / 2.0 - 1e-6);
    let (s_th, c_th) = theta.sin_cos();
    let t_th = s_th / c_th;
    Vec3::new(
        p + (q * s_phi + r * c_phi) * t_th,
        q * c_phi - r * s_phi,
        (q * s_phi + r * c_phi) / c_th,
    )
}

/// Below this half rotation angle (rad) the quaternion exponential uses its Taylor series: the
/// first omitted terms are below 1e-20 there.
const SERIES_HALF_ANGLE_RAD: f64 = 1e-2;

/// The unit quaternion of the rotation vector `v` (axis times angle, rad): exp(v / 2). The
/// integrator's rotation per step is a few milliradians, where the series is exact to machine
/// precision and saves the sin/cos pair of `UnitQuaternion::from_scaled_axis`.
#[inline]
pub fn quat_from_rotation_vector(v: &Vec3) -> Quat {
    let half = 0.5 * v.norm();
    if half >= SERIES_HALF_ANGLE_RAD {
        return Quat::from_scaled_axis(*v);
    }
    let h2 = half * half;
    // cos(h) and sin(h) / h to the h^8 and h^6 terms (Horner, multiplications only).
    let w = 1.0
        - h2 * 0.5
            * (1.0 - h2 * (1.0 / 12.0) * (1.0 - h2 * (1.0 / 30.0) * (1.0 - h2 * (1.0 / 56.0))));
    let sinc = 1.0 - h2 * (1.0 / 6.0) * (1.0 - h2 * (1.0 / 20.0) * (1.0 - h2 * (1.0 / 42.0)));
    let xyz = v * (0.5 * sinc);
    Quat::new_unchecked(Quaternion::new(w, xyz.x, xyz.y, xyz.z))
}

/// Wraps an angle to [-pi, pi).
#[inline]
pub fn wrap_pi(angle_rad: f64) -> f64 {
    let a = (angle_rad + PI).rem_euclid(2.0 * PI) - PI;
    if a >= PI { a - 2.0 * PI } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: &Vec3, b: &Vec3) -> bool {
        (a - b).norm() < 1e-12
    }

    #[test]
    fn body_forward_points_along_yaw() {
        // Yaw 90 degrees: nose points east (NED y), which is +Y in the paper frame.
        let q = q_ned_from_body_euler(0.0, 0.0, FRAC_PI_2);
        let nose_ned = q * Vec3::x();
        assert!(close(&nose_ned, &Vec3::new(0.0, 1.0, 0.0)), "{nose_ned}");
    }

    #[test]
    fn pitch_up_points_nose_up() {
        let q = q_ned_from_body_euler(0.0, 0.3, 0.0);
        let nose_xyz = xyz_from_ned(&(q * Vec3::x()));
        assert!(
            nose_xyz.z > 0.29,
            "pitch up must raise the nose: {nose_xyz}"
        );
    }

    #[test]
    fn right_roll_lowers_right_wing() {
        let q = q_ned_from_body_euler(0.4, 0.0, 0.0);
        let right_wing_xyz = xyz_from_ned(&(q * Vec3::y()));
        assert!(
            right_wing_xyz.z < -0.38,
            "right wing must go down: {right_wing_xyz}"
        );
    }

    #[test]
    fn euler_round_trip() {
        for &(r, p, y) in &[(0.1, -0.2, 3.0), (-1.0, 0.7, -2.5), (0.0, 0.0, 0.0)] {
            let (r2, p2, y2) = euler_from_q_ned_from_body(&q_ned_from_body_euler(r, p, y));
            assert!((r - r2).abs() < 1e-12 && (p - p2).abs() < 1e-12 && (y - y2).abs() < 1e-12);
        }
    }

    #[test]
    fn level_turn_body_rates_map_to_yaw_rate() {
        // A level coordinated turn at bank phi with yaw rate w has q = w sin(phi), r = w cos(phi).
        let (phi, w) = (0.5_f64, 0.3_f64);
        let rates =
            euler_rates_from_body_rates(phi, 0.0, &Vec3::new(0.0, w * phi.sin(), w * phi.cos()));
        assert!(close(&rates, &Vec3::new(0.0, 0.0, w)), "{rates}");
    }

    #[test]
    fn frame_conversions_flip_only_vertical() {
        let v = Vec3::new(1.0, 2.0, 3.0);
        assert!(close(&xyz_from_ned(&v), &Vec3::new(1.0, 2.0, -3.0)));
        assert!(close(&ned_from_xyz(&xyz_from_ned(&v)), &v));
    }

    #[test]
    fn rotation_vector_series_matches_the_exact_exponential() {
        for &scale in &[0.0, 1e-9, 1e-4, 3e-3, 0.0199, 0.0201, 0.5, 3.0] {
            let v = Vec3::new(0.3, -0.8, 0.52).normalize() * scale;
            let ours = quat_from_rotation_vector(&v);
            let exact = Quat::from_scaled_axis(v);
            assert!(
                (ours.coords - exact.coords).norm() < 1e-16,
                "angle {scale}: {ours:?} vs {exact:?}"
            );
            assert!((ours.coords.norm() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn wrap_pi_range() {
        assert!((wrap_pi(3.0 * PI) + PI).abs() < 1e-12);
        assert!((wrap_pi(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap_pi(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
        for k in -20..20 {
            let a = wrap_pi(k as f64 * 0.77);
            assert!((-PI..PI).contains(&a));
        }
    }
}
