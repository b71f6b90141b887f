//! Write → read back with the `mcap` crate → compare with the simulation.

mod common;

use declutter_geom::{generate, GenParams, ObjIdx, Scene};
use declutter_plan::{Planner, PlannerKind};
use declutter_record::{summarize, RecordOptions, Recorder};
use declutter_sim::{run_episode, Event, Observer, Progress, SimConfig, TableWorld};
use foxglove::messages::SceneUpdate;
use foxglove::Decode;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("declutter-rec-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn paper_scene() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/gen-s1-n9.json");
    Scene::from_path(p).unwrap()
}

/// Object positions per step, keyed by simulated nanoseconds.
type Poses = BTreeMap<u64, (Vec<Option<(f64, f64)>>, (f64, f64))>;

/// Forwards to the recorder and keeps every step's object positions.
struct Tee<'a, 'b> {
    rec: &'b mut Recorder<'a>,
    poses: Poses,
}

impl Observer for Tee<'_, '_> {
    fn on_step(&mut self, t: f64, w: &TableWorld) {
        self.on_step_poses(t, w);
        self.rec.on_step(t, w);
    }
    fn on_event(&mut self, e: &Event, progress: &Progress) {
        self.rec.on_event(e, progress);
    }
    fn on_finish(&mut self, t: f64, w: &TableWorld) {
        // The final state replaces the last step's (a release takes the object out).
        self.on_step_poses(t, w);
        self.rec.on_finish(t, w);
    }
}

impl Tee<'_, '_> {
    fn on_step_poses(&mut self, t: f64, w: &TableWorld) {
        let ps = (0..w.len())
            .map(|k| w.position(ObjIdx(k as u32)).map(|p| (p.x, p.y)))
            .collect();
        let g = w.gripper();
        self.poses
            .insert((t * 1e9).round() as u64, (ps, (g.x, g.y)));
    }
}

fn record(
    scene: &Scene,
    kind: PlannerKind,
    path: &std::path::Path,
) -> (declutter_sim::Episode, Poses) {
    record_with(scene, kind, path, RecordOptions::default())
}

fn record_with(
    scene: &Scene,
    kind: PlannerKind,
    path: &std::path::Path,
    opts: RecordOptions,
) -> (declutter_sim::Episode, Poses) {
    let plan = kind.plan(scene).unwrap();
    let cfg = SimConfig::default();
    let mut rec = Recorder::create(path, scene, &plan, &cfg, opts).unwrap();
    let mut tee = Tee {
        rec: &mut rec,
        poses: BTreeMap::new(),
    };
    let ep = run_episode(scene, &plan, &cfg, &mut tee);
    let poses = std::mem::take(&mut tee.poses);
    rec.finish(&ep).unwrap();
    (ep, poses)
}

