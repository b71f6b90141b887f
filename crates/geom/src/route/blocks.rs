//! The router's discs in square blocks of about [`BLOCK`] each, so that an expansion from a
//! disc can rule out a whole block of bitangent ends with one test of the block's bounding
//! ball ([`Room::admits_within`](super::geometry::Room::admits_within)) before looking at
//! its discs one by one. In a ring of 10⁵ objects the router's world holds about 1,500
//! discs and an expansion's [`Room`](super::geometry::Room) admits a quarter of them; the
//! blocks it rules out are most of the rest.

use crate::cspace::Disc;
use crate::csr::Csr;
use crate::tol::MIN_EXTENT;
use nalgebra::Point2;

/// About how many discs a block holds (the grid's cell is sized for it).
const BLOCK: f64 = 16.0;

/// One block: the ball holding its discs' centres, and their largest radius.
#[derive(Debug, Clone, Copy)]
pub(super) struct Block {
    /// The centre of the box bounding the centres.
    pub(super) centre: Point2<f64>,
    /// Half the box's diagonal: every centre lies within it of `centre`.
    pub(super) spread: f64,
    /// The largest radius in the block.
    pub(super) r_max: f64,
}

/// Discs bucketed into blocks; each block's discs are in ascending index order.
#[derive(Debug, Clone)]
pub(super) struct Blocks {
    blocks: Vec<Block>,
    members: Csr<u32>,
}

impl Blocks {
    /// The blocks of `discs` (local index = position).
    pub(super) fn new(discs: &[Disc]) -> Blocks {
        let n = discs.len();
        if n == 0 {
            return Blocks {
                blocks: Vec::new(),
                members: Csr::new(0, &[]),
            };
        }
        let (lo, hi, _) = centre_box(discs.iter().copied());
        let (w, h) = ((hi.x - lo.x).max(MIN_EXTENT), (hi.y - lo.y).max(MIN_EXTENT));
        let cell = (w * h * BLOCK / n as f64).sqrt().max(MIN_EXTENT);
        let nx = ((w / cell) as usize + 1).min(n);
        let ny = ((h / cell) as usize + 1).min(n);
        let coord = |v: f64, lo: f64, n: usize| (((v - lo) / cell).max(0.0) as usize).min(n - 1);
        let entries: Vec<(u32, u32)> = discs
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let cell = coord(d.c.y, lo.y, ny) * nx + coord(d.c.x, lo.x, nx);
                (cell as u32, i as u32)
            })
            .collect();
        let cells = Csr::new(nx * ny, &entries);
        let mut kept: Vec<(u32, u32)> = Vec::with_capacity(n);
        let mut blocks = Vec::new();
        for c in 0..cells.buckets() {
            let ids = cells.bucket(c);
            if ids.is_empty() {
                continue;
            }
            blocks.push(Block::of(ids.iter().map(|&i| discs[i as usize])));
            let b = (blocks.len() - 1) as u32;
            kept.extend(ids.iter().map(|&i| (b, i)));
        }
        Blocks {
            members: Csr::new(blocks.len(), &kept),
            blocks,
        }
    }

    /// The blocks with their discs' local indices (ascending within each block).
    pub(super) fn iter(&self) -> impl Iterator<Item = (&Block, &[u32])> + '_ {
        self.blocks
            .iter()
            .enumerate()
            .map(|(b, block)| (block, self.members.bucket(b)))
    }
}

impl Block {
    /// The block of `discs` (not empty).
    fn of(discs: impl Iterator<Item = Disc>) -> Block {
        let (lo, hi, r_max) = centre_box(discs);
        Block {
            centre: nalgebra::center(&lo, &hi),
            spread: 0.5 * (hi - lo).norm(),
            r_max,
        }
    }
}

/// The box bounding the centres of `discs` (not empty), and their largest radius.
fn centre_box(discs: impl Iterator<Item = Disc>) -> (Point2<f64>, Point2<f64>, f64) {
    let mut lo = Point2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut r_max = 0.0_f64;
    for d in discs {
        lo = Point2::new(lo.x.min(d.c.x), lo.y.min(d.c.y));
        hi = Point2::new(hi.x.max(d.c.x), hi.y.max(d.c.y));
        r_max = r_max.max(d.r);
    }
    (lo, hi, r_max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::unit_stream;

    /// Every disc is in exactly one block, in ascending order, within the block's ball
    /// and radius.
    #[test]
    fn every_disc_is_in_one_block_that_bounds_it() {
        let mut u = unit_stream(11);
        for n in [1usize, 2, 15, 16, 17, 300, 1_500] {
            let discs: Vec<Disc> = (0..n)
                .map(|_| Disc {
                    c: Point2::new(3.0 * u(), 0.5 * u()),
                    r: 0.01 + 0.05 * u(),
                })
                .collect();
            let blocks = Blocks::new(&discs);
            let mut seen = vec![0usize; n];
            for (block, ids) in blocks.iter() {
                assert!(!ids.is_empty() && ids.windows(2).all(|w| w[0] < w[1]));
                for &i in ids {
                    let d = discs[i as usize];
                    seen[i as usize] += 1;
                    assert!((d.c - block.centre).norm() <= block.spread * (1.0 + 1e-12));
                    assert!(d.r <= block.r_max);
                }
            }
            assert!(seen.iter().all(|&s| s == 1), "N = {n}");
            let count = blocks.iter().count() as f64;
            assert!(count <= 1.0 + n as f64 / 2.0, "N = {n}: {count} blocks");
        }
    }
}
