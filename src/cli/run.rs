//! `declutter run SCENE`: execute plans in the Rapier tabletop and print Table II metrics.

use super::output::{print_json, Timed};
use super::plan::Target;
use super::InputError;
use anyhow::Result;
use declutter_geom::Scene;
use declutter_plan::Plan;
use declutter_record::{Error as RecordError, RecordOptions, Recorder};
use declutter_sim::{run_episode, Episode, Motion, NamedEpisode, NoObserver, SimConfig};
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    target: Target,
    /// Simulation config overrides (JSON, or TOML if the name ends in .toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// How the gripper moves: `routed` (every move planned in the perceived state, with
    /// clearance; the default) or `paper` (the plan's polyline, as in the paper's
    /// experiment). Overrides the config file's `motion`.
    #[arg(long, value_parser = parse_motion)]
    motion: Option<Motion>,
    /// Run the planner again on the perceived state after each relocation (sets the
    /// config's `replan`).
    #[arg(long)]
    replan: bool,
    /// Print JSON (an array for `all`) instead of a table.
    #[arg(long)]
    json: bool,
    /// Record each episode to MCAP: a file, or with `--planner all` a directory that gets
    /// `<scene>-<planner>.mcap` per planner.
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// Rate of `/scene` updates in the recording, Hz of simulated time.
    #[arg(long, default_value_t = 30.0)]
    scene_rate: f64,
    /// Draw C-space rings in the recording.
    #[arg(long)]
    cspace_rings: bool,
    /// Write the world's state digest to the recording every K simulated steps (`/digest`,
    /// for `declutter verify`); 0 writes none.
    #[arg(long, value_name = "K", default_value_t = declutter_record::DIGEST_EVERY)]
    digest_every: u64,
    /// Exit with code 3 if any episode fails to retrieve the target (after printing and
    /// recording everything), for CI.
    #[arg(long)]
    strict: bool,
    /// `--live`, `--rate`, `--linger`.
    #[cfg(feature = "live")]
    #[command(flatten)]
    live: super::live::LiveArgs,
}

/// Where the recording of `planner` goes.
fn mcap_path(base: &Path, all: bool, scene: &Scene, planner: &str) -> PathBuf {
    if all {
        let stem: String = scene
            .name()
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        base.join(format!("{stem}-{planner}.mcap"))
    } else {
        base.to_path_buf()
    }
}

/// Parse `--motion` for clap (a usage error, exit 2, when unknown).
pub(super) fn parse_motion(s: &str) -> std::result::Result<Motion, String> {
    [Motion::Routed, Motion::Paper]
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| format!("unknown motion '{s}' (expected routed or paper)"))
}

/// Load `--config`: JSON or TOML by extension; defaults without one.
pub fn load_config(path: Option<&Path>) -> Result<SimConfig> {
    let Some(p) = path else {
        return Ok(SimConfig::default());
    };
    let text = std::fs::read_to_string(p)
        .map_err(|e| InputError(format!("cannot read config file {}: {e}", p.display())))?;
    let parsed = if p.extension().is_some_and(|e| e == "toml") {
        SimConfig::from_toml(&text)
    } else {
        SimConfig::from_json(&text)
    };
    parsed.map_err(|e| InputError(format!("{}: {e}", p.display())).into())
}

/// Run every chosen planner's plan on the scene (recording each if asked), then print the
/// table or JSON: load, plan, execute, report.
pub fn run(a: Args) -> Result<()> {
    let (kinds, scene) = a.target.load()?;
    let cfg = run_config(&a)?;
    if cfg.replan && scene.has_shapes() {
        // The perceived scene a replan plans on keeps each object's outline as it was
        // placed, not turned as a push left it.
        return Err(InputError(format!(
            "--replan: replanning takes discs only; scene '{}' holds boxes or polygons",
            scene.name()
        ))
        .into());
    }
    let all = kinds.len() > 1;
    prepare_recordings(&a, all)?;
    let opts = a.target.options(cfg.clearance);
    let (plans, plan_failure) =
        super::plan::split_failures(a.target.plan_each(&kinds, &scene, &opts))?;
    #[cfg(feature = "live")]
    if let Some(addr) = &a.live.live {
        serve_live(&a, addr, &scene, &plans, &cfg)?;
    }
    let mut out = Vec::new();
    let mut written = Vec::new();
    for (plan, us) in plans {
        let ep = match &a.mcap {
            None => run_episode(&scene, &plan, &cfg, &mut NoObserver),
            Some(m) => {
                let path = mcap_path(m, all, &scene, plan.planner.name());
                let (ep, done) = recorded_episode(&a, &scene, &plan, &cfg, &path)?;
                written.push(done);
                ep
            }
        };
        out.push((ep, us));
    }
    let failed = out.iter().filter(|(e, _)| !e.metrics.success).count();
    // A planner that could not plan is a failure (exit 1) after the others are shown.
    let strict = match plan_failure {
        Some(e) => Err(e),
        None => super::strict_check(a.strict, failed, out.len()),
    };
    if a.json {
        let js: Vec<Timed<NamedEpisode>> = out
            .iter()
            .map(|(e, us)| Timed {
                value: e.named(&scene),
                plan_time_us: *us,
            })
            .collect();
        print_json(&js, a.target.all())?;
        for w in &written {
            eprintln!("recorded {}", w.display());
        }
    } else {
        print_table(&scene, &out)?;
    }
    strict
}

