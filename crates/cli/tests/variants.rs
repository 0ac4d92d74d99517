//! Wing kinematics and aerodynamic variants (docs/model.md §9.8–9.9) end to end: the
//! paper-equivalent Fourier and tabulated beats give the paper's hover, every variant flies,
//! and each bad input exits with code 2 naming its key, or its file and line.

mod common;

use std::path::Path;

use common::{ok, read, stderr, vinsect};

fn hover_phi(dir: &Path, name: &str, text: &str) -> f64 {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    let o = vinsect(
        &["hover", "--config", file.to_str().unwrap(), "--json"],
        dir,
    );
    assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["phi_bar_deg"].as_f64().unwrap()
}

/// The paper's sinusoid written as a CSV of `n` rows (plus the closing one).
fn sinusoid_csv(n: usize) -> String {
    let mut s = String::from("tau_over_period,stroke_deg,feathering_deg\n");
    for j in 0..=n {
        let u = j as f64 / n as f64;
        let x = 2.0 * std::f64::consts::PI * u;
        s += &format!("{u},{},{}\n", 80.0 * x.sin(), 55.0 * x.cos());
    }
    s
}

#[test]
fn paper_equivalent_beats_give_the_paper_hover() {
    let dir = tempfile::tempdir().unwrap();
    let paper = hover_phi(dir.path(), "paper.toml", "");
    let fourier = hover_phi(
        dir.path(),
        "fourier.toml",
        "[wing.kinematics]\nkind = \"fourier\"\nstroke_sin = [1.0]\nfeathering_cos_deg = [55.0]\n",
    );
    assert!((fourier - paper).abs() < 1e-9, "{fourier} vs {paper}");
    std::fs::create_dir(dir.path().join("beats")).unwrap();
    std::fs::write(dir.path().join("beats/sine.csv"), sinusoid_csv(200)).unwrap();
    let table = hover_phi(
        dir.path(),
        "table.toml",
        "[wing.kinematics]\nkind = \"table\"\ntable_file = \"beats/sine.csv\"\n",
    );
    assert!((table - paper).abs() < 1e-4, "{table} vs {paper}");
    // Every other variant trims too.
    for (i, text) in [
        "[wing.kinematics]\nkind = \"rotation-timing\"\nrotation_duration = 0.15\nrotation_phase = 0.05\n",
        "[aero]\nadded_mass = \"momentum\"\n",
        "[aero]\nrotational = \"sane-dickinson\"\n",
        "[aero]\nrotational_velocity = false\n",
        "[aero]\ncoefficients = \"wang-2004\"\n",
        "[aero]\ngeometry = \"revolving\"\n",
        "[aero]\ncoefficients = \"table\"\ncoefficients_table = [[0.0, 0.0, 0.4], [45.0, 1.2, 1.4], [90.0, 0.0, 2.4]]\n",
    ]
    .iter()
    .enumerate()
    {
        let phi = hover_phi(dir.path(), &format!("v{i}.toml"), text);
        assert!(phi > 30.0 && phi < 180.0, "{text}: {phi}");
    }
}

