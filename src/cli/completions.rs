//! `tribo completions SHELL`: a completion script on standard output, e.g.
//! `tribo completions bash > ~/.local/share/bash-completion/completions/tribo`.

use super::args::{Cli, CompletionsArgs};
use crate::error::Result;
use clap::CommandFactory;

pub fn run(a: &CompletionsArgs) -> Result<()> {
    let mut buf = Vec::new();
    clap_complete::generate(a.shell, &mut Cli::command(), "tribo", &mut buf);
    super::write_output(None, &buf)
}
