//! The generator's presets keep the promises their docs make: valid scenes, the paper's
//! density condition (Eq. 1) between every object and its nearest neighbour, no way to the
//! target without relocation, the paper preset's target at the back behind a wall gap the
//! gripper cannot pass, its shelf scaled with N; and the same bytes for the same seed.

use declutter_geom::internals::PAPER_SHELF;
use declutter_geom::{generate, reachability, CSpace, GenParams, ObjIdx, Preset, Removed, Scene};

fn scene(preset: Preset, seed: u64, n: usize) -> Scene {
    Scene::new(generate(&GenParams::new(preset, seed, n)).expect("generator")).expect("valid")
}

#[test]
fn every_preset_gives_enclosed_scenes_that_meet_the_density_condition() {
    for preset in Preset::ALL {
        // The ring preset's fixed 0.5 m table holds about 85 obstacles; the paper's scales.
        let big = if preset == Preset::Paper { 100 } else { 30 };
        for (seed, n) in (0..40).map(|s| (s, 9)).chain([(1, 30), (2, big)]) {
            let s = scene(preset, seed, n);
            let objs = &s.doc().objects;
            assert_eq!(objs.len(), n + 1);
            let r = 2.0 * s.radius(s.target());
            for (i, a) in objs.iter().enumerate() {
                let nearest = objs
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(j, b)| {
                        let d =
                            ((a.pos[0] - b.pos[0]).powi(2) + (a.pos[1] - b.pos[1]).powi(2)).sqrt();
                        d - s.radius(ObjIdx(i as u32)) - s.radius(ObjIdx(j as u32))
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    nearest < r,
                    "{preset} seed {seed}: {} is {nearest} from its nearest neighbour (Eq. 1 needs < {r})",
                    a.id
                );
            }
            let cs = CSpace::new(&s);
            assert!(
                !reachability(&cs, &Removed::NONE).is_reachable(s.target()),
                "{preset} seed {seed}: the target is reachable without relocation"
            );
        }
    }
}

#[test]
fn the_paper_preset_puts_the_target_at_the_back_of_a_scaled_shelf() {
    for (seed, n) in [(0, 9), (5, 9), (3, 30), (4, 100)] {
        let doc = generate(&GenParams::paper(seed, n)).unwrap();
        let scale = (n as f64 / 9.0).sqrt().max(1.0);
        assert!((doc.table.width - PAPER_SHELF.0 * scale).abs() < 1e-5);
        assert!((doc.table.depth - PAPER_SHELF.1 * scale).abs() < 1e-5);
        let t = doc.objects.iter().find(|o| o.target).unwrap();
        let behind = doc.table.depth - t.pos[1] - t.radius.expect("generated objects are discs");
        assert!(
            (0.0..2.0 * doc.gripper.radius).contains(&behind),
            "seed {seed}: {behind} m behind the target"
        );
        assert!(doc.name.starts_with("gen-paper-"));
    }
}

#[test]
fn the_ring_preset_keeps_its_layout_and_the_presets_differ() {
    let ring = generate(&GenParams::ring(1, 9)).unwrap();
    assert_eq!(ring.name, "gen-s1-n9");
    assert_eq!((ring.table.width, ring.table.depth), (0.5, 0.5));
    let paper = generate(&GenParams::paper(1, 9)).unwrap();
    assert_ne!(ring.objects, paper.objects);
    assert_eq!(paper, generate(&GenParams::paper(1, 9)).unwrap());
    for p in Preset::ALL {
        assert_eq!(Preset::from_name(p.name()), Some(p));
    }
    assert_eq!(Preset::from_name("dense"), None);
}

/// `--shapes`: every object of the family's kinds with a preset disc's area (boxes of
/// aspect 1–3, polygons of 3–6 vertices), the scene valid, the target enclosed, the same
/// bytes for the same seed, and a disc family that is the disc generator's.
#[test]
fn shape_families_have_the_discs_areas_and_enclose_the_target() {
    use declutter_geom::{shaped_reachability, Shape, ShapeFamily, ShapeSpace};
    use std::f64::consts::PI;
    let (rmin, rmax) = (0.035 / 2.0, 0.05 / 2.0);
    for family in ShapeFamily::ALL {
        let mut kinds = std::collections::BTreeSet::new();
        for (preset, seed, n) in [
            (Preset::Paper, 0, 9),
            (Preset::Paper, 1, 30),
            (Preset::Ring, 2, 30),
        ] {
            let params = GenParams {
                shapes: family,
                ..GenParams::new(preset, seed, n)
            };
            let doc = generate(&params).unwrap();
            assert_eq!(
                doc,
                generate(&params).unwrap(),
                "{family:?}: not deterministic"
            );
            let outlines = doc.validate().unwrap();
            assert_eq!(doc.generated.unwrap().shapes, family);
            for (o, outline) in doc.objects.iter().zip(&outlines) {
                let area = match outline {
                    declutter_geom::Outline::Disc(r) => PI * r * r,
                    declutter_geom::Outline::Convex(p) => p.area(),
                };
                // Rounding sizes and vertices to 10 µm moves the area by well under 3 %.
                assert!(
                    (PI * rmin * rmin * 0.97..=PI * rmax * rmax * 1.03).contains(&area),
                    "{family:?} {}: area {area}",
                    o.id
                );
                let kind = match &o.shape {
                    None => "disc",
                    Some(Shape::Box { size, .. }) => {
                        let aspect = size[0] / size[1];
                        assert!(
                            (0.999..=3.001).contains(&aspect),
                            "{}: aspect {aspect}",
                            o.id
                        );
                        "box"
                    }
                    Some(Shape::Polygon { vertices }) => {
                        assert!((3..=6).contains(&vertices.len()), "{}", o.id);
                        "polygon"
                    }
                    Some(Shape::Disc { .. }) => panic!("{}: a disc is written as its radius", o.id),
                };
                kinds.insert(kind);
            }
            let space = ShapeSpace::new(&doc).unwrap();
            assert!(!shaped_reachability(&space, &Removed::NONE).is_reachable(space.target()));
            if family == ShapeFamily::Discs {
                assert_eq!(doc, generate(&GenParams::new(preset, seed, n)).unwrap());
            }
        }
        let want: &[&str] = match family {
            ShapeFamily::Discs => &["disc"],
            ShapeFamily::Boxes => &["box"],
            ShapeFamily::Polygons => &["polygon"],
            ShapeFamily::Mixed => &["box", "disc", "polygon"],
        };
        assert_eq!(kinds.into_iter().collect::<Vec<_>>(), want, "{family:?}");
    }
}
