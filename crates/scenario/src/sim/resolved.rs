//! The within-stroke (time-resolved) loop of docs/model.md §9.2.
//!
//! The controller acts at t_k = k·T, T = 1/f, and θ, φ are held over the beat; inside the
//! beat the integrator takes N_τ steps of h = T/N_τ, each stage evaluating the
//! instantaneous force at its own time ([`BeatMotion`]). As in the averaged loop, the
//! acceleration at the start of each step is resolved by the loop (and recorded), and the
//! integrator reuses it as its first stage. One [`Record`] per beat (the state at the
//! beat's start, the beat-mean force); one [`Substep`] per integrator step, shown to the
//! observer.

use std::ops::ControlFlow;

use nalgebra::Vector2;
use serde::Serialize;
use vinsect_dynamics::{Beat, BeatMotion, State};

use vinsect_dynamics::{InstantForces, InstantPlant, Motion};

use super::{Flight, Limits, Metrics, MetricsBuilder, Observer, Record, Run, Simulation};
use crate::ScenarioError;
use crate::control::Observation;
use crate::wind::Wind;

/// One wing beat under held inputs in wind (docs/model.md §9.2, §9.3): as [`BeatMotion`],
/// with the instantaneous forces seeing the air-relative velocity v − w_air(t) at each
/// stage's own time; gravity, inertia and the added mass do not.
#[derive(Clone, Copy)]
pub struct BeatInWind<'a> {
    /// The beat in still air.
    pub beat: BeatMotion<'a>,
    /// The wind.
    pub wind: &'a Wind,
}

impl BeatInWind<'_> {
    /// The forces at time `t` (s) and state `state`.
    fn forces(
        &self,
        t: f64,
        state: &State,
    ) -> Result<InstantForces, vinsect_dynamics::DynamicsError> {
        let v = Vector2::new(state[2], state[3]) - self.wind.at(t);
        self.beat
            .plant
            .instant_forces(v, &self.beat.beat, t - self.beat.start)
    }
}

impl Motion for BeatInWind<'_> {
    fn acceleration(&self, t: f64, state: &State) -> Vector2<f64> {
        self.forces(t, state)
            .map_or(Vector2::repeat(f64::NAN), |f| f.acceleration)
    }
}

/// The forces at beat-local time `tau` (time `t`) of a beat, in still air or in `wind`.
fn forces_at(
    plant: &dyn InstantPlant,
    beat: &Beat,
    wind: Option<&Wind>,
    (t, tau): (f64, f64),
    state: &State,
) -> Result<InstantForces, vinsect_dynamics::DynamicsError> {
    let v = Vector2::new(state[2], state[3]);
    match wind {
        None => plant.instant_forces(v, beat, tau),
        Some(w) => plant.instant_forces(v - w.at(t), beat, tau),
    }
}

/// The beat structure of a resolved flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Beats {
    /// Wing-beat period T = 1/f (s): the controller period.
    pub(crate) period: f64,
    /// Integrator steps per beat, N_τ.
    pub(crate) substeps: usize,
    /// Number of beats, floor(D/T + 1e-9).
    pub(crate) beats: u64,
}

/// One integrator step of a resolved flight: the state at its start and the
/// instantaneous force there (docs/model.md §9.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Substep {
    /// Index k of the beat.
    pub beat: usize,
    /// Time at the start of the step (s).
    pub t: f64,
    /// State (x, y, ẋ, ẏ) at the start of the step (m, m/s).
    pub state: State,
    /// Per-wing instantaneous force (P, H) (N), including the added-mass term at the
    /// acceleration solved at this state.
    pub force: Vector2<f64>,
    /// Flapping angle φ_w (rad).
    pub flap: f64,
    /// Feathering angle α' (rad).
    pub feather: f64,
}

/// Peak-to-peak oscillation within one beat, after removing the straight line between
/// the states at the beat's start and end (what the beat-to-beat motion would be).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WithinBeat {
    /// Start time of the beat (s).
    pub beat_start_s: f64,
    /// Peak-to-peak x (m).
    pub x_m: f64,
    /// Peak-to-peak y (m).
    pub y_m: f64,
    /// Peak-to-peak ẋ (m/s).
    pub vx_m_s: f64,
    /// Peak-to-peak ẏ (m/s).
    pub vy_m_s: f64,
}

impl WithinBeat {
    /// The detrended peak-to-peak of `states`, the N + 1 states of one beat at equal
    /// steps (start to end), for the beat starting at `start` (s).
    pub fn of(start: f64, states: &[State]) -> Self {
        let n = states.len().saturating_sub(1).max(1) as f64;
        let (first, last) = (states[0], states[states.len() - 1]);
        let mut lo = [f64::INFINITY; 4];
        let mut hi = [f64::NEG_INFINITY; 4];
        for (j, s) in states.iter().enumerate() {
            let w = j as f64 / n;
            for c in 0..4 {
                let d = s[c] - (first[c] + w * (last[c] - first[c]));
                lo[c] = lo[c].min(d);
                hi[c] = hi[c].max(d);
            }
        }
        Self {
            beat_start_s: start,
            x_m: hi[0] - lo[0],
            y_m: hi[1] - lo[1],
            vx_m_s: hi[2] - lo[2],
            vy_m_s: hi[3] - lo[3],
        }
    }
}

