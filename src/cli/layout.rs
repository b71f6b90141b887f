//! `declutter layout [SCENE]`: the Foxglove/Lichtblick layout for recordings, its camera
//! fitted to what a recording of SCENE shows — table, walls, home, bin and legend (without
//! one, the committed `foxglove/declutter-layout.json`).

use super::output::write_atomic;
use anyhow::Result;
use declutter_geom::Scene;
use declutter_record::layout::{layout_text, Camera, GENERIC_VIEW};
use declutter_record::view::View;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene JSON file whose table, home and bin the camera should frame.
    scene: Option<PathBuf>,
    /// The simulation config the recordings ran with (its `bin_offset` places the bin; JSON,
    /// or TOML if the name ends in .toml).
    #[arg(long, requires = "scene")]
    config: Option<PathBuf>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let camera = match &a.scene {
        Some(path) => {
            let cfg = super::run::load_config(a.config.as_deref())?;
            Camera::for_view(&View::new(&Scene::from_path(path)?, &cfg))
        }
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
