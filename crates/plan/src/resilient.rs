//! The resilient planner of Nam, Lee, Lee, Cheong, Kim and Song (ICRA 2020, "Fast and
//! resilient manipulation planning for target retrieval in clutter"), as a peer of
//! MINREARRANGE.
//!
//! Nodes are the objects and the gripper's `home`. An edge joins any two nodes — not only
//! Voronoi neighbours — when a disc of the [`SweptRadius`] can travel the straight segment
//! between them with both ends removed and every other object and the walls kept (they
//! used a VFH+ check; here the swept-disc test is exact: the segment must not enter any
//! other object's disc grown by that radius, and must stay that far from every wall — or,
//! where that leaves no path at all, keep only its centre out of the walls, as the other
//! planners' C-space does). An edge never passes through the target.
//!
//! The default swept disc is the gripper's. A disc as large as the largest object (the
//! issue's reading, [`SweptRadius::LargestObject`]) passes almost no gap of our dense
//! scenes: on `scenes/gen-s1-n9.json` the target then has no edge at all and no plan
//! exists in Nam et al.'s graph (tested), while the gripper's disc gives the target two
//! neighbours. Where the graph of free edges does not connect `home` to the target at all
//! (a gripper too large for every gap, as in `scenes/paper-fig2.json`), the planner falls
//! back to edges through kept objects, each object an edge's sweep cuts costing a hop and
//! relocated before the edge's end — the baseline's rule applied to each leg. Carrying an
//! object out is the executor's business (its routed carry-out checks the carried size).
//! The test covers the part of the segment between the two end objects' footprints: the
//! space an end object occupied is free once it is removed, and in dense clutter a disc as
//! large as the largest object centred where a smaller one stood would already overlap
//! that object's neighbours, so no edge would ever leave it (our reading of the method;
//! the paper does not say how its check treats the end poses).
//! The plan takes the minimum-hop path from `home` to the target, ties by Euclidean length,
//! relocates its first object, and plans again on the state without it, until the path
//! relocates nothing. A relocated object's place stays a node, a free waypoint (no hop): the
//! gripper can pass where it stood, so the next path may go through it and each replan's
//! hop count falls by one.
//!
//! Edges are tested lazily inside a lexicographic (hops, length) Dijkstra over the complete
//! graph, each test a [`DiscIndex`] segment query in time proportional to the segment's
//! length: `O(N²)` tests per replan in the worst case, none beyond the settled target.
//!
//! **Boxes and polygons** ([`plan_swept_shapes`], what `PlannerKind::Resilient` plans on a
//! scene with them): the swept disc is tested against the real outlines — an object is cut
//! when the segment enters its outline dilated by the swept radius (a rounded polygon,
//! [`CObstacle::of_object`]), the index of bounding discs only proposing candidates — and
//! an end object's footprint is where the segment leaves its outline, not its bounding
//! disc. Nam et al. swept the end effector's disc, which is what the default does on any
//! shape; [`SweptRadius::LargestObject`] takes the largest bounding radius.

use crate::baseline::segment_clearance;
use crate::error::{Error, Result};
use crate::plan::{Plan, PlanOptions};
use crate::{Planner, PlannerKind};
use declutter_geom::internals::{segment_box_distance, DiscIndex};
use declutter_geom::{CObstacle, CSpace, ObjIdx, Outline, Removed, Scene};
use nalgebra::{Point2, Vector2};

/// The resilient planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct Resilient {
    /// The disc whose sweep decides an edge.
    pub swept: SweptRadius,
}

/// The radius of the disc swept along a candidate edge.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum SweptRadius {
    /// The gripper's radius (the end effector, as the VFH+ check of Nam et al.).
    #[default]
    Gripper,
    /// The largest object's radius.
    LargestObject,
}

