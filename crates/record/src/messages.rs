//! Building Foxglove well-known messages from declutter's scene, plan and world.

use declutter_geom::{DelaunayGraph, Scene, Side, WALL_THICKNESS};
use declutter_plan::{Plan, PlannerKind};
use declutter_sim::TableWorld;
use foxglove::messages::{
    line_primitive, scene_entity_deletion, Color, CubePrimitive, CylinderPrimitive, LinePrimitive,
    Point3, Pose, Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, Timestamp, Vector3,
};
use nalgebra::Point2;

/// The frame every entity is drawn in (x right, y away from the robot, z up).
pub(crate) const FRAME: &str = "table";

/// An object or the gripper that moved less than this (m, and rad for a heading) since it
/// was last drawn is not drawn again.
const REDRAW_TOL: f64 = 1e-6;

/// What an object is, for its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    /// The target.
    Target,
    /// Planned for relocation and not yet relocated.
    ToRelocate,
    /// Kept in place and never disturbed so far.
    Kept,
    /// Moved by a counted collision.
    Disturbed,
}

impl Role {
    /// The colour drawn for this role.
    pub fn color(self) -> Color {
        let (r, g, b) = match self {
            Role::Target => (0.15, 0.75, 0.25),
            Role::ToRelocate => (0.95, 0.55, 0.1),
            Role::Kept => (0.6, 0.6, 0.65),
            Role::Disturbed => (0.9, 0.15, 0.15),
        };
        Color { r, g, b, a: 1.0 }
    }
}

/// A timestamp from simulated seconds.
pub fn stamp(t: f64) -> Timestamp {
    let ns = nanos(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// Simulated seconds as MCAP nanoseconds.
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn pose(p: Point2<f64>, z: f64, heading: f64) -> Pose {
    let h = heading / 2.0;
    Pose {
        position: Some(Vector3 { x: p.x, y: p.y, z }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: h.sin(),
            w: h.cos(),
        }),
    }
}

/// A deletion of every entity on the topic.
fn delete_all(t: f64) -> SceneEntityDeletion {
    SceneEntityDeletion {
        timestamp: Some(stamp(t)),
        r#type: scene_entity_deletion::Type::All as i32,
        id: String::new(),
    }
}

fn entity(t: f64, id: String) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(t)),
        frame_id: FRAME.into(),
        id,
        ..SceneEntity::default()
    }
}

fn disc(p: Point2<f64>, heading: f64, r: f64, height: f64, color: Color) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Some(pose(p, height / 2.0, heading)),
        size: Some(Vector3 {
            x: 2.0 * r,
            y: 2.0 * r,
            z: height,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(color),
    }
}

fn line(
    kind: line_primitive::Type,
    pts: &[Point2<f64>],
    z: f64,
    thickness: f64,
    color: Color,
) -> LinePrimitive {
    LinePrimitive {
        r#type: kind as i32,
        pose: Some(pose(Point2::origin(), 0.0, 0.0)),
        thickness,
        scale_invariant: true,
        points: pts.iter().map(|p| Point3 { x: p.x, y: p.y, z }).collect(),
        color: Some(color),
        ..LinePrimitive::default()
    }
}

fn ring(c: Point2<f64>, r: f64) -> Vec<Point2<f64>> {
    (0..48)
        .map(|k| {
            c + nalgebra::Vector2::new(
                (k as f64 * std::f64::consts::TAU / 48.0).cos(),
                (k as f64 * std::f64::consts::TAU / 48.0).sin(),
            ) * r
        })
        .collect()
}

