//! The within-stroke (time-resolved) mode of docs/model.md §9.2 end to end: the averaged
//! mode unchanged bit for bit, the resolved flights against the averaged ones and against
//! bounds derived from the wing-beat trace, and the refusals of inputs that do not fit.

use std::ops::ControlFlow;

use nalgebra::Vector2;
use vinsect_dynamics::{DynamicsError, Forces, Input, Plant, SemiImplicitEuler};
use vinsect_scenario::config::SimMode;
use vinsect_scenario::control::{Command, Controller, Observation};
use vinsect_scenario::output::trajectory_csv;
use vinsect_scenario::sim::{Observer, Record, Substep};
use vinsect_scenario::within::SubstepRecorder;
use vinsect_scenario::{Config, ConfigError, ScenarioError, Simulation};

use crate::common::preset;

fn resolved(name: &str) -> Config {
    let mut c = preset(name);
    c.sim.mode = SimMode::Resolved;
    c
}

/// The averaged mode (the default) is the wave-1 model bit for bit: the paper's flights
/// write exactly the committed full-precision `trajectory.csv` of the report.
#[test]
fn averaged_flights_equal_the_committed_references() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/report/runs");
    for name in ["paper-point-to-point", "paper-tracking", "melanogaster"] {
        let config = preset(name);
        assert_eq!(config.sim.mode, SimMode::Averaged);
        let run = Simulation::new(&config).unwrap().run();
        let committed = std::fs::read_to_string(root.join(name).join("trajectory.csv")).unwrap();
        assert!(
            trajectory_csv(&run.flight.records) == committed,
            "{name}: the averaged flight changed"
        );
    }
}

/// Largest distance between the resolved path at the beat starts t_k = k·T and the
/// averaged path at the same instants (cubic Hermite interpolation of the averaged
/// records, exact to ~1e-12 m at these step sizes), over t ≤ `until`.
fn path_difference(resolved: &[Record], averaged: &[Record], dt: f64, until: f64) -> (f64, f64) {
    let mut worst = (0.0, 0.0);
    for r in resolved.iter().filter(|r| r.t <= until) {
        let i = ((r.t / dt).floor() as usize).min(averaged.len() - 2);
        let (a, b) = (&averaged[i], &averaged[i + 1]);
        let s = (r.t - a.t) / dt;
        let h = |p0: f64, v0: f64, p1: f64, v1: f64| {
            let (s2, s3) = (s * s, s * s * s);
            (2.0 * s3 - 3.0 * s2 + 1.0) * p0
                + (s3 - 2.0 * s2 + s) * dt * v0
                + (-2.0 * s3 + 3.0 * s2) * p1
                + (s3 - s2) * dt * v1
        };
        let x = h(a.state[0], a.state[2], b.state[0], b.state[2]);
        let y = h(a.state[1], a.state[3], b.state[1], b.state[3]);
        let d = (Vector2::new(r.state[0] - x, r.state[1] - y)).norm();
        if d > worst.0 {
            worst = (d, r.t);
        }
    }
    worst
}

/// The linearised mean motion of a resolved hover at inputs (θ, φ) (the derivation is in
/// [`a_resolved_hover_at_the_trim_stays_near_its_start`]): the within-beat excursion
/// max |x_p − m|, the start of the mean path (m, Ā) for a start from rest at τ = 0, the
/// sampling bias b = −(m, Ā), the mean disturbance d along the within-beat velocity, and
/// the steady offset X_ss + b of the sampled state, X_ss = (A − BK)⁻¹(BK·b − d).
struct MeanMotion {
    max_p: Vector2<f64>,
    start: nalgebra::Vector4<f64>,
    bias: nalgebra::Vector4<f64>,
    disturbance: nalgebra::Vector4<f64>,
    closed_loop: nalgebra::Matrix4<f64>,
    bk: nalgebra::Matrix4<f64>,
    mean_at_rest: Vector2<f64>,
}

