//! Tests of the blade-element model against the properties docs/model.md §3 implies.

use super::*;
use approx::assert_relative_eq;
use proptest::prelude::*;
use vinsect_kinematics::Sinusoidal;

const MASS: f64 = 2.0e-6;
const G: f64 = 9.81;

fn kin() -> Sinusoidal {
    Sinusoidal::new(202.0, 55f64.to_radians()).unwrap()
}

fn wing() -> Elliptic {
    Elliptic::new(2.5e-3, 0.8e-3).unwrap()
}

fn model_with(params: AeroParams, n_tau: usize) -> BladeElement {
    BladeElement::new(&kin(), &wing(), params, n_tau).unwrap()
}

fn model() -> BladeElement {
    model_with(AeroParams::default(), 64)
}

/// Coefficients that switch the dynamic-pressure force off, leaving the added mass alone.
struct NoPressure;
impl ForceCoefficients for NoPressure {
    fn lift(&self, _: f64) -> f64 {
        0.0
    }
    fn drag(&self, _: f64) -> f64 {
        0.0
    }
}

/// A force scale for relative tolerances: the weight of the default insect.
fn weight() -> f64 {
    MASS * G
}

#[test]
fn dickinson_fits_are_pinned() {
    let d = Dickinson;
    assert_relative_eq!(d.lift(35f64.to_radians()), 1.683, epsilon = 5e-4);
    assert_relative_eq!(d.drag(35f64.to_radians()), 1.182, epsilon = 5e-4);
    // C_L is largest where 2.13 α − 7.2° = 90°, α = 45.63°, with C_L = 0.225 + 1.58.
    let peak = (90.0f64 + 7.2) / 2.13;
    assert_relative_eq!(peak, 45.6, epsilon = 0.05);
    assert_relative_eq!(d.lift(peak.to_radians()), 1.805, epsilon = 1e-12);
    for deg in [40.0f64, 45.0, 46.0, 50.0] {
        assert!(d.lift(deg.to_radians()) <= 1.805 + 1e-12);
    }
    // The non-zero ends of the fits that docs/model.md §3.2 warns about.
    assert_relative_eq!(d.lift(0.0), 0.027, epsilon = 5e-4);
    assert_relative_eq!(d.lift(90f64.to_radians()), 0.101, epsilon = 5e-4);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Mirror symmetry: (θ, ẋ, ẏ) → (−θ, −ẋ, ẏ) negates P and keeps H.
    #[test]
    fn mirror_symmetry(theta_deg in -60.0f64..60.0, vx in -2.0f64..2.0, vy in -2.0f64..2.0, phi_deg in 0.0f64..150.0) {
        let m = model();
        let phi = phi_deg.to_radians();
        let a = m.wing_force(Vector2::new(vx, vy), theta_deg.to_radians(), phi);
        let b = m.wing_force(Vector2::new(-vx, vy), -theta_deg.to_radians(), phi);
        let tol = 1e-12 * weight() + 1e-12 * a.norm();
        prop_assert!((a.x + b.x).abs() <= tol, "P {} vs {}", a.x, b.x);
        prop_assert!((a.y - b.y).abs() <= tol, "H {} vs {}", a.y, b.y);
        let ma = m.added_mass_matrix(theta_deg.to_radians());
        let mb = m.added_mass_matrix(-theta_deg.to_radians());
        prop_assert!((ma[(0, 0)] - mb[(0, 0)]).abs() < 1e-20 && (ma[(0, 1)] + mb[(0, 1)]).abs() < 1e-20);
    }

    /// At θ = 0 and v = 0 the two half-strokes cancel horizontally, for any φ.
    #[test]
    fn no_horizontal_force_in_symmetric_hover(phi_deg in 0.0f64..180.0) {
        let f = model().wing_force(Vector2::zeros(), 0.0, phi_deg.to_radians());
        prop_assert!(f.x.abs() < 1e-12 * weight(), "P = {}", f.x);
    }

    /// Every force is proportional to the air density.
    #[test]
    fn forces_linear_in_density(rho in 0.1f64..5.0, theta_deg in -45.0f64..45.0, vx in -1.0f64..1.0, vy in -1.0f64..1.0) {
        let base = model();
        let scaled = model_with(AeroParams { density: rho * 1.184, ..AeroParams::default() }, 64);
        let (v, th, phi) = (Vector2::new(vx, vy), theta_deg.to_radians(), 1.5);
        let (a, b) = (base.wing_force(v, th, phi), scaled.wing_force(v, th, phi));
        prop_assert!((b - a * rho).norm() <= 1e-12 * b.norm().max(weight()));
        let (ma, mb) = (base.added_mass_matrix(th), scaled.added_mass_matrix(th));
        prop_assert!((mb - ma * rho).norm() <= 1e-12 * mb.norm());
    }

    /// With the pitching velocity and the added mass off, the hovering force is ∝ φ².
    #[test]
    fn translational_force_quadratic_in_amplitude(phi_deg in 1.0f64..170.0, k in 0.1f64..3.0) {
        let params = AeroParams { rotational_velocity: false, added_mass: false, ..AeroParams::default() };
        let m = model_with(params, 64);
        let phi = phi_deg.to_radians();
        let (a, b) = (m.wing_force(Vector2::zeros(), 0.2, phi), m.wing_force(Vector2::zeros(), 0.2, k * phi));
        prop_assert!((b - a * k * k).norm() <= 1e-12 * b.norm());
    }

    /// Added mass alone at θ = 0, v = 0: no horizontal force and the same mean vertical
    /// force for every φ (docs/model.md §3.3's known artefact).
    #[test]
    fn added_mass_artefact_independent_of_amplitude(phi_deg in 0.0f64..180.0) {
        let m = BladeElement::with_coefficients(&kin(), &wing(), AeroParams::default(), 64, NoPressure).unwrap();
        let f = m.wing_force(Vector2::zeros(), 0.0, phi_deg.to_radians());
        let f0 = m.wing_force(Vector2::zeros(), 0.0, 0.0);
        prop_assert!(f.x.abs() < 1e-12 * weight());
        prop_assert!((f.y - f0.y).abs() < 1e-12 * weight());
    }
}

