//! The MCAP recorder: an [`Observer`] of one episode that writes one file.

use crate::error::{Error, Result};
use crate::messages::{
    initial_roles, nanos, plan_update, stamp, table_transforms, table_update, Frame, PlanDone,
    Role, SceneDrawer, SceneTracker,
};
use crate::metrics::{MetricsMessage, METRICS_SCHEMA};
use crate::progress::{ByStage, EventLine, ProgressMessage, PROGRESS_SCHEMA, RECENT_EVENTS};
use crate::view::View;
use declutter_files::AtomicFile;
use declutter_geom::Scene;
use declutter_plan::Plan;
use declutter_sim::{Episode, Event, EventKind, Observer, Progress, SimConfig, TableWorld};
use foxglove::messages::{log, FrameTransforms, Log, SceneUpdate};
use foxglove::Encode;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// The recording's topics; each has one channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    /// The table and its walls, once (`foxglove.SceneUpdate`).
    Table,
    /// The table's frame in the centre frame, once (`foxglove.FrameTransforms`).
    Tf,
    /// The objects lying on the table, every message whole (`foxglove.SceneUpdate`).
    Scene,
    /// The gripper and the object it holds, every message whole (`foxglove.SceneUpdate`).
    Gripper,
    /// The plan drawing (`foxglove.SceneUpdate`).
    Plan,
    /// The event log (`foxglove.Log`).
    Events,
    /// The running metrics (JSON).
    Metrics,
    /// The episode so far: counts, stage, object and the latest events (JSON).
    Progress,
    /// The world's state digest every K steps, with the poses (JSON; `digest.rs`).
    Digest,
}

impl Topic {
    /// Every topic, in channel order.
    pub const ALL: [Topic; 9] = [
        Topic::Table,
        Topic::Tf,
        Topic::Scene,
        Topic::Gripper,
        Topic::Plan,
        Topic::Events,
        Topic::Metrics,
        Topic::Progress,
        Topic::Digest,
    ];

    /// The topic name.
    pub const fn name(self) -> &'static str {
        match self {
            Topic::Table => "/table",
            Topic::Tf => "/tf",
            Topic::Scene => "/scene",
            Topic::Gripper => "/gripper",
            Topic::Plan => "/plan",
            Topic::Events => "/events",
            Topic::Metrics => "/metrics",
            Topic::Progress => "/progress",
            Topic::Digest => "/digest",
        }
    }

    /// Position in [`Topic::ALL`] (indexes per-topic arrays).
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// Options for a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Rate of `/scene` updates in simulated time, Hz (default 30).
    pub scene_rate_hz: f64,
    /// Draw each object's C-space ring (default false).
    pub cspace_rings: bool,
    /// The scene's generator seed, if known, for the metadata.
    pub seed: Option<u64>,
    /// Draw, encode, frame and compress on a writer thread beside the simulation (default
    /// true). `false` does it all on the calling thread: for sweeps that already keep every
    /// core busy. The bytes are the same either way.
    pub writer_thread: bool,
    /// Write the world's state digest every this many simulated steps on `/digest`, for
    /// `declutter verify` (default [`crate::DIGEST_EVERY`], one simulated second; 0: none).
    pub digest_every: u64,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            scene_rate_hz: 30.0,
            cspace_rings: false,
            seed: None,
            writer_thread: true,
            digest_every: crate::DIGEST_EVERY,
        }
    }
}

