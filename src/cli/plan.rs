//! `declutter plan SCENE`.

use super::output::{print_json, Timed};
use anyhow::{Context, Result};
use declutter_geom::{Scene, SceneDoc};
use declutter_plan::{
    check_shapes, plan_shapes, Check, Motion, NamedPlan, Plan, PlanOptions, Planner, PlannerKind,
    PredictedCollision, Repair,
};
use std::path::PathBuf;
use std::time::Instant;

/// `--planner`: one planner or `all`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerChoice {
    /// One planner.
    One(PlannerKind),
    /// Every planner, in [`PlannerKind::ALL`] order.
    All,
}

impl PlannerChoice {
    /// The planners chosen, in the order they run.
    pub fn kinds(self) -> Vec<PlannerKind> {
        match self {
            PlannerChoice::One(k) => vec![k],
            PlannerChoice::All => PlannerKind::ALL.to_vec(),
        }
    }
}

/// `--planner`'s parser: every planner's name and `all`, listed in the help and in the
/// usage error (exit 2) for anything else.
fn planner_parser() -> impl clap::builder::TypedValueParser<Value = PlannerChoice> {
    use clap::builder::TypedValueParser;
    let names = PlannerKind::ALL.map(PlannerKind::name);
    clap::builder::PossibleValuesParser::new(names.into_iter().chain(["all"])).map(|s| {
        s.parse::<PlannerKind>()
            .map_or(PlannerChoice::All, PlannerChoice::One)
    })
}

/// The scene and the planner choice, shared by `plan` and `run`.
#[derive(Debug, clap::Args)]
pub struct Target {
    /// Scene JSON file.
    pub scene: PathBuf,
    /// The planner, or `all` for every planner in turn.
    #[arg(long, default_value = "min-rearrange", value_parser = planner_parser())]
    pub planner: PlannerChoice,
    /// Clearance margin, m, that routes keep from kept objects where they can (the
    /// planner's router and its carry-out check; with `run`, the routed moves too,
    /// overriding the config's `clearance`). Default 0.003; 0 gives the paper's tangent
    /// paths.
    #[arg(long, value_parser = parse_clearance, allow_hyphen_values = true)]
    pub clearance: Option<f64>,
}

/// Parse `--clearance` for clap: a finite length ≥ 0 (a usage error, exit 2, otherwise).
fn parse_clearance(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(c) if c.is_finite() && c >= 0.0 => Ok(c),
        _ => Err(format!("must be a length in metres >= 0, got '{s}'")),
    }
}

impl Target {
    /// Read and validate the scene (discs, boxes and polygons).
    pub fn load(&self) -> Result<(Vec<PlannerKind>, Scene)> {
        let scene = Scene::from_path(&self.scene)?;
        Ok((self.planner.kinds(), scene))
    }

    /// Whether `--planner all` was asked for.
    pub fn all(&self) -> bool {
        self.planner == PlannerChoice::All
    }

    /// The planner options: `--clearance`, else `default_clearance`.
    pub fn options(&self, default_clearance: f64) -> PlanOptions {
        PlanOptions {
            clearance: self.clearance.unwrap_or(default_clearance),
        }
    }

    /// Plan `scene` with every planner of `kinds`, each result kept: one planner's failure
    /// (a scene too large for the exact search, say) does not stop the others.
    pub fn plan_each(
        &self,
        kinds: &[PlannerKind],
        scene: &Scene,
        opts: &PlanOptions,
    ) -> Vec<(PlannerKind, Result<(Plan, u64)>)> {
        kinds
            .iter()
            .map(|&k| (k, self.plan_timed(k, scene, opts)))
            .collect()
    }

    /// Plan `scene` with `k`, returning the plan and the wall-clock planning time in µs.
    pub fn plan_timed(
        &self,
        k: PlannerKind,
        scene: &Scene,
        opts: &PlanOptions,
    ) -> Result<(Plan, u64)> {
        let t0 = Instant::now();
        let plan = k
            .plan_with(scene, opts)
            .with_context(|| format!("{} on {}", k.name(), self.scene.display()))?;
        Ok((plan, t0.elapsed().as_micros() as u64))
    }
}

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    target: Target,
    /// The motion the predicted collisions are for: `routed` (default, what `run` executes
    /// by default) or `paper`.
    #[arg(long, value_parser = super::run::parse_motion, default_value = "routed")]
    motion: Motion,
    /// Print the plan alone, without its analyses (the predicted collisions and the
    /// feasibility replay), which on huge scenes take far longer than planning (a ring of
    /// 10⁵: 0.21 s to plan, 58 s to analyse).
    #[arg(long, conflicts_with = "motion")]
    no_analyses: bool,
    /// Print JSON (an array for `all`) instead of a readable summary.
    #[arg(long)]
    json: bool,
}

