//! The tether from the drum, through the ground station, to the aircraft.
//!
//! The default model is an elastic line that carries tension only (model-parameters.md 3, 7.2):
//! the whole unwound length L_u stretches uniformly between the drum and the aircraft along the
//! geometric path L_geo = (ground-station path) + |p_aircraft - p_pulley|,
//!   T = max(0, EA (L_geo - L_u) / L_u + c_unit (L_geo' - L_u') / L_u)   if L_geo > L_u, else 0,
//! so a slack line pulls with zero force. Its weight and aerodynamic drag are lumped onto the
//! aircraft: half the free line's weight, and D_eq = 1/8 rho Cd d L |v_perp| v_perp
//! (model-parameters.md 3.2, after Malz et al. 2019) with v_perp the apparent wind at the
//! aircraft perpendicular to the line.
//!
//! A line that is longer than the chord is not straight: under its weight and drag it sags, and
//! the sag carries tension. With `sag` on (the default) the quasi-static tension follows the
//! shallow elastic catenary (Irvine, "Cable Structures", 1981, ch. 2): for a line of unstretched
//! length L_u over the chord d under the load q per metre perpendicular to the chord,
//!   L_u (1 + T / EA) = L_ground + d + q^2 d^3 / (24 T^2),
//! solved for T > 0 by safeguarded Newton iterations. It is the elastic law above when the line is
//! taut (q^2 d^3 / 24 T^2 -> 0) and gives a small, smoothly falling tension as the slack grows:
//! 60 m of 1 mm line in a 13 m/s apparent wind hangs at about 3 N with 1 m of slack. The sag is
//! what makes the real link soft at low tension (the paper's Sec. II-C: "limit the tether sag");
//! without it the line snaps from exactly zero to its full EA stiffness. Switching it off (or a
//! weightless line in still air) gives the tension-only elastic line exactly.
//!
//! [`TetherModel`] is the interface a lumped-mass tether will implement later: it receives the
//! two ends and the lengths and returns the loads at both ends.

use crate::error::{ParamError, check_positive, check_range};
use crate::frames::{G_M_S2, Vec3};
use serde::{Deserialize, Serialize};

/// Parameters of the tether.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TetherParams {
    /// Diameter (m). [EST 3.2] (default: 0.001)
    pub diameter_m: f64,
    /// Axial stiffness EA (N). [SRC KiteUtils, scaled to 1 mm] (default: 40000)
    pub axial_stiffness_n: f64,
    /// Unit damping c_unit (N s): the damping of a line of length L is c_unit / L. [SRC
    /// KiteUtils, scaled] (default: 30)
    pub unit_damping_n_s: f64,
    /// Linear density (kg/m). [SRC KiteUtils/EKF-AWE, 970 kg/m^3 fibre] (default: 0.00076)
    pub linear_density_kg_m: f64,
    /// Cross-flow drag coefficient. [SRC 3.1] (default: 1.0)
    pub drag_coefficient: f64,
    /// Total length on the drum (m); paying out all of it is the tether-limit event.
    /// [PAPER Table I] (default: 150)
    pub max_length_m: f64,
    /// Air density (kg/m^3). (default: 1.2)
    pub air_density_kg_m3: f64,
    /// Sag: the quasi-static elastic catenary (see the module docs); off gives the tension-only
    /// straight line. (default: true)
    pub sag: bool,
}

impl Default for TetherParams {
    fn default() -> Self {
        Self {
            diameter_m: 0.001,
            axial_stiffness_n: 40_000.0,
            unit_damping_n_s: 30.0,
            linear_density_kg_m: 0.000_76,
            drag_coefficient: 1.0,
            max_length_m: 150.0,
            air_density_kg_m3: 1.2,
            sag: true,
        }
    }
}

impl TetherParams {
    /// The paper's heavier 2 mm alternative (model-parameters.md 7.2): EA 155 kN, 118 N s,
    /// 3.05 g/m.
    pub fn two_mm() -> Self {
        Self {
            diameter_m: 0.002,
            axial_stiffness_n: 155_000.0,
            unit_damping_n_s: 118.0,
            linear_density_kg_m: 0.003_05,
            ..Self::default()
        }
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("tether.diameter_m", self.diameter_m, 1e-4, 0.02, "m")?;
        check_range(
            "tether.axial_stiffness_n",
            self.axial_stiffness_n,
            100.0,
            1e7,
            "N",
        )?;
        check_range(
            "tether.unit_damping_n_s",
            self.unit_damping_n_s,
            0.0,
            1e4,
            "N s",
        )?;
        check_range(
            "tether.linear_density_kg_m",
            self.linear_density_kg_m,
            0.0,
            0.1,
            "kg/m",
        )?;
        check_range(
            "tether.drag_coefficient",
            self.drag_coefficient,
            0.0,
            3.0,
            "",
        )?;
        check_range("tether.max_length_m", self.max_length_m, 5.0, 2000.0, "m")?;
        check_positive(
            "tether.air_density_kg_m3",
            self.air_density_kg_m3,
            1.5,
            "kg/m^3",
        )?;
        Ok(())
    }
}

