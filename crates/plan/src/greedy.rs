//! A greedy set of relocations that frees the target, in an executable order: the fallback
//! where the exact search is past its budget (a huge scene). Not minimum — approximate by
//! design, and said so wherever it is used.
//!
//! Each step removes one disc that is reachable now (exact reachability, on crops first),
//! choosing among them the one that lowers the [`CrossingGraph`]'s bound on the relocations
//! still needed the most, then the nearest to the target, then the lowest index. It stops
//! as soon as the target is reachable. Every step removes a disc, and with every other disc
//! removed the target is reachable, so it stops within the disc count; every disc is
//! reachable at its turn by construction. Each step costs one walk of the crossing graph
//! and a few crop reachabilities.

use crate::plan::reachable_now;
use declutter_geom::internals::CrossingGraph;
use declutter_geom::{CSpace, ObjIdx, Removed};

/// Budget: the crossing graph's bound on the steps times the discs. Each step proves its
/// disc reachable, on crops where they suffice but on the whole table where the corridor
/// of removed discs winds out of them — 0.2 s a step at N = 10⁵, whose 150-odd steps would
/// take 30 s or more; past the budget the greedy gives up at once (5·10⁶: about 500 steps
/// at N = 10⁴, 50 at N = 10⁵).
pub(crate) const GREEDY_WORK: usize = 5_000_000;

/// Discs to remove, in order, besides those flagged in `base` (gone already; may be shorter
/// than the disc list), until `target` is reachable: each reachable at its turn. `None`
/// past the [`GREEDY_WORK`] budget, or when some step finds no reachable disc — impossible
/// in a valid scene (an open side, so the target is reachable once everything else is
/// gone), kept as an answer rather than a panic.
pub(crate) fn greedy_set_after(cs: &CSpace, target: ObjIdx, base: &Removed) -> Option<Vec<ObjIdx>> {
    let index = cs.index();
    let graph = CrossingGraph::new(cs, base);
    let mut removed = base.clone();
    let steps = graph
        .as_ref()
        .map_or(Some(1), |g| g.lower_bound(&removed, target))?;
    if (steps as usize).saturating_mul(cs.len()) > GREEDY_WORK {
        return None;
    }
    let reachable = |removed: &Removed, d: ObjIdx| reachable_now(cs, &index, removed, d);
    let mut order = Vec::new();
    while !reachable(&removed, target) {
        // By bound (no walk last), then distance to the target, then index.
        let mut candidates: Vec<((bool, Option<u32>), f64, ObjIdx)> = match &graph {
            Some(g) => g.expand(&removed, target).children,
            None => (0..cs.len())
                .filter(|&i| !removed.contains_index(i))
                .map(|i| (ObjIdx(i as u32), Some(0)))
                .collect(),
        }
        .into_iter()
        .filter(|&(d, _)| d != target)
        .map(|(d, bound)| {
            let key = (bound.is_none(), bound);
            (key, (cs.disc(d).c - cs.disc(target).c).norm(), d)
        })
        .collect();
        candidates.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        let (_, _, d) = candidates
            .into_iter()
            .find(|&(_, _, d)| reachable(&removed, d))?;
        removed.insert(d);
        order.push(d);
    }
    Some(order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::minimum_sets;
    use declutter_geom::{generate, reachability, GenParams, Preset, Scene};

    #[test]
    fn greedy_sets_free_the_target_in_an_executable_order_and_are_never_below_the_minimum() {
        let (mut equal, mut cases) = (0, 0);
        for seed in 0..40u64 {
            let (preset, n) =
                [(Preset::Paper, 9), (Preset::Ring, 30), (Preset::Ring, 80)][seed as usize % 3];
            let scene = Scene::new(generate(&GenParams::new(preset, seed, n)).unwrap()).unwrap();
            let cs = CSpace::new(&scene);
            let target = scene.target();
            let order = greedy_set_after(&cs, target, &Removed::NONE).expect("a valid scene");
            let mut removed = Removed::with_capacity(cs.len());
            for &d in &order {
                assert!(
                    reachability(&cs, &removed).is_reachable(d),
                    "{preset} seed {seed}: {d:?} not reachable at its turn"
                );
                removed.insert(d);
            }
            assert!(reachability(&cs, &removed).is_reachable(target));
            let minimum = minimum_sets(&cs, target, 1).unwrap()[0].len();
            assert!(order.len() >= minimum);
            equal += usize::from(order.len() == minimum);
            cases += 1;
        }
        // Not a promise, a measure of the heuristic: it is usually minimum on these.
        assert!(
            equal * 10 >= cases * 9,
            "greedy minimum on {equal} of {cases}"
        );
    }
}
