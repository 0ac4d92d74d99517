//! The additions of issue 11 against wave 1: the default (exact) linearisation moves the
//! paper's flights by less than 1e-9 m, and with central differences they are wave 1's
//! bit for bit (docs/model.md §5.2, §9.1).

use vinsect_scenario::config::LinearizationKind;
use vinsect_scenario::output::trajectory_csv;

use crate::common::{fly, preset};

/// FNV-1a (64 bit) of a text.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// FNV-1a of `docs/report/runs/<preset>/trajectory.csv` as committed at wave 1 (commit
/// b0a1780, "Fast kernel by default; the hover design always uses the scalar kernel"),
/// with its length in bytes.
const WAVE_1: [(&str, u64, usize); 3] = [
    ("paper-point-to-point", 0xa610_875f_7da6_d9d6, 370_970),
    ("paper-tracking", 0x7e19_8585_08c4_178b, 1_244_182),
    ("melanogaster", 0xf4c9_8c51_20d7_665b, 407_013),
];

/// With `linearization = "central"` (the design by central differences on the scalar
/// kernel, flown with the fixed gain), every preset of the report writes wave 1's
/// `trajectory.csv`, byte for byte.
#[test]
fn central_differences_fly_wave_one_bit_for_bit() {
    for (name, hash, len) in WAVE_1 {
        let mut config = preset(name);
        config.control.linearization = LinearizationKind::Central;
        let (_, flight, _) = fly(&config);
        let csv = trajectory_csv(&flight.records);
        assert_eq!((fnv(&csv), csv.len()), (hash, len), "{name}");
    }
}

/// The default, exact derivatives, moves the gain by ≈ 1e-10 and the paper's flights by
/// less than 1e-9 m (against the committed wave-1 trajectories).
#[test]
fn exact_derivatives_move_the_paper_flights_by_less_than_1e9_m() {
    for (name, _, _) in WAVE_1 {
        let exact = preset(name);
        assert_eq!(exact.control.linearization, LinearizationKind::Exact);
        let mut central = exact.clone();
        central.control.linearization = LinearizationKind::Central;
        let (s_exact, f_exact, _) = fly(&exact);
        let (s_central, f_central, _) = fly(&central);
        let (ke, kc) = (&s_exact.design().care.k, &s_central.design().care.k);
        let dk = (ke - kc).norm_max() / kc.norm_max();
        assert_eq!(
            f_exact.records.len(),
            f_central.records.len(),
            "{name}: steps"
        );
        let dx = f_exact
            .records
            .iter()
            .zip(&f_central.records)
            .map(|(a, b)| {
                (a.state[0] - b.state[0])
                    .abs()
                    .max((a.state[1] - b.state[1]).abs())
            })
            .fold(0.0, f64::max);
        eprintln!("{name}: gain moved by {dk:.1e} relative, the path by {dx:.1e} m");
        assert!(dk < 1e-8, "{name}: {dk:e}");
        assert!(dx < 1e-9, "{name}: {dx:e} m");
    }
}

use std::sync::Arc;

use nalgebra::Vector2;
use vinsect_dynamics::{Plant, State};
use vinsect_scenario::build::Limits;
use vinsect_scenario::config::{GainKind, GridAxis};
use vinsect_scenario::control::{Controller, LqrController, Observation};
use vinsect_scenario::envelope::{Envelope, Grid};
use vinsect_scenario::gains::{self, LqiController};
use vinsect_scenario::{Config, ScenarioError, Simulation, flight, hover};

fn axis(from: f64, to: f64, steps: usize) -> GridAxis {
    GridAxis { from, to, steps }
}

/// A small schedule with hover as a node.
fn small_schedule(config: &mut Config) {
    config.control.schedule_vx = axis(-0.5, 1.0, 4);
    config.control.schedule_vy = axis(-0.5, 0.5, 3);
}

/// Observations at rest (air velocity 0) at several positions and targets.
fn at_rest() -> Vec<Observation> {
    [
        (0.0, 0.0, 1.0, 1.0),
        (0.3, -0.2, 0.0, 0.0),
        (2.0, 1.0, -1.0, 3.0),
    ]
    .into_iter()
    .map(|(x, y, tx, ty)| {
        Observation::new(
            0.0,
            4.95e-3,
            State::new(x, y, 0.0, 0.0),
            Vector2::new(tx, ty),
        )
    })
    .collect()
}

