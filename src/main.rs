fn main() {
    std::process::exit(tribo::cli::main());
}
