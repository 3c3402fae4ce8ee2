//! The `lumped` rung: a dynamic lumped-mass line (docs/model.md, "Tether", has the derivation,
//! the validation and the cost).
//!
//! Geometry. Points P_0 = the aircraft's attachment, P_1 .. P_n the free nodes, P_(n+1) = the
//! slide pulley; segment j joins P_j and P_(j+1), e_j its unit vector toward the pulley, l_j its
//! chord. Every segment but the last has the rest length l_s = max_length_m / lumped_segments;
//! the last, the ground segment, runs from P_n over the pulley and through the ground station to
//! the drum: its elastic rest length is R_g = L_u - n l_s and its geometric length
//! L_ground + l_n, so that with no free node it is exactly the `elastic` rung's line, and its
//! in-air rest length is a_g = L_free - n l_s.
//!
//! Reeling. The winch changes L_u, hence a_g, continuously. When a_g exceeds (1 + 1/4) l_s a
//! node is split off the ground segment at l_s (1 + eps) from P_n along its chord, eps the
//! segment's strain: both halves keep that strain, so the tension, the strain energy and the
//! potential energy are unchanged and the kinetic energy does not grow (the new node's velocity
//! is interpolated between P_n's and that of the line leaving the pulley). When the winch would
//! pull a_g below 0 within the step, the node P_n, now on the pulley, is merged into it: the
//! path and the tension change by O(a_g) = 0. Between these events the mass a_g rho / 2 that P_n
//! carries grows or shrinks with a_g; line paid out arrives with the velocity of the line
//! leaving the pulley (momentum-conserving accretion).
//!
//! Loads. Segment j pulls P_j toward P_(j+1) with the tension-only spring-damper
//!   T_j = max(0, (EA / R_j) (G_j - R_j) + (c_unit / R_j) (G_j' - R_j'))
//! (KiteModels' per-segment k = EA / l, c = c_unit / l, model-parameters.md 3.3). Each node
//! carries half of its two segments' mass rho r and load: weight, and the drag
//!   D_j = 1/2 rho_air d r_j (C_n |v_n| v_n + pi C_t |v_t| v_t e_j)
//! of the air velocity relative to the segment's midpoint, split into its normal part v_n and
//! its tangential part v_t (MoorDyn's convention), with the wind at the segment's midpoint
//! height sampled every [`WIND_REFRESH_S`]. The two ends carry the other halves of the end
//! segments, like nodes: the aircraft receives T_0 e_0 plus half of segment 0's weight and drag
//! (its few grams of line inertia are not added to the aircraft's), and the pulley holds
//! -T_n e_n plus half of the ground segment's: the station feels the magnitude of that force,
//! which keeps it continuous as nodes come and go.
//!
//! Integration (one call per physics step, dt = 1 ms). The axial mode is stiff: with
//! EA = 40 kN and 0.76 g/m the wave speed is sqrt(EA / rho) = 7.3 km/s, the highest axial
//! frequency of a chain of l_s segments 2 c / l_s (1.5e3 rad/s at 9.4 m, omega dt = 1.5) and that
//! of the ground segment grows without bound as a_g -> 0. Explicit steps would need ~10 to 1000
//! substeps. The tensions are therefore linearly implicit: T_j is evaluated at the end of the
//! step, T_j = k_j (s_j + dt (w_j + z_j)) + c_j (w_j + z_j), where w_j is the stretch rate from
//! the free nodes' new velocities and z_j the known one from the ends (their velocities at the
//! start of the step, which keeps a line that translates as a whole unstretched) and the
//! station's reeling; with v_i' = v_i* + dt B_i (T_i e_i - T_(i-1) e_(i-1)) this is one
//! tridiagonal system in the n + 1 tensions, symmetric and diagonally dominant (Thomas
//! algorithm, O(n), no pivoting). A segment between the two ends, with no free node, is the
//! `elastic` rung's explicit spring-damper exactly. The tension-only condition makes the system
//! a linear complementarity problem, solved by an active set (`solve`). The transverse mode of a
//! node between two taut segments, omega^2 = (T_(j-1) / l_(j-1) + T_j / l_j) / m_j, is benign
//! for long segments but not next to a short ground segment, so each node's own transverse
//! stiffness (T / l) (I - e e^T), with the tensions of the last step, is implicit too, its
//! neighbours' explicit: B_i = (m_i I + dt^2 K_i)^-1, a rank-two update of the identity inverted
//! in closed form (Woodbury). That split is unconditionally stable for the linearised string
//! (its zig-zag mode has |lambda|^2 = 1 / (1 + dt^2 K / m)) and leaves the smooth modes, where
//! neighbours move together, nearly undamped. Then positions follow with the new velocities
//! (symplectic Euler), and nodes at the ground are held there (below).
//!
//! Ground contact. A node that would end the step below the ground (altitude 0) lands on it: its
//! downward velocity is removed (an inelastic contact, so nothing sinks or bounces) and the
//! normal impulse bounds a Coulomb friction impulse on its horizontal velocity, mu J.

