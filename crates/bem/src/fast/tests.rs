//! The fast kernel against the scalar one: forces within 1e-12 relative at random
//! conditions and resolutions, the special rules kept exactly, the polynomials within a
//! few ulps of libm, and the same bits on every SIMD width.
#![allow(clippy::float_cmp, reason = "exact values are the property under test")]

use super::vmath::Ctx;
use super::*;
use crate::{Elliptic, ForceCoefficients, Tabulated};
use proptest::prelude::*;
use pulp::Scalar;
use std::f64::consts::FRAC_PI_2;
use vinsect_kinematics::Sinusoidal;

fn kin() -> Sinusoidal {
    Sinusoidal::new(202.0, 55f64.to_radians()).unwrap()
}

fn pair(
    params: AeroParams,
    n_tau: usize,
    planform: &dyn Planform,
) -> (BladeElement, FastBladeElement) {
    let scalar = BladeElement::new(&kin(), planform, params, n_tau).unwrap();
    let fast = FastBladeElement::from_scalar(scalar.clone());
    (scalar, fast)
}

fn elliptic() -> Elliptic {
    Elliptic::new(2.5e-3, 0.8e-3).unwrap()
}

/// max over components of |fast − scalar| / |scalar| (norm of the force vector).
fn relative_difference(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let d = (a - b).abs().max();
    if d == 0.0 { 0.0 } else { d / b.norm() }
}