/// The artefact's size, pinned: both wings lift ≈ 4.9 % of the default weight at φ = 0
/// from the feathering term of the added mass alone. Checked against the closed form
/// mean of cos(ωτ)·sin(α₀ cos ωτ) = J₁(α₀), with the strip sums worked here by hand.
#[test]
fn added_mass_artefact_size_is_pinned() {
    let m = BladeElement::with_coefficients(&kin(), &wing(), AeroParams::default(), 64, NoPressure)
        .unwrap();
    let f = m.wing_force(Vector2::zeros(), 0.0, 0.0);
    // Σ_i (π/4) ρ β c_i² Δr · (x_i − x_r) c_i over 20 midpoint strips of the ellipse.
    let (r_len, cbar, rho) = (2.5e-3f64, 0.8e-3f64, 1.184f64);
    let dr = r_len / 20.0;
    let sum_c3: f64 = (0..20)
        .map(|i| {
            let x = 2.0 * (i as f64 + 0.5) * dr / r_len - 1.0;
            (4.0 * cbar / PI * (1.0 - x * x).sqrt()).powi(3) * dr
        })
        .sum();
    let lever_mass = PI / 4.0 * rho * 0.5 * sum_c3;
    let a0 = 55f64.to_radians();
    let omega = 2.0 * PI * 202.0;
    // J₁ by its power series.
    let j1: f64 = (0..20)
        .map(|k| {
            let k = k as f64;
            let fact = |n: f64| (1..=n as u64).map(|i| i as f64).product::<f64>();
            (-1f64).powf(k) / (fact(k) * fact(k + 1.0)) * (a0 / 2.0).powf(2.0 * k + 1.0)
        })
        .sum();
    let expected = lever_mass * a0 * omega * omega * j1;
    assert_relative_eq!(f.y, expected, max_relative = 1e-10);
    let fraction = 2.0 * f.y / weight();
    assert!((0.048..0.050).contains(&fraction), "2H/mg = {fraction}");
}

