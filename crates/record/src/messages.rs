//! Building Foxglove well-known messages from declutter's scene, plan and world.

use crate::view::View;
use declutter_geom::{Aabb, ConvexPolygon, DelaunayGraph, ObjIdx, Outline, Scene, Shape};
use declutter_plan::{Plan, PlannerKind};
use declutter_sim::TableWorld;
use foxglove::messages::{
    line_primitive, scene_entity_deletion, Color, CubePrimitive, CylinderPrimitive, FrameTransform,
    FrameTransforms, LinePrimitive, Point3, Pose, Quaternion, SceneEntity, SceneEntityDeletion,
    SceneUpdate, TextPrimitive, Timestamp, TriangleListPrimitive, Vector3,
};
use nalgebra::Point2;

/// The frame every entity is drawn in (x right, y away from the robot, z up; the origin at
/// the table's bottom-left corner, as in the scene file).
pub(crate) const FRAME: &str = "table";

/// The root frame, at the centre of the [`View`] (table, walls, home, bin and legend): the
/// layout's 3D panel follows it, so the camera is centred on any recording. `/tf` places
/// [`FRAME`] in it.
pub(crate) const CENTRE_FRAME: &str = "view_centre";

/// An object or the gripper that moved less than this (m) and, for a box or a polygon,
/// turned less than this (rad) since it was last drawn is not drawn again (a disc looks the
/// same at any heading, so its heading is not drawn).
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

/// An entity in [`FRAME`], locked to it (the frame is static, so the entity's timestamp
/// never selects a transform).
fn entity(t: f64, id: String) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(t)),
        frame_id: FRAME.into(),
        id,
        frame_locked: true,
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

