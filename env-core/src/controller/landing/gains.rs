//! The final's state feedbacks on the rails' axis and the glide path, placed as the paper's eq.
//! 13 places the low level's poles.

use crate::frames::G_M_S2;

/// The lateral state feedback on the rails' axis. State: the integral z of the offset, the
/// offset e to the right of the approach course (m), its rate e' (m/s), the roll phi and its
/// rate phi'. With the paper's roll loop (eqs. 11-13) closed, written with r1 = -(l1 + l2),
/// r0 = l1 l2 of its eigenvalues:
///
/// ```text
/// e'' = g phi                                  (coordinated bank, small angles)
/// phi'' = -r1 phi' - r0 phi + r0 phi_ref        (the roll loop, eqs. 11-13, no zero)
/// phi_ref = -(k_i z + k_e e + k_v e' + k_phi phi + k_p phi')
/// ```
///
/// The closed loop's characteristic polynomial
///
/// ```text
/// s^5 + (r1 + r0 k_p) s^4 + r0 (1 + k_phi) s^3 + r0 g k_v s^2 + r0 g k_e s + r0 g k_i
/// ```
///
/// is matched with (s^2 + r1 s + r0)(s^2 + b1 s + b0)(s + c), b1 = 2 zeta w, b0 = w^2: the roll
/// loop keeps its poles, the lateral pair is placed at (w, zeta) and the integral's pole at -c
/// (pole placement, as eq. 13 at the low level). Without the roll terms (k_phi = k_p = 0) and
/// the integral the law is the course law's PD on the offset, whose pair cannot be damped past the
/// roll loop's lag (docs/controller.md, "Lateral loop").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralGains {
    /// k_i (rad/(m s)).
    pub integral_rad_m_s: f64,
    /// k_e (rad/m).
    pub offset_rad_m: f64,
    /// k_v (rad s/m).
    pub offset_rate_rad_s_m: f64,
    /// k_phi (-).
    pub roll: f64,
    /// k_p (s).
    pub roll_rate_s: f64,
}

impl LateralGains {
    /// The gains that place the lateral pair at `frequency_rad_s`, `damping` and the
    /// integral's pole at `-integral_pole_1_s`, with the roll loop's closed-loop eigenvalues
    /// `roll_eigenvalues_1_s` (real, negative).
    pub fn place(
        frequency_rad_s: f64,
        damping: f64,
        integral_pole_1_s: f64,
        roll_eigenvalues_1_s: [f64; 2],
    ) -> Self {
        let [l1, l2] = roll_eigenvalues_1_s;
        let (r1, r0) = (-(l1 + l2), l1 * l2);
        let (b1, b0) = (
            2.0 * damping * frequency_rad_s,
            frequency_rad_s * frequency_rad_s,
        );
        let c = integral_pole_1_s;
        // (s^2 + r1 s + r0)(s^2 + b1 s + b0) = s^4 + a3 s^3 + a2 s^2 + a1 s + a0.
        let (a3, a2, a1, a0) = (r1 + b1, r0 + r1 * b1 + b0, r1 * b0 + r0 * b1, r0 * b0);
        Self {
            integral_rad_m_s: c * a0 / (r0 * G_M_S2),
            offset_rad_m: (a0 + c * a1) / (r0 * G_M_S2),
            offset_rate_rad_s_m: (a1 + c * a2) / (r0 * G_M_S2),
            roll: (a2 + c * a3) / r0 - 1.0,
            roll_rate_s: (a3 + c - r1) / r0,
        }
    }

    /// The roll reference (rad) for the offset's integral `z_m_s`, the offset `e_m` to the
    /// right of the approach course, its rate, the roll and its rate.
    pub fn roll_ref_rad(
        &self,
        z_m_s: f64,
        e_m: f64,
        e_rate_m_s: f64,
        roll_rad: f64,
        rate_rad_s: f64,
    ) -> f64 {
        -(self.integral_rad_m_s * z_m_s
            + self.offset_rad_m * e_m
            + self.offset_rate_rad_s_m * e_rate_m_s
            + self.roll * roll_rad
            + self.roll_rate_s * rate_rad_s)
    }
}

/// The final's vertical state feedback on the glide path. State: the integral z of the height
/// h above the path (m s), h, the pitch deviation theta - theta0 from the path's trim pitch
/// theta0 = alpha_app - gamma_gs, and the pitch rate. Model: h' = V (theta - theta0), the
/// paper's pitch loop (eqs. 11-14) closed as for the roll, r1 = -(l1 + l2), r0 = l1 l2:
///
/// ```text
/// theta_ref = theta0 - (k_z z + k_h h + k_theta (theta - theta0) + k_q q)
/// ```
///
/// placed at (s^2 + r1 s + r0)(s + a)(s + c): the pitch loop keeps its poles, the height gets a
/// real pole at -a and the integral one at -c. The integral also carries what the model leaves
/// out: the paper's pitch loop has no integrator, so it holds the pitch off its reference by
/// the elevator's trim over K_e (measured: 6-11 degrees at 10-12 m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalGains {
    /// k_z (rad/(m s)).
    pub integral_rad_m_s: f64,
    /// k_h (rad/m).
    pub height_rad_m: f64,
    /// k_theta (-).
    pub pitch: f64,
    /// k_q (s).
    pub pitch_rate_s: f64,
}

impl VerticalGains {
    /// The gains at airspeed `speed_m_s` for the poles -`height_pole_1_s`,
    /// -`integral_pole_1_s` with the pitch loop's eigenvalues `pitch_eigenvalues_1_s`.
    pub fn place(
        height_pole_1_s: f64,
        integral_pole_1_s: f64,
        pitch_eigenvalues_1_s: [f64; 2],
        speed_m_s: f64,
    ) -> Self {
        let [l1, l2] = pitch_eigenvalues_1_s;
        let (r1, r0) = (-(l1 + l2), l1 * l2);
        let (a, c) = (height_pole_1_s, integral_pole_1_s);
        let (b1, b0) = (a + c, a * c);
        Self {
            integral_rad_m_s: b0 / speed_m_s,
            height_rad_m: (r1 * b0 + r0 * b1) / (r0 * speed_m_s),
            pitch: (r1 * b1 + b0) / r0,
            pitch_rate_s: b1 / r0,
        }
    }
}
