//! The walls, in one place: where the physical walls of the closed sides are, how deep a disc
//! reaches into them, and what they take from a configuration space.
//!
//! A closed side's wall spans that side of the table exactly — flush with an adjacent open
//! side's edge, and continued [`WALL_THICKNESS`] past a corner where the adjacent side is
//! closed too, so two walls close their corner — and is [`WALL_THICKNESS`] thick outside
//! the table. The simulator, the recordings and the figures draw these boxes
//! ([`Walls::boxes`]).
//!
//! In a configuration space the walls are obstacles for the centre of a disc of some
//! radius (the gripper, a carried object): [`WallSpace`]. Inside the table that is exact:
//! the centre stays in the free box, the table with every closed side moved inward by the
//! radius ([`WallSpace::bounds`]), and exact reachability decides on that box. Beyond the
//! table the router keeps the centre out of each wall box grown by the radius *as a box*
//! ([`WallSpace::rects`]): exact along the faces, and conservative by at most
//! `(√2 − 1) · radius` at a wall's outer corners, where the true grown shape is rounded.

use crate::scene::{OpenSides, Side};
use crate::shape::{ConvexPolygon, Outline, Reach};
use crate::tol::ON_BOUNDARY;
use nalgebra::{Point2, Vector2};

/// Thickness (m) of the wall along a closed side, in the simulator and in recordings.
pub const WALL_THICKNESS: f64 = 0.05;

/// An axis-aligned box `lo ..= hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The corner of smallest coordinates.
    pub lo: Point2<f64>,
    /// The corner of largest coordinates.
    pub hi: Point2<f64>,
}

impl Aabb {
    /// The table `[0, width] × [0, depth]`.
    pub fn table(width: f64, depth: f64) -> Aabb {
        Aabb {
            lo: Point2::origin(),
            hi: Point2::new(width, depth),
        }
    }

    /// Extent along x.
    pub fn width(&self) -> f64 {
        self.hi.x - self.lo.x
    }

    /// Extent along y.
    pub fn depth(&self) -> f64 {
        self.hi.y - self.lo.y
    }

    /// The larger extent.
    pub fn size(&self) -> f64 {
        self.width().max(self.depth())
    }

    /// The centre.
    pub fn centre(&self) -> Point2<f64> {
        nalgebra::center(&self.lo, &self.hi)
    }

    /// This box grown by `r` on every side.
    pub fn grown(&self, r: f64) -> Aabb {
        Aabb {
            lo: self.lo - Vector2::new(r, r),
            hi: self.hi + Vector2::new(r, r),
        }
    }

