//! Routed motion among boxes and convex polygons: the moves of `moves.rs` for a scene with
//! shapes ([`declutter_geom::Scene::has_shapes`]), planned by the shaped router
//! ([`declutter_geom::shaped_route`]) in the current perceived state — every object where
//! the world says it is now, turned as it lies.
//!
//! - The approach routes the gripper point among the kept objects' C-obstacles (each object
//!   dilated by the gripper radius plus the clearance: a rounded polygon or a disc) to
//!   contact with the object to fetch (dilated by the gripper radius alone).
//! - The carry-out translates the gripper and the object it holds rigidly (the grasp keeps
//!   the object's orientation; nothing turns while carried): each kept object is two
//!   C-obstacles for the gripper's centre, one for the gripper and one for the held object
//!   at its offset (their Minkowski sum, [`CObstacle::between`]), both grown by the
//!   clearance; the walls are those of the gripper and of the held outline at its offset
//!   ([`declutter_geom::Walls::outline_space`]). It starts with a short extraction away from
//!   what the pair touches, as for discs. Where no clearance admits the pair, the held
//!   part shrinks about its centre (to ¾, ½, ¼, then the gripper alone): the held object
//!   may then push kept objects, and the part of its bounding radius left out is reported
//!   as a negative clearance; the walls are kept for the whole pair either way.
//!   The disc executor's towed carry (the object along the gripper's trail) is not used
//!   for shapes.

use crate::moves::{CarryMove, Hold, RoutedMove, BIN_GOAL_RADIUS};
use crate::world::TableWorld;
use declutter_geom::internals::{away_from, clearance_ladder, WallSpace, EXTRACT, TOUCHING};
use declutter_geom::tol::CARRY_ROUNDING;
use declutter_geom::{
    shaped_route, CObstacle, Disc, ObjIdx, Outline, Removed, Route, Scene, ShapeSpace,
};
use nalgebra::{Point2, Vector2};

/// Sizes tried between the held outline's and none when the pair does not fit.
const SQUEEZE_STEPS: usize = 4;

/// Step (m) of the central differences that give a C-obstacle's outward normal.
const NORMAL_STEP: f64 = 1e-7;

/// Every object's outline as it lies now (the scene's pose for one off the table), and the
/// objects off the table (or `skip`) as removed.
fn perceived(
    scene: &Scene,
    world: &TableWorld,
    skip: Option<ObjIdx>,
) -> (Vec<(Point2<f64>, Outline)>, Removed) {
    let mut placed = Vec::with_capacity(scene.len());
    let mut removed = Removed::with_capacity(scene.len());
    for i in scene.indices() {
        match world.placed(i).filter(|_| Some(i) != skip) {
            Some((p, outline)) => placed.push((p, outline.into_owned())),
            None => {
                placed.push((scene.centre(i), scene.outline(i)));
                removed.insert(i);
            }
        }
    }
    (placed, removed)
}

/// The shortest path for the gripper from `from` to contact with object `o` as it lies,
/// keeping the largest clearance (of [`clearance_ladder`]`(max)`) that admits one. `None`
/// when `o` cannot be touched at all.
pub(crate) fn approach(
    scene: &Scene,
    world: &TableWorld,
    o: ObjIdx,
    from: Point2<f64>,
    max_clearance: f64,
) -> Option<RoutedMove> {
    let g = world.gripper_radius();
    let (placed, removed) = perceived(scene, world, None);
    clearance_ladder(max_clearance).into_iter().find_map(|c| {
        let obstacles = (scene.indices().zip(&placed))
            .map(|(i, (p, outline))| {
                let grow = if i == o { g } else { g + c };
                CObstacle::between(outline, *p, &Outline::Disc(grow), Vector2::zeros())
            })
            .collect();
        let space = ShapeSpace::from_parts(obstacles, scene.walls().space(g), o);
        shaped_route(&space, &removed, from, o).map(|r| moved(r, c))
    })
}

/// The translating pair's C-space: for each object, the gripper's C-obstacle grown by
/// `clearance` (objects `0..n`) and, with `held` given, the held outline's at `offset`
/// grown by it too (objects `n..2n`); then the bin as a small goal disc, last.
struct PairSpace {
    space: ShapeSpace,
    removed: Removed,
    goal: ObjIdx,
}

impl PairSpace {
    fn new(
        placed: &[(Point2<f64>, Outline)],
        gone: &Removed,
        (g, held): (f64, Option<(&Outline, Vector2<f64>)>),
        clearance: f64,
        walls: WallSpace,
        bin: Point2<f64>,
    ) -> PairSpace {
        let n = placed.len() as u32;
        let gripper = Outline::Disc(g + clearance);
        let mut obstacles: Vec<CObstacle> = (placed.iter())
            .map(|(p, outline)| CObstacle::between(outline, *p, &gripper, Vector2::zeros()))
            .collect();
        if let Some((outline, offset)) = held {
            obstacles.extend(placed.iter().map(|(p, fixed)| {
                CObstacle::between(fixed, *p, outline, offset)
                    .dilated(clearance.max(CARRY_ROUNDING))
            }));
        }
        let copies = if held.is_some() { 2 } else { 1 };
        let removed: Removed = (gone.iter())
            .flat_map(|i| (0..copies).map(move |c| ObjIdx(i.0 + c * n)))
            .collect();
        let goal = ObjIdx(obstacles.len() as u32);
        obstacles.push(CObstacle::Disc(Disc {
            c: bin,
            r: BIN_GOAL_RADIUS,
        }));
        PairSpace {
            space: ShapeSpace::from_parts(obstacles, walls, goal),
            removed,
            goal,
        }
    }

