//! Recordings that verify themselves: a digest of the world's state every K simulated
//! steps on `/digest`, and [`verify`], which re-simulates the recorded plan from the
//! recorded scene and config and compares digest by digest.
//!
//! A state digest is FNV-1a over the step number, the gripper's position and every
//! object's pose (presence, x, y, angle; the bits of the f64s), in scene order. The message
//! also carries the poses themselves, so a verification that finds a difference says which
//! bodies moved and by how much. [`DIGEST_FORMAT`] names this definition; a recording of
//! another format (or another declutter version, whose physics may differ) is refused, not
//! compared.

use crate::error::{Error, Result};
use crate::summary::{message_payloads, summarize_bytes};
use declutter_geom::{Fnv1a, ObjIdx, Scene};
use declutter_plan::{Plan, PlannerKind};
use declutter_sim::{run_episode, Observer, SimConfig, TableWorld};
use nalgebra::Point2;
use serde::{Deserialize, Serialize};

/// The version of the state digest's definition (and of the `/digest` message).
pub const DIGEST_FORMAT: u32 = 1;

/// The default interval of state digests, simulated steps (one simulated second at the
/// default 60 Hz).
pub const DIGEST_EVERY: u64 = 60;

/// The `/digest` message: the state after simulated step `step`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateDigest {
    /// Simulated steps so far (stepped or coasted).
    pub step: u64,
    /// Simulated time, s.
    pub t: f64,
    /// FNV-1a of the state (see the module doc), 16 hex digits.
    pub digest: String,
    /// The gripper's centre `[x, y]`, m.
    pub gripper: [f64; 2],
    /// Per object in scene order, its pose.
    pub poses: Vec<BodyPose>,
}

/// One object's pose in a [`StateDigest`] (an object, not an array: Lichtblick 1.10's JSON
/// Schema reader refuses arrays of arrays).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodyPose {
    /// Whether the object is in the world (false once in the bin or off the table; the
    /// other fields are 0 then).
    pub present: bool,
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Angle, rad.
    pub angle: f64,
}

/// The `/digest` message's JSON Schema (no type unions: Lichtblick 1.10 refuses them).
pub(crate) const DIGEST_SCHEMA: &str = r#"{"title":"declutter.StateDigest","type":"object","properties":{"step":{"type":"integer","description":"simulated steps so far"},"t":{"type":"number","description":"simulated time, s"},"digest":{"type":"string","description":"FNV-1a of the step, the gripper and every pose, hex"},"gripper":{"type":"array","items":{"type":"number"},"minItems":2,"maxItems":2},"poses":{"type":"array","items":{"type":"object","properties":{"present":{"type":"boolean","description":"in the world (false: in the bin or off the table)"},"x":{"type":"number"},"y":{"type":"number"},"angle":{"type":"number"}},"required":["present","x","y","angle"]}}},"required":["step","t","digest","gripper","poses"]}"#;

impl StateDigest {
    /// The state of `world` (of `scene`) after step `step` at time `t`.
    pub fn of(scene: &Scene, world: &TableWorld, step: u64, t: f64) -> StateDigest {
        let mut h = Fnv1a::default();
        h.u64(step);
        let g = world.gripper();
        h.f64(g.x);
        h.f64(g.y);
        let poses = scene
            .indices()
            .map(|i| match world.pose(i) {
                Some((p, a)) => {
                    h.u64(1);
                    h.f64(p.x);
                    h.f64(p.y);
                    h.f64(a);
                    BodyPose {
                        present: true,
                        x: p.x,
                        y: p.y,
                        angle: a,
                    }
                }
                None => {
                    h.u64(0);
                    BodyPose {
                        present: false,
                        x: 0.0,
                        y: 0.0,
                        angle: 0.0,
                    }
                }
            })
            .collect();
        StateDigest {
            step,
            t,
            digest: h.finish().to_string(),
            gripper: [g.x, g.y],
            poses,
        }
    }

