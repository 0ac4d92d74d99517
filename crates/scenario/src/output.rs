//! The run outputs as text (the binary writes them): `trajectory.csv`, `summary.json`
//! and the resolved `scenario.toml` (issue contract: names and keys are stable).

use serde::Serialize;
use serde_json::{Value, json};

use crate::hover::rows;
use crate::sim::{Flight, Metrics, Setup};

/// The exact header of `trajectory.csv`.
pub const TRAJECTORY_HEADER: &str =
    "t_s,x_m,y_m,vx_m_s,vy_m_s,theta_deg,phi_deg,p_n,h_n,target_x_m,target_y_m,saturated";

#[derive(Serialize)]
struct Row {
    t_s: f64,
    x_m: f64,
    y_m: f64,
    vx_m_s: f64,
    vy_m_s: f64,
    theta_deg: f64,
    phi_deg: f64,
    p_n: f64,
    h_n: f64,
    target_x_m: f64,
    target_y_m: f64,
    saturated: u8,
}

/// `trajectory.csv`: one row per step, the state at its start and what acts during it.
pub fn trajectory_csv(flight: &Flight) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in &flight.records {
        let row = Row {
            t_s: r.t,
            x_m: r.state[0],
            y_m: r.state[1],
            vx_m_s: r.state[2],
            vy_m_s: r.state[3],
            theta_deg: r.input.theta.to_degrees(),
            phi_deg: r.input.phi.to_degrees(),
            p_n: r.force.x,
            h_n: r.force.y,
            target_x_m: r.target.x,
            target_y_m: r.target.y,
            saturated: u8::from(r.saturated),
        };
        w.serialize(row).expect("writing CSV to memory cannot fail");
    }
    let bytes = w.into_inner().expect("flushing CSV to memory cannot fail");
    let text = String::from_utf8(bytes).expect("CSV of numbers is UTF-8");
    if text.is_empty() {
        format!("{TRAJECTORY_HEADER}\n")
    } else {
        text
    }
}

/// Where a run came from.
#[derive(Debug, Clone, Serialize)]
pub struct Provenance {
    /// vinsect version.
    pub version: String,
    /// Git revision of the source that built it.
    pub git_revision: String,
}

/// The hover design as JSON (also the extended `vinsect hover --json` object).
pub fn design_json(setup: &Setup) -> Value {
    let d = &setup.design;
    json!({
        "theta_bar_deg": d.trim.theta.to_degrees(),
        "phi_bar_deg": d.trim.phi.to_degrees(),
        "lift_residual_n": d.trim.lift_residual,
        "a": rows(&d.a),
        "b": rows(&d.b),
        "k": rows(&d.care.k),
        "p": rows(&d.care.p),
        "q": rows(&d.q),
        "r": rows(&d.r),
        "closed_loop_eigenvalues": d.care.closed_loop_eigenvalues,
        "care_residual": d.care.residual,
    })
}

/// `summary.json`.
pub fn summary_json(
    setup: &Setup,
    flight: &Flight,
    metrics: &Metrics,
    provenance: &Provenance,
) -> Value {
    let c = &setup.config;
    let mut v = json!({
        "scenario": c.scenario.name,
        "kind": c.scenario.kind,
        "steps": metrics.steps,
        "dt_s": c.sim.dt_s,
        "duration_s": c.duration(),
        "final_state": metrics.final_state,
        "final_distance_m": metrics.final_distance_m,
        "settle_time_s": metrics.settle_time_s,
        "theta_deg_range": metrics.theta_deg_range,
        "phi_deg_range": metrics.phi_deg_range,
        "saturated_steps": metrics.saturated_steps,
        "mass_kg": c.insect.mass_kg,
        "weight_n": c.insect.mass_kg * c.insect.gravity_m_s2,
        "trim": {
            "theta_bar_deg": setup.design.trim.theta.to_degrees(),
            "phi_bar_deg": setup.design.trim.phi.to_degrees(),
            "lift_residual_n": setup.design.trim.lift_residual,
        },
        "gain": {
            "k": rows(&setup.design.care.k),
            "closed_loop_eigenvalues": setup.design.care.closed_loop_eigenvalues,
            "care_residual": setup.design.care.residual,
        },
        "integrator": c.sim.integrator,
        "force_evaluations": metrics.steps * setup.integrator.stages(),
        "version": provenance.version,
        "git_revision": provenance.git_revision,
    });
    if let Some(d) = metrics.deviation {
        v["max_deviation_m"] = json!(d.max_m);
        v["rms_deviation_m"] = json!(d.rms_m);
        v["max_deviation_x_m"] = json!(d.max_x_m);
        v["reached_end"] = json!(flight.reached_end);
    }
    if let Some(e) = &flight.error {
        v["error"] = json!(e.to_string());
    }
    v
}

/// The resolved configuration, every default written out.
pub fn scenario_toml(setup: &Setup) -> String {
    let body = toml::to_string(&setup.config).expect("the configuration always serialises");
    format!(
        "# Resolved by vinsect: every key with its value; `vinsect run` on this file repeats the run.\n\n{body}"
    )
}
