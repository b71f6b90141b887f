//! # declutter-files
//!
//! Writing a file so that it appears whole or not at all: [`AtomicFile`] is a temporary
//! file beside the target, renamed into place on [`commit`](AtomicFile::commit) and removed
//! on failure or drop; [`write_atomic`] writes bytes that way. The recorder, the lab's
//! sweeps and merges and every CLI output use it, so no failure leaves a partial file
//! behind. A crate of its own because none of those owns it: it depends on nothing of
//! declutter's.
//!
//! ```
//! let path = std::env::temp_dir().join(format!("declutter-files-doc-{}.txt", std::process::id()));
//! declutter_files::write_atomic(&path, b"whole").unwrap();
//! assert_eq!(std::fs::read(&path).unwrap(), b"whole");
//! # std::fs::remove_file(&path).unwrap();
//! ```
//!
//! Cargo features: none.

mod atomic;
mod error;

pub use atomic::{write_atomic, AtomicFile};
pub use error::{Error, Result};