    /// The bodies whose poses differ between `self` and `other` (the gripper as
    /// `gripper`), most moved first.
    fn differences(&self, other: &StateDigest, scene: &Scene) -> Vec<BodyDifference> {
        let diff = |id: String, a: &BodyPose, b: &BodyPose| {
            let (moved, turned) = match (a.present, b.present) {
                (false, false) => (0.0, 0.0),
                (true, true) => (
                    (Point2::new(a.x, a.y) - Point2::new(b.x, b.y)).norm(),
                    (a.angle - b.angle).abs(),
                ),
                _ => (f64::INFINITY, 0.0),
            };
            (moved != 0.0 || turned != 0.0).then_some(BodyDifference { id, moved, turned })
        };
        let gripper = |g: [f64; 2]| BodyPose {
            present: true,
            x: g[0],
            y: g[1],
            angle: 0.0,
        };
        let mut out: Vec<BodyDifference> = Vec::new();
        out.extend(diff(
            "gripper".into(),
            &gripper(self.gripper),
            &gripper(other.gripper),
        ));
        for (k, (a, b)) in self.poses.iter().zip(&other.poses).enumerate() {
            out.extend(diff(scene.id(ObjIdx(k as u32)).to_string(), a, b));
        }
        out.sort_by(|a, b| {
            b.moved
                .total_cmp(&a.moved)
                .then(b.turned.total_cmp(&a.turned))
                .then(a.id.cmp(&b.id))
        });
        out
    }
}

/// How one body's pose differs between a recording and its re-simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyDifference {
    /// The object's id, or `gripper`.
    pub id: String,
    /// How far apart the two positions are, m; infinite when the body is in the world on
    /// one side and gone on the other.
    pub moved: f64,
    /// How far apart the two angles are, rad.
    pub turned: f64,
}

/// What [`verify`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Every recorded digest was met again, and the final metrics too.
    Identical {
        /// Simulated steps of the episode.
        steps: u64,
        /// Digests compared.
        digests: usize,
    },
    /// The re-simulation departs from the recording.
    Differs(Departure),
}

/// Where a re-simulation first departs from its recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Departure {
    /// The step of the first digest that differs (or is missing on one side).
    pub step: u64,
    /// Its simulated time, s.
    pub t: f64,
    /// What differs: the bodies and by how much, most moved first; empty when the two
    /// states agree but the digest stored does not (an altered digest), or when one side
    /// has no digest at that step.
    pub bodies: Vec<BodyDifference>,
    /// What happened, in words.
    pub why: String,
}

/// Watches a re-simulation against recorded digests and notes the first departure.
struct Check<'a> {
    scene: &'a Scene,
    every: u64,
    want: &'a [StateDigest],
    step: u64,
    next: usize,
    departure: Option<Departure>,
}

impl Observer for Check<'_> {
    fn on_step(&mut self, t: f64, world: &TableWorld) {
        self.step += 1;
        if self.departure.is_some() || self.step % self.every != 0 {
            return;
        }
        let got = StateDigest::of(self.scene, world, self.step, t);
        let Some(want) = self.want.get(self.next) else {
            self.departure = Some(Departure {
                step: self.step,
                t,
                bodies: Vec::new(),
                why: "the episode runs longer than the recording".into(),
            });
            return;
        };
        self.next += 1;
        if want.step != got.step || want.digest != got.digest {
            let bodies = want.differences(&got, self.scene);
            let why = if want.step != got.step {
                format!("the recording's digest is of step {}", want.step)
            } else if bodies.is_empty() {
                "the stored digest does not match the stored poses' state".into()
            } else {
                "the state differs".into()
            };
            self.departure = Some(Departure {
                step: self.step,
                t,
                bodies,
                why,
            });
        }
    }
}

/// Re-simulate the recording in `buf` — its stored plan (no planning), scene and config —
/// and compare the state digests one by one, then the final metrics' digest.
///
/// # Errors
/// [`Error::Incompatible`] for a recording made by another declutter version or digest
/// format, or without digests; [`Error::Malformed`] when its scene, plan or config cannot
/// be read back; [`Error::Mcap`] for a file that is not MCAP.
pub fn verify(buf: &[u8]) -> Result<Verdict> {
    Stored::read(buf)?.compare()
}

/// What a recording stores for its re-simulation.
struct Stored {
    scene: Scene,
    cfg: SimConfig,
    plan: Plan,
    /// The digest interval, steps.
    every: u64,
    /// The `/digest` messages, in order.
    want: Vec<StateDigest>,
    /// The final metrics' digest, as the metadata has it.
    final_digest: Option<String>,
}

