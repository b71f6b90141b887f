//! `declutter gen`: a dense random scene.

use super::{output::write_atomic, InputError};
use anyhow::Result;
use declutter_geom::{generate, GenParams};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// RNG seed; the same seed gives the same bytes on every platform.
    #[arg(long)]
    seed: u64,
    /// Number of obstacles (the target comes on top).
    #[arg(long)]
    obstacles: usize,
    /// Table size `W,D` in metres.
    #[arg(long, value_parser = parse_table, default_value = "0.5,0.5")]
    table: (f64, f64),
    /// Gripper radius in metres (the C-space dilation).
    #[arg(long, default_value_t = 0.02)]
    gripper_radius: f64,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

fn parse_table(s: &str) -> std::result::Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let bad = || format!("expected W,D in metres (e.g. 0.5,0.5), got '{s}'");
    if parts.len() != 2 {
        return Err(bad());
    }
    let w: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let d: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    if !(w.is_finite() && d.is_finite() && w > 0.0 && d > 0.0) {
        return Err(format!(
            "table sides must be positive and finite, got '{s}'"
        ));
    }
    Ok((w, d))
}

pub fn run(a: Args) -> Result<()> {
    let mut p = GenParams::paper(a.seed, a.obstacles);
    (p.width, p.depth) = a.table;
    if !(a.gripper_radius.is_finite() && a.gripper_radius > 0.0) {
        return Err(InputError(format!(
            "--gripper-radius must be > 0, got {}",
            a.gripper_radius
        ))
        .into());
    }
    p.gripper_radius = a.gripper_radius;
    let doc = generate(&p)?;
    let text = doc.to_json_pretty();
    match a.out {
        Some(path) => write_atomic(&path, text.as_bytes())?,
        None => print!("{text}"),
    }
    Ok(())
}
