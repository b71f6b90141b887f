//! The *core*: a disc that no path of a search can enter, round which the search's
//! heuristic measures (a tighter lower bound than the straight distance where the route
//! must go round the clutter).
//!
//! The anchor is the centre of a kept disc (the target's, where it is kept). Every point of
//! the free space the search runs in (the component of the start, which the relevant
//! discs, the walls and the table's sides bound) is outside that disc, and the anchor is not
//! in that component: it lies inside a relevant disc, or in a pocket that relevant discs
//! enclose (a hidden disc is one the gripper cannot touch). The largest open disc round the
//! anchor that meets no relevant circle, no wall box and no side line of the free box is
//! therefore either inside the anchor's disc or inside its pocket: no path of the search
//! enters it. The shortest way from `p` to `q` that keeps out of it ([`Core::around`]) is
//! then a lower bound on any path from `p` to `q`, and the lower bound it gives on the way
//! to the goal is consistent (it is a distance of the plane without the core, and the goal
//! lies outside the core), so A* stays exact with it.

use crate::cspace::{CSpace, Disc};
use crate::walls::Aabb;
use nalgebra::Point2;

/// The core's radius is the clearance round the anchor times `1 − CORE_SHRINK`: rounding in
/// the distances never lets it reach a circle the search may run along.
const CORE_SHRINK: f64 = 1e-9;

/// A disc no path of one search enters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Core {
    o: Point2<f64>,
    r: f64,
}

