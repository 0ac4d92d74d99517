//! The instantaneous force of one wing at any instant of the beat, before averaging
//! (docs/model.md §9.2): what the within-stroke (time-resolved) flight integrates.
//!
//! At beat-local time τ the per-wing force is the sum over the strips of §3 at that
//! instant, with the added-mass part affine in the body acceleration:
//!
//! ```text
//! F(τ, a_body) = Σ_i dF_d,i(τ) + F_a(τ) + M_a(τ)·a_body
//! M_a(τ)       = −(π/4) ρ β_n Σ_i c_i² Δr · n̂_c(τ) n̂_c(τ)ᵀ          (world frame)
//! ```
//!
//! [`WingInstant`] carries F(τ, 0) and M_a(τ). Averaged over the N_τ midpoint instants
//! τ_j = (j + ½)T/N_τ of §3 these are, by construction, the cycle averages
//! [`AeroModel::wing_force`] and [`AeroModel::added_mass_matrix`] (to rounding: the same
//! strip samples, summed in another order).
//!
//! **Grid.** With the controller at t_k = k·T and RK4 steps h = T/N_τ every stage falls on
//! τ = i·T/(2N_τ), i = 0 … 2N_τ; the odd instants are the averaging midpoints. The
//! kinematics is sampled there once, when it is attached
//! ([`BladeElement::with_kinematics`]); the odd rows are bit for bit the cycle table's.
//! An instant within [`GRID_SNAP`] grid spacings of a grid instant is evaluated at that
//! grid instant (the difference is the rounding of the stage time itself); any other
//! instant is evaluated from the attached kinematics at τ mod T, exactly, but more
//! slowly. τ = T is the instant τ = 0 of the next beat (τ = t mod T), with this beat's
//! inputs.

use std::sync::Arc;

use nalgebra::{Matrix2, Vector2};
use vinsect_kinematics::{CycleTable, TableRow, WingKinematics};

use crate::{AeroModel, BemError, BladeElement, ForceCoefficients, StrokeFrame};

/// Logical lanes of the strip columns (and of the fast kernel's partial sums): the strips
/// are padded to a multiple of it.
pub(crate) const STRIP_LANES: usize = 8;

/// An instant within this many grid spacings T/(2N_τ) of a grid instant is evaluated at
/// the grid instant (1e-6 spacings is 4e-11 s at the defaults, far below anything the
/// kinematics resolves and far above the rounding of a stage time t_k + (j + ½)h).
pub const GRID_SNAP: f64 = 1e-6;

/// The inputs held over one wing beat (docs/model.md §9.2), with the stroke-plane frame
/// computed once for the beat.
#[derive(Debug, Clone, Copy)]
pub struct Beat {
    /// Stroke angle θ (rad).
    pub theta: f64,
    /// Stroke amplitude φ (rad).
    pub phi: f64,
    /// The stroke-plane frame at θ.
    pub frame: StrokeFrame,
}

impl Beat {
    /// A beat flown at stroke angle `theta` (rad) and stroke amplitude `phi` (rad).
    pub fn new(theta: f64, phi: f64) -> Self {
        Self {
            theta,
            phi,
            frame: StrokeFrame::new(theta),
        }
    }
}

/// The force of one wing at one instant (N, kg; world frame), with zero body
/// acceleration, and what the body needs to add its acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WingInstant {
    /// Beat-local time τ (s) of the instant.
    pub tau: f64,
    /// Dynamic-pressure force plus added mass at a_body = 0, F(τ, 0) (N).
    pub force: Vector2<f64>,
    /// The added-mass part of `force` (the flapping and feathering terms of §3.3) (N).
    pub added_mass: Vector2<f64>,
    /// M_a(τ) (kg): the force at body acceleration a is `force + added_mass_matrix · a`.
    pub added_mass_matrix: Matrix2<f64>,
    /// Flapping angle φ_w = φ·s(τ) (rad).
    pub flap: f64,
    /// Feathering angle α'(τ) (rad).
    pub feather: f64,
}

/// The instantaneous evaluation of an aerodynamic model (docs/model.md §9.2): what the
/// within-stroke flight needs beyond the cycle averages of [`AeroModel`].
pub trait InstantAero: Send + Sync {
    /// The wing-beat period T = 1/f (s).
    fn period(&self) -> f64;

    /// The force of one wing at beat-local time `tau` (s, in [0, T]; other values are
    /// taken mod T) with the inputs of `beat` held, at body velocity `velocity` (m/s,
    /// world frame, relative to the air) and zero body acceleration.
    fn instant_force(&self, velocity: Vector2<f64>, beat: &Beat, tau: f64) -> WingInstant;
}

