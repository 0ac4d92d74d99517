//! The paper's two flights: snapshots, and the physical and control properties that a
//! wrong implementation would violate.

use nalgebra::Vector2;
use proptest::prelude::*;
use vinsect_scenario::Run;
use vinsect_scenario::output::{Provenance, summary_json};
use vinsect_scenario::sim::Flight;

use crate::common::{fly, preset, rounded, sig};

/// Every 50th step of a flight, 6 significant digits, with a time column.
fn decimated(flight: &Flight) -> String {
    let mut out = String::from(
        "t_s x_m y_m vx_m_s vy_m_s theta_deg phi_deg p_n h_n target_x_m target_y_m saturated\n",
    );
    for r in flight.records.iter().step_by(50) {
        let vals = [
            r.t,
            r.state[0],
            r.state[1],
            r.state[2],
            r.state[3],
            r.input.theta.to_degrees(),
            r.input.phi.to_degrees(),
            r.force.x,
            r.force.y,
            r.target.x,
            r.target.y,
        ];
        let cells: Vec<String> = vals.iter().map(|v| format!("{}", sig(*v, 6))).collect();
        out.push_str(&format!("{} {}\n", cells.join(" "), u8::from(r.saturated)));
    }
    out
}

/// The summary for a snapshot: 6 significant digits, with the rounding-level parts of the
/// gain (the CARE residual, and gain entries that are zero by symmetry) checked here and
/// replaced, so that a more accurate CARE solver does not churn the snapshot, and the mode
/// checked here and left out.
fn summary_snapshot(summary: &serde_json::Value) -> serde_json::Value {
    let mut v = rounded(summary);
    // The mode (docs/model.md §9.2) is checked, not snapshotted: the snapshots predate it.
    assert_eq!(summary["mode"], "averaged");
    v.as_object_mut().expect("an object").remove("mode");
    let residual = summary["gain"]["care_residual"].as_f64().unwrap();
    assert!(residual < 1e-12, "CARE residual {residual}");
    v["gain"]["care_residual"] = serde_json::json!("< 1e-12");
    let k = summary["gain"]["k"].as_array().unwrap();
    v["gain"]["k"] = k
        .iter()
        .map(|row| {
            row.as_array()
                .unwrap()
                .iter()
                .map(|x| (x.as_f64().unwrap() * 1e6).round() / 1e6 + 0.0)
                .collect()
        })
        .collect::<Vec<Vec<f64>>>()
        .into();
    v
}

fn provenance() -> Provenance {
    Provenance {
        version: "test".into(),
        git_revision: "test".into(),
    }
}

#[test]
fn snapshot_point_to_point() {
    let (sim, flight, metrics) = fly(&preset("paper-point-to-point"));
    insta::assert_snapshot!("point_to_point_trajectory", decimated(&flight));
    let run = Run { flight, metrics };
    insta::assert_json_snapshot!(
        "point_to_point_summary",
        summary_snapshot(&summary_json(&sim, &run, &provenance()))
    );
}

#[test]
fn snapshot_tracking() {
    let (sim, flight, metrics) = fly(&preset("paper-tracking"));
    insta::assert_snapshot!("tracking_trajectory", decimated(&flight));
    let run = Run { flight, metrics };
    insta::assert_json_snapshot!(
        "tracking_summary",
        summary_snapshot(&summary_json(&sim, &run, &provenance()))
    );
}

/// Paper §3.1: the insect settles at (1, 1) with θ → θ̄ = 0 and φ → φ̄, lift balancing
/// the weight.
#[test]
fn point_to_point_settles_at_target() {
    let (sim, flight, m) = fly(&preset("paper-point-to-point"));
    assert_eq!(flight.records.len(), 2020);
    assert!(
        m.final_distance_m < 2e-3,
        "final distance {}",
        m.final_distance_m
    );
    let settle = m.settle_time_s.expect("settles within 1 cm");
    assert!(settle > 1.0 && settle < 9.0, "settle time {settle}");
    let last = flight.records.last().unwrap();
    assert!(
        last.input.theta.to_degrees().abs() < 0.1,
        "theta_end = {}",
        last.input.theta.to_degrees()
    );
    assert!((last.input.phi - sim.design().trim.phi).to_degrees().abs() < 0.1);
    let weight = sim.plant().weight();
    assert!(
        (2.0 * last.force.y - weight).abs() < 1e-3 * weight,
        "2H = {}, mg = {weight}",
        2.0 * last.force.y
    );
    // Nearly straight (paper Fig. 8): the path stays within 0.1 m (7 % of the 1.41 m
    // distance) of the line from (0, 0) to (1, 1). It bows because the closed-loop x mode
    // (−0.79 1/s) is slower than the y mode (−0.95 1/s); the report quantifies it.
    let off_line = flight
        .records
        .iter()
        .map(|r| (r.state[1] - r.state[0]).abs() / 2f64.sqrt())
        .fold(0.0, f64::max);
    assert!(
        off_line > 0.0 && off_line < 0.1,
        "largest distance from the straight line {off_line}"
    );
}