/// Records one episode to an MCAP file: create it, pass it as the episode's observer, then
/// [`Recorder::finish`]. The file is written to a temporary sibling and renamed into place
/// by `finish`, so a failed run leaves no partial recording. After a failed write the
/// recorder refuses further writes and `finish` reports the first error.
///
/// Messages are built and protobuf-encoded on the simulating thread; one writer thread per
/// recording frames them into MCAP records and compresses the chunks, so compression runs
/// beside the physics. The writer takes the messages in the order they were produced and
/// compresses single-threaded, so the bytes do not depend on scheduling or on the machine.
///
/// ```
/// use declutter_geom::{generate, GenParams, Scene};
/// use declutter_plan::{MinRearrange, Planner};
/// use declutter_record::{RecordOptions, Recorder};
/// use declutter_sim::{run_episode, SimConfig};
///
/// let scene = Scene::new(generate(&GenParams::paper(1, 9)).unwrap()).unwrap();
/// let plan = MinRearrange::default().plan(&scene).unwrap();
/// let cfg = SimConfig::default();
/// let path = std::env::temp_dir().join(format!("declutter-doc-{}.mcap", std::process::id()));
/// let mut rec = Recorder::create(&path, &scene, &plan, &cfg, RecordOptions::default()).unwrap();
/// let episode = run_episode(&scene, &plan, &cfg, &mut rec);
/// let written = rec.finish(&episode).unwrap();
/// assert!(std::fs::metadata(&written).unwrap().len() > 0);
/// # std::fs::remove_file(&written).unwrap();
/// ```
pub struct Recorder<'a> {
    scene: &'a Scene,
    plan: &'a Plan,
    cfg: &'a SimConfig,
    opts: RecordOptions,
    out: Outbox,
    next_frame: f64,
    roles: Vec<Role>,
    /// The object in the gripper, from the events.
    held: Option<declutter_geom::ObjIdx>,
    tracker: SceneTracker,
    frames: u32,
    /// The executor's account of the episode as of the last event or approach.
    progress: Progress,
    /// The latest events as the Log shows them (at most [`RECENT_EVENTS`]), and how many
    /// there were in all.
    recent: std::collections::VecDeque<EventLine>,
    events_total: usize,
    /// The final frame, drawn again [`FINAL_HOLD`] later.
    last_frame: Option<Frame>,
    /// The episode's deepest penetrations, once it has finished (for the final `/metrics`).
    penetration: Option<declutter_sim::Penetrations>,
    last_t: f64,
    /// Simulated steps so far (for the state digests).
    steps: u64,
    /// The file being written; `None` once committed or discarded.
    file: Option<AtomicFile>,
}

/// What the writer thread is asked to do.
enum Cmd {
    /// Write a batch of encoded messages.
    Batch(Batch),
    /// Write the metadata and attachments, then the summary, and close the file.
    Finish {
        metadata: Metadata,
        attachments: Vec<Attachment<'static>>,
    },
}

/// One queued message.
enum Queued {
    /// Already encoded for `topic` at time `t`; its bytes end at `end` in the batch's data.
    Encoded { topic: Topic, t: f64, end: usize },
    /// A `/scene` frame, drawn and encoded by the writer thread.
    Scene(Frame),
}

/// Messages in production order, encoded ones back to back in `data`. Handing the writer
/// thread batches rather than single messages keeps the two threads from waking each other
/// for every message.
#[derive(Default)]
struct Batch {
    data: Vec<u8>,
    msgs: Vec<Queued>,
}

/// A batch goes to the writer thread once it holds this many bytes...
const BATCH_BYTES: usize = 16 * 1024;
/// ... or this many messages.
const BATCH_MESSAGES: usize = 32;

/// The writer thread's end of a recording: the MCAP writer, the per-topic sequences, and
/// the `/scene` drawer with its encoding buffer.
struct Sink {
    writer: mcap::Writer<BufWriter<File>>,
    /// Channel ids, indexed by [`Topic::index`].
    channels: [u16; Topic::ALL.len()],
    seq: [u32; Topic::ALL.len()],
    drawer: SceneDrawer,
    /// Encoding buffers of the `/scene` and `/gripper` parts of a frame.
    bufs: [Vec<u8>; 2],
    first_error: Option<Error>,
}

impl Sink {
    fn write(&mut self, topic: Topic, t: f64, data: &[u8]) -> Result<()> {
        let k = topic.index();
        let header = MessageHeader {
            channel_id: self.channels[k],
            sequence: self.seq[k],
            log_time: nanos(t),
            publish_time: nanos(t),
        };
        self.seq[k] += 1;
        Ok(self.writer.write_to_known_channel(&header, data)?)
    }

