//! What a plan's execution is predicted to disturb ([`crate::Plan::predict`], an analysis
//! computed on demand): the kept objects its path cuts on the way in, and the kept objects
//! a carry-out will sweep. Shared by every planner, so each plan's prediction means the
//! same; made for one [`Motion`], the one that will run. In paper motion every carry-out
//! goes back along the plan's approach to the object, and what that way brings the object
//! into is swept.
//!
//! In routed motion the carry-out check models what the routed executor moves: the gripper holding the
//! object where the plan's path first reaches it (the grasp), the pair leaving through an
//! open side among the kept objects in either of the executor's two ways — translating
//! rigidly (the gripper's centre in [`pair_discs`]' C-space), or towed (the object first
//! slides into the gripper's place, then both follow one path for a disc of the larger
//! radius). A route that keeps a clearance exists only where one without it does, so this
//! is decided without clearance, and exactly (reachability). Approximations, said here
//! once: the grasp is taken on the plan's path (the executor routes its approach afresh in
//! the state it finds, and first backs the pair 5 mm away from what it touches), and the
//! state is the plan's (earlier relocations gone, nothing pushed). Where the pair has no way
//! out, the carry-out is predicted to go back along the plan's own approach to the object
//! (as the paper's execution does), and the kept objects that way brings the object into
//! are the ones it sweeps.

use crate::motion::{Motion, Stage};
use crate::plan::path_hits_at;
use declutter_geom::internals::{extraction, pair_discs, reachable_by_crops, DiscIndex};
use declutter_geom::{route_to_disc, CSpace, Disc, ObjIdx, Removed, Scene, Side};
use nalgebra::{Point2, Vector2};
use serde::Serialize;

impl PredictedCollision {
    /// With the object's id from `scene`.
    pub fn named<'s>(&self, scene: &'s Scene) -> NamedPrediction<'s> {
        NamedPrediction {
            id: scene.id(self.object),
            stage: self.stage,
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
    motion: Motion,
) -> Vec<PredictedCollision> {
    let cs = CSpace::new(scene);
    let target = scene.target();
    let mut gone = Removed::with_capacity(cs.len());
    gone.insert(target);
    for &o in relocations {
        gone.insert(o);
    }
    // Paper motion follows the plan's path, so what it enters is touched; routed motion
    // routes every approach afresh among the kept objects, entering none.
    let mut out: Vec<PredictedCollision> = match motion {
        Motion::Paper => path_entries(&cs, relocations, path, &gone),
        Motion::Routed => Vec::new(),
    };
    // One index for every carried disc's C-space: the widest dilation.
    let rmax = scene
        .indices()
        .map(|i| scene.radius(i))
        .fold(scene.gripper_radius(), f64::max);
    let widest = CSpace::with_dilation(scene, rmax);
    let index = widest.index();
    let mut removed = Removed::with_capacity(cs.len());
    for &o in relocations.iter().chain([&target]) {
        let stage = if o == target {
            Stage::FinalFetch
        } else {
            Stage::CarryOut
        };
        // The approach the motion takes: the plan's path, or the route from `home` in the
        // plan's state (earlier relocations gone).
        let approach = match motion {
            Motion::Paper => path.to_vec(),
            Motion::Routed => routed_approach(scene, &cs, &removed, o).unwrap_or(path.to_vec()),
        };
        let back = way_back(scene, &cs.disc(o), &approach);
        let grasp = grasp_point(&cs.disc(o), &approach);
        // Paper motion always carries back along the approach; routed motion only where
        // the gripper holding the object has no way out.
        let routed_out =
            motion == Motion::Routed && pair_gets_out(scene, &removed, o, grasp, &back, &index);
        if !routed_out {
            let carry = Carry::disc(scene, &removed, o, scene.radius(o), back[0]);
            for object in carry.sweeps(&index, &back) {
                let p = PredictedCollision { object, stage };
                if !out.contains(&p) {
                    out.push(p);
                }
            }
        }
        removed.insert(o);
    }
    out
}

