//! A sweep: generate each seed's scene, run every planner on it, stream one row per
//! episode to `episodes.csv` and `episodes.jsonl`, in parallel, resumably.
//!
//! Episodes are ordered seed-major (for each seed, the planners in the order given), and are
//! computed in chunks of seeds in parallel but written in that order, so the files are the
//! same bytes for any number of jobs. Each row is written whole and flushed before the next
//! chunk starts; `manifest.json` records the arguments. Restarted with the same arguments,
//! a sweep keeps the complete rows already written (a row cut short by a kill is dropped)
//! and goes on from there; with other arguments it refuses.

use crate::error::{io, Error, Result};
use crate::row::{PlanTime, Row};
use crate::summary::{Summary, SummaryBuilder};
use declutter_geom::{generate, GenParams, Preset, Scene, ShapeFamily};
use declutter_plan::{Planner, PlannerKind};
use declutter_record::{RecordOptions, Recorder};
use declutter_sim::{run_episode, NoObserver, SimConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// Whether `shapes` is the default (for serde).
fn is_discs(shapes: &ShapeFamily) -> bool {
    *shapes == ShapeFamily::Discs
}

/// Seeds computed in parallel before their rows are written.
const CHUNK: usize = 32;

/// What to sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spec {
    /// Scene preset.
    pub preset: Preset,
    /// The objects' shapes (`declutter gen --shapes`). Left out of `manifest.json` for
    /// discs, so a disc sweep's manifest is what it always was.
    #[serde(default, skip_serializing_if = "is_discs")]
    pub shapes: ShapeFamily,
    /// Obstacles per scene.
    pub obstacles: usize,
    /// First seed.
    pub seed_start: u64,
    /// One past the last seed.
    pub seed_end: u64,
    /// Planners, in row order.
    pub planners: Vec<PlannerKind>,
    /// Simulation parameters (motion, replanning, …).
    pub config: SimConfig,
    /// This run's slice `(k, n)`: the k-th (1-based) of n near-equal consecutive slices of
    /// the seeds.
    pub shard: Option<(u64, u64)>,
    /// Measure each plan's wall time into the rows' `plan_time_us` (off by default: wall
    /// time differs from run to run, so timed rows are not reproducible bytes).
    #[serde(default)]
    pub time_plans: bool,
}

impl Spec {
    /// Check the arguments; each error names the one at fault.
    ///
    /// # Errors
    /// [`Error::Spec`].
    pub fn validate(&self) -> Result<()> {
        if self.seed_end <= self.seed_start {
            return Err(Error::Spec(format!(
                "--seeds {}..{} is empty",
                self.seed_start, self.seed_end
            )));
        }
        if self.planners.is_empty() {
            return Err(Error::Spec("--planners names no planner".into()));
        }
        if self.shapes != ShapeFamily::Discs && self.config.replan {
            return Err(Error::Spec(format!(
                "--shapes {}: replanning takes discs only so far",
                self.shapes.name()
            )));
        }
        if let Some((k, n)) = self.shard {
            if n == 0 || k == 0 || k > n {
                return Err(Error::Spec(format!(
                    "--shard {k}/{n}: expected K/N with 1 <= K <= N"
                )));
            }
        }
        self.config
            .validate()
            .map_err(|e| Error::Spec(e.to_string()))
    }

    /// The seeds this run covers (its shard's slice).
    pub fn seeds(&self) -> std::ops::Range<u64> {
        let (a, b) = (self.seed_start, self.seed_end);
        match self.shard {
            None => a..b,
            Some((k, n)) => {
                let len = b - a;
                let at = |i: u64| a + len * i / n;
                at(k - 1)..at(k)
            }
        }
    }

    /// The episodes this run writes.
    pub fn episodes(&self) -> usize {
        (self.seeds().end - self.seeds().start) as usize * self.planners.len()
    }

    /// The scene of `seed`.
    ///
    /// # Errors
    /// [`Error::Episode`] if the generator fails.
    pub fn scene(&self, seed: u64) -> Result<Scene> {
        let mut params = GenParams::new(self.preset, seed, self.obstacles);
        params.shapes = self.shapes;
        let doc = generate(&params).map_err(|e| Error::Episode {
            seed,
            why: e.to_string(),
        })?;
        Scene::new(doc).map_err(|e| Error::Episode {
            seed,
            why: e.to_string(),
        })
    }
}

