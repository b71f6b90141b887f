//! How physical an episode stayed: the deepest penetration of anything into a wall and the
//! deepest overlap of two bodies, measured after every physics step from the bodies' poses
//! (discs, boxes, polygons and wall boxes, exactly), with which bodies and when.
//!
//! The gripper and a held object are kinematic: Rapier makes no contacts between them and
//! the fixed walls, so only this measurement notices one entering a wall. Pairs of bodies
//! are taken from Rapier's narrow phase (every pair within its prediction distance) and their
//! overlap recomputed from the poses, so the cost is that of the contacts, not of all pairs.
//! Debug builds assert [`WALL_PENETRATION_TOL`] and [`BODY_OVERLAP_TOL`] every step.

use crate::world::{Body, TableWorld};
use declutter_geom::tol::{BODY_OVERLAP_TOL, WALL_PENETRATION_TOL};
use declutter_geom::{ObjIdx, Scene, Side};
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

/// What one step measured: the deepest wall contact and the deepest pair, as bodies, and
/// the gripper's and the held object's own nearest wall (side, depth) for the events.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepDepths {
    pub(crate) wall: Option<(Body, Side, f64)>,
    pub(crate) pair: Option<(Body, Body, f64)>,
    pub(crate) gripper_wall: Option<(Side, f64)>,
    pub(crate) held_wall: Option<(Side, f64)>,
}

/// Measure the world after a step, in one pass over the bodies that can move (`moving`,
/// from `TableWorld::moving_objects`) and one over
/// Rapier's near pairs of which one can (what is at rest was measured when it came to rest); `held` is the object the gripper holds (its touching the gripper is not an
/// overlap). Fills `squeeze` too: how far each object is pressed into something other than
/// the gripper and the held object — another object or a wall — m (0 when into nothing),
/// passed on along chains: an object touching one pressed deeper than `squeezed` counts as
/// pressed that deep too (pushing it would press the chain into the wall). The push limit
/// reads it to stop pressing an object that is squeezed already.
pub(crate) fn measure(
    world: &TableWorld,
    held: Option<ObjIdx>,
    squeezed: f64,
    squeeze: &mut Vec<f64>,
    moving: &[ObjIdx],
) -> StepDepths {
    let walls = world.walls();
    // Objects at rest keep their squeeze (nothing about them changed); the others are
    // measured afresh.
    squeeze.resize(world.len(), 0.0);
    let gripper_wall = walls
        .contact(&world.gripper(), world.gripper_radius())
        .map(|k| (k.side, k.depth));
    let mut wall = gripper_wall.map(|(side, d)| (Body::Gripper, side, d));
    let mut held_wall = None;
    for &i in moving.iter() {
        squeeze[i.index()] = 0.0;
        let contact = if world.is_disc(i) {
            let Some(p) = world.position(i) else { continue };
            walls.contact(&p, world.radius(i))
        } else {
            let Some((p, outline)) = world.placed(i) else {
                continue;
            };
            walls.outline_contact(&p, &outline)
        };
        let Some(k) = contact else {
            continue;
        };
        if Some(i) == held {
            held_wall = Some((k.side, k.depth));
        } else {
            squeeze[i.index()] = k.depth.max(0.0);
        }
        if wall.is_none_or(|w| k.depth > w.2) {
            wall = Some((Body::Object(i), k.side, k.depth));
        }
    }
    let mut pair: Option<(Body, Body, f64)> = None;
    let mut touching: Vec<(usize, usize)> = Vec::new();
    world.for_each_near_pair(moving, |a, b| {
        let grasp =
            |x: Body, y: Body| x == Body::Gripper && held.is_some_and(|h| y == Body::Object(h));
        if grasp(a, b) || grasp(b, a) {
            return;
        }
        let Some(depth) = world.overlap(a, b) else {
            return;
        };
        if pair.is_none_or(|p| depth > p.2) {
            pair = Some((a, b, depth));
        }
        if let (Body::Object(i), Body::Object(j)) = (a, b) {
            if Some(i) != held && Some(j) != held {
                for k in [i, j] {
                    squeeze[k.index()] = squeeze[k.index()].max(depth);
                }
                if depth > 0.0 {
                    touching.push((i.index(), j.index()));
                }
            }
        }
    });
    pass_along(&touching, squeezed, squeeze);
    StepDepths {
        wall,
        pair,
        gripper_wall,
        held_wall,
    }
}

/// Pass a squeeze deeper than `squeezed` along chains of `touching` objects (each pass
/// moves it one link on).
fn pass_along(touching: &[(usize, usize)], squeezed: f64, squeeze: &mut [f64]) {
    for _ in 0..touching.len() {
        let mut changed = false;
        for &(i, j) in touching {
            for (from, to) in [(i, j), (j, i)] {
                if squeeze[from] > squeezed && squeeze[to] < squeeze[from] {
                    squeeze[to] = squeeze[from];
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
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
