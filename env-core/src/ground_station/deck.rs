//! The landing deck: touchdown of the aircraft on the rails and the slide's cradle, and the latch
//! that captures it there (issue 17; docs/model.md, "Landing deck and latch").
//!
//! Geometry. The rails and the cradle form one flat deck at the height where the cradle holds the
//! aircraft's centre of gravity at the launch (`rail_height_m + cradle_offset_m[1]`, 1.25 m with
//! the defaults), `half_width_m` either side of the rails' axis, from `overhang_m` behind the
//! cradle at the rails' start to `overhang_m` ahead of it at their end. The contact point is the
//! centre of gravity: the deck pushes and rubs, it makes no moment (the attitude at touchdown is
//! what the touchdown box judges; after the latch the cradle imposes it). Off the deck the ground
//! is the only surface, and touching it is a crash, as after the launch.
//!
//! Contact (penalty model, the usual one for a compliant skid on a stiff surface):
//!
//! ```text
//! d = depth of the centre of gravity below the deck (m), d' its rate (m/s)
//! N = max(0, k d + c d')                                  normal force, up
//! F_t = -mu N tanh(v_rel,t / v_eps)   for t = along the rails, across them
//! ```
//!
//! with v_rel the velocity relative to the surface under the aircraft: the slide's speed along
//! the rails on the cradle's length, zero on the fixed rails. The regularised Coulomb law
//! (tanh over `friction_speed_m_s`) keeps the explicit step smooth where the sliding stops. The
//! friction on the cradle pushes the slide back (the reaction goes into its load).
//!
//! Latch: the cradle captures the aircraft when its centre of gravity is within the latch box
//! around the cradle's holding point (`latch_half_length_m` along, `latch_half_width_m` across),
//! in contact (within `latch_gap_m` above the deck) and slower than `latch_speed_m_s` relative to
//! the slide; from then on the cradle holds it as at the launch, without a release.

use serde::{Deserialize, Serialize};

use super::Launcher;
use crate::error::{ParamError, check_positive, check_range};
use crate::frames::Vec3;

/// The deck's contact and the latch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DeckParams {
    /// Normal stiffness k of the skid on the deck (N/m). [EST: a foam belly with a hard skid;
    /// the 1.2 kg glider's static sag is m g / k = 6 mm] (default: 2000)
    pub normal_stiffness_n_m: f64,
    /// Normal damping c (N s/m). [DERIVED: damping ratio 0.7 on 1.2 kg, 2 * 0.7 * sqrt(k m)
    /// = 69] (default: 70)
    pub normal_damping_n_s_m: f64,
    /// Coulomb friction coefficient mu of the skid on the rails and the cradle, both
    /// directions. [EST: plastic skid on anodised aluminium, 0.2-0.4] (default: 0.3)
    pub friction_coefficient: f64,
    /// Speed over which the friction law reaches its Coulomb value, v_eps (m/s). [EST: small
    /// against the touchdown speeds, large enough for a 1 ms explicit step] (default: 0.05)
    pub friction_speed_m_s: f64,
    /// Half width of the deck across the rails (m). [EST: a 0.3 m wide cradle on the rails,
    /// model-parameters.md has no rail spacing; issue 17's research notes sec. 2.3]
    /// (default: 0.15)
    pub half_width_m: f64,
    /// Length of deck beyond the rails' travel at each end (m): the slide's own length around
    /// its holding point. [EST] (default: 0.3)
    pub overhang_m: f64,
    /// Half length of the latch box along the rails, around the cradle's holding point (m).
    /// [EST: a 0.6 m long cradle] (default: 0.3)
    pub latch_half_length_m: f64,
    /// Half width of the latch box across the rails (m). [EST: the latch's lateral guide]
    /// (default: 0.1)
    pub latch_half_width_m: f64,
    /// Largest height of the centre of gravity above the deck at which the latch still closes
    /// (m). [EST: the latch jaw's reach] (default: 0.03)
    pub latch_gap_m: f64,
    /// Largest speed relative to the slide at which the latch closes (m/s). [EST: issue 17's
    /// research notes sec. 2.3, a latch load of a few g on a 1.2 kg aircraft] (default: 3.0)
    pub latch_speed_m_s: f64,
}