    fn route(&self, from: Point2<f64>) -> Option<Route> {
        shaped_route(&self.space, &self.removed, from, self.goal)
    }
}

/// The way out for the gripper at `from` holding `held` rigidly at `offset`, to the bin:
/// the route of the largest clearance (of [`clearance_ladder`]`(max)`) the translating pair
/// admits, else the gripper's alone (see the module doc). `None` when not even the gripper
/// can get out.
pub(crate) fn carry_out(
    scene: &Scene,
    world: &TableWorld,
    held: ObjIdx,
    from: Point2<f64>,
    offset: Vector2<f64>,
    bin: Point2<f64>,
    max_clearance: f64,
) -> Option<CarryMove> {
    let g = world.gripper_radius();
    let (_, outline) = world.placed(held)?;
    let (placed, gone) = perceived(scene, world, Some(held));
    let walls = scene.walls();
    let pair_walls = walls
        .space(g)
        .intersect(&walls.outline_space(&outline, offset));
    let rigid = |held: Option<(&Outline, Vector2<f64>)>, c: f64| {
        PairSpace::new(
            &placed,
            &gone,
            (g, held),
            c.max(0.0),
            pair_walls.clone(),
            bin,
        )
        .route(from)
    };
    let exact = clearance_ladder(max_clearance)
        .into_iter()
        .find_map(|c| rigid(Some((&outline, offset)), c).map(|r| (r, c)));
    // Where the pair does not fit, its held part shrinks (about its centre, in steps to
    // nothing): the route that intrudes least, the shortfall reported as a negative
    // clearance (the part of the bounding radius left out).
    let squeezed = || {
        (0..SQUEEZE_STEPS).rev().find_map(|k| {
            let f = k as f64 / SQUEEZE_STEPS as f64;
            let short = -(1.0 - f) * outline.bounding_radius();
            match (f > 0.0, outline.as_ref()) {
                (true, Outline::Convex(p)) => {
                    let part = Outline::Convex(p.scaled(f));
                    rigid(Some((&part, offset)), 0.0).map(|r| (r, short))
                }
                (true, Outline::Disc(r)) => {
                    let part = Outline::Disc(r * f);
                    rigid(Some((&part, offset)), 0.0).map(|r| (r, short))
                }
                (false, _) => rigid(None, 0.0).map(|r| (r, short)),
            }
        })
    };
    let (route, clearance) = exact.or_else(squeezed)?;
    let mut points = moved(route, clearance);
    points.points.push(bin);
    Some(CarryMove {
        route: points,
        hold: Hold::Rigid,
    })
}

/// The first leg of a carry-out for the gripper at `g` holding `held` at `g + offset`: a
/// translation by [`EXTRACT`] straight away from every object either of them is within
/// [`TOUCHING`] of (the outward normals of their pair C-obstacles at `g`, summed), as the
/// disc extraction does. `None` when nothing is that near, no direction separates from all
/// of them, or the translation would press into one of them or take the pair into a wall.
pub(crate) fn extraction(
    scene: &Scene,
    world: &TableWorld,
    held: ObjIdx,
    g: Point2<f64>,
    offset: Vector2<f64>,
) -> Option<Vector2<f64>> {
    let (_, outline) = world.placed(held)?;
    let (placed, gone) = perceived(scene, world, Some(held));
    let gripper = Outline::Disc(world.gripper_radius());
    let near: Vec<CObstacle> = (scene.indices().zip(&placed))
        .filter(|(i, _)| !gone.contains(*i))
        .flat_map(|(_, (p, fixed))| {
            [
                CObstacle::between(fixed, *p, &gripper, Vector2::zeros()),
                CObstacle::between(fixed, *p, &outline, offset),
            ]
        })
        .filter(|o| o.signed_distance(&g) < TOUCHING)
        .collect();
    let normals: Vec<Vector2<f64>> = near.iter().filter_map(|o| normal(o, g)).collect();
    let step = away_from(&normals)? * EXTRACT;
    let to = g + step;
    let walls = scene.walls();
    let pair_walls = walls
        .space(world.gripper_radius())
        .intersect(&walls.outline_space(&outline, offset));
    let b = pair_walls.bounds();
    let in_walls = b.contains(&to, 0.0) || !b.contains(&g, 0.0);
    let clear = in_walls
        && !pair_walls.inside_wall(&to)
        && near.iter().all(|o| {
            let (now, then) = (o.signed_distance(&g), o.signed_distance(&to));
            then >= 0.0 || then > now
        });
    clear.then_some(step)
}

/// The outward normal of C-obstacle `o` at `p` (its signed distance's gradient, by central
/// differences), if it has one there.
fn normal(o: &CObstacle, p: Point2<f64>) -> Option<Vector2<f64>> {
    let h = NORMAL_STEP;
    let d = |v: Vector2<f64>| o.signed_distance(&(p + v)) - o.signed_distance(&(p - v));
    let grad = Vector2::new(d(Vector2::new(h, 0.0)), d(Vector2::new(0.0, h)));
    (grad.norm() > 0.0).then(|| grad.normalize())
}

fn moved(r: Route, clearance: f64) -> RoutedMove {
    RoutedMove {
        points: r.points,
        clearance,
    }
}