/// The two ends of the free line and the lengths, at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TetherEnds {
    /// Slide pulley, where the line leaves the ground station (NED, m).
    pub pulley_ned_m: Vec3,
    pub pulley_velocity_ned_m_s: Vec3,
    /// Attachment point on the aircraft (NED, m).
    pub attach_ned_m: Vec3,
    pub attach_velocity_ned_m_s: Vec3,
    /// Length of the line's path inside the ground station, drum to slide pulley (m), and its rate.
    pub ground_path_m: f64,
    pub ground_path_rate_m_s: f64,
    /// Unwound (unstretched) length L_u, drum to aircraft (m), and its rate.
    pub unwound_m: f64,
    pub unwound_rate_m_s: f64,
    /// Wind at the aircraft (NED, m/s), for the line's drag.
    pub wind_ned_m_s: Vec3,
}

/// Loads of the line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TetherLoads {
    /// Tension at the ground station (N): what the tensioner and the drum feel.
    pub tension_n: f64,
    /// Force on the aircraft (NED, N): the line's pull plus its lumped weight and drag.
    pub force_on_aircraft_ned_n: Vec3,
    /// Unit vector from the pulley toward the aircraft.
    pub direction_ned: Vec3,
    /// Straight distance pulley to aircraft (m).
    pub distance_m: f64,
    /// Free (unstretched) length beyond the pulley (m).
    pub free_length_m: f64,
    /// Slack: free length minus distance, where positive (m).
    pub slack_m: f64,
}

/// A tether model: loads from the ends and lengths. Implementations may keep internal state.
pub trait TetherModel {
    fn loads(&mut self, ends: &TetherEnds) -> TetherLoads;
}

/// The elastic, tension-only line with lumped weight and drag.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticTether {
    p: TetherParams,
    /// The quasi-static catenary tensions (without damping) of the last two steps, newest
    /// first, the warm start of the next solve (N); 0 for a step without the sag term.
    last_roots_n: [f64; 2],
}

impl ElasticTether {
    pub fn new(p: &TetherParams) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(Self {
            p: p.clone(),
            last_roots_n: [0.0; 2],
        })
    }

    pub fn params(&self) -> &TetherParams {
        &self.p
    }
}

/// Shortest free length used to scale the line's stiffness (m): keeps EA / L finite.
const MIN_LENGTH_M: f64 = 0.05;

impl ElasticTether {
    /// Tension of the shallow elastic catenary: the root T > 0 of
    /// g(T) = L_u (1 + T / EA) - L_geo - c / T^2 with c = q^2 d^3 / 24 (see the module docs).
    /// g is increasing and concave, so Newton converges from either side: from the left
    /// monotonically, from the right its first step lands left of the root (the tangent lies
    /// above a concave function); a step is never allowed to go below a tenth of the iterate.
    /// Newton's error obeys e' = g'' / (2 g') e^2 with |g'' / 2 g'| <= 1.5 / T here, so once a
    /// step is below 1e-6 of T the root is known to 1.5e-12 of T: the stopping rule. Started
    /// from the linear extrapolation of the last two roots (the tension is smooth at 1 ms), it
    /// takes one or two iterations (1.8 on average over the tasks' episodes).
    fn catenary_tension_n(&self, unwound_m: f64, geo_m: f64, sag_c: f64) -> f64 {
        let inv_ea = 1.0 / self.p.axial_stiffness_n;
        let slack = unwound_m - geo_m;
        let [last, before] = self.last_roots_n;
        let mut t = if last > 0.0 && before > 0.0 {
            (2.0 * last - before).max(0.5 * last)
        } else if last > 0.0 {
            last
        } else if slack > 0.0 {
            // The inextensible sag tension: the root when EA is infinite.
            (sag_c / slack).sqrt()
        } else {
            -slack / (unwound_m * inv_ea) + 1e-6
        };
        for _ in 0..50 {
            let inv_t = 1.0 / t;
            let sag_inv_t2 = sag_c * inv_t * inv_t;
            let g = unwound_m * (1.0 + t * inv_ea) - geo_m - sag_inv_t2;
            let slope = unwound_m * inv_ea + 2.0 * sag_inv_t2 * inv_t;
            let next = (t - g / slope).max(0.1 * t);
            let converged = (next - t).abs() <= 1e-6 * t;
            t = next;
            if converged {
                break;
            }
        }
        t
    }
}

