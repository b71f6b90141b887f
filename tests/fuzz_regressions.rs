//! Inputs the fuzz targets (`fuzz/`, see the README's "Fuzzing") found crashing, pinned.
//! Damaged recordings are pinned in `crates/record/tests/corrupt.rs`.

use declutter::geom::Scene;
use declutter::plan::{Error, Planner, PlannerKind};

/// `planners`: a gripper (19 cm) nearly as wide as the table past its top wall, `home`
/// beyond the top-right corner. The resilient planner's sweep from `home` to the obstacle
/// crossed the target, which it then listed as a relocation; and with its swept disc kept
/// off the walls it found no path at all where the other planners plan. With physical
/// walls the baseline's straight segment from `home` runs into the top wall's end (the
/// 19 cm gripper cannot pass it), and so do all the resilient planner's straight edges from
/// `home`: those two say so in one line; min-rearrange and exact route round it.
#[test]
fn resilient_never_relocates_the_target_and_plans_past_walls_the_gripper_spans() {
    let s = Scene::from_json(
        r#"{"name":"fuzz","table":{"width":0.6385245273311967,"depth":0.6328474822303491,
            "open":["bottom","right","left"]},
            "gripper":{"radius":0.191557358199359,"home":[1.1627783607242808,0.6510545505580396]},
            "objects":[{"id":"o0","pos":[0.16276115402559915,0.275030581237546],
                        "radius":0.002407215654597017,"target":true},
                       {"id":"o1","pos":[0.28219403196907683,0.12394289210996462],
                        "radius":0.0003273659208301721}]}"#,
    )
    .unwrap();
    for k in PlannerKind::ALL {
        // Baseline's straight segment and resilient's straight legs both meet the wall.
        if matches!(k, PlannerKind::Baseline | PlannerKind::Resilient) {
            let e = k.plan(&s).unwrap_err();
            let expected = match &e {
                Error::CrossesWall(w) => k == PlannerKind::Baseline && w == "top",
                Error::Unroutable(o) => k == PlannerKind::Resilient && o == "o0",
                _ => false,
            };
            assert!(expected, "{k}: {e}");
            continue;
        }
        let plan = k.plan(&s).unwrap_or_else(|e| panic!("{k}: {e}"));
        assert!(!plan.relocations.contains(&s.target()), "{k}");
        assert!(plan.check(&s).feasible(), "{k}");
    }
}

/// `planners`: the same gripper on a table half as deep, ten tiny obstacles. The exact
/// planner's relocation order (the order its route enters the set) put first an obstacle
/// that reachability says is not reachable yet: the route reached it past the closed top
/// side's line. The order is now repaired to one reachability accepts.
#[test]
fn exact_orders_its_set_so_that_every_step_is_reachable() {
    let s = Scene::from_json(r#"{"name":"fuzz","table":{"width":0.6385245273311967,"depth":0.31584869482570854,"open":["bottom","right","left"]},"gripper":{"radius":0.191557358199359,"home":[1.1624665716548725,0.6510545505580396]},"objects":[{"id":"o0","pos":[0.16276115402559915,0.13751599617703428],"radius":0.0024992151343585173,"target":true},{"id":"o1","pos":[0.2929700772460785,0.020304731079586632],"radius":0.0001935205885662068},{"id":"o2","pos":[0.04523795499196988,0.08389377021181214],"radius":0.0025148354464532992},{"id":"o3","pos":[0.08843956869741776,0.18143648379352442],"radius":0.006451128895800301},{"id":"o4","pos":[0.3680906098732781,0.18207748289952608],"radius":0.006451128895800301},{"id":"o5","pos":[0.3680906098732781,0.14012818802254484],"radius":0.00011259611722325849},{"id":"o6","pos":[0.442139383928624,0.17216850423832739],"radius":0.005018218444157428},{"id":"o7","pos":[0.3491886859696766,0.08075624827190923],"radius":0.0004914763338103289},{"id":"o8","pos":[0.29296033398633436,0.14520798544905428],"radius":9.935564930624877e-05},{"id":"o9","pos":[0.04523795499196988,0.17235164684004214],"radius":0.005018218444157428},{"id":"o10","pos":[0.16320934397382886,0.09161467673673448],"radius":0.0025151427010032014}]}"#).unwrap();
    let plan = PlannerKind::Exact.plan(&s).unwrap();
    assert_eq!(plan.relocations.len(), 2);
    assert!(plan.check(&s).feasible(), "{:?}", plan.check(&s));
}
