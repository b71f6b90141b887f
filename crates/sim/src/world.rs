//! The Rapier tabletop: dynamic objects (discs, boxes and convex polygons), walls on the
//! closed sides, a kinematic gripper disc, and Coulomb table friction.
//!
//! A disc is Rapier's ball, a box its cuboid (turned by the box's angle in the body), a
//! polygon its convex polygon with the scene's vertices unchanged; all of the same density
//! and friction. A body's frame is the object's `pos` at the scene's orientation, so its
//! outline now is the scene's turned by the body's angle about `pos`.
//!
//! The table is seen from above, so Rapier's gravity is zero. Table friction is applied
//! before every step as a velocity-level Coulomb model: each sliding object loses
//! `μ·g·dt` of speed against its velocity (and stops instead of reversing), and its spin
//! loses `μ·g·dt · ρ̄ / k²`: the uniform-pressure friction torque `μ·m·g·ρ̄` (`ρ̄` the mean
//! distance of its area from its centroid) over its moment of inertia `m·k²` — for a disc
//! `(4/3)·μ·g·dt / R` (`ρ̄ = 2R/3`, `k² = R²/2`), for a rectangle `w × d`
//! `ρ̄ = (1/A)∫|x| dA` in closed form and `k² = (w² + d²)/12`
//! ([`declutter_geom::ConvexPolygon::mean_radius`]). The two are applied apart (a sliding
//! and spinning plate's friction couples them; the model does not). Objects whose centre
//! leaves the table fall off it and are removed from the physics.

use crate::config::SimConfig;
use crate::convert::{from_rapier, real, to_rapier};
use declutter_geom::{ObjIdx, Outline, Scene, Shape, Side, Walls};
use nalgebra::Point2;
use rapier2d::prelude::*;
use std::borrow::Cow;

/// A body of the world, as its colliders' `user_data` records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) enum Body {
    /// The gripper disc.
    Gripper,
    /// An object.
    Object(ObjIdx),
    /// The wall along a closed side.
    Wall(Side),
}

impl Body {
    /// The collider tag: 0 the gripper, `1 + i` object `i`, `u128::MAX − side` a wall.
    fn tag(self) -> u128 {
        match self {
            Body::Gripper => 0,
            Body::Object(i) => 1 + u128::from(i.0),
            Body::Wall(s) => u128::MAX - s.index() as u128,
        }
    }

    fn from_tag(tag: u128) -> Body {
        match tag {
            0 => Body::Gripper,
            t if t >= u128::MAX - 3 => Body::Wall(Side::ALL[(u128::MAX - t) as usize]),
            t => Body::Object(ObjIdx((t - 1) as u32)),
        }
    }

    /// `gripper`, the object's id, or `wall:<side>`.
    pub(crate) fn name(self, scene: &Scene) -> String {
        match self {
            Body::Gripper => "gripper".into(),
            Body::Object(i) => scene.id(i).into(),
            Body::Wall(s) => format!("wall:{s}"),
        }
    }
}

/// The length unit (m) Rapier's tolerances scale with: about an object's size.
pub const LENGTH_UNIT: f64 = 0.01;

/// Rapier's contact prediction distance (m): pairs closer than this get contact
/// constraints (speculative ones while apart, which let them close the gap but no more).
pub const PREDICTION: f64 = 0.005;

/// Rapier's solver iterations per step.
pub const SOLVER_ITERATIONS: usize = 8;

/// Rapier's solver iterations per step in a scene with boxes or polygons. With
/// [`SOLVER_ITERATIONS`], a polygon pushed along a chain sprang 1.3 mm into a wall when the
/// solver let go of it (`gen --preset paper --seed 74 --shapes polygons`, the exact plan;
/// 3 of 1,200 shaped episodes past 1 mm); with 16 the deepest of the 1,200 (seeds 0..100,
/// every planner, boxes, polygons and mixed) is 0.94 mm, at no cost in episode time. Disc
/// scenes keep 8, so their results are unchanged.
pub const SHAPED_SOLVER_ITERATIONS: usize = 16;

/// The sleep timer (s) of the kinematic bodies, the gripper and the held object: they sleep
/// in the first step they stand still in (Rapier's own timer is half a second for every
/// body). Only steps count Rapier's timer, not coasts, so with it a gripper that slept in a
/// stepped dwell would be awake in a coasted one, and join Rapier's active set at another
/// time when it moves again: another order of the solver's bodies (`coast.rs`). A
/// kinematic body standing still moves nothing, asleep or not, and a dynamic one touching
/// it can then fall asleep too.
const KINEMATIC_SLEEP: f32 = 1e-6;

