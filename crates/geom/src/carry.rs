//! The geometry of carrying an object out, shared by the planners' predictions and the
//! simulator's routed executor: the obstacles of the translating gripper–object pair
//! ([`pair_discs`]) and the short first leg that backs the pair out of contact
//! ([`extraction`]).

use crate::cspace::Disc;
use nalgebra::Vector2;

/// The obstacles of a gripper translating while it holds an object at `offset` from its
/// centre (a carried pair), as discs for the gripper's centre: each of `objects` (discs of
/// the objects' own radii) grown by `gripper` round its centre, followed — when `held`
/// (the held object's radius) is given — by each grown by `held` round its centre minus
/// `offset`, so object `i`'s shifted copy is disc `objects.len() + i`. The gripper's centre
/// is free of both exactly when neither the gripper nor the held object overlaps an object.
pub fn pair_discs(
    objects: &[Disc],
    offset: Vector2<f64>,
    gripper: f64,
    held: Option<f64>,
) -> Vec<Disc> {
    let grown = |d: &Disc, by: f64, shift: Vector2<f64>| Disc {
        c: d.c - shift,
        r: d.r + by,
    };
    let mut discs: Vec<Disc> = objects
        .iter()
        .map(|d| grown(d, gripper, Vector2::zeros()))
        .collect();
    if let Some(h) = held {
        discs.extend(objects.iter().map(|d| grown(d, h, offset)));
    }
    discs
}

/// How far (m) the gripper and the object it just grasped are first translated together,
/// away from the objects they touch, before the carry-out proper.
pub const EXTRACT: f64 = 0.005;

/// Objects closer than this (m) to the grasped object or the gripper count as touching
/// for the extraction direction.
pub const TOUCHING: f64 = 0.005;

/// The unit direction straight away from every one of the outward `normals` (their sum,
/// normalised), every touched object falling behind it so the move slides along none of
/// them; `None` when there are none, they cancel out, or no such direction is their sum.
pub fn away_from(normals: &[Vector2<f64>]) -> Option<Vector2<f64>> {
    let away: Vector2<f64> = normals.iter().sum();
    if normals.is_empty() || away.norm() < f64::EPSILON {
        return None;
    }
    let u = away.normalize();
    normals.iter().all(|n| n.dot(&u) > 0.0).then_some(u)
}

/// The first leg of a carry-out: a short translation ([`EXTRACT`]) of the `gripper`
/// holding the `held` object straight away from every one of `others` (the objects still
/// on the table, discs of their own radii) that either of them touches, so the object does
/// not drag its neighbours along as it leaves the packing. `None` when nothing is touched,
/// no direction separates from all of them, or the translation would hit something.
pub fn extraction(others: &[Disc], gripper: Disc, held: Disc) -> Option<Vector2<f64>> {
    let (g, rg, c, ro) = (gripper.c, gripper.r, held.c, held.r);
    let mut normals = Vec::new();
    for d in others {
        let (p, r) = (d.c, d.r);
        for (q, rq) in [(c, ro), (g, rg)] {
            let v = q - p;
            if v.norm() - r - rq < TOUCHING && v.norm() > 0.0 {
                normals.push(v.normalize());
            }
        }
    }
    let step = away_from(&normals)? * EXTRACT;
    let clear = others.iter().all(|d| {
        let (p, r) = (d.c, d.r);
        (c + step - p).norm() >= ro + r && (g + step - p).norm() >= rg + r
            || ((c - p).norm() < (c + step - p).norm() && (g - p).norm() < (g + step - p).norm())
    });
    clear.then_some(step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    #[test]
    fn a_pair_disc_holds_the_gripper_centres_where_gripper_or_held_object_overlaps() {
        let objects = [
            Disc {
                c: Point2::new(0.0, 0.0),
                r: 0.02,
            },
            Disc {
                c: Point2::new(0.1, 0.05),
                r: 0.03,
            },
        ];
        let (offset, g, h) = (Vector2::new(0.04, 0.01), 0.02, 0.025);
        let discs = pair_discs(&objects, offset, g, Some(h));
        assert_eq!(discs.len(), 4);
        assert_eq!(pair_discs(&objects, offset, g, None).len(), 2);
        let mut checked = 0;
        for ix in -40..=60 {
            for iy in -40..=40 {
                let p = Point2::new(ix as f64 * 0.004, iy as f64 * 0.004);
                let overlaps = objects
                    .iter()
                    .any(|o| (p - o.c).norm() < o.r + g || (p + offset - o.c).norm() < o.r + h);
                let inside = discs.iter().any(|d| (p - d.c).norm() < d.r);
                assert_eq!(inside, overlaps, "{p}");
                checked += usize::from(overlaps);
            }
        }
        assert!(checked > 100, "{checked}");
    }

    #[test]
    fn extraction_backs_away_from_what_is_touched_and_not_into_anything() {
        let disc = |x: f64, y: f64, r: f64| Disc {
            c: Point2::new(x, y),
            r,
        };
        let (gripper, held) = (disc(0.0, -0.04, 0.02), disc(0.0, 0.0, 0.02));
        // A neighbour touching the held object on its right: back away leftwards.
        let step = extraction(&[disc(0.04, 0.0, 0.02)], gripper, held).unwrap();
        assert!(
            step.x < 0.0 && (step.norm() - EXTRACT).abs() < 1e-15,
            "{step}"
        );
        // Nothing touched: no extraction.
        assert_eq!(extraction(&[disc(0.5, 0.0, 0.02)], gripper, held), None);
        // Touched on both sides: no direction separates.
        let both = [disc(0.04, 0.0, 0.02), disc(-0.04, 0.0, 0.02)];
        assert_eq!(extraction(&both, gripper, held), None);
        // Touching the gripper too: away from both.
        let two = [disc(0.04, 0.0, 0.02), disc(0.0, -0.08, 0.02)];
        let s = extraction(&two, gripper, held).unwrap();
        assert!(s.x < 0.0 && s.y > 0.0, "{s}");
    }
}
