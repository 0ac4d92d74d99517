//! `vinsect wingbeat`: the instantaneous force of one wing over one beat
//! (docs/model.md §3, §9.2).

use std::path::PathBuf;

use clap::Args;
use nalgebra::Vector2;
use vinsect_scenario::wingbeat::{self, trace_csv, trace_json};

use crate::commands::{ConditionArgs, load_config};
use crate::error::CliError;
use crate::output::{outln, print_json, write_stdout};
use vinsect_scenario::folder::{Outputs, SetKind, Staging};

/// Largest accepted `--samples` (a guard against typos).
const MAX_SAMPLES: usize = 1_000_000;

/// The instantaneous force of one wing over one wing beat, at the N_τ midpoint instants
/// of the cycle average (their mean is `vinsect forces` at the same condition), with zero
/// body acceleration.
///
/// With --out DIR, writes DIR/wingbeat.csv (the midpoint samples), DIR/wingbeat.json and,
/// with --samples, DIR/wingbeat_resampled.csv; `vinsect plot DIR` draws them.
#[derive(Debug, Args)]
pub struct WingbeatArgs {
    #[command(flatten)]
    pub at: ConditionArgs,
    /// Also resample the beat at N equally spaced midpoints (i + ½)T/N (for smooth
    /// figures); --csv then prints these.
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Print a JSON object: `samples` (objects with the CSV's keys), `mean_p_n`,
    /// `mean_h_n`, the lift and drag split, the stroke reversals.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print the trace as CSV (header tau_over_period,phi_w_deg,alpha_deg,
    /// alpha_effective_deg,p_n,h_n,p_added_mass_n,h_added_mass_n).
    #[arg(long)]
    pub csv: bool,
    /// Output folder for wingbeat.csv and wingbeat.json.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `vinsect wingbeat`.
pub fn wingbeat(args: &WingbeatArgs) -> Result<(), CliError> {
    args.at.check()?;
    if let Some(dir) = &args.out {
        Outputs::WingBeat.check(dir, "--out")?;
    }
    if let Some(n) = args.samples
        && !(1..=MAX_SAMPLES).contains(&n)
    {
        return Err(CliError::Input(format!(
            "invalid value for --samples: {n} (accepted: a whole number in [1, {MAX_SAMPLES}])"
        )));
    }
    let config = load_config(args.at.config.as_ref())?;
    let t = wingbeat::trace(
        &config,
        args.at.theta_deg,
        args.at.phi_deg,
        Vector2::new(args.at.vx, args.at.vy),
        args.samples,
    )?;
    // As `vinsect forces`: a force that is not finite is the model's failure (exit 3), and
    // nothing is published. α_e may be NaN (no strip moves), the forces may not.
    let all = t
        .samples
        .iter()
        .chain(t.resampled.iter().flat_map(|(r, _)| r));
    if let Some(bad) = all
        .map(|s| [s.p_n, s.h_n, s.p_added_mass_n, s.h_added_mass_n])
        .chain([[t.mean_p_n, t.mean_h_n, 0.0, 0.0]])
        .find(|f| !f.iter().all(|x| x.is_finite()))
    {
        return Err(CliError::Model(format!(
            "the force at theta = {} deg, phi = {} deg, v = ({}, {}) m/s is not finite over the beat: P = {:?} N, H = {:?} N",
            args.at.theta_deg, args.at.phi_deg, args.at.vx, args.at.vy, bad[0], bad[1]
        )));
    }
    let json = trace_json(&t);
    if let Some(dir) = &args.out {
        let text = format!(
            "{}\n",
            serde_json::to_string_pretty(&json).expect("JSON serialises")
        );
        let mut files = vec![
            ("wingbeat.csv", trace_csv(&t.samples)),
            ("wingbeat.json", text),
        ];
        if let Some((resampled, _)) = &t.resampled {
            files.push(("wingbeat_resampled.csv", trace_csv(resampled)));
        }
        // Published as one set, as a run's files (crate::folder).
        let set = Staging::new(dir, "--out")?;
        for (name, text) in &files {
            set.write(name, text)?;
        }
        set.publish(SetKind::WingBeat)?;
    }
    if args.json {
        print_json(&json)?;
    } else if args.csv {
        let rows = t.resampled.as_ref().map_or(&t.samples, |(r, _)| r);
        write_stdout(format_args!("{}", trace_csv(rows)))?;
    } else {
        outln!(
            "one wing beat of one wing (zero body acceleration): theta = {} deg, phi = {} deg, v = ({}, {}) m/s, T = {:.6e} s",
            args.at.theta_deg,
            args.at.phi_deg,
            args.at.vx,
            args.at.vy,
            t.period_s
        )?;
        outln!(
            "  {:>8} {:>9} {:>8} {:>8} {:>13} {:>13} {:>13}",
            "tau/T",
            "phi_w",
            "alpha",
            "alpha_e",
            "P (N)",
            "H (N)",
            "H added (N)"
        )?;
        let step = (t.samples.len() / 16).max(1);
        for s in t.samples.iter().step_by(step) {
            outln!(
                "  {:>8.4} {:>9.3} {:>8.3} {:>8.3} {:>13.5e} {:>13.5e} {:>13.5e}",
                s.tau_over_period,
                s.phi_w_deg,
                s.alpha_deg,
                s.alpha_effective_deg,
                s.p_n,
                s.h_n,
                s.h_added_mass_n
            )?;
        }
        outln!(
            "  mean over the {} midpoint samples: P = {:.6e} N, H = {:.6e} N (= vinsect forces)",
            t.samples.len(),
            t.mean_p_n,
            t.mean_h_n
        )?;
        if let Some(dir) = &args.out {
            outln!(
                "  outputs: {}/{{wingbeat.csv, wingbeat.json}}",
                dir.display()
            )?;
        }
    }
    Ok(())
}
