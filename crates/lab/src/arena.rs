//! Planner Arena: an experiment as an OMPL benchmark log, and a directory of experiments as
//! the SQLite database that OMPL's `ompl_benchmark_statistics.py` builds from such logs and
//! Planner Arena reads.
//!
//! One experiment per run directory (one scene family: preset, obstacles, motion,
//! replanning), one planner block per planner, one run per episode. Run properties, in
//! order ([`RUN_PROPERTIES`]): `time` (planning time, s; empty unless the sweep timed its
//! plans) and `solved` (a plan was found) — the two columns Planner Arena's views need —
//! then `success`, `relocations` (A), `collisions` (B), `a_plus_b`, `task_time`, `travel`,
//! `seed`, and, when the experiment ran the exact planner, `minimum_relocations` (the exact
//! planner's minimum for that seed's scene) and `relocations_above_minimum` (A less it). The
//! sweep does not run the plans' analyses, so there is no analysis time to report.
//!
//! Facts of the machine — host name, CPU, date, wall-clock time — are kept apart from the
//! manifest (which must stay byte-identical for a run to resume) in `machine.json`, written
//! when a run starts and completed when it ends ([`Machine`]).
//!
//! The database is written directly with the parser's own table definitions, each value
//! bound as the text the log holds, so SQLite's column affinities store exactly what the
//! parser stores: the same tables, columns and values (tested against the official script).
//! The parser's views (best planner configurations) are not created: it makes them itself
//! when asked (`ompl_benchmark_statistics.py -v`).

use crate::error::{io, Error, Result};
use crate::row::Row;
use crate::sweep::{read_rows, RunFiles, Spec};
use declutter_geom::ShapeFamily;
use declutter_plan::{Planner, PlannerKind};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// The machine an experiment ran on, and when: `machine.json` beside the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    /// Host name.
    pub hostname: String,
    /// CPU model and count (from `/proc/cpuinfo` where there is one).
    pub cpu: String,
    /// When the run started, UTC, `YYYY-MM-DD HH:MM:SS`.
    pub date: String,
    /// Wall-clock seconds the run took (all its resumptions together); 0 until it ends.
    pub elapsed_s: f64,
}

impl Machine {
    /// This machine, now.
    pub fn here() -> Machine {
        let hostname = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .ok()
            .or_else(|| std::env::var("HOSTNAME").ok())
            .map(|h| h.trim().to_string())
            .filter(|h| !h.is_empty())
            .unwrap_or_else(|| "unknown".into());
        Machine {
            hostname,
            cpu: cpu_info(),
            date: utc_now(),
            elapsed_s: 0.0,
        }
    }

