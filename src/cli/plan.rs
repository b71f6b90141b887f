//! `declutter plan SCENE`.

use super::InputError;
use anyhow::{Context, Result};
use declutter_geom::Scene;
use declutter_plan::{Plan, Planner, PlannerKind};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// The scene and the planner choice, shared by `plan` and `run`.
#[derive(Debug, clap::Args)]
pub struct Target {
    /// Scene JSON file.
    pub scene: PathBuf,
    /// `min-rearrange`, `baseline` or `all`.
    #[arg(long, default_value = "min-rearrange")]
    pub planner: String,
}

impl Target {
    /// Parse `--planner` (usage errors first), then read and validate the scene.
    pub fn load(&self) -> Result<(Vec<PlannerKind>, Scene)> {
        let kinds = planners(&self.planner)?;
        let scene = Scene::from_path(&self.scene)?;
        Ok((kinds, scene))
    }

    /// Whether `--planner all` was asked for.
    pub fn all(&self) -> bool {
        self.planner == "all"
    }

    /// Plan `scene` with `k`, returning the plan and the wall-clock planning time in µs.
    pub fn plan_timed(&self, k: PlannerKind, scene: &Scene) -> Result<(Plan, u64)> {
        let t0 = Instant::now();
        let plan = k
            .plan(scene)
            .with_context(|| format!("{} on {}", k.name(), self.scene.display()))?;
        Ok((plan, t0.elapsed().as_micros() as u64))
    }
}

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    target: Target,
    /// Print JSON (an array for `all`) instead of a readable summary.
    #[arg(long)]
    json: bool,
}

/// The JSON form of a plan.
#[derive(Debug, Serialize)]
struct PlanJson<'a> {
    planner: &'a str,
    relocations: Vec<&'a str>,
    path: Vec<[f64; 2]>,
    hops: usize,
    path_length: f64,
    predicted_collisions: Vec<&'a str>,
    plan_time_us: u64,
}

fn to_json<'a>(scene: &'a Scene, plan: &'a Plan, us: u64) -> PlanJson<'a> {
    PlanJson {
        planner: plan.planner,
        relocations: plan.relocation_ids(scene),
        path: plan.path.iter().map(|p| [p.x, p.y]).collect(),
        hops: plan.hops,
        path_length: plan.path_length,
        predicted_collisions: plan
            .predicted_collisions
            .iter()
            .map(|&i| scene.id(i))
            .collect(),
        plan_time_us: us,
    }
}

/// Parse `--planner`: one planner or `all`.
pub fn planners(name: &str) -> Result<Vec<PlannerKind>> {
    if name == "all" {
        return Ok(PlannerKind::ALL.to_vec());
    }
    PlannerKind::parse(name)
        .map(|k| vec![k])
        .map_err(|e| InputError(e.to_string()).into())
}

pub fn run(a: Args) -> Result<()> {
    let (kinds, scene) = a.target.load()?;
    let mut results = Vec::new();
    for k in kinds {
        results.push(a.target.plan_timed(k, &scene)?);
    }
    if a.json {
        let js: Vec<PlanJson> = results
            .iter()
            .map(|(p, us)| to_json(&scene, p, *us))
            .collect();
        let text = if a.target.all() {
            serde_json::to_string_pretty(&js)?
        } else {
            serde_json::to_string_pretty(&js[0])?
        };
        println!("{text}");
        return Ok(());
    }
    println!(
        "scene '{}': {} obstacles + target '{}', table {} x {} m",
        scene.name(),
        scene.len() - 1,
        scene.id(scene.target()),
        scene.width(),
        scene.depth()
    );
    for (p, us) in &results {
        let check = p.check(&scene);
        let feas = if check.feasible() {
            "feasible".to_string()
        } else if let Some(&k) = check.unreachable_steps.first() {
            format!(
                "NOT feasible: '{}' is not reachable at step {}",
                scene.id(p.relocations[k]),
                k + 1
            )
        } else {
            "NOT feasible: the target stays unreachable".to_string()
        };
        let ids = p.relocation_ids(&scene);
        let coll: Vec<&str> = p
            .predicted_collisions
            .iter()
            .map(|&i| scene.id(i))
            .collect();
        println!(
            "{:<14} relocate {} [{}]  hops {}  path {:.3} m  predicted collisions {} [{}]  {}  ({} us)",
            p.planner,
            ids.len(),
            ids.join(", "),
            p.hops,
            p.path_length,
            coll.len(),
            coll.join(", "),
            feas,
            us
        );
    }
    Ok(())
}
