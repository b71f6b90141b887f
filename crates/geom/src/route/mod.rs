//! The free-space router: a shortest collision-free path for the gripper point from a start
//! point (normally `home`) to contact with one C-space disc.
//!
//! Obstacles are the open interiors of the kept C-space discs (inside and beyond the table)
//! and the walls grown by the C-space's dilation ([`crate::walls::WallSpace`]: on the table the
//! band along each closed side, beyond it the grown wall box, whose corners are point nodes
//! a path round a wall's end wraps). Outside the table the gripper may go anywhere else
//! (the arm can reach round a shelf, so every open side can be reached from `home`), but it
//! must *touch* the goal in the free box or beyond an open side: an object is never grasped
//! through a wall, and the edge that arrives at the contact must lie there too.
//! The shortest path among discs is made of straight segments tangent to discs and arcs
//! along disc boundaries, so it is found exactly by Dijkstra on the *tangent graph*: nodes
//! are the start, wall ends, the goal circle's free-arc ends, and tangent points (bitangents
//! between discs, tangents from point nodes, and tangents from the goal's centre, which give
//! the final segments that meet the goal radially); edges are collision-free tangent
//! segments, free arcs between consecutive nodes on a disc, and radial segments onto the goal.
//!
//! Only obstacles that can meet a path of length ≤ `U` matter (they lie in an ellipse with
//! foci at the start and the goal centre); `U` starts at 1.5× the straight distance and grows
//! until the path found is no longer than `U`, which makes the answer exact and keeps the
//! work local in large scenes.
//!
//! The search is A*. Its heuristic is the straight distance to the goal, or, in a world of
//! at least [`CORE_FROM`] discs, the distance round a *core* (`core.rs`): the largest disc
//! round the target's centre that touches no obstacle the search sees, which no path can
//! enter. Where the route must go round the clutter the target sits in, that bound is much
//! nearer the truth, so far fewer states are settled; it is consistent, so the route is as
//! short as without it.
//!
//! The returned polyline replaces each arc by its circumscribed polygon (tangent to the
//! circle at both ends and at every ≤ 5° step), so it never cuts into the disc it wraps;
//! it may come within `r·(1/cos 2.5° − 1) ≈ 0.001·r` of a neighbouring disc (or a grown
//! wall) that nearly touches that arc. `length` is the exact length of the geodesic (arcs as arcs).

use crate::cspace::{CSpace, Disc};
use crate::delaunay::DelaunayGraph;
use crate::reach::{reachability, Reachability};
use crate::removed::Removed;
use crate::scene::Side;
use crate::tol::ROUTE_BOUND_SLACK;
use crate::walls::Aabb;
use crate::ObjIdx;
use nalgebra::Point2;
use std::cell::OnceCell;

mod blocks;
mod core;
mod enclosure;
mod geometry;
mod search;
mod world;

use self::core::Core;
use enclosure::Enclosure;
use search::{Outcome, Search};
use world::World;

/// The clearance margins to try, largest first: `max`, half, a quarter, none. A router
/// that must keep a margin from the kept objects grows them by each in turn and keeps the
/// first that admits a path.
pub fn clearance_ladder(max: f64) -> [f64; 4] {
    [max, max / 2.0, max / 4.0, 0.0]
}

/// A collision-free path from the start point to contact with the goal disc.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Polyline from the start to the contact point (arcs as circumscribed polygons).
    pub points: Vec<Point2<f64>>,
    /// Exact length of the shortest path (arcs measured as arcs).
    pub length: f64,
    /// Where the path touches the goal.
    pub contact: Point2<f64>,
}

/// Shortest collision-free path from `start` to contact with disc `goal`, with the discs
/// flagged in `removed` taken away. `None` when the goal cannot be touched (or `start` is
/// inside a kept disc).
///
/// Computes the reachability of `cs` with `removed` first; use [`route_to_disc_in`] when
/// it is at hand.
pub fn route_to_disc(
    cs: &CSpace,
    removed: &Removed,
    start: Point2<f64>,
    goal: ObjIdx,
) -> Option<Route> {
    route_to_disc_in(cs, removed, &reachability(cs, removed), start, goal)
}

