//! The quasi-static rungs of the ladder, `elastic` and `catenary`.
//!
//! `elastic`: a line that carries tension only (model-parameters.md 3, 7.2): the whole unwound
//! length L_u stretches uniformly between the drum and the aircraft along the geometric path
//! L_geo = (ground-station path) + |p_aircraft - p_pulley|,
//!   T = max(0, EA (L_geo - L_u) / L_u + c_unit (L_geo' - L_u') / L_u)   if L_geo > L_u, else 0,
//! so a slack line pulls with zero force. Its weight and aerodynamic drag are lumped onto the
//! aircraft: half the free line's weight, and D_eq = 1/8 rho Cd d L |v_perp| v_perp
//! (model-parameters.md 3.2, after Malz et al. 2019) with v_perp the apparent wind at the
//! aircraft perpendicular to the line.
//!
//! `catenary`: a line that is longer than the chord is not straight: under its weight and drag
//! it sags, and the sag carries tension. The quasi-static tension follows the shallow elastic
//! catenary (Irvine, "Cable Structures", 1981, ch. 2): for a line of unstretched length L_u over
//! the chord d under the load q per metre perpendicular to the chord,
//!   L_u (1 + T / EA) = L_ground + d + q^2 d^3 / (24 T^2),
//! solved for T > 0 by safeguarded Newton iterations. It is the elastic law above when the line is
//! taut (q^2 d^3 / 24 T^2 -> 0) and gives a small, smoothly falling tension as the slack grows:
//! 60 m of 1 mm line in a 13 m/s apparent wind hangs at about 3 N with 1 m of slack. The sag is
//! what makes the real link soft at low tension (the paper's Sec. II-C: "limit the tether sag");
//! without it the line snaps from exactly zero to its full EA stiffness. The `elastic` rung (or a
//! weightless line in still air) gives the tension-only elastic line exactly.

use super::{TetherEnds, TetherLoads, TetherModel, TetherParams};
use crate::error::ParamError;
use crate::frames::{G_M_S2, Vec3};

/// The elastic, tension-only line with lumped weight and drag, with or without the catenary
/// sag tension.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiStaticTether {
    p: TetherParams,
    /// The quasi-static catenary tensions (without damping) of the last two steps, newest
    /// first, the warm start of the next solve (N); 0 for a step without the sag term.
    last_roots_n: [f64; 2],
    /// The per-step constants of [`QuasiStaticTether::loads`], worked out once from `p`.
    k: LoadConstants,
}

/// The parameters' products that [`QuasiStaticTether::loads`] takes every step, each the same
/// left-to-right product of the same factors as written out there (so bitwise the same).
#[derive(Debug, Clone, PartialEq)]
struct LoadConstants {
    /// 1 / EA (1/N).
    inv_ea: f64,
    /// The line's weight per metre (N/m).
    weight_per_m_n: f64,
    /// 0.5 rho Cd d: the drag per metre over |v_perp| v_perp, before the third (kg/m^2).
    half_rho_cd_d: f64,
    /// 0.125 rho Cd d: the lumped drag over L |v_perp| v_perp (kg/m^2).
    eighth_rho_cd_d: f64,
}

impl LoadConstants {
    fn of(p: &TetherParams) -> Self {
        Self {
            inv_ea: 1.0 / p.axial_stiffness_n,
            weight_per_m_n: p.linear_density_kg_m * G_M_S2,
            half_rho_cd_d: 0.5 * p.air_density_kg_m3 * p.drag_coefficient * p.diameter_m,
            eighth_rho_cd_d: 0.125 * p.air_density_kg_m3 * p.drag_coefficient * p.diameter_m,
        }
    }
}

impl QuasiStaticTether {
    pub fn new(p: &TetherParams) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(Self {
            p: p.clone(),
            last_roots_n: [0.0; 2],
            k: LoadConstants::of(p),
        })
    }

    pub fn params(&self) -> &TetherParams {
        &self.p
    }
}

/// Shortest free length used to scale the line's stiffness (m): keeps EA / L finite.
const MIN_LENGTH_M: f64 = 0.05;

impl QuasiStaticTether {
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
        let inv_ea = self.k.inv_ea;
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

impl QuasiStaticTether {
    /// The loads of the line between the ends (see the module docs).
    #[inline]
    pub fn loads(&mut self, e: &TetherEnds) -> TetherLoads {
        let p = &self.p;
        let k = &self.k;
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
        let weight_per_m = Vec3::new(0.0, 0.0, k.weight_per_m_n);
        // The apparent wind grows from the station to the aircraft: the mean of its square
        // along the line is a third of its square at the aircraft.
        let drag_per_m = v_perp * (k.half_rho_cd_d * v_perp.norm() / 3.0);
        let load_per_m = weight_per_m + drag_per_m;
        let q_perp = (load_per_m - dir * load_per_m.dot(&dir)).norm();
        let sag_c = if p.model == TetherModel::Catenary {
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
        let drag = v_perp * (k.eighth_rho_cd_d * line_length * v_perp.norm());
        TetherLoads {
            tension_n: tension,
            tension_at_aircraft_n: tension,
            force_on_aircraft_ned_n: -dir * tension + weight + drag,
            direction_ned: dir,
            distance_m: distance,
            free_length_m: free_length,
            slack_m: (free_length - distance).max(0.0),
        }
    }
}
