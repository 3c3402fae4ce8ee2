//! The observation: on-board measurements, the pattern relative to the aircraft, the active
//! turn zone and the tether twist, optionally the ground station's signals; float32, clipped to
//! finite bounds.
//!
//! Order (fixed; indices are part of the task's definition, see `docs/tasks.md`):
//!
//! | index | name | unit | bounds |
//! |---|---|---|---|
//! | 0-2 | position X, Y, Z relative to the ground station | m | [-200, 200] |
//! | 3-5 | velocity over ground X', Y', Z' | m/s | [-60, 60] |
//! | 6 | roll phi | rad | [-pi, pi] |
//! | 7 | pitch theta | rad | [-pi/2, pi/2] |
//! | 8, 9 | sin psi, cos psi (yaw) | 1 | [-1, 1] |
//! | 10-12 | Euler rates phi', theta', psi' | rad/s | [-20, 20] |
//! | 13 | pitot airspeed | m/s | [-20, 60] |
//! | 14-16 | body specific force (IMU, FRD) | m/s^2 | [-200, 200] |
//! | 17-19 | p^I - position | m | [-400, 400] |
//! | 20-22 | p^II - position | m | [-400, 400] |
//! | 23 | active turn zone: +1 toward p^I, -1 toward p^II | 1 | [-1, 1] |
//! | 24 | tether twist since the launch ([`crate::metrics::TwistCounter`]) | turns | [-10, 10] |
//! | 25 | (ground station) free tether length | m | [0, 200] |
//! | 26 | (ground station) tether speed, positive paying out | m/s | [-50, 50] |
//! | 27 | (ground station) spring compression | m | [0, 0.5] |
//! | 28 | (coordinated) tether tension at the station | N | [0, 500] |
//! | 29 | (coordinated) slide travel from its start | m | [-1, 20] |
//! | 30 | (coordinated) slide speed | m/s | [-30, 30] |
//! | 31 | (landing) along the rails from the cradle's holding point, + in the rails' direction | m | [-300, 300] |
//! | 32 | (landing) across the rails' axis, + right of their direction | m | [-300, 300] |
//! | 33 | (landing) height above the deck | m | [-5, 200] |
//! | 34 | (landing) velocity relative to the slide, along the rails | m/s | [-60, 60] |
//! | 35 | (landing) velocity relative to the slide, across the rails | m/s | [-60, 60] |
//! | 36 | (landing) climb rate | m/s | [-60, 60] |
//! | 37 | (landing) heading: yaw less the rails' course, wrapped | rad | [-pi, pi] |
//! | 38 | (landing) landing ordered: 1 from the order on, else 0 | 1 | [0, 1] |
//!
//! The layout ([`ObservationLayout`]) is the first 25, 28, 31 or 39 of them: on board only,
//! with the ground station (`observe_ground_station`), the coordinated task's (`coordinated`:
//! everything a link from the ground station would carry), or the landing tasks' (the
//! coordinated one and the aircraft in the cradle's frame, [`super::landing::CradleFrame`]).

use std::f32::consts::{FRAC_PI_2, PI};

use super::landing::CradleSignals;
use super::params::TaskParams;
use crate::controller::{LinkSignals, Target};
use crate::measurements::{GroundMeasurements, OnboardMeasurements};

/// Components without the ground station.
pub const OBS_DIM_ONBOARD: usize = 25;
/// Components with the ground station.
pub const OBS_DIM_WITH_GROUND: usize = 28;
/// Components of the coordinated task.
pub const OBS_DIM_COORDINATED: usize = 31;
/// Components of the landing tasks.
pub const OBS_DIM_LANDING: usize = OBS_DIM_COORDINATED + 8;
/// The largest observation (for fixed buffers).
pub const MAX_OBS_DIM: usize = OBS_DIM_LANDING;
/// Index of the first landing component (along the rails from the cradle).
pub const IDX_CRADLE_ALONG: usize = OBS_DIM_COORDINATED;
/// Index of the landing-ordered flag.
pub const IDX_LANDING_ORDERED: usize = OBS_DIM_LANDING - 1;

