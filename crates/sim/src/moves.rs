//! Routed motion: moves planned by the geometric router in the current *perceived* state
//! (every object where the world says it is now, removed objects gone), with a clearance
//! margin that is relaxed only when no path has it.
//!
//! The approach routes the gripper point among the kept objects dilated by the gripper
//! radius plus the clearance, to contact with the object to fetch (dilated by the gripper
//! radius alone). The carry-out starts with a short [`extraction`] away from the objects the
//! pair touches, then routes the gripper-and-object pair exactly ([`carry_out`]): rigidly in
//! the C-space of the translating pair, or towed along the gripper's own path where the pair
//! must turn to get out. Every C-space has the walls grown by what moves: the gripper's
//! radius for an approach, the gripper's and the held object's (at its offset) for a rigid
//! carry, the larger of the two for a towed one — a carried object is kinematic, so nothing
//! in the simulation would stop it at a wall; the routes keep it out.

use crate::world::TableWorld;
use declutter_geom::internals::{clearance_ladder, pair_discs, WallSpace};
use declutter_geom::{route_from, route_to_disc, CSpace, Disc, ObjIdx, Removed, Route, Scene};
use nalgebra::{Point2, Vector2};

/// Radius (m) of the pseudo-object at the bin that a carry-out route ends in contact with.
pub(crate) const BIN_GOAL_RADIUS: f64 = 0.001;

/// Sizes tried between the carried pair's and the gripper's when the pair does not fit.
const SQUEEZE_STEPS: usize = 4;

/// A routed move and the clearance it keeps from every kept object.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RoutedMove {
    /// The polyline, from the start.
    pub(crate) points: Vec<Point2<f64>>,
    /// The clearance achieved, m: the largest of the tried margins that admitted a path;
    /// negative for a carry-out planned for the gripper alone (the carried object, larger
    /// than the gripper by that much, may brush kept objects).
    pub(crate) clearance: f64,
}

/// The perceived C-space: each object on the table as a disc of its radius plus
/// `dilation(i)`, objects that left the table (or `skip`) flagged removed.
fn perceived(
    scene: &Scene,
    world: &TableWorld,
    skip: Option<ObjIdx>,
    dilation: impl Fn(ObjIdx) -> f64,
) -> (Vec<Disc>, Removed) {
    let mut discs = Vec::with_capacity(scene.len() + 1);
    let mut removed = Removed::with_capacity(scene.len() + 1);
    for i in scene.indices() {
        let pos = world.position(i).filter(|_| Some(i) != skip);
        let c = pos.unwrap_or_else(|| scene.centre(i));
        discs.push(Disc {
            c,
            r: world.radius(i) + dilation(i),
        });
        if pos.is_none() {
            removed.insert(i);
        }
    }
    (discs, removed)
}

fn cspace(scene: &Scene, discs: Vec<Disc>, walls: WallSpace) -> CSpace {
    declutter_geom::internals::cspace_from_parts(discs, walls, scene.target())
}

/// The shortest path for the gripper from `from` to contact with object `o` at its
/// perceived pose, keeping the largest clearance (of [`clearance_ladder`]`(max)`) that admits one.
/// `None` when `o` cannot be touched at all.
pub(crate) fn approach(
    scene: &Scene,
    world: &TableWorld,
    o: ObjIdx,
    from: Point2<f64>,
    max_clearance: f64,
) -> Option<RoutedMove> {
    let g = world.gripper_radius();
    let on_table = scene.table_box().depth_of(&from) > 0.0;
    clearance_ladder(max_clearance).into_iter().find_map(|c| {
        let (discs, removed) = perceived(scene, world, None, |i| if i == o { g } else { g + c });
        let cs = cspace(scene, discs, scene.walls().space(g));
        // From outside the table the reachability-filtered search is exact; from a point on
        // the table (re-routing after the object moved) every disc must be an obstacle.
        let route = if on_table {
            route_from(&cs, &removed, from, o)
        } else {
            route_to_disc(&cs, &removed, from, o)
        };
        route.map(|r| moved(r, c))
    })
}

/// How the carried object follows the gripper on a carry-out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Hold {
    /// At the grasp offset all the way (the pair translates).
    Rigid,
    /// Along the gripper's own path, at the arc length the gripper has travelled: it first
    /// moves into the gripper's start, then goes exactly where the gripper went (the wrist
    /// turns the grasp into each new direction).
    Towed,
}

/// A carry-out route and how the object is held along it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CarryMove {
    /// The gripper's route and the clearance it keeps for both.
    pub(crate) route: RoutedMove,
    /// Rigid or towed.
    pub(crate) hold: Hold,
}

