//! The reference landing controller (issue 17): a high level in the paper's style that flies the
//! aircraft from the figure-of-eight back onto the slide's cradle, on the paper's low-level
//! loops (eqs. 10-16) unchanged, so that every gain of the cascade keeps its meaning.
//!
//! Geometry. The rails' axis a = (cos gamma_to, sin gamma_to) and its right n; the touchdown
//! point p_td is the cradle's holding point where the slide waits
//! (`ground_station::LandingStationParams::wait_position_m`), at the deck's height. The aircraft
//! approaches toward the station, on the rails' course reversed (gamma_to + pi), as the line
//! trails from the slide's pulley: "a slight tension on the line is kept, while the control
//! surfaces align the aircraft with the rails" (Nguyen-Van et al., ACC 2016, arXiv 1510.01088).
//! Along-axis distance x = (p - p_td) . a (positive on the approach side), lateral y =
//! (p - p_td) . n.
//!
//! | phase | references | leaves when |
//! |---|---|---|
//! | [`Phase::LandingOutbound`] | course to the turn-in point p_td + a D_out + n y0 sign(y) (eq. 28's law, circling it while high), altitude Z_app | x >= D_out - R_min and Z <= Z_app + h_ga |
//! | [`Phase::LandingApproach`] | course to the carrot p_td + a max(x - L_la, 0) (eq. 28 on a moving point); glide path Z_ref(x) | x < D_final |
//! | [`Phase::LandingFinal`] | as the approach, roll bound phi_final, airspeed v_final | h < h_flare(V) |
//! | [`Phase::LandingFlare`] | sink rate h / tau_flare (at least the touchdown sink), wings nearly level | contact (h < h_contact) |
//! | [`Phase::LandingRollout`] | wings level, cradle pitch, no thrust | never (the latch or a missed landing ends it) |
//!
//! Roll: eq. 21 on the course error, bounded by eq. 25 (R_min), and in the final and the flare
//! by phi_final, phi_flare. Pitch: the flight path that the glide path asks for, by eq. 30's
//! proportional law on the altitude error extended with the path's slope and the approach trim:
//!
//! ```text
//! Z_ref(x) = min(Z_app, Z_td + x tan(gamma_gs))
//! Z'_ref   = -V tan(gamma_gs) [on the slope] + K_z (Z_ref - Z)
//! theta_ref = alpha_app + sat(Z'_ref / V, +-gamma_max)
//! ```
//!
//! (with K_z = K_theta, alpha_app = 0 and no slope term, this is eq. 30). Airspeed: eq. 15's
//! squared-airspeed law on v_app, v_final. A go-around (back to the outbound leg) is flown when
//! the final starts more than `go_around_lateral_m` off the axis.

use serde::{Deserialize, Serialize};

use super::LowLevelParams;
use super::References;
use super::high_level::Phase;
use crate::error::{ParamError, check_positive, check_range};
use crate::frames::{G_M_S2, wrap_pi};
use crate::measurements::OnboardMeasurements;

