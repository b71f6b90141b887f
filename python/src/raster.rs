//! The environments' `rgb_array` picture: the table, its walls, the objects, the gripper,
//! home and the bin, drawn into an RGB raster by this module (discs with one pixel of
//! anti-aliased edge, boxes and polygons filled by pixel centre; no drawing crate needed
//! for filled boxes, discs and convex polygons).
//!
//! World to pixel: the view holds the table with its walls, `home` and the bin, with a
//! margin, at one scale on both axes (centred), `y` up as in the scene.

use declutter_geom::{Aabb, ObjIdx, Outline, Scene, Side};
use declutter_sim::BIN_SIZE;
use nalgebra::Point2;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// What moves: each object's centre and turn since it was placed (`None` once off the
/// table), the gripper, the bin.
pub(crate) struct Frame {
    pub(crate) poses: Vec<Option<(Point2<f64>, f64)>>,
    pub(crate) gripper: Point2<f64>,
    pub(crate) bin: Point2<f64>,
}

type Rgb = [u8; 3];
const BACKGROUND: Rgb = [250, 250, 247];
const TABLE: Rgb = [232, 222, 200];
const WALL: Rgb = [96, 96, 104];
const OBSTACLE: Rgb = [72, 112, 160];
const TARGET: Rgb = [212, 64, 52];
const GRIPPER: Rgb = [36, 36, 40];
const HOME: Rgb = [150, 150, 150];
const BIN: Rgb = [120, 160, 110];
/// Margin round the view, as a fraction of its larger side.
const MARGIN: f64 = 0.04;

/// An RGB raster with a world-to-pixel map.
struct Canvas {
    w: u32,
    h: u32,
    px: Vec<u8>,
    /// Pixels per metre, and the world point at pixel (0, 0)'s corner (top left).
    scale: f64,
    origin: Point2<f64>,
}

impl Canvas {
    fn new(view: Aabb, w: u32, h: u32) -> Canvas {
        let size = view.hi - view.lo;
        let pad = MARGIN * size.x.max(size.y);
        let (vw, vh) = (size.x + 2.0 * pad, size.y + 2.0 * pad);
        let scale = (f64::from(w) / vw).min(f64::from(h) / vh);
        let centre = nalgebra::center(&view.lo, &view.hi);
        let origin = Point2::new(
            centre.x - f64::from(w) / (2.0 * scale),
            centre.y + f64::from(h) / (2.0 * scale),
        );
        let mut px = Vec::with_capacity((w * h * 3) as usize);
        for _ in 0..w * h {
            px.extend_from_slice(&BACKGROUND);
        }
        Canvas {
            w,
            h,
            px,
            scale,
            origin,
        }
    }

    /// Pixel coordinates (column, row; continuous) of world point `p`.
    fn to_px(&self, p: Point2<f64>) -> (f64, f64) {
        (
            (p.x - self.origin.x) * self.scale,
            (self.origin.y - p.y) * self.scale,
        )
    }

    fn blend(&mut self, col: u32, row: u32, c: Rgb, a: f64) {
        let k = ((row * self.w + col) * 3) as usize;
        for (dst, &src) in self.px[k..k + 3].iter_mut().zip(&c) {
            *dst = (f64::from(*dst) * (1.0 - a) + f64::from(src) * a).round() as u8;
        }
    }

    /// The pixel range `[lo, hi)` covering `[a, b]`, clipped to `0..n`.
    fn span(a: f64, b: f64, n: u32) -> std::ops::Range<u32> {
        let lo = a.floor().max(0.0).min(f64::from(n)) as u32;
        let hi = b.ceil().max(0.0).min(f64::from(n)) as u32;
        lo..hi
    }

    fn fill_box(&mut self, b: Aabb, c: Rgb) {
        let (x0, y0) = self.to_px(Point2::new(b.lo.x, b.hi.y));
        let (x1, y1) = self.to_px(Point2::new(b.hi.x, b.lo.y));
        for row in Self::span(y0, y1, self.h) {
            for col in Self::span(x0, x1, self.w) {
                self.blend(col, row, c, 1.0);
            }
        }
    }

