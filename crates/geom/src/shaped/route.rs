//! The shortest collision-free path for the gripper point among rounded polygons and discs,
//! to contact with one of them (issue 27, in progress: the planners do not use it yet).
//!
//! A shortest path among convex obstacles bounded by arcs and segments is taut: straight
//! segments tangent to the arcs it wraps, and arcs along them. A rounded polygon is the
//! convex hull of the discs of its dilation round its vertices, and its moved-out edges are
//! the outer bitangents of consecutive vertex circles, so the path's turning points lie on
//! *circles*: every disc C-obstacle's and every vertex circle of a rounded polygon. The
//! graph's nodes are the start, the free corners of the grown walls, the tangent points of
//! every bitangent of two circles and of every tangent from a point node, and the
//! departures towards the goal; its edges are the free segments between them (entering no
//! C-obstacle's interior beyond [`crate::tol::INTERIOR_TOL`] and no grown wall) and the free
//! arcs between consecutive nodes of a circle. The path ends on the goal's boundary: from
//! any node straight to the goal's nearest point (the last segment of a shortest path to a
//! convex set is perpendicular to it), with departures that make such segments tangent to
//! the circle they leave (tangents from the goal's vertex centres, points where a circle's
//! tangent is normal to one of the goal's edges), or at a *goal vertex* where the goal's
//! boundary meets another C-obstacle or a wall. Dijkstra on that graph.
//!
//! Exact up to the tolerance, and slow: `O(C² N)` for `C` circles and `N` C-obstacles
//! (every bitangent checked against every obstacle), written to be checked first (against
//! a grid search in the tests) and made fast when the planners take it up.

use super::elements::{crossings, outline_elements, Geom};
use super::{CObstacle, ShapeSpace};
use crate::removed::Removed;
use crate::route::Route;
use crate::tol::INTERIOR_TOL;
use crate::ObjIdx;
use nalgebra::{Point2, Vector2};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::{PI, TAU};

/// Largest angle of one side of an arc's circumscribed polygon in a route's polyline (5°).
const ARC_STEP: f64 = PI / 36.0;

/// The shortest path for the gripper point from `start` to contact with C-obstacle `goal`
/// of `space`, the `removed` ones gone. `None` when no path touches the goal (or `start`
/// lies inside a kept C-obstacle or a wall).
pub fn shaped_route(
    space: &ShapeSpace,
    removed: &Removed,
    start: Point2<f64>,
    goal: ObjIdx,
) -> Option<Route> {
    let world = World::new(space, removed, goal);
    if !world.point_free(&start) {
        return None;
    }
    Graph::build(&world, start).shortest()
}

/// A turning circle: centre, radius, and the C-obstacle it belongs to.
#[derive(Debug, Clone, Copy)]
struct Circle {
    c: Point2<f64>,
    r: f64,
    owner: usize,
}

/// The kept C-obstacles, their circles and the walls, with the free tests.
struct World<'a> {
    space: &'a ShapeSpace,
    kept: Vec<usize>,
    circles: Vec<Circle>,
    goal: usize,
}

