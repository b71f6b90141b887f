//! One episode of a sweep as a row: the same fields in `episodes.csv` and `episodes.jsonl`.
//!
//! Every field is a function of the sweep's arguments and the seed, so rows are the same
//! bytes on every run and for every `--jobs` — except `plan_time_us`, the planner's wall
//! time, which is empty unless the sweep was asked to time plans (`--time-plans`).

use declutter_geom::{Digest, Preset};
use declutter_plan::{Motion, PlannerKind};
use declutter_sim::{FailureKind, Metrics, SimConfig};
use serde::{Deserialize, Serialize};

/// Declares [`Row`] and its column list from one list of fields, so the struct's order,
/// the CSV header and every CSV line cannot disagree: each field's cell is its [`Cell`].
macro_rules! columns {
    ($( $(#[$meta:meta])* $field:ident: $ty:ty, )*) => {
        /// One episode: which scene and planner, and what happened.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        pub struct Row {
            $( $(#[$meta])* pub $field: $ty, )*
        }

        /// The column names, in order (the fields of [`Row`]).
        pub const COLUMNS: &[&str] = &[$(stringify!($field)),*];

        impl Row {
            /// The row's CSV cells, in [`COLUMNS`] order.
            fn cells(&self) -> Vec<String> {
                vec![$(self.$field.cell()),*]
            }
        }
    };
}

columns! {
    /// Generator seed of the scene.
    seed: u64,
    /// Scene preset.
    preset: Preset,
    /// Obstacles in the scene (the target not counted).
    obstacles: usize,
    /// The planner.
    planner: PlannerKind,
    /// Motion mode.
    motion: Motion,
    /// Whether the planner ran again after each relocation.
    replan: bool,
    /// A: obstacles relocated.
    a: usize,
    /// B: collisions that moved an object.
    b: usize,
    /// B while approaching obstacles.
    b_approach: usize,
    /// B while carrying obstacles out.
    b_carry_out: usize,
    /// B while fetching the target.
    b_final_fetch: usize,
    /// A + B.
    a_plus_b: usize,
    /// Simulated task time, s.
    task_time: f64,
    /// Whether the target reached the bin.
    success: bool,
    /// Why the episode failed (written empty on success).
    #[serde(with = "empty_is_none")]
    failure_kind: Option<RowFailure>,
    /// Failure text, empty on success.
    failure: String,
    /// Distinct objects moved by a collision.
    disturbed: usize,
    /// Objects pushed off the table.
    pushed_off: usize,
    /// Gripper travel, m.
    travel: f64,
    /// Physics steps.
    steps: u64,
    /// The deepest penetration of anything into a wall, mm (negative: the smallest gap
    /// kept; empty without walls).
    #[serde(default)]
    wall_mm: Option<f64>,
    /// What reached deepest into a wall and when: `body/wall:side@t`.
    #[serde(default)]
    wall_what: String,
    /// The deepest overlap of two bodies, mm (empty when no two came near each other).
    #[serde(default)]
    overlap_mm: Option<f64>,
    /// Which two overlapped deepest and when: `a/b@t`.
    #[serde(default)]
    overlap_what: String,
    /// The first plan's wall time, µs, if the sweep timed plans.
    #[serde(default)]
    plan_time_us: PlanTime,
    /// The episode's determinism digest (written empty when no episode ran).
    #[serde(with = "empty_is_none")]
    digest: Option<Digest>,
    /// FNV-1a of the scene's JSON.
    scene_digest: Digest,
}

/// Why a row's episode did not deliver the target: the planner found no plan, or the
/// episode failed. Written `no_plan` or the episode failure's kind (`time_limit`, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RowFailure {
    /// The planner found no plan for the seed; the episode never started.
    NoPlan,
    /// The episode ran and failed.
    Episode(FailureKind),
}

impl RowFailure {
    /// Every kind, for parsing.
    const ALL: [RowFailure; 7] = [
        RowFailure::NoPlan,
        RowFailure::Episode(FailureKind::TimeLimit),
        RowFailure::Episode(FailureKind::NotOnTable),
        RowFailure::Episode(FailureKind::FellOff),
        RowFailure::Episode(FailureKind::ShortOf),
        RowFailure::Episode(FailureKind::Jammed),
        RowFailure::Episode(FailureKind::IntoWall),
    ];

    /// The name written in rows and summaries.
    pub fn name(self) -> &'static str {
        match self {
            RowFailure::NoPlan => "no_plan",
            RowFailure::Episode(k) => k.name(),
        }
    }
}

impl std::fmt::Display for RowFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

impl std::str::FromStr for RowFailure {
    type Err = String;

    fn from_str(s: &str) -> Result<RowFailure, String> {
        RowFailure::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown failure kind '{s}'"))
    }
}

/// Ordered by name, so that counts keyed by kind list in the same order as their names.
impl Ord for RowFailure {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.name().cmp(o.name())
    }
}