fn static_entity(t: f64, scene: &Scene) -> SceneEntity {
    let (w, d) = (scene.width(), scene.depth());
    let mut table = entity(t, "table".into());
    table.cubes.push(CubePrimitive {
        pose: Some(pose(Point2::new(w / 2.0, d / 2.0), -0.0025, 0.0)),
        size: Some(Vector3 {
            x: w,
            y: d,
            z: 0.005,
        }),
        color: Some(Color {
            r: 0.85,
            g: 0.78,
            b: 0.62,
            a: 1.0,
        }),
    });
    for s in Side::ALL {
        if scene.is_open(s) {
            continue;
        }
        let (c, half) = s.wall_box(w, d, WALL_THICKNESS);
        let (sx, sy) = (2.0 * half.x, 2.0 * half.y);
        table.cubes.push(CubePrimitive {
            pose: Some(pose(c, 0.05, 0.0)),
            size: Some(Vector3 {
                x: sx,
                y: sy,
                z: 0.1,
            }),
            color: Some(Color {
                r: 0.35,
                g: 0.3,
                b: 0.25,
                a: 1.0,
            }),
        });
    }
    table
}

/// One object drawn anew in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Moved {
    /// The object's index.
    pub index: u32,
    /// Its centre.
    pub p: Point2<f64>,
    /// Its heading, rad.
    pub heading: f64,
    /// Its role (colour).
    pub role: Role,
    /// Its radius.
    pub radius: f64,
}

/// What one `/scene` frame changes, found by [`SceneTracker::diff`] and drawn by
/// [`SceneDrawer`]. The split lets the simulating thread find the changes (cheap) and a
/// writer thread draw and encode them.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct FrameDiff {
    /// Simulated time, s.
    pub t: f64,
    /// Clear everything and draw the table and walls first.
    pub keyframe: bool,
    /// Objects that left the table since the last frame.
    pub deleted: Vec<u32>,
    /// Objects to draw (new, moved, or with a new role), by index.
    pub moved: Vec<Moved>,
    /// The gripper's centre, if it is to be drawn.
    pub gripper: Option<Point2<f64>>,
}

/// What the viewer has been sent, to find each frame's changes.
///
/// A keyframe clears everything and draws the table, the walls, every object on the table
/// (flat cylinders coloured by role), the gripper and optionally the C-space rings. Other
/// frames carry only what changed since the last one: the gripper, objects that moved (by
/// more than 1 µm or 1 µrad) or changed role, and deletions of objects that left the table;
/// nothing at all when nothing changed (the gripper dwelling). Entities persist in the viewer
/// until replaced, so replaying the frames in order reproduces the world at every frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SceneTracker {
    shown: Vec<Option<(Point2<f64>, f64, Role)>>,
    gripper: Option<Point2<f64>>,
}

impl SceneTracker {
    /// Nothing sent yet, for `n` objects.
    pub fn new(n: usize) -> SceneTracker {
        SceneTracker {
            shown: vec![None; n],
            gripper: None,
        }
    }

    /// The frame at time `t` of `world`, with `roles` giving each object's colour; a
    /// `keyframe` redraws everything. `None` when nothing changed.
    pub fn diff(
        &mut self,
        t: f64,
        scene: &Scene,
        world: &TableWorld,
        roles: &[Role],
        keyframe: bool,
    ) -> Option<FrameDiff> {
        let mut d = FrameDiff {
            t,
            keyframe,
            ..FrameDiff::default()
        };
        if keyframe {
            self.shown.fill(None);
            self.gripper = None;
        }
        for i in scene.indices() {
            let k = i.index();
            let shown = &mut self.shown[k];
            match world.pose(i) {
                None => {
                    if shown.take().is_some() {
                        d.deleted.push(k as u32);
                    }
                }
                Some((p, a)) => {
                    let role = roles[k];
                    let same = shown.is_some_and(|(q, b, r)| {
                        (q - p).norm() <= REDRAW_TOL && (b - a).abs() <= REDRAW_TOL && r == role
                    });
                    if !same {
                        *shown = Some((p, a, role));
                        d.moved.push(Moved {
                            index: k as u32,
                            p,
                            heading: a,
                            role,
                            radius: world.radius(i),
                        });
                    }
                }
            }
        }
        let gp = world.gripper();
        if self.gripper.is_none_or(|q| (q - gp).norm() > REDRAW_TOL) {
            self.gripper = Some(gp);
            d.gripper = Some(gp);
        }
        let empty = !keyframe && d.deleted.is_empty() && d.moved.is_empty() && d.gripper.is_none();
        (!empty).then_some(d)
    }
}

