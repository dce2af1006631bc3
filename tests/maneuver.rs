//! Maneuver extraction (Sec. III-B to III-E) on scenes whose answers are
//! known by construction.
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use lab2car::config::{Configuration, L2C_TIME_POINTS};
use lab2car::maneuver::{
    extract_maneuver, EgoState, Maneuver, ManeuverInput, ManeuverScratch, L2C_SOURCE_DOMAIN,
    L2C_SOURCE_OBSTACLE, L2C_TUBE_LEFT_HARD, L2C_TUBE_LEFT_SOFT, L2C_TUBE_RIGHT_HARD,
    L2C_TUBE_RIGHT_SOFT,
};
use lab2car::obstacles::{HullStep, Obstacle, ObstacleSet};
use lab2car::raster::RasterView;
use lab2car::{fit_baseline, Baseline, Params, Sketch, Status, Waypoint};

struct Scene {
    params: Params,
    baseline: Box<Baseline>,
    obstacles: Box<ObstacleSet>,
    cells: Vec<u8>,
    map: Option<(usize, usize, f64, f64, f64)>,
    ego: EgoState,
}

/// A straight trajectory sketch along +x at `speed`, from x = 0 to x = 100.
fn straight_sketch(speed: f64, timed: bool) -> Sketch {
    let pts: Vec<Waypoint> = (0..=50)
        .map(|k| Waypoint {
            x: 2.0 * k as f64,
            y: 0.0,
            t: 2.0 * k as f64 / speed,
        })
        .collect();
    Sketch::from_points(&pts, timed).unwrap()
}

fn scene(sketch: &Sketch, config: Configuration) -> Scene {
    let mut params = Params::default();
    params.maneuver.configuration = config as u32;
    let mut baseline = new_baseline();
    assert!(fit_baseline(&mut baseline, &params, sketch, Some(0.0)).is_success());
    Scene {
        params,
        baseline,
        obstacles: Box::new(ObstacleSet::EMPTY),
        cells: Vec::new(),
        map: None,
        ego: EgoState {
            x: sketch.points[0].x,
            y: sketch.points[0].y,
            heading: 0.0,
            v: 10.0,
            ..Default::default()
        },
    }
}

/// Rectangle hull (centre, heading, length, width) as 4 points counter-clockwise.
fn rect(cx: f64, cy: f64, h: f64, l: f64, w: f64) -> HullStep {
    let (c, s) = (h.cos(), h.sin());
    let mut step = HullStep::EMPTY;
    step.count = 4;
    for (i, (a, b)) in [(0.5, -0.5), (0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5)]
        .iter()
        .enumerate()
    {
        let (dx, dy) = (a * l, b * w);
        step.points[i] = [cx + c * dx - s * dy, cy + s * dx + c * dy];
    }
    step
}

fn add_obstacle(sc: &mut Scene, steps: impl Fn(usize) -> Option<HullStep>) {
    let i = sc.obstacles.count as usize;
    let mut ob = Obstacle::EMPTY;
    ob.id = 1000 + i as u32;
    for k in 0..L2C_TIME_POINTS {
        if let Some(h) = steps(k) {
            ob.steps[k] = h;
        }
    }
    sc.obstacles.obstacles[i] = ob;
    sc.obstacles.count += 1;
}

/// A raster over [x0, x0 + w res] x [y0, y0 + h res]; drivable where `f` says so.
fn set_map(
    sc: &mut Scene,
    x0: f64,
    y0: f64,
    res: f64,
    w: usize,
    h: usize,
    f: impl Fn(f64, f64) -> bool,
) {
    sc.cells = vec![0; w * h];
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (x0 + (i as f64 + 0.5) * res, y0 + (j as f64 + 0.5) * res);
            sc.cells[j * w + i] = u8::from(f(x, y));
        }
    }
    sc.map = Some((w, h, res, x0, y0));
}

fn run(sc: &Scene) -> (Status, Box<Maneuver>) {
    let mut out = Box::new(Maneuver::ZEROED);
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let map = sc
        .map
        .map(|(w, h, res, x0, y0)| RasterView::new(&sc.cells, w, h, res, x0, y0).unwrap());
    let input = ManeuverInput {
        ego: sc.ego,
        speed_limit: 15.0,
        obstacles: sc.obstacles.valid(),
        map,
    };
    let st = extract_maneuver(&sc.baseline, &sc.params, &input, &mut scratch, &mut out);
    (st, out)
}

