//! Section 14 of the report: disturbances, sensing delay and power (issue 13; the model is
//! docs/model.md §9.3, §9.5 and §9.7). [`study`] flies and computes, [`section`] writes
//! the Markdown, [`figures`] describes the figures and [`write_data`] writes the gust
//! sweep's `sweep.csv` (the same file `vinsect sweep` writes) and the figure data into the
//! report's `runs/`. Every number is computed here from the library, or is a literature
//! value quoted as a constant with its source.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Vector2;
use vinsect_dynamics::Input;
use vinsect_plot::{Figure, PALETTE, Panel, RefLine, Series, Style};
use vinsect_scenario::config::ScenarioKind;
use vinsect_scenario::margin::MARGIN_KICK_M_S;
use vinsect_scenario::sweep::{self, Base, Row, Sweep, SweepSpec};
use vinsect_scenario::{Config, Simulation, build, margin, presets};

use crate::runs::Run;

// ---------------------------------------------------------------------------------------
// Literature values (quoted; never computed).

/// Sun, M. and Tang, J. (2002). Lift and power requirements of hovering flight in
/// *Drosophila virilis*. *J. Exp. Biol.* 205, 2413–2427 (Summary): "The body-mass-specific
/// power was 28.7 W kg⁻¹" (Navier–Stokes computation, hovering, symmetrical rotation).
pub const SUN_TANG_2002_BODY_W_KG: f64 = 28.7;
/// Ibid. (Summary): "the muscle-mass-specific power was 95.7 W kg⁻¹".
pub const SUN_TANG_2002_MUSCLE_W_KG: f64 = 95.7;
/// Lehmann, F.-O. and Dickinson, M. H. (1997). The changes in power requirements and
/// muscle efficiency during elevated force production in the fruit fly *Drosophila
/// melanogaster*. *J. Exp. Biol.* 200, 1133–1143 (Summary): "At peak capacity, the flight
/// muscles can sustain a mechanical power output of nearly 80 W kg⁻¹ muscle mass at
/// 24 °C", tethered flies (W/kg of muscle).
pub const LEHMANN_DICKINSON_1997_PEAK_MUSCLE_W_KG: f64 = 80.0;
/// Ibid. (Summary): that peak power is "sufficient to generate forces of approximately
/// 150 % of the animal's weight" (ratio).
pub const LEHMANN_DICKINSON_1997_PEAK_FORCE_RATIO: f64 = 1.5;
/// Beatus, T., Guckenheimer, J. M. and Cohen, I. (2015). Controlling roll perturbations in
/// fruit flies. *J. R. Soc. Interface* 12, 20150075 (Abstract): "Flies respond to roll
/// perturbations within 5 ms" (s).
pub const BEATUS_2015_ROLL_LATENCY_S: f64 = 5e-3;
/// Ibid. (Abstract): flies "correct perturbations up to 100° within 30 ± 7 ms" (s).
pub const BEATUS_2015_ROLL_CORRECTION_S: (f64, f64) = (30e-3, 7e-3);
/// Whitehead, S. C., Beatus, T., Canale, L. and Cohen, I. (2015). Pitch perfect: how fruit
/// flies control their body pitch angle. *J. Exp. Biol.* 218, 3508–3519 (Summary): "Flies
/// initiate this corrective process only 10 ± 2 ms after the perturbation onset" (s).
pub const WHITEHEAD_2015_PITCH_LATENCY_S: (f64, f64) = (10e-3, 2e-3);
/// Ibid. (Summary): flies "correct for pitch deflections of up to 40 deg in 29 ± 8 ms" (s).
pub const WHITEHEAD_2015_PITCH_CORRECTION_S: (f64, f64) = (29e-3, 8e-3);

/// The committed sweep file of gust amplitude × delay that the section flies.
pub const GUST_SWEEP: &str = "sweeps/gust-delay.toml";
/// The report's folder (under `runs/`) of the section's data.
pub const FOLDER: &str = "disturbances";
/// The flight of the simulated delay-margin check (s); the kick that starts it is the test
/// suite's, `margin::MARGIN_KICK_M_S`.
pub const MARGIN_FLIGHT_S: f64 = 20.0;

// ---------------------------------------------------------------------------------------
// The study.

/// One flight of the gust sweep.
#[derive(Debug, Clone)]
pub struct GustPoint {
    /// The gust's peak (m/s).
    pub amplitude_m_s: f64,
    /// The sensing delay (controller periods).
    pub delay: u32,
    /// The sweep's row (metrics, error).
    pub row: Row,
}

