//! The router's obstacles: the relevant kept discs in a grid and the walls grown by the
//! dilation (boxes, [`crate::walls::WallSpace`]), with the exact tests the search asks of them
//! (segments, arcs, where the gripper may touch the goal).

use super::blocks::Blocks;
use super::core::Core;
use super::geometry::{unit, wall_crossings, Sense};
use crate::angle::rem_tau;
use crate::cspace::{lens_half_angle, CSpace, Disc};
use crate::grid::SpatialGrid;
use crate::scene::Side;
use crate::tol::{ANGLE_EPS, COVERED_MARGIN, INTERIOR_TOL, ON_BOUNDARY, ZERO_DIR};
use nalgebra::{Point2, Vector2};
use std::cell::OnceCell;
use std::f64::consts::TAU;

/// How far from each end (in largest disc radii) [`World::blocked_near_ends`] looks.
const NEAR_END: f64 = 4.0;

/// Everything a route must avoid.
pub(super) struct World<'a> {
    pub(super) cs: &'a CSpace,
    /// Relevant kept discs: (scene index, disc); the goal is the last one.
    pub(super) discs: Vec<(u32, Disc)>,
    pub(super) grid: SpatialGrid,
    /// The discs other than the goal in blocks, for expansions to rule out whole blocks.
    pub(super) blocks: Blocks,
    /// The edges of the grown wall boxes.
    walls: Vec<(Point2<f64>, Point2<f64>)>,
    /// The corners of the grown wall boxes outside every other one: point nodes of the
    /// search (a path round a wall's end wraps them).
    pub(super) wall_ends: Vec<Point2<f64>>,
    /// Per local disc, once asked: the arcs of its circle deep inside another disc
    /// ([`World::covered_at`]), as (start angle, CCW sweep).
    covered: Vec<OnceCell<Vec<(f64, f64)>>>,
    /// A disc no path enters, outside the goal, for the heuristic ([`Core`]).
    pub(super) core: Option<Core>,
}

impl<'a> World<'a> {
    /// The world of `cs` with the given relevant discs and the goal disc appended last, and
    /// the search's core (kept where the goal lies outside it).
    pub(super) fn new(
        cs: &'a CSpace,
        mut discs: Vec<(u32, Disc)>,
        goal: (u32, Disc),
        core: Option<Core>,
    ) -> Self {
        let blocks = Blocks::new(&discs.iter().map(|d| d.1).collect::<Vec<Disc>>());
        discs.push(goal);
        let centres: Vec<Point2<f64>> = discs.iter().map(|d| d.1.c).collect();
        let radii: Vec<f64> = discs.iter().map(|d| d.1.r).collect();
        let grid = SpatialGrid::new(&centres, &radii);
        let rects = cs.walls().rects();
        let walls = rects.iter().flat_map(|(_, r)| r.edges()).collect();
        let mut wall_ends: Vec<Point2<f64>> = rects
            .iter()
            .flat_map(|(_, r)| r.corners())
            .filter(|p| !cs.walls().inside_wall(p))
            .collect();
        wall_ends.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        wall_ends.dedup();
        World {
            cs,
            covered: vec![OnceCell::new(); discs.len()],
            discs,
            grid,
            blocks,
            walls,
            wall_ends,
            core: core.filter(|c| c.misses(&goal.1)),
        }
    }

    /// Index of the goal among [`World::discs`].
    pub(super) fn goal_local(&self) -> usize {
        self.discs.len() - 1
    }

    /// The goal disc.
    pub(super) fn goal(&self) -> Disc {
        self.discs[self.goal_local()].1
    }

    /// The walls, as segments.
    pub(super) fn walls(&self) -> &[(Point2<f64>, Point2<f64>)] {
        &self.walls
    }

    /// Whether `p` is strictly inside a disc other than those in `skip` (local indices).
    pub(super) fn inside_other(&self, p: &Point2<f64>, skip: &[usize]) -> bool {
        let mut hit = false;
        self.grid.for_each_in_box(*p, *p, |k| {
            hit |= !skip.contains(&k) && self.discs[k].1.contains_strictly(p);
        });
        hit
    }

    /// Whether `p` is strictly inside a grown wall box.
    pub(super) fn inside_wall(&self, p: &Point2<f64>) -> bool {
        self.cs.walls().inside_wall(p)
    }