/// One strip at one instant, worked by hand from the printed equations (9)–(18),
/// (21)–(24) with the model's decisions (docs/model.md), without the crate's helpers.
#[test]
fn one_strip_one_instant_by_hand() {
    let (r_len, cbar, rho, f_hz) = (2.5e-3f64, 0.8e-3f64, 1.184f64, 202.0f64);
    let a0 = 55f64.to_radians();
    let params = AeroParams {
        n_span: 1,
        ..AeroParams::default()
    };
    let m = BladeElement::new(&kin(), &wing(), params, 4).unwrap();
    let (theta, phi) = (0.3f64, 1.2f64);
    let (xd, yd) = (0.3f64, -0.2f64);
    let (xdd, ydd) = (1.5f64, -2.0f64);
    let hist = m.cycle_history(Vector2::new(xd, yd), theta, phi, Vector2::new(xdd, ydd));

    // Sample j = 0 of N_τ = 4: τ = T/8, in the half-stroke moving along +e_s.
    let omega = 2.0 * PI * f_hz;
    let tau = 1.0 / f_hz / 8.0;
    let r = r_len / 2.0; // the single strip's midpoint
    let dr = r_len;
    let c = 4.0 * cbar / PI; // elliptic chord at mid-span
    let phi_w_dot = phi * omega * (omega * tau).cos();
    let phi_w_ddot = -phi * omega * omega * (omega * tau).sin();
    let alpha_p = a0 * (omega * tau).cos();
    let alpha_p_dot = -a0 * omega * (omega * tau).sin();
    let alpha_p_ddot = -a0 * omega * omega * (omega * tau).cos();
    let v_t = r * phi_w_dot; // eq. (9)
    let v_r = -(0.75 - 0.25) * c * alpha_p_dot; // eq. (10), sign of docs/model.md §3.1
    let us = v_t + v_r * alpha_p.cos() + xd * theta.cos() - yd * theta.sin();
    let un = v_r * alpha_p.sin() - xd * theta.sin() - yd * theta.cos();
    assert!(us > 0.0);
    let v2 = us * us + un * un; // eq. (11)
    let alpha_re = (un / us).atan(); // eq. (12)
    let alpha_e = (PI / 2.0 - alpha_p + alpha_re).to_degrees(); // docs/model.md §3.2
    let cl = 0.225 + 1.58 * (2.13 * alpha_e - 7.2).to_radians().sin(); // eq. (15)
    let cd = 1.92 - 1.55 * (2.04 * alpha_e - 9.82).to_radians().cos(); // eq. (16)
    let dl = 0.5 * rho * c * v2 * cl * dr; // eq. (13)
    let dd = 0.5 * rho * c * v2 * cd * dr; // eq. (14)
    let dp = dl * (theta + alpha_re).sin() - dd * (theta + alpha_re).cos(); // eq. (17)
    let dh = dl * (theta + alpha_re).cos() + dd * (theta + alpha_re).sin(); // eq. (18)
    // Added mass, eqs. (21)–(24) with the completed eq. (22).
    let vn_dot = r * phi_w_ddot * alpha_p.cos() - 0.5 * c * alpha_p_ddot
        + (xdd * theta.cos() - ydd * theta.sin()) * alpha_p.cos()
        - (xdd * theta.sin() + ydd * theta.cos()) * alpha_p.sin();
    let fa = PI / 4.0 * rho * c * c * vn_dot * 1.0 * dr;
    let pa = -fa * (theta + alpha_p).cos();
    let ha = fa * (theta + alpha_p).sin();

    let s = hist[0];
    assert_relative_eq!(s.tau, tau, max_relative = 1e-15);
    let dyn_force = s.lift + s.drag;
    assert_relative_eq!(dyn_force.x, dp, max_relative = 1e-12);
    assert_relative_eq!(dyn_force.y, dh, max_relative = 1e-12);
    assert_relative_eq!(s.added_mass.x, pa, max_relative = 1e-12);
    assert_relative_eq!(s.added_mass.y, ha, max_relative = 1e-12);
    // The lift component alone, along (sin, cos)(θ + α_RE).
    assert_relative_eq!(
        s.lift.x,
        dl * (theta + alpha_re).sin(),
        max_relative = 1e-12
    );
    // The cycle average is the mean of the instants, and splits as F_wing + M_a a.
    let mean: Vector2<f64> = hist
        .iter()
        .map(|h| h.lift + h.drag + h.added_mass)
        .sum::<Vector2<f64>>()
        / hist.len() as f64;
    let split = m.wing_force(Vector2::new(xd, yd), theta, phi)
        + m.added_mass_matrix(theta) * Vector2::new(xdd, ydd);
    assert_relative_eq!(mean.x, split.x, max_relative = 1e-12);
    assert_relative_eq!(mean.y, split.y, max_relative = 1e-12);
    // The aerodynamic power is minus the mean over the instants of the force on the strip
    // (dynamic pressure and added mass) times the strip's velocity relative to the body,
    // w = V_t e_s + V_r n̂_c with n̂_c = cos α' e_s + sin α' e_n (world e_s = (cos θ,
    // −sin θ), e_n = (−sin θ, −cos θ)).
    let (e_s, e_n) = (
        Vector2::new(theta.cos(), -theta.sin()),
        Vector2::new(-theta.sin(), -theta.cos()),
    );
    let by_hand = -hist
        .iter()
        .map(|h| {
            let x = omega * h.tau;
            let alpha_p = a0 * x.cos();
            let v_t = r * phi * omega * x.cos();
            let v_r = -(0.75 - 0.25) * c * (-a0 * omega * x.sin());
            let w = e_s * (v_t + v_r * alpha_p.cos()) + e_n * (v_r * alpha_p.sin());
            (h.lift + h.drag + h.added_mass).dot(&w)
        })
        .sum::<f64>()
        / hist.len() as f64;
    let power = m.power(Vector2::new(xd, yd), theta, phi, Vector2::new(xdd, ydd));
    assert_relative_eq!(power, by_hand, max_relative = 1e-12);
}

/// The translational dynamic-pressure scale, mean over the cycle of Σ c r² Δr (r φ̇_w / r)²:
/// for the sinusoid the midpoint mean of cos² is exactly ½ (N_τ a multiple of 4), so it is
/// (φω)²/2 · Σ c_i r_i² Δr_i; and it grows as the fourth power of the wing's size.
#[test]
fn translational_scale_is_the_mean_of_c_r2_u2() {
    let m = model();
    let phi = 1.3;
    let omega = 2.0 * PI * 202.0;
    let sum: f64 = m
        .strips()
        .iter()
        .map(|s| s.chord * s.r * s.r * s.width)
        .sum();
    let expected = (phi * omega).powi(2) / 2.0 * sum;
    assert_relative_eq!(
        m.mean_translational_scale(phi),
        expected,
        max_relative = 1e-13
    );
    for k in [0.5, 2.0] {
        let big = Elliptic::new(2.5e-3 * k, 0.8e-3 * k).unwrap();
        let scaled = BladeElement::new(&kin(), &big, AeroParams::default(), 64).unwrap();
        assert_relative_eq!(
            scaled.mean_translational_scale(phi),
            k.powi(4) * m.mean_translational_scale(phi),
            max_relative = 1e-12
        );
    }
}

