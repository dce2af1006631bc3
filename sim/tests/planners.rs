//! Closed-form checks of the experimental planners: scenes whose right
//! answers are known by construction (IDM stopping, cruising and following
//! gaps; A* around a parked car and against a walled-off goal; the
//! stand-in's deliberate defects; constant velocity's straight line).

use lab2car_sim::geometry::{convex_overlap, OrientedBox, Pose};
use lab2car_sim::planners::astar::{search, search_counted, AStar, AStarParams};
use lab2car_sim::planners::constvel::ConstantVelocity;
use lab2car_sim::planners::idm::Idm;
use lab2car_sim::planners::route::Route;
use lab2car_sim::planners::standin::{StandIn, NOISE_SIGMA};
use lab2car_sim::planners::{make, Observation, Planner, PlannerKind, PlannerSketch};
use lab2car_sim::world::{
    Actor, ActorClass, ActorState, EgoShape, EgoState, Family, Grid, Scenario, SIM_DT,
};

/// Samples of a 40 s track at `SIM_DT`.
const TRACK_SAMPLES: usize = 401;

/// A vehicle whose centre moves along +x from `x0` at speed `v` (stopped when 0).
fn car_on_x(id: u32, x0: f64, y: f64, v: f64) -> Actor {
    Actor {
        id,
        class: ActorClass::Vehicle,
        length: 4.5,
        width: 1.8,
        t_start: 0.0,
        track: (0..TRACK_SAMPLES)
            .map(|k| ActorState {
                x: x0 + v * k as f64 * SIM_DT,
                y,
                yaw: 0.0,
                v,
            })
            .collect(),
    }
}

/// A scenario on `route` (no map, no goal) with `actors`.
fn road(route: Vec<[f64; 2]>, speed_limit: f64, actors: Vec<Actor>) -> Scenario {
    Scenario {
        name: "test".into(),
        family: Family::LaneFollow,
        map: Grid::new(1, 1, 1.0, 0.0, 0.0),
        route,
        speed_limit,
        ego_log: Vec::new(),
        ego_shape: EgoShape::lab2car_default(),
        goal: None,
        actors,
        duration: 30.0,
    }
}

/// The x axis from -50 m to 1000 m at 1 m spacing.
fn straight_route() -> Vec<[f64; 2]> {
    (0..=1050).map(|k| [k as f64 - 50.0, 0.0]).collect()
}

/// A left-turning arc of radius `r` from the origin heading +x, 0.5 m spacing.
fn left_arc(r: f64, length: f64) -> Vec<[f64; 2]> {
    let n = (length / 0.5) as usize;
    (0..=n)
        .map(|k| {
            let th = k as f64 * 0.5 / r;
            [r * th.sin(), r - r * th.cos()]
        })
        .collect()
}

fn ego_at(x: f64, y: f64, yaw: f64, v: f64) -> EgoState {
    EgoState {
        x,
        y,
        yaw,
        v,
        ..EgoState::default()
    }
}

fn sketch(p: &mut dyn Planner, sc: &Scenario, time: f64, ego: EgoState) -> Option<PlannerSketch> {
    p.sketch(&Observation {
        time,
        ego,
        scenario: sc,
    })
}

/// The sketch's position at time t (linear between waypoints).
fn at_time(s: &PlannerSketch, t: f64) -> [f64; 2] {
    for w in s.points.windows(2) {
        let (a, b) = (w[0], w[1]);
        if t <= b[2] {
            let f = ((t - a[2]) / (b[2] - a[2])).clamp(0.0, 1.0);
            return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
        }
    }
    let l = s.points[s.points.len() - 1];
    [l[0], l[1]]
}

