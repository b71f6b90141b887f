//! Reading a recording back: `declutter replay` prints this.

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// Per-topic facts of a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicSummary {
    /// Topic name.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Message encoding.
    pub encoding: String,
    /// Number of messages.
    pub count: u64,
}

/// What a recording holds, read from the file alone.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingSummary {
    /// Topics in name order.
    pub topics: Vec<TopicSummary>,
    /// Time span of the messages, s.
    pub duration: f64,
    /// The `declutter` metadata record (planner, scene, seed, version, config, metrics).
    pub metadata: BTreeMap<String, String>,
    /// Attachment names.
    pub attachments: Vec<String>,
    /// The last `/metrics` message.
    pub final_metrics: Option<serde_json::Value>,
}

/// Read the recording at `path`.
///
/// # Errors
/// [`Error::Io`] if unreadable, [`Error::Mcap`] if it is not a valid MCAP file.
pub fn summarize(path: &Path) -> Result<RecordingSummary> {
    let buf = std::fs::read(path).map_err(|source| Error::Io {
        action: "read",
        path: path.display().to_string(),
        source,
    })?;
    summarize_bytes(&buf)
}

/// [`summarize`] on bytes in memory.
///
/// # Errors
/// [`Error::Mcap`] if they are not a valid MCAP file.
pub fn summarize_bytes(buf: &[u8]) -> Result<RecordingSummary> {
    let mut counts: BTreeMap<String, TopicSummary> = BTreeMap::new();
    let (mut first, mut last) = (u64::MAX, 0u64);
    let mut final_metrics = None;
    for m in mcap::MessageStream::new(buf)? {
        let m = m?;
        let e = counts
            .entry(m.channel.topic.clone())
            .or_insert_with(|| TopicSummary {
                topic: m.channel.topic.clone(),
                schema: m
                    .channel
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default(),
                encoding: m.channel.message_encoding.clone(),
                count: 0,
            });
        e.count += 1;
        first = first.min(m.log_time);
        last = last.max(m.log_time);
        if m.channel.topic == crate::TOPIC_METRICS {
            final_metrics = serde_json::from_slice(&m.data).ok();
        }
    }
    let mut metadata = BTreeMap::new();
    let mut attachments = Vec::new();
    for rec in mcap::read::LinearReader::new(buf)? {
        match rec? {
            mcap::records::Record::Metadata(md) if md.name == "declutter" => metadata = md.metadata,
            mcap::records::Record::Attachment { header, .. } => attachments.push(header.name),
            _ => {}
        }
    }
    let duration = if first == u64::MAX {
        0.0
    } else {
        (last - first) as f64 / 1e9
    };
    Ok(RecordingSummary {
        topics: counts.into_values().collect(),
        duration,
        metadata,
        attachments,
        final_metrics,
    })
}
