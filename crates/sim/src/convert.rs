//! The one place where declutter's f64 `nalgebra` geometry meets Rapier's f32 glam types.

use nalgebra::Point2;
use rapier2d::math::Vector;

/// A geometry point as a Rapier vector (rounded to f32).
pub(crate) fn to_rapier(p: Point2<f64>) -> Vector {
    Vector::new(p.x as f32, p.y as f32)
}

/// A Rapier vector as a geometry point (exact).
pub(crate) fn from_rapier(v: Vector) -> Point2<f64> {
    Point2::new(f64::from(v.x), f64::from(v.y))
}

/// A length as a Rapier scalar.
pub(crate) fn real(x: f64) -> f32 {
    x as f32
}
