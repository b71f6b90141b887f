//! The numeric tolerances of the geometry, in one place (as spade keeps its own in `math.rs`).
//!
//! Every comparison that is not exact names one of these. Lengths are metres; the relative
//! ones are multiplied by the scale stated on each.

/// Scene validation's contact tolerance (m): two objects that overlap by at most this touch
/// (allowed), an object may overhang the table's edge (or press into a wall) by at most
/// this, and `home` may reach this far into a C-space disc. Decimal inputs that touch
/// exactly differ in f64 by ~1e-17 m; perception rounds to far more than 1 nm.
pub const TOUCH: f64 = 1e-9;

/// Below this a path grazes rather than enters a C-space disc: paths that run tangent to a
/// disc or along its boundary touch it; they enter it only when they come closer than
/// `radius - INTERIOR_TOL` to its centre.
pub const INTERIOR_TOL: f64 = 1e-9;

/// How much deeper than [`INTERIOR_TOL`] (m) a point of one C-space circle must lie inside
/// another disc for the router to drop, before checking its segment, a tangent that
/// arrives there: any segment ending that deep has entered the disc, so the exact check
/// would reject it too (the margin covers the rounding of the arrival angle).
pub const COVERED_MARGIN: f64 = 1e-9;

/// Where circles meet within rounding of tangency, the boundary loops can come out
/// inconsistent (a free component with no outer loop); [`crate::reachability`] then decides
/// on the discs shrunk by this times the table's larger side (at least 1 mm), which
/// separates the tangencies cleanly and agrees with the paths' grazing rule
/// ([`INTERIOR_TOL`]: a path touching a disc does not enter it).
pub const TANGENCY_SHRINK_REL: f64 = 1e-12;

/// A point this close (m) to a line, boundary or another point is on it: the table's
/// rectangle and open half-planes, a grown wall box's faces.
pub const ON_BOUNDARY: f64 = 1e-12;

/// Angles (rad) and segment parameters closer than this to an interval's end are at the
/// end: an arc must run strictly inside `(a0 + ANGLE_EPS, a0 + sweep − ANGLE_EPS)` to
/// count as crossing something; shorter arcs are drawn as points.
pub const ANGLE_EPS: f64 = 1e-12;

/// Relative tolerance of a cross product: `|u × v| ≤ CROSS_REL · |u| |v|` (times the scale
/// given where it is used) counts as parallel, so neither side of a line.
pub const CROSS_REL: f64 = 1e-12;

/// Slack (rad) added to the upper bound on a free sweep round a disc, so that an arc that
/// ends exactly where the bound does is still generated (it is checked exactly later).
pub const SWEEP_SLACK: f64 = 1e-9;

/// A direction component below this is zero (a segment parallel to an axis).
pub const ZERO_DIR: f64 = 1e-300;

/// Consecutive polyline points closer than this (m) are the same point.
pub const SAME_POINT: f64 = 1e-15;

/// Slack (m) added to the router's first bound on the path length, so that a bound of
/// zero (start on the goal) still admits the path.
pub const ROUTE_BOUND_SLACK: f64 = 1e-3;

/// How far (m) two grown discs must overlap, and keep off the goal's circle, for the
/// clearance ladder's enclosure proof (`route/enclosure.rs`) to count the edge between them
/// as closed: the µm past tangency from which reachability decides exactly, so the proof
/// and the rung's reachability agree.
pub const ENCLOSURE_MARGIN: f64 = 1e-6;

/// How far (m) the straight way from a replay's seed to the next object's circle must keep
/// off every other kept disc (and inside the free box) for it to prove the object reachable
/// without a crop (`reach/seeded.rs`): well past the rounding of a gap (~1e-17 m), and far
/// more than the nudge that puts the next seed just inside the circle (~1e-11 m).
pub const STRAIGHT_TOUCH_MARGIN: f64 = 1e-9;

/// Smallest extent (m) of a spatial grid and of its cells, and of a reachability ray
/// bucket: a scene whose objects all share one point still gets a valid grid.
pub const MIN_EXTENT: f64 = 1e-9;

/// Smallest height (m) of a hole-joining ray bucket in the reachability boundary.
pub const MIN_BUCKET: f64 = 1e-12;

/// How deep (m) anything — the gripper, a held object, an object pushed by them — may reach
/// into a wall in the simulator. The routes keep the gripper and a held object out of the
/// walls exactly; what is left is the physics engine's contact slop against the walls.
pub const WALL_PENETRATION_TOL: f64 = 1e-3;

/// How deep (m) two bodies (the gripper, a held object and the objects) may overlap in the
/// simulator, pushes included: a kinematic gripper meets no resistance, so the executor
/// limits how far it presses into what it touches to keep below this.
pub const BODY_OVERLAP_TOL: f64 = 3e-3;

/// The least dilation (m) of a carried polygon's C-obstacle against a kept polygon (their
/// Minkowski sum, a sharp polygon): the routes turn on circles, so a sharp corner is given
/// this radius — conservative by as much.
pub const CARRY_ROUNDING: f64 = 1e-6;
