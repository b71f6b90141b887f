//! `declutter layout [SCENE | --recording FILE]`: the Foxglove/Lichtblick layout for
//! recordings, its camera fitted to what a recording of SCENE shows — table, walls, home,
//! bin and legend — or, for one recording, to what it shows and its Plot's y axis to its
//! final A+B with headroom (without either, the committed `foxglove/declutter-layout.json`).

use super::output::write_atomic;
use super::InputError;
use anyhow::Result;
use declutter_geom::Scene;
use declutter_record::layout::{layout_text, Camera, PlotRange, GENERIC_VIEW};
use declutter_record::view::View;
use declutter_sim::SimConfig;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene JSON file whose table, home and bin the camera should frame.
    #[arg(conflicts_with = "recording")]
    scene: Option<PathBuf>,
    /// The simulation config the recordings ran with (its `bin_offset` places the bin; JSON,
    /// or TOML if the name ends in .toml).
    #[arg(long, requires = "scene")]
    config: Option<PathBuf>,
    /// A recording (`.mcap` from `run --mcap`): frame its scene with its config's bin, and
    /// give the Plot's y axis room above its final A+B.
    #[arg(long)]
    recording: Option<PathBuf>,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let (camera, plot) = match (&a.scene, &a.recording) {
        (Some(path), _) => {
            let cfg = super::run::load_config(a.config.as_deref())?;
            let view = View::new(&Scene::from_path(path)?, &cfg);
            (Camera::for_view(&view), PlotRange::default())
        }
        (None, Some(rec)) => for_recording(rec)?,
        (None, None) => (
            Camera {
                distance: GENERIC_VIEW,
            },
            PlotRange::default(),
        ),
    };
    let text = layout_text(camera, plot);
    match a.out {
        Some(path) => write_atomic(&path, text.as_bytes())?,
        None => out!("{text}")?,
    }
    Ok(())
}

/// The camera and Plot range for the recording at `path`, from its scene attachment, its
/// embedded config and its last `/metrics`.
fn for_recording(path: &Path) -> Result<(Camera, PlotRange)> {
    let bad = |what: &str| InputError(format!("{}: {what}", path.display()));
    let s = declutter_record::summarize(path).map_err(|e| bad(&e.to_string()))?;
    let scene = s
        .scene_json
        .as_deref()
        .ok_or_else(|| bad("no scene.json attachment (not a declutter recording?)"))?;
    let scene = Scene::from_json(scene).map_err(|e| bad(&format!("scene.json: {e}")))?;
    let cfg = match s.metadata.get("config") {
        Some(c) => SimConfig::from_json(c).map_err(|e| bad(&format!("metadata config: {e}")))?,
        None => return Err(bad("no config in the declutter metadata").into()),
    };
    let a_plus_b = s
        .final_metrics
        .map(|m| m.a_plus_b)
        .ok_or_else(|| bad("no /metrics message"))?;
    Ok((
        Camera::for_view(&View::new(&scene, &cfg)),
        PlotRange::above(a_plus_b),
    ))
}