/// Index of the free tether length (with the ground station).
pub const IDX_TETHER_LENGTH: usize = OBS_DIM_ONBOARD;
/// Index of the tension at the station (coordinated).
pub const IDX_STATION_TENSION: usize = OBS_DIM_WITH_GROUND;
/// Index of the slide's travel (coordinated).
pub const IDX_SLIDE_POSITION: usize = OBS_DIM_WITH_GROUND + 1;
/// Index of the slide's speed (coordinated).
pub const IDX_SLIDE_SPEED: usize = OBS_DIM_WITH_GROUND + 2;

/// Which components a task observes: a prefix of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObservationLayout {
    Onboard,
    /// With the ground station's tether length, speed and spring compression.
    Ground,
    /// With the ground station's and the link's: tension at the station, slide travel and speed.
    Coordinated,
    /// The coordinated layout and the aircraft in the cradle's frame.
    Landing,
}

impl ObservationLayout {
    /// The layout of task parameters (`coordinated` wins over `observe_ground_station`).
    pub fn of(params: &TaskParams) -> Self {
        if params.kind.lands() {
            Self::Landing
        } else if params.coordinated {
            Self::Coordinated
        } else if params.observe_ground_station {
            Self::Ground
        } else {
            Self::Onboard
        }
    }

    /// With the link's signals (tension, slide).
    pub fn has_link(self) -> bool {
        matches!(self, Self::Coordinated | Self::Landing)
    }
}

/// The ground station's signals the coordinated observation adds (what a link carries).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StationLink {
    /// Tether tension at the station (N): the load the tensioner and the drum feel.
    pub tension_n: f64,
    pub slide_position_m: f64,
    pub slide_speed_m_s: f64,
}

/// Index of the first component of p^I - position.
pub const IDX_TARGET_1: usize = 17;
/// Index of the first component of p^II - position.
pub const IDX_TARGET_2: usize = 20;
/// Index of the active zone.
pub const IDX_ZONE: usize = 23;
/// Index of the tether twist (turns).
pub const IDX_TWIST: usize = 24;
/// The twist's observation bound (turns): four times the default `twist_limit`
/// (`Envelope::max_twist_turns`), so that only a task run without the limit clips it.
pub const MAX_OBSERVED_TWIST_TURNS: f32 = 10.0;

/// (name, unit, low, high) of every component, in order.
const COMPONENTS: [(&str, &str, f32, f32); MAX_OBS_DIM] = [
    ("position_x", "m", -200.0, 200.0),
    ("position_y", "m", -200.0, 200.0),
    ("position_z", "m", -200.0, 200.0),
    ("velocity_x", "m/s", -60.0, 60.0),
    ("velocity_y", "m/s", -60.0, 60.0),
    ("velocity_z", "m/s", -60.0, 60.0),
    ("roll", "rad", -PI, PI),
    ("pitch", "rad", -FRAC_PI_2, FRAC_PI_2),
    ("sin_yaw", "1", -1.0, 1.0),
    ("cos_yaw", "1", -1.0, 1.0),
    ("roll_rate", "rad/s", -20.0, 20.0),
    ("pitch_rate", "rad/s", -20.0, 20.0),
    ("yaw_rate", "rad/s", -20.0, 20.0),
    ("airspeed", "m/s", -20.0, 60.0),
    ("specific_force_x", "m/s^2", -200.0, 200.0),
    ("specific_force_y", "m/s^2", -200.0, 200.0),
    ("specific_force_z", "m/s^2", -200.0, 200.0),
    ("target_1_rel_x", "m", -400.0, 400.0),
    ("target_1_rel_y", "m", -400.0, 400.0),
    ("target_1_rel_z", "m", -400.0, 400.0),
    ("target_2_rel_x", "m", -400.0, 400.0),
    ("target_2_rel_y", "m", -400.0, 400.0),
    ("target_2_rel_z", "m", -400.0, 400.0),
    ("active_zone", "1", -1.0, 1.0),
    (
        "twist",
        "turns",
        -MAX_OBSERVED_TWIST_TURNS,
        MAX_OBSERVED_TWIST_TURNS,
    ),
    ("tether_length", "m", 0.0, 200.0),
    ("tether_speed", "m/s", -50.0, 50.0),
    ("spring_compression", "m", 0.0, 0.5),
    ("station_tension", "N", 0.0, 500.0),
    ("slide_position", "m", -1.0, 20.0),
    ("slide_speed", "m/s", -30.0, 30.0),
    ("cradle_along", "m", -300.0, 300.0),
    ("cradle_across", "m", -300.0, 300.0),
    ("cradle_height", "m", -5.0, 200.0),
    ("cradle_along_speed", "m/s", -60.0, 60.0),
    ("cradle_across_speed", "m/s", -60.0, 60.0),
    ("climb_rate", "m/s", -60.0, 60.0),
    ("rails_heading", "rad", -PI, PI),
    ("landing_ordered", "1", 0.0, 1.0),
];

