//! What the linear hover model predicts about disturbances (docs/model.md §9.3, §9.5): the
//! delay margin of the sampled loop and the steady offset in a steady wind.

use nalgebra::{DMatrix, SMatrix, Vector2};
use vinsect_dynamics::BodyParams;

use crate::hover::HoverDesign;

type M4 = SMatrix<f64, 4, 4>;
type M42 = SMatrix<f64, 4, 2>;
type M24 = SMatrix<f64, 2, 4>;

fn parts(design: &HoverDesign) -> (M4, M42, M24) {
    (
        M4::from_fn(|i, j| design.a[(i, j)]),
        M42::from_fn(|i, j| design.b[(i, j)]),
        M24::from_fn(|i, j| design.care.k[(i, j)]),
    )
}

/// The zero-order-hold discretisation of Ẋ = A X + B U over `dt` (s): Φ = e^{AΔt} and
/// Γ = ∫₀^Δt e^{As} ds B, from the exponential of the 6×6 block matrix [[A, B], [0, 0]]Δt
/// (scaling and squaring with a 20-term Taylor series: exact to rounding for ‖AΔt‖ ≪ 1).
pub fn discretize(a: &M4, b: &M42, dt: f64) -> (M4, M42) {
    let mut m = SMatrix::<f64, 6, 6>::zeros();
    m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * dt));
    m.fixed_view_mut::<4, 2>(0, 4).copy_from(&(b * dt));
    let norm = m.abs().max();
    let squarings = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as u32
    } else {
        0
    };
    let scaled = m / 2f64.powi(squarings as i32);
    let mut term = SMatrix::<f64, 6, 6>::identity();
    let mut e = term;
    for k in 1..=20 {
        term = term * scaled / k as f64;
        e += term;
    }
    for _ in 0..squarings {
        e = e * e;
    }
    (
        e.fixed_view::<4, 4>(0, 0).into(),
        e.fixed_view::<4, 2>(0, 4).into(),
    )
}

/// Spectral radius of the sampled hover loop with a sensing delay of `d` periods of `dt`
/// (s): x_{k+1} = Φ x_k + Γ u_k, u_k = −K x_{k−d} (docs/model.md §9.5). The closed loop
/// is written on z_k = (x_k, v_{k−1}, …, v_{k−d}) with v_j = −K x_j the command computed
/// from the state of step j (dimension 4 + 2d); the loop is stable iff every eigenvalue
/// of its matrix lies inside the unit circle of the z-plane.
pub fn delayed_loop_radius(design: &HoverDesign, dt: f64, d: usize) -> f64 {
    let (a, b, k) = parts(design);
    let (phi, gamma) = discretize(&a, &b, dt);
    let n = 4 + 2 * d;
    let mut m = DMatrix::<f64>::zeros(n, n);
    let bk = gamma * k;
    for i in 0..4 {
        for j in 0..4 {
            m[(i, j)] = phi[(i, j)];
        }
    }
    if d == 0 {
        for i in 0..4 {
            for j in 0..4 {
                m[(i, j)] -= bk[(i, j)];
            }
        }
    } else {
        // x_{k+1} = Φ x_k + Γ v_{k−d}; v_{k−d} is the last block.
        for i in 0..4 {
            for j in 0..2 {
                m[(i, 4 + 2 * (d - 1) + j)] = gamma[(i, j)];
            }
        }
        // v_k = −K x_k enters first; the others shift down by one.
        for i in 0..2 {
            for j in 0..4 {
                m[(4 + i, j)] = -k[(i, j)];
            }
        }
        for blk in 1..d {
            for i in 0..2 {
                m[(4 + 2 * blk + i, 4 + 2 * (blk - 1) + i)] = 1.0;
            }
        }
    }
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// The delay margin predicted by the linear model: the largest d (controller periods of
/// `dt` s, up to `max`) with the delayed loop stable, found by doubling d until the loop is
/// unstable and bisecting (the radius is taken to cross 1 once, as it does here); `None`
/// if the loop is stable at every d ≤ `max`.
pub fn predicted_delay_margin(design: &HoverDesign, dt: f64, max: usize) -> Option<usize> {
    largest_stable(max, |d| delayed_loop_radius(design, dt, d) < 1.0)
}

/// The largest d in 0..=max with `stable(d)`, for a `stable` true up to a threshold and
/// false beyond (doubling, then bisection); `None` if stable at `max`. (At d = 0 the loop
/// is the stable LQR loop.)
pub fn largest_stable(max: usize, mut stable: impl FnMut(usize) -> bool) -> Option<usize> {
    let (mut lo, mut hi) = (0usize, 1usize);
    loop {
        if hi >= max {
            if stable(max) {
                return None;
            }
            hi = max;
            break;
        }
        if !stable(hi) {
            break;
        }
        lo = hi;
        hi *= 2;
    }
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}

/// The steady position offset (m, [Δx, Δy]) of the paper's regulator hovering in a steady
/// wind `wind` (m/s), predicted from the linear model: the aerodynamic forces see
/// v − W, so the wind adds the acceleration −A_v W (A_v the velocity columns of A), and
/// the body drag, whose derivative at rest is zero, adds its exact value F_body(W)/m;
/// the closed loop Ẋ = (A − BK) X + e settles at X = −(A − BK)⁻¹ e.
pub fn steady_wind_offset(
    design: &HoverDesign,
    body: &BodyParams,
    wind: Vector2<f64>,
) -> Vector2<f64> {
    let (a, b, k) = parts(design);
    let drag = body.drag(wind) / body.mass;
    // X = (y, ẏ, x, ẋ): the velocity columns are 1 (ẏ) and 3 (ẋ).
    let ay = -(a[(1, 1)] * wind.y + a[(1, 3)] * wind.x) + drag.y;
    let ax = -(a[(3, 1)] * wind.y + a[(3, 3)] * wind.x) + drag.x;
    let e = nalgebra::Vector4::new(0.0, ay, 0.0, ax);
    let closed = a - b * k;
    match closed.try_inverse() {
        Some(inv) => {
            let x = -(inv * e);
            Vector2::new(x[2], x[0])
        }
        None => Vector2::repeat(f64::NAN),
    }
}

/// The verdict of one flown stability check ([`flown_stability`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlownStability {
    /// Whether the flight settled: its largest excursion over the last quarter is below
    /// that over the third quarter (and the flight did not diverge).
    pub stable: bool,
    /// The largest distance from the hold point over the third quarter of the flight (m);
    /// NaN when the flight diverged.
    pub third_quarter_peak_m: f64,
    /// The same over the last quarter (m); infinite when the flight diverged.
    pub last_quarter_peak_m: f64,
}