/// At hover (air velocity 0) the scheduled and the re-linearised regulators command what
/// the fixed one does, to the bit, with and without integral action.
#[test]
fn scheduled_and_relinearised_reduce_to_fixed_at_hover() {
    for integral in [false, true] {
        let mut config = preset("paper-point-to-point");
        small_schedule(&mut config);
        config.control.integral = integral;
        let plant: Arc<dyn Plant> = Arc::new(flight::design_plant(&config).unwrap());
        let design = hover::design(&config, plant.as_ref()).unwrap();
        let mut fixed: Box<dyn Controller> = if integral {
            Box::new(LqiController::from_design(&config, &design).unwrap())
        } else {
            Box::new(LqrController::from_design(
                &design,
                Limits::from_config(&config),
            ))
        };
        for gain in [GainKind::Scheduled, GainKind::Relinearised] {
            config.control.gain = gain;
            let mut c = gains::controller(&config, &design, Arc::clone(&plant), None).unwrap();
            fixed.reset();
            for o in at_rest() {
                assert_eq!(
                    c.command(&o),
                    fixed.command(&o),
                    "{gain}, integral {integral}"
                );
            }
        }
    }
}

/// The schedule interpolates between its nodes (bilinear, continuous) and is a node's
/// gain at a node; the re-linearised gain at a flight velocity is the design there.
#[test]
fn the_schedule_interpolates_the_envelope() {
    let mut config = preset("paper-point-to-point");
    small_schedule(&mut config);
    let plant = flight::design_plant(&config).unwrap();
    let env = Envelope::compute(&config, &plant, Grid::schedule(&config)).unwrap();
    let s = gains::Schedule::new(&config, &env).unwrap();
    let node = flight::design_at(&config, &plant, Vector2::new(0.5, 0.0)).unwrap();
    let g = s.at(Vector2::new(0.5, 0.0));
    assert_eq!((g.theta_bar, g.phi_bar), (node.trim.theta, node.trim.phi));
    // Halfway between two nodes of a row: the mean of their trims.
    let (a, b) = (s.at(Vector2::new(0.0, 0.0)), s.at(Vector2::new(0.5, 0.0)));
    let mid = s.at(Vector2::new(0.25, 0.0));
    assert!((mid.theta_bar - 0.5 * (a.theta_bar + b.theta_bar)).abs() < 1e-12);
    assert!((mid.k - 0.5 * (a.k + b.k)).norm() < 1e-12 * a.k.norm());
    // Outside the grid the edge is used.
    assert_eq!(s.at(Vector2::new(5.0, 0.0)), s.at(Vector2::new(1.0, 0.0)));
}

/// `envelope.csv` round-trips exactly, and a scheduled flight over the envelope read back
/// is the flight over the envelope computed in memory, to the bit; an envelope of another
/// configuration is refused, naming the key.
#[test]
fn envelope_files_round_trip_and_are_checked() {
    let mut config = preset("paper-point-to-point");
    small_schedule(&mut config);
    config.control.gain = GainKind::Scheduled;
    config.sim.duration_s = Some(1.0);
    let plant = flight::design_plant(&config).unwrap();
    let env = Envelope::compute(&config, &plant, Grid::schedule(&config)).unwrap();
    let toml = vinsect_scenario::output::scenario_toml(&env.config);
    let back = Envelope::from_files(&env.to_csv(), &toml).unwrap();
    assert_eq!(back.points.len(), env.points.len());
    for (p, q) in env.points.iter().zip(&back.points) {
        let (a, b) = (p.trim.as_ref(), q.trim.as_ref());
        assert_eq!(
            a.map(|t| (t.theta, t.phi, t.a, t.b)),
            b.map(|t| (t.theta, t.phi, t.a, t.b))
        );
    }
    let in_memory = Simulation::new(&config).unwrap().run();
    let from_file = Simulation::builder(&config)
        .unwrap()
        .envelope(back.clone())
        .build()
        .unwrap()
        .run();
    assert_eq!(in_memory.flight.records, from_file.flight.records);
    // Another insect: refused, naming the key.
    let mut heavy = config.clone();
    heavy.insect.mass_kg = 2.2e-6;
    let e = Simulation::builder(&heavy)
        .unwrap()
        .envelope(back.clone())
        .build()
        .unwrap_err();
    assert!(e.is_input_error(), "{e}");
    assert!(e.to_string().contains("insect.mass_kg"), "{e}");
    // Another kernel or weights are fine (the gains are recomputed).
    let mut other = config.clone();
    other.control.q_diag = [10.0, 1.0, 10.0, 1.0];
    other.aero.kernel = vinsect_scenario::config::Kernel::Scalar;
    assert!(back.check_matches(&other).is_ok());
    // A file that promises an envelope but none given to the builder.
    let mut file = config.clone();
    file.control.envelope_file = Some("env/envelope.csv".into());
    let e = Simulation::new(&file).unwrap_err();
    assert!(matches!(e, ScenarioError::Assembly(_)), "{e}");
}