/// Draws [`FrameDiff`]s as `foxglove.SceneUpdate`s. Every entity (table, each object, the
/// gripper) is built once and kept; a frame rewrites only the poses, colours and timestamps
/// that changed, and [`SceneDrawer::encode`] writes the kept entities straight into the
/// output buffer, so a frame costs no allocation.
#[derive(Debug, Clone)]
pub(crate) struct SceneDrawer {
    cspace_rings: bool,
    gripper_radius: f64,
    ids: Vec<String>,
    table: SceneEntity,
    objects: Vec<Option<SceneEntity>>,
    gripper: SceneEntity,
}

const GRIPPER_COLOR: Color = Color {
    r: 0.2,
    g: 0.35,
    b: 0.9,
    a: 0.8,
};
const RING_COLOR: Color = Color {
    r: 0.3,
    g: 0.3,
    b: 0.8,
    a: 0.5,
};
const OBJECT_HEIGHT: f64 = 0.02;
const GRIPPER_HEIGHT: f64 = 0.04;

fn set_pose(pose: &mut Option<Pose>, p: Point2<f64>, z: f64, heading: f64) {
    let h = heading / 2.0;
    let pose = pose.get_or_insert_with(Pose::default);
    let pos = pose.position.get_or_insert_with(Vector3::default);
    (pos.x, pos.y, pos.z) = (p.x, p.y, z);
    let q = pose.orientation.get_or_insert_with(Quaternion::default);
    (q.x, q.y, q.z, q.w) = (0.0, 0.0, h.sin(), h.cos());
}

impl SceneDrawer {
    /// A drawer for `scene`, with C-space rings (each object's disc dilated by the gripper
    /// radius) when `cspace_rings`.
    pub fn new(scene: &Scene, cspace_rings: bool) -> SceneDrawer {
        let g = scene.gripper_radius();
        let mut gripper = entity(0.0, "gripper".into());
        gripper.cylinders.push(disc(
            Point2::origin(),
            0.0,
            g,
            GRIPPER_HEIGHT,
            GRIPPER_COLOR,
        ));
        SceneDrawer {
            cspace_rings,
            gripper_radius: g,
            ids: scene
                .indices()
                .map(|i| format!("object/{}", scene.id(i)))
                .collect(),
            table: static_entity(0.0, scene),
            objects: vec![None; scene.len()],
            gripper,
        }
    }

    fn object_entity(&self, k: usize, r: f64) -> SceneEntity {
        let mut e = entity(0.0, self.ids[k].clone());
        e.cylinders.push(disc(
            Point2::origin(),
            0.0,
            r,
            OBJECT_HEIGHT,
            Role::Kept.color(),
        ));
        if self.cspace_rings {
            // The ring's points are relative to the line's pose, so a move rewrites only the
            // pose.
            e.lines.push(line(
                line_primitive::Type::LineLoop,
                &ring(Point2::origin(), r + self.gripper_radius),
                0.001,
                1.0,
                RING_COLOR,
            ));
        }
        e
    }

