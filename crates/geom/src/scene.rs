//! The scene document (JSON) and its validation.
//!
//! Units are metres. The origin is the table's bottom-left corner (robot side), x to the
//! right, y away from the robot.

use crate::error::{Error, Result};
use crate::grid::SpatialGrid;
use crate::shape::{ConvexPolygon, Outline, Shape};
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

/// One object on the table: a disc given by `radius`, or any shape given by `shape`
/// (exactly one of the two).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(extend("oneOf" = [{ "required": ["radius"] }, { "required": ["shape"] }]))]
pub struct Object {
    /// Unique, non-empty id.
    pub id: String,
    /// Centre, metres (a polygon's vertices are relative to it).
    pub pos: [f64; 2],
    /// A disc's physical radius, metres: the shorthand of `"shape": {"disc": {"radius":
    /// r}}`. Give this or `shape`, not both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// The object's shape: a disc, a box or a convex polygon. Give this or `radius`, not
    /// both. Only `declutter validate` takes boxes and polygons so far.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<Shape>,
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
    /// The shape family (`gen --shapes`); absent for discs.
    #[serde(
        default,
        skip_serializing_if = "crate::generate::ShapeFamily::is_discs"
    )]
    pub shapes: crate::generate::ShapeFamily,
}

impl SceneDoc {
    /// Parse a document from JSON text, without validating it.
    ///
    /// # Errors
    /// [`Error::Json`] for malformed JSON, unknown fields or unknown sides, naming the field.
    pub fn from_json(text: &str) -> Result<SceneDoc> {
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
        Ok(doc)
    }

