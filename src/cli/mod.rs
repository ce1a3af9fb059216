//! The command line: flags parsed into a validated form before any work, errors printed once here
//! with the contract's exit code.
//!
//! Exit codes: 0 success; 1 only where the user asked for a verdict (`tribo compare` found a
//! regression, `tribo analyse --fail-above` saw a threshold exceeded); 2 bad input; 3 no solution
//! at some sample (`tribo sweep`: some case had none, after every row is written).

mod analyse;
mod args;
mod bench;
mod check;
mod compare;
mod completions;
mod diagnostic;
mod progress;
mod scenario;
mod schema;
mod sweep;

pub use args::Cli;

use crate::error::Error;
use clap::Parser;
use std::io::{IsTerminal, Write};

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
        args::Command::Check(c) => check::run(&c).map(|()| 0),
        args::Command::Compare(c) => compare::run(&c),
        args::Command::Sweep(s) => sweep::run(&s),
        args::Command::Schema(s) => schema::run(&s).map(|()| 0),
        args::Command::Completions(c) => completions::run(&c).map(|()| 0),
        args::Command::Bench(b) => bench::run(&b).map(|()| 0),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            report_error(&e);
            e.exit_code()
        }
    }
}

/// Prints an error on standard error: on a terminal, an input error with a position shows the
/// source line with the span marked (miette); otherwise the first line is exactly
/// `file:line:col: message`, which scripts rely on.
fn report_error(e: &Error) {
    if std::io::stderr().is_terminal() {
        if let Some(d) = diagnostic::InputDiagnostic::of(e) {
            eprint!("{}", d.render_terminal());
            return;
        }
    }
    match e {
        Error::Input { pos: Some(_), .. } => eprintln!("{e}"),
        Error::NoSolution { .. } => eprintln!("no solution: {e}"),
        _ => eprintln!("error: {e}"),
    }
}

/// Writes `buf` to FILE or to standard output (a closed pipe is not an error).
fn write_output(path: Option<&std::path::Path>, buf: &[u8]) -> crate::Result<()> {
    match path {
        Some(path) => std::fs::write(path, buf)
            .map_err(|e| Error::Io(format!("cannot write {}: {e}", path.display()))),
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(buf).and_then(|_| out.flush()).or_else(|e| {
                if e.kind() == std::io::ErrorKind::BrokenPipe {
                    Ok(())
                } else {
                    Err(Error::Io(e.to_string()))
                }
            })
        }
    }
}
