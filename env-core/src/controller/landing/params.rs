//! [`LandingParams`]: the landing high level's geometry, legs, glide path and flare, each with
//! its reason, and their checks.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, check_positive, check_range};
use crate::navigation::VerticalFilterParams;

/// How far beyond the waiting cradle, along the final, [`LandingParams::for_station`] puts the
/// touchdown point (m): the slide's run-up, so that the cradle, started by the catch as the
/// aircraft comes, is moving with it where the aircraft meets the deck. [DERIVED, measured: the
/// drive's 45 m/s^2 take v^2 / 2a = 1.0 m to reach the final's 9.6 m/s; aimed at the waiting
/// point the aircraft touched down 0.6-0.7 m behind the moving cradle, 3.2-3.7 m/s faster in
/// calm air, over the latch's 3 m/s; 30 seeds a wind, paper winds landed with 0 / 1.0 / 1.5 /
/// 2.0 m: 35 / 40 / 43 / 43 of 90]
pub const AIM_BEYOND_CRADLE_M: f64 = 1.5;

/// Parameters of the landing high level. Geometry first (set from the station by
/// [`LandingParams::for_station`]), then the legs, the glide path, the flare.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LandingParams {
    /// Course of the landing axis a from the touchdown point out to the approach side (rad):
    /// the final flies a's reverse. The rails' course gamma_to for a final over the rails'
    /// end, gamma_to + pi on the take-off course
    /// ([`crate::ground_station::RailsApproach`]). [DERIVED from the default station: the
    /// take-off course 0, the final on it] (default: pi)
    pub rails_course_rad: f64,
    /// Touchdown point p_td (X, Y, Z) (m), where the glide path meets the deck: the cradle's
    /// holding point at the slide's waiting position, [`AIM_BEYOND_CRADLE_M`] further along the
    /// final, at the deck's height. [DERIVED from the default station: the slide waits at
    /// 4.5 - 4.2 = 0.3 m of travel, + 0.1 m, + 1.5 m, deck 1.25 m] (default: [1.9, 0, 1.25])
    pub touchdown_xyz_m: [f64; 3],
    /// Along-axis distance D_out of the turn-in point, the outbound orbit's centre (m). [EST,
    /// measured: the 4 degree glide path from Z_app starts 68 m out, so the orbit's inbound
    /// side meets it at once; the line reaches about |p_out| + rho + the height, within the
    /// drum's 150 m (30 seeds a wind: 85 m paid out up to 142.6 m in calm air, 75 m 135.9 m;
    /// none reached the drum's end in the paper's winds with 75 m, one with 85 m)]
    /// (default: 75)
    pub outbound_distance_m: f64,
    /// Lateral offset y0 of the turn-in point, the outbound orbit's centre, from the axis, on
    /// the side the aircraft is (m). [EST, measured (30 seeds a wind, the aim 1.5 m beyond the
    /// cradle): with y0 = rho = 30 m the orbit's inbound side is tangent to the axis, but the
    /// leg ends 20 degrees before the tangent, still banked, and the approach overshoots: in
    /// calm air 3.3 m off the axis at 60 m out and 0.10 m at the touchdown (the latch's edge);
    /// 40 m leaves the approach 10 m to capture, 0.05 m at 5 m out. Paper winds landed 46 and
    /// 43 of 90, within the seeds' noise] (default: 40)
    pub outbound_offset_m: f64,
    /// Radius rho of the outbound leg's orbit around the turn-in point (m). [EST: 1.5 R_min,
    /// eq. 25's tightest turn with margin for the ground speed's rise downwind (3.5 m/s of wind
    /// at 11 m/s asks 36 degrees of bank on a 30 m circle); the line reaches at most
    /// |p_out| + rho = 94 + 30 m, within the drum's 150 m] (default: 30)
    pub loiter_radius_m: f64,
    /// Gain k of the orbit's convergence (-). [EST: at one radius off the circle the course
    /// points 63 degrees inward from the tangent; the convergence's time constant rho / (k V)
    /// = 1.4 s at 11 m/s is slower than the course loop's 1 / K_phi = 1 s] (default: 2)
    pub loiter_gain: f64,
    /// Approach altitude Z_app above ground (m). [EST: below the eight, high enough for the
    /// turn's sag] (default: 6)
    pub approach_altitude_m: f64,
    /// Glide-path angle gamma_gs, positive descending (rad). [EST, measured (30 seeds a wind,
    /// the take-off course): without the speed brake 3.4 degrees (0.06) landed 22 of 90
    /// paper-wind cycles against 17 with 4 and 20 with 3.7; with the brake (which holds the
    /// final's speed on any of them) 3.4 / 4 / 4.6 degrees landed 31 / 35 / 28]
    /// (default: 0.07)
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
    /// Airspeed reference in the final and the flare v_final (m/s). [EST: 1.3 V_stall; with
    /// the speed brake 9.2 m/s landed 39 of the 90 paper-wind cycles against 43 (30 seeds a
    /// wind); 9 m/s, before the aim point moved, lost calm air (end strikes)] (default: 9.5)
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
    /// Thrust per metre below the glide path in the final and the flare, K_T (N/m); 0 leaves
    /// the thrust to eq. 15 alone. [EST, measured (30 seeds a wind, the final on the take-off
    /// course): without it the head wind's shear near the deck left the front-wind finals
    /// 0.1-0.5 m low, 22 of 30 struck the deck's end; with 15 N/m (2 N at 0.13 m below the
    /// path) 3 of 30; 8, 15, 30 N/m landed 25, 22, 17 of the 90 paper-wind cycles. With the
    /// speed brake the thrust, asked through the airspeed reference, retracts the brake a few
    /// centimetres below the path and the two fight: 15 / 4 / 0 N/m landed 6 / 20 / 31 of 90
    /// (3.4 degrees), so 0] (default: 0)
    pub final_thrust_gain_n_m: f64,
    /// Airspeed band Delta v_b of the speed brake (m/s): the spoiler deploys by
    /// s = sat((V - v_ref) / Delta v_b, 0, 1) above the airspeed reference, where eq. 15 gives
    /// no thrust ([`LandingParams::spoiler`]); 0 never deploys it. [EST: the speed loop's time
    /// constant m Delta v_b / dD_max is 0.8 s at 9.5 m/s with the default spoiler (dD_max =
    /// q S dCD = 0.76 N), twice the final's height pole (1 / 2.5 1/s), so that the pitch holds
    /// the path and the brake the speed without fighting; the steady overspeed is at most
    /// Delta v_b] (default: 0.5)
    pub brake_band_m_s: f64,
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
    /// The vertical navigation filter through which the guidance reads the altitude and the
    /// climb rate ([`crate::navigation`]); `None` reads the GNSS's as they come. [DERIVED:
    /// [`LandingParams::for_station`] designs it for the station's sensors
    /// ([`VerticalFilterParams::for_sensors`]): none with ideal sensors] (default: None)
    pub vertical_filter: Option<VerticalFilterParams>,
}