/// The swept-disc graph of one state: which objects are gone, and how to test an edge.
struct SweptGraph<'a> {
    scene: &'a Scene,
    /// Objects grown by the swept radius.
    index: DiscIndex<'a>,
    /// The swept radius: the largest object's.
    radius: f64,
    /// Wall boxes (closed sides): centre and half extents.
    walls: Vec<(Point2<f64>, Vector2<f64>)>,
    /// How close a segment may come to a wall: the swept radius, or (the fallback where
    /// no path keeps it) the gripper's, as for the other planners' gripper point.
    wall_margin: f64,
    /// Edge relaxations so far, against [`MAX_RELAXATIONS`].
    work: std::cell::Cell<usize>,
    /// On a scene with boxes or polygons, every object's outline grown by the swept radius
    /// (the index's discs are then their bounding discs, candidates only).
    shapes: Option<Vec<CObstacle>>,
    /// Where sweeps from relocated objects' places are tested from.
    places: Places,
}

/// The planner's work budget over all its replans: a unit per node scanned or relaxed, and
/// [`SWEEP_COST`] plus the segment's length in swept radii per swept-disc test (a grid walk
/// along it). About N = 300 dense fits (1 s); N = 10³ does not. A huge scene fails in seconds with
/// [`Error::SearchLimit`] instead of running for hours.
pub const MAX_RELAXATIONS: usize = 30_000_000;

/// Work units charged for one swept-disc test (a grid walk along the segment).
pub const SWEEP_COST: usize = 20;

/// A node: `home` or an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Node {
    Home,
    Object(ObjIdx),
}

impl SweptRadius {
    /// The scene's objects grown by this radius (the swept disc's C-space).
    fn cspace(self, scene: &Scene) -> CSpace {
        let radius = match self {
            SweptRadius::Gripper => scene.gripper_radius(),
            SweptRadius::LargestObject => {
                scene.indices().map(|i| scene.radius(i)).fold(0.0, f64::max)
            }
        };
        CSpace::with_dilation(scene, radius)
    }
}

/// How far from the walls a swept disc's centre keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum WallMargin {
    /// Its own radius: the disc stays out of the walls.
    Disc,
    /// The gripper's radius only, as in every other planner's C-space.
    Gripper,
}

/// Where a sweep from a relocated object's place starts being tested.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Places {
    /// Past its footprint, as at the ends (see the module doc).
    Footprint,
    /// At its centre: a neighbour's grown outline may reach into the place of a long box
    /// (with footprints, 9 of 1,500 generated shaped plans were not executable).
    Centre,
}

/// Which edges the swept graph has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Edges {
    /// Only sweeps that cut no kept object (Nam et al.'s graph).
    Free,
    /// Also sweeps through kept objects, each object cut a hop.
    Through,
}