/// Drives an ideal ego that follows each sketch exactly for `SIM_DT`, then
/// replans, for `duration` seconds from time 0; the final state.
fn ideal_drive(
    p: &mut dyn Planner,
    sc: &Scenario,
    mut ego: EgoState,
    duration: f64,
) -> Vec<EgoState> {
    let steps = (duration / SIM_DT).round() as usize;
    let mut states = Vec::with_capacity(steps + 1);
    states.push(ego);
    for k in 0..steps {
        let mut s = sketch(p, sc, k as f64 * SIM_DT, ego).expect("a sketch");
        assert!(s.timed);
        if s.points.len() == 16 {
            // The ML format: from t = 0.5 s; the follower starts from the ego.
            assert_eq!(s.points[0][2], 0.5);
            s.points.insert(0, [ego.x, ego.y, 0.0]);
        }
        assert!(s.points.len() == 17);
        assert!((s.points[0][0] - ego.x).abs() < 1e-9 && (s.points[0][1] - ego.y).abs() < 1e-9);
        let q = at_time(&s, SIM_DT);
        let (dx, dy) = (q[0] - ego.x, q[1] - ego.y);
        let d = dx.hypot(dy);
        ego.x = q[0];
        ego.y = q[1];
        ego.v = d / SIM_DT;
        if d > 1e-9 {
            ego.yaw = dy.atan2(dx);
        }
        states.push(ego);
    }
    states
}

#[test]
fn idm_stops_behind_a_stopped_car() {
    let car = car_on_x(1, 80.0, 0.0, 0.0);
    let rear = 80.0 - 0.5 * car.length;
    let sc = road(straight_route(), 15.0, vec![car]);
    let mut idm = Idm::new();
    let states = ideal_drive(&mut idm, &sc, ego_at(0.0, 0.0, 0.0, 10.0), 30.0);
    let last = states[states.len() - 1];
    let gap = rear - (last.x + sc.ego_shape.front);
    assert!(last.v < 0.05, "still moving at {} m/s", last.v);
    assert!((1.5..=4.0).contains(&gap), "stopped {gap} m behind the car");
    // It never touched the car on the way.
    assert!(states.iter().all(|s| s.x + sc.ego_shape.front < rear));
    println!("stopped {gap:.3} m behind the car");
    // Stopped closer than s0 with nothing to do: 17 identical points.
    let x = rear - sc.ego_shape.front - 1.8;
    let s = sketch(&mut idm, &sc, 30.0, ego_at(x, 0.0, 0.0, 0.0)).unwrap();
    assert_eq!(s.points.len(), 17);
    assert!(s
        .points
        .iter()
        .all(|p| (p[0] - x).abs() < 1e-9 && p[1].abs() < 1e-9));
}

#[test]
fn idm_follows_the_lane_s_current_vehicles_and_does_not_anticipate_a_cut_in() {
    // A stopped car 30 m ahead in the adjacent lane (y = 3.5) that will be
    // moved into the ego lane from t = 2 s: the classical IDM does not brake
    // for it at t = 0; the same car already in the lane makes it brake.
    let mut cutter = car_on_x(1, 30.0, 3.5, 0.0);
    for (k, st) in cutter.track.iter_mut().enumerate() {
        let t = k as f64 * 0.1;
        st.y = if t < 2.0 {
            3.5
        } else {
            (3.5 - 3.5 * (t - 2.0)).max(0.0)
        };
    }
    let sc = road(straight_route(), 15.0, vec![cutter.clone()]);
    let free = road(straight_route(), 15.0, Vec::new());
    let ego = ego_at(0.0, 0.0, 0.0, 10.0);
    let with = sketch(&mut Idm::new(), &sc, 0.0, ego).unwrap();
    let without = sketch(&mut Idm::new(), &free, 0.0, ego).unwrap();
    assert_eq!(
        with, without,
        "the IDM anticipated a car not yet in its lane"
    );
    // At t = 3 s the car is in the lane: the IDM brakes for it.
    let later = sketch(&mut Idm::new(), &sc, 3.0, ego).unwrap();
    let free_later = sketch(&mut Idm::new(), &free, 3.0, ego).unwrap();
    assert!(at_time(&later, 4.0)[0] < at_time(&free_later, 4.0)[0] - 5.0);
}

#[test]
fn idm_reaches_and_holds_the_speed_limit_on_an_empty_road() {
    let limit = 13.9;
    let sc = road(straight_route(), limit, Vec::new());
    let states = ideal_drive(&mut Idm::new(), &sc, ego_at(0.0, 0.0, 0.0, 5.0), 30.0);
    for s in &states[states.len() - 51..] {
        assert!(
            s.v >= 0.97 * limit && s.v <= 1.0 * limit + 1e-6,
            "speed {} at x {}",
            s.v,
            s.x
        );
    }
    assert!(states.iter().all(|s| s.y.abs() < 1e-9));
}