fn check(
    scalar: &BladeElement,
    fast: &FastBladeElement,
    v: Vector2<f64>,
    theta: f64,
    phi: f64,
) -> Result<(), TestCaseError> {
    let s = scalar.wing_force(v, theta, phi);
    let f = fast.wing_force(v, theta, phi);
    let rel = relative_difference(f, s);
    prop_assert!(
        rel <= 1e-12,
        "fast {f:?} vs scalar {s:?}: {rel:e} relative at v = {v:?}, θ = {theta}, φ = {phi}"
    );
    // The portable path gives the same bits as the vectorised one.
    let p = fast.wing_force_portable(v, theta, phi);
    prop_assert!(p == f, "portable {p:?} vs SIMD {f:?}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Kinematics that are not symmetric in time (advanced or delayed rotation): with
    /// the sinusoid, the midpoint samples pair τ with −τ, under which α̇' changes sign and
    /// φ̇, α' do not, so the cycle average cannot see the sign of the pitching velocity
    /// V_r (a wrong sign in either kernel moved it by 1e-15). Here V_r matters to the
    /// average (checked), so the agreement covers its sign.
    #[test]
    fn fast_agrees_with_scalar_for_asymmetric_rotation(
        phase in prop_oneof![-0.2f64..-0.03, 0.03f64..0.2],
        duration in 0.1f64..0.3,
        theta_deg in -60.0f64..60.0, phi_deg in 30.0f64..170.0, vx in -2.0f64..2.0, vy in -2.0f64..2.0,
    ) {
        let kin = vinsect_kinematics::RotationTiming::new(202.0, 55f64.to_radians(), duration, phase).unwrap();
        let build = |rotational_velocity: bool| {
            let params = AeroParams { rotational_velocity, ..AeroParams::default() };
            BladeElement::new(&kin, &elliptic(), params, 64).unwrap()
        };
        let scalar = build(true);
        let fast = FastBladeElement::from_scalar(scalar.clone());
        let (v, theta, phi) = (Vector2::new(vx, vy), theta_deg.to_radians(), phi_deg.to_radians());
        check(&scalar, &fast, v, theta, phi)?;
        let without = build(false).wing_force(v, theta, phi);
        let with = scalar.wing_force(v, theta, phi);
        prop_assert!(relative_difference(without, with) > 1e-6, "V_r does not matter here: {with:?} vs {without:?}");
    }

    /// The default resolution over the whole flight envelope.
    #[test]
    fn fast_agrees_with_scalar(theta_deg in -90.0f64..90.0, phi_deg in 0.0f64..180.0, vx in -3.0f64..3.0, vy in -3.0f64..3.0) {
        let (s, f) = pair(AeroParams::default(), 64, &elliptic());
        check(&s, &f, Vector2::new(vx, vy), theta_deg.to_radians(), phi_deg.to_radians())?;
    }

    /// Other resolutions (N_τ not a multiple of 8 exercises the padding), switches and
    /// planforms.
    #[test]
    fn fast_agrees_with_scalar_at_any_resolution(
        n_span in 1usize..=80,
        quarter_n_tau in 1usize..=64,
        rotational in any::<bool>(),
        added_mass in any::<bool>(),
        tabulated in any::<bool>(),
        theta_deg in -90.0f64..90.0, phi_deg in 0.0f64..180.0, vx in -3.0f64..3.0, vy in -3.0f64..3.0,
    ) {
        let params = AeroParams { n_span, rotational_velocity: rotational, added_mass, ..AeroParams::default() };
        let table = Tabulated::new(2.5e-3, &[(0.0, 0.1), (0.3, 0.4), (0.8, 0.3), (1.0, 0.0)]).unwrap();
        let planform: &dyn Planform = if tabulated { &table } else { &elliptic() };
        let (s, f) = pair(params, 4 * quarter_n_tau, planform);
        check(&s, &f, Vector2::new(vx, vy), theta_deg.to_radians(), phi_deg.to_radians())?;
    }

    /// Slow flight near hover, where samples come close to the tie rule's cases.
    #[test]
    fn fast_agrees_with_scalar_near_hover(theta_deg in -5.0f64..5.0, phi_deg in 0.0f64..5.0, vx in -1e-3f64..1e-3, vy in -1e-3f64..1e-3) {
        let (s, f) = pair(AeroParams::default(), 64, &elliptic());
        check(&s, &f, Vector2::new(vx, vy), theta_deg.to_radians(), phi_deg.to_radians())?;
    }
}

/// The symmetric and degenerate cases: hover, φ = 0 (every strip on the lift-sign tie),
/// u = 0 (no pitching velocity, no stroke, no body motion).
#[test]
fn special_cases() {
    let (s, f) = pair(AeroParams::default(), 64, &elliptic());
    for (v, theta, phi) in [
        (Vector2::zeros(), 0.0, 96.84f64.to_radians()),
        (Vector2::zeros(), 0.0, 0.0),
        (Vector2::new(1.0, 0.0), 0.0, 0.0),
        (Vector2::new(0.0, -1.0), FRAC_PI_2, 0.0),
        (Vector2::new(0.0, 1.0), -FRAC_PI_2, PI_LIMIT),
    ] {
        let (a, b) = (s.wing_force(v, theta, phi), f.wing_force(v, theta, phi));
        assert!(
            relative_difference(b, a) <= 1e-12,
            "{v:?} {theta} {phi}: {a:?} vs {b:?}"
        );
    }
    // u = 0 at every sample: no dynamic-pressure force at all, exactly.
    let params = AeroParams {
        rotational_velocity: false,
        added_mass: false,
        ..AeroParams::default()
    };
    let (s, f) = pair(params, 64, &elliptic());
    assert_eq!(s.wing_force(Vector2::zeros(), 0.3, 0.0), Vector2::zeros());
    assert_eq!(f.wing_force(Vector2::zeros(), 0.3, 0.0), Vector2::zeros());
}
/// A non-finite input gives a non-finite force with both kernels.
#[test]
fn nan_propagates() {
    let (s, f) = pair(AeroParams::default(), 64, &elliptic());
    let v = Vector2::new(f64::NAN, 0.0);
    assert!(s.wing_force(v, 0.1, 1.5).x.is_nan());
    assert!(f.wing_force(v, 0.1, 1.5).x.is_nan());
    assert!(f.wing_force(Vector2::zeros(), f64::NAN, 1.5).x.is_nan());
}

const PI_LIMIT: f64 = std::f64::consts::PI;

const LIFT_PHASE_DEG: f64 = 7.2;
const DRAG_PHASE_DEG: f64 = 9.82;

/// The constants copied from `Dickinson` give its coefficients bit for bit (with libm).
#[test]
fn dickinson_constants_match() {
    for k in 0..=1000 {
        let a = k as f64 / 1000.0 * FRAC_PI_2;
        let cl =
            LIFT_OFFSET + LIFT_AMPLITUDE * (LIFT_SLOPE * a - LIFT_PHASE_DEG.to_radians()).sin();
        let cd =
            DRAG_OFFSET - DRAG_AMPLITUDE * (DRAG_SLOPE * a - DRAG_PHASE_DEG.to_radians()).cos();
        assert_eq!(cl, Dickinson.lift(a));
        assert_eq!(cd, Dickinson.drag(a));
    }
}

/// The shifts hi + lo are the phases (as the scalar kernel rounds them) plus π/2.
#[test]
fn shifts_match_the_phases() {
    for (shift, phase_deg) in [(LIFT_SHIFT, LIFT_PHASE_DEG), (DRAG_SHIFT, DRAG_PHASE_DEG)] {
        let phase = phase_deg.to_radians();
        // shift.0 − π/2 is exact (Sterbenz); compare the remainder in double-double.
        let rest = (shift.0 - FRAC_PI_2) - phase;
        let expected = 6.123_233_995_736_766e-17 - shift.1; // π/2 − FRAC_PI_2 − lo
        assert!((rest - expected).abs() < 1e-30, "{rest:e} vs {expected:e}");
    }
}

/// Distance in units in the last place of `b`.
fn ulps(a: f64, b: f64) -> f64 {
    (a - b).abs() / (b.abs().max(f64::MIN_POSITIVE) * f64::EPSILON)
}

/// α_e within 2 ulps of libm's atan2(|ĉ·ŵ|, |ĉ·û|) over all directions, and within
/// 2 ulps of π/2 of the scalar kernel's min(|a|, π − |a|) (which loses the relative
/// accuracy of small angles near a = ±π in π − |a|).
#[test]
fn alpha_e_is_accurate() {
    let (mut worst, mut worst_abs): (f64, f64) = (0.0, 0.0);
    let n = 200_000;
    for k in 0..n {
        let angle =
            (k as f64 + 0.37) / n as f64 * 2.0 * std::f64::consts::PI - std::f64::consts::PI;
        let (c_w, c_u) = angle.sin_cos();
        let fast = Ctx::<Scalar, 1>(Scalar).alpha_e([c_u], [c_w])[0];
        worst = worst.max(ulps(fast, c_w.abs().atan2(c_u.abs())));
        let a = c_w.atan2(c_u);
        let scalar = a.abs().min(std::f64::consts::PI - a.abs());
        worst_abs = worst_abs.max((fast - scalar).abs() / (FRAC_PI_2 * f64::EPSILON));
    }
    eprintln!("alpha_e: {worst} ulps, {worst_abs} ulps of pi/2");
    assert!(worst <= 2.0, "α_e off by {worst} ulps");
    assert!(
        worst_abs <= 2.0,
        "α_e off the scalar kernel's by {worst_abs} ulps of π/2"
    );
}

/// sin and cos within a few ulps (absolute, in units of 2⁻⁵³) on |w| ≤ 1.75, the
/// shifted arguments of the coefficient fits.
#[test]
fn sin_cos_are_accurate() {
    let (mut worst_sin, mut worst_cos): (f64, f64) = (0.0, 0.0);
    let n = 200_000;
    let unit = f64::EPSILON / 2.0;
    for k in 0..=n {
        let w = -1.75 + 3.5 * k as f64 / n as f64;
        worst_sin =
            worst_sin.max((Ctx::<Scalar, 1>(Scalar).sin_centred([w])[0] - w.sin()).abs() / unit);
        worst_cos =
            worst_cos.max((Ctx::<Scalar, 1>(Scalar).cos_centred([w])[0] - w.cos()).abs() / unit);
    }
    eprintln!("sin {worst_sin}, cos {worst_cos}");
    assert!(
        worst_sin <= 4.0 && worst_cos <= 4.0,
        "sin {worst_sin}, cos {worst_cos} × 2^-53"
    );
}

/// The names configuration files use are the kernels' names.
#[test]
fn kernel_names_are_the_serde_names() {
    #[derive(serde::Deserialize)]
    struct K {
        kernel: Kernel,
    }
    for k in Kernel::ALL {
        let text = format!("{{\"kernel\": \"{}\"}}", k.name());
        let parsed: K = serde_json::from_str(&text).unwrap();
        assert_eq!(parsed.kernel, k);
    }
    assert!(serde_json::from_str::<K>("{\"kernel\": \"gpu\"}").is_err());
    assert_eq!(Kernel::default(), Kernel::Scalar);
}

/// The scalar kernel's lift sign (`BladeElement::strip_force`), for one sample.
fn scalar_sign(u_s: f64, u_n: f64, sa: f64, ca: f64) -> f64 {
    let speed = (u_s * u_s + u_n * u_n).sqrt();
    let (uh_s, uh_n) = (u_s / speed, u_n / speed);
    let (wh_s, wh_n) = (uh_n, -uh_s);
    let c_u = sa * uh_s - ca * uh_n;
    let c_w = sa * wh_s - ca * wh_n;
    let prod = c_u * c_w;
    if prod.abs() < LIFT_SIGN_TIE {
        0.0
    } else {
        prod.signum()
    }
}

/// The fast kernel's lift sign, for one sample, with the kernel's own operations.
fn fast_sign(u_s: f64, u_n: f64, sa: f64, ca: f64) -> f64 {
    let c = Ctx::<Scalar, 1>(Scalar);
    let u2 = u_s * u_s + u_n * u_n;
    let c_u = (-ca).mul_add(u_n, sa * u_s);
    let c_w = sa.mul_add(u_n, ca * u_s);
    let (sign_bit, keep) = lift_sign(
        c,
        [[u_s], [u_n], [u2], [u2.sqrt()], [sa], [ca]],
        [c_u],
        [c_w],
    );
    if !keep[0] {
        0.0
    } else {
        f64::from_bits(sign_bit[0].to_bits() | 1f64.to_bits())
    }
}

/// Directions of the strip velocity with |(ĉ·û)(ĉ·ŵ)| within ±3 % of the tie threshold,
/// in all four quadrants, at speeds from 1e-6 to 100 m/s: the fast kernel decides the
/// lift sign exactly as the scalar kernel, on both sides of the threshold.
#[test]
fn lift_sign_tie_rule_is_exact() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut ties, mut signs) = (0, 0);
    for k in 0..200_000 {
        let feather = -3.2 + 6.4 * uniform();
        let (sa, ca) = feather.sin_cos();
        // The angle a from û to ĉ is ±1e-12 (1 + relative) off a multiple of π/2.
        let relative = 0.06 * (uniform() - 0.5);
        let off = LIFT_SIGN_TIE * (1.0 + relative) * if k % 2 == 0 { -1.0 } else { 1.0 };
        let a = (k % 4) as f64 * FRAC_PI_2 + off;
        // ĉ = (sin α', −cos α') is at angle α' − π/2; û is at that angle minus a.
        let beta = feather - FRAC_PI_2 - a;
        let speed = 10f64.powf(-6.0 + 8.0 * uniform());
        let (u_n, u_s) = (speed * beta.sin(), speed * beta.cos());
        let expected = scalar_sign(u_s, u_n, sa, ca);
        assert_eq!(
            fast_sign(u_s, u_n, sa, ca),
            expected,
            "u = ({u_s:e}, {u_n:e}), α' = {feather}"
        );
        if expected == 0.0 {
            ties += 1
        } else {
            signs += 1
        }
    }
    assert!(
        ties > 50_000 && signs > 50_000,
        "{ties} ties, {signs} signs"
    );
}