impl<'a> World<'a> {
    fn new(space: &'a ShapeSpace, removed: &Removed, goal: ObjIdx) -> World<'a> {
        let kept: Vec<usize> = (0..space.len())
            .filter(|&k| !removed.contains_index(k))
            .collect();
        let mut circles = Vec::new();
        for &k in &kept {
            match &space.obstacles()[k] {
                CObstacle::Disc(d) => circles.push(Circle {
                    c: d.c,
                    r: d.r,
                    owner: k,
                }),
                o @ CObstacle::Rounded { r, .. } => {
                    circles.extend(
                        o.vertices()
                            .into_iter()
                            .map(|c| Circle { c, r: *r, owner: k }),
                    );
                }
            }
        }
        World {
            space,
            kept,
            circles,
            goal: goal.index(),
        }
    }

    fn goal(&self) -> &CObstacle {
        &self.space.obstacles()[self.goal]
    }

    /// Whether `p` is outside every kept C-obstacle's interior (beyond the tolerance) and
    /// every grown wall.
    fn point_free(&self, p: &Point2<f64>) -> bool {
        !self.space.walls.inside_wall(p)
            && self
                .kept
                .iter()
                .all(|&k| self.space.obstacles()[k].signed_distance(p) > -INTERIOR_TOL)
    }

    /// Whether segment `a → b` enters no kept C-obstacle's interior and no grown wall.
    fn segment_free(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        self.space.walls.segment_enters(a, b).is_none()
            && self
                .kept
                .iter()
                .all(|&k| self.space.obstacles()[k].segment_gap(a, b) > -INTERIOR_TOL)
    }

    /// Whether the arc of circle `i` from angle `from` sweeping `sweep` (signed) is free:
    /// no other C-obstacle's boundary crosses it, no point of it is inside one (or inside
    /// its own rounded polygon: a vertex circle is its boundary only between its edges'
    /// normals), and it stays out of the walls.
    fn arc_free(&self, i: usize, from: f64, sweep: f64) -> bool {
        let ci = self.circles[i];
        let (a0, len) = if sweep >= 0.0 {
            (from, sweep)
        } else {
            (from + sweep, -sweep)
        };
        let arc = Geom::Arc {
            c: ci.c,
            r: ci.r,
            a0,
            sweep: len,
        };
        let at = |t: f64| ci.c + Vector2::new((a0 + t).cos(), (a0 + t).sin()) * ci.r;
        let samples = (len / ARC_STEP).ceil().max(1.0) as usize;
        if !(0..=samples).all(|s| {
            let p = at(len * s as f64 / samples as f64);
            !self.space.walls.inside_wall(&p)
                && self.kept.iter().all(|&k| {
                    let o = &self.space.obstacles()[k];
                    o.signed_distance(&p) > -INTERIOR_TOL
                })
        }) {
            return false;
        }
        // Between the samples: no dip into a wall, and no crossing of another obstacle's
        // boundary strictly inside.
        !self.arc_enters_walls(&arc, len)
            && self.kept.iter().filter(|&&k| k != ci.owner).all(|&k| {
                outline_elements(&self.space.obstacles()[k])
                    .iter()
                    .flat_map(|e| crossings(&arc, e))
                    .all(|(t, _)| t <= 1e-12 || t >= len - 1e-12)
            })
    }

    /// Whether `arc` (of angle `len`, its ends outside every wall) dips into a grown wall
    /// between its ends: between consecutive crossings of a wall box's edges, the arc is
    /// wholly inside or outside the box, so one point of each piece decides it (a tangent
    /// graze gives two crossings a hair apart, outside on both sides).
    fn arc_enters_walls(&self, arc: &Geom, len: f64) -> bool {
        let walls = &self.space.walls;
        walls.rects().iter().any(|(_, b)| {
            let mut ts: Vec<f64> = (b.edges().iter())
                .flat_map(|&(p, q)| crossings(arc, &Geom::Seg { p, q }))
                .map(|(t, _)| t)
                .filter(|t| *t > 0.0 && *t < len)
                .collect();
            if ts.is_empty() {
                return false;
            }
            ts.extend([0.0, len]);
            ts.sort_by(f64::total_cmp);
            ts.windows(2)
                .any(|w| walls.inside_wall(&arc.at((w[0] + w[1]) / 2.0)))
        })
    }
}

/// Where a node is.
#[derive(Debug, Clone, Copy)]
struct Node {
    p: Point2<f64>,
    /// The circle it lies on and its angle there, if any.
    on: Option<(usize, f64)>,
    /// On the goal's boundary: reaching it touches the goal.
    terminal: bool,
}

/// The visibility graph of one search.
struct Graph<'w, 'a> {
    world: &'w World<'a>,
    nodes: Vec<Node>,
    /// Adjacency: (node, length, arc sweep if the edge runs along the node's circle).
    edges: Vec<Vec<(u32, f64, Option<f64>)>>,
}

impl<'w, 'a> Graph<'w, 'a> {
    /// Nodes (start, wall corners, tangent points, departures, goal vertices) and edges.
    fn build(world: &'w World<'a>, start: Point2<f64>) -> Graph<'w, 'a> {
        let mut g = Graph {
            world,
            nodes: Vec::new(),
            edges: Vec::new(),
        };
        g.add(Node {
            p: start,
            on: None,
            terminal: false,
        });
        for (_, rect) in world.space.walls.rects() {
            for p in rect.corners() {
                g.add(Node {
                    p,
                    on: None,
                    terminal: false,
                });
            }
        }
        g.add_goal_vertices();
        let points = g.nodes.len();
        g.add_tangents(points);
        g.add_departures();
        g.link_arcs();
        g.link_to_goal();
        g
    }

