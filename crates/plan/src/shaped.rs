//! MINREARRANGE and the baseline on scenes with boxes and convex polygons (issue 27, in
//! progress), on the exact rounded-polygon C-space of `declutter_geom::ShapeSpace`.
//!
//! **MINREARRANGE** is shape-agnostic as the paper defines it (the Voronoi diagram of the
//! centroids): the frontier is exact reachability among the rounded polygons
//! ([`shaped_reachability`]), `G` the Delaunay graph of the objects' `pos` (the generator
//! puts a polygon's area centroid there), `P*` the same min-hop chain, and the path the
//! router's ([`shaped_route`]) to the first relocation, then the centroids in order. Its
//! repair is the disc planner's *replan* step alone: the chain is walked one relocation at a
//! time, each checked reachable with those before it gone (a whole-table reachability per
//! step); where one is not, or the chain is used up with the target still enclosed, a new
//! min-hop chain is planned from there (the relocated objects costing no hop) and walked in
//! turn. Each replan relocates at least the reachable end of its chain, so the walk ends,
//! and every relocation it adds is reachable at its turn (executable, not minimum).
//!
//! **The baseline** goes straight from `home` towards the target's `pos`, stops where the
//! segment reaches the target's C-obstacle, and relocates every other object whose
//! C-obstacle the segment enters, in order of first entry.
//!
//! **The exact planner** tries removal sets by growing size, each in lexicographic order,
//! that hold at least one object reachable now, and takes the first that frees the target
//! and can be relocated in some order: removing objects only grows the free space, so
//! relocating any reachable member of the set, again and again, finds such an order when
//! there is one. Among the minimum sets it takes that first one (the disc planner chooses
//! among them by predicted collisions, which take discs only so far). Past
//! [`SHAPED_EXACT_SETS`] sets it gives up.
//!
//! [`check_shapes`] is the feasibility replay on shapes.
//!
//! The routed approach keeps a clearance as the disc planners' does: the largest rung of
//! the clearance ladder (up to [`PlanOptions::clearance`]) at which a route exists with
//! every C-obstacle but the goal grown by it. The baseline's segment keeps what it
//! happens to keep (capped at the option's). The resilient planner plans on the real
//! outlines in `crate::resilient`; the predicted collisions take bounding discs
//! (`Plan::predict`).

use crate::error::{Error, Result};
use crate::min_rearrange::{min_hop_path, min_hop_path_through};
use crate::plan::{Check, Plan, PlanOptions, Repair};
use crate::PlannerKind;
use declutter_geom::internals::clearance_ladder;
use declutter_geom::{
    shaped_reachability, shaped_route, DelaunayGraph, ObjIdx, Reachability, Removed, Scene,
    SceneDoc, ShapeSpace,
};
use nalgebra::Point2;

/// The most removal sets the exact planner tries on a shaped scene before it gives up
/// ([`Error::SearchLimit`]): each costs a whole-table shaped reachability (about a
/// millisecond at N = 10), so the search stays within seconds.
pub const SHAPED_EXACT_SETS: usize = 5_000;

/// Plan the scene document `doc` (any shapes) with `kind`: min-rearrange (with its repair),
/// the baseline, the exact planner (see the module docs) or the resilient planner (its
/// swept disc against the real outlines, `crate::Resilient`).
///
/// # Errors
/// The scene's first invalid field ([`Error::Scene`]); [`Error::Unfreeable`], [`Error::NoFrontier`],
/// [`Error::Unroutable`] and [`Error::CrossesWall`] as the disc planners give them.
pub fn plan_shapes(doc: &SceneDoc, kind: PlannerKind, opts: &PlanOptions) -> Result<Plan> {
    let space = ShapeSpace::new(doc).map_err(Error::Scene)?;
    let scene = Shaped {
        doc,
        space: &space,
        clearance: opts.clearance,
    };
    scene.ensure_freeable()?;
    match kind {
        PlannerKind::MinRearrange => scene.min_rearrange(),
        PlannerKind::Baseline => scene.baseline(),
        PlannerKind::Exact => scene.exact(),
        PlannerKind::Resilient => {
            let scene = Scene::new(doc.clone()).map_err(Error::Scene)?;
            crate::resilient::plan_swept_shapes(&crate::Resilient::default(), &scene, opts)
        }
    }
}

