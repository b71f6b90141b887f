//! Combine the shards of one sweep into exactly the files a single run writes.

use crate::error::{io, Error, Result};
use crate::row::Row;
use crate::sweep::{read_rows, RunFiles, Spec};
use std::path::Path;

/// Merge the shard directories `shards` into `out`: their manifests must be the same sweep
/// (all but the shard), together they must cover its seeds exactly once, and every row must
/// be complete. Writes `manifest.json`, `episodes.csv` and `episodes.jsonl` as the unsharded
/// run would; returns the rows.
///
/// # Errors
/// [`Error::Spec`] for shards of different sweeps, missing or doubled seeds; I/O errors.
pub fn merge(shards: &[&Path], out: &Path) -> Result<Vec<Row>> {
    if shards.is_empty() {
        return Err(Error::Spec(
            "merge needs at least one shard directory".into(),
        ));
    }
    let mut spec: Option<Spec> = None;
    let mut rows: Vec<Row> = Vec::new();
    for dir in shards {
        let files = RunFiles::in_dir(dir);
        let text = std::fs::read_to_string(&files.manifest).map_err(io("read", &files.manifest))?;
        let mut s: Spec = serde_json::from_str(&text).map_err(|e| Error::BadRow {
            path: files.manifest.display().to_string(),
            line: e.line(),
            why: e.to_string(),
        })?;
        let shard = s.shard.take();
        match &spec {
            None => spec = Some(s.clone()),
            Some(first) if *first != s => {
                return Err(Error::Spec(format!(
                    "{} is a shard of another sweep",
                    dir.display()
                )))
            }
            Some(_) => {}
        }
        let mine = read_rows(&files.jsonl)?;
        let expected = Spec { shard, ..s }.episodes();
        if mine.len() != expected {
            return Err(Error::Spec(format!(
                "{} has {} of its {expected} episodes (finish it first)",
                dir.display(),
                mine.len()
            )));
        }
        rows.extend(mine);
    }
    let spec = spec.expect("at least one shard");
    let order = |r: &Row| {
        let k = spec
            .planners
            .iter()
            .position(|p| p.name() == r.planner)
            .unwrap_or(usize::MAX);
        (r.seed, k)
    };
    rows.sort_by_key(order);
    let want = spec.episodes();
    let distinct = rows.windows(2).all(|w| order(&w[0]) != order(&w[1]));
    if rows.len() != want || !distinct {
        return Err(Error::Spec(format!(
            "the shards hold {} episodes with{} repeats; the sweep has {want}",
            rows.len(),
            if distinct { "out" } else { "" }
        )));
    }
    write(out, &spec, &rows)?;
    Ok(rows)
}

/// Write a finished run's files.
fn write(out: &Path, spec: &Spec, rows: &[Row]) -> Result<()> {
    std::fs::create_dir_all(out).map_err(io("create", out))?;
    let files = RunFiles::in_dir(out);
    for f in [&files.manifest, &files.csv, &files.jsonl] {
        if f.exists() {
            return Err(Error::OtherRun {
                dir: out.display().to_string(),
                what: "files of an earlier run".into(),
            });
        }
    }
    let manifest = serde_json::to_string_pretty(spec).expect("a spec serializes") + "\n";
    let csv: String = std::iter::once(Row::csv_header())
        .chain(rows.iter().map(Row::csv_line))
        .collect();
    let jsonl: String = rows.iter().map(Row::json_line).collect();
    for (path, text) in [
        (&files.manifest, manifest),
        (&files.csv, csv),
        (&files.jsonl, jsonl),
    ] {
        declutter_record::write_atomic(path, text.as_bytes()).map_err(|e| Error::Io {
            what: "write",
            path: path.display().to_string(),
            source: std::io::Error::other(e.to_string()),
        })?;
    }
    Ok(())
}
