//! Oracles for the shaped reachability: the disc path on disc scenes, and a flood fill of
//! the rasterised C-space on scenes of boxes, polygons and discs.

use super::*;
use crate::reachability;
use crate::removed::Removed;
use crate::scene::Side;
use crate::{generate, GenParams, Scene};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use std::f64::consts::TAU;

#[test]
fn on_disc_scenes_it_agrees_with_the_disc_path() {
    let mut compared = 0;
    for seed in 0..40u64 {
        let n = [9usize, 30, 80, 200][seed as usize % 4];
        let params = if seed % 2 == 0 {
            GenParams::ring_scaled(seed, n)
        } else {
            GenParams::paper(seed, n)
        };
        let scene = Scene::new(generate(&params).unwrap()).unwrap();
        let cs = CSpace::new(&scene);
        let space = ShapeSpace::of_discs(&cs);
        for step in [0usize, 5, 3] {
            let removed: Removed = (0..cs.len() as u32)
                .filter(|k| step > 0 && *k as usize % step == 1)
                .map(ObjIdx)
                .collect();
            assert_eq!(
                shaped_reachability(&space, &removed),
                reachability(&cs, &removed),
                "seed {seed} n {n} removed every {step}"
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 120);
}

struct Rng(ChaCha8Rng);

impl Rng {
    fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A random convex polygon of 3–6 vertices on an ellipse, or a box, or a disc.
fn random_outline(rng: &mut Rng, family: usize) -> Outline {
    let kind = if family == 3 {
        (rng.0.next_u64() % 3) as usize
    } else {
        family
    };
    match kind {
        0 => Outline::Disc(rng.range(0.01, 0.035)),
        1 => Outline::Convex(ConvexPolygon::rectangle(
            [rng.range(0.01, 0.1), rng.range(0.006, 0.04)],
            rng.range(0.0, TAU),
        )),
        _ => {
            let n = 3 + (rng.0.next_u64() % 4) as usize;
            let (rx, ry, rot) = (
                rng.range(0.01, 0.04),
                rng.range(0.01, 0.04),
                rng.range(0.0, TAU),
            );
            let angles: Vec<f64> = (0..n).map(|_| rng.range(0.0, TAU)).collect();
            let vs = crate::shape::ellipse_vertices(angles, rx, ry, rot);
            ConvexPolygon::new(&vs).map_or_else(|_| Outline::Disc(rx), Outline::Convex)
        }
    }
}

/// A random scene of one shape family (0 discs, 1 boxes, 2 polygons, 3 mixed): 10 to 39
/// objects (as many as fit in 3,000 tries) placed without overlap on a table with random
/// open sides, dense enough that their C-obstacles wall many of them in.
fn random_space(seed: u64, family: usize) -> ShapeSpace {
    random_space_of(seed, family, 10, 30)
}

/// [`random_space`] with `least + (0..spread)` objects wanted.
fn random_space_of(seed: u64, family: usize, least: usize, spread: u64) -> ShapeSpace {
    let mut rng = Rng(ChaCha8Rng::seed_from_u64(seed));
    let (w, d) = (rng.range(0.15, 0.3), rng.range(0.15, 0.3));
    let g = rng.range(0.01, 0.03);
    let mut open = OpenSides::only(Side::ALL[(rng.0.next_u64() % 4) as usize]);
    for s in Side::ALL {
        if rng.unit() < 0.25 {
            open = open.with(s);
        }
    }
    let mut placed: Vec<(Point2<f64>, Outline)> = Vec::new();
    let want = least + (rng.0.next_u64() % spread) as usize;
    for _ in 0..3000 {
        if placed.len() == want {
            break;
        }
        let o = random_outline(&mut rng, family);
        let c = Point2::new(rng.range(0.0, w), rng.range(0.0, d));
        let (lo, hi) = o.extent(c);
        let on_table = lo.x >= 0.0 && lo.y >= 0.0 && hi.x <= w && hi.y <= d;
        if on_table && placed.iter().all(|(p, q)| o.penetration(c, q, *p) < 0.0) {
            placed.push((c, o));
        }
    }
    let obstacles = placed
        .into_iter()
        .map(|(c, o)| match o {
            Outline::Disc(r) => CObstacle::Disc(Disc { c, r: r + g }),
            Outline::Convex(poly) => CObstacle::Rounded { c, poly, r: g },
        })
        .collect();
    ShapeSpace {
        obstacles,
        walls: Walls::new(w, d, open).space(g),
        target: ObjIdx(0),
    }
}

/// How a flood fill decides that it touched an obstacle.
#[derive(Clone, Copy)]
enum Touch {
    /// A reached pixel within `delta + 1.5 h` of the obstacle and nearer it than any other:
    /// the straight way from the pixel to the obstacle is free, so the obstacle is
    /// reachable (the fill's pixels are `delta > h` from everything, so the steps between
    /// neighbouring pixels are free too).
    Surely,
    /// A reached pixel within `1.5 h` of the obstacle: with every obstacle shrunk
    /// (`delta < 0`) every free way to a reachable obstacle passes such pixels.
    Maybe,
}

/// Which obstacles a flood fill of the pixels (side `h`) more than `delta` from every
/// obstacle touches, from the far edge of a margin beyond the open sides. The free region
/// is the intersection of the closed sides' half-planes (the free box and what lies
/// beyond an open side's line but no closed side's, as in the exact rule).
fn flood(space: &ShapeSpace, h: f64, delta: f64, touch: Touch) -> Vec<bool> {
    let (b, open) = (space.bounds(), space.open_sides());
    let grow = |s: Side| if open.contains(s) { 0.1 } else { 0.0 };
    let lo = Point2::new(b.lo.x - grow(Side::Left), b.lo.y - grow(Side::Bottom));
    let hi = Point2::new(b.hi.x + grow(Side::Right), b.hi.y + grow(Side::Top));
    let raster = Raster::new(space, lo, hi, h);
    let region = |p: &Point2<f64>| {
        !Side::ALL
            .iter()
            .any(|&s| !open.contains(s) && b.is_beyond(s, p))
    };
    let free = |k: usize| region(&raster.at(k)) && raster.dist[k].iter().all(|&s| s > delta);
    let (nx, ny) = (raster.nx as i64, raster.ny as i64);
    let on_open_edge = |k: usize| {
        let (i, j) = raster.cell(k);
        (i == 0 && open.contains(Side::Left))
            || (i == nx - 1 && open.contains(Side::Right))
            || (j == 0 && open.contains(Side::Bottom))
            || (j == ny - 1 && open.contains(Side::Top))
    };
    let mut stack: Vec<usize> = (0..raster.len())
        .filter(|&k| on_open_edge(k) && free(k))
        .collect();
    let mut seen = vec![false; raster.len()];
    for &k in &stack {
        seen[k] = true;
    }
    let mut touched = vec![false; space.len()];
    while let Some(k) = stack.pop() {
        for (o, t) in touched.iter_mut().enumerate() {
            *t |= raster.touches(k, o, delta, touch);
        }
        let (i, j) = raster.cell(k);
        for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            if let Some(m) = raster
                .index(i + di, j + dj)
                .filter(|&m| !seen[m] && free(m))
            {
                seen[m] = true;
                stack.push(m);
            }
        }
    }
    touched
}

/// Pixels of side `h` over the box `lo .. hi`, each with its signed distance to every
/// obstacle: what the flood fills and the grid searches share.
struct Raster {
    lo: Point2<f64>,
    h: f64,
    nx: usize,
    ny: usize,
    dist: Vec<Vec<f64>>,
}

impl Raster {
    fn new(space: &ShapeSpace, lo: Point2<f64>, hi: Point2<f64>, h: f64) -> Raster {
        let (nx, ny) = (
            ((hi.x - lo.x) / h) as usize + 1,
            ((hi.y - lo.y) / h) as usize + 1,
        );
        let mut r = Raster {
            lo,
            h,
            nx,
            ny,
            dist: Vec::new(),
        };
        r.dist = (0..nx * ny)
            .map(|k| {
                let p = r.at(k);
                space
                    .obstacles()
                    .iter()
                    .map(|o| o.signed_distance(&p))
                    .collect()
            })
            .collect();
        r
    }

    fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Pixel `k`'s column and row.
    fn cell(&self, k: usize) -> (i64, i64) {
        ((k % self.nx) as i64, (k / self.nx) as i64)
    }

    /// The pixel at column `i`, row `j`, if there is one.
    fn index(&self, i: i64, j: i64) -> Option<usize> {
        (i >= 0 && j >= 0 && (i as usize) < self.nx && (j as usize) < self.ny)
            .then(|| j as usize * self.nx + i as usize)
    }

    /// Pixel `k`'s centre.
    fn at(&self, k: usize) -> Point2<f64> {
        let (i, j) = self.cell(k);
        Point2::new(self.lo.x + i as f64 * self.h, self.lo.y + j as f64 * self.h)
    }

    /// Whether reaching pixel `k` touches obstacle `o`, as `touch` says (see [`Touch`]).
    fn touches(&self, k: usize, o: usize, delta: f64, touch: Touch) -> bool {
        let d = &self.dist[k];
        let s = d[o];
        match touch {
            Touch::Surely => {
                s <= delta + 1.5 * self.h && d.iter().enumerate().all(|(j, &t)| j == o || t > s)
            }
            Touch::Maybe => s <= 1.5 * self.h,
        }
    }
}

/// Per family, on random dense scenes: an obstacle that a flood fill with every obstacle
/// grown by `2h` surely touches is reachable, and one that a fill with them shrunk by
/// `2h` does not come near is not; the exact answer must lie between, and the two fills
/// must decide most obstacles (and find both answers often), or the test checks little.
#[test]
fn on_boxes_and_polygons_it_lies_between_two_flood_fills() {
    let h = 0.0015;
    for family in 0..4 {
        let (mut decided, mut checked, mut answers) = (0, 0, [0usize; 2]);
        for seed in 0..30u64 {
            let space = random_space(1000 * family as u64 + seed, family);
            let exact = shaped_reachability(&space, &Removed::NONE);
            let surely = flood(&space, h, 2.0 * h, Touch::Surely);
            let maybe = flood(&space, h, -2.0 * h, Touch::Maybe);
            for k in 0..space.len() {
                let r = exact.is_reachable(ObjIdx(k as u32));
                checked += 1;
                answers[usize::from(r)] += 1;
                if surely[k] {
                    assert!(
                        r,
                        "family {family} seed {seed}: obstacle {k} touched by the grown fill"
                    );
                }
                if !maybe[k] {
                    assert!(
                        !r,
                        "family {family} seed {seed}: obstacle {k} untouched by the shrunk fill"
                    );
                }
                if surely[k] == maybe[k] {
                    decided += 1;
                }
            }
        }
        assert!(
            decided * 10 >= checked * 8
                && checked > 300
                && answers.iter().all(|&a| a * 5 > checked),
            "family {family}: the fills decided {decided} of {checked}, answers {answers:?}"
        );
    }
}

/// The scene family where a bounding disc gives another answer than the exact shape: a
/// long thin box at 45° in the corridor between two discs, the target beyond. Exactly,
/// the gripper passes round the box's upper end (a gap of about 1.8 mm); with the box as
/// its bounding disc the corridor is shut. Both answers pinned.
#[test]
fn a_thin_box_at_45_degrees_leaves_open_a_corridor_its_bounding_disc_shuts() {
    let doc = SceneDoc::from_json(
        r#"{ "name": "corridor", "table": { "width": 0.3, "depth": 0.3, "open": ["bottom"] },
             "gripper": { "radius": 0.01, "home": [0.15, -0.05] },
             "objects": [
               { "id": "target", "pos": [0.15, 0.26], "radius": 0.02, "target": true },
               { "id": "left", "pos": [0.05, 0.15], "radius": 0.05 },
               { "id": "right", "pos": [0.25, 0.15], "radius": 0.05 },
               { "id": "box", "pos": [0.15, 0.15],
                 "shape": { "box": { "size": [0.1, 0.004], "angle": 0.7853981633974483 } } } ] }"#,
    )
    .unwrap();
    let space = ShapeSpace::new(&doc).unwrap();
    let target = space.target();
    assert!(shaped_reachability(&space, &Removed::NONE).is_reachable(target));
    let (c, r) = space.obstacles()[3].bounding_disc();
    let mut bounded = space.clone();
    bounded.obstacles[3] = CObstacle::Disc(Disc { c, r });
    assert!(!shaped_reachability(&bounded, &Removed::NONE).is_reachable(target));
    // The router passes the gap; among the bounding disc it finds no way.
    let home = Point2::new(0.15, -0.05);
    let route = shaped_route(&space, &Removed::NONE, home, target).expect("through the gap");
    assert!(route_is_free(&space, &route, 0));
    assert!(shaped_route(&bounded, &Removed::NONE, home, target).is_none());
    // The flood fills agree: the exact gap is real.
    let h = 0.0003;
    assert!(flood(&space, h, 2.0 * h, Touch::Surely)[0]);
    assert!(!flood(&bounded, h, -2.0 * h, Touch::Maybe)[0]);
}

/// Removing obstacles is leaving them out: the same flags for the kept ones, none for the
/// removed.
#[test]
fn removed_obstacles_are_the_same_as_left_out() {
    for seed in 0..40u64 {
        let space = random_space(5000 + seed, 3);
        let removed: Removed = (0..space.len() as u32)
            .filter(|k| k % 3 == 1)
            .map(ObjIdx)
            .collect();
        let with = shaped_reachability(&space, &removed);
        let kept: Vec<usize> = (0..space.len())
            .filter(|&k| !removed.contains_index(k))
            .collect();
        let left_out = ShapeSpace {
            obstacles: kept.iter().map(|&k| space.obstacles()[k].clone()).collect(),
            ..space.clone()
        };
        let without = shaped_reachability(&left_out, &Removed::NONE);
        for (m, &k) in kept.iter().enumerate() {
            assert_eq!(
                with.is_reachable(ObjIdx(k as u32)),
                without.is_reachable(ObjIdx(m as u32)),
                "seed {seed} obstacle {k}"
            );
        }
        assert!(removed.iter().all(|k| !with.is_reachable(k)));
    }
}

/// The oracle at the generator's scale: 500 generated paper-preset scenes (N = 9) per shape
/// family, each object's exact answer between the two flood fills.
#[test]
fn on_500_generated_scenes_per_family_it_lies_between_two_flood_fills() {
    use crate::ShapeFamily;
    let h = 0.002;
    for family in [
        ShapeFamily::Boxes,
        ShapeFamily::Polygons,
        ShapeFamily::Mixed,
    ] {
        let (mut decided, mut checked, mut answers) = (0, 0, [0usize; 2]);
        for seed in 0..500u64 {
            let params = GenParams {
                shapes: family,
                ..GenParams::paper(seed, 9)
            };
            let space = ShapeSpace::new(&generate(&params).unwrap()).unwrap();
            let exact = shaped_reachability(&space, &Removed::NONE);
            assert!(
                !exact.is_reachable(space.target()),
                "{family:?} seed {seed}: target free"
            );
            let surely = flood(&space, h, 2.0 * h, Touch::Surely);
            let maybe = flood(&space, h, -2.0 * h, Touch::Maybe);
            for k in 0..space.len() {
                let r = exact.is_reachable(ObjIdx(k as u32));
                assert!(
                    !surely[k] || r,
                    "{family:?} seed {seed}: obstacle {k} surely touched"
                );
                assert!(
                    maybe[k] || !r,
                    "{family:?} seed {seed}: obstacle {k} not near the fill"
                );
                checked += 1;
                answers[usize::from(r)] += 1;
                decided += usize::from(surely[k] == maybe[k]);
            }
        }
        assert!(
            decided * 10 >= checked * 8 && answers.iter().all(|&a| a * 5 > checked),
            "{family:?}: the fills decided {decided} of {checked}, answers {answers:?}"
        );
    }
}

/// A point 5 cm beyond the middle of `space`'s first open side: where a gripper starts.
fn home_of(space: &ShapeSpace) -> Point2<f64> {
    let b = space.bounds();
    let side = space.open_sides().iter().next().expect("an open side");
    let (p, q) = b.segment(side);
    Point2::from((p.coords + q.coords) / 2.0) + side.outward_normal() * 0.05
}

/// The length of the shortest 16-connected grid path (pixel side `h`) through pixels more
/// than `delta` from every obstacle and out of the walls, from `start`'s pixel to one that
/// `touch` says touches `goal`, plus the way from that pixel to the goal's boundary.
fn grid_route(
    space: &ShapeSpace,
    start: Point2<f64>,
    goal: usize,
    h: f64,
    delta: f64,
) -> Option<f64> {
    let b = space.bounds();
    let margin = Vector2::new(0.12, 0.12);
    let raster = Raster::new(space, b.lo - margin, b.hi + margin, h);
    let walls = space.walls();
    let free = |k: usize| {
        let p = raster.at(k);
        !walls.inside_wall(&p)
            && walls.rects().iter().all(|(_, r)| r.distance(&p) > delta)
            && raster.dist[k].iter().all(|&s| s > delta)
    };
    let cell = |c: f64, lo: f64| ((c - lo) / h).round() as i64;
    let s0 = raster.index(cell(start.x, raster.lo.x), cell(start.y, raster.lo.y))?;
    if !free(s0) {
        return None;
    }
    let moves: Vec<(i64, i64)> = [(1, 0), (1, 1), (2, 1), (1, 2)]
        .iter()
        .flat_map(|&(a, b)| [(a, b), (-b, a), (-a, -b), (b, -a)])
        .collect();
    let mut best = vec![f64::INFINITY; raster.len()];
    let mut heap = std::collections::BinaryHeap::new();
    best[s0] = (start - raster.at(s0)).norm();
    heap.push((std::cmp::Reverse(OrdF(best[s0])), s0));
    while let Some((std::cmp::Reverse(OrdF(d)), k)) = heap.pop() {
        if d > best[k] {
            continue;
        }
        if raster.touches(k, goal, delta, Touch::Surely) {
            return Some(d + raster.dist[k][goal].max(0.0));
        }
        let (i, j) = raster.cell(k);
        for &(di, dj) in &moves {
            let nd = d + h * ((di * di + dj * dj) as f64).sqrt();
            if let Some(m) = raster
                .index(i + di, j + dj)
                .filter(|&m| nd < best[m] && free(m))
            {
                best[m] = nd;
                heap.push((std::cmp::Reverse(OrdF(nd)), m));
            }
        }
    }
    None
}

/// A total order on lengths for the grid search's heap.
#[derive(PartialEq)]
struct OrdF(f64);
impl Eq for OrdF {}
impl Ord for OrdF {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}
impl PartialOrd for OrdF {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

/// Whether `route` is a free path: every point of its polyline (sampled every 0.2 mm) out
/// of every C-obstacle's interior but for a micrometre and out of the walls, and its end on
/// the goal's boundary.
fn route_is_free(space: &ShapeSpace, route: &crate::Route, goal: usize) -> bool {
    let ok = |p: &Point2<f64>| {
        !space.walls.inside_wall(p)
            && space
                .obstacles()
                .iter()
                .all(|o| o.signed_distance(p) > -1e-6)
    };
    route.points.windows(2).all(|w| {
        let n = ((w[1] - w[0]).norm() / 2e-4).ceil().max(1.0) as usize;
        (0..=n).all(|k| ok(&(w[0] + (w[1] - w[0]) * (k as f64 / n as f64))))
    }) && space.obstacles()[goal]
        .signed_distance(&route.contact)
        .abs()
        < 1e-9
}

/// The router against reachability (a route exactly where the goal is reachable), against
/// the definition (the polyline is free and ends on the goal), on discs against the disc
/// router (the same length), and against two grid
/// searches: no longer than a free grid path among obstacles grown by two pixels (plus its
/// last step), no shorter than the grid path among them shrunk by two pixels, less the
/// 16-connected grid's 2.7 % and a pixel or two at the ends.
#[test]
fn the_router_agrees_with_reachability_the_definition_and_two_grid_searches() {
    let h = 0.0015;
    let (mut routed, mut refused, mut compared) = (0, 0, 0);
    for family in 0..4 {
        for seed in 0..12u64 {
            let space = random_space_of(7000 + 100 * family as u64 + seed, family, 4, 9);
            let reach = shaped_reachability(&space, &Removed::NONE);
            let home = home_of(&space);
            for k in (0..space.len()).step_by(2) {
                let route = shaped_route(&space, &Removed::NONE, home, ObjIdx(k as u32));
                assert_eq!(
                    route.is_some(),
                    reach.is_reachable(ObjIdx(k as u32)),
                    "family {family} seed {seed} goal {k}"
                );
                let Some(route) = route else {
                    refused += 1;
                    continue;
                };
                routed += 1;
                assert!(
                    route_is_free(&space, &route, k),
                    "family {family} seed {seed} goal {k}: {route:?}"
                );
                if family == 0 {
                    // Discs: the disc router's length.
                    let discs = space.obstacles().iter().map(|o| match o {
                        CObstacle::Disc(d) => *d,
                        CObstacle::Rounded { .. } => unreachable!("family 0 is discs"),
                    });
                    let cs = crate::internals::cspace_from_parts(
                        discs.collect(),
                        space.walls.clone(),
                        ObjIdx(k as u32),
                    );
                    let disc = crate::route_from(&cs, &Removed::NONE, home, ObjIdx(k as u32))
                        .expect("routed");
                    assert!(
                        (disc.length - route.length).abs() < 1e-9,
                        "seed {seed} goal {k}: {} vs the disc router's {}",
                        route.length,
                        disc.length
                    );
                }
                if let Some(upper) = grid_route(&space, home, k, h, 2.0 * h) {
                    assert!(
                        route.length <= upper + 1e-9,
                        "family {family} seed {seed} goal {k}: {} > grid {upper}",
                        route.length
                    );
                    compared += 1;
                }
                if let Some(lower) = grid_route(&space, home, k, h, -2.0 * h) {
                    assert!(
                        route.length >= lower / 1.027 - 4.0 * h,
                        "family {family} seed {seed} goal {k}: {} < grid {lower}",
                        route.length
                    );
                }
            }
        }
    }
    assert!(
        routed > 60 && refused > 10 && compared > 40,
        "{routed} routed, {refused} refused, {compared} compared"
    );
}

#[test]
fn a_carried_outline_meets_a_fixed_one_on_the_boundary_of_their_c_obstacle() {
    // For every pair of kinds, the C-obstacle's signed distance at a point is the gap of
    // the carried outline there (at its offset) to the fixed one: exact.
    let mut rng = Rng(ChaCha8Rng::seed_from_u64(270));
    for k in 0..600 {
        let fixed = random_outline(&mut rng, 3);
        let moving = random_outline(&mut rng, k % 4);
        let c = Point2::new(rng.range(-0.02, 0.02), rng.range(-0.02, 0.02));
        let offset = Vector2::new(rng.range(-0.04, 0.04), rng.range(-0.04, 0.04));
        let cobs = CObstacle::between(&fixed, c, &moving, offset);
        for _ in 0..20 {
            let p = Point2::new(rng.range(-0.15, 0.15), rng.range(-0.15, 0.15));
            let gap = moving.gap(p + offset, &fixed, c);
            let sd = cobs.signed_distance(&p);
            assert!((sd - gap).abs() < 1e-12, "case {k}: {sd} vs {gap}");
        }
    }
}

#[test]
fn a_carried_outline_kept_in_the_walls_space_stays_out_of_the_walls() {
    let mut rng = Rng(ChaCha8Rng::seed_from_u64(271));
    let walls = Walls::new(0.5, 0.4, OpenSides::only(Side::Bottom));
    let mut inside = 0;
    for k in 0..300 {
        let moving = random_outline(&mut rng, k % 4);
        let offset = Vector2::new(rng.range(-0.04, 0.04), rng.range(-0.04, 0.04));
        let space = walls.outline_space(&moving, offset);
        for _ in 0..40 {
            let p = Point2::new(rng.range(-0.1, 0.6), rng.range(-0.1, 0.5));
            let b = space.bounds();
            let free = (b.lo.x..=b.hi.x).contains(&p.x) && p.y <= b.hi.y && !space.inside_wall(&p);
            let depth = walls
                .outline_contact(&(p + offset), &moving)
                .map(|c| c.depth);
            if free && p.y >= b.lo.y {
                inside += 1;
                assert!(depth.unwrap() <= 1e-12, "case {k}: {depth:?}");
            }
            // Along a closed side's line the space is exact: a point just beyond it puts
            // the outline into the wall.
            let top = Point2::new(0.25 - offset.x, b.hi.y + 1e-6);
            let d = walls
                .outline_contact(&(top + offset), &moving)
                .unwrap()
                .depth;
            assert!(d > 0.0 && d < 2e-6, "case {k}: {d}");
        }
    }
    assert!(inside > 1000, "{inside}");
}

/// The router at the generator's scale: on 500 generated paper-preset scenes (N = 9) per
/// shape family, a route to every object exactly when reachability says it is reachable,
/// each route free of every C-obstacle and the walls and ending in contact; and one goal
/// per scene (the reachable object nearest the table's middle) against the two grid
/// searches of `the_router_agrees_with_reachability_the_definition_and_two_grid_searches`.
#[test]
fn on_500_generated_scenes_per_family_the_router_agrees_with_the_grids() {
    use crate::ShapeFamily;
    let h = 0.003;
    let families = [
        ShapeFamily::Boxes,
        ShapeFamily::Polygons,
        ShapeFamily::Mixed,
    ];
    let check = |family: ShapeFamily| {
        let (mut routed, mut compared) = (0usize, 0usize);
        for seed in 0..500u64 {
            let what = format!("{family:?} seed {seed}");
            let params = GenParams {
                shapes: family,
                ..GenParams::paper(seed, 9)
            };
            let doc = generate(&params).unwrap();
            let space = ShapeSpace::new(&doc).unwrap();
            let home = Point2::new(doc.gripper.home[0], doc.gripper.home[1]);
            let reach = shaped_reachability(&space, &Removed::NONE);
            let mut goals = Vec::new();
            for k in 0..space.len() {
                let route = shaped_route(&space, &Removed::NONE, home, ObjIdx(k as u32));
                assert_eq!(
                    route.is_some(),
                    reach.is_reachable(ObjIdx(k as u32)),
                    "{what} {k}"
                );
                if let Some(route) = route {
                    assert!(route_is_free(&space, &route, k), "{what} {k}: {route:?}");
                    routed += 1;
                    goals.push((k, route.length));
                }
            }
            let middle = nalgebra::center(&space.bounds().lo, &space.bounds().hi);
            let centre = |k: usize| space.obstacles()[k].bounding_disc().0;
            let Some(&(k, length)) = goals.iter().min_by(|a, b| {
                let d = |k: usize| (centre(k) - middle).norm();
                d(a.0).total_cmp(&d(b.0))
            }) else {
                continue;
            };
            if let Some(upper) = grid_route(&space, home, k, h, 2.0 * h) {
                assert!(
                    length <= upper + 1e-9,
                    "{what} {k}: {length} > grid {upper}"
                );
                compared += 1;
            }
            if let Some(lower) = grid_route(&space, home, k, h, -2.0 * h) {
                assert!(
                    length >= lower / 1.027 - 4.0 * h,
                    "{what} {k}: {length} < grid {lower}"
                );
            }
        }
        (routed, compared)
    };
    let counts: Vec<(usize, usize)> = std::thread::scope(|s| {
        let handles: Vec<_> = families.map(|f| s.spawn(move || check(f))).into();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (family, (routed, compared)) in families.iter().zip(counts) {
        assert!(
            routed >= 1500 && compared >= 450,
            "{family:?}: {routed} routed, {compared} compared with the grid"
        );
    }
}