/// The outline of `poly` dilated by `r` (its C-space outline), relative to its centre.
fn rounded(poly: ConvexPolygon, r: f64) -> Vec<Point2<f64>> {
    (Outline::Convex(poly).rounded_boundary(r, 48).into_iter())
        .map(Point2::from)
        .collect()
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

/// A flat box (a table-top patch, a legend swatch) from `b`, `height` tall at `z`.
fn flat_box(b: &Aabb, z: f64, height: f64, color: Color) -> CubePrimitive {
    CubePrimitive {
        pose: Some(pose(b.centre(), z, 0.0)),
        size: Some(Vector3 {
            x: b.width(),
            y: b.depth(),
            z: height,
        }),
        color: Some(color),
    }
}

/// Text at `p`, facing up, `size` m tall (it scales with the view, as the table does).
fn world_text(p: Point2<f64>, size: f64, text: &str, color: Color) -> TextPrimitive {
    TextPrimitive {
        pose: Some(pose(p, 0.06, 0.0)),
        billboard: false,
        font_size: size,
        scale_invariant: false,
        color: Some(color),
        text: text.into(),
    }
}

/// An object's label: its id in screen pixels ([`LABEL_PX`]), facing the camera, above it.
pub(crate) fn label(text: &str) -> TextPrimitive {
    TextPrimitive {
        pose: Some(pose(Point2::origin(), LABEL_Z, 0.0)),
        billboard: true,
        font_size: LABEL_PX,
        scale_invariant: true,
        color: Some(LABEL_COLOR),
        text: text.into(),
    }
}

/// How high above the table labels float, m (above every object and the gripper).
const LABEL_Z: f64 = 0.08;
/// Object labels' height on screen, px.
const LABEL_PX: f64 = 13.0;
const LABEL_COLOR: Color = Color {
    r: 1.0,
    g: 1.0,
    b: 1.0,
    a: 1.0,
};
const BIN_COLOR: Color = Color {
    r: 0.25,
    g: 0.22,
    b: 0.3,
    a: 1.0,
};
const HOME_COLOR: Color = Color {
    r: 0.75,
    g: 0.8,
    b: 1.0,
    a: 1.0,
};
const PATH_COLOR: Color = Color {
    r: 0.1,
    g: 0.3,
    b: 1.0,
    a: 1.0,
};
const CHAIN_COLOR: Color = Color {
    r: 0.9,
    g: 0.1,
    b: 0.1,
    a: 1.0,
};

/// The legend: a swatch and a name for each colour the 3D view uses.
fn legend(v: &View) -> SceneEntity {
    let rows = [
        (Role::Target.color(), "target"),
        (Role::ToRelocate.color(), "to relocate"),
        (Role::Kept.color(), "kept"),
        (Role::Disturbed.color(), "moved by a collision"),
        (GRIPPER_COLOR, "gripper (+ held object)"),
        (BIN_COLOR, "bin"),
        (HOME_COLOR, "home"),
        (PATH_COLOR, "planned path"),
        (CHAIN_COLOR, "P* (min-rearrange)"),
    ];
    let b = &v.legend;
    let row = (b.depth() / 14.0).min(b.width() / 7.0);
    let mut e = entity(0.0, "legend".into());
    for (k, (color, name)) in rows.into_iter().enumerate() {
        let y = b.hi.y - row * (k as f64 + 0.5);
        let swatch = Aabb {
            lo: Point2::new(b.lo.x, y - 0.35 * row),
            hi: Point2::new(b.lo.x + 0.7 * row, y + 0.35 * row),
        };
        e.cubes.push(flat_box(&swatch, 0.001, 0.002, color));
        // Lichtblick centres text on its pose: half a name's width right of the swatch.
        let w = 0.66 * 0.6 * row * name.len() as f64;
        e.texts.push(world_text(
            Point2::new(swatch.hi.x + 0.3 * row + w / 2.0, y),
            0.6 * row,
            name,
            LABEL_COLOR,
        ));
    }
    e
}

/// The bin (a dark square where relocated objects drop) and `home` (a ring of the
/// gripper's radius), each named.
fn bin_and_home(v: &View, gripper_radius: f64) -> SceneEntity {
    let mut e = entity(0.0, "bin_and_home".into());
    e.cubes.push(flat_box(&v.bin_box, 0.001, 0.002, BIN_COLOR));
    e.lines.push(line(
        line_primitive::Type::LineLoop,
        &ring(v.home, gripper_radius),
        0.003,
        2.0,
        HOME_COLOR,
    ));
    let size = 0.3 * v.bin_box.depth();
    let below = |p: Point2<f64>, gap: f64| Point2::new(p.x, p.y - gap - 0.7 * size);
    e.texts.push(world_text(
        below(v.bin, v.bin_box.depth() / 2.0),
        size,
        "bin",
        LABEL_COLOR,
    ));
    e.texts.push(world_text(
        below(v.home, gripper_radius),
        size,
        "home",
        LABEL_COLOR,
    ));
    e
}

fn table_entity(t: f64, scene: &Scene) -> SceneEntity {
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
    for (_, wall) in scene.walls().boxes() {
        let (c, sx, sy) = (wall.centre(), wall.width(), wall.depth());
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

/// What `/table` shows, once at the start: the table top and the walls on its closed sides,
/// the bin, `home` and the legend.
pub(crate) fn table_update(scene: &Scene, view: &View) -> SceneUpdate {
    SceneUpdate {
        deletions: vec![delete_all(0.0)],
        entities: vec![
            table_entity(0.0, scene),
            bin_and_home(view, scene.gripper_radius()),
            legend(view),
        ],
    }
}

/// What `/tf` says, once at the start: [`FRAME`] placed in [`CENTRE_FRAME`], so the view's
/// centre is that frame's origin.
pub(crate) fn table_transforms(view: &View) -> FrameTransforms {
    let c = view.bounds.centre();
    FrameTransforms {
        transforms: vec![FrameTransform {
            timestamp: Some(stamp(0.0)),
            parent_frame_id: CENTRE_FRAME.into(),
            child_frame_id: FRAME.into(),
            translation: Some(Vector3 {
                x: -c.x,
                y: -c.y,
                z: 0.0,
            }),
            rotation: Some(Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            }),
        }],
    }
}

/// One object as a frame draws it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Moved {
    /// The object's index.
    pub index: u32,
    /// Its centre.
    pub p: Point2<f64>,
    /// Its body's heading (rad; 0 for a disc, which looks the same at any heading).
    pub heading: f64,
    /// Its role (colour).
    pub role: Role,
    /// Its radius.
    pub radius: f64,
}

impl Moved {
    fn look(&self) -> Look {
        Look {
            p: self.p,
            heading: self.heading,
            role: self.role,
        }
    }
}

/// What a drawn object shows: where, turned how far, in which colour.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Look {
    p: Point2<f64>,
    heading: f64,
    role: Role,
}

