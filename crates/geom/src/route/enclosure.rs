//! A cheap proof that a clearance rung cannot reach its goal: the goal enclosed by grown
//! discs, found by flooding the Delaunay triangles round it.
//!
//! A rung of the clearance ladder (`route_with_clearance`) asks whether the goal can be
//! touched with the other exposed discs grown by `c`; answering costs a reachability of the
//! exposed discs. Where the answer is no, it is often because grown neighbours overlap all
//! round the goal, and a few triangles show it: start from the triangles of the Delaunay
//! graph of the centres round the goal and cross every edge that is not a *barrier*, an
//! edge whose two discs (neither the goal, neither removed) overlap by at least
//! [`ENCLOSURE_MARGIN`] once grown — the segment between their centres then lies inside
//! their union — and that keeps that margin from the goal's circle. If the flood never
//! crosses into the outer face, the flooded triangles make a region whose boundary is all
//! barriers; the goal's circle lies inside it (no barrier meets it), and every way out
//! crosses a barrier. The region lies within the hull of the centres; where none of its
//! corners is on or past an open side's line, nothing there counts as outside either, so the
//! goal cannot be touched: the rung's reachability would say so. The flood proves nothing
//! otherwise (an enclosure through a wall, or by discs that are not Delaunay neighbours),
//! and the rung decides as before; either way the answer is the rung's.
//!
//! Growing the hidden discs too (the rung leaves them out) changes nothing: the rung's
//! doc says why leaving them out changes no reachability, and the same argument keeps
//! them in. The proof is checked against the rung itself on generated scenes (the tests).

use crate::cspace::CSpace;
use crate::delaunay::DelaunayGraph;
use crate::removed::Removed;
use crate::scene::Side;
use crate::tol::ENCLOSURE_MARGIN;
use crate::ObjIdx;
use nalgebra::Point2;

/// The most triangles a flood visits before it gives up (proving nothing). The enclosures
/// of the generated ring scenes take 6 to 40.
const MAX_TRIANGLES: usize = 128;

/// A triangle as its corners counter-clockwise, the smallest index first.
type Triangle = [u32; 3];

/// The flood round one goal at one clearance.
pub(super) struct Enclosure<'a> {
    cs: &'a CSpace,
    removed: &'a Removed,
    graph: &'a DelaunayGraph,
    goal: ObjIdx,
    /// How much each disc but the goal grows.
    grown: f64,
}

impl<'a> Enclosure<'a> {
    /// Whether the goal of `cs` (`graph` is the Delaunay graph of its disc centres, in
    /// index order) is provably enclosed with the kept discs other than `goal` grown by `c`
    /// (see the module doc). `false` proves nothing.
    pub(super) fn proves(
        cs: &'a CSpace,
        removed: &'a Removed,
        graph: &'a DelaunayGraph,
        goal: ObjIdx,
        c: f64,
    ) -> bool {
        debug_assert_eq!(graph.len(), cs.len(), "the graph of another point set");
        let flood = Enclosure {
            cs,
            removed,
            graph,
            goal,
            grown: c,
        };
        flood
            .triangles_round_goal()
            .is_some_and(|t| flood.stays_in(t))
    }

    /// The triangles that have the goal as a corner; `None` when the goal is on the hull.
    fn triangles_round_goal(&self) -> Option<Vec<Triangle>> {
        let g = self.goal;
        let mut round = Vec::new();
        for b in self.graph.neighbours(g) {
            let x = self.face_left(g.0, b.0)?;
            let t = canonical([g.0, b.0, x]);
            if !round.contains(&t) {
                round.push(t);
            }
        }
        (!round.is_empty()).then_some(round)
    }

    /// Flood from `seeds` across every edge but the barriers: whether it stays off the outer
    /// face and off the open sides, within [`MAX_TRIANGLES`].
    fn stays_in(&self, seeds: Vec<Triangle>) -> bool {
        if !seeds.iter().all(|t| self.corners_inside(t)) {
            return false;
        }
        let mut seen = seeds.clone();
        let mut todo = seeds;
        while let Some([a, b, x]) = todo.pop() {
            for (u, v) in [(a, b), (b, x), (x, a)] {
                if self.is_barrier(u, v) {
                    continue;
                }
                // The triangle on the other side of `u → v`.
                let Some(w) = self.face_left(v, u) else {
                    return false;
                };
                let t = canonical([v, u, w]);
                if seen.contains(&t) {
                    continue;
                }
                if seen.len() == MAX_TRIANGLES || !self.corners_inside(&t) {
                    return false;
                }
                seen.push(t);
                todo.push(t);
            }
        }
        true
    }

    /// Whether no way crosses the edge `u`–`v`: neither is the goal or removed, the two
    /// grown discs overlap by [`ENCLOSURE_MARGIN`], and the segment keeps that margin from
    /// the goal's circle.
    fn is_barrier(&self, u: u32, v: u32) -> bool {
        let g = self.goal.0;
        if u == g || v == g || self.removed.contains_index(u as usize) {
            return false;
        }
        if self.removed.contains_index(v as usize) {
            return false;
        }
        let (du, dv) = (self.cs.disc(ObjIdx(u)), self.cs.disc(ObjIdx(v)));
        let reach = du.r + dv.r + 2.0 * self.grown - ENCLOSURE_MARGIN;
        if (dv.c - du.c).norm() >= reach {
            return false;
        }
        let goal = self.cs.disc(self.goal);
        distance_to_segment(&goal.c, &du.c, &dv.c) >= goal.r + ENCLOSURE_MARGIN
    }

