//! The body under the instantaneous wing force (docs/model.md §9.2): the within-stroke
//! (time-resolved) mode.
//!
//! At beat-local time τ the acceleration solves
//!
//! ```text
//! (m·I − 2·M_a(τ))·a = 2·F(τ) − F_body(v) + (0, −m g)
//! ```
//!
//! with F(τ) the per-wing force at zero body acceleration and M_a(τ) the un-averaged
//! added-mass matrix ([`vinsect_bem::WingInstant`]). [`InstantPlant`] is the seam (a plant
//! that has it says so through [`Plant::instantaneous`]); [`BeatMotion`] is one beat of
//! it under held inputs, the [`Motion`] the integrators advance.

use nalgebra::{Matrix2, Vector2};
use vinsect_bem::Beat;

use crate::{DynamicsError, Insect, Motion, Plant, State, solve2};

/// What a plant resolves at one instant of the beat (N, m/s², rad; world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstantForces {
    /// Beat-local time τ (s).
    pub tau: f64,
    /// Body acceleration a (m/s²) solved at this instant.
    pub acceleration: Vector2<f64>,
    /// Per-wing force (P, H) (N) including the added-mass term M_a(τ)·a.
    pub wing: Vector2<f64>,
    /// Body drag F_body (N).
    pub body_drag: Vector2<f64>,
    /// Flapping angle φ_w (rad).
    pub flap: f64,
    /// Feathering angle α' (rad).
    pub feather: f64,
}

/// A plant resolved at any instant of the wing beat (docs/model.md §9.2).
pub trait InstantPlant: Send + Sync {
    /// The wing-beat period T (s): the controller period of a resolved flight.
    fn period(&self) -> f64;

    /// Resolves the forces at beat-local time `tau` (s) with the inputs of `beat` held,
    /// at body velocity `velocity` (m/s, world frame, relative to the air).
    fn instant_forces(
        &self,
        velocity: Vector2<f64>,
        beat: &Beat,
        tau: f64,
    ) -> Result<InstantForces, DynamicsError>;
}

impl InstantPlant for Insect {
    fn period(&self) -> f64 {
        self.aero
            .instantaneous()
            .map_or(f64::NAN, vinsect_bem::InstantAero::period)
    }

    fn instant_forces(
        &self,
        velocity: Vector2<f64>,
        beat: &Beat,
        tau: f64,
    ) -> Result<InstantForces, DynamicsError> {
        let aero = self
            .aero
            .instantaneous()
            .ok_or(DynamicsError::NotInstantaneous)?;
        // What does not depend on the wing's force comes first, so that the processor can
        // overlap it with the strip sums (a resolved flight is a chain of instants, each
        // waiting for the last; the same operations, so the same bits).
        let m = self.body.mass;
        let drag = self.body.drag(velocity);
        let weight = Vector2::new(0.0, -m * self.body.gravity);
        let w = aero.instant_force(velocity, beat, tau);
        let rhs = 2.0 * w.force - drag + weight;
        let lhs = Matrix2::identity() * m - 2.0 * w.added_mass_matrix;
        let acceleration =
            solve2(&lhs, &rhs).ok_or(DynamicsError::SingularMass { theta: beat.theta })?;
        Ok(InstantForces {
            tau: w.tau,
            acceleration,
            wing: w.force + w.added_mass_matrix * acceleration,
            body_drag: drag,
            flap: w.flap,
            feather: w.feather,
        })
    }
}

/// One wing beat under held inputs (docs/model.md §9.2): the acceleration at time t is
/// the plant's at beat-local time τ = t − `start`. Integrators advance it as any other
/// [`Motion`]; a stage at any time is evaluated with the kinematics at that time.
#[derive(Clone, Copy)]
pub struct BeatMotion<'a> {
    /// The plant.
    pub plant: &'a dyn InstantPlant,
    /// The inputs held over the beat.
    pub beat: Beat,
    /// The time the beat starts, t_k = k·T (s).
    pub start: f64,
}

impl Motion for BeatMotion<'_> {
    fn acceleration(&self, t: f64, state: &State) -> Vector2<f64> {
        let v = Vector2::new(state[2], state[3]);
        self.plant
            .instant_forces(v, &self.beat, t - self.start)
            .map_or(Vector2::repeat(f64::NAN), |f| f.acceleration)
    }
}

/// The instantaneous evaluation of `plant`, or the error a resolved flight reports.
pub fn require_instantaneous(plant: &dyn Plant) -> Result<&dyn InstantPlant, DynamicsError> {
    plant.instantaneous().ok_or(DynamicsError::NotInstantaneous)
}

#[cfg(test)]
mod tests;
