//! The scene document (JSON) and its validation.
//!
//! Units are metres. The origin is the table's bottom-left corner (robot side), x to the
//! right, y away from the robot.

use crate::error::{Error, Result};
use crate::grid::SpatialGrid;
use crate::walls::{Aabb, Walls};
use crate::ObjIdx;
use nalgebra::{Point2, Vector2};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt;

/// A side of the rectangular table.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// `y = 0`, the robot side.
    Bottom,
    /// `x = width`.
    Right,
    /// `y = depth`, the far side.
    Top,
    /// `x = 0`.
    Left,
}

impl Side {
    /// All four sides, counter-clockwise from the bottom.
    pub const ALL: [Side; 4] = [Side::Bottom, Side::Right, Side::Top, Side::Left];

    /// Index in [`Side::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The next side counter-clockwise (bottom → right → top → left → bottom).
    pub fn next(self) -> Side {
        Side::ALL[(self.index() + 1) % 4]
    }

    /// The unit normal pointing away from the table.
    pub fn outward_normal(self) -> Vector2<f64> {
        match self {
            Side::Bottom => Vector2::new(0.0, -1.0),
            Side::Right => Vector2::new(1.0, 0.0),
            Side::Top => Vector2::new(0.0, 1.0),
            Side::Left => Vector2::new(-1.0, 0.0),
        }
    }

    /// The angle of [`Side::outward_normal`], in `[0, 2π)`.
    pub fn outward_angle(self) -> f64 {
        match self {
            Side::Bottom => 1.5 * PI,
            Side::Right => 0.0,
            Side::Top => 0.5 * PI,
            Side::Left => PI,
        }
    }

    /// The lowercase name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            Side::Bottom => "bottom",
            Side::Right => "right",
            Side::Top => "top",
            Side::Left => "left",
        }
    }
}

/// Which sides of a table are open (the others are walls): a small set of [`Side`]s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct OpenSides([bool; 4]);

impl OpenSides {
    /// No side open (a crop of a C-space around a disc, say: nothing leaves it).
    pub const NONE: OpenSides = OpenSides([false; 4]);

    /// Only `side` open.
    pub fn only(side: Side) -> OpenSides {
        OpenSides::NONE.with(side)
    }

    /// These sides and `side`.
    #[must_use]
    pub fn with(mut self, side: Side) -> OpenSides {
        self.0[side.index()] = true;
        self
    }

    /// Whether `side` is open.
    pub fn contains(self, side: Side) -> bool {
        self.0[side.index()]
    }

    /// Whether no side is open.
    pub fn is_empty(self) -> bool {
        self == OpenSides::NONE
    }

    /// The open sides, in [`Side::ALL`]'s order.
    pub fn iter(self) -> impl Iterator<Item = Side> {
        Side::ALL.into_iter().filter(move |&s| self.contains(s))
    }
}

impl FromIterator<Side> for OpenSides {
    fn from_iter<I: IntoIterator<Item = Side>>(sides: I) -> OpenSides {
        sides.into_iter().fold(OpenSides::NONE, OpenSides::with)
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The table: a `width` × `depth` rectangle whose `open` sides the gripper can pass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// Extent along x, metres.
    pub width: f64,
    /// Extent along y, metres.
    pub depth: f64,
    /// Sides the gripper can pass; all others are walls.
    pub open: Vec<Side>,
}

/// The gripper: a disc of `radius` that starts and ends at `home`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    /// Physical radius, metres; also the C-space dilation of every object.
    pub radius: f64,
    /// Start and end position, outside the table beyond an open side.
    pub home: [f64; 2],
}

/// One object on the table (a disc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Object {
    /// Unique, non-empty id.
    pub id: String,
    /// Centre, metres.
    pub pos: [f64; 2],
    /// Physical radius, metres.
    pub radius: f64,
    /// Exactly one object is the target.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub target: bool,
}

/// A scene document exactly as stored in JSON. Turn it into a [`Scene`] to use it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneDoc {
    /// Free-form name.
    pub name: String,
    /// The table.
    pub table: Table,
    /// The gripper.
    pub gripper: Gripper,
    /// The objects, the target among them.
    pub objects: Vec<Object>,
    /// How the generator made it (absent for scenes made otherwise): what recordings and
    /// rows report as the scene's seed. Not part of [`SceneDoc::digest`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generated: Option<Generated>,
}

