//! The exact planner against a brute-force search over subsets (with the exact
//! reachability routine), and against MINREARRANGE (never more relocations); every
//! planner's relocations are distinct objects that exist, and every plan replays as
//! feasible (MINREARRANGE's where the paper's Voronoi chain does not free the target
//! repaired: see `min_rearrange::repaired`).

use declutter_geom::{generate, reachability, CSpace, GenParams, ObjIdx, Preset, Removed, Scene};
use declutter_plan::{minimum_sets, Exact, Planner, PlannerKind};

fn scene(preset: Preset, seed: u64, n: usize) -> Scene {
    Scene::new(generate(&GenParams::new(preset, seed, n)).expect("generator")).expect("valid")
}

/// The smallest number of obstacles whose removal lets the target be reached, by trying
/// every subset in order of size.
fn brute_force_minimum(scene: &Scene) -> usize {
    let cs = CSpace::new(scene);
    let target = scene.target().index();
    let others: Vec<usize> = (0..scene.len()).filter(|&i| i != target).collect();
    for k in 0..=others.len() {
        let mut pick: Vec<usize> = (0..k).collect();
        loop {
            let removed: Removed = pick.iter().map(|&p| ObjIdx(others[p] as u32)).collect();
            if reachability(&cs, &removed).is_reachable(scene.target()) {
                return k;
            }
            // Next k-combination of 0..others.len().
            let m = others.len();
            let Some(i) = (0..k).rev().find(|&i| pick[i] < m - k + i) else {
                break;
            };
            pick[i] += 1;
            for j in i + 1..k {
                pick[j] = pick[j - 1] + 1;
            }
            if k == 0 {
                break;
            }
        }
    }
    unreachable!("removing every obstacle frees the target")
}

fn scenes_up_to_12() -> Vec<(String, Scene)> {
    let mut out = Vec::new();
    for seed in 0..300u64 {
        for preset in Preset::ALL {
            let n = 3 + (seed % 10) as usize; // 3..=12 obstacles
            if let Ok(doc) = generate(&GenParams::new(preset, seed, n)) {
                out.push((
                    format!("{preset} seed {seed} N {n}"),
                    Scene::new(doc).unwrap(),
                ));
            }
        }
    }
    out
}

#[test]
fn exact_equals_brute_force_on_500_small_scenes() {
    let scenes = scenes_up_to_12();
    assert!(scenes.len() >= 500, "{} scenes", scenes.len());
    for (name, s) in &scenes {
        let want = brute_force_minimum(s);
        let plan = Exact.plan(s).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(plan.relocations.len(), want, "{name}");
        assert!(plan.check(s).feasible(), "{name}: infeasible order");
        // Every minimum set the search reports has the minimum size and frees the target.
        let cs = CSpace::new(s);
        for set in minimum_sets(&cs, s.target(), 8).unwrap() {
            assert_eq!(set.len(), want, "{name}");
            let removed: Removed = set.iter().copied().collect();
            assert!(
                reachability(&cs, &removed).is_reachable(s.target()),
                "{name}"
            );
        }
    }
}

#[test]
fn exact_never_relocates_more_than_min_rearrange() {
    for seed in 0..60u64 {
        for (preset, n) in [
            (Preset::Paper, 9),
            (Preset::Ring, 9),
            (Preset::Paper, 30),
            (Preset::Ring, 20),
        ] {
            let s = scene(preset, seed, n);
            let exact = Exact.plan(&s).unwrap();
            let mr = PlannerKind::MinRearrange.plan(&s).unwrap();
            if mr.check(&s).feasible() {
                let (e, m) = (exact.relocations.len(), mr.relocations.len());
                assert!(
                    e <= m,
                    "{preset} seed {seed} N {n}: exact {e} > min-rearrange {m}"
                );
            } else {
                // The chain does not free the target, so the exact set is another one.
                let sorted = |p: &declutter_plan::Plan| {
                    let mut v = p.relocations.clone();
                    v.sort();
                    v
                };
                assert_ne!(sorted(&exact), sorted(&mr), "{preset} seed {seed} N {n}");
            }
        }
    }
}

#[test]
fn min_rearrange_is_feasible_on_every_paper_seed_repaired_where_its_chain_is_not() {
    let mut checked = 0;
    for seed in 0..400u64 {
        let s = scene(Preset::Paper, seed, 9);
        let plan = PlannerKind::MinRearrange.plan(&s).unwrap();
        assert!(
            plan.check(&s).feasible(),
            "seed {seed}: {:?}",
            plan.check(&s)
        );
        checked += 1;
    }
    assert_eq!(checked, 400);
}

#[test]
fn every_planner_gives_feasible_plans_of_distinct_existing_objects() {
    for seed in 0..40u64 {
        for (preset, n) in [(Preset::Paper, 9), (Preset::Ring, 9), (Preset::Ring, 30)] {
            let s = scene(preset, seed, n);
            for k in PlannerKind::ALL {
                let name = format!("{} on {preset} seed {seed} N {n}", k.name());
                let plan = k.plan(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
                let mut ids: Vec<ObjIdx> = plan.relocations.clone();
                assert!(
                    ids.iter().all(|i| i.index() < s.len() && *i != s.target()),
                    "{name}"
                );
                ids.sort();
                ids.dedup();
                assert_eq!(
                    ids.len(),
                    plan.relocations.len(),
                    "{name}: repeated relocation"
                );
                assert!(plan.check(&s).feasible(), "{name}: {:?}", plan.check(&s));
                assert!(
                    plan.path.iter().all(|p| p.x.is_finite() && p.y.is_finite()),
                    "{name}"
                );
            }
        }
    }
}
