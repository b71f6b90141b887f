//! Any bytes as a scene file: parsing and validation return a scene or an error, never
//! panic; a scene they accept serializes to a document that parses back to the same scene.
#![no_main]

use declutter_geom::Scene;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scene) = Scene::from_json(text) else {
        return;
    };
    let again = Scene::from_json(&scene.doc().to_json_pretty())
        .expect("a scene the validator accepted must round-trip through its own JSON");
    assert_eq!(again.doc(), scene.doc());
});
