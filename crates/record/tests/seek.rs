//! Recordings under the viewer's seek rule: after a seek, a viewer shows per topic only the
//! last message at or before that time. Every entity topic must then show exactly what
//! playing from the start shows, and the last frame must be the episode's end.

mod common;

use common::{apply, Entities};
use declutter_geom::Scene;
use declutter_plan::{Planner, PlannerKind};
use declutter_record::{RecordOptions, Recorder, FINAL_HOLD};
use declutter_sim::{run_episode, Episode, Motion, SimConfig};
use foxglove::messages::{FrameTransforms, SceneUpdate};
use foxglove::Decode;
use std::collections::BTreeMap;
use std::path::PathBuf;

fn committed(name: &str) -> Scene {
    Scene::from_path(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenes")
            .join(name),
    )
    .unwrap()
}

/// Every message of the recording, by topic, in log-time order.
fn messages(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, Vec<u8>)>> {
    let mut out: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        out.entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, m.data.to_vec()));
    }
    for v in out.values_mut() {
        v.sort_by_key(|(t, _)| *t);
    }
    out
}

/// Times to seek to: every message time, the midpoints between consecutive ones, and past
/// the end.
fn seek_times(all: &BTreeMap<String, Vec<(u64, Vec<u8>)>>) -> Vec<u64> {
    let mut ts: Vec<u64> = all.values().flatten().map(|(t, _)| *t).collect();
    ts.sort_unstable();
    ts.dedup();
    let mids: Vec<u64> = ts.windows(2).map(|w| w[0] + (w[1] - w[0]) / 2).collect();
    let end = ts.last().copied().unwrap_or(0) + 1_000_000_000;
    ts.extend(mids);
    ts.push(end);
    ts.sort_unstable();
    ts
}

/// Check the seek rule on every entity topic of `bytes` at every seek time; returns how many
/// (topic, time) pairs were compared.
fn check_seek_rule(bytes: &[u8], what: &str) -> usize {
    let all = messages(bytes);
    let times = seek_times(&all);
    let mut compared = 0;
    for topic in ["/table", "/scene", "/gripper", "/plan"] {
        let msgs: Vec<(u64, SceneUpdate)> = all[topic]
            .iter()
            .map(|(t, d)| (*t, SceneUpdate::decode(&d[..]).unwrap()))
            .collect();
        // Play from the start, one message at a time, and compare at every seek time with
        // the last message alone.
        let (mut played, mut next) = (Entities::new(), 0);
        for &t in &times {
            while next < msgs.len() && msgs[next].0 <= t {
                apply(&mut played, &msgs[next].1);
                next += 1;
            }
            let mut seeked = Entities::new();
            if next > 0 {
                apply(&mut seeked, &msgs[next - 1].1);
            }
            assert_eq!(
                played.keys().collect::<Vec<_>>(),
                seeked.keys().collect::<Vec<_>>(),
                "{what}: {topic} at {t} ns shows other entities after a seek"
            );
            assert!(
                played == seeked,
                "{what}: {topic} at {t} ns differs after a seek"
            );
            compared += 1;
        }
    }
    // Transforms: the last message at or before any time names every frame an earlier one did.
    let tf: Vec<(u64, Vec<String>)> = all["/tf"]
        .iter()
        .map(|(t, d)| {
            let mut f: Vec<String> = FrameTransforms::decode(&d[..])
                .unwrap()
                .transforms
                .into_iter()
                .map(|x| x.child_frame_id)
                .collect();
            f.sort();
            (*t, f)
        })
        .collect();
    let mut seen: Vec<String> = Vec::new();
    for (_, frames) in &tf {
        seen.extend(frames.iter().cloned());
        seen.sort();
        seen.dedup();
        assert_eq!(&seen, frames, "{what}: /tf");
    }
    compared
}