/// [`route_to_disc`] with the reachability of `cs` under `removed` given.
///
/// Only discs that can meet the free space the path runs in are obstacles: the reachable
/// ones and those poking out past a side of the table (a path round the outside may meet
/// them). Any other disc lies behind reachable discs, so a segment that would enter it has
/// entered one of those first; leaving it out changes nothing and keeps dense scenes fast.
///
/// `reach` must be the reachability of `cs` with exactly `removed` taken away, and `start`
/// must lie outside the table (like `home`) or in the free space reachable from it.
pub fn route_to_disc_in(
    cs: &CSpace,
    removed: &Removed,
    reach: &Reachability,
    start: Point2<f64>,
    goal: ObjIdx,
) -> Option<Route> {
    route_in(cs, removed, reach, start, goal, anchor_of(cs, removed))
}

/// [`route_to_disc_in`] with the search's core round `anchor` ([`Core`]: the centre of a
/// disc of `cs` that is kept, or of a kept disc of a C-space whose exposed discs `cs`
/// holds grown, as the clearance ladder's rungs do).
fn route_in(
    cs: &CSpace,
    removed: &Removed,
    reach: &Reachability,
    start: Point2<f64>,
    goal: ObjIdx,
    anchor: Option<Point2<f64>>,
) -> Option<Route> {
    let b = cs.bounds();
    let relevant =
        |i: usize, d: &Disc| reach.is_reachable(ObjIdx(i as u32)) || pokes_past_a_side(&b, d);
    route_among(cs, removed, start, goal, anchor, relevant)
}

/// Searches among at least this many discs measure their heuristic round a core
/// ([`Core`]). A route that wraps a large clutter does much less with it: the first leg on
/// the ring of 10⁵ objects (`ring_scaled`, 1,492 discs) runs 250 M instructions in the
/// search against 359 M. In the small worlds of smaller rings (123 to 463 discs, N = 10³ to
/// 5·10⁴) the straight distance is nearly as good: with the core the search ran between
/// 12 % fewer and 6 % more instructions. Below the threshold a route is found exactly as
/// before the core existed.
const CORE_FROM: usize = 1024;

/// The centre of `cs`'s target where it is kept: the anchor of a search's core.
fn anchor_of(cs: &CSpace, removed: &Removed) -> Option<Point2<f64>> {
    let t = cs.target();
    (!removed.contains(t)).then(|| cs.disc(t).c)
}

/// The shortest path from `start` to contact with `goal` keeping the largest clearance of
/// [`clearance_ladder`]`(max)` (the kept discs other than `goal` grown by it) that admits
/// one, and that clearance; the `removed` discs gone. `reach` is the reachability of `cs`
/// under `removed`.
///
/// Each rung decides on the discs that matter only: growing discs only shrinks the free
/// space, and a point of it on a grown circle is within the growth of the smaller circle
/// with nothing else nearer, so a disc the gripper cannot touch in `cs` cannot be touched
/// grown either, and the first grown disc a path from outside meets is a touchable one.
/// Leaving the hidden discs out (those `reach` cannot touch that do not poke past a side)
/// therefore changes neither the grown reachability of the rest nor any route; a rung
/// costs a reachability of the exposed discs (the frontier: about √N of N in clutter), and
/// a rung whose goal is not reachable costs no search.
///
/// `graph`, where given, is the Delaunay graph of `cs`'s disc centres (in index order): a
/// rung whose goal it shows walled in by the grown discs is passed without its
/// reachability (`enclosure.rs`), and the answer is the same.
pub fn route_with_clearance(
    cs: &CSpace,
    removed: &Removed,
    reach: &Reachability,
    start: Point2<f64>,
    goal: ObjIdx,
    max: f64,
    graph: Option<&DelaunayGraph>,
) -> Option<(Route, f64)> {
    if !reach.is_reachable(goal) {
        return None;
    }
    let anchor = anchor_of(cs, removed);
    clearance_ladder(max).into_iter().find_map(|c| {
        if c <= 0.0 {
            return route_to_disc_in(cs, removed, reach, start, goal).map(|r| (r, c));
        }
        if graph.is_some_and(|g| Enclosure::proves(cs, removed, g, goal, c)) {
            return None;
        }
        let (grown, local_goal, grown_reach) = rung_reachability(cs, removed, reach, goal, c);
        grown_reach
            .is_reachable(local_goal)
            .then(|| {
                route_in(
                    &grown,
                    &Removed::NONE,
                    &grown_reach,
                    start,
                    local_goal,
                    anchor,
                )
            })
            .flatten()
            .map(|r| (r, c))
    })
}

