//! The search itself: lazy A* over tangent states, as a type whose stages are named.
//! The heuristic ([`Search::to_goal`]) is the distance to the goal round the world's core
//! where it has one (`core.rs`), else the straight distance.
//!
//! [`Search::new`] builds the point nodes (the start, the wall ends, the goal's free-arc
//! ends); [`Search::run`] pops edges, checks each only when it is popped
//! ([`Search::edge_is_free`]), settles its state and expands from it — from a point
//! ([`Search::expand_from_point`]) or from a disc ([`Search::expand_from_disc`]: bitangents,
//! tangents to point nodes, radial segments onto the goal, slides into goal vertices);
//! [`Search::rebuild`] turns the settled chain into a [`Route`] with arcs as polygons.
//!
//! Expanding from a disc tries a bitangent to every other disc of the world, so the cheap
//! rejections come first, each only of edges the exact checks would reject too (the search
//! and its answer are the same bit for bit): a block of discs no such line can touch is
//! skipped with one test of its bounding ball ([`Room::admits_within`], the blocks of
//! `blocks.rs`), a disc no line tangent at a point of the free arc can touch is skipped
//! before any angle is computed ([`Room`], a range of dot products), and a bitangent that
//! arrives where its circle lies inside another disc is dropped before its segment is
//! looked at ([`World::covered_at`]).
//!
//! The bitangents of an expansion are made lazily ([`Batch`]): the discs that pass [`Room`]
//! wait in the heap, ordered by a lower bound on the estimate of any edge to them (the gap
//! between the two circles plus the heuristic at the nearer side of the far one), and a
//! disc's edges are made only when that bound pops. In a ring of 10⁵ objects (measured
//! before the core) 247,000 discs waited and 105,000 were released (the search ran 17 %
//! fewer instructions). The pop order is the eager search's: heap entries tie by
//! [`Order`], the place an edge had in the eager push order, and a batch pops before the
//! edges it may tie with, so the route is the same bit for bit.

use super::geometry::{tangents_from, unit, wall_crossings, Room, Sense};
use super::world::World;
use super::Route;
use crate::angle::rem_tau;
use crate::cspace::lens_half_angle;
use crate::tol::{ANGLE_EPS, SAME_POINT, SWEEP_SLACK};
use nalgebra::Point2;
use std::cmp::Ordering;
use std::collections::{BTreeSet, BinaryHeap};
use std::f64::consts::PI;

/// Largest angle of one side of an arc's circumscribed polygon (5°).
const ARC_STEP: f64 = PI / 36.0;

/// Relative slack taken off a [`Batch`]'s bounds, so that rounding never puts a bound above
/// the estimate of an edge it stands for (the estimates are sums of a few lengths).
const BOUND_SLACK: f64 = 1e-9;

/// The discs an expansion from a disc may send a bitangent to, waiting in the heap: the
/// first not yet released is queued under its bound, and its edges are made when that
/// bound pops.
#[derive(Debug)]
struct Batch {
    from: Leave,
    /// The expansion's order (place 0).
    order: Order,
    /// (lower bound on the estimate of any edge to the disc, local disc), ascending.
    waiting: Vec<(Key, u32)>,
    /// The first one not yet released.
    next: usize,
}

/// A length as a key that orders as [`f64::total_cmp`] does, compared as an integer: the
/// heap and the batches compare keys millions of times in a large route (a ring of 10⁵
/// objects, before the core: 247,000 waiting discs sorted, about 115,000 heap pushes), and
/// integer keys instead of `total_cmp`'s bit twiddling on both sides of every comparison
/// take 5 % off that search's instructions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Key(u64);

impl Key {
    /// The key of `x`: negative values with every bit flipped, the others with the sign bit
    /// set, so that unsigned order is `total_cmp`'s.
    fn of(x: f64) -> Key {
        let b = x.to_bits();
        Key(if b >> 63 == 1 { !b } else { b | 1 << 63 })
    }

    /// The length back.
    fn value(self) -> f64 {
        let b = self.0;
        f64::from_bits(if b >> 63 == 1 { b & !(1 << 63) } else { !b })
    }
}

/// A search state: where the path is after an edge.
#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    /// A point node (start, wall end, or a free-arc end of the goal).
    Point(u32),
    /// On local disc `disc` at angle `angle`, going round it in `sense`.
    Disc { disc: u32, sense: Sense, angle: f64 },
    /// Touching the goal.
    Goal,
}

