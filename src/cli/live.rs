//! `--live`: serve episodes to Foxglove / Lichtblick over the `foxglove.websocket.v1`
//! protocol, with the recordings' topics, schemas and messages, paced in simulated time.
//!
//! An episode is recorded into memory by the same recorder as `--mcap` and its messages are
//! sent at their log times divided by the rate (`--rate 1`: real time; `--rate max`: as
//! fast as they go), so a viewer sees exactly what the recording holds. Streaming starts
//! when the first client subscribes. Every channel's latest message is kept, and a client
//! that subscribes later — mid-episode — is sent it at once, so `/table`, `/tf` and `/plan`
//! (sent once at t = 0) and the whole-state topics reach it too. Episodes follow one another
//! on one timeline (each starts a second after the last ended), each announced on
//! `/episode` (its index, seed, planner, scene).
//!
//! The protocol is spoken here, over tungstenite, rather than by the `foxglove` crate's
//! server: foxglove 0.30's server negotiates only `foxglove.sdk.v1`, which Lichtblick 1.10
//! (`@foxglove/ws-protocol` 0.7) does not offer. What is used of `foxglove.websocket.v1`:
//! `serverInfo` with the `time` capability, `advertise` (JSON schemas as text, protobuf
//! `FileDescriptorSet`s in base64), the client's `subscribe` / `unsubscribe`, binary message
//! data frames (opcode 1: subscription id, log time, payload) and time frames (opcode 2: the
//! simulated time, so the viewer's clock is the episode's). One thread per client; nothing
//! async.

use anyhow::Result;
use base64::Engine as _;
use declutter_record::RecordedMessage;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tungstenite::handshake::server::{Request, Response};
use tungstenite::{Message, WebSocket};

/// The WebSocket subprotocol of Foxglove's (and Lichtblick's) live connections.
const SUBPROTOCOL: &str = "foxglove.websocket.v1";

/// The `/episode` message's schema.
const EPISODE_SCHEMA: &str = r#"{"title":"declutter.Episode","type":"object","properties":{"index":{"type":"integer","description":"the episode's place in the stream, from 1"},"total":{"type":"integer"},"scene":{"type":"string"},"seed":{"type":"integer","description":"the generator seed (-1: not generated)"},"planner":{"type":"string"}},"required":["index","total","scene","seed","planner"]}"#;

/// The gap between two streamed episodes on the timeline, ns.
const EPISODE_GAP_NS: u64 = 1_000_000_000;

/// The longest the server waits, when it stops, for its clients to be sent what is queued.
const DRAIN: Duration = Duration::from_secs(10);

/// How long a client thread waits for the viewer's requests before sending what is queued.
const POLL: Duration = Duration::from_millis(5);

/// How fast simulated time is played.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rate {
    /// Simulated seconds per wall-clock second.
    Times(f64),
    /// No pacing.
    Max,
}

/// Parse `--rate`: a positive number or `max`.
pub fn parse_rate(s: &str) -> std::result::Result<Rate, String> {
    if s == "max" {
        return Ok(Rate::Max);
    }
    match s.parse::<f64>() {
        Ok(r) if r.is_finite() && r > 0.0 => Ok(Rate::Times(r)),
        _ => Err(format!("expected a positive number or max, got '{s}'")),
    }
}

/// The live options `run` and `experiment` share.
#[derive(Debug, Clone, clap::Args)]
pub struct LiveArgs {
    /// Serve the episodes live on a Foxglove WebSocket at ADDR (default 127.0.0.1:8765): in
    /// Lichtblick or Foxglove, Open connection → Foxglove WebSocket. Starts when a viewer
    /// subscribes; each episode is announced on `/episode` (an experiment's come after the
    /// sweep, one at a time, re-simulated: the same episodes).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
    pub live: Option<String>,
    /// With `--live`: simulated seconds per second (`1`: real time), or `max`.
    #[arg(long, value_parser = parse_rate, default_value = "1")]
    pub rate: Rate,
    /// With `--live`: seconds to keep serving the final state after the last episode.
    #[arg(long, value_name = "SECS", default_value_t = 30.0)]
    pub linger: f64,
}

