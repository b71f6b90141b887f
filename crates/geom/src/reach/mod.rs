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
//!
//! [`reachability`] and [`reachability_with_touches`] without a [`PairCache`] walk only the
//! loops of the components the gripper enters (`walk.rs`), with the same answer; the whole
//! boundary is cut (`pieces.rs`, linked in `loops.rs`) from a pair cache, for the crops
//! (`seeded.rs`, `local.rs`), and where the walk gives up.

use crate::cspace::{CSpace, Disc};
use crate::removed::Removed;
use crate::scene::{OpenSides, Side};
use crate::ObjIdx;
use nalgebra::Point2;

mod bound;
mod intervals;
mod local;
mod loops;

pub use bound::{CrossingGraph, Expansion};
pub use local::{crop_verdict, reachable_by_crops, CropVerdict, CROPS_FROM, CROP_GROWTH};
mod pieces;
mod seeded;
mod walk;

pub use seeded::{reachability_with_touches, touch_from, touch_straight, touched_from_outside};

use pieces::Cutter;

/// Symbolic name of a vertex of the free-space boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum VKey {
    /// Intersection of circles `lo < hi`, on the left (`true`) or right of the line `lo → hi`.
    CircleCircle(u32, u32, bool),
    /// Intersection of a circle with a side; `high` = the one with the larger coordinate
    /// along the side's axis (x for bottom/top, y for left/right).
    CircleSide(u32, Side, bool),
    /// The table corner where a side starts (counter-clockwise): bottom (0, 0), right
    /// (w, 0), top (w, d), left (0, d).
    Corner(Side),
}

#[derive(Debug, Clone, Copy)]
enum PieceGeom {
    /// The arc of circle `disc` covering CCW diamond turns `[a0, a1]`
    /// ([`crate::angle::diamond`]: `a0` in `[0, 4)`, `a1 − a0 ≤ 4`), traversed clockwise.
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

    /// Reachability from per-disc flags (the shaped path's answer).
    pub(crate) fn from_flags(touchable: Vec<bool>) -> Reachability {
        Reachability { touchable }
    }

    /// The per-disc flags, indexed like the scene's objects.
    pub fn flags(&self) -> &[bool] {
        &self.touchable
    }
}

/// The free-space boundary of a C-space with some discs removed: pieces linked into loops.
#[derive(Debug, Clone)]
pub(crate) struct FreeBoundary {
    pieces: Vec<Piece>,
    /// Discs with a free arc beyond an open side (touchable from outside the table).
    exterior: Vec<bool>,
    /// Loops as lists of piece indices.
    loops: Vec<Vec<u32>>,
    /// Component id of each loop.
    component: Vec<u32>,
    /// Signed area of each loop ([`FreeBoundary::signed_area`]: positive counter-clockwise),
    /// found once when the holes are joined.
    areas: Vec<f64>,
    ncomp: usize,
    /// Pieces whose end was linked to the nearest free start because no start had its
    /// vertex key (rounding near tangency).
    fallback_links: Vec<u32>,
    discs: Vec<Disc>,
    open: OpenSides,
}

impl FreeBoundary {
    /// Build the boundary of the free space of `cs` with the discs flagged in `removed` taken
    /// away (`removed` may be shorter than the disc list; missing entries mean kept): cut
    /// the pieces, link them into loops, join the holes to their components.
    pub(crate) fn new(cs: &CSpace, removed: &Removed) -> FreeBoundary {
        FreeBoundary::cut_by(cs, removed, None)
    }