/// A state as a key of the closed set (the angle by its bits: states are found again only
/// when computed the same way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum StateKey {
    Point(u32),
    Disc(u32, Sense, u64),
    Goal,
}

impl State {
    fn key(self) -> StateKey {
        match self {
            State::Point(k) => StateKey::Point(k),
            State::Disc { disc, sense, angle } => StateKey::Disc(disc, sense, angle.to_bits()),
            State::Goal => StateKey::Goal,
        }
    }
}

/// An arc along a disc: local disc, start angle, signed sweep (positive CCW).
#[derive(Debug, Clone, Copy)]
struct Arc {
    disc: u32,
    from: f64,
    sweep: f64,
}

/// A lazily checked edge: an optional arc along the parent's disc, then a segment.
#[derive(Debug, Clone, Copy)]
struct Edge {
    /// The settled state it leaves from (an index into `settled`); `None` for the seed.
    parent: Option<u32>,
    to: State,
    arc: Option<Arc>,
    seg: (Point2<f64>, Point2<f64>),
    /// Path length from the start to the end of this edge.
    cost: f64,
}

/// Where an edge stands in the push order of an eager search (every edge of an expansion
/// queued when its state settles): the expansion (0 for the seed, then one more than the
/// settled state's index) and the edge's place within it. Ties between equal estimates go
/// to the smaller `Order`, as they went to the earlier pushed edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Order {
    expansion: u32,
    place: u32,
}

/// What a heap entry stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Item {
    /// The edge of that index.
    Edge(u32),
    /// The next waiting disc of the batch of that index.
    Batch(u32),
}

/// A heap entry: (estimated total, order, item); the smallest estimate pops first, ties by
/// the smaller order, then a batch before an edge (a batch's order is its expansion's
/// first place, and the edges it makes come after it).
#[derive(Clone, Copy, PartialEq)]
struct Entry(Key, Order, Item);
impl Eq for Entry {}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        let is_edge = |i: Item| matches!(i, Item::Edge(_));
        o.0.cmp(&self.0)
            .then(o.1.cmp(&self.1))
            .then(is_edge(o.2).cmp(&is_edge(self.2)))
    }
}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// How a [`Search`] ended.
#[derive(Debug)]
pub(super) enum Outcome {
    /// The shortest path.
    Found(Route),
    /// No path at all in this world: the search ran out without the limit cutting any
    /// edge. More obstacles would not make one, so a caller with a subset of the obstacles
    /// may stop.
    Unreachable,
    /// No path within the limit; a longer one may exist.
    BeyondLimit,
}

/// One shortest-path search in a [`World`], paths no longer than `limit`.
pub(super) struct Search<'w> {
    world: &'w World<'w>,
    start: Point2<f64>,
    limit: f64,
    /// Whether the limit cut an edge.
    cut: bool,
    /// Point nodes: the start, free wall ends, then the goal's free-arc ends.
    points: Vec<Point2<f64>>,
    /// Index of the first goal vertex in `points` (reaching one touches the goal).
    first_terminal: usize,
    /// Per local disc: goal vertices on it, as (point index, angle on that disc).
    on_disc: Vec<Vec<(u32, f64)>>,
    edges: Vec<Edge>,
    /// The expansions' waiting bitangent discs.
    batches: Vec<Batch>,
    /// Per local disc: a lower bound on the heuristic anywhere on its circle.
    goal_gap: Vec<f64>,
    /// The order the next eagerly pushed edge gets.
    next: Order,
    heap: BinaryHeap<Entry>,
    closed: BTreeSet<StateKey>,
    /// Edges that settled a state, in order; an edge's parent indexes this list.
    settled: Vec<u32>,
}

/// The edges a search allocates room for at once (its heap as many, its batches a quarter,
/// its settled list half): the N = 100 leg's search grew its vectors 17 times from empty.
const SEARCH_CAPACITY: usize = 128;

