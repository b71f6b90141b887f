//! How physical an episode stayed: the deepest penetration of anything into a wall and the
//! deepest overlap of two bodies, measured after every physics step from the bodies' poses
//! (discs and wall boxes, exactly), with which bodies and when.
//!
//! The gripper and a held object are kinematic: Rapier makes no contacts between them and
//! the fixed walls, so only this measurement notices one entering a wall. Pairs of bodies
//! are taken from Rapier's narrow phase (every pair within its prediction distance) and their
//! overlap recomputed from the poses, so the cost is that of the contacts, not of all pairs.
//! Debug builds assert [`WALL_PENETRATION_TOL`] and [`BODY_OVERLAP_TOL`] every step.

use crate::world::{Body, TableWorld};
use declutter_geom::tol::{BODY_OVERLAP_TOL, WALL_PENETRATION_TOL};
use declutter_geom::{Scene, Side};
use serde::Serialize;
use std::fmt;

/// The deepest penetration of some kind seen so far: how deep (m), between which two
/// bodies, when (simulated s).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Depth {
    /// How far the two overlap, m (negative: the smallest gap seen).
    pub depth: f64,
    /// Simulated time of the deepest step, s.
    pub t: f64,
    /// The first body: `gripper` or an object's id.
    pub a: String,
    /// The second body: an object's id, or `wall:<side>`.
    pub b: String,
}

impl fmt::Display for Depth {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:.2} mm ({} / {} at {:.2} s)",
            self.depth * 1e3,
            self.a,
            self.b,
            self.t
        )
    }
}

/// The maxima of an episode (each `None` when nothing came within reach of a wall or of
/// another body).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Penetrations {
    /// Deepest reach of the gripper, a held object or any object into a wall.
    pub wall: Option<Depth>,
    /// Deepest overlap of two bodies (the gripper and the object it holds excepted: they
    /// touch by design).
    pub bodies: Option<Depth>,
}

impl Penetrations {
    /// Whether both maxima are within the named tolerances.
    pub fn within_tolerances(&self) -> bool {
        self.wall
            .as_ref()
            .is_none_or(|d| d.depth <= WALL_PENETRATION_TOL)
            && self
                .bodies
                .as_ref()
                .is_none_or(|d| d.depth <= BODY_OVERLAP_TOL)
    }
}

/// What one step measured: the deepest wall contact and the deepest pair, as bodies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepDepths {
    pub(crate) wall: Option<(Body, Side, f64)>,
    pub(crate) pair: Option<(Body, Body, f64)>,
}