impl Look {
    /// Whether drawing `other` would show the same as this ([`REDRAW_TOL`]).
    fn same(&self, other: &Look) -> bool {
        (self.p - other.p).norm() <= REDRAW_TOL
            && (self.heading - other.heading).abs() <= REDRAW_TOL
            && self.role == other.role
    }
}

/// What changed at one frame time, found by [`SceneTracker::frame`] and drawn by
/// [`SceneDrawer`] into up to two messages: `/scene` (the objects lying on the table) and
/// `/gripper` (the gripper and the object it holds). The split lets the simulating thread
/// read the world (cheap) and a writer thread draw and encode it.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Frame {
    /// Simulated time, s.
    pub t: f64,
    /// Every object lying on the table (not held), by index, when any of them changed.
    pub objects: Option<Vec<Moved>>,
    /// The gripper and what it holds, when either moved.
    pub hand: Option<Hand>,
}

/// The gripper and the object it holds.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Hand {
    /// The gripper's centre.
    pub gripper: Point2<f64>,
    /// The held object.
    pub held: Option<Moved>,
}

impl Hand {
    /// Whether drawing `other` would show the same as drawing this.
    fn looks_like(&self, other: &Hand) -> bool {
        let near = |p: Point2<f64>, q: Point2<f64>| (p - q).norm() <= REDRAW_TOL;
        near(self.gripper, other.gripper)
            && match (self.held, other.held) {
                (None, None) => true,
                (Some(a), Some(b)) => a.index == b.index && a.look().same(&b.look()),
                _ => false,
            }
    }
}

/// What the viewer was last sent, to tell whether a frame shows anything new.
///
/// Every message on `/scene` and on `/gripper` is whole: it deletes everything on its topic
/// and draws all of its part of the world — on `/scene` every object lying on the table
/// (flat cylinders coloured by role, optionally with C-space rings), on `/gripper` the
/// gripper and the object it holds. So the last message at or before any time, taken
/// alone, shows exactly what playing from the start shows then — which is what a viewer
/// displays after a seek. A part is sent only when it changed since it was last sent (an
/// object or the gripper moved by more than 1 µm, changed role, was grasped, or left the
/// table), or when forced (the first frame and the last): while the gripper travels, only
/// `/gripper` flows; `/scene` changes when something is grasped, released or pushed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SceneTracker {
    /// Objects on the table as last sent on `/scene` (`None`: not there).
    shown: Vec<Option<Look>>,
    /// The hand as last sent on `/gripper`.
    hand: Option<Hand>,
}

impl SceneTracker {
    /// Nothing sent yet, for `n` objects.
    pub fn new(n: usize) -> SceneTracker {
        SceneTracker {
            shown: vec![None; n],
            hand: None,
        }
    }

    /// The frame at time `t` of `world` with `held` in the gripper, `roles` giving each
    /// object's colour; `None` when nothing changed since the last frame returned, unless
    /// `force`.
    pub fn frame(
        &mut self,
        t: f64,
        scene: &Scene,
        world: &TableWorld,
        roles: &[Role],
        held: Option<ObjIdx>,
        force: bool,
    ) -> Option<Frame> {
        let moved = |i: ObjIdx| {
            let (p, heading) = match world.outline(i) {
                Outline::Disc(_) => (world.position(i)?, 0.0),
                Outline::Convex(_) => world.pose(i)?,
            };
            Some(Moved {
                index: i.0,
                p,
                heading,
                role: roles[i.index()],
                radius: world.radius(i),
            })
        };
        let mut changed = force;
        let mut objects = Vec::with_capacity(scene.len());
        for i in scene.indices().filter(|&i| Some(i) != held) {
            let k = i.index();
            let now = moved(i);
            let same = match (self.shown[k], now) {
                (None, None) => true,
                (Some(l), Some(m)) => l.same(&m.look()),
                _ => false,
            };
            if !same {
                self.shown[k] = now.map(|m| m.look());
                changed = true;
            }
            objects.extend(now);
        }
        if let Some(h) = held {
            // A grasped object leaves the table's part of the world.
            changed |= self.shown[h.index()].take().is_some();
        }
        let hand = Hand {
            gripper: world.gripper(),
            held: held.and_then(moved),
        };
        let hand_same = self.hand.is_some_and(|h| h.looks_like(&hand));
        if !hand_same {
            self.hand = Some(hand);
        }
        let frame = Frame {
            t,
            objects: changed.then_some(objects),
            hand: (force || !hand_same).then_some(hand),
        };
        (frame.objects.is_some() || frame.hand.is_some()).then_some(frame)
    }
}

