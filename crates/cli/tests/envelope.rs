//! `vinsect trim` and `vinsect envelope` end to end: the stable JSON keys and CSV header,
//! the exit codes of bad input (2) and of no trim (3), and scheduling over an envelope
//! folder (refused for another configuration).

mod common;

use common::{stderr, vinsect};

#[test]
fn trim_json_has_the_contract_keys() {
    let dir = tempfile::tempdir().unwrap();
    let o = vinsect(
        &["trim", "--vx", "0.5", "--vy", "0.2", "--json"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "theta_bar_deg",
        "phi_bar_deg",
        "residual_n",
        "velocity_m_s",
        "a",
        "b",
        "k",
        "closed_loop_eigenvalues",
        "feasible",
    ] {
        assert!(v.get(key).is_some(), "trim --json lacks {key}");
    }
    assert_eq!(v["feasible"], true);
    assert_eq!(v["velocity_m_s"], serde_json::json!([0.5, 0.2]));
    let weight = 2.0e-6 * 9.81;
    for r in v["residual_n"].as_array().unwrap() {
        assert!(r.as_f64().unwrap().abs() < 1e-9 * weight);
    }
    assert_eq!(v["a"].as_array().unwrap().len(), 4);
    assert_eq!(v["b"][0].as_array().unwrap().len(), 2);
    assert_eq!(v["k"].as_array().unwrap().len(), 2);
    assert_eq!(v["closed_loop_eigenvalues"].as_array().unwrap().len(), 4);
    assert!(v["theta_bar_deg"].as_f64().unwrap() > 0.0, "tilted forward");
    // The same trim as the envelope's node at that velocity (another writer and another
    // path to the trim, so to the trim's tolerance, not to the bit: debug builds differ
    // in the last digits): both angles in degrees (radians would be 57× off).
    let e = vinsect(
        &[
            "envelope",
            "--vx",
            "0.5:0.5:1",
            "--vy",
            "0.2:0.2:1",
            "--out",
            "env",
            "--jobs",
            "1",
        ],
        dir.path(),
    );
    assert!(e.status.success(), "{}", stderr(&e));
    let csv = std::fs::read_to_string(dir.path().join("env/envelope.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    for key in ["theta_bar_deg", "phi_bar_deg"] {
        let at = header.iter().position(|h| *h == key).unwrap();
        let from_csv: f64 = row[at].parse().unwrap();
        let json = v[key].as_f64().unwrap();
        assert!(
            (json - from_csv).abs() <= 1e-9 * from_csv.abs().max(1.0),
            "{key}: trim {json} vs envelope {from_csv}"
        );
    }
    // At rest the trim is the hover trim of `vinsect hover`.
    let t = vinsect(&["trim", "--json"], dir.path());
    let h = vinsect(&["hover", "--json"], dir.path());
    let (t, h): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&t.stdout).unwrap(),
        serde_json::from_slice(&h.stdout).unwrap(),
    );
    assert_eq!(t["phi_bar_deg"], h["phi_bar_deg"]);
    assert_eq!(t["k"], h["k"]);
}

