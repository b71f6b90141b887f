//! `declutter validate SCENE`.

use anyhow::Result;
use declutter_geom::{Outline, SceneDoc, Shape};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene JSON file.
    scene: PathBuf,
}

/// Every rule of the scene format, boxes and polygons included ([`SceneDoc::validate`]); a
/// scene with them is valid, and says which commands take them so far.
pub fn run(a: Args) -> Result<()> {
    let doc = SceneDoc::from_path(&a.scene)?;
    let outlines = doc.validate()?;
    let target = doc.objects.iter().find(|o| o.target).map_or("", |o| &o.id);
    let open: Vec<&str> = doc.table.open.iter().map(|x| x.name()).collect();
    let count = |kind: &str| {
        doc.objects
            .iter()
            .zip(&outlines)
            .filter(|(o, outline)| {
                matches!(outline, Outline::Convex(_))
                    && o.shape.as_ref().map(Shape::kind) == Some(kind)
            })
            .count()
    };
    let (boxes, polygons) = (count("box"), count("polygon"));
    let shapes = if boxes + polygons == 0 {
        String::new()
    } else {
        let n =
            |k: usize, one: &str, many: &str| format!("{k} {}", if k == 1 { one } else { many });
        format!(
            "; {} and {} (every planner plans them; --replan takes discs only so far)",
            n(boxes, "box", "boxes"),
            n(polygons, "polygon", "polygons")
        )
    };
    outln!(
        "ok: {} ({} objects, target '{}', table {} x {} m, open: {}, gripper radius {} m){shapes}",
        doc.name,
        doc.objects.len(),
        target,
        doc.table.width,
        doc.table.depth,
        open.join(","),
        doc.gripper.radius
    )?;
    Ok(())
}
