//! Swapping layers through the public traits: fly the paper's point-to-point scenario
//! with (1) a different wing-beat waveform and (2) a different controller.
//!
//! Run with `cargo run --release -p vinsect-tests --example custom_layers`.

use nalgebra::Vector2;
use vinsect_bem::BladeElement;
use vinsect_dynamics::{Input, Insect, State};
use vinsect_kinematics::{WingKinematics, WingSample};
use vinsect_scenario::control::{Command, Controller, FixedTarget, TargetPolicy};
use vinsect_scenario::sim::{Metrics, Setup};
use vinsect_scenario::{build, hover, presets};

/// A flatter, more "square" stroke than the paper's sine: s(τ) = sin(ωτ) + sin(3ωτ)/9,
/// normalised to unit amplitude, with the paper's feathering.
struct FlatStroke {
    frequency: f64,
    alpha0: f64,
}

impl WingKinematics for FlatStroke {
    fn frequency(&self) -> f64 {
        self.frequency
    }

    fn sample(&self, tau: f64) -> WingSample {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        let n = 1.0 / (1.0 - 1.0 / 9.0); // peak of sin x + sin 3x / 9 at x = π/2 is 8/9
        let (x, x3) = (w * tau, 3.0 * w * tau);
        WingSample {
            stroke: n * (x.sin() + x3.sin() / 9.0),
            stroke_rate: n * w * (x.cos() + x3.cos() / 3.0),
            stroke_accel: -n * w * w * (x.sin() + x3.sin()),
            feather: self.alpha0 * x.cos(),
            feather_rate: -self.alpha0 * w * x.sin(),
            feather_accel: -self.alpha0 * w * w * x.cos(),
        }
    }
}

/// A hand-tuned proportional-derivative law around the hover trim, with no clamping.
struct Pd {
    theta_bar: f64,
    phi_bar: f64,
}

impl Controller for Pd {
    fn command(&self, s: &State, target: Vector2<f64>) -> Command {
        let theta = self.theta_bar + 0.8 * (target.x - s[0]) - 0.6 * s[2];
        let phi = self.phi_bar + 0.8 * (target.y - s[1]) - 0.6 * s[3];
        Command {
            input: Input { theta, phi },
            saturated: false,
        }
    }
}

fn report(name: &str, m: &Metrics) {
    println!(
        "{name:<28} final distance {:.2e} m, settle time {}, theta in [{:.1}, {:.1}] deg, phi in [{:.1}, {:.1}] deg",
        m.final_distance_m,
        m.settle_time_s
            .map_or("none".into(), |t| format!("{t:.2} s")),
        m.theta_deg_range[0],
        m.theta_deg_range[1],
        m.phi_deg_range[0],
        m.phi_deg_range[1],
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = presets::load("paper-point-to-point")?;
    let target = Vector2::new(config.scenario.target[0], config.scenario.target[1]);
    let dt = config.sim.dt_s;
    let steps = vinsect_dynamics::step_count(config.duration(), dt);

    // The paper's layers, for comparison.
    let paper = Setup::new(&config)?;
    let flight = paper.fly()?;
    report(
        "paper (sine stroke, LQR)",
        &Metrics::new(&flight, target, None),
    );

    // 1. Another wing-beat waveform: a new insect, its own trim and LQR gain.
    let kin = FlatStroke {
        frequency: config.wing.frequency_hz,
        alpha0: config.wing.feathering_amplitude_deg.to_radians(),
    };
    let wing = BladeElement::new(
        &kin,
        build::planform(&config)?.as_ref(),
        build::aero_params(&config),
        config.aero.n_tau,
    )?;
    let insect = Insect::new(Box::new(wing), build::body(&config))?;
    let design = hover::design(&config, &insect)?;
    println!(
        "flat stroke: hover trim phi_bar = {:.2} deg (sine: {:.2} deg)",
        design.trim.phi.to_degrees(),
        paper.design.trim.phi.to_degrees()
    );
    let lqr = vinsect_scenario::control::LqrController {
        theta_bar: design.trim.theta,
        phi_bar: design.trim.phi,
        gain: nalgebra::SMatrix::<f64, 2, 4>::from_fn(|i, j| design.care.k[(i, j)]),
        limits: build::Limits::from_config(&config),
    };
    let mut policy = FixedTarget(target);
    let start = State::zeros();
    let flight = vinsect_scenario::sim::fly(
        &insect,
        paper.integrator.as_ref(),
        &lqr,
        &mut policy,
        start,
        dt,
        steps,
        None,
    );
    report(
        "flat stroke, LQR",
        &Metrics::new(&flight, policy.destination(), None),
    );

    // 2. Another controller on the paper's insect.
    let pd = Pd {
        theta_bar: paper.design.trim.theta,
        phi_bar: paper.design.trim.phi,
    };
    let flight = paper.fly_with(&pd, &mut FixedTarget(target));
    report(
        "paper insect, PD controller",
        &Metrics::new(&flight, target, None),
    );
    Ok(())
}
