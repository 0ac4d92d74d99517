//! Outputs of the within-stroke mode (docs/model.md §9.2): `trajectory_substeps.csv`, one
//! row per integrator step (issue contract: the header is stable).

use std::io::Write;
use std::ops::ControlFlow;

use serde::Serialize;

use crate::sim::{Observer, Record, Substep};

/// The exact header of `trajectory_substeps.csv`.
pub const SUBSTEPS_HEADER: &str = "t_s,x_m,y_m,vx_m_s,vy_m_s,p_n,h_n,phi_w_deg,alpha_prime_deg";

#[derive(Serialize)]
struct Row {
    t_s: f64,
    x_m: f64,
    y_m: f64,
    vx_m_s: f64,
    vy_m_s: f64,
    p_n: f64,
    h_n: f64,
    phi_w_deg: f64,
    alpha_prime_deg: f64,
}

impl From<&Substep> for Row {
    fn from(s: &Substep) -> Self {
        Row {
            t_s: s.t,
            x_m: s.state[0],
            y_m: s.state[1],
            vx_m_s: s.state[2],
            vy_m_s: s.state[3],
            p_n: s.force.x,
            h_n: s.force.y,
            phi_w_deg: s.flap.to_degrees(),
            alpha_prime_deg: s.feather.to_degrees(),
        }
    }
}

/// Writes `trajectory_substeps.csv` row by row as a resolved flight is flown: an
/// [`Observer`] of the loop's substeps (the beats' records pass through to `inner`). An
/// I/O error stops the flight and is kept for [`SubstepWriter::finish`].
pub struct SubstepWriter<'a, W: Write> {
    csv: csv::Writer<W>,
    error: Option<csv::Error>,
    inner: &'a mut (dyn Observer + Send),
}

impl<'a, W: Write> SubstepWriter<'a, W> {
    /// A writer of `trajectory_substeps.csv` into `out`, its header written, showing the
    /// beats' records to `inner`.
    pub fn new(out: W, inner: &'a mut (dyn Observer + Send)) -> Result<Self, csv::Error> {
        let mut csv = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(out);
        csv.write_record(SUBSTEPS_HEADER.split(','))?;
        Ok(Self {
            csv,
            error: None,
            inner,
        })
    }

    /// Flushes and returns the output, or the first error met.
    pub fn finish(self) -> Result<W, csv::Error> {
        if let Some(e) = self.error {
            return Err(e);
        }
        self.csv.into_inner().map_err(|e| e.into_error().into())
    }
}

impl<W: Write> Observer for SubstepWriter<'_, W> {
    fn step(&mut self, record: &Record) -> ControlFlow<()> {
        self.inner.step(record)
    }

    fn substep(&mut self, substep: &Substep) -> ControlFlow<()> {
        match self.csv.serialize(Row::from(substep)) {
            Ok(()) => self.inner.substep(substep),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }
}

/// `trajectory_substeps.csv` of `substeps` as text: the bytes [`SubstepWriter`] streams
/// for the same substeps (for a flight kept in memory, as the Python package keeps it).
pub fn substeps_csv(substeps: &[Substep]) -> String {
    const MEMORY: &str = "writing CSV to memory cannot fail";
    let mut beats = ();
    let mut w = SubstepWriter::new(Vec::new(), &mut beats).expect(MEMORY);
    for s in substeps {
        let _ = w.substep(s);
    }
    let bytes = w.finish().expect(MEMORY);
    String::from_utf8(bytes).expect("CSV of numbers is UTF-8")
}

/// Collects every substep of a flight (for analyses and tests).
#[derive(Debug, Default)]
pub struct SubstepRecorder {
    /// The substeps, in order.
    pub substeps: Vec<Substep>,
}

impl Observer for SubstepRecorder {
    fn step(&mut self, _: &Record) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }

    fn substep(&mut self, substep: &Substep) -> ControlFlow<()> {
        self.substeps.push(*substep);
        ControlFlow::Continue(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimMode;
    use crate::{Simulation, presets};

    /// A flight kept in memory writes the bytes the streaming writer wrote, one row per
    /// integrator step: the Python package's `Run.save` depends on it.
    #[test]
    fn substeps_csv_is_the_streamed_file() {
        let mut c = presets::load(presets::DEFAULT_PRESET).unwrap();
        c.sim.mode = SimMode::Resolved;
        c.sim.duration_s = Some(0.02);
        let mut sim = Simulation::new(&c).unwrap();
        let mut beats = ();
        let mut streamed = SubstepWriter::new(Vec::new(), &mut beats).unwrap();
        let run = sim.run_observed(&mut streamed, false);
        assert!(run.flight.error.is_none());
        let streamed = String::from_utf8(streamed.finish().unwrap()).unwrap();
        let mut recorder = SubstepRecorder::default();
        sim.run_observed(&mut recorder, false);
        let per_beat = c.aero.n_tau;
        assert_eq!(recorder.substeps.len(), run.flight.steps * per_beat);
        assert!(recorder.substeps.len() > per_beat, "more than one beat");
        let text = substeps_csv(&recorder.substeps);
        assert_eq!(text, streamed);
        assert_eq!(text.lines().count(), recorder.substeps.len() + 1);
        assert_eq!(text.lines().next(), Some(SUBSTEPS_HEADER));
    }
}