/// One instant of a wing-beat trace (N, rad; world frame), split as the figures and the
/// `vinsect wingbeat` command show it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstantDetail {
    /// Beat-local time τ (s).
    pub tau: f64,
    /// Flapping angle φ_w (rad).
    pub flap: f64,
    /// Feathering angle α' (rad); the paper's angle of attack is α = α' + π/2 (eq. 2).
    pub feather: f64,
    /// Effective angle of attack α_e of §3.2 (rad), averaged over the strips with the
    /// weights q_i = ½ρc_iΔr|u_i|² of their dynamic pressure (NaN when no strip moves).
    pub alpha_effective: f64,
    /// Lift, summed over the strips (N).
    pub lift: Vector2<f64>,
    /// Drag, summed over the strips (N).
    pub drag: Vector2<f64>,
    /// Added-mass force at the given body acceleration (N).
    pub added_mass: Vector2<f64>,
}

impl InstantDetail {
    /// Lift + drag + added mass (N).
    pub fn total(&self) -> Vector2<f64> {
        self.lift + self.drag + self.added_mass
    }
}

/// The kinematics attached to a blade-element model for instantaneous evaluation: the
/// kinematics itself, its grid of 2N_τ + 1 instants, and the strips as padded columns.
#[derive(Clone, Default)]
pub(crate) struct Attachment(pub(crate) Option<Arc<Grid>>);

impl std::fmt::Debug for Attachment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.0 {
            Some(g) => write!(f, "Attachment({} instants)", g.rows.len()),
            None => f.write_str("Attachment(none)"),
        }
    }
}

/// The beat sampled at τ = i·T/(2N_τ), and the strips in structure-of-arrays form.
pub(crate) struct Grid {
    kinematics: Arc<dyn WingKinematics>,
    period: f64,
    spacing: f64,
    rows: Vec<TableRow>,
    /// Strip radii r_i (m), padded with 0 to a multiple of [`STRIP_LANES`].
    pub(crate) r: Vec<f64>,
    /// −d_i (m), padded with 0.
    pub(crate) neg_lever: Vec<f64>,
    /// ½ρc_iΔr (kg/m), padded with 0 (padding makes no force).
    pub(crate) pressure: Vec<f64>,
    /// Number of real strips.
    pub(crate) n_strips: usize,
}

impl Grid {
    /// The kinematics at beat-local time `tau` (s): the grid row when `tau` is within
    /// [`GRID_SNAP`] of a grid instant, else sampled at τ mod T.
    pub(crate) fn row(&self, tau: f64) -> TableRow {
        let x = tau / self.spacing;
        // The nearest grid index without libm's `round` (a call on the baseline x86-64
        // target, ≈ 1.5 % of a resolved flight): for x ≥ −½ the truncation of x + ½ is
        // ⌊x + ½⌋, which differs from `round` only where x is within rounding of a half
        // integer, i.e. ½ away from both candidates, where no instant snaps anyway. For
        // x < −½ (before the beat), NaN and the infinities the test below fails, as it did.
        let i = (x + 0.5) as i64 as f64;
        if (x - i).abs() <= GRID_SNAP && i >= 0.0 && i < self.rows.len() as f64 {
            return self.rows[i as usize];
        }
        sample_row(self.kinematics.as_ref(), tau.rem_euclid(self.period), tau)
    }

    pub(crate) fn period(&self) -> f64 {
        self.period
    }
}

/// The kinematics sampled at `at` (s, in [0, T)), reported as instant `tau`.
fn sample_row(kinematics: &dyn WingKinematics, at: f64, tau: f64) -> TableRow {
    let sample = kinematics.sample(at);
    let (sin_feather, cos_feather) = sample.feather.sin_cos();
    TableRow {
        tau,
        sample,
        cos_feather,
        sin_feather,
    }
}

