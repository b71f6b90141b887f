//! The free-space boundary of a [`ShapeSpace`], from elements (arcs and segments), and the
//! reachability it gives — a type whose stages are named ([`Boundary::new`]: elements,
//! crossings, pieces; then loops, holes joined, components).
//!
//! *Elements*: a disc C-obstacle is one full circle; a rounded polygon is, counter-
//! clockwise, the arc round each vertex (from one edge's outward normal to the next's)
//! and the edge moved out by the radius, each joined to the next at a *joint*; the free
//! box is its four sides, counter-clockwise, joined at the corners. *Crossings*: every
//! point where elements of different owners meet gets one vertex id, shared by both
//! (computed once per pair, so the linking is symbolic, not by coordinates); an obstacle
//! element is also split where it crosses a side's line beyond the box, where what blocks
//! it changes from the walls to the outside. *Pieces*: between consecutive splits an
//! element's midpoint decides whether that stretch is free (on the table, outside every
//! other kept C-obstacle), outside the table beyond an open side and free there
//! (*exterior*: touchable from outside the table, as for discs), or blocked; runs of free
//! stretches are pieces, oriented with free space on the left (obstacles clockwise, the
//! box counter-clockwise). A piece ends where a free run ends: at a crossing or a joint.

use super::elements::{crossings, line_crossings, outline_elements, unit, Geom};
use super::{CObstacle, ShapeSpace};
use crate::grid::SpatialGrid;
use crate::removed::Removed;
use crate::scene::Side;
use crate::union_find::UnionFind;
use crate::Reachability;
use nalgebra::Point2;
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// Which C-obstacles of `space` the gripper point can touch from an open side with the
/// `removed` ones gone. Exact like [`crate::reachability`], by its rules generalised from
/// circles to arcs and segments; where rounding near a tangency leaves the loops inconsistent, decided on
/// the C-obstacles shrunk by [`crate::tol::TANGENCY_SHRINK_REL`] times the table's larger
/// side (at least 1 mm), as the disc path does.
pub fn shaped_reachability(space: &ShapeSpace, removed: &Removed) -> Reachability {
    if let Some(flags) = Boundary::new(space, removed).and_then(|b| b.reachable()) {
        return Reachability::from_flags(flags);
    }
    let shrink = crate::tol::TANGENCY_SHRINK_REL * space.bounds().size().max(1e-3);
    let flags = Boundary::new(&space.dilated(-shrink), removed)
        .and_then(|b| b.reachable())
        .unwrap_or_else(|| vec![false; space.len()]);
    Reachability::from_flags(flags)
}

/// Who an element bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Owner {
    Obstacle(u32),
    Side(Side),
}

/// One element of the boundary.
#[derive(Debug, Clone, Copy)]
struct Element {
    owner: Owner,
    geom: Geom,
    /// A full circle: its parameter wraps, and it has no joints.
    periodic: bool,
    /// The joint vertices at its two ends (unused when periodic).
    joints: [u32; 2],
}

/// A free stretch of an element, oriented with free space on the left.
#[derive(Debug, Clone, Copy)]
struct Piece {
    element: u32,
    /// The stretch's parameters, low to high (the traversal may run high to low).
    lo: f64,
    hi: f64,
    start: u32,
    end: u32,
}

/// The elements, their splits and the pieces of one shape space.
struct Boundary<'a> {
    space: &'a ShapeSpace,
    kept: Vec<bool>,
    elements: Vec<Element>,
    /// Per element: (parameter, vertex id or none for a split beyond the box).
    splits: Vec<Vec<(f64, Option<u32>)>>,
    /// Per element: the kept obstacles whose bounding discs meet its owner's.
    near: Vec<Vec<u32>>,
    next_vertex: u32,
    pieces: Vec<Piece>,
    /// Obstacles with a free stretch beyond an open side.
    exterior: Vec<bool>,
}