    fn write_scene(&mut self, d: &Frame) -> Result<()> {
        self.drawer.draw(d);
        let [mut scene, mut hand] = std::mem::take(&mut self.bufs);
        scene.clear();
        hand.clear();
        self.drawer.encode(d, &mut scene, &mut hand);
        let mut res = Ok(());
        if d.objects.is_some() {
            res = self.write(Topic::Scene, d.t, &scene);
        }
        if res.is_ok() && d.hand.is_some() {
            res = self.write(Topic::Gripper, d.t, &hand);
        }
        self.bufs = [scene, hand];
        res
    }

    /// Carry out one command. After the first error, later messages are ignored and
    /// `Finish` returns the error. Returns `Some` once finished.
    fn handle(&mut self, cmd: Cmd) -> Option<Result<()>> {
        match cmd {
            Cmd::Batch(b) => {
                let mut start = 0;
                for m in &b.msgs {
                    if self.first_error.is_some() {
                        break;
                    }
                    self.first_error = match m {
                        &Queued::Encoded { topic, t, end } => {
                            let r = self.write(topic, t, &b.data[start..end]);
                            start = end;
                            r.err()
                        }
                        Queued::Scene(d) => self.write_scene(d).err(),
                    };
                }
                None
            }
            Cmd::Finish {
                metadata,
                attachments,
            } => Some(match self.first_error.take() {
                Some(e) => Err(e),
                None => self.close(&metadata, &attachments),
            }),
        }
    }

    fn close(&mut self, metadata: &Metadata, attachments: &[Attachment<'static>]) -> Result<()> {
        self.writer.write_metadata(metadata)?;
        for a in attachments {
            self.writer.attach(a)?;
        }
        self.writer.finish()?;
        Ok(())
    }

    /// Serve commands until `Finish` (or until the recorder is dropped, which abandons the
    /// file).
    fn run(mut self, rx: Receiver<Cmd>) -> Result<()> {
        for cmd in rx {
            if let Some(res) = self.handle(cmd) {
                return res;
            }
        }
        Err(Error::Stopped("was abandoned"))
    }
}

/// Where the simulating thread's batches go.
enum SinkHandle {
    /// To a writer thread, through a bounded queue.
    Thread {
        tx: SyncSender<Cmd>,
        thread: JoinHandle<Result<()>>,
    },
    /// Written on the simulating thread itself.
    Inline(Box<Sink>),
}

impl SinkHandle {
    /// Hand over one command; `Some` once the recording is closed.
    fn send(&mut self, cmd: Cmd) -> std::result::Result<Option<Result<()>>, ()> {
        match self {
            SinkHandle::Thread { tx, .. } => tx.send(cmd).map(|()| None).map_err(|_| ()),
            SinkHandle::Inline(sink) => Ok(sink.handle(cmd)),
        }
    }
}

/// The simulating thread's outgoing messages: the batch being filled, the writer thread,
/// and the first error met (after which nothing more is queued).
struct Outbox {
    sink: Option<SinkHandle>,
    batch: Batch,
    error: Option<String>,
}

impl Outbox {
    /// Encode one message on `topic` at time `t` into the batch with `encode`, which
    /// appends the message's bytes; an error leaves the batch as it was and poisons the
    /// recorder.
    fn queue(
        &mut self,
        topic: Topic,
        t: f64,
        encode: impl FnOnce(&mut Vec<u8>) -> std::result::Result<(), String>,
    ) {
        if self.error.is_some() || self.sink.is_none() {
            return;
        }
        let start = self.batch.data.len();
        if let Err(e) = encode(&mut self.batch.data) {
            self.batch.data.truncate(start);
            self.error = Some(e);
            return;
        }
        self.batch.msgs.push(Queued::Encoded {
            topic,
            t,
            end: self.batch.data.len(),
        });
        self.flush_if_full();
    }

