//! The command line: flags parsed into a validated form before any work, errors printed once here
//! with the contract's exit code.

mod analyse;
mod args;
mod check;
mod scenario;

pub use args::Cli;

use crate::error::Error;
use clap::Parser;

/// Runs the command line and returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        args::Command::Analyse(a) => analyse::run(&a),
        args::Command::Check(c) => check::run(&c),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            report_error(&e);
            e.exit_code()
        }
    }
}

fn report_error(e: &Error) {
    match e {
        Error::Input { pos: Some(_), .. } => eprintln!("{e}"),
        Error::NoSolution { .. } => eprintln!("no solution: {e}"),
        _ => eprintln!("error: {e}"),
    }
}
