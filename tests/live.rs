//! The live view: a WebSocket client (tungstenite) speaks `foxglove.websocket.v1` to
//! `run --live`,
//! gets serverInfo and the advertised channels (the recordings' topics and schemas, plus
//! `/episode`), subscribes, and decodes the messages with the same schemas; a client that
//! joins after the episode still gets `/table`, `/tf`, `/plan` and the final state.
#![cfg(feature = "live")]

use foxglove::Decode;
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use tungstenite::client::IntoClientRequest;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

type Socket = WebSocket<MaybeTlsStream<TcpStream>>;

fn connect(url: &str) -> Socket {
    let mut req = url.into_client_request().unwrap();
    req.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        "foxglove.websocket.v1".parse().unwrap(),
    );
    let (ws, resp) = tungstenite::connect(req).unwrap();
    assert_eq!(
        resp.headers()["Sec-WebSocket-Protocol"],
        "foxglove.websocket.v1"
    );
    ws
}

/// The topics every episode's stream advertises.
const TOPICS: [&str; 11] = [
    "/table",
    "/tf",
    "/scene",
    "/gripper",
    "/plan",
    "/events",
    "/metrics",
    "/progress",
    "/digest",
    "/episode",
    "/episode",
];

/// Read serverInfo, then advertisements until every topic of [`TOPICS`] is advertised:
/// topic → (id, schema name, encoding). (A viewer connecting before the first episode is
/// recorded gets the channels as they are made.)
fn handshake(ws: &mut Socket) -> BTreeMap<String, (u64, String, String)> {
    let mut info = false;
    let mut channels = BTreeMap::new();
    while !TOPICS.iter().all(|t| channels.contains_key(*t)) {
        let Message::Text(t) = ws.read().unwrap() else {
            continue;
        };
        let v: Value = serde_json::from_str(&t).unwrap();
        match v["op"].as_str().unwrap() {
            "serverInfo" => {
                assert_eq!(v["name"], "declutter");
                assert_eq!(v["capabilities"], serde_json::json!(["time"]));
                info = true;
            }
            "advertise" => {
                assert!(info, "serverInfo comes first");
                for c in v["channels"].as_array().unwrap() {
                    channels.insert(
                        c["topic"].as_str().unwrap().to_string(),
                        (
                            c["id"].as_u64().unwrap(),
                            c["schemaName"].as_str().unwrap().to_string(),
                            c["encoding"].as_str().unwrap().to_string(),
                        ),
                    );
                }
            }
            _ => {}
        }
    }
    channels
}

/// Subscribe to every channel; subscription id → topic.
fn subscribe_all(
    ws: &mut Socket,
    channels: &BTreeMap<String, (u64, String, String)>,
) -> BTreeMap<u32, String> {
    let subs: Vec<Value> = channels
        .iter()
        .enumerate()
        .map(|(k, (_, (id, _, _)))| serde_json::json!({"id": k, "channelId": id}))
        .collect();
    let msg = serde_json::json!({"op": "subscribe", "subscriptions": subs}).to_string();
    ws.send(Message::Text(msg.into())).unwrap();
    channels
        .keys()
        .enumerate()
        .map(|(k, t)| (k as u32, t.clone()))
        .collect()
}

/// The next binary message data frame: (topic, log time, payload). Time frames (opcode 2,
/// the server's clock) are checked to go forward and skipped.
fn next_message(ws: &mut Socket, subs: &BTreeMap<u32, String>) -> (String, u64, Vec<u8>) {
    loop {
        if let Message::Binary(b) = ws.read().unwrap() {
            if b[0] == 0x02 {
                assert_eq!(b.len(), 9, "a time frame");
                continue;
            }
            assert_eq!(b[0], 0x01, "a message data frame");
            let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
            let t = u64::from_le_bytes(b[5..13].try_into().unwrap());
            return (subs[&sub].clone(), t, b[13..].to_vec());
        }
    }
}