/// Parameters of the landing high level. Geometry first (set from the station by
/// [`LandingParams::for_station`]), then the legs, the glide path, the flare.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LandingParams {
    /// The rails' course gamma_to (rad). (default: 0)
    pub rails_course_rad: f64,
    /// Touchdown point p_td (X, Y, Z) (m): the cradle's holding point at the slide's waiting
    /// position, at the deck's height. [DERIVED from the default station: 4.2 m + 0.1 m, deck
    /// 1.25 m] (default: [4.3, 0, 1.25])
    pub touchdown_xyz_m: [f64; 3],
    /// Along-axis distance D_out of the turn-in point (m). [EST: the glide path from Z_app
    /// (about 90 m) plus the 180 degree turn's radius and its settling; the line's 150 m
    /// bound the far end] (default: 115)
    pub outbound_distance_m: f64,
    /// Lateral offset y0 of the turn-in point from the axis, on the side the aircraft is (m).
    /// [DERIVED: 2 R_min, the diameter of eq. 25's tightest turn, so that the turn ends on the
    /// axis] (default: 40)
    pub outbound_offset_m: f64,
    /// Approach altitude Z_app above ground (m). [EST: below the eight, high enough for the
    /// turn's sag] (default: 12)
    pub approach_altitude_m: f64,
    /// Glide-path angle gamma_gs, positive descending (rad). [EST: 7 degrees, steeper than the
    /// 4-5 degree RC-glider habit so that the final fits in the tether's reach; the glider's
    /// clean glide is 7.8 degrees at 13 m/s, so thrust stays positive] (default: 0.122)
    pub glide_slope_rad: f64,
    /// Look-ahead L_la of the axis-following law (m). [EST: a lateral time constant L_la / V
    /// of about 3 s, three times the course loop's 1 / K_phi] (default: 30)
    pub lookahead_m: f64,
    /// Shortest look-ahead near the touchdown point, as a time at the ground speed (s).
    /// [EST, measured: a fixed 8 m at 13.6 m/s (0.6 s, shorter than the course loop's 1 s)
    /// made the aircraft weave +-1.5 m across the axis in the final] (default: 0.8)
    pub min_lookahead_s: f64,
    /// Distance D_final at which the final begins, and the go-around is decided (m). [EST,
    /// measured: from 30-40 m a go-around's turn (R_min = 20 m) ends over the station]
    /// (default: 50)
    pub final_distance_m: f64,
    /// Largest lateral error at the final's start; beyond it the aircraft goes around (m).
    /// [EST] (default: 6)
    pub go_around_lateral_m: f64,
    /// Largest height above the glide path at the final's start; beyond it the aircraft goes
    /// around, losing height on the outbound leg (m). [EST, measured: from the eight's 50 m
    /// the first approach arrives 5 m high and the glider, at zero thrust on its 6 degree
    /// glide, cannot regain the 4 degree path before the rails] (default: 2)
    pub go_around_height_m: f64,
    /// Airspeed reference on the outbound leg and the approach v_app (m/s). [EST: 1.5 V_stall
    /// (7.45 m/s), margin for the paper's gusts] (default: 11)
    pub approach_airspeed_m_s: f64,
    /// Airspeed reference in the final and the flare v_final (m/s). [EST: 1.3 V_stall]
    /// (default: 10)
    pub final_airspeed_m_s: f64,
    /// Angle of attack alpha_app of the trimmed glide path at v_final (rad): the pitch
    /// feed-forward. [DERIVED: trim::trim_straight_flight of the default aircraft at 10 m/s on
    /// -7 degrees] (default: 0.062)
    pub approach_alpha_rad: f64,
    /// Altitude gain K_z (1/s). [EST: a 2.5 s altitude time constant, four times faster than
    /// eq. 31's 10 s, as the glide path is 10 s long] (default: 0.4)
    pub altitude_gain_1_s: f64,
    /// Integral gain K_gi on the flight-path error, added to the pitch reference (1/s).
    /// [EST, measured: the paper's pitch loop has no integrator and at 10-11 m/s the glider
    /// held its pitch 6-11 degrees off the reference, climbing on the approach's thrust; the
    /// integral trims that out within a few seconds] (default: 0.5)
    pub flight_path_integral_1_s: f64,
    /// Bound of the flight-path integral (rad). [EST: 15 degrees] (default: 0.26)
    pub flight_path_integral_limit_rad: f64,
    /// Bound of the commanded flight path (rad). [EST: 12 degrees] (default: 0.21)
    pub max_flight_path_rad: f64,
    /// Roll bound in the final phi_final (rad). [EST: 15 degrees] (default: 0.26)
    pub final_roll_limit_rad: f64,
    /// Time constant tau_flare of the flare's sink law h' = -h / tau (s). [EST] (default: 0.5)
    pub flare_time_constant_s: f64,
    /// Sink speed kept down to the touchdown (m/s). [EST: the touchdown box's 1 m/s over
    /// three] (default: 0.3)
    pub touchdown_sink_m_s: f64,
    /// Roll bound in the flare phi_flare (rad). [EST: 6 degrees] (default: 0.1)
    pub flare_roll_limit_rad: f64,
    /// Height above the deck below which the aircraft counts as on it (m). [EST: a few
    /// centimetres, within the GPS/baro fusion's noise] (default: 0.03)
    pub contact_height_m: f64,
    /// Pitch held after the contact (rad): the cradle's. [DERIVED: launcher.cradle_pitch_rad]
    /// (default: 0.1)
    pub rollout_pitch_rad: f64,
    /// Natural frequency omega_y of the lateral loop on the axis (rad/s): the pair of poles
    /// the lateral state feedback places beside the roll loop's own (see [`LateralGains`]).
    /// [EST: settles a 2 m capture error in about 4 / (zeta omega) = 5 s, the final's length
    /// at 11 m/s, while staying below the roll loop's 2.7 1/s] (default: 1.0)
    pub lateral_frequency_rad_s: f64,
    /// Damping ratio zeta_y of the lateral loop's pole pair. [EST: 0.8, little overshoot on
    /// a 0.3 m wide deck] (default: 0.8)
    pub lateral_damping: f64,
    /// Pole -c of the lateral loop's integral on the offset (1/s); 0 leaves it out. [EST,
    /// measured (30 seeds, side wind): without it the aircraft passes the cradle 0.11 m off the
    /// axis (median), 14 of 30 within the latch's 0.1 m; with 0.8, 0.06 m and 26 of 30; 0.5 sat
    /// between and left a slow 0.11 m tail in calm air] (default: 0.8)
    pub lateral_integral_pole_1_s: f64,
    /// Largest roll the lateral integral may ask (rad). [EST: 5 degrees, about what a steady
    /// disturbance needs (docs/controller.md)] (default: 0.09)
    pub lateral_integral_limit_rad: f64,
    /// Real pole -a the final's vertical state feedback ([`VerticalGains`]) places for the
    /// height above the glide path (1/s); 0 keeps the approach's law in the final. [EST,
    /// measured (20 seeds a wind): the height where the aircraft passes the cradle, p10/p50/p90,
    /// front 0.22/0.56/0.97 m with the approach's law, 0.03/0.15/0.38 m with 2.5; side
    /// -0.34/-0.01/0.44 and -0.25/-0.07/0.19 m] (default: 2.5)
    pub vertical_height_pole_1_s: f64,
    /// Pole -c of the vertical feedback's integral on the height error (1/s). [EST, measured:
    /// 0.3 left the front wind's passing height at 0.28 m median, 1.0 at 0.15 m]
    /// (default: 1.0)
    pub vertical_integral_pole_1_s: f64,
    /// Lateral distance from the axis within which the lateral state feedback takes over from
    /// the course law (m); beyond it, and with a course more than `capture_course_rad` off the
    /// approach, the course law (eq. 28 on the carrot) flies the turn onto the axis. [EST: the
    /// state feedback's roll at 4 m is about the final's roll bound] (default: 4)
    pub capture_lateral_m: f64,
    /// Largest course error to the approach course at the capture (rad). [EST: 20 degrees]
    /// (default: 0.35)
    pub capture_course_rad: f64,
    /// Course gain K_phi of eq. 21 (1/s). [PAPER Table II] (default: 1)
    pub k_phi_1_s: f64,
    /// Minimum turn radius R_min of eq. 25 (m). [PAPER Table II] (default: 20)
    pub min_turn_radius_m: f64,
}