mod solver;

use super::{TetherEnds, TetherLoads, TetherParams};
use crate::error::ParamError;
use crate::frames::{G_M_S2, Vec3};

/// A node is split off once the ground segment's in-air rest length exceeds (1 + this) segment
/// lengths, which leaves it this fraction of one: the margin between insertion and removal.
const INSERT_MARGIN: f64 = 0.25;
/// Period at which the wind at the segments' heights is sampled (s): a node climbing at 10 m/s
/// moves 0.1 m in it, and the turbulence is held over the same 10 ms.
pub const WIND_REFRESH_S: f64 = 0.01;
/// Chord below which a segment keeps its last direction (m).
const MIN_CHORD_M: f64 = 1e-9;
/// Shortest elastic length of the ground segment (m), as in the quasi-static rungs.
const MIN_LENGTH_M: f64 = 0.05;

/// A free node of the line, with the scratch of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TetherNode {
    pub position_ned_m: Vec3,
    pub velocity_ned_m_s: Vec3,
    /// Velocity after the step without the tensions (m/s).
    v_pred: Vec3,
    /// B = (m I + dt^2 K)^-1 = inv_c (I + U M U^T), U = [e_(i-1), e_i]: inv_c and M.
    inv_c: f64,
    m11: f64,
    m12: f64,
    m22: f64,
    /// e_a . B e_b with a, b in {the segment toward the aircraft (1), toward the pulley (2)}.
    b11: f64,
    b12: f64,
    b22: f64,
}

impl TetherNode {
    /// B u from g = (e_1 . u, e_2 . u).
    #[inline]
    fn apply_b(&self, u: Vec3, e1: &Vec3, e2: &Vec3, g1: f64, g2: f64) -> Vec3 {
        (u + e1 * (self.m11 * g1 + self.m12 * g2) + e2 * (self.m12 * g1 + self.m22 * g2))
            * self.inv_c
    }
}

/// A segment: its tension and held wind, and the scratch of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Segment {
    tension_n: f64,
    wind_ned_m_s: Vec3,
    e: Vec3,
    tension_per_chord_n_m: f64,
    /// In-air rest length r (m): what carries mass and drag.
    rest_air_m: f64,
    /// Elastic rest length R (m): the ground segment's includes the station's path.
    rest_elastic_m: f64,
    stiffness_n_m: f64,
    damping_n_s_m: f64,
    stretch_m: f64,
    /// Stretch rate from the ends and the station (m/s).
    known_rate_m_s: f64,
    drag_ned_n: Vec3,
    diag: f64,
    /// Coupling with the next segment.
    off: f64,
    rhs: f64,
    active: bool,
    inv_pivot: f64,
    rhs_eliminated: f64,
}

/// Per-step constants of the segments' geometry.
#[derive(Debug, Clone, Copy)]
struct Context {
    ls: f64,
    stiffness_n_m: f64,
    damping_n_s_m: f64,
    ground_stiffness_n_m: f64,
    ground_damping_n_s_m: f64,
    ground_rest_m: f64,
    air_ground_m: f64,
    station_rate_m_s: f64,
    q_drag: f64,
    c_normal: f64,
    c_tangent: f64,
    ea_n: f64,
    c_unit_n_s: f64,
}

