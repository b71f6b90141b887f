//! Exact free-space reachability.
//!
//! The free space is the table rectangle minus the open interiors of the kept C-space discs.
//! Its boundary is made of *pieces*: arcs of kept circles that lie inside the table and
//! outside every other kept disc, and stretches of the table's sides outside every disc.
//! Oriented with free space on the left (circles clockwise, the table counter-clockwise),
//! the pieces link at their end vertices (circle–circle intersections, circle–side
//! intersections, table corners) into closed loops. Each free component has one
//! counter-clockwise outer loop and zero or more clockwise hole loops; a hole is joined to
//! its component by casting a ray to the left from its leftmost point and taking the first
//! piece it hits, which bounds the same component.
//!
//! A kept disc is *reachable* when one of its arcs lies on a loop of a component that also
//! has a piece on an open side, or when part of its circle beyond an open side's line is
//! outside every other kept disc: beyond an open side nothing but discs blocks the gripper
//! (every point there outside the discs connects straight outward to `home`), so an object
//! whose C-space disc pokes out past an open edge can be touched from outside the table. Vertices are identified symbolically (which two circles,
//! which of their two intersections), not by coordinates, so the linking is exact whenever
//! no two boundaries are within rounding of tangency; scenes whose gaps are ≥ 1 µm away from
//! tangency are handled exactly.

use crate::cspace::CSpace;
use crate::grid::SpatialGrid;
use crate::scene::Side;
use crate::ObjIdx;
use nalgebra::Point2;
use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};

/// Symbolic name of a vertex of the free-space boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum VKey {
    /// Intersection of circles `lo < hi`, on the left (`true`) or right of the line `lo → hi`.
    CircleCircle(u32, u32, bool),
    /// Intersection of a circle with a side; `high` = the one with the larger coordinate
    /// along the side's axis (x for bottom/top, y for left/right).
    CircleSide(u32, u8, bool),
    /// Table corner: 0 = (0,0), 1 = (w,0), 2 = (w,d), 3 = (0,d).
    Corner(u8),
}

#[derive(Debug, Clone, Copy)]
enum PieceGeom {
    /// The arc of circle `disc` covering CCW angles `[a0, a1]`, traversed clockwise.
    Arc { disc: u32, a0: f64, a1: f64 },
    /// A stretch of `side` from `p` to `q` (counter-clockwise around the table).
    Side {
        side: Side,
        p: Point2<f64>,
        q: Point2<f64>,
    },
}

#[derive(Debug, Clone, Copy)]
struct Piece {
    geom: PieceGeom,
    /// `None` for a full circle (a loop by itself).
    start: Option<VKey>,
    end: Option<VKey>,
}

/// An interval of blocked parameter with the vertex keys at its two ends.
#[derive(Debug, Clone, Copy)]
struct Blocked {
    lo: f64,
    hi: f64,
    lo_key: VKey,
    hi_key: VKey,
}

fn norm_angle(a: f64) -> f64 {
    let r = a.rem_euclid(TAU);
    if r >= TAU {
        0.0
    } else {
        r
    }
}

fn merge_sorted(iv: &mut [Blocked]) -> Vec<Blocked> {
    iv.sort_by(|a, b| a.lo.total_cmp(&b.lo).then(a.hi.total_cmp(&b.hi)));
    let mut out: Vec<Blocked> = Vec::with_capacity(iv.len());
    for &mut b in iv {
        match out.last_mut() {
            Some(last) if b.lo <= last.hi => {
                if b.hi > last.hi {
                    last.hi = b.hi;
                    last.hi_key = b.hi_key;
                }
            }
            _ => out.push(b),
        }
    }
    out
}

/// The outward normal angle of a side and whether its "lo" end (angle φ − β) is the
/// high-coordinate intersection.
fn side_normal(side: Side) -> (f64, bool) {
    match side {
        Side::Bottom => (1.5 * PI, false),
        Side::Right => (0.0, false),
        Side::Top => (0.5 * PI, true),
        Side::Left => (PI, true),
    }
}

/// Signed distance of `c` from `side`'s line, positive inside the table.
fn inside_distance(cs: &CSpace, side: Side, c: &Point2<f64>) -> f64 {
    match side {
        Side::Bottom => c.y,
        Side::Right => cs.width() - c.x,
        Side::Top => cs.depth() - c.y,
        Side::Left => c.x,
    }
}