/// Where failed episodes are recorded, and from how many collisions on.
#[derive(Debug, Clone, PartialEq)]
pub struct FailureRecordings {
    /// The directory (created if missing).
    pub dir: PathBuf,
    /// Record episodes with more than this many collisions as well as failed ones.
    pub collisions_over: usize,
}

/// The files of a run in `dir`.
pub struct RunFiles {
    /// `episodes.csv`.
    pub csv: PathBuf,
    /// `episodes.jsonl`.
    pub jsonl: PathBuf,
    /// `manifest.json`.
    pub manifest: PathBuf,
}

impl RunFiles {
    /// The files in `dir`.
    pub fn in_dir(dir: &Path) -> RunFiles {
        RunFiles {
            csv: dir.join("episodes.csv"),
            jsonl: dir.join("episodes.jsonl"),
            manifest: dir.join("manifest.json"),
        }
    }
}

/// Walk the first `limit` complete (newline-ended) lines of `path`, calling `f` with each
/// line's 1-based number and text; a last line without its newline (cut short by a kill)
/// is not a line. Returns how many lines were walked and the bytes they take.
fn walk_lines(
    path: &Path,
    limit: usize,
    mut f: impl FnMut(usize, &str) -> Result<()>,
) -> Result<(usize, u64)> {
    let mut r = BufReader::new(File::open(path).map_err(io("read", path))?);
    let (mut count, mut len, mut line) = (0, 0u64, String::new());
    while count < limit {
        line.clear();
        let n = r.read_line(&mut line).map_err(io("read", path))?;
        if n == 0 || !line.ends_with('\n') {
            break;
        }
        count += 1;
        len += n as u64;
        f(count, &line)?;
    }
    Ok((count, len))
}

/// Call `f` with each of the first `limit` complete rows of `path` (a JSONL file).
pub(crate) fn for_each_row(path: &Path, limit: usize, mut f: impl FnMut(Row)) -> Result<()> {
    if limit == 0 {
        return Ok(());
    }
    walk_lines(path, limit, |k, line| {
        let row: Row = serde_json::from_str(line).map_err(|e| Error::BadRow {
            path: path.display().to_string(),
            line: k,
            why: e.to_string(),
        })?;
        f(row);
        Ok(())
    })?;
    Ok(())
}

/// Read the complete rows of `path` (a JSONL file); a last line without its newline (cut
/// short by a kill) is not a row.
///
/// # Errors
/// [`Error::Io`], or [`Error::BadRow`] for a complete line that is not a row.
pub fn read_rows(path: &Path) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for_each_row(path, usize::MAX, |r| rows.push(r))?;
    Ok(rows)
}

/// The number of complete lines of `path`.
pub(crate) fn complete_lines(path: &Path) -> Result<usize> {
    Ok(walk_lines(path, usize::MAX, |_, _| Ok(()))?.0)
}

/// The byte length of the first `lines` complete lines of `path`.
fn lines_prefix(path: &Path, lines: usize) -> Result<u64> {
    Ok(walk_lines(path, lines, |_, _| Ok(()))?.1)
}

/// Open `path` for appending after cutting it to `len` bytes.
fn append_after(path: &Path, len: u64) -> Result<File> {
    let f = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(io("open", path))?;
    f.set_len(len).map_err(io("truncate", path))?;
    let mut f = f;
    std::io::Seek::seek(&mut f, std::io::SeekFrom::End(0)).map_err(io("seek", path))?;
    Ok(f)
}

/// Progress: called with (episodes done, episodes in the run) after every chunk.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// What a finished run holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Episodes in the files (the resumed ones included).
    pub episodes: usize,
    /// Their summary.
    pub summary: Summary,
}

