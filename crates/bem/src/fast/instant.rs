//! The instantaneous force of [`FastBladeElement`] (docs/model.md §9.2): the sum over the
//! strips at one instant, vectorised over the strips.
//!
//! The cycle-averaged kernel vectorises over the samples of one strip; at one instant
//! there is one sample and N_r strips, so here the strip quantities (r_i·φ, −d_i,
//! ½ρc_iΔr) are the vector columns and the sample's (ṡ, α̇', cos α', sin α') are splat.
//! Every strip's force is computed with exactly the operations of the averaged fast
//! kernel (`sample_forces`), so each strip sample has the same bits there and here; only
//! the order of the sums differs. The sums use eight logical lanes (strip i into lane
//! i mod 8, the strips padded with zero-force strips to a multiple of 8), reduced
//! pairwise, whatever the SIMD width: the AVX2, AVX-512 and portable paths agree (as
//! values; a sum that is exactly zero may differ in the sign of the zero).

use nalgebra::{Matrix2, Vector2};
use pulp::{Simd, WithSimd};
use vinsect_kinematics::TableRow;

use super::vmath::{Ctx, F};
use super::{
    Accumulators, DRAG_AMPLITUDE, DRAG_OFFSET, DRAG_SHIFT, DRAG_SLOPE, FastBladeElement,
    LIFT_AMPLITUDE, LIFT_OFFSET, LIFT_SHIFT, LIFT_SLOPE, lift_sign,
};
use crate::instant::{Grid, STRIP_LANES};
use crate::{Beat, InstantAero, WingInstant};

impl FastBladeElement {
    /// [`InstantAero::instant_force`] with the SIMD width chosen by `arch` (for tests:
    /// `pulp::Arch::Scalar` forces the portable path).
    pub(crate) fn instant_with(
        &self,
        arch: pulp::Arch,
        velocity: Vector2<f64>,
        beat: &Beat,
        tau: f64,
    ) -> WingInstant {
        let Some(grid) = self.vector_grid() else {
            return self.model.instant_force(velocity, beat, tau);
        };
        let row = grid.row(tau);
        let (v_s, v_n) = beat.frame.to_stroke(velocity);
        // The added mass first: it does not need the strip sums, so the processor overlaps
        // it with them (same operations, same bits).
        let (added, matrix): ([f64; 2], Matrix2<f64>) =
            self.model.instant_added_mass(&row, beat, v_s, v_n);
        let [f_s, f_n] = self.sums(arch, grid, &row, (v_s, v_n), beat.phi);
        WingInstant {
            tau: row.tau,
            force: beat.frame.to_world(f_s + added[0], f_n + added[1]),
            added_mass: beat.frame.to_world(added[0], added[1]),
            added_mass_matrix: matrix,
            flap: beat.phi * row.sample.stroke,
            feather: row.sample.feather,
        }
    }

    /// The kinematics grid when the instants use the vectorised strip sums: kinematics
    /// attached and parameters the fast kernel [supports](Self::supports); `None` where
    /// the instant is the scalar model's.
    #[inline]
    fn vector_grid(&self) -> Option<&Grid> {
        self.model
            .grid()
            .filter(|_| Self::supports(&self.model.params))
    }

    /// The strip sums at one kinematics row: the dynamic-pressure force of one wing in
    /// stroke-plane components (N), at the body velocity (v_s, v_n) in the stroke frame
    /// (m/s) and amplitude `phi` (rad).
    #[inline(always)]
    fn sums(
        &self,
        arch: pulp::Arch,
        grid: &Grid,
        row: &TableRow,
        (v_s, v_n): (f64, f64),
        phi: f64,
    ) -> [f64; 2] {
        arch.dispatch(InstantSums {
            grid,
            row,
            v_s,
            v_n,
            phi,
            rotational: self.model.params.rotational_velocity,
        })
    }

