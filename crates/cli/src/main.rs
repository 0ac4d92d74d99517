//! `vinsect`: the command-line simulator of a virtual fruit fly's free flight.
//!
//! Data go to stdout and files; diagnostics to stderr. Exit codes, the same for every
//! subcommand: 0 success; 2 invalid input (flags, config values, malformed files);
//! 3 the model cannot do what was asked (no hover trim, no stabilising gain, a diverging
//! flight); 4 an input/output failure (also: an output folder another process is writing).
//! A closed stdout (`vinsect hover | head -1`) ends the command quietly with code 0.

// Text goes through `output::outln!` and `output::errln!`, which never panic on a closed
// or full stream.
#![deny(clippy::print_stdout, clippy::print_stderr)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod animate;
mod commands;
mod envelope;
mod error;
mod output;
mod serve;
mod sweep;
mod wingbeat;

use output::errln;

/// Simulator of the free flight of a virtual fruit fly: a 2-D point mass with flapping
/// wings (quasi-steady blade-element aerodynamics) steered by an optimal regulator.
///
/// Angles on the command line are in degrees; everything else is SI (m, s, kg, N).
#[derive(Debug, Parser)]
#[command(name = "vinsect", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Forces(commands::ForcesArgs),
    Hover(commands::HoverArgs),
    Trim(envelope::TrimArgs),
    Envelope(envelope::EnvelopeArgs),
    Care(commands::CareArgs),
    Run(commands::RunArgs),
    Presets(commands::PresetsArgs),
    Config(commands::ConfigArgs),
    Plot(commands::PlotArgs),
    Sweep(sweep::SweepArgs),
    SweepMerge(sweep::SweepMergeArgs),
    Wingbeat(wingbeat::WingbeatArgs),
    Serve(serve::ServeArgs),
    Animate(animate::AnimateArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Forces(a) => commands::forces(&a),
        Command::Hover(a) => commands::hover(&a),
        Command::Trim(a) => envelope::trim(&a),
        Command::Envelope(a) => envelope::envelope(&a),
        Command::Care(a) => commands::care(&a),
        Command::Run(a) => commands::run(&a),
        Command::Presets(a) => commands::presets(&a),
        Command::Config(a) => commands::config(&a),
        Command::Plot(a) => commands::plot(&a),
        Command::Sweep(a) => sweep::sweep(&a),
        Command::SweepMerge(a) => sweep::sweep_merge(&a),
        Command::Wingbeat(a) => wingbeat::wingbeat(&a),
        Command::Serve(a) => serve::serve(&a),
        Command::Animate(a) => animate::animate(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // An interrupted sweep has said what it left and how to resume; a closed stdout
        // ends quietly.
        Err(e @ (error::CliError::Interrupted | error::CliError::StdoutClosed)) => {
            ExitCode::from(e.exit_code())
        }
        Err(e) => {
            errln!("error: {}", error::shorten(&e.to_string()));
            ExitCode::from(e.exit_code())
        }
    }
}
