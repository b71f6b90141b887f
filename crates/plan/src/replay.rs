//! Replaying relocations in order with exact reachability, a step at a time on small
//! crops: [`Plan::check`](crate::Plan::check)'s analysis, min-rearrange's decision whether a
//! chain frees the target, and the ground its repair works on.
//!
//! Each step is first decided through the hole the step before left, from a free point
//! known reachable (the *seed*: beside the first object where the planner's whole-table
//! reachability touches it, or where the path first touches it; then where each step was
//! touched): a straight way from the seed onto the object, clear of every
//! kept disc, proves it reachable ([`touch_straight`]: a few segment tests), else a closed
//! crop round the object and the seed does ([`touch_from`]). Where neither proves anything
//! the step is decided on the smallest crop of the table that does
//! ([`reachable_by_crops`](declutter_geom::internals::reachable_by_crops)), exact every way.

use crate::plan::{reachable_now, Check};
use declutter_geom::internals::{touch_from, touch_straight, DiscIndex};
use declutter_geom::{CSpace, ObjIdx, Removed};
use nalgebra::Point2;

/// A replay of relocations on one C-space, removing each in turn: see [`Plan::check`].
pub(crate) struct Replay<'a> {
    cs: &'a CSpace,
    index: DiscIndex<'a>,
    removed: Removed,
    /// A free point known reachable with `removed` gone: where the last step was touched.
    seed: Option<Seed>,
}

/// A free point known reachable with a replay's removals, and a point a straight way on
/// from it may pass ([`touch_straight`]): the centre of the object it was touched beside
/// (removed since: the hole it left), or where the path touches the first object.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Seed {
    /// The point.
    pub(crate) at: Point2<f64>,
    /// The point a way on may pass, if any.
    via: Option<Point2<f64>>,
}

impl Seed {
    /// A seed at free point `at`, touched beside no object in particular.
    pub(crate) fn at(at: Point2<f64>) -> Seed {
        Seed { at, via: None }
    }
}

impl<'a> Replay<'a> {
    /// A replay of `cs` with nothing removed, seeded where `path` first touches `first`
    /// (the first relocation, or the target): if the path reaches it without entering any
    /// other disc or a wall, that point is reachable.
    pub(crate) fn new(cs: &'a CSpace, path: &[Point2<f64>], first: Option<ObjIdx>) -> Self {
        let mut replay = Replay::seeded(cs, None);
        let first = first.unwrap_or(cs.target());
        replay.seed = first_touch(cs, &replay.index, path, first);
        replay
    }

    /// A replay of `cs` with nothing removed, seeded at `seed` (a free point known
    /// reachable), if any.
    pub(crate) fn seeded(cs: &'a CSpace, seed: Option<Seed>) -> Self {
        Replay {
            cs,
            index: cs.index(),
            removed: Removed::with_capacity(cs.len()),
            seed,
        }
    }

    /// A reachable point beside disc `d` now (just inside its circle), found through the
    /// hole the last step left when a straight way from the seed ([`touch_straight`]) or
    /// the crop round `d` and the seed ([`touch_from`]) proves it; `None` when neither does
    /// (`d` may still be reachable another way).
    pub(crate) fn touch(&self, d: ObjIdx) -> Option<Seed> {
        let disc = self.cs.disc(d);
        let seed = self
            .seed
            .filter(|s| (s.at - disc.c).norm() <= SEED_REACH * disc.r)?;
        let (cs, index, removed) = (self.cs, &self.index, &self.removed);
        // Straight on, else by way of the hole the object before left.
        let by_hole = seed.via.map(|v| [seed.at, v]);
        let at = touch_straight(cs, index, removed, d, &[seed.at])
            .or_else(|| touch_straight(cs, index, removed, d, &by_hole?))
            .or_else(|| touch_from(cs, index, removed, d, seed.at))?;
        Some(Seed {
            at,
            via: Some(disc.c),
        })
    }