#[test]
fn bad_variant_inputs_name_their_key_or_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let write = |name: &str, text: &str| std::fs::write(d.join(name), text).unwrap();
    write(
        "short.csv",
        "tau_over_period,stroke_deg,feathering_deg\n0,0,50\n0.5,0,-50\n1,0,50\n",
    );
    write(
        "wrap.csv",
        "tau_over_period,stroke_deg,feathering_deg\n0,0,50\n0.25,80,0\n0.5,0,-50\n0.75,-80,0\n1,3,50\n",
    );
    write(
        "order.csv",
        "tau_over_period,stroke_deg,feathering_deg\n0,0,50\n0.5,80,0\n0.25,0,-50\n0.75,-80,0\n1,0,50\n",
    );
    write(
        "nan.csv",
        "tau_over_period,stroke_deg,feathering_deg\n0,0,50\n0.25,80,0\n0.5,NaN,-50\n0.75,-80,0\n1,0,50\n",
    );
    write(
        "cover.csv",
        "tau_over_period,stroke_deg,feathering_deg\n0.1,0,50\n0.25,80,0\n0.5,0,-50\n0.75,-80,0\n1,0,50\n",
    );
    write(
        "text.csv",
        "tau_over_period,stroke_deg,feathering_deg\n0,0,50\n0.25,eighty,0\n",
    );
    write("header.csv", "t,phi,alpha\n0,0,50\n");
    let table = |f: &str| format!("[wing.kinematics]\nkind = \"table\"\ntable_file = \"{f}\"\n");
    let cases: Vec<(String, &str)> = vec![
        ("[wing.kinematics]\nkind = \"fourier\"\n".into(), "wing.kinematics.stroke_sin"),
        (
            "[wing.kinematics]\nkind = \"fourier\"\nstroke_sin = [1.0]\n".into(),
            "wing.kinematics.feathering_cos_deg",
        ),
        (
            "[wing.kinematics]\nkind = \"fourier\"\nstroke_sin = [1.0]\nfeathering_cos_deg = [95.0]\n".into(),
            "wing.kinematics.feathering_cos_deg",
        ),
        (
            "[wing.kinematics]\nkind = \"rotation-timing\"\nrotation_duration = 0.5\n".into(),
            "wing.kinematics.rotation_duration",
        ),
        (
            "[wing.kinematics]\nkind = \"rotation-timing\"\nrotation_phase = 0.3\n".into(),
            "wing.kinematics.rotation_phase",
        ),
        ("[wing.kinematics]\nkind = \"spline\"\n".into(), "wing.kinematics.kind"),
        ("[wing.kinematics]\nkind = \"table\"\n".into(), "wing.kinematics.table_file"),
        (table("short.csv"), "short.csv` line 4"),
        (table("wrap.csv"), "wrap.csv` line 6"),
        (table("order.csv"), "order.csv` line 4"),
        (table("nan.csv"), "nan.csv` line 4"),
        (table("cover.csv"), "cover.csv` line 2"),
        (table("text.csv"), "text.csv` line 3"),
        (table("header.csv"), "header.csv` line 1"),
        (table("missing.csv"), "missing.csv"),
        (
            "[aero]\nrotational_velocity = false\nrotational = \"walker\"\n".into(),
            "aero.rotational",
        ),
        ("[aero]\nadded_mass = \"virtual\"\n".into(), "aero.added_mass"),
        ("[aero]\ngeometry = \"flat\"\n".into(), "aero.geometry"),
        ("[aero]\ncoefficients = \"table\"\n".into(), "aero.coefficients_table"),
        (
            "[aero]\ncoefficients = \"table\"\ncoefficients_table = [[0.0, 0.0, 0.4], [45.0, 1.2, 1.4]]\n".into(),
            "aero.coefficients_table[1]",
        ),
    ];
    for (i, (text, key)) in cases.iter().enumerate() {
        let file = d.join(format!("bad{i}.toml"));
        std::fs::write(&file, text).unwrap();
        let o = vinsect(&["run", file.to_str().unwrap(), "--out", "o"], d);
        let err = stderr(&o);
        let code = if key.starts_with("missing") { 4 } else { 2 };
        assert_eq!(o.status.code(), Some(code), "case {text:?}: {err}");
        assert!(
            err.contains(key),
            "case {text:?}: message does not name {key}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!d.join("o").exists(), "no output for invalid input");
}

/// `vinsect wingbeat` honours every variant: at a flight condition its mean over the
/// midpoint samples is `vinsect forces` of the same configuration to 1e-12 of the force,
/// and each variant's force differs from the paper model's by more than 1 % (so a trace
/// that ignored the variant could not pass).
#[test]
fn every_variant_traces_to_its_forces() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("beat.csv"), sinusoid_csv(100)).unwrap();
    let variants = [
        ("default", ""),
        (
            "fourier",
            "[wing.kinematics]\nkind = \"fourier\"\nstroke_sin = [1.0, 0.0, 0.1]\n\
             feathering_cos_deg = [50.0, 0.0, 5.0]\n",
        ),
        (
            "rotation",
            "[wing.kinematics]\nkind = \"rotation-timing\"\nrotation_phase = -0.05\n",
        ),
        (
            "table",
            "[wing.kinematics]\nkind = \"table\"\ntable_file = \"beat.csv\"\n",
        ),
        ("wang", "[aero]\ncoefficients = \"wang-2004\"\n"),
        (
            "ctable",
            "[aero]\ncoefficients = \"table\"\n\
             coefficients_table = [[0.0, 0.0, 0.4], [45.0, 1.6, 1.6], [90.0, 0.0, 3.0]]\n",
        ),
        ("sane", "[aero]\nrotational = \"sane-dickinson\"\n"),
        ("momentum", "[aero]\nadded_mass = \"momentum\"\n"),
        (
            "none",
            "[aero]\nadded_mass = \"none\"\nrotational = \"none\"\n",
        ),
        ("revolving", "[aero]\ngeometry = \"revolving\"\n"),
        (
            "fast",
            "[aero]\nkernel = \"fast\"\nadded_mass = \"momentum\"\ngeometry = \"revolving\"\n",
        ),
    ];
    let condition = [
        "--theta-deg",
        "20",
        "--phi-deg",
        "100",
        "--vx",
        "0.8",
        "--vy",
        "0.1",
        "--json",
    ];
    let mut default = None;
    for (name, text) in variants {
        let file = format!("{name}.toml");
        std::fs::write(dir.path().join(&file), text).unwrap();
        let run = |command: &str| {
            let args = [&[command, "--config", &file][..], &condition].concat();
            let o = vinsect(&args, dir.path());
            assert_eq!(o.status.code(), Some(0), "{name} {command}: {}", stderr(&o));
            serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
        };
        let (f, t) = (run("forces"), run("wingbeat"));
        let force = [f["p_n"].as_f64().unwrap(), f["h_n"].as_f64().unwrap()];
        let mean = [
            t["mean_p_n"].as_f64().unwrap(),
            t["mean_h_n"].as_f64().unwrap(),
        ];
        let scale = force[0].hypot(force[1]);
        for i in 0..2 {
            assert!(
                (force[i] - mean[i]).abs() <= 1e-12 * scale,
                "{name}: {force:?} vs {mean:?}"
            );
        }
        let d = *default.get_or_insert(force);
        if name != "default" {
            let effect = (force[0] - d[0]).hypot(force[1] - d[1]);
            // The tabulated sinusoid is the paper's beat to the spline's error.
            let least = if name == "table" { 0.0 } else { 0.01 * scale };
            assert!(effect > least, "{name}: {force:?} vs the default {d:?}");
        }
    }
}

