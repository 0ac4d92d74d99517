//! The report's figures: descriptions for `vinsect-plot` (which writes SVG and PNG).
//! Figs. 8–10 and 13 are the plotting crate's own run figures, the same `vinsect plot`
//! draws, made from the flights in memory; the report adds its marks to them.

use std::path::{Path, PathBuf};

use vinsect_bem::InstantForce;
use vinsect_plot::figure::{BLACK, BLUE, GREEN, GREY, ORANGE, PURPLE, SKY, VERMILLION};
use vinsect_plot::{
    Anchor, Figure, Legend, Note, Panel, RefLine, RunData, RunInfo, Sample, Series, Span, Style,
    run, write,
};

use crate::analysis::{CLIMB_DEADBAND_M_S, Phase, Settle, Tracking};
use crate::report::{Inputs, f, pct};
use crate::runs::Run;

/// Newtons to micronewtons.
const UN: f64 = 1e6;

/// The file stem (under `figures/`) and the caption of each figure, in report order.
pub const FIGURES: [(&str, &str); 18] = [
    ("fig08_path", "Paper Fig. 8: the flight path to the target"),
    ("fig09_inputs", "Paper Fig. 9: θ and φ against time"),
    ("fig10_forces", "Paper Fig. 10: 2H and 2P against time"),
    (
        "fig12_tracking_path",
        "Paper Fig. 12: tracking the reference curve",
    ),
    (
        "fig13_tracking_inputs",
        "Paper Fig. 13: θ and φ while tracking",
    ),
    ("lift_vs_phi", "Hover lift against stroke amplitude"),
    ("phi_bar_vs_mass", "Hover amplitude against body mass"),
    ("wingbeat_hover", "One wing beat at hover"),
    ("convergence", "Convergence of the hover lift"),
    (
        "envelope_theta",
        "Trim stroke angle θ̄ over the velocity plane (docs/model.md §9.1)",
    ),
    (
        "envelope_phi",
        "Trim stroke amplitude φ̄ over the velocity plane, φ̄ > 90° marked",
    ),
    (
        "envelope_damping",
        "Damping derivatives against forward speed",
    ),
    ("envelope_modes", "Closed-loop modes against forward speed"),
    (
        "variants_path",
        "The flight to (5, 3) m with each controller variant",
    ),
    (
        "variants_speed",
        "Speed on the flight to (5, 3) m with each controller variant",
    ),
    (
        "gust_excursion",
        "Peak excursion after a side gust against its amplitude, by sensing delay",
    ),
    (
        "delay_margin",
        "Spectral radius of the delayed hover loop against the delay, the fly's latencies marked",
    ),
    (
        "power_flights",
        "Aerodynamic power per wing during the paper's flights",
    ),
];

/// A flight as the plotting crate's run data: the same numbers `trajectory.csv` and
/// `summary.json` hold.
pub fn run_data(run: &Run) -> RunData {
    let trim = &run.sim.design().trim;
    let fs = run.flight.final_state;
    RunData {
        samples: run
            .flight
            .records
            .iter()
            .map(|r| Sample {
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
                saturated: r.saturated,
            })
            .collect(),
        info: RunInfo {
            name: run.preset.to_string(),
            theta_bar_deg: Some(trim.theta.to_degrees()),
            phi_bar_deg: Some(trim.phi.to_degrees()),
            weight_n: Some(run.weight()),
            dt_s: Some(run.config().sim.dt_s),
            final_position: Some((fs[0], fs[1])),
            // The report's flights are averaged; its within-stroke section draws its own.
            substeps_per_beat: None,
        },
        substeps: None,
    }
}

