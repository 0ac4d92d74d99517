//! Tests of the assembly and the loop that need the crate's internals.

use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

use super::*;
use crate::build::Limits;
use crate::presets;

/// The largest relative difference between two flights' states, per component
/// (relative to the component's largest magnitude in the first flight).
fn state_difference(a: &Flight, b: &Flight) -> f64 {
    assert_eq!(a.records.len(), b.records.len());
    (0..4)
        .map(|i| {
            let scale = a
                .records
                .iter()
                .map(|r| r.state[i].abs())
                .fold(0.0, f64::max);
            let diff = a
                .records
                .iter()
                .zip(&b.records)
                .map(|(x, y)| (x.state[i] - y.state[i]).abs())
                .fold(0.0, f64::max);
            diff / scale
        })
        .fold(0.0, f64::max)
}

/// The paper's flights with the fast kernel stay within 1e-12 relative of the scalar
/// ones when linearised by central differences: the hover controller is then designed with
/// the scalar kernel whatever the flight's kernel, so both flights share the gain, and only
/// the forces' last bits differ. (Designed with the fast kernel by differences, the gain
/// would differ by ≈ 1e-10: the central differences, step 1e-6, amplify the forces'
/// last-bit differences; docs/performance.md.) With the exact derivatives of the default
/// the design uses the flight's kernel: the gains of the two kernels then differ only by
/// the forces' rounding at the trim, below 1e-9 relative, and so do the flights.
#[test]
fn fast_flight_follows_the_scalar_flight() {
    for preset in ["paper-point-to-point", "paper-tracking"] {
        let with_kernel = |kernel| {
            let mut c = presets::load(preset).unwrap();
            c.aero.kernel = kernel;
            c.control.linearization = LinearizationKind::Central;
            Simulation::new(&c).unwrap()
        };
        let (mut scalar, mut fast) = (with_kernel(Kernel::Scalar), with_kernel(Kernel::Fast));
        assert_eq!(
            scalar.design().care.k,
            fast.design().care.k,
            "the same gain"
        );
        assert_eq!(
            scalar.design().trim.phi,
            fast.design().trim.phi,
            "the same trim"
        );
        let (a, b) = (scalar.run().flight, fast.run().flight);
        let d = state_difference(&a, &b);
        eprintln!("{preset}: fast vs scalar kernel, largest relative state difference {d:.1e}");
        assert!(d <= 1e-12, "{preset}: {d:e}");

        // Exact derivatives: each kernel designs its own gain.
        let exact = |kernel| {
            let mut c = presets::load(preset).unwrap();
            c.aero.kernel = kernel;
            c.control.linearization = LinearizationKind::Exact;
            Simulation::new(&c).unwrap()
        };
        let (mut scalar, mut fast) = (exact(Kernel::Scalar), exact(Kernel::Fast));
        let (ks, kf) = (&scalar.design().care.k, &fast.design().care.k);
        let norm = |m: &faer::Mat<f64>| m.norm_l2();
        let dk = norm(&(ks - kf)) / norm(ks);
        eprintln!("{preset}: exact derivatives, fast vs scalar gain {dk:.1e} relative");
        assert!(dk < 1e-9, "{preset}: gain {dk:e}");
        let (a, b) = (scalar.run().flight, fast.run().flight);
        let d = state_difference(&a, &b);
        assert!(d < 1e-9, "{preset}: exact, {d:e}");
    }
}

/// Counts steps and stops the flight after a given number.
struct StopAfter(usize, usize);