impl MeanMotion {
    fn of(sim: &Simulation, theta: f64, phi: f64) -> Self {
        use nalgebra::{Matrix4, Vector4};
        let design = sim.design();
        let a = Matrix4::from_fn(|i, j| design.a[(i, j)]);
        let bk = Matrix4::from_fn(|i, j| {
            (0..2)
                .map(|l| design.b[(i, l)] * design.care.k[(l, j)])
                .sum()
        });
        let (period, n, _) = sim.beats().unwrap();
        let instant = sim.plant().instantaneous().unwrap();
        let beat = vinsect_dynamics::Beat::new(theta, phi);
        let fine = 8 * n;
        let h = period / fine as f64;
        let at = |v: Vector2<f64>, i: usize| {
            instant
                .instant_forces(v, &beat, i as f64 * h)
                .unwrap()
                .acceleration
        };
        let acc: Vec<Vector2<f64>> = (0..=fine).map(|i| at(Vector2::zeros(), i)).collect();
        let mean_acc = acc[..fine].iter().sum::<Vector2<f64>>() / fine as f64;
        let (mut vel, mut pos) = (vec![Vector2::zeros()], vec![Vector2::zeros()]);
        for i in 0..fine {
            let v = vel[i] + 0.5 * h * (acc[i] + acc[i + 1] - 2.0 * mean_acc);
            pos.push(pos[i] + 0.5 * h * (vel[i] + v));
            vel.push(v);
        }
        let drift = vel[..fine].iter().sum::<Vector2<f64>>() / fine as f64;
        let on_orbit = (0..fine)
            .map(|i| at(vel[i] - drift, i))
            .sum::<Vector2<f64>>()
            / fine as f64;
        let periodic: Vec<Vector2<f64>> = (0..=fine)
            .map(|i| pos[i] - drift * (i as f64 * h))
            .collect();
        let mean_p = periodic[..fine].iter().sum::<Vector2<f64>>() / fine as f64;
        let max_p = periodic
            .iter()
            .fold(Vector2::zeros(), |m: Vector2<f64>, p| {
                m.zip_map(&(p - mean_p), |a, b| a.max(b.abs()))
            });
        let start = Vector4::new(mean_p.y, drift.y, mean_p.x, drift.x);
        Self {
            max_p,
            start,
            bias: -start,
            disturbance: Vector4::new(0.0, on_orbit.y, 0.0, on_orbit.x),
            closed_loop: a - bk,
            bk,
            mean_at_rest: mean_acc,
        }
    }

    /// The steady offset of the sampled position (x, y) from the target (m).
    fn steady_offset(&self) -> Vector2<f64> {
        let x = self.closed_loop.try_inverse().unwrap() * (self.bk * self.bias - self.disturbance)
            + self.bias;
        Vector2::new(x[2], x[0])
    }

    /// The largest |x|, |y| of the mean path over `seconds` from the start (RK4, 1 ms).
    fn excursion(&self, seconds: f64) -> Vector2<f64> {
        let f = |x: &nalgebra::Vector4<f64>| {
            self.closed_loop * x - self.bk * self.bias + self.disturbance
        };
        let mut x = self.start;
        let mut worst = Vector2::new(x[2].abs(), x[0].abs());
        let dt = 1e-3;
        for _ in 0..(seconds / dt).round() as usize {
            let k1 = f(&x);
            let k2 = f(&(x + k1 * (dt / 2.0)));
            let k3 = f(&(x + k2 * (dt / 2.0)));
            let k4 = f(&(x + k3 * dt));
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            worst = worst.zip_map(&Vector2::new(x[2].abs(), x[0].abs()), f64::max);
        }
        worst
    }
}