impl Default for LandingParams {
    fn default() -> Self {
        Self {
            rails_course_rad: 0.0,
            touchdown_xyz_m: [4.3, 0.0, 1.25],
            outbound_distance_m: 85.0,
            outbound_offset_m: 40.0,
            approach_altitude_m: 6.0,
            glide_slope_rad: 0.07,
            lookahead_m: 30.0,
            min_lookahead_s: 0.8,
            final_distance_m: 50.0,
            go_around_lateral_m: 6.0,
            go_around_height_m: 2.0,
            approach_airspeed_m_s: 11.0,
            final_airspeed_m_s: 9.5,
            approach_alpha_rad: 0.062,
            altitude_gain_1_s: 0.4,
            flight_path_integral_1_s: 1.0,
            flight_path_integral_limit_rad: 0.4,
            max_flight_path_rad: 0.21,
            final_roll_limit_rad: 0.26,
            flare_time_constant_s: 0.5,
            touchdown_sink_m_s: 0.3,
            flare_roll_limit_rad: 0.1,
            contact_height_m: 0.03,
            rollout_pitch_rad: 0.1,
            lateral_frequency_rad_s: 1.0,
            lateral_damping: 0.8,
            lateral_integral_pole_1_s: 0.8,
            vertical_height_pole_1_s: 2.5,
            vertical_integral_pole_1_s: 1.0,
            lateral_integral_limit_rad: 0.09,
            capture_lateral_m: 4.0,
            capture_course_rad: 0.35,
            k_phi_1_s: 1.0,
            min_turn_radius_m: 20.0,
        }
    }
}