/// Start `declutter ARGS` (with `--live`) and read the server's URL from its stderr.
fn spawn_live(args: &[&str]) -> (std::process::Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_declutter"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    for _ in 0..50 {
        let mut line = String::new();
        err.read_line(&mut line).unwrap();
        if let Some(w) = line.split_whitespace().find(|w| w.starts_with("ws://")) {
            let url = w.to_string();
            // Keep draining stderr so the server never blocks on a full pipe.
            std::thread::spawn(move || std::io::copy(&mut err, &mut std::io::sink()));
            return (child, url);
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("no live URL on stderr");
}

/// Follow the stream to the episode's end (`/progress` done), decoding what arrives:
/// message counts per topic.
fn follow_episode(ws: &mut Socket, subs: &BTreeMap<u32, String>) -> BTreeMap<String, usize> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut last_t = 0;
    loop {
        let (topic, t, data) = next_message(ws, subs);
        *seen.entry(topic.clone()).or_default() += 1;
        match topic.as_str() {
            "/scene" | "/table" | "/gripper" | "/plan" => {
                foxglove::messages::SceneUpdate::decode(&data[..]).unwrap();
            }
            "/episode" => {
                let v: Value = serde_json::from_slice(&data).unwrap();
                assert_eq!(
                    (v["planner"].as_str(), v["seed"].as_i64()),
                    (Some("min-rearrange"), Some(1))
                );
            }
            "/progress" => {
                let v: Value = serde_json::from_slice(&data).unwrap();
                if v["done"] == true {
                    return seen;
                }
            }
            _ => {}
        }
        if topic != "/episode" {
            assert!(t + 2_000_000_000 >= last_t, "times go forward");
            last_t = last_t.max(t);
        }
    }
}

#[test]
fn a_websocket_client_sees_the_episode_and_a_late_one_catches_up() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/gen-s1-n9.json");
    let (mut child, url) = spawn_live(&[
        "run",
        scene,
        "--planner",
        "min-rearrange",
        "--live",
        "127.0.0.1:0",
        "--rate",
        "max",
        "--linger",
        "3",
    ]);

    let mut ws = connect(&url);
    let channels = handshake(&mut ws);
    for (topic, schema) in [
        ("/table", "foxglove.SceneUpdate"),
        ("/scene", "foxglove.SceneUpdate"),
        ("/metrics", "declutter.Metrics"),
        ("/progress", "declutter.Progress"),
        ("/digest", "declutter.StateDigest"),
        ("/episode", "declutter.Episode"),
    ] {
        assert_eq!(channels[topic].1, schema, "{topic}");
    }
    let subs = subscribe_all(&mut ws, &channels);
    let seen = follow_episode(&mut ws, &subs);
    for topic in [
        "/table", "/tf", "/plan", "/scene", "/gripper", "/metrics", "/events", "/episode",
    ] {
        assert!(
            seen.get(topic).copied().unwrap_or(0) > 0,
            "{topic}: {seen:?}"
        );
    }

    // A viewer joining after the episode gets the one-off topics and the final state.
    let mut late = connect(&url);
    let channels = handshake(&mut late);
    let subs = subscribe_all(&mut late, &channels);
    let mut got = std::collections::BTreeSet::new();
    while !["/table", "/tf", "/plan", "/scene", "/progress"]
        .iter()
        .all(|t| got.contains(*t))
    {
        let (topic, _, _) = next_message(&mut late, &subs);
        got.insert(topic);
    }
    drop((ws, late));
    assert!(child.wait().unwrap().success());
}

#[test]
fn an_experiment_streams_its_episodes_one_after_another() {
    let out = std::env::temp_dir().join(format!("declutter-live-exp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (mut child, url) = spawn_live(&[
        "experiment",
        "--seeds",
        "0..2",
        "--planners",
        "baseline",
        "--out",
        out.to_str().unwrap(),
        "--live",
        "127.0.0.1:0",
        "--rate",
        "max",
        "--linger",
        "0",
    ]);
    let mut ws = connect(&url);
    let channels = handshake(&mut ws);
    let subs = subscribe_all(&mut ws, &channels);
    let mut seeds = Vec::new();
    let mut last = 0;
    while seeds.len() < 2 {
        let (topic, t, data) = next_message(&mut ws, &subs);
        if topic == "/episode" {
            let v: Value = serde_json::from_slice(&data).unwrap();
            assert_eq!(v["total"], 2);
            seeds.push(v["seed"].as_i64().unwrap());
            assert!(t >= last, "the second episode starts after the first");
        }
        last = last.max(t);
    }
    assert_eq!(seeds, [0, 1]);
    drop(ws);
    assert!(child.wait().unwrap().success());
}