/// docs/model.md §9.2 and §6.1: the paper's point-to-point flight in resolved mode reaches
/// and holds the target within 1 cm; the controller acts once per beat; one record per
/// beat and N_τ substeps per beat.
///
/// Its path against the averaged one. Both modes share the trim and the gain, and the mean
/// of the instantaneous force over a beat is the averaged force at the beat's state; what
/// differs is (i) the controller period, T = 4.95050 ms against Δt = 4.95 ms (1.0e-4
/// relative); (ii) the mean disturbance of the resolved force at the trim and the sampling
/// bias of the wobble (see [`MeanMotion`] and the hover test), which hold the resolved
/// insect at a steady offset from the target; (iii) the within-beat motion itself (µm).
/// [`MeanMotion::steady_offset`] predicts the offset from the trace at the trim and the
/// hover design: 1.67 mm; measured, the path difference grows to 1.74 mm, and is largest
/// at that offset (before the averaged flight settles it reaches 1.74 mm too, at 6.2 s).
/// The bound is 1.5 times the predicted offset, over the whole flight.
#[test]
fn resolved_point_to_point_reaches_and_holds_the_target() {
    let config = resolved("paper-point-to-point");
    let mut sim = Simulation::new(&config).unwrap();
    let (period, substeps, beats) = sim.beats().unwrap();
    assert_eq!((substeps, beats), (64, 2020));
    assert_eq!(period, 1.0 / 202.0);
    let mut recorder = SubstepRecorder::default();
    let run = sim.run_observed(&mut recorder, true);
    assert!(run.flight.error.is_none());
    assert_eq!(run.flight.records.len(), 2020);
    assert_eq!(recorder.substeps.len(), 2020 * 64);
    assert_eq!(run.flight.records[7].t, 7.0 * period);
    assert_eq!(recorder.substeps[64 * 7].state, run.flight.records[7].state);
    let settle = run.metrics.settle_time_s.expect("settles");
    assert!(run.metrics.final_distance_m < 0.01);
    let averaged = Simulation::new(&preset("paper-point-to-point"))
        .unwrap()
        .run();
    let averaged_settle = averaged.metrics.settle_time_s.unwrap();
    // The disturbance at the linearisation point, the trim (the regulator's own input
    // changes, B·U, are in the closed loop).
    let trim = sim.design().trim;
    let offset = MeanMotion::of(&sim, trim.theta, trim.phi)
        .steady_offset()
        .norm();
    let records = &run.flight.records;
    let early: Vec<Record> = records
        .iter()
        .filter(|r| r.t < averaged_settle)
        .copied()
        .collect();
    let late: Vec<Record> = records
        .iter()
        .filter(|r| r.t >= averaged_settle)
        .copied()
        .collect();
    let (d_early, at_early) = path_difference(&early, &averaged.flight.records, 4.95e-3, 9.9);
    let (d_late, at_late) = path_difference(&late, &averaged.flight.records, 4.95e-3, 9.9);
    eprintln!(
        "resolved: settle {settle:.4} s (averaged {averaged_settle:.4} s); path difference: {d_early:.3e} m at most before (t = {at_early:.3} s), {d_late:.3e} m after (t = {at_late:.3} s); predicted steady offset {offset:.3e} m"
    );
    assert!(d_late <= 1.5 * offset, "{d_late:e} m at {at_late} s");
    assert!(d_early <= 1.5 * offset, "{d_early:e} m at {at_early} s");
    let w = run.metrics.within_beat.expect("resolved metrics");
    eprintln!("within the last beat, peak to peak: {w:?}");
    assert!(w.x_m > 0.0 && w.y_m > 0.0 && w.x_m < 1e-4 && w.y_m < 1e-4);
}

