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
    pub final_metrics: Option<crate::MetricsMessage>,
    /// The `scene.json` attachment: the scene the episode ran on.
    pub scene_json: Option<String>,
}

/// The largest uncompressed chunk (bytes) a recording may declare. The mcap reader
/// allocates what a chunk header declares before decompressing; a corrupt header must get an
/// error, not an allocation of exabytes. Our recorder's chunks are well under 1 MiB.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// MCAP's leading magic and the chunk record's opcode.
const MAGIC_LEN: usize = 8;
const OP_CHUNK: u8 = 0x06;

/// Every record of an MCAP file in order, chunks unpacked (with their CRCs checked), no
/// record longer than [`MAX_CHUNK_BYTES`]. (mcap 0.26's `MessageStream` sets no such limit
/// for the records inside a chunk and allocates whatever length a corrupt one declares.)
struct Records<'a> {
    buf: &'a [u8],
    reader: mcap::sans_io::LinearReader,
}

impl<'a> Records<'a> {
    fn new(buf: &'a [u8]) -> Self {
        let limit = usize::try_from(MAX_CHUNK_BYTES).unwrap_or(usize::MAX);
        let opts = mcap::sans_io::LinearReaderOptions::default()
            .with_record_length_limit(limit)
            .with_validate_chunk_crcs(true);
        Records {
            buf,
            reader: mcap::sans_io::LinearReader::new_with_options(opts),
        }
    }
}

impl Iterator for Records<'_> {
    type Item = Result<mcap::records::Record<'static>>;

    fn next(&mut self) -> Option<Self::Item> {
        use mcap::sans_io::LinearReadEvent;
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let len = need.min(self.buf.len());
                    self.reader.insert(len).copy_from_slice(&self.buf[..len]);
                    self.reader.notify_read(len);
                    self.buf = &self.buf[len..];
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    let rec = mcap::parse_record(opcode, data).map(|r| r.into_owned());
                    return Some(rec.map_err(Error::from));
                }
                Err(e) => return Some(Err(e.into())),
            }
        }
        None
    }
}

/// Walk the top-level records and refuse any chunk declaring more than
/// [`MAX_CHUNK_BYTES`] uncompressed. Anything else malformed is left to the mcap reader.
fn check_chunk_sizes(buf: &[u8]) -> Result<()> {
    let u64_at = |at: usize| -> Option<u64> {
        let b = buf.get(at..at.checked_add(8)?)?;
        Some(u64::from_le_bytes(b.try_into().ok()?))
    };
    let mut at = MAGIC_LEN;
    while let (Some(&op), Some(len)) = (buf.get(at), u64_at(at + 1)) {
        let body = at + 9;
        if op == OP_CHUNK {
            // Chunk: message start time, end time, then the uncompressed size.
            if let Some(size) = u64_at(body + 16).filter(|&s| s > MAX_CHUNK_BYTES) {
                return Err(Error::Malformed(format!(
                    "chunk at byte {at} declares {size} uncompressed bytes (more than {MAX_CHUNK_BYTES})"
                )));
            }
            check_uncompressed_chunk(buf, at, body)?;
        }
        let Some(next) = usize::try_from(len).ok().and_then(|l| body.checked_add(l)) else {
            break;
        };
        at = next;
    }
    Ok(())
}

/// In a chunk stored without compression, every record must end inside the chunk (mcap
/// 0.26 subtracts past zero otherwise). Chunk body: start and end time, uncompressed size
/// and CRC, the compression name (u32 length, bytes), the records' length (u64), records.
fn check_uncompressed_chunk(buf: &[u8], at: usize, body: usize) -> Result<()> {
    let read = |from: usize, n: usize| buf.get(from..from.checked_add(n)?);
    let name_at = body + 28;
    let Some(name_len) = read(name_at, 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    else {
        return Ok(());
    };
    if name_len != 0 {
        return Ok(());
    }
    let Some(len) = read(name_at + 4, 8)
        .and_then(|b| b.try_into().ok())
        .map(u64::from_le_bytes)
    else {
        return Ok(());
    };
    let (start, mut k) = (name_at + 12, 0u64);
    while k < len {
        let rec = start.saturating_add(usize::try_from(k).unwrap_or(usize::MAX));
        let inner = read(rec + 1, 8)
            .and_then(|b| b.try_into().ok())
            .map(u64::from_le_bytes)
            .and_then(|l| l.checked_add(9))
            .filter(|&l| l <= len - k);
        let Some(step) = inner else {
            return Err(Error::Malformed(format!(
                "chunk at byte {at}: the record at byte {rec} runs past the chunk's end"
            )));
        };
        k += step;
    }
    Ok(())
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
    use mcap::records::Record;
    check_chunk_sizes(buf)?;
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut channels: BTreeMap<u16, TopicSummary> = BTreeMap::new();
    let (mut first, mut last) = (u64::MAX, 0u64);
    let mut final_metrics = None;
    let mut metadata = BTreeMap::new();
    let mut attachments = Vec::new();
    let mut scene_json = None;
    for rec in Records::new(buf) {
        match rec? {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                let schema = schemas.get(&c.schema_id).cloned().unwrap_or_default();
                channels.entry(c.id).or_insert(TopicSummary {
                    topic: c.topic,
                    schema,
                    encoding: c.message_encoding,
                    count: 0,
                });
            }
            Record::Message { header, data } => {
                let Some(c) = channels.get_mut(&header.channel_id) else {
                    return Err(Error::Malformed(format!(
                        "message on channel {} before its channel record",
                        header.channel_id
                    )));
                };
                c.count += 1;
                first = first.min(header.log_time);
                last = last.max(header.log_time);
                if c.topic == crate::Topic::Metrics.name() {
                    final_metrics = serde_json::from_slice(&data).ok();
                }
            }
            Record::Metadata(md) if md.name == "declutter" => metadata = md.metadata,
            Record::Attachment { header, data, .. } => {
                if header.name == "scene.json" {
                    scene_json = String::from_utf8(data.into_owned()).ok();
                }
                attachments.push(header.name);
            }
            _ => {}
        }
    }
    let mut counts: BTreeMap<String, TopicSummary> = BTreeMap::new();
    for c in channels.into_values() {
        let e = counts.entry(c.topic.clone()).or_insert(TopicSummary {
            count: 0,
            ..c.clone()
        });
        e.count += c.count;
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
        scene_json,
    })
}

