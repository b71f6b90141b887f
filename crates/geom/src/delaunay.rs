//! The Delaunay graph of object centroids: two objects are adjacent when their Voronoi
//! cells share an edge (Algorithm 2, GENGRAPH, of the paper), built in `O(N log N)` as the
//! dual of the Delaunay triangulation computed by `spade`.

use crate::csr::Csr;
use crate::ObjIdx;
use nalgebra::Point2;
use spade::{DelaunayTriangulation, HasPosition, Triangulation};

#[derive(Debug, Clone, Copy)]
struct Site {
    pos: spade::Point2<f64>,
    idx: u32,
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> spade::Point2<f64> {
        self.pos
    }
}

/// Undirected adjacency of the Voronoi cells of a point set, as compressed sorted lists.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DelaunayGraph {
    /// Neighbours per vertex, ascending.
    adj: Csr<u32>,
}

impl DelaunayGraph {
    /// Build the graph of `points` (indices are kept). Duplicate points share a cell: the
    /// later duplicate gets no edges.
    pub fn new(points: &[Point2<f64>]) -> DelaunayGraph {
        let n = points.len();
        let sites: Vec<Site> = points
            .iter()
            .enumerate()
            .map(|(i, p)| Site {
                pos: spade::Point2::new(p.x, p.y),
                idx: i as u32,
            })
            .collect();
        let mut entries: Vec<(u32, u32)> = Vec::new();
        if n >= 2 {
            // Only non-finite coordinates make spade refuse; validated scenes have none, and
            // such input gets a graph without edges.
            if let Ok(t) = DelaunayTriangulation::<Site>::bulk_load(sites) {
                entries.reserve_exact(2 * t.num_undirected_edges());
                for e in t.undirected_edges() {
                    let [a, b] = e.vertices();
                    let (a, b) = (a.data().idx, b.data().idx);
                    entries.push((a, b));
                    entries.push((b, a));
                }
            }
        }
        let mut adj = Csr::new(n, &entries);
        for k in 0..n {
            adj.bucket_mut(k).sort_unstable();
        }
        DelaunayGraph { adj }
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.adj.buckets()
    }

    /// Whether the graph has no vertices.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of undirected edges.
    pub fn num_edges(&self) -> usize {
        self.adj.num_items() / 2
    }

    /// Neighbours of `i`, ascending.
    pub fn neighbours(&self, i: ObjIdx) -> impl Iterator<Item = ObjIdx> + '_ {
        self.adj.bucket(i.index()).iter().map(|&j| ObjIdx(j))
    }

    /// Whether `a` and `b` are adjacent.
    pub fn has_edge(&self, a: ObjIdx, b: ObjIdx) -> bool {
        self.adj.bucket(a.index()).binary_search(&b.0).is_ok()
    }

    /// The third vertex of the triangle on the left of the edge `a → b` (an edge of the
    /// graph), `None` where the outer face is (a hull edge). `at` gives the positions the
    /// graph was built from. Decided from the adjacency with exact orientation tests
    /// (`robust`, Shewchuk's predicates, which spade itself uses), so it is the
    /// triangulation's face even where points are collinear: of the common neighbours
    /// strictly on the left, the one whose triangle holds no other (a common neighbour
    /// that is not the face's lies behind it).
    pub fn face_left(
        &self,
        at: impl Fn(usize) -> Point2<f64>,
        a: ObjIdx,
        b: ObjIdx,
    ) -> Option<ObjIdx> {
        let coord = |i: u32| {
            let p = at(i as usize);
            robust::Coord { x: p.x, y: p.y }
        };
        let left = |p: u32, q: u32, r: u32| robust::orient2d(coord(p), coord(q), coord(r)) > 0.0;
        let (na, nb) = (self.adj.bucket(a.index()), self.adj.bucket(b.index()));
        let (mut i, mut j) = (0, 0);
        let mut face: Option<u32> = None;
        while i < na.len() && j < nb.len() {
            match na[i].cmp(&nb[j]) {
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
                std::cmp::Ordering::Equal => {
                    let x = na[i];
                    let inside = |f: u32| left(b.0, f, x) && left(f, a.0, x);
                    if left(a.0, b.0, x) && face.is_none_or(inside) {
                        face = Some(x);
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        face.map(ObjIdx)
    }

    /// All undirected edges `(a, b)` with `a < b`, ascending.
    pub fn edges(&self) -> impl Iterator<Item = (ObjIdx, ObjIdx)> + '_ {
        (0..self.len() as u32).flat_map(move |a| {
            self.neighbours(ObjIdx(a))
                .filter(move |b| b.0 > a)
                .map(move |b| (ObjIdx(a), b))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_centre() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 1.0),
            Point2::new(0.5, 0.5),
        ];
        let g = DelaunayGraph::new(&pts);
        assert_eq!(g.num_edges(), 8);
        for i in 0..4 {
            assert!(g.has_edge(ObjIdx(4), ObjIdx(i)));
        }
        assert!(!g.has_edge(ObjIdx(0), ObjIdx(2)));
    }

    #[test]
    fn collinear_points_form_a_chain() {
        let pts: Vec<_> = (0..5).map(|i| Point2::new(i as f64 * 0.1, 0.2)).collect();
        let g = DelaunayGraph::new(&pts);
        assert_eq!(g.num_edges(), 4);
        for i in 0..4 {
            assert!(g.has_edge(ObjIdx(i), ObjIdx(i + 1)));
        }
    }

    #[test]
    fn single_point_has_no_edges() {
        let g = DelaunayGraph::new(&[Point2::new(0.0, 0.0)]);
        assert_eq!(g.len(), 1);
        assert_eq!(g.num_edges(), 0);
    }
}