/// The kept discs (not `gone`) `path` enters, in order, each with its stage: on the way to
/// the last relocated obstacle [`Stage::Approach`], after it [`Stage::FinalFetch`].
fn path_entries(
    cs: &CSpace,
    relocations: &[ObjIdx],
    path: &[Point2<f64>],
    gone: &Removed,
) -> Vec<PredictedCollision> {
    let last_contact = relocations
        .last()
        .and_then(|&o| first_entry(&cs.disc(o), path));
    path_hits_at(cs, path, gone)
        .into_iter()
        .map(|(at, object)| PredictedCollision {
            object,
            stage: match last_contact {
                Some(contact) if at <= contact => Stage::Approach,
                None if !relocations.is_empty() => Stage::Approach,
                _ => Stage::FinalFetch,
            },
        })
        .collect()
}

/// The routed executor's approach to `o` in the plan's state (`removed` gone): the router's
/// shortest path from `home` to contact, without clearance (a path with clearance exists
/// only where this one does; the grasp is where it touches). `None` where there is none.
fn routed_approach(
    scene: &Scene,
    cs: &CSpace,
    removed: &Removed,
    o: ObjIdx,
) -> Option<Vec<Point2<f64>>> {
    route_to_disc(cs, removed, scene.home(), o).map(|r| r.points)
}

/// How close (m) to a C-space disc's boundary a path must end to touch it: the router's
/// routes end on the boundary of the disc they go to, up to rounding.
const CONTACT: f64 = 1e-6;

/// Where the gripper grasps the object whose gripper C-space disc is `disc`, coming along
/// `path`: where the path first enters the disc, or its end if it ends on the disc (a route
/// to contact). `None` when it never reaches it.
fn grasp_point(disc: &Disc, path: &[Point2<f64>]) -> Option<Point2<f64>> {
    match first_entry(disc, path) {
        Some((k, t)) => Some(path[k] + (path[k + 1] - path[k]) * t),
        None => path
            .last()
            .filter(|p| (*p - disc.c).norm() <= disc.r + CONTACT)
            .copied(),
    }
}

/// Where along `path` (segment index plus parameter) it first enters `disc`'s interior.
fn first_entry(disc: &Disc, path: &[Point2<f64>]) -> Option<(usize, f64)> {
    path.windows(2)
        .enumerate()
        .find_map(|(k, w)| disc.segment_entry(&w[0], &w[1]).map(|t| (k, t)))
}

/// Whether the gripper holding `o` can take it out among the kept objects (`removed` and
/// `o` gone) from the `grasp` (the gripper's centre, `back[1]`), given the plan's way
/// `back` from the object's centre: towed (the object's slide into the gripper's place clear, then a disc of
/// the larger radius gets out from there) or rigidly translating (see the module doc).
/// Without a grasp (a path that never reaches the object) the object alone from its centre.
fn pair_gets_out(
    scene: &Scene,
    removed: &Removed,
    o: ObjIdx,
    grasp: Option<Point2<f64>>,
    back: &[Point2<f64>],
    index: &DiscIndex,
) -> bool {
    let (g, r) = (scene.gripper_radius(), scene.radius(o));
    let centre = scene.centre(o);
    let alone = Carry::disc(scene, removed, o, r, centre);
    let Some(grasp) = grasp else {
        return alone.gets_out(index, back);
    };
    let step = extraction_step(scene, removed, o, grasp);
    let from = grasp + step;
    let way: Vec<Point2<f64>> = std::iter::once(from)
        .chain(back[1..].iter().copied())
        .collect();
    if alone.sweeps(index, &[centre + step, from]).is_empty()
        && Carry::disc(scene, removed, o, g.max(r), from).gets_out(index, &way)
    {
        return true;
    }
    let pair = Carry::pair(scene, removed, o, from, centre - grasp);
    pair.gets_out(&pair.cs.index(), &way)
}

