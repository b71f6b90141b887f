//! Exact reachability against a slow, obviously correct oracle: a fine pixel flood fill run
//! twice, with every disc grown and shrunk by two pixels. Growing can only lose paths and
//! shrinking can only add them, so `grown ⊆ exact ⊆ shrunk` must hold on every scene, and
//! when the two bounds agree the exact answer must equal them.

#![allow(clippy::needless_range_loop)]

use declutter_geom::internals::{
    reachability_from, reachability_with_touches, touch_straight, touched_from_outside, PairCache,
    WallSpace,
};
use declutter_geom::{
    boundary_report, reachability, Aabb, CSpace, Disc, ObjIdx, OpenSides, Removed, Side, Walls,
};
use nalgebra::Point2;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

const SEED: u64 = 0x5EED_0001;

fn unit(r: &mut ChaCha8Rng) -> f64 {
    (r.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Random C-space: physically disjoint discs on a table, dilated by a random gripper radius,
/// with the physical walls grown by it (every other case) or the closed sides as lines.
fn random_cspace(rng: &mut ChaCha8Rng) -> CSpace {
    let w = 0.2 + 0.3 * unit(rng);
    let d = 0.2 + 0.3 * unit(rng);
    let g = 0.004 + 0.02 * unit(rng);
    let n = 3 + (rng.next_u32() % 40) as usize;
    let mut phys: Vec<(Point2<f64>, f64)> = Vec::new();
    let mut tries = 0;
    while phys.len() < n && tries < 5000 {
        tries += 1;
        let r = 0.008 + 0.02 * unit(rng);
        let c = Point2::new(r + (w - 2.0 * r) * unit(rng), r + (d - 2.0 * r) * unit(rng));
        if phys.iter().all(|(o, ro)| (o - c).norm() >= ro + r) {
            phys.push((c, r));
        }
    }
    let mut open = OpenSides::NONE;
    while open.is_empty() {
        open = Side::ALL
            .into_iter()
            .filter(|_| rng.next_u32() % 3 == 0)
            .collect();
    }
    let discs = phys.iter().map(|&(c, r)| Disc { c, r: r + g }).collect();
    let walls = if rng.next_u32() % 2 == 0 {
        Walls::new(w, d, open).space(g)
    } else {
        WallSpace::for_point(Aabb::table(w, d), open)
    };
    declutter_geom::internals::cspace_from_parts(discs, walls, ObjIdx(0))
}

/// Whether the gripper point may be at `p`: out of the grown walls, and in the free box or
/// beyond one of its open sides.
fn allowed(cs: &CSpace, p: Point2<f64>) -> bool {
    let b = cs.bounds();
    let beyond_open = Side::ALL
        .iter()
        .any(|&s| cs.is_open(s) && b.is_beyond(s, &p));
    (b.contains(&p, 0.0) || beyond_open) && !cs.walls().inside_wall(&p)
}

/// Flood fill over pixel centres with every disc radius changed by `delta`. The grid covers
/// the free box plus a margin beyond every side; beyond an open side the margin is free but
/// for discs and the grown wall boxes, beyond a closed side it is solid. The flood starts from the grid's outer frame.
/// Returns, per disc, whether a reached pixel centre lies within `touch` of its (unchanged)
/// circle and passes `accept`.
fn flood(
    cs: &CSpace,
    h: f64,
    delta: f64,
    touch: f64,
    accept: impl Fn(Point2<f64>, usize) -> bool,
) -> Vec<bool> {
    let margin = cs.discs().iter().map(|d| d.r).fold(0.0, f64::max) + 4.0 * h;
    let b = cs.bounds();
    let (ox, oy) = (b.lo.x - margin, b.lo.y - margin);
    let nx = ((b.width() + 2.0 * margin) / h).ceil() as usize;
    let ny = ((b.depth() + 2.0 * margin) / h).ceil() as usize;
    let at = |ix: usize, iy: usize| {
        Point2::new(ox + ((ix as f64) + 0.5) * h, oy + ((iy as f64) + 0.5) * h)
    };
    let mut blocked = vec![false; nx * ny];
    for iy in 0..ny {
        for ix in 0..nx {
            blocked[iy * nx + ix] = !allowed(cs, at(ix, iy));
        }
    }
    // Pixel index ranges covering the box of a disc of radius `r` around `c`.
    let pixels = |c: Point2<f64>, r: f64| {
        (
            (((c.x - r - ox) / h).floor().max(0.0)) as usize,
            (((c.x + r - ox) / h).ceil() as usize).min(nx),
            (((c.y - r - oy) / h).floor().max(0.0)) as usize,
            (((c.y + r - oy) / h).ceil() as usize).min(ny),
        )
    };
    for disc in cs.discs() {
        let r = disc.r + delta;
        let (x0, x1, y0, y1) = pixels(disc.c, r);
        for iy in y0..y1 {
            for ix in x0..x1 {
                if (at(ix, iy) - disc.c).norm() < r {
                    blocked[iy * nx + ix] = true;
                }
            }
        }
    }
    let mut seen = vec![false; nx * ny];
    let mut stack = Vec::new();
    for iy in 0..ny {
        for ix in 0..nx {
            let k = iy * nx + ix;
            if (ix == 0 || iy == 0 || ix == nx - 1 || iy == ny - 1) && !blocked[k] {
                seen[k] = true;
                stack.push(k);
            }
        }
    }
    while let Some(k) = stack.pop() {
        let (ix, iy) = (k % nx, k / nx);
        let mut push = |j: usize| {
            if !blocked[j] && !seen[j] {
                seen[j] = true;
                stack.push(j);
            }
        };
        if ix > 0 {
            push(k - 1);
        }
        if ix + 1 < nx {
            push(k + 1);
        }
        if iy > 0 {
            push(k - nx);
        }
        if iy + 1 < ny {
            push(k + nx);
        }
    }
    let mut touched = vec![false; cs.len()];
    for (i, disc) in cs.discs().iter().enumerate() {
        let r = disc.r + touch;
        let (x0, x1, y0, y1) = pixels(disc.c, r);
        'px: for iy in y0..y1 {
            for ix in x0..x1 {
                let p = at(ix, iy);
                if seen[iy * nx + ix] && (p - disc.c).norm() <= r && accept(p, i) {
                    touched[i] = true;
                    break 'px;
                }
            }
        }
    }
    touched
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "heavy in a debug build (20 s): .ci/run runs it in release"
)]
fn exact_reachability_matches_pixel_oracle() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let h = 0.0004;
    let (mut conclusive, mut scenes, mut unreachable_seen) = (0, 0, 0);
    for case in 0..300 {
        let cs = random_cspace(&mut rng);
        scenes += 1;
        let exact = reachability(&cs, &Removed::NONE);
        // The boundary's invariants hold, and no vertex needed the nearest-point fallback.
        let report = boundary_report(&cs, &Removed::NONE);
        assert_eq!(report.fallback_links, 0, "case {case}: {report:?} {cs:?}");
        assert!(report.loops >= report.components, "case {case}: {report:?}");
        // Lower bound: grown world; the last straight step to the circle is checked exactly.
        let lower = flood(&cs, h, 2.0 * h, 3.0 * h, |p, i| {
            let c = cs.discs()[i];
            let foot = c.c + (p - c.c).normalize() * c.r;
            allowed(&cs, foot)
                && cs
                    .discs()
                    .iter()
                    .enumerate()
                    .all(|(j, d)| j == i || d.segment_entry(&p, &foot).is_none())
        });
        // Upper bound: shrunk world, any reached pixel next to the circle.
        let upper = flood(&cs, h, -2.0 * h, h, |_, _| true);
        let mut agree = true;
        for i in 0..cs.len() {
            let e = exact.flags()[i];
            assert!(
                !lower[i] || e,
                "case {case}: disc {i} reachable by the grown oracle but not exactly: {cs:?}"
            );
            assert!(
                !e || upper[i],
                "case {case}: disc {i} reachable exactly but not by the shrunk oracle: {cs:?}"
            );
            agree &= lower[i] == upper[i];
            unreachable_seen += usize::from(!e);
        }
        conclusive += usize::from(agree);
    }
    // The bounds must be tight on most scenes, or this test would check little.
    assert!(
        conclusive * 3 >= scenes * 2,
        "only {conclusive} of {scenes} scenes were conclusive"
    );
    assert!(
        unreachable_seen > 100,
        "scenes too sparse: only {unreachable_seen} unreachable discs"
    );
    eprintln!("{conclusive}/{scenes} conclusive, {unreachable_seen} unreachable discs");
}