/// What an episode is, for `/episode`.
pub struct Label {
    pub scene: String,
    pub seed: Option<u64>,
    pub planner: String,
}

/// An advertised channel and the latest message sent on it.
struct Channel {
    advert: Value,
    latest: Option<(u64, Vec<u8>)>,
}

/// A connected client: what to send it, and its subscriptions (channel id → subscription id).
struct Client {
    tx: Sender<Message>,
    subs: BTreeMap<u64, u32>,
}

/// What the server shares between the streaming thread and the client threads.
#[derive(Default)]
struct Hub {
    /// Channels by id (ids from 1, in order of first use) and their topics.
    channels: BTreeMap<u64, Channel>,
    by_topic: BTreeMap<String, u64>,
    clients: BTreeMap<u64, Client>,
    next_client: u64,
    /// The simulated time last announced (the `time` capability), ns.
    clock: Option<u64>,
}

/// A binary message data frame.
fn data_frame(sub: u32, t: u64, data: &[u8]) -> Message {
    let mut b = Vec::with_capacity(13 + data.len());
    b.push(0x01);
    b.extend_from_slice(&sub.to_le_bytes());
    b.extend_from_slice(&t.to_le_bytes());
    b.extend_from_slice(data);
    Message::Binary(b.into())
}

impl Hub {
    fn advertise(adverts: Vec<Value>) -> Message {
        Message::Text(
            json!({"op": "advertise", "channels": adverts})
                .to_string()
                .into(),
        )
    }

    /// The channel of `topic`, advertised to every client when it is new.
    fn channel(&mut self, topic: &str, encoding: &str, schema: &(String, String, Vec<u8>)) -> u64 {
        if let Some(&id) = self.by_topic.get(topic) {
            return id;
        }
        let id = self.channels.len() as u64 + 1;
        let text = match schema.1.as_str() {
            "protobuf" => base64::engine::general_purpose::STANDARD.encode(&schema.2),
            _ => String::from_utf8_lossy(&schema.2).into_owned(),
        };
        let advert = json!({
            "id": id, "topic": topic, "encoding": encoding,
            "schemaName": schema.0, "schema": text, "schemaEncoding": schema.1,
        });
        for c in self.clients.values() {
            let _ = c.tx.send(Hub::advertise(vec![advert.clone()]));
        }
        self.channels.insert(
            id,
            Channel {
                advert,
                latest: None,
            },
        );
        self.by_topic.insert(topic.to_string(), id);
        id
    }

    /// Send `data` on channel `id` at time `t` to its subscribers, keeping it as the latest;
    /// the clock moves to `t` first, so a viewer's time is the simulated time.
    fn publish(&mut self, id: u64, t: u64, data: &[u8]) {
        if self.clock.is_none_or(|c| c < t) {
            self.clock = Some(t);
            let mut frame = vec![0x02];
            frame.extend_from_slice(&t.to_le_bytes());
            for c in self.clients.values() {
                let _ = c.tx.send(Message::Binary(frame.clone().into()));
            }
        }
        for c in self.clients.values() {
            if let Some(&sub) = c.subs.get(&id) {
                let _ = c.tx.send(data_frame(sub, t, data));
            }
        }
        if let Some(ch) = self.channels.get_mut(&id) {
            ch.latest = Some((t, data.to_vec()));
        }
    }