    /// The smallest box holding this one and `other`.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            lo: Point2::new(self.lo.x.min(other.lo.x), self.lo.y.min(other.lo.y)),
            hi: Point2::new(self.hi.x.max(other.hi.x), self.hi.y.max(other.hi.y)),
        }
    }

    /// This box moved by `v`.
    pub fn shifted(&self, v: Vector2<f64>) -> Aabb {
        Aabb {
            lo: self.lo + v,
            hi: self.hi + v,
        }
    }

    /// The side's end points, in counter-clockwise order round the box.
    pub fn segment(&self, side: Side) -> (Point2<f64>, Point2<f64>) {
        let (lo, hi) = (self.lo, self.hi);
        match side {
            Side::Bottom => (lo, Point2::new(hi.x, lo.y)),
            Side::Right => (Point2::new(hi.x, lo.y), hi),
            Side::Top => (hi, Point2::new(lo.x, hi.y)),
            Side::Left => (Point2::new(lo.x, hi.y), lo),
        }
    }

    /// Signed distance of `p` from the line of `side`, positive on the box's side.
    pub fn inside_distance(&self, side: Side, p: &Point2<f64>) -> f64 {
        match side {
            Side::Bottom => p.y - self.lo.y,
            Side::Right => self.hi.x - p.x,
            Side::Top => self.hi.y - p.y,
            Side::Left => p.x - self.lo.x,
        }
    }

    /// Whether `p` lies strictly beyond the line of `side`.
    pub fn is_beyond(&self, side: Side, p: &Point2<f64>) -> bool {
        self.inside_distance(side, p) < 0.0
    }

    /// Whether `p` lies on the line of `side` or beyond it, within `slack`.
    pub fn reaches(&self, side: Side, p: &Point2<f64>, slack: f64) -> bool {
        self.inside_distance(side, p) <= slack
    }

    /// Whether `p` is in the box (boundary included), within `slack`.
    pub fn contains(&self, p: &Point2<f64>, slack: f64) -> bool {
        Side::ALL
            .iter()
            .all(|&s| self.inside_distance(s, p) >= -slack)
    }

    /// How far `p` lies inside the box: the distance to its nearest side (negative outside).
    pub fn depth_of(&self, p: &Point2<f64>) -> f64 {
        (p.x - self.lo.x)
            .min(self.hi.x - p.x)
            .min(p.y - self.lo.y)
            .min(self.hi.y - p.y)
    }

    /// The distance from `p` to the box (0 inside).
    pub fn distance(&self, p: &Point2<f64>) -> f64 {
        let dx = (self.lo.x - p.x).max(p.x - self.hi.x).max(0.0);
        let dy = (self.lo.y - p.y).max(p.y - self.hi.y).max(0.0);
        (dx * dx + dy * dy).sqrt()
    }

    /// The interval of `t` in `[0, 1]` where `a + t (b − a)` lies in the box shrunk by
    /// `margin` (Liang–Barsky), if any.
    pub fn clip(&self, a: &Point2<f64>, b: &Point2<f64>, margin: f64) -> Option<(f64, f64)> {
        let d = b - a;
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p0, dp, lo, hi) in [
            (a.x, d.x, self.lo.x + margin, self.hi.x - margin),
            (a.y, d.y, self.lo.y + margin, self.hi.y - margin),
        ] {
            if lo > hi {
                return None;
            }
            if dp == 0.0 {
                if p0 < lo || p0 > hi {
                    return None;
                }
                continue;
            }
            let (u, v) = ((lo - p0) / dp, (hi - p0) / dp);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }

    /// Whether segment `a → b` enters the open interior of the box (deeper than
    /// [`ON_BOUNDARY`]): touching a face, a corner or running along a face is not entering.
    pub fn segment_enters(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        self.clip(a, b, ON_BOUNDARY).is_some()
    }

    /// The four sides as segments.
    pub fn edges(&self) -> [(Point2<f64>, Point2<f64>); 4] {
        Side::ALL.map(|s| self.segment(s))
    }

    /// The four corners, counter-clockwise from `lo`.
    pub fn corners(&self) -> [Point2<f64>; 4] {
        Side::ALL.map(|s| self.segment(s).0)
    }
}

/// The physical walls of a table: its size and which sides are open.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walls {
    table: Aabb,
    open: OpenSides,
    /// The wall boxes, by [`Side::index`] (computed once: the simulator asks every step).
    boxes: [Option<Aabb>; 4],
}

/// How deep a disc reaches into a wall: the deepest wall and the depth (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContact {
    /// The wall's side.
    pub side: Side,
    /// How far the disc overlaps the wall (m); negative: the gap between them.
    pub depth: f64,
}

impl Walls {
    /// The walls of a `width` × `depth` table at the origin whose sides are open where
    /// `open` says.
    pub fn new(width: f64, depth: f64, open: OpenSides) -> Walls {
        Walls::of_box(Aabb::table(width, depth), open)
    }

    /// The walls of the box `table` (anywhere) whose sides are open where `open` says.
    fn of_box(table: Aabb, open: OpenSides) -> Walls {
        let mut w = Walls {
            table,
            open,
            boxes: [None; 4],
        };
        w.boxes = Side::ALL.map(|s| w.build_box(s));
        w
    }

    /// The table's rectangle.
    pub fn table(&self) -> Aabb {
        self.table
    }

    /// The open sides.
    pub fn open_sides(&self) -> OpenSides {
        self.open
    }

    /// The smallest box holding the table and every wall.
    pub fn extent(&self) -> Aabb {
        self.boxes().fold(self.table, |b, (_, w)| b.union(&w))
    }

    /// Whether `side` is open.
    pub fn is_open(&self, side: Side) -> bool {
        self.open.contains(side)
    }

    /// The wall along `side` (none when it is open): [`WALL_THICKNESS`] thick outside the
    /// table, flush with an adjacent open side, past an adjacent closed one by the thickness.
    pub fn wall_box(&self, side: Side) -> Option<Aabb> {
        self.boxes[side.index()]
    }

    fn build_box(&self, side: Side) -> Option<Aabb> {
        if self.is_open(side) {
            return None;
        }
        let (lo, hi, t) = (self.table.lo, self.table.hi, WALL_THICKNESS);
        let past = |s: Side| if self.is_open(s) { 0.0 } else { t };
        let (lo_end, hi_end) = match side {
            Side::Bottom | Side::Top => (past(Side::Left), past(Side::Right)),
            Side::Left | Side::Right => (past(Side::Bottom), past(Side::Top)),
        };
        let ((x0, y0), (x1, y1)) = match side {
            Side::Bottom => ((lo.x - lo_end, lo.y - t), (hi.x + hi_end, lo.y)),
            Side::Top => ((lo.x - lo_end, hi.y), (hi.x + hi_end, hi.y + t)),
            Side::Left => ((lo.x - t, lo.y - lo_end), (lo.x, hi.y + hi_end)),
            Side::Right => ((hi.x, lo.y - lo_end), (hi.x + t, hi.y + hi_end)),
        };
        Some(Aabb {
            lo: Point2::new(x0, y0),
            hi: Point2::new(x1, y1),
        })
    }

