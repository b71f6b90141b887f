//! The `/metrics` message, one struct: the recorder writes it, [`summarize`](crate::summarize)
//! reads the last one back, the layout plots its fields, and its JSON Schema (the bytes
//! recordings carry) is checked against the struct by a test.

use serde::{Deserialize, Serialize};

/// A `/metrics` message (JSON): the running counts at `t`, and on the final message the
/// episode's deepest penetrations. Plotted as `/metrics.A`, `/metrics.B`, `/metrics.A_plus_B`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(test, derive(schemars::JsonSchema))]
pub struct MetricsMessage {
    /// Simulated time, s.
    pub t: f64,
    /// Obstacles relocated.
    #[serde(rename = "A")]
    pub a: usize,
    /// Collisions that moved an object.
    #[serde(rename = "B")]
    pub b: usize,
    /// A + B.
    #[serde(rename = "A_plus_B")]
    pub a_plus_b: usize,
    /// The episode's deepest penetration into a wall, mm (final message only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_mm: Option<f64>,
    /// The episode's deepest overlap of two bodies, mm (final message only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlap_mm: Option<f64>,
}

impl MetricsMessage {
    /// The fields the Plot panel draws, with their labels.
    pub const PLOTTED: [(&'static str, &'static str); 3] = [
        ("A", "A relocated"),
        ("B", "B collisions"),
        ("A_plus_B", "A+B"),
    ];

    /// The message as the JSON recordings carry.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a metrics message serializes")
    }
}

/// JSON Schema of the `/metrics` messages, as recordings carry it (kept as written so that
/// recordings stay the same bytes; the test below checks it describes [`MetricsMessage`]).
pub(crate) const METRICS_SCHEMA: &str = r#"{"title":"declutter.Metrics","type":"object","properties":{"t":{"type":"number","description":"simulated time, s"},"A":{"type":"integer","description":"obstacles relocated"},"B":{"type":"integer","description":"collisions that moved an object"},"A_plus_B":{"type":"integer"},"wall_mm":{"type":"number","description":"the episode's deepest penetration into a wall, mm (final message only)"},"overlap_mm":{"type":"number","description":"the episode's deepest overlap of two bodies, mm (final message only)"}},"required":["t","A","B","A_plus_B"]}"#;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema_shape::{defs, properties, required};
    use serde_json::Value;

    #[test]
    fn the_schema_recordings_carry_describes_the_struct() {
        let carried: Value = serde_json::from_str(METRICS_SCHEMA).unwrap();
        let derived = serde_json::to_value(schemars::schema_for!(MetricsMessage)).unwrap();
        let defs = defs(&derived);
        assert_eq!(
            properties(&carried, &Value::Null),
            properties(&derived, &defs)
        );
        assert_eq!(required(&carried), required(&derived));
        let plotted: Vec<&str> = MetricsMessage::PLOTTED.iter().map(|p| p.0).collect();
        assert!(plotted
            .iter()
            .all(|f| carried["properties"].get(f).is_some()));
    }

    #[test]
    fn messages_are_the_bytes_recordings_have_always_carried() {
        let running = MetricsMessage {
            t: 0.0,
            a: 2,
            b: 1,
            a_plus_b: 3,
            wall_mm: None,
            overlap_mm: None,
        };
        assert_eq!(running.to_json(), r#"{"t":0.0,"A":2,"B":1,"A_plus_B":3}"#);
        let last = MetricsMessage {
            t: 111.45,
            wall_mm: Some(0.0),
            overlap_mm: Some(0.25),
            ..running
        };
        assert_eq!(
            last.to_json(),
            r#"{"t":111.45,"A":2,"B":1,"A_plus_B":3,"wall_mm":0.0,"overlap_mm":0.25}"#
        );
        let back: MetricsMessage = serde_json::from_str(&last.to_json()).unwrap();
        assert_eq!(back, last);
    }
}