#[test]
fn straight_road_gives_tubes_at_half_width() {
    for &width in &[3.0, 5.0, 6.5] {
        let mut sc = scene(&straight_sketch(10.0, true), Configuration::Map);
        set_map(&mut sc, -20.0, -10.0, 0.25, 600, 80, |_, y| {
            y.abs() < width / 2.0
        });
        let (st, m) = run(&sc);
        assert_eq!(st, Status::Ok);
        let half = width / 2.0;
        for k in [0, 20, 40] {
            for j in 2..m.knot_count as usize - 2 {
                let l = m.tubes[k][L2C_TUBE_LEFT_HARD][j];
                let r = m.tubes[k][L2C_TUBE_RIGHT_HARD][j];
                // Within one cell of the true edge, never beyond it.
                assert!(
                    l <= half + 1e-9 && l >= half - 0.25,
                    "W={width} k={k} j={j}: left {l}"
                );
                assert!(-r <= half + 1e-9 && -r >= half - 0.25, "right {r}");
                let soft = m.tube_at(k, L2C_TUBE_LEFT_SOFT, m.knot_s(j));
                assert!((soft - (l - sc.params.maneuver.soft_clearance)).abs() < 1e-9);
                let soft = m.tube_at(k, L2C_TUBE_RIGHT_SOFT, m.knot_s(j));
                assert!((soft - (r + sc.params.maneuver.soft_clearance)).abs() < 1e-9);
                assert_eq!(m.soft_clearance, sc.params.maneuver.soft_clearance);
            }
        }
    }
}

#[test]
fn curved_road_gives_the_same_tubes_in_spline_space() {
    // An arc of radius 40 m: the road is the annulus 40 -+ 2.5 m.
    let r0 = 40.0;
    let pts: Vec<Waypoint> = (0..=40)
        .map(|k| {
            let a = k as f64 * 0.025;
            Waypoint {
                x: r0 * a.sin(),
                y: r0 - r0 * a.cos(),
                t: 0.5 * k as f64,
            }
        })
        .collect();
    let mut sc = scene(
        &Sketch::from_points(&pts, true).unwrap(),
        Configuration::Map,
    );
    set_map(&mut sc, -20.0, -10.0, 0.25, 320, 280, |x, y| {
        let d = (x * x + (y - r0) * (y - r0)).sqrt();
        (d - r0).abs() < 2.5 && x > -15.0
    });
    let (st, m) = run(&sc);
    assert_eq!(st, Status::Ok);
    let s0 = sc.baseline.report.first_waypoint_s;
    let mut checked = 0;
    for j in 0..m.knot_count as usize {
        let s = m.knot_s(j);
        if s < s0 + 2.0 || s > sc.baseline.length - 4.0 {
            continue;
        }
        let l = m.tubes[10][L2C_TUBE_LEFT_HARD][j];
        let r = m.tubes[10][L2C_TUBE_RIGHT_HARD][j];
        // The baseline is within a few mm of the arc; one cell of slack.
        assert!(
            (l - 2.5).abs() < 0.3 && (-r - 2.5).abs() < 0.3,
            "s={s}: {l} {r}"
        );
        checked += 1;
    }
    assert!(checked > 20);
}

#[test]
fn parked_car_gives_upper_bound_at_its_rear_minus_margin() {
    let mut sc = scene(&straight_sketch(10.0, true), Configuration::StayBehind);
    // 4.6 m x 1.9 m car centred on the lane at x = 40 (rear at 37.7).
    add_obstacle(&mut sc, |_| Some(rect(40.0, 0.0, 0.0, 4.6, 1.9)));
    let (st, m) = run(&sc);
    assert_eq!(st, Status::Ok);
    let ext = sc.params.baseline.extension_behind;
    let expect = 37.7 + ext - sc.params.maneuver.longitudinal_margin;
    for k in 0..L2C_TIME_POINTS {
        assert!(
            (m.s_upper[k] - expect).abs() < 1e-6,
            "k={k}: {} vs {expect}",
            m.s_upper[k]
        );
        assert_eq!(m.upper_source[k], L2C_SOURCE_OBSTACLE);
    }
    assert_eq!(m.stats.dropped_overlapping, 0);
}