    /// [`FreeBoundary::new`] from the pairs of `cs` found with nothing removed, when given.
    pub(super) fn cut_by(
        cs: &CSpace,
        removed: &Removed,
        pairs: Option<&PairCache>,
    ) -> FreeBoundary {
        let kept: Vec<bool> = (0..cs.len()).map(|i| !removed.contains_index(i)).collect();
        let cutter = Cutter::new(cs, cs.discs(), &kept);
        let cut = match pairs {
            Some(cache) => {
                assert_eq!(cache.discs, cs.len(), "a pair cache of another C-space");
                cutter.cut_with(&cache.pairs)
            }
            None => cutter.cut(),
        };
        let mut fb = FreeBoundary {
            pieces: cut.pieces,
            exterior: cut.exterior,
            loops: Vec::new(),
            component: Vec::new(),
            areas: Vec::new(),
            ncomp: 0,
            fallback_links: Vec::new(),
            discs: cs.discs().to_vec(),
            open: cs.open_sides(),
        };
        fb.link();
        fb.join_holes();
        // Within rounding of tangency a component can lack its outer loop; `reachability`
        // then decides on shrunk discs, so only a consistent boundary is checked here.
        #[cfg(debug_assertions)]
        if fb.has_one_outer_loop_per_component() {
            fb.sanity_check();
        }
        fb
    }

    /// Number of free-space components (with at least one boundary piece).
    pub(crate) fn components(&self) -> usize {
        self.ncomp
    }

    /// Which kept discs are reachable from the open sides.
    pub(crate) fn reachability(&self) -> Reachability {
        let entry = self.entry_components();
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

    /// Which components have a piece on an open side (the gripper enters them).
    fn entry_components(&self) -> Vec<bool> {
        let open_side = |k: u32| {
            matches!(self.pieces[k as usize].geom,
                PieceGeom::Side { side, .. } if self.open.contains(side))
        };
        let mut entry = vec![false; self.ncomp];
        for (l, lp) in self.loops.iter().enumerate() {
            if lp.iter().any(|&k| open_side(k)) {
                entry[self.component[l] as usize] = true;
            }
        }
        entry
    }

    /// Check the structure's invariants and panic, naming the first one broken: every
    /// piece lies in exactly one loop; consecutive pieces of a loop share a vertex key
    /// (except across the counted fallback links) and every loop closes; every component
    /// has exactly one counter-clockwise (outer) loop. Run under `debug_assertions` and by
    /// the oracle tests (through [`boundary_report`]).
    pub(crate) fn sanity_check(&self) {
        let mut count = vec![0u32; self.pieces.len()];
        for lp in &self.loops {
            for &k in lp {
                count[k as usize] += 1;
            }
        }
        if let Some(k) = count.iter().position(|&c| c != 1) {
            panic!("piece {k} lies in {} loops, not exactly one", count[k]);
        }
        let fallback = |k: u32| self.fallback_links.binary_search(&k).is_ok();
        for (l, lp) in self.loops.iter().enumerate() {
            for (m, &k) in lp.iter().enumerate() {
                let next = lp[(m + 1) % lp.len()];
                let (end, start) = (
                    self.pieces[k as usize].end,
                    self.pieces[next as usize].start,
                );
                assert!(
                    end == start || fallback(k),
                    "loop {l}: piece {k} ends at {end:?} but piece {next} starts at {start:?}"
                );
            }
        }
        let outer = self.outer_loops();
        if let Some(c) = outer.iter().position(|&n| n != 1) {
            panic!(
                "component {c} has {} counter-clockwise loops, not one",
                outer[c]
            );
        }
    }

    /// The number of counter-clockwise (outer) loops of each component.
    fn outer_loops(&self) -> Vec<u32> {
        let mut outer = vec![0u32; self.ncomp];
        for (&area, &c) in self.areas.iter().zip(&self.component) {
            if area > 0.0 {
                outer[c as usize] += 1;
            }
        }
        outer
    }

    /// Whether every free component has exactly one outer loop (false only where circles
    /// meet within rounding of tangency).
    fn has_one_outer_loop_per_component(&self) -> bool {
        self.outer_loops().iter().all(|&n| n == 1)
    }
}

/// What [`boundary_report`] found about a free-space boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundaryReport {
    /// Boundary pieces (free arcs and free stretches of the sides).
    pub pieces: usize,
    /// Closed loops the pieces form.
    pub loops: usize,
    /// Free-space components.
    pub components: usize,
    /// Piece ends linked to the nearest free start because no start had their symbolic
    /// vertex (rounding within ~1e-15 of a tangency); 0 for scenes away from tangency.
    pub fallback_links: usize,
}