/// The trim residuals of an envelope grid stay below 1e-9·m g; exact derivatives and
/// Richardson extrapolation agree below 1e-6 relative at flight trims (A and B).
#[test]
fn envelope_trims_and_derivatives_at_flight_velocities() {
    let mut config = preset("paper-point-to-point");
    let plant = flight::design_plant(&config).unwrap();
    let weight = plant.weight();
    let grid = Grid {
        vx: axis(-0.8, 1.6, 4),
        vy: axis(-0.8, 1.0, 4),
    };
    let env = Envelope::compute(&config, &plant, grid).unwrap();
    let feasible: Vec<_> = env.points.iter().filter_map(|p| p.trim.as_ref()).collect();
    assert!(feasible.len() >= 10, "{} feasible", feasible.len());
    for t in &feasible {
        assert!(t.residual.abs().max() < 1e-9 * weight, "{:?}", t.residual);
    }
    let infeasible = env.points.iter().filter(|p| p.trim.is_none());
    for p in infeasible {
        assert!(p.max_speed_m_s < p.velocity.norm() && p.reason.is_some());
    }
    for v in [
        Vector2::new(0.8, 0.3),
        Vector2::new(-0.4, -0.5),
        Vector2::new(1.3, 0.0),
    ] {
        let exact = flight::design_at(&config, &plant, v).unwrap();
        config.control.linearization = vinsect_scenario::config::LinearizationKind::Richardson;
        let scalar = flight::design_plant(&config).unwrap();
        let reference = flight::design_at(&config, &scalar, v).unwrap();
        config.control.linearization = vinsect_scenario::config::LinearizationKind::Exact;
        let rel = |x: &faer::Mat<f64>, y: &faer::Mat<f64>| (x - y).norm_max() / y.norm_max();
        let (ea, eb) = (rel(&exact.a, &reference.a), rel(&exact.b, &reference.b));
        eprintln!("at {v:?}: exact vs Richardson, A {ea:.1e}, B {eb:.1e}");
        assert!(ea < 1e-6 && eb < 1e-6, "{v:?}: A {ea:e}, B {eb:e}");
        // Away from hover the body drag has a derivative, and it is in A.
        assert!(exact.a[(3, 3)] < exact.a[(1, 1)].min(0.0) || v.x.abs() < 1.0);
    }
}

/// A constant disturbance — a body 10 % heavier than the one the regulator was designed
/// for — leaves the paper's LQR with a steady position error; integral action removes it.
#[test]
fn integral_action_removes_a_constant_disturbance_offset() {
    let nominal = {
        let mut c = preset("paper-point-to-point");
        c.scenario.target = [0.2, 0.2];
        c.sim.duration_s = Some(40.0);
        c
    };
    let mut heavy = nominal.clone();
    heavy.insect.mass_kg = 2.2e-6;
    let plant = flight::design_plant(&nominal).unwrap();
    let design = hover::design(&nominal, &plant).unwrap();
    let mut lqi_config = nominal.clone();
    lqi_config.control.integral = true;
    let lqr = LqrController::from_design(&design, Limits::from_config(&nominal));
    let lqi = LqiController::from_design(&lqi_config, &design).unwrap();
    let fly_with = |c: Box<dyn Controller>| {
        let b = Simulation::builder(&heavy)
            .unwrap()
            .controller_from(move |_, _| c);
        b.build().unwrap().run().metrics.final_distance_m
    };
    let (e_lqr, e_lqi) = (fly_with(Box::new(lqr)), fly_with(Box::new(lqi)));
    eprintln!("10 % heavier body: final error LQR {e_lqr:.3e} m, LQI {e_lqi:.3e} m");
    assert!(e_lqr > 0.01, "the LQR leaves an offset: {e_lqr}");
    assert!(e_lqi < 1e-3 && e_lqi < 0.05 * e_lqr, "LQI: {e_lqi}");
}