/// Signs at (near) the hover trim, φ ≈ 97° (docs/model.md §8): more amplitude lifts more,
/// positive θ pushes forward, and the flapping wings damp the body's motion.
#[test]
fn signs_near_hover() {
    let m = model();
    let phi = 97f64.to_radians();
    let h = 1e-6;
    let f = |vx: f64, vy: f64, th: f64, ph: f64| m.wing_force(Vector2::new(vx, vy), th, ph);
    let d_h_d_phi = (f(0.0, 0.0, 0.0, phi + h).y - f(0.0, 0.0, 0.0, phi - h).y) / (2.0 * h);
    let d_p_d_theta = (f(0.0, 0.0, h, phi).x - f(0.0, 0.0, -h, phi).x) / (2.0 * h);
    let d_p_d_vx = (f(h, 0.0, 0.0, phi).x - f(-h, 0.0, 0.0, phi).x) / (2.0 * h);
    let d_h_d_vy = (f(0.0, h, 0.0, phi).y - f(0.0, -h, 0.0, phi).y) / (2.0 * h);
    assert!(d_h_d_phi > 0.0, "dH/dphi = {d_h_d_phi}");
    assert!(d_p_d_theta > 0.0, "dP/dtheta = {d_p_d_theta}");
    assert!(d_p_d_vx < 0.0, "dP/dvx = {d_p_d_vx}");
    assert!(d_h_d_vy < 0.0, "dH/dvy = {d_h_d_vy}");
    // At θ = 0, v = 0 the force is vertical and of the order of the weight per wing.
    let hover = f(0.0, 0.0, 0.0, phi);
    assert!(hover.y > 0.3 * weight() && hover.y < weight());
}

/// The velocity of a strip moving straight along its leading edge (a = 0) makes no lift,
/// by the tie rule: at φ = 0, v = 0, τ = T/4-like samples the chord is vertical.
#[test]
fn zero_amplitude_makes_no_dynamic_lift_from_translation() {
    let params = AeroParams {
        rotational_velocity: false,
        ..AeroParams::default()
    };
    let m = BladeElement::with_coefficients(&kin(), &wing(), params, 64, Dickinson).unwrap();
    let hist = m.cycle_history(Vector2::zeros(), 0.0, 0.0, Vector2::zeros());
    for s in hist {
        assert_eq!(s.lift, Vector2::zeros());
        assert_eq!(s.drag, Vector2::zeros());
    }
}

/// Quadrature convergence: N_τ = 64 against 4096 and N_r = 20 against 400, at hover
/// and in forward flight. The bounds are the measured differences with a margin.
#[test]
fn quadrature_convergence() {
    let cases = [
        (Vector2::zeros(), 0.0, 97f64.to_radians()),
        (Vector2::new(0.5, 0.2), 0.3, 1.2),
    ];
    for (v, th, phi) in cases {
        let base = model().wing_force(v, th, phi);
        let fine_tau = model_with(AeroParams::default(), 4096).wing_force(v, th, phi);
        let fine_span = model_with(
            AeroParams {
                n_span: 400,
                ..AeroParams::default()
            },
            64,
        )
        .wing_force(v, th, phi);
        let rel_tau = (base - fine_tau).norm() / fine_tau.norm();
        let rel_span = (base - fine_span).norm() / fine_span.norm();
        println!(
            "v = {v:?}, θ = {th}, φ = {phi}: N_τ 64 vs 4096: {rel_tau:.3e}; N_r 20 vs 400: {rel_span:.3e}"
        );
        assert!(rel_tau < 2e-5, "N_τ convergence {rel_tau:e}");
        assert!(rel_span < 8e-3, "N_r convergence {rel_span:e}");
    }
}

#[test]
fn invalid_parameters_are_errors() {
    let bad = |p: AeroParams| BladeElement::new(&kin(), &wing(), p, 64).unwrap_err();
    assert!(matches!(
        bad(AeroParams {
            density: 0.0,
            ..Default::default()
        }),
        BemError::Parameter { .. }
    ));
    assert!(matches!(
        bad(AeroParams {
            density: f64::NAN,
            ..Default::default()
        }),
        BemError::Parameter { .. }
    ));
    assert!(matches!(
        bad(AeroParams {
            n_span: 0,
            ..Default::default()
        }),
        BemError::Strips { .. }
    ));
    assert!(matches!(
        bad(AeroParams {
            action_point: 1.5,
            ..Default::default()
        }),
        BemError::Parameter { .. }
    ));
    assert!(BladeElement::new(&kin(), &wing(), AeroParams::default(), 66).is_err());
}

/// The aerodynamic power of a flapping wing in still air is positive (the wing works on
/// the air) and, with the pitching velocity and the added mass off, scales exactly as φ³
/// (every velocity scales as φ and the angles of attack do not change, so force × velocity
/// scales as φ²·φ). It agrees with the drag work computed from the cycle history.
#[test]
fn power_is_positive_and_scales_as_phi_cubed() {
    let plain = model_with(
        AeroParams {
            rotational_velocity: false,
            added_mass: false,
            ..AeroParams::default()
        },
        64,
    );
    let (p1, p2) = (
        plain.power(Vector2::zeros(), 0.0, 0.5, Vector2::zeros()),
        plain.power(Vector2::zeros(), 0.0, 1.0, Vector2::zeros()),
    );
    assert!(p1 > 0.0);
    assert_relative_eq!(p2 / p1, 8.0, max_relative = 1e-12);
    let full = model();
    let p = full.aerodynamic_power(Vector2::zeros(), 0.0, 1.7, Vector2::zeros());
    assert!(p.unwrap() > 0.0, "{p:?}");
    // Tilting the stroke plane with the body at rest changes nothing (the power is a
    // scalar of the wing's motion relative to the air).
    let tilted = full.power(Vector2::zeros(), 0.3, 1.7, Vector2::zeros());
    assert_relative_eq!(tilted, p.unwrap(), max_relative = 1e-12);
}