/// Which kept discs the gripper point can touch, given the removed set.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reachability {
    touchable: Vec<bool>,
}

impl Reachability {
    /// Whether kept disc `i` can be touched from an open side. Removed discs are never
    /// reported reachable.
    pub fn is_reachable(&self, i: ObjIdx) -> bool {
        self.touchable[i.index()]
    }

    /// All reachable discs, in index order.
    pub fn reachable(&self) -> Vec<ObjIdx> {
        self.touchable
            .iter()
            .enumerate()
            .filter(|(_, &t)| t)
            .map(|(i, _)| ObjIdx(i as u32))
            .collect()
    }

    /// The per-disc flags, indexed like the scene's objects.
    pub fn flags(&self) -> &[bool] {
        &self.touchable
    }
}

/// The free-space boundary of a C-space with some discs removed: pieces linked into loops.
#[derive(Debug, Clone)]
pub struct FreeBoundary {
    pieces: Vec<Piece>,
    /// Discs with a free arc beyond an open side (touchable from outside the table).
    exterior: Vec<bool>,
    /// Loops as lists of piece indices.
    loops: Vec<Vec<u32>>,
    /// Component id of each loop.
    component: Vec<u32>,
    ncomp: usize,
    discs: Vec<crate::cspace::Disc>,
    open: [bool; 4],
}