    /// The dynamic-pressure force of one wing at beat-local time `tau` (s), body velocity
    /// `velocity` (m/s, world frame) and the inputs of `beat`: the strip sums of
    /// [`InstantAero::instant_force`] alone (docs/model.md §3.1–3.2 at one instant, §9.2),
    /// in stroke-plane components (N), without the added mass. What one RK4 stage of a
    /// resolved flight cannot do without, so its cost is the floor of a stage's
    /// (`cpu_cost` example of vinsect-scenario, docs/performance.md). `None` where
    /// `instant_force` does not use the vectorised sums: no kinematics attached, or
    /// parameters the fast kernel does not [support](Self::supports).
    pub fn instant_strip_sums(
        &self,
        velocity: Vector2<f64>,
        beat: &Beat,
        tau: f64,
    ) -> Option<[f64; 2]> {
        let grid = self.vector_grid()?;
        let row = grid.row(tau);
        let v = beat.frame.to_stroke(velocity);
        Some(self.sums(self.arch, grid, &row, v, beat.phi))
    }

    /// [`InstantAero::instant_force`] through the portable lane-by-lane path (no SIMD).
    pub fn instant_force_portable(
        &self,
        velocity: Vector2<f64>,
        beat: &Beat,
        tau: f64,
    ) -> WingInstant {
        self.instant_with(pulp::Arch::Scalar, velocity, beat, tau)
    }
}

impl InstantAero for FastBladeElement {
    fn period(&self) -> f64 {
        self.model.period()
    }

    fn instant_force(&self, velocity: Vector2<f64>, beat: &Beat, tau: f64) -> WingInstant {
        self.instant_with(self.arch, velocity, beat, tau)
    }
}

/// The dynamic-pressure force of one wing at one instant, summed over the strips
/// (stroke-plane components), for one SIMD instruction set.
struct InstantSums<'a> {
    grid: &'a Grid,
    row: &'a TableRow,
    v_s: f64,
    v_n: f64,
    phi: f64,
    rotational: bool,
}

/// The sample's quantities, splat over the strips.
struct Instant {
    stroke_rate: f64,
    feather_rate: f64,
    cos: f64,
    sin: f64,
    v_s: f64,
    v_n: f64,
    phi: f64,
}

impl WithSimd for InstantSums<'_> {
    type Output = [f64; 2];

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> [f64; 2] {
        match S::F64_LANES {
            1 => self.run::<S, 8>(simd),
            2 => self.run::<S, 4>(simd),
            4 => self.run::<S, 2>(simd),
            8 => self.run::<S, 1>(simd),
            w => unreachable!("SIMD width {w} does not divide {STRIP_LANES}"),
        }
    }
}

impl InstantSums<'_> {
    /// The sums with N vectors of `S::F64_LANES` = 8 / N doubles per block of strips.
    #[inline(always)]
    fn run<S: Simd, const N: usize>(self, simd: S) -> [f64; 2] {
        let g = self.grid;
        let columns = Columns::<S> {
            r: S::as_simd_f64s(&g.r).0,
            lever: if self.rotational {
                S::as_simd_f64s(&g.neg_lever).0
            } else {
                &[]
            },
            zero_lever: simd.splat_f64s(0.0),
            pressure: S::as_simd_f64s(&g.pressure).0,
        };
        // Vectors holding at least one real strip (a vector of padding alone is skipped).
        let n_vectors = g.n_strips.div_ceil(S::F64_LANES);
        let at = Instant {
            stroke_rate: self.row.sample.stroke_rate,
            feather_rate: self.row.sample.feather_rate,
            cos: self.row.cos_feather,
            sin: self.row.sin_feather,
            v_s: self.v_s,
            v_n: self.v_n,
            phi: self.phi,
        };
        let zero = simd.splat_f64s(0.0);
        let mut acc = Accumulators::<S, N> {
            s: [zero; N],
            n: [zero; N],
        };
        let mut start = 0;
        // Up to six vectors (the default 20 strips are five AVX2 or three AVX-512 vectors)
        // are interleaved in one pack: an instant's strips are one short dependency-free
        // batch, and a pack of 4 followed by a lone vector leaves the lone vector's long
        // chain (≈ 130 cycles) exposed. More strips go by packs of four.
        while n_vectors - start > 6 {
            strip_forces::<S, 4, N>(Ctx(simd), &at, &columns, start, &mut acc);
            start += 4;
        }
        match n_vectors - start {
            6 => strip_forces::<S, 6, N>(Ctx(simd), &at, &columns, start, &mut acc),
            5 => strip_forces::<S, 5, N>(Ctx(simd), &at, &columns, start, &mut acc),
            4 => strip_forces::<S, 4, N>(Ctx(simd), &at, &columns, start, &mut acc),
            3 => strip_forces::<S, 3, N>(Ctx(simd), &at, &columns, start, &mut acc),
            2 => strip_forces::<S, 2, N>(Ctx(simd), &at, &columns, start, &mut acc),
            1 => strip_forces::<S, 1, N>(Ctx(simd), &at, &columns, start, &mut acc),
            _ => {}
        }
        let lanes = |acc: &[S::f64s; N]| -> f64 {
            let l: &[f64] = pulp::bytemuck::cast_slice(&acc[..]);
            ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]))
        };
        [lanes(&acc.s), lanes(&acc.n)]
    }
}