/// The lumped-mass line (module docs).
#[derive(Debug, PartialEq)]
pub struct LumpedTether {
    p: TetherParams,
    segment_m: f64,
    /// Free nodes, the aircraft's neighbour first.
    nodes: Vec<TetherNode>,
    /// nodes.len() + 1 segments, the aircraft's first, the ground segment last.
    segments: Vec<Segment>,
    /// a_g at the end of the last step (m).
    last_air_ground_m: f64,
    since_wind_s: f64,
}

// Not derived: a derived clone sizes the vectors to their length, and the copy a reset makes of
// the task's template would then reallocate them as the line pays out; the copy keeps the
// constructor's capacity, the line's longest (tests/allocations.rs).
impl Clone for LumpedTether {
    fn clone(&self) -> Self {
        fn with_capacity_of<T: Clone>(v: &Vec<T>) -> Vec<T> {
            let mut copy = Vec::with_capacity(v.capacity());
            copy.extend_from_slice(v);
            copy
        }
        let Self {
            p,
            segment_m,
            nodes,
            segments,
            last_air_ground_m,
            since_wind_s,
        } = self;
        Self {
            p: p.clone(),
            segment_m: *segment_m,
            nodes: with_capacity_of(nodes),
            segments: with_capacity_of(segments),
            last_air_ground_m: *last_air_ground_m,
            since_wind_s: *since_wind_s,
        }
    }
}

impl LumpedTether {
    pub fn new(p: &TetherParams) -> Result<Self, ParamError> {
        p.validate()?;
        let capacity = p.lumped_segments as usize + 2;
        let mut segments = Vec::with_capacity(capacity);
        segments.push(Segment::default());
        Ok(Self {
            p: p.clone(),
            segment_m: p.lumped_segment_m(),
            nodes: Vec::with_capacity(capacity),
            segments,
            last_air_ground_m: 0.0,
            since_wind_s: WIND_REFRESH_S,
        })
    }

    pub fn params(&self) -> &TetherParams {
        &self.p
    }

    /// Rest length of the interior segments, l_s (m).
    pub fn segment_m(&self) -> f64 {
        self.segment_m
    }

    /// The free nodes, the aircraft's neighbour first.
    pub fn nodes(&self) -> &[TetherNode] {
        &self.nodes
    }

    /// Tensions of the last step, the aircraft's segment first (N).
    pub fn tensions_n(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.segments.iter().map(|s| s.tension_n)
    }

    /// See [`super::Tether::lay_straight`].
    pub fn lay_straight(&mut self, ends: &TetherEnds) {
        let ls = self.segment_m;
        let free = ends.free_length_m();
        let n = if free > (1.0 + INSERT_MARGIN) * ls {
            ((free - (1.0 + INSERT_MARGIN) * ls) / ls).ceil() as usize
        } else {
            0
        };
        let chord = ends.pulley_ned_m - ends.attach_ned_m;
        let distance = chord.norm();
        let unwound = ends.unwound_m.max(MIN_LENGTH_M);
        let strain = (ends.ground_path_m + distance - unwound) / unwound;
        self.nodes.clear();
        for i in 1..=n {
            let along_m = i as f64 * ls;
            let fraction = if distance <= MIN_CHORD_M {
                0.0
            } else if strain >= 0.0 {
                (along_m * (1.0 + strain) / distance).min(1.0)
            } else {
                along_m / free
            };
            self.nodes.push(TetherNode {
                position_ned_m: ends.attach_ned_m + chord * fraction,
                velocity_ned_m_s: ends
                    .attach_velocity_ned_m_s
                    .lerp(&ends.pulley_velocity_ned_m_s, fraction),
                ..TetherNode::default()
            });
        }
        let segment = Segment {
            tension_n: (self.p.axial_stiffness_n * strain).max(0.0),
            wind_ned_m_s: ends.wind_ned_m_s,
            ..Segment::default()
        };
        self.segments.clear();
        self.segments.resize(n + 1, segment);
        self.last_air_ground_m = free - n as f64 * ls;
        self.since_wind_s = WIND_REFRESH_S;
    }