/// A plan's analyses, computed after it: the predicted collisions of one motion and the
/// feasibility replay, with the wall time they took (µs).
struct Analysis {
    predicted: Vec<PredictedCollision>,
    check: Check,
    us: u64,
}

impl Analysis {
    fn of(p: &Plan, scene: &Scene, motion: Motion) -> Analysis {
        let t0 = Instant::now();
        let predicted = p.predict(scene, motion);
        let check = p.check(scene);
        Analysis {
            predicted,
            check,
            us: t0.elapsed().as_micros() as u64,
        }
    }
}

/// `plan --json`'s object: the plan, its predictions, and the two times (without the
/// analyses' keys under `--no-analyses`).
#[derive(serde::Serialize)]
struct PlanJson<'s> {
    #[serde(flatten)]
    plan: Timed<NamedPlan<'s>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    feasible: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    analysis_time_us: Option<u64>,
}

pub fn run(a: Args) -> Result<()> {
    let doc = SceneDoc::from_path(&a.target.scene)?;
    let scene = Scene::new(doc.clone())?;
    if scene.has_shapes() {
        return run_shapes(&a, &doc);
    }
    let kinds = a.target.planner.kinds();
    let opts = a.target.options(declutter_plan::DEFAULT_CLEARANCE);
    let (results, failed) = split_failures(a.target.plan_each(&kinds, &scene, &opts))?;
    let analyses: Vec<Option<Analysis>> = results
        .iter()
        .map(|(p, _)| (!a.no_analyses).then(|| Analysis::of(p, &scene, a.motion)))
        .collect();
    if a.json {
        let js: Vec<PlanJson> = results
            .iter()
            .zip(&analyses)
            .map(|((p, us), an)| PlanJson {
                plan: Timed {
                    value: an
                        .as_ref()
                        .map_or_else(|| p.named(&scene), |an| p.named_with(&scene, &an.predicted)),
                    plan_time_us: *us,
                },
                feasible: an.as_ref().map(|an| an.check.feasible()),
                analysis_time_us: an.as_ref().map(|an| an.us),
            })
            .collect();
        print_json(&js, a.target.all())?;
        return failed.map_or(Ok(()), Err);
    }
    outln!(
        "scene '{}': {} obstacles + target '{}', table {} x {} m",
        scene.name(),
        scene.len() - 1,
        scene.id(scene.target()),
        scene.width(),
        scene.depth()
    )?;
    for ((p, us), an) in results.iter().zip(&analyses) {
        let planned = planned_line(p, &p.relocation_ids(&scene));
        match an {
            Some(an) => outln!(
                "{planned}  {}  (plan {us} us, analysis {} us)",
                analysis_summary(p, &scene, a.motion, an),
                an.us
            )?,
            None => outln!("{planned}{}  (plan {us} us)", repair_note(p.repair))?,
        }
    }
    failed.map_or(Ok(()), Err)
}

/// `plan` on a scene with boxes or polygons: min-rearrange, the baseline and the exact
/// planner on the exact rounded-polygon C-space ([`plan_shapes`]), without analyses (they
/// take discs only so far).
fn run_shapes(a: &Args, doc: &SceneDoc) -> Result<()> {
    let (planned, failed) = plan_shapes_checked(a, doc)?;
    if a.json {
        let js: Vec<PlanJson> = planned
            .iter()
            .map(|(p, us, check)| PlanJson {
                plan: Timed {
                    value: named_in(p, doc),
                    plan_time_us: *us,
                },
                feasible: check.as_ref().map(|(c, _)| c.feasible()),
                analysis_time_us: check.as_ref().map(|(_, us)| *us),
            })
            .collect();
        print_json(&js, a.target.all())?;
        return failed.map_or(Ok(()), Err);
    }
    let target = doc.objects.iter().find(|o| o.target).map_or("", |o| &o.id);
    outln!(
        "scene '{}': {} obstacles + target '{target}', table {} x {} m (boxes and polygons: predicted collisions take discs only so far)",
        doc.name,
        doc.objects.len() - 1,
        doc.table.width,
        doc.table.depth
    )?;
    let id = |i: declutter_geom::ObjIdx| doc.objects[i.index()].id.as_str();
    for (p, us, check) in &planned {
        let line = planned_line(p, &named_in(p, doc).relocations);
        match check {
            Some((c, an)) => outln!(
                "{line}  {}{}  (plan {us} us, analysis {an} us)",
                feasibility(p, c, &id),
                repair_note(p.repair)
            )?,
            None => outln!("{line}{}  (plan {us} us)", repair_note(p.repair))?,
        }
    }
    failed.map_or(Ok(()), Err)
}

/// A shaped plan, its planning time (µs), and its feasibility replay with the time it
/// took, unless `--no-analyses`.
type ShapedPlanned = (Plan, u64, Option<(Check, u64)>);

