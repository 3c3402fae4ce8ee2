//! # tetherfly-core
//!
//! The simulation core of tetherfly: a small tethered glider (6-DOF rigid body, or the paper's
//! control-design model), its tether, the ground station (slide launcher on rails, winch, soft
//! mass-spring tensioner) and the wind, with the paper's hierarchical controller as the reference
//! policy. The specification is L. Fagiano et al., "Autonomous Take-Off and Flight of a Tethered
//! Aircraft for Airborne Wind Energy", IEEE TCST 2017; equation numbers in this crate are that
//! paper's.
//!
//! Conventions: SI units, with the unit in every dimensional name; dynamics in NED with body FRD
//! and ZYX Euler angles; positions presented in the paper's (X, Y, Z) = (N, E, -D) frame with Z
//! the altitude. See [`frames`] and `docs/model.md`.

pub mod aircraft;
pub mod batch;
pub mod bench;
pub mod controller;
pub mod error;
pub mod feasibility;
pub mod frames;
pub mod ground_station;
pub mod identification;
pub mod landing;
pub mod measurements;
pub mod metrics;
pub mod mission;
pub mod navigation;
pub mod rng;
pub mod sensors;
pub mod sim;
pub mod task;
pub mod telemetry;
pub mod tether;
pub mod touchdown;
pub mod trim;
pub mod wind;

pub use error::{Error, ParamError};

/// The version of the model's numbers: the physics, the controller and the tasks. Bumped with
/// every change that moves a simulated value; `tests/golden_digest.rs` fails when the numbers
/// move without a bump, and the benchmark protocol carries it so that results are pinned to it.
pub const MODEL_VERSION: u32 = 6;