    /// Bring the kept entities to frame `d`; then [`SceneDrawer::encode`] or
    /// [`SceneDrawer::message`] give it.
    pub fn draw(&mut self, d: &FrameDiff) {
        let ts = Some(stamp(d.t));
        if d.keyframe {
            self.table.timestamp = ts;
        }
        for m in &d.moved {
            let k = m.index as usize;
            if self.objects[k].is_none() {
                self.objects[k] = Some(self.object_entity(k, m.radius));
            }
            let e = self.objects[k].as_mut().expect("entity just made");
            e.timestamp = ts;
            let c = &mut e.cylinders[0];
            set_pose(&mut c.pose, m.p, OBJECT_HEIGHT / 2.0, m.heading);
            c.color = Some(m.role.color());
            if let Some(l) = e.lines.first_mut() {
                set_pose(&mut l.pose, m.p, 0.0, 0.0);
            }
        }
        if let Some(gp) = d.gripper {
            self.gripper.timestamp = ts;
            set_pose(
                &mut self.gripper.cylinders[0].pose,
                gp,
                GRIPPER_HEIGHT / 2.0,
                0.0,
            );
        }
    }

    fn entities<'d>(&'d self, d: &'d FrameDiff) -> impl Iterator<Item = &'d SceneEntity> + 'd {
        let table = d.keyframe.then_some(&self.table);
        let objects = d.moved.iter().map(|m| {
            self.objects[m.index as usize]
                .as_ref()
                .expect("drawn before encoding")
        });
        let gripper = d.gripper.map(|_| &self.gripper);
        table.into_iter().chain(objects).chain(gripper)
    }

    fn deletions<'d>(&'d self, d: &'d FrameDiff) -> impl Iterator<Item = SceneEntityDeletion> + 'd {
        let all = d.keyframe.then(|| delete_all(d.t));
        let one = d.deleted.iter().map(|&k| SceneEntityDeletion {
            timestamp: Some(stamp(d.t)),
            r#type: scene_entity_deletion::Type::MatchingId as i32,
            id: self.ids[k as usize].clone(),
        });
        all.into_iter().chain(one)
    }

    /// Append frame `d` (already [drawn](SceneDrawer::draw)), protobuf-encoded as a
    /// `foxglove.SceneUpdate`, to `buf`: the same bytes as encoding
    /// [`SceneDrawer::message`], without building it.
    pub fn encode(&self, d: &FrameDiff, buf: &mut Vec<u8>) {
        use prost::encoding::message;
        // A message's fields go out in tag order: deletions (1), then entities (2).
        for del in self.deletions(d) {
            message::encode(1, &del, buf);
        }
        for e in self.entities(d) {
            message::encode(2, e, buf);
        }
    }

    /// Frame `d` (already [drawn](SceneDrawer::draw)) as a message (the tests compare it
    /// with the streamed encoding).
    #[cfg(test)]
    pub fn message(&self, d: &FrameDiff) -> SceneUpdate {
        SceneUpdate {
            deletions: self.deletions(d).collect(),
            entities: self.entities(d).cloned().collect(),
        }
    }
}

/// What `/plan` shows: the planned path as a line strip and, for min-rearrange, the
/// Voronoi/Delaunay graph of the centroids with the chosen chain P* highlighted (Fig. 2).
pub(crate) fn plan_update(t: f64, scene: &Scene, plan: &Plan) -> SceneUpdate {
    let mut e = entity(t, format!("plan/{}", plan.planner));
    e.lines.push(line(
        line_primitive::Type::LineStrip,
        &plan.path,
        0.03,
        3.0,
        Color {
            r: 0.1,
            g: 0.3,
            b: 1.0,
            a: 1.0,
        },
    ));
    if plan.planner == PlannerKind::MinRearrange {
        let pts: Vec<Point2<f64>> = scene.indices().map(|i| scene.centre(i)).collect();
        let graph = DelaunayGraph::new(&pts);
        let mut seg = Vec::with_capacity(2 * graph.num_edges());
        for (a, b) in graph.edges() {
            seg.push(pts[a.index()]);
            seg.push(pts[b.index()]);
        }
        e.lines.push(line(
            line_primitive::Type::LineList,
            &seg,
            0.025,
            1.0,
            Color {
                r: 0.5,
                g: 0.5,
                b: 0.5,
                a: 0.6,
            },
        ));
        let mut chain: Vec<Point2<f64>> = plan.relocations.iter().map(|o| pts[o.index()]).collect();
        chain.push(pts[scene.target().index()]);
        e.lines.push(line(
            line_primitive::Type::LineStrip,
            &chain,
            0.035,
            4.0,
            Color {
                r: 0.9,
                g: 0.1,
                b: 0.1,
                a: 1.0,
            },
        ));
    }
    SceneUpdate {
        deletions: vec![delete_all(t)],
        entities: vec![e],
    }
}