impl FreeBoundary {
    /// Build the boundary of the free space of `cs` with the discs flagged in `removed` taken
    /// away (`removed` may be shorter than the disc list; missing entries mean kept).
    pub fn new(cs: &CSpace, removed: &[bool]) -> FreeBoundary {
        let n = cs.len();
        let kept: Vec<bool> = (0..n)
            .map(|i| !removed.get(i).copied().unwrap_or(false))
            .collect();
        let discs = cs.discs().to_vec();
        let centres: Vec<Point2<f64>> = discs.iter().map(|d| d.c).collect();
        let radii: Vec<f64> = discs.iter().map(|d| d.r).collect();
        let grid = SpatialGrid::new(&centres, &radii);
        // Blocked intervals from circle–circle overlaps, both sides of each pair at once,
        // bucketed per disc (CSR). `covered` marks discs inside another disc.
        let mut covered = vec![false; n];
        let mut pairs: Vec<(u32, Blocked)> = Vec::new();
        grid.for_each_overlapping_pair(&centres, &radii, 0.0, |i, j| {
            if !(kept[i] && kept[j]) {
                return;
            }
            let (di, dj) = (discs[i], discs[j]);
            let v = dj.c - di.c;
            let d = v.norm();
            if d + di.r <= dj.r {
                covered[i] = true;
                return;
            }
            if d + dj.r <= di.r {
                covered[j] = true;
                return;
            }
            if d >= di.r + dj.r {
                return;
            }
            let theta = v.y.atan2(v.x);
            let (a, b) = (i as u32, j as u32); // i < j
            let ai = ((d * d + di.r * di.r - dj.r * dj.r) / (2.0 * d * di.r))
                .clamp(-1.0, 1.0)
                .acos();
            let aj = ((d * d + dj.r * dj.r - di.r * di.r) / (2.0 * d * dj.r))
                .clamp(-1.0, 1.0)
                .acos();
            // Seen from the lower index, θ+α is left of lo → hi; seen from the higher, right.
            let lo = norm_angle(theta - ai);
            pairs.push((
                a,
                Blocked {
                    lo,
                    hi: lo + 2.0 * ai,
                    lo_key: VKey::CircleCircle(a, b, false),
                    hi_key: VKey::CircleCircle(a, b, true),
                },
            ));
            let lo = norm_angle(theta + PI - aj);
            pairs.push((
                b,
                Blocked {
                    lo,
                    hi: lo + 2.0 * aj,
                    lo_key: VKey::CircleCircle(a, b, true),
                    hi_key: VKey::CircleCircle(a, b, false),
                },
            ));
        });
        let mut cstart = vec![0usize; n + 1];
        for (i, _) in &pairs {
            cstart[*i as usize + 1] += 1;
        }
        for k in 0..n {
            cstart[k + 1] += cstart[k];
        }
        let mut fill = cstart.clone();
        let mut blocked_cc: Vec<Blocked> = pairs.iter().map(|p| p.1).collect();
        for (i, bl) in &pairs {
            blocked_cc[fill[*i as usize]] = *bl;
            fill[*i as usize] += 1;
        }
        drop(pairs);

        let mut pieces: Vec<Piece> = Vec::new();
        let mut exterior = vec![false; n];
        let mut iv: Vec<Blocked> = Vec::new();
        // Circle arcs.
        for i in 0..n {
            if !kept[i] || covered[i] {
                continue;
            }
            let di = discs[i];
            iv.clear();
            iv.extend_from_slice(&blocked_cc[cstart[i]..cstart[i + 1]]);
            let mut all_blocked = false;
            if all_blocked {
                continue;
            }
            let n_cc = iv.len();
            for side in Side::ALL {
                let h = inside_distance(cs, side, &di.c);
                if h >= di.r {
                    continue;
                }
                if h <= -di.r {
                    all_blocked = true;
                    break;
                }
                let beta = (h / di.r).clamp(-1.0, 1.0).acos();
                let (phi, lo_high) = side_normal(side);
                let lo = norm_angle(phi - beta);
                let s = side.index() as u8;
                iv.push(Blocked {
                    lo,
                    hi: lo + 2.0 * beta,
                    lo_key: VKey::CircleSide(i as u32, s, lo_high),
                    hi_key: VKey::CircleSide(i as u32, s, !lo_high),
                });
            }
            if all_blocked {
                continue;
            }
            // The parts of the circle beyond an open side face the outside of the table,
            // where nothing but other discs blocks the gripper: touchable if any is free.
            let gaps_cc = circle_gaps(&mut iv[..n_cc].to_vec());
            for b in &iv[n_cc..] {
                if let (Some(gaps), true) = (&gaps_cc, self_open_side(cs, b)) {
                    if gaps.iter().any(|g| arcs_overlap(g.0, g.1, b.lo, b.hi)) {
                        exterior[i] = true;
                    }
                }
            }
            let Some(gaps) = circle_gaps(&mut iv) else {
                continue;
            };
            for (g0, g1, k0, k1) in gaps {
                pieces.push(Piece {
                    geom: PieceGeom::Arc {
                        disc: i as u32,
                        a0: g0,
                        a1: g1,
                    },
                    start: k1,
                    end: k0,
                });
            }
        }
        // Table sides.
        for side in Side::ALL {
            let (a, b) = cs.side_segment(side);
            let len = (b - a).norm();
            let dir = (b - a) / len;
            let s = side.index() as u8;
            // Along the traversal direction, t grows with the side's axis for bottom/right.
            let grows = matches!(side, Side::Bottom | Side::Right);
            let mut iv: Vec<Blocked> = Vec::new();
            let lo = Point2::new(a.x.min(b.x), a.y.min(b.y));
            let hi = Point2::new(a.x.max(b.x), a.y.max(b.y));
            grid.for_each_in_box(lo, hi, |k| {
                if !kept[k] {
                    return;
                }
                let dk = discs[k];
                let h = inside_distance(cs, side, &dk.c).abs();
                if h >= dk.r {
                    return;
                }
                let half = (dk.r * dk.r - h * h).sqrt();
                let tc = (dk.c - a).dot(&dir);
                iv.push(Blocked {
                    lo: tc - half,
                    hi: tc + half,
                    lo_key: VKey::CircleSide(k as u32, s, !grows),
                    hi_key: VKey::CircleSide(k as u32, s, grows),
                });
            });
            let m = merge_sorted(&mut iv);
            let corner_a = VKey::Corner(s);
            let corner_b = VKey::Corner((s + 1) % 4);
            let mut cur_t = 0.0;
            let mut cur_key = corner_a;
            let at = |t: f64| a + dir * t;
            for bl in &m {
                if bl.lo > cur_t && bl.lo > 0.0 {
                    let end_t = bl.lo.min(len);
                    let end_key = if bl.lo >= len { corner_b } else { bl.lo_key };
                    if end_t > cur_t {
                        pieces.push(Piece {
                            geom: PieceGeom::Side {
                                side,
                                p: at(cur_t),
                                q: at(end_t),
                            },
                            start: Some(cur_key),
                            end: Some(end_key),
                        });
                    }
                }
                if bl.hi > cur_t {
                    cur_t = bl.hi;
                    cur_key = bl.hi_key;
                }
                if cur_t >= len {
                    break;
                }
            }
            if cur_t < len {
                pieces.push(Piece {
                    geom: PieceGeom::Side {
                        side,
                        p: at(cur_t.max(0.0)),
                        q: b,
                    },
                    start: Some(cur_key),
                    end: Some(corner_b),
                });
            }
        }

        let mut fb = FreeBoundary {
            pieces,
            exterior,
            loops: Vec::new(),
            component: Vec::new(),
            ncomp: 0,
            discs,
            open: cs.open_flags(),
        };
        fb.link();
        fb.join_holes();
        fb
    }