impl Default for DeckParams {
    fn default() -> Self {
        Self {
            normal_stiffness_n_m: 2000.0,
            normal_damping_n_s_m: 70.0,
            friction_coefficient: 0.3,
            friction_speed_m_s: 0.05,
            half_width_m: 0.15,
            overhang_m: 0.3,
            latch_half_length_m: 0.3,
            latch_half_width_m: 0.1,
            latch_gap_m: 0.03,
            latch_speed_m_s: 3.0,
        }
    }
}

impl DeckParams {
    /// Checks every field; errors name `deck.<field>`.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive(
            "deck.normal_stiffness_n_m",
            self.normal_stiffness_n_m,
            1.0e6,
            "N/m (the 1 ms step resolves the contact mode up to about 1e6 N/m on 1.2 kg)",
        )?;
        check_range(
            "deck.normal_damping_n_s_m",
            self.normal_damping_n_s_m,
            0.0,
            1.0e3,
            "N s/m",
        )?;
        check_range(
            "deck.friction_coefficient",
            self.friction_coefficient,
            0.0,
            2.0,
            "-",
        )?;
        check_positive(
            "deck.friction_speed_m_s",
            self.friction_speed_m_s,
            1.0,
            "m/s",
        )?;
        check_positive("deck.half_width_m", self.half_width_m, 5.0, "m")?;
        check_range("deck.overhang_m", self.overhang_m, 0.0, 5.0, "m")?;
        check_positive(
            "deck.latch_half_length_m",
            self.latch_half_length_m,
            5.0,
            "m",
        )?;
        check_range(
            "deck.latch_half_width_m",
            self.latch_half_width_m,
            1e-3,
            self.half_width_m,
            "m (within the deck's half width)",
        )?;
        check_range("deck.latch_gap_m", self.latch_gap_m, 0.0, 0.5, "m")?;
        check_positive("deck.latch_speed_m_s", self.latch_speed_m_s, 20.0, "m/s")
    }
}

/// Where the aircraft is with respect to the deck, in the rails' frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct DeckPosition {
    /// Along the rails from the cradle's holding point (m), positive in the rails' direction.
    pub along_m: f64,
    /// Across the rails from their axis (m), positive to the right of the rails' direction.
    pub across_m: f64,
    /// Height of the centre of gravity above the deck (m), negative when pressed into it.
    pub height_m: f64,
    /// Velocity relative to the slide (NED, m/s).
    pub relative_velocity_ned_m_s: Vec3,
    /// True over the deck's extent (its length and width).
    pub over_deck: bool,
    /// True over the cradle's length (where the slide carries the deck).
    pub over_cradle: bool,
}

/// The deck's force on the aircraft in one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DeckContact {
    /// Force on the aircraft (NED, N): normal and friction.
    pub force_ned_n: Vec3,
    /// Normal force (N), 0 without contact.
    pub normal_n: f64,
    /// Reaction of the friction on the slide along the rails (N), positive forward: nonzero only
    /// when the aircraft rubs on the cradle.
    pub slide_force_along_rail_n: f64,
}

/// The deck of a launcher.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    params: DeckParams,
    /// Right of the rails' direction, horizontal (NED).
    across_ned: Vec3,
    /// The deck's height in NED z (m): minus the cradle's holding height.
    deck_z_ned_m: f64,
    /// The cradle's holding point at slide travel 0, along the rails (m).
    cradle_along_at_start_m: f64,
    rail_length_m: f64,
}

impl Deck {
    /// The deck of `launcher`, whose rails are `rail_length_m` long.
    pub fn new(params: &DeckParams, launcher: &Launcher, rail_length_m: f64) -> Self {
        let r = launcher.rail_dir_ned();
        let cradle0 = launcher.cradle_position_ned_m(launcher.pulley_ned_m(0.0));
        Self {
            params: params.clone(),
            across_ned: Vec3::new(-r.y, r.x, 0.0),
            deck_z_ned_m: cradle0.z,
            cradle_along_at_start_m: cradle0.dot(&r),
            rail_length_m,
        }
    }

    pub fn params(&self) -> &DeckParams {
        &self.params
    }

    /// The horizontal unit vector across the rails, to the right of their direction (NED).
    pub fn across_ned(&self) -> Vec3 {
        self.across_ned
    }

    /// The deck's height above ground (m).
    pub fn height_m(&self) -> f64 {
        -self.deck_z_ned_m
    }

