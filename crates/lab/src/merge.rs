//! Combine the shards of one sweep into exactly the files a single run writes.
//!
//! Streaming: the shards are checked from their manifests and line counts, then their rows
//! are copied in seed order into the merged files and the summary, one row at a time, so a
//! merge of millions of episodes needs no more memory than a run does.

use crate::error::{io, Error, Result};
use crate::row::Row;
use crate::summary::{Summary, SummaryBuilder};
use crate::sweep::{complete_lines, for_each_row, RunFiles, Spec};
use declutter_files::AtomicFile;
use std::io::{BufWriter, Write};
use std::ops::Range;
use std::path::Path;

/// One shard directory, checked.
struct Shard<'a> {
    dir: &'a Path,
    seeds: Range<u64>,
    episodes: usize,
}

/// What a merge wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// Episodes in the merged files.
    pub episodes: usize,
    /// Their summary.
    pub summary: Summary,
}

/// Merge the shard directories `shards` into `out`: their manifests must be the same sweep
/// (all but the shard), together they must cover its seeds exactly once, and every shard
/// must be finished. Writes `manifest.json`, `episodes.csv` and `episodes.jsonl` as the
/// unsharded run would (each atomically).
///
/// # Errors
/// [`Error::Spec`] for shards of different sweeps, unfinished shards, missing or doubled
/// seeds; [`Error::OtherRun`] if `out` holds a run; I/O errors; [`Error::BadRow`].
pub fn merge(shards: &[&Path], out: &Path) -> Result<Merged> {
    let (spec, mut parts) = read_shards(shards)?;
    parts.sort_by_key(|s| (s.seeds.start, s.seeds.end));
    check_cover(&spec, &parts)?;
    write(out, &spec, &parts)
}

/// Every shard's manifest, checked to be one sweep; the sweep without its shard.
fn read_shards<'a>(shards: &[&'a Path]) -> Result<(Spec, Vec<Shard<'a>>)> {
    let mut spec: Option<Spec> = None;
    let mut parts = Vec::with_capacity(shards.len());
    for &dir in shards {
        let files = RunFiles::in_dir(dir);
        let text = std::fs::read_to_string(&files.manifest).map_err(io("read", &files.manifest))?;
        let mut s: Spec = serde_json::from_str(&text).map_err(|e| Error::BadRow {
            path: files.manifest.display().to_string(),
            line: e.line(),
            why: e.to_string(),
        })?;
        let mine = Spec {
            shard: s.shard.take(),
            ..s.clone()
        };
        match &spec {
            None => spec = Some(s),
            Some(first) if *first != s => {
                return Err(Error::Spec(format!(
                    "{} is a shard of another sweep",
                    dir.display()
                )))
            }
            Some(_) => {}
        }
        let episodes = mine.episodes();
        let held = complete_lines(&files.jsonl)?.min(complete_lines(&files.csv)?.saturating_sub(1));
        if held != episodes {
            return Err(Error::Spec(format!(
                "{} has {held} of its {episodes} episodes (finish it first)",
                dir.display()
            )));
        }
        parts.push(Shard {
            dir,
            seeds: mine.seeds(),
            episodes,
        });
    }
    let spec =
        spec.ok_or_else(|| Error::Spec("merge needs at least one shard directory".into()))?;
    Ok((spec, parts))
}

/// The shards, sorted by their seeds, must tile the sweep's seeds.
fn check_cover(spec: &Spec, parts: &[Shard<'_>]) -> Result<()> {
    let mut next = spec.seed_start;
    for s in parts {
        if s.seeds.start > next {
            return Err(Error::Spec(format!(
                "seeds {next}..{} are in no shard",
                s.seeds.start
            )));
        }
        if s.seeds.start < next {
            return Err(Error::Spec(format!(
                "seeds {}..{} are in two shards ({} among them)",
                s.seeds.start,
                next.min(s.seeds.end),
                s.dir.display()
            )));
        }
        next = s.seeds.end;
    }
    if next < spec.seed_end {
        return Err(Error::Spec(format!(
            "seeds {next}..{} are in no shard",
            spec.seed_end
        )));
    }
    Ok(())
}

/// Stream the shards' rows, in order, into `out`'s files and the summary.
fn write(out: &Path, spec: &Spec, parts: &[Shard<'_>]) -> Result<Merged> {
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
    let (csv_file, mut csv) = atomic_writer(&files.csv)?;
    let (jsonl_file, mut jsonl) = atomic_writer(&files.jsonl)?;
    csv.write_all(Row::csv_header().as_bytes())
        .map_err(io("write", &files.csv))?;
    let mut summary = SummaryBuilder::default();
    let mut episodes = 0;
    let mut failed: Option<Error> = None;
    for s in parts {
        let jsonl_in = RunFiles::in_dir(s.dir).jsonl;
        for_each_row(&jsonl_in, s.episodes, |row| {
            if failed.is_some() {
                return;
            }
            let res = csv
                .write_all(row.csv_line().as_bytes())
                .map_err(io("write", &files.csv))
                .and_then(|()| {
                    jsonl
                        .write_all(row.json_line().as_bytes())
                        .map_err(io("write", &files.jsonl))
                });
            match res {
                Ok(()) => {
                    summary.push(row);
                    episodes += 1;
                }
                Err(e) => failed = Some(e),
            }
        })?;
        if let Some(e) = failed.take() {
            return Err(e);
        }
    }
    finish(csv, csv_file, &files.csv)?;
    finish(jsonl, jsonl_file, &files.jsonl)?;
    let manifest = serde_json::to_string_pretty(spec).expect("a spec serializes") + "\n";
    declutter_files::write_atomic(&files.manifest, manifest.as_bytes())?;
    Ok(Merged {
        episodes,
        summary: summary.finish(),
    })
}

/// A temporary file for `path` and a buffered writer on it.
fn atomic_writer(path: &Path) -> Result<(AtomicFile, BufWriter<std::fs::File>)> {
    let f = AtomicFile::create(path)?;
    let w = f.try_clone_file()?;
    Ok((f, BufWriter::new(w)))
}

/// Flush `w` and move its file into place.
fn finish(w: BufWriter<std::fs::File>, f: AtomicFile, path: &Path) -> Result<()> {
    w.into_inner()
        .map_err(|e| io("write", path)(e.into_error()))?;
    f.commit()?;
    Ok(())
}
