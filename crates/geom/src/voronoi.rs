//! The Voronoi diagram of the object centroids clipped to the table: each object's cell as
//! a convex polygon, for drawing the paper's Fig. 2.
//!
//! A Voronoi cell is the intersection of the half-planes `{x : |x − p_i| ≤ |x − p_j|}`; only
//! the Delaunay neighbours `j` of `i` contribute a side, so each cell is the table's
//! rectangle clipped (Sutherland–Hodgman on a convex polygon) by one bisector per neighbour:
//! `O(deg i)` per cell, `O(N)` in all.

use crate::{DelaunayGraph, ObjIdx};
use nalgebra::Point2;

/// The cell of every point of `points` (with `graph` their Delaunay graph) inside the
/// rectangle `[0, width] × [0, depth]`, as counter-clockwise vertex lists. A point outside
/// the rectangle gets the part of its cell inside it, possibly empty.
pub fn voronoi_cells(
    points: &[Point2<f64>],
    graph: &DelaunayGraph,
    width: f64,
    depth: f64,
) -> Vec<Vec<Point2<f64>>> {
    let table = vec![
        Point2::new(0.0, 0.0),
        Point2::new(width, 0.0),
        Point2::new(width, depth),
        Point2::new(0.0, depth),
    ];
    (0..points.len())
        .map(|i| {
            let p = points[i];
            graph
                .neighbours(ObjIdx(i as u32))
                .fold(table.clone(), |cell, j| {
                    let q = points[j.index()];
                    clip(&cell, q - p, (p.coords + q.coords).dot(&(q - p)) / 2.0)
                })
        })
        .collect()
}

/// The part of the convex polygon `poly` where `n · x ≤ c`.
fn clip(poly: &[Point2<f64>], n: nalgebra::Vector2<f64>, c: f64) -> Vec<Point2<f64>> {
    let side = |x: &Point2<f64>| n.dot(&x.coords) - c;
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (k, a) in poly.iter().enumerate() {
        let b = &poly[(k + 1) % poly.len()];
        let (sa, sb) = (side(a), side(b));
        if sa <= 0.0 {
            out.push(*a);
        }
        if (sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0) {
            out.push(a + (b - a) * (sa / (sa - sb)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether `x` lies in the convex counter-clockwise polygon `poly`, within `tol`.
    fn inside(poly: &[Point2<f64>], x: &Point2<f64>, tol: f64) -> bool {
        poly.len() >= 3
            && (0..poly.len()).all(|k| {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                let e = b - a;
                e.x * (x.y - a.y) - e.y * (x.x - a.x) >= -tol * e.norm()
            })
    }

    #[test]
    fn cells_hold_exactly_the_points_nearest_their_site() {
        // A fixed pseudo-random point set (an LCG), checked on a grid against the
        // definition: a sample lies in the cell of its nearest site and strictly inside no
        // other cell.
        let mut s: u64 = 12345;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<Point2<f64>> = (0..40).map(|_| Point2::new(next(), 0.5 * next())).collect();
        let g = DelaunayGraph::new(&pts);
        let cells = voronoi_cells(&pts, &g, 1.0, 0.5);
        let tol = 1e-9;
        for gx in 0..=100 {
            for gy in 0..=50 {
                let x = Point2::new(gx as f64 / 100.0, gy as f64 / 100.0);
                let d = |i: usize| (pts[i] - x).norm();
                let near = (0..pts.len())
                    .min_by(|&a, &b| d(a).total_cmp(&d(b)))
                    .unwrap();
                assert!(
                    inside(&cells[near], &x, tol),
                    "{x} not in the cell of {near}"
                );
                for (i, c) in cells.iter().enumerate() {
                    if i != near && d(i) - d(near) > 1e-6 {
                        assert!(
                            !inside(c, &x, -1e-9),
                            "{x} inside the cell of {i}, not {near}"
                        );
                    }
                }
            }
        }
        let area: f64 = cells
            .iter()
            .map(|c| {
                (0..c.len())
                    .map(|k| {
                        let (a, b) = (c[k], c[(k + 1) % c.len()]);
                        a.x * b.y - b.x * a.y
                    })
                    .sum::<f64>()
                    / 2.0
            })
            .sum();
        assert!(
            (area - 0.5).abs() < 1e-9,
            "cells cover {area}, not the table"
        );
    }

    #[test]
    fn collinear_sites_get_slabs() {
        let pts: Vec<Point2<f64>> = (0..4)
            .map(|i| Point2::new(0.1 + 0.2 * i as f64, 0.5))
            .collect();
        let g = DelaunayGraph::new(&pts);
        let cells = voronoi_cells(&pts, &g, 0.8, 1.0);
        for (i, c) in cells.iter().enumerate() {
            let xs: Vec<f64> = c.iter().map(|p| p.x).collect();
            let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (lo - (0.2 * i as f64).max(0.0)).abs() < 1e-12,
                "cell {i}: {lo}"
            );
            assert!(
                (hi - (0.2 * (i + 1) as f64).min(0.8)).abs() < 1e-12,
                "cell {i}: {hi}"
            );
        }
    }
}
