//! Seeded generator of dense scenes (the paper's Section V.B setting).
//!
//! Portable by construction: a ChaCha8 stream, uniform doubles built from its bits, and only
//! `+ − × ÷ sqrt` (all correctly rounded in IEEE 754) — no `sin`, `cos` or other platform
//! math — so the same seed gives the same bytes everywhere.

use crate::cspace::CSpace;
use crate::error::{Error, Result};
use crate::reach::reachability;
use crate::removed::Removed;
use crate::scene::{Generated, Gripper, Object, Scene, SceneDoc, Side, Table};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

mod shapes;
pub use shapes::ShapeFamily;

/// Squared length below which a rejection-sampled direction is drawn again.
const MIN_SQUARED_NORM: f64 = 1e-6;

/// How the clutter is laid out: the named presets of `declutter gen --preset`.
///
/// Both grow the clutter outward from the target, each new object a gap in
/// [`GenParams::gap`] from an anchor object; the gap's upper bound (2 cm) is below the
/// smallest target diameter (3.5 cm), so neighbours satisfy the paper's density condition
/// (Eq. 1, `d_ij < r`), and every accepted scene is checked to have no collision-free way to
/// the target.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The paper's Section V.B setting (Fig. 4, Table IIa): a shelf [`PAPER_SHELF`] deep,
    /// walled at the back and the sides, open at the bottom, the target at the back with a
    /// wall gap behind it in [`GenParams::gap`] (too narrow for the gripper), the clutter
    /// grown towards the gripper. The paper reaches its 0.5 m table "only through the bottom
    /// half" with "the left and right sides not accessible" (Sections IV, V.B); side walls
    /// are our scene model's way to say so, and the shelf's width was chosen so the
    /// baseline relocates as many objects as in Table IIa (README, "Scene presets"). Larger
    /// N scales both sides by `sqrt(N / 9)`.
    Paper,
    /// Clutter grown freely around a target near the table's centre (the generator of
    /// earlier releases, byte for byte).
    Ring,
}

