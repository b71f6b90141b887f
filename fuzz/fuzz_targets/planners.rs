//! Every planner on arbitrary valid scenes: each returns a plan or an error, never panics;
//! a plan's relocations are distinct obstacles of the scene, its path starts at `home`, its
//! numbers are finite, and replaying it (`Plan::check`) does not panic. On scenes of up to
//! eight objects the exact planner's count equals a brute-force search over subsets, and the
//! crossing graph's lower bound never exceeds it.
#![no_main]

use arbitrary::Arbitrary;
use declutter_geom::{reachability, CSpace, Gripper, ObjIdx, Object, Removed, Scene, SceneDoc, Side, Table};
use declutter_geom::internals::{CrossingGraph};
use declutter_plan::{Planner, PlannerKind};
use libfuzzer_sys::fuzz_target;

/// A scene in a compact form the fuzzer mutates well: sizes on a log scale, positions as
/// fractions of the table, objects that would overlap or overhang dropped.
#[derive(Debug, Arbitrary)]
struct Input {
    width: u16,
    depth: u16,
    open: u8,
    gripper: u16,
    home: (i16, i16),
    objects: Vec<(u16, u16, u16)>,
    target: u8,
}

/// `v` mapped onto `lo..hi` on a log scale.
fn log_scale(v: u16, lo: f64, hi: f64) -> f64 {
    lo * (hi / lo).powf(f64::from(v) / f64::from(u16::MAX))
}

fn scene(inp: &Input) -> Option<Scene> {
    let (w, d) = (log_scale(inp.width, 0.01, 20.0), log_scale(inp.depth, 0.01, 20.0));
    let open: Vec<Side> = Side::ALL
        .into_iter()
        .filter(|s| inp.open & (1 << s.index()) != 0)
        .collect();
    let scale = w.max(d);
    let mut objects: Vec<Object> = Vec::new();
    for &(x, y, r) in inp.objects.iter().take(24) {
        let r = log_scale(r, 1e-4, 0.3) * scale;
        let pos = [
            f64::from(x) / f64::from(u16::MAX) * w,
            f64::from(y) / f64::from(u16::MAX) * d,
        ];
        let fits = pos[0] >= r && pos[0] <= w - r && pos[1] >= r && pos[1] <= d - r;
        let apart = objects.iter().all(|o| {
            let (dx, dy) = (o.pos[0] - pos[0], o.pos[1] - pos[1]);
            (dx * dx + dy * dy).sqrt() >= o.radius.unwrap_or(0.0) + r
        });
        if fits && apart {
            objects.push(Object {
                id: format!("o{}", objects.len()),
                pos,
                radius: Some(r),
                shape: None,
                target: false,
            });
        }
    }
    if objects.is_empty() {
        return None;
    }
    let t = usize::from(inp.target) % objects.len();
    objects[t].target = true;
    let home = [
        f64::from(inp.home.0) / f64::from(i16::MAX) * 2.0 * scale,
        f64::from(inp.home.1) / f64::from(i16::MAX) * 2.0 * scale,
    ];
    let doc = SceneDoc {
        name: "fuzz".into(),
        table: Table {
            width: w,
            depth: d,
            open,
        },
        gripper: Gripper {
            radius: log_scale(inp.gripper, 1e-4, 0.3) * scale,
            home,
        },
        objects,
        generated: None,
    };
    Scene::new(doc).ok()
}

/// The fewest obstacles whose removal makes the target reachable, over every subset.
fn brute_minimum(scene: &Scene) -> usize {
    let cs = CSpace::new(scene);
    let t = scene.target().index();
    let n = scene.len();
    (0u32..1 << n)
        .filter(|m| m & (1 << t) == 0)
        .filter(|&m| {
            let removed: Removed = (0..n as u32).filter(|i| m & (1 << i) != 0).map(ObjIdx).collect();
            reachability(&cs, &removed).is_reachable(scene.target())
        })
        .map(|m| m.count_ones() as usize)
        .min()
        .expect("with every obstacle removed the target is reachable")
}

fuzz_target!(|inp: Input| {
    let Some(scene) = scene(&inp) else {
        return;
    };
    // The scene, printed with any failure so that it can be pinned as a test.
    let json = scene.doc().to_json_pretty();
    for k in PlannerKind::ALL {
        let Ok(plan) = k.plan(&scene) else {
            continue;
        };
        let mut seen = vec![false; scene.len()];
        for &o in &plan.relocations {
            assert!(o.index() < scene.len(), "{k}: relocation {o:?} out of range\n{json}");
            assert!(o != scene.target(), "{k}: relocates the target\n{json}");
            assert!(!std::mem::replace(&mut seen[o.index()], true), "{k}: {o:?} twice\n{json}");
        }
        assert_eq!(plan.path.first().copied(), Some(scene.home()), "{k}: path start\n{json}");
        assert!(
            plan.path.iter().all(|p| p.x.is_finite() && p.y.is_finite())
                && plan.path_length.is_finite()
                && plan.clearance.is_finite(),
            "{k}: non-finite plan\n{json}"
        );
        let check = plan.check(&scene);
        if k == PlannerKind::Exact {
            // Exact plans are feasible by construction (the exact module's argument).
            assert!(check.feasible(), "{k}: {check:?}\n{json}");
            if scene.len() <= 8 {
                let want = brute_minimum(&scene);
                let got = plan.relocations.len();
                assert_eq!(got, want, "exact {got} relocations, brute force {want}\n{json}");
                let cs = CSpace::new(&scene);
                if let Some(g) = CrossingGraph::new(&cs, &Removed::NONE) {
                    let bound = g.lower_bound(&Removed::NONE, scene.target());
                    assert!(
                        bound.is_some_and(|b| b as usize <= want),
                        "bound {bound:?} > minimum {want}\n{json}"
                    );
                }
            }
        }
        let _ = serde_json::to_string(&plan.named(&scene)).expect("plan JSON");
    }
});