/// Run `spec` into `dir` with `jobs` threads, resuming what is there, recording failures
/// if asked. Rows are streamed to the files and into the summary, not kept. The machine's
/// facts go to `machine.json` ([`crate::arena::Machine`]).
///
/// # Errors
/// Bad arguments, an unusable directory, another run's directory, I/O, or a seed whose
/// scene cannot be generated or planned.
///
/// ```
/// use declutter_lab::{run, Spec};
/// use declutter_plan::PlannerKind;
///
/// let dir = std::env::temp_dir().join(format!("declutter-lab-doc-{}", std::process::id()));
/// let spec = Spec {
///     preset: declutter_geom::Preset::Paper,
///     shapes: declutter_geom::ShapeFamily::Discs,
///     obstacles: 9,
///     seed_start: 0,
///     seed_end: 2,
///     planners: vec![PlannerKind::MinRearrange, PlannerKind::Baseline],
///     config: declutter_sim::SimConfig::default(),
///     shard: None,
///     time_plans: false,
/// };
/// let out = run(&spec, &dir, 2, None, &|_, _| {}).unwrap();
/// assert_eq!(out.episodes, 4);
/// assert_eq!(out.summary.planners[1].planner, PlannerKind::Baseline);
/// assert!(dir.join("episodes.csv").exists() && dir.join("episodes.jsonl").exists());
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn run(
    spec: &Spec,
    dir: &Path,
    jobs: usize,
    failures: Option<&FailureRecordings>,
    progress: Progress<'_>,
) -> Result<Outcome> {
    spec.validate()?;
    let started = std::time::Instant::now();
    let files = RunFiles::in_dir(dir);
    let kept = prepare(spec, dir, &files)?;
    // The machine's facts, apart from the manifest (which must stay byte-identical for a
    // resume): kept from the first start, the wall-clock time added up over resumptions.
    let mut machine = crate::arena::Machine::read(dir)?.unwrap_or_else(crate::arena::Machine::here);
    machine.write(dir)?;
    let mut summary = SummaryBuilder::default();
    for_each_row(&files.jsonl, kept, |row| summary.push(row))?;
    let (mut csv, mut jsonl) = open_for_append(&files, kept)?;
    if let Some(f) = failures {
        std::fs::create_dir_all(&f.dir).map_err(io("create", &f.dir))?;
    }
    let pool = pool(jobs)?;
    let per_seed = spec.planners.len();
    let seeds = spec.seeds();
    let first = seeds.start + (kept / per_seed) as u64;
    let total = spec.episodes();
    let mut done = kept;
    progress(done, total);
    let todo: Vec<u64> = (first..seeds.end).collect();
    for chunk in todo.chunks(CHUNK) {
        let rows: Vec<Vec<Row>> = pool.install(|| {
            chunk
                .par_iter()
                .map(|&seed| seed_rows(spec, seed, failures))
                .collect::<Result<_>>()
        })?;
        for row in rows.into_iter().flatten() {
            csv.write_all(row.csv_line().as_bytes())
                .map_err(io("write", &files.csv))?;
            jsonl
                .write_all(row.json_line().as_bytes())
                .map_err(io("write", &files.jsonl))?;
            summary.push(row);
            done += 1;
        }
        csv.flush().map_err(io("write", &files.csv))?;
        jsonl.flush().map_err(io("write", &files.jsonl))?;
        progress(done, total);
    }
    machine.elapsed_s += started.elapsed().as_secs_f64();
    machine.write(dir)?;
    Ok(Outcome {
        episodes: done,
        summary: summary.finish(),
    })
}

/// The rows of `spec` in memory, in the files' order (seed, then the planners as given),
/// on `jobs` threads: what [`run`] streams to `episodes.jsonl`, for callers that want the
/// rows and no files (the Python package). The same rows for any number of jobs.
///
/// # Errors
/// Bad arguments, or a seed whose scene cannot be generated or planned.
pub fn rows(spec: &Spec, jobs: usize) -> Result<Vec<Row>> {
    spec.validate()?;
    let seeds: Vec<u64> = spec.seeds().collect();
    let rows: Vec<Vec<Row>> = pool(jobs)?.install(|| {
        seeds
            .par_iter()
            .map(|&seed| seed_rows(spec, seed, None))
            .collect::<Result<_>>()
    })?;
    Ok(rows.into_iter().flatten().collect())
}

/// A pool of `jobs` threads (at least one), for one run: gone when dropped.
fn pool(jobs: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| Error::Spec(format!("--jobs {jobs}: {e}")))
}