/// The initial roles of every object under `plan`.
pub(crate) fn initial_roles(scene: &Scene, plan: &Plan) -> Vec<Role> {
    let mut roles = vec![Role::Kept; scene.len()];
    for &o in &plan.relocations {
        roles[o.index()] = Role::ToRelocate;
    }
    roles[scene.target().index()] = Role::Target;
    roles
}

#[cfg(test)]
mod tests {
    use super::*;
    use declutter_geom::{generate, GenParams};
    use declutter_plan::{Planner, PlannerKind};
    use declutter_sim::{run_episode, Observer, SimConfig};
    use prost::Message;

    /// Checks every frame of an episode: the streamed encoding equals the built message's,
    /// and every drawn object (cylinder and ring) sits where the world has it.
    struct Check<'a> {
        scene: &'a Scene,
        roles: Vec<Role>,
        tracker: SceneTracker,
        drawer: SceneDrawer,
        n: u32,
        sent: u32,
        deletions: u32,
    }

    impl Observer for Check<'_> {
        fn on_step(&mut self, t: f64, world: &TableWorld) {
            let keyframe = self.n % 50 == 0;
            self.n += 1;
            let Some(d) = self
                .tracker
                .diff(t, self.scene, world, &self.roles, keyframe)
            else {
                return;
            };
            self.sent += 1;
            self.drawer.draw(&d);
            let mut buf = vec![7u8];
            self.drawer.encode(&d, &mut buf);
            let msg = self.drawer.message(&d);
            assert_eq!(
                &buf[1..],
                msg.encode_to_vec().as_slice(),
                "frame {}",
                self.n
            );
            self.deletions += msg.deletions.len() as u32;
            for e in &msg.entities {
                let Some(id) = e.id.strip_prefix("object/") else {
                    continue;
                };
                let i = self.scene.find(id).expect("drawn object exists");
                let (p, _) = world.pose(i).expect("drawn object is on the table");
                let c = e.cylinders[0].pose.unwrap().position.unwrap();
                assert!((c.x - p.x).abs() < 1e-12 && (c.y - p.y).abs() < 1e-12);
                if let Some(l) = e.lines.first() {
                    let o = l.pose.unwrap().position.unwrap();
                    assert!((o.x - p.x).abs() < 1e-12 && (o.y - p.y).abs() < 1e-12);
                    let r = world.radius(i) + self.scene.gripper_radius();
                    for q in &l.points {
                        assert!(((q.x * q.x + q.y * q.y).sqrt() - r).abs() < 1e-9);
                    }
                }
            }
        }
    }

    #[test]
    fn streamed_frames_equal_built_messages() {
        let scene = Scene::new(generate(&GenParams::paper(3, 9)).unwrap()).unwrap();
        let plan = PlannerKind::Baseline.plan(&scene).unwrap();
        for rings in [false, true] {
            let mut c = Check {
                scene: &scene,
                roles: initial_roles(&scene, &plan),
                tracker: SceneTracker::new(scene.len()),
                drawer: SceneDrawer::new(&scene, rings),
                n: 0,
                sent: 0,
                deletions: 0,
            };
            let ep = run_episode(&scene, &plan, &SimConfig::default(), &mut c);
            assert!(ep.metrics.relocated > 0);
            // Keyframes clear everything; relocated objects are deleted in between.
            assert!(c.sent > 100, "{} frames sent", c.sent);
            assert!(c.deletions as usize > ep.metrics.relocated);
        }
    }
}