/// Draws every figure into `dir`; returns the files written.
pub fn draw_all(dir: &Path, x: &Inputs) -> Result<Vec<PathBuf>, String> {
    let figs = [
        ("fig08_path", fig08(x)),
        ("fig09_inputs", fig09(x)),
        ("fig10_forces", fig10(x)),
        ("fig12_tracking_path", fig12(x)),
        ("fig13_tracking_inputs", fig13(x)),
        ("lift_vs_phi", lift_vs_phi(x)),
        ("phi_bar_vs_mass", phi_bar_vs_mass(x)),
        ("wingbeat_hover", wingbeat(x)),
        ("convergence", convergence(x)),
    ];
    let mut files = Vec::new();
    for (stem, fig) in &figs {
        files.extend(write(fig, &dir.join(stem)).map_err(|e| e.to_string())?);
    }
    Ok(files)
}

/// Fig. 8: the run's path figure, with the straight line and the largest distance from
/// it that claim 1 measures.
fn fig08(x: &Inputs) -> Figure {
    let sc = &x.p2p.config().scenario;
    let pp = &x.pp;
    let (p, foot) = pp.max_line_point;
    let mut fig = run::path_figure(&run_data(x.p2p));
    let panel = &mut fig.panels[0];
    panel.series.insert(
        0,
        Series::dashed(
            "straight line start → target",
            vec![(sc.start[0], sc.start[1]), (sc.target[0], sc.target[1])],
        )
        .color(BLACK)
        .width(0.7),
    );
    panel.series.push(
        Series::line(
            "largest distance (claim 1)",
            vec![(foot.x, foot.y), (p.x, p.y)],
        )
        .color(VERMILLION)
        .width(1.6),
    );
    panel.notes.push(
        Note::new(
            (p.x, p.y),
            format!(
                "{} cm = {} of the line",
                f(100.0 * pp.max_line_distance_m, 2),
                pct(pp.max_line_distance_m / pp.straight_length_m, 1)
            ),
            Anchor::SE,
        )
        .color(VERMILLION),
    );
    fig
}

/// Marks the settling of a signal in a panel: the band around its final value and the
/// time it stays within it from.
fn mark_settling(panel: &mut Panel, s: &Settle, last: f64, what: &str) {
    panel
        .spans
        .push(Span::y(last - s.band, last + s.band, "±5 % band", GREY));
    panel.lines.push(
        RefLine::v(s.time_s, format!("{what} settled, {} s", f(s.time_s, 2))).color(VERMILLION),
    );
}

/// Fig. 9: θ and φ with the settling times of claims 2 and 3.
fn fig09(x: &Inputs) -> Figure {
    let data = run_data(x.p2p);
    let last = data.samples.last().expect("a flight has records");
    let mut fig = run::inputs_figure(&data);
    mark_settling(&mut fig.panels[0], &x.pp.theta_settle, last.theta_deg, "θ");
    mark_settling(&mut fig.panels[1], &x.pp.phi_settle, last.phi_deg, "φ");
    fig
}

/// Fig. 10: 2H/(m g) and 2P/(m g), linear and log time, with the 5 % and 1/e settling
/// times of claim 4.
fn fig10(x: &Inputs) -> Figure {
    let data = run_data(x.p2p);
    let w = x.p2p.weight();
    let value_at = |t: f64, pick: fn(&Sample) -> f64| {
        data.samples
            .iter()
            .find(|s| s.t_s >= t - 1e-12)
            .map_or(f64::NAN, |s| 2.0 * pick(s) / w)
    };
    let h = |s: &Sample| s.h_n;
    let p = |s: &Sample| s.p_n;
    let (e_h, e_p) = (x.pp.other_bands[2][2], x.pp.other_bands[3][2]);
    let five = vec![
        (
            x.pp.lift_settle.time_s,
            value_at(x.pp.lift_settle.time_s, h),
        ),
        (
            x.pp.thrust_settle.time_s,
            value_at(x.pp.thrust_settle.time_s, p),
        ),
    ];
    let one_e = vec![
        (e_h.time_s, value_at(e_h.time_s, h)),
        (e_p.time_s, value_at(e_p.time_s, p)),
    ];
    let mut fig = run::forces_figure(&data);
    for (i, panel) in fig.panels.iter_mut().enumerate() {
        panel
            .series
            .push(Series::markers("", five.clone()).color(BLACK).marker(3.5));
        panel.series.push(
            Series::new("", one_e.clone(), Style::OpenMarkers)
                .color(BLACK)
                .marker(3.5),
        );
        if i == 1 {
            for &(t, v) in &five {
                panel
                    .notes
                    .push(Note::new((t, v), format!("{} s", f(t, 2)), Anchor::NE));
            }
            for &(t, v) in &one_e {
                panel
                    .notes
                    .push(Note::new((t, v), format!("{} s", f(t, 2)), Anchor::SW));
            }
        }
    }
    fig
}

