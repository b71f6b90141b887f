//! The figures' one palette, line weights and number precision.

/// Colours, as SVG colour strings.
pub(crate) mod colour {
    pub const TABLE: &str = "#f6f3ec";
    pub const WALL: &str = "#5c5c5c";
    pub const OPEN_SIDE: &str = "#2e8b57";
    pub const VORONOI: &str = "#8f9ba8";
    pub const CSPACE: &str = "#7d8a96";
    pub const DELAUNAY: &str = "#4a7fd0";
    pub const OBJECT: &str = "#ffffff";
    pub const FRONTIER: &str = "#c9ced6";
    pub const OUTLINE: &str = "#2b2b2b";
    pub const TARGET: &str = "#2f6fcf";
    pub const PATH: &str = "#d62728";
    pub const BASELINE: &str = "#444444";
    pub const PREDICTED: &str = "#ff8c00";
    pub const TEXT: &str = "#222222";
    pub const GRID: &str = "#e3e3e3";
    pub const PAPER: &str = "#000000";
    /// One per planner, in [`declutter_plan::PlannerKind::ALL`] order.
    pub const SERIES: [&str; 4] = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd"];
}

/// Round to 10 µm in figure units (metres in the scene figure; pixels in plots get the same
/// treatment, far below what shows), with `-0` printed as `0`, so numbers in the files are
/// short and identical on every platform.
pub(crate) fn r(v: f64) -> f64 {
    (v * 1e5).round() / 1e5 + 0.0
}

/// The font family of every label.
pub(crate) const FONT: &str = "Helvetica, Arial, sans-serif";
