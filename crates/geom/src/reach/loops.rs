//! Linking the pieces into loops by their symbolic end vertices, and joining each hole
//! loop to the component it lies in.

use super::intervals::angle_in;
use super::{FreeBoundary, Piece, PieceGeom, VKey};
use crate::angle::{diamond, diamond_span_angle, diamond_unit};
use crate::cspace::Disc;
use crate::scene::Side;
use crate::tol::MIN_BUCKET;
use crate::union_find::UnionFind;
use nalgebra::{Point2, Vector2};
use std::collections::BTreeMap;

/// The diamond turn of `−x`, where a circle is leftmost.
pub(super) const WEST: f64 = 2.0;

impl FreeBoundary {
    /// Where piece `p` starts (an arc is traversed clockwise, from `a1`).
    pub(super) fn start_point(&self, p: &Piece) -> Point2<f64> {
        piece_start(&p.geom, &self.discs)
    }

    /// Where piece `p` ends (an arc at `a0`).
    pub(super) fn end_point(&self, p: &Piece) -> Point2<f64> {
        piece_end(&p.geom, &self.discs)
    }

    /// Link pieces into loops by their symbolic end vertices.
    pub(super) fn link(&mut self) {
        let mut next = self.successors();
        self.link_unmatched(&mut next);
        let np = self.pieces.len();
        let mut seen = vec![false; np];
        // Each loop is gathered here and stored at its size: one allocation a loop, where
        // growing each from empty took several on the long outer loops.
        let mut lp = Vec::new();
        for k in 0..np {
            if seen[k] {
                continue;
            }
            lp.clear();
            let mut cur = k;
            while !seen[cur] {
                seen[cur] = true;
                lp.push(cur as u32);
                match next.next[cur] {
                    Some(j) => cur = j as usize,
                    None => break,
                }
            }
            self.loops.push(lp.clone());
        }
    }

    /// Each piece's successor: the piece that starts at the vertex key it ends at (a full
    /// circle is its own). Ends whose key starts no free piece are left unmatched.
    fn successors(&self) -> Links {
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
        let mut links = Links {
            next: vec![None; np],
            has_pred: vec![false; np],
            unmatched: Vec::new(),
        };
        for k in 0..np {
            match self.pieces[k].end {
                None => links.next[k] = Some(k as u32),
                Some(e) => match find_start(&e) {
                    Some(j) if !links.has_pred[j as usize] => {
                        links.next[k] = Some(j);
                        links.has_pred[j as usize] = true;
                    }
                    _ => links.unmatched.push(k as u32),
                },
            }
        }
        links
    }

    /// Rounding near a degenerate configuration can leave a vertex seen from one side
    /// only; link such ends to the nearest start without a predecessor, and count them.
    fn link_unmatched(&mut self, links: &mut Links) {
        let np = self.pieces.len();
        for k in std::mem::take(&mut links.unmatched) {
            let e = self.end_point(&self.pieces[k as usize]);
            let best = (0..np)
                .filter(|&j| !links.has_pred[j] && self.pieces[j].start.is_some())
                .min_by(|&x, &y| {
                    let dx = (self.start_point(&self.pieces[x]) - e).norm();
                    let dy = (self.start_point(&self.pieces[y]) - e).norm();
                    dx.total_cmp(&dy).then(x.cmp(&y))
                });
            if let Some(j) = best {
                links.next[k as usize] = Some(j as u32);
                links.has_pred[j] = true;
                self.fallback_links.push(k);
            }
        }
    }

    /// The signed area enclosed by a loop: positive counter-clockwise.
    pub(super) fn signed_area(&self, lp: &[u32]) -> f64 {
        lp.iter()
            .map(|&k| piece_area(&self.pieces[k as usize].geom, &self.discs))
            .sum()
    }

    fn leftmost(&self, lp: &[u32]) -> Point2<f64> {
        leftmost_of(
            lp.iter().map(|&k| &self.pieces[k as usize].geom),
            &self.discs,
        )
    }

    /// The x of the nearest crossing of piece `k` with the ray going left from `p`, if any.
    pub(super) fn ray_hit(&self, k: usize, p: &Point2<f64>) -> Option<f64> {
        piece_ray_hit(&self.pieces[k].geom, &self.discs, p)
    }

    /// Join every clockwise (hole) loop to the loop its leftward ray hits first, then
    /// number the components.
    pub(super) fn join_holes(&mut self) {
        let nl = self.loops.len();
        let mut uf = UnionFind::new(nl);
        let mut loop_of = vec![0u32; self.pieces.len()];
        for (l, lp) in self.loops.iter().enumerate() {
            for &k in lp {
                loop_of[k as usize] = l as u32;
            }
        }
        self.areas = self.loops.iter().map(|lp| self.signed_area(lp)).collect();
        let holes: Vec<usize> = (0..nl).filter(|&l| self.areas[l] < 0.0).collect();
        if !holes.is_empty() {
            let rows = RayRows::new(self);
            for &h in &holes {
                if let Some(k) = self.first_hit_left(h, &rows, &loop_of) {
                    uf.union(h as u32, loop_of[k as usize]);
                }
            }
        }
        let mut comp_id: BTreeMap<u32, u32> = BTreeMap::new();
        self.component = (0..nl as u32)
            .map(|l| {
                let r = uf.find(l);
                let next = comp_id.len() as u32;
                *comp_id.entry(r).or_insert(next)
            })
            .collect();
        self.ncomp = comp_id.len();
    }