#[test]
fn pedestrian_crossing_gives_stay_behind_bounds_exactly_at_its_steps() {
    let mut sc = scene(&straight_sketch(10.0, true), Configuration::StayBehind);
    // Crossing at x = 30 from y = -5 to +5 during steps 10..=20.
    add_obstacle(&mut sc, |k| {
        (10..=20)
            .contains(&k)
            .then(|| rect(30.0, -5.0 + (k - 10) as f64, 0.0, 0.6, 0.6))
    });
    let (st, m) = run(&sc);
    assert_eq!(st, Status::Ok);
    let ext = sc.params.baseline.extension_behind;
    for k in 0..L2C_TIME_POINTS {
        let y = -5.0 + k as f64 - 10.0;
        // Longitudinal while a hull point is within 2 m of the baseline.
        let near = (10..=20).contains(&k) && (y.abs() - 0.3) < 2.0;
        if near {
            let expect = 29.7 + ext - 1.0;
            assert!(
                (m.s_upper[k] - expect).abs() < 1e-6,
                "k={k}: {}",
                m.s_upper[k]
            );
        } else {
            assert_eq!(m.upper_source[k], L2C_SOURCE_DOMAIN, "k={k}");
            assert_eq!(m.s_upper[k], sc.baseline.length);
        }
    }
}

#[test]
fn reference_passing_first_gives_stay_ahead_lower_bound() {
    // The sketch drives at 15 m/s: at t = 3..4 s (steps 15..20) its front is
    // past x = 45, while a pedestrian crosses at x = 25 then.
    let sketch = straight_sketch(15.0, true);
    let mut sc = scene(&sketch, Configuration::StayAhead);
    add_obstacle(&mut sc, |k| {
        (15..=20)
            .contains(&k)
            .then(|| rect(25.0, 0.0, 0.0, 0.6, 0.6))
    });
    let (st, m) = run(&sc);
    assert_eq!(st, Status::Ok);
    assert_eq!(m.stay_ahead, 1);
    let ext = sc.params.baseline.extension_behind;
    for k in 15..=20 {
        assert!(
            (m.s_lower[k] - (25.3 + ext + 1.0)).abs() < 1e-6,
            "k={k}: {}",
            m.s_lower[k]
        );
        assert_eq!(m.lower_source[k], L2C_SOURCE_OBSTACLE);
        assert_eq!(m.upper_source[k], L2C_SOURCE_DOMAIN);
    }
    // Stay-behind decides at the ego's footprint carried forward at its
    // speed (10 m/s: rear bumper at x = 29 > 25.3 at t = 3 s), so the
    // pedestrian, which appears where the ego has already passed, is
    // stayed ahead of too: the same lower bounds.
    sc.params.maneuver.configuration = Configuration::StayBehind as u32;
    let (_, m2) = run(&sc);
    for k in 15..=20 {
        assert!((m2.s_lower[k] - (25.3 + ext + 1.0)).abs() < 1e-6, "k={k}");
        assert_eq!(m2.upper_source[k], L2C_SOURCE_DOMAIN);
    }
    assert_eq!(
        (m2.stats.obstacles_ahead, m2.stats.obstacles_behind),
        (1, 0)
    );
    // At 3 m/s the carried footprint's front is at x = 12.85 at t = 3 s:
    // stay-behind keeps behind the pedestrian (front bumper <= 24.7 - 1).
    sc.ego.v = 3.0;
    let (_, m3) = run(&sc);
    for k in 15..=20 {
        assert!((m3.s_upper[k] - (24.7 + ext - 1.0)).abs() < 1e-6, "k={k}");
    }
    assert_eq!(
        (m3.stats.obstacles_ahead, m3.stats.obstacles_behind),
        (0, 1)
    );
    // Stay-ahead at 3 m/s: the 15 m/s reference passes the pedestrian, but
    // the ego cannot get its rear bumper past x = 26.3 by t = 3 s (from 3
    // m/s at most 3 * 3 + 1.5 * 9 = 22.5 m, less the jerk ramp, rear bumper
    // at x <= 21.5): the lower bounds are dropped, not imposed.
    sc.params.maneuver.configuration = Configuration::StayAhead as u32;
    let (_, m4) = run(&sc);
    for k in 15..=20 {
        assert_eq!(m4.lower_source[k], L2C_SOURCE_DOMAIN, "k={k}");
        assert_eq!(m4.upper_source[k], L2C_SOURCE_DOMAIN, "k={k}");
    }
    assert_eq!(m4.stats.dropped_lower_steps, 6);
}

