//! The `faac` command line.
//!
//! Every subcommand lives in its own module under `cli/`, with its clap arguments and its `run`
//! function; this file only dispatches. With no subcommand, `faac` runs the main job.
//!
//! Nothing here prints with `print!` or `eprint!`, which panic on a closed pipe: the terminal is
//! written through `faac_cli::console`, and a closed pipe ends the command quietly with status
//! 141.

#![cfg_attr(not(test), deny(clippy::print_stdout, clippy::print_stderr))]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Fuzzy adaptive admittance control: rules compiler, simulator, study and UR driver.
#[derive(Debug, Parser)]
#[command(name = "faac", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Check a .fz, FLL or FIS file: print every diagnostic (exit 1 on error) or a summary of its maps.
    Check(cli::check::Args),
    /// Print a map's outputs over an N×N grid of two of its inputs as CSV (the others held).
    Surface(cli::surface::Args),
    /// Print the Rust code the code generator makes of a .fz, FLL or FIS file, or (--c-lib DIR) write a C library of any .fz, FLL or FIS systems.
    Emit(cli::emit::Args),
    /// Export the maps of a .fz, FLL or FIS file to fuzzylite's FLL or MATLAB's FIS, one file per map.
    Export(cli::export::Args),
    /// Import a fuzzylite FLL or MATLAB FIS file as a readable .fz file.
    Import(cli::import::Args),
    /// Evaluate a map over a table (.fld or CSV, a file or stdin), writing the table with the outputs computed.
    Eval(cli::eval::Args),
    /// Draw a map's terms and its surface as PNG and SVG.
    Plot(cli::plot::Args),
    /// Run the comparative simulation study and write the report.
    Study(cli::study::Args),
    /// Serve a simulated UR robot (RTDE, script port, dashboard) on loopback.
    VirtualRobot(cli::virtual_robot::Args),
    /// Run the controller on a UR robot (or a virtual one) from a TOML config.
    Run(cli::run::Args),
    /// Re-run a controller open loop over a recorded run's forces and poses; compare its commands.
    Replay(cli::replay::Args),
    /// Write a run's report (report.md and a self-contained report.html) into its folder.
    Report(cli::report::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => cli::study::run_default(),
        Some(Command::Check(args)) => cli::check::run(args),
        Some(Command::Surface(args)) => cli::surface::run(args),
        Some(Command::Emit(args)) => cli::emit::run(args),
        Some(Command::Export(args)) => cli::export::run(args),
        Some(Command::Import(args)) => cli::import::run(args),
        Some(Command::Eval(args)) => cli::eval::run(args),
        Some(Command::Plot(args)) => cli::plot::run(args),
        Some(Command::Study(args)) => cli::study::run(args),
        Some(Command::VirtualRobot(args)) => cli::virtual_robot::run(args),
        Some(Command::Run(args)) => cli::run::run(args),
        Some(Command::Replay(args)) => cli::replay::run(args),
        Some(Command::Report(args)) => cli::report::run(args),
    };
    match result {
        Ok(code) => code,
        Err(err) if faac_cli::console::is_closed(&err) => {
            ExitCode::from(faac_cli::console::CLOSED_PIPE_STATUS)
        }
        Err(err) => match faac_cli::stderrln!("error: {err:#}") {
            Err(faac_cli::console::ConsoleError::Closed(_)) => {
                ExitCode::from(faac_cli::console::CLOSED_PIPE_STATUS)
            }
            _ => ExitCode::from(2),
        },
    }
}
