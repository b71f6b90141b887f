//! A uniform bucket grid over discs: the broad phase for pair and proximity queries.

use crate::csr::Csr;
use crate::tol::{MIN_EXTENT, ZERO_DIR};
use nalgebra::Point2;

/// Discs bucketed by centre into square cells of side ≥ twice the largest radius.
///
/// Queries report candidates in ascending index order per cell; callers do the exact test.
#[derive(Debug, Clone)]
pub(crate) struct SpatialGrid {
    min: Point2<f64>,
    cell: f64,
    nx: usize,
    ny: usize,
    rmax: f64,
    /// Disc indices per cell (row-major), ascending within a cell.
    cells: Csr<u32>,
}

impl SpatialGrid {
    /// Build the grid over discs `(centres[i], radii[i])`.
    pub(crate) fn new(centres: &[Point2<f64>], radii: &[f64]) -> SpatialGrid {
        let n = centres.len();
        let mut min = Point2::new(f64::INFINITY, f64::INFINITY);
        let mut max = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for c in centres {
            min = Point2::new(min.x.min(c.x), min.y.min(c.y));
            max = Point2::new(max.x.max(c.x), max.y.max(c.y));
        }
        if n == 0 {
            min = Point2::origin();
            max = Point2::origin();
        }
        let rmax = radii.iter().copied().fold(0.0_f64, f64::max);
        let span = (max.x - min.x).max(max.y - min.y).max(MIN_EXTENT);
        let mut cell = (2.0 * rmax).max(span / 4096.0).max(MIN_EXTENT);
        // Keep the cell count within a small multiple of n.
        loop {
            let nx = ((max.x - min.x) / cell).floor() as usize + 1;
            let ny = ((max.y - min.y) / cell).floor() as usize + 1;
            if nx.saturating_mul(ny) <= 4 * n + 16 {
                break;
            }
            cell *= 1.5;
        }
        let nx = ((max.x - min.x) / cell).floor() as usize + 1;
        let ny = ((max.y - min.y) / cell).floor() as usize + 1;
        let mut g = SpatialGrid {
            min,
            cell,
            nx,
            ny,
            rmax,
            cells: Csr::new(0, &[]),
        };
        let entries: Vec<(u32, u32)> = centres
            .iter()
            .enumerate()
            .map(|(i, c)| (g.cell_of(c) as u32, i as u32))
            .collect();
        g.cells = Csr::new(nx * ny, &entries);
        g
    }

    /// The cell coordinate of `v` along an axis starting at `lo` with `n` cells, clamped
    /// (NaN to 0). `x as usize` truncates, which is `floor` for the positive `x` it is
    /// given (and inlines, where `floor` is a call without SSE4.1).
    fn coord(&self, v: f64, lo: f64, n: usize) -> usize {
        let x = (v - lo) / self.cell;
        if x > 0.0 {
            (x as usize).min(n - 1)
        } else {
            0
        }
    }

    fn cell_of(&self, c: &Point2<f64>) -> usize {
        self.coord(c.y, self.min.y, self.ny) * self.nx + self.coord(c.x, self.min.x, self.nx)
    }

    /// The largest radius of the discs in the grid.
    pub(crate) fn rmax(&self) -> f64 {
        self.rmax
    }