#[test]
fn idm_follows_a_cruising_lead_at_the_steady_state_gap() {
    let (v_lead, limit) = (8.0, 15.0);
    let ego_shape = EgoShape::lab2car_default();
    // Start 20 m behind the lead's rear bumper at the lead's speed.
    let lead = car_on_x(7, 20.0 + ego_shape.front + 2.25, 0.0, v_lead);
    let sc = road(straight_route(), limit, vec![lead.clone()]);
    let states = ideal_drive(&mut Idm::new(), &sc, ego_at(0.0, 0.0, 0.0, v_lead), 30.0);
    let last = states[states.len() - 1];
    let lead_now = lead.state_at(30.0).unwrap();
    let gap = lead_now.x - 0.5 * lead.length - (last.x + ego_shape.front);
    let expected = 2.0 + v_lead * 1.5;
    assert!(
        (gap - expected).abs() <= 0.15 * expected,
        "gap {gap} m, s0 + v T = {expected} m"
    );
    assert!((last.v - v_lead).abs() < 0.05 * v_lead, "speed {}", last.v);
}

#[test]
fn idm_stops_before_the_end_of_its_route() {
    let route: Vec<[f64; 2]> = (0..=120).map(|k| [k as f64, 0.0]).collect();
    let sc = road(route, 12.0, Vec::new());
    let states = ideal_drive(&mut Idm::new(), &sc, ego_at(0.0, 0.0, 0.0, 10.0), 30.0);
    let last = states[states.len() - 1];
    let gap = 120.0 - (last.x + sc.ego_shape.front);
    assert!(last.v < 0.05, "still moving at {} m/s", last.v);
    assert!(
        (1.5..=4.0).contains(&gap),
        "stopped {gap} m before the route's end"
    );
    // Far from the end it cruised near the limit.
    assert!(states.iter().any(|s| s.v > 0.9 * 12.0));
}

#[test]
fn constant_velocity_points_are_v_t_along_the_heading() {
    let sc = road(straight_route(), 10.0, Vec::new());
    let (x0, y0, yaw, v) = (3.0, -2.0, 0.7, 7.25);
    let s = sketch(
        &mut ConstantVelocity::new(),
        &sc,
        4.0,
        ego_at(x0, y0, yaw, v),
    )
    .unwrap();
    assert!(s.timed);
    assert_eq!(s.points.len(), 17);
    for (k, p) in s.points.iter().enumerate() {
        let t = 0.5 * k as f64;
        assert_eq!(p[2], t);
        assert!((p[0] - (x0 + v * t * yaw.cos())).abs() < 1e-12);
        assert!((p[1] - (y0 + v * t * yaw.sin())).abs() < 1e-12);
        assert!(((p[0] - x0).hypot(p[1] - y0) - v * t).abs() < 1e-9);
    }
}

#[test]
fn stand_in_lateral_noise_is_present_and_bounded() {
    let sc = road(straight_route(), 10.0, Vec::new());
    let mut p = StandIn::new(11);
    let (mut max, mut sum, mut n) = (0.0f64, 0.0, 0);
    for k in 0..300 {
        let s = sketch(&mut p, &sc, k as f64 * 0.1, ego_at(0.0, 0.0, 0.0, 10.0)).unwrap();
        // The paper's format: 16 waypoints at 2 Hz from t = 0.5 s. At the
        // desired speed the IDM holds 10 m/s: the first is 5 m ahead.
        assert_eq!(s.points.len(), 16);
        for (i, q) in s.points.iter().enumerate() {
            assert_eq!(q[2], 0.5 * (i + 1) as f64);
            assert!(
                (q[0] - 10.0 * q[2]).abs() < 1e-9,
                "x {} at t {}",
                q[0],
                q[2]
            );
        }
        for q in &s.points {
            max = max.max(q[1].abs());
            sum += q[1].abs();
            n += 1;
        }
    }
    let mean = sum / n as f64;
    assert!(mean > 0.05, "mean |lateral deviation| {mean} m");
    assert!(
        max <= 3.0 * NOISE_SIGMA + 1e-9,
        "max |lateral deviation| {max} m"
    );
    // Driven in closed loop by an ideal follower, the ego wanders but stays bounded.
    let states = ideal_drive(
        &mut StandIn::new(11),
        &sc,
        ego_at(0.0, 0.0, 0.0, 10.0),
        30.0,
    );
    let wander = states.iter().map(|s| s.y.abs()).fold(0.0, f64::max);
    assert!(
        wander > 0.02 && wander <= 3.0 * NOISE_SIGMA + 1e-9,
        "closed-loop wander {wander} m"
    );
}

