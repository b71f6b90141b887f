//! The free-space router: a shortest collision-free path for the gripper point from a start
//! point (normally `home`) to contact with one C-space disc.
//!
//! Obstacles are the open interiors of the kept C-space discs (inside and beyond the table)
//! and the walls (the closed sides, as segments; a corner where two walls meet is sealed).
//! Outside the table the gripper may go anywhere else (the arm can reach round a shelf, so
//! every open side can be reached from `home`), but it must *touch* the goal on the table
//! or beyond an open side: an object is never grasped through a wall, and the edge that
//! arrives at the contact must lie there too. Paths round the outside of a sealed corner
//! wrap a point 1 nm outside it.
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
//! The returned polyline replaces each arc by its circumscribed polygon (tangent to the
//! circle at both ends and at every ≤ 5° step), so it never cuts into the disc it wraps;
//! it may come within `r·(1/cos 2.5° − 1) ≈ 0.001·r` of a neighbouring disc that nearly
//! touches that arc. `length` is the exact length of the geodesic (arcs as arcs).

use crate::cspace::{CSpace, Disc, INTERIOR_TOL};
use crate::grid::SpatialGrid;
use crate::scene::Side;
use crate::ObjIdx;
use nalgebra::{Point2, Vector2};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::{PI, TAU};

/// A collision-free path from the start point to contact with the goal disc.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Polyline from the start to the contact point (arcs as circumscribed polygons).
    pub points: Vec<Point2<f64>>,
    /// Exact length of the shortest path (arcs measured as arcs).
    pub length: f64,
    /// Where the path touches the goal disc.
    pub contact: Point2<f64>,
}

const ARC_STEP: f64 = PI / 36.0;

fn unit(a: f64) -> Vector2<f64> {
    Vector2::new(a.cos(), a.sin())
}

fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

struct World<'a> {
    cs: &'a CSpace,
    /// Relevant kept discs: (scene index, disc).
    discs: Vec<(u32, Disc)>,
    grid: SpatialGrid,
    walls: Vec<(Point2<f64>, Point2<f64>)>,
    /// Corners where two walls meet (no passage through them).
    sealed: Vec<Point2<f64>>,
}

