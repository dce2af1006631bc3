use lab2car::tube_qp::*;
use std::time::Instant;
#[test]
fn scratch() {
    let mut p = TubeProblem::new(120, BoundSide::Upper);
    p.smoothing = 10.0;
    p.target = [4.0; 128];
    let mut out = TubeSolution::zeroed();
    for (name, warm) in [("none fixed", [0u8; 128]), ("x", [0u8; 128])] {
        let reps = 200000;
        let t = Instant::now();
        for _ in 0..reps {
            solve_tube(
                std::hint::black_box(&p),
                BoundSide::Upper,
                Some(&warm),
                0,
                &mut out,
            );
        }
        println!(
            "{name}: {:.3} us/solve, iters {}",
            t.elapsed().as_secs_f64() / reps as f64 * 1e6,
            out.iterations
        );
    }
    p.bound[60] = 1.0;
    let mut warm = [0u8; 128];
    warm[60] = 1;
    let reps = 200000;
    let t = Instant::now();
    for _ in 0..reps {
        solve_tube(
            std::hint::black_box(&p),
            BoundSide::Upper,
            Some(&warm),
            0,
            &mut out,
        );
    }
    println!(
        "one fixed: {:.3} us/solve, iters {}",
        t.elapsed().as_secs_f64() / reps as f64 * 1e6,
        out.iterations
    );
}