/// Fig. 12: the path against the curve, and below it the distance to the curve that
/// claim 10 measures.
fn fig12(x: &Inputs) -> Figure {
    let (trun, tr) = (x.track, &x.tr);
    let data = run_data(trun);
    let curve = trun.curve.as_deref().expect("a tracking run has a curve");
    let n = 400;
    let curve_pts: Vec<(f64, f64)> = (0..=n)
        .map(|k| curve.point(curve.param_end() * f64::from(k) / f64::from(n)))
        .map(|p| (p.x, p.y))
        .collect();
    let every = (1.0 / trun.config().sim.dt_s).round().max(1.0) as usize;
    let targets: Vec<(f64, f64)> = data
        .samples
        .iter()
        .step_by(every)
        .map(|r| (r.target_x_m, r.target_y_m))
        .collect();
    let mut path = run::path_figure(&data).panels.remove(0);
    path.series.retain(|s| s.label != "look-ahead target");
    path.series.insert(
        0,
        Series::dashed("reference curve", curve_pts)
            .color(BLACK)
            .width(0.7),
    );
    path.series.push(
        Series::markers("look-ahead target, 1/s", targets)
            .color(VERMILLION)
            .marker(1.3),
    );
    path.series.push(
        Series::markers("", vec![(tr.peak.x, tr.peak.y)])
            .color(PURPLE)
            .marker(3.0),
    );
    path.notes
        .push(Note::new((tr.peak.x, tr.peak.y), "extreme point", Anchor::N).color(PURPLE));
    path = path.tag("(a)").height(3.0).y_range(-0.05, 1.08);
    let dev_max = trun.summary_f64("/max_deviation_m");
    let dev_x = trun.summary_f64("/max_deviation_x_m");
    let rms = trun.summary_f64("/rms_deviation_m");
    let window = crate::analysis::PEAK_WINDOW_M;
    let dist = Panel::new("x (m)", "distance (cm)")
        .tag("(b)")
        .height(1.4)
        .series(
            Series::line(
                "distance to the curve",
                tr.distances.iter().map(|&(x, d)| (x, 100.0 * d)).collect(),
            )
            .color(BLUE),
        )
        .series(
            Series::markers("", vec![(dev_x, 100.0 * dev_max)])
                .color(VERMILLION)
                .marker(3.0),
        )
        .span(Span::x(
            tr.peak.x - window,
            tr.peak.x + window,
            format!("±{} m of the peak", f(window, 1)),
            PURPLE,
        ))
        .line(
            RefLine::h(100.0 * rms, format!("RMS {} cm", f(100.0 * rms, 2)))
                .label_at(1.03, Anchor::NW),
        )
        .line(
            RefLine::h(
                100.0 * crate::analysis::TRACK_RMS_MAX_M,
                format!(
                    "RMS limit {} cm",
                    f(100.0 * crate::analysis::TRACK_RMS_MAX_M, 0)
                ),
            )
            .label_at(1.03, Anchor::SW),
        )
        .note(
            Note::new(
                (dev_x, 100.0 * dev_max),
                format!("{} cm", f(100.0 * dev_max, 2)),
                Anchor::E,
            )
            .color(VERMILLION),
        )
        .y_range(0.0, 100.0 * crate::analysis::TRACK_RMS_MAX_M * 1.15);
    let mut fig = Figure::new(12.5)
        .panel(path.equal_aspect())
        .panel(dist)
        .share_x();
    fig.panels[0].x.range = Some((-0.04, 1.04));
    fig
}