/// The simulation config: `--config`, then `--motion`, `--replan` and `--clearance` over it.
fn run_config(a: &Args) -> Result<SimConfig> {
    let mut cfg = load_config(a.config.as_deref())?;
    if let Some(m) = a.motion {
        cfg.motion = m;
    }
    cfg.replan |= a.replan;
    cfg.clearance = a.target.options(cfg.clearance).clearance;
    if !(a.scene_rate.is_finite() && a.scene_rate > 0.0) {
        return Err(InputError(format!("--scene-rate must be > 0, got {}", a.scene_rate)).into());
    }
    Ok(cfg)
}

/// With `--mcap` and several planners, create the recordings' directory.
fn prepare_recordings(a: &Args, all: bool) -> Result<()> {
    match &a.mcap {
        Some(m) if all => std::fs::create_dir_all(m).map_err(|e| {
            InputError(format!(
                "cannot create recording directory {}: {e}",
                m.display()
            ))
            .into()
        }),
        _ => Ok(()),
    }
}

/// The recording options `--scene-rate`, `--cspace-rings` and `--digest-every` ask for,
/// with the scene's generator seed.
fn record_options(a: &Args, scene: &Scene) -> RecordOptions {
    RecordOptions {
        scene_rate_hz: a.scene_rate,
        cspace_rings: a.cspace_rings,
        digest_every: a.digest_every,
        seed: scene.generated().map(|g| g.seed),
        ..RecordOptions::default()
    }
}

/// Run `plan` recording it to `path`; the episode and the file written.
fn recorded_episode(
    a: &Args,
    scene: &Scene,
    plan: &Plan,
    cfg: &SimConfig,
    path: &Path,
) -> Result<(Episode, PathBuf)> {
    let mut rec = Recorder::create(path, scene, plan, cfg, record_options(a, scene))
        .map_err(|e| InputError(e.to_string()))?;
    let ep = run_episode(scene, plan, cfg, &mut rec);
    let done = rec.finish(&ep).map_err(|e| match e {
        // These name the file already.
        RecordError::Io { .. } | RecordError::File(_) => InputError(e.to_string()),
        _ => InputError(format!("cannot write {}: {e}", path.display())),
    })?;
    Ok((ep, done))
}

/// `--live`: stream each plan's episode, recorded into memory as `--mcap` would record it,
/// then keep the final state up for `--linger`.
#[cfg(feature = "live")]
fn serve_live(
    a: &Args,
    addr: &str,
    scene: &Scene,
    plans: &[(Plan, u64)],
    cfg: &SimConfig,
) -> Result<()> {
    let mut live = super::live::Live::start(addr, a.live.rate)?;
    for (k, (plan, _)) in plans.iter().enumerate() {
        let label = super::live::Label {
            scene: scene.name().to_string(),
            seed: scene.generated().map(|g| g.seed),
            planner: plan.planner.name().to_string(),
        };
        let bytes = super::live::recorded(scene, plan, cfg, record_options(a, scene))?;
        live.stream(&label, k + 1, plans.len(), &bytes)?;
    }
    live.finish(a.live.linger);
    Ok(())
}

/// The Table II rows, one per planner.
fn print_table(scene: &Scene, out: &[(Episode, u64)]) -> std::io::Result<()> {
    outln!(
        "scene '{}': {} obstacles + target '{}'",
        scene.name(),
        scene.len() - 1,
        scene.id(scene.target())
    )?;
    outln!(
        "{:<14} {:<6} {:>3} {:>3} {:>14} {:>5} {:>10}  {:>8}  {:>9}  {:>8}  result",
        "planner",
        "motion",
        "A",
        "B",
        "B in/out/fetch",
        "A+B",
        "time (s)",
        "travel",
        "disturbed",
        "plan"
    )?;
    for (e, us) in out {
        let m = &e.metrics;
        let result = match &m.failure {
            None => "success".to_string(),
            Some(r) => format!("FAILED: {r}"),
        };
        let by = m.collisions_by_stage;
        outln!(
            "{:<14} {:<6} {:>3} {:>3} {:>14} {:>5} {:>10.1}  {:>6.2} m  {:>9}  {:>5} us  {}  digest {}",
            m.planner.map_or("driven", |k| k.name()),
            m.motion.name(),
            m.relocated,
            m.collisions,
            format!("{}/{}/{}", by.approach, by.carry_out, by.final_fetch),
            m.a_plus_b,
            m.task_time,
            m.travel,
            m.disturbed,
            us,
            result,
            m.digest
        )?;
    }
    Ok(())
}