/// The observation's size for a layout.
pub fn obs_dim(layout: ObservationLayout) -> usize {
    match layout {
        ObservationLayout::Onboard => OBS_DIM_ONBOARD,
        ObservationLayout::Ground => OBS_DIM_WITH_GROUND,
        ObservationLayout::Coordinated => OBS_DIM_COORDINATED,
        ObservationLayout::Landing => OBS_DIM_LANDING,
    }
}

/// (name, unit) of the layout's components.
pub fn observation_names(layout: ObservationLayout) -> Vec<(&'static str, &'static str)> {
    COMPONENTS[..obs_dim(layout)]
        .iter()
        .map(|c| (c.0, c.1))
        .collect()
}

/// Lower bounds of the layout's components.
pub fn observation_low(layout: ObservationLayout) -> Vec<f32> {
    COMPONENTS[..obs_dim(layout)].iter().map(|c| c.2).collect()
}

/// Upper bounds of the layout's components.
pub fn observation_high(layout: ObservationLayout) -> Vec<f32> {
    COMPONENTS[..obs_dim(layout)].iter().map(|c| c.3).collect()
}

/// The signals of the wider layouts, each `None` where the layout has none.
#[derive(Debug, Clone, Copy, Default)]
pub struct ExtraSignals<'a> {
    pub ground: Option<&'a GroundMeasurements>,
    pub link: Option<&'a StationLink>,
    pub cradle: Option<&'a CradleSignals>,
}

/// Writes the observation into `out` (length [`obs_dim`]), clipped to the bounds; `twist_turns`
/// is the episode's [`crate::metrics::TwistCounter::turns`]. A NaN
/// component becomes 0 (then clipped), an infinite one its bound: no NaN or inf can escape.
/// Returns false when any input was non-finite: `TaskEnv::step` then terminates the episode
/// with cause "numerical".
pub fn write_observation(
    out: &mut [f32],
    meas: &OnboardMeasurements,
    targets_xyz_m: &[[f64; 3]; 2],
    active: Target,
    twist_turns: f64,
    extra: &ExtraSignals<'_>,
) -> bool {
    let ExtraSignals {
        ground,
        link,
        cradle,
    } = *extra;
    let p = meas.position_xyz_m;
    let v = meas.velocity_xyz_m_s;
    let r = meas.euler_rates_rad_s;
    let f = meas.specific_force_body_m_s2;
    let (t1, t2) = (targets_xyz_m[0], targets_xyz_m[1]);
    let (sin_yaw, cos_yaw) = meas.yaw_rad.sin_cos();
    let raw: [f64; OBS_DIM_ONBOARD] = [
        p[0],
        p[1],
        p[2],
        v[0],
        v[1],
        v[2],
        meas.roll_rad,
        meas.pitch_rad,
        sin_yaw,
        cos_yaw,
        r[0],
        r[1],
        r[2],
        meas.airspeed_m_s,
        f[0],
        f[1],
        f[2],
        t1[0] - p[0],
        t1[1] - p[1],
        t1[2] - p[2],
        t2[0] - p[0],
        t2[1] - p[1],
        t2[2] - p[2],
        f64::from(active.sign()),
        twist_turns,
    ];
    let mut finite = true;
    let mut put = |i: usize, x: f64| {
        finite &= x.is_finite();
        let (_, _, lo, hi) = COMPONENTS[i];
        let y = x as f32;
        out[i] = if y.is_nan() {
            0.0f32.clamp(lo, hi)
        } else {
            y.clamp(lo, hi)
        };
    };
    for (i, x) in raw.iter().enumerate() {
        put(i, *x);
    }
    if let Some(g) = ground {
        put(IDX_TETHER_LENGTH, g.tether_length_m);
        put(IDX_TETHER_LENGTH + 1, g.tether_speed_m_s);
        put(IDX_TETHER_LENGTH + 2, g.spring_compression_m);
    }
    if let Some(l) = link {
        put(IDX_STATION_TENSION, l.tension_n);
        put(IDX_SLIDE_POSITION, l.slide_position_m);
        put(IDX_SLIDE_SPEED, l.slide_speed_m_s);
    }
    if let Some(c) = cradle {
        let values = [
            c.along_m,
            c.across_m,
            c.height_m,
            c.along_speed_m_s,
            c.across_speed_m_s,
            c.climb_rate_m_s,
            c.heading_rad,
            f64::from(u8::from(c.ordered)),
        ];
        for (k, x) in values.into_iter().enumerate() {
            put(IDX_CRADLE_ALONG + k, x);
        }
    }
    finite
}