    fn add(&mut self, n: Node) -> Option<u32> {
        if !self.world.point_free(&n.p) {
            return None;
        }
        self.nodes.push(n);
        self.edges.push(Vec::new());
        Some((self.nodes.len() - 1) as u32)
    }

    fn join(&mut self, a: u32, b: u32, len: f64, sweep: Option<f64>) {
        self.edges[a as usize].push((b, len, sweep));
        self.edges[b as usize].push((a, len, sweep.map(|s| -s)));
    }

    /// A segment edge between nodes `a` and `b` if it is free.
    fn try_segment(&mut self, a: u32, b: u32) {
        let (p, q) = (self.nodes[a as usize].p, self.nodes[b as usize].p);
        if self.world.segment_free(&p, &q) {
            self.join(a, b, (q - p).norm(), None);
        }
    }

    /// Where the goal's boundary meets another kept C-obstacle's (terminal nodes, on that
    /// obstacle's circle where it meets one of them there) or a grown wall's edge.
    fn add_goal_vertices(&mut self) {
        let world = self.world;
        let goal = outline_elements(world.goal());
        for (_, rect) in world.space.walls.rects() {
            for (p, q) in rect.edges() {
                for g in &goal {
                    for (t, _) in crossings(&Geom::Seg { p, q }, g) {
                        let at = p + (q - p) * t;
                        self.add(Node {
                            p: at,
                            on: None,
                            terminal: true,
                        });
                    }
                }
            }
        }
        for &k in world.kept.iter().filter(|&&k| k != world.goal) {
            for e in outline_elements(&world.space.obstacles()[k]) {
                for g in &goal {
                    for (t, _) in crossings(&e, g) {
                        let p = e.at(t);
                        let on = world
                            .circles
                            .iter()
                            .position(|c| c.owner == k && ((p - c.c).norm() - c.r).abs() < 1e-9);
                        let on = on.map(|i| {
                            let v = p - world.circles[i].c;
                            (i, v.y.atan2(v.x))
                        });
                        self.add(Node {
                            p,
                            on,
                            terminal: true,
                        });
                    }
                }
            }
        }
    }

    /// Segments between the first `points` nodes (the start, wall corners, goal vertices),
    /// tangents from them to every circle, and bitangents of every two circles.
    fn add_tangents(&mut self, points: usize) {
        let circles = self.world.circles.clone();
        for a in 0..points as u32 {
            for b in a + 1..points as u32 {
                self.try_segment(a, b);
            }
            let p = self.nodes[a as usize].p;
            for (i, c) in circles.iter().enumerate() {
                for angle in point_tangents(&p, c) {
                    if let Some(t) = self.add_on(i, angle) {
                        self.try_segment(a, t);
                    }
                }
            }
        }
        for i in 0..circles.len() {
            for j in i + 1..circles.len() {
                for (ai, aj) in bitangents(&circles[i], &circles[j]) {
                    if let (Some(x), Some(y)) = (self.add_on(i, ai), self.add_on(j, aj)) {
                        self.try_segment(x, y);
                    }
                }
            }
        }
    }