/// Richardson extrapolation of central differences of `f` at `x` in direction `k` (steps
/// h, h/2, h/4, h/8 with h = 1e-5: small enough not to straddle the lift jumps of
/// docs/model.md §3.2 at the conditions below).
fn richardson(f: &dyn Fn([f64; 4]) -> Vector2<f64>, x: [f64; 4], k: usize) -> Vector2<f64> {
    let central = |h: f64| {
        let (mut p, mut m) = (x, x);
        p[k] += h;
        m[k] -= h;
        (f(p) - f(m)) / (p[k] - m[k])
    };
    let mut t: Vec<Vector2<f64>> = (0..4).map(|l| central(1e-5 / f64::from(1 << l))).collect();
    for level in 1..4 {
        let factor = 4f64.powi(level);
        for l in (level as usize..4).rev() {
            t[l] = t[l] + (t[l] - t[l - 1]) / (factor - 1.0);
        }
    }
    t[3]
}

/// Conditions for the derivative tests: hover, slow and fast flight in every quadrant,
/// tilted stroke planes.
const CONDITIONS: [[f64; 4]; 6] = [
    [0.0, 0.0, 0.0, 1.69],
    [0.3, 0.1, 0.2, 1.8],
    [-0.5, 0.4, -0.3, 1.2],
    [1.2, -0.3, 0.6, 2.2],
    [0.05, -0.8, 0.0, 0.9],
    [-1.5, -1.0, -1.0, 2.8],
];

#[test]
fn exact_derivatives_match_richardson_and_keep_the_force_bits() {
    let m = model();
    let f = |z: [f64; 4]| m.wing_force(Vector2::new(z[0], z[1]), z[2], z[3]);
    for z in CONDITIONS {
        let jac = m
            .wing_force_jacobian(Vector2::new(z[0], z[1]), z[2], z[3])
            .unwrap();
        // The real part of the dual evaluation is the scalar kernel's force, bit for bit.
        assert_eq!(jac.force, f(z), "at {z:?}");
        let scale = (0..4)
            .map(|k| richardson(&f, z, k).abs().max())
            .fold(0.0, f64::max);
        for k in 0..4 {
            let r = richardson(&f, z, k);
            let d = jac.d_force.column(k).into_owned();
            let err = (d - r).abs().max() / scale;
            assert!(
                err < 1e-7,
                "at {z:?}, direction {k}: {d:?} vs {r:?} ({err:e})"
            );
        }
    }
}

#[test]
fn added_mass_derivative_and_coefficient_slopes_are_exact() {
    let m = model();
    for theta in [-1.2, -0.3, 0.0, 0.4, 1.5] {
        let h = 1e-5;
        let fd = (m.added_mass_matrix(theta + h) - m.added_mass_matrix(theta - h)) / (2.0 * h);
        let d = m.wing_force_jacobian(Vector2::zeros(), theta, 1.0).unwrap();
        let err = (d.d_added_mass_d_theta - fd).abs().max() / fd.abs().max();
        assert!(err < 1e-8, "theta {theta}: {err:e}");
    }
    let c = Dickinson;
    for a in [0.0, 0.3, 0.8, 1.2, 1.5] {
        let h = 1e-6;
        let dl = (c.lift(a + h) - c.lift(a - h)) / (2.0 * h);
        let dd = (c.drag(a + h) - c.drag(a - h)) / (2.0 * h);
        assert_relative_eq!(c.lift_slope(a).unwrap(), dl, max_relative = 1e-8);
        assert_relative_eq!(
            c.drag_slope(a).unwrap(),
            dd,
            max_relative = 1e-8,
            epsilon = 1e-9
        );
    }
    // Coefficients without slopes have no exact derivatives.
    let no =
        BladeElement::with_coefficients(&kin(), &wing(), AeroParams::default(), 64, NoPressure)
            .unwrap();
    assert!(no.wing_force_jacobian(Vector2::zeros(), 0.0, 1.0).is_none());
    // The fast kernel delegates to its scalar model.
    let fast = FastBladeElement::from_scalar(model());
    let (v, th, ph) = (Vector2::new(0.4, -0.2), 0.3, 1.7);
    assert_eq!(
        fast.wing_force_jacobian(v, th, ph),
        m.wing_force_jacobian(v, th, ph)
    );
}

/// The model variants of docs/model.md §9.9.
mod variants {
    use super::*;
    use vinsect_kinematics::{Fourier, RotationTiming};

