//! The router on seeded random scenes with physical walls: it finds a path exactly when
//! reachability says the disc can be touched, its polyline enters no disc and keeps the
//! gripper disc out of every wall (checked on the walls' true, rounded grown shape), and its
//! length is bracketed by the straight-line distance and a pixel shortest path of the grown
//! world.

#![allow(clippy::needless_range_loop)]

use declutter_geom::{
    reachability, route_to_disc, CSpace, Disc, ObjIdx, OpenSides, Removed, Side, Walls,
};
use nalgebra::Point2;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

fn unit(r: &mut ChaCha8Rng) -> f64 {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A random C-space with physical walls, a home beyond the open bottom, and the walls and
/// gripper radius it was built from.
fn random_world(rng: &mut ChaCha8Rng) -> (CSpace, Point2<f64>, (Walls, f64)) {
    let (w, d) = (0.3 + 0.2 * unit(rng), 0.3 + 0.2 * unit(rng));
    let g = 0.005 + 0.02 * unit(rng);
    let n = 3 + (rng.next_u32() % 30) as usize;
    let mut phys: Vec<(Point2<f64>, f64)> = Vec::new();
    for _ in 0..4000 {
        if phys.len() == n {
            break;
        }
        let r = 0.01 + 0.02 * unit(rng);
        let c = Point2::new(r + (w - 2.0 * r) * unit(rng), r + (d - 2.0 * r) * unit(rng));
        if phys.iter().all(|(o, ro)| (o - c).norm() >= ro + r) {
            phys.push((c, r));
        }
    }
    let mut open = OpenSides::only(Side::Bottom);
    for s in [Side::Right, Side::Top, Side::Left] {
        if rng.next_u32() % 3 == 0 {
            open = open.with(s);
        }
    }
    let discs = phys.iter().map(|&(c, r)| Disc { c, r: r + g }).collect();
    let home = Point2::new(w * unit(rng), -(g + 0.02 + 0.1 * unit(rng)));
    let walls = Walls::new(w, d, open);
    (
        declutter_geom::internals::cspace_from_parts(discs, walls.space(g), ObjIdx(0)),
        home,
        (walls, g),
    )
}

/// How deep the gripper disc reaches into a physical wall anywhere along segment `a → b`
/// (sampled every 0.1 mm; negative: the gap it keeps).
fn wall_depth(walls: &Walls, g: f64, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    let n = 1 + ((b - a).norm() / 1e-4) as usize;
    (0..=n)
        .filter_map(|k| walls.contact(&(a + (b - a) * (k as f64 / n as f64)), g))
        .map(|c| c.depth)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Whether the gripper may touch at `p`: on the free box or beyond an open side.
fn may_touch_at(cs: &CSpace, p: &Point2<f64>) -> bool {
    let (b, e) = (cs.bounds(), 1e-9);
    b.contains(p, e)
        || Side::ALL
            .iter()
            .any(|&s| cs.is_open(s) && b.reaches(s, p, e))
}

#[test]
fn routes_exist_iff_reachable_and_are_collision_free() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x0A7E);
    let (mut routed, mut unreachable) = (0, 0);
    for case in 0..150 {
        let (cs, home, (walls, g)) = random_world(&mut rng);
        if cs.discs().iter().any(|d| d.contains_strictly(&home)) {
            continue;
        }
        let reach = reachability(&cs, &Removed::NONE);
        for i in 0..cs.len() {
            let goal = ObjIdx(i as u32);
            let r = route_to_disc(&cs, &Removed::NONE, home, goal);
            if r.is_some() != reach.is_reachable(goal) {
                eprintln!("home {home:?} cs {cs:?} route {r:?}");
            }
            assert_eq!(
                r.is_some(),
                reach.is_reachable(goal),
                "case {case}, disc {i}: router and reachability disagree"
            );
            let Some(r) = r else {
                unreachable += 1;
                continue;
            };
            routed += 1;
            assert_eq!(r.points[0], home);
            assert_eq!(*r.points.last().unwrap(), r.contact);
            let gd = cs.disc(goal);
            assert!(
                ((r.contact - gd.c).norm() - gd.r).abs() < 1e-9,
                "contact not on the goal circle"
            );
            assert!(
                may_touch_at(&cs, &r.contact),
                "case {case}: touches {i} through a wall"
            );
            let straight = (home - gd.c).norm() - gd.r;
            assert!(
                r.length >= straight - 1e-9,
                "shorter than the straight line"
            );
            let poly: f64 = r.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
            assert!(
                poly >= r.length - 1e-9 && poly <= r.length * 1.001 + 1e-9,
                "polyline {poly} vs geodesic {}",
                r.length
            );
            for w in r.points.windows(2) {
                for (k, d) in cs.discs().iter().enumerate() {
                    // Arcs are drawn as circumscribed polygons: allow 0.1 % of a radius.
                    let grown = Disc {
                        c: d.c,
                        r: d.r * 0.999,
                    };
                    assert!(
                        grown.segment_entry(&w[0], &w[1]).is_none(),
                        "case {case}: route to {i} enters disc {k}"
                    );
                }
                let depth = wall_depth(&walls, g, &w[0], &w[1]);
                assert!(
                    depth < 1e-3 * g,
                    "case {case}: route to {i} puts the gripper {depth} m into a wall"
                );
            }
        }
    }
    assert!(
        routed > 500 && unreachable > 100,
        "routed {routed}, unreachable {unreachable}"
    );
}