/// Mean signed lateral offset (left positive) from `route` of the stand-in's
/// sketches (every waypoint) for an ego at arc length 10 m.
fn mean_offset(seed: u64, route: Vec<[f64; 2]>) -> f64 {
    let r = Route::new(&route).unwrap();
    let sc = road(route, 10.0, Vec::new());
    let start = r.pose_at(10.0);
    let ego = ego_at(start.x, start.y, start.yaw, 10.0);
    let mut p = StandIn::new(seed);
    let (mut sum, mut n) = (0.0, 0);
    for k in 0..60 {
        let s = sketch(&mut p, &sc, k as f64 * 0.5, ego).unwrap();
        for q in &s.points {
            sum += r.project([q[0], q[1]], None).lateral;
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn stand_in_cuts_corners_towards_the_inside() {
    for seed in 1..=3 {
        // Same seed, same timing, same speeds: the noise is common to both.
        let curved = mean_offset(seed, left_arc(40.0, 200.0));
        let straight = mean_offset(seed, (0..=400).map(|k| [0.5 * k as f64, 0.0]).collect());
        assert!(
            curved > 0.0,
            "seed {seed}: mean offset {curved} m on the left curve"
        );
        assert!(
            curved - straight > 0.15,
            "seed {seed}: corner cut {} m",
            curved - straight
        );
    }
}

#[test]
fn stand_in_sometimes_ignores_a_stopped_lead() {
    let shape = EgoShape::lab2car_default();
    // The lead's rear bumper is 8 m ahead of the ego's front bumper.
    let rear = shape.front + 8.0;
    let sc = road(
        straight_route(),
        15.0,
        vec![car_on_x(3, rear + 2.25, 0.0, 0.0)],
    );
    let ego = ego_at(0.0, 0.0, 0.0, 10.0);
    let (mut ignoring, mut total) = (0, 0);
    for seed in 1..=6 {
        let mut p = StandIn::new(seed);
        for k in 10..300 {
            let time = k as f64 * 0.1;
            let s = sketch(&mut p, &sc, time, ego).unwrap();
            let past = s.points[3][0] >= rear;
            assert_eq!(s.points[3][2], 2.0);
            assert_eq!(past, p.ignores_leads_at(time), "seed {seed} at {time} s");
            ignoring += usize::from(past);
            total += 1;
        }
    }
    assert!(ignoring > 0, "no sketch ignored the lead");
    assert!(
        ignoring < total / 2,
        "{ignoring} of {total} sketches ignored the lead"
    );
}

#[test]
fn stand_in_is_deterministic_per_seed_and_differs_between_seeds() {
    let sc = road(
        left_arc(40.0, 200.0),
        10.0,
        vec![car_on_x(3, 60.0, 0.0, 0.0)],
    );
    let ego = ego_at(0.0, 0.0, 0.0, 8.0);
    let run = |seed: u64, times: &[f64]| -> Vec<PlannerSketch> {
        let mut p = StandIn::new(seed);
        times
            .iter()
            .map(|&t| sketch(&mut p, &sc, t, ego).unwrap())
            .collect()
    };
    let times: Vec<f64> = (0..50).map(|k| k as f64 * 0.3).collect();
    assert_eq!(run(5, &times), run(5, &times));
    assert_ne!(run(5, &times), run(6, &times));
    // Only the observation matters, not what was asked before.
    let late_first = run(5, &[12.0, 3.0]);
    assert_eq!(late_first[1], run(5, &[3.0])[0]);
}

/// A 60 m x 40 m lot at 0.2 m whose drivable area is [2, 58] x [2, 38].
fn lot() -> Grid {
    let mut g = Grid::new(300, 200, 0.2, 0.0, 0.0);
    g.fill_where(1, |x, y| {
        (2.0..=58.0).contains(&x) && (2.0..=38.0).contains(&y)
    });
    g
}

fn lot_scenario(map: Grid, goal: Pose, actors: Vec<Actor>) -> Scenario {
    Scenario {
        name: "lot".into(),
        family: Family::Lot,
        map,
        route: Vec::new(),
        speed_limit: 4.0,
        ego_log: Vec::new(),
        ego_shape: EgoShape::lab2car_default(),
        goal: Some(goal),
        actors,
        duration: 30.0,
    }
}

/// Whether the ego rectangle at `pose` lies on drivable cells (sampled at 0.1 m).
fn footprint_on_drivable(map: &Grid, b: &OrientedBox) -> bool {
    let n_d = ((b.front + b.rear) / 0.1).ceil() as usize;
    let n_l = (b.width / 0.1).ceil() as usize;
    (0..=n_d).all(|i| {
        (0..=n_l).all(|j| {
            let d = -b.rear + (b.front + b.rear) * i as f64 / n_d as f64;
            let l = -0.5 * b.width + b.width * j as f64 / n_l as f64;
            let p = b.body_point(d, l);
            map.is_drivable(p[0], p[1])
        })
    })
}

/// Checks every footprint of the path (heading from central differences).
fn assert_path_clear(sc: &Scenario, points: &[[f64; 3]], obstacles: &[OrientedBox]) {
    let n = points.len();
    assert!(n >= 2);
    for k in 0..n {
        let (a, b) = (points[k.saturating_sub(1)], points[(k + 1).min(n - 1)]);
        let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
        let shape = sc.ego_shape;
        let fp = shape.footprint(&ego_at(points[k][0], points[k][1], yaw, 0.0));
        assert!(
            footprint_on_drivable(&sc.map, &fp),
            "point {k} leaves the drivable area"
        );
        for o in obstacles {
            assert!(
                !convex_overlap(&fp.corners(), &o.corners()),
                "point {k} hits an obstacle"
            );
        }
    }
}

#[test]
fn astar_drives_around_a_parked_car_in_a_lot() {
    let goal = Pose {
        x: 50.0,
        y: 20.0,
        yaw: 0.0,
    };
    let parked = car_on_x(9, 28.0, 20.0, 0.0);
    let sc = lot_scenario(lot(), goal, vec![parked.clone()]);
    let start = ego_at(8.0, 20.0, 0.0, 0.0);
    let mut planner = AStar::new();
    let t0 = std::time::Instant::now();
    let s = sketch(&mut planner, &sc, 0.0, start).expect("a path around the parked car");
    let elapsed = t0.elapsed();
    println!(
        "A* around one parked car: {:.1} ms",
        elapsed.as_secs_f64() * 1e3
    );
    assert!(!s.timed);
    assert!(s.points.iter().all(|p| p[2] == 0.0));
    assert_eq!([s.points[0][0], s.points[0][1]], [start.x, start.y]);
    for w in s.points.windows(2) {
        let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        assert!(d > 0.3 && d <= 1.0 + 1e-9, "spacing {d}");
    }
    let end = s.points[s.points.len() - 1];
    assert!((end[0] - goal.x).hypot(end[1] - goal.y) <= 1.5 + 1e-9);
    let car = parked.footprint_at(0.0).unwrap();
    assert_path_clear(&sc, &s.points, &[car]);
    // It went round the car: somewhere beside it, well off the straight line.
    assert!(s
        .points
        .iter()
        .any(|p| (p[0] - 28.0).abs() < 2.0 && (p[1] - 20.0).abs() > 2.0));
    // The dense poses with their own headings are clear too.
    let poses = search(
        &sc.map,
        &sc.ego_shape,
        &[car],
        Pose {
            x: 8.0,
            y: 20.0,
            yaw: 0.0,
        },
        goal,
        &AStarParams::default(),
    )
    .unwrap();
    for p in &poses {
        let fp = sc.ego_shape.footprint(&ego_at(p.x, p.y, p.yaw, 0.0));
        assert!(
            footprint_on_drivable(&sc.map, &fp) && !convex_overlap(&fp.corners(), &car.corners())
        );
    }
    // A moving car on the straight line is ignored.
    let moving = car_on_x(10, 28.0, 20.0, 3.0);
    let sc2 = lot_scenario(lot(), goal, vec![moving]);
    let s2 = sketch(&mut AStar::new(), &sc2, 0.0, start).unwrap();
    assert!(
        s2.points.iter().all(|p| (p[1] - 20.0).abs() < 0.5),
        "swerved for a moving car"
    );
}

#[test]
fn astar_finds_its_way_through_a_cluttered_lot() {
    // Two rows of parked cars across the lot with one gap each, offset.
    let mut actors = Vec::new();
    let mut id = 0;
    for (x, gap_y) in [(20.0, 31.0), (38.0, 9.0)] {
        for k in 0..12 {
            let y = 4.0 + 2.7 * k as f64;
            if (y - gap_y).abs() < 3.0 {
                continue;
            }
            id += 1;
            let mut a = car_on_x(id, x, y, 0.0);
            for s in &mut a.track {
                s.yaw = std::f64::consts::FRAC_PI_2;
            }
            actors.push(a);
        }
    }
    let goal = Pose {
        x: 52.0,
        y: 20.0,
        yaw: 0.0,
    };
    let sc = lot_scenario(lot(), goal, actors);
    let obstacles: Vec<OrientedBox> = sc.actors_at(0.0).map(|(_, b)| b).collect();
    let t0 = std::time::Instant::now();
    let s = sketch(&mut AStar::new(), &sc, 0.0, ego_at(6.0, 20.0, 0.0, 0.0))
        .expect("a path through the gaps");
    println!(
        "A* through a cluttered lot: {:.1} ms",
        t0.elapsed().as_secs_f64() * 1e3
    );
    let start = Pose {
        x: 6.0,
        y: 20.0,
        yaw: 0.0,
    };
    let params = AStarParams::default();
    let (_, n) = search_counted(&sc.map, &sc.ego_shape, &obstacles, start, goal, &params);
    println!("expansions {n}, path points {}", s.points.len());
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t1 = std::time::Instant::now();
        search_counted(&sc.map, &sc.ego_shape, &obstacles, start, goal, &params);
        best = best.min(t1.elapsed().as_secs_f64() * 1e3);
    }
    println!("cluttered lot, fastest of 5 searches: {best:.1} ms");
    assert_path_clear(&sc, &s.points, &obstacles);
}

#[test]
fn astar_leaves_a_tight_spot_without_its_margin() {
    let goal = Pose {
        x: 50.0,
        y: 20.0,
        yaw: 0.0,
    };
    let shape = EgoShape::lab2car_default();
    // A parked car alongside, 0.1 m clear of the ego (inside the 0.2 m margin).
    let y = 20.0 + 0.5 * shape.width + 0.1 + 0.9;
    let beside = car_on_x(4, 8.0 + 0.5 * (shape.front - shape.rear), y, 0.0);
    let sc = lot_scenario(lot(), goal, vec![beside.clone()]);
    let s = sketch(&mut AStar::new(), &sc, 0.0, ego_at(8.0, 20.0, 0.0, 0.0)).expect("a path out");
    assert_path_clear(&sc, &s.points, &[beside.footprint_at(0.0).unwrap()]);
}

#[test]
fn astar_returns_none_when_the_goal_is_walled_off() {
    let goal = Pose {
        x: 48.0,
        y: 20.0,
        yaw: 0.0,
    };
    let mut map = lot();
    // A 1 m thick wall round a 10 m x 10 m room containing the goal.
    map.fill_where(0, |x, y| {
        let c = (x - 48.0).abs().max((y - 20.0).abs());
        (5.0..6.0).contains(&c)
    });
    let sc = lot_scenario(map, goal, Vec::new());
    let t0 = std::time::Instant::now();
    assert!(sketch(&mut AStar::new(), &sc, 0.0, ego_at(8.0, 20.0, 0.0, 0.0)).is_none());
    println!(
        "A* walled-off goal: {:.1} ms",
        t0.elapsed().as_secs_f64() * 1e3
    );
    // The same room with a door is reachable.
    let mut door = sc.clone();
    door.map.fill_where(1, |x, y| {
        (42.0..43.0).contains(&x) && (y - 20.0).abs() < 2.5
    });
    assert!(sketch(&mut AStar::new(), &door, 0.0, ego_at(8.0, 20.0, 0.0, 0.0)).is_some());
}

#[test]
fn odd_inputs_give_none_not_panics() {
    let empty = road(Vec::new(), 10.0, Vec::new());
    let ego = ego_at(0.0, 0.0, 0.0, 5.0);
    for kind in [PlannerKind::Idm, PlannerKind::StandIn, PlannerKind::AStar] {
        let mut p = make(kind, 1);
        assert_eq!(p.name(), kind.name());
        assert!(
            sketch(p.as_mut(), &empty, 0.0, ego).is_none(),
            "{}",
            kind.name()
        );
    }
    let sc = road(straight_route(), 10.0, vec![car_on_x(1, 30.0, 0.0, 0.0)]);
    let nan = ego_at(f64::NAN, 0.0, 0.0, 5.0);
    for kind in [
        PlannerKind::Idm,
        PlannerKind::StandIn,
        PlannerKind::ConstantVelocity,
    ] {
        let mut p = make(kind, 1);
        assert!(sketch(p.as_mut(), &sc, 0.0, nan).is_none());
        // Past the actors' tracks and before time zero: still a sketch.
        assert!(sketch(p.as_mut(), &sc, 1e6, ego).is_some());
        assert!(sketch(p.as_mut(), &sc, -5.0, ego).is_some());
    }
    let lot_sc = lot_scenario(
        lot(),
        Pose {
            x: 1e9,
            y: 0.0,
            yaw: 0.0,
        },
        Vec::new(),
    );
    assert!(sketch(&mut AStar::new(), &lot_sc, 0.0, ego_at(8.0, 20.0, 0.0, 0.0)).is_none());
    assert_eq!(make(PlannerKind::AStar, 0).replan_period(), 0.5);
}

/// Distance from `p` to the polyline `line`.
fn distance_to_polyline(p: [f64; 2], line: &[[f64; 3]]) -> f64 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = dx * dx + dy * dy;
            let u = if len2 > 0.0 {
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p[0] - a[0] - u * dx).hypot(p[1] - a[1] - u * dy)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn astar_reuses_its_path_between_replans_and_stops_at_the_goal() {
    let goal = Pose {
        x: 50.0,
        y: 20.0,
        yaw: 0.0,
    };
    let sc = lot_scenario(lot(), goal, vec![car_on_x(9, 28.0, 20.0, 0.0)]);
    let mut planner = AStar::new();
    let first = sketch(&mut planner, &sc, 0.0, ego_at(8.0, 20.0, 0.0, 0.0)).unwrap();
    // 0.2 s later, a little way along the path: the same path from the ego on.
    let p = first.points[3];
    let yaw =
        (first.points[4][1] - first.points[2][1]).atan2(first.points[4][0] - first.points[2][0]);
    let ego = ego_at(p[0], p[1], yaw, 2.0);
    let later = sketch(&mut planner, &sc, 0.2, ego).unwrap();
    assert_eq!([later.points[0][0], later.points[0][1]], [ego.x, ego.y]);
    assert!(later.points.len() >= first.points.len() - 4);
    for q in &later.points {
        assert!(distance_to_polyline([q[0], q[1]], &first.points) < 0.05);
    }
    // At the goal there is nothing left to do: a single point at the ego.
    let at_goal = sketch(&mut AStar::new(), &sc, 0.0, ego_at(49.5, 20.2, 0.1, 0.0)).unwrap();
    assert_eq!(at_goal.points, vec![[49.5, 20.2, 0.0]]);
}
