//! `declutter layout [SCENE]`: the Foxglove/Lichtblick layout for recordings, its camera
//! fitted to SCENE's table (without one, the committed `foxglove/declutter-layout.json`).

use super::output::write_atomic;
use anyhow::Result;
use declutter_geom::Scene;
use declutter_record::layout::{layout_text, Camera, GENERIC_VIEW};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene JSON file whose table the camera should frame.
    scene: Option<PathBuf>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let camera = match &a.scene {
        Some(path) => Camera::for_scene(&Scene::from_path(path)?),
        None => Camera {
            distance: GENERIC_VIEW,
        },
    };
    let text = layout_text(camera);
    match a.out {
        Some(path) => write_atomic(&path, text.as_bytes())?,
        None => out!("{text}")?,
    }
    Ok(())
}