impl LandingParams {
    /// The defaults with the geometry of the station in `sim`: the rails' course, the cradle's
    /// holding point at the slide's waiting position, the deck's height.
    pub fn for_station(sim: &crate::sim::SimParams) -> Self {
        let l = &sim.launcher;
        let g = sim.takeoff_course_rad;
        let along = sim.ground_station.landing.wait_position_m + l.cradle_offset_m[0];
        Self {
            rails_course_rad: g,
            touchdown_xyz_m: [
                along * g.cos(),
                along * g.sin(),
                l.rail_height_m + l.cradle_offset_m[1],
            ],
            rollout_pitch_rad: l.cradle_pitch_rad,
            ..Self::default()
        }
    }

    /// Checks every field; errors name `landing.<field>`.
    pub fn validate(&self) -> Result<(), ParamError> {
        let f = |n: &str| format!("landing.{n}");
        let pi = std::f64::consts::PI;
        check_range(
            &f("rails_course_rad"),
            self.rails_course_rad,
            -pi,
            pi,
            "rad",
        )?;
        for (i, c) in self.touchdown_xyz_m.iter().enumerate() {
            check_range(
                &format!("landing.touchdown_xyz_m[{i}]"),
                *c,
                -100.0,
                100.0,
                "m",
            )?;
        }
        check_range(
            &f("outbound_distance_m"),
            self.outbound_distance_m,
            2.0 * self.min_turn_radius_m,
            150.0,
            "m (beyond a turn's diameter, within the 150 m line)",
        )?;
        check_range(
            &f("outbound_offset_m"),
            self.outbound_offset_m,
            0.0,
            150.0,
            "m",
        )?;
        check_range(
            &f("approach_altitude_m"),
            self.approach_altitude_m,
            self.touchdown_xyz_m[2] + 1.0,
            150.0,
            "m (above the deck by 1 m at least)",
        )?;
        check_range(
            &f("glide_slope_rad"),
            self.glide_slope_rad,
            0.01,
            0.35,
            "rad",
        )?;
        check_positive(&f("lookahead_m"), self.lookahead_m, 500.0, "m")?;
        check_range(&f("min_lookahead_s"), self.min_lookahead_s, 0.1, 20.0, "s")?;
        check_range(
            &f("final_distance_m"),
            self.final_distance_m,
            1.0,
            self.outbound_distance_m,
            "m (within outbound_distance_m)",
        )?;
        check_positive(
            &f("go_around_lateral_m"),
            self.go_around_lateral_m,
            100.0,
            "m",
        )?;
        check_positive(
            &f("go_around_height_m"),
            self.go_around_height_m,
            100.0,
            "m",
        )?;
        check_positive(
            &f("approach_airspeed_m_s"),
            self.approach_airspeed_m_s,
            40.0,
            "m/s",
        )?;
        check_positive(
            &f("final_airspeed_m_s"),
            self.final_airspeed_m_s,
            40.0,
            "m/s",
        )?;
        check_range(
            &f("approach_alpha_rad"),
            self.approach_alpha_rad,
            -0.2,
            0.3,
            "rad",
        )?;
        check_positive(&f("altitude_gain_1_s"), self.altitude_gain_1_s, 10.0, "1/s")?;
        check_range(
            &f("flight_path_integral_1_s"),
            self.flight_path_integral_1_s,
            0.0,
            10.0,
            "1/s",
        )?;
        check_range(
            &f("flight_path_integral_limit_rad"),
            self.flight_path_integral_limit_rad,
            0.0,
            0.8,
            "rad",
        )?;
        check_positive(
            &f("max_flight_path_rad"),
            self.max_flight_path_rad,
            0.8,
            "rad",
        )?;
        check_positive(
            &f("final_roll_limit_rad"),
            self.final_roll_limit_rad,
            1.0,
            "rad",
        )?;
        check_positive(
            &f("flare_time_constant_s"),
            self.flare_time_constant_s,
            10.0,
            "s",
        )?;
        check_positive(
            &f("touchdown_sink_m_s"),
            self.touchdown_sink_m_s,
            5.0,
            "m/s",
        )?;
        check_positive(
            &f("flare_roll_limit_rad"),
            self.flare_roll_limit_rad,
            1.0,
            "rad",
        )?;
        check_range(&f("contact_height_m"), self.contact_height_m, 0.0, 1.0, "m")?;
        check_range(
            &f("rollout_pitch_rad"),
            self.rollout_pitch_rad,
            -0.3,
            0.4,
            "rad",
        )?;
        check_positive(
            &f("lateral_frequency_rad_s"),
            self.lateral_frequency_rad_s,
            10.0,
            "rad/s",
        )?;
        check_range(&f("lateral_damping"), self.lateral_damping, 0.1, 3.0, "-")?;
        check_range(
            &f("lateral_integral_pole_1_s"),
            self.lateral_integral_pole_1_s,
            0.0,
            10.0,
            "1/s",
        )?;
        check_range(
            &f("lateral_integral_limit_rad"),
            self.lateral_integral_limit_rad,
            0.0,
            0.5,
            "rad",
        )?;
        check_range(
            &f("vertical_height_pole_1_s"),
            self.vertical_height_pole_1_s,
            0.0,
            20.0,
            "1/s",
        )?;
        check_range(
            &f("vertical_integral_pole_1_s"),
            self.vertical_integral_pole_1_s,
            0.0,
            10.0,
            "1/s",
        )?;
        check_range(
            &f("capture_lateral_m"),
            self.capture_lateral_m,
            0.0,
            self.go_around_lateral_m,
            "m (within go_around_lateral_m)",
        )?;
        check_range(
            &f("capture_course_rad"),
            self.capture_course_rad,
            0.0,
            std::f64::consts::FRAC_PI_2,
            "rad",
        )?;
        check_positive(&f("k_phi_1_s"), self.k_phi_1_s, 100.0, "1/s")?;
        check_positive(&f("min_turn_radius_m"), self.min_turn_radius_m, 1.0e3, "m")
    }
}

