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
