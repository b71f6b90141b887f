//! The paper's Fig. 2 for any scene: one panel per plan, side by side, to scale (one SVG
//! user unit is one metre), each cropped to the clutter and the paths, with a title
//! wrapped to the panel, a scale bar and a shared legend; text and lines are sized in output
//! pixels at the figure's own width, so it reads at 100 %.
//!
//! Drawn per panel, back to front: the table, its Voronoi diagram (of the centroids,
//! clipped to the table), the C-space (each object's dilated disc dashed, each closed
//! side's wall grown by the gripper's radius as a shaded dashed band), the Delaunay graph, the objects
//! (frontier shaded, target blue, relocated ones outlined red and numbered in order,
//! predicted collisions ringed orange), walls and open sides, the baseline's segment
//! (dashed) and the plan's path (red), and `home`.
//!
//! Boxes and polygons are drawn as their real outlines, their C-space as the outline
//! dilated by the gripper (edges offset, vertices rounded: [`Outline::rounded_boundary`],
//! points on the exact curve every 1/48 turn), the frontier by the exact shaped
//! reachability; predicted collisions take discs only so far, so a shaped scene's panels
//! ring none and their titles say so.

use crate::axes::label;
use crate::style::{colour, r};
use declutter_geom::{
    reachability, shaped_reachability, voronoi_cells, CSpace, DelaunayGraph, ObjIdx, Outline,
    Removed, Scene, ShapeSpace, Side,
};
use declutter_plan::{Motion, Plan};
use nalgebra::Point2;
use svg::node::element::{Circle, ClipPath, Group, Line, Polygon, Polyline, Rectangle};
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

/// Output pixels across each panel's crop (the figure's width is this per panel).
const PANEL_PX: f64 = 330.0;
/// Text sizes, output pixels.
const TITLE_PX: f64 = 13.0;
const LABEL_PX: f64 = 11.0;
const LEGEND_PX: f64 = 12.0;
/// An average glyph's width in a sans-serif font, as a fraction of its size (for fitting
/// titles; generous, so that a title measured to fit does fit).
const GLYPH_WIDTH: f64 = 0.6;

/// What a panel shows: the clutter (every C-space disc), every path drawn and `home`, with a
/// margin — cropped to the table, its walls and `home` — and the figure's scale: metres per
/// output pixel.
struct Extent {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    /// Metres per output pixel: text and line widths are set in pixels through it.
    u: f64,
}