impl Stored {
    /// Read scene, config, plan and digests, refusing a recording this version cannot
    /// verify.
    fn read(buf: &[u8]) -> Result<Stored> {
        let summary = summarize_bytes(buf)?;
        let md = &summary.metadata;
        check_compatible(md)?;
        let every: u64 = parse(md.get("digest_every"), "digest_every")?;
        if every == 0 {
            return Err(Error::Incompatible(
                "has no state digests (digest_every 0)".into(),
            ));
        }
        let scene_json = summary
            .scene_json
            .as_deref()
            .ok_or_else(|| Error::Malformed("no scene.json attachment".into()))?;
        let scene = Scene::from_json(scene_json)
            .map_err(|e| Error::Malformed(format!("the scene.json attachment: {e}")))?;
        let cfg_text = md
            .get("config")
            .ok_or_else(|| Error::Malformed("no config in the metadata".into()))?;
        let cfg = SimConfig::from_json(cfg_text)
            .map_err(|e| Error::Malformed(format!("the metadata's config: {e}")))?;
        let plan = stored_plan(&scene, attachment(buf, "plan.json")?.as_deref())?;
        let want: Vec<StateDigest> = message_payloads(buf, "/digest")?
            .iter()
            .map(|p| serde_json::from_slice(p))
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| Error::Malformed(format!("a /digest message: {e}")))?;
        let final_digest = md
            .get("metrics")
            .and_then(|m| serde_json::from_str::<serde_json::Value>(m).ok())
            .and_then(|m| m["digest"].as_str().map(str::to_string));
        Ok(Stored {
            scene,
            cfg,
            plan,
            every,
            want,
            final_digest,
        })
    }

    /// Re-simulate and compare: the first departing digest, a digest one side lacks, or
    /// the final metrics' digest.
    fn compare(self) -> Result<Verdict> {
        let mut check = Check {
            scene: &self.scene,
            every: self.every,
            want: &self.want,
            step: 0,
            next: 0,
            departure: None,
        };
        let episode = run_episode(&self.scene, &self.plan, &self.cfg, &mut check);
        let (departure, next) = (check.departure, check.next);
        if let Some(d) = departure {
            return Ok(Verdict::Differs(d));
        }
        let steps = episode.metrics.steps;
        if let Some(w) = self.want.get(next) {
            return Ok(Verdict::Differs(Departure {
                step: w.step,
                t: w.t,
                bodies: Vec::new(),
                why: format!("the episode ends at step {steps}, before the recording's"),
            }));
        }
        let digest = episode.metrics.digest.to_string();
        if self.final_digest.as_deref() != Some(digest.as_str()) {
            return Ok(Verdict::Differs(Departure {
                step: steps,
                t: episode.metrics.task_time,
                bodies: Vec::new(),
                why: format!(
                    "the final metrics' digest is {digest}, the recording's {}",
                    self.final_digest.as_deref().unwrap_or("missing")
                ),
            }));
        }
        Ok(Verdict::Identical {
            steps,
            digests: self.want.len(),
        })
    }
}

/// Refuse a recording of another declutter version or digest format.
fn check_compatible(md: &std::collections::BTreeMap<String, String>) -> Result<()> {
    let version = md.get("declutter_version").map(String::as_str);
    if version != Some(env!("CARGO_PKG_VERSION")) {
        return Err(Error::Incompatible(format!(
            "made by declutter {} (this is {})",
            version.unwrap_or("of unknown version"),
            env!("CARGO_PKG_VERSION")
        )));
    }
    let format = md.get("digest_format").map(String::as_str);
    if format != Some(DIGEST_FORMAT.to_string().as_str()) {
        return Err(Error::Incompatible(match format {
            None => "has no state digests (recorded without them)".into(),
            Some(f) => format!("has digests of format {f} (this reads format {DIGEST_FORMAT})"),
        }));
    }
    Ok(())
}

fn parse<T: std::str::FromStr>(v: Option<&String>, field: &str) -> Result<T> {
    v.and_then(|s| s.parse().ok())
        .ok_or_else(|| Error::Malformed(format!("metadata field {field} missing or malformed")))
}

/// The recording's attachment `name`, as text.
fn attachment(buf: &[u8], name: &str) -> Result<Option<String>> {
    crate::summary::attachment_text(buf, name)
}

/// The plan stored in `plan.json` (planner, relocations by id, path, clearance), for
/// `scene`.
fn stored_plan(scene: &Scene, json: Option<&str>) -> Result<Plan> {
    #[derive(Deserialize)]
    struct Stored {
        planner: PlannerKind,
        relocations: Vec<String>,
        path: Vec<[f64; 2]>,
        clearance: f64,
    }
    let json = json.ok_or_else(|| Error::Malformed("no plan.json attachment".into()))?;
    let s: Stored = serde_json::from_str(json)
        .map_err(|e| Error::Malformed(format!("the plan.json attachment: {e}")))?;
    let relocations = s
        .relocations
        .iter()
        .map(|id| {
            scene.find(id).ok_or_else(|| {
                Error::Malformed(format!("plan.json relocates '{id}', not in the scene"))
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let path = s.path.iter().map(|p| Point2::new(p[0], p[1])).collect();
    Ok(Plan::new(s.planner, relocations, path, s.clearance))
}
