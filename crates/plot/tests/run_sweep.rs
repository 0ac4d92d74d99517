//! `plot_run` and `plot_sweep` on small generated directories.

use std::fmt::Write as _;
use std::path::Path;

use vinsect_plot::{PlotError, TRAJECTORY_HEADER, plot_run, plot_sweep, plot_sweep_with_params};

fn write_trajectory(dir: &Path, rows: usize) {
    let mut s = TRAJECTORY_HEADER.join(",");
    s.push('\n');
    for i in 0..rows {
        let t = i as f64 * 0.01;
        let sat = u8::from((3..6).contains(&i));
        writeln!(
            s,
            "{t},{},{},0.1,0.0,{},{},{},{},0.05,0.0,{sat}",
            0.001 * t,
            0.002 * (t * 3.0).sin(),
            2.0 * (t * 10.0).sin(),
            97.1 + (t * 5.0).cos(),
            4.9e-6 + 1e-7 * t,
            1e-7 * (t * 4.0).sin(),
        )
        .unwrap();
    }
    std::fs::write(dir.join("trajectory.csv"), s).unwrap();
}

fn names(files: &[std::path::PathBuf]) -> Vec<String> {
    files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect()
}

#[test]
fn plot_run_writes_the_three_figures() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    std::fs::create_dir(&run).unwrap();
    write_trajectory(&run, 50);
    std::fs::write(
        run.join("summary.json"),
        r#"{"steps": 50, "duration_s": 0.5, "final_state": [0,0,0,0],
            "final_distance_m": 0.01, "settle_time_s": null,
            "trim": {"theta_bar_deg": 0.5, "phi_bar_deg": 97.1, "mass_kg": 1e-6}}"#,
    )
    .unwrap();
    let out = dir.path().join("figs");
    let files = plot_run(&run, &out).unwrap();
    assert_eq!(
        names(&files),
        [
            "path.svg",
            "path.png",
            "inputs.svg",
            "inputs.png",
            "forces.svg",
            "forces.png"
        ]
    );
    assert!(files.iter().all(|f| f.is_file()));
    let inputs = std::fs::read_to_string(out.join("inputs.svg")).unwrap();
    assert!(inputs.contains("trim φ̄ = 97.1°"), "φ̄ line missing");
    assert!(inputs.contains("trim θ̄ = 0.5°"), "θ̄ line missing");
    assert!(inputs.contains("saturated"));
    let forces = std::fs::read_to_string(out.join("forces.svg")).unwrap();
    assert!(
        forces.contains("weight m g = 9.81 µN"),
        "weight line missing"
    );
    assert!(forces.contains("force (µN)"));
    let path = std::fs::read_to_string(out.join("path.svg")).unwrap();
    for text in ["x (m)", "y (m)", "start", "end", "target (look-ahead)"] {
        assert!(path.contains(text), "path figure lacks {text:?}");
    }
}

#[test]
fn plot_run_without_summary_or_with_one_row() {
    let dir = tempfile::tempdir().unwrap();
    write_trajectory(dir.path(), 1);
    let files = plot_run(dir.path(), &dir.path().join("out")).unwrap();
    assert_eq!(files.len(), 6);
    let forces = std::fs::read_to_string(dir.path().join("out/forces.svg")).unwrap();
    assert!(!forces.contains("weight"));
}