#[test]
fn trim_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    // No trim: exit 3, the message names the velocity and the largest feasible speed.
    let o = vinsect(&["trim", "--vx", "4", "--vy", "0"], dir.path());
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("(4, 0) m/s") && e.contains("ends at"), "{e}");
    // Bad input: exit 2.
    for args in [
        &["trim", "--vx", "NaN"][..],
        &["trim", "--vx", "inf"],
        &["trim", "--vy", "x"],
        &["trim", "--config", "/nonexistent.toml"],
    ] {
        let o = vinsect(args, dir.path());
        let code = o.status.code();
        assert!(code == Some(2) || code == Some(4), "{args:?}: {code:?}");
        assert!(!stderr(&o).is_empty() && !stderr(&o).contains("panicked"));
    }
    let o = vinsect(&["trim", "--vx", "NaN"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--vx"));
    let bad = dir.path().join("bryson.toml");
    std::fs::write(
        &bad,
        "[control]\nbryson_max = [0.1, 0.5, 0.1, 0.5, 0.0, 30.0]\n",
    )
    .unwrap();
    let o = vinsect(&["trim", "--config", bad.to_str().unwrap()], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("control.bryson_max[4]"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn envelope_writes_the_csv_and_refuses_bad_grids() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("env");
    let o = vinsect(
        &[
            "envelope",
            "--out",
            out.to_str().unwrap(),
            "--vx",
            "0:2.5:3",
            "--vy",
            "0:0:1",
            "--jobs",
            "2",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("envelope.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("vx_m_s,vy_m_s,feasible,theta_bar_deg,phi_bar_deg,"));
    assert_eq!(
        header.split(',').filter(|h| h.starts_with("eig")).count(),
        4
    );
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 3);
    // Hover and 1.25 m/s are trimmed; 2.5 m/s forward is beyond the envelope.
    let feasible: Vec<&str> = rows.iter().map(|r| r.split(',').nth(2).unwrap()).collect();
    assert_eq!(feasible, ["1", "1", "0"]);
    for f in [
        "scenario.toml",
        "envelope_theta.svg",
        "envelope_phi.png",
        "envelope_modes.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    for (flag, value) in [
        ("--vx", "0:1:0"),
        ("--vx", "1:0:3"),
        ("--vy", "0:1"),
        ("--vy", "nan:1:3"),
        ("--vx", "0:1:2.5"),
    ] {
        let o = vinsect(
            &["envelope", "--out", out.to_str().unwrap(), flag, value],
            dir.path(),
        );
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", stderr(&o));
        assert!(stderr(&o).contains(flag), "{}", stderr(&o));
    }
    let o = vinsect(&["envelope", "--jobs", "0"], dir.path());
    assert_eq!(o.status.code(), Some(2));
}

/// A scheduled flight over an envelope folder, and the refusal of an envelope computed
/// for another insect, naming the key that differs.
#[test]
fn scheduling_over_an_envelope_file() {
    let dir = tempfile::tempdir().unwrap();
    let env = dir.path().join("env");
    let o = vinsect(
        &[
            "envelope",
            "--out",
            env.to_str().unwrap(),
            "--vx",
            "-0.5:1:4",
            "--vy",
            "-0.5:0.5:3",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let scenario = dir.path().join("scheduled.toml");
    std::fs::write(
        &scenario,
        "[control]\ngain = \"scheduled\"\nenvelope_file = \"env/envelope.csv\"\n[sim]\nduration_s = 0.5\n",
    )
    .unwrap();
    let o = vinsect(
        &["run", scenario.to_str().unwrap(), "--out", "out"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // The run's scenario.toml names the envelope by its absolute path, so it flies the
    // same flight again from a folder two levels down (it was joined to the run's folder).
    let written = std::fs::read_to_string(dir.path().join("out/scenario.toml")).unwrap();
    let named = std::fs::canonicalize(env.join("envelope.csv")).unwrap();
    assert!(
        written.contains(&format!("envelope_file = \"{}\"", named.display())),
        "{written}"
    );
    let deep = dir.path().join("a/b");
    std::fs::create_dir_all(&deep).unwrap();
    std::fs::copy(dir.path().join("out/scenario.toml"), deep.join("s.toml")).unwrap();
    let o = vinsect(&["run", "a/b/s.toml", "--out", "again"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("out/trajectory.csv")).unwrap(),
        std::fs::read(dir.path().join("again/trajectory.csv")).unwrap()
    );
    // A sweep over the scheduled scenario reads the envelope for each flight: the point
    // with the scenario's physics flies the run's flight, a heavier insect is refused in
    // its row, naming the key that differs.
    std::fs::write(
        dir.path().join("w.toml"),
        "base = \"scheduled.toml\"\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6, 2.2e-6]\n",
    )
    .unwrap();
    let o = vinsect(
        &[
            "sweep",
            "w.toml",
            "--out",
            "sw",
            "--jobs",
            "1",
            "--keep-trajectories",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("out/trajectory.csv")).unwrap(),
        std::fs::read(dir.path().join("sw/flights/0/trajectory.csv")).unwrap()
    );
    let rows = std::fs::read_to_string(dir.path().join("sw/sweep.csv")).unwrap();
    let rows: Vec<&str> = rows.lines().collect();
    assert!(rows[1].starts_with("0,2e-6,ok,"), "{}", rows[1]);
    assert!(
        rows[2].starts_with("1,2.2e-6,error,") && rows[2].contains("insect.mass_kg"),
        "{}",
        rows[2]
    );
    // The same envelope for a heavier insect is refused.
    let heavy = dir.path().join("heavy.toml");
    std::fs::write(&heavy, "[insect]\nmass_kg = 2.2e-6\n").unwrap();
    let env2 = dir.path().join("env2");
    let o = vinsect(
        &[
            "envelope",
            heavy.to_str().unwrap(),
            "--out",
            env2.to_str().unwrap(),
            "--vx",
            "0:0.5:2",
            "--vy",
            "0:0:1",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(
        &scenario,
        "[control]\ngain = \"scheduled\"\nenvelope_file = \"env2/envelope.csv\"\n[sim]\nduration_s = 0.5\n",
    )
    .unwrap();
    let o = vinsect(
        &["run", scenario.to_str().unwrap(), "--out", "out"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("insect.mass_kg") && e.contains("control.envelope_file"),
        "{e}"
    );
}