impl<'a> SweptGraph<'a> {
    /// The graph of `scene` for the disc whose C-space is `swept`, keeping `margin` from
    /// the walls.
    fn new(
        scene: &'a Scene,
        swept: &'a CSpace,
        margin: WallMargin,
        places: Places,
    ) -> SweptGraph<'a> {
        let i = scene.target();
        let radius = swept.disc(i).r - scene.radius(i);
        SweptGraph {
            scene,
            index: swept.index(),
            radius,
            wall_margin: match margin {
                WallMargin::Gripper => scene.gripper_radius(),
                WallMargin::Disc => radius,
            },
            walls: scene
                .walls()
                .boxes()
                .map(|(_, b)| (b.centre(), (b.hi - b.lo) / 2.0))
                .collect(),
            work: std::cell::Cell::new(0),
            shapes: scene.has_shapes().then(|| {
                (scene.indices())
                    .map(|k| CObstacle::of_object(scene.centre(k), scene.outline(k), radius))
                    .collect()
            }),
            places,
        }
    }

    /// Add `units` to the work done.
    ///
    /// # Errors
    /// [`Error::SearchLimit`] past [`MAX_RELAXATIONS`].
    fn charge(&self, units: usize) -> Result<()> {
        let w = self.work.get() + units;
        self.work.set(w);
        if w > MAX_RELAXATIONS {
            return Err(Error::SearchLimit {
                planner: "resilient",
                steps: w,
            });
        }
        Ok(())
    }

    fn position(&self, n: Node) -> Point2<f64> {
        match n {
            Node::Home => self.scene.home(),
            Node::Object(i) => self.scene.centre(i),
        }
    }

    /// How far along a segment from node `n` in direction `u` its footprint reaches (0 for
    /// `home`, and for a relocated object's place with [`Places::Centre`]): a disc's radius,
    /// where the ray leaves a box's or a polygon's outline.
    fn footprint(&self, n: Node, u: Vector2<f64>, gone: &Removed) -> f64 {
        match n {
            Node::Home => 0.0,
            Node::Object(i) if self.places == Places::Centre && gone.contains(i) => 0.0,
            Node::Object(i) => match self.scene.outline(i) {
                Outline::Disc(r) => r,
                Outline::Convex(p) => p.exit_distance(u),
            },
        }
    }

    /// The kept objects (not `gone`, not an end) the swept disc cuts travelling `a → b`
    /// between the ends' footprints, in order along it; `None` when it would cut a wall or
    /// the target.
    fn cuts(&self, a: Node, b: Node, gone: &Removed) -> Option<Vec<ObjIdx>> {
        let (pa, pb) = (self.position(a), self.position(b));
        let len = (pb - pa).norm();
        if len == 0.0 {
            return Some(Vec::new());
        }
        let u = (pb - pa) / len;
        let (ra, rb) = (self.footprint(a, u, gone), self.footprint(b, -u, gone));
        if len <= ra + rb {
            return Some(Vec::new());
        }
        let (qa, qb) = (pa + u * ra, pb - u * rb);
        if self
            .walls
            .iter()
            .any(|&(c, h)| segment_box_distance(qa, qb, c, h) < self.wall_margin)
        {
            return None;
        }
        let mut skip = gone.clone();
        for n in [a, b] {
            if let Node::Object(i) = n {
                skip.insert(i);
            }
        }
        let hits = self.index.segment_hits(&qa, &qb, &skip);
        let cut: Vec<ObjIdx> = match &self.shapes {
            None => hits.into_iter().map(|(_, i)| i).collect(),
            Some(shapes) => {
                let mut exact: Vec<(f64, ObjIdx)> = (hits.into_iter())
                    .filter_map(|(_, i)| {
                        let o = &shapes[i.index()];
                        (o.segment_gap(&qa, &qb) < 0.0)
                            .then(|| (o.segment_entry(&qa, &qb).unwrap_or(0.0), i))
                    })
                    .collect();
                exact.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
                exact.into_iter().map(|(_, i)| i).collect()
            }
        };
        // A sweep through the target is no edge: the target is fetched, never relocated
        // (the path can end at it instead).
        (!cut.contains(&self.scene.target())).then_some(cut)
    }

    /// The cheapest path from `home` to the target, as nodes and the objects cut on the way
    /// to each: cost (hops, length), a hop per kept object entered (none for the places of
    /// `gone` ones) and, with [`Edges::Through`], a hop per kept object an edge's sweep cuts
    /// (with [`Edges::Free`] such edges do not exist). The relocations it implies, in order.
    ///
    /// # Errors
    /// [`Error::SearchLimit`] past [`MAX_RELAXATIONS`].
    fn path(&self, gone: &Removed, edges: Edges) -> Result<Option<Vec<ObjIdx>>> {
        let n = self.scene.len();
        let target = self.scene.target().index();
        // Node k < n is object k; node n is home.
        let node = |k: usize| {
            if k == n {
                Node::Home
            } else {
                Node::Object(ObjIdx(k as u32))
            }
        };
        let mut best: Vec<Option<(usize, f64)>> = vec![None; n + 1];
        let mut prev: Vec<(usize, Vec<ObjIdx>)> = vec![(usize::MAX, Vec::new()); n + 1];
        let mut done = vec![false; n + 1];
        best[n] = Some((0, 0.0));
        loop {
            let Some(u) = (0..=n)
                .filter(|&k| !done[k] && best[k].is_some())
                .min_by(|&x, &y| {
                    let (a, b) = (best[x].unwrap_or_default(), best[y].unwrap_or_default());
                    a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(x.cmp(&y))
                })
            else {
                return Ok(None);
            };
            self.charge(n + 1)?;
            done[u] = true;
            if u == target {
                break;
            }
            let (hops, len) = best[u].unwrap_or_default();
            let pu = self.position(node(u));
            for v in (0..n).filter(|&v| !done[v]) {
                let hop = usize::from(!gone.contains_index(v));
                let step = len + (self.scene.centre(ObjIdx(v as u32)) - pu).norm();
                let better = |c: (usize, f64)| {
                    best[v].is_none_or(|b| c.0 < b.0 || (c.0 == b.0 && c.1 < b.1))
                };
                if !better((hops + hop, step)) {
                    continue;
                }
                let reach = (self.scene.centre(ObjIdx(v as u32)) - pu).norm() / self.radius;
                self.charge(SWEEP_COST + reach as usize)?;
                match self.cuts(node(u), node(v), gone) {
                    Some(cut) if cut.is_empty() || edges == Edges::Through => {
                        let cand = (hops + hop + cut.len(), step);
                        if better(cand) {
                            best[v] = Some(cand);
                            prev[v] = (u, cut);
                        }
                    }
                    _ => {}
                }
            }
        }
        // Walk back, collecting each node's cuts and the node itself, then reverse.
        let mut order = Vec::new();
        let mut k = target;
        while k != n {
            let (p, cut) = &prev[k];
            if k != target && !gone.contains_index(k) {
                order.push(ObjIdx(k as u32));
            }
            order.extend(cut.iter().rev());
            k = *p;
        }
        order.reverse();
        Ok(Some(order))
    }
}