/// Every chosen planner on the shaped `doc`, timed, each plan replayed for feasibility
/// (the predictions take discs only so far); and the first failure, as
/// [`split_failures`] gives it.
fn plan_shapes_checked(
    a: &Args,
    doc: &SceneDoc,
) -> Result<(Vec<ShapedPlanned>, Option<anyhow::Error>)> {
    let opts = a.target.options(declutter_plan::DEFAULT_CLEARANCE);
    let results = a
        .target
        .planner
        .kinds()
        .into_iter()
        .map(|k| {
            let t0 = Instant::now();
            let plan = plan_shapes(doc, k, &opts)
                .with_context(|| format!("{} on {}", k.name(), a.target.scene.display()));
            (k, plan.map(|p| (p, t0.elapsed().as_micros() as u64)))
        })
        .collect();
    let (results, failed) = split_failures(results)?;
    let planned = results
        .into_iter()
        .map(|(p, us)| {
            let check = match a.no_analyses {
                true => None,
                false => {
                    let t0 = Instant::now();
                    let c = check_shapes(&p, doc)?;
                    Some((c, t0.elapsed().as_micros() as u64))
                }
            };
            Ok((p, us, check))
        })
        .collect::<Result<_>>()?;
    Ok((planned, failed))
}

/// Plan `p` of the shaped `doc` with ids for indices, as [`Plan::named`] gives it on discs.
fn named_in<'s>(p: &'s Plan, doc: &'s SceneDoc) -> NamedPlan<'s> {
    NamedPlan {
        planner: p.planner,
        relocations: p
            .relocations
            .iter()
            .map(|&i| doc.objects[i.index()].id.as_str())
            .collect(),
        path: p.path.iter().map(|q| [q.x, q.y]).collect(),
        hops: p.hops,
        path_length: p.path_length,
        clearance: p.clearance,
        repair: p.repair,
        predicted_collisions: None,
    }
}

/// The summary line's plan: planner, relocations by id, hops, path length, clearance.
fn planned_line(p: &Plan, ids: &[&str]) -> String {
    format!(
        "{:<14} relocate {} [{}]  hops {}  path {:.3} m  clearance {:.4} m",
        p.planner,
        ids.len(),
        ids.join(", "),
        p.hops,
        p.path_length,
        p.clearance,
    )
}

/// `feasible`, or why not: the first relocation not reachable at its turn, or the target
/// left enclosed (`id` names an object).
fn feasibility<'s>(
    p: &Plan,
    check: &Check,
    id: &dyn Fn(declutter_geom::ObjIdx) -> &'s str,
) -> String {
    if check.feasible() {
        "feasible".to_string()
    } else if let Some(&k) = check.unreachable_steps.first() {
        format!(
            "NOT feasible: '{}' is not reachable at step {}",
            id(p.relocations[k]),
            k + 1
        )
    } else {
        "NOT feasible: the target stays unreachable".to_string()
    }
}

/// The summary line's analyses: the predicted collisions of `motion`, and whether the plan
/// is feasible (with the repair, if any).
fn analysis_summary(p: &Plan, scene: &Scene, motion: Motion, an: &Analysis) -> String {
    let feas = feasibility(p, &an.check, &|i| scene.id(i));
    let coll: Vec<String> = an
        .predicted
        .iter()
        .map(|c| format!("{} ({})", scene.id(c.object), c.stage.name()))
        .collect();
    format!(
        "predicted collisions ({}) {} [{}]  {feas}{}",
        motion.name(),
        coll.len(),
        coll.join(", "),
        repair_note(p.repair)
    )
}

/// ` (chain repaired: …)` for a repaired plan, else nothing.
fn repair_note(r: Repair) -> String {
    match r {
        Repair::None => String::new(),
        r => format!(" (chain repaired: {r})"),
    }
}

/// The plans that were made (with their planning time, µs) and the first planner's failure.
pub type Planned = (Vec<(Plan, u64)>, Option<anyhow::Error>);

/// The planners that planned, and the first failure (each failure is also printed on
/// standard error, one line per planner). With one planner, its failure is the error.
///
/// # Errors
/// When every planner failed: the first failure.
pub fn split_failures(results: Vec<(PlannerKind, Result<(Plan, u64)>)>) -> Result<Planned> {
    let mut ok = Vec::new();
    let mut first: Option<anyhow::Error> = None;
    let several = results.len() > 1;
    for (k, r) in results {
        match r {
            Ok(p) => ok.push(p),
            Err(e) => {
                if several {
                    eprintln!("{:<14} no plan: {}", k.name(), super::one_line(&e));
                }
                first.get_or_insert(e);
            }
        }
    }
    match first {
        Some(e) if ok.is_empty() => Err(e),
        f => Ok((ok, f)),
    }
}
