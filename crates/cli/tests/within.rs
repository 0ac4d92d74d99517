//! The within-stroke additions of the binary (docs/model.md §9.2): `vinsect wingbeat` (its
//! contract, and its mean equal to `vinsect forces`), `vinsect run --mode resolved` with
//! `--every-substep`, `vinsect plot` on a wing-beat folder, and the refusals.

mod common;

use common::{json, stderr, vinsect};

const WINGBEAT_HEADER: &str =
    "tau_over_period,phi_w_deg,alpha_deg,alpha_effective_deg,p_n,h_n,p_added_mass_n,h_added_mass_n";

/// The mean over the midpoint samples is `vinsect forces` at the same condition, to
/// rounding, for both kernels' default and at flight conditions.
#[test]
fn wingbeat_mean_is_the_cycle_averaged_force() {
    let dir = tempfile::tempdir().unwrap();
    for (theta, phi, vx, vy) in [
        ("0", "96.84", "0", "0"),
        ("20", "110", "0.8", "0.1"),
        ("-35", "60", "-0.4", "-1.2"),
    ] {
        let condition = [
            "--theta-deg",
            theta,
            "--phi-deg",
            phi,
            "--vx",
            vx,
            "--vy",
            vy,
            "--json",
        ];
        let forces = vinsect(&[&["forces"][..], &condition].concat(), dir.path());
        let trace = vinsect(&[&["wingbeat"][..], &condition].concat(), dir.path());
        assert!(
            forces.status.success() && trace.status.success(),
            "{}",
            stderr(&trace)
        );
        let (f, t) = (json(&forces), json(&trace));
        let scale = f["p_n"].as_f64().unwrap().hypot(f["h_n"].as_f64().unwrap());
        for (a, b) in [("p_n", "mean_p_n"), ("h_n", "mean_h_n")] {
            let d = (f[a].as_f64().unwrap() - t[b].as_f64().unwrap()).abs();
            assert!(d <= 1e-12 * scale, "{a}: {} vs {}", f[a], t[b]);
        }
        let samples = t["samples"].as_array().unwrap();
        assert_eq!(samples.len(), 64);
        let keys: Vec<&str> = WINGBEAT_HEADER.split(',').collect();
        for s in samples {
            let mut got: Vec<&str> = s.as_object().unwrap().keys().map(String::as_str).collect();
            got.sort_unstable();
            let mut want = keys.clone();
            want.sort_unstable();
            assert_eq!(got, want);
        }
        // The mean over the samples of the JSON is the mean reported.
        let mean_h: f64 = samples
            .iter()
            .map(|s| s["h_n"].as_f64().unwrap())
            .sum::<f64>()
            / 64.0;
        assert!((mean_h - t["mean_h_n"].as_f64().unwrap()).abs() <= 1e-15 * scale);
    }
}

/// `--csv` prints exactly the header and one row per sample; `--samples N` resamples;
/// `--out DIR` writes the files that `vinsect plot DIR` draws.
#[test]
fn wingbeat_csv_out_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let o = vinsect(
        &["wingbeat", "--theta-deg", "0", "--phi-deg", "90", "--csv"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.lines().next().unwrap(), WINGBEAT_HEADER);
    assert_eq!(text.lines().count(), 1 + 64);
    let o = vinsect(
        &[
            "wingbeat",
            "--theta-deg",
            "0",
            "--phi-deg",
            "90",
            "--samples",
            "100",
            "--csv",
            "--out",
            "wb",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.lines().count(), 1 + 100);
    for f in ["wingbeat.csv", "wingbeat.json", "wingbeat_resampled.csv"] {
        assert!(dir.path().join("wb").join(f).exists(), "{f}");
    }
    let o = vinsect(&["plot", "wb"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("wb/plots/wingbeat.png").exists());
    assert!(dir.path().join("wb/plots/wingbeat.svg").exists());
}

/// Bad input is refused with exit code 2 and a message naming it.
#[test]
fn wingbeat_and_resolved_refusals() {
    let dir = tempfile::tempdir().unwrap();
    let o = vinsect(
        &[
            "wingbeat",
            "--theta-deg",
            "0",
            "--phi-deg",
            "90",
            "--samples",
            "0",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--samples"), "{}", stderr(&o));
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[aero]\nn_tau = 66\n[sim]\nmode = \"resolved\"\n").unwrap();
    let o = vinsect(&["run", "bad.toml", "--out", "x"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("aero.n_tau"), "{}", stderr(&o));
    std::fs::write(&bad, "[sim]\nmode = \"resolved\"\ndt_s = 0.001\n").unwrap();
    let o = vinsect(&["run", "bad.toml", "--out", "x"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("sim.dt_s"), "{}", stderr(&o));
    let o = vinsect(
        &["run", "--duration", "0.1", "--every-substep", "--out", "x"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("sim.every_substep"), "{}", stderr(&o));
}

/// `vinsect run --mode resolved --every-substep`: the trajectory keeps its header with one
/// row per beat, the substeps file has one row per integrator step, the summary says the
/// mode, and the resolved scenario.toml repeats the run.
#[test]
fn resolved_run_writes_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let o = vinsect(
        &[
            "run",
            "--mode",
            "resolved",
            "--every-substep",
            "--duration",
            "0.1",
            "--out",
            "r",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // The summary names every file of the set.
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(
        printed
            .contains("r/{trajectory.csv, trajectory_substeps.csv, summary.json, scenario.toml}"),
        "{printed}"
    );
    let out = dir.path().join("r");
    let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(
        traj.lines().next().unwrap(),
        "t_s,x_m,y_m,vx_m_s,vy_m_s,theta_deg,phi_deg,p_n,h_n,target_x_m,target_y_m,saturated"
    );
    assert_eq!(traj.lines().count(), 1 + 20);
    let subs = std::fs::read_to_string(out.join("trajectory_substeps.csv")).unwrap();
    assert_eq!(
        subs.lines().next().unwrap(),
        "t_s,x_m,y_m,vx_m_s,vy_m_s,p_n,h_n,phi_w_deg,alpha_prime_deg"
    );
    assert_eq!(subs.lines().count(), 1 + 20 * 64);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["mode"], "resolved");
    assert_eq!(s["steps"], 20);
    assert_eq!(s["substeps_per_beat"], 64);
    assert!(s["within_beat_peak_to_peak"]["y_m"].as_f64().unwrap() > 0.0);
    // `vinsect plot` draws the last beats within the stroke from the substeps.
    let o = vinsect(&["plot", "r"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(out.join("plots/within_stroke.svg")).unwrap();
    assert!(
        svg.contains("trajectory_substeps.csv"),
        "the instantaneous force's legend"
    );
    assert!(out.join("plots/within_stroke.png").is_file());
    let o = vinsect(&["run", "r/scenario.toml", "--out", "again"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("again/trajectory_substeps.csv")).unwrap(),
        subs
    );
    // The averaged summary says its mode too.
    let o = vinsect(&["run", "--duration", "0.1", "--out", "a"], dir.path());
    assert!(o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stdout)
            .contains("a/{trajectory.csv, summary.json, scenario.toml}")
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("a/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["mode"], "averaged");
    let o = vinsect(&["plot", "a"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("a/plots/forces.svg").is_file());
    assert!(!dir.path().join("a/plots/within_stroke.svg").exists());
}