/// What the landing high level issues at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LandingOutput {
    pub refs: References,
    pub phase: Phase,
    /// Course reference (rad).
    pub course_ref_rad: f64,
    /// Altitude reference (m).
    pub altitude_ref_m: f64,
    /// Along-axis distance x from the touchdown point (m).
    pub along_m: f64,
    /// Lateral distance y from the rails' axis (m).
    pub across_m: f64,
}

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

/// The landing high level.
#[derive(Debug, Clone)]
pub struct LandingGuidance {
    p: LandingParams,
    lateral: LateralGains,
    /// The lateral state feedback holds the aircraft on the axis (after the capture).
    captured: bool,
    /// The lateral integral z of the offset (m s).
    lateral_integral_m_s: f64,
    /// The pitch loop's closed-loop eigenvalues (see `VerticalGains`).
    pitch_eigenvalues_1_s: [f64; 2],
    /// The vertical feedback's integral of the height error (m s); `None` before the final.
    vertical_integral_m_s: Option<f64>,
    last_pitch_ref_rad: f64,
    phase: Phase,
    /// The side of the axis the outbound leg flies on: +1 right, -1 left.
    side: f64,
    /// The flight-path integral (rad).
    path_integral_rad: f64,
}

impl LandingGuidance {
    /// The guidance on the low level `low` (its roll loop is the lateral feedback's plant).
    pub fn new(params: &LandingParams, low: &LowLevelParams) -> Result<Self, ParamError> {
        params.validate()?;
        low.validate()?;
        Ok(Self {
            p: *params,
            lateral: LateralGains::place(
                params.lateral_frequency_rad_s,
                params.lateral_damping,
                params.lateral_integral_pole_1_s,
                low.roll_eigenvalues_1_s,
            ),
            captured: false,
            lateral_integral_m_s: 0.0,
            pitch_eigenvalues_1_s: low.pitch_eigenvalues_1_s,
            vertical_integral_m_s: None,
            last_pitch_ref_rad: 0.0,
            phase: Phase::LandingOutbound,
            side: 1.0,
            path_integral_rad: 0.0,
        })
    }