    /// Velocity of the line leaving the pulley toward P_n (m/s): the pulley's plus the in-air
    /// rest length's rate along the ground segment.
    fn exit_velocity_m_s(ends: &TetherEnds, toward_node: &Vec3) -> Vec3 {
        let air_rate = ends.unwound_rate_m_s - ends.ground_path_rate_m_s;
        ends.pulley_velocity_ned_m_s + toward_node * air_rate
    }

    /// Unit vector from the pulley toward the last free node (or the aircraft).
    fn pulley_to_last(&self, ends: &TetherEnds) -> (Vec3, f64) {
        let last = self
            .nodes
            .last()
            .map_or(ends.attach_ned_m, |n| n.position_ned_m);
        let d = last - ends.pulley_ned_m;
        let len = d.norm();
        if len > MIN_CHORD_M {
            (d / len, len)
        } else {
            (Vec3::zeros(), len)
        }
    }

    /// Line paid out since the last step joins P_n with the velocity it leaves the pulley with.
    fn accrete(&mut self, ends: &TetherEnds) {
        let n = self.nodes.len();
        if n == 0 {
            return;
        }
        let air = ends.free_length_m() - n as f64 * self.segment_m;
        let grown = air - self.last_air_ground_m;
        if grown > 0.0 {
            let (toward, _) = self.pulley_to_last(ends);
            let exit = Self::exit_velocity_m_s(ends, &toward);
            let share = 0.5 * grown / (0.5 * (self.segment_m + air));
            let node = &mut self.nodes[n - 1];
            node.velocity_ned_m_s += (exit - node.velocity_ned_m_s) * share.min(1.0);
        }
    }