impl Simulation {
    /// Flies the scenario within the stroke (docs/model.md §9.2).
    pub(super) fn run_resolved(
        &mut self,
        b: Beats,
        observer: &mut dyn Observer,
        keep_records: bool,
    ) -> Run {
        self.controller.reset();
        self.policy.reset();
        let plant = self
            .plant
            .instantaneous()
            .expect("a resolved simulation is assembled only with an instantaneous plant");
        let (period, n) = (b.period, b.substeps);
        let h = period / n as f64;
        let mut metrics = MetricsBuilder::new(self.policy.destination(), self.policy.curve());
        metrics.events(&self.events, period);
        let mut records = Vec::with_capacity(if keep_records {
            b.beats.min(1 << 20) as usize
        } else {
            0
        });
        // Delay and rate limits count controller periods: here beats (docs/model.md §9.5).
        let mut limits = Limits::new(&self.config, self.start, &self.design, period);
        let power = self.config.output.power;
        let wind = self.wind.as_ref();
        let mut kicks = self.kicks.iter().peekable();
        let mut state = self.start;
        let mut states: Vec<State> = Vec::with_capacity(n + 1);
        // The states of the last completed beat and its start time: the summary's
        // within-beat oscillation is of the end of the flight, so it is computed once.
        let mut last_beat: Vec<State> = Vec::with_capacity(n + 1);
        let mut last_start = None;
        let (mut taken, mut reached_end, mut error) = (0usize, false, None);
        'beats: for k in 0..b.beats {
            let t_k = k as f64 * period;
            // A kick at the start of the first integrator step at or after its time
            // (to 1e-9 h); at a beat's start, before the controller senses.
            while let Some((_, dv)) = kicks.next_if(|(at, _)| *at <= t_k + 1e-9 * h) {
                state[2] += dv.x;
                state[3] += dv.y;
            }
            let sensed = limits.sense(k as usize, state);
            let target = self.policy.target(Vector2::new(sensed[0], sensed[1]));
            let mut cmd = self
                .controller
                .command(&Observation::new(t_k, period, sensed, target));
            let rate_limited = limits.limit(&mut cmd.input);
            let beat = Beat::new(cmd.input.theta, cmd.input.phi);
            let motion = BeatMotion {
                plant,
                beat,
                start: t_k,
            };
            let start = state;
            let w_k = wind.map_or(Vector2::zeros(), |w| w.at(t_k));
            let mut force_sum = Vector2::zeros();
            let mut stop = false;
            states.clear();
            for j in 0..n {
                let tau = j as f64 * h;
                let t = t_k + tau;
                if j > 0 {
                    while let Some((_, dv)) = kicks.next_if(|(at, _)| *at <= t + 1e-9 * h) {
                        state[2] += dv.x;
                        state[3] += dv.y;
                    }
                }
                let f = match forces_at(plant, &beat, wind, (t, tau), &state) {
                    Ok(f) => f,
                    Err(e) => {
                        error = Some(e.into());
                        state = start;
                        break 'beats;
                    }
                };
                let next = match wind {
                    None => self
                        .integrator
                        .step_from(&motion, t, &state, h, f.acceleration),
                    Some(wind) => self.integrator.step_from(
                        &BeatInWind { beat: motion, wind },
                        t,
                        &state,
                        h,
                        f.acceleration,
                    ),
                };
                if !next.iter().all(|v| v.is_finite()) || !f.wing.iter().all(|v| v.is_finite()) {
                    error = Some(ScenarioError::Diverged {
                        step: k as usize,
                        time_s: t_k,
                    });
                    state = start;
                    break 'beats;
                }
                force_sum += f.wing;
                states.push(state);
                let substep = Substep {
                    beat: k as usize,
                    t,
                    state,
                    force: f.wing,
                    flap: f.flap,
                    feather: f.feather,
                };
                stop |= observer.substep(&substep).is_break();
                state = next;
            }
            states.push(state);
            std::mem::swap(&mut states, &mut last_beat);
            last_start = Some(t_k);
            let record = Record {
                t: t_k,
                state: start,
                input: cmd.input,
                force: force_sum / n as f64,
                target,
                saturated: cmd.saturated,
                wind: w_k,
                sensed,
                rate_limited,
                // The cycle-averaged power at the beat's start state (air-relative
                // velocity) and its beat-mean acceleration (docs/model.md §9.6).
                power: if power {
                    let v_air = Vector2::new(start[2], start[3]) - w_k;
                    let a = Vector2::new(state[2] - start[2], state[3] - start[3]) / period;
                    self.plant.aerodynamic_power(v_air, &cmd.input, a)
                } else {
                    None
                },
            };
            metrics.step(&record);
            if keep_records {
                records.push(record);
            }
            taken += 1;
            stop |= observer.step(&record) == ControlFlow::Break(());
            if self.policy.finished(Vector2::new(state[0], state[1])) {
                reached_end = true;
                break;
            }
            if stop {
                error = Some(ScenarioError::Stopped {
                    step: k as usize,
                    time_s: (k + 1) as f64 * period,
                });
                break;
            }
        }
        let final_time = taken as f64 * period;
        let metrics: Metrics = Metrics {
            within_beat: last_start.map(|t| WithinBeat::of(t, &last_beat)),
            ..metrics.finish(&state, final_time)
        };
        Run {
            metrics,
            flight: Flight {
                records,
                steps: taken,
                final_state: state,
                final_time,
                reached_end,
                error,
            },
        }
    }
}
