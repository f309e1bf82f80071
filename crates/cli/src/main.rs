//! The `vdamp` command line: simulate bump crossings, check logs for worn dampers, explore the fleet, study
//! the model's sensitivity.
//!
//! Data goes to stdout, messages to stderr. Exit codes: see [`error`].

mod check;
mod error;
mod fleet;
mod input;
mod plot;
mod sensitivity;
mod simulate;
mod sweep;
mod validate;
mod watch;

use std::io::Write as _;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// vdamp tells from one slow drive over a speed bump whether a car's shock absorbers are worn.
///
/// Exit codes: 0 success (check: every axle passes), 1 check: an axle fails, 2 bad input or a log that
/// cannot be judged, 3 output could not be written.
#[derive(Debug, Parser)]
#[command(name = "vdamp", version, about, long_about = None, propagate_version = true)]
struct Cli {
    /// No messages on stderr (errors excepted).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate one bump crossing with the five-mass model and write the box's log (vdamp-log-1).
    Simulate(simulate::SimulateArgs),
    /// Judge the shock absorbers of logged bump crossings (exit 0 all pass, 1 an axle fails, 2 refused).
    Check(check::CheckArgs),
    /// Judge cars from a live stream (stdin, a pipe, a growing file), each the moment its crossing is
    /// complete; a new car starts at a comment line or a repeated header after data rows (exit codes as check).
    Watch(watch::WatchArgs),
    /// Judge every log of a labelled set (e.g. from `simulate --random`) and report the confusion matrix,
    /// per-axle specificity and sensitivity, accuracy and refusals (exit 0 when the report was made).
    Validate(validate::ValidateArgs),
    /// The fleet's parameter space: distributions and the top-N parameter sets with estimated figures.
    Fleet(fleet::FleetArgs),
    /// Simulate the fleet's most common parameter sets intact and worn, and derive the limit values.
    Sweep(sweep::SweepArgs),
    /// The paper's elementary effect analysis: each parameter ±10 %, effect on the ESD maxima and K.
    Sensitivity(sensitivity::SensitivityArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { error::EXIT_INPUT } else { error::EXIT_OK };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let result = match &cli.command {
        Command::Check(args) => check::run(args, cli.quiet, &mut out).map(ExitCode::from),
        Command::Watch(args) => watch::run(args, cli.quiet, &mut out).map(ExitCode::from),
        Command::Sweep(args) => sweep::run(args, cli.quiet, &mut out).map(|()| ExitCode::SUCCESS),
        Command::Simulate(args) => simulate::run(args, cli.quiet, &mut out).map(|()| ExitCode::SUCCESS),
        Command::Validate(args) => validate::run(args, cli.quiet, &mut out).map(ExitCode::from),
        Command::Sensitivity(args) => sensitivity::run(args, cli.quiet, &mut out).map(|()| ExitCode::SUCCESS),
        Command::Fleet(args) => fleet::run(args, &mut out).map(|()| ExitCode::SUCCESS).map_err(|e| {
            let code = if e.exit_code() == 2 { error::EXIT_INPUT } else { error::EXIT_OUTPUT };
            error::CliError { message: e.to_string(), code }
        }),
    };
    let _ = out.flush();
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}