    /// Every wall with its side, in [`Side::ALL`] order.
    pub fn boxes(&self) -> impl Iterator<Item = (Side, Aabb)> + '_ {
        Side::ALL
            .into_iter()
            .filter_map(|s| self.boxes[s.index()].map(|b| (s, b)))
    }

    /// The deepest overlap of the disc at `c` of radius `r` with any wall (the largest
    /// `r − distance to the wall box`, or `r` plus how far the centre is inside it), if the
    /// table has a wall. Exact for discs and boxes.
    pub fn contact(&self, c: &Point2<f64>, r: f64) -> Option<WallContact> {
        let mut best: Option<WallContact> = None;
        for (k, b) in self.boxes.iter().enumerate() {
            let Some(b) = b else { continue };
            let side = Side::ALL[k];
            let inside = b.depth_of(c);
            let depth = if inside > 0.0 {
                r + inside
            } else {
                r - b.distance(c)
            };
            if best.is_none_or(|w| depth > w.depth) {
                best = Some(WallContact { side, depth });
            }
        }
        best
    }

    /// The C-space of these walls for the centre of a disc of radius `r`.
    pub fn space(&self, r: f64) -> WallSpace {
        self.space_shifted(r, Vector2::zeros())
    }

    /// The C-space of these walls for a point `offset` away from the centre of a disc of
    /// radius `r` (the gripper's centre while the disc, carried, sits at `+offset`).
    fn space_shifted(&self, r: f64, offset: Vector2<f64>) -> WallSpace {
        self.space_reaching(Outline::Disc(r).reach(), offset)
    }

    /// The C-space of these walls for a point `offset` away from the centre of `outline`
    /// (the gripper's centre while a carried object sits at `+offset`): exact along the
    /// closed sides' lines; the wall boxes grown by the outline's axis-aligned reach
    /// (conservative at their outer corners, as for a disc).
    pub fn outline_space(&self, outline: &Outline, offset: Vector2<f64>) -> WallSpace {
        self.space_reaching(outline.reach(), offset)
    }

    /// The walls' C-space for the centre of a body reaching `r` along the axes, at
    /// `offset` from the point.
    fn space_reaching(&self, r: Reach, offset: Vector2<f64>) -> WallSpace {
        let mut bounds = self.table;
        // The body's extreme `p + offset ± reach` keeps off each closed side's line.
        let t = self.table;
        for side in Side::ALL.into_iter().filter(|&s| !self.is_open(s)) {
            match side {
                Side::Bottom => bounds.lo.y = t.lo.y + r.bottom - offset.y,
                Side::Left => bounds.lo.x = t.lo.x + r.left - offset.x,
                Side::Top => bounds.hi.y = t.hi.y - r.top - offset.y,
                Side::Right => bounds.hi.x = t.hi.x - r.right - offset.x,
            }
        }
        let rects = self
            .boxes()
            .map(|(s, b)| {
                let grown = Aabb {
                    lo: b.lo - Vector2::new(r.right, r.top),
                    hi: b.hi + Vector2::new(r.left, r.bottom),
                };
                (s, grown.shifted(-offset))
            })
            .collect();
        WallSpace {
            bounds,
            open: self.open,
            rects,
        }
    }

    /// The deepest overlap of `outline` at `c` with any wall, if the table has a wall:
    /// [`Walls::contact`] for a disc, the separating-axis depth against each wall box for
    /// a polygon (exact).
    pub fn outline_contact(&self, c: &Point2<f64>, outline: &Outline) -> Option<WallContact> {
        let poly = match outline {
            Outline::Disc(r) => return self.contact(c, *r),
            Outline::Convex(p) => p,
        };
        self.boxes()
            .map(|(side, b)| {
                let wall = ConvexPolygon::rectangle([b.width(), b.depth()], 0.0);
                let depth = -poly.gap(*c, &wall, b.centre());
                WallContact { side, depth }
            })
            .reduce(|a, b| if b.depth > a.depth { b } else { a })
    }

    /// The C-space of these walls for the gripper's centre (radius `gripper`) holding a
    /// disc of radius `held` at `offset` from it: both must stay clear of the walls.
    pub fn pair_space(&self, gripper: f64, held: f64, offset: Vector2<f64>) -> WallSpace {
        self.space(gripper)
            .intersect(&self.space_shifted(held, offset))
    }
}

