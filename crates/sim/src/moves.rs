//! Routed motion: moves planned by the geometric router in the current *perceived* state
//! (every object where the world says it is now, removed objects gone), with a clearance
//! margin that is relaxed only when no path has it.
//!
//! The approach routes the gripper point among the kept objects dilated by the gripper
//! radius plus the clearance, to contact with the object to fetch (dilated by the gripper
//! radius alone). The carry-out starts with a short [`extraction`] away from the objects the
//! pair touches, then routes the gripper-and-object pair: the carried object is towed along
//! the gripper's own path, so a path that keeps a disc of the larger of the two radii (plus
//! the clearance) clear of every kept object keeps both clear.

use crate::world::TableWorld;
use declutter_geom::{route_from, route_to_disc, CSpace, Disc, ObjIdx, Route, Scene};
use nalgebra::Point2;

/// Radius (m) of the pseudo-object at the bin that a carry-out route ends in contact with.
const BIN_GOAL_RADIUS: f64 = 0.001;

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

/// The clearances tried, largest first: the configured one, half, a quarter, zero.
fn clearances(max: f64) -> [f64; 4] {
    [max, max / 2.0, max / 4.0, 0.0]
}

/// The perceived C-space: each object on the table as a disc of its radius plus
/// `dilation(i)`, objects that left the table (or `skip`) flagged removed.
fn perceived(
    scene: &Scene,
    world: &TableWorld,
    skip: Option<ObjIdx>,
    dilation: impl Fn(ObjIdx) -> f64,
) -> (Vec<Disc>, Vec<bool>) {
    let mut discs = Vec::with_capacity(scene.len() + 1);
    let mut removed = Vec::with_capacity(scene.len() + 1);
    for i in scene.indices() {
        let pos = world.position(i).filter(|_| Some(i) != skip);
        let c = pos.unwrap_or_else(|| scene.centre(i));
        discs.push(Disc {
            c,
            r: world.radius(i) + dilation(i),
        });
        removed.push(pos.is_none());
    }
    (discs, removed)
}

fn cspace(scene: &Scene, discs: Vec<Disc>) -> CSpace {
    let open = declutter_geom::Side::ALL.map(|s| scene.is_open(s));
    CSpace::from_parts(discs, scene.width(), scene.depth(), open, scene.target())
}

/// The shortest path for the gripper from `from` to contact with object `o` at its
/// perceived pose, keeping the largest clearance (of `clearances(max)`) that admits one.
/// `None` when `o` cannot be touched at all.
pub(crate) fn approach(
    scene: &Scene,
    world: &TableWorld,
    o: ObjIdx,
    from: Point2<f64>,
    max_clearance: f64,
) -> Option<RoutedMove> {
    let g = world.gripper_radius();
    let on_table = from.x > 0.0 && from.x < scene.width() && from.y > 0.0 && from.y < scene.depth();
    clearances(max_clearance).into_iter().find_map(|c| {
        let (discs, removed) = perceived(scene, world, None, |i| if i == o { g } else { g + c });
        let cs = cspace(scene, discs);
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

/// The way out for the gripper holding `held`, from `from` to the bin: a shortest path for
/// a disc of the larger of the two radii plus the clearance among the kept objects, ending
/// at `bin`. `None` when even a disc of the gripper's own radius cannot get out.
pub(crate) fn carry_out(
    scene: &Scene,
    world: &TableWorld,
    held: ObjIdx,
    from: Point2<f64>,
    bin: Point2<f64>,
    max_clearance: f64,
) -> Option<RoutedMove> {
    let g = world.gripper_radius();
    let pair = g.max(world.radius(held));
    // Where the pair does not fit, the widest disc between the gripper's size and the
    // pair's that gets out: the path that intrudes least (the carried object may brush
    // kept objects by the shortfall, reported as a negative clearance).
    let squeezed = (1..SQUEEZE_STEPS)
        .rev()
        .map(|k| g + (pair - g) * k as f64 / SQUEEZE_STEPS as f64);
    let sizes = clearances(max_clearance)
        .map(|c| (pair + c, c))
        .into_iter()
        .chain(squeezed.chain([g]).map(|d| (d, d - pair)));
    for (dilation, c) in sizes {
        let (mut discs, mut removed) = perceived(scene, world, Some(held), |_| dilation);
        let goal = ObjIdx(discs.len() as u32);
        discs.push(Disc {
            c: bin,
            r: BIN_GOAL_RADIUS,
        });
        removed.push(false);
        let cs = cspace(scene, discs);
        if let Some(r) = route_from(&cs, &removed, from, goal) {
            let mut m = moved(r, c);
            m.points.push(bin);
            return Some(m);
        }
    }
    None
}

fn moved(r: Route, clearance: f64) -> RoutedMove {
    RoutedMove {
        points: r.points,
        clearance,
    }
}

/// How far (m) the gripper and the object it just grasped are first translated together,
/// away from the objects they touch, before the carry-out proper.
const EXTRACT: f64 = 0.005;

/// Objects closer than this (m) to the grasped object or the gripper count as touching
/// for the extraction direction.
const TOUCHING: f64 = 0.005;

/// The first leg of a carry-out: a short translation of the gripper at `g` holding `held`
/// (centre `c`) straight away from every object either of them touches, so the object
/// does not drag its neighbours along as it leaves the packing. `None` when nothing is
/// touched, no direction separates from all of them, or the translation would hit
/// something.
pub(crate) fn extraction(
    scene: &Scene,
    world: &TableWorld,
    held: ObjIdx,
    g: Point2<f64>,
    c: Point2<f64>,
) -> Option<nalgebra::Vector2<f64>> {
    let (rg, ro) = (world.gripper_radius(), world.radius(held));
    let others = || {
        scene
            .indices()
            .filter(move |&i| i != held)
            .filter_map(move |i| world.position(i).map(|p| (p, world.radius(i))))
    };
    let mut normals = Vec::new();
    for (p, r) in others() {
        for (q, rq) in [(c, ro), (g, rg)] {
            let v = q - p;
            if v.norm() - r - rq < TOUCHING && v.norm() > 0.0 {
                normals.push(v.normalize());
            }
        }
    }
    let away: nalgebra::Vector2<f64> = normals.iter().sum();
    if normals.is_empty() || away.norm() < f64::EPSILON {
        return None;
    }
    let u = away.normalize();
    // Every touched object must fall behind: the move may not slide along any of them.
    if normals.iter().any(|n| n.dot(&u) <= 0.0) {
        return None;
    }
    let step = u * EXTRACT;
    let clear = others().all(|(p, r)| {
        (c + step - p).norm() >= ro + r && (g + step - p).norm() >= rg + r
            || ((c - p).norm() < (c + step - p).norm() && (g - p).norm() < (g + step - p).norm())
    });
    clear.then_some(step)
}