fn record(scene: &Scene, kind: PlannerKind, cfg: &SimConfig, rings: bool) -> (Episode, Vec<u8>) {
    // A file of its own per call: the tests run in parallel and may record the same
    // scene and planner at once.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("declutter-seek-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!(
        "{}-{}-{rings}-{call}.mcap",
        scene.name(),
        kind.name()
    ));
    let plan = kind.plan(scene).unwrap();
    let opts = RecordOptions {
        cspace_rings: rings,
        ..RecordOptions::default()
    };
    let mut rec = Recorder::create(&path, scene, &plan, cfg, opts).unwrap();
    let ep = run_episode(scene, &plan, cfg, &mut rec);
    rec.finish(&ep).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    (ep, bytes)
}

#[test]
fn every_entity_topic_is_whole_after_any_seek() {
    let paper = SimConfig {
        motion: Motion::Paper,
        replan: true,
        ..SimConfig::default()
    };
    let cases = [
        (
            "paper-fig2.json",
            PlannerKind::MinRearrange,
            SimConfig::default(),
            true,
        ),
        (
            "paper-fig2.json",
            PlannerKind::Baseline,
            SimConfig::default(),
            false,
        ),
        (
            "paper-fig1-shelf.json",
            PlannerKind::MinRearrange,
            SimConfig::default(),
            false,
        ),
        ("paper-fig2.json", PlannerKind::MinRearrange, paper, false),
        (
            "gen-s1-n9.json",
            PlannerKind::Baseline,
            SimConfig::default(),
            false,
        ),
    ];
    let mut compared = 0;
    for (name, kind, cfg, rings) in cases {
        let scene = committed(name);
        let (_, bytes) = record(&scene, kind, &cfg, rings);
        compared += check_seek_rule(&bytes, &format!("{name} {kind}"));
    }
    assert!(compared > 5_000, "only {compared} seeks compared");
}

/// The objects the last `/scene` message shows and the entities the last `/gripper` one
/// does, with the time of the later.
fn last_scene(bytes: &[u8]) -> (u64, Entities, Entities) {
    let all = messages(bytes);
    let last = |topic: &str| {
        let (t, data) = all[topic].last().unwrap();
        let mut state = Entities::new();
        apply(&mut state, &SceneUpdate::decode(&data[..]).unwrap());
        (*t, state)
    };
    let ((ts, lying), (tg, hand)) = (last("/scene"), last("/gripper"));
    assert_eq!(ts, tg, "both parts are sent at the end");
    (ts, lying, hand)
}

