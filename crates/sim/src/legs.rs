//! The legs of a retrieval that do not depend on the physics: where the bin is, and the
//! prefix of the plan's path that brings the gripper to contact with an object.

use crate::config::SimConfig;
use declutter_geom::{Scene, Side};
use nalgebra::Point2;

/// The side of the drop bin's square, m, centred on [`SimConfig::bin_position`]: a plan's
/// release happens at the centre; a driven gripper ([`crate::Retrieval::control`]) releases
/// into the bin anywhere over the square, elsewhere it puts the object down.
pub const BIN_SIZE: f64 = 0.08;

/// Where relocated objects go: `bin_offset` beyond `home`, away from the open side it faces.
pub(crate) fn bin_position(scene: &Scene, cfg: &SimConfig) -> Point2<f64> {
    let h = scene.home();
    let table = scene.table_box();
    let side = [Side::Bottom, Side::Right, Side::Top, Side::Left]
        .into_iter()
        .find(|&s| table.is_beyond(s, &h) && scene.is_open(s))
        .unwrap_or(Side::Bottom);
    h + side.outward_normal() * cfg.bin_offset
}

/// The prefix of `path` up to the first point where a disc of radius `reach` around it
/// touches `c`; if the path never gets that close, the prefix to its closest point and then
/// straight to contact.
pub(crate) fn approach_path(path: &[Point2<f64>], c: Point2<f64>, reach: f64) -> Vec<Point2<f64>> {
    let mut out = vec![path[0]];
    if (path[0] - c).norm() <= reach {
        return out;
    }
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = b - a;
        let f = a - c;
        let (aa, bb, cc) = (
            d.norm_squared(),
            f.dot(&d),
            f.norm_squared() - reach * reach,
        );
        let disc = bb * bb - aa * cc;
        if aa > 0.0 && disc >= 0.0 {
            let t = (-bb - disc.sqrt()) / aa;
            if (0.0..=1.0).contains(&t) {
                out.push(a + d * t);
                return out;
            }
        }
        out.push(b);
    }
    // Never within reach: back up to the closest point, then go straight in.
    let mut best = (f64::INFINITY, 0usize, path[0]);
    for (k, w) in path.windows(2).enumerate() {
        let d = w[1] - w[0];
        let t = if d.norm_squared() > 0.0 {
            ((c - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = w[0] + d * t;
        let dist = (q - c).norm();
        if dist < best.0 {
            best = (dist, k, q);
        }
    }
    let mut out: Vec<Point2<f64>> = path[..=best.1].to_vec();
    out.push(best.2);
    let v = best.2 - c;
    let n = v.norm();
    let contact = if n > 0.0 { c + v * (reach / n) } else { c };
    out.push(contact);
    out
}
