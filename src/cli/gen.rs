//! `declutter gen`: a dense random scene.

use super::{output::write_atomic, InputError};
use anyhow::Result;
use declutter_geom::{generate, GenParams, Preset, ShapeFamily};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// RNG seed; the same seed gives the same bytes on every platform.
    #[arg(long)]
    seed: u64,
    /// Number of obstacles (the target comes on top).
    #[arg(long)]
    obstacles: usize,
    /// Layout: `paper` (Table IIa's density: the target at the back of a shelf 0.17 m x
    /// 0.5 m for 9 obstacles, both sides scaled by sqrt(N/9) above) or `ring` (clutter
    /// grown around a target near the centre of a 0.5 m x 0.5 m table).
    #[arg(long, value_parser = parse_preset, default_value = "paper")]
    preset: Preset,
    /// Table size `W,D` in metres, or `auto`: a square of side max(0.5, 0.078·sqrt(N)) m
    /// for `ring` (room for any N), the preset's own for `paper` (default: the preset's).
    #[arg(long, value_parser = parse_table)]
    table: Option<TableSize>,
    /// Object shapes: `discs` (the paper's), or `boxes` (the discs' areas, aspect ratios
    /// 1 to 3, uniform angles), `polygons` (convex 3- to 6-gons of the discs' areas) or
    /// `mixed` (each object one of the three). Every command takes them but the resilient
    /// planner and `--replan`.
    #[arg(long, value_parser = parse_shapes, default_value = "discs")]
    shapes: ShapeFamily,
    /// Gripper radius in metres (the C-space dilation).
    #[arg(long, default_value_t = 0.02)]
    gripper_radius: f64,
    /// Write here (atomically) instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

pub(super) fn parse_preset(s: &str) -> std::result::Result<Preset, String> {
    Preset::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
        format!(
            "unknown preset '{s}' (expected one of: {})",
            names.join(", ")
        )
    })
}

pub(super) fn parse_shapes(s: &str) -> std::result::Result<ShapeFamily, String> {
    ShapeFamily::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = ShapeFamily::ALL.iter().map(|f| f.name()).collect();
        format!(
            "unknown shapes '{s}' (expected one of: {})",
            names.join(", ")
        )
    })
}

/// `--table`.
#[derive(Debug, Clone, Copy)]
enum TableSize {
    /// Grown with N.
    Auto,
    /// `W,D` metres.
    Fixed(f64, f64),
}

fn parse_table(s: &str) -> std::result::Result<TableSize, String> {
    if s == "auto" {
        return Ok(TableSize::Auto);
    }
    parse_sides(s).map(|(w, d)| TableSize::Fixed(w, d))
}

fn parse_sides(s: &str) -> std::result::Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let bad = || format!("expected W,D in metres (e.g. 0.5,0.5) or auto, got '{s}'");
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
    let mut p = GenParams::new(a.preset, a.seed, a.obstacles);
    match (a.table, a.preset) {
        (Some(TableSize::Fixed(w, d)), _) => (p.width, p.depth) = (w, d),
        (Some(TableSize::Auto), Preset::Ring) => p = GenParams::ring_scaled(a.seed, a.obstacles),
        (Some(TableSize::Auto), Preset::Paper) | (None, _) => {}
    }
    if !(a.gripper_radius.is_finite() && a.gripper_radius > 0.0) {
        return Err(InputError(format!(
            "--gripper-radius must be > 0, got {}",
            a.gripper_radius
        ))
        .into());
    }
    p.gripper_radius = a.gripper_radius;
    p.shapes = a.shapes;
    let doc = generate(&p)?;
    let text = doc.to_json_pretty();
    match a.out {
        Some(path) => write_atomic(&path, text.as_bytes())?,
        None => out!("{text}")?,
    }
    Ok(())
}
