//! The reference landing controller (issue 17): a high level in the paper's style that flies the
//! aircraft from the figure-of-eight back onto the slide's cradle, on the paper's low-level
//! loops (eqs. 10-16) unchanged, so that every gain of the cascade keeps its meaning.
//!
//! Geometry. The landing axis a = (cos chi_a, sin chi_a), `LandingParams::rails_course_rad`,
//! points from the touchdown point out to the approach side, and n is its right; the touchdown
//! point p_td is the cradle's holding point where the slide waits
//! (`ground_station::LandingStationParams::wait_travel_m`) plus the slide's run-up
//! ([`AIM_BEYOND_CRADLE_M`]) along the final, at the deck's height. The aircraft
//! approaches toward the station along -a, as the line trails from the slide's pulley: "a slight
//! tension on the line is kept, while the control surfaces align the aircraft with the rails"
//! (Nguyen-Van et al., ACC 2016, arXiv 1510.01088). By default the final flies the take-off
//! course (chi_a = gamma_to + pi: into the wind the rails face); over the rails' end it flies
//! gamma_to + pi (chi_a = gamma_to) ([`crate::ground_station::RailsApproach`]).
//! Along-axis distance x = (p - p_td) . a (positive on the approach side), lateral y =
//! (p - p_td) . n.
//!
//! | phase | references | leaves when |
//! |---|---|---|
//! | [`Phase::LandingOutbound`] | the orbit of radius rho around the turn-in point p_td + a D_out + n y0 sign(y) (heading for it from afar), altitude Z_app | x >= D_out - R_min, Z <= Z_app + h_ga, the course within chi_cap of the approach's |
//! | [`Phase::LandingApproach`] | course to the carrot p_td + a max(x - L_la, 0) (eq. 28 on a moving point); glide path Z_ref(x) | x < D_final |
//! | [`Phase::LandingFinal`] | as the approach, roll bound phi_final, airspeed v_final | h < h_flare(V) |
//! | [`Phase::LandingFlare`] | sink rate h / tau_flare (at least the touchdown sink), the pitch reference continuing the final's, wings nearly level | contact (h < h_contact) |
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
use crate::error::ParamError;
use crate::frames::{G_M_S2, wrap_pi};
use crate::measurements::OnboardMeasurements;
use crate::navigation::{VerticalEstimate, VerticalFilter};

mod gains;
mod params;

pub use gains::{LateralGains, VerticalGains};
pub use params::{AIM_BEYOND_CRADLE_M, LandingParams};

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