/// What [`crate::task::ReferencePolicy`] recovers from an observation: the on-board
/// measurements (position from p^I minus its relative vector, yaw from its sine and cosine, body
/// rates from the Euler rates by the kinematic relation) and the active zone.
pub fn measurements_from_observation(
    obs: &[f32],
    targets_xyz_m: &[[f64; 3]; 2],
) -> (OnboardMeasurements, Target) {
    let o = |i: usize| f64::from(obs[i]);
    let t1 = targets_xyz_m[0];
    let position_xyz_m = [
        t1[0] - o(IDX_TARGET_1),
        t1[1] - o(IDX_TARGET_1 + 1),
        t1[2] - o(IDX_TARGET_1 + 2),
    ];
    let (roll, pitch) = (o(6), o(7));
    let yaw = o(8).atan2(o(9));
    let rates = [o(10), o(11), o(12)];
    let (sp, cp) = roll.sin_cos();
    let (st, ct) = pitch.sin_cos();
    let body_rates_rad_s = [
        rates[0] - st * rates[2],
        cp * rates[1] + sp * ct * rates[2],
        -sp * rates[1] + cp * ct * rates[2],
    ];
    let meas = OnboardMeasurements {
        position_xyz_m,
        velocity_xyz_m_s: [o(3), o(4), o(5)],
        roll_rad: roll,
        pitch_rad: pitch,
        yaw_rad: yaw,
        euler_rates_rad_s: rates,
        body_rates_rad_s,
        specific_force_body_m_s2: [o(14), o(15), o(16)],
        airspeed_m_s: o(13),
    };
    let zone = if obs[IDX_ZONE] < 0.0 {
        Target::P2
    } else {
        Target::P1
    };
    (meas, zone)
}