    fn start_point(&self, p: &Piece) -> Point2<f64> {
        match p.geom {
            PieceGeom::Arc { disc, a1, .. } => {
                let d = self.discs[disc as usize];
                d.c + nalgebra::Vector2::new(a1.cos(), a1.sin()) * d.r
            }
            PieceGeom::Side { p, .. } => p,
        }
    }

    fn end_point(&self, p: &Piece) -> Point2<f64> {
        match p.geom {
            PieceGeom::Arc { disc, a0, .. } => {
                let d = self.discs[disc as usize];
                d.c + nalgebra::Vector2::new(a0.cos(), a0.sin()) * d.r
            }
            PieceGeom::Side { q, .. } => q,
        }
    }

    /// Link pieces into loops by their symbolic end vertices.
    fn link(&mut self) {
        let np = self.pieces.len();
        let mut by_start: Vec<(VKey, u32)> = self
            .pieces
            .iter()
            .enumerate()
            .filter_map(|(k, p)| p.start.map(|s| (s, k as u32)))
            .collect();
        by_start.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)));
        let find_start = |e: &VKey| {
            by_start
                .binary_search_by(|x| x.0.cmp(e))
                .ok()
                .map(|i| by_start[i].1)
        };
        let mut next: Vec<Option<u32>> = vec![None; np];
        let mut has_pred = vec![false; np];
        let mut unmatched: Vec<u32> = Vec::new();
        for (k, nk) in next.iter_mut().enumerate() {
            match self.pieces[k].end {
                None => *nk = Some(k as u32),
                Some(e) => match find_start(&e) {
                    Some(j) if !has_pred[j as usize] => {
                        *nk = Some(j);
                        has_pred[j as usize] = true;
                    }
                    _ => unmatched.push(k as u32),
                },
            }
        }
        // Rounding near a degenerate configuration can leave a vertex seen from one side
        // only; link such ends to the nearest start without a predecessor.
        for k in unmatched {
            let e = self.end_point(&self.pieces[k as usize]);
            let best = (0..np)
                .filter(|&j| !has_pred[j] && self.pieces[j].start.is_some())
                .min_by(|&x, &y| {
                    let dx = (self.start_point(&self.pieces[x]) - e).norm();
                    let dy = (self.start_point(&self.pieces[y]) - e).norm();
                    dx.total_cmp(&dy).then(x.cmp(&y))
                });
            if let Some(j) = best {
                next[k as usize] = Some(j as u32);
                has_pred[j] = true;
            }
        }
        let mut seen = vec![false; np];
        for k in 0..np {
            if seen[k] {
                continue;
            }
            let mut lp = Vec::new();
            let mut cur = k;
            while !seen[cur] {
                seen[cur] = true;
                lp.push(cur as u32);
                match next[cur] {
                    Some(j) => cur = j as usize,
                    None => break,
                }
            }
            self.loops.push(lp);
        }
    }

    fn signed_area(&self, lp: &[u32]) -> f64 {
        let mut a = 0.0;
        for &k in lp {
            match self.pieces[k as usize].geom {
                PieceGeom::Arc { disc, a0, a1 } => {
                    let d = self.discs[disc as usize];
                    // Clockwise from a1 to a0.
                    let (t1, t2) = (a1, a0);
                    a += 0.5
                        * (d.r * d.r * (t2 - t1) + d.c.x * d.r * (t2.sin() - t1.sin())
                            - d.c.y * d.r * (t2.cos() - t1.cos()));
                }
                PieceGeom::Side { p, q, .. } => a += 0.5 * (p.x * q.y - q.x * p.y),
            }
        }
        a
    }

    fn leftmost(&self, lp: &[u32]) -> Point2<f64> {
        let mut best = Point2::new(f64::INFINITY, 0.0);
        for &k in lp {
            let p = &self.pieces[k as usize];
            let mut cands = vec![self.start_point(p), self.end_point(p)];
            if let PieceGeom::Arc { disc, a0, a1 } = p.geom {
                if angle_in(PI, a0, a1) {
                    let d = self.discs[disc as usize];
                    cands.push(Point2::new(d.c.x - d.r, d.c.y));
                }
            }
            for c in cands {
                if c.x < best.x {
                    best = c;
                }
            }
        }
        best
    }

    /// The x of the nearest crossing of piece `k` with the ray going left from `p`, if any.
    fn ray_hit(&self, k: usize, p: &Point2<f64>) -> Option<f64> {
        match self.pieces[k].geom {
            PieceGeom::Arc { disc, a0, a1 } => {
                let d = self.discs[disc as usize];
                let dy = p.y - d.c.y;
                if dy.abs() >= d.r {
                    return None;
                }
                let dx = (d.r * d.r - dy * dy).sqrt();
                let mut best: Option<f64> = None;
                for sx in [dx, -dx] {
                    let x = d.c.x + sx;
                    if x < p.x && angle_in(dy.atan2(sx), a0, a1) {
                        best = Some(best.map_or(x, |b: f64| b.max(x)));
                    }
                }
                best
            }
            PieceGeom::Side {
                side: Side::Left | Side::Right,
                p: a,
                q: b,
            } => {
                let (lo, hi) = (a.y.min(b.y), a.y.max(b.y));
                (a.x < p.x && p.y >= lo && p.y <= hi).then_some(a.x)
            }
            PieceGeom::Side { .. } => None,
        }
    }

    /// Join every clockwise (hole) loop to the loop its leftward ray hits first.
    fn join_holes(&mut self) {
        let nl = self.loops.len();
        let mut uf: Vec<u32> = (0..nl as u32).collect();
        fn find(uf: &mut [u32], mut x: u32) -> u32 {
            while uf[x as usize] != x {
                uf[x as usize] = uf[uf[x as usize] as usize];
                x = uf[x as usize];
            }
            x
        }
        let mut loop_of = vec![0u32; self.pieces.len()];
        for (l, lp) in self.loops.iter().enumerate() {
            for &k in lp {
                loop_of[k as usize] = l as u32;
            }
        }
        let holes: Vec<usize> = (0..nl)
            .filter(|&l| self.signed_area(&self.loops[l]) < 0.0)
            .collect();
        if !holes.is_empty() {
            // Bucket pieces by y so that each ray looks at few pieces.
            let mut lo_y = f64::INFINITY;
            let mut hi_y = f64::NEG_INFINITY;
            let extents: Vec<(f64, f64)> = self
                .pieces
                .iter()
                .map(|p| match p.geom {
                    PieceGeom::Arc { disc, .. } => {
                        let d = self.discs[disc as usize];
                        (d.c.y - d.r, d.c.y + d.r)
                    }
                    PieceGeom::Side { p, q, .. } => (p.y.min(q.y), p.y.max(q.y)),
                })
                .collect();
            for &(a, b) in &extents {
                lo_y = lo_y.min(a);
                hi_y = hi_y.max(b);
            }
            let nb = ((self.pieces.len() as f64).sqrt() as usize).clamp(1, 4096);
            let bh = ((hi_y - lo_y) / nb as f64).max(1e-12);
            let bucket = |y: f64| (((y - lo_y) / bh).floor().max(0.0) as usize).min(nb - 1);
            let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); nb];
            for (k, &(a, b)) in extents.iter().enumerate() {
                for bucket_k in &mut buckets[bucket(a)..=bucket(b)] {
                    bucket_k.push(k as u32);
                }
            }
            for &h in &holes {
                let p = self.leftmost(&self.loops[h]);
                let mut best: Option<(f64, u32)> = None;
                for &k in &buckets[bucket(p.y)] {
                    if loop_of[k as usize] as usize == h {
                        continue;
                    }
                    if let Some(x) = self.ray_hit(k as usize, &p) {
                        if best.is_none_or(|(bx, bk)| x > bx || (x == bx && k < bk)) {
                            best = Some((x, k));
                        }
                    }
                }
                if let Some((_, k)) = best {
                    let (a, b) = (find(&mut uf, h as u32), find(&mut uf, loop_of[k as usize]));
                    if a != b {
                        uf[a.max(b) as usize] = a.min(b);
                    }
                }
            }
        }
        let mut comp_id: BTreeMap<u32, u32> = BTreeMap::new();
        self.component = (0..nl as u32)
            .map(|l| {
                let r = find(&mut uf, l);
                let next = comp_id.len() as u32;
                *comp_id.entry(r).or_insert(next)
            })
            .collect();
        self.ncomp = comp_id.len();
    }

    /// Number of free-space components (with at least one boundary piece).
    pub fn components(&self) -> usize {
        self.ncomp
    }

    /// Which kept discs are reachable from the open sides.
    pub fn reachability(&self) -> Reachability {
        let mut entry = vec![false; self.ncomp];
        for (l, lp) in self.loops.iter().enumerate() {
            if lp.iter().any(|&k| matches!(self.pieces[k as usize].geom, PieceGeom::Side { side, .. } if self.open[side.index()])) {
                entry[self.component[l] as usize] = true;
            }
        }
        let mut touchable = self.exterior.clone();
        for (l, lp) in self.loops.iter().enumerate() {
            if entry[self.component[l] as usize] {
                for &k in lp {
                    if let PieceGeom::Arc { disc, .. } = self.pieces[k as usize].geom {
                        touchable[disc as usize] = true;
                    }
                }
            }
        }
        Reachability { touchable }
    }
}