    /// A filled convex polygon: `outline` centred at `centre`, every pixel whose centre is
    /// inside it.
    fn convex(&mut self, centre: Point2<f64>, outline: &Outline, c: Rgb) {
        let (lo, hi) = outline.extent(centre);
        let (x0, y0) = self.to_px(Point2::new(lo.x, hi.y));
        let (x1, y1) = self.to_px(Point2::new(hi.x, lo.y));
        for row in Self::span(y0, y1, self.h) {
            for col in Self::span(x0, x1, self.w) {
                let p = Point2::new(
                    self.origin.x + (f64::from(col) + 0.5) / self.scale,
                    self.origin.y - (f64::from(row) + 0.5) / self.scale,
                );
                if outline.signed_distance(centre, p) <= 0.0 {
                    self.blend(col, row, c, 1.0);
                }
            }
        }
    }

    /// A filled disc; `ring` > 0 draws only an outline that many metres wide.
    fn disc(&mut self, centre: Point2<f64>, r: f64, c: Rgb, ring: f64) {
        let (cx, cy) = self.to_px(centre);
        let (rp, inner) = (r * self.scale, (r - ring) * self.scale);
        for row in Self::span(cy - rp - 1.0, cy + rp + 1.0, self.h) {
            for col in Self::span(cx - rp - 1.0, cx + rp + 1.0, self.w) {
                let d = (f64::from(col) + 0.5 - cx).hypot(f64::from(row) + 0.5 - cy);
                let mut a = (rp - d + 0.5).clamp(0.0, 1.0);
                if ring > 0.0 {
                    a = a.min((d - inner + 0.5).clamp(0.0, 1.0));
                }
                if a > 0.0 {
                    self.blend(col, row, c, a);
                }
            }
        }
    }
}

/// `scene` in the state `frame`, `w` × `h` pixels, RGB row by row from the top.
pub(crate) fn draw(scene: &Scene, frame: &Frame, w: u32, h: u32) -> Vec<u8> {
    let walls = scene.walls();
    let half = BIN_SIZE / 2.0;
    let bin = Aabb {
        lo: frame.bin - nalgebra::Vector2::new(half, half),
        hi: frame.bin + nalgebra::Vector2::new(half, half),
    };
    let home = Aabb {
        lo: scene.home(),
        hi: scene.home(),
    };
    let view = walls.extent().union(&bin).union(&home);
    let mut c = Canvas::new(view, w.max(1), h.max(1));
    for side in [Side::Bottom, Side::Right, Side::Top, Side::Left] {
        if let Some(b) = walls.wall_box(side) {
            c.fill_box(b, WALL);
        }
    }
    c.fill_box(scene.table_box(), TABLE);
    c.fill_box(bin, BIN);
    let g = scene.gripper_radius();
    c.disc(scene.home(), g, HOME, g * 0.25);
    for (k, pose) in frame.poses.iter().enumerate() {
        let i = ObjIdx(k as u32);
        if let Some((p, turn)) = *pose {
            let colour = if i == scene.target() {
                TARGET
            } else {
                OBSTACLE
            };
            match scene.outline(i) {
                Outline::Disc(r) => c.disc(p, r, colour, 0.0),
                o => c.convex(p, &o.rotated(turn), colour),
            }
        }
    }
    c.disc(frame.gripper, g, GRIPPER, g * 0.35);
    c.px
}

/// `scene` with its objects at `positions` (scene order; `None` for gone), turned by
/// `turns` since they were placed (rad, scene order; `None`: as placed), and the gripper at
/// `gripper`, as `render(...)` of the environments: RGB bytes, `height` rows of `width`.
#[pyfunction]
#[pyo3(signature = (scene, positions, gripper, bin, width = 480, height = 480, turns = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn render<'py>(
    py: Python<'py>,
    scene: &crate::scene::PyScene,
    positions: Vec<Option<(f64, f64)>>,
    gripper: (f64, f64),
    bin: (f64, f64),
    width: u32,
    height: u32,
    turns: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let s = &scene.scene;
    let bad = |what: &str, n: usize| {
        crate::errors::value_error(format!(
            "{what} has {n} entries, the scene {} objects",
            s.len()
        ))
    };
    if positions.len() != s.len() {
        return Err(bad("positions", positions.len()));
    }
    let turns = turns.unwrap_or_else(|| vec![0.0; s.len()]);
    if turns.len() != s.len() {
        return Err(bad("turns", turns.len()));
    }
    let frame = Frame {
        poses: (positions.into_iter().zip(turns))
            .map(|(p, a)| p.map(|(x, y)| (Point2::new(x, y), a)))
            .collect(),
        gripper: Point2::new(gripper.0, gripper.1),
        bin: Point2::new(bin.0, bin.1),
    };
    let px = py.detach(|| draw(s, &frame, width, height));
    Ok(PyBytes::new(py, &px))
}
