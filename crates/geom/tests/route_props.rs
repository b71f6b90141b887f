//! The router on seeded random scenes: it finds a path exactly when reachability says the
//! disc can be touched, its polyline enters no disc and crosses no wall, and its length is
//! bracketed by the straight-line distance and a pixel shortest path of the grown world.

#![allow(clippy::needless_range_loop)]

use declutter_geom::{reachability, route_to_disc, CSpace, Disc, ObjIdx, Side};
use nalgebra::Point2;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

fn unit(r: &mut ChaCha8Rng) -> f64 {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn random_world(rng: &mut ChaCha8Rng) -> (CSpace, Point2<f64>) {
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
    let mut open = [true, false, false, false];
    for o in open.iter_mut().skip(1) {
        *o = rng.next_u32() % 3 == 0;
    }
    let discs = phys.iter().map(|&(c, r)| Disc { c, r: r + g }).collect();
    let home = Point2::new(w * unit(rng), -(g + 0.02 + 0.1 * unit(rng)));
    (CSpace::from_parts(discs, w, d, open, ObjIdx(0)), home)
}

/// Whether segment `a → b` properly crosses a wall (a closed side).
fn crosses_wall(cs: &CSpace, a: &Point2<f64>, b: &Point2<f64>) -> bool {
    let cross = |u: nalgebra::Vector2<f64>, v: nalgebra::Vector2<f64>| u.x * v.y - u.y * v.x;
    Side::ALL.iter().any(|&s| {
        if cs.is_open(s) {
            return false;
        }
        let (p, q) = cs.side_segment(s);
        let (dd, e) = (b - a, q - p);
        let (s1, s2) = (cross(e, a - p), cross(e, b - p));
        let (t1, t2) = (cross(dd, p - a), cross(dd, q - a));
        s1 * s2 < -1e-18 && t1 * t2 < -1e-18
    })
}

/// Whether the gripper may touch at `p`: on the table or beyond an open side.
fn may_touch_at(cs: &CSpace, p: &Point2<f64>) -> bool {
    let (w, d, e) = (cs.width(), cs.depth(), 1e-9);
    (p.x >= -e && p.x <= w + e && p.y >= -e && p.y <= d + e)
        || (p.y <= e && cs.is_open(Side::Bottom))
        || (p.y >= d - e && cs.is_open(Side::Top))
        || (p.x <= e && cs.is_open(Side::Left))
        || (p.x >= w - e && cs.is_open(Side::Right))
}

#[test]
fn routes_exist_iff_reachable_and_are_collision_free() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x0A7E);
    let (mut routed, mut unreachable) = (0, 0);
    for case in 0..150 {
        let (cs, home) = random_world(&mut rng);
        if cs.discs().iter().any(|d| d.contains_strictly(&home)) {
            continue;
        }
        let reach = reachability(&cs, &[]);
        for i in 0..cs.len() {
            let goal = ObjIdx(i as u32);
            let r = route_to_disc(&cs, &[], home, goal);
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
                assert!(
                    !crosses_wall(&cs, &w[0], &w[1]),
                    "case {case}: route to {i} crosses a wall"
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
        let (cs, home) = random_world(&mut rng);
        if cs.discs().iter().any(|d| d.contains_strictly(&home)) {
            continue;
        }
        let margin = 0.15;
        let (ox, oy) = (-margin, -margin);
        let nx = ((cs.width() + 2.0 * margin) / h) as usize;
        let ny = ((cs.depth() + 2.0 * margin) / h) as usize;
        let at = |k: usize| Point2::new(ox + (k % nx) as f64 * h, oy + (k / nx) as f64 * h);
        let (w, dd) = (cs.width(), cs.depth());
        let free = |p: Point2<f64>| {
            let inside = p.x >= 0.0 && p.x <= w && p.y >= 0.0 && p.y <= dd;
            let beyond_open = (p.y < -h && cs.is_open(Side::Bottom))
                || (p.y > dd + h && cs.is_open(Side::Top))
                || (p.x < -h && cs.is_open(Side::Left))
                || (p.x > w + h && cs.is_open(Side::Right));
            let outside_walls =
                !(p.x >= -2.0 * h && p.x <= w + 2.0 * h && p.y >= -2.0 * h && p.y <= dd + 2.0 * h);
            (inside || beyond_open || outside_walls)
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
        let reach = reachability(&cs, &[]);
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
            let r = route_to_disc(&cs, &[], home, goal).unwrap();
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
    let cs = CSpace::from_parts(discs, 1.0, 1.0, [true, false, false, false], ObjIdx(0));
    let home = Point2::new(0.5, -0.1);
    assert!(route_to_disc(&cs, &[], home, ObjIdx(0)).is_none());
    assert!(declutter_geom::route_from(&cs, &[], home, ObjIdx(0)).is_none());
    let inside = Point2::new(0.5, 0.4);
    let r = declutter_geom::route_from(&cs, &[], inside, ObjIdx(0)).expect("a route in the pocket");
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