/// Draws [`Frame`]s as `foxglove.SceneUpdate`s. Every entity (each object, the gripper)
/// is built once and kept with its protobuf encoding; a frame re-encodes only the entities
/// whose pose or colour changed (their timestamp becomes the frame's; an unchanged entity
/// keeps the time it was last drawn), and [`SceneDrawer::encode`] copies the kept encodings
/// into the output buffer.
#[derive(Debug, Clone)]
pub(crate) struct SceneDrawer {
    cspace_rings: bool,
    gripper_radius: f64,
    ids: Vec<String>,
    /// The objects' scene ids, their labels.
    names: Vec<String>,
    /// Each object's solid.
    solids: Vec<Solid>,
    objects: Vec<Option<Drawn>>,
    gripper: Drawn,
}

/// How an object is drawn: a disc as a flat cylinder, a box as a flat cube turned by its
/// angle, a polygon as a flat prism of triangles (its outline in the body's frame).
#[derive(Debug, Clone)]
enum Solid {
    Disc,
    Box { size: [f64; 2], angle: f64 },
    Polygon(ConvexPolygon),
}

impl Solid {
    fn of(scene: &Scene, i: ObjIdx) -> Solid {
        match (&scene.object(i).shape, scene.outline(i)) {
            (Some(Shape::Box { size, angle }), _) => Solid::Box {
                size: *size,
                angle: *angle,
            },
            (_, Outline::Convex(p)) => Solid::Polygon(p),
            (_, Outline::Disc(_)) => Solid::Disc,
        }
    }
}

/// The flat prism of `poly` (top face and sides, the table for its floor) as a triangle
/// list, relative to its centre.
fn prism(poly: &ConvexPolygon, height: f64, color: Color) -> TriangleListPrimitive {
    let vs = poly.vertices();
    let at = |k: usize, z: f64| Point3 {
        x: vs[k % vs.len()].x,
        y: vs[k % vs.len()].y,
        z,
    };
    let top = (1..vs.len() - 1).flat_map(|k| [at(0, height), at(k, height), at(k + 1, height)]);
    let sides = (0..vs.len()).flat_map(|k| {
        [
            at(k, 0.0),
            at(k + 1, 0.0),
            at(k + 1, height),
            at(k, 0.0),
            at(k + 1, height),
            at(k, height),
        ]
    });
    TriangleListPrimitive {
        pose: Some(pose(Point2::origin(), 0.0, 0.0)),
        points: top.chain(sides).collect(),
        color: Some(color),
        ..TriangleListPrimitive::default()
    }
}

/// One kept entity, what it shows, and its encoding as a `SceneUpdate` entities field.
#[derive(Debug, Clone)]
struct Drawn {
    entity: SceneEntity,
    shows: Option<Look>,
    bytes: Vec<u8>,
}

impl Drawn {
    fn new(entity: SceneEntity) -> Drawn {
        Drawn {
            entity,
            shows: None,
            bytes: Vec::new(),
        }
    }

    /// Whether it already shows `look`.
    fn shows(&self, look: &Look) -> bool {
        self.shows.is_some_and(|l| l.same(look))
    }

