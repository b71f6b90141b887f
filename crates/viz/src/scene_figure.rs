//! The paper's Fig. 2 for any scene: one panel per plan, side by side, to scale (one SVG
//! user unit is one metre), with a legend and a scale bar.
//!
//! Drawn per panel, back to front: the table, its Voronoi diagram (of the centroids,
//! clipped to the table), the C-space discs (dashed), the Delaunay graph, the objects
//! (frontier shaded, target blue, relocated ones outlined red and numbered in order,
//! predicted collisions ringed orange), walls and open sides, the baseline's segment
//! (dashed) and the plan's path (red), and `home`.

use crate::axes::label;
use crate::style::{colour, r};
use declutter_geom::internals::WALL_THICKNESS;
use declutter_geom::{
    reachability, voronoi_cells, CSpace, DelaunayGraph, ObjIdx, Removed, Scene, Side,
};
use declutter_plan::{Motion, Plan};
use nalgebra::Point2;
use svg::node::element::{Circle, Group, Line, Polygon, Polyline, Rectangle};
use svg::Document;

/// One panel: a plan of the scene, and the baseline's for comparison (drawn dashed when the
/// panel's plan is not the baseline's).
#[derive(Debug, Clone, Copy)]
pub struct Panel<'a> {
    /// The plan drawn in red.
    pub plan: &'a Plan,
    /// The baseline's plan, if it is to be drawn beside.
    pub baseline: Option<&'a Plan>,
}

impl<'a> Panel<'a> {
    /// A panel per plan of `plans`, each with `baseline` beside.
    pub fn each(plans: &'a [Plan], baseline: &'a Plan) -> Vec<Panel<'a>> {
        plans
            .iter()
            .map(|plan| Panel {
                plan,
                baseline: Some(baseline),
            })
            .collect()
    }
}

/// The scene's extent drawn in a panel: the table, its walls and `home`, with a margin.
struct Extent {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    /// The size unit: the larger table side.
    s: f64,
}

impl Extent {
    fn of(scene: &Scene) -> Extent {
        let (w, d, h) = (scene.width(), scene.depth(), scene.home());
        let s = w.max(d);
        let pad = WALL_THICKNESS + 0.04 * s;
        let g = scene.gripper_radius();
        Extent {
            x0: (h.x - g).min(0.0) - pad,
            y0: (h.y - g).min(0.0) - pad,
            x1: (h.x + g).max(w) + pad,
            // Room for the panel's title.
            y1: (h.y + g).max(d) + pad + 0.06 * s,
            s,
        }
    }
    fn width(&self) -> f64 {
        self.x1 - self.x0
    }
    fn height(&self) -> f64 {
        self.y1 - self.y0
    }
}

/// Panel coordinates: scene metres to SVG user units (y down), for the panel at `dx`.
#[derive(Clone, Copy)]
struct Frame {
    dx: f64,
    x0: f64,
    y1: f64,
}