impl Core {
    /// The largest disc round `anchor` (the centre of a kept disc) that meets no circle of
    /// `discs` (every relevant kept disc, the goal included), no wall box of `walls` and no
    /// side line of the free box `bounds`, a little smaller ([`CORE_SHRINK`]); `None`
    /// where that is empty (the anchor on a circle, in a wall or beyond a side).
    pub(super) fn round<'d>(
        anchor: Point2<f64>,
        discs: impl Iterator<Item = &'d Disc>,
        walls: impl Iterator<Item = &'d Aabb>,
        bounds: &Aabb,
    ) -> Option<Core> {
        let mut r = bounds.depth_of(&anchor);
        for w in walls {
            r = r.min(w.distance(&anchor));
        }
        for d in discs {
            r = r.min(((d.c - anchor).norm() - d.r).abs());
        }
        let r = r * (1.0 - CORE_SHRINK);
        (r > 0.0).then_some(Core { o: anchor, r })
    }

    /// [`Core::round`] among the discs of `cs` for which `obstacle` holds, its wall boxes
    /// and its free box.
    pub(super) fn round_in(
        cs: &CSpace,
        anchor: Point2<f64>,
        obstacle: impl Fn(usize, &Disc) -> bool,
    ) -> Option<Core> {
        let discs = cs.discs().iter().enumerate();
        let walls = cs.walls().rects().iter().map(|(_, r)| r);
        let obstacles = discs.filter(|&(i, d)| obstacle(i, d)).map(|(_, d)| d);
        Core::round(anchor, obstacles, walls, &cs.bounds())
    }

    /// Whether `d` lies outside the core (touching it at most): every point of `d` is then
    /// as far from `d`'s centre round the core as straight.
    pub(super) fn misses(&self, d: &Disc) -> bool {
        (d.c - self.o).norm() - d.r >= self.r
    }

    /// The length of the shortest path from `p` to `q` that does not enter the core: the
    /// straight distance where that segment misses it, else the tangents from both and the
    /// arc between. The straight distance when `p` or `q` lies inside the core (a point no
    /// path of the search reaches: any lower bound serves).
    pub(super) fn around(&self, p: &Point2<f64>, q: &Point2<f64>) -> f64 {
        let straight = (q - p).norm();
        let (u, v) = (p - self.o, q - self.o);
        let (a, b) = (u.norm(), v.norm());
        if a <= self.r || b <= self.r {
            return straight;
        }
        // The angle between the two directions, in [0, π].
        let theta = (u.x * v.y - u.y * v.x).abs().atan2(u.dot(&v));
        // The angles at the centre between each point and its tangent point.
        let (ta, tb) = ((self.r / a).acos(), (self.r / b).acos());
        let arc = theta - ta - tb;
        if arc <= 0.0 {
            return straight;
        }
        let tangents = (a * a - self.r * self.r).sqrt() + (b * b - self.r * self.r).sqrt();
        (tangents + self.r * arc).max(straight)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn core(r: f64) -> Core {
        Core {
            o: Point2::origin(),
            r,
        }
    }

    #[test]
    fn round_the_core_between_opposite_points_is_half_a_turn_and_two_tangents() {
        let c = core(1.0);
        let (p, q) = (Point2::new(-2.0, 0.0), Point2::new(2.0, 0.0));
        // Tangents of length √3 each, and the arc between the tangent points: π − 2·(π/3).
        let want = 2.0 * 3f64.sqrt() + (PI - 2.0 * PI / 3.0);
        assert!((c.around(&p, &q) - want).abs() < 1e-12);
        // A segment that misses the core is its own length.
        let (p, q) = (Point2::new(-2.0, 1.5), Point2::new(2.0, 1.5));
        assert_eq!(c.around(&p, &q), 4.0);
    }

    /// Against brute force: of the paths p → a point of the circle → the arc between → a
    /// point of the circle → q whose straight legs miss the core, on a grid of angles, the
    /// shortest is never shorter than `around` and comes within the grid's error of it.
    #[test]
    fn around_is_the_shortest_way_outside_the_core() {
        let mut next = crate::test_rng::unit_stream(77);
        let c = core(0.7);
        let misses = |a: Point2<f64>, b: Point2<f64>| {
            // The segment's distance to the centre is at least the radius.
            let d = b - a;
            let t = (-(a.coords.dot(&d)) / d.norm_squared()).clamp(0.0, 1.0);
            (a + d * t).coords.norm() >= c.r * (1.0 - 1e-12)
        };
        let n = 256;
        let on_circle: Vec<Point2<f64>> = (0..n)
            .map(|k| {
                let phi = 2.0 * PI * k as f64 / n as f64;
                Point2::new(c.r * phi.cos(), c.r * phi.sin())
            })
            .collect();
        let mut wrapped = 0;
        for _ in 0..120 {
            let point = |s: f64, t: f64| {
                let (rho, phi) = (0.75 + 2.0 * s, 2.0 * PI * t);
                Point2::new(rho * phi.cos(), rho * phi.sin())
            };
            let (p, q) = (point(next(), next()), point(next(), next()));
            let got = c.around(&p, &q);
            assert!(got >= (q - p).norm() - 1e-12);
            if misses(p, q) {
                assert!((got - (q - p).norm()).abs() < 1e-12);
                continue;
            }
            let from_p: Vec<usize> = (0..n).filter(|&k| misses(p, on_circle[k])).collect();
            let to_q: Vec<usize> = (0..n).filter(|&k| misses(on_circle[k], q)).collect();
            let mut best = f64::INFINITY;
            for &i in &from_p {
                for &j in &to_q {
                    let steps = i.abs_diff(j).min(n - i.abs_diff(j));
                    let arc = c.r * 2.0 * PI * steps as f64 / n as f64;
                    let len = (on_circle[i] - p).norm() + arc + (q - on_circle[j]).norm();
                    best = best.min(len);
                }
            }
            assert!(got <= best + 1e-9, "{got} > {best}");
            assert!(best - got < 0.03, "{got} much shorter than {best}");
            wrapped += 1;
        }
        assert!(wrapped > 30, "only {wrapped} pairs went round the core");
    }

    #[test]
    fn the_core_keeps_off_every_circle_wall_and_side() {
        let bounds = Aabb {
            lo: Point2::new(0.0, 0.0),
            hi: Point2::new(4.0, 3.0),
        };
        let discs = [
            Disc {
                c: Point2::new(1.0, 1.0),
                r: 0.5,
            },
            Disc {
                c: Point2::new(2.2, 1.0),
                r: 0.4,
            },
        ];
        // Inside the first disc: as far as its circle.
        let c = Core::round(Point2::new(1.0, 1.0), discs.iter(), [].iter(), &bounds).unwrap();
        assert!((c.r - 0.5).abs() < 1e-8 && c.r < 0.5);
        // Between the discs: the nearer circle (the second, 0.2 − 0 away from (1.8, 1)).
        let c = Core::round(Point2::new(1.7, 1.0), discs.iter(), [].iter(), &bounds).unwrap();
        assert!((c.r - 0.1).abs() < 1e-8);
        // Near a side.
        let c = Core::round(Point2::new(3.9, 2.5), discs.iter(), [].iter(), &bounds).unwrap();
        assert!((c.r - 0.1).abs() < 1e-8);
        // Inside a wall, or on a circle: none.
        let wall = Aabb {
            lo: Point2::new(3.0, 2.0),
            hi: Point2::new(4.0, 3.0),
        };
        assert!(Core::round(Point2::new(3.5, 2.5), discs.iter(), [wall].iter(), &bounds).is_none());
        assert!(Core::round(Point2::new(1.5, 1.0), discs.iter(), [].iter(), &bounds).is_none());
        assert!(c.misses(&discs[0]) && c.misses(&discs[1]));
    }
}