    /// `machine.json` of run directory `dir`, if it has one.
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::BadRow`] for an unreadable or malformed file.
    pub fn read(dir: &Path) -> Result<Option<Machine>> {
        let path = dir.join("machine.json");
        match std::fs::read_to_string(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(io("read", &path)(e)),
            Ok(text) => serde_json::from_str(&text)
                .map(Some)
                .map_err(|e| Error::BadRow {
                    path: path.display().to_string(),
                    line: 1,
                    why: e.to_string(),
                }),
        }
    }

    /// Write `machine.json` into `dir` (atomically).
    ///
    /// # Errors
    /// [`Error::File`] when it cannot be written.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("a machine serializes") + "\n";
        declutter_files::write_atomic(&dir.join("machine.json"), text.as_bytes())?;
        Ok(())
    }
}

/// The CPU's model name and how many logical CPUs there are.
fn cpu_info() -> String {
    let text = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let models: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("model name"))
        .filter_map(|l| l.split_once(':').map(|(_, m)| m.trim()))
        .collect();
    match models.first() {
        Some(m) => format!("{} x {m}", models.len()),
        None => std::thread::available_parallelism()
            .map_or_else(|_| "unknown CPU".into(), |n| format!("{n} CPUs")),
    }
}

/// Now, UTC, as `YYYY-MM-DD HH:MM:SS` (the civil date from the Unix day count, so no date
/// crate is needed for one timestamp).
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Howard Hinnant's civil_from_days.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// The run properties of every experiment (see the module doc).
pub const RUN_PROPERTIES: [(&str, &str); 9] = [
    ("time", "REAL"),
    ("solved", "BOOLEAN"),
    ("success", "BOOLEAN"),
    ("relocations", "INTEGER"),
    ("collisions", "INTEGER"),
    ("a_plus_b", "INTEGER"),
    ("task_time", "REAL"),
    ("travel", "REAL"),
    ("seed", "INTEGER"),
];

/// The two properties an experiment with the exact planner adds.
const MINIMUM_PROPERTIES: [(&str, &str); 2] = [
    ("minimum_relocations", "INTEGER"),
    ("relocations_above_minimum", "INTEGER"),
];

fn bit(b: bool) -> String {
    u8::from(b).to_string()
}

fn values(r: &Row, minimum: Option<usize>) -> Vec<String> {
    let time = r
        .plan_time_us
        .0
        .map_or(String::new(), |us| (us / 1e6).to_string());
    let mut v = vec![
        time,
        bit(r.planned()),
        bit(r.success),
        r.a.to_string(),
        r.b.to_string(),
        r.a_plus_b.to_string(),
        r.task_time.to_string(),
        r.travel.to_string(),
        r.seed.to_string(),
    ];
    if let Some(m) = minimum {
        v.push(m.to_string());
        v.push((r.a as i64 - m as i64).to_string());
    }
    v
}

/// One experiment as Planner Arena sees it: a run directory read back.
#[derive(Debug, Clone)]
pub struct ArenaExperiment {
    /// `preset-nN-motion[-replan]`.
    pub name: String,
    /// The run's arguments (its manifest).
    pub spec: Spec,
    /// The machine, where `machine.json` says (else unknown).
    pub machine: Machine,
    /// Its rows, in the files' order.
    pub rows: Vec<Row>,
    /// The exact planner's minimum per seed, when the experiment ran it.
    pub minimum: Option<BTreeMap<u64, usize>>,
}

impl ArenaExperiment {
    /// Read the run in `dir` (`manifest.json`, `machine.json`, `episodes.jsonl`). With the
    /// exact planner among its planners, each seed's scene is planned again by it for the
    /// minimum (deterministic; a seed it cannot plan has none).
    ///
    /// # Errors
    /// An unreadable or malformed manifest or row file.
    pub fn load(dir: &Path) -> Result<ArenaExperiment> {
        let files = RunFiles::in_dir(dir);
        let text = std::fs::read_to_string(&files.manifest).map_err(io("read", &files.manifest))?;
        let spec: Spec = serde_json::from_str(&text).map_err(|e| Error::BadRow {
            path: files.manifest.display().to_string(),
            line: 1,
            why: e.to_string(),
        })?;
        let rows = read_rows(&files.jsonl)?;
        let machine = Machine::read(dir)?.unwrap_or(Machine {
            hostname: "unknown".into(),
            cpu: "unknown".into(),
            date: "unknown".into(),
            elapsed_s: 0.0,
        });
        let minimum = spec.planners.contains(&PlannerKind::Exact).then(|| {
            let mut seeds: Vec<u64> = rows.iter().map(|r| r.seed).collect();
            seeds.dedup();
            seeds
                .into_iter()
                .filter_map(|s| {
                    let scene = spec.scene(s).ok()?;
                    // PlannerKind plans boxes and polygons too (the Exact type plans discs).
                    Some((s, PlannerKind::Exact.plan(&scene).ok()?.relocations.len()))
                })
                .collect()
        });
        let motion = spec.config.motion.name();
        let replan = if spec.config.replan { "-replan" } else { "" };
        // Boxes and polygons are named; discs, the paper's, are not (their names unchanged).
        let shapes = match spec.shapes {
            ShapeFamily::Discs => String::new(),
            other => format!("-{}", other.name()),
        };
        Ok(ArenaExperiment {
            name: format!(
                "{}-n{}{shapes}-{motion}{replan}",
                spec.preset.name(),
                spec.obstacles
            ),
            spec,
            machine,
            rows,
            minimum,
        })
    }

    /// Read run directories `dirs` as experiments: shards of one sweep (the same
    /// arguments but the shard) become one experiment, their rows in seed order; others
    /// stay apart, in the order first met.
    ///
    /// # Errors
    /// As [`ArenaExperiment::load`].
    pub fn load_all(dirs: &[impl AsRef<Path>]) -> Result<Vec<ArenaExperiment>> {
        let mut out: Vec<ArenaExperiment> = Vec::new();
        for dir in dirs {
            let mut e = ArenaExperiment::load(dir.as_ref())?;
            e.spec.shard = None;
            match out.iter_mut().find(|o| o.spec == e.spec) {
                Some(o) => {
                    o.rows.append(&mut e.rows);
                    let order = |k: PlannerKind| o.spec.planners.iter().position(|&p| p == k);
                    o.rows.sort_by_key(|r| (r.seed, order(r.planner)));
                    if let (Some(m), Some(more)) = (o.minimum.as_mut(), e.minimum) {
                        m.extend(more);
                    }
                    o.machine.elapsed_s += e.machine.elapsed_s;
                }
                None => out.push(e),
            }
        }
        Ok(out)
    }

    /// The experiment's properties: `(name, type, value)`.
    fn properties(&self) -> Vec<(&'static str, &'static str, String)> {
        let s = &self.spec;
        let mut props = vec![
            ("preset", "VARCHAR(32)", s.preset.name().to_string()),
            ("obstacles", "INTEGER", s.obstacles.to_string()),
            ("motion", "VARCHAR(16)", s.config.motion.name().to_string()),
            ("replan", "BOOLEAN", bit(s.config.replan)),
            ("seed_start", "INTEGER", s.seed_start.to_string()),
            ("seed_end", "INTEGER", s.seed_end.to_string()),
        ];
        if s.shapes != ShapeFamily::Discs {
            props.insert(1, ("shapes", "VARCHAR(16)", s.shapes.name().to_string()));
        }
        props
    }

    /// The run property columns: [`RUN_PROPERTIES`], and the minimum's two with exact.
    fn run_columns(&self) -> Vec<(&'static str, &'static str)> {
        let mut c = RUN_PROPERTIES.to_vec();
        if self.minimum.is_some() {
            c.extend(MINIMUM_PROPERTIES);
        }
        c
    }

    /// The planners in the order given, each with its rows' property values.
    fn runs(&self) -> Vec<(PlannerKind, Vec<Vec<String>>)> {
        self.spec
            .planners
            .iter()
            .map(|&k| {
                let runs = self
                    .rows
                    .iter()
                    .filter(|r| r.planner == k)
                    .map(|r| {
                        let m = self.minimum.as_ref().and_then(|m| m.get(&r.seed).copied());
                        let mut v = values(r, m);
                        if self.minimum.is_some() && m.is_none() {
                            v.extend([String::new(), String::new()]);
                        }
                        v
                    })
                    .collect();
                (k, runs)
            })
            .collect()
    }

    /// The setup text: the manifest (the run's arguments).
    fn setup(&self) -> String {
        serde_json::to_string_pretty(&self.spec).expect("a spec serializes") + "\n"
    }

    /// Seconds per run: the time limit's base (the scaled limit adds per fetch cycle).
    fn time_limit(&self) -> f64 {
        self.spec.config.time_limit.seconds()
    }

    /// The experiment as an OMPL benchmark log (OMPL's published grammar, read by
    /// `ompl_benchmark_statistics.py`).
    pub fn ompl_log(&self) -> String {
        let mut s = String::new();
        let runs = self.runs();
        let per_planner = runs.first().map_or(0, |(_, r)| r.len());
        let props = self.properties();
        let _ = writeln!(s, "declutter version {}", env!("CARGO_PKG_VERSION"));
        let _ = writeln!(s, "Experiment {}", self.name);
        let _ = writeln!(s, "{} experiment properties", props.len());
        for (name, ty, value) in &props {
            let _ = writeln!(s, "{name} {ty} = {value}");
        }
        let _ = writeln!(s, "Running on {}", self.machine.hostname.replace(' ', "_"));
        let _ = writeln!(s, "Starting at {}", self.machine.date);
        let _ = write!(s, "<<<|\n{}|>>>\n", self.setup());
        let _ = write!(s, "<<<|\n{}\n|>>>\n", self.machine.cpu);
        let _ = writeln!(s, "{} is the random seed", self.spec.seed_start);
        let _ = writeln!(s, "{} seconds per run", self.time_limit());
        let _ = writeln!(s, "0 MB per run");
        let _ = writeln!(s, "{per_planner} runs per planner");
        let _ = writeln!(
            s,
            "{} seconds spent to collect the data",
            self.machine.elapsed_s
        );
        let _ = writeln!(s, "0 enum types");
        let _ = writeln!(s, "{} planners", runs.len());
        let columns = self.run_columns();
        for (k, rows) in &runs {
            let _ = writeln!(s, "{}", k.name());
            let _ = writeln!(s, "0 common properties");
            let _ = writeln!(s, "{} properties for each run", columns.len());
            for (name, ty) in &columns {
                let _ = writeln!(s, "{name} {ty}");
            }
            let _ = writeln!(s, "{} runs", rows.len());
            for v in rows {
                for x in v {
                    let _ = write!(s, "{x}; ");
                }
                s.push('\n');
            }
            s.push_str(".\n");
        }
        s
    }
}

/// The tables exactly as `ompl_benchmark_statistics.py` creates them.
const TABLES: &str = "CREATE TABLE IF NOT EXISTS experiments
        (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512),
        totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER,
        version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT,
        date DATETIME, seed VARCHAR(24), setup TEXT);
        CREATE TABLE IF NOT EXISTS plannerConfigs
        (id INTEGER PRIMARY KEY AUTOINCREMENT,
        name VARCHAR(512) NOT NULL, settings TEXT);
        CREATE TABLE IF NOT EXISTS enums
        (name VARCHAR(512), value INTEGER, description TEXT,
        PRIMARY KEY (name, value));
        CREATE TABLE IF NOT EXISTS runs
        (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
        FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
        FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
        CREATE TABLE IF NOT EXISTS progress
        (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
        FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE)";

/// Write `experiments` into one SQLite database at `path` (whole or not at all): the
/// database `ompl_benchmark_statistics.py` makes from their logs.
///
/// # Errors
/// [`Error::File`] when the file cannot be created or moved into place, [`Error::Sqlite`]
/// when SQLite refuses.
pub fn write_sqlite(experiments: &[ArenaExperiment], path: &Path) -> Result<()> {
    let file = declutter_files::AtomicFile::create(path)?;
    let sql = |e: rusqlite::Error| Error::Sqlite {
        path: path.display().to_string(),
        why: e.to_string(),
    };
    {
        let mut db = rusqlite::Connection::open(file.temp_path()).map_err(sql)?;
        let tx = db.transaction().map_err(sql)?;
        tx.execute_batch(TABLES).map_err(sql)?;
        for e in experiments {
            insert(&tx, e).map_err(sql)?;
        }
        tx.commit().map_err(sql)?;
    }
    file.commit()?;
    Ok(())
}

/// Add columns `columns` to `table` where it has none of that name (as the parser does).
fn add_columns(
    tx: &rusqlite::Transaction<'_>,
    table: &str,
    columns: &[(&str, &str)],
) -> rusqlite::Result<()> {
    let have: Vec<String> = tx
        .prepare(&format!("PRAGMA table_info({table})"))?
        .query_map([], |r| r.get::<_, String>(1))?
        .collect::<rusqlite::Result<_>>()?;
    for (name, ty) in columns {
        if !have.iter().any(|h| h == name) {
            tx.execute_batch(&format!("ALTER TABLE {table} ADD {name} {ty}"))?;
        }
    }
    Ok(())
}

/// Optional text: `None` for an empty value (the parser's `None if not x`).
fn text(v: &str) -> Option<&str> {
    (!v.is_empty()).then_some(v)
}

fn insert(tx: &rusqlite::Transaction<'_>, e: &ArenaExperiment) -> rusqlite::Result<()> {
    let runs = e.runs();
    let per_planner = runs.first().map_or(0, |(_, r)| r.len());
    let experiment = insert_experiment(tx, e, per_planner)?;
    let columns = e.run_columns();
    add_columns(tx, "runs", &columns)?;
    let names: Vec<&str> = ["experimentid", "plannerid"]
        .into_iter()
        .chain(columns.iter().map(|(n, _)| *n))
        .collect();
    let marks = vec!["?"; names.len()].join(",");
    let sql = format!("INSERT INTO runs ({}) VALUES ({marks})", names.join(","));
    for (k, rows) in runs {
        let planner = planner_id(tx, k.name())?;
        let mut stmt = tx.prepare(&sql)?;
        let (exp, plan) = (experiment.to_string(), planner.to_string());
        for v in rows {
            let row: Vec<Option<&str>> = [Some(exp.as_str()), Some(plan.as_str())]
                .into_iter()
                .chain(v.iter().map(|x| text(x)))
                .collect();
            stmt.execute(rusqlite::params_from_iter(row.iter()))?;
        }
    }
    Ok(())
}

/// The experiment's row, `per_planner` runs per planner (its property columns added first,
/// in name order as the parser adds them); its id.
fn insert_experiment(
    tx: &rusqlite::Transaction<'_>,
    e: &ArenaExperiment,
    per_planner: usize,
) -> rusqlite::Result<i64> {
    let props = e.properties();
    let mut cols: Vec<(&str, &str)> = props.iter().map(|(n, t, _)| (*n, *t)).collect();
    cols.sort();
    add_columns(tx, "experiments", &cols)?;
    let mut names = vec![
        "name",
        "totaltime",
        "timelimit",
        "memorylimit",
        "runcount",
        "version",
        "hostname",
        "cpuinfo",
        "date",
        "seed",
        "setup",
    ];
    names.extend(props.iter().map(|(n, _, _)| *n));
    let mut values: Vec<String> = vec![
        e.name.clone(),
        e.machine.elapsed_s.to_string(),
        e.time_limit().to_string(),
        "0".into(),
        per_planner.to_string(),
        format!("declutter {}", env!("CARGO_PKG_VERSION")),
        e.machine.hostname.replace(' ', "_"),
        format!("{}\n", e.machine.cpu),
        e.machine.date.clone(),
        e.spec.seed_start.to_string(),
        e.setup(),
    ];
    values.extend(props.into_iter().map(|(_, _, v)| v));
    let marks = vec!["?"; names.len()].join(",");
    tx.execute(
        &format!(
            "INSERT INTO experiments ({}) VALUES ({marks})",
            names.join(",")
        ),
        rusqlite::params_from_iter(values.iter()),
    )?;
    Ok(tx.last_insert_rowid())
}

/// The id of planner config `name` (no settings), added if it is new (as the parser does:
/// configs are shared across experiments).
fn planner_id(tx: &rusqlite::Transaction<'_>, name: &str) -> rusqlite::Result<i64> {
    match tx.query_row(
        "SELECT id FROM plannerConfigs WHERE (name=? AND settings=?)",
        (name, ""),
        |r| r.get(0),
    ) {
        Ok(id) => Ok(id),
        Err(rusqlite::Error::QueryReturnedNoRows) => {
            tx.execute(
                "INSERT INTO plannerConfigs VALUES (?,?,?)",
                (None::<i64>, name, ""),
            )?;
            Ok(tx.last_insert_rowid())
        }
        Err(err) => Err(err),
    }
}
