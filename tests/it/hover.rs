//! The hover linearisation (docs/model.md §5.2) against Richardson extrapolation, and its signs.

use vinsect_lqr::LinearizeOptions;
use vinsect_scenario::{build, hover};

use crate::common::preset;

fn norm(m: &faer::Mat<f64>) -> f64 {
    m.norm_l2()
}

/// Central differences with the configured step agree with Richardson extrapolation
/// (steps 1e-5 … 1.25e-6, small enough not to straddle the lift jumps) to 1e-6 relative.
#[test]
fn linearisation_matches_richardson() {
    let config = preset("paper-point-to-point");
    let insect = build::insect(&config).unwrap();
    let trim = vinsect_dynamics::hover_trim(&insect, 0.0, std::f64::consts::PI).unwrap();
    let (a, b) = hover::linearize_hover(&insect, &trim, &LinearizeOptions::central(1e-6)).unwrap();
    let (ar, br) =
        hover::linearize_hover(&insect, &trim, &LinearizeOptions::richardson(1e-5, 4)).unwrap();
    let ea = norm(&(&a - &ar)) / norm(&ar);
    let eb = norm(&(&b - &br)) / norm(&br);
    println!("relative error of central differences: A {ea:.2e}, B {eb:.2e}");
    assert!(ea < 1e-6 && eb < 1e-6, "A {ea:e}, B {eb:e}");
    // Entry by entry on the physically meaningful entries too.
    for (i, j) in [(1, 1), (3, 3)] {
        assert!(((a[(i, j)] - ar[(i, j)]) / ar[(i, j)]).abs() < 1e-6);
    }
    for (i, j) in [(1, 1), (3, 0)] {
        assert!(((b[(i, j)] - br[(i, j)]) / br[(i, j)]).abs() < 1e-6);
    }
}

/// Signs of the hover model: the wings damp the body in both directions, more amplitude
/// accelerates up, positive θ accelerates forward; the kinematic rows are exact.
#[test]
fn hover_model_signs_and_structure() {
    let config = preset("paper-point-to-point");
    let insect = build::insect(&config).unwrap();
    let d = hover::design(&config, &insect).unwrap();
    let (a, b) = (&d.a, &d.b);
    assert!(a[(1, 1)] < 0.0, "d(ydd)/d(yd) = {}", a[(1, 1)]);
    assert!(a[(3, 3)] < 0.0, "d(xdd)/d(xd) = {}", a[(3, 3)]);
    assert!(b[(1, 1)] > 0.0, "d(ydd)/d(phi) = {}", b[(1, 1)]);
    assert!(b[(3, 0)] > 0.0, "d(xdd)/d(theta) = {}", b[(3, 0)]);
    assert_eq!((a[(0, 1)], a[(2, 3)]), (1.0, 1.0));
    for (i, j) in [
        (0, 0),
        (0, 2),
        (0, 3),
        (1, 0),
        (1, 2),
        (2, 0),
        (2, 1),
        (2, 2),
        (3, 0),
        (3, 2),
    ] {
        assert_eq!(a[(i, j)], 0.0, "A[{i}][{j}]");
    }
    // By the mirror symmetry the couplings are tiny against the diagonal terms.
    assert!(a[(1, 3)].abs() < 1e-6 * a[(1, 1)].abs() && b[(1, 0)].abs() < 1e-6 * b[(1, 1)].abs());
    // The regulator: a small residual and a stable closed loop.
    assert!(d.care.residual < 1e-12);
    assert!(d.care.closed_loop_eigenvalues.iter().all(|e| e[0] < 0.0));
}

/// Bryson's rule (`control.bryson_max`, docs/model.md): Q = diag(1/x_max²) on the state in
/// m and m/s, R = diag(1/u_max²) on the inputs in radians, the limits given in degrees.
#[test]
fn brysons_rule_weights_each_by_its_inverse_square_in_si() {
    let mut config = preset("paper-point-to-point");
    let max = [0.02, 0.1, 0.03, 0.2, 10.0, 30.0];
    config.control.bryson_max = Some(max);
    let (q, r) = hover::weights(&config);
    for i in 0..4 {
        for j in 0..4 {
            let expected = if i == j { 1.0 / (max[i] * max[i]) } else { 0.0 };
            assert!(
                (q[(i, j)] - expected).abs() <= 1e-15 * expected.abs(),
                "Q[{i},{j}]"
            );
        }
    }
    for (i, deg) in [(0, 10.0f64), (1, 30.0f64)] {
        let rad = deg * std::f64::consts::PI / 180.0;
        let expected = 1.0 / (rad * rad);
        assert!(
            (r[(i, i)] - expected).abs() <= 1e-14 * expected,
            "R[{i},{i}] = {}",
            r[(i, i)]
        );
    }
    assert_eq!((r[(0, 1)], r[(1, 0)]), (0.0, 0.0));
    // A tighter limit on θ costs θ more: the gains of θ (K's first row) shrink.
    let k_of = |theta_max: f64| {
        let mut c = config.clone();
        c.control.bryson_max = Some([0.02, 0.1, 0.03, 0.2, theta_max, 30.0]);
        let insect = build::insect(&c).unwrap();
        let k = hover::design(&c, &insect).unwrap().care.k;
        (0..4).map(|j| k[(0, j)] * k[(0, j)]).sum::<f64>().sqrt()
    };
    assert!(k_of(5.0) < k_of(20.0));
}