impl<'w> Search<'w> {
    /// The point nodes of `world` for a path from `start`, and the seed.
    pub(super) fn new(world: &'w World<'w>, start: Point2<f64>, limit: f64) -> Self {
        let mut points: Vec<Point2<f64>> = vec![start];
        points.extend(
            world
                .wall_ends
                .iter()
                .filter(|w| !world.inside_other(w, &[])),
        );
        let mut search = Search {
            world,
            start,
            limit,
            cut: false,
            first_terminal: points.len(),
            points,
            on_disc: vec![Vec::new(); world.goal_local()],
            // Sized for a short leg's search (about a hundred edges and a few dozen
            // batches and settled states at N = 100), grown past that.
            edges: Vec::with_capacity(SEARCH_CAPACITY),
            batches: Vec::with_capacity(SEARCH_CAPACITY / 4),
            goal_gap: Self::goal_gaps(world),
            next: Order {
                expansion: 0,
                place: 0,
            },
            heap: BinaryHeap::with_capacity(SEARCH_CAPACITY),
            closed: BTreeSet::new(),
            settled: Vec::with_capacity(SEARCH_CAPACITY / 2),
        };
        search.add_goal_vertices();
        search.seed();
        search
    }

    /// The goal's free-arc ends: where it meets another disc or a wall, outside every
    /// other disc and where the gripper may touch.
    fn add_goal_vertices(&mut self) {
        let world = self.world;
        let (goal, gl) = (world.goal(), world.goal_local());
        let mut found: Vec<(usize, u32, f64, Point2<f64>)> = Vec::new();
        let mut next = self.points.len() as u32;
        world.grid.for_each_in_box(
            Point2::new(goal.c.x - goal.r, goal.c.y - goal.r),
            Point2::new(goal.c.x + goal.r, goal.c.y + goal.r),
            |j| {
                if j == gl {
                    return;
                }
                let dj = world.discs[j].1;
                let v = goal.c - dj.c;
                let d = v.norm();
                if d >= dj.r + goal.r || d <= (dj.r - goal.r).abs() {
                    return;
                }
                let ca = lens_half_angle(d, dj.r, goal.r);
                let th = v.y.atan2(v.x);
                for a in [th - ca, th + ca] {
                    let p = dj.c + unit(a) * dj.r;
                    if !world.inside_other(&p, &[j, gl]) && world.may_touch_at(&p) {
                        // (`may_touch_at` keeps the point out of the walls too.)
                        found.push((j, next, a, p));
                        next += 1;
                    }
                }
            },
        );
        for (j, k, a, p) in found {
            self.on_disc[j].push((k, a));
            self.points.push(p);
        }
        for (p, q) in world.walls() {
            for x in wall_crossings(&goal, p, q, 0.0).into_iter().flatten() {
                if !world.inside_other(&x, &[gl]) && world.may_touch_at(&x) {
                    self.points.push(x);
                }
            }
        }
    }

    /// The start point, settled first.
    fn seed(&mut self) {
        self.edges.push(Edge {
            parent: None,
            to: State::Point(0),
            arc: None,
            seg: (self.start, self.start),
            cost: 0.0,
        });
        self.heap.push(Entry(
            Key::of(self.to_goal(&self.start)),
            self.next,
            Item::Edge(0),
        ));
    }

    /// Per local disc, a lower bound on the heuristic on its circle (0 for the goal): the
    /// gap between it and the goal, or round the core from its centre less its radius
    /// where the disc lies outside the core (each of its points is then as far from its
    /// centre round the core as straight).
    fn goal_gaps(world: &World) -> Vec<f64> {
        let goal = world.goal();
        world
            .discs
            .iter()
            .map(|(_, d)| {
                let centres = match world.core {
                    Some(core) if core.misses(d) => core.around(&d.c, &goal.c),
                    _ => (d.c - goal.c).norm(),
                };
                (centres - d.r - goal.r).max(0.0)
            })
            .collect()
    }

    /// The heuristic: the distance from `p` to the goal's centre round the core (straight
    /// without one), less the goal's radius. A path to any point of the goal's circle is at
    /// least that long (the core lies outside the goal), and the heuristic is consistent.
    fn to_goal(&self, p: &Point2<f64>) -> f64 {
        let goal = self.world.goal();
        let centre = match self.world.core {
            Some(core) => core.around(p, &goal.c),
            None => (p - goal.c).norm(),
        };
        (centre - goal.r).max(0.0)
    }

    /// Whether reaching `s` touches the goal.
    fn is_terminal(&self, s: State) -> bool {
        match s {
            State::Goal => true,
            State::Point(k) => k as usize >= self.first_terminal,
            State::Disc { .. } => false,
        }
    }

    /// Queue `e` as the next edge of the current expansion.
    fn push(&mut self, e: Edge) {
        let order = self.next;
        self.next.place += 1;
        self.push_at(e, order);
    }