    /// Queue a `/scene` frame.
    fn queue_scene(&mut self, d: Frame) {
        if self.error.is_some() || self.sink.is_none() {
            return;
        }
        self.batch.msgs.push(Queued::Scene(d));
        self.flush_if_full();
    }

    fn flush_if_full(&mut self) {
        if self.batch.data.len() >= BATCH_BYTES || self.batch.msgs.len() >= BATCH_MESSAGES {
            self.flush();
        }
    }

    /// Hand the batch to the writer thread.
    fn flush(&mut self) {
        if self.batch.msgs.is_empty() {
            return;
        }
        let b = std::mem::replace(
            &mut self.batch,
            Batch {
                data: Vec::with_capacity(BATCH_BYTES + BATCH_BYTES / 4),
                msgs: Vec::with_capacity(BATCH_MESSAGES),
            },
        );
        if let Some(sink) = self.sink.as_mut() {
            if sink.send(Cmd::Batch(b)).is_err() {
                // The writer thread only leaves early on a panic; `finish` reports it.
                self.error = Some("the writer thread stopped".into());
            }
        }
    }

    /// Send what is batched, close the queue and wait for the writer thread; `finish` is the
    /// last command (or `None` to abandon the file).
    fn close(&mut self, finish: Option<Cmd>) -> Result<()> {
        self.flush();
        match self.sink.take() {
            None => Err(Error::Stopped("was closed twice")),
            Some(SinkHandle::Inline(mut sink)) => match finish.map(|cmd| sink.handle(cmd)) {
                Some(Some(res)) => res,
                _ => Err(Error::Stopped("was abandoned")),
            },
            Some(SinkHandle::Thread { tx, thread }) => {
                if let Some(cmd) = finish {
                    // A failed send means the thread is gone; joining it tells why.
                    let _ = tx.send(cmd);
                }
                drop(tx);
                match thread.join() {
                    Ok(res) => res,
                    Err(_) => Err(Error::Stopped("lost its writer thread (it panicked)")),
                }
            }
        }
    }
}

/// Batches queued for the writer thread before the simulation waits for it.
const QUEUE: usize = 64;

/// `/metrics` gets the running values every this many `/scene` frame times (2 s at 30 Hz)
/// as well as around every event.
const METRICS_EVERY: u32 = 60;

/// A step this close (s) before the next frame's time counts as reaching it (the steps'
/// times are sums of `dt` and carry rounding).
const FRAME_TIME_SLACK: f64 = 1e-9;

/// How long (s of log time) the final state is held after the episode ends: the last
/// `/scene`, `/gripper`, `/metrics` and `/progress` are sent again then, so clicking the
/// timeline's end lands after every event, on the final state.
pub const FINAL_HOLD: f64 = 1.0;

impl Sink {
    /// The MCAP writer on `file` (zstd level 1, single-threaded so that the bytes do not
    /// depend on the machine) with every channel declared, in [`Topic::ALL`] order.
    fn open(file: File, scene: &Scene, cspace_rings: bool) -> Result<Sink> {
        let mut w = WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            // Single-threaded compression: the bytes must not depend on the machine's cores.
            .compression_threads(0)
            .profile("")
            .library(concat!("declutter-record ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))?;
        let channels = declare_channels(&mut w)?;
        Ok(Sink {
            writer: w,
            channels,
            seq: [0; Topic::ALL.len()],
            drawer: SceneDrawer::new(scene, cspace_rings),
            bufs: [Vec::with_capacity(4096), Vec::with_capacity(512)],
            first_error: None,
        })
    }
}

/// Declare the schemas and channels: table, tf, scene, gripper, plan, events, metrics,
/// progress.
fn declare_channels(w: &mut mcap::Writer<BufWriter<File>>) -> Result<[u16; Topic::ALL.len()]> {
    let add = |w: &mut mcap::Writer<BufWriter<File>>,
               topic: &str,
               schema: Option<foxglove::Schema>,
               enc: &str|
     -> Result<u16> {
        let sid = match schema {
            Some(s) => w.add_schema(&s.name, &s.encoding, &s.data)?,
            None => 0,
        };
        Ok(w.add_channel(sid, topic, enc, &BTreeMap::new())?)
    };
    let scene_update = || SceneUpdate::get_schema();
    let scene_enc = SceneUpdate::get_message_encoding();
    let table_ch = add(w, Topic::Table.name(), scene_update(), &scene_enc)?;
    let tf_ch = add(
        w,
        Topic::Tf.name(),
        FrameTransforms::get_schema(),
        &FrameTransforms::get_message_encoding(),
    )?;
    let scene_ch = add(w, Topic::Scene.name(), scene_update(), &scene_enc)?;
    let gripper_ch = add(w, Topic::Gripper.name(), scene_update(), &scene_enc)?;
    let plan_ch = add(w, Topic::Plan.name(), scene_update(), &scene_enc)?;
    let events_ch = add(
        w,
        Topic::Events.name(),
        Log::get_schema(),
        &Log::get_message_encoding(),
    )?;
    let msid = w.add_schema("declutter.Metrics", "jsonschema", METRICS_SCHEMA.as_bytes())?;
    let metrics_ch = w.add_channel(msid, Topic::Metrics.name(), "json", &BTreeMap::new())?;
    let psid = w.add_schema(
        "declutter.Progress",
        "jsonschema",
        PROGRESS_SCHEMA.as_bytes(),
    )?;
    let progress_ch = w.add_channel(psid, Topic::Progress.name(), "json", &BTreeMap::new())?;
    let dsid = w.add_schema(
        "declutter.StateDigest",
        "jsonschema",
        crate::digest::DIGEST_SCHEMA.as_bytes(),
    )?;
    let digest_ch = w.add_channel(dsid, Topic::Digest.name(), "json", &BTreeMap::new())?;
    Ok([
        table_ch,
        tf_ch,
        scene_ch,
        gripper_ch,
        plan_ch,
        events_ch,
        metrics_ch,
        progress_ch,
        digest_ch,
    ])
}

impl<'a> Recorder<'a> {
    /// Start a recording of `plan` executed on `scene` with `cfg`, to be written at `path`.
    ///
    /// # Errors
    /// [`Error::File`] if the temporary file beside `path` cannot be created (missing or
    /// unwritable directory), [`Error::Mcap`] if the header cannot be written.
    pub fn create(
        path: &Path,
        scene: &'a Scene,
        plan: &'a Plan,
        cfg: &'a SimConfig,
        opts: RecordOptions,
    ) -> Result<Recorder<'a>> {
        let atomic = AtomicFile::create(path)?;
        let file = atomic.try_clone_file()?;
        let opened = Sink::open(file, scene, opts.cspace_rings);
        // On an error the temporary file goes with `atomic`'s drop.
        let sink = opened?;
        let sink = if opts.writer_thread {
            let (tx, rx) = sync_channel(QUEUE);
            let thread = std::thread::Builder::new()
                .name("declutter-record".into())
                .spawn(move || sink.run(rx))
                .map_err(|source| Error::Io {
                    action: "start a writer thread for",
                    path: path.display().to_string(),
                    source,
                })?;
            SinkHandle::Thread { tx, thread }
        } else {
            SinkHandle::Inline(Box::new(sink))
        };
        let mut r = Recorder {
            scene,
            plan,
            cfg,
            opts,
            out: Outbox {
                sink: Some(sink),
                batch: Batch::default(),
                error: None,
            },
            next_frame: 0.0,
            roles: initial_roles(scene, plan),
            held: None,
            tracker: SceneTracker::new(scene.len()),
            frames: 0,
            progress: Progress::default(),
            recent: std::collections::VecDeque::with_capacity(RECENT_EVENTS),
            events_total: 0,
            last_frame: None,
            penetration: None,
            last_t: 0.0,
            steps: 0,
            file: Some(atomic),
        };
        let view = View::new(scene, cfg);
        r.write_msg(Topic::Table, 0.0, &table_update(scene, &view));
        r.write_msg(Topic::Tf, 0.0, &table_transforms(&view));
        let up = plan_update(0.0, scene, plan, PlanDone::default());
        r.write_msg(Topic::Plan, 0.0, &up);
        r.write_metrics(0.0);
        r.write_progress(0.0, false);
        if let Some(e) = r.out.error.take() {
            r.abort();
            return Err(Error::Unencodable(e));
        }
        Ok(r)
    }

    fn write_msg<M: Encode>(&mut self, topic: Topic, t: f64, msg: &M) {
        self.out.queue(topic, t, |buf| {
            buf.reserve(msg.encoded_len().unwrap_or(256));
            msg.encode(buf)
                .map_err(|e| format!("cannot encode {}: {e}", topic.name()))
        });
    }

    fn write_metrics(&mut self, t: f64) {
        let (a, b) = (self.progress.relocated, self.progress.collisions);
        // The final message: the episode's deepest penetrations, mm.
        let mm =
            |d: &Option<declutter_sim::Depth>| d.as_ref().map_or(0.0, |d| d.depth.max(0.0) * 1e3);
        let msg = MetricsMessage {
            t,
            a,
            b,
            a_plus_b: a + b,
            wall_mm: self.penetration.as_ref().map(|p| mm(&p.wall)),
            overlap_mm: self.penetration.as_ref().map(|p| mm(&p.bodies)),
        };
        let data = msg.to_json();
        self.out.queue(Topic::Metrics, t, |buf| {
            buf.extend_from_slice(data.as_bytes());
            Ok(())
        });
    }

    fn write_progress(&mut self, t: f64, done: bool) {
        let p = &self.progress;
        let id = |o: declutter_geom::ObjIdx| self.scene.id(o).to_string();
        let msg = ProgressMessage {
            t,
            a: p.relocated,
            b: p.collisions,
            b_by_stage: ByStage {
                approach: p.by_stage.approach,
                carry_out: p.by_stage.carry_out,
                final_fetch: p.by_stage.final_fetch,
            },
            stage: p.stage.name().to_string(),
            object: p.object.map(id),
            held: self.held.map(id),
            events_total: self.events_total,
            recent_events: self.recent.iter().cloned().collect(),
            done,
        };
        let data = msg.to_json();
        self.out.queue(Topic::Progress, t, |buf| {
            buf.extend_from_slice(data.as_bytes());
            Ok(())
        });
    }

    /// Stop the writer thread, dropping what it has not written, and remove the file.
    fn abort(&mut self) {
        if self.out.sink.is_some() {
            let _ = self.out.close(None);
        }
        if let Some(f) = self.file.take() {
            f.discard();
        }
    }

    /// Write the final metrics, metadata (planner, scene, seed, version, config) and
    /// attachments (the scene and plan JSON), close the file and move it into place.
    ///
    /// # Errors
    /// The first error met while recording, or while finishing and renaming; the partial
    /// file is removed.
    pub fn finish(mut self, episode: &Episode) -> Result<PathBuf> {
        self.write_final_state(episode);
        if let Some(e) = self.out.error.take() {
            self.abort();
            return Err(Error::Poisoned(e));
        }
        let res = self
            .closing(episode)
            .and_then(|finish| self.out.close(Some(finish)));
        let file = self
            .file
            .take()
            .expect("a recording in progress has its file");
        match res {
            Ok(()) => Ok(file.commit()?),
            Err(e) => {
                file.discard();
                Err(e)
            }
        }
    }

    /// The episode's final counts and penetrations on `/metrics` and `/progress`, then the
    /// final state held: the same frame, metrics and progress [`FINAL_HOLD`] later.
    fn write_final_state(&mut self, episode: &Episode) {
        let t = episode.metrics.task_time.max(self.last_t);
        self.progress.relocated = episode.metrics.relocated;
        self.progress.collisions = episode.metrics.collisions;
        self.progress.by_stage = episode.metrics.collisions_by_stage;
        self.penetration = Some(episode.metrics.penetration.clone());
        self.write_metrics(t);
        self.write_progress(t, true);
        let hold = t + FINAL_HOLD;
        if let Some(mut d) = self.last_frame.take() {
            d.t = hold;
            self.out.queue_scene(d);
        }
        self.write_metrics(hold);
        self.write_progress(hold, true);
    }

    /// What the writer thread writes last: the `declutter` metadata record and the scene
    /// and plan attachments.
    fn closing(&self, episode: &Episode) -> Result<Cmd> {
        let mut md = BTreeMap::new();
        md.insert("planner".to_string(), self.plan.planner.to_string());
        md.insert("scene".to_string(), self.scene.name().to_string());
        md.insert(
            "seed".to_string(),
            self.opts
                .seed
                .map_or_else(|| "none".to_string(), |s| s.to_string()),
        );
        md.insert(
            "declutter_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        );
        md.insert("config".to_string(), to_json("config", self.cfg)?);
        md.insert(
            "digest_format".to_string(),
            crate::DIGEST_FORMAT.to_string(),
        );
        md.insert(
            "digest_every".to_string(),
            self.opts.digest_every.to_string(),
        );
        md.insert("metrics".to_string(), to_json("metrics", &episode.metrics)?);
        let attachment = |name: &str, json: String| Attachment {
            log_time: 0,
            create_time: 0,
            name: name.into(),
            media_type: "application/json".into(),
            data: json.into_bytes().into(),
        };
        Ok(Cmd::Finish {
            metadata: Metadata {
                name: "declutter".into(),
                metadata: md,
            },
            attachments: vec![
                attachment("scene.json", self.scene.doc().to_json_pretty()),
                attachment(
                    "plan.json",
                    plan_json(self.scene, self.plan, self.cfg.motion),
                ),
            ],
        })
    }
}

/// `v` as JSON for the metadata record, or the error naming `what`.
fn to_json(what: &'static str, v: &impl serde::Serialize) -> Result<String> {
    serde_json::to_string(v).map_err(|source| Error::Json { what, source })
}

impl Drop for Recorder<'_> {
    fn drop(&mut self) {
        // Dropped without finish (e.g. the run failed): leave nothing behind.
        if self.out.sink.is_some() {
            self.abort();
        }
    }
}

/// The plan as JSON (the same keys as `declutter plan --json`, without the timings and the
/// feasibility), its predicted collisions those of `motion`, the motion the recording runs
/// — left out on a scene with boxes or polygons, as `plan --json` leaves them (they take
/// bounding discs there).
pub(crate) fn plan_json(scene: &Scene, plan: &Plan, motion: declutter_plan::Motion) -> String {
    let named = if scene.has_shapes() {
        plan.named(scene)
    } else {
        plan.named_with(scene, &plan.predict(scene, motion))
    };
    // Through a `Value`, so the keys come out in the map's order, as they always have.
    let v = serde_json::to_value(named).expect("plan serializes");
    serde_json::to_string_pretty(&v).expect("plan serializes")
}

impl Observer for Recorder<'_> {
    fn on_step(&mut self, t: f64, world: &TableWorld) {
        self.last_t = t;
        self.steps += 1;
        let every = self.opts.digest_every;
        if every > 0 && self.steps % every == 0 && self.out.error.is_none() {
            let d = crate::digest::StateDigest::of(self.scene, world, self.steps, t);
            let data = serde_json::to_string(&d).map_err(|e| e.to_string());
            self.out.queue(Topic::Digest, t, |buf| {
                buf.extend_from_slice(data?.as_bytes());
                Ok(())
            });
        }
        if t + FRAME_TIME_SLACK < self.next_frame || self.out.error.is_some() {
            return;
        }
        self.next_frame += 1.0 / self.opts.scene_rate_hz;
        let first = self.frames == 0;
        self.frames += 1;
        if let Some(d) = self
            .tracker
            .frame(t, self.scene, world, &self.roles, self.held, first)
        {
            self.out.queue_scene(d);
        }
        if self.frames % METRICS_EVERY == 1 {
            self.write_metrics(t);
        }
    }