#[test]
fn plot_run_bad_header_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("trajectory.csv"), "t_s,x,y\n0,0,0\n").unwrap();
    let err = plot_run(dir.path(), &dir.path().join("out")).unwrap_err();
    assert!(matches!(err, PlotError::BadHeader { .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("trajectory.csv"), "{msg}");
    assert!(msg.contains("x_m"), "{msg}");
}

#[test]
fn plot_run_bad_number_names_file_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    write_trajectory(dir.path(), 3);
    let path = dir.path().join("trajectory.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[2] = lines[2].replacen("0.1", "fast", 1); // data row 2, column vx_m_s
    std::fs::write(&path, lines.join("\n")).unwrap();
    let err = plot_run(dir.path(), &dir.path().join("out")).unwrap_err();
    match &err {
        PlotError::BadNumber {
            path: p,
            row,
            line,
            column,
            value,
        } => {
            assert_eq!(p, &path);
            assert_eq!((*row, *line), (2, 3));
            assert_eq!(column, "vx_m_s");
            assert_eq!(value, "fast");
        }
        other => panic!("unexpected error {other}"),
    }
    assert!(err.to_string().contains("trajectory.csv"));
}

#[test]
fn plot_run_missing_files_and_bad_json() {
    let dir = tempfile::tempdir().unwrap();
    let err = plot_run(dir.path(), &dir.path().join("out")).unwrap_err();
    assert!(matches!(err, PlotError::Io { .. }));
    assert!(err.to_string().contains("trajectory.csv"), "{err}");

    write_trajectory(dir.path(), 5);
    std::fs::write(dir.path().join("summary.json"), "{ not json").unwrap();
    let err = plot_run(dir.path(), &dir.path().join("out")).unwrap_err();
    assert!(matches!(err, PlotError::Json { .. }));
    assert!(err.to_string().contains("summary.json"), "{err}");

    std::fs::write(
        dir.path().join("trajectory.csv"),
        TRAJECTORY_HEADER.join(","),
    )
    .unwrap();
    let err = plot_run(dir.path(), &dir.path().join("out")).unwrap_err();
    assert!(matches!(err, PlotError::NoData { .. }), "{err}");
}

fn write_sweep(dir: &Path) {
    let mut s = String::from(
        "insect.mass_kg,control.q_diag,settle_time_s,final_distance_m,saturated_steps,status,error\n",
    );
    for m in [0.8e-6, 1.0e-6, 1.2e-6] {
        for (k, q) in ["[1, 1, 1, 1]", "[10, 10, 1, 1]"].iter().enumerate() {
            writeln!(
                s,
                "{m},\"{q}\",{},{},{},ok,",
                m * 1e6 + k as f64,
                1e-3,
                k * 3
            )
            .unwrap();
        }
    }
    s.push_str("2e-6,\"[1, 1, 1, 1]\",,,,error,\"diverged, |x| > 1 m\"\n");
    s.push_str("1.4e-6,\"[1, 1, 1, 1]\",,0.002,,ok,\n"); // empty cells are skipped
    std::fs::write(dir.join("sweep.csv"), s).unwrap();
}

#[test]
fn plot_sweep_detects_parameters_and_skips_errors() {
    let dir = tempfile::tempdir().unwrap();
    write_sweep(dir.path());
    let out = dir.path().join("figs");
    let files = plot_sweep(dir.path(), &out).unwrap();
    assert_eq!(
        names(&files),
        [
            "sweep_settle_time_s.svg",
            "sweep_settle_time_s.png",
            "sweep_final_distance_m.svg",
            "sweep_final_distance_m.png",
            "sweep_saturated_steps.svg",
            "sweep_saturated_steps.png",
        ]
    );
    let svg = std::fs::read_to_string(out.join("sweep_settle_time_s.svg")).unwrap();
    assert!(svg.contains("insect.mass_kg"));
    assert!(svg.contains("settle time (s)"));
    assert!(svg.contains("control.q_diag = [1, 1, 1, 1]"));
    assert!(svg.contains("control.q_diag = [10, 10, 1, 1]"));
}

#[test]
fn plot_sweep_with_a_categorical_first_parameter() {
    let dir = tempfile::tempdir().unwrap();
    write_sweep(dir.path());
    let out = dir.path().join("figs");
    let files =
        plot_sweep_with_params(dir.path(), &out, &["control.q_diag", "insect.mass_kg"]).unwrap();
    assert_eq!(files.len(), 6);
    let svg = std::fs::read_to_string(out.join("sweep_settle_time_s.svg")).unwrap();
    assert!(
        svg.contains("[10, 10, 1, 1]"),
        "category tick label missing"
    );
    assert!(svg.contains("insect.mass_kg = 1e-6") || svg.contains("insect.mass_kg = 0.000001"));

    let err = plot_sweep_with_params(dir.path(), &out, &["nope"]).unwrap_err();
    assert!(matches!(err, PlotError::BadHeader { .. }));
    assert!(err.to_string().contains("sweep.csv"), "{err}");
}

#[test]
fn plot_sweep_without_usable_rows() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("sweep.csv"),
        "a.b,settle_time_s,status,error\n1,,error,boom\n",
    )
    .unwrap();
    let err = plot_sweep(dir.path(), &dir.path().join("out")).unwrap_err();
    assert!(matches!(err, PlotError::NoData { .. }), "{err}");

    std::fs::write(dir.path().join("sweep.csv"), "settle_time_s,status\n1,ok\n").unwrap();
    let err = plot_sweep(dir.path(), &dir.path().join("out")).unwrap_err();
    assert!(matches!(err, PlotError::BadHeader { .. }), "{err}");

    let missing = dir.path().join("nowhere");
    let err = plot_sweep(&missing, &dir.path().join("out")).unwrap_err();
    assert!(err.to_string().contains("sweep.csv"), "{err}");
}