    fn with(params: AeroParams, kinematics: &dyn WingKinematics) -> BladeElement {
        BladeElement::new(kinematics, &wing(), params, 64).unwrap()
    }

    fn momentum() -> AeroParams {
        AeroParams {
            added_mass_form: AddedMassForm::Momentum,
            ..AeroParams::default()
        }
    }

    /// Mean added-mass force over the cycle (world, N) and the largest instantaneous one.
    fn added_mass_mean_and_peak(
        m: &BladeElement,
        v: Vector2<f64>,
        theta: f64,
        phi: f64,
    ) -> (Vector2<f64>, f64) {
        let h = m.cycle_history(v, theta, phi, Vector2::zeros());
        let mean = h.iter().map(|f| f.added_mass).sum::<Vector2<f64>>() / h.len() as f64;
        let peak = h.iter().map(|f| f.added_mass.norm()).fold(0.0, f64::max);
        (mean, peak)
    }

    /// docs/model.md §9.9: −d/dt of a periodic momentum has no mean, for any rigid periodic
    /// motion (here the paper's, a rotation-timing and a three-harmonic Fourier beat) at
    /// zero — and at any constant — body velocity, whereas the paper's form keeps its
    /// artefact (§12.2).
    #[test]
    fn momentum_added_mass_has_no_mean_force() {
        let fourier = Fourier::new(
            202.0,
            vec![0.1, 0.0, -0.05],
            vec![0.9, 0.0, 0.08],
            0.05,
            vec![0.8, 0.0, 0.1],
            vec![0.05, 0.02],
        )
        .unwrap();
        let timing = RotationTiming::new(202.0, 55f64.to_radians(), 0.12, 0.06).unwrap();
        let beats: [&dyn WingKinematics; 3] = [&kin(), &timing, &fourier];
        for k in beats {
            // 256 samples: the midpoint rule integrates a derivative of a periodic function
            // to zero up to its aliased harmonics (multiples of N_τ), which for the sharp
            // flip of the rotation-timing beat are ≈ 1e-11 of the peak at N_τ = 64.
            let m = BladeElement::new(k, &wing(), momentum(), 256).unwrap();
            for (v, theta, phi) in [
                (Vector2::zeros(), 0.0, 1.69),
                (Vector2::zeros(), 0.4, 0.7),
                (Vector2::new(0.5, -0.3), -0.2, 1.2),
            ] {
                let (mean, peak) = added_mass_mean_and_peak(&m, v, theta, phi);
                assert!(
                    mean.norm() < 1e-13 * peak,
                    "mean {mean:?} against peak {peak:e}"
                );
            }
            let paper = with(AeroParams::default(), k);
            let (mean, peak) = added_mass_mean_and_peak(&paper, Vector2::zeros(), 0.0, 1.69);
            assert!(mean.norm() > 1e-3 * peak, "the paper's artefact: {mean:?}");
        }
        // The body-acceleration part is the same in both forms.
        let (a, b) = (with(momentum(), &kin()), model());
        assert_eq!(a.added_mass_matrix(0.3), b.added_mass_matrix(0.3));
    }

    /// The momentum form's instantaneous force is −dP/dt of P = Σ m_a v_n n̂_c: its
    /// integral over part of the beat is P(τ₀) − P(τ₁), checked by fine sampling.
    #[test]
    fn momentum_added_mass_is_minus_the_momentum_rate() {
        let k = kin();
        let fine = BladeElement::new(&k, &wing(), momentum(), 4096).unwrap();
        let phi = 1.3;
        let h = fine.cycle_history(Vector2::zeros(), 0.0, phi, Vector2::zeros());
        // The stroke-normal (world −y at θ = 0) component over the first quarter beat.
        let t = k.period();
        let quarter: f64 = h[..1024].iter().map(|f| f.added_mass.y).sum::<f64>() * t / 4096.0;
        // P_y = Σ m v_n · (−sin α'), v_n = r φ ṡ cos α' − d α̇'.
        let p_y = |tau: f64| {
            let s = k.sample(tau);
            let (m1, l1) = (fine.added_mass_moment, fine.added_mass_lever);
            -(phi * s.stroke_rate * s.feather.cos() * m1 - l1 * s.feather_rate) * s.feather.sin()
        };
        let expected = -(p_y(t / 4.0) - p_y(0.0));
        assert_relative_eq!(quarter, expected, max_relative = 1e-5);
    }