/// How far each object is pressed into something other than the gripper and the object
/// it holds — another object or a wall — m (0 when into nothing), and passed on along
/// chains: an object touching one pressed deeper than `squeezed` counts as pressed that
/// deep too (pushing it would press the chain into the wall). What the push limit reads to
/// stop pressing an object that is squeezed already.
pub(crate) fn squeeze(
    world: &TableWorld,
    held: Option<declutter_geom::ObjIdx>,
    squeezed: f64,
    out: &mut Vec<f64>,
) {
    out.clear();
    out.resize(world.len(), 0.0);
    let walls = world.walls();
    for i in (0..world.len() as u32).map(declutter_geom::ObjIdx) {
        if let (Some(p), false) = (world.position(i), Some(i) == held) {
            if let Some(k) = walls.contact(&p, world.radius(i)) {
                out[i.index()] = k.depth.max(0.0);
            }
        }
    }
    let mut touching: Vec<(usize, usize)> = Vec::new();
    world.for_each_near_pair(|a, b| {
        let (Body::Object(i), Body::Object(j)) = (a, b) else {
            return;
        };
        if Some(i) == held || Some(j) == held {
            return;
        }
        if let (Some((pa, ra)), Some((pb, rb))) = (world.disc_of(a), world.disc_of(b)) {
            let depth = ra + rb - (pa - pb).norm();
            for k in [i, j] {
                out[k.index()] = out[k.index()].max(depth);
            }
            if depth > 0.0 {
                touching.push((i.index(), j.index()));
            }
        }
    });
    // Along chains of touching objects (each pass moves the squeeze one link on).
    for _ in 0..touching.len() {
        let mut changed = false;
        for &(i, j) in &touching {
            for (from, to) in [(i, j), (j, i)] {
                if out[from] > squeezed && out[to] < out[from] {
                    out[to] = out[from];
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
}

/// Measure the world after a step; `held` is the object the gripper holds (its touching the
/// gripper is not an overlap).
pub(crate) fn measure(world: &TableWorld, held: Option<declutter_geom::ObjIdx>) -> StepDepths {
    let walls = world.walls();
    let mut wall: Option<(Body, Side, f64)> = None;
    let mut consider = |b: Body, c: nalgebra::Point2<f64>, r: f64| {
        if let Some(k) = walls.contact(&c, r) {
            if wall.is_none_or(|w| k.depth > w.2) {
                wall = Some((b, k.side, k.depth));
            }
        }
    };
    consider(Body::Gripper, world.gripper(), world.gripper_radius());
    for i in (0..world.len() as u32).map(declutter_geom::ObjIdx) {
        if let Some(p) = world.position(i) {
            consider(Body::Object(i), p, world.radius(i));
        }
    }
    let mut pair: Option<(Body, Body, f64)> = None;
    world.for_each_near_pair(|a, b| {
        let grasp =
            |x: Body, y: Body| x == Body::Gripper && held.is_some_and(|h| y == Body::Object(h));
        if grasp(a, b) || grasp(b, a) {
            return;
        }
        let (Some((pa, ra)), Some((pb, rb))) = (world.disc_of(a), world.disc_of(b)) else {
            return;
        };
        let depth = ra + rb - (pa - pb).norm();
        if pair.is_none_or(|p| depth > p.2) {
            pair = Some((a, b, depth));
        }
    });
    StepDepths { wall, pair }
}

/// The running maxima of an episode, in bodies; [`Maxima::named`] resolves the ids.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Maxima {
    wall: Option<(Body, Side, f64, f64)>,
    pair: Option<(Body, Body, f64, f64)>,
}

impl Maxima {
    /// Fold in the step measured at time `t`.
    pub(crate) fn add(&mut self, t: f64, s: StepDepths) {
        if let Some((b, side, d)) = s.wall {
            if self.wall.is_none_or(|w| d > w.2) {
                self.wall = Some((b, side, d, t));
            }
        }
        if let Some((a, b, d)) = s.pair {
            if self.pair.is_none_or(|p| d > p.2) {
                self.pair = Some((a, b, d, t));
            }
        }
    }

    /// The maxima with body names from `scene`.
    pub(crate) fn named(&self, scene: &Scene) -> Penetrations {
        Penetrations {
            wall: self.wall.map(|(b, side, depth, t)| Depth {
                depth,
                t,
                a: b.name(scene),
                b: format!("wall:{side}"),
            }),
            bodies: self.pair.map(|(a, b, depth, t)| {
                // Name the gripper first, then objects in index order.
                let (a, b) = if b < a { (b, a) } else { (a, b) };
                Depth {
                    depth,
                    t,
                    a: a.name(scene),
                    b: b.name(scene),
                }
            }),
        }
    }
}

/// Panic (debug builds) when a step breaks a named tolerance, naming the bodies.
#[cfg(debug_assertions)]
pub(crate) fn assert_within(scene: &Scene, t: f64, s: &StepDepths) {
    if let Some((b, side, d)) = s.wall {
        assert!(
            d <= WALL_PENETRATION_TOL,
            "{} {:.3} mm into the {side} wall at t = {t:.3} s (tolerance {} mm)",
            b.name(scene),
            d * 1e3,
            WALL_PENETRATION_TOL * 1e3
        );
    }
    if let Some((a, b, d)) = s.pair {
        assert!(
            d <= BODY_OVERLAP_TOL,
            "{} and {} overlap by {:.3} mm at t = {t:.3} s (tolerance {} mm)",
            a.name(scene),
            b.name(scene),
            d * 1e3,
            BODY_OVERLAP_TOL * 1e3
        );
    }
}
