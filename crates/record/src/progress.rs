//! The `/progress` message: the episode so far in every message — counts, the stage and
//! object, and the latest events — so that after a seek (when a viewer fetches only each
//! topic's last message at or before the time) a Raw Messages panel still shows what has
//! happened. Bounded: at most [`RECENT_EVENTS`] events, so a message stays small.

use serde::{Deserialize, Serialize};

/// How many of the latest events each message carries.
pub const RECENT_EVENTS: usize = 20;

/// One event as the Log shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(test, derive(schemars::JsonSchema))]
pub struct EventLine {
    /// Simulated time, s.
    pub t: f64,
    /// The Log's text (`grasp o3`, `collision with o7 (carry_out): displaced 4.2 mm`, …).
    pub text: String,
}

/// Collisions by the stage their contact began in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(schemars::JsonSchema))]
pub struct ByStage {
    /// On the way to an obstacle.
    pub approach: usize,
    /// Carrying an obstacle out (and returning home).
    pub carry_out: usize,
    /// Fetching the target.
    pub final_fetch: usize,
}

/// A `/progress` message (JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(test, derive(schemars::JsonSchema))]
pub struct ProgressMessage {
    /// Simulated time, s.
    pub t: f64,
    /// Obstacles relocated so far.
    #[serde(rename = "A")]
    pub a: usize,
    /// Collisions that moved an object so far.
    #[serde(rename = "B")]
    pub b: usize,
    /// B by stage.
    pub b_by_stage: ByStage,
    /// The stage a contact beginning now counts in (`approach`, `carry_out`, `final_fetch`).
    pub stage: String,
    /// The object being fetched or carried (its id), if any (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object: Option<String>,
    /// What the gripper holds (its id), if anything (absent: nothing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held: Option<String>,
    /// Events so far.
    pub events_total: usize,
    /// The latest events, oldest first (at most [`RECENT_EVENTS`]).
    pub recent_events: Vec<EventLine>,
    /// Whether the episode has ended (the held final state).
    pub done: bool,
}

impl ProgressMessage {
    /// The message as recordings carry it.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a progress message serializes")
    }
}

/// JSON Schema of the `/progress` messages (checked against [`ProgressMessage`] by a test).
/// No `"type": [.., "null"]` unions: Lichtblick 1.10 rejects the whole topic for one, so
/// optional fields are absent instead of null.
pub(crate) const PROGRESS_SCHEMA: &str = r#"{"title":"declutter.Progress","type":"object","properties":{"t":{"type":"number","description":"simulated time, s"},"A":{"type":"integer","description":"obstacles relocated so far"},"B":{"type":"integer","description":"collisions that moved an object so far"},"b_by_stage":{"type":"object","properties":{"approach":{"type":"integer"},"carry_out":{"type":"integer"},"final_fetch":{"type":"integer"}},"required":["approach","carry_out","final_fetch"]},"stage":{"type":"string","description":"the stage a contact beginning now counts in"},"object":{"type":"string","description":"the object being fetched or carried (absent: none)"},"held":{"type":"string","description":"what the gripper holds (absent: nothing)"},"events_total":{"type":"integer"},"recent_events":{"type":"array","maxItems":20,"items":{"type":"object","properties":{"t":{"type":"number"},"text":{"type":"string"}},"required":["t","text"]}},"done":{"type":"boolean","description":"the episode has ended"}},"required":["t","A","B","b_by_stage","stage","events_total","recent_events","done"]}"#;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema_shape::{defs, properties as shape, required};
    use serde_json::Value;

    #[test]
    fn the_schema_recordings_carry_describes_the_struct() {
        let carried: Value = serde_json::from_str(PROGRESS_SCHEMA).unwrap();
        let derived = serde_json::to_value(schemars::schema_for!(ProgressMessage)).unwrap();
        let defs = defs(&derived);
        assert_eq!(shape(&carried, &Value::Null), shape(&derived, &defs));
        let nested = |s: &Value, d: &Value, key: &str| shape(&s["properties"][key], d);
        assert_eq!(
            nested(&carried, &Value::Null, "b_by_stage"),
            nested(&derived, &defs, "b_by_stage")
        );
        assert_eq!(
            shape(
                &carried["properties"]["recent_events"]["items"],
                &Value::Null
            ),
            shape(&defs["EventLine"], &defs)
        );
        assert_eq!(
            carried["properties"]["recent_events"]["maxItems"],
            RECENT_EVENTS
        );
        assert_eq!(required(&carried), required(&derived));
        // Lichtblick 1.10 refuses a topic whose schema has a type union anywhere.
        assert!(!PROGRESS_SCHEMA.contains("\"type\":["), "a type union");
    }
}