/// The delay margin, predicted and flown.
#[derive(Debug, Clone)]
pub struct DelayMargin {
    /// The controller period (s).
    pub dt: f64,
    /// The largest stable d of the delay-augmented discrete linear model.
    pub predicted: usize,
    /// The z-plane spectral radius against d.
    pub radius: Vec<(usize, f64)>,
    /// The slowest closed-loop eigenvalue's real part without delay (1/s).
    pub slowest: f64,
    /// Flown (nonlinear hold, kicked): d and whether the excursion shrank from the third
    /// to the last quarter of the flight, with the two peaks (m).
    pub flown: Vec<(usize, bool, f64, f64)>,
}

/// Steady wind: the offset of the paper's regulator, predicted and flown, and with
/// integral action.
#[derive(Debug, Clone)]
pub struct SteadyWind {
    /// The wind (m/s).
    pub wind: Vector2<f64>,
    /// The flight's duration (s).
    pub duration_s: f64,
    /// The linear prediction of the offset (m).
    pub predicted: Vector2<f64>,
    /// The final offset with the paper's LQR (m) and its final speed (m/s).
    pub lqr: (Vector2<f64>, f64),
    /// The final offset with LQI (m) and its final speed (m/s).
    pub lqi: (Vector2<f64>, f64),
    /// The largest distance from the target on the way with LQI (m).
    pub lqi_peak_m: f64,
    /// Mean aerodynamic power per wing in the wind, LQR flight (W).
    pub power_w: Option<f64>,
}

/// The aerodynamic power over one flight, computed from its records as flown.
#[derive(Debug, Clone)]
pub struct FlightPower {
    /// The preset flown.
    pub preset: &'static str,
    /// Mean and largest power per wing over the steps (W).
    pub mean_w: f64,
    /// Largest power per wing (W).
    pub peak_w: f64,
    /// (t, P per wing) every step.
    pub series: Vec<(f64, f64)>,
}

/// The aerodynamic power of one insect.
#[derive(Debug, Clone)]
pub struct Power {
    /// The preset.
    pub preset: &'static str,
    /// Body mass (kg).
    pub mass_kg: f64,
    /// φ̄ (deg).
    pub phi_bar_deg: f64,
    /// The hover trim's power per wing (W).
    pub hover_w: f64,
    /// Its flights (the paper's two for the paper's insect).
    pub flights: Vec<FlightPower>,
}

impl Power {
    /// The body-mass-specific power of both wings (W/kg) for `per_wing` W per wing.
    pub fn w_kg(&self, per_wing: f64) -> f64 {
        2.0 * per_wing / self.mass_kg
    }
}

