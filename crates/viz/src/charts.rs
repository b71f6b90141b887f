//! Plots in pixels: the planner-time sweep against the paper's Table I (Fig. 3) and an
//! experiment's histograms.

use crate::axes::{frame, label, line, Axis};
use crate::input::{Interval, PlannerHistograms, Reference, TimePoint};
use crate::style::{colour, r};
use declutter_plan::PlannerKind;
use std::collections::BTreeMap;
use svg::node::element::{Circle, Group, Line, Polyline, Rectangle};
use svg::Document;

/// Plot size and margins, pixels.
const W: f64 = 720.0;
const H: f64 = 480.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 56.0;

fn planner_colour(k: PlannerKind) -> &'static str {
    let i = PlannerKind::ALL.iter().position(|p| *p == k).unwrap_or(0);
    colour::SERIES[i % colour::SERIES.len()]
}

/// A time in s as a short label (`1 µs`, `10 ms`, `1 s`).
fn seconds_label(v: f64) -> String {
    let (x, unit) = if v < 1e-3 {
        (v * 1e6, "µs")
    } else if v < 1.0 {
        (v * 1e3, "ms")
    } else {
        (v, "s")
    };
    format!("{} {unit}", r(x))
}

/// A power of ten as `10`, `100`, `1000`, `10⁴`, …
fn count_label(v: f64) -> String {
    let k = v.log10().round() as i32;
    if k <= 3 {
        format!("{}", v.round())
    } else {
        let sup: String = k
            .to_string()
            .chars()
            .map(|c| {
                "⁰¹²³⁴⁵⁶⁷⁸⁹"
                    .chars()
                    .nth(c.to_digit(10).unwrap_or(0) as usize)
                    .unwrap_or(c)
            })
            .collect();
        format!("10{sup}")
    }
}

fn document(w: f64, h: f64) -> Document {
    Document::new()
        .set("viewBox", (0, 0, w, h))
        .set("width", w)
        .set("height", h)
        .add(
            Rectangle::new()
                .set("width", w)
                .set("height", h)
                .set("fill", "#ffffff"),
        )
}

/// Median plan time against N on log–log axes, min–max whiskers, one series per planner,
/// a reference series (the paper's MATLAB times, Table I) overlaid dashed.
pub fn planner_time_plot(points: &[TimePoint], reference: Reference<'_>) -> Document {
    let stats: Vec<(PlannerKind, usize, (f64, f64, f64))> = points
        .iter()
        .map(|t| (t.planner, t.n, (t.median, t.min, t.max)))
        .collect();
    let ns = stats
        .iter()
        .map(|s| s.1 as f64)
        .chain(reference.points.iter().map(|p| p.0 as f64));
    let ts = stats
        .iter()
        .flat_map(|s| [s.2 .1, s.2 .2])
        .chain(reference.points.iter().map(|p| p.1))
        .filter(|t| *t > 0.0);
    let (nlo, nhi) = ns.fold((f64::INFINITY, 0.0f64), |(a, b), n| (a.min(n), b.max(n)));
    let (tlo, thi) = ts.fold((f64::INFINITY, 0.0f64), |(a, b), t| (a.min(t), b.max(t)));
    let x = Axis {
        lo: nlo / 1.5,
        hi: nhi * 1.5,
        log: true,
        from: LEFT,
        to: W - RIGHT,
        whole: false,
    };
    let y = Axis {
        lo: tlo / 2.0,
        hi: thi * 2.0,
        log: true,
        from: H - BOTTOM,
        to: TOP,
        whole: false,
    };
    let mut doc = document(W, H).add(frame(
        &x,
        &y,
        [
            "Planning time against N (median, min–max over scenes)",
            "obstacles N",
            "planning time",
        ],
        &count_label,
        &seconds_label,
    ));
    let mut planners: Vec<PlannerKind> = stats.iter().map(|s| s.0).collect();
    planners.dedup();
    planners.sort();
    planners.dedup();
    let mut entries: Vec<(String, &str, bool)> = Vec::new();
    for k in planners {
        let c = planner_colour(k);
        let mine: Vec<_> = stats.iter().filter(|s| s.0 == k).copied().collect();
        doc = doc.add(planner_series(&mine, &x, &y, c));
        entries.push((format!("declutter {}", k.name()), c, false));
    }
    let g = reference_series(reference.points, &x, &y);
    entries.push((reference.label.to_string(), colour::PAPER, true));
    doc.add(g)
        .add(series_legend(LEFT + 12.0, TOP + 18.0, &entries))
}