    /// Whether every corner of `t` lies strictly inside each open side's line (a region
    /// with corners there may reach beyond it, where the gripper comes from).
    fn corners_inside(&self, t: &Triangle) -> bool {
        let b = self.cs.bounds();
        t.iter().all(|&i| {
            let c = self.cs.disc(ObjIdx(i)).c;
            Side::ALL
                .iter()
                .all(|&s| !self.cs.is_open(s) || b.inside_distance(s, &c) > 0.0)
        })
    }

    /// [`DelaunayGraph::face_left`] on the centres of `cs`.
    fn face_left(&self, a: u32, b: u32) -> Option<u32> {
        let cs = self.cs;
        self.graph
            .face_left(|i| cs.disc(ObjIdx(i as u32)).c, ObjIdx(a), ObjIdx(b))
            .map(|x| x.0)
    }
}

/// `t` (counter-clockwise) rotated so that its smallest index comes first: one name per
/// triangle.
fn canonical(t: Triangle) -> Triangle {
    let k = (0..3).min_by_key(|&k| t[k]).expect("three corners");
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

/// The distance from `p` to the segment `a`–`b`.
fn distance_to_segment(p: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).norm()
}

#[cfg(test)]
mod tests {
    use super::super::rung_reachability;
    use super::*;
    use crate::reach::reachability;
    use crate::{generate, GenParams, Scene};

    /// Wherever the flood proves a goal enclosed, the rung itself (its grown reachability)
    /// cannot reach it: every reachable disc of generated ring and paper scenes as the goal,
    /// with nothing and with every seventh disc removed, at clearances from 1 mm to 2 cm.
    #[test]
    fn an_enclosure_proof_is_never_wrong() {
        let (mut proved, mut unreachable, mut rungs) = (0, 0, 0);
        let scenes = [
            GenParams::ring_scaled(1, 100),
            GenParams::ring_scaled(2, 300),
            GenParams::ring_scaled(3, 600),
            GenParams::paper(4, 30),
            GenParams::paper(5, 100),
        ];
        for params in scenes {
            let scene = Scene::new(generate(&params).unwrap()).unwrap();
            let cs = CSpace::new(&scene);
            let points: Vec<Point2<f64>> = cs.discs().iter().map(|d| d.c).collect();
            let graph = DelaunayGraph::new(&points);
            let some: Removed = (0..cs.len() as u32)
                .step_by(7)
                .map(ObjIdx)
                .filter(|&k| k != cs.target())
                .collect();
            for removed in [Removed::NONE, some] {
                let reach = reachability(&cs, &removed);
                for goal in reach.reachable() {
                    for c in [0.001, 0.003, 0.006, 0.012, 0.02] {
                        let proof = Enclosure::proves(&cs, &removed, &graph, goal, c);
                        let (_, local_goal, grown) =
                            rung_reachability(&cs, &removed, &reach, goal, c);
                        let reaches = grown.is_reachable(local_goal);
                        assert!(
                            !(proof && reaches),
                            "{}: goal {goal:?} at clearance {c} proved enclosed, but reachable",
                            scene.doc().name
                        );
                        rungs += 1;
                        unreachable += usize::from(!reaches);
                        proved += usize::from(proof);
                    }
                }
            }
        }
        assert!(
            proved >= 100 && unreachable >= 300,
            "only {proved} proofs of {unreachable} unreachable rungs ({rungs} rungs)"
        );
    }

    /// The triangle on the left of every edge is spade's: random points and lattices
    /// (collinear and cocircular points everywhere).
    #[test]
    fn the_face_left_of_an_edge_is_the_triangulations() {
        use spade::{DelaunayTriangulation, HasPosition, Triangulation};
        #[derive(Clone, Copy)]
        struct Site(spade::Point2<f64>, u32);
        impl HasPosition for Site {
            type Scalar = f64;
            fn position(&self) -> spade::Point2<f64> {
                self.0
            }
        }
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut unit = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut faces = 0;
        for case in 0..12 {
            let n = 30 + 40 * case;
            let points: Vec<Point2<f64>> = (0..n)
                .map(|i| match case % 3 {
                    0 => Point2::new((i % 9) as f64 * 0.1, (i / 9) as f64 * 0.1),
                    _ => Point2::new(unit(), unit()),
                })
                .collect();
            let graph = DelaunayGraph::new(&points);
            let sites = points
                .iter()
                .enumerate()
                .map(|(i, p)| Site(spade::Point2::new(p.x, p.y), i as u32));
            let t = DelaunayTriangulation::<Site>::bulk_load(sites.collect()).unwrap();
            let at = |i: usize| points[i];
            let mut inner = 0;
            for e in t.directed_edges() {
                let [a, b] = e.vertices().map(|v| ObjIdx(v.data().1));
                let expected = e.face().as_inner().map(|f| {
                    let third = f.vertices().map(|v| v.data().1);
                    ObjIdx(third.into_iter().find(|&x| x != a.0 && x != b.0).unwrap())
                });
                assert_eq!(
                    graph.face_left(at, a, b),
                    expected,
                    "case {case}: {a:?} → {b:?}"
                );
                inner += usize::from(expected.is_some());
            }
            faces += inner / 3;
        }
        assert!(faces > 2_000, "only {faces} triangles compared");
    }
}
