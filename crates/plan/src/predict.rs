//! What a plan predicts its execution will disturb: the kept objects its path cuts on the
//! way in, and the kept objects a carry-out will sweep where the carried object has no way
//! out. Shared by every planner, so each plan's `predicted_collisions` means the same.
//!
//! The carry-out check is the planner's model, coarser than the simulator's: the carried
//! object of radius `r` is a disc of radius `r + clearance` centred on the object (the
//! gripper assumed inside it), routed among the kept objects from where the object lies to
//! `home` (beyond an open side). Where no such route exists even without clearance, the
//! object's disc is shrunk step by step towards its centre until one does, and the kept
//! objects that route brings the full-size object into are the ones it will sweep.

use crate::plan::path_hits_at;
use declutter_geom::{clearance_ladder, route_from, CSpace, Disc, ObjIdx, Scene};
use nalgebra::Point2;
use serde::Serialize;

/// Where a move happens, for predictions and for the breakdown of collisions: on the way in
/// to an obstacle (and while grasping it), while carrying an obstacle out (and releasing
/// it, and returning home), or while fetching the target (its approach, grasp and
/// carry-out).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Approaching or grasping an obstacle to relocate.
    Approach,
    /// Carrying an obstacle out, releasing it, going home.
    CarryOut,
    /// Fetching the target.
    FinalFetch,
}

impl Stage {
    /// The name used in JSON and logs.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Approach => "approach",
            Stage::CarryOut => "carry_out",
            Stage::FinalFetch => "final_fetch",
        }
    }
}

/// A kept object a plan's execution is expected to touch, and in which stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PredictedCollision {
    /// The object.
    pub object: ObjIdx,
    /// The stage of the move that touches it first.
    pub stage: Stage,
}

/// A [`PredictedCollision`] with the object's id, for JSON.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct NamedPrediction<'s> {
    /// The object's id.
    pub id: &'s str,
    /// The stage.
    pub stage: Stage,
}

/// Shrinking steps of the carried disc (from its radius to its centre) where no route
/// keeps it clear.
const SQUEEZE_STEPS: usize = 4;

/// Radius (m) of the goal disc at `home` that a carry-out route ends in contact with.
const HOME_GOAL_RADIUS: f64 = 0.001;

/// The predictions for a plan that relocates `relocations` in order along `path` and then
/// fetches the target: first the kept objects the path enters (in order of entry; stage
/// [`Stage::FinalFetch`] beyond the point where it reaches the last relocated object,
/// [`Stage::Approach`] before), then, for each carried object in turn (the earlier ones
/// gone), the kept objects its carry-out will sweep ([`Stage::CarryOut`], or
/// [`Stage::FinalFetch`] for the target).
pub(crate) fn predict(
    scene: &Scene,
    relocations: &[ObjIdx],
    path: &[Point2<f64>],
    clearance: f64,
) -> Vec<PredictedCollision> {
    let cs = CSpace::new(scene);
    let target = scene.target();
    let mut gone = vec![false; cs.len()];
    gone[target.index()] = true;
    for &o in relocations {
        gone[o.index()] = true;
    }
    let last_contact = relocations
        .last()
        .and_then(|&o| first_entry(&cs.disc(o), path));
    let mut out: Vec<PredictedCollision> = path_hits_at(&cs, path, &gone)
        .into_iter()
        .map(|(at, object)| PredictedCollision {
            object,
            stage: match last_contact {
                Some(contact) if at <= contact => Stage::Approach,
                None if !relocations.is_empty() => Stage::Approach,
                _ => Stage::FinalFetch,
            },
        })
        .collect();
    let mut removed = vec![false; cs.len()];
    for &o in relocations.iter().chain([&target]) {
        let stage = if o == target {
            Stage::FinalFetch
        } else {
            Stage::CarryOut
        };
        for object in carry_sweeps(scene, &removed, o, clearance) {
            let p = PredictedCollision { object, stage };
            if !out.contains(&p) {
                out.push(p);
            }
        }
        removed[o.index()] = true;
    }
    out
}

/// Where along `path` (segment index plus parameter) it first enters `disc`'s interior.
fn first_entry(disc: &Disc, path: &[Point2<f64>]) -> Option<(usize, f64)> {
    path.windows(2)
        .enumerate()
        .find_map(|(k, w)| disc.segment_entry(&w[0], &w[1]).map(|t| (k, t)))
}