/// Rapier's change-detection skin (m): a moved collider's leaf in its broad-phase tree is its
/// box grown by this, refreshed only when the box leaves it (rapier 0.36:
/// `BroadPhaseBvh::CHANGE_DETECTION_FACTOR`, 0.04, times the length unit).
const BROAD_PHASE_SKIN: f64 = 0.04 * LENGTH_UNIT;

/// The most colliders for which Rapier's broad phase updates every moved leaf in place (it
/// re-inserts them when 16 × the leaves updated is under the leaf count): a coast may then
/// leave out updates ([`TableWorld::coast`]).
const IN_PLACE_LEAVES: usize = 16;

/// The simulated tabletop.
pub struct TableWorld {
    pw: PhysicsWorld,
    objects: Vec<Option<RigidBodyHandle>>,
    /// Each object's collider (kept after it leaves the world; then unused).
    object_colliders: Vec<ColliderHandle>,
    gripper_collider: ColliderHandle,
    radii: Vec<f64>,
    /// Each object's outline in its body's frame (the scene's).
    outlines: Vec<Outline>,
    /// Each polygon's spin lost per unit of speed lost to table friction, `ρ̄ / k²` (1/m);
    /// `None` for a disc (`4 / (3R)`, computed as it always was).
    spin_loss: Vec<Option<f64>>,
    gripper: RigidBodyHandle,
    gripper_radius: f64,
    walls: Walls,
    mu_g: f64,
    /// Bumped by everything that can change the physics other than a coasting kinematic
    /// pose (a step, a grasp, a removal, a velocity set): what a coast's room is valid for.
    revision: u64,
    /// The dynamic objects awake, in index order: Rapier's active set after each step (plus
    /// any woken since), so per-step work scales with what moves, not with the table.
    awake: Vec<ObjIdx>,
    /// The object held (kinematic), if any.
    held: Option<ObjIdx>,
    /// Each object's centre as Rapier has it (`None` once it left the world), refreshed for
    /// the bodies a step or a coast moves: read without a body lookup.
    positions: Vec<Option<Point2<f64>>>,
    /// Whether something other than a kinematic pose changed since the last step (a grasp,
    /// a release, a removal, a velocity set): Rapier applies those in its next step, so no
    /// step may coast before it (`coast.rs`).
    unstepped: bool,
    /// The gripper's and the held object's poses at the last broad-phase update that ran
    /// (a step's or a coast's; `None` before the first step).
    broad_phase_saw: Option<KinematicPoses>,
}

/// The gripper's pose and the held object's, if any, as Rapier has them (f32).
type KinematicPoses = (Vector, Option<Vector>);

impl TableWorld {
    /// Build the world of `scene` with the gripper at `home`.
    pub fn new(scene: &Scene, cfg: &SimConfig) -> TableWorld {
        let mut pw = physics(cfg);
        if scene.has_shapes() {
            pw.integration_parameters.num_solver_iterations = SHAPED_SOLVER_ITERATIONS;
        }
        insert_walls(&mut pw, scene, cfg);
        let (objects, object_colliders, radii) = insert_objects(&mut pw, scene, cfg);
        let outlines: Vec<Outline> = scene.indices().map(|i| scene.outline(i)).collect();
        let spin_loss = (outlines.iter())
            .map(|o| match o {
                Outline::Disc(_) => None,
                Outline::Convex(p) => Some(p.mean_radius() / p.mean_square_radius()),
            })
            .collect();
        let g = scene.gripper_radius();
        let (gripper, gripper_collider) = insert_gripper(&mut pw, scene, cfg);
        let n = objects.len();
        let mut world = TableWorld {
            pw,
            objects,
            object_colliders,
            gripper_collider,
            radii,
            outlines,
            spin_loss,
            gripper,
            gripper_radius: g,
            walls: scene.walls(),
            mu_g: cfg.table_friction * cfg.gravity,
            revision: 0,
            // New bodies are awake until their first step.
            awake: scene.indices().collect(),
            held: None,
            positions: vec![None; n],
            unstepped: true,
            broad_phase_saw: None,
        };
        for i in scene.indices() {
            world.refresh(i);
        }
        world
    }

