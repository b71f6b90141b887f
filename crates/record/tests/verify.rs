//! Recordings verify themselves: `verify` re-simulates every committed scene's recording
//! with every planner and finds it identical, and catches a recording whose stored config
//! is not the one that ran (another `dt`) and one whose stored digest was altered.

use declutter_geom::Scene;
use declutter_plan::{Plan, Planner, PlannerKind};
use declutter_record::{verify, Error, RecordOptions, Recorder, Verdict};
use declutter_sim::{run_episode, SimConfig};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

fn scenes() -> Vec<(String, Scene)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut out: Vec<(String, Scene)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json") && !p.ends_with("scene.schema.json"))
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, Scene::from_path(&p).unwrap())
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// Record `plan` on `scene` run with `ran`, the recording storing `stored` as its config.
fn record(scene: &Scene, plan: &Plan, ran: &SimConfig, stored: &SimConfig, path: &Path) -> Vec<u8> {
    let opts = RecordOptions {
        writer_thread: false,
        ..RecordOptions::default()
    };
    let mut rec = Recorder::create(path, scene, plan, stored, opts).unwrap();
    let ep = run_episode(scene, plan, ran, &mut rec);
    let done = rec.finish(&ep).unwrap();
    std::fs::read(done).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("declutter-verify-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn fresh_recordings_of_every_committed_scene_and_planner_verify() {
    let cfg = SimConfig::default();
    let mut checked = 0;
    for (name, scene) in scenes() {
        for k in PlannerKind::ALL {
            let Ok(plan) = k.plan(&scene) else { continue };
            let bytes = record(&scene, &plan, &cfg, &cfg, &tmp(&format!("{name}-{k}.mcap")));
            match verify(&bytes).unwrap() {
                Verdict::Identical { steps, digests } => {
                    assert!(digests as u64 == steps / 60 && digests > 0, "{name} {k}");
                }
                Verdict::Differs(d) => panic!("{name} {k}: {d:?}"),
            }
            checked += 1;
        }
    }
    assert!(checked >= 7 * 4 - 2, "only {checked} recordings verified");
}

fn fig2() -> (Scene, Plan) {
    let scene = scenes()
        .into_iter()
        .find(|(n, _)| n == "paper-fig2")
        .unwrap()
        .1;
    let plan = PlannerKind::MinRearrange.plan(&scene).unwrap();
    (scene, plan)
}

#[test]
fn a_recording_whose_stored_config_is_not_the_one_that_ran_differs() {
    let (scene, plan) = fig2();
    let ran = SimConfig::default();
    let stored = SimConfig {
        dt: 1.0 / 120.0,
        ..SimConfig::default()
    };
    let bytes = record(&scene, &plan, &ran, &stored, &tmp("edited-dt.mcap"));
    let Verdict::Differs(d) = verify(&bytes).unwrap() else {
        panic!("an edited dt verified as identical");
    };
    assert_eq!(d.step, 60, "{d:?}");
    assert!(!d.bodies.is_empty() && d.bodies[0].id == "gripper", "{d:?}");
}

/// `bytes` rewritten record by record, each message's payload through `edit(topic, data)`
/// and each metadata record through `meta`.
fn rewrite(
    bytes: &[u8],
    edit: impl Fn(&str, &[u8]) -> Vec<u8>,
    meta: impl Fn(&mut mcap::records::Metadata),
) -> Vec<u8> {
    use mcap::records::Record;
    let mut out = Vec::new();
    {
        let mut w = mcap::Writer::new(std::io::Cursor::new(&mut out)).unwrap();
        let mut schemas = std::collections::BTreeMap::new();
        let mut channels = std::collections::BTreeMap::new();
        let mut topics = std::collections::BTreeMap::new();
        for rec in mcap::read::ChunkFlattener::new(bytes).unwrap() {
            match rec.unwrap() {
                Record::Schema { header, data } => {
                    let id = w.add_schema(&header.name, &header.encoding, &data).unwrap();
                    schemas.insert(header.id, id);
                }
                Record::Channel(c) => {
                    let id = w
                        .add_channel(
                            schemas[&c.schema_id],
                            &c.topic,
                            &c.message_encoding,
                            &c.metadata,
                        )
                        .unwrap();
                    channels.insert(c.id, id);
                    topics.insert(c.id, c.topic.clone());
                }
                Record::Message { header, data } => {
                    let payload = edit(&topics[&header.channel_id], &data);
                    let header = mcap::records::MessageHeader {
                        channel_id: channels[&header.channel_id],
                        ..header
                    };
                    w.write_to_known_channel(&header, &payload).unwrap();
                }
                Record::Metadata(mut m) => {
                    meta(&mut m);
                    w.write_metadata(&m).unwrap();
                }
                Record::Attachment { header, data, .. } => {
                    let a = mcap::Attachment {
                        log_time: header.log_time,
                        create_time: header.create_time,
                        name: header.name.clone(),
                        media_type: header.media_type.clone(),
                        data: Cow::Borrowed(&data),
                    };
                    w.attach(&a).unwrap();
                }
                _ => {}
            }
        }
        w.finish().unwrap();
    }
    out
}

#[test]
fn an_altered_digest_is_caught_and_an_untouched_rewrite_is_not() {
    let (scene, plan) = fig2();
    let cfg = SimConfig::default();
    let bytes = record(&scene, &plan, &cfg, &cfg, &tmp("digest.mcap"));
    let same = rewrite(&bytes, |_, d| d.to_vec(), |_| {});
    assert!(matches!(verify(&same).unwrap(), Verdict::Identical { .. }));
    let altered = rewrite(
        &bytes,
        |topic, d| {
            let mut v: serde_json::Value = match topic {
                "/digest" => serde_json::from_slice(d).unwrap(),
                _ => return d.to_vec(),
            };
            if v["step"] == 600 {
                v["digest"] = "0123456789abcdef".into();
            }
            serde_json::to_vec(&v).unwrap()
        },
        |_| {},
    );
    let Verdict::Differs(d) = verify(&altered).unwrap() else {
        panic!("an altered digest verified as identical");
    };
    assert_eq!(d.step, 600);
    assert!(d.bodies.is_empty(), "the poses agree: {d:?}");
}

#[test]
fn another_version_or_a_recording_without_digests_is_refused() {
    let (scene, plan) = fig2();
    let cfg = SimConfig::default();
    let opts = RecordOptions {
        digest_every: 0,
        writer_thread: false,
        ..RecordOptions::default()
    };
    let path = tmp("no-digests.mcap");
    let mut rec = Recorder::create(&path, &scene, &plan, &cfg, opts).unwrap();
    let ep = run_episode(&scene, &plan, &cfg, &mut rec);
    let bytes = std::fs::read(rec.finish(&ep).unwrap()).unwrap();
    let e = verify(&bytes).unwrap_err();
    assert!(matches!(e, Error::Incompatible(_)), "{e}");
    let with = record(&scene, &plan, &cfg, &cfg, &tmp("version.mcap"));
    // Another version: the metadata record says so.
    let older = rewrite(
        &with,
        |_, d| d.to_vec(),
        |m| {
            m.metadata
                .insert("declutter_version".into(), "0.1.0".into());
        },
    );
    let e = verify(&older).unwrap_err().to_string();
    assert!(e.contains("made by declutter 0.1.0"), "{e}");
}