/// Simulated seconds as MCAP nanoseconds.
fn ns(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// Every event is at or before `end`; `/scene`, `/gripper`, `/metrics` and `/progress` each
/// have a message at `end` and their last one [`FINAL_HOLD`] later, the same state.
fn held_after_the_last_event(bytes: &[u8], end: u64) {
    let all = messages(bytes);
    assert!(all["/events"].iter().all(|(t, _)| *t <= end));
    let hold = end + ns(FINAL_HOLD);
    for topic in ["/scene", "/gripper", "/metrics", "/progress"] {
        let msgs = &all[topic];
        let (t_last, last) = msgs.last().unwrap();
        assert_eq!(*t_last, hold, "{topic}");
        let at_end = msgs.iter().rev().find(|(t, _)| *t == end);
        let (_, at_end) = at_end.unwrap_or_else(|| panic!("{topic} has no message at the end"));
        if topic.starts_with("/s") || topic.starts_with("/g") {
            let shows = |d: &[u8]| {
                let mut e = Entities::new();
                apply(&mut e, &SceneUpdate::decode(d).unwrap());
                e.into_iter()
                    .map(|(id, e)| (id, e.cylinders.first().and_then(|c| c.pose)))
                    .collect::<Vec<_>>()
            };
            assert_eq!(
                shows(last),
                shows(at_end),
                "{topic}: the held state is the end's"
            );
        } else {
            let strip_t = |d: &[u8]| {
                let mut v: serde_json::Value = serde_json::from_slice(d).unwrap();
                v.as_object_mut().unwrap().remove("t");
                v
            };
            assert_eq!(strip_t(last), strip_t(at_end), "{topic}");
        }
    }
}

#[test]
fn the_last_frame_is_the_end_of_the_episode() {
    // Success: the target has gone into the bin at the last event's time.
    let scene = committed("paper-fig2.json");
    let (ep, bytes) = record(
        &scene,
        PlannerKind::MinRearrange,
        &SimConfig::default(),
        false,
    );
    assert!(ep.metrics.success);
    let (t, lying, hand) = last_scene(&bytes);
    let end = ep.events.last().unwrap().t;
    assert_eq!(t, ns(end + FINAL_HOLD), "the final state is held");
    held_after_the_last_event(&bytes, ns(end));
    assert!(!lying.contains_key("object/target") && !hand.contains_key("object/target"));
    let kept = scene.len() - 1 - ep.metrics.relocated - ep.metrics.pushed_off;
    assert_eq!(lying.len(), kept, "the kept objects");
    assert_eq!(hand.keys().collect::<Vec<_>>(), ["gripper"]);
    // Failure: the state at the failure, with the target still on the table.
    let cfg = SimConfig {
        time_limit: declutter_sim::TimeLimit::Fixed(20.0),
        ..SimConfig::default()
    };
    let (ep, bytes) = record(&scene, PlannerKind::MinRearrange, &cfg, false);
    assert!(!ep.metrics.success);
    let (t, lying, hand) = last_scene(&bytes);
    assert_eq!(t, ns(ep.metrics.task_time + FINAL_HOLD));
    held_after_the_last_event(&bytes, ns(ep.metrics.task_time));
    assert!(lying.contains_key("object/target") || hand.contains_key("object/target"));
    assert!(hand.contains_key("gripper"));
}

#[test]
fn the_table_topic_draws_the_bin_home_walls_and_a_legend_and_the_view_frames_them() {
    for (name, bin_offset) in [("paper-fig2.json", 0.25), ("paper-fig1-shelf.json", 0.4)] {
        let scene = committed(name);
        let cfg = SimConfig {
            bin_offset,
            ..SimConfig::default()
        };
        let (_, bytes) = record(&scene, PlannerKind::Baseline, &cfg, false);
        let all = messages(&bytes);
        let mut table = Entities::new();
        apply(
            &mut table,
            &SceneUpdate::decode(&all["/table"][0].1[..]).unwrap(),
        );
        let ids: Vec<&str> = table.keys().map(String::as_str).collect();
        assert_eq!(ids, ["bin_and_home", "legend", "table"], "{name}");
        // The bin's square is where the simulator drops objects, named; home's ring too.
        let bh = &table["bin_and_home"];
        let bin = cfg.bin_position(&scene);
        let c = bh.cubes[0].pose.unwrap().position.unwrap();
        assert!(
            (c.x - bin.x).abs() < 1e-9 && (c.y - bin.y).abs() < 1e-9,
            "{name}"
        );
        let texts: Vec<&str> = bh.texts.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(texts, ["bin", "home"]);
        // The walls are the simulator's boxes, one cube each beside the table top.
        assert_eq!(
            table["table"].cubes.len(),
            1 + scene.walls().boxes().count()
        );
        // The legend names every colour the view uses.
        let legend: Vec<&str> = table["legend"]
            .texts
            .iter()
            .map(|t| t.text.as_str())
            .collect();
        for want in [
            "target",
            "to relocate",
            "kept",
            "moved by a collision",
            "bin",
            "home",
        ] {
            assert!(
                legend.iter().any(|l| l.starts_with(want)),
                "{name}: no {want}"
            );
        }
        // `/tf` centres the view on the bounds of table, walls, home, bin and legend.
        let view = declutter_record::view::View::new(&scene, &cfg);
        let tf = FrameTransforms::decode(&all["/tf"][0].1[..]).unwrap();
        let t = tf.transforms[0].translation.unwrap();
        let centre = view.bounds.centre();
        assert_eq!(tf.transforms[0].parent_frame_id, "view_centre");
        assert!((t.x + centre.x).abs() < 1e-12 && (t.y + centre.y).abs() < 1e-12);
        assert!(view.bounds.contains(&bin, 0.0) && view.bounds.contains(&scene.home(), 0.0));
    }
}
