//! `declutter verify REC.mcap...`: re-simulate recordings and compare their state digests.

use super::InputError;
use anyhow::Result;
use declutter_record::{verify, Departure, Verdict};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Recordings written by `declutter run --mcap` (with state digests, the default).
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

/// A recording that departs from its re-simulation (exit code 1).
#[derive(Debug)]
struct Differs {
    differing: usize,
    total: usize,
}

impl std::fmt::Display for Differs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} of {} recordings differ from their re-simulation",
            self.differing, self.total
        )
    }
}

impl std::error::Error for Differs {}

/// The first departure in words: where, why, and the bodies that moved (at most five).
fn describe(d: &Departure) -> String {
    let mut s = format!("differs at step {} (t = {:.3} s): {}", d.step, d.t, d.why);
    if !d.bodies.is_empty() {
        let shown: Vec<String> = d
            .bodies
            .iter()
            .take(5)
            .map(|b| match (b.moved.is_finite(), b.moved > 0.0) {
                (false, _) => format!("{} in the world in one and gone in the other", b.id),
                (true, true) if b.turned > 0.0 => {
                    format!("{} by {:.3e} m and {:.3e} rad", b.id, b.moved, b.turned)
                }
                (true, true) => format!("{} by {:.3e} m", b.id, b.moved),
                (true, false) => format!("{} turned by {:.3e} rad", b.id, b.turned),
            })
            .collect();
        let more = d.bodies.len().saturating_sub(5);
        s += &format!("; {}", shown.join(", "));
        if more > 0 {
            s += &format!(" and {more} more");
        }
    }
    s
}

pub fn run(a: Args) -> Result<()> {
    let mut differing = 0;
    for path in &a.files {
        let buf = std::fs::read(path)
            .map_err(|e| InputError(format!("cannot read {}: {e}", path.display())))?;
        let verdict = verify(&buf).map_err(|e| InputError(format!("{}: {e}", path.display())))?;
        match verdict {
            Verdict::Identical { steps, digests } => outln!(
                "{}: identical ({steps} steps, {digests} state digests)",
                path.display()
            )?,
            Verdict::Differs(d) => {
                differing += 1;
                outln!("{}: {}", path.display(), describe(&d))?;
            }
        }
    }
    if differing > 0 {
        return Err(Differs {
            differing,
            total: a.files.len(),
        }
        .into());
    }
    Ok(())
}