    /// Call `f(j)` for every disc whose centre lies in a cell meeting the box
    /// `[lo - rmax, hi + rmax]`: a superset of the discs that can meet the box.
    pub(crate) fn for_each_in_box(
        &self,
        lo: Point2<f64>,
        hi: Point2<f64>,
        mut f: impl FnMut(usize),
    ) {
        if self.cells.has_no_items() {
            return;
        }
        let x0 = self.coord(lo.x - self.rmax, self.min.x, self.nx);
        let x1 = self.coord(hi.x + self.rmax, self.min.x, self.nx);
        let y0 = self.coord(lo.y - self.rmax, self.min.y, self.ny);
        let y1 = self.coord(hi.y + self.rmax, self.min.y, self.ny);
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let k = cy * self.nx + cx;
                for &j in self.cells.bucket(k) {
                    f(j as usize);
                }
            }
        }
    }

    /// Call `f(j)` for every disc whose centre lies in a cell within one cell of segment
    /// `a → b` (a superset of the discs that can meet the segment), row by row, until `f`
    /// returns `true`. Returns whether it did. Costs O(length / cell) cells, not the box.
    pub(crate) fn any_near_segment(
        &self,
        a: Point2<f64>,
        b: Point2<f64>,
        mut f: impl FnMut(usize) -> bool,
    ) -> bool {
        if self.cells.has_no_items() {
            return false;
        }
        let reach = self.rmax;
        let (ylo, yhi) = (a.y.min(b.y) - reach, a.y.max(b.y) + reach);
        let y0 = self.coord(ylo, self.min.y, self.ny);
        let y1 = self.coord(yhi, self.min.y, self.ny);
        let dy = b.y - a.y;
        for cy in y0..=y1 {
            // The segment's x extent over this row's band, widened by `reach`.
            let band_lo = self.min.y + cy as f64 * self.cell - reach;
            let band_hi = band_lo + self.cell + 2.0 * reach;
            let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
            if dy.abs() > ZERO_DIR {
                let (ta, tb) = ((band_lo - a.y) / dy, (band_hi - a.y) / dy);
                t0 = t0.max(ta.min(tb));
                t1 = t1.min(ta.max(tb));
                if t0 > t1 {
                    continue;
                }
            } else if a.y < band_lo || a.y > band_hi {
                continue;
            }
            let (xa, xb) = (a.x + (b.x - a.x) * t0, a.x + (b.x - a.x) * t1);
            let x0 = self.coord(xa.min(xb) - reach, self.min.x, self.nx);
            let x1 = self.coord(xa.max(xb) + reach, self.min.x, self.nx);
            // Edge cells absorb everything beyond the grid, so include the clamped rows too.
            for cx in x0..=x1 {
                let k = cy * self.nx + cx;
                for &j in self.cells.bucket(k) {
                    if f(j as usize) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Call `f(i, j)` (i < j) for every pair whose discs, each grown by `grow`, may overlap.
    /// Each candidate pair is reported once; the exact test is the caller's.
    pub(crate) fn for_each_overlapping_pair(
        &self,
        centres: &[Point2<f64>],
        radii: &[f64],
        grow: f64,
        f: impl FnMut(usize, usize),
    ) {
        self.for_each_overlapping_pair_among(centres, radii, grow, |_| true, f);
    }

    /// [`SpatialGrid::for_each_overlapping_pair`] of the discs for which `among` holds: the
    /// others cost one test each, so a query among few of many discs stays cheap.
    pub(crate) fn for_each_overlapping_pair_among(
        &self,
        centres: &[Point2<f64>],
        radii: &[f64],
        grow: f64,
        among: impl Fn(usize) -> bool,
        mut f: impl FnMut(usize, usize),
    ) {
        for i in 0..centres.len() {
            if among(i) {
                self.for_each_overlapping(
                    i,
                    centres,
                    radii,
                    grow,
                    |j| j > i && among(j),
                    |j| f(i, j),
                );
            }
        }
    }

    /// Call `f(j)` for every disc `j` for which `candidate` holds whose disc, with disc
    /// `i`'s and each grown by `grow`, may overlap disc `i` (the test of
    /// [`SpatialGrid::for_each_overlapping_pair`], from `i`'s side), in the grid's order.
    pub(crate) fn for_each_overlapping(
        &self,
        i: usize,
        centres: &[Point2<f64>],
        radii: &[f64],
        grow: f64,
        candidate: impl Fn(usize) -> bool,
        mut f: impl FnMut(usize),
    ) {
        let c = centres[i];
        let r = radii[i] + 2.0 * grow;
        let lo = Point2::new(c.x - r, c.y - r);
        let hi = Point2::new(c.x + r, c.y + r);
        self.for_each_in_box(lo, hi, |j| {
            if candidate(j) {
                let d2 = (centres[j] - c).norm_squared();
                let s = radii[i] + radii[j] + 2.0 * grow;
                if d2 < s * s {
                    f(j);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_match_brute_force() {
        let mut next = crate::test_rng::unit_stream(12345_u64);
        let n = 300;
        let c: Vec<_> = (0..n).map(|_| Point2::new(next(), next() * 0.5)).collect();
        let r: Vec<_> = (0..n).map(|_| 0.01 + 0.03 * next()).collect();
        let g = SpatialGrid::new(&c, &r);
        let mut got = vec![];
        g.for_each_overlapping_pair(&c, &r, 0.0, |i, j| got.push((i, j)));
        got.sort();
        let mut want = vec![];
        for i in 0..n {
            for j in i + 1..n {
                if (c[i] - c[j]).norm() < r[i] + r[j] {
                    want.push((i, j));
                }
            }
        }
        assert_eq!(got, want);
        assert!(!want.is_empty());
        // Segment queries report a superset of the discs a segment meets.
        for k in 0..200 {
            let a = Point2::new(next() * 1.2 - 0.1, next() * 0.7 - 0.1);
            let b = if k % 3 == 0 {
                Point2::new(a.x, next())
            } else {
                Point2::new(next(), next() * 0.5)
            };
            let mut seen = vec![false; n];
            g.any_near_segment(a, b, |j| {
                seen[j] = true;
                false
            });
            for j in 0..n {
                let d = b - a;
                let t = ((c[j] - a).dot(&d) / d.norm_squared().max(ZERO_DIR)).clamp(0.0, 1.0);
                let dist = (a + d * t - c[j]).norm();
                if dist < r[j] {
                    assert!(seen[j], "segment query missed disc {j}");
                }
            }
        }
    }
}