impl Preset {
    /// Every preset, in the order they are documented.
    pub const ALL: [Preset; 2] = [Preset::Paper, Preset::Ring];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Ring => "ring",
        }
    }

    /// The preset called `name`.
    pub fn from_name(name: &str) -> Option<Preset> {
        Preset::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The paper preset's shelf for N = 9, `(width, depth)` in metres.
pub const PAPER_SHELF: (f64, f64) = (0.173, 0.5);

/// [`GenParams::ring_scaled`]'s table side per `sqrt(N)`, metres: about 1.35 times the
/// side of a square holding N average discs, so the outward growth never fills it.
pub const RING_SCALED_SIDE: f64 = 0.078;

/// Parameters of [`generate`]; [`GenParams::new`] gives a preset's setting.
#[derive(Debug, Clone, PartialEq)]
pub struct GenParams {
    /// The layout.
    pub preset: Preset,
    /// RNG seed.
    pub seed: u64,
    /// Number of obstacles (the target comes on top).
    pub obstacles: usize,
    /// Table width, metres.
    pub width: f64,
    /// Table depth, metres.
    pub depth: f64,
    /// Object diameters are uniform in this range, metres.
    pub diameter: (f64, f64),
    /// Gripper radius, metres.
    pub gripper_radius: f64,
    /// Physical gaps between a new object and its anchor are uniform in this range, metres.
    pub gap: (f64, f64),
    /// The objects' shapes: discs (the paper's), or boxes, convex polygons or a mix of the
    /// same areas ([`ShapeFamily`]).
    pub shapes: ShapeFamily,
}

impl GenParams {
    /// `preset` in the paper's setting: diameters in [3.5, 5] cm, gripper radius 2 cm, a
    /// table open at the bottom: 0.5 m × 0.5 m (ring) or the [`PAPER_SHELF`] (paper).
    pub fn new(preset: Preset, seed: u64, obstacles: usize) -> GenParams {
        let (width, depth) = match preset {
            Preset::Ring => (0.5, 0.5),
            Preset::Paper => {
                let s = (obstacles as f64 / 9.0).sqrt().max(1.0);
                (q(PAPER_SHELF.0 * s), q(PAPER_SHELF.1 * s))
            }
        };
        GenParams {
            preset,
            seed,
            obstacles,
            width,
            depth,
            diameter: (0.035, 0.05),
            gripper_radius: 0.02,
            gap: (0.001, 0.02),
            shapes: ShapeFamily::Discs,
        }
    }

    /// [`Preset::Paper`] in the paper's setting.
    pub fn paper(seed: u64, obstacles: usize) -> GenParams {
        GenParams::new(Preset::Paper, seed, obstacles)
    }

    /// [`Preset::Ring`] in the paper's setting.
    pub fn ring(seed: u64, obstacles: usize) -> GenParams {
        GenParams::new(Preset::Ring, seed, obstacles)
    }

    /// The benches' dense scenes: [`Preset::Ring`] on a square table of side
    /// `max(0.5, 0.078·sqrt(N))` m, large enough for the obstacles at any N.
    pub fn ring_scaled(seed: u64, obstacles: usize) -> GenParams {
        let side = q((RING_SCALED_SIDE * (obstacles as f64).sqrt()).max(0.5));
        GenParams {
            width: side,
            depth: side,
            ..GenParams::ring(seed, obstacles)
        }
    }
}

struct Uniform(ChaCha8Rng);

impl Uniform {
    fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// A uniform direction by rejection in the unit disc.
    fn direction(&mut self) -> (f64, f64) {
        loop {
            let (u, v) = (self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            let s = u * u + v * v;
            // Too close to the centre for a well-conditioned direction: draw again.
            if s > MIN_SQUARED_NORM && s <= 1.0 {
                let l = s.sqrt();
                return (u / l, v / l);
            }
        }
    }
}

/// Round to 10 µm so scene files stay short; validity is checked on the rounded values.
fn q(v: f64) -> f64 {
    (v * 1e5).round() / 1e5
}

const ATTEMPTS: usize = 64;
const TRIES_PER_ANCHOR: usize = 30;

/// Generate a dense random scene: objects grow outward from the target (a Bridson-style
/// active list, each new object placed a small gap from an anchor), physically disjoint and
/// fully on the table, until the target cannot be reached without relocation (checked with
/// [`reachability`]); otherwise the attempt is redrawn.
///
/// # Errors
/// [`Error::Generate`] for out-of-range parameters, a table too small for the obstacles, or
/// when no enclosing layout was found in 64 attempts (e.g. too few obstacles).
pub fn generate(p: &GenParams) -> Result<SceneDoc> {
    let bad = |m: String| Err(Error::Generate(m));
    if !(p.width.is_finite() && p.depth.is_finite() && p.width > 0.0 && p.depth > 0.0) {
        return bad(format!(
            "table size must be positive, got {} x {}",
            p.width, p.depth
        ));
    }
    if !(p.diameter.0 > 0.0 && p.diameter.1 >= p.diameter.0) {
        return bad(format!(
            "diameter range must satisfy 0 < min <= max, got {:?}",
            p.diameter
        ));
    }
    if !(p.gap.0 >= 0.0 && p.gap.1 >= p.gap.0) {
        return bad(format!(
            "gap range must satisfy 0 <= min <= max, got {:?}",
            p.gap
        ));
    }
    if p.gripper_radius.is_nan() || p.gripper_radius <= 0.0 {
        return bad(format!(
            "gripper radius must be > 0, got {}",
            p.gripper_radius
        ));
    }
    if p.obstacles == 0 {
        return bad("at least one obstacle is needed to enclose the target".into());
    }
    if p.width < 2.0 * p.diameter.1 || p.depth < 2.0 * p.diameter.1 {
        return bad(format!(
            "table {} x {} is too small for objects of diameter up to {}",
            p.width, p.depth, p.diameter.1
        ));
    }
    let mut rng = Uniform(ChaCha8Rng::seed_from_u64(p.seed));
    let mut last_err = String::new();
    for _ in 0..ATTEMPTS {
        let tried = match p.shapes {
            ShapeFamily::Discs => attempt(p, &mut rng),
            family => shapes::attempt(p, family, &mut rng),
        };
        match tried {
            Ok(doc) => return Ok(doc),
            Err(m) => last_err = m,
        }
    }
    bad(format!(
        "{last_err} after {ATTEMPTS} attempts (seed {}, {} obstacles)",
        p.seed, p.obstacles
    ))
}

/// The target's centre for `preset`: near the table's centre (ring), or at the back with a
/// wall gap in [`GenParams::gap`] behind it (paper).
fn target_position(p: &GenParams, r0: f64, rng: &mut Uniform) -> [f64; 2] {
    // (`r0` is how far the target reaches towards the back wall: its radius, or a shape's
    // extent along +y.)
    let (w, d) = (p.width, p.depth);
    match p.preset {
        Preset::Ring => [
            q(rng.range(0.4 * w, 0.6 * w)),
            q(rng.range(0.4 * d, 0.6 * d)),
        ],
        Preset::Paper => {
            let x = q(rng.range(0.4 * w, 0.6 * w));
            [x, q(d - r0 - rng.range(p.gap.0, p.gap.1))]
        }
    }
}

/// One try at a scene: grow the packing from the target, then check that it encloses it.
fn attempt(p: &GenParams, rng: &mut Uniform) -> std::result::Result<SceneDoc, String> {
    let mut packing = Packing::new(p)?;
    let r0 = q(rng.range(p.diameter.0, p.diameter.1) / 2.0);
    let t = target_position(p, r0, rng);
    packing.add(t, r0);
    packing.grow(p, rng)?;
    let doc = packing.into_doc(p);
    let scene = Scene::new(doc.clone()).map_err(|e| format!("generated an invalid scene ({e})"))?;
    let cs = CSpace::new(&scene);
    if reachability(&cs, &Removed::NONE).is_reachable(scene.target()) {
        return Err("could not enclose the target".into());
    }
    Ok(doc)
}

/// The discs placed so far (the target first), bucketed in a grid of cells as wide as the
/// largest possible overlapping centre distance, and the ones still used as anchors.
struct Packing {
    pos: Vec<[f64; 2]>,
    rad: Vec<f64>,
    cells: Vec<Vec<u32>>,
    cell: f64,
    nx: usize,
    ny: usize,
    active: Vec<u32>,
}

impl Packing {
    fn new(p: &GenParams) -> std::result::Result<Packing, String> {
        let (w, d) = (p.width, p.depth);
        // Cell side ≥ the largest possible centre distance that can overlap (2 rmax).
        let cell = p.diameter.1;
        let (nx, ny) = (
            (w / cell).ceil() as usize + 1,
            (d / cell).ceil() as usize + 1,
        );
        if nx.saturating_mul(ny) > 400_000_000 {
            return Err(format!(
                "table {w} x {d} is too large for the generator's grid"
            ));
        }
        Ok(Packing {
            pos: Vec::with_capacity(p.obstacles + 1),
            rad: Vec::with_capacity(p.obstacles + 1),
            cells: vec![Vec::new(); nx * ny],
            cell,
            nx,
            ny,
            active: Vec::new(),
        })
    }

    fn cell_of(&self, x: f64, y: f64) -> usize {
        let (nx, ny) = (self.nx, self.ny);
        ((y / self.cell) as usize).min(ny - 1) * nx + ((x / self.cell) as usize).min(nx - 1)
    }

    /// Place a disc and make it an anchor.
    fn add(&mut self, c: [f64; 2], r: f64) {
        let id = self.pos.len() as u32;
        self.pos.push(c);
        self.rad.push(r);
        let k = self.cell_of(c[0], c[1]);
        self.cells[k].push(id);
        self.active.push(id);
    }

    /// Place obstacles next to random anchors until there are `p.obstacles`; an anchor
    /// that takes none in [`TRIES_PER_ANCHOR`] tries retires.
    fn grow(&mut self, p: &GenParams, rng: &mut Uniform) -> std::result::Result<(), String> {
        while self.pos.len() < p.obstacles + 1 {
            let k = pick_anchor(&self.active, rng).ok_or_else(|| table_full(p, self.pos.len()))?;
            let a = self.active[k] as usize;
            let r = q(rng.range(p.diameter.0, p.diameter.1) / 2.0);
            let placed = (0..TRIES_PER_ANCHOR).find_map(|_| {
                let (ux, uy) = rng.direction();
                let dist = self.rad[a] + r + rng.range(p.gap.0, p.gap.1);
                let c = [q(self.pos[a][0] + ux * dist), q(self.pos[a][1] + uy * dist)];
                self.fits(p, c, r).then_some(c)
            });
            match placed {
                Some(c) => self.add(c, r),
                None => {
                    self.active.swap_remove(k);
                }
            }
        }
        Ok(())
    }

    /// Whether a disc of radius `r` at `c` lies on the table at least the minimum gap from
    /// every disc placed.
    fn fits(&self, p: &GenParams, c: [f64; 2], r: f64) -> bool {
        if c[0] - r < 0.0 || c[0] + r > p.width || c[1] - r < 0.0 || c[1] + r > p.depth {
            return false;
        }
        let (cx, cy) = ((c[0] / self.cell) as usize, (c[1] / self.cell) as usize);
        for gy in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            for gx in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                for &j in &self.cells[gy * self.nx + gx] {
                    let o = self.pos[j as usize];
                    let (dx, dy) = (o[0] - c[0], o[1] - c[1]);
                    let s = self.rad[j as usize] + r + p.gap.0;
                    if dx * dx + dy * dy < s * s {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// The scene document: the target first, the table open at the bottom, `home` just
    /// below its middle.
    fn into_doc(self, p: &GenParams) -> SceneDoc {
        let objects = (self.pos.into_iter().zip(self.rad))
            .enumerate()
            .map(|(i, (pos, radius))| Object {
                id: object_id(i),
                pos,
                radius: Some(radius),
                shape: None,
                target: i == 0,
            })
            .collect();
        generated_doc(p, objects)
    }
}

/// The index in `active` of a random anchor, `None` when none is left: the packings' draw.
fn pick_anchor(active: &[u32], rng: &mut Uniform) -> Option<usize> {
    (!active.is_empty()).then(|| (rng.unit() * active.len() as f64) as usize % active.len())
}

/// The error of a packing that ran out of anchors with `placed` objects (the target among
/// them) on the table.
fn table_full(p: &GenParams, placed: usize) -> String {
    let fits = (RING_SCALED_SIDE * (p.obstacles as f64).sqrt() * 100.0).ceil() / 100.0;
    format!(
        "table {} x {} is full after {} of {} obstacles (a table of {fits} x {fits} m fits them: `gen --table auto`)",
        p.width,
        p.depth,
        placed - 1,
        p.obstacles
    )
}

/// The id of generated object `i`: `target`, then `o1`, `o2`, ...
fn object_id(i: usize) -> String {
    if i == 0 {
        "target".to_string()
    } else {
        format!("o{i}")
    }
}

/// The scene document of generated `objects` (the target first): named after the preset,
/// seed, size and shapes, the table open at the bottom, `home` just below its middle.
fn generated_doc(p: &GenParams, objects: Vec<Object>) -> SceneDoc {
    let g = p.gripper_radius;
    let family = match p.shapes {
        ShapeFamily::Discs => String::new(),
        f => format!("-{}", f.name()),
    };
    SceneDoc {
        name: match p.preset {
            Preset::Ring => format!("gen-s{}-n{}{family}", p.seed, p.obstacles),
            Preset::Paper => format!("gen-paper-s{}-n{}{family}", p.seed, p.obstacles),
        },
        table: Table {
            width: p.width,
            depth: p.depth,
            open: vec![Side::Bottom],
        },
        gripper: Gripper {
            radius: g,
            home: [q(p.width / 2.0), q(-(g + 0.01))],
        },
        objects,
        generated: Some(Generated {
            preset: p.preset,
            seed: p.seed,
            obstacles: p.obstacles,
            shapes: p.shapes,
        }),
    }
}
