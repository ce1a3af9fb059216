//! The `tribo` binary: everything is in the library; see [`tribo::cli`].

fn main() {
    std::process::exit(tribo::cli::main());
}
