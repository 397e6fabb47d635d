//! The `tractrix` command-line planner.

mod cli;

fn main() {
    std::process::exit(cli::main());
}
