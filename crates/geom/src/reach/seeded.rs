//! Reachability from a point known to be reachable, decided on a small crop: the cheap step
//! of replaying a chain of relocations, where each object is usually exposed through the
//! hole the one before it left.
//!
//! A crop with all its sides closed has less free space than the table (the same discs meet
//! it, and its sides are walls), so a disc that shares a free component of the crop with a
//! point reachable on the table is reachable on the table: a *proof*, never a guess. The
//! crop cannot prove the opposite (its closed sides may cut the way round), so a disc it
//! does not reach is left to [`super::reachable_by_crops`].

use super::{FreeBoundary, PieceGeom};
use crate::angle::diamond_unit;
use crate::cspace::{CSpace, Disc, DiscIndex};
use crate::removed::Removed;
use crate::scene::{OpenSides, Side};
use crate::tol::{STRAIGHT_TOUCH_MARGIN, ZERO_DIR};
use crate::ObjIdx;
use nalgebra::Point2;

/// The crop's margin round the disc and the seed, in the disc's C-space radii: enough for
/// the arcs of the neighbours that bound the hole between them.
const SEED_MARGIN: f64 = 0.5;

/// How far (relative to the radius) the point returned lies inside the circle.
pub(super) const ARC_NUDGE: f64 = 1e-9;

/// A point just inside kept disc `i`'s circle, reachable on the table with the `removed`
/// discs gone, found on a closed crop round the disc and `seed`, a free point reachable
/// with `removed` gone (or with fewer gone); `None` when the crop does not prove `i`
/// reachable (it may still be: ask [`super::reachable_by_crops`]). The point returned seeds
/// the next step of a chain. `index` is `cs`'s.
pub fn touch_from(
    cs: &CSpace,
    index: &DiscIndex,
    removed: &Removed,
    i: ObjIdx,
    seed: Point2<f64>,
) -> Option<Point2<f64>> {
    let d = cs.disc(i);
    let (m, around_seed) = (d.r * (1.0 + SEED_MARGIN), d.r * SEED_MARGIN);
    let mut lo = Point2::new(
        (d.c.x - m).min(seed.x - around_seed),
        (d.c.y - m).min(seed.y - around_seed),
    );
    let mut hi = Point2::new(
        (d.c.x + m).max(seed.x + around_seed),
        (d.c.y + m).max(seed.y + around_seed),
    );
    // A closed side bounds the box; beyond an open one it may pass the table.
    let b = cs.bounds();
    if !cs.is_open(Side::Left) {
        lo.x = lo.x.max(b.lo.x);
    }
    if !cs.is_open(Side::Bottom) {
        lo.y = lo.y.max(b.lo.y);
    }
    if !cs.is_open(Side::Right) {
        hi.x = hi.x.min(b.hi.x);
    }
    if !cs.is_open(Side::Top) {
        hi.y = hi.y.min(b.hi.y);
    }
    let inside = |p: Point2<f64>| p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y;
    if !inside(seed) {
        return None;
    }
    let (crop, at) = index.crop_of(cs, removed, lo, hi, OpenSides::NONE, i);
    let shift = lo - Point2::origin();
    if crop
        .discs()
        .iter()
        .any(|d| (seed - shift - d.c).norm() <= d.r)
    {
        return None;
    }
    let fb = FreeBoundary::new(&crop, &Removed::NONE);
    if !fb.has_one_outer_loop_per_component() {
        return None;
    }
    let component = fb.component_at(seed - shift)?;
    fb.arc_point_in(component, at.0).map(|p| p + shift)
}