/// The strip columns as vectors; `lever` is empty when the pitching velocity is off
/// (V_r = 0, `zero_lever` is used).
struct Columns<'a, S: Simd> {
    r: &'a [S::f64s],
    lever: &'a [S::f64s],
    zero_lever: S::f64s,
    pressure: &'a [S::f64s],
}

/// Adds the dynamic-pressure force of the strips of vectors `start .. start + K` at the
/// instant `at` to the accumulators (vector `start + i` into accumulator
/// `(start + i) mod N`), with the operations of `sample_forces` in the same order.
#[inline(always)]
fn strip_forces<S: Simd, const K: usize, const N: usize>(
    c: Ctx<S, K>,
    at: &Instant,
    cols: &Columns<'_, S>,
    start: usize,
    acc: &mut Accumulators<S, N>,
) {
    let r: F<S, K> = cols.r[start..start + K].try_into().unwrap();
    let r_phi = c.mul(r, c.splat(at.phi));
    let neg_lever: F<S, K> = if cols.lever.is_empty() {
        [cols.zero_lever; K]
    } else {
        cols.lever[start..start + K].try_into().unwrap()
    };
    let (ca, sa) = (c.splat(at.cos), c.splat(at.sin));
    let v_t = c.mul(r_phi, c.splat(at.stroke_rate));
    let v_r = c.mul(neg_lever, c.splat(at.feather_rate));
    let u_s = c.add(c.add(v_t, c.mul(v_r, ca)), c.splat(at.v_s));
    let u_n = c.add(c.mul(v_r, sa), c.splat(at.v_n));
    let u2 = c.add(c.mul(u_s, u_s), c.mul(u_n, u_n));
    let speed = c.sqrt(u2);
    let c_u = c.fnma(ca, u_n, c.mul(sa, u_s));
    let c_w = c.fma(sa, u_n, c.mul(ca, u_s));
    let alpha = c.alpha_e(c_u, c_w);
    let (sign_bit, keep) = lift_sign(c, [u_s, u_n, u2, speed, sa, ca], c_u, c_w);
    // Written out rather than as a closure: a closure is compiled without the SIMD
    // target features of its caller, and its intrinsics then become calls (measured:
    // `_mm256_fmadd_pd` and `_mm256_sub_pd` as functions, a third of the instant's time).
    let lift_arg = c.sub(
        c.fma(c.splat(LIFT_SLOPE), alpha, c.splat(-LIFT_SHIFT.0)),
        c.splat(LIFT_SHIFT.1),
    );
    let drag_arg = c.sub(
        c.fma(c.splat(DRAG_SLOPE), alpha, c.splat(-DRAG_SHIFT.0)),
        c.splat(DRAG_SHIFT.1),
    );
    let cl = c.fma(
        c.splat(LIFT_AMPLITUDE),
        c.cos_centred(lift_arg),
        c.splat(LIFT_OFFSET),
    );
    let cd = c.fma(
        c.splat(DRAG_AMPLITUDE),
        c.sin_centred(drag_arg),
        c.splat(DRAG_OFFSET),
    );
    let lift = c.select(keep, c.or(cl, sign_bit), c.splat(0.0));
    let pressure: F<S, K> = cols.pressure[start..start + K].try_into().unwrap();
    let scale = c.mul(pressure, speed);
    let su_s = c.mul(scale, u_s);
    let su_n = c.mul(scale, u_n);
    for i in 0..K {
        let simd = c.0;
        let j = (start + i) % N;
        let a_s = simd.mul_add_f64s(lift[i], su_n[i], acc.s[j]);
        acc.s[j] = simd.negate_mul_add_f64s(cd[i], su_s[i], a_s);
        let a_n = simd.negate_mul_add_f64s(lift[i], su_s[i], acc.n[j]);
        acc.n[j] = simd.negate_mul_add_f64s(cd[i], su_n[i], a_n);
    }
}