impl Extent {
    fn of(scene: &Scene, cs: &CSpace, panels: &[Panel<'_>]) -> Extent {
        let g = scene.gripper_radius();
        let h = scene.home();
        let (mut lo, mut hi) = (Point2::new(h.x - g, h.y - g), Point2::new(h.x + g, h.y + g));
        let mut take = |p: Point2<f64>, r: f64| {
            (lo.x, lo.y) = (lo.x.min(p.x - r), lo.y.min(p.y - r));
            (hi.x, hi.y) = (hi.x.max(p.x + r), hi.y.max(p.y + r));
        };
        for d in cs.discs() {
            take(d.c, d.r);
        }
        for p in panels {
            let base = p.baseline.map(|b| b.path.as_slice()).unwrap_or_default();
            for &q in p.plan.path.iter().chain(base) {
                take(q, 0.0);
            }
        }
        let margin = 0.05 * (hi.x - lo.x).max(hi.y - lo.y);
        let whole = scene.walls().extent();
        let (x0, y0) = (
            (lo.x - margin).max(whole.lo.x.min(h.x - g) - margin),
            (lo.y - margin).max(whole.lo.y.min(h.y - g) - margin),
        );
        let (x1, y1) = (
            (hi.x + margin).min(whole.hi.x + margin),
            (hi.y + margin).min(whole.hi.y + margin),
        );
        Extent {
            x0,
            y0,
            x1,
            y1,
            u: (x1 - x0) / PANEL_PX,
        }
    }
    fn width(&self) -> f64 {
        self.x1 - self.x0
    }
    fn height(&self) -> f64 {
        self.y1 - self.y0
    }
    /// `px` output pixels in figure units (metres).
    fn px(&self, px: f64) -> f64 {
        px * self.u
    }
}

/// `text` broken at spaces into lines of at most `chars` characters (a word longer than a
/// line gets a line of its own).
fn wrap(text: &str, chars: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(l) if l.chars().count() + 1 + word.chars().count() <= chars => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// A panel's title: the planner, what it relocates and its predicted collisions.
fn title(scene: &Scene, plan: &Plan) -> String {
    let names = plan.relocation_ids(scene).join(", ");
    let relocate = format!(
        "{}: relocate {} ({})",
        plan.planner.name(),
        plan.relocations.len(),
        if names.is_empty() { "none" } else { &names },
    );
    if scene.has_shapes() {
        return format!("{relocate}; collisions not predicted on boxes and polygons");
    }
    let predicted = plan.predict(scene, Motion::Routed).len();
    format!(
        "{relocate}, {} predicted collision{}",
        predicted,
        if predicted == 1 { "" } else { "s" },
    )
}

/// How many characters of `px`-pixel text fit in a panel.
fn chars_per_line(px: f64) -> usize {
    (PANEL_PX / (GLYPH_WIDTH * px)).floor() as usize
}

/// Panel coordinates: scene metres to SVG user units (y down), for the panel at `dx`
/// whose crop's top edge is drawn at `top`.
#[derive(Clone, Copy)]
struct Frame {
    dx: f64,
    x0: f64,
    y1: f64,
    top: f64,
    /// Metres per output pixel.
    u: f64,
}

impl Frame {
    fn x(&self, x: f64) -> f64 {
        r(self.dx + x - self.x0)
    }
    fn y(&self, y: f64) -> f64 {
        r(self.top + self.y1 - y)
    }
    fn points(&self, pts: &[Point2<f64>]) -> String {
        pts.iter()
            .map(|p| format!("{},{}", self.x(p.x), self.y(p.y)))
            .collect::<Vec<_>>()
            .join(" ")
    }
    /// `px` output pixels in figure units.
    fn px(&self, px: f64) -> f64 {
        px * self.u
    }
}

/// The figure: `panels` side by side, each cropped to the clutter and the paths, a title
/// above each (wrapped to the panel), a scale bar under each, and a shared legend. Text is
/// sized in output pixels (13 px titles, 11 px labels, 12 px legend) at the figure's own
/// width, 330 px per panel.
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
    let shared = Shared::of(scene);
    let e = Extent::of(scene, &shared.cs, panels);
    let titles: Vec<Vec<String>> = panels
        .iter()
        .map(|p| wrap(&title(scene, p.plan), chars_per_line(TITLE_PX)))
        .collect();
    let lines = titles.iter().map(Vec::len).max().unwrap_or(1) as f64;
    let title_h = e.px(TITLE_PX * (1.3 * lines + 0.6));
    let bar_h = e.px(LABEL_PX * 3.2);
    let gap = e.px(24.0);
    let n = panels.len().max(1) as f64;
    let total_w = e.width() * n + gap * (n - 1.0);
    let legend_h = e.px(LEGEND_PX * 1.6) * (LEGEND.len().div_ceil(legend_columns(n)) as f64 + 1.0);
    let total_h = title_h + e.height() + bar_h + legend_h;
    let mut doc = Document::new()
        .set("viewBox", (0, 0, r(total_w), r(total_h)))
        .set("width", r(total_w / e.u).round())
        .set("height", r(total_h / e.u).round())
        .add(
            Rectangle::new()
                .set("width", r(total_w))
                .set("height", r(total_h))
                .set("fill", "#ffffff"),
        );
    for (k, (p, t)) in panels.iter().zip(&titles).enumerate() {
        let f = Frame {
            dx: k as f64 * (e.width() + gap),
            x0: e.x0,
            y1: e.y1,
            top: title_h,
            u: e.u,
        };
        let clip = format!("panel{k}");
        doc = doc
            .add(
                ClipPath::new().set("id", clip.as_str()).add(
                    Rectangle::new()
                        .set("x", f.x(e.x0))
                        .set("y", f.y(e.y1))
                        .set("width", r(e.width()))
                        .set("height", r(e.height())),
                ),
            )
            .add(panel(scene, &shared, p, f).set("clip-path", format!("url(#{clip})")))
            .add(title_lines(
                t,
                f.x(e.x0) + f.px(2.0),
                f.px(TITLE_PX * 1.3),
                f,
            ))
            .add(scale_bar(f, &e));
    }
    doc.add(legend(title_h + e.height() + bar_h, total_w, n, e.u))
}

/// The title's lines, left-aligned at `x`, one under another from the figure's top.
fn title_lines(lines: &[String], x: f64, step: f64, f: Frame) -> Group {
    let mut g = Group::new();
    for (k, line) in lines.iter().enumerate() {
        g = g.add(label(
            x,
            step * (k as f64 + 1.0),
            f.px(TITLE_PX),
            "start",
            line,
        ));
    }
    g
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
        // A shaped scene's C-space discs are the objects' bounding discs (for the crop).
        let cs = CSpace::new(scene);
        let frontier = if scene.has_shapes() {
            let space = ShapeSpace::new(scene.doc()).expect("a validated scene's shape space");
            shaped_reachability(&space, &Removed::NONE).flags().to_vec()
        } else {
            reachability(&cs, &Removed::NONE).flags().to_vec()
        };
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

/// One planner's panel (clipped to its crop): the structure under everything, the objects
/// and sides, and the paths.
fn panel(scene: &Scene, sh: &Shared, p: &Panel<'_>, f: Frame) -> Group {
    let g = structure(Group::new(), scene, sh, f)
        .add(objects(scene, sh, p.plan, f))
        .add(sides(scene, f));
    paths(g, scene, p, f)
}

/// `g` with the table, the Voronoi cells, the dashed C-space — every object's dilated disc
/// and each closed side's band, the walls grown by the gripper's radius — and the Delaunay
/// edges.
fn structure(mut g: Group, scene: &Scene, sh: &Shared, f: Frame) -> Group {
    let lw = f.px(0.8);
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
    let dash = format!("{} {}", r(3.0 * lw), r(2.0 * lw));
    for (i, disc) in scene.indices().zip(sh.cs.discs()) {
        let outline = if scene.has_shapes() {
            outline(
                f,
                scene,
                i,
                scene.gripper_radius(),
                "none",
                colour::CSPACE,
                lw,
            )
        } else {
            OutlineNode::Circle(circle(f, disc.c, disc.r, "none", colour::CSPACE, lw))
        };
        g = g.add(outline.set("stroke-dasharray", dash.as_str()));
    }
    // The walls' C-space: where the gripper's centre may not go, as the discs show it for
    // the objects (the same boxes the planners and the simulator use).
    for (_, b) in sh.cs.walls().rects() {
        g = g.add(
            Rectangle::new()
                .set("x", f.x(b.lo.x))
                .set("y", f.y(b.hi.y))
                .set("width", r(b.width()))
                .set("height", r(b.depth()))
                .set("fill", colour::CSPACE)
                .set("fill-opacity", 0.12)
                .set("stroke", colour::CSPACE)
                .set("stroke-width", r(lw))
                .set("stroke-dasharray", dash.as_str()),
        );
    }
    for (a, b) in sh.graph.edges() {
        let (pa, pb) = (scene.centre(a), scene.centre(b));
        g = g.add(segment(f, pa, pb, colour::DELAUNAY, lw).set("stroke-opacity", 0.7));
    }
    g
}

/// `g` with the baseline's segment (dashed, on other planners' panels), the plan's path and
/// the gripper at `home`.
fn paths(mut g: Group, scene: &Scene, p: &Panel<'_>, f: Frame) -> Group {
    let lw = f.px(1.0);
    if let Some(b) = p.baseline.filter(|b| b.planner != p.plan.planner) {
        g = g.add(
            Polyline::new()
                .set("points", f.points(&b.path))
                .set("fill", "none")
                .set("stroke", colour::BASELINE)
                .set("stroke-width", r(1.5 * lw))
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
            .set("stroke-width", r(2.5 * lw))
            .set("stroke-linejoin", "round"),
    )
    .add(circle(f, home, g_r, "none", colour::OUTLINE, 1.5 * lw))
    .add(label(
        f.x(home.x + g_r) + f.px(4.0),
        f.y(home.y) + f.px(LABEL_PX * 0.35),
        f.px(LABEL_PX),
        "start",
        "home",
    ))
}

/// The objects: physical discs (frontier shaded, target blue), relocations outlined red with
/// their order, predicted collisions ringed orange.
fn objects(scene: &Scene, sh: &Shared, plan: &Plan, f: Frame) -> Group {
    let lw = f.px(0.8);
    let mut g = Group::new();
    for i in scene.indices() {
        let fill = if i == scene.target() {
            colour::TARGET
        } else if sh.frontier[i.index()] {
            colour::FRONTIER
        } else {
            colour::OBJECT
        };
        g = g.add(outline(f, scene, i, 0.0, fill, colour::OUTLINE, lw));
    }
    // The prediction of the default (routed) motion, as `declutter plan` prints it (discs
    // only so far).
    let predicted = if scene.has_shapes() {
        Vec::new()
    } else {
        plan.predict(scene, Motion::Routed)
    };
    for c in &predicted {
        g = g.add(circle(
            f,
            scene.centre(c.object),
            scene.radius(c.object) + f.px(3.0),
            "none",
            colour::PREDICTED,
            f.px(2.0),
        ));
    }
    for (k, &i) in plan.relocations.iter().enumerate() {
        g = g.add(relocated(scene, i, k + 1, f));
    }
    g
}

fn relocated(scene: &Scene, i: ObjIdx, order: usize, f: Frame) -> Group {
    let c = scene.centre(i);
    Group::new()
        .add(outline(f, scene, i, 0.0, "none", colour::PATH, f.px(2.5)))
        .add(label(
            f.x(c.x),
            f.y(c.y) + f.px(LABEL_PX * 0.35),
            f.px(LABEL_PX),
            "middle",
            &order.to_string(),
        ))
}

/// Walls as dark bands, open sides as dashed green lines.
fn sides(scene: &Scene, f: Frame) -> Group {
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
            g = g.add(segment(f, a, b, colour::OPEN_SIDE, f.px(2.0)).set(
                "stroke-dasharray",
                format!("{} {}", r(f.px(8.0)), r(f.px(4.0))),
            ));
        }
    }
    g
}

/// A bar of a round length (1, 2 or 5 × 10^k m, at most a quarter of the crop) under the
/// panel's bottom left, labelled in centimetres (or millimetres).
fn scale_bar(f: Frame, e: &Extent) -> Group {
    let raw = e.width() / 4.0;
    let p = 10f64.powf(raw.log10().floor());
    let len = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|l| *l <= raw)
        .unwrap_or(p);
    let y = e.y0 - f.px(LABEL_PX * 0.9);
    let x = e.x0 + f.px(4.0);
    let (a, b) = (Point2::new(x, y), Point2::new(x + len, y));
    let cm = len * 100.0;
    let text = if cm >= 1.0 {
        format!("{} cm", r(cm))
    } else {
        format!("{} mm", r(cm * 10.0))
    };
    Group::new()
        .add(segment(f, a, b, colour::OUTLINE, f.px(2.0)))
        .add(label(
            f.x(x + len) + f.px(6.0),
            f.y(y) + f.px(LABEL_PX * 0.35),
            f.px(LABEL_PX),
            "start",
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
    /// A shaded band with a dashed outline.
    Band(&'static str),
}

/// The legend's entries, in reading order.
const LEGEND: [(&str, Glyph); 9] = [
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
    ("C-space of a wall", Glyph::Band(colour::CSPACE)),
    ("plan path", Glyph::Stroke(colour::PATH, false)),
    ("baseline segment", Glyph::Stroke(colour::BASELINE, true)),
    (
        "Voronoi / Delaunay",
        Glyph::TwoLines(colour::VORONOI, colour::DELAUNAY),
    ),
];

/// Legend columns for a figure of `panels` panels: as many as fit at [`LEGEND_PX`].
fn legend_columns(panels: f64) -> usize {
    let longest = LEGEND.iter().map(|(n, _)| n.len()).max().unwrap_or(1) as f64;
    let col_px = longest * GLYPH_WIDTH * LEGEND_PX + 40.0;
    ((panels * PANEL_PX / col_px).floor() as usize).clamp(1, LEGEND.len())
}

/// The legend under the panels, in as many columns as fit.
fn legend(top: f64, width: f64, panels: f64, u: f64) -> Group {
    let per_row = legend_columns(panels);
    let col_w = width / per_row as f64;
    let px = |v: f64| v * u;
    let mut g = Group::new();
    for (k, (name, glyph)) in LEGEND.into_iter().enumerate() {
        let x = (k % per_row) as f64 * col_w + px(16.0);
        let y = top + px(LEGEND_PX * 1.6) * ((k / per_row) as f64 + 1.0);
        g = g.add(draw_glyph(glyph, Point2::new(x, y), u)).add(label(
            x + px(16.0),
            y + px(LEGEND_PX * 0.35),
            px(LEGEND_PX),
            "start",
            name,
        ));
    }
    g
}

/// `glyph` centred at `at` (SVG user units; `u` metres per output pixel).
fn draw_glyph(glyph: Glyph, at: Point2<f64>, u: f64) -> Group {
    let px = |v: f64| v * u;
    let lw = px(1.0);
    let dash = |dashed: bool| {
        if dashed {
            format!("{} {}", r(4.0 * lw), r(3.0 * lw))
        } else {
            "none".to_string()
        }
    };
    let line = |dy: f64, c: &str, width: f64| {
        Line::new()
            .set("x1", r(at.x - px(9.0)))
            .set("y1", r(at.y + dy))
            .set("x2", r(at.x + px(9.0)))
            .set("y2", r(at.y + dy))
            .set("stroke", c)
            .set("stroke-width", r(width))
    };
    match glyph {
        Glyph::Disc(fill, stroke, dashed) => Group::new().add(
            Circle::new()
                .set("cx", r(at.x))
                .set("cy", r(at.y))
                .set("r", r(px(6.0)))
                .set("fill", fill)
                .set("stroke", stroke)
                .set("stroke-width", r(1.5 * lw))
                .set("stroke-dasharray", dash(dashed)),
        ),
        Glyph::Stroke(c, dashed) => {
            Group::new().add(line(0.0, c, 2.5 * lw).set("stroke-dasharray", dash(dashed)))
        }
        Glyph::TwoLines(a, b) => Group::new()
            .add(line(-px(3.0), a, lw))
            .add(line(px(3.0), b, lw)),
        Glyph::Band(c) => Group::new().add(
            Rectangle::new()
                .set("x", r(at.x - px(9.0)))
                .set("y", r(at.y - px(4.0)))
                .set("width", r(px(18.0)))
                .set("height", r(px(8.0)))
                .set("fill", c)
                .set("fill-opacity", 0.12)
                .set("stroke", c)
                .set("stroke-width", r(lw))
                .set("stroke-dasharray", dash(true)),
        ),
    }
}

/// A drawn outline: a disc's circle or a box's or polygon's polygon.
enum OutlineNode {
    Circle(Circle),
    Polygon(Polygon),
}

impl OutlineNode {
    fn set(self, name: &str, value: &str) -> OutlineNode {
        match self {
            OutlineNode::Circle(c) => OutlineNode::Circle(c.set(name, value)),
            OutlineNode::Polygon(p) => OutlineNode::Polygon(p.set(name, value)),
        }
    }
}

impl From<OutlineNode> for Box<dyn svg::Node> {
    fn from(o: OutlineNode) -> Box<dyn svg::Node> {
        match o {
            OutlineNode::Circle(c) => Box::new(c),
            OutlineNode::Polygon(p) => Box::new(p),
        }
    }
}

/// Object `i`'s outline dilated by `extra` (0: the object itself; the gripper's radius:
/// its C-space outline): a circle for a disc, a polygon through points on the rounded
/// outline for a box or a polygon.
fn outline(
    f: Frame,
    scene: &Scene,
    i: ObjIdx,
    extra: f64,
    fill: &str,
    stroke: &str,
    lw: f64,
) -> OutlineNode {
    let c = scene.centre(i);
    match scene.outline(i) {
        Outline::Disc(rad) => OutlineNode::Circle(circle(f, c, rad + extra, fill, stroke, lw)),
        o => {
            let pts: Vec<Point2<f64>> = (o.rounded_boundary(extra, 48).iter())
                .map(|v| c + v)
                .collect();
            OutlineNode::Polygon(
                Polygon::new()
                    .set("points", f.points(&pts))
                    .set("fill", fill)
                    .set("stroke", stroke)
                    .set("stroke-width", r(lw)),
            )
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