#[test]
fn removing_discs_only_adds_reachability() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED + 1);
    for _ in 0..200 {
        let cs = random_cspace(&mut rng);
        let base = reachability(&cs, &Removed::NONE);
        let removed: Removed = (0..cs.len() as u32)
            .filter(|_| rng.next_u32() % 4 == 0)
            .map(ObjIdx)
            .collect();
        let more = reachability(&cs, &removed);
        assert_eq!(boundary_report(&cs, &removed).fallback_links, 0, "{cs:?}");
        // From the pairs found once with nothing removed: the same answer, and the same
        // touch points as a fresh search.
        let pairs = PairCache::new(&cs);
        assert_eq!(reachability_from(&cs, &removed, &pairs), more);
        assert_eq!(
            reachability_with_touches(&cs, &removed, Some(&pairs)),
            reachability_with_touches(&cs, &removed, None)
        );
        for i in 0..cs.len() {
            if removed.contains_index(i) {
                assert!(!more.flags()[i]);
                continue;
            } else {
                assert!(
                    !base.flags()[i] || more.flags()[i],
                    "removing discs made disc {i} unreachable"
                );
            }
        }
        // Removing discs is the same as building the C-space without them.
        let keep: Vec<usize> = (0..cs.len())
            .filter(|&i| !removed.contains_index(i))
            .collect();
        if keep.is_empty() {
            continue;
        }
        let sub = declutter_geom::internals::cspace_from_parts(
            keep.iter().map(|&i| cs.discs()[i]).collect(),
            cs.walls().clone(),
            ObjIdx(0),
        );
        let sub_r = reachability(&sub, &Removed::NONE);
        for (k, &i) in keep.iter().enumerate() {
            assert_eq!(sub_r.flags()[k], more.flags()[i]);
        }
    }
}