#[test]
fn configurations_switch_exactly_their_components() {
    let mut sc = scene(&straight_sketch(10.0, true), Configuration::Baseline);
    set_map(&mut sc, -20.0, -10.0, 0.25, 600, 80, |_, y| y.abs() < 3.0);
    add_obstacle(&mut sc, |_| Some(rect(40.0, 0.0, 0.0, 4.6, 1.9)));
    add_obstacle(&mut sc, |_| Some(rect(60.0, 2.6, 0.0, 4.6, 1.0)));
    for config in [
        Configuration::Baseline,
        Configuration::Tracking,
        Configuration::Map,
        Configuration::StayBehind,
        Configuration::StayAhead,
        Configuration::StayAheadNoTracking,
    ] {
        sc.params.maneuver.configuration = config as u32;
        let (st, m) = run(&sc);
        assert_eq!(st, Status::Ok);
        assert_eq!(
            m.has_references, 1,
            "{config:?}: references are computed whenever timed"
        );
        assert_eq!(m.tracking == 1, config.tracks(), "{config:?}");
        let tube_bounded = m.tubes[0][L2C_TUBE_LEFT_HARD][10].is_finite();
        assert_eq!(tube_bounded, config.uses_map(), "{config:?}");
        let obstacle_bound = m.upper_source[0] >= L2C_SOURCE_OBSTACLE;
        assert_eq!(obstacle_bound, config.uses_obstacles(), "{config:?}");
        assert_eq!(m.stay_ahead == 1, config.stays_ahead(), "{config:?}");
        if config == Configuration::Map {
            // The map narrows the tube to 3 m on each side, the car at y = 2.6 does not.
            assert!((m.tubes[0][L2C_TUBE_LEFT_HARD][62] - 3.0).abs() <= 0.25);
        }
        if config.uses_obstacles() {
            // The car at y = 2.6 (near side at 2.1 m) bounds the left tube near x = 60.
            let j = ((60.0 + 2.0) / m.knot_spacing) as usize;
            assert!(
                m.tubes[0][L2C_TUBE_LEFT_HARD][j] <= 2.1 + 1e-9,
                "{}",
                m.tubes[0][L2C_TUBE_LEFT_HARD][j]
            );
        }
    }
}

#[test]
fn path_sketch_has_no_references_and_stays_behind() {
    let mut sc = scene(&straight_sketch(10.0, false), Configuration::StayAhead);
    add_obstacle(&mut sc, |_| Some(rect(40.0, 0.0, 0.0, 4.6, 1.9)));
    let (st, m) = run(&sc);
    assert_eq!(st, Status::Ok);
    assert_eq!(m.has_references, 0);
    assert_eq!(m.tracking, 0);
    assert_eq!(m.stay_ahead, 0);
    assert!(m.s_ref.iter().all(|&s| s == 0.0));
}

#[test]
fn references_follow_the_sketch_timing() {
    let sc = scene(&straight_sketch(10.0, true), Configuration::Tracking);
    let (_, m) = run(&sc);
    let ext = sc.params.baseline.extension_behind;
    for k in 0..L2C_TIME_POINTS {
        let t = k as f64 * 0.2;
        assert!((m.s_ref[k] - (10.0 * t + ext)).abs() < 1e-6, "k={k}");
        assert!((m.v_ref[k] - 10.0).abs() < 1e-6);
        assert!(m.a_ref[k].abs() < 1e-6);
    }
}

#[test]
fn bad_input_gets_a_status_and_leaves_the_output_untouched() {
    let mut sc = scene(&straight_sketch(10.0, true), Configuration::StayAhead);
    add_obstacle(&mut sc, |_| Some(rect(40.0, 0.0, 0.0, 4.6, 1.9)));
    let check = |sc: &Scene, expect: Status| {
        let mut out = Box::new(Maneuver::ZEROED);
        out.knot_count = 77;
        let mut scratch = Box::new(ManeuverScratch::ZEROED);
        let input = ManeuverInput {
            ego: sc.ego,
            speed_limit: 15.0,
            obstacles: sc.obstacles.valid(),
            map: None,
        };
        assert_eq!(
            extract_maneuver(&sc.baseline, &sc.params, &input, &mut scratch, &mut out),
            expect
        );
        assert_eq!(out.knot_count, 77);
        assert_eq!(out.valid, 0);
    };
    let mut bad = Scene {
        obstacles: sc.obstacles.clone(),
        ..scene(&straight_sketch(10.0, true), Configuration::StayAhead)
    };
    bad.obstacles.obstacles[0].steps[5].points[1][0] = f64::NAN;
    check(&bad, Status::ErrNonFinite);
    bad.obstacles.obstacles[0].steps[5].points[1][0] = 1.0;
    // More obstacles than L2C_MAX_OBSTACLES (a slice of 65).
    let many = vec![sc.obstacles.obstacles[0]; lab2car::config::L2C_MAX_OBSTACLES + 1];
    let mut out = Box::new(Maneuver::ZEROED);
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let input = ManeuverInput {
        ego: bad.ego,
        speed_limit: 15.0,
        obstacles: &many,
        map: None,
    };
    assert_eq!(
        extract_maneuver(&bad.baseline, &bad.params, &input, &mut scratch, &mut out),
        Status::ErrInvalidArgument
    );
    assert_eq!(out.valid, 0);
    let input = ManeuverInput {
        obstacles: &many[..lab2car::config::L2C_MAX_OBSTACLES],
        ..input
    };
    assert_eq!(
        extract_maneuver(&bad.baseline, &bad.params, &input, &mut scratch, &mut out),
        Status::Ok
    );
    bad.obstacles.count = 1;
    bad.obstacles.obstacles[0].steps[3].count = 9;
    check(&bad, Status::ErrInvalidArgument);
    bad.obstacles.obstacles[0].steps[3].count = 4;
    bad.ego.v = f64::INFINITY;
    check(&bad, Status::ErrNonFinite);
    bad.ego.v = 5.0;
    bad.params.maneuver.dt = 0.0;
    check(&bad, Status::ErrInvalidParams);
    bad.params.maneuver.dt = 0.2;
    bad.baseline.valid = 0;
    check(&bad, Status::ErrInvalidBaseline);
    // Raster views reject zero sizes and bad resolutions.
    let cells = [1u8; 4];
    assert!(RasterView::new(&cells, 0, 2, 0.25, 0.0, 0.0).is_err());
    assert!(RasterView::new(&cells, 2, 2, 0.0, 0.0, 0.0).is_err());
    assert!(RasterView::new(&cells, 2, 2, -1.0, 0.0, 0.0).is_err());
    assert!(RasterView::new(&cells, 3, 2, 0.25, 0.0, 0.0).is_err());
    assert!(RasterView::new(&cells, 2, 2, f64::NAN, 0.0, 0.0).is_err());
    let _ = sc;
}