    /// A node on circle `i` at `angle`.
    fn add_on(&mut self, i: usize, angle: f64) -> Option<u32> {
        let c = self.world.circles[i];
        let p = c.c + Vector2::new(angle.cos(), angle.sin()) * c.r;
        let terminal =
            c.owner == self.world.goal && self.world.goal().signed_distance(&p).abs() < 1e-9;
        self.add(Node {
            p,
            on: Some((i, angle)),
            terminal,
        })
    }

    /// Departures towards the goal on every other circle: where a tangent from one of the
    /// goal's vertex centres (or its disc's centre) touches it, and where its tangent is
    /// normal to one of the goal's edges.
    fn add_departures(&mut self) {
        let world = self.world;
        let (centres, normals) = match world.goal() {
            CObstacle::Disc(d) => (vec![d.c], Vec::new()),
            o @ CObstacle::Rounded { .. } => {
                let w = o.vertices();
                let m = w.len();
                let normals = (0..m)
                    .map(|i| (w[(i + 1) % m] - w[i]).normalize())
                    .collect();
                (w, normals)
            }
        };
        for i in 0..world.circles.len() {
            let c = world.circles[i];
            if c.owner == world.goal {
                continue;
            }
            for w in &centres {
                for angle in point_tangents(w, &c) {
                    self.add_on(i, angle);
                }
            }
            for e in &normals {
                for s in [1.0, -1.0] {
                    let v: Vector2<f64> = *e * s;
                    self.add_on(i, v.y.atan2(v.x));
                }
            }
        }
    }

    /// Arcs between consecutive nodes of every circle.
    fn link_arcs(&mut self) {
        let mut per: Vec<Vec<(f64, u32)>> = vec![Vec::new(); self.world.circles.len()];
        for (k, n) in self.nodes.iter().enumerate() {
            if let Some((i, a)) = n.on {
                per[i].push((a.rem_euclid(TAU), k as u32));
            }
        }
        for (i, list) in per.iter_mut().enumerate() {
            list.sort_by(|x, y| x.0.total_cmp(&y.0));
            let m = list.len();
            for k in 0..m {
                if m < 2 && k == 0 {
                    break;
                }
                let (a0, x) = list[k];
                let (a1, y) = list[(k + 1) % m];
                let sweep = if k + 1 == m { a1 + TAU - a0 } else { a1 - a0 };
                if sweep >= 0.0 && self.world.arc_free(i, a0, sweep) {
                    self.join(x, y, sweep * self.world.circles[i].r, Some(sweep));
                }
            }
        }
    }

    /// From every node straight to the goal's nearest point, where that segment is free.
    fn link_to_goal(&mut self) {
        let goal = self.world.goal();
        for a in 0..self.nodes.len() as u32 {
            let n = self.nodes[a as usize];
            if n.terminal {
                continue;
            }
            let Some(q) = nearest_point(goal, &n.p) else {
                continue;
            };
            if let Some(t) = self.add(Node {
                p: q,
                on: None,
                terminal: true,
            }) {
                self.try_segment(a, t);
            }
        }
    }

    /// Dijkstra from the start (node 0) to the nearest terminal node.
    fn shortest(&self) -> Option<Route> {
        let n = self.nodes.len();
        let mut dist = vec![f64::INFINITY; n];
        let mut prev: Vec<Option<(u32, Option<f64>)>> = vec![None; n];
        let mut heap = BinaryHeap::new();
        dist[0] = 0.0;
        heap.push(Entry(0.0, 0));
        while let Some(Entry(d, u)) = heap.pop() {
            if d > dist[u as usize] {
                continue;
            }
            if self.nodes[u as usize].terminal {
                return Some(self.rebuild(u, &prev, d));
            }
            for &(v, len, sweep) in &self.edges[u as usize] {
                let nd = d + len;
                if nd < dist[v as usize] {
                    dist[v as usize] = nd;
                    prev[v as usize] = Some((u, sweep));
                    heap.push(Entry(nd, v));
                }
            }
        }
        None
    }

