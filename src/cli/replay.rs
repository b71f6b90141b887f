//! `declutter replay FILE`: summarise a recording from the file alone.

use super::InputError;
use anyhow::Result;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// An MCAP recording written by `declutter run --mcap`.
    file: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let s = declutter_record::summarize(&a.file).map_err(|e| InputError(e.to_string()))?;
    outln!(
        "{}: {:.2} s of simulated time",
        a.file.display(),
        s.duration
    )?;
    for k in ["planner", "scene", "seed", "declutter_version"] {
        if let Some(v) = s.metadata.get(k) {
            outln!("  {k}: {v}")?;
        }
    }
    outln!("  topics:")?;
    for t in &s.topics {
        outln!(
            "    {:<10} {:>6} messages  {} ({})",
            t.topic,
            t.count,
            t.schema,
            t.encoding
        )?;
    }
    outln!("  attachments: {}", s.attachments.join(", "))?;
    if let Some(m) = &s.final_metrics {
        outln!(
            "  final metrics: A = {}, B = {}, A+B = {}, t = {:.2} s",
            m.a,
            m.b,
            m.a_plus_b,
            m.t
        )?;
    }
    if let Some(m) = s.metadata.get("metrics") {
        outln!("  episode: {m}")?;
    }
    Ok(())
}