    /// The piece (not of hole `h` itself) that the ray going left from `h`'s leftmost
    /// point hits first; ties by the lower piece index.
    fn first_hit_left(&self, h: usize, rows: &RayRows, loop_of: &[u32]) -> Option<u32> {
        let p = self.leftmost(&self.loops[h]);
        let mut best: Option<(f64, u32)> = None;
        for &k in &rows.buckets[rows.bucket(p.y)] {
            if loop_of[k as usize] as usize == h {
                continue;
            }
            if let Some(x) = self.ray_hit(k as usize, &p) {
                if best.is_none_or(|(bx, bk)| x > bx || (x == bx && k < bk)) {
                    best = Some((x, k));
                }
            }
        }
        best.map(|(_, k)| k)
    }
}

/// Where a piece starts (an arc is traversed clockwise, from `a1`).
fn piece_start(geom: &PieceGeom, discs: &[Disc]) -> Point2<f64> {
    match *geom {
        PieceGeom::Arc { disc, a1, .. } => on_circle(&discs[disc as usize], a1),
        PieceGeom::Side { p, .. } => p,
    }
}

/// Where a piece ends (an arc at `a0`).
fn piece_end(geom: &PieceGeom, discs: &[Disc]) -> Point2<f64> {
    match *geom {
        PieceGeom::Arc { disc, a0, .. } => on_circle(&discs[disc as usize], a0),
        PieceGeom::Side { q, .. } => q,
    }
}

/// The point at diamond turn `a` on the circle of `d`.
fn on_circle(d: &Disc, a: f64) -> Point2<f64> {
    d.c + diamond_unit(a) * d.r
}

/// The leftmost point of a loop's pieces, taken in loop order (the first of equal ones):
/// where the ray that joins a hole to its component starts.
pub(super) fn leftmost_of<'p>(
    pieces: impl Iterator<Item = &'p PieceGeom>,
    discs: &[Disc],
) -> Point2<f64> {
    let mut best = Point2::new(f64::INFINITY, 0.0);
    for geom in pieces {
        let westmost = match *geom {
            PieceGeom::Arc { disc, a0, a1 } if angle_in(WEST, a0, a1) => {
                let d = discs[disc as usize];
                Some(Point2::new(d.c.x - d.r, d.c.y))
            }
            _ => None,
        };
        for c in [piece_start(geom, discs), piece_end(geom, discs)]
            .into_iter()
            .chain(westmost)
        {
            if c.x < best.x {
                best = c;
            }
        }
    }
    best
}

/// A piece's term of a loop's signed area (½ ∮ x dy − y dx along it).
pub(super) fn piece_area(geom: &PieceGeom, discs: &[Disc]) -> f64 {
    match *geom {
        PieceGeom::Arc { disc, a0, a1 } => {
            let d = discs[disc as usize];
            // Clockwise from a1 to a0: the angle it turns through is negative.
            let (p1, p2) = (diamond_unit(a1), diamond_unit(a0));
            0.5 * (-d.r * d.r * diamond_span_angle(a0, a1) + d.c.x * d.r * (p2.y - p1.y)
                - d.c.y * d.r * (p2.x - p1.x))
        }
        PieceGeom::Side { p, q, .. } => 0.5 * (p.x * q.y - q.x * p.y),
    }
}

/// The x of the nearest crossing of a piece with the ray going left from `p`, if any.
pub(super) fn piece_ray_hit(geom: &PieceGeom, discs: &[Disc], p: &Point2<f64>) -> Option<f64> {
    match *geom {
        PieceGeom::Arc { disc, a0, a1 } => {
            let d = discs[disc as usize];
            let dy = p.y - d.c.y;
            if dy.abs() >= d.r {
                return None;
            }
            let dx = (d.r * d.r - dy * dy).sqrt();
            let mut best: Option<f64> = None;
            for sx in [dx, -dx] {
                let x = d.c.x + sx;
                if x < p.x && angle_in(diamond(Vector2::new(sx, dy)), a0, a1) {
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

/// Successor links under construction.
struct Links {
    next: Vec<Option<u32>>,
    has_pred: Vec<bool>,
    unmatched: Vec<u32>,
}

/// Pieces bucketed by y so that each leftward ray looks at few pieces.
struct RayRows {
    lo_y: f64,
    height: f64,
    buckets: Vec<Vec<u32>>,
}

impl RayRows {
    fn new(fb: &FreeBoundary) -> RayRows {
        let extents: Vec<(f64, f64)> = fb
            .pieces
            .iter()
            .map(|p| match p.geom {
                PieceGeom::Arc { disc, .. } => {
                    let d = fb.discs[disc as usize];
                    (d.c.y - d.r, d.c.y + d.r)
                }
                PieceGeom::Side { p, q, .. } => (p.y.min(q.y), p.y.max(q.y)),
            })
            .collect();
        let mut lo_y = f64::INFINITY;
        let mut hi_y = f64::NEG_INFINITY;
        for &(a, b) in &extents {
            lo_y = lo_y.min(a);
            hi_y = hi_y.max(b);
        }
        let nb = ((fb.pieces.len() as f64).sqrt() as usize).clamp(1, 4096);
        let mut rows = RayRows {
            lo_y,
            height: ((hi_y - lo_y) / nb as f64).max(MIN_BUCKET),
            buckets: vec![Vec::new(); nb],
        };
        for (k, &(a, b)) in extents.iter().enumerate() {
            let (ka, kb) = (rows.bucket(a), rows.bucket(b));
            for bucket_k in &mut rows.buckets[ka..=kb] {
                bucket_k.push(k as u32);
            }
        }
        rows
    }

    fn bucket(&self, y: f64) -> usize {
        let nb = self.buckets.len();
        (((y - self.lo_y) / self.height).floor().max(0.0) as usize).min(nb - 1)
    }
}