/// The walls as obstacles for the centre of a disc (or of a rigid pair of discs): the free
/// box of the table (exact) and the grown wall boxes (conservative by at most
/// `(√2 − 1) · radius` at a wall's outer corners, where the true grown shape is round).
#[derive(Debug, Clone, PartialEq)]
pub struct WallSpace {
    bounds: Aabb,
    open: OpenSides,
    rects: Vec<(Side, Aabb)>,
}

impl WallSpace {
    /// The walls of the box `bounds` for a point (no dilation): each closed side a line
    /// the point may reach but not cross, a wall box beyond it. A crop of a C-space, or a
    /// test's table.
    pub fn for_point(bounds: Aabb, open: OpenSides) -> WallSpace {
        Walls::of_box(bounds, open).space(0.0)
    }

    /// The free box: where the centre may be on the table. Its open sides lie on the
    /// table's open edges; reaching one is getting out.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The open sides.
    pub fn open_sides(&self) -> OpenSides {
        self.open
    }

    /// Whether `side` is open.
    pub fn is_open(&self, side: Side) -> bool {
        self.open.contains(side)
    }

    /// The grown wall boxes, each with its wall's side: the centre may not enter one.
    pub fn rects(&self) -> &[(Side, Aabb)] {
        &self.rects
    }

    /// Both spaces' constraints at once: the intersection of the free boxes, every rect.
    pub fn intersect(&self, other: &WallSpace) -> WallSpace {
        let (a, b) = (self.bounds, other.bounds);
        let bounds = Aabb {
            lo: Point2::new(a.lo.x.max(b.lo.x), a.lo.y.max(b.lo.y)),
            hi: Point2::new(a.hi.x.min(b.hi.x), a.hi.y.min(b.hi.y)),
        };
        let mut rects = self.rects.clone();
        rects.extend_from_slice(&other.rects);
        WallSpace {
            bounds,
            open: self.open,
            rects,
        }
    }

    /// The first wall whose grown box segment `a → b` enters, if any.
    pub fn segment_enters(&self, a: &Point2<f64>, b: &Point2<f64>) -> Option<Side> {
        self.rects
            .iter()
            .find(|(_, r)| r.segment_enters(a, b))
            .map(|(s, _)| *s)
    }

    /// Whether `p` is strictly inside a grown wall box (deeper than [`ON_BOUNDARY`]).
    pub fn inside_wall(&self, p: &Point2<f64>) -> bool {
        self.rects.iter().any(|(_, r)| r.depth_of(p) > ON_BOUNDARY)
    }

