//! The reachability found by walking only the loops that matter: the whole-table answer
//! of [`super::reachability_with_touches`], at the cost of the discs on the boundary of the
//! free space the gripper enters (a third of them on the ring of 100, a twentieth on the
//! ring of 10⁴) instead of every disc's arcs.
//!
//! The full kernel cuts every kept circle into free arcs, links all of them into loops and
//! joins every hole to its component. A disc is reachable when one of its arcs lies on a
//! loop of an *entry* component (one with a free stretch of an open side), so only those
//! loops are needed, and they can be walked piece by piece, each disc's arcs found when the
//! walk first needs them ([`Cutter::disc_blocked`]: its overlaps, computed as the full cut
//! computes them, bit for bit):
//!
//! 1. Every free stretch of an open side starts a loop: the outer loop of an entry
//!    component (a component's stretches of the sides all lie on its outer loop).
//! 2. Every other loop of an entry component is a *hole*: the outer boundary of a cluster
//!    of overlapping discs that meets no side's line (a cluster that does is joined to the
//!    outside of the free box, so it bounds no hole). Each such cluster's leftmost point,
//!    the west point of its leftmost disc, lies on that hole loop; walk it, and cast the ray
//!    left from the loop's leftmost point, as the full kernel does: the first piece it
//!    crosses bounds the same component. Walk that piece's loop: counter-clockwise, it is
//!    the component's outer loop, and the component is an entry one exactly when that loop
//!    has a stretch of an open side (those were all walked in step 1); clockwise, it is
//!    another hole of the same component, decided the same way in turn.
//! 3. The discs whose circles reach past an open side are touchable from outside when a
//!    free part of them lies there (the full kernel's exterior flag), found from their
//!    arcs.
//!
//! The clusters come from a union–find over the overlapping pairs (a distance test each, no
//! arcs). Every piece is the full kernel's own, the walk follows the same vertex keys, the
//! holes cast the same rays from the same points and take the same first hit (ties by the
//! lower piece index, pieces numbered as the full kernel numbers them), and the touch
//! points are taken from the same arcs in the same order, so the answer is the full
//! kernel's bit for bit (tested against it). Where anything is not as a consistent
//! boundary has it (a vertex key no piece or two pieces start at, a walk that runs into
//! another loop, a hole whose ray meets nothing, two discs tied for a cluster's leftmost
//! point: all within rounding of tangency), the walk gives up and the full kernel decides,
//! as it did before the walk existed. (The full kernel also falls back to shrunk discs when
//! any component of the whole table lacks its outer loop; the walk does not look at
//! components it never enters, so on such a degenerate table its answer can differ there.)

use super::intervals::{angle_in, Blocked, Gap};
use super::loops::{leftmost_of, piece_area, piece_ray_hit, WEST};
use super::pieces::{Cutter, Scratch};
use super::seeded::{arc_point, ARC_NUDGE};
use super::{Piece, PieceGeom, Reachability, VKey};
use crate::cspace::CSpace;
use crate::removed::Removed;
use crate::scene::Side;
use crate::union_find::UnionFind;
use nalgebra::Point2;

/// A piece of the free-space boundary, ordered as the full kernel numbers its pieces:
/// every disc's arcs by disc and in the order its gaps are found, then the sides' stretches
/// in [`Side::ALL`] order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum PieceRef {
    /// Free arc `gap` of disc `disc`.
    Arc { disc: u32, gap: u32 },
    /// Side stretch `0` of [`Walk::sides`].
    Side(u32),
}

/// What decides whether a loop's component is an entry one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Status {
    /// Decided: the component has (`true`) or has not a free stretch of an open side.
    Entry(bool),
    /// A hole whose ray is being followed (met again: the holes' rays go round in a circle).
    Pending,
    /// A hole not decided yet.
    Hole,
}

/// A walked loop.
struct Loop {
    /// The pieces in loop order, from the lowest.
    pieces: Vec<PieceRef>,
    /// Clockwise: a hole of its component.
    hole: bool,
    status: Status,
}