/// The feasibility replay of `plan` on the scene document `doc` (any shapes), as
/// [`Plan::check`] on discs: which relocations are not reachable at their turn with every
/// one before them gone, and whether the target is reachable after the last (a whole-table
/// shaped reachability per step).
///
/// # Errors
/// The scene's first invalid field ([`Error::Scene`]).
pub fn check_shapes(plan: &Plan, doc: &SceneDoc) -> Result<Check> {
    let space = ShapeSpace::new(doc).map_err(Error::Scene)?;
    let mut removed = Removed::NONE;
    let mut unreachable_steps = Vec::new();
    for (k, &o) in plan.relocations.iter().enumerate() {
        if !shaped_reachability(&space, &removed).is_reachable(o) {
            unreachable_steps.push(k);
        }
        removed.insert(o);
    }
    Ok(Check {
        unreachable_steps,
        target_reachable: shaped_reachability(&space, &removed).is_reachable(space.target()),
    })
}

/// A shaped scene: its document, its C-space and the clearance its routes keep.
struct Shaped<'a> {
    doc: &'a SceneDoc,
    space: &'a ShapeSpace,
    clearance: f64,
}

impl Shaped<'_> {
    fn home(&self) -> Point2<f64> {
        Point2::new(self.doc.gripper.home[0], self.doc.gripper.home[1])
    }

    fn centre(&self, i: ObjIdx) -> Point2<f64> {
        let p = self.doc.objects[i.index()].pos;
        Point2::new(p[0], p[1])
    }

    fn id(&self, i: ObjIdx) -> String {
        self.doc.objects[i.index()].id.clone()
    }

    fn reach(&self, removed: &Removed) -> Reachability {
        shaped_reachability(self.space, removed)
    }

    /// With every other object gone the target is reachable.
    fn ensure_freeable(&self) -> Result<()> {
        let t = self.space.target();
        let others: Removed = (0..self.space.len() as u32)
            .map(ObjIdx)
            .filter(|&i| i != t)
            .collect();
        if self.reach(&others).is_reachable(t) {
            Ok(())
        } else {
            Err(Error::Unfreeable(self.id(t)))
        }
    }

    /// The router's path from `home` to `goal` with nothing removed, keeping the largest
    /// clearance of the ladder up to the option's that admits one (everything but the goal
    /// grown by it), and that clearance.
    fn route(&self, goal: ObjIdx) -> Result<(Vec<Point2<f64>>, f64)> {
        clearance_ladder(self.clearance)
            .into_iter()
            .find_map(|c| {
                let space = match c > 0.0 {
                    true => self.space.grown_except(c, goal),
                    false => self.space.clone(),
                };
                shaped_route(&space, &Removed::NONE, self.home(), goal).map(|r| (r.points, c))
            })
            .ok_or_else(|| Error::Unroutable(self.id(goal)))
    }

    fn min_rearrange(&self) -> Result<Plan> {
        let target = self.space.target();
        let reach = self.reach(&Removed::NONE);
        let kind = PlannerKind::MinRearrange;
        if reach.is_reachable(target) {
            let (path, c) = self.route(target)?;
            return Ok(Plan::new(kind, Vec::new(), path, c));
        }
        let points: Vec<Point2<f64>> = (0..self.space.len() as u32)
            .map(|i| self.centre(ObjIdx(i)))
            .collect();
        let graph = DelaunayGraph::new(&points);
        let (chain, _, _) =
            min_hop_path(&graph, &points, target, reach.flags()).ok_or(Error::NoFrontier)?;
        let (order, replanned) = self.walk(&graph, &points, &chain)?;
        let (mut path, c) = self.route(order[0])?;
        path.extend(order.iter().map(|&o| points[o.index()]));
        path.push(points[target.index()]);
        let plan = Plan::new(kind, order, path, c);
        Ok(match replanned {
            true => Plan {
                repair: Repair::Replanned,
                ..plan
            },
            false => plan,
        })
    }

    /// The relocations that free the target: `chain`'s (target first) outermost first, each
    /// reachable at its turn, new chains planned where one is not (see the module docs);
    /// and whether any was.
    fn walk(
        &self,
        graph: &DelaunayGraph,
        points: &[Point2<f64>],
        chain: &[ObjIdx],
    ) -> Result<(Vec<ObjIdx>, bool)> {
        let target = self.space.target();
        let mut queue: Vec<ObjIdx> = chain[1..].to_vec(); // popped from the back: outermost first
        let (mut order, mut removed, mut replanned) = (Vec::new(), Removed::NONE, false);
        loop {
            let reach = self.reach(&removed);
            if reach.is_reachable(target) && queue.is_empty() {
                return Ok((order, replanned));
            }
            match queue.last() {
                Some(&o) if reach.is_reachable(o) => {
                    queue.pop();
                    order.push(o);
                    removed.insert(o);
                }
                _ if reach.is_reachable(target) => return Ok((order, replanned)),
                _ => {
                    replanned = true;
                    let hop = |k: usize| Some(u32::from(!removed.contains_index(k)));
                    let (fresh, _, _) =
                        min_hop_path_through(graph, points, target, reach.flags(), &hop)
                            .ok_or(Error::NoFrontier)?;
                    queue = fresh[1..]
                        .iter()
                        .copied()
                        .filter(|&o| !removed.contains(o))
                        .collect();
                }
            }
        }
    }

    fn exact(&self) -> Result<Plan> {
        let target = self.space.target();
        let kind = PlannerKind::Exact;
        let reach = self.reach(&Removed::NONE);
        if reach.is_reachable(target) {
            let (path, c) = self.route(target)?;
            return Ok(Plan::new(kind, Vec::new(), path, c));
        }
        let others: Vec<ObjIdx> = (0..self.space.len() as u32)
            .map(ObjIdx)
            .filter(|&i| i != target)
            .collect();
        let mut tried = 0;
        for size in 1..=others.len() {
            let mut pick: Vec<usize> = (0..size).collect();
            loop {
                let set: Vec<ObjIdx> = pick.iter().map(|&k| others[k]).collect();
                if set.iter().any(|&o| reach.is_reachable(o)) {
                    tried += 1;
                    if tried > SHAPED_EXACT_SETS {
                        return Err(Error::SearchLimit {
                            planner: "exact",
                            steps: tried - 1,
                        });
                    }
                    if let Some(order) = self.frees(&set) {
                        let (mut path, c) = self.route(order[0])?;
                        path.extend(order.iter().map(|&o| self.centre(o)));
                        path.push(self.centre(target));
                        return Ok(Plan::new(kind, order, path, c));
                    }
                }
                if !next_combination(&mut pick, others.len()) {
                    break;
                }
            }
        }
        Err(Error::NoFrontier)
    }

    /// An order in which relocating `set` frees the target, each reachable at its turn (the
    /// first reachable member, again and again); `None` when the set does not free it or
    /// at some turn none is reachable.
    fn frees(&self, set: &[ObjIdx]) -> Option<Vec<ObjIdx>> {
        let removed: Removed = set.iter().copied().collect();
        if !self.reach(&removed).is_reachable(self.space.target()) {
            return None;
        }
        let (mut order, mut removed) = (Vec::with_capacity(set.len()), Removed::NONE);
        while order.len() < set.len() {
            let reach = self.reach(&removed);
            let next = set
                .iter()
                .copied()
                .find(|&o| !removed.contains(o) && reach.is_reachable(o))?;
            order.push(next);
            removed.insert(next);
        }
        Some(order)
    }

    fn baseline(&self) -> Result<Plan> {
        let (home, target) = (self.home(), self.space.target());
        let obstacles = self.space.obstacles();
        let centre = self.centre(target);
        let reach_at = obstacles[target.index()]
            .segment_entry(&home, &centre)
            .unwrap_or(1.0);
        let contact = home + (centre - home) * reach_at;
        if let Some(side) = self.space.walls().segment_enters(&home, &contact) {
            return Err(Error::CrossesWall(side.name().into()));
        }
        let mut hits: Vec<(f64, ObjIdx)> = (0..obstacles.len() as u32)
            .map(ObjIdx)
            .filter(|&i| i != target)
            .filter(|&i| obstacles[i.index()].segment_gap(&home, &contact) < 0.0)
            .filter_map(|i| {
                let t = obstacles[i.index()].segment_entry(&home, &contact)?;
                Some((t, i))
            })
            .collect();
        hits.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let relocations: Vec<ObjIdx> = hits.into_iter().map(|(_, i)| i).collect();
        // The gap the segment keeps from what stays, capped at the option's.
        let clearance = (0..obstacles.len() as u32)
            .map(ObjIdx)
            .filter(|&i| i != target && !relocations.contains(&i))
            .map(|i| obstacles[i.index()].segment_gap(&home, &contact))
            .fold(self.clearance, f64::min);
        Ok(Plan::new(
            PlannerKind::Baseline,
            relocations,
            vec![home, contact],
            clearance,
        ))
    }
}