/// The agreement observed over 5000 random conditions of the flight envelope at the
/// defaults (printed with `--nocapture`; docs/performance.md quotes it): well inside
/// the 1e-12 of the requirement.
#[test]
fn observed_agreement() {
    let (s, f) = pair(AeroParams::default(), 64, &elliptic());
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut worst, mut worst_component): (f64, f64) = (0.0, 0.0);
    for _ in 0..5000 {
        let theta = (-90.0 + 180.0 * uniform()).to_radians();
        let phi = (180.0 * uniform()).to_radians();
        let v = Vector2::new(-3.0 + 6.0 * uniform(), -3.0 + 6.0 * uniform());
        let (a, b) = (s.wing_force(v, theta, phi), f.wing_force(v, theta, phi));
        worst = worst.max(relative_difference(b, a));
        for i in 0..2 {
            if a[i].abs() >= 0.01 * a.norm() {
                worst_component = worst_component.max((a[i] - b[i]).abs() / a[i].abs());
            }
        }
    }
    eprintln!(
        "max |ΔF|/|F| = {worst:.2e}; max |ΔF_i|/|F_i| over components ≥ 1 % of |F| = {worst_component:.2e}"
    );
    assert!(worst <= 1e-13 && worst_component <= 1e-12);
}

/// A fixed sequence of uniform draws in [lo, hi) from `seed` (xorshift64*).
fn uniform_from(mut seed: u64) -> impl FnMut(f64, f64) -> f64 {
    move |lo, hi| {
        seed ^= seed >> 12;
        seed ^= seed << 25;
        seed ^= seed >> 27;
        let u = (seed.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// AVX2 (pulp's `V3`) and AVX-512 (`V4`) give the same bits, averaged and at single
/// instants, over resolutions (N_r not a multiple of 8 exercises the strip padding, N_τ
/// not a multiple of 8 the sample padding), switches and conditions: the eight logical
/// partial sums do not depend on the width. Skipped (with a message) on a CPU without both.
#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_and_avx512_give_the_same_bits() {
    use pulp::x86::{V3, V4};
    use std::sync::Arc;
    let (Some(v3), Some(v4)) = (V3::try_new(), V4::try_new()) else {
        eprintln!("skipped: this CPU lacks AVX2 + FMA or AVX-512");
        return;
    };
    let mut uniform = uniform_from(0x9e37_79b9_7f4a_7c15);
    let mut compared = 0;
    for (n_span, n_tau) in [(20, 64), (1, 4), (7, 12), (33, 100), (80, 256)] {
        for (rotational, added_mass) in [(true, true), (false, false), (true, false)] {
            let params = AeroParams {
                n_span,
                rotational_velocity: rotational,
                added_mass,
                ..AeroParams::default()
            };
            let scalar = BladeElement::new(&kin(), &elliptic(), params, n_tau)
                .and_then(|m| m.with_kinematics(Arc::new(kin())))
                .unwrap();
            let fast = FastBladeElement::from_scalar(scalar);
            for _ in 0..20 {
                let v = Vector2::new(uniform(-3.0, 3.0), uniform(-3.0, 3.0));
                let (theta, phi) = (uniform(-1.5, 1.5), uniform(0.0, 3.1));
                let a = fast.force_with(Arch::V3(v3), v, theta, phi);
                let b = fast.force_with(Arch::V4(v4), v, theta, phi);
                assert!(
                    a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits(),
                    "averaged, {n_span} x {n_tau}: AVX2 {a:?} vs AVX-512 {b:?}"
                );
                let beat = crate::Beat::new(theta, phi);
                let tau = uniform(0.0, 1.0 / 202.0);
                let a = fast.instant_with(Arch::V3(v3), v, &beat, tau).force;
                let b = fast.instant_with(Arch::V4(v4), v, &beat, tau).force;
                // As values: a sum that is exactly zero may differ in its sign.
                assert!(
                    a == b,
                    "instant, {n_span} strips: AVX2 {a:?} vs AVX-512 {b:?}"
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 300);
}

/// The strip sums alone are the instant's force without its added mass, bit for bit: the
/// force of `instant_force` is `to_world(sums + added)` with the added mass of the same
/// row, and with the added mass off it is `to_world(sums)`. `None` where `instant_force`
/// does not use the vectorised sums.
#[test]
fn instant_strip_sums_are_the_instant_force_without_the_added_mass() {
    use std::sync::Arc;
    let mut uniform = uniform_from(0x2545_f491_4f6c_dd1d);
    for (n_span, added_mass) in [(20, true), (20, false), (7, true), (33, false)] {
        let params = AeroParams {
            n_span,
            added_mass,
            ..AeroParams::default()
        };
        let scalar = BladeElement::new(&kin(), &elliptic(), params, 64).unwrap();
        let bare = FastBladeElement::from_scalar(scalar.clone());
        let fast = FastBladeElement::from_scalar(scalar.with_kinematics(Arc::new(kin())).unwrap());
        for _ in 0..50 {
            let v = Vector2::new(uniform(-3.0, 3.0), uniform(-3.0, 3.0));
            let beat = crate::Beat::new(uniform(-1.5, 1.5), uniform(0.0, 3.1));
            let tau = uniform(0.0, 1.0 / 202.0);
            assert_eq!(bare.instant_strip_sums(v, &beat, tau), None);
            let [f_s, f_n] = fast.instant_strip_sums(v, &beat, tau).unwrap();
            let row = fast.model.grid().unwrap().row(tau);
            let (v_s, v_n) = beat.frame.to_stroke(v);
            let (added, _) = fast.model.instant_added_mass(&row, &beat, v_s, v_n);
            let want = crate::InstantAero::instant_force(&fast, v, &beat, tau).force;
            let got = beat.frame.to_world(f_s + added[0], f_n + added[1]);
            assert_eq!(got, want, "{n_span} strips, added mass {added_mass}");
            assert_eq!(added_mass, added != [0.0, 0.0]);
        }
    }
    let params = AeroParams {
        rotational_force: true,
        ..AeroParams::default()
    };
    let scalar = BladeElement::new(&kin(), &elliptic(), params, 64).unwrap();
    let fast = FastBladeElement::from_scalar(scalar.with_kinematics(Arc::new(kin())).unwrap());
    let beat = crate::Beat::new(0.3, 1.7);
    assert_eq!(
        fast.instant_strip_sums(Vector2::new(0.5, 0.1), &beat, 1e-3),
        None
    );
}