    /// Queue `e` with `order` if its estimate is within the limit.
    fn push_at(&mut self, e: Edge, order: Order) {
        let f = e.cost
            + if matches!(e.to, State::Goal) {
                0.0
            } else {
                self.to_goal(&e.seg.1)
            };
        if f <= self.limit {
            self.edges.push(e);
            let ei = (self.edges.len() - 1) as u32;
            self.heap.push(Entry(Key::of(f), order, Item::Edge(ei)));
        } else {
            self.cut = true;
        }
    }

    /// Run to the goal: the [`Route`] (see [`Outcome`]).
    pub(super) fn run(mut self) -> Outcome {
        while let Some(Entry(_, _, item)) = self.heap.pop() {
            let ei = match item {
                Item::Edge(ei) => ei,
                Item::Batch(bi) => {
                    self.release(bi as usize);
                    continue;
                }
            };
            let e = self.edges[ei as usize];
            let key = e.to.key();
            if self.closed.contains(&key) || !self.edge_is_free(&e) {
                continue;
            }
            self.closed.insert(key);
            let idx = self.settled.len() as u32;
            self.settled.push(ei);
            if self.is_terminal(e.to) {
                return Outcome::Found(self.rebuild());
            }
            self.next = Order {
                expansion: idx + 1,
                place: 0,
            };
            match e.to {
                State::Point(_) => self.expand_from_point(idx, e.seg.1, e.cost),
                State::Disc { disc, sense, angle } => {
                    self.expand_from_disc(idx, disc, sense, angle, e.cost)
                }
                State::Goal => {}
            }
        }
        if self.cut {
            Outcome::BeyondLimit
        } else {
            Outcome::Unreachable
        }
    }

    /// The lazy check of the edge that leads to a state: its arc is free (and, sliding
    /// into a goal vertex, lies where the gripper may touch), its segment is free (and,
    /// arriving at the goal, lies where the gripper may touch).
    fn edge_is_free(&self, e: &Edge) -> bool {
        if e.parent.is_none() {
            return true;
        }
        let world = self.world;
        let reaches_goal = self.is_terminal(e.to);
        let (p, q) = e.seg;
        if let Some(Arc { disc, from, sweep }) = e.arc {
            let (lo, len) = if sweep >= 0.0 {
                (from, sweep)
            } else {
                (from + sweep, -sweep)
            };
            if !world.arc_free(disc as usize, rem_tau(lo), len) {
                return false;
            }
            if reaches_goal && p == q {
                let d = world.discs[disc as usize].1;
                let on_arc = |k: i32| d.c + unit(from + sweep * f64::from(k) / 4.0) * d.r;
                if !(0..=4).all(|k| world.may_touch_at(&on_arc(k))) {
                    return false;
                }
            }
        }
        if p != q && !world.segment_free(&p, &q) {
            return false;
        }
        !(reaches_goal && p != q && !world.segment_may_touch(&p, &q))
    }

    /// From a point: tangents to every disc, segments to every other point node, and the
    /// radial segment onto the goal.
    fn expand_from_point(&mut self, parent: u32, here: Point2<f64>, cost: f64) {
        let world = self.world;
        for (k, dk) in world.discs.iter().enumerate().take(world.goal_local()) {
            let Some(angles) = tangents_from(&here, &dk.1) else {
                continue;
            };
            for a in angles {
                let t = dk.1.c + unit(a) * dk.1.r;
                if let Some(sense) = Sense::of(t - dk.1.c, t - here) {
                    self.push(Edge {
                        parent: Some(parent),
                        to: State::Disc {
                            disc: k as u32,
                            sense,
                            angle: a,
                        },
                        arc: None,
                        seg: (here, t),
                        cost: cost + (t - here).norm(),
                    });
                }
            }
        }
        for k in 0..self.points.len() {
            let q = self.points[k];
            if q != here {
                self.push(Edge {
                    parent: Some(parent),
                    to: State::Point(k as u32),
                    arc: None,
                    seg: (here, q),
                    cost: cost + (q - here).norm(),
                });
            }
        }
        let goal = world.goal();
        let v = here - goal.c;
        let d = v.norm();
        if d > goal.r {
            let foot = goal.c + v * (goal.r / d);
            self.push(Edge {
                parent: Some(parent),
                to: State::Goal,
                arc: None,
                seg: (here, foot),
                cost: cost + d - goal.r,
            });
        }
    }