    /// Whether the gripper may touch an object at `p`: out of the walls, and in the free
    /// box or beyond one of its open sides.
    pub(super) fn may_touch_at(&self, p: &Point2<f64>) -> bool {
        let (b, e) = (self.cs.bounds(), ON_BOUNDARY);
        !self.inside_wall(p)
            && (b.contains(p, e)
                || Side::ALL
                    .iter()
                    .any(|&s| b.reaches(s, p, e) && self.cs.is_open(s)))
    }

    /// Whether all of segment `a → b` lies where the gripper may touch (exact: the segment's
    /// pieces inside the table and beyond each open side must cover it).
    pub(super) fn segment_may_touch(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        let (bx, e) = (self.cs.bounds(), ON_BOUNDARY);
        let (x0, y0, x1, y1) = (bx.lo.x, bx.lo.y, bx.hi.x, bx.hi.y);
        let dv = b - a;
        // Interval of t in [0, 1] where lo ≤ a + t·dv (one coordinate) ≤ hi.
        let clip = |p0: f64, dp: f64, lo: f64, hi: f64| -> Option<(f64, f64)> {
            if dp.abs() < ZERO_DIR {
                return (p0 >= lo && p0 <= hi).then_some((0.0, 1.0));
            }
            let (t0, t1) = ((lo - p0) / dp, (hi - p0) / dp);
            let (t0, t1) = (t0.min(t1).max(0.0), t0.max(t1).min(1.0));
            (t0 <= t1).then_some((t0, t1))
        };
        let inf = f64::INFINITY;
        let mut iv: Vec<(f64, f64)> = Vec::new();
        if let (Some(x), Some(y)) = (
            clip(a.x, dv.x, x0 - e, x1 + e),
            clip(a.y, dv.y, y0 - e, y1 + e),
        ) {
            if x.0.max(y.0) <= x.1.min(y.1) {
                iv.push((x.0.max(y.0), x.1.min(y.1)));
            }
        }
        let halves = [
            (Side::Bottom, clip(a.y, dv.y, -inf, y0 + e)),
            (Side::Top, clip(a.y, dv.y, y1 - e, inf)),
            (Side::Left, clip(a.x, dv.x, -inf, x0 + e)),
            (Side::Right, clip(a.x, dv.x, x1 - e, inf)),
        ];
        for (s, h) in halves {
            if let (true, Some(h)) = (self.cs.is_open(s), h) {
                iv.push(h);
            }
        }
        iv.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut reach = 0.0;
        for (t0, t1) in iv {
            if t0 > reach + ON_BOUNDARY {
                return false;
            }
            reach = f64::max(reach, t1);
        }
        reach >= 1.0 - ON_BOUNDARY
    }

    /// Whether the point of local disc `k`'s circle at angle `a` lies more than
    /// [`INTERIOR_TOL`] + [`COVERED_MARGIN`] inside another disc: a segment that ends there
    /// enters that disc, so a tangent arriving there is blocked. The covered arcs of each
    /// circle are found once, when first asked.
    pub(super) fn covered_at(&self, k: usize, a: f64) -> bool {
        self.covered[k]
            .get_or_init(|| self.covered_arcs(k))
            .iter()
            .any(|&(lo, sweep)| rem_tau(a - lo) < sweep)
    }

    /// The arcs of local disc `k`'s circle (start, CCW sweep) that lie deeper than
    /// [`INTERIOR_TOL`] + [`COVERED_MARGIN`] inside another disc.
    fn covered_arcs(&self, k: usize) -> Vec<(f64, f64)> {
        let dk = self.discs[k].1;
        let reach = dk.r + self.grid.rmax();
        let mut arcs = Vec::new();
        self.grid.for_each_in_box(
            dk.c - Vector2::new(reach, reach),
            dk.c + Vector2::new(reach, reach),
            |m| {
                if m == k {
                    return;
                }
                let dm = self.discs[m].1;
                let deep = dm.r - INTERIOR_TOL - COVERED_MARGIN;
                let v = dm.c - dk.c;
                let d = v.norm();
                if deep <= 0.0 || d >= dk.r + deep || d + deep <= dk.r {
                    return;
                }
                if d + dk.r <= deep {
                    arcs.push((0.0, TAU));
                    return;
                }
                let half = lens_half_angle(d, dk.r, deep);
                arcs.push((v.y.atan2(v.x) - half, 2.0 * half));
            },
        );
        arcs
    }