/// One planner's medians joined by a line, with min–max whiskers.
fn planner_series(
    mine: &[(PlannerKind, usize, (f64, f64, f64))],
    x: &Axis,
    y: &Axis,
    c: &str,
) -> Group {
    let pts: Vec<String> = mine
        .iter()
        .map(|s| format!("{},{}", r(x.map(s.1 as f64)), r(y.map(s.2 .0))))
        .collect();
    let mut g = Group::new().add(
        Polyline::new()
            .set("points", pts.join(" "))
            .set("fill", "none")
            .set("stroke", c)
            .set("stroke-width", 2),
    );
    for s in mine {
        let (px, (med, lo, hi)) = (x.map(s.1 as f64), s.2);
        g = g
            .add(vline(px, y.map(lo), y.map(hi), c))
            .add(hline(px, y.map(lo), c))
            .add(hline(px, y.map(hi), c))
            .add(dot(px, y.map(med), c));
    }
    g
}

/// A reference series: squares joined by a dashed line.
fn reference_series(points: &[(usize, f64)], x: &Axis, y: &Axis) -> Group {
    let paper: Vec<String> = points
        .iter()
        .map(|(n, t)| format!("{},{}", r(x.map(*n as f64)), r(y.map(*t))))
        .collect();
    let mut g = Group::new().add(
        Polyline::new()
            .set("points", paper.join(" "))
            .set("fill", "none")
            .set("stroke", colour::PAPER)
            .set("stroke-width", 1.5)
            .set("stroke-dasharray", "5 3"),
    );
    for &(n, t) in points {
        let (px, py) = (x.map(n as f64), y.map(t));
        g = g.add(
            Rectangle::new()
                .set("x", r(px - 3.0))
                .set("y", r(py - 3.0))
                .set("width", 6)
                .set("height", 6)
                .set("fill", colour::PAPER),
        );
    }
    g
}

/// A whisker's stem.
fn vline(x: f64, y1: f64, y2: f64, c: &str) -> Line {
    line(x, y1, x, y2, c, 1.2)
}

/// A whisker's cap.
fn hline(x: f64, y: f64, c: &str) -> Line {
    line(x - 4.0, y, x + 4.0, y, c, 1.2)
}

fn dot(x: f64, y: f64, c: &str) -> Circle {
    Circle::new()
        .set("cx", r(x))
        .set("cy", r(y))
        .set("r", 3.5)
        .set("fill", c)
}

/// A legend of line series at `(x, y)`, one per row.
fn series_legend(x: f64, y: f64, entries: &[(String, &str, bool)]) -> Group {
    let mut g = Group::new();
    for (k, (name, c, dashed)) in entries.iter().enumerate() {
        let yy = y + 18.0 * k as f64;
        let mut l = Line::new()
            .set("x1", r(x))
            .set("y1", r(yy))
            .set("x2", r(x + 24.0))
            .set("y2", r(yy))
            .set("stroke", *c)
            .set("stroke-width", 2);
        if *dashed {
            l = l.set("stroke-dasharray", "5 3");
        }
        g = g.add(l).add(label(x + 30.0, yy + 4.0, 12.0, "start", name));
    }
    g
}

/// Histogram cell size, pixels.
const CELL_W: f64 = 300.0;
const CELL_H: f64 = 210.0;
/// The comparison row's height (two charts of planners' means a row), pixels.
const COMPARE_H: f64 = 2.0 * COMPARE_CELL_H;
const COMPARE_CELL_H: f64 = 190.0;

/// The ranges every planner's cell of one column shares, so that the planners' histograms
/// can be compared: the bins from `lo` to `hi` and the tallest share, %.
#[derive(Debug, Clone, Copy)]
struct Shared {
    lo: i64,
    hi: i64,
    share: f64,
}