    /// The polyline of the settled chain ending at `end` (arcs as polygons).
    fn rebuild(&self, end: u32, prev: &[Option<(u32, Option<f64>)>], length: f64) -> Route {
        let mut chain = vec![end];
        while let Some((p, _)) = prev[*chain.last().expect("not empty") as usize] {
            chain.push(p);
        }
        chain.reverse();
        let mut points = vec![self.nodes[chain[0] as usize].p];
        for w in chain.windows(2) {
            let (from, to) = (self.nodes[w[0] as usize], self.nodes[w[1] as usize]);
            if let (Some(sweep), Some((i, _))) = (prev[w[1] as usize].and_then(|x| x.1), from.on) {
                let c = self.world.circles[i];
                let v = from.p - c.c;
                let a0 = v.y.atan2(v.x);
                // Circumscribed: the tangents at `steps + 1` angles meet outside the arc.
                let steps = (sweep.abs() / ARC_STEP).ceil().max(1.0) as usize;
                let step = sweep / steps as f64;
                let out = c.r / (0.5 * step).cos();
                points.extend((0..steps).map(|k| {
                    let a = a0 + step * (k as f64 + 0.5);
                    c.c + Vector2::new(a.cos(), a.sin()) * out
                }));
            }
            points.push(to.p);
        }
        Route {
            contact: self.nodes[end as usize].p,
            points,
            length,
        }
    }
}

/// A min-heap entry: (distance, node).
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

/// The angles on circle `c` of the tangent points from `p` (none from inside).
fn point_tangents(p: &Point2<f64>, c: &Circle) -> Vec<f64> {
    let v = p - c.c;
    let d = v.norm();
    if d <= c.r {
        return Vec::new();
    }
    let th = v.y.atan2(v.x);
    let h = (c.r / d).clamp(-1.0, 1.0).acos();
    vec![th - h, th + h]
}

/// The angles `(on a, on b)` of the tangent points of every common tangent of two circles
/// (the outer two, and the inner two when they are apart).
fn bitangents(a: &Circle, b: &Circle) -> Vec<(f64, f64)> {
    let v = b.c - a.c;
    let d = v.norm();
    if d == 0.0 {
        return Vec::new();
    }
    let th = v.y.atan2(v.x);
    let mut out = Vec::new();
    // Outer: both tangent points on the same side; cos φ = (ra − rb) / d.
    let k = (a.r - b.r) / d;
    if k.abs() <= 1.0 {
        let phi = k.acos();
        out.push((th + phi, th + phi));
        out.push((th - phi, th - phi));
    }
    // Inner: opposite sides; cos φ = (ra + rb) / d.
    let k = (a.r + b.r) / d;
    if k <= 1.0 {
        let phi = k.acos();
        out.push((th + phi, th + phi + PI));
        out.push((th - phi, th - phi + PI));
    }
    out
}

/// The point of C-obstacle `o`'s boundary nearest `p` (outside it).
fn nearest_point(o: &CObstacle, p: &Point2<f64>) -> Option<Point2<f64>> {
    let (core, r) = match o {
        CObstacle::Disc(d) => (d.c, d.r),
        CObstacle::Rounded { c, poly, r } => {
            let vs: Vec<Point2<f64>> = poly.vertices().iter().map(|v| c + v).collect();
            let n = vs.len();
            let near = (0..n)
                .map(|k| {
                    let (a, b) = (vs[k], vs[(k + 1) % n]);
                    let e = b - a;
                    let t = ((p - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
                    a + e * t
                })
                .min_by(|x, y| (x - p).norm().total_cmp(&(y - p).norm()))?;
            (near, *r)
        }
    };
    let v = p - core;
    let d = v.norm();
    (d > r).then(|| core + v * (r / d))
}