    fn on_finish(&mut self, t: f64, world: &TableWorld) {
        // The final state (after the last release and the success or failure event), so
        // the last frame shows how the episode ended.
        self.last_t = self.last_t.max(t);
        if self.out.error.is_none() {
            if let Some(d) =
                self.tracker
                    .frame(self.last_t, self.scene, world, &self.roles, self.held, true)
            {
                self.last_frame = Some(d.clone());
                self.out.queue_scene(d);
            }
        }
    }

    fn on_progress(&mut self, t: f64, progress: &Progress) {
        self.progress = *progress;
        self.write_progress(t, false);
    }

    fn on_event(&mut self, e: &Event, progress: &Progress) {
        // The values just before the event, then after it: the Plot shows clean steps.
        self.write_metrics(e.t);
        self.apply(e, progress);
        let (level, text) = log_line(self.scene, &e.kind);
        let msg = Log {
            timestamp: Some(stamp(e.t)),
            level: level as i32,
            message: text,
            name: "declutter".into(),
            file: String::new(),
            line: 0,
        };
        self.write_msg(Topic::Events, e.t, &msg);
        if self.recent.len() == RECENT_EVENTS {
            self.recent.pop_front();
        }
        self.recent.push_back(EventLine {
            t: e.t,
            text: msg.message,
        });
        self.events_total += 1;
        self.progress = *progress;
        self.write_metrics(e.t);
        self.write_progress(e.t, false);
    }
}

impl Recorder<'_> {
    /// What event `e` changes in what is drawn: the held object, the plan overlay after a
    /// release (what is done faded), a kept object's role after a collision.
    fn apply(&mut self, e: &Event, progress: &Progress) {
        match &e.kind {
            EventKind::Grasp { object } => self.held = Some(*object),
            EventKind::PutDown { .. } => self.held = None,
            EventKind::Release { object } => {
                self.held = None;
                let done = PlanDone {
                    relocated: progress.relocated,
                    target: *object == self.scene.target(),
                };
                let up = plan_update(e.t, self.scene, self.plan, done);
                self.write_msg(Topic::Plan, e.t, &up);
            }
            EventKind::Collision { object, .. } if self.roles[object.index()] == Role::Kept => {
                self.roles[object.index()] = Role::Disturbed;
            }
            _ => {}
        }
    }
}