impl Shared {
    fn over<'a>(columns: impl Iterator<Item = &'a BTreeMap<i64, usize>>) -> Shared {
        let mut s = Shared {
            lo: i64::MAX,
            hi: i64::MIN,
            share: 0.0,
        };
        for bins in columns.filter(|b| !b.is_empty()) {
            let total = bins.values().sum::<usize>().max(1) as f64;
            s.lo = s.lo.min(*bins.keys().next().unwrap_or(&0));
            s.hi = s.hi.max(*bins.keys().last().unwrap_or(&0));
            let most = bins.values().copied().max().unwrap_or(0) as f64;
            s.share = s.share.max(100.0 * most / total);
        }
        if s.lo > s.hi {
            (s.lo, s.hi) = (0, 0);
        }
        s
    }
}

/// A comparison of the planners like Table II (means with 95 % intervals of A, B, A+B and
/// task time, a row per planner), then per planner (a row each) histograms of A and of B
/// and of the paired task-time differences against the baseline (in
/// [`PlannerHistograms::bin_percent`] % bins). Each column's histograms share their axes.
pub fn experiment_plots(planners: &[PlannerHistograms]) -> Document {
    let rows = planners.len().max(1) as f64;
    let as_i64 = |m: &BTreeMap<usize, usize>| -> BTreeMap<i64, usize> {
        m.iter().map(|(a, n)| (*a as i64, *n)).collect()
    };
    let a: Vec<_> = planners.iter().map(|p| as_i64(&p.a_counts)).collect();
    let b: Vec<_> = planners.iter().map(|p| as_i64(&p.b_counts)).collect();
    let (sa, sb) = (Shared::over(a.iter()), Shared::over(b.iter()));
    let st = Shared::over(planners.iter().map(|p| &p.task_time_percent_bins));
    let mut doc = document(3.0 * CELL_W, COMPARE_H + rows * CELL_H).add(comparison(planners));
    for (k, p) in planners.iter().enumerate() {
        let oy = COMPARE_H + k as f64 * CELL_H;
        let c = planner_colour(p.planner);
        doc = doc
            .add(histogram(
                (0.0, oy),
                &a[k],
                (1.0, sa),
                c,
                [&format!("{}: relocations A", p.planner), "A"],
            ))
            .add(histogram(
                (CELL_W, oy),
                &b[k],
                (1.0, sb),
                c,
                [&format!("{}: collisions B", p.planner), "B"],
            ))
            .add(paired_cell(p, oy, c, st));
    }
    doc
}

/// Which of a planner's intervals a chart draws.
type Measure = fn(&PlannerHistograms) -> Interval;

/// The four charts of means with their 95 % intervals, a row per planner.
fn comparison(planners: &[PlannerHistograms]) -> Group {
    let w = 1.5 * CELL_W;
    let cells: [(&str, Measure, f64, f64); 4] = [
        ("A: relocations (mean, 95 % CI)", |p| p.a, 0.0, 0.0),
        ("B: collisions", |p| p.b, w, 0.0),
        ("A + B", |p| p.a_plus_b, 0.0, COMPARE_CELL_H),
        ("task time, s", |p| p.task_time, w, COMPARE_CELL_H),
    ];
    let mut g = Group::new();
    for (title, get, ox, oy) in cells {
        g = g.add(means_chart(planners, title, get, (ox, oy), w));
    }
    g
}

