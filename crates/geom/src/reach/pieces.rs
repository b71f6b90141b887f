//! The pieces of the free-space boundary: free arcs of the kept circles (from the blocked
//! intervals of each pair of overlapping discs and of the sides) and free stretches of the
//! table's sides.

use super::intervals::{arcs_overlap, circle_gaps, merge_sorted, Blocked, Gap};
use super::{Piece, PieceGeom, VKey};
use crate::angle::diamond_interval;
use crate::cspace::{CSpace, Disc};
use crate::csr::Csr;
use crate::grid::SpatialGrid;
use crate::scene::Side;
use nalgebra::{Point2, Vector2};

/// What the pieces are cut from: the C-space, its discs in a grid, which are kept.
pub(super) struct Cutter<'a> {
    pub(super) cs: &'a CSpace,
    pub(super) discs: &'a [Disc],
    pub(super) kept: &'a [bool],
    pub(super) grid: SpatialGrid,
    pub(super) centres: Vec<Point2<f64>>,
    pub(super) radii: Vec<f64>,
}

/// Buffers [`Cutter::free_arcs`] reuses from circle to circle.
#[derive(Default)]
pub(super) struct Scratch {
    iv: Vec<Blocked>,
    outside: Vec<Blocked>,
    /// The free arcs [`Cutter::free_arcs`] found last.
    pub(super) gaps: Vec<Gap>,
}

/// How two discs `a < b` meet: the blocked intervals of each circle inside the other.
pub(super) enum Overlap {
    /// Disjoint (or tangent): nothing blocked.
    Apart,
    /// `(disc, the disc it lies inside)`.
    Inside(u32, u32),
    /// The circles cross: `a`'s interval inside `b`, then `b`'s inside `a`.
    Cross(Blocked, Blocked),
}

/// How kept discs `a < b` meet, computed from `a`'s side (the same bits wherever asked).
pub(super) fn overlap(discs: &[Disc], a: u32, b: u32) -> Overlap {
    let (di, dj) = (discs[a as usize], discs[b as usize]);
    let v = dj.c - di.c;
    let d = v.norm();
    if d + di.r <= dj.r {
        return Overlap::Inside(a, b);
    }
    if d + dj.r <= di.r {
        return Overlap::Inside(b, a);
    }
    if d >= di.r + dj.r {
        return Overlap::Apart;
    }
    // With S = d² + rᵢ² − rⱼ² and H = √(4d²rᵢ² − S²), the chord lies S/2d from a's
    // centre along a → b and is H/d long: the crossings are a's centre + (S·v ± H·v⊥)/2d,
    // and b's centre + ((S − 2d²)·v ± H·v⊥)/2d. Scaled by 2d, the directions need no
    // division and one square root; a's arc inside b is more than half of its circle
    // where the chord lies behind a's centre (S < 0), b's where it lies behind b's
    // (S > 2d²).
    let d2 = v.norm_squared();
    let s = d2 + di.r * di.r - dj.r * dj.r;
    let h = (4.0 * d2 * di.r * di.r - s * s).max(0.0).sqrt();
    let perp = Vector2::new(-v.y, v.x) * h;
    let (left, right) = (v * s + perp, v * s - perp);
    // Seen from the lower index, the left crossing ends its arc inside the other
    // (counter-clockwise); seen from the higher, it starts it.
    let (lo, hi) = diamond_interval(right, left, s < 0.0);
    let of_a = Blocked {
        lo,
        hi,
        lo_key: VKey::CircleCircle(a, b, false),
        hi_key: VKey::CircleCircle(a, b, true),
    };
    let back = v * (2.0 * d2);
    let (lo, hi) = diamond_interval(left - back, right - back, s > 2.0 * d2);
    let of_b = Blocked {
        lo,
        hi,
        lo_key: VKey::CircleCircle(a, b, true),
        hi_key: VKey::CircleCircle(a, b, false),
    };
    Overlap::Cross(of_a, of_b)
}