/// The rising and descending intervals of the tracking flight, shaded.
fn phase_spans(tr: &Tracking) -> Vec<Span> {
    let band = f(CLIMB_DEADBAND_M_S, 2);
    tr.spans
        .iter()
        .filter(|s| s.2 != Phase::Level)
        .map(|&(t0, t1, p)| {
            if p == Phase::Rising {
                Span::x(t0, t1, format!("ẏ > {band} m/s"), ORANGE)
            } else {
                Span::x(t0, t1, format!("ẏ < −{band} m/s"), SKY)
            }
        })
        .collect()
}

/// Fig. 13: θ − θ̄ and φ − φ̄ on one axis (claim 11), with the phases of claims 8–9.
fn fig13(x: &Inputs) -> Figure {
    let mut fig = run::deviations_figure(&run_data(x.track)).expect("the run has a trim");
    let panel = &mut fig.panels[0];
    panel.series[0].label = format!("θ − θ̄ (SD {}°)", f(x.tr.sd_theta_deg, 2));
    panel.series[1].label = format!("φ − φ̄ (SD {}°)", f(x.tr.sd_phi_deg, 2));
    panel.spans.extend(phase_spans(&x.tr));
    panel.y.range = Some((-2.5, 5.5));
    fig.height_cm = 7.5;
    fig
}

/// Hover lift against φ: the model, the model without added mass, the artefact at φ = 0
/// and the range beyond a real wing.
fn lift_vs_phi(x: &Inputs) -> Figure {
    let fb = &x.fb;
    let wb = fb.weight_n * UN;
    let to_un = |c: &[(f64, f64)]| c.iter().map(|&(p, l)| (p, l * UN)).collect::<Vec<_>>();
    let h0 = fb.lift_curve[0].1 * UN;
    let mut panel = Panel::new("φ, half-amplitude (°)", "2H (µN), at rest, θ = 0")
        .span(Span::x(90.0, 180.0, "φ > 90°: beyond a real wing", GREY))
        .series(Series::line("this model", to_un(&fb.lift_curve)).color(BLUE))
        .series(
            Series::dashed(
                "without the added-mass force",
                to_un(&fb.lift_curve_no_added_mass),
            )
            .color(VERMILLION),
        )
        .line(RefLine::h(wb, format!("weight {} µN", f(wb, 2))).label_at(2.0, Anchor::NE))
        .line(
            RefLine::v(
                fb.paper_phi_deg,
                format!("paper: {}°", f(fb.paper_phi_deg, 0)),
            )
            .label_at(0.55 * wb, Anchor::E),
        )
        .line(
            RefLine::v(fb.phi_bar_deg, format!("φ̄ = {}°", f(fb.phi_bar_deg, 2)))
                .label_at(2.2 * wb, Anchor::W)
                .color(BLUE),
        )
        .note(
            Note::new(
                (0.0, h0),
                format!("{} µN at φ = 0: added-mass artefact", f(h0, 2)),
                Anchor::NE,
            )
            .color(BLUE),
        )
        .legend(Legend::UpperLeft);
    if let Ok(p) = x.var.no_added_mass {
        panel = panel.line(
            RefLine::v(p, format!("{}°", f(p, 2)))
                .label_at(1.6 * wb, Anchor::E)
                .color(VERMILLION),
        );
    }
    Figure::new(7.5).panel(panel)
}