/// Point-in-convex-polygon (counter-clockwise or clockwise hull), strict interior.
fn inside_hull(h: &HullStep, x: f64, y: f64) -> bool {
    let pts = h.valid_points();
    if pts.len() < 3 {
        return false;
    }
    let mut sign = 0.0f64;
    for i in 0..pts.len() {
        let a = pts[i];
        let b = pts[(i + 1) % pts.len()];
        let cross = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
        if cross.abs() < 1e-12 {
            return false;
        }
        if sign == 0.0 {
            sign = cross.signum();
        } else if cross.signum() != sign {
            return false;
        }
    }
    true
}

#[test]
fn no_fitted_tube_enters_an_obstacle_or_a_blocked_cell() {
    let mut rng = Lcg(4242);
    let mut checked_points = 0usize;
    let mut lateral_hulls = 0usize;
    for scene_no in 0..12 {
        // A gently curving trajectory sketch.
        let sk = random_sketch(&mut rng, 30, (2.0, 3.0), 0.06);
        let mut sc = scene(&sk, Configuration::StayBehind);
        sc.ego = EgoState {
            x: sk.points[0].x,
            y: sk.points[0].y,
            heading: 0.0,
            v: 5.0,
            ..Default::default()
        };
        let heading0 = (sk.points[1].y - sk.points[0].y).atan2(sk.points[1].x - sk.points[0].x);
        sc.ego.heading = heading0;
        assert!(fit_baseline(&mut sc.baseline, &sc.params, &sk, Some(heading0)).is_success());
        // Random map: drivable except random blocked blobs.
        let (x0, y0, res, w, h) = (
            sk.points[0].x - 100.0,
            sk.points[0].y - 100.0,
            0.25,
            800,
            800,
        );
        let blobs: Vec<(f64, f64, f64)> = (0..25)
            .map(|_| {
                let k = (rng.uniform() * 29.0) as usize;
                let p = sk.points[k];
                (
                    p.x + rng.range(-7.0, 7.0),
                    p.y + rng.range(-7.0, 7.0),
                    rng.range(0.3, 1.5),
                )
            })
            .collect();
        set_map(&mut sc, x0, y0, res, w, h, |x, y| {
            blobs.iter().all(|&(bx, by, r)| (x - bx).hypot(y - by) > r)
        });
        // Random obstacles near the sketch, some moving.
        for _ in 0..6 {
            let k0 = (rng.uniform() * 29.0) as usize;
            let p = sk.points[k0];
            let (ox, oy) = (p.x + rng.range(-6.0, 6.0), p.y + rng.range(-6.0, 6.0));
            let (vx, vy) = (rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
            let hd = rng.range(-3.0, 3.0);
            let (l, wd) = (rng.range(0.5, 5.0), rng.range(0.5, 2.0));
            add_obstacle(&mut sc, |k| {
                let t = k as f64 * 0.2;
                Some(rect(ox + vx * t, oy + vy * t, hd, l, wd))
            });
        }
        let (st, m) = run(&sc);
        assert_eq!(st, Status::Ok);
        let view = RasterView::new(&sc.cells, w, h, res, x0, y0).unwrap();
        let thr = sc.params.maneuver.longitudinal_threshold;
        for k in (0..L2C_TIME_POINTS).step_by(4) {
            // Obstacles that constrain only laterally at this step (every point
            // at least the longitudinal threshold from the baseline, sampled
            // at 5 cm along the exact hull edges). A partly closer obstacle
            // is a longitudinal constraint: the MPC stops before it.
            let lateral: Vec<&HullStep> = sc
                .obstacles
                .valid()
                .iter()
                .map(|ob| &ob.steps[k])
                .filter(|h| {
                    let pts = h.valid_points();
                    (0..pts.len()).all(|e| {
                        let (a, b) = (pts[e], pts[(e + 1) % pts.len()]);
                        (0..=200).all(|i| {
                            let t = i as f64 / 200.0;
                            let q = sc.baseline.project(
                                a[0] + (b[0] - a[0]) * t,
                                a[1] + (b[1] - a[1]) * t,
                                3,
                            );
                            q.n.abs() >= thr
                        })
                    })
                })
                .collect();
            lateral_hulls += lateral.len();
            let s_end = m.knot_s(m.knot_count as usize - 1);
            let mut s = 0.0;
            while s <= s_end {
                for tube in [L2C_TUBE_LEFT_HARD, L2C_TUBE_RIGHT_HARD] {
                    let n_edge = m.tube_at(k, tube, s);
                    // Points of the tube strip beyond the longitudinal threshold:
                    // obstacle points there constrain laterally, so none may be inside.
                    for f in [1.0, 0.9, 0.75, 0.5] {
                        let n = n_edge * f * (1.0 - 1e-9);
                        if n.abs() < thr {
                            continue;
                        }
                        let (x, y) = sc.baseline.to_cartesian(s, n);
                        for hull in &lateral {
                            assert!(
                                !inside_hull(hull, x, y),
                                "scene {scene_no} k={k} s={s:.2} n={n:.3}: inside an obstacle"
                            );
                        }
                        assert!(
                            view.is_drivable_at(x, y),
                            "scene {scene_no} k={k} s={s:.2} n={n:.3}: blocked cell"
                        );
                        checked_points += 1;
                    }
                }
                s += 0.01;
            }
        }
    }
    println!(
        "checked {checked_points} tube points against {lateral_hulls} laterally constraining hulls"
    );
    assert!(checked_points > 100_000);
    assert!(
        lateral_hulls > 50,
        "the scenes must contain laterally constraining obstacles"
    );
}

#[path = "tube_support/mod.rs"]
mod tube_support;

/// The tube QPs that the extraction solves on random scenes agree with the
/// reference solver (clarabel): objective within 1e-6 relative, bound
/// violation within 1e-7.
#[test]
fn pipeline_tube_qps_agree_with_clarabel() {
    use lab2car::tube_qp::{BoundSide, TubeProblem};
    let mut rng = Lcg(777);
    let (mut instances, mut with_active) = (0usize, 0usize);
    let (mut worst_obj, mut worst_viol): (f64, f64) = (0.0, 0.0);
    for _ in 0..20 {
        let sk = random_sketch(&mut rng, 25, (2.0, 3.0), 0.08);
        let heading0 = (sk.points[1].y - sk.points[0].y).atan2(sk.points[1].x - sk.points[0].x);
        let mut sc = scene(&sk, Configuration::StayAhead);
        sc.ego = EgoState {
            x: sk.points[0].x,
            y: sk.points[0].y,
            heading: heading0,
            v: 5.0,
            ..Default::default()
        };
        assert!(fit_baseline(&mut sc.baseline, &sc.params, &sk, Some(heading0)).is_success());
        for _ in 0..10 {
            let k0 = (rng.uniform() * 24.0) as usize;
            let p = sk.points[k0];
            let (ox, oy) = (p.x + rng.range(-6.0, 6.0), p.y + rng.range(-6.0, 6.0));
            let (vx, vy, hd) = (
                rng.range(-3.0, 3.0),
                rng.range(-1.0, 1.0),
                rng.range(-3.0, 3.0),
            );
            let (l, w) = (rng.range(0.5, 5.0), rng.range(0.5, 2.0));
            add_obstacle(&mut sc, |k| {
                Some(rect(
                    ox + vx * 0.2 * k as f64,
                    oy + vy * 0.2 * k as f64,
                    hd,
                    l,
                    w,
                ))
            });
        }
        let (st, m) = run(&sc);
        assert_eq!(st, Status::Ok);
        let n = m.knot_count as usize;
        for k in 0..L2C_TIME_POINTS {
            for side in 0..2 {
                let sign = if side == 0 { 1.0 } else { -1.0 };
                let mut prob = TubeProblem::new(n as u32, BoundSide::Upper);
                prob.smoothing = sc.params.maneuver.tube_smoothing;
                for j in 0..n {
                    prob.target[j] = sc.params.maneuver.lateral_threshold;
                    prob.bound[j] = sign * m.tube_bound[k][side][j];
                }
                let ours: Vec<f64> = (0..n)
                    .map(|j| {
                        sign * m.tubes[k][if side == 0 {
                            L2C_TUBE_LEFT_HARD
                        } else {
                            L2C_TUBE_RIGHT_HARD
                        }][j]
                    })
                    .collect();
                let reference = tube_support::clarabel_solve(&prob, BoundSide::Upper);
                assert!(matches!(
                    reference.status,
                    clarabel::solver::SolverStatus::Solved
                ));
                let f_ours = tube_support::objective(&prob, &ours);
                let f_ref = tube_support::objective(&prob, &reference.x);
                let rel = (f_ours - f_ref).abs() / f_ref.abs().max(1.0);
                let viol = tube_support::violation(&prob, BoundSide::Upper, &ours);
                worst_obj = worst_obj.max(rel);
                worst_viol = worst_viol.max(viol);
                assert!(rel <= 1e-6, "k={k} side={side}: {f_ours} vs {f_ref}");
                assert!(viol <= 1e-7);
                // Active: some bound below the cap binds the reference solution.
                if (0..n).any(|j| {
                    prob.bound[j] < prob.target[j] - 1e-9 && reference.x[j] >= prob.bound[j] - 1e-6
                }) {
                    with_active += 1;
                }
                instances += 1;
            }
        }
    }
    println!(
        "{instances} pipeline tube QPs, {with_active} with active bounds; worst objective rel. error {worst_obj:e}, worst violation {worst_viol:e}"
    );
    assert!(instances >= 1000);
    assert!(
        with_active * 10 >= instances * 3,
        "at least 30 % with active constraints"
    );
}

/// Warm-started hull projections (vertices from their neighbour metres
/// away, densified points from theirs) agree with cold projections, which
/// `tests/projection.rs` checks against a golden-section reference.
#[test]
fn warm_started_hull_samples_match_cold_projections() {
    use lab2car::obstacles::{project_hull, ObstacleSamples};
    let mut rng = Lcg(99);
    let mut samples = Box::new(ObstacleSamples::EMPTY);
    let (mut worst_s, mut worst_n, mut count) = (0.0f64, 0.0f64, 0usize);
    for _ in 0..40 {
        let sk = random_sketch(&mut rng, 30, (1.5, 3.0), 0.15);
        let mut b = new_baseline();
        assert!(fit_baseline(&mut b, &Params::default(), &sk, None).is_success());
        let mut warm = None;
        let k0 = 5 + (rng.uniform() * 20.0) as usize;
        let p = sk.points[k0];
        let (mut cx, mut cy) = (p.x + rng.range(-4.0, 4.0), p.y + rng.range(-4.0, 4.0));
        let (vx, vy) = (rng.range(-1.5, 1.5), rng.range(-1.5, 1.5));
        let (hd, l, w) = (
            rng.range(-3.0, 3.0),
            rng.range(1.0, 6.0),
            rng.range(0.5, 2.5),
        );
        for step in 0..10 {
            // Moving up to ~2 m per step (10 m/s at dt = 0.2 s).
            cx += vx;
            cy += vy;
            let hull = rect(cx, cy, hd, l, w);
            assert!(project_hull(
                &b,
                &hull,
                0.25,
                (2.0, 4.0),
                if step == 0 { None } else { warm },
                &mut samples
            ));
            warm = Some((samples.first_xy[0], samples.first_xy[1], samples.first_p));
            // Vertices are the first samples, in order.
            for (i, pt) in hull.valid_points().iter().enumerate() {
                let cold = b.project(pt[0], pt[1], 3);
                // Within the range where obstacles matter (lateral threshold
                // + 2 m); farther out the distance is flat and 3 steps from
                // any start leave metres of s error, which nothing uses.
                if cold.domain != 0 || cold.n.abs() > 6.0 {
                    continue;
                }
                // Skip ambiguous points (another local minimum within 1 cm).
                let r = RefCurve::from_baseline(&b);
                let minima = r.local_minima(pt[0], pt[1]);
                if minima.len() > 1 && minima[1].1 - minima[0].1 < 0.01 {
                    continue;
                }
                worst_s = worst_s.max((samples.s[i] - cold.s).abs());
                worst_n = worst_n.max((samples.n[i] - cold.n).abs());
                count += 1;
            }
        }
    }
    println!("{count} vertices: worst |ds| {worst_s:e}, |dn| {worst_n:e}");
    assert!(count > 500);
    assert!(worst_s < 1e-6 && worst_n < 1e-6);
}

mod arbitrary_input {
    use super::*;
    use proptest::prelude::*;
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;

    fn any_f64() -> impl Strategy<Value = f64> {
        prop_oneof![
            6 => -60.0f64..60.0,
            1 => any::<u64>().prop_map(f64::from_bits),
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => -1e9f64..1e9,
        ]
    }

    /// Arbitrary obstacles, maps, ego states and configurations: a status,
    /// never a panic; a valid maneuver has finite bounds and no NaN in its
    /// tubes. Counts the successful extractions so that the generator
    /// provably reaches the main path, not only the validation errors.
    #[test]
    fn extraction_never_panics() {
        let hull = (
            prop_oneof![4 => 0u32..=8, 1 => 0u32..=12],
            prop_oneof![
                4 => proptest::collection::vec((-60.0f64..60.0, -60.0f64..60.0), 8),
                1 => proptest::collection::vec((any_f64(), any_f64()), 8),
            ],
        );
        let strategy = (
            proptest::collection::vec(hull, 0..6),
            prop_oneof![Just(0u32), 0u32..40],
            prop_oneof![
                4 => (-1.0f64..1.0, -1.0f64..1.0, -0.5f64..0.5, 0.0f64..20.0),
                1 => (any_f64(), any_f64(), any_f64(), any_f64()),
            ],
            0u32..7,
            (
                0usize..40,
                0usize..40,
                prop_oneof![3 => 0.2f64..2.0, 1 => any_f64()],
            ),
            proptest::collection::vec(any::<u8>(), 1600),
            prop_oneof![4 => 0.0f64..30.0, 1 => any_f64()],
        );
        let mut runner = TestRunner::deterministic();
        let mut ok_runs = 0;
        for _ in 0..96 {
            let (hulls, count_extra, ego, config, (w, h, res), cells, speed_limit) =
                strategy.new_tree(&mut runner).unwrap().current();
            let mut sc = scene(&straight_sketch(10.0, true), Configuration::StayAhead);
            sc.params.maneuver.configuration = config;
            for (i, (count, pts)) in hulls.iter().enumerate() {
                let mut ob = Obstacle::EMPTY;
                ob.id = i as u32;
                for k in 0..L2C_TIME_POINTS {
                    let mut hs = HullStep::EMPTY;
                    hs.count = *count;
                    for (dst, &(x, y)) in hs.points.iter_mut().zip(pts.iter()) {
                        *dst = [x + k as f64 * 0.3, y];
                    }
                    ob.steps[k] = hs;
                }
                sc.obstacles.obstacles[i] = ob;
            }
            sc.obstacles.count =
                hulls.len() as u32 + if count_extra > 32 { count_extra } else { 0 };
            sc.ego = EgoState {
                x: ego.0,
                y: ego.1,
                heading: ego.2,
                v: ego.3.abs().min(1e3),
                ..Default::default()
            };
            sc.cells = cells;
            let view = RasterView::new(&sc.cells, w, h, res, -10.0, -20.0).ok();
            let mut out = Box::new(Maneuver::ZEROED);
            let mut scratch = Box::new(ManeuverScratch::ZEROED);
            let input = ManeuverInput {
                ego: sc.ego,
                speed_limit,
                obstacles: sc.obstacles.valid(),
                map: view,
            };
            let st = extract_maneuver(&sc.baseline, &sc.params, &input, &mut scratch, &mut out);
            if st == Status::Ok {
                ok_runs += 1;
                assert_eq!(out.valid, 1);
                for k in 0..L2C_TIME_POINTS {
                    assert!(out.s_lower[k].is_finite() && out.s_upper[k].is_finite());
                    for j in 0..out.knot_count as usize {
                        assert!(!out.tubes[k][L2C_TUBE_LEFT_HARD][j].is_nan());
                        assert!(!out.tubes[k][L2C_TUBE_RIGHT_HARD][j].is_nan());
                    }
                }
            } else {
                assert_eq!(out.valid, 0);
            }
        }
        println!("{ok_runs} of 96 arbitrary inputs extracted successfully");
        assert!(ok_runs >= 15, "only {ok_runs} successful extractions");
    }
}
