//! The reachability of one disc, decided on the smallest crop of the table that proves it —
//! a box round the disc, then strips from it to each open side, growing — and on the whole
//! table only when no crop does. Exact, like [`reachability`], and cheap where the answer
//! is local: a disc boxed in by its neighbours, or one with a clear corridor to an open
//! side, costs a reachability of the discs near it instead of all of them.

use super::reachability;
use crate::cspace::{CSpace, DiscIndex};
use crate::removed::Removed;
use crate::scene::{OpenSides, Side};
use crate::walls::Aabb;
use crate::ObjIdx;
use nalgebra::Point2;

/// The factor between one crop's half-size and the next.
pub const CROP_GROWTH: f64 = 4.0;

/// Below this many discs the whole table is cheaper than crops (several crop
/// reachabilities, often inconclusive on a small table): [`reachable_by_crops`] goes
/// straight to it. Measured on the exact planner's paper-preset N = 9 scenes (criterion):
/// crops there cost twice the whole-table answer.
pub const CROPS_FROM: usize = 48;

/// Whether disc `i` of `cs` (kept) can be touched from an open side with the `removed`
/// discs gone — [`reachability`]`(cs, removed).is_reachable(i)` — trying crops of half-size
/// `first_half`, then [`CROP_GROWTH`] times larger, before the whole table (at once below
/// [`CROPS_FROM`] discs). `index` is
/// that of `cs` or of a C-space of the same objects dilated at least as much (see
/// [`DiscIndex::segment_hits_of`]); discs of `cs` beyond it (a goal) must be `i` or removed.
pub fn reachable_by_crops(
    cs: &CSpace,
    index: &DiscIndex,
    removed: &Removed,
    i: ObjIdx,
    first_half: f64,
) -> bool {
    let mut half = first_half;
    while cs.len() >= CROPS_FROM && half > 0.0 && half < cs.bounds().size() {
        if let Some(out) = crop_verdict(cs, index, removed, i, half).proven() {
            return out;
        }
        half *= CROP_GROWTH;
    }
    reachability(cs, removed).is_reachable(i)
}

/// What a crop proves about a disc's reachability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CropVerdict {
    /// Reachable: reachable in a strip to an open side, where the free space is the
    /// table's.
    Reachable,
    /// Not reachable: enclosed even in the box round it with its edges open.
    Enclosed,
    /// Neither crop decides.
    Unproven,
}

impl CropVerdict {
    /// `Some(reachable)` for a proof, `None` when unproven.
    pub fn proven(self) -> Option<bool> {
        match self {
            CropVerdict::Reachable => Some(true),
            CropVerdict::Enclosed => Some(false),
            CropVerdict::Unproven => None,
        }
    }
}

/// What crops of half-size `half` round disc `i`'s centre prove, if anything. The box
/// round it with every side open that is not a real wall: if `i` is not reachable even
/// there, it is enclosed (the discs left out lie outside the box, and reaching the box's
/// edge counts as out). A strip from it to each open side with its other sides closed:
/// reachable there is reachable on the table (inside the strip the free space is the
/// table's).
pub fn crop_verdict(
    cs: &CSpace,
    index: &DiscIndex,
    removed: &Removed,
    i: ObjIdx,
    half: f64,
) -> CropVerdict {
    let b = cs.bounds();
    let p = cs.disc(i).c;
    let lo = Point2::new((p.x - half).max(b.lo.x), (p.y - half).max(b.lo.y));
    let hi = Point2::new((p.x + half).min(b.hi.x), (p.y + half).min(b.hi.y));
    let at_edge = [
        lo.y <= b.lo.y,
        hi.x >= b.hi.x,
        hi.y >= b.hi.y,
        lo.x <= b.lo.x,
    ];
    let open: OpenSides = Side::ALL
        .into_iter()
        .filter(|&s| !at_edge[s.index()] || cs.is_open(s))
        .collect();
    let (crop, at) = index.crop_of(cs, removed, lo, hi, open, i);
    if !reachability(&crop, &Removed::NONE).is_reachable(at) {
        return CropVerdict::Enclosed;
    }
    for side in Side::ALL.into_iter().filter(|&s| cs.is_open(s)) {
        let (lo, hi) = strip(p, half, side, b);
        let open = OpenSides::only(side);
        let (crop, at) = index.crop_of(cs, removed, lo, hi, open, i);
        if reachability(&crop, &Removed::NONE).is_reachable(at) {
            return CropVerdict::Reachable;
        }
    }
    CropVerdict::Unproven
}

/// The box from `p` to `side` of the free box `b`, `half` wide on either side of `p` and
/// reaching `half` past it inward, clamped to `b` but for `side`, which it passes by `half`
/// (so a way out ends beyond the table).
fn strip(p: Point2<f64>, half: f64, side: Side, b: Aabb) -> (Point2<f64>, Point2<f64>) {
    let (x0, x1) = ((p.x - half).max(b.lo.x), (p.x + half).min(b.hi.x));
    let (y0, y1) = ((p.y - half).max(b.lo.y), (p.y + half).min(b.hi.y));
    match side {
        Side::Bottom => (Point2::new(x0, b.lo.y - half), Point2::new(x1, y1)),
        Side::Top => (Point2::new(x0, y0), Point2::new(x1, b.hi.y + half)),
        Side::Left => (Point2::new(b.lo.x - half, y0), Point2::new(x1, y1)),
        Side::Right => (Point2::new(x0, y0), Point2::new(b.hi.x + half, y1)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{generate, GenParams, Scene};

    #[test]
    fn every_crop_verdict_and_the_ladder_agree_with_reachability_on_the_whole_table() {
        let (mut checked, mut verdicts) = (0, [0usize; 2]);
        for seed in 0..24u64 {
            let n = [9usize, 40, 200, 600][seed as usize % 4];
            let scene = Scene::new(generate(&GenParams::ring_scaled(seed, n)).unwrap()).unwrap();
            let cs = CSpace::new(&scene);
            let index = cs.index();
            // Removed sets: none, every seventh, every third.
            for step in [0usize, 7, 3] {
                let removed: Removed = (0..cs.len() as u32)
                    .filter(|k| step > 0 && *k as usize % step == 1)
                    .map(ObjIdx)
                    .collect();
                let full = reachability(&cs, &removed);
                let kept = (0..cs.len()).filter(|&k| !removed.contains_index(k));
                for k in kept.step_by(1 + n / 40) {
                    let i = ObjIdx(k as u32);
                    let r = cs.disc(i).r;
                    let truth = full.is_reachable(i);
                    assert_eq!(reachable_by_crops(&cs, &index, &removed, i, 2.0 * r), truth);
                    let mut half = 2.0 * r;
                    while half < cs.bounds().width() {
                        if let Some(v) = crop_verdict(&cs, &index, &removed, i, half).proven() {
                            assert_eq!(v, truth, "seed {seed} disc {k} half {half}");
                            verdicts[usize::from(v)] += 1;
                        }
                        half *= CROP_GROWTH;
                    }
                    checked += 1;
                }
            }
        }
        assert!(
            checked > 300 && verdicts[0] > 30 && verdicts[1] > 30,
            "{checked} discs, verdicts {verdicts:?}: the test checks little"
        );
    }
}