/// One chart of planners' means with their intervals, in the cell at `at`, `w` wide.
fn means_chart(
    planners: &[PlannerHistograms],
    title: &str,
    get: Measure,
    at: (f64, f64),
    w: f64,
) -> Group {
    let (ox, oy) = at;
    let hi = planners
        .iter()
        .map(|p| get(p).hi.max(get(p).mean))
        .fold(0.0f64, f64::max);
    let n = planners.len().max(1) as f64;
    let x = Axis {
        lo: 0.0,
        hi: if hi > 0.0 { hi * 1.15 } else { 1.0 },
        log: false,
        from: ox + 112.0,
        to: ox + w - 16.0,
        whole: false,
    };
    let y = Axis {
        lo: 0.0,
        hi: n,
        log: false,
        from: oy + COMPARE_CELL_H - 44.0,
        to: oy + 30.0,
        whole: true,
    };
    let mut g = Group::new().add(frame(
        &x,
        &y,
        [title, "", ""],
        &|v| format!("{}", r(v)),
        &|_| String::new(),
    ));
    for (k, p) in planners.iter().enumerate() {
        let v = get(p);
        let c = planner_colour(p.planner);
        let py = y.map(n - k as f64 - 0.5);
        g = g
            .add(label(ox + 104.0, py + 4.0, 12.0, "end", p.planner.name()))
            .add(line(x.map(v.lo), py, x.map(v.hi), py, c, 2.0))
            .add(line(x.map(v.lo), py - 5.0, x.map(v.lo), py + 5.0, c, 2.0))
            .add(line(x.map(v.hi), py - 5.0, x.map(v.hi), py + 5.0, c, 2.0))
            .add(dot(x.map(v.mean), py, c))
            .add(label(
                x.map(v.hi) + 6.0,
                py + 4.0,
                11.0,
                "start",
                &format!("{}", r((v.mean * 100.0).round() / 100.0)),
            ));
    }
    g
}

fn paired_cell(p: &PlannerHistograms, oy: f64, c: &str, shared: Shared) -> Group {
    if p.task_time_percent_bins.is_empty() {
        return Group::new().add(label(
            2.5 * CELL_W,
            oy + CELL_H / 2.0,
            13.0,
            "middle",
            &format!("{}: no paired baseline", p.planner),
        ));
    }
    histogram(
        (2.0 * CELL_W, oy),
        &p.task_time_percent_bins,
        (p.bin_percent, shared),
        c,
        [
            &format!("{}: task time vs baseline", p.planner),
            "difference, % of the baseline's time",
        ],
    )
}

/// A histogram in the cell at `at`: bar `k` covers `[k, k + 1) · width` and holds
/// `bins[k]` episodes; the y axis is the share of episodes in %; both axes span `shared`
/// (the column's range over every planner).
fn histogram(
    at: (f64, f64),
    bins: &BTreeMap<i64, usize>,
    (width, shared): (f64, Shared),
    c: &str,
    titles: [&str; 2],
) -> Group {
    let (ox, oy) = at;
    let total: usize = bins.values().sum();
    let integer = width == 1.0;
    // Integer counts are centred on their value; percent bins start at theirs.
    let shift = if integer { -0.5 } else { 0.0 };
    let x = Axis {
        lo: (shared.lo as f64 + shift) * width - 0.25 * width,
        hi: (shared.hi as f64 + 1.0 + shift) * width + 0.25 * width,
        log: false,
        from: ox + 64.0,
        to: ox + CELL_W - 12.0,
        whole: integer,
    };
    let y = Axis {
        lo: 0.0,
        hi: (shared.share * 1.1).max(1.0),
        log: false,
        from: oy + CELL_H - 44.0,
        to: oy + 30.0,
        whole: false,
    };
    let fx = move |v: f64| {
        if integer {
            format!("{}", v.round())
        } else {
            format!("{}", r(v))
        }
    };
    let mut g = Group::new().add(frame(
        &x,
        &y,
        [titles[0], titles[1], "% of episodes"],
        &fx,
        &|v| format!("{}", r(v)),
    ));
    for (k, n) in bins {
        let share = 100.0 * *n as f64 / total.max(1) as f64;
        let (x0, x1) = (
            x.map((*k as f64 + shift) * width),
            x.map((*k as f64 + 1.0 + shift) * width),
        );
        g = g.add(
            Rectangle::new()
                .set("x", r(x0 + 1.0))
                .set("y", r(y.map(share)))
                .set("width", r((x1 - x0 - 2.0).max(0.5)))
                .set("height", r(y.map(0.0) - y.map(share)))
                .set("fill", c)
                .set("fill-opacity", 0.8),
        );
    }
    g
}
