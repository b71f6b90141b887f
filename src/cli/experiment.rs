//! `declutter experiment` (a sweep of generated scenes × planners, in parallel, resumable,
//! shardable) and `declutter merge` (shards into one run), both ending with the Table II
//! summary.

use super::output::write_atomic;
use super::run::load_config;
use super::InputError;
use anyhow::Result;
use declutter_geom::{Preset, ShapeFamily};
use declutter_lab::arena::ArenaExperiment;
use declutter_lab::{FailureRecordings, Spec, Summary};
use declutter_plan::PlannerKind;
use declutter_sim::Motion;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Obstacles per generated scene.
    #[arg(long, default_value_t = 9)]
    obstacles: usize,
    /// Seeds `A..B` (B excluded).
    #[arg(long, value_parser = parse_seeds, default_value = "0..100")]
    seeds: (u64, u64),
    /// Scene preset: `paper` (Table IIa's density: the target at the back of a shelf) or
    /// `ring` (clutter grown around a target near the centre of a 0.5 m table).
    #[arg(long, value_parser = super::gen::parse_preset, default_value = "paper")]
    preset: Preset,
    /// Object shapes: `discs` (the paper's), `boxes`, `polygons` or `mixed`, as
    /// `declutter gen --shapes` makes them (`--replan` takes discs only so far).
    #[arg(long, value_parser = super::gen::parse_shapes, default_value = "discs")]
    shapes: ShapeFamily,
    /// Planners, comma-separated, or `all`.
    #[arg(long, value_parser = parse_planners, default_value = "all")]
    planners: Planners,
    /// How the gripper moves: `routed` (default) or `paper`.
    #[arg(long, value_parser = super::run::parse_motion)]
    motion: Option<Motion>,
    /// Run the planner again after each relocation.
    #[arg(long)]
    replan: bool,
    /// Simulation config overrides (JSON, or TOML if the name ends in .toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output directory (created; an existing one from the same arguments is resumed).
    #[arg(long, default_value = "experiment")]
    out: PathBuf,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only the K-th of N consecutive slices of the seeds (`K/N`, 1-based).
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(u64, u64)>,
    /// Record every failed episode, and every one with more collisions than
    /// `--mcap-collisions-over`, to this directory.
    #[arg(long)]
    mcap_failures: Option<PathBuf>,
    /// Exit with code 3 if any episode failed to retrieve the target (after writing every
    /// file and printing the summary), for CI.
    #[arg(long)]
    strict: bool,
    /// Measure each plan's wall time into the `plan_time_us` column (rows then differ from
    /// run to run in that column only).
    #[arg(long)]
    time_plans: bool,
    /// With `--mcap-failures`: also record episodes with more collisions than this.
    #[arg(long, default_value_t = 0)]
    mcap_collisions_over: usize,
    /// `--live`, `--rate`, `--linger`: after the sweep, serve its episodes one at a time
    /// (re-simulated, so the same episodes), each announced on `/episode`.
    #[cfg(feature = "live")]
    #[command(flatten)]
    live: super::live::LiveArgs,
    /// Also write the experiment as an OMPL benchmark log (for `ompl_benchmark_statistics.py`
    /// and Planner Arena; `declutter export --sqlite` writes the database directly).
    #[arg(long, value_name = "FILE")]
    ompl_log: Option<PathBuf>,
}

/// The planners of `--planners`.
#[derive(Debug, Clone)]
struct Planners(Vec<PlannerKind>);

fn parse_planners(s: &str) -> std::result::Result<Planners, String> {
    if s == "all" {
        return Ok(Planners(PlannerKind::ALL.to_vec()));
    }
    let mut out = Vec::new();
    for name in s.split(',') {
        let k = name
            .trim()
            .parse::<PlannerKind>()
            .map_err(|e| e.to_string())?;
        if out.contains(&k) {
            return Err(format!("{} is named twice", k.name()));
        }
        out.push(k);
    }
    Ok(Planners(out))
}

fn parse_seeds(s: &str) -> std::result::Result<(u64, u64), String> {
    let bad = || format!("expected A..B with A < B (e.g. 0..1000), got '{s}'");
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let (a, b): (u64, u64) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
    if a >= b {
        return Err(bad());
    }
    Ok((a, b))
}

