//! `declutter render SCENE` (the paper's Fig. 2 for a scene and its plans) and
//! `declutter sweep-planner` (planning time against N, the paper's Fig. 3), as SVG.

use super::output::write_atomic;
use super::plan::Target;
use super::InputError;
use anyhow::{Context, Result};
use declutter_lab::timing::{median_min_max, time_planners, timings_csv, Series, DEFAULT_SIZES};
use declutter_plan::{Planner, PlannerKind};
use declutter_viz::{planner_time_plot, scene_figure, to_text, Panel};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    target: Target,
    /// The SVG file to write (atomically).
    #[arg(short = 'o', long = "out")]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let (kinds, scene) = a.target.load()?;
    let opts = a.target.options(declutter_plan::DEFAULT_CLEARANCE);
    let plan = |k: PlannerKind| {
        k.plan_with(&scene, &opts)
            .with_context(|| format!("{} on {}", k.name(), a.target.scene.display()))
    };
    let plans = kinds.iter().map(|&k| plan(k)).collect::<Result<Vec<_>>>()?;
    // The baseline's plan is drawn beside the others: reuse it if it was asked for.
    let baseline = match plans.iter().find(|p| p.planner == PlannerKind::Baseline) {
        Some(b) => b.clone(),
        None => plan(PlannerKind::Baseline)?,
    };
    let panels = Panel::each(&plans, &baseline);
    let text = to_text(&scene_figure(&scene, &panels));
    write_atomic(&a.out, text.as_bytes())?;
    outln!(
        "{} panel{} -> {}",
        panels.len(),
        if panels.len() == 1 { "" } else { "s" },
        a.out.display()
    )?;
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Obstacle counts, comma-separated.
    #[arg(long, value_parser = parse_sizes, default_value_t = Sizes(DEFAULT_SIZES.to_vec()))]
    sizes: Sizes,
    /// Scenes (seeds 0..REPS) per size; each planner plans each once, timed.
    #[arg(long, default_value_t = 20)]
    reps: usize,
    /// Output directory for `planner-times.csv` and `planner-times.svg`.
    #[arg(long, default_value = "sweep-planner")]
    out: PathBuf,
    /// Also time each plan with its analyses (routed prediction, feasibility replay), as
    /// `declutter plan` prints them: a second series (`with_analyses_seconds`).
    #[arg(long)]
    with_analyses: bool,
}

#[derive(Debug, Clone)]
struct Sizes(Vec<usize>);

impl std::fmt::Display for Sizes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = self.0.iter().map(usize::to_string).collect();
        f.write_str(&parts.join(","))
    }
}

fn parse_sizes(s: &str) -> std::result::Result<Sizes, String> {
    let sizes = s
        .split(',')
        .map(|t| t.trim().parse::<usize>().ok().filter(|n| *n > 0))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| format!("expected obstacle counts >= 1 separated by commas, got '{s}'"))?;
    Ok(Sizes(sizes))
}

pub fn sweep(a: SweepArgs) -> Result<()> {
    if a.reps == 0 {
        return Err(InputError("--reps must be at least 1".into()).into());
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| InputError(format!("cannot create {}: {e}", a.out.display())))?;
    let tty = std::io::stderr().is_terminal();
    let progress = |n: usize| {
        if tty {
            eprintln!("timed N = {n}");
        }
    };
    let series = if a.with_analyses {
        Series::WithAnalyses
    } else {
        Series::Plan
    };
    let timings = time_planners(&a.sizes.0, a.reps, &PlannerKind::ALL, series, &progress)?;
    let csv = a.out.join("planner-times.csv");
    let svg = a.out.join("planner-times.svg");
    write_atomic(&csv, timings_csv(&timings).as_bytes())?;
    let plot = planner_time_plot(
        &super::charts::time_points(&timings),
        super::charts::paper_table_i(),
    );
    write_atomic(&svg, to_text(&plot).as_bytes())?;
    outln!("planner          N      median         min         max  repaired  with analyses")?;
    for t in &timings {
        let (med, lo, hi) = t.median_min_max();
        let with = if t.with_analyses.is_empty() {
            "-".to_string()
        } else {
            format!("{:.1} us", median_min_max(&t.with_analyses).0 * 1e6)
        };
        outln!(
            "{:<14} {:>6} {:>9.1} us {:>9.1} us {:>9.1} us  {:>3} of {:<3} {with}",
            t.planner.name(),
            t.n,
            med * 1e6,
            lo * 1e6,
            hi * 1e6,
            t.repairs(),
            t.seconds.len()
        )?;
    }
    outln!("-> {}, {}", csv.display(), svg.display())?;
    Ok(())
}