/// A measured beat read from `table_file` is kept in the run's `scenario.toml` (as rows,
/// and the file's path as read), so the run's scenario flies again from its own folder
/// with the same bits, and a sweep whose base file names the table flies it.
#[test]
fn a_measured_beat_is_read_wherever_its_scenario_is_loaded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("sc")).unwrap();
    std::fs::write(d.join("sc/beat.csv"), sinusoid_csv(64)).unwrap();
    std::fs::write(
        d.join("sc/s.toml"),
        "[wing.kinematics]\nkind = \"table\"\ntable_file = \"beat.csv\"\n[sim]\nduration_s = 0.1\n",
    )
    .unwrap();
    ok(&vinsect(&["run", "sc/s.toml", "--out", "first"], d));
    // The run's scenario names the file relative to the working folder, not to `first/`:
    // before, it was looked for as first/sc/beat.csv (exit code 4).
    let again = vinsect(&["run", "first/scenario.toml", "--out", "again"], d);
    ok(&again);
    assert_eq!(
        read(d.join("first/trajectory.csv")),
        read(d.join("again/trajectory.csv")),
        "the run's own scenario.toml flies the same flight"
    );
    // A sweep whose base scenario is the file: the table is read relative to it.
    std::fs::write(
        d.join("sc/w.toml"),
        "base = \"s.toml\"\n[[param]]\npath = \"insect.mass_kg\"\nvalues = [2e-6]\n",
    )
    .unwrap();
    let o = vinsect(&["sweep", "sc/w.toml", "--out", "sw", "--jobs", "1"], d);
    ok(&o);
    let csv = read(d.join("sw/sweep.csv"));
    assert!(
        csv.lines().nth(1).is_some_and(|l| l.contains(",ok,")),
        "{csv}"
    );
    // The same file edited into another beat gives another flight: the file is read.
    let narrower: String = sinusoid_csv(64)
        .lines()
        .enumerate()
        .map(|(i, l)| match (i, l.rsplit_once(',')) {
            (0, _) | (_, None) => format!("{l}\n"),
            (_, Some((head, alpha))) => {
                format!("{head},{}\n", alpha.parse::<f64>().unwrap() * 50.0 / 55.0)
            }
        })
        .collect();
    std::fs::write(d.join("sc/beat.csv"), narrower).unwrap();
    ok(&vinsect(&["run", "sc/s.toml", "--out", "edited"], d));
    assert_ne!(
        read(d.join("first/trajectory.csv")),
        read(d.join("edited/trajectory.csv"))
    );
}
