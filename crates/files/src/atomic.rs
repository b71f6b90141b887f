//! [`AtomicFile`] and [`write_atomic`]: a temporary file `.<name>.partial-<pid>` beside the
//! target, renamed into place on success and removed on failure or drop.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file being written at a temporary path beside `path`.
#[derive(Debug)]
pub struct AtomicFile {
    tmp: PathBuf,
    path: PathBuf,
    /// `None` once committed or discarded.
    file: Option<File>,
}

impl AtomicFile {
    /// Create the temporary file `.<name>.partial-<pid>` beside `path`.
    ///
    /// # Errors
    /// [`Error::Io`] naming `path` if the directory is missing or not writable, or `path`
    /// names no file.
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = path.file_name().ok_or_else(|| Error::Io {
            action: "create",
            path: path.display().to_string(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "the path names no file"),
        })?;
        let tmp = dir.join(format!(
            ".{}.partial-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        let file = File::create(&tmp).map_err(io("create", path))?;
        Ok(AtomicFile {
            tmp,
            path: path.to_path_buf(),
            file: Some(file),
        })
    }

    /// The open temporary file (for a writer that owns its own handle).
    ///
    /// # Panics
    /// After [`commit`](Self::commit) or [`discard`](Self::discard).
    pub fn try_clone_file(&self) -> Result<File> {
        let f = self.file.as_ref().expect("the file is still open");
        f.try_clone().map_err(io("create", &self.path))
    }

    /// The path the file will have once committed.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The temporary sibling being written, for writers that need a path rather than a
    /// `File` (SQLite): whatever is there when [`AtomicFile::commit`] runs becomes the file.
    pub fn temp_path(&self) -> &Path {
        &self.tmp
    }

    /// Flush to disk and move the file into place.
    ///
    /// # Errors
    /// [`Error::Io`] naming the target path; the temporary file is removed.
    pub fn commit(mut self) -> Result<PathBuf> {
        let file = self.file.take().expect("the file is still open");
        let res = file
            .sync_all()
            .and_then(|()| std::fs::rename(&self.tmp, &self.path));
        drop(file);
        if let Err(e) = res {
            let _ = std::fs::remove_file(&self.tmp);
            return Err(io("write", &self.path)(e));
        }
        Ok(self.path.clone())
    }

    /// Remove the temporary file; nothing appears at the target path.
    pub fn discard(mut self) {
        self.remove();
    }

    fn remove(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        self.remove();
    }
}

/// Write `bytes` to `path` whole or not at all.
///
/// # Errors
/// [`Error::Io`] naming `path` if its directory is missing or not writable.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let f = AtomicFile::create(path)?;
    f.try_clone_file()?
        .write_all(bytes)
        .map_err(io("write", path))?;
    f.commit().map(|_| ())
}

/// An [`Error::Io`] maker for `action` on `path`.
fn io<'p>(action: &'static str, path: &'p Path) -> impl FnOnce(std::io::Error) -> Error + 'p {
    move |source| Error::Io {
        action,
        path: path.display().to_string(),
        source,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_moves_into_place_and_drop_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("declutter-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.txt");
        write_atomic(&path, b"whole").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"whole");
        let dropped = dir.join("dropped.txt");
        drop(AtomicFile::create(&dropped).unwrap());
        assert!(!dropped.exists());
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["out.txt"], "only the committed file remains");
        let missing = dir.join("no-such-dir").join("x.txt");
        let e = write_atomic(&missing, b"x").unwrap_err().to_string();
        assert!(
            e.starts_with("cannot create ") && e.contains("x.txt"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