    /// The same with the body moving (constant velocity, tilted stroke plane): the
    /// momentum Σ m v_n n̂_c includes the body's normal velocity v·n̂_c, which turns with
    /// the wing, so over a quarter beat ∫F dt = −ΔP in both components.
    #[test]
    fn momentum_added_mass_counts_the_body_velocity() {
        let k = kin();
        let fine = BladeElement::new(&k, &wing(), momentum(), 4096).unwrap();
        let (phi, theta) = (1.3, 0.3);
        let v = Vector2::new(0.4, -0.3);
        let h = fine.cycle_history(v, theta, phi, Vector2::zeros());
        let t = k.period();
        let quarter: Vector2<f64> =
            h[..1024].iter().map(|f| f.added_mass).sum::<Vector2<f64>>() * t / 4096.0;
        let frame = StrokeFrame::new(theta);
        let (v_s, v_n) = frame.to_stroke(v);
        let wing_momentum = |tau: f64| {
            let s = k.sample(tau);
            let (ca, sa) = (s.feather.cos(), s.feather.sin());
            let (m0, m1, l1) = (
                fine.added_mass_total,
                fine.added_mass_moment,
                fine.added_mass_lever,
            );
            let total =
                phi * s.stroke_rate * ca * m1 - l1 * s.feather_rate + (v_s * ca + v_n * sa) * m0;
            frame.to_world(total * ca, total * sa)
        };
        let expected = -(wing_momentum(t / 4.0) - wing_momentum(0.0));
        // The body's share alone is comparable: a wrong sign of it would show.
        let still = fine.cycle_history(Vector2::zeros(), theta, phi, Vector2::zeros());
        let still_quarter: Vector2<f64> = still[..1024]
            .iter()
            .map(|f| f.added_mass)
            .sum::<Vector2<f64>>()
            * t
            / 4096.0;
        assert!((quarter - still_quarter).norm() > 0.1 * quarter.norm());
        assert_relative_eq!(quarter.x, expected.x, max_relative = 1e-5);
        assert_relative_eq!(quarter.y, expected.y, max_relative = 1e-5);
    }

    /// Sane & Dickinson's rotational force is π(0.75 − x_r) ρ |u| α̇' c² Δr along n̂_c:
    /// one strip at one instant by hand, and it vanishes without rotation.
    #[test]
    fn sane_dickinson_rotational_force_by_hand() {
        let params = AeroParams {
            rotational_velocity: false,
            rotational_force: true,
            added_mass: false,
            ..AeroParams::default()
        };
        let rot = with(params, &kin());
        let plain = with(
            AeroParams {
                rotational_velocity: false,
                added_mass: false,
                ..AeroParams::default()
            },
            &kin(),
        );
        let phi = 1.2;
        let (a, b) = (
            rot.cycle_history(Vector2::zeros(), 0.0, phi, Vector2::zeros()),
            plain.cycle_history(Vector2::zeros(), 0.0, phi, Vector2::zeros()),
        );
        let row = &rot.table().rows()[5];
        let expected: Vector2<f64> = rot
            .strips()
            .iter()
            .map(|s| {
                let speed = (phi * s.r * row.sample.stroke_rate).abs();
                let f = PI
                    * 0.5
                    * 1.184
                    * s.chord
                    * s.chord
                    * s.width
                    * speed
                    * row.sample.feather_rate;
                // n̂_c in world components at θ = 0: (cos α', −sin α').
                Vector2::new(f * row.cos_feather, -f * row.sin_feather)
            })
            .sum();
        let got = a[5].lift - b[5].lift;
        assert_relative_eq!(got, expected, max_relative = 1e-10);
        // Its vertical force over the beat at hover, per sample.
        let extra = |k: &dyn WingKinematics| -> (f64, f64) {
            let on = with(params, k).cycle_history(Vector2::zeros(), 0.0, phi, Vector2::zeros());
            let off = with(
                AeroParams {
                    rotational_velocity: false,
                    added_mass: false,
                    ..AeroParams::default()
                },
                k,
            )
            .cycle_history(Vector2::zeros(), 0.0, phi, Vector2::zeros());
            let d: Vec<f64> = on
                .iter()
                .zip(&off)
                .map(|(x, y)| x.lift.y - y.lift.y)
                .collect();
            let peak = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            (d.iter().sum::<f64>() / d.len() as f64, peak)
        };
        // Symmetric rotation (the paper's cosine): no mean vertical force. α̇' keeps its sign
        // through a reversal while the stroke-normal part of n̂_c changes sign with α', and
        // |u| is symmetric about the reversal, so the force before it cancels the force
        // after it.
        let (mean, peak) = extra(&kin());
        assert!(peak > 0.0 && mean.abs() < 1e-12 * peak, "{mean} of {peak}");
        // Advanced rotation (the flip before the reversal) adds lift, delayed takes it away
        // (the sign of Sane and Dickinson's rotational circulation).
        let timing = |phase| RotationTiming::new(202.0, 55f64.to_radians(), 0.1, phase).unwrap();
        let (advanced, peak) = extra(&timing(0.05));
        let (delayed, _) = extra(&timing(-0.05));
        assert!(advanced > 0.05 * peak, "{advanced} of {peak}");
        assert!(delayed < -0.05 * peak, "{delayed} of {peak}");
    }

    /// The revolving geometry changes nothing at hover along the stroke normal, and at
    /// φ → 0 (cos φ_w → 1) it is the translating model.
    #[test]
    fn revolving_geometry_limits() {
        let rev = with(
            AeroParams {
                geometry: Geometry::Revolving,
                ..AeroParams::default()
            },
            &kin(),
        );
        let m = model();
        let f0 = m.wing_force(Vector2::zeros(), 0.0, 1.69);
        let f1 = rev.wing_force(Vector2::zeros(), 0.0, 1.69);
        assert_relative_eq!(f0.y, f1.y, max_relative = 1e-14);
        assert!(f1.x.abs() < 1e-12 * f1.y.abs());
        let v = Vector2::new(0.3, 0.1);
        let (a, b) = (m.wing_force(v, 0.1, 1e-4), rev.wing_force(v, 0.1, 1e-4));
        assert_relative_eq!(a, b, max_relative = 1e-7);
        // The forward damping at hover is smaller (docs/model.md §12.1 estimates ≈ ½).
        let d = |mm: &BladeElement| {
            let h = 1e-4;
            (mm.wing_force(Vector2::new(h, 0.0), 0.0, 1.69).x
                - mm.wing_force(Vector2::new(-h, 0.0), 0.0, 1.69).x)
                / (2.0 * h)
        };
        let ratio = d(&rev) / d(&m);
        assert!(ratio > 0.2 && ratio < 0.8, "{ratio}");
    }