/// Chains of straight touches, as a replay takes them, every claim checked by the exact
/// whole-table reachability: from a touch point of a reachable disc, the discs within four
/// radii are tried straight on and by way of the centre of the disc removed last, and the
/// first proved is removed and seeds the next step; a disc proved reachable must be, and
/// the point returned must be free with it removed (and, as the next seed, prove only what
/// is true). On random C-spaces (walls as boxes
/// or lines, any open sides) and generated dense scenes.
#[test]
fn a_straight_touch_is_a_proof() {
    use declutter_geom::{generate, GenParams, Scene};
    let mut rng = ChaCha8Rng::seed_from_u64(SEED + 11);
    let (mut proved, mut refused) = (0usize, 0usize);
    for round in 0..160u64 {
        let cs = if round % 2 == 0 {
            random_cspace(&mut rng)
        } else {
            let n = 20 + (round as usize * 13) % 180;
            let p = GenParams::ring_scaled(round, n);
            CSpace::new(&Scene::new(generate(&p).expect("generator")).expect("valid"))
        };
        let index = cs.index();
        let mut removed: Removed = (0..cs.len() as u32)
            .filter(|_| rng.next_u32() % 8 == 0)
            .map(ObjIdx)
            .collect();
        let (reach, touches) = reachability_with_touches(&cs, &removed, None);
        let Some(start) = (0..cs.len()).find(|&k| reach.flags()[k] && touches[k].is_some()) else {
            continue;
        };
        let mut seed = touches[start].expect("a touch");
        let mut via: Option<Point2<f64>> = None;
        for _step in 0..12 {
            let near: Vec<usize> = (0..cs.len())
                .filter(|&k| {
                    let d = cs.discs()[k];
                    !removed.contains_index(k) && (d.c - seed).norm() <= 4.0 * d.r
                })
                .collect();
            if near.is_empty() {
                break;
            }
            // Try the near discs from a random one on; the first proved is the next step.
            let from = rng.next_u32() as usize % near.len();
            let by_hole = via.map(|v| [seed, v]);
            let found = (0..near.len()).find_map(|k| {
                let i = ObjIdx(near[(from + k) % near.len()] as u32);
                let p = touch_straight(&cs, &index, &removed, i, &[seed])
                    .or_else(|| touch_straight(&cs, &index, &removed, i, &by_hole?));
                refused += usize::from(p.is_none());
                p.map(|p| (i, p))
            });
            let Some((i, p)) = found else {
                break;
            };
            proved += 1;
            assert!(
                reachability(&cs, &removed).is_reachable(i),
                "round {round}: a straight touch proved unreachable disc {i:?} reachable"
            );
            removed.insert(i);
            for (k, d) in cs.discs().iter().enumerate() {
                assert!(
                    removed.contains_index(k) || (p - d.c).norm() > d.r,
                    "round {round}: the point beside {i:?} lies in disc {k}"
                );
            }
            (seed, via) = (p, Some(cs.disc(i).c));
        }
    }
    eprintln!("{proved} straight touches proved, {refused} refused");
    assert!(proved > 300, "too few proofs checked: {proved}");
    assert!(
        refused > 20,
        "never refused: {refused} (the scenes are too sparse)"
    );
}

