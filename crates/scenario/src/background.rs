//! An [`Observer`] run on a thread of its own: the flight hands its records and substeps
//! over a channel and goes on integrating while the observer (typically the CSV writers
//! of `vinsect run`) formats and writes them on the other core.
//!
//! What the observer sees is exactly what it would see on the flight's thread: the same
//! records and substeps, in the same order. One thing differs: when the observer asks to
//! stop (`ControlFlow::Break`, e.g. on an I/O error), the flight learns it when it next
//! hands over a batch, so it may fly further before it stops: at most the queued batches
//! and two more, (`QUEUE` + 2) × `BATCH` events (the flight's error is then
//! [`ScenarioError::Stopped`](crate::ScenarioError) as before).

use std::ops::ControlFlow;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

use crate::sim::{Observer, Record, Substep};

/// Events handed over at once: a step of the averaged flight is ≈ 20 µs and a resolved
/// substep ≈ 0.5 µs, so a batch is a few milliseconds of flight at most, and the channel
/// costs one synchronisation per batch rather than per event.
const BATCH: usize = 256;

/// Batches in flight before the flight waits for the observer.
const QUEUE: usize = 16;

enum Event {
    Step(Record),
    Substep(Substep),
}

/// Runs `flight` with an observer that forwards every event to `observer` on a scoped
/// thread, and returns `flight`'s result with the observer (after it has seen every event
/// that was handed over). With `substeps` false only the steps are forwarded (for an
/// observer that ignores [`Observer::substep`], whose default does nothing).
///
/// # Panics
/// If the observer panics, the panic is resumed on the caller's thread.
pub fn observe_on_thread<O, R>(
    mut observer: O,
    substeps: bool,
    flight: impl FnOnce(&mut dyn Observer) -> R,
) -> (R, O)
where
    O: Observer + Send,
{
    std::thread::scope(|scope| {
        let (tx, rx) = sync_channel::<Vec<Event>>(QUEUE);
        let worker = scope.spawn(move || {
            drain(&mut observer, &rx);
            observer
        });
        let mut front = Front {
            tx: Some(tx),
            batch: Vec::with_capacity(BATCH),
            substeps,
        };
        let result = flight(&mut front);
        // The last, partial batch (a stopped observer has already stopped the flight).
        let _ = front.flush();
        drop(front);
        match worker.join() {
            Ok(observer) => (result, observer),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

/// The observer's side: every event in order until the flight ends or the observer stops
/// (then the receiver is dropped, and the flight's next hand-over fails).
fn drain<O: Observer>(observer: &mut O, rx: &Receiver<Vec<Event>>) {
    for batch in rx {
        for event in &batch {
            let flow = match event {
                Event::Step(r) => observer.step(r),
                Event::Substep(s) => observer.substep(s),
            };
            if flow.is_break() {
                return;
            }
        }
    }
}

/// The flight's side: collects events into batches and sends them.
struct Front {
    /// `None` once the observer has stopped.
    tx: Option<SyncSender<Vec<Event>>>,
    batch: Vec<Event>,
    /// Whether substeps are forwarded.
    substeps: bool,
}

impl Front {
    fn push(&mut self, event: Event) -> ControlFlow<()> {
        self.batch.push(event);
        if self.batch.len() >= BATCH {
            self.flush()
        } else {
            ControlFlow::Continue(())
        }
    }

    fn flush(&mut self) -> ControlFlow<()> {
        let Some(tx) = &self.tx else {
            return ControlFlow::Break(());
        };
        if self.batch.is_empty() {
            return ControlFlow::Continue(());
        }
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        if tx.send(batch).is_err() {
            self.tx = None;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }
}

impl Observer for Front {
    fn step(&mut self, record: &Record) -> ControlFlow<()> {
        self.push(Event::Step(*record))
    }

    fn substep(&mut self, substep: &Substep) -> ControlFlow<()> {
        if self.substeps {
            self.push(Event::Substep(*substep))
        } else {
            ControlFlow::Continue(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimMode;
    use crate::{Simulation, presets};

    /// Records every event it sees; stops after `stop_after` steps if given.
    #[derive(Default)]
    struct Log {
        steps: Vec<Record>,
        substeps: Vec<Substep>,
        stop_after: Option<usize>,
    }

    impl Observer for Log {
        fn step(&mut self, record: &Record) -> ControlFlow<()> {
            self.steps.push(*record);
            match self.stop_after {
                Some(n) if self.steps.len() >= n => ControlFlow::Break(()),
                _ => ControlFlow::Continue(()),
            }
        }

        fn substep(&mut self, substep: &Substep) -> ControlFlow<()> {
            self.substeps.push(*substep);
            ControlFlow::Continue(())
        }
    }

    fn short(mode: SimMode) -> Simulation {
        let mut config = presets::load("paper-point-to-point").unwrap();
        config.sim.duration_s = Some(1.5);
        config.sim.mode = mode;
        Simulation::new(&config).unwrap()
    }

    #[test]
    fn the_thread_sees_what_the_flight_thread_would() {
        for mode in [SimMode::Averaged, SimMode::Resolved] {
            let mut here = Log::default();
            let direct = short(mode).run_observed(&mut here, true);
            let mut sim = short(mode);
            let (run, there) =
                observe_on_thread(Log::default(), true, |obs| sim.run_observed(obs, true));
            assert_eq!(there.steps, here.steps, "{mode:?}");
            assert_eq!(there.substeps, here.substeps, "{mode:?}");
            assert_eq!(run.flight.records, direct.flight.records);
            assert!(run.flight.error.is_none());
            // More steps than one batch, so the hand-over of full batches is exercised.
            assert!(here.steps.len() + here.substeps.len() > BATCH, "{mode:?}");
            let mut sim = short(mode);
            let (_, steps_only) =
                observe_on_thread(Log::default(), false, |obs| sim.run_observed(obs, false));
            assert_eq!(steps_only.steps, here.steps, "{mode:?}");
            assert!(steps_only.substeps.is_empty(), "{mode:?}");
        }
    }

    #[test]
    fn an_observer_that_stops_stops_the_flight() {
        let mut config = presets::load("paper-point-to-point").unwrap();
        config.sim.duration_s = Some(1.0);
        config.sim.mode = SimMode::Resolved;
        let mut sim = Simulation::new(&config).unwrap();
        let log = Log {
            stop_after: Some(3),
            ..Log::default()
        };
        let (run, log) = observe_on_thread(log, true, |obs| sim.run_observed(obs, false));
        assert_eq!(log.steps.len(), 3);
        assert!(
            run.flight.error.is_some(),
            "the flight must report the stop"
        );
        // The flight runs at most the queue and two batches ahead of the observer (a beat
        // is 64 substeps and a step), whatever the scheduling: far short of the 202 beats.
        let ahead = (QUEUE + 2) * BATCH / 65 + 1;
        assert!(
            run.flight.steps <= 3 + ahead,
            "{} beats, more than 3 + {ahead}",
            run.flight.steps
        );
    }
}
