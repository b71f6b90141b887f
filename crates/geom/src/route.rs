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
use crate::reach::{reachability, Reachability};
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

/// How far from each end (in largest disc radii) [`World::blocked_near_ends`] looks.
const NEAR_END: f64 = 4.0;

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
        let free = !self
            .grid
            .any_near_segment(*a, *b, |k| self.discs[k].1.segment_entry(a, b).is_some());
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

    /// Whether segment `a → b` enters a disc within `NEAR_END` of either end: a quick,
    /// exact rejection (a segment with a blocked piece is blocked) for the many bitangents
    /// in dense clutter that run straight into a neighbour. A `false` proves nothing; the
    /// whole segment is still checked when its edge is popped.
    fn blocked_near_ends(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        let d = b - a;
        let len = d.norm();
        let near = NEAR_END * self.grid.rmax();
        if len <= 2.0 * near {
            return false;
        }
        let step = d * (near / len);
        let hits = |p: Point2<f64>, q: Point2<f64>| {
            self.grid
                .any_near_segment(p, q, |k| self.discs[k].1.segment_entry(&p, &q).is_some())
        };
        hits(*a, a + step) || hits(b - step, *b)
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
            for x in wall_crossings(&dj, p, q, 1e-12).into_iter().flatten() {
                let v = x - dj.c;
                if within(v.y.atan2(v.x)) {
                    return false;
                }
            }
        }
        true
    }
}

impl World<'_> {
    /// An upper bound on how far (radians) the path can run round local disc `j` from angle
    /// `a` in sense `o` before it would enter another disc or cross a wall. Used to skip
    /// edges early; every arc is still checked exactly when its edge is popped.
    fn free_sweep(&self, j: usize, a: f64, o: i8) -> f64 {
        let dj = self.discs[j].1;
        let ahead = |t: f64| {
            if o > 0 {
                (t - a).rem_euclid(TAU)
            } else {
                (a - t).rem_euclid(TAU)
            }
        };
        let mut best = TAU;
        let r = dj.r;
        let (lo, hi) = (
            Point2::new(dj.c.x - r, dj.c.y - r),
            Point2::new(dj.c.x + r, dj.c.y + r),
        );
        self.grid.for_each_in_box(lo, hi, |k| {
            if k == j {
                return;
            }
            let dk = self.discs[k].1;
            let v = dk.c - dj.c;
            let d = v.norm();
            let rr = dk.r - INTERIOR_TOL;
            if d >= r + rr || d + r <= rr || d + rr <= r {
                return;
            }
            let al = ((d * d + r * r - rr * rr) / (2.0 * d * r))
                .clamp(-1.0, 1.0)
                .acos();
            let th = v.y.atan2(v.x);
            // Entering the blocked interval [th − al, th + al] from outside.
            best = best.min(ahead(if o > 0 { th - al } else { th + al }));
        });
        for (p, q) in &self.walls {
            for x in wall_crossings(&dj, p, q, 1e-12).into_iter().flatten() {
                let v = x - dj.c;
                let s = ahead(v.y.atan2(v.x));
                if s > 1e-12 {
                    best = best.min(s);
                }
            }
        }
        best
    }
}

/// Where circle `d` meets the segment `p → q` (parameter within `[-slack, len + slack]`).
fn wall_crossings(
    d: &Disc,
    p: &Point2<f64>,
    q: &Point2<f64>,
    slack: f64,
) -> [Option<Point2<f64>>; 2] {
    let e = (q - p).normalize();
    let nrm = Vector2::new(-e.y, e.x);
    let h = nrm.dot(&(d.c - p));
    if h.abs() >= d.r {
        return [None, None];
    }
    let half = (d.r * d.r - h * h).sqrt();
    let foot = d.c - nrm * h;
    let len = (q - p).norm();
    [-1.0, 1.0].map(|sgn| {
        let x = foot + e * (sgn * half);
        let t = (x - p).dot(&e);
        (t >= -slack && t <= len + slack).then_some(x)
    })
}