/// A free CCW arc `(a0, a1, key at a0, key at a1)` of a circle.
type Gap = (f64, f64, Option<VKey>, Option<VKey>);

/// The free CCW arcs `(a0, a1, key at a0, key at a1)` of a circle with the given blocked
/// intervals; `None` when it is fully covered. With nothing blocked, one full-circle arc
/// without end keys.
fn circle_gaps(iv: &mut [Blocked]) -> Option<Vec<Gap>> {
    if iv.iter().any(|b| b.hi - b.lo >= TAU) {
        return None;
    }
    if iv.is_empty() {
        return Some(vec![(0.0, TAU, None, None)]);
    }
    let mut m = merge_sorted(iv);
    // Wrap: intervals running past 2π swallow those at the start.
    let mut first = 0;
    while m.len() - first > 1 {
        let last = m[m.len() - 1];
        let f = m[first];
        if last.hi - TAU >= f.lo {
            let l = m.last_mut().expect("non-empty");
            if f.hi + TAU > l.hi {
                l.hi = f.hi + TAU;
                l.hi_key = f.hi_key;
            }
            first += 1;
        } else {
            break;
        }
    }
    let m = &m[first..];
    let last = m[m.len() - 1];
    if last.hi - TAU >= m[0].lo {
        return None;
    }
    let mut out = Vec::with_capacity(m.len());
    for k in 0..m.len() {
        let (g0, k0) = (m[k].hi, m[k].hi_key);
        let (g1, k1) = if k + 1 < m.len() {
            (m[k + 1].lo, m[k + 1].lo_key)
        } else {
            (m[0].lo + TAU, m[0].lo_key)
        };
        if g1 > g0 {
            out.push((g0, g1, Some(k0), Some(k1)));
        }
    }
    Some(out)
}