#[test]
fn round_trip_schemas_counts_and_poses() {
    let d = tmpdir("rt");
    let scene = paper_scene();
    let path = d.join("ep.mcap");
    let (ep, all) = record(&scene, PlannerKind::MinRearrange, &path);
    let poses: BTreeMap<u64, Vec<Option<(f64, f64)>>> =
        all.iter().map(|(k, v)| (*k, v.0.clone())).collect();
    let grip: BTreeMap<u64, (f64, f64)> = all.iter().map(|(k, v)| (*k, v.1)).collect();
    let bytes = std::fs::read(&path).unwrap();
    assert!(
        bytes.len() < 1_000_000,
        "paper-sized recording is {} bytes",
        bytes.len()
    );
    let mut counts: BTreeMap<String, (String, String, usize)> = BTreeMap::new();
    let mut compared = 0;
    let mut scene_frames = 0usize;
    let mut last_scene_time = 0u64;
    let mut held_frames = 0;
    // What a viewer playing from the start shows on each entity topic, and the world state
    // at the time of each batch of `/scene`/`/gripper` messages.
    let mut state: BTreeMap<&str, common::Entities> = BTreeMap::new();
    let mut by_time: BTreeMap<u64, Vec<(String, Vec<u8>)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        let e = counts.entry(m.channel.topic.clone()).or_insert((
            schema,
            m.channel.message_encoding.clone(),
            0,
        ));
        e.2 += 1;
        if m.channel.topic == "/scene" {
            scene_frames += 1;
            last_scene_time = m.log_time;
        }
        if ["/scene", "/gripper"].contains(&m.channel.topic.as_str()) {
            by_time
                .entry(m.log_time)
                .or_default()
                .push((m.channel.topic.clone(), m.data.to_vec()));
        }
    }
    for (t, msgs) in &by_time {
        for (topic, data) in msgs {
            // Replay the updates the way a viewer does: deletions, then entities by id.
            let up = SceneUpdate::decode(&data[..]).unwrap();
            let st = state
                .entry(if topic == "/scene" {
                    "/scene"
                } else {
                    "/gripper"
                })
                .or_default();
            common::apply(st, &up);
        }
        // The final state is held FINAL_HOLD after the end: those messages show the end.
        let end = *poses.last_key_value().expect("steps were observed").0;
        let t_sim = if *t > end {
            let hold = ((ep.metrics.task_time + declutter_record::FINAL_HOLD) * 1e9).round();
            assert_eq!(*t, hold as u64, "only the held final state follows the end");
            held_frames += 1;
            &end
        } else {
            t
        };
        let sim = poses
            .get(t_sim)
            .expect("a scene update at a simulated step time");

        let hand = &state["/gripper"];
        let lying = state.get("/scene").cloned().unwrap_or_default();
        let gp = hand["gripper"].cylinders[0].pose.unwrap().position.unwrap();
        let (gx, gy) = grip[t_sim];
        assert!(
            (gp.x - gx).abs() <= 1e-6 && (gp.y - gy).abs() <= 1e-6,
            "gripper pose differs"
        );
        for i in scene.indices() {
            let id = format!("object/{}", scene.id(i));
            let (a, b) = (lying.get(&id), hand.get(&id));
            assert!(a.is_none() || b.is_none(), "{id} both lying and held");
            match (sim[i.index()], a.or(b)) {
                (Some((x, y)), Some(ent)) => {
                    let p = ent.cylinders[0].pose.unwrap().position.unwrap();
                    assert!(
                        (p.x - x).abs() <= 1e-6 && (p.y - y).abs() <= 1e-6,
                        "pose of {} differs",
                        scene.id(i)
                    );
                    compared += 1;
                }
                (None, None) => {}
                (a, b) => panic!(
                    "object {} present in sim {:?} vs recording {:?}",
                    scene.id(i),
                    a.is_some(),
                    b.is_some()
                ),
            }
        }
        assert!(!lying.contains_key("table") && !lying.contains_key("gripper"));
    }
    assert!(compared > 1000, "compared only {compared} poses");
    assert_eq!(
        held_frames, 1,
        "the final state is held once, FINAL_HOLD after the end"
    );
    assert_eq!(counts["/scene"].0, "foxglove.SceneUpdate");
    assert_eq!(counts["/scene"].1, "protobuf");
    assert_eq!(counts["/gripper"].0, "foxglove.SceneUpdate");
    assert!(counts["/gripper"].2 > 4 * counts["/scene"].2);
    assert_eq!(
        counts["/table"],
        ("foxglove.SceneUpdate".into(), "protobuf".into(), 1)
    );
    // The plan at t = 0 and again at each release, what is done faded.
    let releases = ep
        .events
        .iter()
        .filter(|e| matches!(e.kind, declutter_sim::EventKind::Release { .. }))
        .count();
    assert_eq!(
        counts["/plan"],
        (
            "foxglove.SceneUpdate".into(),
            "protobuf".into(),
            1 + releases
        )
    );
    assert_eq!(
        counts["/tf"],
        ("foxglove.FrameTransforms".into(), "protobuf".into(), 1)
    );
    assert_eq!(counts["/events"].0, "foxglove.Log");
    assert_eq!(counts["/events"].2, ep.events.len());
    assert_eq!(counts["/metrics"].0, "declutter.Metrics");
    assert_eq!(counts["/metrics"].1, "json");
    // At most 30 Hz of simulated time plus the final state; dwells publish nothing new.
    assert_eq!(scene_frames, counts["/scene"].2);
    let frames = counts["/scene"].2 as f64;
    let t = ep.metrics.task_time;
    assert!(
        frames <= t * 30.0 + 3.0 && frames >= t / 2.0,
        "{frames} scene updates for {t} s"
    );
    // The last frame is the end of the episode, held: the target is in the bin.
    let hold = t + declutter_record::FINAL_HOLD;
    assert_eq!(last_scene_time, (hold * 1e9).round() as u64);
    assert_eq!(counts["/progress"].0, "declutter.Progress");
    assert_eq!(counts["/progress"].1, "json");
    let target = format!("object/{}", scene.id(scene.target()));
    assert!(!state["/scene"].contains_key(&target) && !state["/gripper"].contains_key(&target));
    let s = summarize(&path).unwrap();
    assert_eq!(s.metadata["planner"], "min-rearrange");
    assert_eq!(s.metadata["scene"], scene.name());
    assert!(s.metadata.contains_key("config"));
    assert_eq!(s.attachments, ["scene.json", "plan.json"]);
    let fm = s.final_metrics.unwrap();
    assert_eq!(fm.a, ep.metrics.relocated);
    assert_eq!(fm.b, ep.metrics.collisions);
    assert_eq!(fm.a_plus_b, fm.a + fm.b);
    assert!(
        fm.wall_mm.is_some() && fm.overlap_mm.is_some(),
        "the final message has the maxima"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn recordings_are_byte_identical_and_match_the_golden_hash() {
    let d = tmpdir("det");
    let scene = paper_scene();
    record(&scene, PlannerKind::Baseline, &d.join("a.mcap"));
    record(&scene, PlannerKind::Baseline, &d.join("b.mcap"));
    let inline = RecordOptions {
        writer_thread: false,
        ..RecordOptions::default()
    };
    record_with(&scene, PlannerKind::Baseline, &d.join("c.mcap"), inline);
    let (a, b, c) = (
        std::fs::read(d.join("a.mcap")).unwrap(),
        std::fs::read(d.join("b.mcap")).unwrap(),
        std::fs::read(d.join("c.mcap")).unwrap(),
    );
    assert_eq!(a, b, "two runs gave different bytes");
    assert_eq!(a, c, "writing on the calling thread gave different bytes");
    let hash: String = Sha256::digest(&a)
        .iter()
        .map(|x| format!("{x:02x}"))
        .collect();
    let golden = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden-recording.sha256");
    if std::env::var_os("DECLUTTER_BLESS").is_some() {
        std::fs::write(&golden, format!("{hash}\n")).unwrap();
    } else {
        let want =
            std::fs::read_to_string(&golden).expect("golden hash (bless with DECLUTTER_BLESS=1)");
        assert_eq!(
            hash,
            want.trim(),
            "recording of gen-s1-n9 / baseline changed; regenerate with DECLUTTER_BLESS=1 cargo test -p declutter-record --test roundtrip"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_dropped_recorder_leaves_no_file_and_bad_paths_are_errors() {
    let d = tmpdir("drop");
    let scene = Scene::new(generate(&GenParams::ring(3, 9)).unwrap()).unwrap();
    let plan = PlannerKind::Baseline.plan(&scene).unwrap();
    let cfg = SimConfig::default();
    {
        let _rec = Recorder::create(
            &d.join("x.mcap"),
            &scene,
            &plan,
            &cfg,
            RecordOptions::default(),
        )
        .unwrap();
    }
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        0,
        "partial file left behind"
    );
    let err = Recorder::create(
        &d.join("missing/x.mcap"),
        &scene,
        &plan,
        &cfg,
        RecordOptions::default(),
    )
    .err()
    .unwrap();
    assert!(err.to_string().starts_with("cannot create"), "{err}");

    // Dropped after a whole episode (the writer thread has written chunks): still nothing.
    {
        let mut rec = Recorder::create(
            &d.join("y.mcap"),
            &scene,
            &plan,
            &cfg,
            RecordOptions::default(),
        )
        .unwrap();
        let ep = run_episode(&scene, &plan, &cfg, &mut rec);
        assert!(ep.metrics.steps > 1000);
    }
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        0,
        "partial file left"
    );

    // The directory vanishes before `finish`: a clear error naming the path, no file.
    let gone = d.join("gone");
    std::fs::create_dir_all(&gone).unwrap();
    let target = gone.join("z.mcap");
    let mut rec = Recorder::create(&target, &scene, &plan, &cfg, RecordOptions::default()).unwrap();
    let ep = run_episode(&scene, &plan, &cfg, &mut rec);
    std::fs::remove_dir_all(&gone).unwrap();
    let err = rec
        .finish(&ep)
        .expect_err("finish into a removed directory fails");
    assert!(
        err.to_string().contains("z.mcap") && !err.to_string().contains('\n'),
        "{err}"
    );
    assert!(!target.exists());
    let _ = std::fs::remove_dir_all(&d);
}
