//! Configuration space: every object disc dilated by the gripper radius, the gripper a point.

use crate::grid::SpatialGrid;
use crate::removed::Removed;
use crate::scene::{OpenSides, Scene, Side};
use crate::tol::INTERIOR_TOL;
use crate::walls::{Aabb, WallSpace};
use crate::ObjIdx;
use nalgebra::{Point2, Vector2};

/// A closed disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre.
    pub c: Point2<f64>,
    /// Radius.
    pub r: f64,
}

impl Disc {
    /// Whether point `p` is in the open interior, beyond the [`INTERIOR_TOL`] margin.
    pub fn contains_strictly(&self, p: &Point2<f64>) -> bool {
        let rr = self.r - INTERIOR_TOL;
        rr > 0.0 && (p - self.c).norm_squared() < rr * rr
    }

    /// The gap between segment `a → b` and the disc: the distance from the segment to the
    /// centre minus the radius (negative when the segment enters the disc).
    pub fn segment_gap(&self, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
        let ab: Vector2<f64> = b - a;
        let t = if ab.norm_squared() > 0.0 {
            ((self.c - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + ab * t - self.c).norm() - self.r
    }

    /// The parameter `t` in `[0, 1]` at which segment `a → b` first enters the disc's open
    /// interior (beyond [`INTERIOR_TOL`]), if it does.
    pub fn segment_entry(&self, a: &Point2<f64>, b: &Point2<f64>) -> Option<f64> {
        let rr = self.r - INTERIOR_TOL;
        if rr <= 0.0 {
            return None;
        }
        let d: Vector2<f64> = b - a;
        let f: Vector2<f64> = a - self.c;
        let aa = d.norm_squared();
        let cc = f.norm_squared() - rr * rr;
        if cc < 0.0 {
            return Some(0.0);
        }
        if aa == 0.0 {
            return None;
        }
        let bb = f.dot(&d);
        let disc = bb * bb - aa * cc;
        if disc <= 0.0 {
            return None;
        }
        let t = (-bb - disc.sqrt()) / aa;
        (0.0..1.0).contains(&t).then_some(t)
    }
}

/// The half-angle of the arc of a circle of radius `r` that lies inside a circle of radius
/// `other` whose centre is `d > 0` away (law of cosines, clamped to a valid cosine).
pub(crate) fn lens_half_angle(d: f64, r: f64, other: f64) -> f64 {
    ((d * d + r * r - other * other) / (2.0 * d * r))
        .clamp(-1.0, 1.0)
        .acos()
}

/// The C-space of a scene: one disc per object (same indices as the scene) of radius
/// `object radius + gripper radius`, and the walls grown by the gripper radius
/// ([`WallSpace`]): on the table the gripper's centre stays in the free box
/// ([`CSpace::bounds`], the table with each closed side moved in by the radius).
#[derive(Debug, Clone, PartialEq)]
pub struct CSpace {
    discs: Vec<Disc>,
    walls: WallSpace,
    target: ObjIdx,
}

impl CSpace {
    /// Dilate every object of `scene` by the gripper radius.
    pub fn new(scene: &Scene) -> CSpace {
        let g = scene.gripper_radius();
        let discs = scene
            .indices()
            .map(|i| Disc {
                c: scene.centre(i),
                r: scene.radius(i) + g,
            })
            .collect();
        CSpace {
            discs,
            walls: scene.walls().space(g),
            target: scene.target(),
        }
    }

    /// The objects of `scene` dilated by `dilation` instead of the gripper radius: the
    /// C-space of a disc of radius `dilation` (a carried object, say) among them, the walls
    /// grown by `dilation` too.
    pub fn with_dilation(scene: &Scene, dilation: f64) -> CSpace {
        let mut cs = CSpace::new(scene);
        let g = scene.gripper_radius();
        for d in &mut cs.discs {
            d.r += dilation - g;
        }
        cs.walls = scene.walls().space(dilation);
        cs
    }

    /// This C-space with every disc grown by `extra` (shrunk where it is negative). The
    /// router's clearance rungs grow only the exposed discs instead.
    pub fn dilated(&self, extra: f64) -> CSpace {
        let mut cs = self.clone();
        for d in &mut cs.discs {
            d.r += extra;
        }
        cs
    }

    /// The discs for which `keep` holds (in index order, `goal` among them) as a C-space of
    /// their own, each but `goal` grown by `extra`, the walls unchanged; and `goal`'s index
    /// in it (also its target). The router's clearance rungs use it: only the exposed discs
    /// matter there, so a rung costs what they cost, not what the whole table does.
    pub(crate) fn grown_subset(
        &self,
        extra: f64,
        goal: ObjIdx,
        keep: impl Fn(usize, &Disc) -> bool,
    ) -> (CSpace, ObjIdx) {
        let mut local_goal = 0;
        let mut discs = Vec::new();
        for (k, d) in self.discs.iter().enumerate() {
            if k == goal.index() {
                local_goal = discs.len();
                discs.push(*d);
            } else {
                let grown = Disc {
                    c: d.c,
                    r: d.r + extra,
                };
                if keep(k, &grown) {
                    discs.push(grown);
                }
            }
        }
        let goal = ObjIdx(local_goal as u32);
        (CSpace::from_parts(discs, self.walls.clone(), goal), goal)
    }

    /// This C-space with `disc` appended (a goal that is not an object); returns its index.
    pub fn with_goal(mut self, disc: Disc) -> (CSpace, ObjIdx) {
        self.discs.push(disc);
        let goal = ObjIdx((self.discs.len() - 1) as u32);
        (self, goal)
    }

    /// The part of this C-space inside the box `lo..hi` (which must lie in
    /// [`CSpace::bounds`] but where it passes an open side) as a C-space of its own: disc
    /// `keep` and every kept disc (not `removed`) that meets the box, shifted so that `lo`
    /// is the origin, in a `hi − lo` box whose sides are open where `open` says (closed ones
    /// lines, [`WallSpace::for_point`]: reachability needs only the box). Returns it and
    /// `keep`'s index in it (also its target). Inside the box the free space of the two is
    /// the same, so a way out the crop finds through a side that is open in both is one
    /// here too; with the box's other sides closed the crop never finds a way this C-space
    /// lacks.
    pub fn crop(
        &self,
        removed: &Removed,
        lo: Point2<f64>,
        hi: Point2<f64>,
        open: OpenSides,
        keep: ObjIdx,
    ) -> (CSpace, ObjIdx) {
        self.crop_among(0..self.len(), removed, lo, hi, open, keep)
    }

    /// [`CSpace::crop`] with the discs to consider given (a superset of those meeting the
    /// box, in increasing order).
    fn crop_among(
        &self,
        candidates: impl Iterator<Item = usize>,
        removed: &Removed,
        lo: Point2<f64>,
        hi: Point2<f64>,
        open: OpenSides,
        keep: ObjIdx,
    ) -> (CSpace, ObjIdx) {
        let meets = |d: &Disc| {
            d.c.x + d.r > lo.x && d.c.x - d.r < hi.x && d.c.y + d.r > lo.y && d.c.y - d.r < hi.y
        };
        let shift = lo - Point2::origin();
        let moved = |d: &Disc| Disc {
            c: d.c - shift,
            r: d.r,
        };
        let mut discs = vec![moved(&self.discs[keep.index()])];
        discs.extend(
            candidates
                .filter(|&i| i != keep.index() && !removed.contains_index(i))
                .map(|i| &self.discs[i])
                .filter(|d| meets(d))
                .map(moved),
        );
        let size = hi - lo;
        let walls = WallSpace::for_point(Aabb::table(size.x, size.y), open);
        (CSpace::from_parts(discs, walls, ObjIdx(0)), ObjIdx(0))
    }

    /// Build from raw parts: the discs, the walls (for a point of the C-space) and the
    /// target.
    ///
    /// # Panics
    /// If `target` is out of range.
    pub(crate) fn from_parts(discs: Vec<Disc>, walls: WallSpace, target: ObjIdx) -> CSpace {
        assert!(target.index() < discs.len(), "target out of range");
        CSpace {
            discs,
            walls,
            target,
        }
    }

    /// All discs, indexed like the scene's objects.
    pub fn discs(&self) -> &[Disc] {
        &self.discs
    }

    /// Disc of object `i`.
    pub fn disc(&self, i: ObjIdx) -> Disc {
        self.discs[i.index()]
    }

    /// Number of discs.
    pub fn len(&self) -> usize {
        self.discs.len()
    }

    /// Whether there are no discs.
    pub fn is_empty(&self) -> bool {
        self.discs.is_empty()
    }

    /// The free box: where the centre may be on the table (the table with each closed
    /// side moved in by the dilation). Its open sides lie on the table's open edges.
    pub fn bounds(&self) -> Aabb {
        self.walls.bounds()
    }

    /// The walls as obstacles of this C-space.
    pub fn walls(&self) -> &WallSpace {
        &self.walls
    }

    /// Whether `side` is open.
    pub fn is_open(&self, side: Side) -> bool {
        self.walls.is_open(side)
    }

    /// The open sides.
    pub fn open_sides(&self) -> OpenSides {
        self.walls.open_sides()
    }

    /// The target.
    pub fn target(&self) -> ObjIdx {
        self.target
    }

    /// The first wall whose grown box segment `a → b` enters, if any: touching it or
    /// running along its face is not entering.
    pub fn crosses_wall(&self, a: &Point2<f64>, b: &Point2<f64>) -> Option<Side> {
        self.walls.segment_enters(a, b)
    }

    /// Kept discs (not in `removed`) whose interior segment `a → b` enters, in order of
    /// first entry (ties by index).
    pub fn segment_hits(
        &self,
        a: &Point2<f64>,
        b: &Point2<f64>,
        removed: &Removed,
    ) -> Vec<(f64, ObjIdx)> {
        let mut hits: Vec<(f64, ObjIdx)> = self
            .discs
            .iter()
            .enumerate()
            .filter(|(i, _)| !removed.contains_index(*i))
            .filter_map(|(i, d)| d.segment_entry(a, b).map(|t| (t, ObjIdx(i as u32))))
            .collect();
        sort_by_entry(&mut hits);
        hits
    }

    /// Whether segment `a → b` keeps at least `margin` off every disc not in `removed`
    /// (but `except`, when given) ([`Disc::segment_gap`]); [`DiscIndex::segment_clear`]
    /// for a large scene.
    pub fn segment_clear(
        &self,
        a: &Point2<f64>,
        b: &Point2<f64>,
        removed: &Removed,
        except: Option<ObjIdx>,
        margin: f64,
    ) -> bool {
        (0..self.discs.len()).all(|j| self.keeps_off(j, a, b, removed, except, margin))
    }

    /// Whether segment `a → b` keeps `margin` off disc `j`, or `j` is removed or `except`:
    /// the test of [`CSpace::segment_clear`] and [`DiscIndex::segment_clear`] for one disc.
    fn keeps_off(
        &self,
        j: usize,
        a: &Point2<f64>,
        b: &Point2<f64>,
        removed: &Removed,
        except: Option<ObjIdx>,
        margin: f64,
    ) -> bool {
        except.is_some_and(|e| e.index() == j)
            || removed.contains_index(j)
            || self.discs[j].segment_gap(a, b) >= margin
    }

    /// The discs bucketed for many segment queries (a whole path against a large scene).
    pub fn index(&self) -> DiscIndex<'_> {
        let centres: Vec<Point2<f64>> = self.discs.iter().map(|d| d.c).collect();
        let radii: Vec<f64> = self.discs.iter().map(|d| d.r).collect();
        DiscIndex {
            cs: self,
            grid: SpatialGrid::new(&centres, &radii),
        }
    }
}

/// Order segment hits by entry parameter, ties by index.
fn sort_by_entry(hits: &mut [(f64, ObjIdx)]) {
    hits.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
}

/// A [`CSpace`]'s discs in a uniform bucket grid: [`CSpace::segment_hits`] in time proportional
/// to the segment's length rather than to the number of discs.
#[derive(Debug, Clone)]
pub struct DiscIndex<'a> {
    cs: &'a CSpace,
    grid: SpatialGrid,
}

