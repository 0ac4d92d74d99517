//! Tests of the body dynamics against exact solutions and of the hover trim.

use super::*;
use approx::assert_relative_eq;
use std::f64::consts::PI;
use vinsect_bem::{AeroParams, BladeElement, Elliptic};
use vinsect_kinematics::Sinusoidal;

fn body(mass: f64, drag_coefficient: f64) -> BodyParams {
    BodyParams {
        mass,
        gravity: 9.81,
        density: 1.184,
        drag_coefficient,
        drag_area: PI * 2.5e-3f64.powi(2),
    }
}

fn wings() -> Box<dyn AeroModel> {
    let k = Sinusoidal::new(202.0, 55f64.to_radians()).unwrap();
    let w = Elliptic::new(2.5e-3, 0.8e-3).unwrap();
    Box::new(BladeElement::new(&k, &w, AeroParams::default(), 64).unwrap())
}

fn paper_insect() -> Insect {
    Insect::new(wings(), body(2.0e-6, 1.0)).unwrap()
}

fn fly(
    integrator: &dyn Integrator,
    plant: &dyn Plant,
    s0: State,
    input: Input,
    dt: f64,
    steps: usize,
) -> State {
    let motion = HeldInput { plant, input };
    (0..steps).fold(s0, |s, _| integrator.step(&motion, 0.0, &s, dt))
}

const HOLD: Input = Input {
    theta: 0.0,
    phi: 0.0,
};

/// Free fall in vacuum (no wings, no drag): RK4 integrates the quadratic exactly.
#[test]
fn free_fall_matches_exact_solution() {
    let insect = Insect::new(Box::new(()), body(2.0e-6, 0.0)).unwrap();
    let s0 = State::new(0.1, 2.0, 0.5, 1.0);
    let (dt, n) = (4.95e-3, 400);
    let t = dt * n as f64;
    let s = fly(&Rk4, &insect, s0, HOLD, dt, n);
    assert_relative_eq!(s[0], 0.1 + 0.5 * t, max_relative = 1e-12);
    assert_relative_eq!(s[1], 2.0 + t - 0.5 * 9.81 * t * t, max_relative = 1e-12);
    assert_relative_eq!(s[3], 1.0 - 9.81 * t, max_relative = 1e-12);
    assert_eq!(s[2], 0.5);
}

/// Falling from rest against quadratic body drag: v(t) = −v_t tanh(g t / v_t),
/// y(t) = −(v_t²/g) ln cosh(g t / v_t), v_t = √(2 m g / (ρ S C_f)).
#[test]
fn drag_limited_fall_matches_exact_solution() {
    let b = body(2.0e-6, 1.0);
    let insect = Insect::new(Box::new(()), b).unwrap();
    let vt = (2.0 * b.mass * b.gravity / (b.density * b.drag_area * b.drag_coefficient)).sqrt();
    let (dt, n) = (1e-3, 3000);
    let t = dt * n as f64;
    let s = fly(&Rk4, &insect, State::zeros(), HOLD, dt, n);
    let x = 9.81 * t / vt;
    assert_relative_eq!(s[3], -vt * x.tanh(), max_relative = 1e-9);
    assert_relative_eq!(s[1], -(vt * vt / 9.81) * x.cosh().ln(), max_relative = 1e-9);
    // Long after, the body falls at the terminal velocity.
    let late = fly(&Rk4, &insect, s, HOLD, 1e-2, 2000);
    assert_relative_eq!(late[3], -vt, max_relative = 1e-9);
}

/// Flat-plate-like coefficients with C_L(0) = C_L(90°) = 0: with them the signed lift
/// sgn(sin 2a)·C_L(α_e) = 1.8 sin 2a is smooth in the strip velocity, so the averaged
/// model has no jumps. Dickinson's fit has C_L(0°) = 0.027 and C_L(90°) = 0.101, whose
/// jumps (docs/model.md §3.2) put a floor of ~1e-7 m under the error and blur the order.
struct Smooth;
impl vinsect_bem::ForceCoefficients for Smooth {
    fn lift(&self, a: f64) -> f64 {
        1.8 * (2.0 * a).sin()
    }
    fn drag(&self, a: f64) -> f64 {
        1.92 - 1.55 * (2.0 * a).cos()
    }
}