/// A clearance rung's world: the exposed discs of `cs` (kept, and reachable under `reach`
/// or reaching past a side) but `goal` grown by `c`, `goal`'s index in it, and its
/// reachability.
fn rung_reachability(
    cs: &CSpace,
    removed: &Removed,
    reach: &Reachability,
    goal: ObjIdx,
    c: f64,
) -> (CSpace, ObjIdx, Reachability) {
    let b = cs.bounds();
    let (grown, local_goal) = cs.grown_subset(c, goal, |k, grown| {
        let exposed = reach.is_reachable(ObjIdx(k as u32)) || pokes_past_a_side(&b, grown);
        !removed.contains_index(k) && exposed
    });
    let grown_reach = reachability(&grown, &Removed::NONE);
    (grown, local_goal, grown_reach)
}

/// Whether disc `d` reaches past a side of the free box `b`: a path round the outside of
/// the table may meet it, whatever reachability says.
fn pokes_past_a_side(b: &Aabb, d: &Disc) -> bool {
    Side::ALL.iter().any(|&s| b.inside_distance(s, &d.c) < d.r)
}

/// [`route_to_disc`] from any point of free space: every kept disc is an obstacle (no
/// reachability filter), so `start` may lie on the table, in a pocket cut off from the open
/// sides, or anywhere outside the kept discs, and the goal may be any disc (on the table or
/// beyond it). `None` when no path touches the goal or `start` is inside a kept disc.
/// Slower than [`route_to_disc_in`] in dense scenes, where most discs are hidden behind
/// others.
pub fn route_from(
    cs: &CSpace,
    removed: &Removed,
    start: Point2<f64>,
    goal: ObjIdx,
) -> Option<Route> {
    route_among(cs, removed, start, goal, anchor_of(cs, removed), |_, _| {
        true
    })
}

/// The ellipse-bounded search with the discs for which `relevant` holds as obstacles.
fn route_among(
    cs: &CSpace,
    removed: &Removed,
    start: Point2<f64>,
    goal: ObjIdx,
    anchor: Option<Point2<f64>>,
    relevant: impl Fn(usize, &Disc) -> bool,
) -> Option<Route> {
    route_among_from(cs, removed, start, goal, anchor, relevant, CORE_FROM)
}

