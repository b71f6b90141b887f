//! `declutter schema`: print the scene JSON Schema (the content of `scenes/scene.schema.json`).

use anyhow::Result;

pub fn run() -> Result<()> {
    out!("{}", declutter_geom::scene_schema_json())?;
    Ok(())
}