/// The walk's state: the arcs found so far, the side stretches, the loops walked.
struct Walk<'a> {
    cutter: Cutter<'a>,
    scratch: Scratch,
    blocked: Vec<Blocked>,
    /// Per disc, where its arcs are in `arcs` (`None`: not found yet).
    span: Vec<Option<(u32, u32)>>,
    arcs: Vec<Gap>,
    /// The loop each arc is on, parallel to `arcs`.
    arc_loop: Vec<Option<u32>>,
    exterior: Vec<bool>,
    sides: Vec<Piece>,
    side_loop: Vec<Option<u32>>,
    loops: Vec<Loop>,
}

/// Which sides' lines a test looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Lines {
    /// The open sides'.
    Open,
    /// Every side's.
    Any,
}

/// Why the walk gave up: the boundary is not as a consistent one is (rounding near a
/// tangency); the full kernel decides instead.
struct GaveUp;

type Walked<T> = Result<T, GaveUp>;

/// [`super::reachability_with_touches`] found by the walk of the module doc, or `None`
/// where it gives up.
pub(super) fn walked_reachability_with_touches(
    cs: &CSpace,
    removed: &Removed,
) -> Option<(Reachability, Vec<Option<Point2<f64>>>)> {
    walked(cs, removed, |walk| walk.answer())
}

/// [`super::reachability`] found by the walk of the module doc, or `None` where it gives up.
pub(super) fn walked_reachability(cs: &CSpace, removed: &Removed) -> Option<Reachability> {
    walked(cs, removed, |walk| walk.flags())
}

/// `answer` of the walk of `cs` with the `removed` discs gone, `None` where it gives up.
fn walked<T>(cs: &CSpace, removed: &Removed, answer: impl FnOnce(Walk) -> T) -> Option<T> {
    let kept: Vec<bool> = (0..cs.len()).map(|i| !removed.contains_index(i)).collect();
    let mut walk = Walk::new(cs, &kept);
    walk.run().ok()?;
    Some(answer(walk))
}

