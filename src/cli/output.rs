//! Printing JSON results, and writing output files whole or not at all (through
//! `declutter-files`' [`AtomicFile`]), with the CLI's wording and exit code for a path that
//! cannot be written.
//!
//! [`AtomicFile`]: declutter_files::AtomicFile

use super::InputError;
use anyhow::Result;
use serde::Serialize;
use std::path::Path;

/// Write `bytes` to `path` via a temporary sibling and a rename.
///
/// # Errors
/// An [`InputError`] "cannot write PATH: CAUSE" if the directory is missing or not
/// writable (exit code 2).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    declutter_files::write_atomic(path, bytes).map_err(|e| {
        let declutter_files::Error::Io { source, .. } = e;
        InputError(format!("cannot write {}: {source}", path.display())).into()
    })
}

/// A value printed with the wall-clock time its plan took.
#[derive(Debug, Serialize)]
pub struct Timed<T> {
    #[serde(flatten)]
    pub value: T,
    pub plan_time_us: u64,
}

/// Print `items` as pretty JSON: an array with `--planner all`, else the one object.
pub fn print_json<T: Serialize>(items: &[T], all: bool) -> Result<()> {
    let text = match items {
        [one] if !all => serde_json::to_string_pretty(one)?,
        _ => serde_json::to_string_pretty(items)?,
    };
    outln!("{text}")?;
    Ok(())
}
