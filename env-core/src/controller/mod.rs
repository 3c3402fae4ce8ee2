//! Interim: the controller module is being written on its own branch; only the input types live here.
use serde::{Deserialize, Serialize};

/// The plant's inputs, in the paper's signs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ControlInputs {
    pub aileron_rad: f64,
    pub elevator_rad: f64,
    pub thrust_n: f64,
}
