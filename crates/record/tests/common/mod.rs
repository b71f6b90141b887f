//! Helpers shared by the recording tests: replaying `SceneUpdate`s the way a viewer does.

use foxglove::messages::{SceneEntity, SceneUpdate};
use std::collections::BTreeMap;

/// What a viewer shows of one `SceneUpdate` topic: entities by id.
pub type Entities = BTreeMap<String, SceneEntity>;

/// Apply `up` the way a viewer does: deletions first (type 1 deletes all), then entities
/// replace by id.
pub fn apply(state: &mut Entities, up: &SceneUpdate) {
    for del in &up.deletions {
        if del.r#type == 1 {
            state.clear();
        } else {
            state.remove(&del.id);
        }
    }
    for e in &up.entities {
        state.insert(e.id.clone(), e.clone());
    }
}