    /// From a disc: every edge starts with an arc round it in the sense it was reached.
    fn expand_from_disc(&mut self, parent: u32, disc: u32, sense: Sense, angle: f64, cost: f64) {
        let from = Leave {
            parent,
            disc,
            sense,
            angle,
            cost,
            room: self.world.free_sweep(disc as usize, angle, sense) + SWEEP_SLACK,
        };
        self.wait_for_bitangents(from);
        self.next.place = Self::bitangent_place(self.world.discs.len(), 0);
        self.tangents_to_points(&from);
        self.radial_to_goal(&from);
        self.slides_to_goal_vertices(&from);
    }

    /// The place of bitangent `line` (0..4) to local disc `k` within its expansion: the
    /// eager search pushed them disc by disc, line by line, before any other edge.
    fn bitangent_place(k: usize, line: usize) -> u32 {
        (4 * k + line) as u32
    }

    /// The discs a bitangent leaving the current disc in its sense may reach, queued as a
    /// [`Batch`] by the lower bound of their edges' estimates.
    fn wait_for_bitangents(&mut self, from: Leave) {
        let world = self.world;
        let dj = world.discs[from.disc as usize].1;
        let room = Room::new(from.angle, from.room, from.sense);
        let mut waiting: Vec<(Key, u32)> = Vec::new();
        // Whole blocks first: a block no disc of which the room admits is skipped.
        let blocks = world.blocks.iter().filter(|(b, _)| {
            let v = b.centre - dj.c;
            room.is_none_or(|room| room.admits_within(v, v.norm(), b.spread, dj.r, b.r_max))
        });
        for k in blocks.flat_map(|(_, ids)| ids).map(|&k| k as usize) {
            if k == from.disc as usize {
                continue;
            }
            let dk = world.discs[k].1;
            let v = dk.c - dj.c;
            let d = v.norm();
            // No departure within the room is tangent to `dk`: skip the angles.
            if room.is_some_and(|room| !room.admits(v, d, [dj.r - dk.r, dj.r + dk.r])) {
                continue;
            }
            // Any edge to `dk` runs at least the gap between the circles, and ends where
            // the heuristic is at least `goal_gap`.
            let bound = from.cost + (d - dj.r - dk.r).max(0.0) + self.goal_gap[k];
            waiting.push((Key::of(bound - BOUND_SLACK * (1.0 + bound)), k as u32));
        }
        if waiting.is_empty() {
            return;
        }
        waiting.sort_unstable();
        let key = waiting[0].0;
        let order = Order {
            expansion: self.next.expansion,
            place: 0,
        };
        self.batches.push(Batch {
            from,
            order,
            waiting,
            next: 0,
        });
        let bi = (self.batches.len() - 1) as u32;
        self.heap.push(Entry(key, order, Item::Batch(bi)));
    }

    /// Pop the next waiting disc of batch `bi`, queue the batch again for the one after,
    /// and make the disc's bitangents.
    fn release(&mut self, bi: usize) {
        let batch = &mut self.batches[bi];
        let (bound, k) = batch.waiting[batch.next];
        batch.next += 1;
        let (from, order) = (batch.from, batch.order);
        if let Some(&(key, _)) = batch.waiting.get(batch.next) {
            self.heap.push(Entry(key, order, Item::Batch(bi as u32)));
        }
        self.bitangents_to(&from, order.expansion, k as usize, bound.value());
    }

