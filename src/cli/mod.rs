//! The command line: the clap definitions here, each command's work in its own file
//! (`merge` in `experiment.rs`, `sweep-planner` in `render.rs`).
//!
//! Everything a command prints goes through [`outln!`] / [`out!`], which return the write's
//! error instead of panicking as `println!` does: a closed stdout (`declutter plan … | head`)
//! ends the command quietly with exit code 0, as `cat` ends.

/// `println!` to stdout that returns the write's [`std::io::Result`].
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)
    }};
}

/// `print!` to stdout that returns the write's [`std::io::Result`].
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)
    }};
}

mod charts;
mod experiment;
mod gen;
mod layout;
#[cfg(feature = "live")]
mod live;
mod output;
mod plan;
#[cfg(test)]
mod reference;
mod render;
mod replay;
mod run;
mod schema;
mod validate;
mod verify;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Plan the retrieval of a target from dense 2D clutter.
#[derive(Debug, Parser)]
#[command(name = "declutter", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan with one planner or all of them and print the plan.
    Plan(plan::Args),
    /// Execute plans in the Rapier tabletop and print Table II metrics.
    Run(run::Args),
    /// Summarise an MCAP recording from the file alone.
    Replay(replay::Args),
    /// Re-simulate recordings from their stored scene, plan and config and compare their
    /// state digests: exit 0 identical, 1 a recording differs, 2 one cannot be verified.
    Verify(verify::Args),
    /// Generate a dense random scene (paper Section V.B).
    Gen(gen::Args),
    /// Validate a scene file and print a one-line summary.
    Validate(validate::Args),
    /// Print the JSON Schema of the scene format.
    Schema,
    /// Print (or write) the Foxglove layout, its camera fitted to a scene's table.
    Layout(layout::Args),
    /// Sweep generated scenes × planners in the simulator (parallel, resumable, shardable)
    /// and print the Table II summary with 95 % intervals.
    Experiment(experiment::Args),
    /// Merge the shard directories of one experiment into the files a single run writes.
    Merge(experiment::MergeArgs),
    /// Export experiment directories as one Planner Arena (OMPL benchmark) SQLite database.
    Export(experiment::ExportArgs),
    /// Draw a scene and its plans like the paper's Fig. 2 (SVG, to scale).
    Render(render::Args),
    /// Time every planner on generated scenes of growing size; CSV and a log-log plot
    /// against the paper's Table I (Fig. 3).
    SweepPlanner(render::SweepArgs),
}

/// An error caused by the user's input (exit code 2), as opposed to a failure (exit 1).
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// With `--strict`, episodes that did not retrieve the target (exit code 3): everything
/// was still written and printed.
#[derive(Debug)]
pub struct EpisodesFailed {
    /// Failed episodes.
    pub failed: usize,
    /// Episodes run.
    pub total: usize,
}

impl std::fmt::Display for EpisodesFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "--strict: {} of {} episodes failed to retrieve the target",
            self.failed, self.total
        )
    }
}

impl std::error::Error for EpisodesFailed {}

/// `Ok` unless `strict` and some of `total` episodes failed.
pub fn strict_check(strict: bool, failed: usize, total: usize) -> anyhow::Result<()> {
    if strict && failed > 0 {
        return Err(EpisodesFailed { failed, total }.into());
    }
    Ok(())
}

/// Exit code for an error: 3 for failed episodes under `--strict`, 2 for bad input, 1
/// otherwise.
/// Whether `e` is stdout (or any pipe) closed by the reader: the command's output was cut
/// short by the reader's choice, not by a failure.
fn closed_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn exit_code(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<EpisodesFailed>().is_some() {
        return 3;
    }
    if e.downcast_ref::<declutter_geom::Error>().is_some()
        || e.downcast_ref::<InputError>().is_some()
    {
        2
    } else {
        1
    }
}

/// The error and its causes on one line, each cause once: errors that already print their
/// source (`cannot read FILE: CAUSE`) are not followed by the cause again.
pub(crate) fn one_line(e: &anyhow::Error) -> String {
    let mut s = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if !s.contains(&c) {
            if !s.is_empty() {
                s += ": ";
            }
            s += &c;
        }
    }
    s
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match cli.command {
        Command::Plan(a) => plan::run(a),
        Command::Run(a) => run::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Verify(a) => verify::run(a),
        Command::Gen(a) => gen::run(a),
        Command::Validate(a) => validate::run(a),
        Command::Schema => schema::run(),
        Command::Layout(a) => layout::run(a),
        Command::Experiment(a) => experiment::run(a),
        Command::Merge(a) => experiment::merge(a),
        Command::Export(a) => experiment::export(a),
        Command::Render(a) => render::run(a),
        Command::SweepPlanner(a) => render::sweep(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if closed_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(exit_code(&e))
        }
    }
}