    /// Where `position_ned_m`, moving at `velocity_ned_m_s`, is relative to the deck and the
    /// cradle at slide travel `slide_m` and speed `slide_speed_m_s`.
    pub fn locate(
        &self,
        launcher: &Launcher,
        slide_m: f64,
        slide_speed_m_s: f64,
        position_ned_m: &Vec3,
        velocity_ned_m_s: &Vec3,
    ) -> DeckPosition {
        let r = launcher.rail_dir_ned();
        let p = &self.params;
        let along_abs = position_ned_m.dot(&r);
        let along_m = along_abs - (self.cradle_along_at_start_m + slide_m);
        let across_m = position_ned_m.dot(&self.across_ned);
        let lo = self.cradle_along_at_start_m - p.overhang_m;
        let hi = self.cradle_along_at_start_m + self.rail_length_m + p.overhang_m;
        let over_deck = (lo..=hi).contains(&along_abs) && across_m.abs() <= p.half_width_m;
        let over_cradle = over_deck && along_m.abs() <= p.overhang_m;
        let surface_velocity = if over_cradle {
            r * slide_speed_m_s
        } else {
            Vec3::zeros()
        };
        DeckPosition {
            along_m,
            across_m,
            height_m: self.deck_z_ned_m - position_ned_m.z,
            relative_velocity_ned_m_s: velocity_ned_m_s - surface_velocity,
            over_deck,
            over_cradle,
        }
    }

    /// The contact force at `at` (see the module docs); zero off the deck or above it.
    pub fn contact(&self, launcher: &Launcher, at: &DeckPosition) -> DeckContact {
        if !at.over_deck || at.height_m >= 0.0 {
            return DeckContact::default();
        }
        let p = &self.params;
        let v = at.relative_velocity_ned_m_s;
        // Depth -height, its rate +v.z (NED z down, into the deck).
        let normal_n =
            (p.normal_stiffness_n_m * -at.height_m + p.normal_damping_n_s_m * v.z).max(0.0);
        let r = launcher.rail_dir_ned();
        let friction = |dir: &Vec3| {
            -p.friction_coefficient * normal_n * (v.dot(dir) / p.friction_speed_m_s).tanh()
        };
        let along_n = friction(&r);
        let across_n = friction(&self.across_ned);
        DeckContact {
            force_ned_n: r * along_n + self.across_ned * across_n - Vec3::z() * normal_n,
            normal_n,
            slide_force_along_rail_n: if at.over_cradle { -along_n } else { 0.0 },
        }
    }