/// The circle–circle data of the overlapping pairs of kept discs, in the order the grid
/// finds them: each circle's blocked intervals, and which disc lies inside which. Found
/// once with nothing removed, it serves any removed set ([`Cutter::cut_with`]): leaving out
/// the pairs with a removed disc gives exactly, in the same order, what a fresh search of
/// the kept discs finds (the grid holds every disc, kept or not).
#[derive(Debug, Clone)]
pub(super) struct Pairs {
    /// Per disc, the intervals of its circle inside the other disc of each pair.
    blocked: Csr<Blocked>,
    /// (disc, the disc it lies inside), for each pair where one contains the other.
    covered_by: Vec<(u32, u32)>,
}

impl Pairs {
    /// Which discs lie inside another for which `kept` holds.
    fn covered(&self, kept: impl Fn(usize) -> bool) -> Vec<bool> {
        let mut covered = vec![false; self.blocked.buckets()];
        for &(i, by) in &self.covered_by {
            if kept(by as usize) {
                covered[i as usize] = true;
            }
        }
        covered
    }
}

/// The pieces found, and which discs are touchable from beyond an open side.
pub(super) struct Cut {
    pub(super) pieces: Vec<Piece>,
    pub(super) exterior: Vec<bool>,
}

impl Cut {
    /// No pieces yet, no disc exterior, of `n` discs.
    fn new(n: usize) -> Cut {
        Cut {
            // About one free arc per disc, and a few stretches of the sides.
            pieces: Vec::with_capacity(n + 8),
            exterior: vec![false; n],
        }
    }
}

impl<'a> Cutter<'a> {
    pub(super) fn new(cs: &'a CSpace, discs: &'a [Disc], kept: &'a [bool]) -> Self {
        let centres: Vec<Point2<f64>> = discs.iter().map(|d| d.c).collect();
        let radii: Vec<f64> = discs.iter().map(|d| d.r).collect();
        Cutter {
            cs,
            discs,
            kept,
            grid: SpatialGrid::new(&centres, &radii),
            centres,
            radii,
        }
    }

    /// Every piece: circle arcs first (by disc), then the sides (in [`Side::ALL`] order).
    pub(super) fn cut(&self) -> Cut {
        // Every pair found here is of kept discs.
        self.cut_from(&self.pairwise_blocked(), None)
    }

    /// [`Cutter::cut`] from the pairs of a superset of the kept discs (found by a cutter
    /// of the same discs), leaving out the pairs with a disc not kept here.
    pub(super) fn cut_with(&self, pairs: &Pairs) -> Cut {
        let some_removed = self.kept.iter().any(|&k| !k);
        self.cut_from(pairs, some_removed.then_some(self.kept))
    }

    /// [`Cutter::cut`] from `pairs`, leaving out those with a disc `filter` does not keep;
    /// `None` when every pair is of kept discs (the buckets are then used as they are).
    fn cut_from(&self, pairs: &Pairs, filter: Option<&[bool]>) -> Cut {
        let covered = pairs.covered(|k| filter.is_none_or(|f| f[k]));
        let mut cut = Cut::new(self.discs.len());
        let mut scratch = Scratch::default();
        let mut of_kept: Vec<Blocked> = Vec::new();
        for (i, &inside_another) in covered.iter().enumerate() {
            if !self.kept[i] || inside_another {
                continue;
            }
            let bucket = pairs.blocked.bucket(i);
            let blocked = match filter {
                None => bucket,
                Some(kept) => {
                    of_kept.clear();
                    of_kept.extend(bucket.iter().filter(|b| match b.lo_key {
                        // The pair's other disc: `i` is one of the two.
                        VKey::CircleCircle(lo, hi, _) => {
                            kept[if lo as usize == i { hi } else { lo } as usize]
                        }
                        _ => true,
                    }));
                    &of_kept
                }
            };
            self.circle_pieces(i, blocked, &mut scratch, &mut cut);
        }
        self.finish(cut)
    }

    /// `cut` with the sides' pieces added.
    fn finish(&self, mut cut: Cut) -> Cut {
        for side in Side::ALL {
            self.side_pieces(side, &mut cut.pieces);
        }
        cut
    }