/// Bad values of the issue-11 keys are refused with the key named (never a panic): a
/// schedule axis with N < 1, FROM > TO or a non-finite bound, Bryson limits ≤ 0, a
/// negative integral weight, a re-linearisation period of 0.
#[test]
fn bad_envelope_and_gain_keys_are_refused_naming_the_key() {
    let cases = [
        (
            "[control.schedule_vx]\nfrom = 0.0\nto = 1.0\nsteps = 0\n",
            "control.schedule_vx",
        ),
        (
            "[control.schedule_vy]\nfrom = 1.0\nto = -1.0\nsteps = 3\n",
            "control.schedule_vy",
        ),
        (
            "[control.schedule_vx]\nfrom = -inf\nto = 1.0\nsteps = 3\n",
            "control.schedule_vx",
        ),
        (
            "[control]\nbryson_max = [1.0, 0.5, 1.0, 0.5, -45.0, 45.0]\n",
            "control.bryson_max[4]",
        ),
        (
            "[control]\nbryson_max = [0.0, 0.5, 1.0, 0.5, 45.0, 45.0]\n",
            "control.bryson_max[0]",
        ),
        (
            "[control]\nbryson_max = [1.0, nan, 1.0, 0.5, 45.0, 45.0]\n",
            "control.bryson_max[1]",
        ),
        (
            "[control]\nintegral = true\nintegral_weights = [1.0, -1.0]\n",
            "control.integral_weights[1]",
        ),
        (
            "[control]\nrelinearise_every = 0\n",
            "control.relinearise_every",
        ),
    ];
    for (text, key) in cases {
        let e = vinsect_scenario::parse(text).expect_err(text);
        let message = e.to_string();
        assert!(message.contains(key), "{text}: {message}");
    }
    // A non-finite trim velocity is refused by the trim itself.
    let config = preset("paper-point-to-point");
    let plant = flight::design_plant(&config).unwrap();
    for v in [
        Vector2::new(f64::NAN, 0.0),
        Vector2::new(0.0, f64::INFINITY),
    ] {
        assert!(flight::design_at(&config, &plant, v).is_err(), "{v:?}");
    }
}

/// Where corners of a cell have no usable trim, the schedule renormalises the bilinear
/// weights over the usable ones; where none of the four is usable, it takes the usable
/// node nearest in the (vx, vy) plane.
#[test]
fn the_schedule_skips_unusable_corners() {
    let mut config = preset("paper-point-to-point");
    small_schedule(&mut config); // vx −0.5, 0, 0.5, 1; vy −0.5, 0, 0.5 (vy inner)
    let plant = flight::design_plant(&config).unwrap();
    let full = Envelope::compute(&config, &plant, Grid::schedule(&config)).unwrap();
    let index = |vx: f64, vy: f64| {
        full.points
            .iter()
            .position(|p| p.velocity == Vector2::new(vx, vy))
            .unwrap()
    };
    // One corner of the cell [0, 0.5]² removed: its centre is the mean of the other three.
    let mut env = full.clone();
    env.points[index(0.0, 0.0)].trim = None;
    let s = gains::Schedule::new(&config, &env).unwrap();
    let corners = [(0.5, 0.0), (0.0, 0.5), (0.5, 0.5)].map(|(x, y)| s.at(Vector2::new(x, y)));
    let centre = s.at(Vector2::new(0.25, 0.25));
    let mean = |f: &dyn Fn(&gains::Gain) -> f64| corners.iter().map(f).sum::<f64>() / 3.0;
    assert!((centre.theta_bar - mean(&|g| g.theta_bar)).abs() < 1e-12);
    assert!((centre.phi_bar - mean(&|g| g.phi_bar)).abs() < 1e-12 * centre.phi_bar);
    // All four removed: the nearest usable node, (1, 0.5) from (0.3, 0.45) (the nearest
    // by vx alone would be (0.5, −0.5)).
    let mut env = full.clone();
    for (x, y) in [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)] {
        env.points[index(x, y)].trim = None;
    }
    let s = gains::Schedule::new(&config, &env).unwrap();
    assert_eq!(s.at(Vector2::new(0.3, 0.45)), s.at(Vector2::new(1.0, 0.5)));
    assert_ne!(s.at(Vector2::new(0.3, 0.45)), s.at(Vector2::new(0.5, -0.5)));
}
