//! Configuration, hover trim and LQR wiring, and the closed-loop scenarios of vinsect
//! (docs/model.md §5–6; paper §3).
//!
//! This is the only crate that knows the configuration format ([`config`]); it turns a
//! validated [`Config`] into the physics layers ([`build`]). It does no I/O: presets are
//! embedded strings, and writing outputs is the binary's job.

pub mod background;
pub mod build;
pub mod config;
pub mod control;
pub mod curve;
pub mod envelope;
pub mod flight;
pub mod folder;
pub mod gains;
pub mod hover;
pub mod input;
pub mod margin;
pub mod output;
pub mod presets;
pub mod sim;
pub mod sweep;
pub mod validate;
pub mod wind;
pub mod wingbeat;
pub mod within;

pub use config::Config;
pub use sim::{Run, Simulation, SimulationBuilder};
pub use validate::{ConfigError, parse};

/// Errors of a scenario: invalid input, or a model that cannot do what was asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// No hover trim within the limits.
    #[error(transparent)]
    Trim(#[from] vinsect_dynamics::TrimError),
    /// The trim lies outside the configured input limits.
    #[error("the hover trim {what} lies outside the limits of `{key}`")]
    TrimOutsideLimits {
        /// The limit key.
        key: &'static str,
        /// The trim value, in words.
        what: String,
    },
    /// The flight diverged.
    #[error("the flight diverged: non-finite state at step {step} (t = {time_s} s)")]
    Diverged {
        /// Index of the step whose result was not finite.
        step: usize,
        /// Time at the start of that step (s).
        time_s: f64,
    },
    /// The LQR weights of `[control]` are not admissible (Q symmetric positive
    /// semidefinite, R symmetric positive definite).
    #[error("invalid LQR weights in [control] (q_diag, r_diag, q, r): {0}")]
    Weights(#[source] vinsect_lqr::LqrError),
    /// The regulator could not be designed (no stabilising solution, numerical failure).
    #[error("LQR design failed: {0}")]
    Lqr(#[from] vinsect_lqr::LqrError),
    /// The layers given to [`sim::SimulationBuilder`] do not fit together.
    #[error("cannot assemble the simulation: {0}")]
    Assembly(String),
    /// An observer of the loop stopped the flight.
    #[error("the flight was stopped at step {step} (t = {time_s} s)")]
    Stopped {
        /// Index of the step after which it stopped.
        step: usize,
        /// Time at the end of that step (s).
        time_s: f64,
    },
    /// The dynamics could not be resolved.
    #[error(transparent)]
    Dynamics(#[from] vinsect_dynamics::DynamicsError),
}

impl ScenarioError {
    /// True for invalid input (exit code 2), false for a model failure (exit code 3).
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            Self::Config(_) | Self::TrimOutsideLimits { .. } | Self::Weights(_) | Self::Assembly(_)
        )
    }
}
