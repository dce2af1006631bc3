//! No input, valid or not, panics or leaves a half-written baseline:
//! property tests over arbitrary bit patterns for every field.

mod common;
use common::*;
use lab2car::{fit_baseline, Baseline, Params, Sketch, Status, Waypoint};
use proptest::prelude::*;

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e3f64..1e3,
        1 => any::<u64>().prop_map(f64::from_bits),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(0.0),
        1 => -1e9f64..1e9,
    ]
}

/// Finite but arbitrary coordinates, including huge, tiny and repeated ones.
fn finite_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -1e3f64..1e3,
        1 => Just(0.0),
        1 => Just(1.0),
        1 => -1e7f64..1e7,
        1 => -1e-6f64..1e-6,
    ]
}

fn any_sketch() -> impl Strategy<Value = Sketch> {
    let point = prop_oneof![
        3 => (finite_f64(), finite_f64(), finite_f64()),
        1 => (any_f64(), any_f64(), any_f64()),
    ];
    (
        prop_oneof![3 => 0u32..=65, 1 => any::<u32>()],
        prop_oneof![3 => 0u32..=1, 1 => any::<u32>()],
        prop_oneof![
            3 => proptest::collection::vec((finite_f64(), finite_f64(), 0.0f64..1.0), 64),
            1 => proptest::collection::vec(point, 64),
        ],
    )
        .prop_map(|(count, ts, pts)| {
            let mut s = Sketch {
                count,
                has_timestamps: ts,
                ..Sketch::default()
            };
            let mut time = 0.0;
            for (dst, (x, y, t)) in s.points.iter_mut().zip(pts) {
                // Mostly increasing timestamps, sometimes not.
                time += t;
                *dst = Waypoint {
                    x,
                    y,
                    t: if t > 0.95 { -time } else { time },
                };
            }
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn fit_and_queries_never_panic(sketch in any_sketch(), heading in proptest::option::of(any_f64()),
                                   dist in any_f64(), creg in any_f64(), ext in any_f64(),
                                   queries in proptest::collection::vec((any_f64(), any_f64()), 8)) {
        let mut params = Params::default();
        if dist.is_finite() && dist.abs() < 60.0 { params.baseline.dist_max = dist.abs().max(0.1); }
        if creg.is_finite() && creg.abs() < 100.0 { params.baseline.c_reg = creg.abs().max(1e-3); }
        if ext.is_finite() && ext.abs() < 200.0 { params.baseline.extension_behind = ext.abs(); }
        let mut b = Box::new(Baseline::zeroed());
        let before = b.clone();
        let st = fit_baseline(&mut b, &params, &sketch, heading);
        if st.is_success() {
            prop_assert!(b.is_valid());
            prop_assert!(b.length.is_finite() && b.length >= 0.0);
            for (x, y) in queries {
                let q = b.project(x, y, 3);
                if x.is_finite() && y.is_finite() && x.abs() < 1e12 && y.abs() < 1e12 {
                    prop_assert!(q.p >= b.p_min && q.p <= b.p_max);
                    prop_assert!(q.s >= 0.0 && q.s <= b.length + 1e-9);
                }
                let _ = b.point_at_s(x);
                let _ = b.to_cartesian(x, y);
                let _ = b.p_of_s(y);
                let _ = b.s_of_p(x);
            }
        } else if st != Status::ErrNumerical {
            prop_assert!(*b == *before, "input error {:?} modified the baseline", st);
        } else {
            prop_assert_eq!(b.valid, 0);
        }
    }

    /// Large map-frame coordinates (UTM-like, ~1e6 m) fit as well as local ones.
    #[test]
    fn fit_is_translation_invariant(seed in 0u64..10_000, ox in -5e6f64..5e6, oy in -5e6f64..5e6) {
        let mut rng = Lcg(seed);
        let sk = random_sketch(&mut rng, 30, (0.5, 4.0), 0.3);
        let mut moved = sk;
        for w in moved.points.iter_mut() { w.x += ox; w.y += oy; }
        let mut a = Box::new(Baseline::zeroed());
        let mut b = Box::new(Baseline::zeroed());
        prop_assert!(fit_baseline(&mut a, &Params::default(), &sk, None).is_success());
        prop_assert!(fit_baseline(&mut b, &Params::default(), &moved, None).is_success());
        prop_assert!((a.length - b.length).abs() < 1e-6);
        let q = a.project(sk.points[10].x + 1.0, sk.points[10].y, 3);
        let r = b.project(moved.points[10].x + 1.0, moved.points[10].y, 3);
        prop_assert!((q.s - r.s).abs() < 1e-6 && (q.n - r.n).abs() < 1e-6);
    }
}

/// The generator must exercise successful fits too, not only error paths.
#[test]
fn generator_reaches_successful_fits() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = any_sketch();
    let mut ok = 0;
    for _ in 0..400 {
        let sketch = strategy.new_tree(&mut runner).unwrap().current();
        let mut b = Box::new(Baseline::zeroed());
        if fit_baseline(&mut b, &Params::default(), &sketch, None).is_success() {
            ok += 1;
        }
    }
    println!("{ok} of 400 generated sketches fit");
    assert!(ok > 60, "only {ok} of 400 generated sketches fit");
}
