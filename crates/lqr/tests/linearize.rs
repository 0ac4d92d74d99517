//! Linearisation: accuracy against a known Jacobian, the three schemes, and the errors.

mod common;

use common::*;
use faer::{Mat, MatMut};
use vinsect_lqr::{
    DifferenceScheme, Dynamics, FnDynamics, LinearizeOptions, LqrError, linearize, solve_care,
};

/// A smooth nonlinear system with a hand-written Jacobian.
struct Test;

impl Dynamics for Test {
    fn state_dim(&self) -> usize {
        3
    }
    fn input_dim(&self) -> usize {
        2
    }
    fn derivative(&self, x: &[f64], u: &[f64], xd: &mut [f64]) {
        xd[0] = x[1] * x[0].sin() + u[0] * u[0] * x[2];
        xd[1] = (0.3 * x[0]).exp() * x[2].cos() - x[1].powi(3) + u[1];
        xd[2] = x[0] * x[1] * x[2] + (u[0] * u[1]).sin() + 2.0 * u[1];
    }
    fn jacobian(
        &self,
        x: &[f64],
        u: &[f64],
        mut a: MatMut<'_, f64>,
        mut b: MatMut<'_, f64>,
    ) -> bool {
        let e = (0.3 * x[0]).exp();
        let c = (u[0] * u[1]).cos();
        let rows_a = [
            [x[1] * x[0].cos(), x[0].sin(), u[0] * u[0]],
            [0.3 * e * x[2].cos(), -3.0 * x[1] * x[1], -e * x[2].sin()],
            [x[1] * x[2], x[0] * x[2], x[0] * x[1]],
        ];
        let rows_b = [
            [2.0 * u[0] * x[2], 0.0],
            [0.0, 1.0],
            [u[1] * c, u[0] * c + 2.0],
        ];
        for i in 0..3 {
            for j in 0..3 {
                a[(i, j)] = rows_a[i][j];
            }
            for j in 0..2 {
                b[(i, j)] = rows_b[i][j];
            }
        }
        true
    }
}

const X0: [f64; 3] = [0.7, -1.2, 0.4];
const U0: [f64; 2] = [0.9, -0.5];

fn exact() -> (Mat<f64>, Mat<f64>) {
    let lin = linearize(&Test, &X0, &U0, &LinearizeOptions::exact()).unwrap();
    (lin.a, lin.b)
}

/// max |J_ij − J*_ij| / max |J*|.
fn err(j: &Mat<f64>, want: &Mat<f64>) -> f64 {
    (j - want).norm_max() / want.norm_max()
}

#[test]
fn central_differences_meet_the_1e6_bound() {
    let (a, b) = exact();
    for &h in &[1e-7, 1e-6, 1e-5] {
        let lin = linearize(&Test, &X0, &U0, &LinearizeOptions::central(h)).unwrap();
        let (ea, eb) = (err(&lin.a, &a), err(&lin.b, &b));
        assert!(ea < 1e-6 && eb < 1e-6, "h={h:e}: {ea:e} {eb:e}");
    }
    // The default is h = 1e-6, and it is an order of magnitude better than the bound.
    let lin = linearize(&Test, &X0, &U0, &LinearizeOptions::default()).unwrap();
    assert!(err(&lin.a, &a) < 1e-8 && err(&lin.b, &b) < 1e-8);
    // A coarse step is visibly worse (so the test above is not vacuous).
    let lin = linearize(&Test, &X0, &U0, &LinearizeOptions::central(1e-1)).unwrap();
    assert!(err(&lin.a, &a) > 1e-4);
}

#[test]
fn richardson_is_a_reference() {
    let (a, b) = exact();
    let lin = linearize(&Test, &X0, &U0, &LinearizeOptions::richardson(1e-2, 4)).unwrap();
    let (ea, eb) = (err(&lin.a, &a), err(&lin.b, &b));
    assert!(ea < 1e-11 && eb < 1e-11, "{ea:e} {eb:e}");
    // One level is plain central differences, bit for bit.
    let r1 = linearize(&Test, &X0, &U0, &LinearizeOptions::richardson(1e-3, 1)).unwrap();
    let c = linearize(&Test, &X0, &U0, &LinearizeOptions::central(1e-3)).unwrap();
    assert!(r1.a.as_ref() == c.a.as_ref() && r1.b.as_ref() == c.b.as_ref());
    // Central vs Richardson, the comparison the hover test makes.
    let cen = linearize(&Test, &X0, &U0, &LinearizeOptions::default()).unwrap();
    assert!(err(&cen.a, &lin.a) < 1e-6 && err(&cen.b, &lin.b) < 1e-6);
}

#[test]
fn closures_and_large_coordinates() {
    // ẋ = M x + N u + small quadratic term, about a point with a coordinate of 1e4:
    // the step actually represented, (z + h) − (z − h), is used, not 2h.
    let sys = FnDynamics::new(2, 1, |x: &[f64], u: &[f64], xd: &mut [f64]| {
        xd[0] = 2.0 * x[0] - x[1] + 1e-3 * (x[0] - 1e4) * (x[0] - 1e4);
        xd[1] = 0.5 * x[1] + 3.0 * u[0];
    });
    let lin = linearize(&sys, &[1e4, 1.0], &[0.0], &LinearizeOptions::default()).unwrap();
    let want_a = m(&[&[2.0, -1.0], &[0.0, 0.5]]);
    let want_b = m(&[&[0.0], &[3.0]]);
    assert!(err(&lin.a, &want_a) < 1e-6, "{:?}", lin.a);
    assert!(err(&lin.b, &want_b) < 1e-9);
    assert_eq!(sys.state_dim(), 2);
    assert_eq!(sys.input_dim(), 1);
}