/// The executor's first leg of the carry-out of `o` grasped at `grasp`, in the plan's state
/// (`removed` gone): backing the pair out of contact ([`extraction`]), or not moving.
fn extraction_step(
    scene: &Scene,
    removed: &Removed,
    o: ObjIdx,
    grasp: Point2<f64>,
) -> Vector2<f64> {
    let disc = |i: ObjIdx| Disc {
        c: scene.centre(i),
        r: scene.radius(i),
    };
    let others: Vec<Disc> = scene
        .indices()
        .filter(|&i| i != o && !removed.contains(i))
        .map(disc)
        .collect();
    let gripper = Disc {
        c: grasp,
        r: scene.gripper_radius(),
    };
    extraction(&others, gripper, disc(o)).unwrap_or_else(Vector2::zeros)
}

/// One carried thing and its own C-space — the kept objects as obstacles for one point of
/// it, with the `removed` objects and the carried one gone — and a pin-point disc at that
/// point's start.
struct Carry<'s> {
    scene: &'s Scene,
    /// How far the carried thing reaches from the point the C-space is for, m.
    reach: f64,
    /// The C-space; the pin is its last disc.
    cs: CSpace,
    pin: ObjIdx,
    /// Removed objects (every copy of them), the carried one and the pin.
    gone: Removed,
}

impl<'s> Carry<'s> {
    /// A disc of `radius` centred at `at` (the carried object alone, or towed with the
    /// gripper), carrying `o`.
    fn disc(scene: &'s Scene, removed: &Removed, o: ObjIdx, radius: f64, at: Point2<f64>) -> Self {
        let cs = CSpace::with_dilation(scene, radius);
        Carry::pinned(scene, radius, cs, removed.clone().with(o), at)
    }

    /// The gripper at `at` holding `o` at `offset` from it, translating: the C-space of
    /// [`pair_discs`] (whose first discs are the gripper's C-space's, so the gripper's
    /// index serves its sweeps only up to them — use the pair's own index).
    fn pair(
        scene: &'s Scene,
        removed: &Removed,
        o: ObjIdx,
        at: Point2<f64>,
        offset: Vector2<f64>,
    ) -> Self {
        let (g, r) = (scene.gripper_radius(), scene.radius(o));
        let objects: Vec<Disc> = scene
            .indices()
            .map(|i| Disc {
                c: scene.centre(i),
                r: scene.radius(i),
            })
            .collect();
        let discs = pair_discs(&objects, offset, g, Some(r));
        let walls = scene.walls().pair_space(g, r, offset);
        let cs = declutter_geom::internals::cspace_from_parts(discs, walls, scene.target());
        // Both copies of each removed object and of the carried one.
        let n = scene.len() as u32;
        let gone: Removed = removed
            .iter()
            .chain([o])
            .flat_map(|i| [i, ObjIdx(i.0 + n)])
            .collect();
        Carry::pinned(scene, offset.norm() + r, cs, gone, at)
    }

    fn pinned(scene: &'s Scene, reach: f64, cs: CSpace, gone: Removed, at: Point2<f64>) -> Self {
        let (cs, pin) = cs.with_goal(Disc {
            c: at,
            r: PIN_RADIUS,
        });
        let gone = gone.with(pin);
        Carry {
            scene,
            reach,
            cs,
            pin,
            gone,
        }
    }

    /// Whether the object has a way from where it lies to `home` among the kept objects,
    /// given the plan's way `back` for it. Exact, and as cheap as the answer allows: a
    /// clear way back, straight out through an open side or straight to `home` is a way
    /// out; otherwise exact reachability of the pin decides, on growing crops of the table
    /// first (see [`reachable_by_crops`]), on the whole table last.
    fn gets_out(&self, index: &DiscIndex, back: &[Point2<f64>]) -> bool {
        let scene = self.scene;
        let from = self.cs.disc(self.pin).c;
        let straight_out = Side::ALL
            .into_iter()
            .filter(|&side| scene.is_open(side))
            .map(|side| {
                let beyond = scene.table_box().inside_distance(side, &from) + self.reach;
                vec![from, from + side.outward_normal() * beyond]
            })
            .chain([vec![from, scene.home()]]);
        let clear = |way: &[Point2<f64>]| {
            self.sweeps(index, way).is_empty()
                && way
                    .windows(2)
                    .all(|w| self.cs.crosses_wall(&w[0], &w[1]).is_none())
        };
        if clear(back) || straight_out.into_iter().any(|way| clear(&way)) {
            return true;
        }
        let mut gone = self.gone.clone();
        gone.remove(self.pin);
        reachable_by_crops(&self.cs, index, &gone, self.pin, CROP_START * self.reach)
    }