/// Paper §3.2 / docs/model.md §6.2: tracking follows the curve to its end. The bound: the
/// look-ahead target leads by Δs = 0.1 m along the curve, and at the peak the curve's
/// radius of curvature is 1/(2π²) ≈ 5.1 cm, so a chord spanning Δs there already cuts
/// ≈ 2.3 cm under the curve; the insect lags behind its target, so the path may cut
/// deeper, but not by more than the radius of curvature (5 cm). Away from the peak the
/// curve is nearly straight over Δs and the RMS stays within 2 cm.
#[test]
fn tracking_follows_curve() {
    let (sim, flight, m) = fly(&preset("paper-tracking"));
    let d = m.deviation.expect("tracking has deviations");
    assert!(flight.reached_end, "reached the end");
    assert!(d.max_m < 0.05, "max deviation {}", d.max_m);
    assert!(d.rms_m < 0.02, "rms deviation {}", d.rms_m);
    // The largest deviation is near the extreme point (the peak at x = 0.5 m).
    assert!(
        (d.max_x_m - 0.5).abs() < 0.15,
        "max deviation at x = {}",
        d.max_x_m
    );
    // Lift above the weight when rising and below when descending, on average.
    let weight = sim.plant().weight();
    let mean_lift = |rising: bool| {
        let sel: Vec<f64> = flight
            .records
            .iter()
            .filter(|r| (r.state[3] > 0.0) == rising)
            .map(|r| 2.0 * r.force.y)
            .collect();
        sel.iter().sum::<f64>() / sel.len() as f64
    };
    assert!(
        mean_lift(true) > weight,
        "rising: {} vs {weight}",
        mean_lift(true)
    );
    assert!(
        mean_lift(false) < weight,
        "descending: {} vs {weight}",
        mean_lift(false)
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4))]

    /// Any target within 2 m of the start is reached and held within 1 cm for the last
    /// 2 s of a 20 s flight.
    #[test]
    fn random_targets_are_reached_and_held(r in 0.1f64..2.0, angle in 0.0f64..std::f64::consts::TAU) {
        let mut config = preset("paper-point-to-point");
        let target = Vector2::new(r * angle.cos(), r * angle.sin());
        config.scenario.target = [target.x, target.y];
        config.sim.duration_s = Some(20.0);
        let (_, flight, m) = fly(&config);
        prop_assert!(m.final_distance_m < 0.01, "final distance {} to {target:?}", m.final_distance_m);
        let held = flight.records.iter().filter(|rec| rec.t > 18.0)
            .all(|rec| (Vector2::new(rec.state[0], rec.state[1]) - target).norm() < 0.01);
        prop_assert!(held, "not held at {target:?}");
    }
}

/// The final distance of a tracking flight is to the curve's end (the destination), also
/// when the flight ends before reaching it: then the last look-ahead target lies behind
/// the end and the two distances differ.
#[test]
fn final_distance_is_to_the_curves_end() {
    let mut config = preset("paper-tracking");
    config.sim.duration_s = Some(0.5);
    let (_, flight, m) = fly(&config);
    assert!(!flight.reached_end);
    let end = Vector2::new(1.0, 0.0); // the paper's cosine, eq. (36), at x = 1 m
    let at = Vector2::new(flight.final_state[0], flight.final_state[1]);
    let last_target = flight.records.last().unwrap().target;
    assert!(
        ((at - last_target).norm() - (at - end).norm()).abs() > 1e-3,
        "the test cannot tell the two apart"
    );
    assert_eq!(m.final_distance_m, (at - end).norm());
}

