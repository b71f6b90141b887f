//! Plot axes in pixels: linear or base-10 logarithmic, with "nice" ticks, a frame, grid,
//! tick labels and titles.

use crate::style::{colour, r, FONT};
use svg::node::element::{Group, Line, Rectangle, Text};

/// One axis: data range `lo..hi` drawn on pixels `from..to`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    pub from: f64,
    pub to: f64,
    /// Whole-number data (counts): ticks at whole numbers only, at least 1 apart.
    pub whole: bool,
}

impl Axis {
    /// Where `v` is drawn.
    pub fn map(&self, v: f64) -> f64 {
        let f = |x: f64| if self.log { x.log10() } else { x };
        let t = (f(v) - f(self.lo)) / (f(self.hi) - f(self.lo));
        self.from + t * (self.to - self.from)
    }

    /// Tick values: the powers of ten in range (log), or multiples of a 1–2–5 step giving
    /// about five ticks (linear).
    pub fn ticks(&self) -> Vec<f64> {
        if self.log {
            let (a, b) = (
                self.lo.log10().ceil() as i32,
                self.hi.log10().floor() as i32,
            );
            return (a..=b).map(|k| 10f64.powi(k)).collect();
        }
        let mut step = nice_step((self.hi - self.lo) / 5.0);
        if self.whole {
            step = step.max(1.0).round();
        }
        let first = (self.lo / step).ceil() as i64;
        let last = (self.hi / step).floor() as i64;
        (first..=last).map(|k| k as f64 * step).collect()
    }
}

/// The 1–2–5 step nearest above `raw`.
fn nice_step(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// A straight line from `(x1, y1)` to `(x2, y2)` of colour `c` and width `w` (pixels).
pub(crate) fn line(x1: f64, y1: f64, x2: f64, y2: f64, c: &str, w: f64) -> Line {
    Line::new()
        .set("x1", r(x1))
        .set("y1", r(y1))
        .set("x2", r(x2))
        .set("y2", r(y2))
        .set("stroke", c)
        .set("stroke-width", w)
}

/// A label at `(x, y)`.
pub(crate) fn label(x: f64, y: f64, size: f64, anchor: &str, text: &str) -> Text {
    Text::new(text)
        .set("x", r(x))
        .set("y", r(y))
        .set("font-size", r(size))
        .set("font-family", FONT)
        .set("fill", colour::TEXT)
        .set("text-anchor", anchor)
}

/// The frame of a plot: background grid at the ticks, the box, tick labels (formatted by
/// `fx`, `fy`), axis titles and a title above.
pub(crate) fn frame(
    x: &Axis,
    y: &Axis,
    titles: [&str; 3],
    fx: &dyn Fn(f64) -> String,
    fy: &dyn Fn(f64) -> String,
) -> Group {
    let [title, xt, yt] = titles;
    let mut g = Group::new();
    let line = |x1: f64, y1: f64, x2: f64, y2: f64, c: &str| line(x1, y1, x2, y2, c, 1.0);
    for v in x.ticks() {
        let px = x.map(v);
        g = g.add(line(px, y.from, px, y.to, colour::GRID)).add(label(
            px,
            y.from + 16.0,
            11.0,
            "middle",
            &fx(v),
        ));
    }
    for v in y.ticks() {
        let py = y.map(v);
        g = g.add(line(x.from, py, x.to, py, colour::GRID)).add(label(
            x.from - 6.0,
            py + 4.0,
            11.0,
            "end",
            &fy(v),
        ));
    }
    g.add(
        Rectangle::new()
            .set("x", r(x.from))
            .set("y", r(y.to))
            .set("width", r(x.to - x.from))
            .set("height", r(y.from - y.to))
            .set("fill", "none")
            .set("stroke", colour::OUTLINE)
            .set("stroke-width", 1),
    )
    .add(label(
        (x.from + x.to) / 2.0,
        y.from + 34.0,
        12.0,
        "middle",
        xt,
    ))
    .add(label(0.0, 0.0, 12.0, "middle", yt).set(
        "transform",
        format!(
            "translate({} {}) rotate(-90)",
            r(x.from - 48.0),
            r((y.from + y.to) / 2.0)
        ),
    ))
    .add(label(
        (x.from + x.to) / 2.0,
        y.to - 10.0,
        13.0,
        "middle",
        title,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_map_onto_the_pixels() {
        let a = Axis {
            lo: 0.0,
            hi: 7.0,
            log: false,
            from: 0.0,
            to: 70.0,
            whole: false,
        };
        assert_eq!(a.ticks(), vec![0.0, 2.0, 4.0, 6.0]);
        assert_eq!(a.map(3.5), 35.0);
        let l = Axis {
            lo: 5.0,
            hi: 2e5,
            log: true,
            from: 100.0,
            to: 0.0,
            whole: false,
        };
        assert_eq!(l.ticks(), vec![10.0, 100.0, 1e3, 1e4, 1e5]);
        assert!((l.map(5.0) - 100.0).abs() < 1e-9 && l.map(2e5).abs() < 1e-9);
        // Counts from -0.5 to 1.5 (B of 0 and 1): whole ticks, each once.
        let b = Axis {
            lo: -1.0,
            hi: 1.5,
            log: false,
            from: 0.0,
            to: 100.0,
            whole: true,
        };
        assert_eq!(b.ticks(), vec![-1.0, 0.0, 1.0]);
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(12.0), 20.0);
    }
}