/// The landing high level's memory between samples ([`LandingGuidance::state`]): what a
/// policy that runs the guidance on an observation carries per environment, like
/// [`super::HighLevelState`] for the paper's controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LandingGuidanceState {
    pub phase: Phase,
    pub captured: bool,
    pub lateral_integral_m_s: f64,
    pub vertical_integral_m_s: Option<f64>,
    pub last_pitch_ref_rad: f64,
    /// +1 right of the axis, -1 left.
    pub side: f64,
    pub path_integral_rad: f64,
    /// The vertical navigation filter's state (`None` before its first sample, or without a
    /// filter).
    #[serde(default)]
    pub vertical_estimate: Option<VerticalEstimate>,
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
    /// Thrust gain K_m of eq. 15 (kg/m): the airspeed reference that asks a given thrust.
    k_m_kg_m: f64,
    /// The altitude and climb rate the guidance reads (`LandingParams::vertical_filter`).
    vertical_filter: Option<VerticalFilter>,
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
            k_m_kg_m: low.k_m_kg_m,
            vertical_filter: params.vertical_filter.as_ref().map(VerticalFilter::new),
        })
    }

    pub fn params(&self) -> &LandingParams {
        &self.p
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The memory between samples.
    pub fn state(&self) -> LandingGuidanceState {
        LandingGuidanceState {
            phase: self.phase,
            captured: self.captured,
            lateral_integral_m_s: self.lateral_integral_m_s,
            vertical_integral_m_s: self.vertical_integral_m_s,
            last_pitch_ref_rad: self.last_pitch_ref_rad,
            side: self.side,
            path_integral_rad: self.path_integral_rad,
            vertical_estimate: self.vertical_filter.and_then(|f| f.state()),
        }
    }

    /// Restores the memory of [`Self::state`].
    pub fn set_state(&mut self, s: LandingGuidanceState) {
        self.phase = s.phase;
        self.captured = s.captured;
        self.lateral_integral_m_s = s.lateral_integral_m_s;
        self.vertical_integral_m_s = s.vertical_integral_m_s;
        self.last_pitch_ref_rad = s.last_pitch_ref_rad;
        self.side = s.side;
        self.path_integral_rad = s.path_integral_rad;
        if let Some(f) = &mut self.vertical_filter {
            f.set_state(s.vertical_estimate);
        }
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
        if let Some(f) = &mut self.vertical_filter {
            f.set_state(None);
        }
    }

    /// The vertical navigation filter's estimate of the last sample (`None` without a filter).
    pub fn vertical_estimate(&self) -> Option<VerticalEstimate> {
        self.vertical_filter.and_then(|f| f.state())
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

    /// The outbound leg's course at (X, Y) (rad): the orbit of radius rho around the turn-in
    /// point c (Beard & McLain, "Small Unmanned Aircraft", sec. 10.3, orbit following),
    /// chi = phi + lambda (pi/2 + atan(k (d - rho) / rho)), with phi the bearing of the aircraft
    /// from c and d its distance. Far out it heads for c (atan -> pi/2: chi -> phi + pi); on the
    /// circle it flies the tangent, so that the descent to Z_app circles within rho of the
    /// point instead of overshooting it (eq. 28 toward the point itself flew out to 141 m and
    /// paid out the drum's 150 m, docs/controller.md). lambda = -side: on the circle's side
    /// nearest the axis the orbit heads inbound, toward the station.
    fn loiter_course_rad(&self, px: f64, py: f64) -> f64 {
        let p = &self.p;
        let (cx, cy) = self.axis_point_xy(p.outbound_distance_m, self.side * p.outbound_offset_m);
        let (dx, dy) = (px - cx, py - cy);
        let rho = p.loiter_radius_m;
        let d = dx.hypot(dy);
        let lambda = -self.side;
        dy.atan2(dx)
            + lambda * (std::f64::consts::FRAC_PI_2 + (p.loiter_gain * (d - rho) / rho).atan())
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

    /// One sample: phase switches, then the references. The altitude and the climb rate are
    /// the vertical navigation filter's, when there is one.
    pub fn update(&mut self, measured: &OnboardMeasurements) -> LandingOutput {
        let filtered = self.vertical_filter.as_mut().map(|f| f.filtered(measured));
        let meas = filtered.as_ref().unwrap_or(measured);
        let p = self.p;
        let [px, py, pz] = meas.position_xyz_m;
        let (x, y) = self.axis_coordinates(meas.position_xyz_m);
        let z_td = p.touchdown_xyz_m[2];
        let height = pz - z_td;
        let speed = meas.ground_speed_m_s().max(1.0);
        let on_deck = height < p.contact_height_m && x.abs() < 10.0;
        let was = self.phase;
        self.phase = match self.phase {
            // Out far enough, down at the approach altitude, and on the orbit's inbound side,
            // heading for the station: the approach then captures the axis from the orbit's
            // y0 - rho (10 m) off it.
            Phase::LandingOutbound
                if x >= p.outbound_distance_m - p.min_turn_radius_m
                    && pz <= p.approach_altitude_m + p.go_around_height_m
                    && wrap_pi(meas.course_rad() - p.rails_course_rad - std::f64::consts::PI)
                        .abs()
                        < p.capture_course_rad =>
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
        // Course: on the outbound leg the orbit around the turn-in point, in the approach the
        // carrot on the axis (eq. 28).
        let course_ref_rad = if self.phase == Phase::LandingOutbound {
            self.loiter_course_rad(px, py)
        } else {
            let shortest = (p.min_lookahead_s * speed).min(p.lookahead_m);
            let la = (x * p.lookahead_m / p.outbound_distance_m).clamp(shortest, p.lookahead_m);
            let (cx, cy) = self.axis_point_xy((x - la).max(-la), 0.0);
            (cy - py).atan2(cx - px)
        };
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
                // Bumpless entry into the flare: the integral starts where the final's pitch
                // reference was. The final flies the vertical state feedback and leaves the
                // integral at its value of the approach's end, so without this the flare's
                // first reference jumped by -10..+9 degrees in the paper's winds (-2.6 in calm
                // air: a push of the nose at the start of a flare; docs/controller.md).
                if was == Phase::LandingFinal && self.phase == Phase::LandingFlare {
                    self.path_integral_rad =
                        (self.last_pitch_ref_rad - p.approach_alpha_rad - path).clamp(-lim, lim);
                }
                self.path_integral_rad = (self.path_integral_rad
                    + super::CONTROL_PERIOD_S * p.flight_path_integral_1_s * (path - measured))
                    .clamp(-lim, lim);
                p.approach_alpha_rad + path + self.path_integral_rad
            }
        };
        self.last_pitch_ref_rad = pitch_rad;
        // Below the glide path in the final and the flare, thrust on the height error: eq.
        // 15's law gives none above its reference, and the wind's shear near the deck takes
        // airspeed off faster than the pitch loop can trade (docs/controller.md). The thrust
        // T = K_T (Z_ref - Z) is asked through eq. 15: v_ref^2 = V^2 + T / K_m.
        let below_m = on_slope - pz;
        let airspeed = if matches!(self.phase, Phase::LandingFinal | Phase::LandingFlare)
            && below_m > 0.0
            && p.final_thrust_gain_n_m > 0.0
        {
            let v = meas.airspeed_m_s.max(0.0);
            airspeed.max((v * v + p.final_thrust_gain_n_m * below_m / self.k_m_kg_m).sqrt())
        } else {
            airspeed
        };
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