/// The wobble of a hover at the trim, bounded from the wing-beat trace and the hover
/// design.
///
/// Start at rest at τ = 0 with the trim inputs, target = start. The instantaneous
/// acceleration of the still body a(τ) (from `Plant::instantaneous` at v = 0) has a mean
/// ā over the beat and a zero-mean part ã(τ), which integrates to Ã(τ) = ∫₀^τ ã (mean Ā)
/// and X̃(τ) = ∫₀^τ Ã. So:
///
/// * within the beat the body moves periodically by x_p(τ) = X̃(τ) − Āτ about its mean
///   path (mean m = ⟨x_p⟩), and, started from rest, its mean path starts with the
///   velocity Ā and the offset m;
/// * the controller samples the state at τ = 0, where the periodic part is x_p(0) = 0 and
///   Ã(0) − Ā = −Ā: it sees the mean state shifted by b = −(m, Ā) per axis;
/// * ā is not zero in y although the averaged force balances the weight exactly at rest:
///   the mean of a(τ) = (mI − 2M_a(τ))⁻¹·(…) is not (mI − 2M̄_a)⁻¹·(…), because the added
///   mass correlates with the lift (≈ −0.01 m/s² at v = 0, 0.1 % of g), and, larger, the
///   force is felt at the within-beat velocity v_p(τ) = Ã(τ) − Ā, whose correlation with
///   the force's sensitivity to velocity (which changes sign with the stroke) has a mean.
///   The mean of a(τ, v_p(τ)) along the periodic velocity is the constant disturbance d;
///
/// The mean path then follows the linearised closed loop of the hover design,
/// Ẋ = (A − BK)X − BK·b + d (X = (y, ẏ, x, ẋ), docs/model.md §5.2), which is integrated
/// here; the bound is its largest excursion over 1 s plus max |x_p|, per axis, times 1.5
/// (the linearisation and the force's dependence on the within-beat velocity).
#[test]
fn a_resolved_hover_at_the_trim_stays_near_its_start() {
    let mut config = resolved("paper-point-to-point");
    config.scenario.target = [0.0, 0.0];
    config.sim.duration_s = Some(1.0);
    let mut sim = Simulation::new(&config).unwrap();
    let trim = sim.design().trim;
    let m = MeanMotion::of(&sim, trim.theta, trim.phi);
    let predicted = m.excursion(1.0) + m.max_p;
    let bound = predicted * 1.5;
    let mut recorder = SubstepRecorder::default();
    let run = sim.run_observed(&mut recorder, false);
    assert!(run.flight.error.is_none());
    let worst = recorder
        .substeps
        .iter()
        .fold(Vector2::zeros(), |w: Vector2<f64>, s| {
            w.zip_map(&Vector2::new(s.state[0], s.state[1]), |a, b| a.max(b.abs()))
        });
    eprintln!(
        "hover: max |x_p| = {:?} m, mean path start {:?}, mean ā at rest {:?}, on the orbit {:?} m/s²; predicted {:?} m, bound {:?} m; observed {:?} m",
        m.max_p.as_slice(),
        m.start.as_slice(),
        m.mean_at_rest.as_slice(),
        [m.disturbance[3], m.disturbance[1]],
        predicted.as_slice(),
        bound.as_slice(),
        worst.as_slice()
    );
    assert!(
        worst.x <= bound.x && worst.y <= bound.y,
        "{worst} > {bound}"
    );
}

/// Counts the observer calls and checks their order: N_τ substeps, then the beat.
#[derive(Default)]
struct Order {
    substeps: usize,
    beats: usize,
    bad: bool,
}

impl Observer for Order {
    fn step(&mut self, r: &Record) -> ControlFlow<()> {
        self.bad |=
            self.substeps != 64 * (self.beats + 1) || r.t != self.beats as f64 * (1.0 / 202.0);
        self.beats += 1;
        ControlFlow::Continue(())
    }
    fn substep(&mut self, s: &Substep) -> ControlFlow<()> {
        self.bad |= s.beat != self.beats;
        self.substeps += 1;
        ControlFlow::Continue(())
    }
}

/// A controller that holds the hover trim and records the periods it is asked for.
struct Hold {
    theta: f64,
    phi: f64,
    periods: Vec<f64>,
}

impl Controller for Hold {
    fn command(&mut self, o: &Observation) -> Command {
        self.periods.push(o.period);
        Command {
            input: Input {
                theta: self.theta,
                phi: self.phi,
            },
            saturated: false,
        }
    }
}

