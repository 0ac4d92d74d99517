//! Tests of wind, perturbations, the fly's limits and the disturbance metrics (issue 13,
//! docs/model.md §9.3, §9.5).

use super::*;
use crate::config::{GustConfig, PerturbationConfig, WindConfig};
use crate::margin;
use crate::output::{Columns, TRAJECTORY_HEADER, trajectory_csv_with};
use crate::{parse, presets};

/// The hover-and-hold scenario at the origin for `duration` s.
fn hold(duration: f64) -> Config {
    let mut c = presets::load("paper-point-to-point").unwrap();
    c.scenario.kind = ScenarioKind::Hold;
    c.scenario.name = "hold".into();
    c.sim.duration_s = Some(duration);
    c
}

fn states(f: &Flight) -> Vec<State> {
    f.records.iter().map(|r| r.state).collect()
}

/// No wind, no delay, no noise, no limits: the paper's flight bit for bit; a `[wind]`
/// table with no steady wind and a gust of zero amplitude changes no state either (only
/// the columns written).
#[test]
fn zero_disturbances_change_nothing() {
    let c = presets::load("paper-point-to-point").unwrap();
    let mut base = Simulation::new(&c).unwrap();
    let a = base.run();
    let mut z = c.clone();
    z.wind = Some(WindConfig {
        steady_m_s: [0.0, 0.0],
        gusts: vec![GustConfig {
            amplitude_m_s: 0.0,
            start_s: 1.0,
            duration_s: 0.5,
            direction: [1.0, 1.0],
        }],
        turbulence: None,
    });
    z.control.delay_steps = 0;
    let b = Simulation::new(&z).unwrap().run();
    assert_eq!(states(&a.flight), states(&b.flight));
    assert_eq!(a.flight.final_state, b.flight.final_state);
    assert_eq!(Columns::of(&c), Columns::default());
    assert_eq!(Columns::of(&c).header(), TRAJECTORY_HEADER);
    let text = trajectory_csv_with(&b.flight.records[..2], Columns::of(&z));
    assert!(
        text.starts_with(&format!("{TRAJECTORY_HEADER},wind_x_m_s,wind_y_m_s\n")),
        "{text}"
    );
}

/// A perturbation is exactly a jump of the velocity at its time: the same flight up to
/// the kick's step, whose start state is the undisturbed one with Δv added.
#[test]
fn a_perturbation_is_a_velocity_jump() {
    let c = hold(0.5);
    let quiet = Simulation::new(&c).unwrap().run();
    let mut k = c.clone();
    let step = 40;
    let dv = [0.05, -0.02];
    k.perturbations = vec![PerturbationConfig {
        time_s: step as f64 * c.sim.dt_s,
        delta_velocity_m_s: dv,
    }];
    let kicked = Simulation::new(&k).unwrap().run();
    let (q, p) = (&quiet.flight.records, &kicked.flight.records);
    assert_eq!(q[..step], p[..step]);
    let (a, b) = (q[step].state, p[step].state);
    assert_eq!((a[0], a[1]), (b[0], b[1]));
    assert_eq!((a[2] + dv[0], a[3] + dv[1]), (b[2], b[3]));
    assert_ne!(q[step + 1].state, p[step + 1].state);
    let d = &kicked.metrics.disturbances;
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].kind, "perturbation");
    assert!(d[0].peak_excursion_m > 0.0);
}

/// The controller at step k sees the state of step k − d, and the start state before.
#[test]
fn the_delayed_controller_sees_an_old_state() {
    let mut c = hold(0.3);
    c.perturbations = vec![PerturbationConfig {
        time_s: 0.0,
        delta_velocity_m_s: [0.1, 0.1],
    }];
    c.control.delay_steps = 3;
    let run = Simulation::new(&c).unwrap().run();
    let r = &run.flight.records;
    let start = State::new(0.0, 0.0, 0.0, 0.0);
    for (k, rec) in r.iter().enumerate() {
        let expected = if k < 3 { start } else { r[k - 3].state };
        assert_eq!(rec.sensed, expected, "step {k}");
    }
    // Without a correction for three periods the inputs stay at the trim's.
    assert_eq!(r[0].input, r[2].input);
    assert_ne!(r[3].input, r[2].input);
}