    /// Whether disc `d` can be touched now: through the hole the last step left when
    /// [`Replay::touch`] proves so (the seed moves to `d`), else on crops
    /// ([`reachable_by_crops`](declutter_geom::internals::reachable_by_crops)).
    pub(crate) fn reachable(&mut self, d: ObjIdx) -> bool {
        if let Some(touch) = self.touch(d) {
            self.seed = Some(touch);
            return true;
        }
        reachable_now(self.cs, &self.index, &self.removed, d)
    }

    /// Take disc `d` away.
    pub(crate) fn remove(&mut self, d: ObjIdx) {
        self.removed.insert(d);
    }

    /// Put disc `d` back (undo [`Replay::remove`] of a disc that did not help).
    pub(crate) fn restore(&mut self, d: ObjIdx) {
        self.removed.remove(d);
    }

    /// Move the seed to `seed`, reachable with the current removals.
    pub(crate) fn reseed(&mut self, seed: Seed) {
        self.seed = Some(seed);
    }

    /// The seed: a free point known reachable with the current removals, if any.
    pub(crate) fn seed(&self) -> Option<Seed> {
        self.seed
    }

    /// The removed flags.
    pub(crate) fn removed(&self) -> &Removed {
        &self.removed
    }

    /// Whether disc `d` is removed.
    pub(crate) fn is_removed(&self, d: ObjIdx) -> bool {
        self.removed.contains(d)
    }

    /// The C-space replayed.
    pub(crate) fn cspace(&self) -> &'a CSpace {
        self.cs
    }

    /// The C-space's index.
    pub(crate) fn index(&self) -> &DiscIndex<'a> {
        &self.index
    }

    /// Replay `relocations` in order, then the target: the whole [`Check`].
    pub(crate) fn check(mut self, relocations: &[ObjIdx]) -> Check {
        let mut unreachable_steps = Vec::new();
        for (k, &o) in relocations.iter().enumerate() {
            if !self.reachable(o) {
                unreachable_steps.push(k);
            }
            self.remove(o);
        }
        let target_reachable = self.reachable(self.cs.target());
        Check {
            unreachable_steps,
            target_reachable,
        }
    }
}

/// How far (in the object's C-space radii) a seed may lie from the next object for the
/// replay to try the hole between them: a neighbour's touch point is within about three.
const SEED_REACH: f64 = 4.0;

/// How far back along the path from where it first touches the disc (relative to the
/// disc's radius) [`first_touch`] takes its point: strictly inside the free space, even
/// where the touch is a corner between two circles.
const SEED_BACKOFF: f64 = 0.05;

/// A point of `path` just before it first touches disc `d`, if it gets there without
/// entering any other kept disc or crossing a wall: a reachable free point beside `d`, the
/// way on to `d` being where the path touches it.
fn first_touch(cs: &CSpace, index: &DiscIndex, path: &[Point2<f64>], d: ObjIdx) -> Option<Seed> {
    let mut walked = 0.0;
    for (k, w) in path.windows(2).enumerate() {
        if cs.crosses_wall(&w[0], &w[1]).is_some() {
            return None;
        }
        let length = (w[1] - w[0]).norm();
        if let Some(&(t, hit)) = index.segment_hits(&w[0], &w[1], &Removed::NONE).first() {
            let at = walked + t * length;
            let back = (SEED_BACKOFF * cs.disc(d).r).min(0.5 * at);
            return (hit == d && back > 0.0).then(|| Seed {
                at: point_at(&path[..=k + 1], at - back),
                via: Some(point_at(&path[..=k + 1], at)),
            });
        }
        walked += length;
    }
    None
}

/// The point `s` along polyline `path` (its end if `s` is beyond).
fn point_at(path: &[Point2<f64>], mut s: f64) -> Point2<f64> {
    for w in path.windows(2) {
        let length = (w[1] - w[0]).norm();
        if s <= length && length > 0.0 {
            return w[0] + (w[1] - w[0]) * (s / length);
        }
        s -= length;
    }
    *path.last().expect("a path has points")
}