/// The payloads of every message on `topic`, in file order (log time order for our
/// recordings).
///
/// # Errors
/// [`Error::Mcap`] or [`Error::Malformed`] for bytes that are not a valid recording.
pub(crate) fn message_payloads(buf: &[u8], topic: &str) -> Result<Vec<Vec<u8>>> {
    use mcap::records::Record;
    check_chunk_sizes(buf)?;
    let mut ids = std::collections::BTreeSet::new();
    let mut out = Vec::new();
    for rec in Records::new(buf) {
        match rec? {
            Record::Channel(c) if c.topic == topic => {
                ids.insert(c.id);
            }
            Record::Message { header, data } if ids.contains(&header.channel_id) => {
                out.push(data.into_owned());
            }
            _ => {}
        }
    }
    Ok(out)
}

/// The attachment `name` as text, if the recording has it.
///
/// # Errors
/// As [`message_payloads`]; [`Error::Malformed`] for an attachment that is not UTF-8.
pub(crate) fn attachment_text(buf: &[u8], name: &str) -> Result<Option<String>> {
    use mcap::records::Record;
    for rec in Records::new(buf) {
        if let Record::Attachment { header, data, .. } = rec? {
            if header.name == name {
                return String::from_utf8(data.into_owned())
                    .map(Some)
                    .map_err(|_| Error::Malformed(format!("attachment {name} is not UTF-8")));
            }
        }
    }
    Ok(None)
}

/// One message of a recording, with its channel's topic, encoding and schema.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedMessage {
    /// The topic.
    pub topic: String,
    /// The message encoding (`protobuf`, `json`).
    pub encoding: String,
    /// The schema's name, encoding and data (empty for none).
    pub schema: (String, String, Vec<u8>),
    /// Log time, ns.
    pub log_time: u64,
    /// The payload.
    pub data: Vec<u8>,
}

/// Every message of the recording in `buf`, in file order (log time order for ours), each
/// with its channel's topic and schema: what a live view streams.
///
/// # Errors
/// [`Error::Mcap`] or [`Error::Malformed`] for bytes that are not a valid recording.
pub fn read_messages(buf: &[u8]) -> Result<Vec<RecordedMessage>> {
    use mcap::records::Record;
    check_chunk_sizes(buf)?;
    let mut schemas: BTreeMap<u16, (String, String, Vec<u8>)> = BTreeMap::new();
    let mut channels: BTreeMap<u16, (String, String, u16)> = BTreeMap::new();
    let mut out = Vec::new();
    for rec in Records::new(buf) {
        match rec? {
            Record::Schema { header, data } => {
                schemas.insert(header.id, (header.name, header.encoding, data.into_owned()));
            }
            Record::Channel(c) => {
                channels.insert(c.id, (c.topic, c.message_encoding, c.schema_id));
            }
            Record::Message { header, data } => {
                let Some((topic, encoding, sid)) = channels.get(&header.channel_id) else {
                    return Err(Error::Malformed(format!(
                        "message on channel {} before its channel record",
                        header.channel_id
                    )));
                };
                out.push(RecordedMessage {
                    topic: topic.clone(),
                    encoding: encoding.clone(),
                    schema: schemas.get(sid).cloned().unwrap_or_default(),
                    log_time: header.log_time,
                    data: data.into_owned(),
                });
            }
            _ => {}
        }
    }
    Ok(out)
}