/// Rate limits are never exceeded (from the trim before the start), and they act.
#[test]
fn rate_limits_are_never_exceeded() {
    let mut c = hold(1.0);
    c.perturbations = vec![PerturbationConfig {
        time_s: 0.1,
        delta_velocity_m_s: [0.5, -0.5],
    }];
    c.control.theta_rate_max_deg_s = Some(200.0);
    c.control.phi_rate_max_deg_s = Some(300.0);
    let mut sim = Simulation::new(&c).unwrap();
    let run = sim.run();
    let dt = c.sim.dt_s;
    let (mt, mp) = (200f64.to_radians() * dt, 300f64.to_radians() * dt);
    let mut prev = Input {
        theta: sim.design().trim.theta,
        phi: sim.design().trim.phi,
    };
    for r in &run.flight.records {
        assert!((r.input.theta - prev.theta).abs() <= mt * (1.0 + 1e-12));
        assert!((r.input.phi - prev.phi).abs() <= mp * (1.0 + 1e-12));
        prev = r.input;
    }
    assert!(run.metrics.rate_limited_steps > 0);
    assert!(run.flight.records.iter().any(|r| r.rate_limited));
}

/// What the clamp and the rate limits must have flagged at each step, worked out from
/// their definitions (docs/model.md §5.3, §9.5): the regulator's command θ̄ − K₀X,
/// φ̄ − K₁X for X = (y − y_r, ẏ, x − x_r, ẋ) of the sensed state is saturated when it
/// lies outside `[control]`'s limits, and the clamped command is rate limited when it
/// moves further than rate × Δt from the input applied one step before (the trim
/// before the start).
fn expected_flags(sim: &Simulation, records: &[Record]) -> Vec<(bool, bool)> {
    let (c, d) = (sim.config(), sim.design());
    let k = &d.care.k;
    let (dt, kc) = (c.sim.dt_s, &c.control);
    let theta = (kc.theta_min_deg.to_radians(), kc.theta_max_deg.to_radians());
    let phi = (kc.phi_min_deg.to_radians(), kc.phi_max_deg.to_radians());
    let rate = |r: Option<f64>| r.map_or(f64::INFINITY, |r| r.to_radians() * dt);
    let (theta_step, phi_step) = (rate(kc.theta_rate_max_deg_s), rate(kc.phi_rate_max_deg_s));
    let mut before = (d.trim.theta, d.trim.phi);
    records
        .iter()
        .map(|r| {
            let (s, t) = (r.sensed, r.target);
            let x = [s[1] - t.y, s[3], s[0] - t.x, s[2]];
            let u = |i: usize| -(0..4).map(|j| k[(i, j)] * x[j]).sum::<f64>();
            let (th, ph) = (d.trim.theta + u(0), d.trim.phi + u(1));
            let outside = |v: f64, (lo, hi): (f64, f64)| v < lo || v > hi;
            let saturated = outside(th, theta) || outside(ph, phi);
            let (th, ph) = (th.clamp(theta.0, theta.1), ph.clamp(phi.0, phi.1));
            let rate_limited =
                (th - before.0).abs() > theta_step || (ph - before.1).abs() > phi_step;
            before = (r.input.theta, r.input.phi);
            (saturated, rate_limited)
        })
        .collect()
}

