//! Following a polyline with bounded speed and acceleration (a trapezoidal profile that comes
//! to rest at the end).

use nalgebra::Point2;

/// Progress along a polyline.
#[derive(Debug, Clone)]
pub(crate) struct Mover {
    pts: Vec<Point2<f64>>,
    cum: Vec<f64>,
    s: f64,
    v: f64,
    vmax: f64,
    amax: f64,
}

impl Mover {
    /// Start at rest at the first point of `pts` (at least one point).
    pub(crate) fn new(pts: Vec<Point2<f64>>, vmax: f64, amax: f64) -> Mover {
        let mut cum = Vec::with_capacity(pts.len());
        let mut acc = 0.0;
        for (k, p) in pts.iter().enumerate() {
            if k > 0 {
                acc += (p - pts[k - 1]).norm();
            }
            cum.push(acc);
        }
        Mover {
            pts,
            cum,
            s: 0.0,
            v: 0.0,
            vmax,
            amax,
        }
    }

    /// Total length.
    pub(crate) fn length(&self) -> f64 {
        *self.cum.last().unwrap_or(&0.0)
    }

    /// Whether the end has been reached.
    pub(crate) fn done(&self) -> bool {
        self.s >= self.length()
    }

    /// Advance by one time step and return the new position.
    pub(crate) fn advance(&mut self, dt: f64) -> Point2<f64> {
        let rest = (self.length() - self.s).max(0.0);
        let v = self
            .vmax
            .min(self.v + self.amax * dt)
            .min((2.0 * self.amax * rest).sqrt());
        // Never stall short of the end: at least finish within a step once close.
        let step = (v * dt).max(rest.min(self.amax * dt * dt));
        self.s = (self.s + step).min(self.length());
        self.v = v;
        self.position()
    }

    /// Take back part of the last advance: the move made only `fraction` of it (held back
    /// by the push limit), from arc length `from`; the next advance starts at rest.
    pub(crate) fn held_back(&mut self, from: f64, fraction: f64) {
        self.s = from + (self.s - from) * fraction.clamp(0.0, 1.0);
        self.v = 0.0;
    }

    /// The arc length travelled so far.
    pub(crate) fn travelled(&self) -> f64 {
        self.s
    }

    /// Position at the current arc length.
    pub(crate) fn position(&self) -> Point2<f64> {
        self.position_at(self.s)
    }

    /// Position at arc length `s` (clamped to the polyline).
    pub(crate) fn position_at(&self, s: f64) -> Point2<f64> {
        let k = self.cum.partition_point(|&c| c <= s);
        if k == 0 {
            return self.pts[0];
        }
        if k >= self.pts.len() {
            return *self.pts.last().expect("non-empty");
        }
        let (a, b) = (self.pts[k - 1], self.pts[k]);
        let seg = self.cum[k] - self.cum[k - 1];
        if seg <= 0.0 {
            return b;
        }
        a + (b - a) * ((s - self.cum[k - 1]) / seg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaches_the_end_within_the_trapezoid_time() {
        let mut m = Mover::new(
            vec![
                Point2::new(0.0, 0.0),
                Point2::new(1.0, 0.0),
                Point2::new(1.0, 1.0),
            ],
            0.1,
            0.2,
        );
        let dt = 1.0 / 60.0;
        let mut t = 0.0;
        let mut last = m.position();
        let mut vmax_seen: f64 = 0.0;
        while !m.done() {
            let p = m.advance(dt);
            vmax_seen = vmax_seen.max((p - last).norm() / dt);
            last = p;
            t += dt;
            assert!(t < 100.0);
        }
        assert_eq!(m.position(), Point2::new(1.0, 1.0));
        // 2 m at 0.1 m/s plus 0.5 s of ramp up and down: ≈ 20.5 s.
        assert!((t - 20.5).abs() < 0.3, "took {t}");
        assert!(vmax_seen <= 0.1 + 1e-9);
    }
}