impl DiscIndex<'_> {
    /// The same as [`CSpace::segment_hits`].
    pub fn segment_hits(
        &self,
        a: &Point2<f64>,
        b: &Point2<f64>,
        removed: &Removed,
    ) -> Vec<(f64, ObjIdx)> {
        self.segment_hits_of(self.cs, a, b, removed)
    }

    /// The same as [`CSpace::segment_clear`], looking only at the discs near the segment.
    pub fn segment_clear(
        &self,
        a: &Point2<f64>,
        b: &Point2<f64>,
        removed: &Removed,
        except: Option<ObjIdx>,
        margin: f64,
    ) -> bool {
        let reach = Vector2::new(margin, margin);
        let lo = Point2::new(a.x.min(b.x), a.y.min(b.y)) - reach;
        let hi = Point2::new(a.x.max(b.x), a.y.max(b.y)) + reach;
        let mut clear = true;
        self.grid.for_each_in_box(lo, hi, |j| {
            clear = clear && self.cs.keeps_off(j, a, b, removed, except, margin);
        });
        clear
    }

    /// The discs other than `i` whose interiors overlap disc `i`'s, in index order.
    pub fn overlapping(&self, i: ObjIdx) -> Vec<ObjIdx> {
        let d = self.cs.disc(i);
        let reach = Vector2::new(d.r, d.r);
        let mut out = Vec::new();
        self.grid.for_each_in_box(d.c - reach, d.c + reach, |j| {
            let e = self.cs.discs[j];
            if j != i.index() && (e.c - d.c).norm() < e.r + d.r {
                out.push(ObjIdx(j as u32));
            }
        });
        out.sort_unstable();
        out
    }

    /// Call `f(i, j)` (i < j) for every pair of discs that may overlap once each is grown
    /// by `grow`, each pair once (a superset: the exact test is the caller's).
    pub(crate) fn for_each_overlapping_pair(&self, grow: f64, f: impl FnMut(usize, usize)) {
        let centres: Vec<Point2<f64>> = self.cs.discs.iter().map(|d| d.c).collect();
        let radii: Vec<f64> = self.cs.discs.iter().map(|d| d.r).collect();
        self.grid
            .for_each_overlapping_pair(&centres, &radii, grow, f);
    }

    /// [`CSpace::crop`] of `other` (a C-space like those of
    /// [`DiscIndex::segment_hits_of`]), finding the discs that meet the box through this
    /// index instead of scanning them all.
    pub fn crop_of(
        &self,
        other: &CSpace,
        removed: &Removed,
        lo: Point2<f64>,
        hi: Point2<f64>,
        open: OpenSides,
        keep: ObjIdx,
    ) -> (CSpace, ObjIdx) {
        let mut near = Vec::new();
        self.grid.for_each_in_box(lo, hi, |i| near.push(i));
        near.sort_unstable();
        other.crop_among(near.into_iter(), removed, lo, hi, open, keep)
    }

    /// [`CSpace::segment_hits`] of `other`, a C-space whose first discs have this index's
    /// centres and radii no larger (the same objects dilated less; discs beyond those are
    /// ignored): one index serves every dilation up to the one it was built for.
    pub fn segment_hits_of(
        &self,
        other: &CSpace,
        a: &Point2<f64>,
        b: &Point2<f64>,
        removed: &Removed,
    ) -> Vec<(f64, ObjIdx)> {
        debug_assert!(other.len() >= self.cs.len());
        let mut hits = Vec::new();
        self.grid.any_near_segment(*a, *b, |i| {
            if !removed.contains_index(i) {
                let d = other.discs[i];
                debug_assert!(d.c == self.cs.discs[i].c && d.r <= self.cs.discs[i].r);
                if let Some(t) = d.segment_entry(a, b) {
                    hits.push((t, ObjIdx(i as u32)));
                }
            }
            false
        });
        sort_by_entry(&mut hits);
        hits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indexed_segment_hits_equal_the_brute_force_ones() {
        use crate::{generate, GenParams, Scene};
        let mut checked = 0;
        for seed in 0..40u64 {
            let n = [9usize, 40, 200, 1000][seed as usize % 4];
            let mut p = GenParams::ring(seed, n);
            let side = (0.078 * (n as f64).sqrt()).max(0.5);
            (p.width, p.depth) = (side, side);
            let cs = CSpace::new(&Scene::new(generate(&p).unwrap()).unwrap());
            let idx = cs.index();
            let removed: Removed = (0..cs.len() as u32)
                .filter(|i| i % 5 == 0)
                .map(ObjIdx)
                .collect();
            let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            let mut next = || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 11) as f64 / (1u64 << 53) as f64 * (side + 0.4) - 0.2
            };
            for _ in 0..50 {
                let (a, b) = (Point2::new(next(), next()), Point2::new(next(), next()));
                for rm in [&Removed::NONE, &removed] {
                    assert_eq!(idx.segment_hits(&a, &b, rm), cs.segment_hits(&a, &b, rm));
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 4000);
    }

    #[test]
    fn segment_entry_basics() {
        let d = Disc {
            c: Point2::new(0.0, 0.0),
            r: 1.0,
        };
        let t = d
            .segment_entry(&Point2::new(-2.0, 0.0), &Point2::new(2.0, 0.0))
            .unwrap();
        assert!((t - 0.25).abs() < 1e-9);
        // Tangent segment grazes: no entry.
        assert!(d
            .segment_entry(&Point2::new(-2.0, 1.0), &Point2::new(2.0, 1.0))
            .is_none());
        // Starting inside.
        assert_eq!(
            d.segment_entry(&Point2::new(0.0, 0.0), &Point2::new(2.0, 0.0)),
            Some(0.0)
        );
        // Stopping before the disc.
        assert!(d
            .segment_entry(&Point2::new(-3.0, 0.0), &Point2::new(-1.5, 0.0))
            .is_none());
        // Ending exactly on the boundary is not an entry.
        assert!(d
            .segment_entry(&Point2::new(-3.0, 0.0), &Point2::new(-1.0, 0.0))
            .is_none());
    }
}