/// Everything section 14 shows.
pub struct Study {
    /// The gust sweep.
    pub sweep: Sweep,
    /// Its flights, in grid order.
    pub gusts: Vec<GustPoint>,
    /// The delay margin.
    pub margin: DelayMargin,
    /// Steady wind.
    pub wind: SteadyWind,
    /// Power of the paper's insect (with its two flights) and of `melanogaster`.
    pub power: Vec<Power>,
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The paper's insect holding the origin for `duration` s.
fn hold(duration: f64) -> Result<Config, String> {
    let mut c = presets::load("paper-point-to-point").map_err(err)?;
    c.scenario.kind = ScenarioKind::Hold;
    c.scenario.name = "hold".into();
    c.sim.duration_s = Some(duration);
    Ok(c)
}

/// Computes the section's numbers; `p2p`, `track`, `mel` are the report's flights.
pub fn study(
    root: &Path,
    p2p: &Run,
    track: &Run,
    mel: &Run,
    progress: &dyn Fn(&str),
) -> Result<Study, String> {
    progress(&format!("gust sweep {GUST_SWEEP}"));
    let (sweep, gusts) = gust_sweep(root)?;
    progress("delay margin: z-plane eigenvalues and flown holds");
    let margin = delay_margin(p2p)?;
    progress("steady wind: LQR and LQI");
    let wind = steady_wind()?;
    progress("aerodynamic power over the paper's flights");
    let power = vec![power(p2p, &[p2p, track])?, power(mel, &[])?];
    Ok(Study {
        sweep,
        gusts,
        margin,
        wind,
        power,
    })
}

fn gust_sweep(root: &Path) -> Result<(Sweep, Vec<GustPoint>), String> {
    let path = root.join(GUST_SWEEP);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let spec = SweepSpec::parse(&text).map_err(|e| format!("{GUST_SWEEP}: {e}"))?;
    let base = match spec.base().map_err(err)? {
        Base::Preset(p) => presets::load(p).map_err(err)?,
        Base::Inline(t) => sweep::config_from_table(t).map_err(err)?,
        Base::File(f) => return Err(format!("{GUST_SWEEP}: a base file ({f}) is not expected")),
    };
    let s = Sweep::new(&spec, &base).map_err(|e| format!("{GUST_SWEEP}: {e}"))?;
    let mut points = Vec::with_capacity(s.len());
    for i in 0..s.len() {
        let c = s.config(i).map_err(err)?;
        let amplitude_m_s = c
            .wind
            .as_ref()
            .and_then(|w| w.gusts.first())
            .map_or(0.0, |g| g.amplitude_m_s);
        let row = sweep::fly(i, &c).row;
        points.push(GustPoint {
            amplitude_m_s,
            delay: c.control.delay_steps,
            row,
        });
    }
    Ok((s, points))
}

/// Whether the hold with delay `d` is stable, flown (`margin::flown_stability`), with the
/// third and last quarters' peak excursions (m).
fn flies_stably(c: &Config, d: usize) -> Result<(bool, f64, f64), String> {
    let f = margin::flown_stability(c, d as u32, MARGIN_KICK_M_S).map_err(err)?;
    Ok((f.stable, f.third_quarter_peak_m, f.last_quarter_peak_m))
}

fn delay_margin(p2p: &Run) -> Result<DelayMargin, String> {
    let design = p2p.sim.design();
    let dt = p2p.config().sim.dt_s;
    let predicted = margin::predicted_delay_margin(design, dt, 2000)
        .ok_or("the hover loop is stable at every delay up to 2000 periods")?;
    let top = predicted * 3 / 2;
    let mut ds: Vec<usize> = (0..=top).step_by(5).collect();
    ds.extend([predicted, predicted + 1]);
    ds.sort_unstable();
    ds.dedup();
    let radius = ds
        .iter()
        .map(|&d| (d, margin::delayed_loop_radius(design, dt, d)))
        .collect();
    let c = hold(MARGIN_FLIGHT_S)?;
    let mut flown = Vec::new();
    for d in [predicted, predicted + 1] {
        let (stable, third, last) = flies_stably(&c, d)?;
        flown.push((d, stable, third, last));
    }
    let slowest = design
        .care
        .closed_loop_eigenvalues
        .iter()
        .map(|z| z[0])
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(DelayMargin {
        dt,
        predicted,
        radius,
        slowest,
        flown,
    })
}

fn steady_wind() -> Result<SteadyWind, String> {
    let c = presets::load("steady-wind").map_err(err)?;
    let w = c
        .wind
        .as_ref()
        .ok_or("steady-wind has no [wind]")?
        .steady_m_s;
    let wind = Vector2::new(w[0], w[1]);
    let mut sim = Simulation::new(&c).map_err(err)?;
    let run = sim.run();
    if let Some(e) = &run.flight.error {
        return Err(format!("steady-wind: {e}"));
    }
    let predicted = margin::steady_wind_offset(sim.design(), &build::body(&c), wind);
    let fin = |s: &vinsect_dynamics::State| (Vector2::new(s[0], s[1]), s[2].hypot(s[3]));
    let lqr = fin(&run.flight.final_state);
    let mut ci = c.clone();
    ci.control.integral = true;
    ci.output.power = false;
    let runi = Simulation::new(&ci).map_err(err)?.run();
    if let Some(e) = &runi.flight.error {
        return Err(format!("steady-wind with integral action: {e}"));
    }
    let lqi_peak_m = runi
        .flight
        .records
        .iter()
        .map(|r| r.state[0].hypot(r.state[1]))
        .fold(0.0, f64::max);
    Ok(SteadyWind {
        wind,
        duration_s: c.duration(),
        predicted,
        lqr,
        lqi: fin(&runi.flight.final_state),
        lqi_peak_m,
        power_w: run.metrics.mean_power_per_wing_w,
    })
}

/// The hover power of `run`'s insect, and the power at every step of `flights` (still
/// air: the air-relative velocity is the body's), from the records as flown.
fn power(run: &Run, flights: &[&Run]) -> Result<Power, String> {
    let plant = run.sim.plant();
    let trim = &run.sim.design().trim;
    let at = |v: Vector2<f64>, input: &Input| -> Result<f64, String> {
        let forces = plant.forces(v, input).map_err(err)?;
        plant
            .aerodynamic_power(v, input, forces.acceleration)
            .ok_or_else(|| format!("{}: the plant gives no power", run.preset))
    };
    let hover_w = at(
        Vector2::zeros(),
        &Input {
            theta: trim.theta,
            phi: trim.phi,
        },
    )?;
    let mut out = Vec::new();
    for r in flights {
        let mut series = Vec::with_capacity(r.flight.records.len());
        for rec in &r.flight.records {
            let v = Vector2::new(rec.state[2], rec.state[3]);
            series.push((rec.t, at(v, &rec.input)?));
        }
        let mean_w = series.iter().map(|p| p.1).sum::<f64>() / series.len().max(1) as f64;
        let peak_w = series.iter().map(|p| p.1).fold(0.0, f64::max);
        out.push(FlightPower {
            preset: r.preset,
            mean_w,
            peak_w,
            series,
        });
    }
    Ok(Power {
        preset: run.preset,
        mass_kg: plant.mass(),
        phi_bar_deg: trim.phi.to_degrees(),
        hover_w,
        flights: out,
    })
}

// ---------------------------------------------------------------------------------------
// Data files.

/// Writes the gust sweep's `sweep.csv` and `sweep.toml` (as `vinsect sweep` writes them)
/// into `dir/gust-delay/`, and the figure data (`delay_margin.csv`, `power.csv`) into
/// `dir`.
pub fn write_data(s: &Study, dir: &Path) -> Result<(), String> {
    let gusts = dir.join("gust-delay");
    std::fs::create_dir_all(&gusts).map_err(|e| format!("{}: {e}", gusts.display()))?;
    let rows: BTreeMap<usize, String> = s
        .gusts
        .iter()
        .map(|g| (g.row.index, s.sweep.csv_row(&g.row)))
        .collect();
    let mut files = vec![
        (gusts.join("sweep.csv"), s.sweep.csv_text(&rows)),
        (gusts.join("sweep.toml"), s.sweep.resolved_toml()),
    ];
    let mut text = String::from("delay_steps,delay_s,spectral_radius\n");
    for (d, r) in &s.margin.radius {
        let _ = writeln!(text, "{d},{},{r}", *d as f64 * s.margin.dt);
    }
    files.push((dir.join("delay_margin.csv"), text));
    let mut text = String::from("preset,t_s,power_per_wing_w\n");
    for p in &s.power {
        for fl in &p.flights {
            for (t, w) in &fl.series {
                let _ = writeln!(text, "{},{t},{w}", fl.preset);
            }
        }
    }
    files.push((dir.join("power.csv"), text));
    for (path, text) in files {
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Text.

/// `x` with `n` significant digits.
fn sig(x: f64, n: usize) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let e = x.abs().log10().floor() as i32;
    let decimals = (n as i32 - 1 - e).max(0) as usize;
    crate::report::f(x, decimals)
}

/// The distinct values of `key` over the gust points, in order of appearance.
fn distinct<T: PartialEq + Copy>(points: &[GustPoint], key: impl Fn(&GustPoint) -> T) -> Vec<T> {
    let mut out = Vec::new();
    for p in points {
        let k = key(p);
        if !out.contains(&k) {
            out.push(k);
        }
    }
    out
}

/// The Markdown section (headed `## 14. …`).
pub fn section(s: &Study) -> String {
    let mut o = String::new();
    let dt = s.margin.dt;
    let ms = |d: f64| d * dt * 1e3;
    let _ = writeln!(
        o,
        "## 14. Disturbances, sensing delay and power\n\n\
         Computed by `xtask/src/disturb.rs` from the paper's insect and regulator (the trim and gain designed in \
         still air: the insect knows nothing of the wind, docs/model.md §9.3) unless named otherwise; the model of \
         wind, kicks, delay and power is docs/model.md §9.3, §9.5 and §9.7. The controller period is Δt = {} ms \
         (one wing beat). Literature values are quoted with their source; every other number is computed.\n",
        sig(dt * 1e3, 4)
    );
    // Gusts.
    let amps = distinct(&s.gusts, |g| g.amplitude_m_s);
    let delays = distinct(&s.gusts, |g| g.delay);
    let point = |a: f64, d: u32| {
        s.gusts
            .iter()
            .find(|g| g.amplitude_m_s == a && g.delay == d)
    };
    let base = s.sweep.base();
    // The swept gusts carry the shape (the first flight's).
    let shape = s
        .sweep
        .config(0)
        .ok()
        .and_then(|c| c.wind.and_then(|w| w.gusts.first().cloned()));
    let _ = writeln!(o, "### Gusts against sensing delay\n");
    if let Some(g) = &shape {
        let _ = writeln!(
            o,
            "The sweep `{GUST_SWEEP}` (its `sweep.csv`, with the disturbance columns, is `runs/{FOLDER}/gust-delay/`): \
             the insect holds the origin (scenario kind `hold`, {} s) and a single 1 − cos gust from the side, \
             direction ({}, {}), starting at {} s and lasting {} s (about {} wing beats), of peak A from {} to {} m/s, \
             with the controller given the state of d periods earlier (`[control] delay_steps`). Peak excursion: the \
             largest distance from the target after the gust; recovery: from the gust's start to the time from which \
             the insect stays within 1 cm (— if it does not by the end of the flight; inside: it never left the \
             1 cm band, and `sweep.csv`'s `recovery_time_s` is then the time of the first record after the \
             gust's start).\n",
            sig(base.duration(), 3),
            g.direction[0],
            g.direction[1],
            g.start_s,
            g.duration_s,
            (g.duration_s / dt).round(),
            sig(amps.iter().copied().fold(f64::INFINITY, f64::min), 2),
            sig(amps.iter().copied().fold(0.0, f64::max), 2),
        );
    }
    let mut head = String::from("| A (m/s) |");
    let mut rule = String::from("|---|");
    for d in &delays {
        let _ = write!(head, " d = {d} ({} ms) |", sig(ms(*d as f64), 3));
        rule.push_str("---|");
    }
    let _ = writeln!(
        o,
        "Peak excursion (mm) / recovery time (s):\n\n{head}\n{rule}"
    );
    for a in &amps {
        let mut line = format!("| {} |", sig(*a, 2));
        for d in &delays {
            let cell = match point(*a, *d) {
                Some(g) if g.row.error.is_none() => format!(
                    " {} / {} |",
                    g.row
                        .metrics
                        .peak_excursion_m
                        .map_or("—".into(), |p| sig(1e3 * p, 3)),
                    match (
                        g.row.metrics.peak_excursion_m,
                        g.row.metrics.recovery_time_s
                    ) {
                        // The recovery time of a flight that never left the band is only
                        // the time of the first record after the gust's start.
                        (Some(p), Some(_)) if p < 0.01 => "inside".into(),
                        (_, r) => r.map_or("—".into(), |r| sig(r, 3)),
                    },
                ),
                Some(g) => format!(
                    " failed: {} |",
                    crate::report::td(g.row.error.as_deref().unwrap_or(""))
                ),
                None => " |".into(),
            };
            line.push_str(&cell);
        }
        let _ = writeln!(o, "{line}");
    }
    let ratio = |d: u32| -> Option<f64> {
        let lo = point(amps[0], d)?.row.metrics.peak_excursion_m?;
        let hi = point(*amps.last()?, d)?.row.metrics.peak_excursion_m?;
        Some(hi / lo)
    };
    if let (Some(first), Some(last), Some(r0)) = (amps.first(), amps.last(), ratio(delays[0])) {
        let k = last / first;
        let linear = (r0 / k - 1.0).abs() < 0.1;
        let far = delays.last().and_then(|d| {
            let a = point(*last, *d)?.row.metrics.peak_excursion_m?;
            let b = point(*last, delays[0])?.row.metrics.peak_excursion_m?;
            Some((*d, a / b))
        });
        let _ = writeln!(
            o,
            "\nFrom A = {} to {} m/s ({}×) the excursion grows {}× at d = {}{}.{}\n",
            sig(*first, 2),
            sig(*last, 2),
            sig(k, 2),
            sig(r0, 3),
            delays[0],
            if linear {
                ": nearly in proportion, the loop is close to linear at these amplitudes"
            } else {
                ""
            },
            far.map_or(String::new(), |(d, x)| format!(
                " At d = {d} ({} ms) the strongest gust pushes the insect {}× as far as without delay.",
                sig(ms(d as f64), 3),
                sig(x, 3)
            )),
        );
    }
    let _ = writeln!(
        o,
        "![Peak excursion against gust amplitude](figures/gust_excursion.png)\n"
    );
    // Delay margin.
    let m = &s.margin;
    let radius_at = |d: usize| {
        m.radius
            .iter()
            .find(|(k, _)| *k == d)
            .map_or(f64::NAN, |(_, r)| *r)
    };
    let _ = writeln!(
        o,
        "### The delay margin\n\n\
         Predicted: the zero-order-hold discretisation of the hover model over Δt, closed with u_k = −K x_(k−d) on the \
         state (x_k, u_(k−1), …, u_(k−d)) (docs/model.md §9.7): every z-plane eigenvalue lies inside the unit circle up \
         to **d = {} periods = {} ms** (spectral radius {} at d = {}, {} at d = {}).\n",
        m.predicted,
        sig(ms(m.predicted as f64), 3),
        f6(radius_at(m.predicted)),
        m.predicted,
        f6(radius_at(m.predicted + 1)),
        m.predicted + 1
    );
    let _ = writeln!(
        o,
        "Flown: the nonlinear hold ({} s, kicked by ({}, {}) m/s at the start) with delay d, stable when the largest \
         excursion over the last quarter of the flight is below that over the third quarter (the test \
         `delay_margin_predicted_and_simulated_agree` bisects d this way and asks for agreement within one period):\n",
        sig(MARGIN_FLIGHT_S, 2),
        MARGIN_KICK_M_S,
        MARGIN_KICK_M_S
    );
    let _ = writeln!(
        o,
        "| d (periods) | d (ms) | peak, 3rd quarter (m) | peak, last quarter (m) | stable |\n|---|---|---|---|---|"
    );
    for (d, stable, third, last) in &m.flown {
        let _ = writeln!(
            o,
            "| {d} | {} | {} | {} | {} |",
            sig(ms(*d as f64), 3),
            crate::report::e(*third, 2),
            crate::report::e(*last, 2),
            if *stable { "yes" } else { "no" }
        );
    }
    let agree = m.flown.first().is_some_and(|f| f.1) && m.flown.get(1).is_some_and(|f| !f.1);
    let _ = writeln!(
        o,
        "\nPrediction and flight {}.\n",
        if agree {
            "agree: the flown margin is the predicted one"
        } else {
            "disagree at these two delays (see the test for the bisected margin)"
        }
    );
    let periods = |t: f64| t / dt;
    let _ = writeln!(
        o,
        "Against the fly's measured latencies: roll corrections begin within {} ms of the perturbation (Beatus, \
         Guckenheimer and Cohen 2015, J. R. Soc. Interface 12, 20150075, Abstract) and pitch corrections {} ± {} ms \
         after its onset (Whitehead, Beatus, Canale and Cohen 2015, J. Exp. Biol. 218, 3508–3519, Summary) — {} and \
         {} controller periods here, {}× and {}× below the margin. The paper's regulator is slow (its slowest \
         closed-loop eigenvalue has real part {} s⁻¹), so a fly's latency costs it little; the flies' own \
         loops are fast: they correct roll within {} ± {} ms and pitch within {} ± {} ms (same sources), a few wing \
         beats, where the paper's regulator takes seconds.\n",
        sig(BEATUS_2015_ROLL_LATENCY_S * 1e3, 1),
        sig(WHITEHEAD_2015_PITCH_LATENCY_S.0 * 1e3, 2),
        sig(WHITEHEAD_2015_PITCH_LATENCY_S.1 * 1e3, 1),
        sig(periods(BEATUS_2015_ROLL_LATENCY_S), 2),
        sig(periods(WHITEHEAD_2015_PITCH_LATENCY_S.0), 2),
        sig(m.predicted as f64 / periods(BEATUS_2015_ROLL_LATENCY_S), 2),
        sig(
            m.predicted as f64 / periods(WHITEHEAD_2015_PITCH_LATENCY_S.0),
            2
        ),
        sig(m.slowest, 3),
        sig(BEATUS_2015_ROLL_CORRECTION_S.0 * 1e3, 2),
        sig(BEATUS_2015_ROLL_CORRECTION_S.1 * 1e3, 1),
        sig(WHITEHEAD_2015_PITCH_CORRECTION_S.0 * 1e3, 2),
        sig(WHITEHEAD_2015_PITCH_CORRECTION_S.1 * 1e3, 1),
    );
    let _ = writeln!(
        o,
        "![Spectral radius of the delayed loop](figures/delay_margin.png)\n"
    );
    // Steady wind.
    let w = &s.wind;
    let _ = writeln!(
        o,
        "### Steady wind\n\n\
         The `steady-wind` preset: the hold in a steady wind of ({}, {}) m/s (a headwind for an insect facing +x), \
         {} s. The paper's regulator settles downwind of its target: predicted from the linear model (the wind's \
         acceleration −A_v W plus the body drag's exact value F_body(W)/m, X = −(A − BK)⁻¹e; docs/model.md §9.7) at \
         Δx = {} m, Δy = {} m; flown, it ends at Δx = {} m, Δy = {} m ({} % apart in distance; final speed {} m/s). \
         With integral action (`[control] integral = true`, docs/model.md §9.4) the offset vanishes: the final error \
         is {} m (the issue asks for < 1 cm; largest on the way {} m; final speed {} m/s).{}\n",
        w.wind.x,
        w.wind.y,
        sig(w.duration_s, 3),
        sig(w.predicted.x, 3),
        crate::report::e(w.predicted.y, 1),
        sig(w.lqr.0.x, 3),
        sig(w.lqr.0.y, 2),
        sig(
            100.0 * (w.lqr.0.norm() - w.predicted.norm()).abs() / w.predicted.norm(),
            2
        ),
        crate::report::e(w.lqr.1, 1),
        crate::report::e(w.lqi.0.norm(), 1),
        sig(w.lqi_peak_m, 3),
        crate::report::e(w.lqi.1, 1),
        w.power_w.map_or(String::new(), |p| format!(
            " Holding station in the wind costs {} W per wing on average (the LQR flight).",
            crate::report::e(p, 3)
        )),
    );
    // Power.
    let _ = writeln!(
        o,
        "### Aerodynamic power\n\n\
         Per wing: the force each strip exerts on the air times its ¾-chord velocity relative to the body, summed over \
         the strips and averaged over the beat, the added-mass force included, no wing inertia (the model has no wing \
         mass; docs/model.md §9.7). Body-mass-specific: both wings over the body mass. The flights' values are \
         computed here from the records of the report's runs (section 11), at each step's state and applied input.\n"
    );
    let _ = writeln!(
        o,
        "| insect | φ̄ (°) | flight | power per wing (W) | body-mass-specific (W/kg) |\n|---|---|---|---|---|"
    );
    for p in &s.power {
        let _ = writeln!(
            o,
            "| `{}` | {} | hover trim | {} | {} |",
            p.preset,
            sig(p.phi_bar_deg, 3),
            crate::report::e(p.hover_w, 3),
            sig(p.w_kg(p.hover_w), 3)
        );
        for fl in &p.flights {
            let _ = writeln!(
                o,
                "| `{}` | | `{}`: mean (largest) | {} ({}) | {} ({}) |",
                p.preset,
                fl.preset,
                crate::report::e(fl.mean_w, 3),
                crate::report::e(fl.peak_w, 3),
                sig(p.w_kg(fl.mean_w), 3),
                sig(p.w_kg(fl.peak_w), 3)
            );
        }
    }
    let muscle_fraction = SUN_TANG_2002_BODY_W_KG / SUN_TANG_2002_MUSCLE_W_KG;
    if let Some(mel) = s.power.iter().find(|p| p.preset == "melanogaster") {
        let body = mel.w_kg(mel.hover_w);
        let _ = writeln!(
            o,
            "\nPublished: for hovering *D. virilis*, Sun and Tang (2002, J. Exp. Biol. 205, 2413–2427, Summary) compute \
             {} W/kg of body mass and {} W/kg of flight muscle from Navier–Stokes solutions; for tethered \
             *D. melanogaster*, Lehmann and Dickinson (1997, J. Exp. Biol. 200, 1133–1143, Summary) measure that the \
             flight muscles sustain nearly {} W/kg of muscle mass at peak capacity, enough for about {} % of the \
             weight. The `melanogaster` preset's hover needs {} W/kg of body mass, {} % of Sun and Tang's. No preset \
             configures a flight-muscle mass (`[insect] muscle_mass_kg`), so `summary.json` gives no muscle-mass-specific \
             power for them; Sun and Tang's two values imply a muscle mass of {} % of the body mass for their fly, and at \
             that fraction the `melanogaster` hover would ask {} W/kg of muscle, against the ≈ {} W/kg Lehmann and \
             Dickinson found at peak force (a derived comparison, not a measured muscle mass).\n",
            SUN_TANG_2002_BODY_W_KG,
            SUN_TANG_2002_MUSCLE_W_KG,
            LEHMANN_DICKINSON_1997_PEAK_MUSCLE_W_KG,
            sig(100.0 * LEHMANN_DICKINSON_1997_PEAK_FORCE_RATIO, 3),
            sig(body, 3),
            sig(100.0 * body / SUN_TANG_2002_BODY_W_KG, 2),
            sig(100.0 * muscle_fraction, 2),
            sig(body / muscle_fraction, 3),
            LEHMANN_DICKINSON_1997_PEAK_MUSCLE_W_KG,
        );
    }
    let _ = writeln!(
        o,
        "What differs: the model is two-dimensional and quasi-steady, with a translating stroke and no wake, so it has \
         no induced power (Lehmann and Dickinson estimate the profile power at about twice the induced power, same \
         Summary) and none of the unsteady reversal forces; Sun and Tang's insect is another species with its own \
         wing and kinematics; and the paper preset flies a stroke amplitude (φ̄ above 90°, section 4) far beyond a \
         fly's, at the paper's wing size and frequency.\n"
    );
    let _ = writeln!(
        o,
        "![Aerodynamic power during the paper's flights](figures/power_flights.png)\n"
    );
    let _ = writeln!(
        o,
        "Data: `runs/{FOLDER}/` (`gust-delay/sweep.csv` and `sweep.toml`, `delay_margin.csv`, `power.csv`).\n"
    );
    o
}

/// A spectral radius to 6 decimals.
fn f6(x: f64) -> String {
    crate::report::f(x, 6)
}

// ---------------------------------------------------------------------------------------
// Figures.

/// The section's figures by file stem: peak excursion against gust amplitude per delay
/// (`gust_excursion`), the delayed loop's spectral radius against the delay with the
/// fly's latencies (`delay_margin`), and the power per wing over the paper's flights
/// (`power_flights`).
pub fn figures(s: &Study) -> Vec<(String, Figure)> {
    let dt = s.margin.dt;
    let mut gust = Panel::new("gust peak A (m/s)", "peak excursion (mm)");
    for (i, d) in distinct(&s.gusts, |g| g.delay).into_iter().enumerate() {
        let pts = s
            .gusts
            .iter()
            .filter(|g| g.delay == d)
            .filter_map(|g| {
                g.row
                    .metrics
                    .peak_excursion_m
                    .map(|p| (g.amplitude_m_s, 1e3 * p))
            })
            .collect();
        gust = gust.series(
            Series::new(
                format!("d = {d} ({} ms)", sig(d as f64 * dt * 1e3, 3)),
                pts,
                Style::LineMarkers,
            )
            .marker(2.0)
            .color(PALETTE[i % PALETTE.len()]),
        );
    }
    let m = &s.margin;
    let radius = Panel::new(
        "sensing delay d·Δt (ms)",
        "spectral radius of the sampled loop",
    )
    .series(
        Series::new(
            "z-plane prediction",
            m.radius
                .iter()
                .map(|(d, r)| (*d as f64 * dt * 1e3, *r))
                .collect(),
            Style::LineMarkers,
        )
        .marker(1.5),
    )
    .series(Series::markers(
        "flown: stable",
        m.flown
            .iter()
            .filter(|f| f.1)
            .map(|f| (f.0 as f64 * dt * 1e3, 1.0))
            .collect(),
    ))
    .series(Series::new(
        "flown: unstable",
        m.flown
            .iter()
            .filter(|f| !f.1)
            .map(|f| (f.0 as f64 * dt * 1e3, 1.0))
            .collect(),
        Style::OpenMarkers,
    ))
    .line(RefLine::h(1.0, "|z| = 1"))
    .line(RefLine::v(BEATUS_2015_ROLL_LATENCY_S * 1e3, "fly, roll"))
    .line(RefLine::v(
        WHITEHEAD_2015_PITCH_LATENCY_S.0 * 1e3,
        "fly, pitch",
    ));
    let mut power = Panel::new("t (s)", "power per wing (µW)");
    if let Some(p) = s.power.first() {
        for (i, fl) in p.flights.iter().enumerate() {
            power = power.series(
                Series::line(
                    fl.preset,
                    fl.series.iter().map(|(t, w)| (*t, 1e6 * w)).collect(),
                )
                .color(PALETTE[i % PALETTE.len()]),
            );
        }
        power = power.line(RefLine::h(1e6 * p.hover_w, "hover trim"));
    }
    vec![
        (
            "gust_excursion".into(),
            Figure::new(6.5)
                .title("Peak excursion after a side gust, by sensing delay")
                .panel(gust),
        ),
        (
            "delay_margin".into(),
            Figure::new(6.5)
                .title("Delayed hover loop: z-plane spectral radius against delay")
                .panel(radius),
        ),
        (
            "power_flights".into(),
            Figure::new(6.5)
                .title("Aerodynamic power per wing, the paper's flights")
                .panel(power),
        ),
    ]
}