/// [`route_among`], with a core from worlds of `core_from` discs on (the tests force it).
fn route_among_from(
    cs: &CSpace,
    removed: &Removed,
    start: Point2<f64>,
    goal: ObjIdx,
    anchor: Option<Point2<f64>>,
    relevant: impl Fn(usize, &Disc) -> bool,
    core_from: usize,
) -> Option<Route> {
    let goal_disc = cs.disc(goal);
    let is_kept = |i: usize| !removed.contains_index(i);
    if cs
        .discs()
        .iter()
        .enumerate()
        .any(|(i, d)| is_kept(i) && d.contains_strictly(&start))
    {
        return None;
    }
    // Found once, for the first world large enough to use it.
    let core = OnceCell::new();
    let straight = ((start - goal_disc.c).norm() - goal_disc.r).max(0.0);
    let mut bound = 1.5 * straight + 4.0 * goal_disc.r + ROUTE_BOUND_SLACK;
    loop {
        let mut discs: Vec<(u32, Disc)> = Vec::new();
        let mut all = true;
        for (i, d) in cs.discs().iter().enumerate() {
            if i == goal.index() || !is_kept(i) || !relevant(i, d) {
                continue;
            }
            if (d.c - start).norm() + (d.c - goal_disc.c).norm() - 2.0 * d.r <= bound + goal_disc.r
            {
                discs.push((i as u32, *d));
            } else {
                all = false;
            }
        }
        // Any path of length ≤ bound stays in the ellipse, so it meets only the discs kept
        // here; with every disc included, the search runs unbounded. A search that runs
        // out without the bound cutting anything proves there is no path even among these
        // discs, hence none among all of them (a start in a closed pocket stops here).
        let limit = if all { f64::INFINITY } else { bound };
        let core = (discs.len() >= core_from)
            .then(|| {
                *core.get_or_init(|| {
                    let obstacle =
                        |i, d: &Disc| i == goal.index() || (is_kept(i) && relevant(i, d));
                    anchor.and_then(|o| Core::round_in(cs, o, obstacle))
                })
            })
            .flatten();
        let world = World::new(cs, discs, (goal.0, goal_disc), core);
        match Search::new(&world, start, limit).run() {
            Outcome::Found(r) => return Some(r),
            Outcome::Unreachable => return None,
            Outcome::BeyondLimit if all => return None,
            Outcome::BeyondLimit => bound *= 2.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::route::geometry::unit;
    use crate::scene::OpenSides;
    use std::f64::consts::TAU;

    fn cs(discs: Vec<Disc>, open: OpenSides) -> CSpace {
        CSpace::from_parts(
            discs,
            crate::walls::WallSpace::for_point(crate::Aabb::table(1.0, 1.0), open),
            ObjIdx(0),
        )
    }

    /// With a core or without, a route is as long (the heuristic changes the order of
    /// the search, not its answer): generated clutter, a removed set or none, routes from
    /// `home` to reachable discs.
    #[test]
    fn a_core_changes_no_route_length() {
        let (mut compared, mut cores) = (0, 0);
        for (seed, n) in [(1u64, 300usize), (2, 600), (3, 1200)] {
            let scene = crate::Scene::new(
                crate::generate(&crate::GenParams::ring_scaled(seed, n)).unwrap(),
            )
            .unwrap();
            let cs = CSpace::new(&scene);
            let some: Removed = (0..n as u32)
                .step_by(11)
                .map(ObjIdx)
                .filter(|&k| k != cs.target())
                .collect();
            for removed in [Removed::NONE, some] {
                let reach = reachability(&cs, &removed);
                let b = cs.bounds();
                let relevant = |i: usize, d: &Disc| {
                    reach.is_reachable(ObjIdx(i as u32)) || pokes_past_a_side(&b, d)
                };
                let anchor = anchor_of(&cs, &removed);
                let kept_relevant = |i, d: &Disc| !removed.contains_index(i) && relevant(i, d);
                let core = anchor.and_then(|o| Core::round_in(&cs, o, kept_relevant));
                cores += usize::from(core.is_some());
                for goal in reach.reachable().into_iter().step_by(5) {
                    let route = |core_from| {
                        route_among_from(
                            &cs,
                            &removed,
                            scene.home(),
                            goal,
                            anchor,
                            relevant,
                            core_from,
                        )
                    };
                    let (plain, cored) = (route(usize::MAX).unwrap(), route(0).unwrap());
                    let tol = 1e-9 * (1.0 + plain.length);
                    assert!(
                        (plain.length - cored.length).abs() <= tol,
                        "seed {seed} goal {goal:?}: {} against {} with a core",
                        plain.length,
                        cored.length
                    );
                    compared += 1;
                }
            }
        }
        assert!(
            compared > 100 && cores == 6,
            "{compared} routes, {cores} cores"
        );
    }

    #[test]
    fn straight_when_nothing_blocks() {
        let c = cs(
            vec![Disc {
                c: Point2::new(0.5, 0.5),
                r: 0.1,
            }],
            OpenSides::only(Side::Bottom),
        );
        let r = route_to_disc(&c, &Removed::NONE, Point2::new(0.5, -0.1), ObjIdx(0)).unwrap();
        assert!((r.length - 0.5).abs() < 1e-12);
        assert_eq!(r.points.len(), 2);
        assert!((r.contact - Point2::new(0.5, 0.4)).norm() < 1e-12);
    }

    #[test]
    fn wraps_around_a_blocking_disc() {
        // Goal at (0.5, 0.8), blocker at (0.5, 0.4) straight in the way.
        let c = cs(
            vec![
                Disc {
                    c: Point2::new(0.5, 0.8),
                    r: 0.05,
                },
                Disc {
                    c: Point2::new(0.5, 0.4),
                    r: 0.1,
                },
            ],
            OpenSides::only(Side::Bottom),
        );
        let r = route_to_disc(&c, &Removed::NONE, Point2::new(0.5, -0.1), ObjIdx(0)).unwrap();
        let straight = 0.9 - 0.05;
        assert!(r.length > straight);
        assert!(r.length < straight + 0.05);
        for w in r.points.windows(2) {
            assert!(
                c.discs()[1].segment_entry(&w[0], &w[1]).is_none(),
                "path cuts the blocker"
            );
            assert!(
                c.discs()[0].segment_entry(&w[0], &w[1]).is_none(),
                "path cuts the goal"
            );
        }
        // Removing the blocker gives the straight path back.
        let r2 = route_to_disc(
            &c,
            &Removed::NONE.with(ObjIdx(1)),
            Point2::new(0.5, -0.1),
            ObjIdx(0),
        )
        .unwrap();
        assert!((r2.length - straight).abs() < 1e-12);
    }

    #[test]
    fn walls_block_and_their_ends_are_wrapped() {
        // Home beyond the (open) left side; the bottom is a wall, so the path must enter from
        // the left rather than from below.
        let c = cs(
            vec![Disc {
                c: Point2::new(0.5, 0.1),
                r: 0.05,
            }],
            OpenSides::only(Side::Left),
        );
        let r = route_to_disc(&c, &Removed::NONE, Point2::new(-0.1, -0.1), ObjIdx(0)).unwrap();
        for w in r.points.windows(2) {
            assert!(
                !(w[0].y < 0.0 && w[1].y > 0.0 && w[0].x > 0.0),
                "crossed the bottom wall"
            );
        }
        assert!(
            r.points
                .iter()
                .any(|p| (p - Point2::new(0.0, 0.0)).norm() < 1e-12),
            "wraps the wall end at (0,0)"
        );
    }

    #[test]
    fn a_start_inside_a_kept_disc_has_no_route() {
        let c = cs(
            vec![
                Disc {
                    c: Point2::new(0.2, 0.5),
                    r: 0.05,
                },
                Disc {
                    c: Point2::new(0.6, 0.5),
                    r: 0.1,
                },
            ],
            OpenSides::only(Side::Bottom),
        );
        let inside = Point2::new(0.62, 0.5);
        assert!(route_from(&c, &Removed::NONE, inside, ObjIdx(0)).is_none());
        let without = Removed::NONE.with(ObjIdx(1));
        let r = route_from(&c, &without, inside, ObjIdx(0)).expect("free once removed");
        assert!((r.length - (0.42 - 0.05)).abs() < 1e-12);
    }

    #[test]
    fn enclosed_goal_has_no_route() {
        let mut discs = vec![Disc {
            c: Point2::new(0.5, 0.5),
            r: 0.04,
        }];
        for k in 0..8 {
            let a = k as f64 * TAU / 8.0;
            discs.push(Disc {
                c: Point2::new(0.5, 0.5) + unit(a) * 0.1,
                r: 0.045,
            });
        }
        let c = cs(discs, OpenSides::only(Side::Bottom));
        assert!(route_to_disc(&c, &Removed::NONE, Point2::new(0.5, -0.1), ObjIdx(0)).is_none());
        let removed = Removed::NONE.with(ObjIdx(6)); // the ring disc straight below the target
        assert!(route_to_disc(&c, &removed, Point2::new(0.5, -0.1), ObjIdx(0)).is_some());
    }
}
