//! Distances between segments and boxes, for swept-disc tests (a disc of radius `r` swept
//! along a segment clears a box when their distance is at least `r`).

use nalgebra::{Point2, Vector2};

/// The distance between segment `a → b` and the box with centre `c` and half extents `h`
/// (0 when they meet).
pub fn segment_box_distance(
    a: Point2<f64>,
    b: Point2<f64>,
    c: Point2<f64>,
    h: Vector2<f64>,
) -> f64 {
    let inside = |p: Point2<f64>| (p.x - c.x).abs() <= h.x && (p.y - c.y).abs() <= h.y;
    if inside(a) || inside(b) {
        return 0.0;
    }
    let corners = [
        Point2::new(c.x - h.x, c.y - h.y),
        Point2::new(c.x + h.x, c.y - h.y),
        Point2::new(c.x + h.x, c.y + h.y),
        Point2::new(c.x - h.x, c.y + h.y),
    ];
    (0..4)
        .map(|k| segment_distance(a, b, corners[k], corners[(k + 1) % 4]))
        .fold(f64::INFINITY, f64::min)
}

/// The distance between segments `p → q` and `r → s`.
pub fn segment_distance(p: Point2<f64>, q: Point2<f64>, r: Point2<f64>, s: Point2<f64>) -> f64 {
    let cross = |u: Vector2<f64>, v: Vector2<f64>| u.x * v.y - u.y * v.x;
    let (d1, d2) = (q - p, s - r);
    let o1 = cross(d1, r - p).signum() * cross(d1, s - p).signum();
    let o2 = cross(d2, p - r).signum() * cross(d2, q - r).signum();
    if o1 < 0.0 && o2 < 0.0 {
        return 0.0;
    }
    let to_segment = |x: Point2<f64>, a: Point2<f64>, b: Point2<f64>| {
        let ab = b - a;
        let t = if ab.norm_squared() > 0.0 {
            ((x - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + ab * t - x).norm()
    };
    [
        to_segment(p, r, s),
        to_segment(q, r, s),
        to_segment(r, p, q),
        to_segment(s, p, q),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_and_box_distances() {
        let p = |x, y| Point2::new(x, y);
        assert_eq!(
            segment_distance(p(0., 0.), p(2., 0.), p(1., -1.), p(1., 1.)),
            0.0
        );
        assert!(
            (segment_distance(p(0., 0.), p(2., 0.), p(3., 1.), p(3., 2.)) - 2f64.sqrt()).abs()
                < 1e-12
        );
        let (c, h) = (p(0.0, 0.0), Vector2::new(1.0, 1.0));
        assert_eq!(segment_box_distance(p(-3., 0.), p(3., 0.), c, h), 0.0);
        assert!((segment_box_distance(p(-3., 2.), p(3., 2.), c, h) - 1.0).abs() < 1e-12);
    }
}