/// The way out for the gripper holding `held` (the object at `from + offset`), from `from`
/// to the bin, keeping the largest clearance (of [`clearance_ladder`]`(max)`) that some exact model
/// admits:
/// - [`Hold::Rigid`]: a shortest path for the gripper's centre in the C-space of the
///   translating pair — every kept object dilated by the gripper radius plus the clearance
///   around its centre, and by the held object's radius plus the clearance around its centre
///   shifted by `−offset`;
/// - [`Hold::Towed`] (where the pair cannot translate out but can turn): a shortest path for
///   a disc of the larger of the two radii plus the clearance, provided the object's first
///   leg (from where it is into the gripper's start) is that clear too; then the object goes
///   where the gripper went.
///
/// Where neither fits, the carried object's disc in the rigid C-space shrinks (in steps to
/// its centre alone) and last the gripper goes alone: the path that intrudes least, the
/// shortfall reported as a negative clearance. `None` when not even the gripper can get out.
pub(crate) fn carry_out(
    scene: &Scene,
    world: &TableWorld,
    held: ObjIdx,
    from: Point2<f64>,
    offset: Vector2<f64>,
    bin: Point2<f64>,
    max_clearance: f64,
) -> Option<CarryMove> {
    let (g, r) = (world.gripper_radius(), world.radius(held));
    let rigid_walls = scene.walls().pair_space(g, r, offset);
    let rigid = |gripper: f64, object: Option<f64>, clearance: f64| {
        let walls = rigid_walls.clone();
        let cs = pair_cspace(scene, world, held, offset, (gripper, object), walls, bin);
        let route = route_from(&cs.cspace, &cs.removed, from, cs.goal)?;
        Some(CarryMove {
            route: to_bin(route, clearance, bin),
            hold: Hold::Rigid,
        })
    };
    let towed = |c: f64| {
        let start = Disc {
            c: from + offset,
            r: r + c,
        };
        if !leg_clear(scene, world, held, start, from) {
            return None;
        }
        let d = g.max(r) + c;
        let walls = scene.walls().space(g.max(r));
        let cs = pair_cspace(scene, world, held, offset, (d, None), walls, bin);
        let route = route_from(&cs.cspace, &cs.removed, from, cs.goal)?;
        Some(CarryMove {
            route: to_bin(route, c, bin),
            hold: Hold::Towed,
        })
    };
    let exact = clearance_ladder(max_clearance)
        .into_iter()
        .find_map(|c| rigid(g + c, Some(r + c), c).or_else(|| towed(c)));
    exact.or_else(|| {
        (0..SQUEEZE_STEPS)
            .rev()
            .map(|k| r * k as f64 / SQUEEZE_STEPS as f64)
            .find_map(|o| rigid(g, Some(o), o - r))
            .or_else(|| rigid(g, None, -r))
    })
}

/// Whether disc `d` (the carried object with its clearance) can slide straight to centre
/// `to` without entering a kept object or (the object itself) a wall.
fn leg_clear(scene: &Scene, world: &TableWorld, held: ObjIdx, d: Disc, to: Point2<f64>) -> bool {
    let walls = scene.walls().space(world.radius(held));
    let (discs, removed) = perceived(scene, world, Some(held), |_| d.r);
    walls.segment_enters(&d.c, &to).is_none()
        && (discs.iter().enumerate())
            .all(|(k, disc)| removed.contains_index(k) || disc.segment_entry(&d.c, &to).is_none())
}

/// The route with the bin appended, as a move keeping `clearance`.
fn to_bin(route: Route, clearance: f64, bin: Point2<f64>) -> RoutedMove {
    let mut m = moved(route, clearance);
    m.points.push(bin);
    m
}

/// The translating pair's C-space and the bin goal in it.
struct PairSpace {
    cspace: CSpace,
    removed: Removed,
    goal: ObjIdx,
}

/// The C-space of the gripper carrying `held` at `offset`: each kept object as a disc of
/// its radius plus `gripper` at its centre and (when `object` is given) of its radius plus
/// `object` at its centre minus `offset`; the `walls` (grown by the physical radii, never
/// by the shrunk ones of a squeeze); the bin as a small goal disc, last.
fn pair_cspace(
    scene: &Scene,
    world: &TableWorld,
    held: ObjIdx,
    offset: Vector2<f64>,
    (gripper, object): (f64, Option<f64>),
    walls: WallSpace,
    bin: Point2<f64>,
) -> PairSpace {
    let (objects, gone) = perceived(scene, world, Some(held), |_| 0.0);
    let mut discs = pair_discs(&objects, offset, gripper, object);
    // The object's copies follow the gripper's (see `pair_discs`): both gone with it.
    let n = objects.len() as u32;
    let copies = if object.is_some() { 2 } else { 1 };
    let removed: Removed = gone
        .iter()
        .flat_map(|i| (0..copies).map(move |c| ObjIdx(i.0 + c * n)))
        .collect();
    let goal = ObjIdx(discs.len() as u32);
    discs.push(Disc {
        c: bin,
        r: BIN_GOAL_RADIUS,
    });
    PairSpace {
        cspace: cspace(scene, discs, walls),
        removed,
        goal,
    }
}

fn moved(r: Route, clearance: f64) -> RoutedMove {
    RoutedMove {
        points: r.points,
        clearance,
    }
}

/// The first leg of a carry-out ([`declutter_geom::internals::extraction`]) for the gripper at `g`
/// holding `held` (centre `c`), among the objects still on the table where the world says
/// they are.
pub(crate) fn extraction(
    scene: &Scene,
    world: &TableWorld,
    held: ObjIdx,
    g: Point2<f64>,
    c: Point2<f64>,
) -> Option<Vector2<f64>> {
    let others: Vec<Disc> = scene
        .indices()
        .filter(|&i| i != held)
        .filter_map(|i| {
            world.position(i).map(|p| Disc {
                c: p,
                r: world.radius(i),
            })
        })
        .collect();
    let gripper = Disc {
        c: g,
        r: world.gripper_radius(),
    };
    declutter_geom::internals::extraction(
        &others,
        gripper,
        Disc {
            c,
            r: world.radius(held),
        },
    )
}
