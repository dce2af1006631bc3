//! The batch evaluation end to end on a short suite: the same seed gives
//! the same results bit for bit (any thread count), another seed differs,
//! and shards merged give the unsharded tables.
use lab2car_sim::eval::{jobs, run_jobs, shard, Entry};
use lab2car_sim::planners::{make, PlannerKind};
use lab2car_sim::report::{parse_runs_csv, rows_csv, runs_csv};
use lab2car_sim::results::aggregate;
use lab2car_sim::scenarios::suite_seeds;
use lab2car_sim::world::Family;

fn entries(seed: u64) -> Vec<Entry> {
    suite_seeds(&[Family::CutIn, Family::Lot], 1, seed)
        .into_iter()
        .map(|(f, s)| {
            let mut e = Entry::generated(f, s);
            e.duration = Some(6.0);
            e
        })
        .collect()
}

const PLANNERS: [PlannerKind; 2] = [PlannerKind::Idm, PlannerKind::AStar];

fn evaluate(seed: u64, threads: usize) -> String {
    let e = entries(seed);
    let j = jobs(&e, &PLANNERS);
    runs_csv(&run_jobs(&e, &j, &make, 0.0, threads, false).runs)
}

#[test]
fn same_seed_same_results_other_seed_differs_shards_merge() {
    let a = evaluate(3, 2);
    let b = evaluate(3, 1);
    assert_eq!(a, b, "thread count or run order changed the results");
    assert_ne!(a, evaluate(4, 2), "another seed gave the same results");
    // Two shards, parsed back and merged, give the same table rows.
    let e = entries(3);
    let all = jobs(&e, &PLANNERS);
    let mut merged = Vec::new();
    for i in 0..2 {
        let part = run_jobs(&e, &shard(all.clone(), i, 2), &make, 0.0, 2, false);
        merged.extend(parse_runs_csv(&runs_csv(&part.runs)).unwrap());
    }
    let whole = parse_runs_csv(&a).unwrap();
    assert_eq!(merged.len(), whole.len());
    assert_eq!(rows_csv(&aggregate(&merged)), rows_csv(&aggregate(&whole)));
}