impl<C: ForceCoefficients> BladeElement<C> {
    /// The same model with `kinematics` attached, so that it can be evaluated at any
    /// instant of the beat ([`InstantAero`], docs/model.md §9.2). `kinematics` must be the
    /// kinematics the model was built from: its N_τ midpoint samples must equal the cycle
    /// table bit for bit.
    pub fn with_kinematics(
        mut self,
        kinematics: Arc<dyn WingKinematics>,
    ) -> Result<Self, BemError> {
        let n_tau = self.table.len();
        if CycleTable::new(kinematics.as_ref(), n_tau)? != self.table {
            return Err(BemError::KinematicsMismatch);
        }
        let period = kinematics.period();
        let spacing = period / (2 * n_tau) as f64;
        let mut rows: Vec<TableRow> = (0..2 * n_tau)
            .map(|i| {
                if i % 2 == 1 {
                    // (2j + 1)·T/(2N_τ) is (j + ½)·T/N_τ to the bit: the cycle table's row.
                    self.table.rows()[i / 2]
                } else {
                    let tau = i as f64 * period / (2 * n_tau) as f64;
                    sample_row(kinematics.as_ref(), tau, tau)
                }
            })
            .collect();
        // τ = T: the first instant of the next beat (τ = t mod T).
        let end = TableRow {
            tau: period,
            ..rows[0]
        };
        rows.push(end);
        let padded = self.strips.len().div_ceil(STRIP_LANES) * STRIP_LANES;
        let column = |f: &dyn Fn(&crate::Strip) -> f64| {
            let mut v: Vec<f64> = self.strips.iter().map(f).collect();
            v.resize(padded, 0.0);
            v
        };
        let grid = Grid {
            r: column(&|s| s.r),
            neg_lever: column(&|s| -s.lever),
            pressure: column(&|s| s.pressure_factor),
            n_strips: self.strips.len(),
            kinematics,
            period,
            spacing,
            rows,
        };
        self.instant = Attachment(Some(Arc::new(grid)));
        Ok(self)
    }

    /// The grid of the attached kinematics, if any.
    pub(crate) fn grid(&self) -> Option<&Grid> {
        self.instant.0.as_deref()
    }

    /// Whether kinematics is attached (the model then evaluates instants).
    pub fn has_kinematics(&self) -> bool {
        self.instant.0.is_some()
    }

    /// The added-mass force at a_body = 0 (stroke-plane components) and M_a (world frame)
    /// at the instant of `row`, at body velocity (`v_s`, `v_n`) in stroke-plane components
    /// (the momentum form depends on it, docs/model.md §9.9; M_a is the same for both
    /// forms: the body acceleration enters each as −Σm (a·n̂_c) n̂_c).
    pub(crate) fn instant_added_mass(
        &self,
        row: &TableRow,
        beat: &Beat,
        v_s: f64,
        v_n: f64,
    ) -> ([f64; 2], Matrix2<f64>) {
        let added = if self.params.added_mass {
            self.added_mass_sample(row, beat.phi, v_s, v_n, 0.0)
        } else {
            [0.0, 0.0]
        };
        let n = beat.frame.to_world(row.cos_feather, row.sin_feather);
        (added, -self.added_mass_total * (n * n.transpose()))
    }

    /// The instantaneous force with the scalar kernel (the loop of `wing_force` at one
    /// instant), at the kinematics row `row`.
    fn instant_at_row(&self, velocity: Vector2<f64>, beat: &Beat, row: &TableRow) -> WingInstant {
        let (v_s, v_n) = beat.frame.to_stroke(velocity);
        // The revolving geometry (§9.9): the in-plane body velocity and the chordwise
        // force projected by cos φ_w, as in the cycle average.
        let (v_row, project) = self.revolving_projection(row, v_s, beat.phi);
        let (mut f_s, mut f_n) = (0.0, 0.0);
        for strip in &self.strips {
            let f = self.strip_force(row, strip, v_row, v_n, beat.phi);
            f_s += f.lift[0] + f.drag[0];
            f_n += f.lift[1] + f.drag[1];
        }
        if let Some(c) = project {
            f_s *= c;
        }
        let (added, matrix) = self.instant_added_mass(row, beat, v_s, v_n);
        WingInstant {
            tau: row.tau,
            force: beat.frame.to_world(f_s + added[0], f_n + added[1]),
            added_mass: beat.frame.to_world(added[0], added[1]),
            added_mass_matrix: matrix,
            flap: beat.phi * row.sample.stroke,
            feather: row.sample.feather,
        }
    }