    /// `p` moved out of every grown wall box, each time to the box's nearest face (a few
    /// passes, for where boxes overlap); `None` when that does not get it out (a pocket
    /// narrower than what moves).
    pub fn push_out(&self, p: &Point2<f64>) -> Option<Point2<f64>> {
        let mut q = *p;
        for _ in 0..=self.rects.len() {
            let Some((_, r)) = self.rects.iter().find(|(_, r)| r.depth_of(&q) > 0.0) else {
                return Some(q);
            };
            let side = Side::ALL
                .into_iter()
                .min_by(|&a, &b| {
                    r.inside_distance(a, &q)
                        .total_cmp(&r.inside_distance(b, &q))
                })
                .expect("four sides");
            q += side.outward_normal() * r.inside_distance(side, &q);
        }
        (!self.rects.iter().any(|(_, r)| r.depth_of(&q) > 0.0)).then_some(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shelf() -> Walls {
        // Bottom open, the other three closed.
        Walls::new(0.4, 0.3, OpenSides::only(Side::Bottom))
    }

    #[test]
    fn the_extent_holds_the_table_and_every_wall_and_nothing_more() {
        let w = Walls::new(0.4, 0.3, OpenSides::only(Side::Bottom));
        let e = w.extent();
        let boxes: Vec<Aabb> = w.boxes().map(|(_, b)| b).collect();
        assert_eq!(boxes.len(), 3);
        for b in boxes.iter().chain([&w.table()]) {
            assert!(e.contains(&b.lo, 0.0) && e.contains(&b.hi, 0.0));
        }
        // Tight: each side of the extent is some box's side.
        let t = WALL_THICKNESS;
        assert_eq!(
            (e.lo.x, e.lo.y, e.hi.x, e.hi.y),
            (-t, 0.0, 0.4 + t, 0.3 + t)
        );
        let a = Aabb::table(1.0, 1.0);
        let b = a.shifted(Vector2::new(2.0, -1.0));
        assert_eq!(
            a.union(&b),
            Aabb {
                lo: Point2::new(0.0, -1.0),
                hi: Point2::new(3.0, 1.0)
            }
        );
    }

    #[test]
    fn walls_end_flush_with_open_edges_and_close_closed_corners() {
        let w = shelf();
        let left = w.wall_box(Side::Left).unwrap();
        assert_eq!(left.lo, Point2::new(-WALL_THICKNESS, 0.0));
        assert_eq!(left.hi, Point2::new(0.0, 0.3 + WALL_THICKNESS));
        let top = w.wall_box(Side::Top).unwrap();
        assert_eq!(top.lo, Point2::new(-WALL_THICKNESS, 0.3));
        assert!(w.wall_box(Side::Bottom).is_none());
    }

    #[test]
    fn wall_contact_is_the_disc_overlap_with_the_nearest_wall() {
        let w = shelf();
        let c = w.contact(&Point2::new(0.01, 0.1), 0.02).unwrap();
        assert_eq!(c.side, Side::Left);
        assert!((c.depth - 0.01).abs() < 1e-15);
        // Below the table's open edge, next to the left wall's end: the corner is nearest.
        let c = w.contact(&Point2::new(0.01, -0.01), 0.02).unwrap();
        assert!((c.depth - (0.02 - 0.0002f64.sqrt())).abs() < 1e-15);
        // Centre inside the wall.
        let c = w.contact(&Point2::new(-0.01, 0.1), 0.02).unwrap();
        assert!((c.depth - 0.03).abs() < 1e-15);
    }

    #[test]
    fn the_free_box_is_the_table_inset_on_closed_sides() {
        let s = shelf().space(0.02);
        let b = s.bounds();
        assert_eq!(
            (b.lo.x, b.lo.y, b.hi.x, b.hi.y),
            (0.02, 0.0, 0.4 - 0.02, 0.3 - 0.02)
        );
        // A pair: the held disc 0.03 to the gripper's right, radius 0.025.
        let p = shelf().pair_space(0.02, 0.025, Vector2::new(0.03, 0.0));
        let b = p.bounds();
        assert!((b.lo.x - 0.02).abs() < 1e-15);
        assert!((b.hi.x - (0.4 - 0.055)).abs() < 1e-15, "{}", b.hi.x);
        // Every point of the free box is clear of the walls for both discs.
        for k in 0..=20 {
            let g = Point2::new(b.lo.x + (b.hi.x - b.lo.x) * k as f64 / 20.0, b.hi.y);
            let walls = shelf();
            assert!(walls.contact(&g, 0.02).unwrap().depth <= 1e-15);
            let held = g + Vector2::new(0.03, 0.0);
            assert!(walls.contact(&held, 0.025).unwrap().depth <= 1e-15);
            assert!(!p.inside_wall(&g));
        }
    }

    #[test]
    fn segments_enter_a_grown_wall_only_through_its_interior() {
        let s = shelf().space(0.02);
        let (a, b) = (Point2::new(0.1, -0.1), Point2::new(-0.1, -0.1));
        assert_eq!(s.segment_enters(&a, &b), None, "below the wall's grown end");
        let (a, b) = (Point2::new(0.1, -0.01), Point2::new(-0.1, -0.01));
        assert_eq!(s.segment_enters(&a, &b), Some(Side::Left));
        // Along the band's edge: touching, not entering.
        let (a, b) = (Point2::new(0.02, 0.0), Point2::new(0.02, 0.2));
        assert_eq!(s.segment_enters(&a, &b), None);
    }

    #[test]
    fn push_out_moves_a_point_to_the_band_edge_or_says_it_cannot() {
        let s = shelf().space(0.02);
        let q = s.push_out(&Point2::new(0.005, 0.1)).unwrap();
        assert_eq!(q, Point2::new(0.02, 0.1));
        let q = s.push_out(&Point2::new(0.01, 0.29)).unwrap();
        assert!(!s.inside_wall(&q) && (q.x - 0.02).abs() < 1e-15 && (q.y - 0.28).abs() < 1e-15);
        assert_eq!(
            s.push_out(&Point2::new(0.2, 0.1)),
            Some(Point2::new(0.2, 0.1))
        );
        // A 3 cm wide slot for a 2 cm gripper: no way out of the walls.
        let slot = Walls::new(0.03, 0.3, OpenSides::only(Side::Bottom)).space(0.02);
        assert_eq!(slot.push_out(&Point2::new(0.015, 0.1)), None);
    }
}
