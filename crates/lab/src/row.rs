//! One episode of a sweep as a row: the same fields in `episodes.csv` and `episodes.jsonl`.
//!
//! Every field is a function of the sweep's arguments and the seed, so rows are the same
//! bytes on every run and for every `--jobs` — except `plan_time_us`, the planner's wall
//! time, which is empty unless the sweep was asked to time plans (`--time-plans`).

use declutter_geom::Preset;
use declutter_plan::PlannerKind;
use declutter_sim::{Metrics, SimConfig};
use serde::{Deserialize, Serialize};

/// One episode: which scene and planner, and what happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Generator seed of the scene.
    pub seed: u64,
    /// Scene preset.
    pub preset: Preset,
    /// Obstacles in the scene (the target not counted).
    pub obstacles: usize,
    /// Planner name.
    pub planner: String,
    /// Motion mode (`paper` or `routed`).
    pub motion: String,
    /// Whether the planner ran again after each relocation.
    pub replan: bool,
    /// A: obstacles relocated.
    pub a: usize,
    /// B: collisions that moved an object.
    pub b: usize,
    /// B while approaching obstacles.
    pub b_approach: usize,
    /// B while carrying obstacles out.
    pub b_carry_out: usize,
    /// B while fetching the target.
    pub b_final_fetch: usize,
    /// A + B.
    pub a_plus_b: usize,
    /// Simulated task time, s.
    pub task_time: f64,
    /// Whether the target reached the bin.
    pub success: bool,
    /// Failure kind (`time_limit`, `not_on_table`, `fell_off`, `short_of`), empty on success.
    pub failure_kind: String,
    /// Failure text, empty on success.
    pub failure: String,
    /// Distinct objects moved by a collision.
    pub disturbed: usize,
    /// Objects pushed off the table.
    pub pushed_off: usize,
    /// Gripper travel, m.
    pub travel: f64,
    /// Physics steps.
    pub steps: u64,
    /// The deepest penetration of anything into a wall, mm (negative: the smallest gap
    /// kept; empty without walls).
    #[serde(default)]
    pub wall_mm: Option<f64>,
    /// What reached deepest into a wall and when: `body/wall:side@t`.
    #[serde(default)]
    pub wall_what: String,
    /// The deepest overlap of two bodies, mm (empty when no two came near each other).
    #[serde(default)]
    pub overlap_mm: Option<f64>,
    /// Which two overlapped deepest and when: `a/b@t`.
    #[serde(default)]
    pub overlap_what: String,
    /// The first plan's wall time, µs, if the sweep timed plans.
    #[serde(default)]
    pub plan_time_us: Option<f64>,
    /// The episode's determinism digest.
    pub digest: String,
    /// FNV-1a of the scene's JSON, hex.
    pub scene_digest: String,
}

/// The `failure_kind` of a row whose planner found no plan for the seed.
pub const NO_PLAN: &str = "no_plan";

/// The column names, in order.
pub const COLUMNS: [&str; 27] = [
    "seed",
    "preset",
    "obstacles",
    "planner",
    "motion",
    "replan",
    "a",
    "b",
    "b_approach",
    "b_carry_out",
    "b_final_fetch",
    "a_plus_b",
    "task_time",
    "success",
    "failure_kind",
    "failure",
    "disturbed",
    "pushed_off",
    "travel",
    "steps",
    "wall_mm",
    "wall_what",
    "overlap_mm",
    "overlap_what",
    "plan_time_us",
    "digest",
    "scene_digest",
];

impl Row {
    /// The row of an episode with `m` on scene `seed` (`scene_digest` of its JSON), run
    /// with replanning or not.
    pub fn new(
        seed: u64,
        preset: Preset,
        obstacles: usize,
        replan: bool,
        m: &Metrics,
        scene_digest: u64,
    ) -> Row {
        let by = m.collisions_by_stage;
        Row {
            seed,
            preset,
            obstacles,
            planner: m.planner.name().to_string(),
            motion: m.motion.name().to_string(),
            replan,
            a: m.relocated,
            b: m.collisions,
            b_approach: by.approach,
            b_carry_out: by.carry_out,
            b_final_fetch: by.final_fetch,
            a_plus_b: m.a_plus_b,
            task_time: m.task_time,
            success: m.success,
            failure_kind: m
                .failure
                .as_ref()
                .map(|f| f.kind().to_string())
                .unwrap_or_default(),
            failure: m
                .failure
                .as_ref()
                .map(|f| f.to_string())
                .unwrap_or_default(),
            disturbed: m.disturbed,
            pushed_off: m.pushed_off,
            travel: m.travel,
            steps: m.steps,
            wall_mm: m.penetration.wall.as_ref().map(mm),
            wall_what: what(m.penetration.wall.as_ref()),
            overlap_mm: m.penetration.bodies.as_ref().map(mm),
            overlap_what: what(m.penetration.bodies.as_ref()),
            plan_time_us: None,
            digest: m.digest.clone(),
            scene_digest: format!("{scene_digest:016x}"),
        }
    }