impl Default for LandingParams {
    fn default() -> Self {
        Self {
            rails_course_rad: std::f64::consts::PI,
            touchdown_xyz_m: [1.9, 0.0, 1.25],
            outbound_distance_m: 75.0,
            outbound_offset_m: 40.0,
            loiter_radius_m: 30.0,
            loiter_gain: 2.0,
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
            final_thrust_gain_n_m: 0.0,
            brake_band_m_s: 0.5,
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
            vertical_filter: None,
        }
    }
}

impl LandingParams {
    /// The speed brake: the spoiler's command (a fraction of its travel) for the airspeed
    /// reference `airspeed_ref_m_s` at the measured `airspeed_m_s`, s = sat((V - v_ref) /
    /// Delta v_b, 0, 1): eq. 15's speed law continued past zero thrust with the drag device.
    /// It belongs to the landing's inner loop (the cycle's, and a landing task's in guidance
    /// mode), beside eqs. 10-15; the paper's controller never deploys it.
    pub fn spoiler(&self, airspeed_ref_m_s: f64, airspeed_m_s: f64) -> f64 {
        if self.brake_band_m_s > 0.0 {
            ((airspeed_m_s - airspeed_ref_m_s) / self.brake_band_m_s).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// The defaults with the geometry of the station in `sim`: the rails' course, the cradle's
    /// holding point at the slide's waiting position, the deck's height; and the vertical
    /// navigation filter for its sensors.
    pub fn for_station(sim: &crate::sim::SimParams) -> Self {
        let l = &sim.launcher;
        let g = sim.takeoff_course_rad;
        let station = &sim.ground_station.landing;
        let rails_m = sim.ground_station.slide.rail_length_m;
        // The final flies against the rails' direction when the approach's sign is +1.
        let along = station.wait_travel_m(rails_m) + l.cradle_offset_m[0]
            - station.approach.sign() * AIM_BEYOND_CRADLE_M;
        Self {
            rails_course_rad: crate::frames::wrap_pi(
                station.approach.final_course_rad(g) + std::f64::consts::PI,
            ),
            touchdown_xyz_m: [
                along * g.cos(),
                along * g.sin(),
                l.rail_height_m + l.cradle_offset_m[1],
            ],
            rollout_pitch_rad: l.cradle_pitch_rad,
            vertical_filter: VerticalFilterParams::for_sensors(&sim.sensors),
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
            &f("loiter_radius_m"),
            self.loiter_radius_m,
            self.min_turn_radius_m,
            150.0,
            "m (at least min_turn_radius_m)",
        )?;
        check_positive(&f("loiter_gain"), self.loiter_gain, 100.0, "-")?;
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
        check_range(
            &f("final_thrust_gain_n_m"),
            self.final_thrust_gain_n_m,
            0.0,
            1000.0,
            "N/m",
        )?;
        check_range(
            &f("brake_band_m_s"),
            self.brake_band_m_s,
            0.0,
            20.0,
            "m/s (0: no brake)",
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
        check_positive(&f("min_turn_radius_m"), self.min_turn_radius_m, 1.0e3, "m")?;
        self.vertical_filter
            .map_or(Ok(()), |v| v.validate("landing.vertical_filter"))
    }
}