fn parse_shard(s: &str) -> std::result::Result<(u64, u64), String> {
    let bad = || format!("expected K/N with 1 <= K <= N (e.g. 2/8), got '{s}'");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (u64, u64) = (k.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// A lab error as the CLI reports it: the user's arguments or directories are exit 2.
fn lab_error(e: declutter_lab::Error) -> anyhow::Error {
    match e {
        declutter_lab::Error::Episode { .. } | declutter_lab::Error::BadRow { .. } => e.into(),
        other => InputError(other.to_string()).into(),
    }
}

pub fn run(a: Args) -> Result<()> {
    let mut config = load_config(a.config.as_deref())?;
    if let Some(m) = a.motion {
        config.motion = m;
    }
    config.replan |= a.replan;
    let spec = Spec {
        preset: a.preset,
        shapes: a.shapes,
        obstacles: a.obstacles,
        seed_start: a.seeds.0,
        seed_end: a.seeds.1,
        planners: a.planners.0,
        config,
        shard: a.shard,
        time_plans: a.time_plans,
    };
    spec.validate().map_err(lab_error)?;
    let jobs = a.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    if jobs == 0 {
        return Err(InputError("--jobs must be at least 1".into()).into());
    }
    let failures = a.mcap_failures.map(|dir| FailureRecordings {
        dir,
        collisions_over: a.mcap_collisions_over,
    });
    let bar = progress_bar(spec.episodes());
    let progress = |done: usize, total: usize| {
        if let Some(b) = &bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    };
    let out =
        declutter_lab::run(&spec, &a.out, jobs, failures.as_ref(), &progress).map_err(lab_error)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    report(&out.summary, out.episodes, &a.out)?;
    #[cfg(feature = "live")]
    if let Some(addr) = &a.live.live {
        stream_live(&spec, addr, a.live.rate, a.live.linger)?;
    }
    if let Some(path) = &a.ompl_log {
        let e = ArenaExperiment::load(&a.out).map_err(lab_error)?;
        write_atomic(path, e.ompl_log().as_bytes())?;
    }
    let failed: usize = out
        .summary
        .planners
        .iter()
        .map(|p| p.failures.values().sum::<usize>())
        .sum();
    super::strict_check(a.strict, failed, out.episodes)
}

/// Serve the sweep's episodes live, one at a time in the rows' order (seed, then planner).
#[cfg(feature = "live")]
fn stream_live(spec: &Spec, addr: &str, rate: super::live::Rate, linger: f64) -> Result<()> {
    use declutter_plan::Planner;
    let mut live = super::live::Live::start(addr, rate)?;
    let total = spec.episodes();
    let mut index = 0;
    for seed in spec.seeds() {
        let scene = spec.scene(seed).map_err(lab_error)?;
        for &k in &spec.planners {
            index += 1;
            let Ok(plan) = k.plan(&scene) else { continue };
            let opts = declutter_record::RecordOptions {
                seed: Some(seed),
                ..declutter_record::RecordOptions::default()
            };
            let bytes = super::live::recorded(&scene, &plan, &spec.config, opts)?;
            let label = super::live::Label {
                scene: scene.name().to_string(),
                seed: Some(seed),
                planner: k.name().to_string(),
            };
            live.stream(&label, index, total, &bytes)?;
        }
    }
    live.finish(linger);
    Ok(())
}

/// A progress bar on a terminal (episodes per second and time left); none otherwise.
fn progress_bar(total: usize) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::new(total as u64);
    b.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} episodes  {per_sec}  ETA {eta}  ({elapsed})",
        )
        .expect("a valid template"),
    );
    Some(b)
}

/// Write `summary.json` and `summary.md` into `dir` and print the Markdown.
fn report(summary: &Summary, episodes: usize, dir: &Path) -> Result<()> {
    let json = serde_json::to_string_pretty(&summary)? + "\n";
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    let md = summary.markdown();
    write_atomic(&dir.join("summary.md"), md.as_bytes())?;
    let plots = declutter_viz::to_text(&declutter_viz::experiment_plots(
        &super::charts::histograms(summary),
    ));
    write_atomic(&dir.join("plots.svg"), plots.as_bytes())?;
    outln!(
        "{episodes} episodes -> {}/episodes.csv, episodes.jsonl, summary.json, summary.md, plots.svg",
        dir.display()
    )?;
    out!("{md}")?;
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard directories (each made by `experiment --shard K/N`).
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// Output directory for the merged run.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// Experiment or shard directories (each made by `experiment`); shards of one sweep
    /// become one experiment.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Write them as one Planner Arena database (the schema `ompl_benchmark_statistics.py`
    /// makes from OMPL benchmark logs), whole or not at all.
    #[arg(long, value_name = "FILE")]
    sqlite: PathBuf,
}

pub fn export(a: ExportArgs) -> Result<()> {
    let experiments = ArenaExperiment::load_all(&a.dirs).map_err(lab_error)?;
    declutter_lab::arena::write_sqlite(&experiments, &a.sqlite).map_err(lab_error)?;
    let runs: usize = experiments.iter().map(|e| e.rows.len()).sum();
    outln!(
        "{} experiments, {runs} runs -> {}",
        experiments.len(),
        a.sqlite.display()
    )?;
    Ok(())
}

pub fn merge(a: MergeArgs) -> Result<()> {
    let shards: Vec<&Path> = a.shards.iter().map(PathBuf::as_path).collect();
    let merged = declutter_lab::merge(&shards, &a.out).map_err(lab_error)?;
    report(&merged.summary, merged.episodes, &a.out)
}