impl Planner for Resilient {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Resilient
    }

    /// Relocations are the first objects of the successive minimum-hop paths (see the
    /// module doc), in order. The path visits `home`, the relocated centroids in order and
    /// the target's centroid (straight legs, as in the paper's experiment); its clearance is
    /// the one the first leg keeps from the kept objects, capped at the option's.
    ///
    /// # Errors
    /// [`Error::Unroutable`] when no swept-disc path from `home` reaches the target even
    /// as objects are relocated (walls in the way).
    fn plan_with(&self, scene: &Scene, opts: &PlanOptions) -> Result<Plan> {
        crate::plan::ensure_freeable(scene)?;
        self.plan_freeable(scene, opts)
    }
}

/// [`Resilient`]'s plan of a scene with boxes or polygons (see the module doc), its target
/// freeable (the caller checked), the path's clearance measured on the real shapes.
///
/// # Errors
/// As [`Resilient`]'s.
pub(crate) fn plan_swept_shapes(
    resilient: &Resilient,
    scene: &Scene,
    opts: &PlanOptions,
) -> Result<Plan> {
    resilient.plan_freeable(scene, opts)
}

impl Resilient {
    /// The plan of a scene whose target can be freed. On a scene with shapes the sweeps
    /// leave relocated objects' places from their centres ([`Places::Centre`]), and where
    /// that finds no way at all from their footprints, as on discs.
    fn plan_freeable(&self, scene: &Scene, opts: &PlanOptions) -> Result<Plan> {
        let relocations = if scene.has_shapes() {
            match self.relocations(scene, Places::Centre) {
                Err(Error::Unroutable(_)) => self.relocations(scene, Places::Footprint),
                done => done,
            }
        } else {
            self.relocations(scene, Places::Footprint)
        }?;
        let target = scene.target();
        let mut path = vec![scene.home()];
        path.extend(relocations.iter().map(|&o| scene.centre(o)));
        path.push(scene.centre(target));
        let mut kept_gone: Removed = relocations.iter().copied().collect();
        kept_gone.insert(target);
        let clearance = first_leg_clearance(scene, &kept_gone, path[0], path[1]);
        Ok(Plan::new(
            PlannerKind::Resilient,
            relocations,
            path,
            clearance.min(opts.clearance),
        ))
    }