    /// The kept objects that carrying the object along `way` brings it into, in order
    /// (`index` of a C-space of the same objects dilated at least as much).
    fn sweeps(&self, index: &DiscIndex, way: &[Point2<f64>]) -> Vec<ObjIdx> {
        let mut seen = vec![false; self.cs.len()];
        let mut out = Vec::new();
        for w in way.windows(2) {
            for (_, i) in index.segment_hits_of(&self.cs, &w[0], &w[1], &self.gone) {
                if !std::mem::replace(&mut seen[i.index()], true) {
                    out.push(i);
                }
            }
        }
        out
    }
}

/// Radius (m) of the pin-point disc at a carried object's centre whose reachability says
/// whether the object can get out.
const PIN_RADIUS: f64 = 1e-7;

/// Half-size of the first crop [`reachable_by_crops`] tries, in the carried thing's reach.
const CROP_START: f64 = 4.0;

/// The plan's way back out from the object whose gripper C-space disc is `disc`: from its
/// centre to where `path` first reaches the disc, then back along `path` to `home`.
fn way_back(scene: &Scene, disc: &Disc, path: &[Point2<f64>]) -> Vec<Point2<f64>> {
    let mut back = vec![disc.c];
    match first_entry(disc, path) {
        Some((k, t)) => {
            back.push(path[k] + (path[k + 1] - path[k]) * t);
            back.extend(path[..=k].iter().rev());
        }
        None => back.extend(path.iter().rev()),
    }
    back.push(scene.home());
    back
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Planner, PlannerKind};
    use declutter_geom::internals::{crop_verdict, CROP_GROWTH};
    use declutter_geom::{generate, reachability, GenParams};

    /// The oracle: exact reachability (the boundary-loop algorithm, not the router) of a
    /// pin-point disc at `o`'s centre in the C-space of a disc of `o`'s radius, with `o` and
    /// the `removed` objects gone — whether `o` could slide out through an open side.
    fn escapes(scene: &Scene, removed: &Removed, o: ObjIdx) -> bool {
        let carry = Carry::disc(scene, removed, o, scene.radius(o), scene.centre(o));
        reaches_out(&carry)
    }

    /// Exact reachability of `carry`'s pin on the whole table, nothing else.
    fn reaches_out(carry: &Carry) -> bool {
        let mut gone = carry.gone.clone();
        gone.remove(carry.pin);
        reachability(&carry.cs, &gone).is_reachable(carry.pin)
    }

    #[test]
    fn the_pair_is_predicted_out_exactly_when_towed_or_rigid_reachability_says_so() {
        let (mut towed, mut rigid, mut stuck) = (0, 0, 0);
        for (n, seeds) in [(9, 0..60u64), (30, 0..15), (200, 0..5)] {
            for seed in seeds {
                let scene = grown(seed, n);
                let cs = CSpace::new(&scene);
                let widest = CSpace::with_dilation(&scene, 0.025);
                let index = widest.index();
                // (The exact search gives up on the dense N = 200 scenes.)
                let k = [PlannerKind::Exact, PlannerKind::MinRearrange][usize::from(n > 30)];
                let plan = k.plan(&scene).unwrap();
                let mut removed = Removed::with_capacity(scene.len());
                for &o in plan.relocations.iter().chain([&scene.target()]) {
                    let (g, r) = (scene.gripper_radius(), scene.radius(o));
                    let centre = scene.centre(o);
                    let grasp = grasp_point(&cs.disc(o), &plan.path).unwrap();
                    let step = extraction_step(&scene, &removed, o, grasp);
                    let from = grasp + step;
                    let leg = Carry::disc(&scene, &removed, o, r, centre)
                        .sweeps(&index, &[centre + step, from])
                        .is_empty();
                    let t = leg && reaches_out(&Carry::disc(&scene, &removed, o, g.max(r), from));
                    let p = reaches_out(&Carry::pair(&scene, &removed, o, from, centre - grasp));
                    let back = way_back(&scene, &cs.disc(o), &plan.path);
                    let got = pair_gets_out(&scene, &removed, o, Some(grasp), &back, &index);
                    assert_eq!(got, t || p, "N {n} seed {seed}: {o:?}");
                    match (t, p) {
                        (true, _) => towed += 1,
                        (false, true) => rigid += 1,
                        (false, false) => stuck += 1,
                    }
                    removed.insert(o);
                }
            }
        }
        assert!(
            towed > 20 && rigid > 5 && stuck > 10,
            "towed {towed}, rigid only {rigid}, stuck {stuck}: the test checks little"
        );
    }

    /// A generated scene of `n` obstacles on a table grown so that they fit (as the
    /// benches do).
    fn grown(seed: u64, n: usize) -> Scene {
        Scene::new(generate(&GenParams::ring_scaled(seed, n)).unwrap()).unwrap()
    }

    #[test]
    fn a_carry_out_is_predicted_clean_exactly_when_the_object_can_get_out() {
        let (mut clean, mut swept, mut crops) = (0, 0, 0);
        let scenes = [
            (9, 0..40u64),
            (30, 0..20),
            (60, 0..6),
            (300, 0..3),
            (1000, 0..2),
        ];
        for (n, seeds) in scenes {
            for seed in seeds {
                let scene = grown(seed, n);
                // The planners whose paths the prediction was built for; the others'
                // plans go through the same `predict`.
                for k in [PlannerKind::MinRearrange, PlannerKind::Baseline] {
                    let plan = k.plan(&scene).unwrap();
                    let cs = CSpace::new(&scene);
                    let widest = CSpace::with_dilation(&scene, 0.025);
                    let index = widest.index();
                    let mut removed = Removed::with_capacity(scene.len());
                    for &o in plan.relocations.iter().chain([&scene.target()]) {
                        let out = escapes(&scene, &removed, o);
                        let r = scene.radius(o);
                        let carry = Carry::disc(&scene, &removed, o, r, scene.centre(o));
                        let back = way_back(&scene, &cs.disc(o), &plan.path);
                        assert_eq!(
                            carry.gets_out(&index, &back),
                            out,
                            "N {n} seed {seed} {k}: {o:?}"
                        );
                        // Every crop that claims an answer claims the right one.
                        let mut gone = carry.gone.clone();
                        gone.remove(carry.pin);
                        let mut half = CROP_START * carry.reach;
                        while half < scene.width() {
                            if let Some(v) =
                                crop_verdict(&carry.cs, &index, &gone, carry.pin, half).proven()
                            {
                                assert_eq!(v, out, "N {n} seed {seed} {k}: {o:?} at {half}");
                                crops += 1;
                            }
                            half *= CROP_GROWTH;
                        }
                        if out {
                            clean += 1;
                        } else {
                            swept += 1;
                        }
                        removed.insert(o);
                    }
                }
            }
        }
        assert!(
            clean > 20 && swept > 20 && crops > 20,
            "clean {clean}, swept {swept}, crop verdicts {crops}: the test checks little"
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
        // Paper motion follows the path: it enters k after the last relocation.
        let p = predict(&scene, &[a], &path, Motion::Paper);
        assert_eq!(
            p,
            [PredictedCollision {
                object: k,
                stage: Stage::FinalFetch
            }]
        );
        // Without relocations every hit is on the way to the target.
        let p = predict(&scene, &[], &path, Motion::Paper);
        assert!(p.iter().all(|c| c.stage == Stage::FinalFetch), "{p:?}");
        // Routed motion routes round k to the target and carries it out past k's side.
        assert_eq!(predict(&scene, &[a], &path, Motion::Routed), []);
    }
}