/// Linearise an inverted pendulum on a cart at the upright equilibrium and stabilise
/// it: the whole chain for a system that is not an insect.
#[test]
fn pendulum_on_a_cart_end_to_end() {
    // x = (cart position, velocity, angle from upright, angular rate), u = force.
    let (mc, mp, l, g) = (1.0, 0.2, 0.5, 9.81);
    let sys = FnDynamics::new(4, 1, move |x: &[f64], u: &[f64], xd: &mut [f64]| {
        let (s, c) = x[2].sin_cos();
        let d = mc + mp * s * s;
        xd[0] = x[1];
        xd[1] = (u[0] + mp * s * (l * x[3] * x[3] - g * c)) / d;
        xd[2] = x[3];
        xd[3] = (-u[0] * c - mp * l * x[3] * x[3] * c * s + (mc + mp) * g * s) / (l * d);
    });
    let lin = linearize(&sys, &[0.0; 4], &[0.0], &LinearizeOptions::default()).unwrap();
    // Known linearisation at the top.
    let want_a = m(&[
        &[0.0, 1.0, 0.0, 0.0],
        &[0.0, 0.0, -mp * g / mc, 0.0],
        &[0.0, 0.0, 0.0, 1.0],
        &[0.0, 0.0, (mc + mp) * g / (l * mc), 0.0],
    ]);
    let want_b = m(&[&[0.0], &[1.0 / mc], &[0.0], &[-1.0 / (l * mc)]]);
    assert!(err(&lin.a, &want_a) < 1e-8 && err(&lin.b, &want_b) < 1e-8);
    let s = solve_care(
        lin.a.as_ref(),
        lin.b.as_ref(),
        eye(4).as_ref(),
        eye(1).as_ref(),
    )
    .unwrap();
    assert!(spectral_abscissa(&(&lin.a - &lin.b * &s.k)) < 0.0);
    assert!(spectral_abscissa(&lin.a) > 0.0, "the open loop is unstable");
}

#[test]
fn errors() {
    let opts = LinearizeOptions::default();
    let e = linearize(&Test, &[0.0; 2], &U0, &opts).unwrap_err();
    assert_eq!(e.to_string(), "x0 has length 2 but the system has 3 states");
    let e = linearize(&Test, &X0, &[0.0; 3], &opts).unwrap_err();
    assert_eq!(e.to_string(), "u0 has length 3 but the system has 2 inputs");
    let e = linearize(&Test, &[0.0, f64::NAN, 0.0], &U0, &opts).unwrap_err();
    assert!(
        matches!(
            e,
            LqrError::NonFinite {
                matrix: "x0",
                row: 1,
                col: 0,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.to_string(), "x0 has a non-finite entry NaN at (1, 0)");
    for bad in [0.0, -1e-6, f64::INFINITY, f64::NAN] {
        let e = linearize(&Test, &X0, &U0, &LinearizeOptions::central(bad)).unwrap_err();
        assert!(matches!(e, LqrError::InvalidOption(_)), "{e}");
    }
    for levels in [0, 9] {
        let e =
            linearize(&Test, &X0, &U0, &LinearizeOptions::richardson(1e-3, levels)).unwrap_err();
        assert!(matches!(e, LqrError::InvalidOption(_)), "{e}");
    }
    // A derivative that is NaN away from the point.
    let sys = FnDynamics::new(1, 1, |x: &[f64], _u: &[f64], xd: &mut [f64]| {
        xd[0] = if x[0] > 0.0 { f64::NAN } else { x[0] };
    });
    let e = linearize(&sys, &[0.0], &[0.0], &opts).unwrap_err();
    assert!(
        matches!(e, LqrError::NonFiniteDerivative { index: 0, .. }),
        "{e}"
    );
    assert_eq!(
        e.to_string(),
        "the dynamics returned a non-finite derivative: xdot[0] = NaN at x0 + 1e-6 e_0"
    );
    // A dynamics that forgets to write its output is caught too (outputs start as NaN).
    let lazy = FnDynamics::new(2, 0, |_x: &[f64], _u: &[f64], xd: &mut [f64]| xd[0] = 1.0);
    assert!(matches!(
        linearize(&lazy, &[0.0, 0.0], &[], &opts).unwrap_err(),
        LqrError::NonFiniteDerivative { index: 1, .. }
    ));
    // Exact scheme without a Jacobian.
    let e = linearize(&sys, &[0.0], &[0.0], &LinearizeOptions::exact()).unwrap_err();
    assert_eq!(e, LqrError::ExactJacobianUnavailable);
    assert_eq!(LinearizeOptions::exact().scheme, DifferenceScheme::Exact);
    for e in [
        linearize(&Test, &[0.0; 2], &U0, &opts).unwrap_err(),
        LqrError::ExactJacobianUnavailable,
    ] {
        assert!(!e.to_string().ends_with('.'));
    }
}