    /// The row of an episode that never started because `planner` found no plan: failed
    /// (kind [`NO_PLAN`], the planner's error as the text), nothing relocated, no
    /// collisions, no time, no steps, an empty digest.
    pub fn no_plan(
        seed: u64,
        preset: Preset,
        obstacles: usize,
        planner: PlannerKind,
        cfg: &SimConfig,
        error: &dyn std::fmt::Display,
        scene_digest: u64,
    ) -> Row {
        Row {
            seed,
            preset,
            obstacles,
            planner: planner.name().to_string(),
            motion: cfg.motion.name().to_string(),
            replan: cfg.replan,
            a: 0,
            b: 0,
            b_approach: 0,
            b_carry_out: 0,
            b_final_fetch: 0,
            a_plus_b: 0,
            task_time: 0.0,
            success: false,
            failure_kind: NO_PLAN.to_string(),
            failure: error.to_string(),
            disturbed: 0,
            pushed_off: 0,
            travel: 0.0,
            steps: 0,
            wall_mm: None,
            wall_what: String::new(),
            overlap_mm: None,
            overlap_what: String::new(),
            plan_time_us: None,
            digest: String::new(),
            scene_digest: format!("{scene_digest:016x}"),
        }
    }

    /// Whether the planner found a plan (the episode ran).
    pub fn planned(&self) -> bool {
        self.failure_kind != NO_PLAN
    }

    /// The CSV header line (with its newline).
    pub fn csv_header() -> String {
        let mut s = COLUMNS.join(",");
        s.push('\n');
        s
    }

    /// The row as one CSV line (with its newline); text fields are quoted when they hold a
    /// comma, a quote or a line break.
    pub fn csv_line(&self) -> String {
        let f = |x: &dyn std::fmt::Display| x.to_string();
        let cells = [
            f(&self.seed),
            quote(self.preset.name()),
            f(&self.obstacles),
            quote(&self.planner),
            quote(&self.motion),
            f(&self.replan),
            f(&self.a),
            f(&self.b),
            f(&self.b_approach),
            f(&self.b_carry_out),
            f(&self.b_final_fetch),
            f(&self.a_plus_b),
            f(&self.task_time),
            f(&self.success),
            quote(&self.failure_kind),
            quote(&self.failure),
            f(&self.disturbed),
            f(&self.pushed_off),
            f(&self.travel),
            f(&self.steps),
            opt(self.wall_mm),
            quote(&self.wall_what),
            opt(self.overlap_mm),
            quote(&self.overlap_what),
            self.plan_time_us
                .map_or_else(String::new, |t| format!("{t:.1}")),
            quote(&self.digest),
            quote(&self.scene_digest),
        ];
        let mut s = cells.join(",");
        s.push('\n');
        s
    }

    /// The row as one JSON line (with its newline).
    pub fn json_line(&self) -> String {
        let mut s = serde_json::to_string(self).expect("a row serializes");
        s.push('\n');
        s
    }
}

/// A penetration's bodies and time, `a/b@t` (empty for none).
fn what(d: Option<&declutter_sim::Depth>) -> String {
    d.map_or_else(String::new, |d| format!("{}/{}@{:.3}", d.a, d.b, d.t))
}

/// A depth in mm, rounded to the micrometre (the same number in CSV and JSON).
fn mm(d: &declutter_sim::Depth) -> f64 {
    (d.depth * 1e6).round() / 1e3
}

/// An optional number, empty when there is none.
fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// FNV-1a over bytes (the scene digest).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_only_what_needs_it_and_has_every_column() {
        assert_eq!(quote("a,b"), "\"a,b\"");
        assert_eq!(quote("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(quote("plain"), "plain");
        assert_eq!(
            Row::csv_header().trim_end().split(',').count(),
            COLUMNS.len()
        );
    }
}
