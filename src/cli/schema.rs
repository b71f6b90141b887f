//! `declutter schema`: print the scene JSON Schema (the content of `scenes/scene.schema.json`).

use anyhow::Result;

pub fn run() -> Result<()> {
    print!("{}", declutter_geom::scene_schema_json());
    Ok(())
}