/// Make `dir` ready: a new run writes the manifest and the CSV header; a run with the same
/// manifest resumes with its complete rows (their number is returned); anything else is
/// refused.
fn prepare(spec: &Spec, dir: &Path, files: &RunFiles) -> Result<usize> {
    std::fs::create_dir_all(dir).map_err(io("create", dir))?;
    let manifest = serde_json::to_string_pretty(spec).expect("a spec serializes") + "\n";
    match std::fs::read_to_string(&files.manifest) {
        Ok(existing) if existing == manifest => {
            // The rows both files hold whole (a kill may cut either one shorter), and whole
            // seeds only: a seed's rows go out together.
            let lines = |p: &Path| -> Result<usize> {
                if p.exists() {
                    complete_lines(p)
                } else {
                    Ok(0)
                }
            };
            let keep = lines(&files.jsonl)?.min(lines(&files.csv)?.saturating_sub(1));
            let per_seed = spec.planners.len();
            Ok(keep / per_seed * per_seed)
        }
        Ok(existing) => Err(Error::OtherRun {
            dir: dir.display().to_string(),
            what: first_difference(&existing, &manifest),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            if files.jsonl.exists() || files.csv.exists() {
                return Err(Error::OtherRun {
                    dir: dir.display().to_string(),
                    what: "episode files without a manifest".into(),
                });
            }
            declutter_files::write_atomic(&files.manifest, manifest.as_bytes())?;
            Ok(0)
        }
        Err(e) => Err(io("read", &files.manifest)(e)),
    }
}

/// The first key whose value differs between two manifests.
fn first_difference(a: &str, b: &str) -> String {
    let (Ok(a), Ok(b)) = (
        serde_json::from_str::<serde_json::Value>(a),
        serde_json::from_str::<serde_json::Value>(b),
    ) else {
        return "an unreadable manifest".into();
    };
    let keys = [
        "preset",
        "obstacles",
        "seed_start",
        "seed_end",
        "planners",
        "config",
        "shard",
        "time_plans",
    ];
    keys.iter()
        .find(|k| a.get(**k) != b.get(**k))
        .map_or_else(|| "the manifest".into(), |k| (*k).to_string())
}

/// Open both row files for appending after the first `rows` complete rows (writing the CSV
/// header first in a new run).
fn open_for_append(files: &RunFiles, rows: usize) -> Result<(File, File)> {
    let new = !files.csv.exists();
    let csv_len = if new {
        0
    } else {
        lines_prefix(&files.csv, rows + 1)?
    };
    let mut csv = append_after(&files.csv, csv_len)?;
    if csv_len == 0 {
        csv.write_all(Row::csv_header().as_bytes())
            .map_err(io("write", &files.csv))?;
    }
    let jsonl_len = if files.jsonl.exists() {
        lines_prefix(&files.jsonl, rows)?
    } else {
        0
    };
    let jsonl = append_after(&files.jsonl, jsonl_len)?;
    Ok((csv, jsonl))
}

/// Every planner's row on `seed`, recording the failures if asked.
fn seed_rows(spec: &Spec, seed: u64, failures: Option<&FailureRecordings>) -> Result<Vec<Row>> {
    let scene = spec.scene(seed)?;
    let digest = scene.doc().digest();
    let cfg = &spec.config;
    spec.planners
        .iter()
        .map(|&k| {
            let started = spec.time_plans.then(std::time::Instant::now);
            let plan = match k.plan(&scene) {
                Ok(plan) => plan,
                Err(e) => {
                    let (preset, obstacles) = (spec.preset, spec.obstacles);
                    return Ok(Row::no_plan(seed, preset, obstacles, k, cfg, &e, digest));
                }
            };
            let plan_time = started.map(|t| t.elapsed().as_secs_f64() * 1e6);
            let ep = run_episode(&scene, &plan, cfg, &mut NoObserver);
            let mut row = Row::new(
                seed,
                spec.preset,
                spec.obstacles,
                k,
                cfg.replan,
                &ep.metrics,
                digest,
            );
            row.plan_time_us = PlanTime(plan_time);
            if let Some(f) = failures {
                if !row.success || row.b > f.collisions_over {
                    let path = f.dir.join(format!("seed{seed}-{}.mcap", k.name()));
                    record(&scene, &plan, cfg, &path, seed)?;
                }
            }
            Ok(row)
        })
        .collect()
}

/// Record one episode again (it is deterministic) to `path`.
fn record(
    scene: &Scene,
    plan: &declutter_plan::Plan,
    cfg: &SimConfig,
    path: &Path,
    seed: u64,
) -> Result<()> {
    let opts = RecordOptions {
        seed: Some(seed),
        writer_thread: false,
        ..RecordOptions::default()
    };
    let mut rec = Recorder::create(path, scene, plan, cfg, opts)?;
    let ep = run_episode(scene, plan, cfg, &mut rec);
    rec.finish(&ep)?;
    Ok(())
}