    /// Whether segment `a → b` enters no disc and no grown wall box.
    pub(super) fn segment_free(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        let free = !self
            .grid
            .any_near_segment(*a, *b, |k| self.discs[k].1.segment_entry(a, b).is_some());
        free && self.cs.crosses_wall(a, b).is_none()
    }

    /// Whether segment `a → b` enters a disc within `NEAR_END` of either end: a quick,
    /// exact rejection (a segment with a blocked piece is blocked) for the many bitangents
    /// in dense clutter that run straight into a neighbour. A `false` proves nothing; the
    /// whole segment is still checked when its edge is popped.
    pub(super) fn blocked_near_ends(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        let d = b - a;
        let len = d.norm();
        let near = NEAR_END * self.grid.rmax();
        if len <= 2.0 * near {
            return false;
        }
        let step = d * (near / len);
        let hits = |p: Point2<f64>, q: Point2<f64>| {
            self.grid
                .any_near_segment(p, q, |k| self.discs[k].1.segment_entry(&p, &q).is_some())
        };
        hits(*a, a + step) || hits(b - step, *b)
    }

    /// Where the walls cross the circle of local disc `j`.
    fn wall_points(&self, j: usize) -> impl Iterator<Item = Point2<f64>> + '_ {
        let dj = self.discs[j].1;
        self.walls
            .iter()
            .flat_map(move |(p, q)| wall_crossings(&dj, p, q, ON_BOUNDARY).into_iter().flatten())
    }

    /// Whether the CCW arc of local disc `j` from angle `a0` sweeping `s ≥ 0` stays out of
    /// every other disc and does not cross a wall.
    pub(super) fn arc_free(&self, j: usize, a0: f64, s: f64) -> bool {
        let dj = self.discs[j].1;
        let within = |t: f64| {
            let x = rem_tau(t - a0);
            x > ANGLE_EPS && x < s - ANGLE_EPS
        };
        let r = dj.r;
        let mut free = true;
        self.grid
            .for_each_in_box(dj.c - Vector2::new(r, r), dj.c + Vector2::new(r, r), |k| {
                if !free || k == j {
                    return;
                }
                let dk = self.discs[k].1;
                let v = dk.c - dj.c;
                let d = v.norm();
                let rr = dk.r - INTERIOR_TOL;
                let at = |t: f64| ((dj.c + unit(t) * r) - dk.c).norm();
                let mut m = at(a0).min(at(a0 + s));
                if within(v.y.atan2(v.x)) {
                    m = m.min((d - r).abs());
                }
                if m < rr {
                    free = false;
                }
            });
        free && !self.wall_points(j).any(|x| {
            let v = x - dj.c;
            within(v.y.atan2(v.x))
        })
    }

    /// An upper bound on how far (radians) the path can run round local disc `j` from angle
    /// `a` in sense `o` before it would enter another disc or cross a wall. Used to skip
    /// edges early; every arc is still checked exactly when its edge is popped.
    pub(super) fn free_sweep(&self, j: usize, a: f64, o: Sense) -> f64 {
        let dj = self.discs[j].1;
        let mut best = TAU;
        let r = dj.r;
        self.grid
            .for_each_in_box(dj.c - Vector2::new(r, r), dj.c + Vector2::new(r, r), |k| {
                if k == j {
                    return;
                }
                let dk = self.discs[k].1;
                let v = dk.c - dj.c;
                let d = v.norm();
                let rr = dk.r - INTERIOR_TOL;
                if d >= r + rr || d + r <= rr || d + rr <= r {
                    return;
                }
                let al = lens_half_angle(d, r, rr);
                let th = v.y.atan2(v.x);
                // Entering the blocked interval [th − al, th + al] from outside.
                let entry = match o {
                    Sense::Ccw => th - al,
                    Sense::Cw => th + al,
                };
                best = best.min(o.ahead(a, entry));
            });
        for x in self.wall_points(j) {
            let v = x - dj.c;
            let s = o.ahead(a, v.y.atan2(v.x));
            if s > ANGLE_EPS {
                best = best.min(s);
            }
        }
        best
    }
}