/// `saturated` (a clamp of θ or φ acted) and `rate_limited` (a rate limit acted) are two
/// flags, each in the records, in `trajectory.csv`'s columns and counted in `summary.json`:
/// with tight angle limits and rate limits that never bind only the first is set, with
/// loose angle limits and tight rates only the second, each where its definition says.
#[test]
fn saturated_and_rate_limited_are_flagged_apart() {
    use crate::output::{Provenance, summary_json};
    let kicked = |theta_max_deg: f64, phi_deg: (f64, f64), rate_deg_s: f64| {
        let mut c = hold(1.0);
        c.perturbations = vec![PerturbationConfig {
            time_s: 0.1,
            delta_velocity_m_s: [0.5, -0.5],
        }];
        c.control.theta_min_deg = -theta_max_deg;
        c.control.theta_max_deg = theta_max_deg;
        (c.control.phi_min_deg, c.control.phi_max_deg) = phi_deg;
        c.control.theta_rate_max_deg_s = Some(rate_deg_s);
        c.control.phi_rate_max_deg_s = Some(rate_deg_s);
        c
    };
    // Saturated, never rate limited: θ within ±10°, φ within [85°, 110°] (φ̄ ≈ 96.8°),
    // and 1e8 °/s allows 5e5° per step.
    let clamped = kicked(10.0, (85.0, 110.0), 1e8);
    // Rate limited, never saturated: the default limits (±90°, [0°, 180°]) and 200 °/s,
    // 1° per step.
    let limited = kicked(90.0, (0.0, 180.0), 200.0);
    for (c, case) in [(clamped, "clamped"), (limited, "rate limited")] {
        let mut sim = Simulation::new(&c).unwrap();
        let run = sim.run();
        let records = &run.flight.records;
        let expected = expected_flags(&sim, records);
        let count = |f: fn(&(bool, bool)) -> bool| expected.iter().filter(|e| f(e)).count();
        let (n_sat, n_rate) = (count(|e| e.0), count(|e| e.1));
        eprintln!(
            "{case}: {n_sat} saturated, {n_rate} rate-limited of {} steps",
            records.len()
        );
        if case == "clamped" {
            assert!(
                n_sat > 0 && n_rate == 0,
                "{case}: {n_sat} saturated, {n_rate} rate limited"
            );
        } else {
            assert!(
                n_sat == 0 && n_rate > 0,
                "{case}: {n_sat} saturated, {n_rate} rate limited"
            );
        }
        for (i, (r, e)) in records.iter().zip(&expected).enumerate() {
            assert_eq!((r.saturated, r.rate_limited), *e, "{case}: record {i}");
        }
        // trajectory.csv: both columns, by name.
        let text = trajectory_csv_with(records, Columns::of(&c));
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let (sat, rate) = (column("saturated"), column("rate_limited"));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), records.len());
        for (i, (row, e)) in rows.iter().zip(&expected).enumerate() {
            let flag = |b: bool| if b { "1" } else { "0" };
            assert_eq!(
                (row[sat], row[rate]),
                (flag(e.0), flag(e.1)),
                "{case}: trajectory.csv row {i} (saturated, rate_limited)"
            );
        }
        // summary.json: the counts.
        let provenance = Provenance {
            version: "test".into(),
            git_revision: "test".into(),
        };
        let summary = summary_json(&sim, &run, &provenance);
        assert_eq!(summary["saturated_steps"], n_sat, "{case}: saturated_steps");
        assert_eq!(
            summary["rate_limited_steps"], n_rate,
            "{case}: rate_limited_steps"
        );
    }
}

/// Measurement noise is seeded: the same seed, the same flight; it perturbs the sensed
/// state by about its standard deviation.
#[test]
fn noise_is_seeded() {
    let mut c = hold(0.2);
    c.control.noise_std = [1e-3, 0.0, 0.0, 0.0];
    c.control.noise_seed = 5;
    let a = Simulation::new(&c).unwrap().run();
    let b = Simulation::new(&c).unwrap().run();
    assert_eq!(a.flight.records, b.flight.records);
    let r = &a.flight.records;
    let n = r.len() as f64;
    let var = r
        .iter()
        .map(|r| (r.sensed[0] - r.state[0]).powi(2))
        .sum::<f64>()
        / n;
    // 40 samples: the variance estimate is within a factor 2 with overwhelming probability.
    assert!((0.5e-6..2e-6).contains(&var), "{var}");
    assert!(r.iter().all(|r| r.sensed[1] == r.state[1]));
}

/// The wind is the configured one at each step, and the insect drifts with a gust.
#[test]
fn a_gust_pushes_the_insect_and_it_recovers() {
    let mut c = hold(4.0);
    c.wind = Some(WindConfig {
        steady_m_s: [0.0, 0.0],
        gusts: vec![GustConfig {
            amplitude_m_s: 0.3,
            start_s: 0.5,
            duration_s: 0.2,
            direction: [1.0, 0.0],
        }],
        turbulence: None,
    });
    let mut sim = Simulation::new(&c).unwrap();
    let run = sim.run();
    let wind = sim.wind().unwrap().clone();
    for r in &run.flight.records {
        assert_eq!(r.wind, wind.at(r.t));
    }
    let d = &run.metrics.disturbances[0];
    eprintln!("gust 0.3 m/s: {d:?}");
    assert_eq!(d.kind, "gust");
    assert!(d.peak_excursion_m > 1e-3, "{d:?}");
    // Pushed downwind (+x).
    let max_x = run
        .flight
        .records
        .iter()
        .map(|r| r.state[0])
        .fold(0.0, f64::max);
    assert!(max_x > 1e-3);
    assert!(d.recovery_time_s.is_some(), "{d:?}");
}