/// Rotation sense around a disc: `1` counter-clockwise, `-1` clockwise, `0` degenerate.
fn sense(radius_dir: Vector2<f64>, travel: Vector2<f64>) -> i8 {
    let c = cross(radius_dir, travel);
    let scale = radius_dir.norm() * travel.norm();
    if c > 1e-12 * scale {
        1
    } else if c < -1e-12 * scale {
        -1
    } else {
        0
    }
}

/// Tangent points on `d` seen from `p` (outside `d`), as angles.
fn tangents_from(p: &Point2<f64>, d: &Disc) -> Option<[f64; 2]> {
    let v = p - d.c;
    let dist = v.norm();
    if dist <= d.r {
        return None;
    }
    let al = (d.r / dist).acos();
    let th = v.y.atan2(v.x);
    Some([th - al, th + al])
}

/// A search state: where the path is after an edge.
#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    /// A point node (start, wall end, or a free-arc end of the goal).
    Point(u32),
    /// On disc `j` at angle `a`, going round it with `sense` (1 CCW, −1 CW).
    Disc { j: u32, sense: i8, a: f64 },
    /// Touching the goal.
    Goal,
}

/// A lazily checked edge: an optional arc along the parent's disc, then a segment.
#[derive(Debug, Clone, Copy)]
struct Cand {
    parent: u32,
    to: State,
    /// (disc, start angle, signed sweep) travelled before the segment.
    arc: Option<(u32, f64, f64)>,
    seg: (Point2<f64>, Point2<f64>),
    g: f64,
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
///
/// Computes the reachability of `cs` with `removed` first; use [`route_to_disc_in`] when
/// it is at hand.
pub fn route_to_disc(
    cs: &CSpace,
    removed: &[bool],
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
    removed: &[bool],
    reach: &Reachability,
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
    let (w, dd) = (cs.width(), cs.depth());
    let relevant = |i: usize, d: &Disc| {
        reach.is_reachable(ObjIdx(i as u32))
            || d.c.x - d.r < 0.0
            || d.c.x + d.r > w
            || d.c.y - d.r < 0.0
            || d.c.y + d.r > dd
    };
    let straight = ((start - g.c).norm() - g.r).max(0.0);
    let mut bound = 1.5 * straight + 4.0 * g.r + 1e-3;
    loop {
        let mut discs: Vec<(u32, Disc)> = Vec::new();
        let mut all = true;
        for (i, d) in cs.discs().iter().enumerate() {
            if i == goal.index() || !is_kept(i) || !relevant(i, d) {
                continue;
            }
            if (d.c - start).norm() + (d.c - g.c).norm() - 2.0 * d.r <= bound + g.r {
                discs.push((i as u32, *d));
            } else {
                all = false;
            }
        }
        // Any path of length ≤ bound stays in the ellipse, so it meets only the discs kept
        // here; with every disc included, the search runs unbounded.
        let limit = if all { f64::INFINITY } else { bound };
        match route_within(cs, discs, start, goal, limit) {
            Some(r) => return Some(r),
            None if all => return None,
            None => bound *= 2.0,
        }
    }
}

/// Lazy A* over tangent states (Euclidean distance to the goal circle as the heuristic):
/// edges are generated without collision checks and checked only when popped.
fn route_within(
    cs: &CSpace,
    mut discs: Vec<(u32, Disc)>,
    start: Point2<f64>,
    goal: ObjIdx,
    limit: f64,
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
    let inside_other = |p: &Point2<f64>, skip: &[usize]| {
        let mut hit = false;
        world.grid.for_each_in_box(*p, *p, |k| {
            hit |= !skip.contains(&k) && discs[k].1.contains_strictly(p);
        });
        hit
    };

    // Point nodes: the start, wall ends outside every disc, then the goal's free-arc ends
    // (terminal: reaching one touches the goal).
    let mut points: Vec<Point2<f64>> = vec![start];
    points.extend(wall_ends.iter().filter(|w| !inside_other(w, &[])));
    let first_terminal = points.len();
    // Goal vertices that lie on another disc: (point index, disc, angle on that disc).
    let mut on_disc: Vec<Vec<(u32, f64)>> = vec![Vec::new(); gl];
    world.grid.for_each_in_box(
        Point2::new(g.c.x - g.r, g.c.y - g.r),
        Point2::new(g.c.x + g.r, g.c.y + g.r),
        |j| {
            if j == gl {
                return;
            }
            let dj = discs[j].1;
            let v = g.c - dj.c;
            let d = v.norm();
            if d >= dj.r + g.r || d <= (dj.r - g.r).abs() {
                return;
            }
            let ca = ((d * d + dj.r * dj.r - g.r * g.r) / (2.0 * d * dj.r))
                .clamp(-1.0, 1.0)
                .acos();
            let th = v.y.atan2(v.x);
            for a in [th - ca, th + ca] {
                let p = dj.c + unit(a) * dj.r;
                if !inside_other(&p, &[j, gl]) && world.may_touch_at(&p) {
                    on_disc[j].push((points.len() as u32, a));
                    points.push(p);
                }
            }
        },
    );
    for (p, q) in &world.walls {
        for x in wall_crossings(&g, p, q, 0.0).into_iter().flatten() {
            if !inside_other(&x, &[gl]) && world.may_touch_at(&x) {
                points.push(x);
            }
        }
    }
    let terminal = |k: u32| k as usize >= first_terminal;
    let h = |p: &Point2<f64>| ((p - g.c).norm() - g.r).max(0.0);

    let mut cands: Vec<Cand> = Vec::new();
    let mut heap = BinaryHeap::new();
    // Settled states: (kind, disc or point, sense, angle bits).
    let mut closed: std::collections::BTreeSet<(u8, u32, i8, u64)> =
        std::collections::BTreeSet::new();
    let mut settled: Vec<(State, Point2<f64>, f64)> = Vec::new();
    let mut settled_from: Vec<u32> = Vec::new();

    let push = |cands: &mut Vec<Cand>, heap: &mut BinaryHeap<Entry>, c: Cand| {
        let end = c.seg.1;
        let f = c.g
            + if matches!(c.to, State::Goal) {
                0.0
            } else {
                h(&end)
            };
        if f <= limit {
            cands.push(c);
            heap.push(Entry(f, (cands.len() - 1) as u32));
        }
    };
    // Seed: the start point is settled first.
    cands.push(Cand {
        parent: u32::MAX,
        to: State::Point(0),
        arc: None,
        seg: (start, start),
        g: 0.0,
    });
    heap.push(Entry(h(&start), 0));

    while let Some(Entry(_, ci)) = heap.pop() {
        let c = cands[ci as usize];
        let key = match c.to {
            State::Point(k) => (0u8, k, 0i8, 0u64),
            State::Disc { j, sense, a } => (1, j, sense, a.to_bits()),
            State::Goal => (2, 0, 0, 0),
        };
        if closed.contains(&key) {
            continue;
        }
        // Lazy check of the edge that leads here.
        if c.parent != u32::MAX {
            let reaches_goal =
                matches!(c.to, State::Goal) || matches!(c.to, State::Point(k) if terminal(k));
            if let Some((j, a0, sw)) = c.arc {
                let (from, len) = if sw >= 0.0 { (a0, sw) } else { (a0 + sw, -sw) };
                if !world.arc_free(j as usize, from.rem_euclid(TAU), len) {
                    continue;
                }
                if reaches_goal && c.seg.0 == c.seg.1 {
                    let d = discs[j as usize].1;
                    if !(0..=4)
                        .all(|k| world.may_touch_at(&(d.c + unit(a0 + sw * k as f64 / 4.0) * d.r)))
                    {
                        continue;
                    }
                }
            }
            let (p, q) = c.seg;
            if p != q && !world.segment_free(&p, &q) {
                continue;
            }
            if reaches_goal && p != q && !world.segment_may_touch(&p, &q) {
                continue;
            }
        }
        closed.insert(key);
        let here = c.seg.1;
        let idx = settled.len() as u32;
        settled.push((c.to, here, c.g));
        settled_from.push(ci);
        match c.to {
            State::Goal => break,
            State::Point(k) if terminal(k) => break,
            _ => {}
        }
        // Expand.
        match c.to {
            State::Point(_) => {
                for (k, dk) in discs.iter().enumerate().take(gl) {
                    if let Some(angs) = tangents_from(&here, &dk.1) {
                        for a in angs {
                            let t = dk.1.c + unit(a) * dk.1.r;
                            let s = sense(t - dk.1.c, t - here);
                            if s != 0 {
                                let to = State::Disc {
                                    j: k as u32,
                                    sense: s,
                                    a,
                                };
                                push(
                                    &mut cands,
                                    &mut heap,
                                    Cand {
                                        parent: idx,
                                        to,
                                        arc: None,
                                        seg: (here, t),
                                        g: c.g + (t - here).norm(),
                                    },
                                );
                            }
                        }
                    }
                }
                for (k, q) in points.iter().enumerate() {
                    if *q != here {
                        let to = State::Point(k as u32);
                        push(
                            &mut cands,
                            &mut heap,
                            Cand {
                                parent: idx,
                                to,
                                arc: None,
                                seg: (here, *q),
                                g: c.g + (q - here).norm(),
                            },
                        );
                    }
                }
                let v = here - g.c;
                let d = v.norm();
                if d > g.r {
                    let foot = g.c + v * (g.r / d);
                    push(
                        &mut cands,
                        &mut heap,
                        Cand {
                            parent: idx,
                            to: State::Goal,
                            arc: None,
                            seg: (here, foot),
                            g: c.g + d - g.r,
                        },
                    );
                }
            }
            State::Disc { j, sense: o, a } => {
                let dj = discs[j as usize].1;
                let room = world.free_sweep(j as usize, a, o) + 1e-9;
                let arc_to = |b: f64| {
                    let s = if o > 0 {
                        (b - a).rem_euclid(TAU)
                    } else {
                        (a - b).rem_euclid(TAU)
                    };
                    (s <= room).then_some((f64::from(o) * s, s * dj.r))
                };
                // Bitangents to other discs that leave j in the same sense.
                for (k, dk) in discs.iter().enumerate().take(gl) {
                    if k == j as usize {
                        continue;
                    }
                    let dk = dk.1;
                    let v = dk.c - dj.c;
                    let d = v.norm();
                    let th = v.y.atan2(v.x);
                    let mut lines: [(f64, f64); 4] = [(f64::NAN, f64::NAN); 4];
                    if d > (dj.r - dk.r).abs() {
                        let al = ((dj.r - dk.r) / d).clamp(-1.0, 1.0).acos();
                        lines[0] = (th + al, th + al);
                        lines[1] = (th - al, th - al);
                    }
                    if d > dj.r + dk.r {
                        let al = ((dj.r + dk.r) / d).clamp(-1.0, 1.0).acos();
                        lines[2] = (th + al, th + al + PI);
                        lines[3] = (th - al, th - al + PI);
                    }
                    for (a1, a2) in lines {
                        if a1.is_nan() {
                            continue;
                        }
                        // The cheap test first: the departure must lie on j's free arc.
                        let Some((sw, al)) = arc_to(a1) else { continue };
                        let p1 = dj.c + unit(a1) * dj.r;
                        let p2 = dk.c + unit(a2) * dk.r;
                        let dir = p2 - p1;
                        if sense(p1 - dj.c, dir) != o {
                            continue;
                        }
                        let s2 = sense(p2 - dk.c, dir);
                        if s2 == 0 || world.blocked_near_ends(&p1, &p2) {
                            continue;
                        }
                        let to = State::Disc {
                            j: k as u32,
                            sense: s2,
                            a: a2,
                        };
                        push(
                            &mut cands,
                            &mut heap,
                            Cand {
                                parent: idx,
                                to,
                                arc: Some((j, a, sw)),
                                seg: (p1, p2),
                                g: c.g + al + dir.norm(),
                            },
                        );
                    }
                }
                // Tangents towards point nodes.
                for (k, q) in points.iter().enumerate().skip(1) {
                    if let Some(angs) = tangents_from(q, &dj) {
                        for b in angs {
                            let t = dj.c + unit(b) * dj.r;
                            if sense(t - dj.c, q - t) != o {
                                continue;
                            }
                            let Some((sw, al)) = arc_to(b) else { continue };
                            let to = State::Point(k as u32);
                            push(
                                &mut cands,
                                &mut heap,
                                Cand {
                                    parent: idx,
                                    to,
                                    arc: Some((j, a, sw)),
                                    seg: (t, *q),
                                    g: c.g + al + (q - t).norm(),
                                },
                            );
                        }
                    }
                }
                // Leave radially towards the goal.
                if let Some(angs) = tangents_from(&g.c, &dj) {
                    for b in angs {
                        let t = dj.c + unit(b) * dj.r;
                        let v = g.c - t;
                        let d = v.norm();
                        if d <= g.r || sense(t - dj.c, v) != o {
                            continue;
                        }
                        let foot = t + v * ((d - g.r) / d);
                        let Some((sw, al)) = arc_to(b) else { continue };
                        push(
                            &mut cands,
                            &mut heap,
                            Cand {
                                parent: idx,
                                to: State::Goal,
                                arc: Some((j, a, sw)),
                                seg: (t, foot),
                                g: c.g + al + d - g.r,
                            },
                        );
                    }
                }
                // Slide along j into a free-arc end of the goal.
                for &(k, b) in &on_disc[j as usize] {
                    let p = points[k as usize];
                    let Some((sw, al)) = arc_to(b) else { continue };
                    push(
                        &mut cands,
                        &mut heap,
                        Cand {
                            parent: idx,
                            to: State::Point(k),
                            arc: Some((j, a, sw)),
                            seg: (p, p),
                            g: c.g + al,
                        },
                    );
                }
            }
            State::Goal => {}
        }
    }
    let (last, _, total) = *settled.last()?;
    let done = matches!(last, State::Goal) || matches!(last, State::Point(k) if terminal(k));
    if !done {
        return None;
    }
    // Rebuild the chain of candidates from the start.
    let mut chain: Vec<Cand> = Vec::new();
    let mut si = settled.len() - 1;
    loop {
        let c = cands[settled_from[si] as usize];
        if c.parent == u32::MAX {
            break;
        }
        chain.push(c);
        si = c.parent as usize;
    }
    chain.reverse();
    let mut pts = vec![start];
    for c in &chain {
        if let Some((j, from, sweep)) = c.arc {
            let d = discs[j as usize].1;
            if sweep.abs() > 1e-12 {
                let k = (sweep.abs() / ARC_STEP).ceil().max(1.0) as usize;
                let step = sweep / k as f64;
                let rr = d.r / (step.abs() / 2.0).cos();
                for m in 0..k {
                    pts.push(d.c + unit(from + step * (m as f64 + 0.5)) * rr);
                }
            }
            pts.push(c.seg.0);
        }
        pts.push(c.seg.1);
    }
    pts.dedup_by(|a, b| (*a - *b).norm() < 1e-15);
    let contact = *pts.last().expect("non-empty");
    Some(Route {
        points: pts,
        length: total,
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