/// Every value of the column named `name` of a `trajectory.csv` text, parsed.
fn written_column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let at = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("trajectory.csv has no column {name}"));
    lines
        .map(|l| l.split(',').nth(at).unwrap().parse().unwrap())
        .collect()
}

/// The distance from `p` to the paper's curve y = 0.5 cos(2πx − π) + 0.5, x ∈ [0, 1]
/// (eq. 36), worked out here: the nearest of 4001 samples, refined by golden sections
/// over the samples on either side (the squared distance is smooth and, between two
/// samples 0.25 mm apart, has one minimum near the global one).
fn distance_to_cosine(p: (f64, f64)) -> f64 {
    use std::f64::consts::PI;
    let d2 = |x: f64| (x - p.0).powi(2) + (0.5 * (2.0 * PI * x - PI).cos() + 0.5 - p.1).powi(2);
    let n = 4000;
    let best = (0..=n)
        .map(|i| i as f64 / n as f64)
        .min_by(|a, b| d2(*a).total_cmp(&d2(*b)))
        .unwrap();
    let (mut lo, mut hi) = (
        (best - 1.0 / n as f64).max(0.0),
        (best + 1.0 / n as f64).min(1.0),
    );
    let g = (5f64.sqrt() - 1.0) / 2.0;
    while hi - lo > 1e-13 {
        let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if d2(a) < d2(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    [lo, hi, best]
        .into_iter()
        .map(d2)
        .fold(f64::INFINITY, f64::min)
        .sqrt()
}

/// docs/model.md §6.2 against the written outputs: `summary.json`'s largest deviation is
/// the largest distance to the curve of the states of `trajectory.csv` and the final
/// state, `max_deviation_x_m` is the x (not the y) of the state where it occurs, and
/// `rms_deviation_m` is √(Σd²/n) over those n states (not n − 1), each distance computed
/// here from the written positions.
#[test]
fn tracking_summary_deviations_are_those_of_the_written_path() {
    let (sim, flight, metrics) = fly(&preset("paper-tracking"));
    let csv = vinsect_scenario::output::trajectory_csv(&flight.records);
    let run = Run { flight, metrics };
    let summary = summary_json(&sim, &run, &provenance());
    let (xs, ys) = (written_column(&csv, "x_m"), written_column(&csv, "y_m"));
    let last = &summary["final_state"];
    let mut path: Vec<(f64, f64)> = xs.into_iter().zip(ys).collect();
    path.push((last["x_m"].as_f64().unwrap(), last["y_m"].as_f64().unwrap()));
    let d: Vec<f64> = path.iter().map(|p| distance_to_cosine(*p)).collect();
    let (at, max) = d
        .iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let n = d.len() as f64;
    let sum2: f64 = d.iter().map(|d| d * d).sum();
    let (rms, rms_n1) = ((sum2 / n).sqrt(), (sum2 / (n - 1.0)).sqrt());
    let (x, y) = path[at];
    eprintln!(
        "{} states: max {max:.6e} m at ({x:.4}, {y:.4}), rms {rms:.6e} (with n - 1: {rms_n1:.6e})",
        d.len()
    );
    // The test can tell the definitions apart.
    assert!((x - y).abs() > 0.1 && (rms_n1 - rms) > 1e-6 * rms);
    let key = |k: &str| {
        summary[k]
            .as_f64()
            .unwrap_or_else(|| panic!("summary lacks {k}"))
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    assert!(
        close(key("max_deviation_m"), max),
        "max_deviation_m {} vs {max}",
        key("max_deviation_m")
    );
    assert!(
        (key("max_deviation_x_m") - x).abs() <= 1e-12,
        "max_deviation_x_m {} vs the state's x {x} (its y is {y})",
        key("max_deviation_x_m")
    );
    assert!(
        close(key("rms_deviation_m"), rms),
        "rms_deviation_m {} vs sqrt(sum d^2 / n) = {rms} (sqrt(sum d^2 / (n - 1)) = {rms_n1})",
        key("rms_deviation_m")
    );
}

/// Angles written in degrees are the flight's radians × 180/π: `trajectory.csv`'s
/// `theta_deg` and `phi_deg` are each record's applied θ and φ, `summary.json`'s
/// `theta_deg_range` and `phi_deg_range` their extremes, and its `trim.phi_bar_deg` and
/// `trim.theta_bar_deg` the design's trim.
#[test]
fn written_angles_are_the_flights_radians_in_degrees() {
    use std::f64::consts::PI;
    let (sim, flight, metrics) = fly(&preset("paper-point-to-point"));
    let csv = vinsect_scenario::output::trajectory_csv(&flight.records);
    let deg = |rad: f64| rad * 180.0 / PI;
    let close =
        |written: f64, rad: f64| (written - deg(rad)).abs() <= 1e-13 * deg(rad).abs().max(1.0);
    let (theta, phi) = (
        written_column(&csv, "theta_deg"),
        written_column(&csv, "phi_deg"),
    );
    assert_eq!(theta.len(), flight.records.len());
    for (i, r) in flight.records.iter().enumerate() {
        assert!(
            close(theta[i], r.input.theta),
            "row {i}: theta_deg {} vs {} rad",
            theta[i],
            r.input.theta
        );
        assert!(
            close(phi[i], r.input.phi),
            "row {i}: phi_deg {} vs {} rad",
            phi[i],
            r.input.phi
        );
    }
    // Not a flight of zeros and of one angle only: the conversion shows.
    let extremes = |f: fn(&vinsect_dynamics::Input) -> f64| {
        let v = flight.records.iter().map(|r| f(&r.input));
        let v: Vec<f64> = v.collect();
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let (theta_lo, theta_hi) = extremes(|u| u.theta);
    let (phi_lo, phi_hi) = extremes(|u| u.phi);
    assert!(
        theta_hi > 0.1 && phi_lo > 0.1,
        "theta up to {theta_hi} rad, phi from {phi_lo} rad"
    );
    let trim = sim.design().trim;
    let run = Run { flight, metrics };
    let summary = summary_json(&sim, &run, &provenance());
    let value = |v: &serde_json::Value| v.as_f64().unwrap();
    let range = &summary["theta_deg_range"];
    assert!(
        close(value(&range[0]), theta_lo) && close(value(&range[1]), theta_hi),
        "theta_deg_range {range}"
    );
    let range = &summary["phi_deg_range"];
    assert!(
        close(value(&range[0]), phi_lo) && close(value(&range[1]), phi_hi),
        "phi_deg_range {range}"
    );
    let written = value(&summary["trim"]["phi_bar_deg"]);
    assert!(
        close(written, trim.phi),
        "trim.phi_bar_deg {written} vs phi_bar = {} rad",
        trim.phi
    );
    let written = value(&summary["trim"]["theta_bar_deg"]);
    assert!(
        close(written, trim.theta),
        "trim.theta_bar_deg {written} vs theta_bar = {} rad",
        trim.theta
    );
}

/// `trajectory.csv`'s `p_n` is the horizontal and `h_n` the vertical force of one wing
/// (docs/model.md §4.2): settled in hover at the target, at rest and unaccelerated, the
/// two wings' vertical force 2H balances the weight m g of `[insect]` and the horizontal
/// force P vanishes; written the other way round, 2·p_n would be ≈ 0.
#[test]
fn written_forces_balance_the_weight_in_hover() {
    let config = preset("paper-point-to-point");
    let (_, flight, _) = fly(&config);
    let csv = vinsect_scenario::output::trajectory_csv(&flight.records);
    let weight = config.insect.mass_kg * config.insect.gravity_m_s2;
    let (t, p, h) = (
        written_column(&csv, "t_s"),
        written_column(&csv, "p_n"),
        written_column(&csv, "h_n"),
    );
    let (vx, vy) = (
        written_column(&csv, "vx_m_s"),
        written_column(&csv, "vy_m_s"),
    );
    let hover: Vec<usize> = (0..t.len()).filter(|&i| t[i] > 9.0).collect();
    assert!(hover.len() > 100);
    for &i in &hover {
        // At rest to 1 mm/s: the body drag ½ρSC_f|v|² is then below 1e-6 of the weight.
        assert!(vx[i].hypot(vy[i]) < 1e-3, "t = {}: not at rest", t[i]);
        assert!(
            (2.0 * h[i] - weight).abs() < 1e-3 * weight,
            "t = {}: 2 h_n = {} vs m g = {weight}",
            t[i],
            2.0 * h[i]
        );
        assert!(p[i].abs() < 1e-3 * weight, "t = {}: p_n = {}", t[i], p[i]);
    }
}