/// The delay margin from the delay-augmented discrete linear model (z-plane eigenvalues)
/// and from nonlinear hover simulations agree within one controller period.
#[test]
fn delay_margin_predicted_and_simulated_agree() {
    let c = hold(1.0);
    let sim = Simulation::new(&c).unwrap();
    let dt = c.sim.dt_s;
    let predicted = margin::predicted_delay_margin(sim.design(), dt, 2000).expect("a margin");
    eprintln!(
        "predicted delay margin: {predicted} periods = {:.3} s",
        predicted as f64 * dt
    );
    assert!(margin::delayed_loop_radius(sim.design(), dt, 0) < 1.0);
    let simulated = simulated_delay_margin(&c, predicted);
    eprintln!("simulated delay margin: {simulated} periods");
    assert!(
        simulated.abs_diff(predicted) <= 1,
        "predicted {predicted}, simulated {simulated}"
    );
}

/// Whether the hover loop with delay `d` is stable, flown (`margin::flown_stability`: a
/// small kick, then the last quarter's peak excursion against the third's).
pub(crate) fn flies_stably(c: &Config, d: usize, duration: f64) -> bool {
    let mut c = c.clone();
    c.sim.duration_s = Some(duration);
    margin::flown_stability(&c, d as u32, margin::MARGIN_KICK_M_S)
        .unwrap()
        .stable
}

/// The simulated delay margin, bisected in a bracket around `guess`.
fn simulated_delay_margin(c: &Config, guess: usize) -> usize {
    // Long enough for the slowest mode near the margin to show its growth.
    let duration = (80.0 * guess as f64 * c.sim.dt_s).max(20.0);
    let (mut lo, mut hi) = (guess / 2, guess * 2 + 2);
    assert!(flies_stably(c, lo, duration), "stable at {lo}");
    assert!(!flies_stably(c, hi, duration), "unstable at {hi}");
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if flies_stably(c, mid, duration) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Steady wind with the paper's regulator: a steady offset, predicted from the linear
/// model and measured. (Integral action, which removes it, comes with issue 11.)
#[test]
fn steady_wind_leaves_the_predicted_offset() {
    let mut c = hold(20.0);
    let w = Vector2::new(-0.3, 0.0);
    c.wind = Some(WindConfig {
        steady_m_s: [w.x, w.y],
        gusts: vec![],
        turbulence: None,
    });
    let mut sim = Simulation::new(&c).unwrap();
    let run = sim.run();
    let fs = run.flight.final_state;
    let predicted = margin::steady_wind_offset(sim.design(), &build::body(&c), w);
    eprintln!(
        "0.3 m/s headwind: final offset ({:.4}, {:.4}) m, predicted ({:.4}, {:.4}) m",
        fs[0], fs[1], predicted.x, predicted.y
    );
    assert!(fs[0] < -0.01, "blown back by more than 1 cm: {}", fs[0]);
    assert!(fs[2].abs() < 1e-4 && fs[3].abs() < 1e-4, "settled: {fs}");
    let measured = Vector2::new(fs[0], fs[1]);
    assert!(
        (measured - predicted).norm() < 0.1 * predicted.norm(),
        "measured {measured}, predicted {predicted}"
    );
}

/// Steady wind with integral action (LQI, docs/model.md §9.4, `[control] integral`):
/// the offset the paper's regulator leaves vanishes — the final error in a 0.3 m/s
/// headwind is below 1 cm (issue 13), where without it the insect is blown back by
/// about 28 cm.
#[test]
fn integral_action_removes_the_steady_wind_offset() {
    let mut c = hold(20.0);
    c.wind = Some(WindConfig {
        steady_m_s: [-0.3, 0.0],
        gusts: vec![],
        turbulence: None,
    });
    c.control.integral = true;
    let run = Simulation::new(&c).unwrap().run();
    assert!(run.flight.error.is_none(), "{:?}", run.flight.error);
    let fs = run.flight.final_state;
    let error = fs[0].hypot(fs[1]);
    eprintln!(
        "0.3 m/s headwind with integral action: final offset ({:.3e}, {:.3e}) m, |e| = {error:.3e} m",
        fs[0], fs[1]
    );
    assert!(error < 0.01, "final error {error} m");
    assert!(fs[2].abs() < 1e-3 && fs[3].abs() < 1e-3, "settled: {fs}");
    // The headwind did push it: the error was larger than 1 cm on the way.
    let peak = run
        .flight
        .records
        .iter()
        .map(|r| r.state[0].hypot(r.state[1]))
        .fold(0.0, f64::max);
    assert!(peak > 0.01, "peak {peak}");
}

/// Bad input names its key; events outside the flight warn.
#[test]
fn bad_disturbance_input_names_the_key() {
    let base = "[scenario]\nkind = \"hold\"\n[sim]\nduration_s = 1.0\n";
    let cases = [
        (
            "[[wind.gusts]]\namplitude_m_s = 1.0\nstart_s = 0.1\nduration_s = 0.0\ndirection = [1.0, 0.0]\n",
            "wind.gusts[0].duration_s",
        ),
        (
            "[[wind.gusts]]\namplitude_m_s = 1.0\nstart_s = 0.1\nduration_s = 0.1\ndirection = [0.0, 0.0]\n",
            "wind.gusts[0].direction",
        ),
        ("[control]\ndelay_steps = -1\n", "control.delay_steps"),
        (
            "[control]\nnoise_std = [0.0, -1e-3, 0.0, 0.0]\n",
            "control.noise_std[1]",
        ),
        (
            "[control]\ntheta_rate_max_deg_s = 0.0\n",
            "control.theta_rate_max_deg_s",
        ),
        (
            "[control]\nphi_rate_max_deg_s = -5.0\n",
            "control.phi_rate_max_deg_s",
        ),
        (
            "[wind.turbulence]\nintensity_m_s = 0.1\nlength_scale_m = 0.0\n",
            "wind.turbulence.length_scale_m",
        ),
        (
            "[[perturbations]]\ntime_s = -1.0\ndelta_velocity_m_s = [0.0, 0.0]\n",
            "perturbations[0].time_s",
        ),
    ];
    for (extra, key) in cases {
        let text = format!("{base}{extra}");
        let e = parse(&text).expect_err(extra);
        assert_eq!(e.key(), Some(key), "{extra}: {e}");
    }
    let late = format!(
        "{base}[[perturbations]]\ntime_s = 2.0\ndelta_velocity_m_s = [0.1, 0.0]\n[[wind.gusts]]\namplitude_m_s = 1.0\nstart_s = 0.9\nduration_s = 0.5\ndirection = [1.0, 0.0]\n"
    );
    let c = parse(&late).unwrap();
    let w = c.warnings();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w.iter().any(|m| m.contains("perturbations[0].time_s")));
    assert!(w.iter().any(|m| m.contains("wind.gusts[0]")));
}

