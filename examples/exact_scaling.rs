//! Where the exact planner's search stops being practical: for each N, the share of dense
//! generated scenes (`GenParams::ring_scaled`, the benches' recipe) whose minimum
//! relocation set it finds within its budget, how often the crossing graph's lower bound
//! already equals that minimum, and the median and worst wall time of the search alone
//! (found or given up).
//!
//! `cargo run --release --example exact_scaling -- SEEDS` runs seeds `0..SEEDS` (default 10;
//! a third of them, at least one, from N = 3000 up) for N = 100, 300, 500, 1000, 3000,
//! 10000. The README's table was made with the default. Wall times vary from run to run;
//! the criterion benches (`cargo bench --bench planner -- exact_search`) are the reference.

use declutter::geom::internals::CrossingGraph;
use declutter::geom::{generate, CSpace, GenParams, Removed, Scene};
use declutter::plan::minimum_sets;
use std::time::Instant;

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("a whole number of seeds"))
        .unwrap_or(10);
    println!("| N | solved | bound = minimum | median | worst |");
    println!("|---|---|---|---|---|");
    for n in [100usize, 300, 500, 1000, 3000, 10_000] {
        let count = if n >= 3000 { (seeds / 3).max(1) } else { seeds };
        let (mut solved, mut tight, mut times) = (0, 0, Vec::new());
        for seed in 0..count {
            let doc = generate(&GenParams::ring_scaled(seed + n as u64, n)).expect("generator");
            let scene = Scene::new(doc).expect("a generated scene is valid");
            let cs = CSpace::new(&scene);
            let bound = CrossingGraph::new(&cs, &Removed::NONE)
                .and_then(|g| g.lower_bound(&Removed::NONE, scene.target()));
            let start = Instant::now();
            let sets = minimum_sets(&cs, scene.target(), 1);
            times.push(start.elapsed().as_secs_f64());
            if let Ok(sets) = sets {
                solved += 1;
                tight += usize::from(bound == Some(sets[0].len() as u32));
            }
        }
        times.sort_by(f64::total_cmp);
        println!(
            "| {n} | {solved} of {count} | {tight} | {:.1} ms | {:.1} ms |",
            1e3 * times[times.len() / 2],
            1e3 * times[times.len() - 1]
        );
    }
}