/// What the coordinated law reads from a coordinated observation (length
/// [`OBS_DIM_COORDINATED`]): the aircraft's position and velocity and the station's signals.
pub fn link_signals_from_observation(obs: &[f32], targets_xyz_m: &[[f64; 3]; 2]) -> LinkSignals {
    let (meas, _) = measurements_from_observation(obs, targets_xyz_m);
    let o = |i: usize| f64::from(obs[i]);
    LinkSignals {
        position_xyz_m: meas.position_xyz_m,
        velocity_xyz_m_s: meas.velocity_xyz_m_s,
        free_length_m: o(IDX_TETHER_LENGTH),
        tension_n: o(IDX_STATION_TENSION),
        slide_position_m: o(IDX_SLIDE_POSITION),
        slide_speed_m_s: o(IDX_SLIDE_SPEED),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TARGETS: [[f64; 3]; 2] = [[30.0, 55.0, 50.0], [-30.0, 40.0, 50.0]];

    #[test]
    fn names_and_bounds_match_the_dimension_and_are_ordered() {
        use ObservationLayout::{Coordinated, Ground, Landing, Onboard};
        for g in [Onboard, Ground, Coordinated, Landing] {
            let (n, lo, hi) = (
                observation_names(g),
                observation_low(g),
                observation_high(g),
            );
            assert_eq!(n.len(), obs_dim(g));
            assert_eq!(lo.len(), obs_dim(g));
            assert!(
                lo.iter()
                    .zip(&hi)
                    .all(|(l, h)| l.is_finite() && h.is_finite() && l < h)
            );
        }
        let names: Vec<_> = observation_names(Landing).iter().map(|c| c.0).collect();
        let mut dedup = names.clone();
        dedup.sort_unstable();
        dedup.dedup();
        assert_eq!(dedup.len(), names.len(), "duplicate names");
        assert_eq!(names[IDX_TARGET_1], "target_1_rel_x");
        assert_eq!(names[IDX_ZONE], "active_zone");
        assert_eq!(names[IDX_TWIST], "twist");
        assert_eq!(names[IDX_TETHER_LENGTH], "tether_length");
        assert_eq!(names[IDX_STATION_TENSION], "station_tension");
        assert_eq!(names[IDX_SLIDE_SPEED], "slide_speed");
        assert_eq!(names[IDX_CRADLE_ALONG], "cradle_along");
        assert_eq!(names[IDX_LANDING_ORDERED], "landing_ordered");
        assert_eq!(
            observation_names(Coordinated)[..],
            observation_names(Landing)[..OBS_DIM_COORDINATED]
        );
        // Each layout extends the one before.
        assert_eq!(
            observation_names(Ground)[..],
            observation_names(Coordinated)[..OBS_DIM_WITH_GROUND]
        );
    }

    #[test]
    fn non_finite_and_huge_inputs_are_clipped_and_flagged() {
        let meas = OnboardMeasurements {
            position_xyz_m: [f64::NAN, 1e9, f64::NEG_INFINITY],
            airspeed_m_s: f64::INFINITY,
            ..Default::default()
        };
        let mut out = [0.0f32; MAX_OBS_DIM];
        let finite = write_observation(
            &mut out,
            &meas,
            &TARGETS,
            Target::P2,
            12.5,
            &ExtraSignals::default(),
        );
        assert!(!finite);
        let (lo, hi) = (
            observation_low(ObservationLayout::Onboard),
            observation_high(ObservationLayout::Onboard),
        );
        for i in 0..OBS_DIM_ONBOARD {
            assert!(
                out[i].is_finite() && out[i] >= lo[i] && out[i] <= hi[i],
                "{i}"
            );
        }
        assert_eq!(out[0], 0.0);
        assert_eq!(out[1], 200.0);
        assert_eq!(out[13], 60.0);
        assert_eq!(out[IDX_ZONE], -1.0);
        assert_eq!(out[IDX_TWIST], MAX_OBSERVED_TWIST_TURNS);
    }

    #[test]
    fn measurements_round_trip_through_the_observation() {
        let meas = OnboardMeasurements {
            position_xyz_m: [12.5, -3.25, 40.0],
            velocity_xyz_m_s: [10.0, 5.0, -1.0],
            roll_rad: 0.4,
            pitch_rad: 0.1,
            yaw_rad: 2.5,
            euler_rates_rad_s: [0.1, -0.2, 0.3],
            body_rates_rad_s: [0.0; 3],
            specific_force_body_m_s2: [1.0, 0.5, -9.0],
            airspeed_m_s: 13.0,
        };
        let mut out = [0.0f32; MAX_OBS_DIM];
        assert!(write_observation(
            &mut out,
            &meas,
            &TARGETS,
            Target::P1,
            -1.25,
            &ExtraSignals::default(),
        ));
        assert_eq!(out[IDX_TWIST], -1.25);
        let (back, zone) = measurements_from_observation(&out, &TARGETS);
        assert_eq!(zone, Target::P1);
        for i in 0..3 {
            assert!((back.position_xyz_m[i] - meas.position_xyz_m[i]).abs() < 1e-5);
            assert!((back.velocity_xyz_m_s[i] - meas.velocity_xyz_m_s[i]).abs() < 1e-6);
        }
        assert!((back.yaw_rad - 2.5).abs() < 1e-6);
        assert!((back.roll_rad - 0.4).abs() < 1e-6);
        // Body rates from the Euler rates (the inverse kinematic relation): p = phi' - sin(theta) psi'.
        assert!((back.body_rates_rad_s[0] - (0.1 - 0.1f64.sin() * 0.3)).abs() < 1e-6);
    }
}