    /// Handle a client's request (`subscribe`, `unsubscribe`); a new subscription gets the
    /// channel's latest message at once.
    fn request(&mut self, client: u64, text: &str) {
        let Ok(v) = serde_json::from_str::<Value>(text) else {
            return;
        };
        let Some(c) = self.clients.get_mut(&client) else {
            return;
        };
        match v["op"].as_str() {
            Some("subscribe") => {
                for s in v["subscriptions"].as_array().into_iter().flatten() {
                    let (Some(sub), Some(ch)) = (s["id"].as_u64(), s["channelId"].as_u64()) else {
                        continue;
                    };
                    let Some(channel) = self.channels.get(&ch) else {
                        continue;
                    };
                    c.subs.insert(ch, sub as u32);
                    if let Some((t, data)) = &channel.latest {
                        let _ = c.tx.send(data_frame(sub as u32, *t, data));
                    }
                }
            }
            Some("unsubscribe") => {
                let gone: Vec<u64> = v["subscriptionIds"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(Value::as_u64)
                    .collect();
                c.subs.retain(|_, s| !gone.contains(&u64::from(*s)));
            }
            _ => {}
        }
    }
}

/// A live server and where its timeline stands.
pub struct Live {
    hub: Arc<Mutex<Hub>>,
    subscribed: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    rate: Rate,
    /// Where the next episode starts on the timeline, ns.
    offset: u64,
    streamed: usize,
}

/// Lock the hub (a client thread that panicked while holding it leaves it usable).
fn lock(hub: &Mutex<Hub>) -> std::sync::MutexGuard<'_, Hub> {
    hub.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Serve one client until it goes away or the server stops.
fn serve(
    stream: TcpStream,
    id: u64,
    hub: Arc<Mutex<Hub>>,
    subscribed: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
) {
    let accept = |req: &Request, mut res: Response| {
        let offered = req
            .headers()
            .get_all("sec-websocket-protocol")
            .iter()
            .flat_map(|h| h.to_str().unwrap_or_default().split(','))
            .any(|p| p.trim() == SUBPROTOCOL);
        if !offered {
            let body = format!("expected the {SUBPROTOCOL} subprotocol");
            return Err(Response::builder()
                .status(400)
                .body(Some(body))
                .expect("a response"));
        }
        res.headers_mut().insert(
            "sec-websocket-protocol",
            SUBPROTOCOL.parse().expect("a header value"),
        );
        Ok(res)
    };
    let Ok(mut ws) = tungstenite::accept_hdr(stream, accept) else {
        return;
    };
    let (tx, rx) = channel();
    {
        let mut h = lock(&hub);
        // `time`: the server's clock is the simulated time (binary time frames), which the
        // viewer then uses as the messages' receive time; without it, its wall clock.
        let info = json!({
            "op": "serverInfo", "name": "declutter", "capabilities": ["time"],
            "supportedEncodings": [], "metadata": {}, "sessionId": std::process::id().to_string(),
        });
        let _ = tx.send(Message::Text(info.to_string().into()));
        let adverts: Vec<Value> = h.channels.values().map(|c| c.advert.clone()).collect();
        let _ = tx.send(Hub::advertise(adverts));
        h.clients.insert(
            id,
            Client {
                tx,
                subs: BTreeMap::new(),
            },
        );
    }
    pump(&mut ws, &rx, id, &hub, &subscribed, &stop);
    lock(&hub).clients.remove(&id);
    let _ = ws.close(None);
}

/// Send what is queued for the client and read its requests, until either side ends.
fn pump(
    ws: &mut WebSocket<TcpStream>,
    rx: &Receiver<Message>,
    id: u64,
    hub: &Mutex<Hub>,
    subscribed: &AtomicBool,
    stop: &AtomicBool,
) {
    let _ = ws.get_ref().set_read_timeout(Some(POLL));
    loop {
        // Once the server stops, what is queued still goes out, then the connection ends.
        let stopping = stop.load(Ordering::SeqCst);
        while let Ok(m) = rx.try_recv() {
            if ws.write(m).is_err() {
                return;
            }
        }
        if ws.flush().is_err() || stopping {
            return;
        }
        match ws.read() {
            Ok(Message::Text(t)) => {
                lock(hub).request(id, &t);
                subscribed.store(true, Ordering::SeqCst);
            }
            Ok(Message::Close(_)) => return,
            Ok(_) => {}
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return,
        }
    }
}

/// The recording of `plan`'s episode on `scene` with `cfg`, in memory (written to a
/// temporary file by the recorder, read back, removed): what a live view streams.
pub fn recorded(
    scene: &declutter_geom::Scene,
    plan: &declutter_plan::Plan,
    cfg: &declutter_sim::SimConfig,
    opts: declutter_record::RecordOptions,
) -> Result<Vec<u8>> {
    let path = std::env::temp_dir().join(format!(
        "declutter-live-{}-{}.mcap",
        std::process::id(),
        plan.planner.name()
    ));
    let mut rec = declutter_record::Recorder::create(&path, scene, plan, cfg, opts)?;
    let ep = declutter_sim::run_episode(scene, plan, cfg, &mut rec);
    let done = rec.finish(&ep)?;
    let bytes = std::fs::read(&done);
    let _ = std::fs::remove_file(&done);
    Ok(bytes?)
}

impl Live {
    /// Start serving at `addr` (`HOST:PORT`; port 0 picks one) and say where on stderr.
    pub fn start(addr: &str, rate: Rate) -> Result<Live> {
        let listener = TcpListener::bind(addr)
            .map_err(|e| super::InputError(format!("--live {addr}: {e}")))?;
        let bound = listener.local_addr()?;
        let hub: Arc<Mutex<Hub>> = Arc::default();
        let subscribed = Arc::new(AtomicBool::new(false));
        let stop = Arc::new(AtomicBool::new(false));
        {
            let (hub, subscribed, stop) = (hub.clone(), subscribed.clone(), stop.clone());
            std::thread::spawn(move || {
                for stream in listener.incoming().flatten() {
                    let id = {
                        let mut h = lock(&hub);
                        h.next_client += 1;
                        h.next_client
                    };
                    let (hub, subscribed, stop) = (hub.clone(), subscribed.clone(), stop.clone());
                    std::thread::spawn(move || serve(stream, id, hub, subscribed, stop));
                }
            });
        }
        eprintln!(
            "live: ws://{bound} (Lichtblick / Foxglove: Open connection → Foxglove WebSocket); waiting for a viewer"
        );
        Ok(Live {
            hub,
            subscribed,
            stop,
            rate,
            offset: 0,
            streamed: 0,
        })
    }