    /// Whether the latch closes on an aircraft at `at` (see the module docs).
    pub fn latches(&self, at: &DeckPosition) -> bool {
        let p = &self.params;
        at.over_cradle
            && at.along_m.abs() <= p.latch_half_length_m
            && at.across_m.abs() <= p.latch_half_width_m
            && at.height_m <= p.latch_gap_m
            && at.relative_velocity_ned_m_s.norm() <= p.latch_speed_m_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::G_M_S2;
    use crate::ground_station::LauncherParams;

    fn deck(course_rad: f64) -> (Deck, Launcher) {
        let l = Launcher::new(&LauncherParams::default(), course_rad);
        (Deck::new(&DeckParams::default(), &l, 4.5), l)
    }

    #[test]
    fn deck_sits_at_the_cradle_height_and_spans_the_rails() {
        let (d, l) = deck(0.0);
        assert!((d.height_m() - 1.25).abs() < 1e-12);
        let v0 = Vec3::zeros();
        // The cradle's point at slide travel 3 m is x = 3.1 m.
        let at = d.locate(&l, 3.0, 0.0, &Vec3::new(3.1, 0.05, -1.25), &v0);
        assert!(at.over_deck && at.over_cradle);
        assert!(at.along_m.abs() < 1e-12 && (at.across_m - 0.05).abs() < 1e-12);
        // On the fixed rails ahead of the cradle, still on the deck; beyond the rails' end off.
        let at = d.locate(&l, 3.0, 0.0, &Vec3::new(4.0, 0.0, -1.25), &v0);
        assert!(at.over_deck && !at.over_cradle);
        assert!(
            !d.locate(&l, 3.0, 0.0, &Vec3::new(5.0, 0.0, -1.25), &v0)
                .over_deck
        );
        assert!(
            !d.locate(&l, 3.0, 0.0, &Vec3::new(3.1, 0.2, -1.25), &v0)
                .over_deck
        );
        // Rails along Y (course pi/2): x and y swap roles, across is -X.
        let (d, l) = deck(std::f64::consts::FRAC_PI_2);
        let at = d.locate(&l, 0.0, 0.0, &Vec3::new(-0.1, 0.1, -1.25), &v0);
        assert!(at.over_cradle && (at.across_m - 0.1).abs() < 1e-12);
    }

    #[test]
    fn normal_force_carries_the_weight_at_the_static_sag_and_damps_a_fall() {
        let (d, l) = deck(0.0);
        let m = 1.2;
        let sag = m * G_M_S2 / 2000.0;
        let at = d.locate(
            &l,
            0.0,
            0.0,
            &Vec3::new(0.1, 0.0, -1.25 + sag),
            &Vec3::zeros(),
        );
        let c = d.contact(&l, &at);
        assert!((c.normal_n - m * G_M_S2).abs() < 1e-9);
        assert!((c.force_ned_n.z + m * G_M_S2).abs() < 1e-9);
        // Falling in at 1 m/s adds c v = 70 N; leaving at 1 m/s cannot pull (N >= 0).
        let down = Vec3::new(0.0, 0.0, 1.0);
        let at = d.locate(&l, 0.0, 0.0, &Vec3::new(0.1, 0.0, -1.25 + sag), &down);
        assert!((d.contact(&l, &at).normal_n - (m * G_M_S2 + 70.0)).abs() < 1e-9);
        let at = d.locate(&l, 0.0, 0.0, &Vec3::new(0.1, 0.0, -1.25 + 0.001), &-down);
        assert_eq!(d.contact(&l, &at).normal_n, 0.0);
        // Above the deck, no force at all.
        let at = d.locate(&l, 0.0, 0.0, &Vec3::new(0.1, 0.0, -1.3), &down);
        assert_eq!(d.contact(&l, &at), DeckContact::default());
    }

    #[test]
    fn friction_opposes_sliding_relative_to_the_surface_under_the_aircraft() {
        let (d, l) = deck(0.0);
        let z = -1.25 + 0.01; // 10 mm deep: N = 20 N
        // Sliding backward at 8 m/s on a slide running backward at 6 m/s: 2 m/s relative, the
        // friction (Coulomb, tanh(40) = 1) pushes the aircraft forward and the slide back.
        let v = Vec3::new(-8.0, 0.0, 0.0);
        let at = d.locate(&l, 2.0, -6.0, &Vec3::new(2.1, 0.0, z), &v);
        let c = d.contact(&l, &at);
        assert!((c.normal_n - 20.0).abs() < 1e-9);
        assert!((c.force_ned_n.x - 0.3 * 20.0).abs() < 1e-6);
        assert!((c.slide_force_along_rail_n + 0.3 * 20.0).abs() < 1e-6);
        // The same on the fixed rails: relative to the ground, no reaction on the slide.
        let at = d.locate(&l, 0.5, -6.0, &Vec3::new(2.1, 0.0, z), &v);
        let c = d.contact(&l, &at);
        assert!((c.force_ned_n.x - 6.0).abs() < 1e-6 && c.slide_force_along_rail_n == 0.0);
        // Sideways drift to the right is braked to the left.
        let at = d.locate(
            &l,
            2.0,
            0.0,
            &Vec3::new(2.1, 0.0, z),
            &Vec3::new(0.0, 1.0, 0.0),
        );
        assert!((d.contact(&l, &at).force_ned_n.y + 6.0).abs() < 1e-6);
    }

    #[test]
    fn latch_closes_only_in_its_box_in_contact_and_slow_enough() {
        let (d, l) = deck(0.0);
        let slow = Vec3::new(-7.0, 0.0, 0.3);
        let at = |x: f64, y: f64, h: f64, v: Vec3| {
            d.locate(&l, 2.0, -5.0, &Vec3::new(x, y, -1.25 - h), &v)
        };
        assert!(d.latches(&at(2.1, 0.0, 0.0, slow)));
        assert!(d.latches(&at(2.35, -0.09, 0.02, slow)));
        assert!(!d.latches(&at(2.45, 0.0, 0.0, slow)), "beyond the box");
        assert!(!d.latches(&at(2.1, 0.12, 0.0, slow)), "beside the box");
        assert!(!d.latches(&at(2.1, 0.0, 0.05, slow)), "above the jaw");
        assert!(
            !d.latches(&at(2.1, 0.0, 0.0, Vec3::new(-8.5, 0.0, 0.0))),
            "3.5 m/s relative"
        );
    }
}