impl PartialOrd for RowFailure {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl Serialize for RowFailure {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for RowFailure {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<RowFailure, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}

/// A plan's wall time, µs (a number in JSON, one decimal in CSV, empty when not timed).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct PlanTime(pub Option<f64>);

/// An optional value written as its text, or as an empty string for none (the rows'
/// `failure_kind` and `digest`).
mod empty_is_none {
    use serde::{Deserialize, Deserializer, Serializer};
    use std::fmt::Display;
    use std::str::FromStr;

    pub fn serialize<T: Display, S: Serializer>(v: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => s.collect_str(v),
            None => s.serialize_str(""),
        }
    }

    pub fn deserialize<'de, T, D>(d: D) -> Result<Option<T>, D::Error>
    where
        T: FromStr,
        T::Err: Display,
        D: Deserializer<'de>,
    {
        let s = String::deserialize(d)?;
        if s.is_empty() {
            return Ok(None);
        }
        s.parse().map(Some).map_err(serde::de::Error::custom)
    }
}

/// How a field is written as a CSV cell: numbers and flags as Rust prints them, names as
/// they are spelled in files, text quoted where it must be, absent values empty.
trait Cell {
    fn cell(&self) -> String;
}

macro_rules! display_cell {
    ($($t:ty),*) => {$(
        impl Cell for $t {
            fn cell(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
display_cell!(u64, usize, f64, bool, Digest);

impl Cell for String {
    fn cell(&self) -> String {
        quote(self)
    }
}

impl Cell for Preset {
    fn cell(&self) -> String {
        quote(self.name())
    }
}

impl Cell for PlannerKind {
    fn cell(&self) -> String {
        quote(self.name())
    }
}

impl Cell for Motion {
    fn cell(&self) -> String {
        quote(self.name())
    }
}

impl Cell for RowFailure {
    fn cell(&self) -> String {
        quote(self.name())
    }
}

macro_rules! optional_cell {
    ($($t:ty),*) => {$(
        impl Cell for Option<$t> {
            fn cell(&self) -> String {
                self.as_ref().map_or_else(String::new, Cell::cell)
            }
        }
    )*};
}
optional_cell!(f64, RowFailure, Digest);

impl Cell for PlanTime {
    fn cell(&self) -> String {
        self.0.map_or_else(String::new, |t| format!("{t:.1}"))
    }
}

impl Row {
    /// The row of `planner`'s episode with `m` on scene `seed` (`scene_digest` of its
    /// JSON), run with replanning or not.
    pub fn new(
        seed: u64,
        preset: Preset,
        obstacles: usize,
        planner: PlannerKind,
        replan: bool,
        m: &Metrics,
        scene_digest: Digest,
    ) -> Row {
        let by = m.collisions_by_stage;
        Row {
            seed,
            preset,
            obstacles,
            planner,
            motion: m.motion,
            replan,
            a: m.relocated,
            b: m.collisions,
            b_approach: by.approach,
            b_carry_out: by.carry_out,
            b_final_fetch: by.final_fetch,
            a_plus_b: m.a_plus_b,
            task_time: m.task_time,
            success: m.success,
            failure_kind: m.failure.as_ref().map(|f| RowFailure::Episode(f.kind())),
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
            plan_time_us: PlanTime(None),
            digest: Some(m.digest),
            scene_digest,
        }
    }

    /// The row of an episode that never started because `planner` found no plan: failed
    /// (kind [`RowFailure::NoPlan`], the planner's error as the text), nothing relocated, no
    /// collisions, no time, no steps, an empty digest.
    pub fn no_plan(
        seed: u64,
        preset: Preset,
        obstacles: usize,
        planner: PlannerKind,
        cfg: &SimConfig,
        error: &dyn std::fmt::Display,
        scene_digest: Digest,
    ) -> Row {
        Row {
            seed,
            preset,
            obstacles,
            planner,
            motion: cfg.motion,
            replan: cfg.replan,
            a: 0,
            b: 0,
            b_approach: 0,
            b_carry_out: 0,
            b_final_fetch: 0,
            a_plus_b: 0,
            task_time: 0.0,
            success: false,
            failure_kind: Some(RowFailure::NoPlan),
            failure: error.to_string(),
            disturbed: 0,
            pushed_off: 0,
            travel: 0.0,
            steps: 0,
            wall_mm: None,
            wall_what: String::new(),
            overlap_mm: None,
            overlap_what: String::new(),
            plan_time_us: PlanTime(None),
            digest: None,
            scene_digest,
        }
    }

    /// Whether the planner found a plan (the episode ran).
    pub fn planned(&self) -> bool {
        self.failure_kind != Some(RowFailure::NoPlan)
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
        let mut s = self.cells().join(",");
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

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Split one CSV line (RFC 4180 quoting) into its cells.
    fn split_csv(line: &str) -> Vec<String> {
        let (mut cells, mut cur, mut quoted, mut chars) =
            (Vec::new(), String::new(), false, line.chars().peekable());
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                ('"', _) => quoted = !quoted,
                (',', false) => cells.push(std::mem::take(&mut cur)),
                _ => cur.push(c),
            }
        }
        cells.push(cur);
        cells
    }

    fn no_plan_row(error: &str) -> Row {
        Row::no_plan(
            7,
            Preset::Paper,
            9,
            PlannerKind::Exact,
            &SimConfig::default(),
            &error,
            declutter_geom::Fnv1a::of(b"scene"),
        )
    }

    #[test]
    fn quoting_is_only_where_a_cell_needs_it() {
        assert_eq!(quote("a,b"), "\"a,b\"");
        assert_eq!(quote("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(quote("plain"), "plain");
    }

    #[test]
    fn every_line_has_the_headers_cells_in_its_order_and_json_has_its_keys() {
        let header = split_csv(Row::csv_header().trim_end());
        assert_eq!(header.len(), 27);
        let mut timed = no_plan_row("search limit: 5, \"sets\"\nover");
        timed.plan_time_us = PlanTime(Some(12.0));
        timed.wall_mm = Some(-0.5);
        for row in [no_plan_row("plain"), timed] {
            let line = row.csv_line();
            let cells = split_csv(line.strip_suffix('\n').expect("a newline"));
            assert_eq!(cells.len(), header.len(), "{line}");
            let at = |name: &str| &cells[header.iter().position(|h| h == name).unwrap()];
            assert_eq!(at("seed"), "7");
            assert_eq!(at("planner"), "exact");
            assert_eq!(at("motion"), "routed");
            assert_eq!(at("failure_kind"), "no_plan");
            assert_eq!(at("failure"), &row.failure);
            assert_eq!(at("digest"), "");
            assert_eq!(at("scene_digest"), &format!("{:016x}", row.scene_digest.0));
            assert_eq!(
                at("wall_mm"),
                &row.wall_mm.map_or(String::new(), |v| v.to_string())
            );
            assert_eq!(
                at("plan_time_us"),
                if row.plan_time_us.0.is_some() {
                    "12.0"
                } else {
                    ""
                }
            );
            // The JSON line has the same keys in the same order, and reads back.
            let json = row.json_line();
            let keys: Vec<String> = serde_json::from_str::<serde_json::Value>(&json)
                .unwrap()
                .as_object()
                .unwrap()
                .keys()
                .cloned()
                .collect();
            let mut sorted = header.clone();
            sorted.sort();
            assert_eq!(keys, sorted, "serde_json sorts keys; the sets must agree");
            let at: Vec<usize> = header
                .iter()
                .map(|h| {
                    json.find(&format!("\"{h}\":"))
                        .expect("every column is a key")
                })
                .collect();
            assert!(
                at.windows(2).all(|w| w[0] < w[1]),
                "keys out of column order"
            );
            assert_eq!(serde_json::from_str::<Row>(&json).unwrap(), row);
        }
    }

    #[test]
    fn failure_kinds_round_trip_by_name_and_order_by_name() {
        for k in RowFailure::ALL {
            assert_eq!(k.name().parse::<RowFailure>(), Ok(k));
        }
        let mut names: Vec<&str> = RowFailure::ALL.iter().map(|k| k.name()).collect();
        let mut kinds = RowFailure::ALL.to_vec();
        names.sort_unstable();
        kinds.sort();
        assert_eq!(kinds.iter().map(|k| k.name()).collect::<Vec<_>>(), names);
        assert!("no-plan".parse::<RowFailure>().is_err());
    }
}