    /// Stream one recorded episode (`mcap`, the recording's bytes), announced as `label`,
    /// the `index`-th of `total`; the first waits for a viewer to subscribe.
    pub fn stream(&mut self, label: &Label, index: usize, total: usize, mcap: &[u8]) -> Result<()> {
        let messages = declutter_record::read_messages(mcap)?;
        let episode_schema = (
            "declutter.Episode".to_string(),
            "jsonschema".to_string(),
            EPISODE_SCHEMA.as_bytes().to_vec(),
        );
        let (episode, ids) = {
            let mut h = lock(&self.hub);
            let episode = h.channel("/episode", "json", &episode_schema);
            let ids: Vec<u64> = messages
                .iter()
                .map(|m| h.channel(&m.topic, &m.encoding, &m.schema))
                .collect();
            (episode, ids)
        };
        while !self.subscribed.load(Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(20));
        }
        let announce = json!({
            "index": index, "total": total, "scene": label.scene,
            "seed": label.seed.map_or(-1, |s| s as i64), "planner": label.planner,
        })
        .to_string();
        lock(&self.hub).publish(episode, self.offset, announce.as_bytes());
        let start = Instant::now();
        let mut end = 0;
        for (m, &id) in messages.iter().zip(&ids) {
            self.pace(start, m);
            lock(&self.hub).publish(id, self.offset + m.log_time, &m.data);
            end = end.max(m.log_time);
        }
        self.offset += end + EPISODE_GAP_NS;
        self.streamed += 1;
        Ok(())
    }

    /// Sleep until message `m` is due (its log time over the rate since `start`).
    fn pace(&self, start: Instant, m: &RecordedMessage) {
        if let Rate::Times(r) = self.rate {
            let due = start + Duration::from_secs_f64(m.log_time as f64 / 1e9 / r);
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
    }

    /// Keep serving for `linger` seconds (the final state stays available to viewers
    /// joining late), then stop: every client is sent what is queued for it (for at most
    /// [`DRAIN`]) and its connection closed.
    pub fn finish(self, linger: f64) {
        eprintln!("live: {} episodes streamed", self.streamed);
        std::thread::sleep(Duration::from_secs_f64(linger.max(0.0)));
        self.stop.store(true, Ordering::SeqCst);
        let until = Instant::now() + DRAIN;
        while !lock(&self.hub).clients.is_empty() && Instant::now() < until {
            std::thread::sleep(POLL);
        }
    }
}