/// A point just inside kept disc `i`'s circle, reachable on the table with the `removed`
/// discs gone, when the polyline `way` — from its first point, a free point reachable with
/// `removed` gone (a replay's seed), through the others — and on from its last point
/// straight onto the nearest point of `i`'s circle proves it. `None` when it does not (ask
/// [`touch_from`]), or when `way` is empty.
///
/// The polyline proves it when it stays inside every closed side's line and at least
/// [`STRAIGHT_TOUCH_MARGIN`] off every kept disc but `i`. It may cross `i`: where it first
/// meets `i`'s disc it is on the circle, free and joined to the seed (so `i` is reachable),
/// and with `i` removed all of it is free (so the point returned, at its end, is reachable
/// then).
///
/// The cheap first try of each step of a replay (straight on from the seed, then by way
/// of the centre of the object removed the step before): through the hole it left, the
/// next object is usually in plain sight. A few segment tests over the discs near the way,
/// where [`touch_from`] cuts and links the boundary of a crop of a dozen discs or more.
pub fn touch_straight(
    cs: &CSpace,
    index: &DiscIndex,
    removed: &Removed,
    i: ObjIdx,
    way: &[Point2<f64>],
) -> Option<Point2<f64>> {
    let clear = |a: &Point2<f64>, b: &Point2<f64>| {
        in_open_space(cs, a, b)
            && index.segment_clear(a, b, removed, Some(i), STRAIGHT_TOUCH_MARGIN)
    };
    let d = cs.disc(i);
    // Straight from `from` onto the circle's nearest point: the point just inside the
    // circle there (free once `i` is removed, the next step's seed, as the crop's is).
    let onto = |from: &Point2<f64>| {
        let out = from - d.c;
        let dist = out.norm();
        if dist <= ZERO_DIR {
            return None;
        }
        let unit = out / dist;
        clear(from, &(d.c + unit * d.r)).then(|| d.c + unit * (d.r * (1.0 - ARC_NUDGE)))
    };
    let last = way.last()?;
    way.windows(2)
        .all(|w| clear(&w[0], &w[1]))
        .then(|| onto(last))?
}

/// Whether segment `a → b` lies where only discs block the gripper: inside every closed
/// side's line by [`STRAIGHT_TOUCH_MARGIN`] (the free box, and beyond an open side, as the
/// reachability has it: a convex region, so a segment with both ends in it lies in it) and
/// out of the wall boxes (beyond those lines; four box tests).
fn in_open_space(cs: &CSpace, a: &Point2<f64>, b: &Point2<f64>) -> bool {
    let free_box = cs.bounds();
    let inside = |p: &Point2<f64>| {
        Side::ALL
            .iter()
            .all(|&s| cs.is_open(s) || free_box.inside_distance(s, p) >= STRAIGHT_TOUCH_MARGIN)
    };
    inside(a) && inside(b) && cs.crosses_wall(a, b).is_none()
}

/// Whether kept disc `i` (with the `removed` discs gone) can be touched straight from
/// beyond an open side: from the point of its circle farthest towards that side, straight
/// out past the side's line, the way lies where only discs block the gripper and keeps
/// [`STRAIGHT_TOUCH_MARGIN`] off every other kept disc (it cannot enter `i`: it leaves the
/// circle along its normal). `true` proves [`reachability`](super::reachability) says
/// reachable; `false` proves nothing. It tests every disc, so it is for a C-space of a few:
/// whether the target alone among the walls can be freed at all.
pub fn touched_from_outside(cs: &CSpace, removed: &Removed, i: ObjIdx) -> bool {
    let d = cs.disc(i);
    let free_box = cs.bounds();
    Side::ALL.iter().filter(|&&s| cs.is_open(s)).any(|&s| {
        let n = s.outward_normal();
        let from = d.c + n * d.r;
        let out = from + n * (free_box.inside_distance(s, &from).max(0.0) + STRAIGHT_TOUCH_MARGIN);
        in_open_space(cs, &from, &out)
            && cs.segment_clear(&from, &out, removed, Some(i), STRAIGHT_TOUCH_MARGIN)
    })
}