    /// The bitangents from the current disc of `from` to local disc `k` that leave in its
    /// sense, queued in the places the eager search gave them; `bound` is the batch's lower
    /// bound on their estimates (checked in debug builds).
    fn bitangents_to(&mut self, from: &Leave, expansion: u32, k: usize, bound: f64) {
        let world = self.world;
        let dj = world.discs[from.disc as usize].1;
        let dk = world.discs[k].1;
        let v = dk.c - dj.c;
        let d = v.norm();
        let th = v.y.atan2(v.x);
        let mut lines: [Option<(f64, f64)>; 4] = [None; 4];
        if d > (dj.r - dk.r).abs() {
            let al = ((dj.r - dk.r) / d).clamp(-1.0, 1.0).acos();
            lines[0] = Some((th + al, th + al));
            lines[1] = Some((th - al, th - al));
        }
        if d > dj.r + dk.r {
            let al = ((dj.r + dk.r) / d).clamp(-1.0, 1.0).acos();
            lines[2] = Some((th + al, th + al + PI));
            lines[3] = Some((th - al, th - al + PI));
        }
        for (line, (a1, a2)) in lines
            .into_iter()
            .enumerate()
            .filter_map(|(i, l)| l.map(|l| (i, l)))
        {
            // The cheap tests first: the departure must lie on the free arc, the arrival
            // outside every other disc.
            let Some(arc) = from.arc_to(a1, dj.r) else {
                continue;
            };
            if world.covered_at(k, a2) {
                continue;
            }
            let p1 = dj.c + unit(a1) * dj.r;
            let p2 = dk.c + unit(a2) * dk.r;
            let dir = p2 - p1;
            if Sense::of(p1 - dj.c, dir) != Some(from.sense) {
                continue;
            }
            let Some(arrive) = Sense::of(p2 - dk.c, dir) else {
                continue;
            };
            if world.blocked_near_ends(&p1, &p2) {
                continue;
            }
            let to = State::Disc {
                disc: k as u32,
                sense: arrive,
                angle: a2,
            };
            let order = Order {
                expansion,
                place: Self::bitangent_place(k, line),
            };
            let edge = from.edge(arc, to, (p1, p2), dir.norm());
            debug_assert!(
                edge.cost + self.to_goal(&p2) >= bound,
                "a batch's bound {bound} exceeds an edge's estimate"
            );
            self.push_at(edge, order);
        }
    }

    /// Tangents from the current disc towards point nodes (not the start).
    fn tangents_to_points(&mut self, from: &Leave) {
        let dj = self.world.discs[from.disc as usize].1;
        for k in 1..self.points.len() {
            let q = self.points[k];
            let Some(angles) = tangents_from(&q, &dj) else {
                continue;
            };
            for b in angles {
                let t = dj.c + unit(b) * dj.r;
                if Sense::of(t - dj.c, q - t) != Some(from.sense) {
                    continue;
                }
                let Some(arc) = from.arc_to(b, dj.r) else {
                    continue;
                };
                self.push(from.edge(arc, State::Point(k as u32), (t, q), (q - t).norm()));
            }
        }
    }

    /// Leave the current disc along a tangent from the goal's centre, which meets the goal
    /// radially.
    fn radial_to_goal(&mut self, from: &Leave) {
        let goal = self.world.goal();
        let dj = self.world.discs[from.disc as usize].1;
        let Some(angles) = tangents_from(&goal.c, &dj) else {
            return;
        };
        for b in angles {
            let t = dj.c + unit(b) * dj.r;
            let v = goal.c - t;
            let d = v.norm();
            if d <= goal.r || Sense::of(t - dj.c, v) != Some(from.sense) {
                continue;
            }
            let foot = t + v * ((d - goal.r) / d);
            let Some(arc) = from.arc_to(b, dj.r) else {
                continue;
            };
            // `cost + arc + d − r` in the order the length is summed everywhere.
            self.push(from.edge(arc, State::Goal, (t, foot), d).minus(goal.r));
        }
    }

    /// Slide along the current disc into a free-arc end of the goal that lies on it.
    fn slides_to_goal_vertices(&mut self, from: &Leave) {
        let r = self.world.discs[from.disc as usize].1.r;
        for i in 0..self.on_disc[from.disc as usize].len() {
            let (k, b) = self.on_disc[from.disc as usize][i];
            let p = self.points[k as usize];
            let Some(arc) = from.arc_to(b, r) else {
                continue;
            };
            self.push(from.edge(arc, State::Point(k), (p, p), 0.0));
        }
    }

    /// The settled chain from the start to the last settled state, as a [`Route`].
    fn rebuild(&self) -> Route {
        let last = self.edges[*self.settled.last().expect("the goal was settled") as usize];
        let mut chain: Vec<Edge> = Vec::new();
        let mut e = last;
        while let Some(parent) = e.parent {
            chain.push(e);
            e = self.edges[self.settled[parent as usize] as usize];
        }
        chain.reverse();
        let mut pts = vec![self.start];
        for e in &chain {
            if let Some(arc) = e.arc {
                self.arc_polygon(&arc, &mut pts);
                pts.push(e.seg.0);
            }
            pts.push(e.seg.1);
        }
        pts.dedup_by(|a, b| (*a - *b).norm() < SAME_POINT);
        let contact = *pts.last().expect("non-empty");
        Route {
            points: pts,
            length: last.cost,
            contact,
        }
    }