impl TetherModel for ElasticTether {
    #[inline]
    fn loads(&mut self, e: &TetherEnds) -> TetherLoads {
        let p = &self.p;
        let rel = e.attach_ned_m - e.pulley_ned_m;
        let distance = rel.norm();
        let dir = if distance > 1e-9 {
            rel / distance
        } else {
            Vec3::zeros()
        };
        let free_length = e.unwound_m - e.ground_path_m;
        let geo = e.ground_path_m + distance;
        let geo_rate = e.ground_path_rate_m_s
            + (e.attach_velocity_ned_m_s - e.pulley_velocity_ned_m_s).dot(&dir);
        let unwound = e.unwound_m.max(MIN_LENGTH_M);
        let line_length = free_length.max(0.0);
        // Apparent wind at the aircraft, without its component along the line.
        let v_app = e.wind_ned_m_s - e.attach_velocity_ned_m_s;
        let v_perp = v_app - dir * v_app.dot(&dir);
        let weight_per_m = Vec3::new(0.0, 0.0, p.linear_density_kg_m * G_M_S2);
        // The apparent wind grows from the station to the aircraft: the mean of its square
        // along the line is a third of its square at the aircraft.
        let drag_per_m = v_perp
            * (0.5 * p.air_density_kg_m3 * p.drag_coefficient * p.diameter_m * v_perp.norm() / 3.0);
        let load_per_m = weight_per_m + drag_per_m;
        let q_perp = (load_per_m - dir * load_per_m.dot(&dir)).norm();
        let sag_c = if p.sag {
            q_perp * q_perp * distance.powi(3) / 24.0
        } else {
            0.0
        };
        let stretch = geo - e.unwound_m;
        let elastic_rate = p.unit_damping_n_s * (geo_rate - e.unwound_rate_m_s) / unwound;
        let tension = if sag_c > 0.0 {
            let t = self.catenary_tension_n(unwound, geo, sag_c);
            self.last_roots_n = [t, self.last_roots_n[0]];
            // Damping acts on the elastic share of the line's compliance only.
            let elastic_share = (unwound / p.axial_stiffness_n)
                / (unwound / p.axial_stiffness_n + 2.0 * sag_c / (t * t * t));
            (t + elastic_share * elastic_rate).max(0.0)
        } else {
            self.last_roots_n = [0.0; 2];
            if stretch > 0.0 {
                (p.axial_stiffness_n * stretch / unwound + elastic_rate).max(0.0)
            } else {
                0.0
            }
        };
        let weight = weight_per_m * (0.5 * line_length);
        let drag = v_perp
            * (0.125
                * p.air_density_kg_m3
                * p.drag_coefficient
                * p.diameter_m
                * line_length
                * v_perp.norm());
        TetherLoads {
            tension_n: tension,
            force_on_aircraft_ned_n: -dir * tension + weight + drag,
            direction_ned: dir,
            distance_m: distance,
            free_length_m: free_length,
            slack_m: (free_length - distance).max(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ends(distance: f64, unwound: f64) -> TetherEnds {
        TetherEnds {
            pulley_ned_m: Vec3::zeros(),
            pulley_velocity_ned_m_s: Vec3::zeros(),
            attach_ned_m: Vec3::new(distance, 0.0, 0.0),
            attach_velocity_ned_m_s: Vec3::zeros(),
            ground_path_m: 2.0,
            ground_path_rate_m_s: 0.0,
            unwound_m: unwound,
            unwound_rate_m_s: 0.0,
            wind_ned_m_s: Vec3::zeros(),
        }
    }

    #[test]
    fn slack_tether_gives_zero_force() {
        let mut t = ElasticTether::new(&TetherParams {
            linear_density_kg_m: 0.0,
            ..Default::default()
        })
        .unwrap();
        let l = t.loads(&ends(10.0, 13.0));
        assert_eq!(l.tension_n, 0.0);
        assert_eq!(l.force_on_aircraft_ned_n, Vec3::zeros());
        assert!((l.slack_m - 1.0).abs() < 1e-12 && (l.free_length_m - 11.0).abs() < 1e-12);
    }

    #[test]
    fn taut_tether_pulls_toward_the_pulley_with_ea_strain() {
        let mut t = ElasticTether::new(&TetherParams {
            linear_density_kg_m: 0.0,
            ..Default::default()
        })
        .unwrap();
        let unwound = 12.0;
        let l = t.loads(&ends(10.0 + 0.003, unwound));
        let expected = 40_000.0 * 0.003 / unwound;
        assert!((l.tension_n - expected).abs() < 1e-9, "{}", l.tension_n);
        assert!(
            l.force_on_aircraft_ned_n.x < 0.0
                && (l.force_on_aircraft_ned_n.x + expected).abs() < 1e-9
        );
        assert_eq!(l.slack_m, 0.0);
    }

    #[test]
    fn line_weight_and_drag_are_lumped_on_the_aircraft() {
        let p = TetherParams::default();
        let mut t = ElasticTether::new(&p).unwrap();
        let mut e = ends(100.0, 110.0);
        // (the 8 m of slack here carry a small sag tension along the line, which is vertical:
        // the horizontal force is the lumped drag alone, the vertical one adds that tension)
        e.attach_ned_m = Vec3::new(0.0, 0.0, -100.0); // aircraft straight above the pulley
        e.attach_velocity_ned_m_s = Vec3::new(13.0, 0.0, 0.0);
        let l = t.loads(&e);
        let free = 108.0;
        let down = 0.5 * p.linear_density_kg_m * free * G_M_S2 + l.tension_n;
        assert!(
            (l.force_on_aircraft_ned_n.z - down).abs() < 1e-9,
            "half the weight and the sag tension, down: {} (T = {})",
            l.force_on_aircraft_ned_n,
            l.tension_n
        );
        let drag = 0.125 * 1.2 * 1.0 * 0.001 * free * 13.0 * 13.0;
        assert!(
            (l.force_on_aircraft_ned_n.x + drag).abs() < 1e-9,
            "drag opposes the motion: {}",
            l.force_on_aircraft_ned_n.x
        );
    }

    #[test]
    fn a_weightless_line_in_still_air_is_slack_with_zero_force_even_with_sag_on() {
        let mut t = ElasticTether::new(&TetherParams {
            linear_density_kg_m: 0.0,
            ..Default::default()
        })
        .unwrap();
        assert_eq!(t.loads(&ends(10.0, 13.0)).tension_n, 0.0);
    }

    #[test]
    fn sag_tension_falls_smoothly_with_slack_and_meets_the_elastic_law_when_taut() {
        let p = TetherParams::default();
        let mut sagging = ElasticTether::new(&p).unwrap();
        let mut straight = ElasticTether::new(&TetherParams {
            sag: false,
            ..p.clone()
        })
        .unwrap();
        let d = 60.0;
        let mut last = f64::INFINITY;
        for slack_mm in [-300.0, -30.0, -10.0, -3.0, 0.0, 10.0, 100.0, 1000.0, 5000.0] {
            let mut e = ends(d, d + 2.0 + slack_mm * 1e-3);
            e.attach_ned_m = Vec3::new(d * 0.6, 0.0, -d * 0.8);
            e.attach_velocity_ned_m_s = Vec3::new(0.0, 13.0, 0.0);
            let t = sagging.loads(&e).tension_n;
            assert!(
                t > 0.0 && t < last,
                "tension must fall with slack: {t} after {last} at {slack_mm} mm"
            );
            last = t;
            let t_el = straight.loads(&e).tension_n;
            if slack_mm <= -300.0 {
                // At 190 N the sag takes 0.3 mm of the 300 mm: the elastic law within 1 %.
                assert!(
                    (t - t_el).abs() / t_el < 0.01,
                    "taut: catenary {t} vs elastic {t_el}"
                );
            } else {
                // The sag lengthens the arc beyond the chord: more stretch, more tension.
                assert!(t > t_el, "{t} vs {t_el}");
            }
            if slack_mm == 1000.0 {
                // Inextensible shallow catenary: T = sqrt(q^2 d^3 / (24 s)), q from weight and drag.
                assert!(
                    (1.0..6.0).contains(&t),
                    "1 m of slack on 60 m in a 13 m/s wind: {t} N"
                );
            }
        }
    }

    #[test]
    fn damping_never_makes_the_line_push() {
        let mut t = ElasticTether::new(&TetherParams::default()).unwrap();
        let mut e = ends(10.0001, 12.0);
        e.unwound_rate_m_s = 50.0; // paying out fast while barely taut
        assert_eq!(t.loads(&e).tension_n, 0.0);
    }

    #[test]
    fn bad_params_are_named() {
        let e = ElasticTether::new(&TetherParams {
            diameter_m: -1.0,
            ..Default::default()
        })
        .unwrap_err();
        assert_eq!(e.field, "tether.diameter_m");
    }
}
