//! Writing output files whole or not at all (through the recorder's [`AtomicFile`]), with
//! the CLI's wording and exit code for a path that cannot be written.
//!
//! [`AtomicFile`]: declutter_record::AtomicFile

use super::InputError;
use anyhow::Result;
use std::path::Path;

/// Write `bytes` to `path` via a temporary sibling and a rename.
///
/// # Errors
/// An [`InputError`] "cannot write PATH: CAUSE" if the directory is missing or not
/// writable (exit code 2).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    declutter_record::write_atomic(path, bytes).map_err(|e| {
        let cause = match e {
            declutter_record::Error::Io { source, .. } => source.to_string(),
            other => other.to_string(),
        };
        InputError(format!("cannot write {}: {cause}", path.display())).into()
    })
}