/// A disc touched straight from beyond an open side is reachable, by the exact whole-table
/// reachability: every disc of random C-spaces (walls as boxes or lines, any open sides)
/// with random discs removed, and each disc alone among the walls (as the planners ask
/// whether the target can be freed at all).
#[test]
fn a_touch_from_outside_is_a_proof() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED + 12);
    let (mut proved, mut refused) = (0usize, 0usize);
    for _ in 0..300 {
        let cs = random_cspace(&mut rng);
        let removed: Removed = (0..cs.len() as u32)
            .filter(|_| rng.next_u32() % 3 == 0)
            .map(ObjIdx)
            .collect();
        let reach = reachability(&cs, &removed);
        for i in (0..cs.len()).filter(|&k| !removed.contains_index(k)) {
            let i = ObjIdx(i as u32);
            if touched_from_outside(&cs, &removed, i) {
                proved += 1;
                assert!(reach.is_reachable(i), "{i:?} of {cs:?} with {removed:?}");
            } else {
                refused += 1;
            }
            let alone = declutter_geom::internals::cspace_from_parts(
                vec![cs.disc(i)],
                cs.walls().clone(),
                ObjIdx(0),
            );
            if touched_from_outside(&alone, &Removed::NONE, ObjIdx(0)) {
                assert!(reachability(&alone, &Removed::NONE).is_reachable(ObjIdx(0)));
            }
        }
    }
    eprintln!("{proved} touches from outside proved, {refused} refused");
    assert!(
        proved > 500 && refused > 500,
        "{proved} proved, {refused} refused"
    );
}

#[test]
fn ring_encloses_target_until_a_ring_disc_is_removed() {
    // Target at the centre of a ring of 8 overlapping discs, table open at the bottom.
    let c = Point2::new(0.25, 0.25);
    let mut discs = vec![Disc { c, r: 0.04 }];
    for k in 0..8 {
        let a = k as f64 * std::f64::consts::TAU / 8.0;
        discs.push(Disc {
            c: c + nalgebra::Vector2::new(a.cos(), a.sin()) * 0.1,
            r: 0.045,
        });
    }
    let cs = declutter_geom::internals::cspace_from_parts(
        discs,
        table(0.5, 0.5, OpenSides::only(Side::Bottom)),
        ObjIdx(0),
    );
    let r = reachability(&cs, &Removed::NONE);
    assert!(!r.is_reachable(ObjIdx(0)));
    assert!((1..9).all(|i| r.is_reachable(ObjIdx(i))));
    let removed = Removed::NONE.with(ObjIdx(3));
    assert!(reachability(&cs, &removed).is_reachable(ObjIdx(0)));
}

#[test]
fn island_inside_pocket_is_not_reachable() {
    // A free pocket enclosed by a ring holds a floating island disc (a hole loop inside an
    // enclosed component): neither the island nor the target may be reachable.
    let c = Point2::new(0.25, 0.25);
    let mut discs = vec![
        Disc {
            c: Point2::new(0.25, 0.30),
            r: 0.02,
        },
        Disc {
            c: Point2::new(0.25, 0.20),
            r: 0.02,
        },
    ];
    for k in 0..12 {
        let a = k as f64 * std::f64::consts::TAU / 12.0;
        discs.push(Disc {
            c: c + nalgebra::Vector2::new(a.cos(), a.sin()) * 0.15,
            r: 0.045,
        });
    }
    // An island in the outer free space too.
    discs.push(Disc {
        c: Point2::new(0.05, 0.05),
        r: 0.02,
    });
    let cs = declutter_geom::internals::cspace_from_parts(
        discs,
        table(0.5, 0.5, OpenSides::only(Side::Bottom)),
        ObjIdx(0),
    );
    let r = reachability(&cs, &Removed::NONE);
    assert!(!r.is_reachable(ObjIdx(0)));
    assert!(!r.is_reachable(ObjIdx(1)));
    assert!(r.is_reachable(ObjIdx(14)));
    assert!((2..14).all(|i| r.is_reachable(ObjIdx(i))));
}

#[test]
fn generated_dense_scenes_need_no_fallback_links() {
    use declutter_geom::{generate, GenParams, Scene};
    let mut rng = ChaCha8Rng::seed_from_u64(SEED + 7);
    let mut pieces = 0;
    for seed in 0..60u64 {
        let n = 5 + (seed as usize * 7) % 60;
        let mut p = GenParams::ring(seed, n);
        let side = (0.078 * (n as f64).sqrt()).max(0.5);
        (p.width, p.depth) = (side, side);
        let scene = Scene::new(generate(&p).expect("generator")).expect("valid scene");
        let cs = CSpace::new(&scene);
        for round in 0..3 {
            let removed: Removed = (0..cs.len() as u32)
                .filter(|_| round > 0 && rng.next_u32() % 3 == 0)
                .map(ObjIdx)
                .collect();
            let report = boundary_report(&cs, &removed);
            assert_eq!(
                report.fallback_links, 0,
                "seed {seed} round {round}: {report:?}"
            );
            pieces += report.pieces;
        }
    }
    assert!(
        pieces > 5_000,
        "scenes too small to check much: {pieces} pieces"
    );
}

/// A `w` × `d` box whose closed sides are lines (no wall thickness, no dilation).
fn table(w: f64, d: f64, open: OpenSides) -> WallSpace {
    WallSpace::for_point(Aabb::table(w, d), open)
}