    /// Whether object `i` is still on the table (not in the bin, not fallen off).
    pub fn alive(&self, i: ObjIdx) -> bool {
        self.objects[i.index()].is_some()
    }

    /// Centre of object `i`, if it is still on the table.
    pub fn position(&self, i: ObjIdx) -> Option<Point2<f64>> {
        let p = self.positions[i.index()];
        debug_assert_eq!(
            p,
            self.rapier_position(i),
            "the position cache of object {i:?} is stale"
        );
        p
    }

    /// Centre of object `i` as Rapier's body has it.
    fn rapier_position(&self, i: ObjIdx) -> Option<Point2<f64>> {
        self.objects[i.index()].map(|h| from_rapier(self.pw.bodies[h].translation()))
    }

    /// Refresh the cached centre of object `i` from Rapier.
    fn refresh(&mut self, i: ObjIdx) {
        self.positions[i.index()] = self.rapier_position(i);
    }

    /// Centre and heading of object `i`, if still on the table.
    pub fn pose(&self, i: ObjIdx) -> Option<(Point2<f64>, f64)> {
        self.objects[i.index()].map(|h| {
            let b = &self.pw.bodies[h];
            (
                from_rapier(b.translation()),
                f64::from(b.rotation().angle()),
            )
        })
    }

    /// Object `i`'s centre and how far it has turned since it was placed (rad; 0 for a
    /// disc, whose heading nothing depends on), if it is on the table: what
    /// `Scene::perceived` takes.
    pub fn turned(&self, i: ObjIdx) -> Option<(Point2<f64>, f64)> {
        match self.outlines[i.index()] {
            Outline::Disc(_) => self.position(i).map(|p| (p, 0.0)),
            Outline::Convex(_) => self.pose(i),
        }
    }

    /// Physical radius of disc object `i`; for a box or a polygon the radius of the
    /// smallest disc round its centre that holds it.
    pub fn radius(&self, i: ObjIdx) -> f64 {
        self.radii[i.index()]
    }

    /// Object `i`'s outline in its body's frame (the scene's outline).
    pub fn outline(&self, i: ObjIdx) -> &Outline {
        &self.outlines[i.index()]
    }

    /// Whether object `i` is a disc.
    pub(crate) fn is_disc(&self, i: ObjIdx) -> bool {
        matches!(self.outlines[i.index()], Outline::Disc(_))
    }

    /// Object `i`'s centre and outline as it lies now (turned by its body's angle), if it
    /// is on the table.
    pub fn placed(&self, i: ObjIdx) -> Option<(Point2<f64>, Cow<'_, Outline>)> {
        let outline = &self.outlines[i.index()];
        match outline {
            Outline::Disc(_) => self.position(i).map(|p| (p, Cow::Borrowed(outline))),
            Outline::Convex(_) => self
                .pose(i)
                .map(|(p, a)| (p, Cow::Owned(outline.rotated(a)))),
        }
    }

    /// A body's centre and outline as it lies now (the gripper's disc; `None` for a wall
    /// or an object off the table).
    pub(crate) fn placed_body(&self, b: Body) -> Option<(Point2<f64>, Cow<'_, Outline>)> {
        match b {
            Body::Gripper => Some((
                self.gripper(),
                Cow::Owned(Outline::Disc(self.gripper_radius)),
            )),
            Body::Object(i) => self.placed(i),
            Body::Wall(_) => None,
        }
    }

    /// How deep two bodies overlap now (negative: their gap), exactly; `None` for a wall
    /// or an object off the table. Two discs by their radii and centres' distance as the
    /// measurement always had it.
    pub(crate) fn overlap(&self, a: Body, b: Body) -> Option<f64> {
        if let (Some((pa, ra)), Some((pb, rb))) = (self.disc_of(a), self.disc_of(b)) {
            return Some(ra + rb - (pa - pb).norm());
        }
        let (pa, oa) = self.placed_body(a)?;
        let (pb, ob) = self.placed_body(b)?;
        Some(-oa.gap(pa, &ob, pb))
    }

    /// Number of objects (alive or not).
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// Whether there are no objects.
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// The gripper's centre.
    pub fn gripper(&self) -> Point2<f64> {
        from_rapier(self.pw.bodies[self.gripper].translation())
    }

    /// The gripper's radius.
    pub fn gripper_radius(&self) -> f64 {
        self.gripper_radius
    }