/// The Log's level and text for an event of `scene`.
fn log_line(scene: &Scene, kind: &EventKind) -> (log::Level, String) {
    let id = |o: &declutter_geom::ObjIdx| scene.id(*o);
    match kind {
        EventKind::Grasp { object } => (log::Level::Info, format!("grasp {}", id(object))),
        EventKind::Release { object } => (
            log::Level::Info,
            format!("release {} into the bin", id(object)),
        ),
        EventKind::PutDown { object } => (
            log::Level::Info,
            format!("put {} down on the table", id(object)),
        ),
        EventKind::Collision {
            object,
            displacement,
            stage,
        } => {
            let (who, during) = (id(object), stage.name());
            let text = match displacement {
                Some(d) => format!(
                    "collision with {who} ({during}): displaced {:.1} mm",
                    d * 1e3
                ),
                None => format!("collision with {who} ({during}): pushed off the table"),
            };
            (log::Level::Warning, text)
        }
        EventKind::WallContact { held, side } => (
            log::Level::Info,
            match held {
                Some(h) => format!("{} touches the {side} wall", id(h)),
                None => format!("gripper touches the {side} wall"),
            },
        ),
        EventKind::PushedOff { object } => (
            log::Level::Warning,
            format!("{} pushed off the table", id(object)),
        ),
        EventKind::Replan { changed, remaining } => (
            log::Level::Info,
            format!(
                "replanned: {} ({remaining} relocations pending)",
                if *changed { "new plan" } else { "same plan" }
            ),
        ),
        EventKind::Success => (
            log::Level::Info,
            "success: the target is in the bin".to_string(),
        ),
        EventKind::Failure { failure } => (log::Level::Error, format!("failure: {failure}")),
    }
}
