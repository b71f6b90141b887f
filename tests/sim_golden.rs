//! Golden regression table of simulated episodes: (scene, planner) → (A, B, task time,
//! success, digest) for every scene in `scenes/` and 20 generated paper-sized seeds.
//!
//! A change fails with a diff naming the rows that moved. After a deliberate change,
//! regenerate the table with:
//!
//! ```sh
//! DECLUTTER_BLESS=1 cargo test --test sim_golden
//! ```

mod common;

use common::{committed_scene_files, load_scene};
use declutter::geom::{generate, GenParams, Scene};
use declutter::plan::{Planner, PlannerKind};
use declutter::sim::{run_episode, NoObserver, SimConfig};

const HEADER: &str = "scene\tplanner\tA\tB\ttask_time\tsuccess\tdigest";

fn rows() -> Vec<String> {
    let mut scenes: Vec<(String, Scene)> = committed_scene_files()
        .into_iter()
        .map(|name| {
            let s = load_scene(&name);
            (name, s)
        })
        .collect();
    for seed in 1..=20u64 {
        let doc = generate(&GenParams::paper(seed + 1000, 9)).unwrap();
        scenes.push((format!("gen:{}:9", seed + 1000), Scene::new(doc).unwrap()));
    }
    let cfg = SimConfig::default();
    let mut out = Vec::new();
    for (name, s) in &scenes {
        for k in PlannerKind::ALL {
            let plan = k.plan(s).unwrap();
            let m = run_episode(s, &plan, &cfg, &mut NoObserver).metrics;
            out.push(format!(
                "{name}\t{}\t{}\t{}\t{:.4}\t{}\t{}",
                k.name(),
                m.relocated,
                m.collisions,
                m.task_time,
                m.success,
                m.digest
            ));
        }
    }
    out
}

#[test]
fn simulated_episodes_match_the_golden_table() {
    let path = common::root().join("tests/golden/sim.tsv");
    let got = rows();
    if std::env::var_os("DECLUTTER_BLESS").is_some() {
        let mut text = format!("{HEADER}\n");
        for r in &got {
            text.push_str(r);
            text.push('\n');
        }
        std::fs::write(&path, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path)
        .expect("tests/golden/sim.tsv (bless with DECLUTTER_BLESS=1)");
    let want: Vec<&str> = text.lines().skip(1).collect();
    let mut diff = Vec::new();
    for (i, g) in got.iter().enumerate() {
        match want.get(i) {
            Some(w) if w == g => {}
            Some(w) => diff.push(format!("- {w}\n+ {g}")),
            None => diff.push(format!("+ {g}")),
        }
    }
    for w in want.iter().skip(got.len()) {
        diff.push(format!("- {w}"));
    }
    assert!(
        diff.is_empty(),
        "{} golden rows moved ({HEADER}); regenerate with DECLUTTER_BLESS=1 cargo test --test sim_golden if intended:\n{}",
        diff.len(),
        diff.join("\n")
    );
    assert!(got.len() >= 2 * (20 + 7));
}
