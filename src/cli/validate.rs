//! `declutter validate SCENE`.

use anyhow::Result;
use declutter_geom::Scene;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene JSON file.
    scene: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let s = Scene::from_path(&a.scene)?;
    let open: Vec<&str> = s.doc().table.open.iter().map(|x| x.name()).collect();
    outln!(
        "ok: {} ({} objects, target '{}', table {} x {} m, open: {}, gripper radius {} m)",
        s.name(),
        s.len(),
        s.id(s.target()),
        s.width(),
        s.depth(),
        open.join(","),
        s.gripper_radius()
    )?;
    Ok(())
}