/// How [`generate`](crate::generate) made a scene: its preset, seed and obstacle count. With
/// the table's size and the gripper's radius (in the scene itself) these are the parameters
/// that make it again (`declutter gen` takes no others; diameters and gaps are the preset's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Generated {
    /// The preset.
    pub preset: crate::Preset,
    /// The seed.
    pub seed: u64,
    /// Obstacles (the target not counted).
    pub obstacles: usize,
}

impl SceneDoc {
    /// Pretty JSON with a trailing newline, the form `declutter gen` writes.
    pub fn to_json_pretty(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("scene documents always serialize");
        s.push('\n');
        s
    }

    /// FNV-1a of the scene's pretty JSON without [`SceneDoc::generated`]: the scene, not how
    /// it was made (a generated scene and the same scene written by hand have one digest).
    pub fn digest(&self) -> crate::Digest {
        let doc = SceneDoc {
            generated: None,
            ..self.clone()
        };
        crate::Fnv1a::of(doc.to_json_pretty().as_bytes())
    }
}

/// A validated scene: everything in it satisfies the rules of [`Scene::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    doc: SceneDoc,
    target: ObjIdx,
    open: OpenSides,
}

fn finite(field: impl FnOnce() -> String, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite {
            field: field(),
            value: v,
        })
    }
}

fn positive(field: impl Fn() -> String, v: f64) -> Result<()> {
    finite(&field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Error::NonPositive {
            field: field(),
            value: v,
        })
    }
}

impl Scene {
    /// Parse and validate a scene from JSON text.
    ///
    /// # Errors
    /// [`Error::Json`] for malformed JSON, unknown fields or unknown sides, and every
    /// validation error of [`Scene::new`].
    pub fn from_json(text: &str) -> Result<Scene> {
        // serde_path_to_error names the field a type error is in (`table.width: invalid
        // type: ...`), which serde_json's message alone does not.
        let mut de = serde_json::Deserializer::from_str(text);
        let doc: SceneDoc = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            match path.as_str() {
                "." | "" | "?" => Error::Json(inner.to_string()),
                _ => Error::Json(format!("{path}: {inner}")),
            }
        })?;
        de.end().map_err(|e| Error::Json(e.to_string()))?;
        Scene::new(doc)
    }

    /// Read, parse and validate a scene file.
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable, [`Error::Empty`] if empty, then as [`Scene::from_json`].
    pub fn from_path(path: impl AsRef<std::path::Path>) -> Result<Scene> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: shown.clone(),
            source,
        })?;
        if text.trim().is_empty() {
            return Err(Error::Empty { path: shown });
        }
        Scene::from_json(&text)
    }

    /// Validate a document.
    ///
    /// Rules: finite numbers; table sizes, radii and gripper radius > 0; non-empty unique ids;
    /// exactly one target; every object fully on the table; no two objects overlapping
    /// physically (touching is allowed); at least one open side, none listed twice; `home`
    /// outside the table, beyond an open side, and not inside any object's C-space disc.
    ///
    /// # Errors
    /// The first rule broken, as a one-line [`Error`] naming the field or object.
    pub fn new(doc: SceneDoc) -> Result<Scene> {
        let open = validate_table(&doc.table)?;
        validate_gripper(&doc.gripper)?;
        let target = validate_objects(&doc)?;
        check_overlaps(&doc)?;
        check_home(&doc, open)?;
        Ok(Scene {
            target: ObjIdx(target as u32),
            open,
            doc,
        })
    }

    /// The scene as perceived later: each object at `poses[i]`, objects whose pose is `None`
    /// (relocated, pushed off) left out. Returns the scene and, for each of its objects,
    /// its index in `self`; `None` when the target is gone or `poses` is not one per
    /// object.
    ///
    /// Not validated again: perceived objects may touch, overlap by a contact's
    /// penetration, or hang over an open edge after a push, and the planners accept that.
    pub fn perceived(&self, poses: &[Option<Point2<f64>>]) -> Option<(Scene, Vec<ObjIdx>)> {
        if poses.len() != self.len() || poses[self.target.index()].is_none() {
            return None;
        }
        let mut doc = self.doc.clone();
        let mut kept = Vec::with_capacity(self.len());
        doc.objects = self
            .indices()
            .filter_map(|i| {
                let p = poses[i.index()]?;
                kept.push(i);
                let mut o = self.object(i).clone();
                o.pos = [p.x, p.y];
                Some(o)
            })
            .collect();
        let target = kept.iter().position(|&i| i == self.target)?;
        let scene = Scene {
            doc,
            target: ObjIdx(target as u32),
            open: self.open,
        };
        Some((scene, kept))
    }

    /// The document this scene was built from.
    pub fn doc(&self) -> &SceneDoc {
        &self.doc
    }

    /// The scene's name.
    pub fn name(&self) -> &str {
        &self.doc.name
    }

    /// How the generator made it, if it did.
    pub fn generated(&self) -> Option<Generated> {
        self.doc.generated
    }

    /// Number of objects, the target included.
    pub fn len(&self) -> usize {
        self.doc.objects.len()
    }

    /// Always false: a valid scene has at least its target.
    pub fn is_empty(&self) -> bool {
        self.doc.objects.is_empty()
    }

    /// The target object.
    pub fn target(&self) -> ObjIdx {
        self.target
    }

    /// Object by index.
    ///
    /// # Panics
    /// If `i` is out of range for this scene.
    pub fn object(&self, i: ObjIdx) -> &Object {
        &self.doc.objects[i.index()]
    }

    /// The id string of object `i`.
    pub fn id(&self, i: ObjIdx) -> &str {
        &self.object(i).id
    }

    /// Look an object up by id (linear scan).
    pub fn find(&self, id: &str) -> Option<ObjIdx> {
        self.doc
            .objects
            .iter()
            .position(|o| o.id == id)
            .map(|i| ObjIdx(i as u32))
    }

    /// Centre of object `i`.
    pub fn centre(&self, i: ObjIdx) -> Point2<f64> {
        let p = self.object(i).pos;
        Point2::new(p[0], p[1])
    }

    /// Table width (x extent).
    pub fn width(&self) -> f64 {
        self.doc.table.width
    }

    /// Table depth (y extent).
    pub fn depth(&self) -> f64 {
        self.doc.table.depth
    }

    /// Whether `side` is open.
    pub fn is_open(&self, side: Side) -> bool {
        self.open.contains(side)
    }

    /// The open sides.
    pub fn open_sides(&self) -> OpenSides {
        self.open
    }

    /// The table's rectangle `[0, width] × [0, depth]`.
    pub fn table_box(&self) -> Aabb {
        Aabb::table(self.width(), self.depth())
    }

    /// The physical walls of the closed sides.
    pub fn walls(&self) -> Walls {
        Walls::new(self.width(), self.depth(), self.open)
    }

    /// The gripper's radius (the C-space dilation).
    pub fn gripper_radius(&self) -> f64 {
        self.doc.gripper.radius
    }

    /// The gripper's home.
    pub fn home(&self) -> Point2<f64> {
        Point2::new(self.doc.gripper.home[0], self.doc.gripper.home[1])
    }

    /// Indices of all objects.
    pub fn indices(&self) -> impl Iterator<Item = ObjIdx> + '_ {
        (0..self.len() as u32).map(ObjIdx)
    }
}

