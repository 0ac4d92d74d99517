//! Writes a set of sample figures (and synthetic run/sweep plots) for visual checks:
//! `cargo run -p vinsect-plot --example gallery -- OUT_DIR`.

use std::f64::consts::PI;
use std::io::Write;
use std::path::PathBuf;

use vinsect_plot::{
    Figure, MultiPanel, Panel, RefLine, Series, Span, Style, plot_run, plot_sweep, render,
    render_panels,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "gallery".into()));
    std::fs::create_dir_all(&out)?;

    // Lines, reference lines, spans, markers.
    let t: Vec<f64> = (0..=400).map(|i| f64::from(i) * 0.005).collect();
    let fig = Figure {
        title: "Angles against time".into(),
        x_label: "t (s)".into(),
        y_label: "angle (°)".into(),
        series: vec![
            Series::line(
                "φ",
                t.iter()
                    .map(|&t| (t, 97.1 + 8.0 * (2.0 * PI * t).sin() * (-t).exp()))
                    .collect(),
            ),
            Series::dashed(
                "θ",
                t.iter()
                    .map(|&t| (t, 40.0 + 20.0 * (2.0 * PI * 1.5 * t).cos()))
                    .collect(),
            ),
            Series::markers(
                "look-ahead targets",
                (0..10)
                    .map(|i| (f64::from(i) * 0.2, 60.0 + f64::from(i)))
                    .collect(),
            ),
        ],
        hlines: vec![
            RefLine::new(97.1, "trim φ̄ = 97.1°"),
            RefLine::new(90.0, "physical limit φ = 90°"),
        ],
        vlines: vec![RefLine::new(1.0, "gust")],
        spans: vec![
            Span::new(0.2, 0.6, "rising"),
            Span::new(1.2, 1.5, "descending"),
        ],
        ..Default::default()
    };
    render(&fig, &out.join("lines"))?;

    // Log-log convergence.
    let n: Vec<f64> = (1..=12).map(|k| 2f64.powi(k)).collect();
    let fig = Figure {
        title: "Convergence of the lift coefficient".into(),
        x_label: "number of blade elements N".into(),
        y_label: "relative change".into(),
        series: vec![
            Series::new(
                "|C(N) − C(2N)| / |C(2N)|",
                n.iter().map(|&n| (n, 3.0 / (n * n))).collect(),
                Style::LineMarkers,
            ),
            Series::dashed("O(N⁻²)", n.iter().map(|&n| (n, 1.0 / (n * n))).collect()),
        ],
        hlines: vec![RefLine::new(1e-6, "tolerance 10⁻⁶")],
        x_log: true,
        y_log: true,
        ..Default::default()
    };
    render(&fig, &out.join("loglog"))?;

    // Multi-panel.
    let mp = MultiPanel {
        title: "Wing inputs".into(),
        x_label: "t (s)".into(),
        panels: vec![
            Panel {
                y_label: "θ (°)".into(),
                series: vec![Series::line(
                    "θ",
                    t.iter().map(|&t| (t, 10.0 * (3.0 * t).sin())).collect(),
                )],
                hlines: vec![RefLine::new(0.0, "trim θ̄ = 0°")],
                ..Default::default()
            },
            Panel {
                y_label: "φ (°)".into(),
                series: vec![
                    Series::line("φ", t.iter().map(|&t| (t, 97.0 + 1000.0 * t)).collect())
                        .with_color(1),
                ],
                ..Default::default()
            },
        ],
        spans: vec![Span::new(0.5, 0.7, "saturated")],
        ..Default::default()
    };
    render_panels(&mp, &out.join("panels"))?;

    // Synthetic run directory.
    let run = out.join("run_demo");
    std::fs::create_dir_all(&run)?;
    let mut f = std::fs::File::create(run.join("trajectory.csv"))?;
    writeln!(
        f,
        "t_s,x_m,y_m,vx_m_s,vy_m_s,theta_deg,phi_deg,p_n,h_n,target_x_m,target_y_m,saturated"
    )?;
    for i in 0..=2000 {
        let t = f64::from(i) * 0.001;
        let x = 0.05 * (1.0 - (-3.0 * t).exp());
        let y = 0.02 * (t * 4.0).sin() * (-t).exp();
        let tx = (0.05f64).min(0.01 + 0.03 * t);
        let ty = 0.0;
        let th = 5.0 * (20.0 * t).sin() * (-2.0 * t).exp();
        let ph = 97.1 + 15.0 * (-3.0 * t).exp() * (10.0 * t).cos();
        let p = 5e-6 * (1.0 + 0.2 * (-3.0 * t).exp() * (10.0 * t).cos());
        let h = 1e-6 * (10.0 * t).sin() * (-3.0 * t).exp();
        let sat = i32::from((100..200).contains(&i) || (700..720).contains(&i));
        writeln!(f, "{t},{x},{y},0,0,{th},{ph},{p},{h},{tx},{ty},{sat}")?;
    }
    std::fs::write(
        run.join("summary.json"),
        r#"{"steps":2000,"duration_s":2.0,"final_distance_m":0.001,"settle_time_s":1.2,"trim":{"theta_bar_deg":0.0,"phi_bar_deg":97.1,"mass_kg":1.0e-6,"weight_n":9.81e-6}}"#,
    )?;
    plot_run(&run, &out.join("run_demo_figs"))?;

    // Synthetic sweep.
    let sweep = out.join("sweep_demo");
    std::fs::create_dir_all(&sweep)?;
    let mut f = std::fs::File::create(sweep.join("sweep.csv"))?;
    writeln!(
        f,
        "insect.mass_kg,control.q_diag,settle_time_s,final_distance_m,saturated_steps,status,error"
    )?;
    for m in [0.8e-6, 1.0e-6, 1.2e-6, 1.4e-6] {
        for (qi, q) in ["[1, 1, 1, 1]", "[10, 10, 1, 1]", "[100, 100, 1, 1]"]
            .iter()
            .enumerate()
        {
            let st = 0.5 + m * 1e6 * (1.0 + qi as f64 * 0.3);
            writeln!(
                f,
                "{m},\"{q}\",{st},{},{},ok,",
                1e-3 / (1.0 + qi as f64),
                (m * 1e7) as i32 * qi as i32
            )?;
        }
    }
    writeln!(f, "2e-6,\"[1, 1, 1, 1]\",,,,error,\"diverged: |x| > 1 m\"")?;
    plot_sweep(&sweep, &out.join("sweep_demo_figs"))?;

    // Sweep with a categorical first parameter.
    let sweep2 = out.join("sweep_cat");
    std::fs::create_dir_all(&sweep2)?;
    let mut f = std::fs::File::create(sweep2.join("sweep.csv"))?;
    writeln!(f, "control.q_diag,settle_time_s,status,error")?;
    for (i, q) in ["[1, 1, 1, 1]", "[10, 10, 1, 1]", "[100, 100, 1, 1]"]
        .iter()
        .enumerate()
    {
        writeln!(f, "\"{q}\",{},ok,", 1.0 / (1.0 + i as f64))?;
    }
    plot_sweep(&sweep2, &out.join("sweep_cat_figs"))?;
    // Awkward input: no data, one point, constant data, huge range, long labels.
    let awkward = [
        (
            "awkward_empty",
            Figure {
                title: "No data".into(),
                series: vec![Series::line("empty", vec![])],
                ..Default::default()
            },
        ),
        (
            "awkward_single",
            Figure {
                title: "One point".into(),
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                series: vec![Series::line("one", vec![(0.01, 0.02)])],
                equal_aspect: true,
                ..Default::default()
            },
        ),
        (
            "awkward_constant",
            Figure {
                title: "Constant".into(),
                series: vec![Series::line(
                    "flat",
                    (0..10).map(|i| (f64::from(i), 5.0)).collect(),
                )],
                ..Default::default()
            },
        ),
        (
            "awkward_huge",
            Figure {
                title: "Huge".into(),
                series: vec![Series::line(
                    "wide",
                    vec![(-1e300, 1e-300), (1e300, -1e-300), (f64::NAN, 1.0)],
                )],
                ..Default::default()
            },
        ),
        (
            "awkward_long",
            Figure {
                title: "a <b> & \"c\" — very long title ".repeat(3),
                y_label: "a long y label with units (kg m² s⁻²)".into(),
                series: vec![Series::line(
                    "a rather long legend entry for one series",
                    vec![(0.0, 0.0), (1.0, 1.0)],
                )],
                ..Default::default()
            },
        ),
    ];
    for (name, fig) in awkward {
        render(&fig, &out.join(name))?;
    }
    println!("wrote {}", out.display());
    Ok(())
}