    /// Inserts and removes nodes at the ground end (module docs, "Reeling").
    fn update_topology(&mut self, ends: &TetherEnds, dt_s: f64) {
        let ls = self.segment_m;
        let air_rate = ends.unwound_rate_m_s - ends.ground_path_rate_m_s;
        loop {
            let n = self.nodes.len();
            let air = ends.free_length_m() - n as f64 * ls;
            if air > (1.0 + INSERT_MARGIN) * ls {
                let (toward, chord) = self.pulley_to_last(ends);
                let (x_last, v_last) = self
                    .nodes
                    .last()
                    .map_or((ends.attach_ned_m, ends.attach_velocity_ned_m_s), |n| {
                        (n.position_ned_m, n.velocity_ned_m_s)
                    });
                let rest = (ends.unwound_m - n as f64 * ls).max(MIN_LENGTH_M);
                let strain = (ends.ground_path_m + chord - rest) / rest;
                let fraction = if chord > MIN_CHORD_M {
                    (ls * (1.0 + strain) / chord).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let exit = Self::exit_velocity_m_s(ends, &toward);
                self.nodes.push(TetherNode {
                    position_ned_m: x_last.lerp(&ends.pulley_ned_m, fraction),
                    velocity_ned_m_s: v_last.lerp(&exit, fraction),
                    ..TetherNode::default()
                });
                let ground = self.segments[n];
                self.segments.push(ground);
            } else if air + dt_s * air_rate <= 0.0 && n > 0 {
                self.nodes.pop();
                self.segments.pop();
            } else {
                return;
            }
        }
    }

    /// The loads from the solved tensions.
    fn loads(&self, ends: &TetherEnds) -> TetherLoads {
        let first = &self.segments[0];
        let ground = &self.segments[self.segments.len() - 1];
        // Each end carries half of its segment's weight and drag, like a node.
        let half_load = |s: &Segment| {
            Vec3::new(0.0, 0.0, self.p.linear_density_kg_m * s.rest_air_m * G_M_S2) * 0.5
                + s.drag_ned_n * 0.5
        };
        let on_pulley = half_load(ground) - ground.e * ground.tension_n;
        let on_pulley_n = on_pulley.norm();
        let distance = (ends.attach_ned_m - ends.pulley_ned_m).norm();
        let free = ends.free_length_m();
        TetherLoads {
            tension_n: on_pulley_n,
            tension_at_aircraft_n: first.tension_n,
            force_on_aircraft_ned_n: first.e * first.tension_n + half_load(first),
            direction_ned: if on_pulley_n > 0.0 {
                on_pulley / on_pulley_n
            } else {
                -ground.e
            },
            distance_m: distance,
            free_length_m: free,
            slack_m: (free - distance).max(0.0),
        }
    }

    /// Advances the line over [t, t + dt_s] with the ends at t (module docs) and returns the
    /// loads over the step.
    pub fn step(
        &mut self,
        ends: &TetherEnds,
        dt_s: f64,
        wind_at: impl Fn(f64) -> Vec3,
    ) -> TetherLoads {
        self.accrete(ends);
        self.update_topology(ends, dt_s);
        if self.since_wind_s >= WIND_REFRESH_S * (1.0 - 1e-9) {
            self.since_wind_s = 0.0;
            self.refresh_wind(ends, wind_at);
        }
        self.since_wind_s += dt_s;
        self.assemble(ends, dt_s);
        self.solve();
        self.integrate(dt_s);
        self.last_air_ground_m = ends.free_length_m() - self.nodes.len() as f64 * self.segment_m;
        self.loads(ends)
    }

    fn refresh_wind(&mut self, ends: &TetherEnds, wind_at: impl Fn(f64) -> Vec3) {
        let mut z_a = ends.attach_ned_m.z;
        for (j, s) in self.segments.iter_mut().enumerate() {
            let z_b = self
                .nodes
                .get(j)
                .map_or(ends.pulley_ned_m.z, |n| n.position_ned_m.z);
            s.wind_ned_m_s = wind_at(-0.5 * (z_a + z_b));
            z_a = z_b;
        }
    }

    /// Tension of each segment from its current stretch and stretch rate (N).
    fn tensions_now(&mut self, ends: &TetherEnds) {
        self.geometry(ends);
        let n = self.nodes.len();
        for j in 0..=n {
            let mut rate = self.segments[j].known_rate_m_s;
            let e = self.segments[j].e;
            if j < n {
                rate += e.dot(&self.nodes[j].velocity_ned_m_s);
            }
            if j > 0 {
                rate -= e.dot(&self.nodes[j - 1].velocity_ned_m_s);
            }
            let s = &mut self.segments[j];
            s.tension_n = if s.stretch_m > 0.0 {
                (s.stiffness_n_m * s.stretch_m + s.damping_n_s_m * rate).max(0.0)
            } else {
                0.0
            };
        }
    }

    /// See [`super::Tether::loads_now`].
    pub fn loads_now(&mut self, ends: &TetherEnds) -> TetherLoads {
        self.tensions_now(ends);
        self.loads(ends)
    }

    /// Mechanical energy of the line (J): the nodes' kinetic and gravitational energy (altitude
    /// above the ground), the end halves of the first and last segments at the aircraft and the
    /// pulley, and the strain energy of the stretched segments. For the validation tests.
    pub fn mechanical_energy_j(&mut self, ends: &TetherEnds) -> f64 {
        self.geometry(ends);
        let rho = self.p.linear_density_kg_m;
        let n = self.nodes.len();
        let point_energy =
            |mass: f64, x: &Vec3, v: &Vec3| mass * (0.5 * v.norm_squared() - G_M_S2 * x.z);
        let mut energy = point_energy(
            0.5 * rho * self.segments[0].rest_air_m,
            &ends.attach_ned_m,
            &ends.attach_velocity_ned_m_s,
        ) + point_energy(
            0.5 * rho * self.segments[n].rest_air_m,
            &ends.pulley_ned_m,
            &ends.pulley_velocity_ned_m_s,
        );
        for (i, node) in self.nodes.iter().enumerate() {
            let mass = 0.5 * rho * (self.segments[i].rest_air_m + self.segments[i + 1].rest_air_m);
            energy += point_energy(mass, &node.position_ned_m, &node.velocity_ned_m_s);
        }
        for s in &self.segments {
            if s.stretch_m > 0.0 {
                energy += 0.5 * s.stiffness_n_m * s.stretch_m * s.stretch_m;
            }
        }
        energy
    }
}