/// Every integrator, controller and target policy flies in resolved mode: the tracking
/// preset (look-ahead policy) with semi-implicit Euler and a swapped controller, observed.
#[test]
fn other_layers_fly_resolved() {
    let mut config = resolved("paper-tracking");
    config.sim.duration_s = Some(0.5);
    let mut sim = Simulation::builder(&config)
        .unwrap()
        .integrator(SemiImplicitEuler)
        .build()
        .unwrap();
    let mut order = Order::default();
    let run = sim.run_observed(&mut order, true);
    assert!(run.flight.error.is_none(), "{:?}", run.flight.error);
    assert!(
        !order.bad,
        "{} substeps, {} beats",
        order.substeps, order.beats
    );
    assert_eq!(order.beats, 101);
    assert!(run.metrics.deviation.is_some());
    let phi_bar = sim.design().trim.phi;
    let mut sim = Simulation::builder(&config)
        .unwrap()
        .controller(Hold {
            theta: 0.0,
            phi: phi_bar,
            periods: Vec::new(),
        })
        .build()
        .unwrap();
    let run = sim.run();
    assert!(run.flight.error.is_none());
    // Holding the trim from rest (no feedback) the insect stays put in x and sinks slowly
    // in y, at the mean disturbance of the resolved force at hover (≈ −0.02 m/s², see the
    // hover test): ½·0.022·0.5² = 2.8 mm, less the wings' damping.
    let f = run.metrics.final_state;
    assert!(f.x_m.abs() < 1e-3 && f.y_m < 0.0 && f.y_m > -3e-3, "{f:?}");
}

/// A plant with cycle averages only.
struct AveragedOnly;

impl Plant for AveragedOnly {
    fn forces(&self, _: Vector2<f64>, _: &Input) -> Result<Forces, DynamicsError> {
        Ok(Forces {
            acceleration: Vector2::zeros(),
            wing: Vector2::new(0.0, 1e-5),
            wing_quasi_steady: Vector2::new(0.0, 1e-5),
            body_drag: Vector2::zeros(),
        })
    }
    fn forces_without_body_drag(
        &self,
        v: Vector2<f64>,
        i: &Input,
    ) -> Result<Forces, DynamicsError> {
        self.forces(v, i)
    }
    fn added_mass_matrix(&self, _: f64) -> nalgebra::Matrix2<f64> {
        nalgebra::Matrix2::zeros()
    }
    fn mass(&self) -> f64 {
        2e-6
    }
    fn gravity(&self) -> f64 {
        9.81
    }
}

/// Inputs that do not fit the resolved mode are refused, naming what is wrong: a Δt that
/// is not the beat, N_τ not a multiple of 4, substeps asked of the averaged mode, a plant
/// without instantaneous forces.
#[test]
fn resolved_mode_refuses_what_does_not_fit() {
    let key = |e: ScenarioError| match e {
        ScenarioError::Config(ConfigError::Invalid { key, .. }) => key,
        other => panic!("unexpected {other}"),
    };
    let mut c = resolved("paper-point-to-point");
    c.sim.dt_s = 1e-3;
    let e = Simulation::new(&c).unwrap_err();
    assert!(e.is_input_error());
    assert!(e.to_string().contains("once per beat"), "{e}");
    assert_eq!(key(e), "sim.dt_s");
    // Table 1's Δt is the beat within 0.01 %: accepted, the beat period is used.
    assert!(Simulation::new(&resolved("paper-point-to-point")).is_ok());
    let mut c = resolved("paper-point-to-point");
    c.aero.n_tau = 66;
    assert_eq!(key(Simulation::new(&c).unwrap_err()), "aero.n_tau");
    let mut c = preset("paper-point-to-point");
    c.sim.every_substep = true;
    assert_eq!(key(Simulation::new(&c).unwrap_err()), "sim.every_substep");
    let e = Simulation::builder(&resolved("paper-point-to-point"))
        .unwrap()
        .plant(AveragedOnly)
        .build();
    match e {
        Err(e @ ScenarioError::Assembly(_)) => {
            assert!(e.to_string().contains("instantaneous"), "{e}")
        }
        other => panic!("unexpected {other:?}"),
    }
}