    /// Blocked intervals from circle–circle overlaps of kept discs, both sides of each pair
    /// at once, bucketed per disc; and which discs lie inside another.
    pub(super) fn pairwise_blocked(&self) -> Pairs {
        let (discs, kept) = (self.discs, self.kept);
        let mut covered_by: Vec<(u32, u32)> = Vec::new();
        // An entry per disc of each pair: in clutter a C-space disc overlaps four to seven
        // others (5.3 entries a disc on the ring of 100, 6.5 on the ring of 10⁴, about 4 on
        // the replay's crops), so this holds them without a reallocation (from 4n, the
        // whole-table pairs grew once, a copy of them all: 1.7 % of the N = 100 plan).
        let mut pairs: Vec<(u32, Blocked)> = Vec::with_capacity(7 * discs.len());
        self.grid.for_each_overlapping_pair_among(
            &self.centres,
            &self.radii,
            0.0,
            |i| kept[i],
            |i, j| match overlap(discs, i as u32, j as u32) {
                Overlap::Apart => {}
                Overlap::Inside(inner, by) => covered_by.push((inner, by)),
                Overlap::Cross(of_i, of_j) => {
                    pairs.push((i as u32, of_i));
                    pairs.push((j as u32, of_j));
                }
            },
        );
        Pairs {
            blocked: Csr::new(discs.len(), &pairs),
            covered_by,
        }
    }

    /// The intervals of disc `i`'s circle beyond each side's line; `None` when the whole
    /// circle is beyond one (nothing of it is on the table).
    fn side_blocked(&self, i: usize, iv: &mut Vec<Blocked>) -> Option<()> {
        let di = self.discs[i];
        let bounds = self.cs.bounds();
        for side in Side::ALL {
            let h = bounds.inside_distance(side, &di.c);
            if h >= di.r {
                continue;
            }
            if h <= -di.r {
                return None;
            }
            // The crossings with the side's line are the centre + n·h ± n⊥·w (n the
            // outward normal); the arc beyond it runs counter-clockwise from − to +, and
            // is more than half of the circle where the centre is beyond the line.
            let n = side.outward_normal();
            let w = (di.r * di.r - h * h).max(0.0).sqrt();
            let along = Vector2::new(-n.y, n.x) * w;
            let (lo, hi) = diamond_interval(n * h - along, n * h + along, h < 0.0);
            // Whether the interval's low end is the high-coordinate crossing.
            let lo_high = matches!(side, Side::Top | Side::Left);
            iv.push(Blocked {
                lo,
                hi,
                lo_key: VKey::CircleSide(i as u32, side, lo_high),
                hi_key: VKey::CircleSide(i as u32, side, !lo_high),
            });
        }
        Some(())
    }