    pub fn params(&self) -> &LandingParams {
        &self.p
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Starts the landing from the aircraft at `meas`: the outbound leg on its side of the axis.
    pub fn begin(&mut self, meas: &OnboardMeasurements) {
        let (_, y) = self.axis_coordinates(meas.position_xyz_m);
        self.side = if y >= 0.0 { 1.0 } else { -1.0 };
        self.phase = Phase::LandingOutbound;
        self.path_integral_rad = 0.0;
        self.captured = false;
        self.lateral_integral_m_s = 0.0;
        self.vertical_integral_m_s = None;
    }

    /// (x, y): along the axis from the touchdown point and across it (m).
    fn axis_coordinates(&self, p: [f64; 3]) -> (f64, f64) {
        let (s, c) = self.p.rails_course_rad.sin_cos();
        let [tx, ty, _] = self.p.touchdown_xyz_m;
        let (dx, dy) = (p[0] - tx, p[1] - ty);
        (dx * c + dy * s, -dx * s + dy * c)
    }

    /// The point at (x, y) of the axis frame, in (X, Y) (m).
    fn axis_point_xy(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.p.rails_course_rad.sin_cos();
        let [tx, ty, _] = self.p.touchdown_xyz_m;
        (tx + x * c - y * s, ty + x * s + y * c)
    }

    /// A turn of more than 90 degrees on the legs before the final turns toward the rails'
    /// axis: the other sense would take the aircraft away from the station, paying out line
    /// toward its 150 m (measured: the shorter turn at the order flew out to 98 m from the
    /// station). `error` is the wrapped course error, `y` the lateral distance.
    fn toward_axis(&self, error: f64, y: f64, meas: &OnboardMeasurements) -> f64 {
        let turning_legs = matches!(self.phase, Phase::LandingOutbound | Phase::LandingApproach);
        if !turning_legs || error.abs() <= std::f64::consts::FRAC_PI_2 || y == 0.0 {
            return error;
        }
        // d(v . n)/d(course) for a right turn (course increasing): (-v_Y, v_X) . n.
        let [vx, vy, _] = meas.velocity_xyz_m_s;
        let (s, c) = self.p.rails_course_rad.sin_cos();
        let lateral_rate = vy * s + vx * c;
        let right_turn_toward_axis = -y.signum() * lateral_rate > 0.0;
        match (right_turn_toward_axis, error > 0.0) {
            (true, false) => error + std::f64::consts::TAU,
            (false, true) => error - std::f64::consts::TAU,
            _ => error,
        }
    }

    /// One sample: phase switches, then the references.
    pub fn update(&mut self, meas: &OnboardMeasurements) -> LandingOutput {
        let p = self.p;
        let [px, py, pz] = meas.position_xyz_m;
        let (x, y) = self.axis_coordinates(meas.position_xyz_m);
        let z_td = p.touchdown_xyz_m[2];
        let height = pz - z_td;
        let speed = meas.ground_speed_m_s().max(1.0);
        let on_deck = height < p.contact_height_m && x.abs() < 10.0;
        self.phase = match self.phase {
            // Out far enough and down at the approach altitude; until then the course law
            // circles the turn-in point, descending (the glider loses about 1.5 m/s).
            Phase::LandingOutbound
                if x >= p.outbound_distance_m - p.min_turn_radius_m
                    && pz <= p.approach_altitude_m + p.go_around_height_m =>
            {
                Phase::LandingApproach
            }
            Phase::LandingApproach if x < p.final_distance_m => {
                let above_path = pz - (z_td + x.max(0.0) * p.glide_slope_rad.tan());
                if y.abs() > p.go_around_lateral_m || above_path > p.go_around_height_m {
                    self.side = if y >= 0.0 { 1.0 } else { -1.0 };
                    self.captured = false;
                    self.lateral_integral_m_s = 0.0;
                    Phase::LandingOutbound
                } else {
                    Phase::LandingFinal
                }
            }
            Phase::LandingFinal if on_deck => Phase::LandingRollout,
            Phase::LandingFinal
                if height
                    < meas.velocity_xyz_m_s[2].abs().max(p.touchdown_sink_m_s)
                        * p.flare_time_constant_s =>
            {
                Phase::LandingFlare
            }
            Phase::LandingFlare if on_deck => Phase::LandingRollout,
            ph => ph,
        };
        // Course: eq. 28 toward the turn-in point or the carrot on the axis.
        let (cx, cy) = if self.phase == Phase::LandingOutbound {
            self.axis_point_xy(p.outbound_distance_m, self.side * p.outbound_offset_m)
        } else {
            let shortest = (p.min_lookahead_s * speed).min(p.lookahead_m);
            let la = (x * p.lookahead_m / p.outbound_distance_m).clamp(shortest, p.lookahead_m);
            self.axis_point_xy((x - la).max(-la), 0.0)
        };
        let course_ref_rad = (cy - py).atan2(cx - px);
        let error = self.toward_axis(wrap_pi(course_ref_rad - meas.course_rad()), y, meas);
        let bound = match self.phase {
            Phase::LandingFinal => p.final_roll_limit_rad,
            Phase::LandingFlare | Phase::LandingRollout => p.flare_roll_limit_rad,
            _ => f64::INFINITY,
        }
        .min(speed * speed / (G_M_S2 * p.min_turn_radius_m)); // eq. 25
        // On the axis: the lateral state feedback (see `LateralGains`), after the capture.
        let [vx, vy, _] = meas.velocity_xyz_m_s;
        let (sn, cs) = p.rails_course_rad.sin_cos();
        // The offset to the right of the approach course (-a) is -y, its rate -(v . n).
        let (e, e_rate) = (-y, -(-vx * sn + vy * cs));
        let approach_course = wrap_pi(p.rails_course_rad + std::f64::consts::PI);
        let on_axis = !matches!(self.phase, Phase::LandingOutbound)
            && y.abs() < p.capture_lateral_m
            && wrap_pi(meas.course_rad() - approach_course).abs() < p.capture_course_rad;
        self.captured |= on_axis;
        let roll_rad = if self.captured && self.phase != Phase::LandingOutbound {
            let [rate, _, _] = meas.euler_rates_rad_s;
            let k = self.lateral.integral_rad_m_s;
            if k > 0.0 {
                // Bounded so that the integral alone asks at most its limit (anti-windup).
                let z_max = p.lateral_integral_limit_rad / k;
                self.lateral_integral_m_s =
                    (self.lateral_integral_m_s + super::CONTROL_PERIOD_S * e).clamp(-z_max, z_max);
            }
            let z = self.lateral_integral_m_s;
            self.lateral.roll_ref_rad(z, e, e_rate, meas.roll_rad, rate)
        } else {
            p.k_phi_1_s * speed / G_M_S2 * error // eq. 21
        }
        .clamp(-bound, bound);
        // Altitude: the glide path (eq. 30 extended, see the module docs).
        let tan_gs = p.glide_slope_rad.tan();
        let on_slope = z_td + x.max(0.0) * tan_gs;
        let altitude_ref_m = if self.phase == Phase::LandingOutbound {
            p.approach_altitude_m
        } else {
            on_slope.min(p.approach_altitude_m)
        };
        let airspeed = match self.phase {
            Phase::LandingOutbound => p.approach_airspeed_m_s,
            Phase::LandingApproach if x > p.final_distance_m + p.lookahead_m => {
                p.approach_airspeed_m_s
            }
            Phase::LandingApproach => p.final_airspeed_m_s,
            Phase::LandingFinal | Phase::LandingFlare => p.final_airspeed_m_s,
            _ => 0.0,
        };
        let gamma_max = p.max_flight_path_rad;
        let path_rad = match self.phase {
            Phase::LandingRollout => None,
            Phase::LandingFlare => {
                let sink = (height / p.flare_time_constant_s).max(p.touchdown_sink_m_s);
                Some((-sink / speed).clamp(-gamma_max, gamma_max))
            }
            _ => {
                let on_path =
                    on_slope < p.approach_altitude_m && self.phase != Phase::LandingOutbound;
                let slope = if on_path { -speed * tan_gs } else { 0.0 };
                let climb = slope + p.altitude_gain_1_s * (altitude_ref_m - pz);
                Some((climb / speed).clamp(-gamma_max, gamma_max))
            }
        };
        let vertical = p.vertical_height_pole_1_s > 0.0 && self.phase == Phase::LandingFinal;
        let pitch_rad = match path_rad {
            None => p.rollout_pitch_rad,
            Some(_) if vertical => {
                let k = VerticalGains::place(
                    p.vertical_height_pole_1_s,
                    p.vertical_integral_pole_1_s,
                    self.pitch_eigenvalues_1_s,
                    meas.airspeed_m_s.max(5.0),
                );
                let theta0 = p.approach_alpha_rad - p.glide_slope_rad;
                let dh = pz - on_slope;
                let rest = k.height_rad_m * dh
                    + k.pitch * (meas.pitch_rad - theta0)
                    + k.pitch_rate_s * meas.euler_rates_rad_s[1];
                let k_z = k.integral_rad_m_s;
                // Bumpless entry: the integral starts where the approach's pitch reference was.
                let z = self.vertical_integral_m_s.unwrap_or_else(|| {
                    if k_z > 0.0 {
                        -(self.last_pitch_ref_rad - theta0 + rest) / k_z
                    } else {
                        0.0
                    }
                });
                self.vertical_integral_m_s = Some(z + super::CONTROL_PERIOD_S * dh);
                theta0 - (k_z * z + rest)
            }
            Some(path) => {
                // The flight-path integral (see the field's docs), sampled at 50 Hz.
                let measured = (meas.velocity_xyz_m_s[2] / speed).clamp(-1.0, 1.0).asin();
                let lim = p.flight_path_integral_limit_rad;
                self.path_integral_rad = (self.path_integral_rad
                    + super::CONTROL_PERIOD_S * p.flight_path_integral_1_s * (path - measured))
                    .clamp(-lim, lim);
                p.approach_alpha_rad + path + self.path_integral_rad
            }
        };
        self.last_pitch_ref_rad = pitch_rad;
        LandingOutput {
            refs: References {
                roll_rad,
                pitch_rad,
                airspeed_m_s: airspeed,
            },
            phase: self.phase,
            course_ref_rad,
            altitude_ref_m,
            along_m: x,
            across_m: y,
        }
    }
}

#[cfg(test)]
mod tests;