/// Amplitude of harmonic `n` of the beat frequency of one beat's samples `s` (N_τ + 1
/// values at τ = j·T/N_τ, the last the next beat's first), after removing the straight
/// line through the first and last: |2/N Σ_j s_j e^{−i n ω τ_j}|.
fn harmonic(s: &[f64], n: usize) -> f64 {
    let k = s.len() - 1;
    let (first, last) = (s[0], s[k]);
    let (mut re, mut im) = (0.0, 0.0);
    for (j, v) in s[..k].iter().enumerate() {
        let detrended = v - first - (last - first) * j as f64 / k as f64;
        let phase = 2.0 * std::f64::consts::PI * (n * j) as f64 / k as f64;
        re += detrended * phase.cos();
        im -= detrended * phase.sin();
    }
    2.0 * (re * re + im * im).sqrt() / k as f64
}

/// The body wobbles at the frequencies the wing-beat's symmetry sets: at hover the two
/// half-strokes mirror each other, H(τ + T/2) = H(τ) and P(τ + T/2) = −P(τ), so the
/// vertical force has only even harmonics of f (y moves at 2f) and the horizontal force
/// only odd ones (x moves at f). The body's response to harmonic n is the force's divided
/// by (nω)², so the higher allowed harmonics (3f in x, 4f in y) are smaller again. Over
/// the last 50 beats of a resolved hover at the trim (the controller's θ ≈ 0 breaks the
/// symmetry slightly): the harmonics the symmetry forbids are below 1/200 of the
/// dominant one (measured: x 2f 1.8e-5, y 1f 5.2e-4, y 3f 7.2e-5 of it), the higher allowed
/// ones below 1/20 (measured: x 3f 1/62, y 4f 1/46).
#[test]
fn the_wobble_is_at_f_in_x_and_2f_in_y() {
    let mut config = resolved("paper-point-to-point");
    config.scenario.target = [0.0, 0.0];
    config.sim.duration_s = Some(0.5);
    let mut sim = Simulation::new(&config).unwrap();
    let mut recorder = SubstepRecorder::default();
    let run = sim.run_observed(&mut recorder, false);
    assert!(run.flight.error.is_none());
    let per_beat = 64;
    let beats = recorder.substeps.len() / per_beat;
    let (mut x, mut y) = ([0.0; 5], [0.0; 5]);
    for b in beats - 51..beats - 1 {
        let window = &recorder.substeps[b * per_beat..=(b + 1) * per_beat];
        let xs: Vec<f64> = window.iter().map(|s| s.state[0]).collect();
        let ys: Vec<f64> = window.iter().map(|s| s.state[1]).collect();
        for n in 1..=4 {
            x[n] += harmonic(&xs, n) / 50.0;
            y[n] += harmonic(&ys, n) / 50.0;
        }
    }
    eprintln!("harmonics 1..4 of x {:?} m, of y {:?} m", &x[1..], &y[1..]);
    assert!(x[1] > 1e-6 && y[2] > 1e-7, "there is a wobble");
    for (n, factor) in [(2, 200.0), (3, 20.0), (4, 200.0)] {
        assert!(
            x[1] > factor * x[n],
            "x: harmonic {n} {:e} vs 1: {:e}",
            x[n],
            x[1]
        );
    }
    for (n, factor) in [(1, 200.0), (3, 200.0), (4, 20.0)] {
        assert!(
            y[2] > factor * y[n],
            "y: harmonic {n} {:e} vs 2: {:e}",
            y[n],
            y[2]
        );
    }
}