/// `table.width`, `table.depth` and `table.open`: the open sides.
fn validate_table(t: &Table) -> Result<OpenSides> {
    positive(|| "table.width".into(), t.width)?;
    positive(|| "table.depth".into(), t.depth)?;
    if t.open.is_empty() {
        return Err(Error::NoOpenSide);
    }
    let mut open = OpenSides::NONE;
    for &s in &t.open {
        if open.contains(s) {
            return Err(Error::DuplicateSide(s.name().into()));
        }
        open = open.with(s);
    }
    Ok(open)
}

/// `gripper.radius` and `gripper.home` are numbers of the right sign.
fn validate_gripper(g: &Gripper) -> Result<()> {
    positive(|| "gripper.radius".into(), g.radius)?;
    finite(|| "gripper.home[0]".into(), g.home[0])?;
    finite(|| "gripper.home[1]".into(), g.home[1])?;

    Ok(())
}

/// Every object's id, numbers and place on the table, and exactly one target: its index.
fn validate_objects(doc: &SceneDoc) -> Result<usize> {
    let t = &doc.table;
    let mut ids: BTreeMap<&str, usize> = BTreeMap::new();
    let mut target: Option<usize> = None;
    for (i, o) in doc.objects.iter().enumerate() {
        if o.id.is_empty() {
            return Err(Error::EmptyId { index: i });
        }
        if let Some(&first) = ids.get(o.id.as_str()) {
            return Err(Error::DuplicateId {
                id: o.id.clone(),
                first,
                second: i,
            });
        }
        ids.insert(&o.id, i);
        let name = |f: &str| format!("objects[{i}].{f} (object '{}')", o.id);
        finite(|| name("pos[0]"), o.pos[0])?;
        finite(|| name("pos[1]"), o.pos[1])?;
        positive(|| name("radius"), o.radius)?;
        let [x, y] = o.pos;
        let slack = crate::tol::TOUCH;
        if x - o.radius < -slack
            || x + o.radius > t.width + slack
            || y - o.radius < -slack
            || y + o.radius > t.depth + slack
        {
            return Err(Error::OffTable {
                id: o.id.clone(),
                x,
                y,
                radius: o.radius,
                width: t.width,
                depth: t.depth,
            });
        }
        if o.target {
            if let Some(f) = target {
                return Err(Error::TwoTargets {
                    first: doc.objects[f].id.clone(),
                    second: o.id.clone(),
                });
            }
            target = Some(i);
        }
    }
    let target = target.ok_or(Error::NoTarget)?;

    Ok(target)
}

