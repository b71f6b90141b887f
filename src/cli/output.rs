//! Writing output files atomically: a temporary file beside the target, renamed on success,
//! so a failure never leaves a partial file behind.

use super::InputError;
use anyhow::Result;
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` via a temporary sibling and a rename.
///
/// # Errors
/// An [`InputError`] naming the path if the directory is missing or not writable.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| InputError(format!("output path {} names no file", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let fail = |e: std::io::Error| InputError(format!("cannot write {}: {e}", path.display()));
    let res = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e).into());
    }
    Ok(())
}
