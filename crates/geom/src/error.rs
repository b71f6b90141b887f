//! The one error type of `declutter-geom`.

/// Everything that can go wrong while reading, validating or generating a scene.
///
/// Every message is one line and names the file, field or object at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The scene file could not be read.
    #[error("cannot read scene file {path}: {source}")]
    Io {
        /// The path as given.
        path: String,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The scene file is empty (or only whitespace).
    #[error("scene file {path} is empty")]
    Empty {
        /// The path as given.
        path: String,
    },
    /// The JSON is malformed or does not match the scene format.
    #[error("invalid scene JSON: {0}")]
    Json(String),
    /// A number is NaN or infinite.
    #[error("{field} must be a finite number, got {value}")]
    NonFinite {
        /// Path of the offending field, e.g. `objects[2].pos[0]`.
        field: String,
        /// The value found.
        value: f64,
    },
    /// A length that must be positive is not.
    #[error("{field} must be > 0, got {value}")]
    NonPositive {
        /// Path of the offending field.
        field: String,
        /// The value found.
        value: f64,
    },
    /// An object id is empty.
    #[error("objects[{index}].id must not be empty")]
    EmptyId {
        /// Index of the object in `objects`.
        index: usize,
    },
    /// Two objects share an id.
    #[error("duplicate object id '{id}' (objects[{first}] and objects[{second}])")]
    DuplicateId {
        /// The repeated id.
        id: String,
        /// Index of its first occurrence.
        first: usize,
        /// Index of its second occurrence.
        second: usize,
    },
    /// No object has `"target": true`.
    #[error("no object has \"target\": true (exactly one is required)")]
    NoTarget,
    /// More than one object has `"target": true`.
    #[error(
        "objects '{first}' and '{second}' both have \"target\": true (exactly one is required)"
    )]
    TwoTargets {
        /// Id of the first target.
        first: String,
        /// Id of the second target.
        second: String,
    },
    /// An object's physical disc is not fully on the table.
    #[error("object '{id}' at ({x}, {y}) with radius {radius} is not fully on the {width} x {depth} table")]
    OffTable {
        /// The object id.
        id: String,
        /// Centre x.
        x: f64,
        /// Centre y.
        y: f64,
        /// Physical radius.
        radius: f64,
        /// Table width.
        width: f64,
        /// Table depth.
        depth: f64,
    },
    /// Two objects' physical discs overlap.
    #[error("objects '{a}' and '{b}' overlap physically (centre distance {distance} < radii sum {sum}, by more than the contact tolerance {tol} m)", tol = crate::tol::TOUCH)]
    Overlap {
        /// First object id.
        a: String,
        /// Second object id.
        b: String,
        /// Distance between centres.
        distance: f64,
        /// Sum of the physical radii.
        sum: f64,
    },
    /// Two objects overlap physically, one of them not a disc.
    #[error("objects '{a}' and '{b}' overlap physically (by {depth} m, more than the contact tolerance {tol} m)", tol = crate::tol::TOUCH)]
    ShapesOverlap {
        /// First object id.
        a: String,
        /// Second object id.
        b: String,
        /// How deep (the least translation that separates them).
        depth: f64,
    },
    /// A box or polygon reaches off the table.
    #[error("object '{id}' spans ({}, {}) to ({}, {}), not fully on the {width} x {depth} table", lo[0], lo[1], hi[0], hi[1])]
    OutlineOffTable {
        /// The object id.
        id: String,
        /// Its outline's lowest corner.
        lo: [f64; 2],
        /// Its outline's highest corner.
        hi: [f64; 2],
        /// Table width.
        width: f64,
        /// Table depth.
        depth: f64,
    },
    /// A shape's field is invalid.
    #[error("{field} {problem}")]
    BadShape {
        /// Path of the offending field, e.g. `objects[2].shape.polygon.vertices[1] (object 'p')`.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// An object has both `radius` and `shape`.
    #[error("object '{id}' has both \"radius\" and \"shape\" (give one)")]
    RadiusAndShape {
        /// The object id.
        id: String,
    },
    /// An object has neither `radius` nor `shape`.
    #[error("object '{id}' has neither \"radius\" nor \"shape\"")]
    NoShape {
        /// The object id.
        id: String,
    },
    /// `table.open` is empty.
    #[error("table.open is empty: at least one side must be open (bottom, top, left, right)")]
    NoOpenSide,
    /// A side is listed twice in `table.open`.
    #[error("table.open lists side '{0}' twice")]
    DuplicateSide(String),
    /// The gripper's home is on or inside the table.
    #[error("gripper.home ({x}, {y}) is on or inside the table; it must lie outside, beyond an open side")]
    HomeInsideTable {
        /// Home x.
        x: f64,
        /// Home y.
        y: f64,
    },
    /// The gripper's home is outside the table but not beyond any open side.
    #[error("gripper.home ({x}, {y}) is not beyond an open side (open: {open})")]
    HomeNotBeyondOpenSide {
        /// Home x.
        x: f64,
        /// Home y.
        y: f64,
        /// The open sides, comma separated.
        open: String,
    },
    /// The gripper at home would overlap a wall.
    #[error("gripper.home ({x}, {y}) puts the gripper {:.2} mm into the {side} wall", depth * 1e3)]
    HomeInWall {
        /// Home x.
        x: f64,
        /// Home y.
        y: f64,
        /// The wall.
        side: crate::Side,
        /// How deep the gripper disc would reach into it (m).
        depth: f64,
    },
    /// The gripper at home would already touch an object.
    #[error("gripper.home ({x}, {y}) collides with object '{id}' (inside its C-space disc)")]
    HomeInCollision {
        /// Home x.
        x: f64,
        /// Home y.
        y: f64,
        /// The object it collides with.
        id: String,
    },
    /// A parameter of the scene generator is out of range.
    #[error("cannot generate scene: {0}")]
    Generate(String),
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