    /// Re-encode after the entity changed to show `look`.
    fn encoded(&mut self, look: Look) {
        self.shows = Some(look);
        self.bytes.clear();
        prost::encoding::message::encode(2, &self.entity, &mut self.bytes);
    }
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
            names: scene.indices().map(|i| scene.id(i).to_string()).collect(),
            solids: scene.indices().map(|i| Solid::of(scene, i)).collect(),
            objects: vec![None; scene.len()],
            gripper: Drawn::new(gripper),
        }
    }

    fn object_entity(&self, k: usize, r: f64) -> SceneEntity {
        let mut e = entity(0.0, self.ids[k].clone());
        let color = Role::Kept.color();
        match &self.solids[k] {
            Solid::Disc => e
                .cylinders
                .push(disc(Point2::origin(), 0.0, r, OBJECT_HEIGHT, color)),
            Solid::Box { size, angle } => e.cubes.push(CubePrimitive {
                pose: Some(pose(Point2::origin(), OBJECT_HEIGHT / 2.0, *angle)),
                size: Some(Vector3 {
                    x: size[0],
                    y: size[1],
                    z: OBJECT_HEIGHT,
                }),
                color: Some(color),
            }),
            Solid::Polygon(p) => e.triangles.push(prism(p, OBJECT_HEIGHT, color)),
        }
        if self.cspace_rings {
            // The ring's points are relative to the line's pose, so a move rewrites only the
            // pose. A box's or a polygon's is its rounded C-space outline.
            let points = match &self.solids[k] {
                Solid::Disc => ring(Point2::origin(), r + self.gripper_radius),
                Solid::Box { size, angle } => {
                    rounded(ConvexPolygon::rectangle(*size, *angle), self.gripper_radius)
                }
                Solid::Polygon(p) => rounded(p.clone(), self.gripper_radius),
            };
            e.lines.push(line(
                line_primitive::Type::LineLoop,
                &points,
                0.001,
                1.0,
                RING_COLOR,
            ));
        }
        e
    }

    /// Bring the kept entities to frame `d`; then [`SceneDrawer::encode`] or
    /// [`SceneDrawer::message`] give its messages. A disc looks the same at any heading, so
    /// only the centre and the role are drawn.
    pub fn draw(&mut self, d: &Frame) {
        let ts = Some(stamp(d.t));
        let held = d.hand.and_then(|h| h.held);
        for m in d.objects.iter().flatten().chain(held.iter()) {
            self.draw_object(m, ts);
        }
        if let Some(h) = d.hand {
            let g = &mut self.gripper;
            let look = Look {
                p: h.gripper,
                heading: 0.0,
                role: Role::Kept,
            };
            if !g.shows(&look) {
                g.entity.timestamp = ts;
                set_pose(
                    &mut g.entity.cylinders[0].pose,
                    h.gripper,
                    GRIPPER_HEIGHT / 2.0,
                    0.0,
                );
                g.encoded(look);
            }
        }
    }

    fn draw_object(&mut self, m: &Moved, ts: Option<Timestamp>) {
        let k = m.index as usize;
        if self.objects[k].is_none() {
            self.objects[k] = Some(Drawn::new(self.object_entity(k, m.radius)));
        }
        let o = self.objects[k].as_mut().expect("entity just made");
        if o.shows(&m.look()) {
            return;
        }
        let e = &mut o.entity;
        e.timestamp = ts;
        let (z, color) = (OBJECT_HEIGHT / 2.0, Some(m.role.color()));
        match &self.solids[k] {
            Solid::Disc => {
                let c = &mut e.cylinders[0];
                set_pose(&mut c.pose, m.p, z, 0.0);
                c.color = color;
            }
            Solid::Box { angle, .. } => {
                let c = &mut e.cubes[0];
                set_pose(&mut c.pose, m.p, z, m.heading + angle);
                c.color = color;
            }
            Solid::Polygon(_) => {
                let t = &mut e.triangles[0];
                set_pose(&mut t.pose, m.p, 0.0, m.heading);
                t.color = color;
            }
        }
        if let Some(l) = e.lines.first_mut() {
            set_pose(&mut l.pose, m.p, 0.0, m.heading);
        }
        // The objects the Log names are labelled: the target, those to relocate (and so the
        // held one) and those a collision moved; the kept clutter is not.
        let labelled = m.role != Role::Kept;
        if labelled && e.texts.is_empty() {
            e.texts.push(label(&self.names[k]));
        } else if !labelled {
            e.texts.clear();
        }
        if let Some(t) = e.texts.first_mut() {
            set_pose(&mut t.pose, m.p, LABEL_Z, 0.0);
        }
        o.encoded(m.look());
    }

    /// The kept entities of `d`'s `/scene` part (`None` when it has none) and of its
    /// `/gripper` part.
    fn parts<'d>(&'d self, d: &'d Frame) -> [Option<Vec<&'d Drawn>>; 2] {
        let object = |m: &Moved| {
            self.objects[m.index as usize]
                .as_ref()
                .expect("drawn before encoding")
        };
        let objects = d.objects.as_ref().map(|os| os.iter().map(object).collect());
        let hand = d.hand.map(|h| {
            std::iter::once(&self.gripper)
                .chain(h.held.as_ref().map(object))
                .collect()
        });
        [objects, hand]
    }

    /// Append the `/scene` and `/gripper` messages of frame `d` (already
    /// [drawn](SceneDrawer::draw)), protobuf-encoded as `foxglove.SceneUpdate`s, to `scene`
    /// and `hand`; an absent part appends nothing. The same bytes as encoding
    /// [`SceneDrawer::message`], without building it.
    pub fn encode(&self, d: &Frame, scene: &mut Vec<u8>, hand: &mut Vec<u8>) {
        for (part, buf) in self.parts(d).into_iter().zip([scene, hand]) {
            if let Some(drawn) = part {
                // A message's fields go out in tag order: deletions (1), then entities (2).
                prost::encoding::message::encode(1, &delete_all(d.t), buf);
                for e in drawn {
                    buf.extend_from_slice(&e.bytes);
                }
            }
        }
    }

    /// Frame `d`'s `/scene` and `/gripper` messages (already [drawn](SceneDrawer::draw)),
    /// built (the tests compare them with the streamed encoding).
    #[cfg(test)]
    pub fn message(&self, d: &Frame) -> [Option<SceneUpdate>; 2] {
        self.parts(d).map(|part| {
            part.map(|drawn| SceneUpdate {
                deletions: vec![delete_all(d.t)],
                entities: drawn.into_iter().map(|e| e.entity.clone()).collect(),
            })
        })
    }
}