/// Build the free-space boundary of `cs` with `removed` taken away, check its invariants
/// and describe it. A diagnostic for tests and for scenes that look degenerate.
///
/// # Panics
/// If an invariant of the boundary is broken (a bug): a piece in no loop or two, a loop
/// that does not close, a component without exactly one outer loop.
pub fn boundary_report(cs: &CSpace, removed: &Removed) -> BoundaryReport {
    let fb = FreeBoundary::new(cs, removed);
    fb.sanity_check();
    BoundaryReport {
        pieces: fb.pieces.len(),
        loops: fb.loops.len(),
        components: fb.components(),
        fallback_links: fb.fallback_links.len(),
    }
}

/// Which C-space discs the gripper point can touch from an open side, with the discs
/// flagged in `removed` taken away. Exact (see the module docs).
pub fn reachability(cs: &CSpace, removed: &Removed) -> Reachability {
    reachability_by(cs, removed, None)
}

/// The circle–circle overlaps of a C-space's discs with nothing removed, kept for the
/// reachabilities of the same C-space with discs removed ([`reachability_from`],
/// [`reachability_with_touches`]): each then leaves out the pairs of its removed discs
/// instead of finding the pairs again (about two thirds of a whole-table reachability;
/// the answers are the same bit for bit). It holds two intervals per overlapping pair
/// (the planner's peak memory on a ring of 10⁶ rises from 0.83 GB to 1.09 GB).
#[derive(Debug, Clone)]
pub struct PairCache {
    pairs: pieces::Pairs,
    discs: usize,
}

impl PairCache {
    /// The pairs of `cs`'s discs.
    pub fn new(cs: &CSpace) -> PairCache {
        let kept = vec![true; cs.len()];
        PairCache {
            pairs: Cutter::new(cs, cs.discs(), &kept).pairwise_blocked(),
            discs: cs.len(),
        }
    }
}

/// [`reachability`] from the pairs of `cs` found once (`pairs`, made by
/// [`PairCache::new`] from the same `cs`).
///
/// # Panics
/// If `pairs` holds another number of discs than `cs`.
pub fn reachability_from(cs: &CSpace, removed: &Removed, pairs: &PairCache) -> Reachability {
    reachability_by(cs, removed, Some(pairs))
}

/// [`reachability`], from `pairs` when given; without them walked (`walk.rs`: only the
/// loops of the components the gripper enters, the same answer), and cut whole where the
/// walk gives up.
fn reachability_by(cs: &CSpace, removed: &Removed, pairs: Option<&PairCache>) -> Reachability {
    if pairs.is_none() {
        if let Some(walked) = walk::walked_reachability(cs, removed) {
            return walked;
        }
    }
    cut_reachability(cs, removed, pairs)
}

/// [`reachability`] from the whole boundary (cut from `pairs` when given), on shrunk discs
/// where circles meet within rounding of tangency.
pub(super) fn cut_reachability(
    cs: &CSpace,
    removed: &Removed,
    pairs: Option<&PairCache>,
) -> Reachability {
    let fb = FreeBoundary::cut_by(cs, removed, pairs);
    if fb.has_one_outer_loop_per_component() {
        return fb.reachability();
    }
    FreeBoundary::new(&shrunk_for_tangency(cs), removed).reachability()
}

/// `cs` with every disc shrunk by [`crate::tol::TANGENCY_SHRINK_REL`] times the table's
/// larger side (at least 1 mm): the discs reachability decides on where circles meet within
/// rounding of tangency, and the crossing graph is built on.
pub(crate) fn shrunk_for_tangency(cs: &CSpace) -> CSpace {
    let shrink = crate::tol::TANGENCY_SHRINK_REL * cs.bounds().size().max(1e-3);
    cs.dilated(-shrink)
}
