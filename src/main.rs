//! The `declutter` command line. Exit codes: 0 success, 1 a planner or runtime failure,
//! 2 bad input (usage, scene, parameters, output path).

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