/// [`reachability`](super::reachability) with, for each reachable disc, a free point
/// beside it that the gripper can reach (just outside the middle of one of its free arcs on
/// an entry component): a seed for [`touch_from`]. `None` for a disc touched only beyond
/// an open side, and for every disc where circles meet within rounding of tangency (there
/// reachability decides on shrunk discs, whose arcs lie inside the real ones).
///
/// `pairs`, when given, are those of `cs` ([`PairCache::new`](super::PairCache::new)):
/// the answer is then cut from them. Without them it is walked (`walk.rs`: only the loops
/// of the components the gripper enters, the same answer bit for bit), and cut whole only
/// where the walk gives up.
pub fn reachability_with_touches(
    cs: &CSpace,
    removed: &Removed,
    pairs: Option<&super::PairCache>,
) -> (super::Reachability, Vec<Option<Point2<f64>>>) {
    if pairs.is_none() {
        if let Some(walked) = super::walk::walked_reachability_with_touches(cs, removed) {
            return walked;
        }
    }
    cut_reachability_with_touches(cs, removed, pairs)
}

/// [`reachability_with_touches`] from the whole boundary, cut from `pairs` when given.
pub(super) fn cut_reachability_with_touches(
    cs: &CSpace,
    removed: &Removed,
    pairs: Option<&super::PairCache>,
) -> (super::Reachability, Vec<Option<Point2<f64>>>) {
    let fb = FreeBoundary::cut_by(cs, removed, pairs);
    if !fb.has_one_outer_loop_per_component() {
        return (
            super::cut_reachability(cs, removed, pairs),
            vec![None; cs.len()],
        );
    }
    let entry = fb.entry_components();
    let mut touches = vec![None; cs.len()];
    for (lp, &c) in fb.loops.iter().zip(&fb.component) {
        if !entry[c as usize] {
            continue;
        }
        for &k in lp {
            if let PieceGeom::Arc { disc, a0, a1 } = fb.pieces[k as usize].geom {
                // Just outside the circle: free, the disc being kept.
                touches[disc as usize]
                    .get_or_insert_with(|| fb.arc_middle(disc, a0, a1, 1.0 + ARC_NUDGE));
            }
        }
    }
    (fb.reachability(), touches)
}

impl FreeBoundary {
    /// The component of free point `p`: that of the first boundary piece the ray going left
    /// from it crosses (leaving the free space, it crosses the boundary of `p`'s
    /// component). `None` if the ray crosses nothing (`p` not in the table's free space).
    pub(super) fn component_at(&self, p: Point2<f64>) -> Option<u32> {
        let mut best: Option<(f64, usize)> = None;
        for k in 0..self.pieces.len() {
            if let Some(x) = self.ray_hit(k, &p) {
                if best.is_none_or(|(bx, _)| x > bx) {
                    best = Some((x, k));
                }
            }
        }
        let (_, k) = best?;
        let l = self.loops.iter().position(|lp| lp.contains(&(k as u32)))?;
        Some(self.component[l])
    }

    /// The middle of an arc of `disc`'s circle on a loop of `component`, if it has one.
    pub(super) fn arc_point_in(&self, component: u32, disc: u32) -> Option<Point2<f64>> {
        self.loops
            .iter()
            .zip(&self.component)
            .filter(|&(_, &c)| c == component)
            .flat_map(|(lp, _)| lp.iter())
            .find_map(|&k| match self.pieces[k as usize].geom {
                PieceGeom::Arc { disc: a, a0, a1 } if a == disc => {
                    // Just inside the circle: free once the disc is removed, as the next
                    // step of a chain has it.
                    Some(self.arc_middle(disc, a0, a1, 1.0 - ARC_NUDGE))
                }
                _ => None,
            })
    }

    /// [`arc_point`] on `disc`'s circle.
    fn arc_middle(&self, disc: u32, a0: f64, a1: f64, scale: f64) -> Point2<f64> {
        arc_point(&self.discs[disc as usize], a0, a1, scale)
    }
}

/// The point of the arc `[a0, a1]` (diamond turns) of `d`'s circle at its middle diamond
/// turn (inside the arc, if not at its middle angle), at `scale` times its radius from the
/// centre.
pub(super) fn arc_point(d: &Disc, a0: f64, a1: f64, scale: f64) -> Point2<f64> {
    d.c + diamond_unit(0.5 * (a0 + a1)) * d.r * scale
}