    /// The table's walls.
    pub fn walls(&self) -> &Walls {
        &self.walls
    }

    /// The disc of a body (centre and radius), if it is a disc in the world.
    pub(crate) fn disc_of(&self, b: Body) -> Option<(Point2<f64>, f64)> {
        match b {
            Body::Gripper => Some((self.gripper(), self.gripper_radius)),
            Body::Object(i) if self.is_disc(i) => self.position(i).map(|p| (p, self.radius(i))),
            Body::Object(_) => None,
            Body::Wall(_) => None,
        }
    }

    /// Call `f(a, b)` for every pair of bodies Rapier's narrow phase tracks (within its
    /// prediction distance of each other, walls included) of which at least one can move
    /// now: the gripper or one of `moving` (from [`TableWorld::moving_objects`]); a pair at
    /// rest is as it was when it fell asleep.
    pub(crate) fn for_each_near_pair(&self, moving: &[ObjIdx], mut f: impl FnMut(Body, Body)) {
        let cols = &self.pw.colliders;
        let tag = |h: ColliderHandle| cols.get(h).map(|c| Body::from_tag(c.user_data));
        // Each moving body's pairs; a pair of two moving bodies once, from the lower tag.
        let bodies = moving
            .iter()
            .map(|&i| (Body::Object(i), self.object_colliders[i.index()]))
            .chain(std::iter::once((Body::Gripper, self.gripper_collider)));
        for (me, ch) in bodies {
            for pair in self.pw.contact_pairs_with(ch) {
                let other = if pair.collider1 == ch {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let Some(other) = tag(other) else { continue };
                let other_moving = match other {
                    Body::Gripper => true,
                    Body::Object(j) => moving.binary_search(&j).is_ok(),
                    Body::Wall(_) => false,
                };
                if !other_moving || me < other {
                    f(me, other);
                }
            }
        }
    }

    /// The objects in the world that can move now (awake, or held), in index order, into
    /// `out`.
    pub(crate) fn moving_objects(&self, out: &mut Vec<ObjIdx>) {
        out.clear();
        out.extend(self.awake.iter().copied());
        if let Some(h) = self.held.filter(|&h| self.alive(h)) {
            let at = out.partition_point(|&i| i < h);
            if out.get(at) != Some(&h) {
                out.insert(at, h);
            }
        }
        debug_assert!(
            out.iter()
                .copied()
                .eq(self.scene_indices().filter(|&i| self.is_moving(i))),
            "the awake list disagrees with the bodies' flags"
        );
    }

    /// Every object index, alive or not.
    fn scene_indices(&self) -> impl Iterator<Item = ObjIdx> {
        (0..self.objects.len() as u32).map(ObjIdx)
    }

    /// Whether object `i` is in the world and can move now (awake, or held).
    pub(crate) fn is_moving(&self, i: ObjIdx) -> bool {
        self.objects[i.index()].is_some_and(|h| {
            let b = &self.pw.bodies[h];
            b.is_kinematic() || !b.is_sleeping()
        })
    }

    /// How many changes other than coasting poses the physics has seen (see `coast.rs`).
    pub(crate) fn revision(&self) -> u64 {
        self.revision
    }

    /// Whether every dynamic body is asleep (the awake list is empty; debug builds check it
    /// against every body's own flag).
    pub(crate) fn all_asleep(&self) -> bool {
        debug_assert_eq!(
            self.awake.is_empty(),
            self.objects.iter().flatten().all(|&h| {
                let b = &self.pw.bodies[h];
                !b.is_dynamic() || b.is_sleeping()
            }),
            "the awake list disagrees with the bodies' flags"
        );
        self.awake.is_empty()
    }

    /// The smallest L∞ gap (m) between the bounding box of the disc at `c` of radius `r`
    /// and that of every object on the table but `skip`, and every wall box.
    pub(crate) fn box_gap(&self, c: Point2<f64>, r: f64, skip: Option<ObjIdx>) -> f64 {
        let objects = self
            .scene_indices()
            .filter(|&i| Some(i) != skip)
            .filter_map(|i| {
                self.position(i)
                    .map(|p| (p, self.radius(i), self.radius(i)))
            });
        let walls = self
            .walls
            .boxes()
            .map(|(_, b)| (b.centre(), b.width() / 2.0, b.depth() / 2.0));
        objects
            .chain(walls)
            .map(|(p, hx, hy)| ((p.x - c.x).abs() - hx - r).max((p.y - c.y).abs() - hy - r))
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether Rapier has a change pending that only its next step applies (see
    /// [`TableWorld::unstepped`]).
    pub(crate) fn unstepped(&self) -> bool {
        self.unstepped
    }

    /// Note a change besides the kinematic poses (a grasp, a release, a removal, a velocity
    /// set): the world's revision moves on, and Rapier applies it in its next step.
    fn change_pending(&mut self) {
        self.revision += 1;
        self.unstepped = true;
    }

    /// Whether the gripper put at `g` or the held object put at `held` would stand still in
    /// Rapier's (f32) pose while awake. A step would put it to sleep ([`KINEMATIC_SLEEP`]),
    /// a coast cannot: such a step does not coast (`coast.rs`).
    pub(crate) fn idles_awake(&self, g: Point2<f64>, held: Option<Point2<f64>>) -> bool {
        let idle = |h: RigidBodyHandle, p: Point2<f64>| {
            let b = &self.pw.bodies[h];
            !b.is_sleeping() && b.translation() == to_rapier(p)
        };
        idle(self.gripper, g) || self.held_body().zip(held).is_some_and(|(h, p)| idle(h, p))
    }

    /// The colliders a coast moves: the gripper's, and the held object's if any.
    fn coasting(&self) -> [Option<ColliderHandle>; 2] {
        [
            Some(self.gripper_collider),
            self.held.map(|i| self.object_colliders[i.index()]),
        ]
    }

    /// The held object's body, if it holds one still in the world.
    fn held_body(&self) -> Option<RigidBodyHandle> {
        self.held.and_then(|i| self.objects[i.index()])
    }

    /// Whether Rapier keeps a pair (touching or not) of the gripper or the held object with
    /// anything but each other: a coast that moves them needs none (`coast.rs`). The pair
    /// of the gripper and what it holds moves rigidly and stays, stepped or coasted.
    pub(crate) fn coasting_paired(&self) -> bool {
        let coasting = self.coasting();
        coasting.iter().flatten().any(|&c| {
            self.pw.narrow_phase.contact_pairs_with(c).any(|p| {
                !(coasting.contains(&Some(p.collider1)) && coasting.contains(&Some(p.collider2)))
            })
        })
    }

    /// One coasting step (`coast.rs`): the gripper to `g` and the held object `held` to its
    /// position, as a step would leave them when nothing is within their reach, and
    /// Rapier's broad phase brought along as that step's would be.
    pub(crate) fn coast(&mut self, g: Point2<f64>, held: Option<(ObjIdx, Point2<f64>)>) {
        let next = (to_rapier(g), held.map(|(_, p)| to_rapier(p)));
        if !self.broad_phase_can_wait(next) {
            self.coast_broad_phase();
        }
        let (body, collider) = (self.gripper, self.gripper_collider);
        self.place(body, collider, g);
        if let Some((i, p)) = held {
            if let Some(h) = self.objects[i.index()] {
                self.place(h, self.object_colliders[i.index()], p);
            }
            self.refresh(i);
        }
    }

    /// The poses (f32) of the gripper and the held object now.
    fn kinematic_poses(&self) -> KinematicPoses {
        let at = |h: RigidBodyHandle| self.pw.bodies[h].translation();
        (at(self.gripper), self.held_body().map(at))
    }

    /// Whether this coasting step's broad-phase update may be left out, the next one
    /// being at `next`. It may when its only lasting effect is on the gripper's and the
    /// held object's leaves and the next update overwrites those whatever this one did:
    /// after an update at pose q a leaf lies within q's box grown by twice the
    /// change-detection skin ([`BROAD_PHASE_SKIN`]), so a next pose farther than that from
    /// both this step's pose and the pose of the last update that ran refreshes the leaf
    /// either way. And only in a small tree ([`IN_PLACE_LEAVES`]), where Rapier updates
    /// leaves in place: in a larger one it re-inserts a moved leaf, and where that puts it
    /// depends on every step's update. The next update is the next coast's or the next
    /// step's (a coast ends in a step: a standing-still coast needs the kinematic bodies
    /// asleep, and after a move they are not).
    fn broad_phase_can_wait(&self, next: KinematicPoses) -> bool {
        let far = |a: Vector, b: Vector| {
            let d = a - b;
            f64::from(d.x.abs().max(d.y.abs())) > 2.5 * BROAD_PHASE_SKIN
        };
        let beyond = |p: KinematicPoses, q: KinematicPoses| {
            far(p.0, q.0)
                && match (p.1, q.1) {
                    (Some(a), Some(b)) => far(a, b),
                    (None, None) => true,
                    _ => false,
                }
        };
        self.pw.colliders.len() <= IN_PLACE_LEAVES
            && beyond(next, self.kinematic_poses())
            && self.broad_phase_saw.is_some_and(|saw| beyond(next, saw))
    }

    /// What a step's broad phase does for the gripper and the held object, without the
    /// step: their leaves in Rapier's tree follow the poses they have now, as they would
    /// in a step from here. A coast finds no pair to add or remove: nothing is within
    /// reach (the coast's room) and they had no pair when the coast began.
    fn coast_broad_phase(&mut self) {
        self.broad_phase_saw = Some(self.kinematic_poses());
        let [_, held] = self.coasting();
        let moved = [self.gripper_collider, held.unwrap_or(self.gripper_collider)];
        let n = 1 + usize::from(held.is_some());
        let mut events = Vec::new();
        let pw = &mut self.pw;
        pw.broad_phase.update(
            &pw.integration_parameters,
            &pw.colliders,
            &pw.bodies,
            &moved[..n],
            &[],
            &mut events,
        );
        debug_assert!(
            events.is_empty(),
            "a coast changed {} of Rapier's pairs",
            events.len()
        );
    }

    /// The kinematic `body` and its `collider` at `p`, as a step's integration leaves them.
    fn place(&mut self, body: RigidBodyHandle, collider: ColliderHandle, p: Point2<f64>) {
        let b = &mut self.pw.bodies[body];
        b.set_translation(to_rapier(p), true);
        let pose = *b.position();
        if let Some(c) = self.pw.colliders.get_mut(collider) {
            let local = c.position_wrt_parent().copied().unwrap_or_default();
            c.set_position(pose * local);
        }
    }

    /// Command the gripper's position at the end of the next step.
    pub fn move_gripper(&mut self, p: Point2<f64>) {
        self.pw.bodies[self.gripper].set_next_kinematic_translation(to_rapier(p));
    }

    /// Grasp object `i`: it becomes kinematic and follows [`TableWorld::move_held`].
    pub fn grasp(&mut self, i: ObjIdx) {
        self.change_pending();
        self.awake.retain(|&j| j != i);
        self.held = Some(i);
        if let Some(h) = self.objects[i.index()] {
            let b = &mut self.pw.bodies[h];
            b.set_body_type(RigidBodyType::KinematicPositionBased, true);
            b.set_linvel(Vector::ZERO, true);
            b.set_angvel(0.0, true);
            b.activation_mut().time_until_sleep = KINEMATIC_SLEEP;
        }
    }

    /// Let go of the held object `i` where it is: it is dynamic again, at rest, awake.
    pub fn let_go(&mut self, i: ObjIdx) {
        self.change_pending();
        if self.held == Some(i) {
            self.held = None;
        }
        if let Some(h) = self.objects[i.index()] {
            let b = &mut self.pw.bodies[h];
            b.set_body_type(RigidBodyType::Dynamic, true);
            b.set_linvel(Vector::ZERO, true);
            b.set_angvel(0.0, true);
            b.activation_mut().time_until_sleep = RigidBodyActivation::default_time_until_sleep();
            if let Err(at) = self.awake.binary_search(&i) {
                self.awake.insert(at, i);
            }
        }
    }

    /// Command a held object's position at the end of the next step.
    pub fn move_held(&mut self, i: ObjIdx, p: Point2<f64>) {
        if let Some(h) = self.objects[i.index()] {
            self.pw.bodies[h].set_next_kinematic_translation(to_rapier(p));
        }
    }

    /// Set the linear velocity of object `i` (m/s), waking it; for experiments and tests.
    pub fn set_velocity(&mut self, i: ObjIdx, v: nalgebra::Vector2<f64>) {
        self.change_pending();
        if let Some(h) = self.objects[i.index()] {
            let b = &mut self.pw.bodies[h];
            b.set_linvel(Vector::new(real(v.x), real(v.y)), true);
            if b.is_dynamic() {
                if let Err(at) = self.awake.binary_search(&i) {
                    self.awake.insert(at, i);
                }
            }
        }
    }

    /// Take object `i` out of the physics (dropped into the bin).
    pub fn remove(&mut self, i: ObjIdx) {
        self.change_pending();
        self.awake.retain(|&j| j != i);
        if self.held == Some(i) {
            self.held = None;
        }
        if let Some(h) = self.objects[i.index()].take() {
            self.pw.remove_body(h);
        }
        self.positions[i.index()] = None;
    }

    /// Apply table friction, step the physics once, and remove objects that fell off the
    /// table. Returns the objects that fell off during this step.
    pub fn step(&mut self) -> Vec<ObjIdx> {
        self.revision += 1;
        self.unstepped = false;
        // Rapier's broad phase runs before the step moves anything.
        self.broad_phase_saw = Some(self.kinematic_poses());
        let dt = f64::from(self.pw.integration_parameters.dt);
        let dv = self.mu_g * dt;
        // Only awake bodies slide (a sleeping one is at rest), and only those awake before
        // or after the step can have moved off the table.
        for &i in &self.awake {
            let Some(h) = self.objects[i.index()] else {
                continue;
            };
            let b = &mut self.pw.bodies[h];
            if !b.is_dynamic() || b.is_sleeping() {
                continue;
            }
            let v = b.linvel();
            let speed = f64::from(v.length());
            let nv = if speed <= dv {
                Vector::ZERO
            } else {
                v * real((speed - dv) / speed)
            };
            let w = f64::from(b.angvel());
            let dw = match self.spin_loss[i.index()] {
                None => 4.0 / 3.0 * dv / self.radii[i.index()],
                Some(per) => dv * per,
            };
            let nw = if w.abs() <= dw {
                0.0
            } else {
                w - dw * w.signum()
            };
            b.set_linvel(nv, false);
            b.set_angvel(real(nw), false);
        }
        self.pw.step();
        let mut was_awake = std::mem::take(&mut self.awake);
        let bodies = &self.pw.bodies;
        self.awake.extend(
            self.pw
                .islands
                .active_bodies()
                .filter_map(|h| bodies.get(h))
                .filter(|b| b.is_dynamic())
                .map(|b| ObjIdx(b.user_data as u32)),
        );
        self.awake.sort_unstable();
        // What the step can have moved: the bodies awake before or after it, and the held one.
        was_awake.extend(self.awake.iter().copied());
        was_awake.extend(self.held);
        was_awake.sort_unstable();
        was_awake.dedup();
        for &i in &was_awake {
            self.refresh(i);
        }
        let mut fell = Vec::new();
        for i in was_awake {
            let Some(h) = self.objects[i.index()] else {
                continue;
            };
            let b = &self.pw.bodies[h];
            if !b.is_dynamic() {
                continue;
            }
            let p = from_rapier(b.translation());
            if self.walls.table().depth_of(&p) < 0.0 {
                self.remove(i);
                fell.push(i);
            }
        }
        fell
    }
}

/// Rapier's world with this tabletop's parameters (each explained where it is set).
fn physics(cfg: &SimConfig) -> PhysicsWorld {
    let mut pw = PhysicsWorld::new();
    // Rapier re-optimises a part of its broad-phase tree every few steps, a tree of a few
    // dozen discs does not need it (moved leaves are re-inserted where they fit best
    // anyway), and what it does depends on how many steps ran — which fast-forward
    // changes. Off: a step is 8 % cheaper, and no episode of the goldens or of 1000
    // default-preset seeds changed by a bit.
    pw.broad_phase = BroadPhaseBvh::with_optimization_strategy(BvhOptimizationStrategy::None);
    pw.gravity = Vector::ZERO;
    pw.integration_parameters.dt = real(cfg.dt);
    // Recycled contact pairs keep contact points up to 5 cm stale (Rapier's default,
    // tuned for metre-sized game objects): at our 2 cm scale they let the gripper drag
    // objects it no longer touches (measured: a neighbour moved ~0.8 mm a step at a 3-7 mm
    // gap). Every pair is therefore updated every step.
    pw.integration_parameters.contact_recycling = false;
    // Rapier's tolerances are relative to a length unit, 1 m by default: objects may
    // then sink 5 mm into each other or a wall before the solver corrects it (its
    // allowed linear error). Our objects are centimetres across, so the unit is
    // [`LENGTH_UNIT`] (0.05 mm allowed error), and contacts are predicted
    // [`PREDICTION`] ahead: more than anything moves in a step (a pushed object at
    // 0.3 m/s), so a fast object meets its contact before it sinks into it.
    pw.integration_parameters.length_unit = real(LENGTH_UNIT);
    pw.integration_parameters.normalized_prediction_distance = real(PREDICTION / LENGTH_UNIT);
    // Twice Rapier's default: with 4, a chain pushed against a wall by the gripper
    // could spring 2 mm into it when the solver released it (1 episode in 8,000).
    pw.integration_parameters.num_solver_iterations = SOLVER_ITERATIONS;
    pw
}

/// The walls of the closed sides: fixed boxes.
fn insert_walls(pw: &mut PhysicsWorld, scene: &Scene, cfg: &SimConfig) {
    for (side, wall) in scene.walls().boxes() {
        let (c, hx, hy) = (wall.centre(), wall.width() / 2.0, wall.depth() / 2.0);
        let body = RigidBodyBuilder::fixed().translation(to_rapier(c)).build();
        let col = ColliderBuilder::cuboid(real(hx), real(hy))
            .friction(real(cfg.contact_friction))
            .restitution(0.0)
            .user_data(Body::Wall(side).tag())
            .build();
        pw.insert(body, col);
    }
}

/// The objects, dynamic bodies of their shapes: their bodies, colliders and (bounding)
/// radii, in index order.
fn insert_objects(
    pw: &mut PhysicsWorld,
    scene: &Scene,
    cfg: &SimConfig,
) -> (Vec<Option<RigidBodyHandle>>, Vec<ColliderHandle>, Vec<f64>) {
    let mut objects = Vec::with_capacity(scene.len());
    let mut object_colliders = Vec::with_capacity(scene.len());
    let mut radii = Vec::with_capacity(scene.len());
    for i in scene.indices() {
        let radius = scene.radius(i);
        let body = RigidBodyBuilder::dynamic()
            .translation(to_rapier(scene.centre(i)))
            .user_data(u128::from(i.0))
            .can_sleep(true)
            .build();
        let col = collider(scene, i)
            .density(real(cfg.density))
            .friction(real(cfg.contact_friction))
            .restitution(0.0)
            .user_data(Body::Object(i).tag())
            .build();
        let (h, ch) = pw.insert(body, col);
        objects.push(Some(h));
        object_colliders.push(ch);
        radii.push(radius);
    }
    (objects, object_colliders, radii)
}

/// The gripper, a kinematic disc at `home`.
fn insert_gripper(
    pw: &mut PhysicsWorld,
    scene: &Scene,
    cfg: &SimConfig,
) -> (RigidBodyHandle, ColliderHandle) {
    let mut body = RigidBodyBuilder::kinematic_position_based()
        .translation(to_rapier(scene.home()))
        .build();
    body.activation_mut().time_until_sleep = KINEMATIC_SLEEP;
    let col = ColliderBuilder::ball(real(scene.gripper_radius()))
        .friction(real(cfg.contact_friction))
        .restitution(0.0)
        .user_data(Body::Gripper.tag())
        .build();
    pw.insert(body, col)
}

/// The collider of object `i`'s shape, in its body's frame: a ball, a cuboid turned by the
/// box's angle, or the convex polygon of the scene's vertices (kept as they are: Rapier's
/// `convex_polyline` would drop vertices turning by less than about 1.5°).
fn collider(scene: &Scene, i: ObjIdx) -> ColliderBuilder {
    match (&scene.object(i).shape, scene.outline(i)) {
        (Some(Shape::Box { size, angle }), _) => {
            ColliderBuilder::cuboid(real(size[0] / 2.0), real(size[1] / 2.0)).rotation(real(*angle))
        }
        (_, Outline::Convex(poly)) => {
            let points: Vec<Vector> = (poly.vertices().iter())
                .map(|v| Vector::new(real(v.x), real(v.y)))
                .collect();
            // A validated polygon's edges are longer than f32's resolution at its size.
            let shape =
                rapier2d::parry::shape::ConvexPolygon::from_convex_polyline_unmodified(points)
                    .expect("a validated polygon has no edge of zero length in f32");
            ColliderBuilder::new(SharedShape::new(shape))
        }
        (_, Outline::Disc(r)) => ColliderBuilder::ball(real(r)),
    }
}