/// φ̄ against mass, with and without added mass; where the artefact alone holds the
/// insect up the curve becomes steep.
fn phi_bar_vs_mass(x: &Inputs) -> Figure {
    let s = &x.sweep;
    let pts = |v: &[(f64, Option<f64>)]| {
        v.iter()
            .filter_map(|&(m, p)| p.map(|p| (m * 1e6, p)))
            .collect::<Vec<_>>()
    };
    let paper_mg = x.p2p.config().insect.mass_kg * 1e6;
    let m0 = s.artefact_mass_kg * 1e6;
    let probe = 0.2e-6;
    let at_probe = s
        .with_added_mass
        .iter()
        .find(|(m, _)| (m - probe).abs() < 1e-12)
        .and_then(|(_, p)| *p)
        .unwrap_or(f64::NAN);
    let panel = Panel::new("m (mg)", "trim φ̄, half-amplitude (°)")
        .span(Span::y(90.0, 180.0, "", GREY))
        .note(Note::new(
            (3.05, 140.0),
            "φ̄ > 90°: beyond a real wing",
            Anchor::NW,
        ))
        .series(Series::line("this model", pts(&s.with_added_mass)).color(BLUE))
        .series(Series::dashed("without added mass", pts(&s.without_added_mass)).color(VERMILLION))
        .line(
            RefLine::v(m0, format!("{} mg: lifted by the artefact alone", f(m0, 3)))
                .label_at(176.0, Anchor::SE),
        )
        .line(
            RefLine::v(paper_mg, format!("paper's {} mg", f(paper_mg, 1)))
                .label_at(160.0, Anchor::SE),
        )
        .line(RefLine::h(x.fb.paper_phi_deg, "paper's 18°").label_at(0.5, Anchor::NE))
        .note(
            Note::new(
                (probe * 1e6, at_probe),
                format!(
                    "0.2 mg: the artefact carries {}",
                    pct(s.artefact_share(probe), 0)
                ),
                Anchor::SE,
            )
            .color(BLUE),
        )
        .x_range(0.0, 3.1)
        .y_range(0.0, 180.0);
    Figure::new(7.5).panel(panel)
}

/// One wing beat at hover: the angles (which one is the angle of attack) and the force
/// components, with the stroke reversals.
fn wingbeat(x: &Inputs) -> Figure {
    let b = &x.beat;
    let tt: Vec<f64> = b.angles.iter().map(|a| a.0).collect();
    let reversals = |p: Panel| {
        b.reversals
            .iter()
            .fold(p, |p, &r| p.line(RefLine::v(r, "")))
    };
    // One label, low beside the first reversal, where the angles leave room.
    let angles = reversals(Panel::new("τ/T", "angle (°)"))
        .note(Note::new((b.reversals[0], -90.0), "reversal", Anchor::NE))
        .tag("(a)")
        .series(
            Series::line(
                "φ_{w}, flapping",
                b.angles.iter().map(|a| (a.0, a.1)).collect(),
            )
            .color(BLUE),
        )
        .series(
            Series::dashed(
                "α = α′ + 90°, chord",
                b.angles.iter().map(|a| (a.0, a.2)).collect(),
            )
            .color(VERMILLION),
        )
        .series(
            Series::line(
                "α_{e}, angle of attack",
                tt.iter().copied().zip(b.alpha_e.iter().copied()).collect(),
            )
            .color(GREEN),
        );
    let comp = |pick: &dyn Fn(&InstantForce) -> f64| {
        tt.iter()
            .zip(&b.forces)
            .map(|(&t, f)| (t, pick(f) * UN))
            .collect::<Vec<_>>()
    };
    // The components are labelled in place in (b); (c) uses the same colours.
    let forces = |y: &str, tag: &str, pick: fn(&InstantForce) -> [f64; 3]| {
        reversals(Panel::new("τ/T", y))
            .tag(tag)
            .series(Series::line("lift", comp(&|f| pick(f)[0])).color(BLUE))
            .series(Series::line("drag", comp(&|f| pick(f)[1])).color(VERMILLION))
            .series(Series::line("added mass", comp(&|f| pick(f)[2])).color(GREEN))
            .series(Series::dashed("sum", comp(&|f| pick(f).iter().sum())).color(BLACK))
            .legend(Legend::Hidden)
    };
    let at = |tau: f64, pick: &dyn Fn(&InstantForce) -> f64| {
        let i = tt
            .iter()
            .enumerate()
            .min_by(|p, q| (p.1 - tau).abs().total_cmp(&(q.1 - tau).abs()))
            .map_or(0, |p| p.0);
        (tt[i], pick(&b.forces[i]) * UN)
    };
    let mean = b.mean_vertical_n * UN;
    let vertical = forces("vertical components (µN)", "(b)", |f| {
        [f.lift.y, f.drag.y, f.added_mass.y]
    })
    .line(RefLine::h(mean, "mean").label_at(0.27, Anchor::SE))
    .note(Note::new(at(0.6, &|f| f.lift.y), "lift", Anchor::E).color(BLUE))
    .note(
        Note::new(
            at(0.88, &|f| f.lift.y + f.drag.y + f.added_mass.y),
            "sum",
            Anchor::NW,
        )
        .color(BLACK),
    )
    .note(Note::new(at(0.13, &|f| f.drag.y), "drag", Anchor::N).color(VERMILLION))
    .note(Note::new(at(0.87, &|f| f.added_mass.y), "added mass", Anchor::N).color(GREEN));
    let horizontal = forces("horizontal components (µN)", "(c)", |f| {
        [f.lift.x, f.drag.x, f.added_mass.x]
    });
    Figure::new(15.0)
        .panel(angles)
        .panel(vertical)
        .panel(horizontal)
        .share_x()
}