impl Frame {
    fn x(&self, x: f64) -> f64 {
        r(self.dx + x - self.x0)
    }
    fn y(&self, y: f64) -> f64 {
        r(self.y1 - y)
    }
    fn points(&self, pts: &[Point2<f64>]) -> String {
        pts.iter()
            .map(|p| format!("{},{}", self.x(p.x), self.y(p.y)))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// The figure: `panels` side by side over a shared legend.
///
/// ```
/// use declutter_geom::{generate, GenParams, Scene};
/// use declutter_plan::{Baseline, MinRearrange, Planner};
/// use declutter_viz::{scene_figure, to_text, Panel};
///
/// let scene = Scene::new(generate(&GenParams::paper(3, 9)).unwrap()).unwrap();
/// let (mine, base) = (MinRearrange::default().plan(&scene).unwrap(), Baseline.plan(&scene).unwrap());
/// let svg = to_text(&scene_figure(&scene, &[Panel { plan: &mine, baseline: Some(&base) }]));
/// assert!(svg.starts_with("<svg") && svg.contains("min-rearrange"));
/// ```
pub fn scene_figure(scene: &Scene, panels: &[Panel<'_>]) -> Document {
    let e = Extent::of(scene);
    let gap = 0.04 * e.s;
    let legend_h = 0.16 * e.s;
    let total_w =
        e.width() * panels.len().max(1) as f64 + gap * panels.len().saturating_sub(1) as f64;
    let total_h = e.height() + legend_h;
    let px_per_m = 900.0 / total_w.max(e.height());
    let mut doc = Document::new()
        .set("viewBox", (0, 0, r(total_w), r(total_h)))
        .set("width", r(total_w * px_per_m).round())
        .set("height", r(total_h * px_per_m).round())
        .add(
            Rectangle::new()
                .set("width", r(total_w))
                .set("height", r(total_h))
                .set("fill", "#ffffff"),
        );
    let shared = Shared::of(scene);
    for (k, p) in panels.iter().enumerate() {
        let f = Frame {
            dx: k as f64 * (e.width() + gap),
            x0: e.x0,
            y1: e.y1,
        };
        doc = doc.add(panel(scene, &shared, p, f, e.s));
    }
    doc.add(legend(e.height(), total_w, e.s))
}

/// What every panel shares: the C-space, the frontier, the graph and the Voronoi cells.
struct Shared {
    cs: CSpace,
    frontier: Vec<bool>,
    graph: DelaunayGraph,
    cells: Vec<Vec<Point2<f64>>>,
}

impl Shared {
    fn of(scene: &Scene) -> Shared {
        let cs = CSpace::new(scene);
        let frontier = reachability(&cs, &Removed::NONE).flags().to_vec();
        let pts: Vec<Point2<f64>> = scene.indices().map(|i| scene.centre(i)).collect();
        let graph = DelaunayGraph::new(&pts);
        let cells = voronoi_cells(&pts, &graph, scene.width(), scene.depth());
        Shared {
            cs,
            frontier,
            graph,
            cells,
        }
    }
}

/// One planner's panel: the structure under everything, the objects and sides, the paths,
/// the title and the scale bar.
fn panel(scene: &Scene, sh: &Shared, p: &Panel<'_>, f: Frame, s: f64) -> Group {
    let g = structure(Group::new(), scene, sh, f, s)
        .add(objects(scene, sh, p.plan, f, s))
        .add(sides(scene, f, s));
    let g = paths(g, scene, p, f, s);
    let names = p.plan.relocation_ids(scene).join(", ");
    let predicted = p.plan.predict(scene, Motion::Routed).len();
    let title = format!(
        "{}: relocate {} ({}), {} predicted collision{}",
        p.plan.planner.name(),
        p.plan.relocations.len(),
        if names.is_empty() { "none" } else { &names },
        predicted,
        if predicted == 1 { "" } else { "s" },
    );
    let top = f.y(scene.depth()) - 0.06 * s - 0.01 * s;
    g.add(label(f.x(0.0), top, 0.03 * s, "start", &title))
        .add(scale_bar(f, s))
}

/// `g` with the table, the Voronoi cells, the dashed C-space discs and the Delaunay edges.
fn structure(mut g: Group, scene: &Scene, sh: &Shared, f: Frame, s: f64) -> Group {
    let lw = 0.0015 * s;
    let (w, d) = (scene.width(), scene.depth());
    g = g.add(
        Rectangle::new()
            .set("x", f.x(0.0))
            .set("y", f.y(d))
            .set("width", r(w))
            .set("height", r(d))
            .set("fill", colour::TABLE),
    );
    for cell in sh.cells.iter().filter(|c| c.len() >= 3) {
        g = g.add(
            Polygon::new()
                .set("points", f.points(cell))
                .set("fill", "none")
                .set("stroke", colour::VORONOI)
                .set("stroke-width", r(lw)),
        );
    }
    for disc in sh.cs.discs() {
        g = g.add(circle(f, disc.c, disc.r, "none", colour::CSPACE, lw).set(
            "stroke-dasharray",
            format!("{} {}", r(3.0 * lw), r(2.0 * lw)),
        ));
    }
    for (a, b) in sh.graph.edges() {
        let (pa, pb) = (scene.centre(a), scene.centre(b));
        g = g.add(segment(f, pa, pb, colour::DELAUNAY, lw).set("stroke-opacity", 0.7));
    }
    g
}

/// `g` with the baseline's segment (dashed, on other planners' panels), the plan's path and
/// the gripper at `home`.
fn paths(mut g: Group, scene: &Scene, p: &Panel<'_>, f: Frame, s: f64) -> Group {
    let lw = 0.0015 * s;
    if let Some(b) = p.baseline.filter(|b| b.planner != p.plan.planner) {
        g = g.add(
            Polyline::new()
                .set("points", f.points(&b.path))
                .set("fill", "none")
                .set("stroke", colour::BASELINE)
                .set("stroke-width", r(2.0 * lw))
                .set(
                    "stroke-dasharray",
                    format!("{} {}", r(6.0 * lw), r(4.0 * lw)),
                ),
        );
    }
    let home = scene.home();
    let g_r = scene.gripper_radius();
    g.add(
        Polyline::new()
            .set("points", f.points(&p.plan.path))
            .set("fill", "none")
            .set("stroke", colour::PATH)
            .set("stroke-width", r(3.0 * lw))
            .set("stroke-linejoin", "round"),
    )
    .add(circle(f, home, g_r, "none", colour::OUTLINE, 2.0 * lw))
    .add(label(
        f.x(home.x + g_r + 0.01 * s),
        f.y(home.y) + 0.008 * s,
        0.025 * s,
        "start",
        "home",
    ))
}

/// The objects: physical discs (frontier shaded, target blue), relocations outlined red with
/// their order, predicted collisions ringed orange.
fn objects(scene: &Scene, sh: &Shared, plan: &Plan, f: Frame, s: f64) -> Group {
    let lw = 0.0015 * s;
    let mut g = Group::new();
    for i in scene.indices() {
        let o = scene.object(i);
        let fill = if i == scene.target() {
            colour::TARGET
        } else if sh.frontier[i.index()] {
            colour::FRONTIER
        } else {
            colour::OBJECT
        };
        g = g.add(circle(
            f,
            scene.centre(i),
            o.radius,
            fill,
            colour::OUTLINE,
            lw,
        ));
    }
    // The prediction of the default (routed) motion, as `declutter plan` prints it.
    for c in &plan.predict(scene, Motion::Routed) {
        let o = scene.object(c.object);
        g = g.add(circle(
            f,
            scene.centre(c.object),
            o.radius + 0.006 * s,
            "none",
            colour::PREDICTED,
            2.5 * lw,
        ));
    }
    for (k, &i) in plan.relocations.iter().enumerate() {
        g = g.add(relocated(scene, i, k + 1, f, s));
    }
    g
}

fn relocated(scene: &Scene, i: ObjIdx, order: usize, f: Frame, s: f64) -> Group {
    let c = scene.centre(i);
    let rad = scene.object(i).radius;
    Group::new()
        .add(circle(f, c, rad, "none", colour::PATH, 0.0045 * s))
        .add(label(
            f.x(c.x),
            f.y(c.y) + 0.009 * s,
            0.026 * s,
            "middle",
            &order.to_string(),
        ))
}

/// Walls as dark bands, open sides as dashed green lines labelled "open".
fn sides(scene: &Scene, f: Frame, s: f64) -> Group {
    let (table, walls) = (scene.table_box(), scene.walls());
    let mut g = Group::new();
    for side in Side::ALL {
        if let Some(wall) = walls.wall_box(side) {
            g = g.add(
                Rectangle::new()
                    .set("x", f.x(wall.lo.x))
                    .set("y", f.y(wall.hi.y))
                    .set("width", r(wall.width()))
                    .set("height", r(wall.depth()))
                    .set("fill", colour::WALL),
            );
        } else {
            let (a, b) = table.segment(side);
            g = g.add(segment(f, a, b, colour::OPEN_SIDE, 0.004 * s).set(
                "stroke-dasharray",
                format!("{} {}", r(0.02 * s), r(0.01 * s)),
            ));
        }
    }
    g
}

/// A bar of a round length (1, 2 or 5 × 10^k m, about a fifth of the table) at the
/// panel's bottom left, labelled in centimetres.
fn scale_bar(f: Frame, s: f64) -> Group {
    let raw = s / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    let len = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|l| *l <= raw)
        .unwrap_or(p);
    let y = -WALL_THICKNESS - 0.02 * s;
    let (a, b) = (Point2::new(0.0, y), Point2::new(len, y));
    let cm = len * 100.0;
    let text = if cm >= 1.0 {
        format!("{} cm", r(cm))
    } else {
        format!("{} mm", r(cm * 10.0))
    };
    Group::new()
        .add(segment(f, a, b, colour::OUTLINE, 0.004 * s))
        .add(label(
            f.x(len / 2.0),
            f.y(y) - 0.008 * s,
            0.022 * s,
            "middle",
            &text,
        ))
}

/// What a legend entry shows.
#[derive(Clone, Copy)]
enum Glyph {
    /// A disc with this fill and outline, the outline dashed or not.
    Disc(&'static str, &'static str, bool),
    /// A stroke of this colour, dashed or not.
    Stroke(&'static str, bool),
    /// Two thin lines, one above the other.
    TwoLines(&'static str, &'static str),
}

/// The legend's entries, in reading order.
const LEGEND: [(&str, Glyph); 8] = [
    (
        "target",
        Glyph::Disc(colour::TARGET, colour::OUTLINE, false),
    ),
    (
        "frontier (reachable)",
        Glyph::Disc(colour::FRONTIER, colour::OUTLINE, false),
    ),
    (
        "relocated (order)",
        Glyph::Disc("none", colour::PATH, false),
    ),
    (
        "predicted collision",
        Glyph::Disc("none", colour::PREDICTED, false),
    ),
    ("C-space disc", Glyph::Disc("none", colour::CSPACE, true)),
    ("plan path", Glyph::Stroke(colour::PATH, false)),
    ("baseline segment", Glyph::Stroke(colour::BASELINE, true)),
    (
        "Voronoi / Delaunay",
        Glyph::TwoLines(colour::VORONOI, colour::DELAUNAY),
    ),
];

/// The legend under the panels, four entries a row.
fn legend(top: f64, width: f64, s: f64) -> Group {
    let per_row = 4;
    let col_w = width / per_row as f64;
    let mut g = Group::new();
    for (k, (name, glyph)) in LEGEND.into_iter().enumerate() {
        let x = (k % per_row) as f64 * col_w + 0.03 * s;
        let y = top + 0.05 * s + (k / per_row) as f64 * 0.06 * s;
        g = g.add(draw_glyph(glyph, Point2::new(x, y), s)).add(label(
            x + 0.025 * s,
            y + 0.008 * s,
            0.024 * s,
            "start",
            name,
        ));
    }
    g
}

/// `glyph` centred at `at` (SVG user units).
fn draw_glyph(glyph: Glyph, at: Point2<f64>, s: f64) -> Group {
    let lw = 0.0015 * s;
    let dash = |dashed: bool| {
        if dashed {
            format!("{} {}", r(4.0 * lw), r(3.0 * lw))
        } else {
            "none".to_string()
        }
    };
    let line = |dy: f64, c: &str, width: f64| {
        Line::new()
            .set("x1", r(at.x - 0.015 * s))
            .set("y1", r(at.y + dy))
            .set("x2", r(at.x + 0.015 * s))
            .set("y2", r(at.y + dy))
            .set("stroke", c)
            .set("stroke-width", r(width))
    };
    match glyph {
        Glyph::Disc(fill, stroke, dashed) => Group::new().add(
            Circle::new()
                .set("cx", r(at.x))
                .set("cy", r(at.y))
                .set("r", r(0.012 * s))
                .set("fill", fill)
                .set("stroke", stroke)
                .set("stroke-width", r(2.0 * lw))
                .set("stroke-dasharray", dash(dashed)),
        ),
        Glyph::Stroke(c, dashed) => {
            Group::new().add(line(0.0, c, 3.0 * lw).set("stroke-dasharray", dash(dashed)))
        }
        Glyph::TwoLines(a, b) => {
            Group::new()
                .add(line(-0.006 * s, a, lw))
                .add(line(0.006 * s, b, lw))
        }
    }
}

fn circle(f: Frame, c: Point2<f64>, rad: f64, fill: &str, stroke: &str, lw: f64) -> Circle {
    Circle::new()
        .set("cx", f.x(c.x))
        .set("cy", f.y(c.y))
        .set("r", r(rad))
        .set("fill", fill)
        .set("stroke", stroke)
        .set("stroke-width", r(lw))
}

fn segment(f: Frame, a: Point2<f64>, b: Point2<f64>, stroke: &str, lw: f64) -> Line {
    Line::new()
        .set("x1", f.x(a.x))
        .set("y1", f.y(a.y))
        .set("x2", f.x(b.x))
        .set("y2", f.y(b.y))
        .set("stroke", stroke)
        .set("stroke-width", r(lw))
}
