//! Damaged recordings (found by the `recording` fuzz target): reading one back returns an
//! error, never panics or allocates what a corrupt header declares.

use declutter_geom::Scene;
use declutter_plan::{Planner, PlannerKind};
use declutter_record::{summarize_bytes, RecordOptions, Recorder, MAX_CHUNK_BYTES};
use declutter_sim::{run_episode, SimConfig};

/// A real recording of the small committed scene (`tag` names its temporary file).
fn recording(tag: &str) -> Vec<u8> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/gen-s2-n9.json"
    ))
    .unwrap();
    let scene = Scene::from_json(&text).unwrap();
    let plan = PlannerKind::MinRearrange.plan(&scene).unwrap();
    let cfg = SimConfig::default();
    let path = std::env::temp_dir().join(format!(
        "declutter-corrupt-{}-{tag}.mcap",
        std::process::id()
    ));
    let mut rec = Recorder::create(&path, &scene, &plan, &cfg, RecordOptions::default()).unwrap();
    let ep = run_episode(&scene, &plan, &cfg, &mut rec);
    rec.finish(&ep).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    bytes
}

/// Offsets of the top-level chunk records.
fn chunks(buf: &[u8]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= buf.len() {
        let len = u64::from_le_bytes(buf[at + 1..at + 9].try_into().unwrap()) as usize;
        if buf[at] == 0x06 {
            out.push(at);
        }
        at += 9 + len;
    }
    out
}

#[test]
fn a_chunk_declaring_exabytes_is_an_error_not_an_allocation() {
    let mut buf = recording("exabytes");
    assert!(summarize_bytes(&buf).is_ok());
    let at = *chunks(&buf).first().expect("the recording has chunks");
    // The crash the fuzzer found: uncompressed size 0x113fd0404f4c0009.
    buf[at + 9 + 16..at + 9 + 24].copy_from_slice(&0x113f_d040_4f4c_0009u64.to_le_bytes());
    let e = summarize_bytes(&buf).unwrap_err().to_string();
    assert!(
        e.contains("uncompressed bytes") && e.contains(&MAX_CHUNK_BYTES.to_string()),
        "{e}"
    );
}

#[test]
fn every_truncation_and_flipped_byte_is_read_or_refused_without_panic() {
    let buf = recording("damage");
    let mut refused = 0;
    for cut in (0..buf.len()).step_by(97) {
        refused += usize::from(summarize_bytes(&buf[..cut]).is_err());
    }
    for at in (0..buf.len()).step_by(61) {
        let mut b = buf.clone();
        b[at] ^= 0xff;
        refused += usize::from(summarize_bytes(&b).is_err());
    }
    assert!(refused > 100, "{refused} damaged copies refused");
}