impl Observer for StopAfter {
    fn step(&mut self, _: &Record) -> ControlFlow<()> {
        self.0 += 1;
        if self.0 == self.1 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// A flight streamed to an observer without its records has the metrics, bit for bit,
/// of the same flight with its records; a second run of one simulation repeats the first
/// (the policy and the controller are reset); an observer can stop the flight.
#[test]
fn streamed_metrics_equal_recorded_ones_and_runs_repeat() {
    let mut c = presets::load("paper-tracking").unwrap();
    c.sim.duration_s = Some(3.0);
    let mut sim = Simulation::new(&c).unwrap();
    let kept = sim.run();
    let mut counter = StopAfter(0, usize::MAX);
    let streamed = sim.run_observed(&mut counter, false);
    assert!(streamed.flight.records.is_empty());
    assert_eq!(counter.0, kept.flight.records.len());
    assert_eq!(streamed.metrics, kept.metrics);
    assert_eq!(streamed.flight.final_state, kept.flight.final_state);
    assert!(kept.metrics.deviation.is_some());

    let stopped = sim.run_observed(&mut StopAfter(0, 10), true);
    assert_eq!(stopped.flight.records.len(), 10);
    assert_eq!(stopped.flight.records[..], kept.flight.records[..10]);
    assert!(matches!(
        stopped.flight.error,
        Some(ScenarioError::Stopped { step: 9, .. })
    ));
}

/// Metrics against a flight worked by hand: settle time is the first record from which
/// every record and the final state stay inside the radius.
#[test]
fn settle_time_is_the_start_of_the_last_run_inside() {
    let at = |t: f64, x: f64| Record {
        t,
        state: State::new(x, 0.0, 0.0, 0.0),
        input: Input { theta: 0.0, phi: t },
        force: Vector2::zeros(),
        target: Vector2::zeros(),
        saturated: t == 1.0,
        wind: Vector2::zeros(),
        sensed: State::new(x, 0.0, 0.0, 0.0),
        rate_limited: false,
        power: None,
    };
    let mut m = MetricsBuilder::new(Vector2::zeros(), None);
    for r in [at(0.0, 0.0), at(1.0, 0.5), at(2.0, 0.005), at(3.0, 0.001)] {
        m.step(&r);
    }
    let done = m.finish(&State::new(0.002, 0.0, 0.0, 0.0), 4.0);
    assert_eq!(done.settle_time_s, Some(2.0));
    assert_eq!(done.saturated_steps, 1);
    assert_eq!(done.phi_deg_range, [0.0, 3f64.to_degrees()]);
    let m = MetricsBuilder::new(Vector2::zeros(), None);
    assert_eq!(
        m.finish(&State::new(0.5, 0.0, 0.0, 0.0), 4.0).settle_time_s,
        None
    );
}

/// Deviation statistics against a curve worked by hand (docs/model.md §6.2): along the
/// x axis the distance to the curve is |y|, so the largest deviation, the insect's x where
/// it occurs (its x, not its y) and the RMS over the recorded states and the final state
/// (Σd² divided by their number n, not n − 1) can be written down.
#[test]
fn deviation_statistics_worked_by_hand() {
    let at = |x: f64, y: f64| Record {
        t: x,
        state: State::new(x, y, 0.0, 0.0),
        input: Input {
            theta: 0.0,
            phi: 1.0,
        },
        force: Vector2::zeros(),
        target: Vector2::zeros(),
        saturated: false,
        wind: Vector2::zeros(),
        sensed: State::new(x, y, 0.0, 0.0),
        rate_limited: false,
        power: None,
    };
    let axis = || -> Arc<dyn ReferenceCurve> {
        Arc::new(crate::curve::Polyline::new(&[[0.0, 0.0], [10.0, 0.0]]).unwrap())
    };
    let records = [at(1.0, 0.0), at(2.0, -0.3), at(3.0, 0.2), at(4.0, 0.1)];
    let fly = |last: State| {
        let mut m = MetricsBuilder::new(Vector2::new(10.0, 0.0), Some(axis()));
        for r in &records {
            m.step(r);
        }
        m.finish(&last, 5.0).deviation.expect("a curve was given")
    };
    // The largest distance, 0.3 m, is at the record (2, −0.3): x = 2 m, where y = −0.3 m.
    let d = fly(State::new(5.0, -0.1, 0.0, 0.0));
    assert!((d.max_m - 0.3).abs() < 1e-15, "max {}", d.max_m);
    assert_eq!(d.max_x_m, 2.0, "the x of the largest deviation");
    // Five states (four records and the final one): d² = 0, 0.09, 0.04, 0.01, 0.01.
    let rms = ((0.0 + 0.09 + 0.04 + 0.01 + 0.01) / 5.0f64).sqrt();
    assert!(
        (d.rms_m - rms).abs() < 1e-15,
        "rms {} vs sqrt(0.15 / 5) = {rms}",
        d.rms_m
    );
    // The final state counts too: here it is the farthest, at x = 6 m, y = 0.5 m.
    let d = fly(State::new(6.0, 0.5, 0.0, 0.0));
    assert!((d.max_m - 0.5).abs() < 1e-15, "max {}", d.max_m);
    assert_eq!(d.max_x_m, 6.0);
    let rms = ((0.0 + 0.09 + 0.04 + 0.01 + 0.25) / 5.0f64).sqrt();
    assert!((d.rms_m - rms).abs() < 1e-15, "rms {} vs {rms}", d.rms_m);
}

/// With a linearisation by differences (`control.linearization = "central"`, wave 1's
/// method) the design plant of the fast kernel (sim/design_plant.rs) gives the scalar
/// kernel's design bit for bit: the same trim (φ̄, residual, horizontal force, evaluations), A, B
/// and gain, for the presets and for insects whose trims fall elsewhere; and it takes most
/// of the trim's decisions with the fast kernel.
#[test]
fn design_plant_gives_the_scalar_design_bit_for_bit() {
    use vinsect_dynamics::hover_trim;
    let mut configs: Vec<Config> = ["paper-point-to-point", "paper-tracking", "melanogaster"]
        .iter()
        .map(|p| presets::load(p).unwrap())
        .collect();
    for (mass, f) in [(1.5e-6, 202.0), (2.5e-6, 230.0), (0.8e-6, 180.0)] {
        let mut c = presets::load("paper-point-to-point").unwrap();
        c.insect.mass_kg = mass;
        c.wing.frequency_hz = f;
        configs.push(c);
    }
    for mut config in configs {
        config.control.linearization = LinearizationKind::Central;
        let scalar_config = Config {
            aero: crate::config::AeroConfig {
                kernel: Kernel::Scalar,
                ..config.aero.clone()
            },
            ..config.clone()
        };
        let (fast, scalar) = (
            Simulation::new(&config).unwrap(),
            Simulation::new(&scalar_config).unwrap(),
        );
        let (a, b) = (fast.design(), scalar.design());
        assert_eq!(a.trim, b.trim);
        assert_eq!(a.a, b.a);
        assert_eq!(a.b, b.b);
        assert_eq!(a.care.k, b.care.k);
        // How many trim evaluations the fast kernel decided.
        let model = build::blade_element(&config).unwrap();
        let plant = design_plant::DesignPlant {
            scalar: insect(Box::new(model.clone()), &config).unwrap(),
            fast: insect(Kernel::Fast.evaluate(model), &config).unwrap(),
        };
        let counter = Counting {
            inner: &plant,
            fast: AtomicUsize::new(0),
            all: AtomicUsize::new(0),
        };
        let limits = Limits::from_config(&config);
        let trim = hover_trim(&counter, limits.phi.0, limits.phi.1).unwrap();
        assert_eq!(trim, b.trim);
        eprintln!(
            "trim of m = {} kg, f = {} Hz: {} of {} evaluations decided by the fast kernel",
            config.insect.mass_kg,
            config.wing.frequency_hz,
            counter.fast.load(Relaxed),
            counter.all.load(Relaxed)
        );
        assert!(counter.fast.load(Relaxed) * 2 > counter.all.load(Relaxed));
    }
}

/// Counts the evaluations of a design plant that its fast kernel answered.
struct Counting<'a> {
    inner: &'a design_plant::DesignPlant,
    fast: AtomicUsize,
    all: AtomicUsize,
}

impl Plant for Counting<'_> {
    fn forces(
        &self,
        v: Vector2<f64>,
        input: &Input,
    ) -> Result<vinsect_dynamics::Forces, vinsect_dynamics::DynamicsError> {
        let f = self.inner.forces(v, input)?;
        self.all.fetch_add(1, Relaxed);
        if f != self.inner.scalar.forces(v, input)? {
            self.fast.fetch_add(1, Relaxed);
        }
        Ok(f)
    }
    fn forces_without_body_drag(
        &self,
        v: Vector2<f64>,
        input: &Input,
    ) -> Result<vinsect_dynamics::Forces, vinsect_dynamics::DynamicsError> {
        self.inner.forces_without_body_drag(v, input)
    }
    fn added_mass_matrix(&self, theta: f64) -> nalgebra::Matrix2<f64> {
        self.inner.added_mass_matrix(theta)
    }
    fn mass(&self) -> f64 {
        self.inner.mass()
    }
    fn gravity(&self) -> f64 {
        self.inner.gravity()
    }
}