    /// The free arcs of disc `i` given its pairwise blocked intervals, as pieces, and
    /// whether part of it beyond an open side is free (so it is touchable from outside the
    /// table). `scratch` holds the buffers reused from circle to circle.
    fn circle_pieces(&self, i: usize, pairwise: &[Blocked], scratch: &mut Scratch, cut: &mut Cut) {
        cut.exterior[i] = self.free_arcs(i, pairwise, scratch);
        for &(g0, g1, k0, k1) in scratch.gaps.iter() {
            cut.pieces.push(Piece {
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

    /// The free arcs of disc `i` (not inside another kept disc) given its pairwise blocked
    /// intervals, into `scratch.gaps` (none when the whole circle is blocked or beyond a
    /// side), and whether part of it beyond an open side is free.
    pub(super) fn free_arcs(&self, i: usize, pairwise: &[Blocked], scratch: &mut Scratch) -> bool {
        let Scratch { iv, outside, gaps } = scratch;
        gaps.clear();
        iv.clear();
        iv.extend_from_slice(pairwise);
        let n_cc = iv.len();
        if self.side_blocked(i, iv).is_none() {
            return false;
        }
        let side_is = |b: &Blocked, open: bool| matches!(b.lo_key, VKey::CircleSide(_, s, _) if self.cs.is_open(s) == open);
        // The parts of the circle beyond an open side face the outside of the table,
        // where nothing but other discs and the walls' ends (beyond the closed sides'
        // lines, as in the free box) blocks the gripper: touchable if any is free.
        let mut exterior = false;
        if iv[n_cc..].iter().any(|b| side_is(b, true)) {
            outside.clear();
            outside.extend_from_slice(&iv[..n_cc]);
            outside.extend(iv[n_cc..].iter().filter(|b| side_is(b, false)).copied());
            if circle_gaps(outside, gaps) {
                let mut beyond_open = iv[n_cc..].iter().filter(|b| side_is(b, true));
                exterior =
                    beyond_open.any(|b| gaps.iter().any(|g| arcs_overlap(g.0, g.1, b.lo, b.hi)));
            }
        }
        if !circle_gaps(iv, gaps) {
            gaps.clear();
        }
        exterior
    }

    /// Disc `i`'s pairwise blocked intervals into `out` (cleared first), in the order
    /// [`Cutter::pairwise_blocked`] buckets them (its pairs with lower kept discs by their
    /// index, then with higher ones in the grid's order), computed as it does; `false`
    /// when `i` lies inside another kept disc (it has no free arc).
    pub(super) fn disc_blocked(&self, i: usize, out: &mut Vec<Blocked>) -> bool {
        out.clear();
        let mut lower: Vec<(u32, Blocked)> = Vec::new();
        let mut inside = false;
        self.grid.for_each_overlapping(
            i,
            &self.centres,
            &self.radii,
            0.0,
            |j| j != i && self.kept[j],
            |j| {
                let (a, b) = (i.min(j) as u32, i.max(j) as u32);
                match overlap(self.discs, a, b) {
                    Overlap::Apart => {}
                    Overlap::Inside(inner, _) => inside |= inner as usize == i,
                    Overlap::Cross(_, of_b) if j < i => lower.push((a, of_b)),
                    Overlap::Cross(of_a, _) => out.push(of_a),
                }
            },
        );
        if inside {
            return false;
        }
        lower.sort_by_key(|&(j, _)| j);
        out.splice(0..0, lower.into_iter().map(|(_, b)| b));
        true
    }

    /// The stretches of `side` outside every kept disc, counter-clockwise round the table.
    pub(super) fn side_pieces(&self, side: Side, pieces: &mut Vec<Piece>) {
        let bounds = self.cs.bounds();
        let (a, b) = bounds.segment(side);
        let len = (b - a).norm();
        let dir = (b - a) / len;
        // Along the traversal direction, t grows with the side's axis for bottom/right.
        let grows = matches!(side, Side::Bottom | Side::Right);
        let mut iv: Vec<Blocked> = Vec::new();
        let lo = Point2::new(a.x.min(b.x), a.y.min(b.y));
        let hi = Point2::new(a.x.max(b.x), a.y.max(b.y));
        self.grid.for_each_in_box(lo, hi, |k| {
            if !self.kept[k] {
                return;
            }
            let dk = self.discs[k];
            let h = bounds.inside_distance(side, &dk.c).abs();
            if h >= dk.r {
                return;
            }
            let half = (dk.r * dk.r - h * h).sqrt();
            let tc = (dk.c - a).dot(&dir);
            iv.push(Blocked {
                lo: tc - half,
                hi: tc + half,
                lo_key: VKey::CircleSide(k as u32, side, !grows),
                hi_key: VKey::CircleSide(k as u32, side, grows),
            });
        });
        let (corner_a, corner_b) = (VKey::Corner(side), VKey::Corner(side.next()));
        let at = |t: f64| a + dir * t;
        let mut push = |p: Point2<f64>, q: Point2<f64>, start: VKey, end: VKey| {
            pieces.push(Piece {
                geom: PieceGeom::Side { side, p, q },
                start: Some(start),
                end: Some(end),
            });
        };
        let (mut cur_t, mut cur_key) = (0.0, corner_a);
        merge_sorted(&mut iv);
        for bl in &iv {
            if bl.lo > cur_t && bl.lo > 0.0 {
                let end_t = bl.lo.min(len);
                let end_key = if bl.lo >= len { corner_b } else { bl.lo_key };
                if end_t > cur_t {
                    push(at(cur_t), at(end_t), cur_key, end_key);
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
            push(at(cur_t.max(0.0)), b, cur_key, corner_b);
        }
    }
}