    /// Exact derivatives (forward-mode AD) for every variant, against Richardson
    /// extrapolation, and the force bits of the scalar kernel.
    #[test]
    fn every_variant_has_exact_derivatives() {
        let variants = [
            momentum(),
            AeroParams {
                rotational_velocity: false,
                rotational_force: true,
                ..AeroParams::default()
            },
            AeroParams {
                geometry: Geometry::Revolving,
                ..momentum()
            },
        ];
        for params in variants {
            let m = with(params, &kin());
            check_jacobian(&m);
        }
        let wang =
            BladeElement::with_coefficients(&kin(), &wing(), AeroParams::default(), 64, Wang2004)
                .unwrap();
        check_jacobian(&wang);
    }

    fn check_jacobian<C: ForceCoefficients>(m: &BladeElement<C>) {
        let f = |z: [f64; 4]| m.wing_force(Vector2::new(z[0], z[1]), z[2], z[3]);
        for z in CONDITIONS {
            let jac = m
                .wing_force_jacobian(Vector2::new(z[0], z[1]), z[2], z[3])
                .unwrap();
            assert_eq!(jac.force, f(z));
            let scale = (0..4)
                .map(|k| richardson(&f, z, k).abs().max())
                .fold(0.0, f64::max);
            for k in 0..4 {
                let err = (jac.d_force.column(k).into_owned() - richardson(&f, z, k))
                    .abs()
                    .max()
                    / scale;
                assert!(
                    err < 1e-7,
                    "{:?} at {z:?}, direction {k}: {err:e}",
                    m.params()
                );
            }
        }
    }

    /// The fast kernel: any kinematics and either added-mass form in its vectorised path
    /// (to 1e-12 of the scalar kernel); the revolving geometry and the rotational force
    /// through the scalar kernel (the same bits).
    #[test]
    fn fast_kernel_covers_or_delegates() {
        let timing = RotationTiming::new(202.0, 55f64.to_radians(), 0.12, 0.06).unwrap();
        let (v, th, ph) = (Vector2::new(0.4, -0.2), 0.3, 1.7);
        for (params, k) in [
            (momentum(), &kin() as &dyn WingKinematics),
            (AeroParams::default(), &timing),
        ] {
            let m = with(params, k);
            assert!(FastBladeElement::supports(&params));
            let fast = FastBladeElement::from_scalar(m.clone());
            assert_relative_eq!(
                fast.wing_force(v, th, ph),
                m.wing_force(v, th, ph),
                max_relative = 1e-12
            );
        }
        for params in [
            AeroParams {
                geometry: Geometry::Revolving,
                ..AeroParams::default()
            },
            AeroParams {
                rotational_velocity: false,
                rotational_force: true,
                ..AeroParams::default()
            },
        ] {
            let m = with(params, &kin());
            assert!(!FastBladeElement::supports(&params));
            let fast = Kernel::Fast.evaluate(m.clone());
            assert_eq!(fast.wing_force(v, th, ph), m.wing_force(v, th, ph));
        }
    }

    /// Wang et al. (2004) and a tabulated fit: closed-form values and slopes; a table of
    /// Dickinson's fit at 1° steps gives its forces to the interpolation error.
    #[test]
    fn coefficient_variants() {
        let w = Wang2004;
        assert_relative_eq!(w.lift(PI / 4.0), 1.2);
        assert_relative_eq!(w.drag(PI / 2.0), 2.4);
        assert_relative_eq!(w.drag(0.0), 0.4);
        let rows: Vec<(f64, f64, f64)> = (0..=90)
            .map(|d| {
                let a = f64::from(d).to_radians();
                (a, Dickinson.lift(a), Dickinson.drag(a))
            })
            .collect();
        let t = TabulatedCoefficients::new(&rows).unwrap();
        let tab =
            BladeElement::with_coefficients(&kin(), &wing(), AeroParams::default(), 64, t).unwrap();
        let (a, b) = (
            tab.wing_force(Vector2::zeros(), 0.0, 1.69),
            model().wing_force(Vector2::zeros(), 0.0, 1.69),
        );
        assert_relative_eq!(a.y, b.y, max_relative = 1e-3);
        assert!(TabulatedCoefficients::new(&rows[..1]).is_err());
        assert_eq!(TabulatedCoefficients::new(&rows[1..]).unwrap_err().0, 0);
        let mut bad = rows.clone();
        bad[10].0 = bad[9].0;
        assert_eq!(TabulatedCoefficients::new(&bad).unwrap_err().0, 10);
    }
}