/// No two objects overlap physically (found with a grid, so validation stays O(N)).
fn check_overlaps(doc: &SceneDoc) -> Result<()> {
    let centres: Vec<Point2<f64>> = doc
        .objects
        .iter()
        .map(|o| Point2::new(o.pos[0], o.pos[1]))
        .collect();
    let radii: Vec<f64> = doc.objects.iter().map(|o| o.radius).collect();
    let grid = SpatialGrid::new(&centres, &radii);
    let mut worst: Option<(usize, usize)> = None;
    grid.for_each_overlapping_pair(&centres, &radii, 0.0, |i, j| {
        let d = (centres[i] - centres[j]).norm();
        if d < radii[i] + radii[j] - crate::tol::TOUCH {
            let key = (i.min(j), i.max(j));
            if worst.is_none_or(|w| key < w) {
                worst = Some(key);
            }
        }
    });
    if let Some((i, j)) = worst {
        return Err(Error::Overlap {
            a: doc.objects[i].id.clone(),
            b: doc.objects[j].id.clone(),
            distance: (centres[i] - centres[j]).norm(),
            sum: radii[i] + radii[j],
        });
    }

    Ok(())
}

/// `gripper.home` lies outside the table, beyond an open side, clear of every object.
fn check_home(doc: &SceneDoc, open: OpenSides) -> Result<()> {
    let (t, g) = (&doc.table, &doc.gripper);
    let [hx, hy] = g.home;
    if (0.0..=t.width).contains(&hx) && (0.0..=t.depth).contains(&hy) {
        return Err(Error::HomeInsideTable { x: hx, y: hy });
    }
    let home = Point2::new(hx, hy);
    if !Side::ALL
        .iter()
        .any(|&s| open.contains(s) && Aabb::table(t.width, t.depth).is_beyond(s, &home))
    {
        let names: Vec<&str> = t.open.iter().map(|s| s.name()).collect();
        return Err(Error::HomeNotBeyondOpenSide {
            x: hx,
            y: hy,
            open: names.join(", "),
        });
    }
    let walls = Walls::new(t.width, t.depth, open);
    if let Some(c) = walls
        .contact(&home, g.radius)
        .filter(|c| c.depth > crate::tol::TOUCH)
    {
        return Err(Error::HomeInWall {
            x: hx,
            y: hy,
            side: c.side,
            depth: c.depth,
        });
    }
    for o in &doc.objects {
        let c = Point2::new(o.pos[0], o.pos[1]);
        if (home - c).norm() < o.radius + g.radius - crate::tol::TOUCH {
            return Err(Error::HomeInCollision {
                x: hx,
                y: hy,
                id: o.id.clone(),
            });
        }
    }
    Ok(())
}

