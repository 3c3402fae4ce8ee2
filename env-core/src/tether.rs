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
//! [`TetherModel`] is the interface a lumped-mass tether with sag will implement later: it
//! receives the two ends and the lengths and returns the loads at both ends.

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
}

impl ElasticTether {
    pub fn new(p: &TetherParams) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(Self { p: p.clone() })
    }

    pub fn params(&self) -> &TetherParams {
        &self.p
    }
}

/// Shortest free length used to scale the line's stiffness (m): keeps EA / L finite.
const MIN_LENGTH_M: f64 = 0.05;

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
        let stretch = geo - e.unwound_m;
        let unwound = e.unwound_m.max(MIN_LENGTH_M);
        let tension = if stretch > 0.0 {
            (p.axial_stiffness_n * stretch / unwound
                + p.unit_damping_n_s * (geo_rate - e.unwound_rate_m_s) / unwound)
                .max(0.0)
        } else {
            0.0
        };
        let line_length = free_length.max(0.0);
        let weight = Vec3::new(0.0, 0.0, 0.5 * p.linear_density_kg_m * line_length * G_M_S2);
        // Apparent wind at the aircraft, without its component along the line.
        let v_app = e.wind_ned_m_s - e.attach_velocity_ned_m_s;
        let v_perp = v_app - dir * v_app.dot(&dir);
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
        e.attach_ned_m = Vec3::new(0.0, 0.0, -100.0); // aircraft straight above the pulley
        e.attach_velocity_ned_m_s = Vec3::new(13.0, 0.0, 0.0);
        let l = t.loads(&e);
        let free = 108.0;
        assert!(
            (l.force_on_aircraft_ned_n.z - 0.5 * p.linear_density_kg_m * free * G_M_S2).abs()
                < 1e-9,
            "half the weight, down"
        );
        let drag = 0.125 * 1.2 * 1.0 * 0.001 * free * 13.0 * 13.0;
        assert!(
            (l.force_on_aircraft_ned_n.x + drag).abs() < 1e-9,
            "drag opposes the motion: {}",
            l.force_on_aircraft_ned_n.x
        );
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