    /// Read and parse a scene file, without validating it.
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable, [`Error::Empty`] if empty, then as
    /// [`SceneDoc::from_json`].
    pub fn from_path(path: impl AsRef<std::path::Path>) -> Result<SceneDoc> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: shown.clone(),
            source,
        })?;
        if text.trim().is_empty() {
            return Err(Error::Empty { path: shown });
        }
        SceneDoc::from_json(&text)
    }

    /// Check every rule of the scene format, shapes of every kind included: the rules of
    /// [`Scene::new`] but for its discs-only restriction. The outlines, one per object.
    ///
    /// # Errors
    /// The first rule broken, as a one-line [`Error`] naming the field or object.
    pub fn validate(&self) -> Result<Vec<Outline>> {
        validate_doc(self).map(|(_, _, outlines)| outlines)
    }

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
    /// Every object's outline, for a scene with boxes or polygons;
    /// `None` for discs alone.
    outlines: Option<std::sync::Arc<[Outline]>>,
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
        Scene::new(SceneDoc::from_json(text)?)
    }

    /// Read, parse and validate a scene file.
    ///
    /// # Errors
    /// [`Error::Io`] if unreadable, [`Error::Empty`] if empty, then as [`Scene::from_json`].
    pub fn from_path(path: impl AsRef<std::path::Path>) -> Result<Scene> {
        Scene::new(SceneDoc::from_path(path)?)
    }

    /// Validate a document.
    ///
    /// Rules: finite numbers; table sizes, radii and gripper radius > 0; non-empty unique ids;
    /// each object a `radius` or a valid `shape` (not both; a polygon convex,
    /// counter-clockwise, non-degenerate); exactly one target; every object fully on the
    /// table; no two objects overlapping physically (touching is allowed, exact tests for
    /// every pair of shapes); at least one open side, none listed twice; `home` outside
    /// the table, beyond an open side, and not inside any object's C-space outline.
    ///
    /// Boxes and polygons are kept with their outlines ([`Scene::outline`];
    /// [`Scene::has_shapes`] tells the simulator and the planners which path to take); what
    /// takes discs only so far (replanning, the disc-only planner
    /// types) refuses such a scene itself. A disc given as `"shape": {"disc": ...}` is kept
    /// in the `radius` shorthand, so both spellings of a scene are one scene (one digest,
    /// one recording).
    ///
    /// # Errors
    /// The first rule broken, as a one-line [`Error`] naming the field or object.
    pub fn new(mut doc: SceneDoc) -> Result<Scene> {
        let (open, target, outlines) = validate_doc(&doc)?;
        let mut all_discs = true;
        for (o, outline) in doc.objects.iter_mut().zip(&outlines) {
            let Outline::Disc(r) = *outline else {
                all_discs = false;
                continue;
            };
            o.radius = Some(r);
            o.shape = None;
        }
        Ok(Scene {
            target: ObjIdx(target as u32),
            open,
            doc,
            outlines: (!all_discs).then(|| outlines.into()),
        })
    }

    /// Whether some object is a box or a polygon.
    pub fn has_shapes(&self) -> bool {
        self.outlines.is_some()
    }

    /// The outline of object `i`: its disc, or its box or polygon.
    ///
    /// # Panics
    /// If `i` is out of range for this scene.
    pub fn outline(&self, i: ObjIdx) -> Outline {
        match &self.outlines {
            Some(all) => all[i.index()].clone(),
            None => Outline::Disc(self.radius(i)),
        }
    }

    /// The scene as perceived later: each object at `poses[i]` (its centre and how far it
    /// has turned since it was placed, rad), objects whose pose is `None` (relocated,
    /// pushed off) left out. A box keeps its size with its angle turned, a polygon's
    /// vertices turn about its centre, a disc ignores the turn. Returns the scene and, for
    /// each of its objects, its index in `self`; `None` when the target is gone or `poses`
    /// is not one per object.
    ///
    /// Not validated again: perceived objects may touch, overlap by a contact's
    /// penetration, or hang over an open edge after a push, and the planners accept that.
    pub fn perceived(&self, poses: &[Option<(Point2<f64>, f64)>]) -> Option<(Scene, Vec<ObjIdx>)> {
        if poses.len() != self.len() || poses[self.target.index()].is_none() {
            return None;
        }
        let mut doc = self.doc.clone();
        let mut kept = Vec::with_capacity(self.len());
        let mut outlines = Vec::new();
        doc.objects = self
            .indices()
            .filter_map(|i| {
                let (p, turn) = poses[i.index()]?;
                kept.push(i);
                let mut o = self.object(i).clone();
                o.pos = [p.x, p.y];
                if let Some(all) = &self.outlines {
                    o.shape = o.shape.map(|s| s.turned(turn));
                    outlines.push(match &o.shape {
                        // From the turned box, so that the outline is the document's.
                        Some(Shape::Box { size, angle }) => {
                            Outline::Convex(ConvexPolygon::rectangle(*size, *angle))
                        }
                        _ => all[i.index()].rotated(turn),
                    });
                }
                Some(o)
            })
            .collect();
        let target = kept.iter().position(|&i| i == self.target)?;
        let outlines = self.outlines.as_ref().map(|_| outlines.into());
        let scene = Scene {
            doc,
            target: ObjIdx(target as u32),
            open: self.open,
            outlines,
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

    /// Radius of disc object `i`; for a box or a polygon, the radius of the smallest disc
    /// round its centre that holds it.
    ///
    /// # Panics
    /// If `i` is out of range for this scene.
    pub fn radius(&self, i: ObjIdx) -> f64 {
        match (self.object(i).radius, &self.outlines) {
            (Some(r), _) => r,
            (None, Some(all)) => all[i.index()].bounding_radius(),
            (None, None) => unreachable!("Scene::new keeps every disc in the radius shorthand"),
        }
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

/// Every rule: the open sides, the target's index and the objects' outlines.
fn validate_doc(doc: &SceneDoc) -> Result<(OpenSides, usize, Vec<Outline>)> {
    let open = validate_table(&doc.table)?;
    validate_gripper(&doc.gripper)?;
    let (target, outlines) = validate_objects(doc)?;
    check_overlaps(doc, &outlines)?;
    check_home(doc, open, &outlines)?;
    Ok((open, target, outlines))
}

/// Every object's id, numbers, shape and place on the table, and exactly one target: its
/// index and the outlines.
fn validate_objects(doc: &SceneDoc) -> Result<(usize, Vec<Outline>)> {
    let mut ids: BTreeMap<&str, usize> = BTreeMap::new();
    let mut target: Option<usize> = None;
    let mut outlines = Vec::with_capacity(doc.objects.len());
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
        let outline = object_outline(o, &name)?;
        check_on_table(&doc.table, o, &outline)?;
        outlines.push(outline);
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

    Ok((target, outlines))
}

/// The outline of `o` from its `radius` or its `shape` (exactly one given); `name` makes a
/// field's path.
fn object_outline(o: &Object, name: &dyn Fn(&str) -> String) -> Result<Outline> {
    match (o.radius, &o.shape) {
        (Some(r), None) => {
            positive(|| name("radius"), r)?;
            Ok(Outline::Disc(r))
        }
        (None, Some(shape)) => Outline::new(shape).map_err(|f| Error::BadShape {
            field: name(&f.field),
            problem: f.problem,
        }),
        (Some(_), Some(_)) => Err(Error::RadiusAndShape { id: o.id.clone() }),
        (None, None) => Err(Error::NoShape { id: o.id.clone() }),
    }
}

/// Object `o` lies on the table within [`crate::tol::TOUCH`].
fn check_on_table(t: &Table, o: &Object, outline: &Outline) -> Result<()> {
    let [x, y] = o.pos;
    let (lo, hi) = outline.extent(Point2::new(x, y));
    let slack = crate::tol::TOUCH;
    if lo.x >= -slack && hi.x <= t.width + slack && lo.y >= -slack && hi.y <= t.depth + slack {
        return Ok(());
    }
    Err(match outline {
        Outline::Disc(radius) => Error::OffTable {
            id: o.id.clone(),
            x,
            y,
            radius: *radius,
            width: t.width,
            depth: t.depth,
        },
        Outline::Convex(_) => Error::OutlineOffTable {
            id: o.id.clone(),
            lo: [lo.x, lo.y],
            hi: [hi.x, hi.y],
            width: t.width,
            depth: t.depth,
        },
    })
}

/// No two objects overlap physically (found with a grid on their bounding discs, so
/// validation stays O(N); each candidate pair tested exactly).
fn check_overlaps(doc: &SceneDoc, outlines: &[Outline]) -> Result<()> {
    let centres: Vec<Point2<f64>> = doc
        .objects
        .iter()
        .map(|o| Point2::new(o.pos[0], o.pos[1]))
        .collect();
    let radii: Vec<f64> = outlines.iter().map(Outline::bounding_radius).collect();
    let grid = SpatialGrid::new(&centres, &radii);
    let mut worst: Option<(usize, usize)> = None;
    grid.for_each_overlapping_pair(&centres, &radii, 0.0, |i, j| {
        let depth = outlines[i].penetration(centres[i], &outlines[j], centres[j]);
        if depth > crate::tol::TOUCH {
            let key = (i.min(j), i.max(j));
            if worst.is_none_or(|w| key < w) {
                worst = Some(key);
            }
        }
    });
    let Some((i, j)) = worst else {
        return Ok(());
    };
    let (a, b) = (doc.objects[i].id.clone(), doc.objects[j].id.clone());
    Err(match (&outlines[i], &outlines[j]) {
        (Outline::Disc(ri), Outline::Disc(rj)) => Error::Overlap {
            a,
            b,
            distance: (centres[i] - centres[j]).norm(),
            sum: ri + rj,
        },
        (oi, oj) => Error::ShapesOverlap {
            a,
            b,
            depth: oi.penetration(centres[i], oj, centres[j]),
        },
    })
}

/// `gripper.home` lies outside the table, beyond an open side, clear of every object.
fn check_home(doc: &SceneDoc, open: OpenSides, outlines: &[Outline]) -> Result<()> {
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
    for (o, outline) in doc.objects.iter().zip(outlines) {
        let c = Point2::new(o.pos[0], o.pos[1]);
        if outline.signed_distance(c, home) < g.radius - crate::tol::TOUCH {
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
            .perceived(&[None, Some((s.centre(ObjIdx(1)), 0.0)), Some((moved, 0.0))])
            .unwrap();
        assert_eq!(original, [ObjIdx(1), ObjIdx(2)]);
        assert_eq!(p.len(), 2);
        assert_eq!(p.id(p.target()), "t");
        assert_eq!(p.centre(ObjIdx(1)), moved);
        assert_eq!(p.id(ObjIdx(1)), "b");
        // The target gone, or the wrong number of poses: no scene.
        assert!(s
            .perceived(&[Some((moved, 0.0)), None, Some((moved, 0.0))])
            .is_none());
        assert!(s.perceived(&[None]).is_none());
    }

    /// A scene of the target and one more object given as JSON (`shape` or `radius`).
    fn with_object(object: &str) -> SceneDoc {
        SceneDoc::from_json(&format!(
            r#"{{ "name": "s", "table": {{ "width": 0.5, "depth": 0.5, "open": ["bottom"] }},
                 "gripper": {{ "radius": 0.02, "home": [0.25, -0.05] }},
                 "objects": [ {{ "id": "t", "pos": [0.25, 0.25], "radius": 0.02, "target": true }},
                              {{ "id": "o", {object} }} ] }}"#
        ))
        .unwrap()
    }

    #[test]
    fn boxes_and_polygons_are_validated_exactly_and_kept_as_outlines() {
        // A thin box at 45° whose corner points at the target: their bounding discs overlap
        // (0.0707 + 0.02 > 0.08 apart), the shapes do not.
        let thin = |x: f64| {
            with_object(&format!(
                r#""pos": [{x}, {x}], "shape": {{ "box": {{ "size": [0.1, 0.004], "angle": 0.7853981633974483 }} }}"#
            ))
        };
        let apart = thin(0.25 + 0.08 / 2f64.sqrt());
        assert_eq!(apart.validate().unwrap().len(), 2);
        let scene = Scene::new(apart).unwrap();
        assert!(scene.has_shapes() && matches!(scene.outline(ObjIdx(1)), Outline::Convex(_)));
        let e = thin(0.25 + 0.06 / 2f64.sqrt())
            .validate()
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("objects 't' and 'o' overlap physically (by 0.0"),
            "{e}"
        );
        // Rotated off the table, and a vertex fault named by its field.
        let off = with_object(
            r#""pos": [0.485, 0.1], "shape": { "box": { "size": [0.04, 0.01], "angle": 0.3 } }"#,
        );
        assert!(off
            .validate()
            .unwrap_err()
            .to_string()
            .contains("not fully on the 0.5 x 0.5 table"));
        let bad = with_object(
            r#""pos": [0.1, 0.1], "shape": { "polygon": { "vertices": [[0, 0], [0.01, 0], [0.02, 0]] } }"#,
        );
        assert_eq!(
            bad.validate().unwrap_err().to_string(),
            "objects[1].shape.polygon.vertices[1] (object 'o') lies on the line of its neighbours (leave it out)"
        );
        let both = with_object(
            r#""pos": [0.1, 0.1], "radius": 0.01, "shape": { "disc": { "radius": 0.01 } }"#,
        );
        assert_eq!(
            both.validate().unwrap_err().to_string(),
            r#"object 'o' has both "radius" and "shape" (give one)"#
        );
        let none = with_object(r#""pos": [0.1, 0.1]"#);
        assert_eq!(
            none.validate().unwrap_err().to_string(),
            r#"object 'o' has neither "radius" nor "shape""#
        );
        // Home 0.01 below a box's bottom face, within the gripper's 0.02: inside its
        // C-space; 0.03 below it, clear.
        let mut low =
            with_object(r#""pos": [0.25, 0.015], "shape": { "box": { "size": [0.1, 0.03] } }"#);
        low.gripper.home = [0.29, -0.01];
        assert!(low
            .validate()
            .unwrap_err()
            .to_string()
            .contains("collides with object 'o'"));
        low.gripper.home = [0.29, -0.03];
        low.validate().unwrap();
    }

    #[test]
    fn a_disc_given_as_a_shape_is_the_radius_shorthand() {
        let shape = Scene::new(with_object(
            r#""pos": [0.1, 0.1], "shape": { "disc": { "radius": 0.03 } }"#,
        ))
        .unwrap();
        let radius = Scene::new(with_object(r#""pos": [0.1, 0.1], "radius": 0.03"#)).unwrap();
        assert_eq!(shape, radius);
        assert_eq!(shape.doc().digest(), radius.doc().digest());
        assert_eq!(shape.radius(ObjIdx(1)), 0.03);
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