/// Every kinematics and aerodynamic variant (docs/model.md §9.8–9.9) flies in resolved
/// mode, with the variant's own instantaneous force: at a flight condition (v = (0.8,
/// 0.1) m/s, θ = 20°, φ = 100°) the mean over the N_τ midpoints of the instantaneous
/// acceleration is the averaged acceleration of the same variant up to the coupling of
/// M_a(τ) with a(τ) (measured: 1.05e-2 m/s² at the defaults, 6e-15 without added mass,
/// 0.7–1.5e-2 m/s² for the variants), far below what each variant changes (0.29 m/s² for
/// the Sane–Dickinson force to 3.96 m/s² for the revolving geometry). A resolved model
/// that ignored the variant would be off by the latter. Each then flies 0.3 s of the
/// paper's point-to-point flight resolved, without error.
#[test]
fn every_variant_flies_resolved() {
    use vinsect_dynamics::{Beat, Input, State};
    // One beat of a sinusoid with a third harmonic, as the table kind reads it.
    let rows: Vec<String> = (0..=40)
        .map(|j| {
            let u = j as f64 / 40.0;
            let x = 2.0 * std::f64::consts::PI * u;
            format!(
                "[{u}, {}, {}]",
                80.0 * x.sin() + 8.0 * (3.0 * x).sin(),
                50.0 * x.cos() + 5.0 * (3.0 * x).cos()
            )
        })
        .collect();
    let table = format!(
        "[wing.kinematics]\nkind = \"table\"\ntable = [{}]\n",
        rows.join(", ")
    );
    let variants: Vec<(&str, String)> = vec![
        ("default", String::new()),
        (
            "fourier",
            "[wing.kinematics]\nkind = \"fourier\"\nstroke_sin = [1.0, 0.0, 0.1]\n\
             stroke_cos = [0.0, 0.0, 0.05]\nfeathering_cos_deg = [50.0, 0.0, 5.0]\n"
                .into(),
        ),
        (
            "rotation-timing advanced",
            "[wing.kinematics]\nkind = \"rotation-timing\"\nrotation_phase = 0.05\n".into(),
        ),
        ("table", table),
        ("wang-2004", "[aero]\ncoefficients = \"wang-2004\"\n".into()),
        (
            "coefficient table",
            "[aero]\ncoefficients = \"table\"\ncoefficients_table = \
             [[0.0, 0.0, 0.4], [45.0, 1.6, 1.6], [90.0, 0.0, 3.0]]\n"
                .into(),
        ),
        (
            "sane-dickinson",
            "[aero]\nrotational = \"sane-dickinson\"\n".into(),
        ),
        ("momentum", "[aero]\nadded_mass = \"momentum\"\n".into()),
        (
            "no added mass or rotation",
            "[aero]\nadded_mass = \"none\"\nrotational = \"none\"\n".into(),
        ),
        ("revolving", "[aero]\ngeometry = \"revolving\"\n".into()),
        (
            "revolving, momentum, fast",
            "[aero]\ngeometry = \"revolving\"\nadded_mass = \"momentum\"\nkernel = \"fast\"\n"
                .into(),
        ),
    ];
    let (v, input) = (
        Vector2::new(0.8, 0.1),
        Input {
            theta: 20f64.to_radians(),
            phi: 100f64.to_radians(),
        },
    );
    let mut default = None;
    for (name, text) in &variants {
        let text = format!("{text}[sim]\nmode = \"resolved\"\nduration_s = 0.3\n");
        let config = vinsect_scenario::parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut sim = Simulation::new(&config).unwrap_or_else(|e| panic!("{name}: {e}"));
        let plant = sim.plant();
        let instant = plant.instantaneous().expect(name);
        let (period, n, _) = sim.beats().unwrap();
        let beat = Beat::new(input.theta, input.phi);
        let mean = (0..n)
            .map(|j| {
                let tau = (j as f64 + 0.5) * period / n as f64;
                instant.instant_forces(v, &beat, tau).unwrap().acceleration
            })
            .sum::<Vector2<f64>>()
            / n as f64;
        let averaged = plant.acceleration(&State::new(0.0, 0.0, v.x, v.y), &input);
        let coupling = (mean - averaged).norm();
        let default = *default.get_or_insert(averaged);
        let effect = (averaged - default).norm();
        println!("{name}: coupling {coupling:.3e} m/s², variant effect {effect:.3e} m/s²");
        assert!(coupling < 2e-2, "{name}: {mean} vs {averaged}");
        if *name != "default" {
            assert!(
                effect > 10.0 * coupling,
                "{name}: effect {effect:e}, coupling {coupling:e}"
            );
        }
        let run = sim.run();
        assert!(run.flight.error.is_none(), "{name}: {:?}", run.flight.error);
        assert_eq!(run.flight.records.len(), 60, "{name}");
    }
}

