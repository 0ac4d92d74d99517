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