/// The velocity kick (m/s, in x and in y) that starts the flown delay-margin check of the
/// test suite and of the report's §14 ([`flown_stability`]): small enough for the loop to
/// stay linear, large enough to stand far above rounding.
pub const MARGIN_KICK_M_S: f64 = 1e-3;

/// Whether the loop of `config` is stable with a latency of `delay_steps` controller
/// periods, flown rather than predicted (docs/model.md §9.5): a velocity kick of
/// `kick_m_s` (m/s, in x and in y) at t = 0, then the largest excursion ‖(x, y)‖ over the
/// last quarter of the flight against the quarter before. A decaying loop shrinks from one
/// quarter to the next, a growing one grows; choose `[sim] duration_s` long enough for the
/// slowest mode near the margin to show its growth. The one criterion of the test suite's
/// simulated margin and of the report's §14.
pub fn flown_stability(
    config: &crate::Config,
    delay_steps: u32,
    kick_m_s: f64,
) -> Result<FlownStability, crate::ScenarioError> {
    let mut c = config.clone();
    c.control.delay_steps = delay_steps;
    c.perturbations = vec![crate::config::PerturbationConfig {
        time_s: 0.0,
        delta_velocity_m_s: [kick_m_s, kick_m_s],
    }];
    let run = crate::Simulation::new(&c)?.run();
    if run.flight.error.is_some() {
        return Ok(FlownStability {
            stable: false,
            third_quarter_peak_m: f64::NAN,
            last_quarter_peak_m: f64::INFINITY,
        });
    }
    let r = &run.flight.records;
    let n = r.len();
    let peak = |s: &[crate::sim::Record]| {
        s.iter()
            .map(|r| r.state[0].hypot(r.state[1]))
            .fold(0.0, f64::max)
    };
    let (third, last) = (peak(&r[n / 2..3 * n / 4]), peak(&r[3 * n / 4..]));
    Ok(FlownStability {
        stable: last < third,
        third_quarter_peak_m: third,
        last_quarter_peak_m: last,
    })
}