/// The kept objects (not `removed`, not `o`) that carrying `o` from where it lies to `home`
/// will sweep: none when a route keeps `o`'s disc (plus a clearance of the ladder) clear.
fn carry_sweeps(scene: &Scene, removed: &[bool], o: ObjIdx, clearance: f64) -> Vec<ObjIdx> {
    let r = scene.object(o).radius;
    let from = scene.centre(o);
    let route = |dilation: f64| {
        let (cs, goal) = CSpace::with_dilation(scene, dilation).with_goal(Disc {
            c: scene.home(),
            r: HOME_GOAL_RADIUS,
        });
        let mut gone = removed.to_vec();
        gone[o.index()] = true;
        gone.push(false);
        route_from(&cs, &gone, from, goal)
    };
    if clearance_ladder(clearance)
        .into_iter()
        .any(|c| route(r + c).is_some())
    {
        return Vec::new();
    }
    let squeezed = (0..SQUEEZE_STEPS)
        .rev()
        .find_map(|k| route(r * k as f64 / SQUEEZE_STEPS as f64));
    let sweep = match squeezed {
        Some(route) => route.points,
        None => vec![from, scene.home()],
    };
    let mut skip = removed.to_vec();
    skip[o.index()] = true;
    let full = CSpace::with_dilation(scene, r);
    path_hits_at(&full, &sweep, &skip)
        .into_iter()
        .map(|(_, i)| i)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Planner, PlannerKind};
    use declutter_geom::{generate, reachability, GenParams};

    /// The oracle: exact reachability (the boundary-loop algorithm, not the router) of a
    /// pin-point disc at `o`'s centre in the C-space of a disc of `o`'s radius, with `o` and
    /// the `removed` objects gone — whether `o` could slide out through an open side.
    fn escapes(scene: &Scene, removed: &[bool], o: ObjIdx) -> bool {
        let r = scene.object(o).radius;
        let (cs, pin) = CSpace::with_dilation(scene, r).with_goal(Disc {
            c: scene.centre(o),
            r: 1e-7,
        });
        let mut gone = removed.to_vec();
        gone[o.index()] = true;
        gone.push(false);
        reachability(&cs, &gone).is_reachable(pin)
    }

    #[test]
    fn a_carry_out_is_predicted_clean_exactly_when_the_object_can_get_out() {
        let (mut clean, mut swept) = (0, 0);
        for (n, seeds) in [(9, 0..40u64), (30, 0..20u64), (60, 0..6u64)] {
            for seed in seeds {
                let scene = Scene::new(generate(&GenParams::paper(seed, n)).unwrap()).unwrap();
                for k in PlannerKind::ALL {
                    let plan = k.plan(&scene).unwrap();
                    let mut removed = vec![false; scene.len()];
                    for &o in plan.relocations.iter().chain([&scene.target()]) {
                        let sweeps = carry_sweeps(&scene, &removed, o, 0.0);
                        let out = escapes(&scene, &removed, o);
                        assert_eq!(sweeps.is_empty(), out, "N {n} seed {seed} {k}: {o:?}");
                        assert!(sweeps.iter().all(|s| !removed[s.index()] && *s != o));
                        if out {
                            clean += 1;
                        } else {
                            swept += 1;
                        }
                        removed[o.index()] = true;
                    }
                }
            }
        }
        assert!(
            clean > 0 && swept > 0,
            "clean {clean}, swept {swept}: the test checks little"
        );
    }

    #[test]
    fn approach_hits_are_staged_by_the_last_relocation() {
        // A row: home below, obstacle `a` (relocated), a kept obstacle `k` beside the
        // centroid path beyond `a`, the target last.
        let scene = Scene::from_json(
            r#"{ "name": "row", "table": { "width": 0.6, "depth": 0.6, "open": ["bottom"] },
                 "gripper": { "radius": 0.02, "home": [0.3, -0.05] },
                 "objects": [ { "id": "t", "pos": [0.3, 0.4], "radius": 0.02, "target": true },
                              { "id": "a", "pos": [0.3, 0.2], "radius": 0.02 },
                              { "id": "k", "pos": [0.33, 0.3], "radius": 0.02 } ] }"#,
        )
        .unwrap();
        let (a, k) = (scene.find("a").unwrap(), scene.find("k").unwrap());
        let path = vec![
            scene.home(),
            Point2::new(0.3, 0.16),
            scene.centre(a),
            scene.centre(scene.target()),
        ];
        let p = predict(&scene, &[a], &path, 0.0);
        assert_eq!(
            p,
            [PredictedCollision {
                object: k,
                stage: Stage::FinalFetch
            }]
        );
        // Without relocations every hit is on the way to the target.
        let p = predict(&scene, &[], &path, 0.0);
        assert!(p.iter().all(|c| c.stage == Stage::FinalFetch), "{p:?}");
    }
}