/// Whether a circle's blocked interval comes from an open side.
fn self_open_side(cs: &CSpace, b: &Blocked) -> bool {
    match b.lo_key {
        VKey::CircleSide(_, s, _) => cs.is_open(Side::ALL[s as usize]),
        _ => false,
    }
}

/// Whether CCW arcs `[a0, a1]` and `[b0, b1]` (angles may exceed 2π) share a stretch of
/// positive length.
fn arcs_overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> bool {
    [-2.0 * TAU, -TAU, 0.0, TAU, 2.0 * TAU]
        .iter()
        .any(|&sh| a0.max(b0 + sh) < a1.min(b1 + sh))
}

/// Whether angle `t` lies in the CCW interval `[a0, a1]` (`a0 ≥ 0`, `a1 − a0 ≤ 2π`).
fn angle_in(t: f64, a0: f64, a1: f64) -> bool {
    let t = norm_angle(t);
    (t >= a0 && t <= a1) || (t + TAU >= a0 && t + TAU <= a1)
}

/// Which C-space discs the gripper point can touch from an open side, with the discs
/// flagged in `removed` taken away. Exact (see the module docs).
pub fn reachability(cs: &CSpace, removed: &[bool]) -> Reachability {
    FreeBoundary::new(cs, removed).reachability()
}
