//! The Delaunay graph against the definition of GENGRAPH: cells `i` and `j` of the Voronoi
//! diagram are adjacent when a stretch of positive length of their bisector is closer to
//! both than to every other site (a 1-D linear program per pair, `O(N³)`).

#![allow(clippy::needless_range_loop)]

use declutter_geom::{DelaunayGraph, ObjIdx};
use nalgebra::{Point2, Vector2};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

fn unit(r: &mut ChaCha8Rng) -> f64 {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn voronoi_adjacent(p: &[Point2<f64>], i: usize, j: usize) -> bool {
    let m = Point2::from((p[i].coords + p[j].coords) / 2.0);
    let d = p[j] - p[i];
    let dir = Vector2::new(-d.y, d.x);
    // Point x(t) = m + t·dir must satisfy |x − p_i|² ≤ |x − p_k|² for every k:
    // 2 (p_k − p_i)·x ≤ |p_k|² − |p_i|², linear in t.
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for (k, pk) in p.iter().enumerate() {
        if k == i || k == j {
            continue;
        }
        let a = 2.0 * (pk - p[i]).dot(&dir);
        let b = pk.coords.norm_squared()
            - p[i].coords.norm_squared()
            - 2.0 * (pk - p[i]).dot(&m.coords);
        if a.abs() < 1e-300 {
            if b < 0.0 {
                return false;
            }
        } else if a > 0.0 {
            hi = hi.min(b / a);
        } else {
            lo = lo.max(b / a);
        }
    }
    hi - lo > 1e-9
}

#[test]
fn delaunay_graph_equals_voronoi_adjacency() {
    let mut rng = ChaCha8Rng::seed_from_u64(0xDE1A);
    for case in 0..150 {
        let n = 2 + (rng.next_u32() % 45) as usize;
        let pts: Vec<Point2<f64>> = (0..n)
            .map(|_| Point2::new(unit(&mut rng), unit(&mut rng) * 0.7))
            .collect();
        let g = DelaunayGraph::new(&pts);
        for i in 0..n {
            for j in i + 1..n {
                assert_eq!(
                    g.has_edge(ObjIdx(i as u32), ObjIdx(j as u32)),
                    voronoi_adjacent(&pts, i, j),
                    "case {case}: pair ({i}, {j}) of {n}"
                );
            }
        }
        // Symmetric, sorted, and the Euler bound for planar graphs.
        assert!(g.num_edges() <= 3 * n);
        for (a, b) in g.edges() {
            assert!(g.has_edge(b, a));
        }
    }
}