fn smooth_insect() -> Insect {
    let k = Sinusoidal::new(202.0, 55f64.to_radians()).unwrap();
    let w = Elliptic::new(2.5e-3, 0.8e-3).unwrap();
    let aero = BladeElement::with_coefficients(&k, &w, AeroParams::default(), 64, Smooth).unwrap();
    Insect::new(Box::new(aero), body(2.0e-6, 1.0)).unwrap()
}

/// Observed order of convergence over 1 s of flight from errors against a fine reference.
fn order(integrator: &dyn Integrator, insect: &Insect) -> Vec<f64> {
    let input = Input {
        theta: 0.4,
        phi: 1.9,
    };
    let s0 = State::new(0.0, 0.0, 0.3, -0.2);
    let run = |n: usize| fly(integrator, insect, s0, input, 1.0 / n as f64, n);
    let reference = run(5120);
    let errors: Vec<f64> = [10, 20, 40, 80]
        .iter()
        .map(|&n| (run(n) - reference).norm())
        .collect();
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// RK4 shows fourth-order convergence on the averaged (smooth-coefficient) model.
#[test]
fn rk4_is_fourth_order() {
    // Steps of 1/10 s are pre-asymptotic (observed 4.7); from 1/20 s on the order is 4.
    let p = order(&Rk4, &smooth_insect());
    assert!(
        p[1..].iter().all(|p| (3.8..4.3).contains(p)),
        "observed orders {p:?}"
    );
}

/// With Dickinson's coefficients RK4 at the paper's step is accurate to ~1e-7 m over 1 s,
/// the level of the coefficient jumps.
#[test]
fn rk4_accuracy_with_dickinson_coefficients() {
    let insect = paper_insect();
    let input = Input {
        theta: 0.4,
        phi: 1.9,
    };
    let s0 = State::new(0.0, 0.0, 0.3, -0.2);
    let run = |n: usize| fly(&Rk4, &insect, s0, input, 1.0 / n as f64, n);
    let err = (run(202) - run(4040)).norm();
    assert!(err < 1e-6, "error {err:e} m");
}

/// Semi-implicit Euler is first order.
#[test]
fn semi_implicit_euler_is_first_order() {
    let p = order(&SemiImplicitEuler, &smooth_insect());
    assert!(
        p.iter().all(|p| (0.8..1.2).contains(p)),
        "observed orders {p:?}"
    );
}

/// The resolved forces satisfy docs/model.md §4.2: m a = 2 (F_wing + M_a a) − F_body − m g ŷ.
#[test]
fn forces_balance_newton() {
    let insect = paper_insect();
    let v = Vector2::new(0.4, -0.3);
    let input = Input {
        theta: 0.5,
        phi: 1.8,
    };
    let f = insect.forces(v, &input).unwrap();
    let lhs = 2.0e-6 * f.acceleration;
    let rhs = 2.0 * f.wing - f.body_drag + Vector2::new(0.0, -2.0e-6 * 9.81);
    assert_relative_eq!(lhs.x, rhs.x, max_relative = 1e-12);
    assert_relative_eq!(lhs.y, rhs.y, max_relative = 1e-12);
    // The added-mass correction is small (≈0.1 % of the mass) but present.
    let diff = (f.wing - f.wing_quasi_steady).norm() / f.wing.norm();
    assert!(diff > 1e-6 && diff < 1e-2, "added-mass share {diff}");
}

/// Body drag opposes the motion in every quadrant with magnitude ½ρSC_f|v|².
#[test]
fn body_drag_opposes_motion() {
    let b = body(2.0e-6, 1.0);
    for (vx, vy) in [
        (1.0, 0.5),
        (-1.0, 0.5),
        (-1.0, -0.5),
        (1.0, -0.5),
        (0.0, 2.0),
    ] {
        let v = Vector2::new(vx, vy);
        let d = b.drag(v);
        assert_relative_eq!(
            d.dot(&v),
            0.5 * 1.184 * b.drag_area * v.norm().powi(3),
            max_relative = 1e-12
        );
        assert_relative_eq!(d.perp(&v), 0.0, epsilon = 1e-18);
    }
}

#[test]
fn hover_trim_balances_weight() {
    let insect = paper_insect();
    let trim = hover_trim(&insect, 0.0, PI).unwrap();
    let lift = 2.0 * insect.aero().wing_force(Vector2::zeros(), 0.0, trim.phi).y;
    let weight = 2.0e-6 * 9.81;
    assert!(
        ((lift - weight) / weight).abs() < 1e-12,
        "residual {}",
        (lift - weight) / weight
    );
    assert_eq!(trim.theta, 0.0);
    assert!(trim.horizontal_force.abs() < 1e-9 * weight);
    // docs/model.md §8: with the default wing φ̄ ≈ 97°.
    let deg = trim.phi.to_degrees();
    assert!((95.0..99.0).contains(&deg), "phi_bar = {deg}");
    // The smallest root: everything below lifts less than the weight.
    for k in 0..50 {
        let phi = trim.phi * k as f64 / 50.0;
        assert!(2.0 * insect.aero().wing_force(Vector2::zeros(), 0.0, phi).y < weight);
    }
}

#[test]
fn hover_trim_reports_missing_lift() {
    let insect = Insect::new(wings(), body(2.0e-5, 1.0)).unwrap();
    let err = hover_trim(&insect, 0.0, PI / 2.0).unwrap_err();
    let TrimError::TooLittleLift {
        phi_max_deg,
        lift_n,
        weight_n,
        ..
    } = err.clone()
    else {
        panic!("unexpected {err:?}")
    };
    assert_relative_eq!(phi_max_deg, 90.0);
    assert_relative_eq!(weight_n, 2.0e-5 * 9.81);
    assert!(lift_n < weight_n);
    let msg = err.to_string();
    assert!(msg.contains("90 deg") && msg.contains("weight"), "{msg}");
}

/// At a flapping frequency ~1000× the paper's, without added mass (a case found by the
/// property test of arbitrary configurations), the wing only pitches at φ = 0 and the
/// strips' lift averages out, while at φ = 0.001° the feathering lifts ≈ 700 m g. In
/// between, at φ ≈ 1e-12°, where the strips' translation is at the level of rounding, the
/// lift rises in jumps, and the bisection closes on the one that crosses the weight. That
/// is no trim and is reported as one, naming the jump (before: the bracket's end was taken
/// as the trim, and only |2P| there caught it).
#[test]
fn a_lift_jump_across_the_weight_is_no_hover_trim() {
    let k = Sinusoidal::new(196_270.859_460_189_85, 55f64.to_radians()).unwrap();
    let w = Elliptic::new(2.5e-3, 0.8e-3).unwrap();
    let params = AeroParams {
        added_mass: false,
        ..AeroParams::default()
    };
    let wings = Box::new(BladeElement::new(&k, &w, params, 64).unwrap());
    let insect = Insect::new(wings, body(2.0e-6, 1.0)).unwrap();
    let weight = 2.0e-6 * 9.81;
    let err = hover_trim(&insect, 0.0, PI).unwrap_err();
    let TrimError::LiftJump {
        phi_deg,
        below_n,
        above_n,
        weight_n,
    } = err.clone()
    else {
        panic!("unexpected {err:?}")
    };
    assert_relative_eq!(weight_n, weight);
    assert!(
        below_n < weight && above_n > weight,
        "{below_n:e} {above_n:e}"
    );
    // Neither side of the jump is within the tolerance of the weight.
    assert!((below_n - weight).abs() > 1e-9 * weight && (above_n - weight).abs() > 1e-9 * weight);
    assert!((0.0..1e-9).contains(&phi_deg), "{phi_deg:e}");
    let msg = err.to_string();
    assert!(msg.contains("jumps across the weight"), "{msg}");
    // The paper's insect has a root, not a jump, in the same limits.
    assert!(hover_trim(&paper_insect(), 0.0, PI).is_ok());
}

#[test]
fn hover_trim_rejects_bad_limits_and_excess_lift() {
    let insect = paper_insect();
    assert!(matches!(
        hover_trim(&insect, 1.0, 1.0),
        Err(TrimError::Limits { .. })
    ));
    assert!(matches!(
        hover_trim(&insect, 2.5, 3.0),
        Err(TrimError::TooMuchLift { .. })
    ));
}

#[test]
fn invalid_body_is_an_error() {
    assert!(Insect::new(Box::new(()), body(0.0, 1.0)).is_err());
    assert!(Insect::new(Box::new(()), body(f64::NAN, 1.0)).is_err());
    assert!(Insect::new(Box::new(()), body(1e-6, -1.0)).is_err());
}

#[test]
fn step_count_guards_rounding() {
    assert_eq!(step_count(0.99, 4.95e-3), 200);
    assert_eq!(step_count(10.0, 4.95e-3), 2020);
}

mod flight;