#[test]
fn route_is_no_longer_than_a_grid_path() {
    // 8-connected pixel Dijkstra in a world where discs are grown by two pixels: any grid
    // path there is a valid path here, so the exact router can only be shorter.
    let mut rng = ChaCha8Rng::seed_from_u64(0x0A7F);
    let h = 0.002;
    let mut compared = 0;
    for _ in 0..40 {
        let (cs, home, (walls, g)) = random_world(&mut rng);
        if cs.discs().iter().any(|d| d.contains_strictly(&home)) {
            continue;
        }
        let margin = 0.15;
        let (ox, oy) = (-margin, -margin);
        let table = walls.table();
        let nx = ((table.width() + 2.0 * margin) / h) as usize;
        let ny = ((table.depth() + 2.0 * margin) / h) as usize;
        let at = |k: usize| Point2::new(ox + (k % nx) as f64 * h, oy + (k / nx) as f64 * h);
        // Free: the gripper disc keeps two pixels from every physical wall and disc.
        let free = |p: Point2<f64>| {
            walls.contact(&p, g).is_none_or(|c| c.depth <= -2.0 * h)
                && cs.discs().iter().all(|d| (p - d.c).norm() >= d.r + 2.0 * h)
        };
        let ok: Vec<bool> = (0..nx * ny).map(|k| free(at(k))).collect();
        let start =
            (((home.y - oy) / h).round() as usize) * nx + ((home.x - ox) / h).round() as usize;
        if !ok[start] {
            continue;
        }
        let mut dist = vec![f64::INFINITY; nx * ny];
        let mut heap = std::collections::BinaryHeap::new();
        dist[start] = 0.0;
        heap.push((std::cmp::Reverse(0u64), start));
        while let Some((std::cmp::Reverse(dk), k)) = heap.pop() {
            let du = dk as f64 * 1e-9;
            if du > dist[k] + 1e-12 {
                continue;
            }
            let (x, y) = ((k % nx) as i64, (k / nx) as i64);
            for (dx, dy) in [
                (1, 0),
                (-1, 0),
                (0, 1),
                (0, -1),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ] {
                let (a, b) = (x + dx, y + dy);
                if a < 0 || b < 0 || a >= nx as i64 || b >= ny as i64 {
                    continue;
                }
                let j = b as usize * nx + a as usize;
                if !ok[j] {
                    continue;
                }
                let nd = dist[k] + h * ((dx * dx + dy * dy) as f64).sqrt();
                if nd < dist[j] - 1e-12 {
                    dist[j] = nd;
                    heap.push((std::cmp::Reverse((nd * 1e9) as u64), j));
                }
            }
        }
        let reach = reachability(&cs, &Removed::NONE);
        for i in 0..cs.len() {
            let goal = ObjIdx(i as u32);
            if !reach.is_reachable(goal) {
                continue;
            }
            let gd = cs.disc(goal);
            // Grid distance to within three pixels of the circle, plus that last step.
            let best = (0..nx * ny)
                .filter(|&k| dist[k].is_finite() && (at(k) - gd.c).norm() <= gd.r + 3.0 * h)
                .map(|k| dist[k] + ((at(k) - gd.c).norm() - gd.r).max(0.0))
                .fold(f64::INFINITY, f64::min);
            if !best.is_finite() {
                continue;
            }
            let r = route_to_disc(&cs, &Removed::NONE, home, goal).unwrap();
            // Start snapping costs at most one pixel.
            assert!(
                r.length <= best + 2.0 * h,
                "router {} longer than grid {}",
                r.length,
                best
            );
            compared += 1;
        }
    }
    assert!(compared > 100, "only {compared} comparisons");
}

#[test]
fn route_from_works_inside_a_pocket_cut_off_from_the_open_sides() {
    // A ring of discs encloses a pocket holding a small disc; from a point inside the
    // pocket the small disc can be touched, from home it cannot.
    let mut discs = vec![Disc {
        c: Point2::new(0.5, 0.5),
        r: 0.02,
    }];
    for k in 0..10 {
        let a = k as f64 * std::f64::consts::TAU / 10.0;
        discs.push(Disc {
            c: Point2::new(0.5 + 0.2 * a.cos(), 0.5 + 0.2 * a.sin()),
            r: 0.07,
        });
    }
    let walls = Walls::new(1.0, 1.0, OpenSides::only(Side::Bottom)).space(0.02);
    let cs = declutter_geom::internals::cspace_from_parts(discs, walls, ObjIdx(0));
    let home = Point2::new(0.5, -0.1);
    assert!(route_to_disc(&cs, &Removed::NONE, home, ObjIdx(0)).is_none());
    assert!(declutter_geom::route_from(&cs, &Removed::NONE, home, ObjIdx(0)).is_none());
    let inside = Point2::new(0.5, 0.4);
    let r = declutter_geom::route_from(&cs, &Removed::NONE, inside, ObjIdx(0))
        .expect("a route in the pocket");
    assert!(
        (r.length - (0.1 - 0.02)).abs() < 1e-9,
        "straight up: {}",
        r.length
    );
    for w in r.points.windows(2) {
        for d in &cs.discs()[1..] {
            assert!(d.segment_entry(&w[0], &w[1]).is_none());
        }
    }
}