/// Convergence: errors against converged references, and what N_r = 20 costs.
fn convergence(x: &Inputs) -> Figure {
    let c = &x.conv;
    let abs = |v: Vec<(usize, f64)>| {
        v.into_iter()
            .map(|(n, e)| (n as f64, e.abs()))
            .collect::<Vec<_>>()
    };
    let (n_tau, n_r) = (c.defaults.0 as f64, c.defaults.1 as f64);
    let lift_err = crate::analysis::Convergence::at(&c.span_errors(), c.defaults.1);
    let phi_err = crate::analysis::Convergence::at(&c.phi_errors(), c.defaults.1);
    let lift = Panel::new(
        "N_{τ} (samples per beat) or N_{r} (strips)",
        "|H − H_{ref}| / H_{ref}",
    )
    .tag("(a)")
    .x_log()
    .y_log()
    .series(Series::new("N_{τ}, N_{r} = 20", abs(c.tau_errors()), Style::LineMarkers).color(BLUE))
    .series(
        Series::new(
            "N_{r}, N_{τ} = 64",
            abs(c.span_errors()),
            Style::LineMarkers,
        )
        .color(VERMILLION),
    )
    .line(RefLine::v(n_tau, "N_{τ} = 64"))
    .line(RefLine::v(n_r, "N_{r} = 20"))
    .note(
        Note::new(
            (n_r, lift_err.abs()),
            format!("{} lift", signed_pct(lift_err)),
            Anchor::NE,
        )
        .color(VERMILLION),
    );
    let phi = Panel::new("N_{r} (strips)", "|φ̄ − φ̄_{ref}| (°)")
        .tag("(b)")
        .x_log()
        .y_log()
        .series(
            Series::new("N_{r}, N_{τ} = 64", abs(c.phi_errors()), Style::LineMarkers)
                .color(VERMILLION),
        )
        .line(RefLine::v(n_r, "N_{r} = 20"))
        .note(
            Note::new(
                (n_r, phi_err.abs()),
                format!("φ̄ {}°", signed(phi_err, 2)),
                Anchor::NE,
            )
            .color(VERMILLION),
        )
        .legend(Legend::Hidden);
    Figure::new(11.0).panel(lift.height(1.3)).panel(phi)
}

fn signed(v: f64, d: usize) -> String {
    if v >= 0.0 {
        format!("+{}", f(v, d))
    } else {
        format!("−{}", f(-v, d))
    }
}

fn signed_pct(v: f64) -> String {
    format!("{} %", signed(100.0 * v, 2))
}