    /// The relocations: the first object of each successive minimum-hop path.
    fn relocations(&self, scene: &Scene, places: Places) -> Result<Vec<ObjIdx>> {
        let swept = self.swept.cspace(scene);
        let mut gone = Removed::with_capacity(scene.len());
        let mut relocations = Vec::new();
        // Nam et al.'s graph (free edges only) while it connects; where it does not (a
        // disc that fits no gap), edges through kept objects, each cut object a hop; where
        // even those find no way past the walls (a swept disc wider than a gap the gripper
        // fits), walls that keep only the gripper's radius, as in every other planner's
        // C-space.
        let mut graph = SweptGraph::new(scene, &swept, WallMargin::Disc, places);
        let edges = if graph.path(&gone, Edges::Free)?.is_some() {
            Edges::Free
        } else {
            Edges::Through
        };
        if edges == Edges::Through && graph.path(&gone, Edges::Through)?.is_none() {
            graph = SweptGraph::new(scene, &swept, WallMargin::Gripper, places);
        }
        loop {
            let order = graph
                .path(&gone, edges)?
                .ok_or_else(|| Error::Unroutable(scene.id(scene.target()).into()))?;
            match order.first() {
                Some(&i) => {
                    relocations.push(i);
                    gone.insert(i);
                }
                None => return Ok(relocations),
            }
        }
    }
}

/// The clearance segment `a → b` keeps from the kept objects (not in `gone`), each
/// dilated by the gripper (its real outline on a scene with shapes).
fn first_leg_clearance(scene: &Scene, gone: &Removed, a: Point2<f64>, b: Point2<f64>) -> f64 {
    if !scene.has_shapes() {
        return segment_clearance(&CSpace::new(scene), gone, a, b);
    }
    (scene.indices())
        .filter(|&k| !gone.contains(k))
        .map(|k| {
            CObstacle::of_object(scene.centre(k), scene.outline(k), scene.gripper_radius())
                .segment_gap(&a, &b)
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A thin box standing beside the gripper's straight way to the target: its bounding
    /// disc would be cut by the sweep, the box is not, so the target is fetched at once;
    /// the same scene with the box as its bounding disc relocates it.
    #[test]
    fn the_sweep_meets_a_box_as_it_is_not_its_bounding_disc() {
        let scene = |object: &str| {
            Scene::from_json(&format!(
                r#"{{ "name": "beside", "table": {{ "width": 0.3, "depth": 0.3, "open": ["bottom"] }},
                     "gripper": {{ "radius": 0.02, "home": [0.15, -0.03] }},
                     "objects": [
                       {{ "id": "t", "pos": [0.15, 0.25], "radius": 0.02, "target": true }},
                       {{ "id": "b", "pos": [0.18, 0.12], {object} }} ] }}"#
            ))
            .unwrap()
        };
        let boxed =
            scene(r#""shape": { "box": { "size": [0.12, 0.004], "angle": 1.5707963267948966 } }"#);
        assert!(boxed.has_shapes());
        let plan = PlannerKind::Resilient.plan(&boxed).unwrap();
        assert!(plan.relocations.is_empty(), "{plan:?}");
        assert!(plan.check(&boxed).feasible());
        let r = boxed.radius(ObjIdx(1));
        let disc = scene(&format!(r#""radius": {r}"#));
        let plan = PlannerKind::Resilient.plan(&disc).unwrap();
        assert_eq!(plan.relocations, [ObjIdx(1)]);
    }

    #[test]
    fn the_largest_object_disc_finds_no_way_through_dense_clutter() {
        let s = Scene::from_path(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenes/gen-s1-n9.json"
        ))
        .unwrap();
        let gone = Removed::NONE;
        let wide = SweptRadius::LargestObject.cspace(&s);
        assert_eq!(
            SweptGraph::new(&s, &wide, WallMargin::Disc, Places::Footprint)
                .path(&gone, Edges::Free)
                .unwrap(),
            None
        );
        // Through kept objects it still plans (the fallback).
        let planned = Resilient {
            swept: SweptRadius::LargestObject,
        }
        .plan(&s)
        .unwrap();
        assert!(planned.check(&s).feasible());
        let narrow = SweptRadius::Gripper.cspace(&s);
        assert!(
            SweptGraph::new(&s, &narrow, WallMargin::Disc, Places::Footprint)
                .path(&gone, Edges::Free)
                .unwrap()
                .is_some()
        );
        let plan = Resilient::default().plan(&s).unwrap();
        assert!(!plan.relocations.is_empty());
        assert!(plan.check(&s).feasible());
    }
}
