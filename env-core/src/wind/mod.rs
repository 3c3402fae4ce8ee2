//! Wind: mean wind with log-law shear, Dryden turbulence (MIL-F-8785C, low altitude) and
//! discrete "1-cosine" gusts arriving as a Poisson process.
//!
//! Derivations, sources and the preset table are in `docs/model.md` ("Wind").
//!
//! Layout: [`params`] (the parameters, the presets and the mean-wind shear law), [`dryden`] (the
//! turbulence spectra and their exact discretisation), [`gusts`] (discrete gusts and their
//! arrivals), [`field`] (the runtime wind, [`Wind`], that the simulation advances).
//!
//! Frames and signs:
//! - Velocities are returned in NED (north, east, down). Heights are altitudes above the ground
//!   station, Z = -D, in metres.
//! - The wind direction `direction_from_rad` is where the wind comes FROM, measured in the paper's
//!   (X, Y) = (N, E) plane like the course (eq. 20): 0 = from +X, pi/2 = from +Y. The mean wind
//!   velocity therefore points along -(cos chi, sin chi, 0).
//! - Turbulence axes: u along the mean wind's horizontal velocity (+X if there is no mean wind),
//!   v horizontal, 90 degrees clockwise from u seen from above (to u's right), w along +D; (u, v, w)
//!   is right-handed like NED.

pub mod dryden;
pub mod field;
pub mod gusts;
pub mod params;

pub use dryden::{
    DRYDEN_MAX_HEIGHT_M, DRYDEN_MIN_AIRSPEED_M_S, DRYDEN_MIN_HEIGHT_M, DrydenScales, dryden_scales,
};
pub use field::Wind;
pub use gusts::{Gust, MAX_ACTIVE_GUSTS};
pub use params::{
    FRONT_STRONG_AT_50M_M_S, GustDirection, GustParams, PAPER_REFERENCE_HEIGHT_M,
    PAPER_WIND_AT_50M_M_S, PRESET_NAMES, SIDE_STRONG_AT_50M_M_S, STRONG_PRESET_NAMES,
    TurbulenceParams, W20_HEIGHT_M, WindParams,
};

#[cfg(test)]
mod tests;