/// How far the executor has got through the plan, for what `/plan` shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct PlanDone {
    /// Relocations released into the bin.
    pub relocated: usize,
    /// Whether the target is in the bin.
    pub target: bool,
}

/// `color` at a quarter of its opacity: what is done.
fn faded(color: Color) -> Color {
    Color {
        a: color.a * 0.25,
        ..color
    }
}

/// What `/plan` shows: the planned path as a line strip and, for min-rearrange, the
/// Voronoi/Delaunay graph of the centroids with the chosen chain P* highlighted (Fig. 2).
/// What is done fades, so that the overlay never points at empty spots as if they were
/// still to come: after k relocations the chain's first k edges (with `--replan`, of the
/// plan recorded), the graph once the first object has left (it is the graph of the
/// initial centroids), and the path once the target is in the bin. Sent at t = 0 and again
/// at each release.
pub(crate) fn plan_update(t: f64, scene: &Scene, plan: &Plan, done: PlanDone) -> SceneUpdate {
    let mut e = entity(t, format!("plan/{}", plan.planner));
    let fade = |c: Color, yes: bool| if yes { faded(c) } else { c };
    e.lines.push(line(
        line_primitive::Type::LineStrip,
        &plan.path,
        0.03,
        3.0,
        fade(PATH_COLOR, done.target),
    ));
    if plan.planner == PlannerKind::MinRearrange {
        let pts: Vec<Point2<f64>> = scene.indices().map(|i| scene.centre(i)).collect();
        let graph = DelaunayGraph::new(&pts);
        let mut seg = Vec::with_capacity(2 * graph.num_edges());
        for (a, b) in graph.edges() {
            seg.push(pts[a.index()]);
            seg.push(pts[b.index()]);
        }
        let grey = Color {
            r: 0.5,
            g: 0.5,
            b: 0.5,
            a: 0.6,
        };
        e.lines.push(line(
            line_primitive::Type::LineList,
            &seg,
            0.025,
            1.0,
            fade(grey, done.relocated > 0),
        ));
        let mut chain: Vec<Point2<f64>> = plan.relocations.iter().map(|o| pts[o.index()]).collect();
        chain.push(pts[scene.target().index()]);
        // The chain's edges out of relocated objects, faded; the rest as planned.
        let split = done.relocated.min(chain.len() - 1);
        if split > 0 {
            e.lines.push(line(
                line_primitive::Type::LineStrip,
                &chain[..=split],
                0.035,
                4.0,
                faded(CHAIN_COLOR),
            ));
        }
        if !done.target && chain.len() - split >= 2 {
            e.lines.push(line(
                line_primitive::Type::LineStrip,
                &chain[split..],
                0.035,
                4.0,
                CHAIN_COLOR,
            ));
        }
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

    /// Checks every frame of an episode: the streamed encoding equals the built messages',
    /// `/scene` holds every object lying on the table and `/gripper` the gripper and the
    /// held object, and every drawn object (cylinder and ring) sits where the world has it.
    struct Check<'a> {
        scene: &'a Scene,
        roles: Vec<Role>,
        tracker: SceneTracker,
        drawer: SceneDrawer,
        held: Option<ObjIdx>,
        n: u32,
        sent: [u32; 2],
        deletions: u32,
        held_frames: u32,
    }

    impl Observer for Check<'_> {
        fn on_event(&mut self, e: &declutter_sim::Event, _: &declutter_sim::Progress) {
            match e.kind {
                declutter_sim::EventKind::Grasp { object } => self.held = Some(object),
                declutter_sim::EventKind::Release { .. } => self.held = None,
                _ => {}
            }
        }

        fn on_step(&mut self, t: f64, world: &TableWorld) {
            self.n += 1;
            let Some(d) =
                self.tracker
                    .frame(t, self.scene, world, &self.roles, self.held, self.n == 1)
            else {
                return;
            };
            self.drawer.draw(&d);
            let (mut scene, mut hand) = (vec![7u8], vec![7u8]);
            self.drawer.encode(&d, &mut scene, &mut hand);
            let msgs = self.drawer.message(&d);
            for (k, (msg, buf)) in msgs.iter().zip([&scene, &hand]).enumerate() {
                let Some(msg) = msg else {
                    assert_eq!(buf.len(), 1, "an absent part encodes nothing");
                    continue;
                };
                self.sent[k] += 1;
                assert_eq!(
                    &buf[1..],
                    msg.encode_to_vec().as_slice(),
                    "frame {}",
                    self.n
                );
                self.deletions += msg.deletions.len() as u32;
                self.check_positions(msg, world);
            }
            if let Some(objects) = &d.objects {
                let lying = self
                    .scene
                    .indices()
                    .filter(|&i| world.alive(i) && Some(i) != self.held)
                    .count();
                assert_eq!(objects.len(), lying);
            }
            if let Some(h) = d.hand {
                assert_eq!(h.held.map(|m| ObjIdx(m.index)), self.held);
                self.held_frames += u32::from(h.held.is_some());
            }
        }
    }

    impl Check<'_> {
        fn check_positions(&self, msg: &SceneUpdate, world: &TableWorld) {
            for e in &msg.entities {
                let Some(id) = e.id.strip_prefix("object/") else {
                    continue;
                };
                let i = self.scene.find(id).expect("drawn object exists");
                let (p, heading) = world.pose(i).expect("drawn object is on the table");
                // The solid's pose, and the heading it is drawn at beyond the body's.
                let (solid, turned) = match &self.scene.object(i).shape {
                    Some(Shape::Box { angle, .. }) => (e.cubes[0].pose.unwrap(), *angle),
                    Some(Shape::Polygon { .. }) => (e.triangles[0].pose.unwrap(), 0.0),
                    _ => (e.cylinders[0].pose.unwrap(), -heading),
                };
                let c = solid.position.unwrap();
                assert!((c.x - p.x).abs() <= REDRAW_TOL && (c.y - p.y).abs() <= REDRAW_TOL);
                let q = solid.orientation.unwrap();
                let drawn = 2.0 * q.z.atan2(q.w);
                let want = heading + turned;
                let off = (drawn - want).rem_euclid(std::f64::consts::TAU);
                assert!(
                    off.min(std::f64::consts::TAU - off) <= 2.0 * REDRAW_TOL,
                    "{id}"
                );
                if let Some(l) = e.lines.first() {
                    let o = l.pose.unwrap().position.unwrap();
                    assert!((o.x - c.x).abs() < 1e-12 && (o.y - c.y).abs() < 1e-12);
                    // Every ring point lies on the object's C-space outline.
                    let outline = world.outline(i);
                    let g = self.scene.gripper_radius();
                    for q in &l.points {
                        let d = outline.signed_distance(Point2::origin(), Point2::new(q.x, q.y));
                        assert!((d - g).abs() < 1e-9, "{id}: {d}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_plan_overlay_fades_what_is_done() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/");
        let scene = Scene::from_path(format!("{dir}paper-fig2.json")).unwrap();
        let plan = PlannerKind::MinRearrange.plan(&scene).unwrap();
        let k = plan.relocations.len();
        assert!(k >= 2);
        // (line points, opaque) of the chain lines (the thick ones).
        let chain = |done| -> Vec<(usize, bool)> {
            let up = plan_update(1.0, &scene, &plan, done);
            up.entities[0].lines[2..]
                .iter()
                .map(|l| (l.points.len(), l.color.unwrap().a == 1.0))
                .collect()
        };
        let done = |relocated, target| PlanDone { relocated, target };
        assert_eq!(chain(done(0, false)), [(k + 1, true)]);
        assert_eq!(chain(done(1, false)), [(2, false), (k, true)]);
        assert_eq!(chain(done(k, false)), [(k + 1, false)]);
        assert_eq!(chain(done(k, true)), [(k + 1, false)]);
        let up = plan_update(1.0, &scene, &plan, done(k, true));
        assert!(up.entities[0].lines[..2]
            .iter()
            .all(|l| l.color.unwrap().a < 0.5));
    }

    #[test]
    fn streamed_frames_equal_built_messages() {
        let scene = Scene::new(generate(&GenParams::ring(3, 9)).unwrap()).unwrap();
        check_frames(&scene, PlannerKind::Baseline, 4);
    }

    #[test]
    fn boxes_and_polygons_are_drawn_turned_as_their_bodies() {
        let mut params = GenParams::paper(2, 9);
        params.shapes = declutter_geom::ShapeFamily::Mixed;
        let scene = Scene::new(generate(&params).unwrap()).unwrap();
        assert!(scene.has_shapes());
        // Pushed boxes and polygons turn as they slide, so /scene flows more often.
        check_frames(&scene, PlannerKind::MinRearrange, 3);
        let drawer = SceneDrawer::new(&scene, true);
        let kinds = |f: fn(&Solid) -> bool| drawer.solids.iter().filter(|s| f(s)).count();
        assert!(kinds(|s| matches!(s, Solid::Box { .. })) > 0);
        assert!(kinds(|s| matches!(s, Solid::Polygon(_))) > 0);
    }

    /// Run `kind`'s plan of `scene`, checking every frame, without and with C-space rings;
    /// fewer than one `/scene` message per `share` `/gripper` messages.
    fn check_frames(scene: &Scene, kind: PlannerKind, share: u32) {
        let plan = kind.plan(scene).unwrap();
        for rings in [false, true] {
            let mut c = Check {
                scene,
                roles: initial_roles(scene, &plan),
                tracker: SceneTracker::new(scene.len()),
                drawer: SceneDrawer::new(scene, rings),
                held: None,
                n: 0,
                sent: [0; 2],
                deletions: 0,
                held_frames: 0,
            };
            let ep = run_episode(scene, &plan, &SimConfig::default(), &mut c);
            assert!(ep.metrics.relocated > 0);
            // Every message clears its topic first; the gripper moves most of the time and
            // the table's objects rarely; nothing is sent while nothing moves.
            let [scene_msgs, hand_msgs] = c.sent;
            assert_eq!(c.deletions, scene_msgs + hand_msgs);
            assert!(hand_msgs > 100 && scene_msgs >= 2 * ep.metrics.relocated as u32);
            assert!(
                scene_msgs < hand_msgs / share,
                "{scene_msgs} /scene, {hand_msgs} /gripper"
            );
            assert!((hand_msgs as u64) < ep.metrics.steps);
            assert!(c.held_frames > 50);
        }
    }
}
