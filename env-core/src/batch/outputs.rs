//! The batch's outputs, declared once ([`for_each_batch_output!`]): each output's name, element
//! type, width per sub-env and meaning. From that list come the buffers a step writes
//! ([`BatchOut`], [`BatchBuffers`]), their length checks, the spec [`BATCH_OUTPUTS`] and, in the
//! Python bindings, the numpy arrays and their properties (EnvPool's declared env spec is the
//! model).

use super::BatchError;
use crate::task::REWARD_TERM_NAMES;

/// Number of reward terms per sub-env in [`BatchOut::reward_terms`].
pub const NUM_REWARD_TERMS: usize = REWARD_TERM_NAMES.len();

/// The batch outputs, in order: calls `$m!` with one `name: type, width;` entry each (with its
/// doc), where width is `obs` (the observation dimension), `one` or `terms`
/// ([`NUM_REWARD_TERMS`]). The one list of outputs; the core and the bindings derive theirs from
/// it.
#[macro_export]
macro_rules! for_each_batch_output {
    ($m:ident) => {
        $m! {
            /// n x d: each sub-env's observation after the step (the reset one where `autoreset`).
            obs: f32, obs;
            /// The step's reward (0 on a NEXT_STEP reset step).
            rewards: f64, one;
            /// The episode terminated in this step.
            terminated: bool, one;
            /// The episode reached its time limit in this step without terminating.
            truncated: bool, one;
            /// n x len(REWARD_TERM_NAMES): the reward's terms in that order (zeros on a NEXT_STEP reset step).
            reward_terms: f64, terms;
            /// Index in TERMINATION_CAUSES of the step's termination, -1 for none.
            termination: i8, one;
            /// Simulated time (s) since standstill after the step (of the ending step in SAME_STEP).
            t_s: f64, one;
            /// The tether's net twist in turns since the launch after the step (of the ending step in SAME_STEP; the reset's on a NEXT_STEP reset step).
            twist_turns: f64, one;
            /// Phase code after the step (names in PHASE_NAMES; of the ending step in SAME_STEP).
            phase: u8, one;
            /// Active target after the step: 0 p^I, 1 p^II (of the ending step in SAME_STEP).
            active_target: i8, one;
            /// NEXT_STEP: reset in this step (action ignored, no infos); SAME_STEP: ended in this step and reset (final_obs valid); DISABLED: always false.
            autoreset: bool, one;
            /// n x d, SAME_STEP only: the last observation of the episodes that ended in this step (other rows unchanged).
            final_obs: f32, obs;
            /// The autoreset of this step failed (the FigureEight take-off failed for every seed tried): the sub-env has no episode, its obs row is its last observation; reset it (the message is in reset_errors()).
            reset_failed: bool, one;
        }
    };
}

/// How many values an output holds per sub-env.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Width {
    /// The observation dimension.
    Obs,
    One,
    /// [`NUM_REWARD_TERMS`].
    Terms,
}

impl Width {
    /// Values per sub-env for observation dimension `obs_dim`.
    pub const fn per_env(self, obs_dim: usize) -> usize {
        match self {
            Width::Obs => obs_dim,
            Width::One => 1,
            Width::Terms => NUM_REWARD_TERMS,
        }
    }
}

/// One declared output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputSpec {
    pub name: &'static str,
    /// numpy's name of the element type.
    pub dtype: &'static str,
    pub width: Width,
    pub doc: &'static str,
}

/// numpy's name of an element type.
trait Dtype {
    const NAME: &'static str;
}

impl Dtype for f32 {
    const NAME: &'static str = "float32";
}
impl Dtype for f64 {
    const NAME: &'static str = "float64";
}
impl Dtype for bool {
    const NAME: &'static str = "bool";
}
impl Dtype for i8 {
    const NAME: &'static str = "int8";
}
impl Dtype for u8 {
    const NAME: &'static str = "uint8";
}

macro_rules! width {
    (obs) => {
        Width::Obs
    };
    (one) => {
        Width::One
    };
    (terms) => {
        Width::Terms
    };
}

macro_rules! declare_outputs {
    ($( #[doc = $doc:literal] $name:ident: $ty:ty, $w:ident; )*) => {
        /// Where a batch step writes, one row per sub-env (row-major; `n` sub-envs,
        /// `d` = observation dimension). The caller allocates these once and reuses them.
        #[derive(Debug)]
        pub struct BatchOut<'a> {
            $( #[doc = $doc] pub $name: &'a mut [$ty], )*
        }

        /// Owned buffers for a [`BatchOut`], for Rust callers (the Python binding allocates
        /// numpy arrays from the same declaration instead).
        #[derive(Debug, Clone, PartialEq)]
        pub struct BatchBuffers {
            $( #[doc = $doc] pub $name: Vec<$ty>, )*
        }

        impl BatchBuffers {
            pub fn new(n: usize, obs_dim: usize) -> Self {
                Self { $( $name: vec![<$ty>::default(); n * width!($w).per_env(obs_dim)], )* }
            }

            pub fn view(&mut self) -> BatchOut<'_> {
                BatchOut { $( $name: &mut self.$name, )* }
            }
        }

        impl BatchOut<'_> {
            /// Every buffer has the length of `n` sub-envs of observation dimension `obs_dim`.
            pub(super) fn check(&self, n: usize, obs_dim: usize) -> Result<(), BatchError> {
                $( super::check_len(
                    stringify!($name),
                    n * width!($w).per_env(obs_dim),
                    self.$name.len(),
                )?; )*
                Ok(())
            }
        }

        /// The declared outputs, in order.
        pub const BATCH_OUTPUTS: &[OutputSpec] = &[
            $( OutputSpec {
                name: stringify!($name),
                dtype: <$ty as Dtype>::NAME,
                width: width!($w),
                doc: $doc.trim_ascii(),
            }, )*
        ];
    };
}

for_each_batch_output!(declare_outputs);

/// One sub-env's outputs of a step besides its observation rows, written after the parallel
/// part so that the parallel part touches only its own slot and rows. The field names are the
/// outputs'.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Record {
    pub rewards: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub reward_terms: [f64; NUM_REWARD_TERMS],
    pub termination: i8,
    pub t_s: f64,
    pub twist_turns: f64,
    pub phase: u8,
    pub active_target: i8,
    pub autoreset: bool,
    pub reset_failed: bool,
}

macro_rules! write_record {
    ($( #[doc = $doc:literal] $name:ident: $ty:ty, $w:ident; )*) => {
        impl Record {
            /// Writes this record into sub-env `i`'s entries of every output but the rows.
            pub(super) fn write(&self, i: usize, out: &mut BatchOut<'_>) {
                $( write_record!(@ $w, self, out, $name, i); )*
            }
        }
    };
    (@ obs, $r:ident, $out:ident, $name:ident, $i:ident) => {};
    (@ one, $r:ident, $out:ident, $name:ident, $i:ident) => {
        $out.$name[$i] = $r.$name;
    };
    (@ terms, $r:ident, $out:ident, $name:ident, $i:ident) => {
        $out.$name[$i * NUM_REWARD_TERMS..($i + 1) * NUM_REWARD_TERMS].copy_from_slice(&$r.$name);
    };
}

for_each_batch_output!(write_record);