/// The hover power of the presets: positive, and the same in every step of a flight that
/// stays at the trim (the hold at rest). Printed for docs/model.md §9.7.
#[test]
fn hover_power_of_the_presets() {
    for preset in ["paper-point-to-point", "melanogaster"] {
        let mut c = presets::load(preset).unwrap();
        c.scenario.kind = ScenarioKind::Hold;
        c.sim.duration_s = Some(0.05);
        c.output.power = true;
        let mut sim = Simulation::new(&c).unwrap();
        let run = sim.run();
        let p = run.metrics.mean_power_per_wing_w.unwrap();
        let m = sim.plant().mass();
        eprintln!(
            "{preset}: hover power {p:.4e} W per wing, {:.1} W/kg body mass (phi_bar = {:.1} deg)",
            2.0 * p / m,
            sim.design().trim.phi.to_degrees()
        );
        assert!(p > 0.0);
        let first = run.flight.records[0].power.unwrap();
        assert!(
            run.flight
                .records
                .iter()
                .all(|r| (r.power.unwrap() - first).abs() <= 1e-9 * first)
        );
    }
}

/// Every preset loads and flies its first steps; the disturbance presets list their events.
#[test]
fn disturbance_presets_load() {
    for (name, _) in presets::PRESETS {
        let c = presets::load(name).unwrap();
        assert!(c.warnings().is_empty(), "{name}: {:?}", c.warnings());
    }
    let c = presets::load("gust-rejection").unwrap();
    assert_eq!(events(&c).len(), 3);
    assert_eq!(events(&presets::load("perturbation").unwrap()).len(), 1);
}