impl<'a> Boundary<'a> {
    /// The pieces of `space`'s free boundary with `removed` gone; `None` where rounding
    /// near a tangency made them inconsistent.
    fn new(space: &'a ShapeSpace, removed: &Removed) -> Option<Boundary<'a>> {
        let kept: Vec<bool> = (0..space.len())
            .map(|i| !removed.contains_index(i))
            .collect();
        let mut b = Boundary {
            space,
            exterior: vec![false; space.len()],
            kept,
            elements: Vec::new(),
            splits: Vec::new(),
            near: Vec::new(),
            next_vertex: 0,
            pieces: Vec::new(),
        };
        b.add_elements();
        b.cross();
        b.cut()?;
        Some(b)
    }

    fn vertex(&mut self) -> u32 {
        self.next_vertex += 1;
        self.next_vertex - 1
    }

    fn push(&mut self, owner: Owner, geom: Geom, periodic: bool, joints: [u32; 2]) {
        self.elements.push(Element {
            owner,
            geom,
            periodic,
            joints,
        });
        self.splits.push(Vec::new());
        self.near.push(Vec::new());
    }

    /// Stage 1: every kept obstacle's elements, then the box's sides.
    fn add_elements(&mut self) {
        let space = self.space;
        for (k, o) in space.obstacles().iter().enumerate() {
            if !self.kept[k] {
                continue;
            }
            let owner = Owner::Obstacle(k as u32);
            match o {
                CObstacle::Disc(d) => {
                    let geom = Geom::Arc {
                        c: d.c,
                        r: d.r,
                        a0: 0.0,
                        sweep: TAU,
                    };
                    self.push(owner, geom, true, [0, 0]);
                }
                CObstacle::Rounded { .. } => self.add_rounded(owner, o),
            }
        }
        let b = space.bounds();
        let corners: Vec<u32> = (0..4).map(|_| self.vertex()).collect();
        for (s, side) in Side::ALL.into_iter().enumerate() {
            let (p, q) = b.segment(side);
            self.push(
                Owner::Side(side),
                Geom::Seg { p, q },
                false,
                [corners[s], corners[(s + 1) % 4]],
            );
        }
    }

    /// A rounded polygon's elements ([`outline_elements`]), each joined to the next.
    fn add_rounded(&mut self, owner: Owner, o: &CObstacle) {
        let geoms = outline_elements(o);
        let m = geoms.len();
        let joints: Vec<u32> = (0..m).map(|_| self.vertex()).collect();
        for (i, geom) in geoms.into_iter().enumerate() {
            self.push(owner, geom, false, [joints[i], joints[(i + 1) % m]]);
        }
    }

    /// Stage 2: the crossings of every pair of elements of overlapping owners, and of
    /// every obstacle element with the four side lines.
    fn cross(&mut self) {
        let space = self.space;
        let kept_idx: Vec<usize> = (0..space.len()).filter(|&k| self.kept[k]).collect();
        let discs: Vec<(Point2<f64>, f64)> = kept_idx
            .iter()
            .map(|&k| space.obstacles()[k].bounding_disc())
            .collect();
        let centres: Vec<Point2<f64>> = discs.iter().map(|d| d.0).collect();
        let radii: Vec<f64> = discs.iter().map(|d| d.1).collect();
        // The elements of each kept obstacle, a contiguous range.
        let mut range: HashMap<u32, (usize, usize)> = HashMap::new();
        for (e, el) in self.elements.iter().enumerate() {
            if let Owner::Obstacle(k) = el.owner {
                range
                    .entry(k)
                    .and_modify(|r| r.1 = e + 1)
                    .or_insert((e, e + 1));
            }
        }
        let mut pairs = Vec::new();
        if !centres.is_empty() {
            let grid = SpatialGrid::new(&centres, &radii);
            // Each pair once (i < j).
            grid.for_each_overlapping_pair(&centres, &radii, 0.0, |i, j| {
                pairs.push((kept_idx[i] as u32, kept_idx[j] as u32));
            });
        }
        pairs.sort_unstable();
        for (a, b) in pairs {
            let (ra, rb) = (range[&a], range[&b]);
            for e in ra.0..ra.1 {
                self.near[e].push(b);
                for f in rb.0..rb.1 {
                    self.cross_pair(e, f);
                }
            }
            for f in rb.0..rb.1 {
                self.near[f].push(a);
            }
        }
        let sides = self.elements.len() - 4;
        for e in 0..sides {
            for s in sides..sides + 4 {
                self.cross_side_line(e, s);
            }
        }
    }

    /// The crossings of elements `e` and `f` (different obstacles).
    fn cross_pair(&mut self, e: usize, f: usize) {
        let (ge, gf) = (self.elements[e].geom, self.elements[f].geom);
        for (te, tf) in crossings(&ge, &gf) {
            let v = self.vertex();
            self.splits[e].push((te, Some(v)));
            self.splits[f].push((tf, Some(v)));
        }
    }

    /// Where obstacle element `e` crosses the line of side element `s`: a vertex shared
    /// with the side within the box's edge, a plain split beyond it.
    fn cross_side_line(&mut self, e: usize, s: usize) {
        let Geom::Seg { p, q } = self.elements[s].geom else {
            unreachable!("the box's sides are segments")
        };
        for (te, u) in line_crossings(&self.elements[e].geom, p, q) {
            if (0.0..=1.0).contains(&u) {
                let v = self.vertex();
                self.splits[e].push((te, Some(v)));
                self.splits[s].push((u, Some(v)));
            } else {
                self.splits[e].push((te, None));
            }
        }
    }

    /// Stage 3: classify each stretch between splits by its midpoint and keep the free
    /// runs as pieces; `None` when a free run ends where no vertex is.
    fn cut(&mut self) -> Option<()> {
        let space = self.space;
        // A side's stretches are tested against every obstacle whose bounding disc
        // reaches it (one that covers a whole side crosses none of it).
        let sides = self.elements.len() - 4;
        for s in sides..self.elements.len() {
            let Geom::Seg { p, q } = self.elements[s].geom else {
                unreachable!("the box's sides are segments")
            };
            self.near[s] = (0..space.len())
                .filter(|&k| self.kept[k])
                .filter(|&k| {
                    let (c, r) = space.obstacles()[k].bounding_disc();
                    crate::segment::segment_distance(c, c, p, q) < r
                })
                .map(|k| k as u32)
                .collect();
        }
        (0..self.elements.len()).try_for_each(|e| self.cut_element(e))
    }

    /// Element `e`'s stretches classified, its free runs added as pieces.
    fn cut_element(&mut self, e: usize) -> Option<()> {
        let el = self.elements[e];
        let mut splits = std::mem::take(&mut self.splits[e]);
        if !el.periodic {
            splits.push((0.0, Some(el.joints[0])));
            splits.push((el.geom.end(), Some(el.joints[1])));
        }
        splits.sort_by(|x, y| x.0.total_cmp(&y.0));
        let n = splits.len();
        // Stretch i runs from split i to split i + 1 (round a full circle, the last wraps
        // to the first; a circle nothing crosses is one stretch).
        let count = if el.periodic { n.max(1) } else { n - 1 };
        let bounds_of = |i: usize| {
            if n == 0 {
                return (0.0, TAU);
            }
            let t1 = splits[(i + 1) % n].0;
            (splits[i].0, if i + 1 == n { t1 + TAU } else { t1 })
        };
        let classes: Vec<Class> = (0..count)
            .map(|i| {
                let (t0, t1) = bounds_of(i);
                self.classify(e, 0.5 * (t0 + t1))
            })
            .collect();
        if classes.contains(&Class::Exterior) {
            self.mark_exterior(e);
        }
        let free: Vec<bool> = classes.iter().map(|&c| c == Class::Free).collect();
        for run in free_runs(&free, el.periodic) {
            let piece = match run {
                Run::Circle => {
                    let v = self.vertex();
                    (0.0, TAU, v, v)
                }
                Run::Stretches(at, last) => {
                    let lo = bounds_of(at).0;
                    let mut hi = bounds_of(last).1;
                    if hi < lo {
                        hi += TAU;
                    }
                    (lo, hi, splits[at].1?, splits[(last + 1) % n].1?)
                }
            };
            self.add_piece(e, piece);
        }
        Some(())
    }

    /// What the point at parameter `t` of element `e` is.
    fn classify(&self, e: usize, t: f64) -> Class {
        let el = &self.elements[e];
        let space = self.space;
        let (b, open) = (space.bounds(), space.open_sides());
        let m = el.geom.at(t);
        let blocked = self.near[e].iter().any(|&k| {
            Owner::Obstacle(k) != el.owner
                && self.kept[k as usize]
                && space.obstacles()[k as usize].contains_strictly(&m)
        });
        if blocked {
            return Class::Blocked;
        }
        if matches!(el.owner, Owner::Side(_)) || b.contains(&m, 0.0) {
            return Class::Free;
        }
        let beyond = |open_side: bool| {
            Side::ALL
                .into_iter()
                .any(|s| open.contains(s) == open_side && b.is_beyond(s, &m))
        };
        if beyond(true) && !beyond(false) {
            Class::Exterior
        } else {
            Class::Blocked
        }
    }

    /// Piece `(lo, hi, vertex at lo, vertex at hi)` of element `e`, oriented with free
    /// space on the left (an obstacle's run high to low).
    fn add_piece(&mut self, e: usize, (lo, hi, a, z): (f64, f64, u32, u32)) {
        let reversed = matches!(self.elements[e].owner, Owner::Obstacle(_));
        let (start, end) = if reversed { (z, a) } else { (a, z) };
        self.pieces.push(Piece {
            element: e as u32,
            lo,
            hi,
            start,
            end,
        });
    }

    fn mark_exterior(&mut self, e: usize) {
        if let Owner::Obstacle(k) = self.elements[e].owner {
            self.exterior[k as usize] = true;
        }
    }

    /// Stages 4–6: link the pieces into loops, join each hole to the loop its leftward ray
    /// meets first, and flag the obstacles with a piece on a component that has a piece on
    /// an open side, or a free stretch beyond one. `None` when the loops are inconsistent.
    fn reachable(&self) -> Option<Vec<bool>> {
        let loops = self.loops()?;
        let (mut uf, entry) = self.components(&loops)?;
        let mut flags = self.exterior.clone();
        for (l, lp) in loops.iter().enumerate() {
            if entry[&uf.find(l as u32)] {
                for &k in lp {
                    if let Owner::Obstacle(o) = self.elements[self.pieces[k].element as usize].owner
                    {
                        flags[o as usize] = true;
                    }
                }
            }
        }
        for (k, f) in flags.iter_mut().enumerate() {
            *f &= self.kept[k];
        }
        Some(flags)
    }

    /// The loops' components (each hole joined to the loop its leftward ray meets first)
    /// and, per component's root, whether it has a piece on an open side; `None` unless
    /// every component has exactly one counter-clockwise (outer) loop.
    fn components(&self, loops: &[Vec<usize>]) -> Option<(UnionFind, HashMap<u32, bool>)> {
        let mut loop_of = vec![0u32; self.pieces.len()];
        for (l, lp) in loops.iter().enumerate() {
            for &k in lp {
                loop_of[k] = l as u32;
            }
        }
        let mut uf = UnionFind::new(loops.len());
        let area: Vec<f64> = loops.iter().map(|lp| self.signed_area(lp)).collect();
        for (l, lp) in loops.iter().enumerate() {
            if area[l] < 0.0 {
                let hit = self.ray_hit(lp, l as u32, &loop_of)?;
                uf.union(l as u32, loop_of[hit]);
            }
        }
        let mut outer: HashMap<u32, u32> = HashMap::new();
        for (l, &a) in area.iter().enumerate() {
            if a > 0.0 {
                *outer.entry(uf.find(l as u32)).or_default() += 1;
            }
        }
        let open = self.space.open_sides();
        let mut entry: HashMap<u32, bool> = HashMap::new();
        for (l, lp) in loops.iter().enumerate() {
            let root = uf.find(l as u32);
            if outer.get(&root) != Some(&1) {
                return None;
            }
            let on_open = lp.iter().any(|&k| {
                matches!(self.elements[self.pieces[k].element as usize].owner,
                    Owner::Side(s) if open.contains(s))
            });
            *entry.entry(root).or_default() |= on_open;
        }
        Some((uf, entry))
    }

    /// The pieces linked end to start into loops.
    fn loops(&self) -> Option<Vec<Vec<usize>>> {
        let mut by_start: HashMap<u32, usize> = HashMap::with_capacity(self.pieces.len());
        for (k, p) in self.pieces.iter().enumerate() {
            if by_start.insert(p.start, k).is_some() {
                return None;
            }
        }
        let mut seen = vec![false; self.pieces.len()];
        let mut loops = Vec::new();
        for k0 in 0..self.pieces.len() {
            if seen[k0] {
                continue;
            }
            let mut lp = Vec::new();
            let mut k = k0;
            while !seen[k] {
                seen[k] = true;
                lp.push(k);
                k = *by_start.get(&self.pieces[k].end)?;
            }
            if k != k0 {
                return None;
            }
            loops.push(lp);
        }
        Some(loops)
    }

    /// The signed area a loop encloses (positive counter-clockwise).
    fn signed_area(&self, lp: &[usize]) -> f64 {
        lp.iter().map(|&k| self.piece_area(&self.pieces[k])).sum()
    }

    /// `½ ∮ x dy − y dx` along one piece in its traversal direction.
    fn piece_area(&self, p: &Piece) -> f64 {
        let el = &self.elements[p.element as usize];
        let reversed = matches!(el.owner, Owner::Obstacle(_));
        let (t0, t1) = if reversed { (p.hi, p.lo) } else { (p.lo, p.hi) };
        match el.geom {
            Geom::Seg { .. } => {
                let (a, b) = (el.geom.at(t0), el.geom.at(t1));
                0.5 * (a.x * b.y - a.y * b.x)
            }
            Geom::Arc { c, r, a0, .. } => {
                let (ua, ub) = (unit(a0 + t0), unit(a0 + t1));
                let d = ub - ua;
                0.5 * (r * (c.x * d.y - c.y * d.x) + r * r * (t1 - t0))
            }
        }
    }

    /// The piece (of another loop) that a ray from loop `l`'s leftmost point to the left
    /// meets first.
    fn ray_hit(&self, lp: &[usize], l: u32, loop_of: &[u32]) -> Option<usize> {
        let start = lp
            .iter()
            .map(|&k| self.leftmost(&self.pieces[k]))
            .min_by(|a, b| a.x.total_cmp(&b.x))?;
        let mut best: Option<(f64, usize)> = None;
        for (k, p) in self.pieces.iter().enumerate() {
            if loop_of[k] == l {
                continue;
            }
            for x in self.ray_crossings(p, start.y) {
                if x < start.x && best.is_none_or(|(bx, _)| x > bx) {
                    best = Some((x, k));
                }
            }
        }
        best.map(|(_, k)| k)
    }

    /// The leftmost point of a piece.
    fn leftmost(&self, p: &Piece) -> Point2<f64> {
        let g = self.elements[p.element as usize].geom;
        let mut pts = vec![g.at(p.lo), g.at(p.hi)];
        if let Geom::Arc { c, r, a0, .. } = g {
            let t = (PI - a0).rem_euclid(TAU);
            if (p.lo..=p.hi).contains(&t) || (p.lo..=p.hi).contains(&(t + TAU)) {
                pts.push(Point2::new(c.x - r, c.y));
            }
        }
        pts.into_iter()
            .min_by(|a, b| a.x.total_cmp(&b.x))
            .expect("two points")
    }

    /// The x of every point where piece `p` crosses the line `y`.
    fn ray_crossings(&self, p: &Piece, y: f64) -> Vec<f64> {
        let g = self.elements[p.element as usize].geom;
        match g {
            Geom::Seg { .. } => {
                let (a, b) = (g.at(p.lo), g.at(p.hi));
                if (a.y - y) * (b.y - y) > 0.0 || a.y == b.y {
                    return Vec::new();
                }
                vec![a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y)]
            }
            Geom::Arc { c, r, a0, .. } => {
                let dy = y - c.y;
                if dy.abs() >= r {
                    return Vec::new();
                }
                let dx = (r * r - dy * dy).sqrt();
                [c.x - dx, c.x + dx]
                    .into_iter()
                    .filter(|&x| {
                        let t = ((dy).atan2(x - c.x) - a0).rem_euclid(TAU);
                        (p.lo..=p.hi).contains(&t) || (p.lo..=p.hi).contains(&(t + TAU))
                    })
                    .collect()
            }
        }
    }
}