impl<'a> Walk<'a> {
    fn new(cs: &'a CSpace, kept: &'a [bool]) -> Walk<'a> {
        let cutter = Cutter::new(cs, cs.discs(), kept);
        let mut sides = Vec::new();
        for side in Side::ALL {
            cutter.side_pieces(side, &mut sides);
        }
        let n = cs.len();
        Walk {
            cutter,
            scratch: Scratch::default(),
            blocked: Vec::new(),
            span: vec![None; n],
            arcs: Vec::new(),
            arc_loop: Vec::new(),
            exterior: vec![false; n],
            side_loop: vec![None; sides.len()],
            sides,
            loops: Vec::new(),
        }
    }

    /// Steps 1 to 3 of the module doc.
    fn run(&mut self) -> Walked<()> {
        self.walk_open_sides()?;
        self.find_exteriors();
        for m in self.floating_clusters()? {
            let hole = self.hole_through_west(m)?;
            self.decide(hole)?;
        }
        Ok(())
    }

    /// Step 1: the loop of every free stretch of an open side, an entry outer loop.
    fn walk_open_sides(&mut self) -> Walked<()> {
        let cs = self.cutter.cs;
        for k in 0..self.sides.len() {
            let PieceGeom::Side { side, .. } = self.sides[k].geom else {
                unreachable!("the sides' pieces are stretches of sides");
            };
            if cs.is_open(side) && self.side_loop[k].is_none() {
                let l = self.walk(PieceRef::Side(k as u32))?;
                if self.loops[l].status != Status::Entry(true) {
                    return Err(GaveUp);
                }
            }
        }
        Ok(())
    }

    /// Step 3: the arcs (and with them the exterior flag) of every kept disc whose circle
    /// reaches past an open side's line.
    fn find_exteriors(&mut self) {
        for i in 0..self.cutter.discs.len() {
            if self.cutter.kept[i] && self.reaches_past(i, Lines::Open) {
                self.arcs_of(i as u32);
            }
        }
    }

    /// Whether kept disc `i`'s circle reaches past the line of one of the `lines`.
    fn reaches_past(&self, i: usize, lines: Lines) -> bool {
        let (cs, d) = (self.cutter.cs, self.cutter.discs[i]);
        let b = cs.bounds();
        Side::ALL
            .iter()
            .any(|&s| (lines == Lines::Any || cs.is_open(s)) && b.inside_distance(s, &d.c) < d.r)
    }

    /// The leftmost disc of every cluster of overlapping kept discs that reaches past no
    /// side's line (each bounds a hole), in the order of the clusters' roots.
    fn floating_clusters(&self) -> Walked<Vec<u32>> {
        let (discs, kept) = (self.cutter.discs, self.cutter.kept);
        let mut clusters = UnionFind::new(discs.len());
        self.cutter.grid.for_each_overlapping_pair_among(
            &self.cutter.centres,
            &self.cutter.radii,
            0.0,
            |i| kept[i],
            |i, j| clusters.union(i as u32, j as u32),
        );
        // Per cluster: whether it reaches past a side, and its leftmost disc (tied or not).
        let mut touches_side = vec![false; discs.len()];
        let mut leftmost: Vec<Option<(f64, u32, bool)>> = vec![None; discs.len()];
        for i in (0..discs.len()).filter(|&i| kept[i]) {
            let root = clusters.find(i as u32) as usize;
            touches_side[root] |= self.reaches_past(i, Lines::Any);
            let west = discs[i].c.x - discs[i].r;
            leftmost[root] = Some(match leftmost[root] {
                Some((x, m, tied)) if x <= west => (x, m, tied || x == west),
                _ => (west, i as u32, false),
            });
        }
        let mut floating = Vec::new();
        for (root, left) in leftmost.into_iter().enumerate() {
            match left {
                Some(_) if touches_side[root] => {}
                Some((_, _, true)) => return Err(GaveUp),
                Some((_, m, false)) => floating.push(m),
                None => {}
            }
        }
        Ok(floating)
    }

    /// The loop through the west point of disc `m`, the leftmost of a cluster that meets
    /// no side: a hole, walked if it was not.
    fn hole_through_west(&mut self, m: u32) -> Walked<usize> {
        let (start, len) = self.arcs_of(m);
        let gap = (0..len)
            .find(|&g| {
                let (a0, a1, ..) = self.arcs[(start + g) as usize];
                angle_in(WEST, a0, a1)
            })
            .ok_or(GaveUp)?;
        let at = PieceRef::Arc { disc: m, gap };
        let l = match self.loop_of(at) {
            Some(l) => l as usize,
            None => self.walk(at)?,
        };
        if self.loops[l].hole {
            Ok(l)
        } else {
            Err(GaveUp)
        }
    }

    /// Decide hole `h`: follow the rays from hole to hole until one meets a decided loop.
    fn decide(&mut self, h: usize) -> Walked<()> {
        let mut chain = vec![h];
        let answer = loop {
            let cur = *chain.last().expect("a hole at least");
            match self.loops[cur].status {
                Status::Entry(e) => break e,
                Status::Pending => return Err(GaveUp),
                Status::Hole => {}
            }
            self.loops[cur].status = Status::Pending;
            let hit = self.first_hit_left(cur)?;
            let l = match self.loop_of(hit) {
                Some(l) => l as usize,
                None => self.walk(hit)?,
            };
            match self.loops[l].status {
                Status::Entry(e) => break e,
                Status::Pending => return Err(GaveUp),
                Status::Hole => chain.push(l),
            }
        };
        for l in chain {
            self.loops[l].status = Status::Entry(answer);
        }
        Ok(())
    }

    /// The piece (not of loop `h`) that the ray going left from `h`'s leftmost point
    /// crosses first; ties by the lower piece.
    fn first_hit_left(&mut self, h: usize) -> Walked<PieceRef> {
        let geoms: Vec<PieceGeom> = self.loops[h].pieces.iter().map(|&p| self.geom(p)).collect();
        let p = leftmost_of(geoms.iter(), self.cutter.discs);
        let mut near: Vec<u32> = Vec::new();
        self.cutter.grid.for_each_in_box(
            Point2::new(f64::NEG_INFINITY, p.y),
            Point2::new(p.x, p.y),
            |j| near.push(j as u32),
        );
        let mut best: Option<(f64, PieceRef)> = None;
        let consider = |x: f64, at: PieceRef, best: &mut Option<(f64, PieceRef)>| {
            if best.is_none_or(|(bx, b)| x > bx || (x == bx && at < b)) {
                *best = Some((x, at));
            }
        };
        for j in near {
            if !self.cutter.kept[j as usize] {
                continue;
            }
            let (start, len) = self.arcs_of(j);
            for g in 0..len {
                let at = PieceRef::Arc { disc: j, gap: g };
                if self.arc_loop[(start + g) as usize] == Some(h as u32) {
                    continue;
                }
                if let Some(x) = piece_ray_hit(&self.geom(at), self.cutter.discs, &p) {
                    consider(x, at, &mut best);
                }
            }
        }
        for k in 0..self.sides.len() {
            if self.side_loop[k] == Some(h as u32) {
                continue;
            }
            if let Some(x) = piece_ray_hit(&self.sides[k].geom, self.cutter.discs, &p) {
                consider(x, PieceRef::Side(k as u32), &mut best);
            }
        }
        best.map(|(_, at)| at).ok_or(GaveUp)
    }

    /// Walk the loop through piece `from` (on no loop yet), store it from its lowest piece
    /// with its status (counter-clockwise: decided by its stretches of open sides;
    /// clockwise: a hole), and return its index.
    fn walk(&mut self, from: PieceRef) -> Walked<usize> {
        let l = self.loops.len() as u32;
        let mut pieces = vec![from];
        self.set_loop(from, l);
        let mut cur = self.successor(from)?;
        while cur != from {
            if self.loop_of(cur).is_some() {
                return Err(GaveUp);
            }
            self.set_loop(cur, l);
            pieces.push(cur);
            cur = self.successor(cur)?;
        }
        let lowest = (0..pieces.len())
            .min_by_key(|&k| pieces[k])
            .expect("a loop has a piece");
        pieces.rotate_left(lowest);
        let discs = self.cutter.discs;
        let area: f64 = pieces
            .iter()
            .map(|&p| piece_area(&self.geom(p), discs))
            .sum();
        let cs = self.cutter.cs;
        let open_stretch = pieces.iter().any(|&p| match p {
            PieceRef::Side(k) => matches!(self.sides[k as usize].geom,
                PieceGeom::Side { side, .. } if cs.is_open(side)),
            PieceRef::Arc { .. } => false,
        });
        let status = if area > 0.0 {
            Status::Entry(open_stretch)
        } else if area < 0.0 && !open_stretch {
            Status::Hole
        } else {
            return Err(GaveUp);
        };
        self.loops.push(Loop {
            pieces,
            hole: status == Status::Hole,
            status,
        });
        Ok(l as usize)
    }

    /// The piece that starts where `p` ends: on the other circle of a crossing, on the
    /// side or the circle of a circle–side vertex, on the side at a corner; itself for a
    /// full circle.
    fn successor(&mut self, p: PieceRef) -> Walked<PieceRef> {
        let end = match p {
            PieceRef::Arc { disc, gap } => {
                let (start, _) = self.arcs_of(disc);
                match self.arcs[(start + gap) as usize].2 {
                    None => return Ok(p),
                    Some(e) => e,
                }
            }
            PieceRef::Side(k) => self.sides[k as usize].end.ok_or(GaveUp)?,
        };
        let (on_discs, on_sides): (&[u32], bool) = match end {
            VKey::CircleCircle(a, b, _) => (&[a, b], false),
            VKey::CircleSide(k, _, _) => (&[k], true),
            VKey::Corner(_) => (&[], true),
        };
        let mut found: Option<PieceRef> = None;
        let mut note = |at: PieceRef| match found {
            None => {
                found = Some(at);
                Ok(())
            }
            Some(_) => Err(GaveUp),
        };
        for &d in on_discs {
            let (start, len) = self.arcs_of(d);
            for g in 0..len {
                if self.arcs[(start + g) as usize].3 == Some(end) {
                    note(PieceRef::Arc { disc: d, gap: g })?;
                }
            }
        }
        if on_sides {
            for (k, piece) in self.sides.iter().enumerate() {
                if piece.start == Some(end) {
                    note(PieceRef::Side(k as u32))?;
                }
            }
        }
        found.ok_or(GaveUp)
    }

    /// Where disc `d`'s arcs are in `arcs` (`(start, count)`), found now if they were not.
    fn arcs_of(&mut self, d: u32) -> (u32, u32) {
        if let Some(span) = self.span[d as usize] {
            return span;
        }
        let i = d as usize;
        let start = self.arcs.len() as u32;
        if self.cutter.disc_blocked(i, &mut self.blocked) {
            self.exterior[i] = self.cutter.free_arcs(i, &self.blocked, &mut self.scratch);
            self.arcs.extend_from_slice(&self.scratch.gaps);
        }
        let span = (start, self.arcs.len() as u32 - start);
        self.arc_loop.resize(self.arcs.len(), None);
        self.span[i] = Some(span);
        span
    }

    fn loop_of(&self, p: PieceRef) -> Option<u32> {
        match p {
            PieceRef::Arc { disc, gap } => {
                let (start, _) = self.span[disc as usize].expect("an arc found");
                self.arc_loop[(start + gap) as usize]
            }
            PieceRef::Side(k) => self.side_loop[k as usize],
        }
    }

    fn set_loop(&mut self, p: PieceRef, l: u32) {
        match p {
            PieceRef::Arc { disc, gap } => {
                let (start, _) = self.span[disc as usize].expect("an arc found");
                self.arc_loop[(start + gap) as usize] = Some(l);
            }
            PieceRef::Side(k) => self.side_loop[k as usize] = Some(l),
        }
    }

    /// The piece's geometry.
    fn geom(&self, p: PieceRef) -> PieceGeom {
        match p {
            PieceRef::Arc { disc, gap } => {
                let (start, _) = self.span[disc as usize].expect("an arc found");
                let (a0, a1, ..) = self.arcs[(start + gap) as usize];
                PieceGeom::Arc { disc, a0, a1 }
            }
            PieceRef::Side(k) => self.sides[k as usize].geom,
        }
    }

    /// [`Walk::flags`] and [`Walk::touches`].
    fn answer(self) -> (Reachability, Vec<Option<Point2<f64>>>) {
        let touches = self.touches();
        (self.flags(), touches)
    }

    /// The reachable discs: exterior, or with an arc on a loop of an entry component.
    fn flags(&self) -> Reachability {
        let mut touchable = self.exterior.clone();
        for lp in self
            .loops
            .iter()
            .filter(|l| l.status == Status::Entry(true))
        {
            for &p in &lp.pieces {
                if let PieceRef::Arc { disc, .. } = p {
                    touchable[disc as usize] = true;
                }
            }
        }
        Reachability::from_flags(touchable)
    }

    /// Beside each disc with an arc on a loop of an entry component, the middle of its
    /// first such arc, nudged out (loops from the lowest piece, as the full kernel takes
    /// them).
    fn touches(&self) -> Vec<Option<Point2<f64>>> {
        let discs = self.cutter.discs;
        let mut touches = vec![None; discs.len()];
        let mut entry: Vec<&Loop> = self
            .loops
            .iter()
            .filter(|l| l.status == Status::Entry(true))
            .collect();
        entry.sort_by_key(|l| l.pieces[0]);
        for lp in entry {
            for &p in &lp.pieces {
                if let PieceGeom::Arc { disc, a0, a1 } = self.geom(p) {
                    touches[disc as usize].get_or_insert_with(|| {
                        arc_point(&discs[disc as usize], a0, a1, 1.0 + ARC_NUDGE)
                    });
                }
            }
        }
        touches
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cspace::Disc;
    use crate::reach::seeded::cut_reachability_with_touches;
    use crate::reach::FreeBoundary;
    use crate::scene::OpenSides;
    use crate::walls::{Aabb, WallSpace, Walls};
    use crate::{generate, GenParams, ObjIdx, Preset, Scene};

    /// Random C-spaces: disjoint discs dilated by a random gripper radius, walls as boxes
    /// or as lines, any open sides; clusters that meet the sides or float.
    fn random_cspace(next: &mut impl FnMut() -> f64) -> CSpace {
        let (w, d) = (0.2 + 0.3 * next(), 0.2 + 0.3 * next());
        let g = 0.004 + 0.02 * next();
        let n = 3 + (next() * 60.0) as usize;
        let mut phys: Vec<(Point2<f64>, f64)> = Vec::new();
        for _ in 0..5000 {
            if phys.len() == n {
                break;
            }
            let r = 0.008 + 0.02 * next();
            let c = Point2::new(r + (w - 2.0 * r) * next(), r + (d - 2.0 * r) * next());
            if phys.iter().all(|(o, ro)| (o - c).norm() >= ro + r) {
                phys.push((c, r));
            }
        }
        let mut open = OpenSides::NONE;
        while open.is_empty() {
            open = Side::ALL.into_iter().filter(|_| next() < 0.4).collect();
        }
        let discs = phys.iter().map(|&(c, r)| Disc { c, r: r + g }).collect();
        let walls = if next() < 0.5 {
            Walls::new(w, d, open).space(g)
        } else {
            WallSpace::for_point(Aabb::table(w, d), open)
        };
        CSpace::from_parts(discs, walls, ObjIdx(0))
    }

    /// The walk answers as the whole cut does, bit for bit (flags and touch points), on
    /// random C-spaces and generated scenes of both presets, with random discs removed;
    /// and it seldom gives up.
    #[test]
    fn the_walk_is_the_whole_cut() {
        let mut next = crate::test_rng::unit_stream(0x77a1_5eed_u64);
        let mut spaces: Vec<CSpace> = (0..400).map(|_| random_cspace(&mut next)).collect();
        for seed in 1..=6u64 {
            for n in [20, 100, 400] {
                let ring = Scene::new(generate(&GenParams::ring_scaled(seed, n)).unwrap());
                let paper = Scene::new(generate(&GenParams::new(Preset::Paper, seed, n)).unwrap());
                spaces.push(CSpace::new(&ring.unwrap()));
                spaces.push(CSpace::new(&paper.unwrap()));
            }
        }
        let (mut compared, mut gave_up, mut reachable) = (0, 0, 0);
        // Holes decided entry and not (floating clusters, and islands in closed pockets).
        let mut holes = [0usize; 2];
        for cs in &spaces {
            for round in 0..3 {
                let removed: Removed = (0..cs.len() as u32)
                    .filter(|_| round > 0 && next() < 0.1 * round as f64)
                    .map(ObjIdx)
                    .collect();
                let whole = cut_reachability_with_touches(cs, &removed, None);
                let kept: Vec<bool> = (0..cs.len()).map(|i| !removed.contains_index(i)).collect();
                let mut walk = Walk::new(cs, &kept);
                if walk.run().is_ok() {
                    for l in walk.loops.iter().filter(|l| l.hole) {
                        holes[usize::from(l.status == Status::Entry(true))] += 1;
                    }
                }
                let Some(walked) = walked_reachability_with_touches(cs, &removed) else {
                    gave_up += 1;
                    continue;
                };
                assert_eq!(
                    walked.0,
                    whole.0,
                    "flags, {} discs, round {round}",
                    cs.len()
                );
                let alone = walked_reachability(cs, &removed).expect("walked once");
                assert_eq!(alone, FreeBoundary::new(cs, &removed).reachability());
                let bits = |t: &[Option<Point2<f64>>]| -> Vec<Option<(u64, u64)>> {
                    t.iter()
                        .map(|p| p.map(|p| (p.x.to_bits(), p.y.to_bits())))
                        .collect()
                };
                assert_eq!(
                    bits(&walked.1),
                    bits(&whole.1),
                    "touches, {} discs",
                    cs.len()
                );
                compared += 1;
                reachable += walked.0.reachable().len();
            }
        }
        eprintln!("{compared} compared, {gave_up} gave up, {reachable} reachable, holes {holes:?}");
        assert!(
            compared > 1000 && gave_up * 100 <= compared && reachable > 5000,
            "{compared} compared, {gave_up} gave up, {reachable} reachable"
        );
        assert!(
            holes[0] > 20 && holes[1] > 100,
            "holes not entry / entry: {holes:?}"
        );
    }
}