    /// One instant of a wing-beat trace at beat-local time `tau` (s), at body velocity
    /// `velocity` (m/s), stroke angle `theta` and amplitude `phi` (rad) and body
    /// acceleration `acceleration` (m/s²), all world frame; with the scalar kernel. `None`
    /// without attached kinematics, unless `tau` is one of the cycle table's midpoints.
    pub fn instant_detail(
        &self,
        velocity: Vector2<f64>,
        theta: f64,
        phi: f64,
        acceleration: Vector2<f64>,
        tau: f64,
    ) -> Option<InstantDetail> {
        let row = match self.grid() {
            Some(g) => g.row(tau),
            None => *self.table.rows().iter().find(|r| r.tau == tau)?,
        };
        let beat = Beat::new(theta, phi);
        let (v_s, v_n) = beat.frame.to_stroke(velocity);
        let (a_s, a_n) = beat.frame.to_stroke(acceleration);
        let (v_row, project) = self.revolving_projection(&row, v_s, phi);
        let (mut lift, mut drag) = ([0.0; 2], [0.0; 2]);
        let (mut weighted, mut weights) = (0.0, 0.0);
        for strip in &self.strips {
            let f = self.strip_force(&row, strip, v_row, v_n, phi);
            lift = [lift[0] + f.lift[0], lift[1] + f.lift[1]];
            drag = [drag[0] + f.drag[0], drag[1] + f.drag[1]];
            if let Some((alpha_e, q)) = self.strip_incidence(&row, strip, v_row, v_n, phi) {
                weighted += q * alpha_e;
                weights += q;
            }
        }
        if let Some(c) = project {
            lift[0] *= c;
            drag[0] *= c;
        }
        let body = a_s * row.cos_feather + a_n * row.sin_feather;
        let added = if self.params.added_mass {
            self.added_mass_sample(&row, phi, v_s, v_n, body)
        } else {
            [0.0, 0.0]
        };
        Some(InstantDetail {
            tau,
            flap: phi * row.sample.stroke,
            feather: row.sample.feather,
            alpha_effective: if weights > 0.0 {
                weighted / weights
            } else {
                f64::NAN
            },
            lift: beat.frame.to_world(lift[0], lift[1]),
            drag: beat.frame.to_world(drag[0], drag[1]),
            added_mass: beat.frame.to_world(added[0], added[1]),
        })
    }

    /// α_e of §3.2 and the dynamic-pressure weight ½ρcΔr|u|² of one strip at one instant
    /// (the first half of `strip_force`); `None` where |u| = 0.
    fn strip_incidence(
        &self,
        row: &TableRow,
        strip: &crate::Strip,
        v_s: f64,
        v_n: f64,
        phi: f64,
    ) -> Option<(f64, f64)> {
        let s = &row.sample;
        let (ca, sa) = (row.cos_feather, row.sin_feather);
        let v_t = strip.r * phi * s.stroke_rate;
        let v_r = if self.params.rotational_velocity {
            -strip.lever * s.feather_rate
        } else {
            0.0
        };
        let u_s = v_t + v_r * ca + v_s;
        let u_n = v_r * sa + v_n;
        let u2 = u_s * u_s + u_n * u_n;
        if u2 == 0.0 {
            return None;
        }
        // a = atan2(ĉ·ŵ, ĉ·û) with ĉ = (sin α', −cos α'), ŵ = (û_n, −û_s): the common
        // factor 1/|u| does not change the angle.
        let c_u = sa * u_s - ca * u_n;
        let c_w = sa * u_n + ca * u_s;
        let a = c_w.atan2(c_u).abs();
        Some((a.min(std::f64::consts::PI - a), strip.pressure_factor * u2))
    }
}

impl<C: ForceCoefficients> InstantAero for BladeElement<C> {
    fn period(&self) -> f64 {
        self.grid()
            .map_or(1.0 / self.table.frequency(), Grid::period)
    }

    /// Without attached kinematics ([`AeroModel::instantaneous`] is then `None`) the
    /// force is NaN.
    fn instant_force(&self, velocity: Vector2<f64>, beat: &Beat, tau: f64) -> WingInstant {
        match self.grid() {
            Some(g) => self.instant_at_row(velocity, beat, &g.row(tau)),
            None => WingInstant {
                tau,
                force: Vector2::repeat(f64::NAN),
                added_mass: Vector2::repeat(f64::NAN),
                added_mass_matrix: Matrix2::repeat(f64::NAN),
                flap: f64::NAN,
                feather: f64::NAN,
            },
        }
    }
}

/// The instantaneous evaluation of `model` if kinematics is attached (the hook of
/// `AeroModel::instantaneous` for the blade-element kernels).
pub(crate) fn instantaneous_of<C: ForceCoefficients>(
    model: &BladeElement<C>,
) -> Option<&dyn InstantAero> {
    model.grid().map(|_| model as &dyn InstantAero)
}

/// The instantaneous evaluation of any [`AeroModel`] that has one, or an error naming
/// what is missing: for assembling a within-stroke flight.
pub fn require_instantaneous(model: &dyn AeroModel) -> Result<&dyn InstantAero, BemError> {
    model.instantaneous().ok_or(BemError::NotInstantaneous)
}

#[cfg(test)]
mod tests;