/// A maximal run of free stretches of an element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Run {
    /// A full circle free all round.
    Circle,
    /// Stretches `first ..= last` (round a full circle it may wrap past the last one).
    Stretches(usize, usize),
}

/// The maximal runs of free stretches; round a full circle (`periodic`) a run may wrap.
fn free_runs(free: &[bool], periodic: bool) -> Vec<Run> {
    let count = free.len();
    if periodic && free.iter().all(|&f| f) {
        return vec![Run::Circle];
    }
    // Walk from one after a blocked stretch (round a circle), so that no run is cut in two
    // by where the walk starts.
    let first = if periodic {
        free.iter().position(|&f| !f).map_or(0, |i| i + 1)
    } else {
        0
    };
    let mut runs = Vec::new();
    let mut i = 0;
    while i < count {
        if !free[(first + i) % count] {
            i += 1;
            continue;
        }
        let mut j = i;
        while j + 1 < count && free[(first + j + 1) % count] {
            j += 1;
        }
        runs.push(Run::Stretches((first + i) % count, (first + j) % count));
        i = j + 1;
    }
    runs
}

/// What a stretch of an element is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Class {
    /// On the table and outside every other kept C-obstacle.
    Free,
    /// Beyond an open side (and no closed side's line), outside every other C-obstacle.
    Exterior,
    /// Inside another C-obstacle, or beyond a closed side's line.
    Blocked,
}
