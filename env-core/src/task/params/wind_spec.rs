//! [`WindSpec`]: the wind of an episode (random, a preset, or a custom field) and its serde form.

use std::f64::consts::FRAC_PI_2;

use rand::Rng;
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::ParamError;
use crate::rng::SimRng;
use crate::wind::{PRESET_NAMES, WindParams};

/// The wind of an episode.
///
/// Serde form: a string (`"random"` or a preset name of [`PRESET_NAMES`]) or an object of
/// [`WindParams`] fields (a custom wind).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum WindSpec {
    /// Each episode draws, uniformly, one of the paper's conditions from the episode RNG:
    /// calm; front wind with a mean speed at 50 m uniform in [3, 4] m/s (the pilots' "3-4
    /// m/s" aloft); side wind likewise, from the right or the left of the take-off course
    /// (equally likely); the gusty preset. Front, side and gusty carry MIL-F-8785C turbulence
    /// and the paper's gusts (amplitudes drawn in 3-4 m/s at 50 m).
    #[default]
    Random,
    /// A named preset ([`WindParams::preset`]) at every episode.
    Preset(String),
    /// The same custom wind at every episode.
    Custom(WindParams),
}

impl WindSpec {
    /// `"random"` or a preset name; anything else fails, naming the allowed names.
    pub fn from_name(name: &str) -> Result<Self, ParamError> {
        if name == "random" {
            Ok(WindSpec::Random)
        } else if PRESET_NAMES.contains(&name) {
            Ok(WindSpec::Preset(name.to_owned()))
        } else {
            Err(ParamError::new(
                "wind",
                format!("{name:?}"),
                format!("\"random\", one of {PRESET_NAMES:?}, or an object of WindParams fields"),
            ))
        }
    }

    pub fn validate(&self, takeoff_course_rad: f64) -> Result<(), ParamError> {
        match self {
            WindSpec::Random => Ok(()),
            WindSpec::Preset(name) => WindParams::preset(name, takeoff_course_rad).map(|_| ()),
            WindSpec::Custom(p) => p.validate(),
        }
    }

    /// The wind of one episode. Draw order (Random only): one uniform integer for the
    /// condition, then for front one uniform speed, for side one uniform speed and one
    /// uniform side; calm and gusty draw nothing more.
    pub fn draw(
        &self,
        rng: &mut SimRng,
        takeoff_course_rad: f64,
    ) -> Result<WindParams, ParamError> {
        match self {
            WindSpec::Preset(name) => WindParams::preset(name, takeoff_course_rad),
            WindSpec::Custom(p) => Ok(p.clone()),
            WindSpec::Random => Ok(match rng.random_range(0..4u32) {
                0 => WindParams::calm(),
                1 => WindParams {
                    mean_speed_m_s: rng.random_range(3.0..=4.0),
                    ..WindParams::front(takeoff_course_rad)
                },
                2 => {
                    let speed = rng.random_range(3.0..=4.0);
                    let mut w = WindParams::side(takeoff_course_rad);
                    w.mean_speed_m_s = speed;
                    if rng.random_bool(0.5) {
                        // From the left instead of the right of the take-off course.
                        w.direction_from_rad =
                            crate::frames::wrap_pi(takeoff_course_rad - FRAC_PI_2);
                    }
                    w
                }
                _ => WindParams::gusty(takeoff_course_rad),
            }),
        }
    }
}

impl Serialize for WindSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            WindSpec::Random => s.serialize_str("random"),
            WindSpec::Preset(name) => s.serialize_str(name),
            WindSpec::Custom(p) => p.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for WindSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // A hand-written visitor rather than `#[serde(untagged)]`, so that an unknown key of a
        // custom wind is reported by name instead of "did not match any variant".
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = WindSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(
                    f,
                    "\"random\", one of {PRESET_NAMES:?}, or an object of WindParams fields"
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<WindSpec, E> {
                WindSpec::from_name(v).map_err(E::custom)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<WindSpec, A::Error> {
                WindParams::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(WindSpec::Custom)
            }
        }
        d.deserialize_any(V)
    }
}