/// Collects a resolved flight's records and substeps.
#[derive(Default)]
struct Everything {
    records: Vec<Record>,
    substeps: Vec<Substep>,
}

impl Observer for Everything {
    fn step(&mut self, r: &Record) -> ControlFlow<()> {
        self.records.push(*r);
        ControlFlow::Continue(())
    }
    fn substep(&mut self, s: &Substep) -> ControlFlow<()> {
        self.substeps.push(*s);
        ControlFlow::Continue(())
    }
}

/// In a gust that changes within a beat, each RK4 stage of a resolved flight sees the
/// wind at its own time (the next substep's state is one RK4 step written out here, the
/// plant's instantaneous force at v − w(t_stage)), and each beat's record carries the
/// mean of its N_τ substeps' forces.
#[test]
fn resolved_stages_see_the_wind_at_their_own_time() {
    let period = 1.0 / 202.0;
    let config = vinsect_scenario::parse(&format!(
        "[sim]\nmode = \"resolved\"\nduration_s = {}\n\
         [[wind.gusts]]\namplitude_m_s = 0.8\nstart_s = {}\nduration_s = {}\ndirection = [1.0, 0.4]\n",
        8.0 * period,
        2.5 * period,
        1.5 * period
    ))
    .unwrap();
    let mut sim = Simulation::new(&config).unwrap();
    let mut seen = Everything::default();
    let run = sim.run_observed(&mut seen, false);
    assert!(run.flight.error.is_none());
    let n = 64;
    assert_eq!(seen.substeps.len(), n * seen.records.len());
    let insect = vinsect_scenario::build::insect(&config).unwrap();
    let wind = vinsect_scenario::wind::Wind::from_config(&config).unwrap();
    let h = period / n as f64;
    let mut checked = 0;
    for (k, record) in seen.records.iter().enumerate() {
        let beat = vinsect_bem::Beat::new(record.input.theta, record.input.phi);
        let t_k = k as f64 * period;
        let accel = |t: f64, s: &[f64; 4]| -> [f64; 4] {
            let v = Vector2::new(s[2], s[3]) - wind.at(t);
            let f =
                vinsect_dynamics::InstantPlant::instant_forces(&insect, v, &beat, t - t_k).unwrap();
            [s[2], s[3], f.acceleration.x, f.acceleration.y]
        };
        let subs = &seen.substeps[k * n..(k + 1) * n];
        for j in 0..n - 1 {
            let (t, s) = (subs[j].t, subs[j].state);
            let s0 = [s[0], s[1], s[2], s[3]];
            let add = |a: &[f64; 4], b: &[f64; 4], c: f64| std::array::from_fn(|i| a[i] + c * b[i]);
            let k1 = accel(t, &s0);
            let k2 = accel(t + h / 2.0, &add(&s0, &k1, h / 2.0));
            let k3 = accel(t + h / 2.0, &add(&s0, &k2, h / 2.0));
            let k4 = accel(t + h, &add(&s0, &k3, h));
            let next = subs[j + 1].state;
            for i in 0..4 {
                let expected = s0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                let scale = expected.abs().max(if i < 2 { 1e-6 } else { 1e-3 });
                assert!(
                    (next[i] - expected).abs() <= 1e-10 * scale,
                    "beat {k} step {j} component {i}: {} vs {expected}",
                    next[i]
                );
            }
            checked += 1;
        }
        let mean = subs.iter().map(|s| s.force).sum::<Vector2<f64>>() / n as f64;
        assert!(
            (record.force - mean).norm() <= 1e-14 * mean.norm(),
            "beat {k}: record {:?} vs substep mean {mean:?}",
            record.force
        );
    }
    assert!(checked > 400);
}