/// The JSON Schema of the scene format, pretty-printed with a trailing newline
/// (the content of `scenes/scene.schema.json`).
pub fn scene_schema_json() -> String {
    let schema = schemars::schema_for!(SceneDoc);
    let mut s = serde_json::to_string_pretty(&schema).expect("schema serializes");
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn home_inside_a_grown_wall_is_refused_naming_the_wall() {
        let doc = |home: &str| {
            format!(
                r#"{{ "name": "h", "table": {{ "width": 0.3, "depth": 0.3, "open": ["bottom"] }},
                     "gripper": {{ "radius": 0.02, "home": {home} }},
                     "objects": [ {{ "id": "t", "pos": [0.15, 0.2], "radius": 0.01, "target": true }} ] }}"#
            )
        };
        let e = Scene::from_json(&doc("[0.01, -0.01]"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "gripper.home (0.01, -0.01) puts the gripper 5.86 mm into the left wall"
        );
        // Below the wall's end by more than the radius, or clear of its face: valid.
        Scene::from_json(&doc("[0.01, -0.021]")).unwrap();
        Scene::from_json(&doc("[0.02, -0.001]")).unwrap();
    }

    #[test]
    fn a_json_type_error_names_its_field() {
        let text = r#"{ "name": "p", "table": { "width": 0.5, "depth": 0.5, "open": ["bottom"] },
                 "gripper": { "radius": 0.02, "home": [0.25, -0.05] },
                 "objects": [ { "id": "a", "pos": [0.1, "up"], "radius": 0.02 } ] }"#;
        let e = Scene::from_json(text).unwrap_err().to_string();
        assert!(
            e.starts_with("invalid scene JSON: objects[0].pos[1]: invalid type"),
            "{e}"
        );
        let e = Scene::from_json("{} {}").unwrap_err().to_string();
        assert!(
            !e.contains('?') && e.starts_with("invalid scene JSON: "),
            "{e}"
        );
    }

    #[test]
    fn perceived_scenes_drop_gone_objects_and_map_indices_back() {
        let s = Scene::from_json(
            r#"{ "name": "p", "table": { "width": 0.5, "depth": 0.5, "open": ["bottom"] },
                 "gripper": { "radius": 0.02, "home": [0.25, -0.05] },
                 "objects": [ { "id": "a", "pos": [0.1, 0.1], "radius": 0.02 },
                              { "id": "t", "pos": [0.25, 0.25], "radius": 0.02, "target": true },
                              { "id": "b", "pos": [0.4, 0.1], "radius": 0.02 } ] }"#,
        )
        .unwrap();
        let moved = Point2::new(0.3, 0.2);
        let (p, original) = s
            .perceived(&[None, Some(s.centre(ObjIdx(1))), Some(moved)])
            .unwrap();
        assert_eq!(original, [ObjIdx(1), ObjIdx(2)]);
        assert_eq!(p.len(), 2);
        assert_eq!(p.id(p.target()), "t");
        assert_eq!(p.centre(ObjIdx(1)), moved);
        assert_eq!(p.id(ObjIdx(1)), "b");
        // The target gone, or the wrong number of poses: no scene.
        assert!(s.perceived(&[Some(moved), None, Some(moved)]).is_none());
        assert!(s.perceived(&[None]).is_none());
    }

    fn two_discs(x2: f64, r2: f64) -> Result<Scene> {
        Scene::from_json(&format!(
            r#"{{ "name": "touch", "table": {{ "width": 0.5, "depth": 0.5, "open": ["bottom"] }},
                 "gripper": {{ "radius": 0.02, "home": [0.25, -0.05] }},
                 "objects": [ {{ "id": "target", "pos": [0.25, 0.25], "radius": 0.02, "target": true }},
                              {{ "id": "o2", "pos": [{x2}, 0.25], "radius": {r2} }} ] }}"#
        ))
    }

    #[test]
    fn touching_objects_and_edges_are_valid_and_overlaps_name_distinct_numbers() {
        // The decimals touch exactly; in f64 the centre distance is 0.03999999999999998.
        two_discs(0.29, 0.02).expect("touching discs are valid");
        // Touching the table's right edge: 0.47 + 0.03 is 0.5 in decimals.
        two_discs(0.47, 0.03).expect("an object touching the right wall is on the table");
        let edge = Scene::from_json(
            r#"{ "name": "edge", "table": { "width": 0.3, "depth": 0.5, "open": ["bottom"] },
                 "gripper": { "radius": 0.02, "home": [0.15, -0.05] },
                 "objects": [ { "id": "t", "pos": [0.1, 0.25], "radius": 0.02, "target": true },
                              { "id": "w", "pos": [0.27, 0.47], "radius": 0.03 } ] }"#,
        );
        edge.expect("an object touching two walls is on the table");
        // A real overlap is refused, with numbers that differ in print.
        let e = two_discs(0.2899999, 0.02).unwrap_err().to_string();
        assert!(e.contains("overlap physically"), "{e}");
        let nums: Vec<&str> = e
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
            .filter(|t| t.starts_with("0.0"))
            .collect();
        assert!(nums.len() >= 2 && nums[0] != nums[1], "{e}");
    }
}
