//! Helpers shared by the integration tests: where the committed scenes are, loading them,
//! and scratch directories. Each test crate uses a subset.
#![allow(dead_code)]

use declutter::geom::Scene;
use std::path::PathBuf;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The path of committed scene `name` (a file in `scenes/`).
pub fn scene_path(name: &str) -> PathBuf {
    root().join("scenes").join(name)
}

/// Committed scene `name`, validated.
pub fn load_scene(name: &str) -> Scene {
    Scene::from_path(scene_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The file names of every committed scene (not the schema), sorted.
pub fn committed_scene_files() -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(root().join("scenes"))
        .expect("scenes/ is readable")
        .map(|e| {
            e.expect("directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.ends_with(".json") && n != "scene.schema.json")
        .collect();
    files.sort();
    files
}

/// A fresh, empty scratch directory for test `tag` of this process.
pub fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("declutter-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}