/// The next `pick.len()`-subset of `0..n` in lexicographic order, in place; `false` after
/// the last.
fn next_combination(pick: &mut [usize], n: usize) -> bool {
    let k = pick.len();
    let Some(i) = (0..k).rev().find(|&i| pick[i] < n - k + i) else {
        return false;
    };
    pick[i] += 1;
    for j in i + 1..k {
        pick[j] = pick[j - 1] + 1;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Planner;
    use declutter_geom::{generate, GenParams, Scene, ShapeFamily};

    /// Whether relocating `order` one by one is possible (each reachable at its turn) and
    /// frees the target.
    fn executable(space: &ShapeSpace, order: &[ObjIdx]) -> bool {
        let mut removed = Removed::NONE;
        for &o in order {
            if !shaped_reachability(space, &removed).is_reachable(o) {
                return false;
            }
            removed.insert(o);
        }
        shaped_reachability(space, &removed).is_reachable(space.target())
    }

    /// The fewest relocations that free the target: every subset of each size in turn,
    /// the first size at which one frees it (small scenes).
    fn brute_minimum(space: &ShapeSpace) -> usize {
        let (n, t) = (space.len(), space.target().index());
        let frees = |m: u32| {
            let removed: Removed = (0..n as u32)
                .filter(|i| m & (1 << i) != 0)
                .map(ObjIdx)
                .collect();
            shaped_reachability(space, &removed).is_reachable(space.target())
        };
        (0..n)
            .find(|&size| {
                (0u32..1 << n)
                    .filter(|m| m & (1 << t) == 0 && m.count_ones() as usize == size)
                    .any(frees)
            })
            .expect("with everything else gone the target is reachable")
    }

    /// Min-rearrange's plan on `doc`: executable (and so by the replay), starting at home,
    /// its routed leg keeping the plan's clearance from all but the first relocation; an
    /// empty plan is not feasible there.
    fn check_min_rearrange(doc: &SceneDoc, space: &ShapeSpace, what: &str) -> Plan {
        let m = plan_shapes(doc, PlannerKind::MinRearrange, &PlanOptions::default()).unwrap();
        assert!(executable(space, &m.relocations), "{what}: {m:?}");
        assert!(check_shapes(&m, doc).unwrap().feasible(), "{what}");
        let none = Plan::new(PlannerKind::MinRearrange, Vec::new(), Vec::new(), 0.0);
        assert!(!check_shapes(&none, doc).unwrap().feasible(), "{what}");
        let home = Point2::new(doc.gripper.home[0], doc.gripper.home[1]);
        assert_eq!(m.path.first(), Some(&home), "{what}");
        // The routed leg: the path up to its centroids.
        let leg = &m.path[..m.path.len() - m.relocations.len() - 1];
        for (k, o) in space.obstacles().iter().enumerate() {
            if k != m.relocations[0].index() {
                let gap = leg
                    .windows(2)
                    .map(|w| o.segment_gap(&w[0], &w[1]))
                    .fold(f64::INFINITY, f64::min);
                assert!(gap >= m.clearance - 1e-6, "{what}: {gap} from {k}");
            }
        }
        m
    }

    /// The baseline's plan on `doc`: its segment free once its relocations are gone.
    fn check_baseline(doc: &SceneDoc, space: &ShapeSpace, what: &str) -> Plan {
        let b = plan_shapes(doc, PlannerKind::Baseline, &PlanOptions::default()).unwrap();
        let (home, contact) = (b.path[0], b.path[1]);
        for (k, o) in space.obstacles().iter().enumerate() {
            let gone = k == space.target().index() || b.relocations.contains(&ObjIdx(k as u32));
            assert!(
                gone || o.segment_gap(&home, &contact) >= 0.0,
                "{what}: {k} on the segment"
            );
        }
        b
    }

    #[test]
    fn on_500_scenes_per_family_plans_are_executable_and_exact_is_the_brute_force_minimum() {
        const SEEDS: usize = 500;
        let families = [
            ShapeFamily::Boxes,
            ShapeFamily::Polygons,
            ShapeFamily::Mixed,
        ];
        let per_family = |family: ShapeFamily| {
            let (mut at_minimum, mut mine, mut base) = (0, 0, 0);
            for seed in 0..SEEDS as u64 {
                let what = format!("{family:?} seed {seed}");
                let params = GenParams {
                    shapes: family,
                    ..GenParams::paper(seed, 9)
                };
                let doc = generate(&params).unwrap();
                let space = ShapeSpace::new(&doc).unwrap();
                let m = check_min_rearrange(&doc, &space, &what);
                let b = check_baseline(&doc, &space, &what);
                let least = brute_minimum(&space);
                assert!(m.relocations.len() >= least, "{what}");
                let x = plan_shapes(&doc, PlannerKind::Exact, &PlanOptions::default()).unwrap();
                assert_eq!(x.relocations.len(), least, "{what}: exact");
                assert!(executable(&space, &x.relocations), "{what}: exact {x:?}");
                let r = plan_shapes(&doc, PlannerKind::Resilient, &PlanOptions::default());
                let r = r.unwrap_or_else(|e| panic!("{what}: resilient: {e}"));
                assert!(r.relocations.len() >= least, "{what}: resilient");
                assert!(
                    executable(&space, &r.relocations),
                    "{what}: resilient {r:?}"
                );
                at_minimum += usize::from(m.relocations.len() == least);
                (mine, base) = (mine + m.relocations.len(), base + b.relocations.len());
            }
            (at_minimum, mine, base)
        };
        let counts: Vec<(usize, usize, usize)> = std::thread::scope(|s| {
            let handles: Vec<_> = families.map(|f| s.spawn(move || per_family(f))).into();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (family, (at_minimum, mine, base)) in families.iter().zip(counts) {
            eprintln!("{family:?}: {at_minimum} of {SEEDS} at the minimum, {mine} relocations against the baseline's {base}");
            // The paper's finding holds on shapes too: fewer than the baseline, and at the
            // minimum on most scenes (the book quotes the counts).
            assert!(
                at_minimum * 2 > SEEDS,
                "{family:?}: {at_minimum} of {SEEDS} at the minimum"
            );
            assert!(
                mine < base,
                "{family:?}: {mine} relocations vs the baseline's {base}"
            );
        }
    }

    /// On disc scenes whose chain frees the target as it is, the same relocations as the
    /// disc planner; the baseline's everywhere.
    #[test]
    fn on_disc_scenes_the_same_relocations_as_the_disc_planners() {
        let mut same = 0;
        for seed in 0..40u64 {
            let doc = generate(&GenParams::paper(seed, 9)).unwrap();
            let scene = Scene::new(doc.clone()).unwrap();
            let disc = crate::MinRearrange::default().plan(&scene).unwrap();
            let shaped =
                plan_shapes(&doc, PlannerKind::MinRearrange, &PlanOptions::default()).unwrap();
            if disc.repair == Repair::None {
                assert_eq!(shaped.relocations, disc.relocations, "seed {seed}");
                assert_eq!(shaped.repair, Repair::None, "seed {seed}");
                same += 1;
            }
            let b = crate::Baseline.plan(&scene).unwrap();
            assert_eq!(
                plan_shapes(&doc, PlannerKind::Baseline, &PlanOptions::default())
                    .unwrap()
                    .relocations,
                b.relocations,
                "seed {seed}"
            );
        }
        assert!(same >= 30, "{same}");
    }
}