    /// The circumscribed polygon of `arc` (tangent to the circle at every ≤ 5° step), its
    /// vertices appended to `pts`; nothing for an arc of zero sweep.
    fn arc_polygon(&self, arc: &Arc, pts: &mut Vec<Point2<f64>>) {
        let d = self.world.discs[arc.disc as usize].1;
        if arc.sweep.abs() <= ANGLE_EPS {
            return;
        }
        let k = (arc.sweep.abs() / ARC_STEP).ceil().max(1.0) as usize;
        let step = arc.sweep / k as f64;
        let rr = d.r / (step.abs() / 2.0).cos();
        for m in 0..k {
            pts.push(d.c + unit(arc.from + step * (m as f64 + 0.5)) * rr);
        }
    }
}

/// Where an expansion from a disc starts: the settled state and how far round the disc
/// the path may run before something blocks it.
#[derive(Debug, Clone, Copy)]
struct Leave {
    parent: u32,
    disc: u32,
    sense: Sense,
    angle: f64,
    cost: f64,
    /// Upper bound on the free sweep, radians.
    room: f64,
}

impl Leave {
    /// The arc from the current angle to `b` in the current sense, if within `room`: the
    /// arc and its length on a circle of radius `r`.
    fn arc_to(&self, b: f64, r: f64) -> Option<(Arc, f64)> {
        let s = self.sense.ahead(self.angle, b);
        (s <= self.room).then_some((
            Arc {
                disc: self.disc,
                from: self.angle,
                sweep: self.sense.sign() * s,
            },
            s * r,
        ))
    }

    /// An edge: the arc, then segment `seg` of length `len`.
    fn edge(
        &self,
        (arc, arc_len): (Arc, f64),
        to: State,
        seg: (Point2<f64>, Point2<f64>),
        len: f64,
    ) -> Edge {
        Edge {
            parent: Some(self.parent),
            to,
            arc: Some(arc),
            seg,
            cost: self.cost + arc_len + len,
        }
    }
}

impl Edge {
    /// The same edge `r` shorter (a segment that stops on a circle of radius `r`).
    fn minus(mut self, r: f64) -> Edge {
        self.cost -= r;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`Key`] orders as `total_cmp` and gives the length back bit for bit: the edges of
    /// zero, the infinities, NaNs, neighbours of each, and random lengths of both signs.
    #[test]
    fn keys_order_as_total_cmp_and_round_trip() {
        let mut next = crate::test_rng::unit_stream(5);
        let special = [0.0, -0.0, 1e-300, -1e-300, f64::MIN_POSITIVE, f64::INFINITY];
        let mut xs: Vec<f64> = special
            .iter()
            .flat_map(|&x: &f64| [x, -x, x.next_up(), x.next_down()])
            .chain([f64::NAN, -f64::NAN, f64::MAX, f64::MIN])
            .collect();
        xs.extend((0..2_000).map(|_| (next() - 0.5) * 10f64.powi((next() * 40.0) as i32 - 20)));
        for &x in &xs {
            assert_eq!(Key::of(x).value().to_bits(), x.to_bits(), "{x:e}");
            for &y in &xs {
                assert_eq!(Key::of(x).cmp(&Key::of(y)), x.total_cmp(&y), "{x:e} {y:e}");
            }
        }
    }

    /// The heap pops the smallest estimate, then the smaller order, then a batch before an
    /// edge of the same estimate and order: the eager search's pop order.
    #[test]
    fn entries_pop_by_estimate_then_order_then_batch_first() {
        let at = |expansion, place| Order { expansion, place };
        let mut heap = BinaryHeap::new();
        heap.push(Entry(Key::of(2.0), at(1, 0), Item::Edge(0)));
        heap.push(Entry(Key::of(1.0), at(3, 8), Item::Edge(1)));
        heap.push(Entry(Key::of(1.0), at(3, 0), Item::Edge(2)));
        heap.push(Entry(Key::of(1.0), at(3, 0), Item::Batch(0)));
        heap.push(Entry(Key::of(1.0), at(2, 5), Item::Edge(3)));
        let popped: Vec<Item> = std::iter::from_fn(|| heap.pop().map(|e| e.2)).collect();
        assert_eq!(
            popped,
            [
                Item::Edge(3),
                Item::Batch(0),
                Item::Edge(2),
                Item::Edge(1),
                Item::Edge(0)
            ]
        );
    }
}
