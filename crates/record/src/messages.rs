//! Building Foxglove well-known messages from declutter's scene, plan and world.

use declutter_geom::{DelaunayGraph, Scene, Side};
use declutter_plan::Plan;
use declutter_sim::TableWorld;
use foxglove::messages::{
    line_primitive, scene_entity_deletion, Color, CubePrimitive, CylinderPrimitive, LinePrimitive,
    Point3, Pose, Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, Timestamp, Vector3,
};
use nalgebra::Point2;

/// The frame every entity is drawn in (x right, y away from the robot, z up).
pub const FRAME: &str = "table";

/// What an object is, for its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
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

/// What the viewer last received: per object position, heading and role (`None` when
/// gone), and the gripper's position.
#[derive(Debug, Clone, PartialEq)]
pub struct Published {
    objects: Vec<Option<(Point2<f64>, f64, Role)>>,
    gripper: Option<Point2<f64>>,
}

impl Published {
    /// Nothing published yet, for `n` objects.
    pub fn new(n: usize) -> Published {
        Published {
            objects: vec![None; n],
            gripper: None,
        }
    }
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
        let (c, sx, sy) = match s {
            Side::Bottom => (Point2::new(w / 2.0, -0.025), w + 0.1, 0.05),
            Side::Top => (Point2::new(w / 2.0, d + 0.025), w + 0.1, 0.05),
            Side::Left => (Point2::new(-0.025, d / 2.0), 0.05, d + 0.1),
            Side::Right => (Point2::new(w + 0.025, d / 2.0), 0.05, d + 0.1),
        };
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

/// A `/scene` update at time `t`. A keyframe (`published` is reset) clears everything and
/// draws the table, the walls, every object on the table (flat cylinders coloured by role),
/// the gripper and optionally the C-space rings. Other updates carry only what changed since
/// `published`: the gripper, objects that moved (by more than 1 µm or 1 µrad) or changed role,
/// and deletions of objects that left the table; `None` when nothing changed (the gripper
/// dwelling). Entities persist in the viewer until replaced, so replaying the updates in order
/// reproduces the world at every frame.
pub fn scene_update(
    t: f64,
    scene: &Scene,
    world: &TableWorld,
    roles: &[Role],
    cspace_rings: bool,
    keyframe: bool,
    published: &mut Published,
) -> Option<SceneUpdate> {
    let mut up = SceneUpdate::default();
    if keyframe {
        up.deletions.push(delete_all(t));
        up.entities.push(static_entity(t, scene));
        *published = Published::new(published.objects.len());
    }
    let g = scene.gripper_radius();
    for i in scene.indices() {
        let k = i.index();
        let id = || format!("object/{}", scene.id(i));
        match world.pose(i) {
            None => {
                if published.objects[k].take().is_some() && !keyframe {
                    up.deletions.push(SceneEntityDeletion {
                        timestamp: Some(stamp(t)),
                        r#type: scene_entity_deletion::Type::MatchingId as i32,
                        id: id(),
                    });
                }
            }
            Some((p, a)) => {
                let role = roles[k];
                let same = published.objects[k].is_some_and(|(q, b, r)| {
                    (q - p).norm() <= 1e-6 && (b - a).abs() <= 1e-6 && r == role
                });
                if same {
                    continue;
                }
                published.objects[k] = Some((p, a, role));
                let r = world.radius(i);
                let mut e = entity(t, id());
                e.cylinders.push(disc(p, a, r, 0.02, role.color()));
                if cspace_rings {
                    e.lines.push(line(
                        line_primitive::Type::LineLoop,
                        &ring(p, r + g),
                        0.001,
                        1.0,
                        Color {
                            r: 0.3,
                            g: 0.3,
                            b: 0.8,
                            a: 0.5,
                        },
                    ));
                }
                up.entities.push(e);
            }
        }
    }
    let gp = world.gripper();
    if keyframe || published.gripper.is_none_or(|q| (q - gp).norm() > 1e-6) {
        published.gripper = Some(gp);
        let mut grip = entity(t, "gripper".into());
        grip.cylinders.push(disc(
            gp,
            0.0,
            g,
            0.04,
            Color {
                r: 0.2,
                g: 0.35,
                b: 0.9,
                a: 0.8,
            },
        ));
        up.entities.push(grip);
    }
    (!up.entities.is_empty() || !up.deletions.is_empty()).then_some(up)
}

/// What `/plan` shows: the planned path as a line strip and, for min-rearrange, the
/// Voronoi/Delaunay graph of the centroids with the chosen chain P* highlighted (Fig. 2).
pub fn plan_update(t: f64, scene: &Scene, plan: &Plan) -> SceneUpdate {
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
    if plan.planner == "min-rearrange" {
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
pub fn initial_roles(scene: &Scene, plan: &Plan) -> Vec<Role> {
    let mut roles = vec![Role::Kept; scene.len()];
    for &o in &plan.relocations {
        roles[o.index()] = Role::ToRelocate;
    }
    roles[scene.target().index()] = Role::Target;
    roles
}