impl World<'_> {
    /// Whether the gripper may touch an object at `p`: on the table or beyond an open side.
    fn may_touch_at(&self, p: &Point2<f64>) -> bool {
        let (w, d, e) = (self.cs.width(), self.cs.depth(), 1e-12);
        let open = |s: Side| self.cs.is_open(s);
        (p.x >= -e && p.x <= w + e && p.y >= -e && p.y <= d + e)
            || (p.y <= e && open(Side::Bottom))
            || (p.y >= d - e && open(Side::Top))
            || (p.x <= e && open(Side::Left))
            || (p.x >= w - e && open(Side::Right))
    }

    /// Whether all of segment `a → b` lies where the gripper may touch (exact: the segment's
    /// pieces inside the table and beyond each open side must cover it).
    fn segment_may_touch(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        let (w, d, e) = (self.cs.width(), self.cs.depth(), 1e-12);
        let dv = b - a;
        // Interval of t in [0, 1] where lo ≤ a + t·dv (one coordinate) ≤ hi.
        let clip = |p0: f64, dp: f64, lo: f64, hi: f64| -> Option<(f64, f64)> {
            if dp.abs() < 1e-300 {
                return (p0 >= lo && p0 <= hi).then_some((0.0, 1.0));
            }
            let (t0, t1) = ((lo - p0) / dp, (hi - p0) / dp);
            let (t0, t1) = (t0.min(t1).max(0.0), t0.max(t1).min(1.0));
            (t0 <= t1).then_some((t0, t1))
        };
        let inf = f64::INFINITY;
        let mut iv: Vec<(f64, f64)> = Vec::new();
        if let (Some(x), Some(y)) = (clip(a.x, dv.x, -e, w + e), clip(a.y, dv.y, -e, d + e)) {
            if x.0.max(y.0) <= x.1.min(y.1) {
                iv.push((x.0.max(y.0), x.1.min(y.1)));
            }
        }
        let halves = [
            (Side::Bottom, clip(a.y, dv.y, -inf, e)),
            (Side::Top, clip(a.y, dv.y, d - e, inf)),
            (Side::Left, clip(a.x, dv.x, -inf, e)),
            (Side::Right, clip(a.x, dv.x, w - e, inf)),
        ];
        for (s, h) in halves {
            if let (true, Some(h)) = (self.cs.is_open(s), h) {
                iv.push(h);
            }
        }
        iv.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut reach = 0.0;
        for (t0, t1) in iv {
            if t0 > reach + 1e-12 {
                return false;
            }
            reach = f64::max(reach, t1);
        }
        reach >= 1.0 - 1e-12
    }

    fn segment_free(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        let lo = Point2::new(a.x.min(b.x), a.y.min(b.y));
        let hi = Point2::new(a.x.max(b.x), a.y.max(b.y));
        let mut free = true;
        self.grid.for_each_in_box(lo, hi, |k| {
            if free && self.discs[k].1.segment_entry(a, b).is_some() {
                free = false;
            }
        });
        if !free {
            return false;
        }
        let d = b - a;
        let len = d.norm();
        for (p, q) in &self.walls {
            // Proper crossing only: touching or running along a wall is allowed.
            let e = q - p;
            let (s1, s2) = (cross(e, a - p), cross(e, b - p));
            let (t1, t2) = (cross(d, p - a), cross(d, q - a));
            let eps = 1e-12 * (1.0 + len);
            if ((s1 > eps && s2 < -eps) || (s1 < -eps && s2 > eps))
                && ((t1 > eps && t2 < -eps) || (t1 < -eps && t2 > eps))
            {
                return false;
            }
        }
        // Nothing passes through a sealed corner into the table.
        let (w, dd) = (self.cs.width(), self.cs.depth());
        let inside =
            |p: &Point2<f64>| p.x > 1e-12 && p.x < w - 1e-12 && p.y > 1e-12 && p.y < dd - 1e-12;
        for c in &self.sealed {
            let on = |p: &Point2<f64>| (p - c).norm() < 1e-12;
            let through = len > 0.0 && {
                let t = (c - a).dot(&d) / (len * len);
                t > 1e-9 && t < 1.0 - 1e-9 && (a + d * t - c).norm() < 1e-12
            };
            if (on(a) && inside(b)) || (on(b) && inside(a)) || through {
                return false;
            }
        }
        true
    }

    /// Whether the CCW arc of local disc `j` from angle `a0` sweeping `s ≥ 0` stays out of
    /// every other disc and does not cross a wall.
    fn arc_free(&self, j: usize, a0: f64, s: f64) -> bool {
        let dj = self.discs[j].1;
        let within = |t: f64| {
            let x = (t - a0).rem_euclid(TAU);
            x > 1e-12 && x < s - 1e-12
        };
        let r = dj.r;
        let lo = Point2::new(dj.c.x - r, dj.c.y - r);
        let hi = Point2::new(dj.c.x + r, dj.c.y + r);
        let mut free = true;
        self.grid.for_each_in_box(lo, hi, |k| {
            if !free || k == j {
                return;
            }
            let dk = self.discs[k].1;
            let v = dk.c - dj.c;
            let d = v.norm();
            let rr = dk.r - INTERIOR_TOL;
            let at = |t: f64| ((dj.c + unit(t) * r) - dk.c).norm();
            let mut m = at(a0).min(at(a0 + s));
            let toward = v.y.atan2(v.x);
            if within(toward) {
                m = m.min((d - r).abs());
            }
            if m < rr {
                free = false;
            }
        });
        if !free {
            return false;
        }
        for (p, q) in &self.walls {
            let e = (q - p).normalize();
            let nrm = Vector2::new(-e.y, e.x);
            let h = nrm.dot(&(dj.c - p));
            if h.abs() >= r {
                continue;
            }
            let half = (r * r - h * h).sqrt();
            let foot = dj.c - nrm * h;
            let len = (q - p).norm();
            for sgn in [-1.0, 1.0] {
                let x = foot + e * (sgn * half);
                let t = (x - p).dot(&e);
                if t >= -1e-12 && t <= len + 1e-12 {
                    let v = x - dj.c;
                    if within(v.y.atan2(v.x)) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

#[derive(Debug, Clone, Copy)]
enum Step {
    Seg,
    /// Along local disc `disc` from angle `from` sweeping `sweep` (signed).
    Arc {
        disc: u32,
        from: f64,
        sweep: f64,
    },
}

#[derive(Debug, Clone, Copy)]
struct Node {
    p: Point2<f64>,
    /// Local disc the node lies on, with its angle there.
    on: Option<(u32, f64)>,
}

#[derive(Clone, Copy, PartialEq)]
struct Entry(f64, u32);
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Shortest collision-free path from `start` to contact with disc `goal`, with the discs
/// flagged in `removed` taken away. `None` when the goal cannot be touched (or `start` is
/// inside a kept disc).
pub fn route_to_disc(
    cs: &CSpace,
    removed: &[bool],
    start: Point2<f64>,
    goal: ObjIdx,
) -> Option<Route> {
    let g = cs.disc(goal);
    let is_kept = |i: usize| !removed.get(i).copied().unwrap_or(false);
    if cs
        .discs()
        .iter()
        .enumerate()
        .any(|(i, d)| is_kept(i) && d.contains_strictly(&start))
    {
        return None;
    }
    let straight = ((start - g.c).norm() - g.r).max(0.0);
    let mut bound = 1.5 * straight + 4.0 * g.r + 1e-3;
    loop {
        let mut discs: Vec<(u32, Disc)> = Vec::new();
        let mut all = true;
        for (i, d) in cs.discs().iter().enumerate() {
            if i == goal.index() || !is_kept(i) {
                continue;
            }
            if (d.c - start).norm() + (d.c - g.c).norm() - 2.0 * d.r <= bound + g.r {
                discs.push((i as u32, *d));
            } else {
                all = false;
            }
        }
        let found = route_within(cs, discs, start, goal);
        match found {
            Some(r) if r.length <= bound || all => return Some(r),
            Some(r) => bound = r.length.max(2.0 * bound),
            None if all => return None,
            None => bound *= 2.0,
        }
    }
}

fn route_within(
    cs: &CSpace,
    mut discs: Vec<(u32, Disc)>,
    start: Point2<f64>,
    goal: ObjIdx,
) -> Option<Route> {
    let g = cs.disc(goal);
    // The goal is an obstacle too (a path may touch it only at its end): keep it last.
    discs.push((goal.0, g));
    let gl = discs.len() - 1;
    let centres: Vec<Point2<f64>> = discs.iter().map(|d| d.1.c).collect();
    let radii: Vec<f64> = discs.iter().map(|d| d.1.r).collect();
    let grid = SpatialGrid::new(&centres, &radii);
    let mut walls = Vec::new();
    let mut sealed = Vec::new();
    let mut wall_ends: Vec<Point2<f64>> = Vec::new();
    for s in Side::ALL {
        if !cs.is_open(s) {
            let (a, b) = cs.side_segment(s);
            walls.push((a, b));
            wall_ends.push(a);
            wall_ends.push(b);
            let next = Side::ALL[(s.index() + 1) % 4];
            if !cs.is_open(next) {
                sealed.push(b);
            }
        }
    }
    wall_ends.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    wall_ends.dedup();
    // A path round the outside of a sealed corner wraps a point just outside it, so it can
    // never slip along a wall line into the table through the corner itself.
    let centre = Point2::new(cs.width() / 2.0, cs.depth() / 2.0);
    let nudge = 1e-9 * (1.0 + cs.width() + cs.depth());
    for w in wall_ends.iter_mut() {
        if sealed.iter().any(|c| c == w) {
            let out = *w - centre;
            *w += Vector2::new(out.x.signum(), out.y.signum()) * nudge;
        }
    }
    let world = World {
        cs,
        discs,
        grid,
        walls,
        sealed,
    };
    let discs = &world.discs;

    let mut nodes: Vec<Node> = vec![Node { p: start, on: None }];
    let mut edges: Vec<Vec<(u32, f64, Step)>> = vec![Vec::new()];
    let add_node = |nodes: &mut Vec<Node>, edges: &mut Vec<Vec<(u32, f64, Step)>>, n: Node| {
        nodes.push(n);
        edges.push(Vec::new());
        (nodes.len() - 1) as u32
    };
    let inside_other = |p: &Point2<f64>, skip: &[usize]| {
        discs
            .iter()
            .enumerate()
            .any(|(k, d)| !skip.contains(&k) && d.1.contains_strictly(p))
    };
    // Point nodes: wall ends outside every disc, and the ends of the goal's free arcs.
    for w in &wall_ends {
        if !inside_other(w, &[]) {
            add_node(&mut nodes, &mut edges, Node { p: *w, on: None });
        }
    }
    let mut goal_nodes: Vec<u32> = Vec::new();
    for (j, dj) in discs.iter().enumerate().take(gl) {
        let v = g.c - dj.1.c;
        let d = v.norm();
        if d >= dj.1.r + g.r || d <= (dj.1.r - g.r).abs() {
            continue;
        }
        let ca = ((d * d + dj.1.r * dj.1.r - g.r * g.r) / (2.0 * d * dj.1.r))
            .clamp(-1.0, 1.0)
            .acos();
        let th = v.y.atan2(v.x);
        for a in [th - ca, th + ca] {
            let p = dj.1.c + unit(a) * dj.1.r;
            if !inside_other(&p, &[j, gl]) && world.may_touch_at(&p) {
                let id = add_node(
                    &mut nodes,
                    &mut edges,
                    Node {
                        p,
                        on: Some((j as u32, a.rem_euclid(TAU))),
                    },
                );
                goal_nodes.push(id);
            }
        }
    }
    for (p, q) in world.walls.clone() {
        let e = (q - p).normalize();
        let nrm = Vector2::new(-e.y, e.x);
        let h = nrm.dot(&(g.c - p));
        if h.abs() < g.r {
            let half = (g.r * g.r - h * h).sqrt();
            for sgn in [-1.0, 1.0] {
                let x = g.c - nrm * h + e * (sgn * half);
                let t = (x - p).dot(&e);
                if t >= 0.0
                    && t <= (q - p).norm()
                    && !inside_other(&x, &[gl])
                    && world.may_touch_at(&x)
                {
                    let id = add_node(&mut nodes, &mut edges, Node { p: x, on: None });
                    goal_nodes.push(id);
                }
            }
        }
    }
    let npoints = nodes.len();
    let link = |edges: &mut Vec<Vec<(u32, f64, Step)>>, a: u32, b: u32, len: f64| {
        edges[a as usize].push((b, len, Step::Seg));
        edges[b as usize].push((a, len, Step::Seg));
    };
    // Point ↔ point.
    for a in 0..npoints {
        for b in a + 1..npoints {
            let (pa, pb) = (nodes[a].p, nodes[b].p);
            if world.segment_free(&pa, &pb) {
                link(&mut edges, a as u32, b as u32, (pb - pa).norm());
            }
        }
    }
    // Point → tangent points on discs (the goal excluded: radial edges dominate).
    for a in 0..npoints {
        let pa = nodes[a].p;
        for (j, dj) in discs.iter().enumerate().take(gl) {
            let v = pa - dj.1.c;
            let d = v.norm();
            if d <= dj.1.r {
                continue;
            }
            let al = (dj.1.r / d).acos();
            let th = v.y.atan2(v.x);
            for ang in [th - al, th + al] {
                let t = dj.1.c + unit(ang) * dj.1.r;
                if world.segment_free(&pa, &t) {
                    let id = add_node(
                        &mut nodes,
                        &mut edges,
                        Node {
                            p: t,
                            on: Some((j as u32, ang.rem_euclid(TAU))),
                        },
                    );
                    link(&mut edges, a as u32, id, (t - pa).norm());
                }
            }
        }
    }
    // Bitangents between non-goal discs.
    for j in 0..gl {
        for k in j + 1..gl {
            let (d1, d2) = (discs[j].1, discs[k].1);
            let v = d2.c - d1.c;
            let d = v.norm();
            let th = v.y.atan2(v.x);
            let mut cands: Vec<(f64, f64)> = Vec::new();
            if d > (d1.r - d2.r).abs() {
                let al = ((d1.r - d2.r) / d).clamp(-1.0, 1.0).acos();
                cands.push((th + al, th + al));
                cands.push((th - al, th - al));
            }
            if d > d1.r + d2.r {
                let al = ((d1.r + d2.r) / d).clamp(-1.0, 1.0).acos();
                cands.push((th + al, th + al + PI));
                cands.push((th - al, th - al + PI));
            }
            for (a1, a2) in cands {
                let p1 = d1.c + unit(a1) * d1.r;
                let p2 = d2.c + unit(a2) * d2.r;
                if world.segment_free(&p1, &p2) {
                    let n1 = add_node(
                        &mut nodes,
                        &mut edges,
                        Node {
                            p: p1,
                            on: Some((j as u32, a1.rem_euclid(TAU))),
                        },
                    );
                    let n2 = add_node(
                        &mut nodes,
                        &mut edges,
                        Node {
                            p: p2,
                            on: Some((k as u32, a2.rem_euclid(TAU))),
                        },
                    );
                    link(&mut edges, n1, n2, (p2 - p1).norm());
                }
            }
        }
    }
    // Tangent points seen from the goal centre: where a final radial segment leaves a disc.
    for (j, dj) in discs.iter().enumerate().take(gl) {
        let v = g.c - dj.1.c;
        let d = v.norm();
        if d <= dj.1.r {
            continue;
        }
        let al = (dj.1.r / d).acos();
        let th = v.y.atan2(v.x);
        for ang in [th - al, th + al] {
            let t = dj.1.c + unit(ang) * dj.1.r;
            if (t - g.c).norm() > g.r && !inside_other(&t, &[j]) {
                add_node(
                    &mut nodes,
                    &mut edges,
                    Node {
                        p: t,
                        on: Some((j as u32, ang.rem_euclid(TAU))),
                    },
                );
            }
        }
    }
    // Arcs between consecutive nodes on each disc.
    let mut per_disc: Vec<Vec<(f64, u32)>> = vec![Vec::new(); gl];
    for (id, n) in nodes.iter().enumerate() {
        if let Some((j, a)) = n.on {
            per_disc[j as usize].push((a, id as u32));
        }
    }
    for (j, list) in per_disc.iter_mut().enumerate() {
        list.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let m = list.len();
        if m < 2 {
            continue;
        }
        let r = discs[j].1.r;
        for k in 0..m {
            let (a0, n0) = list[k];
            let (a1, n1) = list[(k + 1) % m];
            let s = if k + 1 < m { a1 - a0 } else { a1 + TAU - a0 };
            if m == 2 && k == 1 && s <= 0.0 {
                continue;
            }
            if world.arc_free(j, a0, s) {
                let len = r * s;
                edges[n0 as usize].push((
                    n1,
                    len,
                    Step::Arc {
                        disc: j as u32,
                        from: a0,
                        sweep: s,
                    },
                ));
                edges[n1 as usize].push((
                    n0,
                    len,
                    Step::Arc {
                        disc: j as u32,
                        from: a0 + s,
                        sweep: -s,
                    },
                ));
            }
        }
    }
    // Dijkstra to the goal sink.
    // The goal is touched from the table or from beyond an open side, never through a wall:
    // the edge that arrives at a free-arc end of the goal must lie where touching is allowed
    // (arcs are checked at their ends and three inner points).
    let mut is_goal = vec![false; nodes.len()];
    for &id in &goal_nodes {
        is_goal[id as usize] = true;
    }
    for u in 0..nodes.len() {
        let pu = nodes[u].p;
        edges[u].retain(|&(v, _, st)| {
            if !is_goal[v as usize] {
                return true;
            }
            match st {
                Step::Seg => world.segment_may_touch(&pu, &nodes[v as usize].p),
                Step::Arc { disc, from, sweep } => {
                    let d = discs[disc as usize].1;
                    (0..=4).all(|k| {
                        world.may_touch_at(&(d.c + unit(from + sweep * k as f64 / 4.0) * d.r))
                    })
                }
            }
        });
    }
    let sink = nodes.len() as u32;
    let mut to_goal: Vec<Option<(f64, Point2<f64>)>> = vec![None; nodes.len()];
    for &id in &goal_nodes {
        to_goal[id as usize] = Some((0.0, nodes[id as usize].p));
    }
    for (id, n) in nodes.iter().enumerate() {
        if to_goal[id].is_some() {
            continue;
        }
        let v = n.p - g.c;
        let d = v.norm();
        if d <= g.r {
            continue;
        }
        let foot = g.c + v * (g.r / d);
        if world.segment_may_touch(&n.p, &foot) && world.segment_free(&n.p, &foot) {
            to_goal[id] = Some((d - g.r, foot));
        }
    }
    let mut dist = vec![f64::INFINITY; nodes.len() + 1];
    let mut prev: Vec<Option<(u32, Step)>> = vec![None; nodes.len() + 1];
    let mut heap = BinaryHeap::new();
    dist[0] = 0.0;
    heap.push(Entry(0.0, 0));
    while let Some(Entry(du, u)) = heap.pop() {
        if du > dist[u as usize] {
            continue;
        }
        if u == sink {
            break;
        }
        let mut relax = |v: u32, nd: f64, st: Step, heap: &mut BinaryHeap<Entry>| {
            if nd < dist[v as usize] {
                dist[v as usize] = nd;
                prev[v as usize] = Some((u, st));
                heap.push(Entry(nd, v));
            }
        };
        if let Some((c, _)) = to_goal[u as usize] {
            relax(sink, du + c, Step::Seg, &mut heap);
        }
        for &(v, w, st) in &edges[u as usize] {
            relax(v, du + w, st, &mut heap);
        }
    }
    if !dist[sink as usize].is_finite() {
        return None;
    }
    // Rebuild.
    let mut chain: Vec<(u32, Step)> = Vec::new();
    let mut cur = sink;
    while let Some((p, st)) = prev[cur as usize] {
        chain.push((cur, st));
        cur = p;
    }
    chain.reverse();
    let mut points = vec![start];
    let last_node = chain
        .last()
        .map(|_| prev[sink as usize].expect("sink has a predecessor").0)
        .unwrap_or(0);
    let contact = to_goal[last_node as usize]
        .expect("last node reaches the goal")
        .1;
    for (v, st) in chain {
        let target = if v == sink {
            contact
        } else {
            nodes[v as usize].p
        };
        match st {
            Step::Seg => points.push(target),
            Step::Arc { disc, from, sweep } => {
                let d = discs[disc as usize].1;
                let k = (sweep.abs() / ARC_STEP).ceil().max(1.0) as usize;
                let step = sweep / k as f64;
                let rr = d.r / (step.abs() / 2.0).cos();
                for m in 0..k {
                    points.push(d.c + unit(from + step * (m as f64 + 0.5)) * rr);
                }
                points.push(target);
            }
        }
    }
    points.dedup_by(|a, b| (*a - *b).norm() < 1e-15);
    Some(Route {
        points,
        length: dist[sink as usize],
        contact,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cs(discs: Vec<Disc>, open: [bool; 4]) -> CSpace {
        CSpace::from_parts(discs, 1.0, 1.0, open, ObjIdx(0))
    }

    #[test]
    fn straight_when_nothing_blocks() {
        let c = cs(
            vec![Disc {
                c: Point2::new(0.5, 0.5),
                r: 0.1,
            }],
            [true, false, false, false],
        );
        let r = route_to_disc(&c, &[], Point2::new(0.5, -0.1), ObjIdx(0)).unwrap();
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
            [true, false, false, false],
        );
        let r = route_to_disc(&c, &[], Point2::new(0.5, -0.1), ObjIdx(0)).unwrap();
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
        let r2 = route_to_disc(&c, &[false, true], Point2::new(0.5, -0.1), ObjIdx(0)).unwrap();
        assert!((r2.length - straight).abs() < 1e-12);
    }

    #[test]
    fn walls_block_and_sealed_corners_hold() {
        // Home beyond the (open) left side; the bottom is a wall, so the path must enter from
        // the left rather than from below.
        let c = cs(
            vec![Disc {
                c: Point2::new(0.5, 0.1),
                r: 0.05,
            }],
            [false, false, false, true],
        );
        let r = route_to_disc(&c, &[], Point2::new(-0.1, -0.1), ObjIdx(0)).unwrap();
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
        let c = cs(discs, [true, false, false, false]);
        assert!(route_to_disc(&c, &[], Point2::new(0.5, -0.1), ObjIdx(0)).is_none());
        let mut removed = vec![false; 9];
        removed[6] = true; // the ring disc straight below the target
        assert!(route_to_disc(&c, &removed, Point2::new(0.5, -0.1), ObjIdx(0)).is_some());
    }
}
