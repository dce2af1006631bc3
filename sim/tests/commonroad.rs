//! The CommonRoad reader against fixtures whose answers are known by
//! construction: sim/tools/make_commonroad_fixtures.py builds them with
//! commonroad-io from the constants repeated here.

use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};

use lab2car_sim::commonroad::{
    choose_time_step, implied_time_step, parse_file, parse_scenario, read_dir, read_scenario,
    ReadOptions, StepSample, DEFAULT_SPEED_LIMIT, MAP_MARGIN, REGION_MARGIN,
};
use lab2car_sim::geometry::wrap_angle;
use lab2car_sim::world::{
    ActorClass, EgoShape, Family, Scenario, PREDICTION_HORIZON, SCENARIO_DURATION, SIM_DT, WARMUP,
};

const LANE_W: f64 = 3.5;

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/commonroad")
}

fn load(name: &str) -> Scenario {
    read_scenario(&data_dir().join(format!("{name}.xml"))).unwrap()
}

/// Rear axle to centre of lab2car's default vehicle.
fn to_centre() -> f64 {
    let s = EgoShape::lab2car_default();
    0.5 * (s.front - s.rear)
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tol {tol})");
}

/// The route's spacing and its points' count (>= 2).
fn check_spacing(s: &Scenario) {
    assert!(s.route.len() >= 2);
    for w in s.route.windows(2) {
        let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        assert!(d > 0.0 && d <= 0.5 + 1e-9, "route spacing {d}");
    }
}

/// The warm-up log's shape: WARMUP / SIM_DT + 1 samples at constant speed v.
fn check_log_shape(s: &Scenario, v: f64) {
    assert_eq!(s.ego_log.len(), (WARMUP / SIM_DT).round() as usize + 1);
    for e in &s.ego_log {
        close(e.v, v, 1e-12, "warm-up speed");
        close(e.a, 0.0, 0.0, "warm-up acceleration");
    }
}

// --- straight_lead_brake -------------------------------------------------

const S_DT: f64 = 0.2;
const LEAD_X0: f64 = 50.0;
const LEAD_V0: f64 = 15.0;
const LEAD_BRAKE_T: f64 = 2.0;
const LEAD_DECEL: f64 = 4.0;
const LEAD_STEPS: usize = 60;

fn lead_state(t: f64) -> (f64, f64) {
    if t <= LEAD_BRAKE_T {
        return (LEAD_X0 + LEAD_V0 * t, LEAD_V0);
    }
    let tb = (t - LEAD_BRAKE_T).min(LEAD_V0 / LEAD_DECEL);
    (
        LEAD_X0 + LEAD_V0 * LEAD_BRAKE_T + LEAD_V0 * tb - 0.5 * LEAD_DECEL * tb * tb,
        LEAD_V0 - LEAD_DECEL * tb,
    )
}

#[test]
fn straight_road_raster_route_ego_goal_and_speed_limit() {
    let s = load("straight_lead_brake");
    assert_eq!(s.name, "straight_lead_brake");
    assert_eq!(s.family, Family::CommonRoad);
    assert_eq!(s.duration, SCENARIO_DURATION);
    close(
        s.speed_limit,
        22.22,
        1e-12,
        "speed limit (sign 274 on lanelet 1)",
    );

    // Raster: both lanes and the line between them drivable, 2 m beyond the edges not.
    close(s.map.resolution, 0.2, 0.0, "resolution");
    for k in 0..200 {
        let x = 0.5 + k as f64;
        for y in [0.5 * LANE_W, LANE_W, 1.5 * LANE_W, 0.1, 2.0 * LANE_W - 0.1] {
            assert!(s.map.is_drivable(x, y), "({x}, {y}) drivable");
        }
        assert!(!s.map.is_drivable(x, -2.0), "({x}, -2) not drivable");
        assert!(!s.map.is_drivable(x, 2.0 * LANE_W + 2.0));
    }
    for y in [0.5 * LANE_W, 1.5 * LANE_W] {
        assert!(!s.map.is_drivable(-2.0, y));
    }
    // The route's 50 m straight extension past x = 200 is drivable, as wide
    // as lanelet 2's end (the ego lane, y in [0, 3.5]); the left lane is not continued.
    for x in [200.5, 225.0, 249.5] {
        assert!(s.map.is_drivable(x, 0.5 * LANE_W) && s.map.is_drivable(x, 0.1));
        assert!(s.map.is_drivable(x, LANE_W - 0.1));
        assert!(!s.map.is_drivable(x, LANE_W + 0.4) && !s.map.is_drivable(x, -0.4));
        assert!(!s.map.is_drivable(x, 1.5 * LANE_W));
    }
    assert!(!s.map.is_drivable(250.5, 0.5 * LANE_W));
    // The raster covers the lanelets and the extension plus a 5 m margin.
    close(s.map.origin_x, -5.0, 1e-9, "origin x");
    close(s.map.origin_y, -5.0, 1e-9, "origin y");
    assert!(s.map.width as f64 * 0.2 >= 210.0 - 1e-9 && s.map.height as f64 * 0.2 >= 17.0 - 1e-9);

    // Route: the ego lane's centreline through lanelets 1 -> 2, then 50 m straight.
    check_spacing(&s);
    close(s.route[0][0], 0.0, 1e-9, "route start x");
    for p in &s.route {
        close(p[1], 0.5 * LANE_W, 0.05, "route lateral error");
    }
    assert!(
        s.route.iter().any(|p| (p[0] - 150.0).abs() < 0.5),
        "route through lanelet 2"
    );
    let last = s.route[s.route.len() - 1];
    close(last[0], 250.0, 1e-9, "route extended 50 m past x = 200");

    // Ego: rear axle = centre (20, 1.75) - 1.425 m along heading 0; 15 m/s along the route.
    check_log_shape(&s, 15.0);
    let e0 = s.ego_log[0];
    close(e0.x, 20.0 - to_centre(), 1e-9, "ego rear-axle x");
    close(e0.y, 0.5 * LANE_W, 1e-9, "ego rear-axle y");
    close(e0.yaw, 0.0, 1e-12, "ego yaw");
    for (k, e) in s.ego_log.iter().enumerate() {
        close(e.x, e0.x + 15.0 * k as f64 * SIM_DT, 1e-9, "warm-up x");
        close(e.y, e0.y, 1e-9, "warm-up y");
        close(e.yaw, 0.0, 1e-12, "warm-up yaw");
        close(e.steer, 0.0, 1e-12, "warm-up steer");
    }

    // Goal: rectangle centre (180, 1.75), orientation interval [-0.2, 0.2] -> yaw 0.
    let g = s.goal.expect("goal");
    close(g.x, 180.0 - to_centre(), 1e-9, "goal x");
    close(g.y, 0.5 * LANE_W, 1e-9, "goal y");
    close(g.yaw, 0.0, 1e-12, "goal yaw");
}

#[test]
fn straight_road_lead_car_is_resampled_from_its_file_steps() {
    let s = load("straight_lead_brake");
    assert_eq!(s.actors.len(), 1);
    let a = &s.actors[0];
    assert_eq!((a.id, a.class), (100, ActorClass::Vehicle));
    close(a.length, 4.5, 0.0, "length");
    close(a.width, 1.8, 0.0, "width");
    close(a.t_start, 0.0, 0.0, "t_start");
    // The file's 0.2 s steps at SIM_DT = 0.1: 12 s of track, 121 samples.
    let t_end = LEAD_STEPS as f64 * S_DT;
    assert_eq!(a.track.len(), (t_end / SIM_DT).round() as usize + 1);
    for k in 0..=LEAD_STEPS {
        let t = k as f64 * S_DT;
        let st = a.state_at(t).unwrap();
        let (x, v) = lead_state(t);
        close(st.x, x, 1e-6, "lead x at a file step");
        close(st.y, 0.5 * LANE_W, 1e-6, "lead y");
        close(st.v, v, 1e-6, "lead v at a file step");
        close(st.yaw, 0.0, 1e-9, "lead yaw");
        if k < LEAD_STEPS {
            // Half-way between file steps: the mean of its neighbours.
            let mid = a.state_at(t + 0.5 * S_DT).unwrap();
            let (x1, v1) = lead_state(t + S_DT);
            close(mid.x, 0.5 * (x + x1), 1e-6, "lead x between file steps");
            close(mid.v, 0.5 * (v + v1), 1e-6, "lead v between file steps");
        }
    }
    assert!(
        a.state_at(t_end + 0.05).is_none(),
        "absent after the file's last step"
    );
}

// --- curved_parked_oncoming ----------------------------------------------

const R: f64 = 100.0;
const PARKED_PHI: f64 = 0.6;
const ONC_PHI0: f64 = 1.5;
const ONC_V: f64 = 10.0;
const ONC_STEPS: usize = 140;
const C_DT: f64 = 0.1;

fn arc_pt(r: f64, phi: f64) -> [f64; 2] {
    [r * phi.sin(), R - r * phi.cos()]
}

/// Radius and angle of a point about the arc's centre (0, R).
fn polar(p: [f64; 2]) -> (f64, f64) {
    let (dx, dy) = (p[0], p[1] - R);
    (dx.hypot(dy), dx.atan2(-dy))
}

#[test]
fn curved_road_raster_route_and_ego() {
    let s = load("curved_parked_oncoming");
    close(
        s.speed_limit,
        DEFAULT_SPEED_LIMIT,
        0.0,
        "no sign: default speed limit",
    );
    close(DEFAULT_SPEED_LIMIT, 13.89, 0.0, "default");

    for k in 0..=90 {
        let phi = (k as f64).to_radians();
        for r in [R, R - LANE_W, R - 0.5 * LANE_W, R + 0.5 * LANE_W - 0.1] {
            let p = arc_pt(r, phi);
            assert!(s.map.is_drivable(p[0], p[1]), "r {r} phi {phi} drivable");
        }
        for r in [R + 0.5 * LANE_W + 2.0, R - 1.5 * LANE_W - 2.0] {
            let p = arc_pt(r, phi);
            assert!(
                !s.map.is_drivable(p[0], p[1]),
                "r {r} phi {phi} not drivable"
            );
        }
    }

    // Route: the ego lane's centreline (radius R) from phi = 0 to pi / 2, then straight.
    check_spacing(&s);
    let mut on_arc = 0;
    for p in &s.route {
        let (r, phi) = polar(*p);
        if p[1] <= R {
            on_arc += 1;
            close(r, R, 0.05, "route lateral error on the arc");
            assert!((-1e-9..=FRAC_PI_2 + 1e-9).contains(&phi));
        }
    }
    assert!(
        on_arc as f64 >= 0.5 * PI * R / 0.5,
        "the arc is densely sampled"
    );
    let first = s.route[0];
    close(first[0], 0.0, 1e-9, "route starts at phi = 0");
    close(first[1], 0.0, 1e-9, "route starts at phi = 0");
    let last = s.route[s.route.len() - 1];
    close(
        (last[0] - R).hypot(last[1] - R),
        50.0,
        1e-6,
        "50 m extension",
    );
    assert!(last[1] > R + 49.0);

    // Ego: centre on the arc at phi = 0.05, heading 0.05; rear axle 1.425 m behind.
    check_log_shape(&s, 8.0);
    let c = arc_pt(R, 0.05);
    let e0 = s.ego_log[0];
    close(
        e0.x,
        c[0] - to_centre() * 0.05f64.cos(),
        1e-9,
        "ego rear-axle x",
    );
    close(
        e0.y,
        c[1] - to_centre() * 0.05f64.sin(),
        1e-9,
        "ego rear-axle y",
    );
    close(e0.yaw, 0.05, 1e-12, "ego yaw");
    // Along the arc at 8 m/s: the rear axle's angle advances by 8 t / R.
    let (r0, phi0) = polar([e0.x, e0.y]);
    for (k, e) in s.ego_log.iter().enumerate().skip(1) {
        let t = k as f64 * SIM_DT;
        let (r, phi) = polar([e.x, e.y]);
        close(r, r0, 0.05, "warm-up radius");
        close(phi, phi0 + 8.0 * t / R, 0.05 / R, "warm-up angle");
        close(
            wrap_angle(e.yaw - phi),
            wrap_angle(0.05 - phi0),
            0.02,
            "warm-up heading",
        );
        close(
            e.steer,
            (EgoShape::lab2car_default().wheelbase / R).atan(),
            2e-3,
            "warm-up steer",
        );
    }

    // Goal: circle centre on the arc at phi = 1.4, orientation midpoint 1.4.
    let g = s.goal.expect("goal");
    let gc = arc_pt(R, 1.4);
    close(g.yaw, 1.4, 1e-9, "goal yaw");
    close(g.x, gc[0] - to_centre() * 1.4f64.cos(), 1e-6, "goal x");
    close(g.y, gc[1] - to_centre() * 1.4f64.sin(), 1e-6, "goal y");
}

#[test]
fn curved_road_obstacles() {
    let s = load("curved_parked_oncoming");
    let ids: Vec<u32> = s.actors.iter().map(|a| a.id).collect();
    assert_eq!(ids, [200, 201, 202]);

    // Parked car: a static obstacle of type parkedVehicle -> a constant Vehicle track.
    let p = &s.actors[0];
    assert_eq!(p.class, ActorClass::Vehicle);
    close(p.length, 4.6, 0.0, "parked length");
    close(p.width, 1.9, 0.0, "parked width");
    let pc = arc_pt(R, PARKED_PHI);
    for t in [0.0, 10.0, SCENARIO_DURATION + PREDICTION_HORIZON] {
        let st = p
            .state_at(t)
            .expect("parked car present over scenario and horizon");
        close(st.x, pc[0], 1e-6, "parked x");
        close(st.y, pc[1], 1e-6, "parked y");
        close(st.yaw, PARKED_PHI, 1e-9, "parked yaw");
        close(st.v, 0.0, 0.0, "parked v");
    }

    // Oncoming car along radius R - 3.5, clockwise.
    let o = &s.actors[1];
    assert_eq!(o.class, ActorClass::Vehicle);
    close(o.length, 4.4, 0.0, "oncoming length");
    for k in 0..=ONC_STEPS {
        let t = k as f64 * C_DT;
        let phi = ONC_PHI0 - ONC_V * t / (R - LANE_W);
        let q = arc_pt(R - LANE_W, phi);
        let st = o.state_at(t).unwrap();
        close(st.x, q[0], 1e-6, "oncoming x");
        close(st.y, q[1], 1e-6, "oncoming y");
        close(wrap_angle(st.yaw - (phi + PI)), 0.0, 1e-6, "oncoming yaw");
        close(st.v, ONC_V, 1e-9, "oncoming v");
    }
    assert!(o.state_at(ONC_STEPS as f64 * C_DT + 0.05).is_none());

    // Pedestrian: circle radius 0.35 -> 0.7 m square, walking along +y.
    let w = &s.actors[2];
    assert_eq!(w.class, ActorClass::Pedestrian);
    close(w.length, 0.7, 1e-12, "pedestrian length");
    close(w.width, 0.7, 1e-12, "pedestrian width");
    close(w.t_start, 0.0, 0.0, "pedestrian t_start");
    for k in 0..=30 {
        let t = k as f64 * C_DT;
        let st = w.state_at(t).unwrap();
        close(st.x, 30.0, 1e-9, "pedestrian x");
        close(st.y, 12.0 + 1.2 * k as f64 * C_DT, 1e-6, "pedestrian y");
    }
    assert!(w.state_at(3.05).is_none());
}

// --- merge_chain -----------------------------------------------------------

const M_DT: f64 = 0.05;
const TRUCK_STEPS: usize = 200;
const TRUCK_X0: f64 = 5.0;
const TRUCK_V: f64 = 20.0;

/// The centreline of ramp 20 -> taper 21 -> main lane 12, as y(x).
fn merge_centre_y(x: f64) -> f64 {
    if x <= 60.0 {
        -12.0 + 10.25 * x / 60.0
    } else if x <= 120.0 {
        -1.75 + LANE_W * (x - 60.0) / 60.0
    } else {
        0.5 * LANE_W
    }
}

#[test]
fn merge_route_follows_the_successor_chain_to_the_goal_lanelet() {
    let s = load("merge_chain");
    check_spacing(&s);
    close(s.route[0][0], 0.0, 1e-9, "route starts at the ramp's start");
    close(
        s.route[0][1],
        -12.0,
        1e-9,
        "route starts at the ramp's start",
    );
    for p in s.route.iter().filter(|p| p[0] <= 180.0) {
        close(p[1], merge_centre_y(p[0]), 0.05, "route lateral error");
    }
    // Through the taper (21) into lanelet 12, not the first-listed exit 30.
    assert!(s
        .route
        .iter()
        .any(|p| (p[0] - 90.0).abs() < 0.3 && p[1].abs() < 0.1));
    assert!(s.route.iter().any(|p| (p[0] - 170.0).abs() < 0.3));
    assert!(s.route.iter().all(|p| p[0] < 120.0 || p[1] > 1.7));
    let last = s.route[s.route.len() - 1];
    close(last[0], 230.0, 1e-9, "extended past lanelet 12");

    // The taper's MAX_SPEED sign (16.67) is on the route; the exit's (8.33) is not.
    close(s.speed_limit, 16.67, 1e-12, "speed limit");

    // Ego on the ramp's centreline at x = 10, heading along the ramp.
    let yaw = 10.25f64.atan2(60.0);
    let e0 = s.ego_log[0];
    close(
        e0.x,
        10.0 - to_centre() * yaw.cos(),
        1e-9,
        "ego rear-axle x",
    );
    close(
        e0.y,
        merge_centre_y(10.0) - to_centre() * yaw.sin(),
        1e-9,
        "ego rear-axle y",
    );
    close(e0.yaw, yaw, 1e-9, "ego yaw");
    check_log_shape(&s, 12.0);
    let last = s.ego_log[s.ego_log.len() - 1];
    close(
        last.x,
        e0.x + 12.0 * WARMUP * yaw.cos(),
        1e-6,
        "warm-up along the ramp",
    );
    close(
        last.y,
        e0.y + 12.0 * WARMUP * yaw.sin(),
        1e-6,
        "warm-up along the ramp",
    );

    // Goal: lanelet 12's centre, its heading (no orientation given).
    let g = s.goal.expect("goal");
    close(g.x, 150.0 - to_centre(), 1e-9, "goal x");
    close(g.y, 0.5 * LANE_W, 1e-9, "goal y");
    close(g.yaw, 0.0, 1e-12, "goal yaw");

    // Raster: ramp, taper, main road and exit drivable; between ramp and road not.
    for x in [5.0, 30.0, 55.0] {
        assert!(s.map.is_drivable(x, merge_centre_y(x)));
        assert!(s.map.is_drivable(x, 0.5 * LANE_W));
    }
    assert!(s.map.is_drivable(90.0, 0.0) && s.map.is_drivable(150.0, -3.25));
    assert!(!s.map.is_drivable(30.0, -2.5));
    assert!(!s.map.is_drivable(90.0, LANE_W + 2.0));
}

#[test]
fn merge_without_goal_follows_the_first_listed_successor() {
    let path = data_dir().join("merge_chain.xml");
    let xml = std::fs::read_to_string(path).unwrap();
    let start = xml.find("<goalState>").unwrap();
    let end = xml.find("</goalState>").unwrap() + "</goalState>".len();
    let no_goal = format!("{}{}", &xml[..start], &xml[end..]);
    let s = parse_scenario(&no_goal, "merge_no_goal").unwrap();
    assert_eq!(s.name, "merge_no_goal");
    assert!(s.goal.is_none());
    // The exit 30 ends at (180, -8.25).
    assert!(s
        .route
        .iter()
        .any(|p| (p[0] - 180.0).abs() < 1e-6 && (p[1] + 8.25).abs() < 1e-6));
    // The exit's sign comes after the taper's along the route: still 16.67.
    close(
        s.speed_limit,
        16.67,
        1e-12,
        "first speed sign along the route",
    );
}

#[test]
fn merge_with_a_position_goal_routes_to_the_lanelet_containing_it() {
    let path = data_dir().join("merge_chain.xml");
    let xml = std::fs::read_to_string(path).unwrap();
    let circle = "<circle><radius>2</radius><center><x>150</x><y>1.75</y></center></circle>";
    let s = parse_scenario(
        &xml.replace("<lanelet ref=\"12\"/>", circle),
        "merge_circle",
    )
    .unwrap();
    assert!(
        s.route.iter().all(|p| p[0] < 120.0 || p[1] > 1.7),
        "via 12, not the exit"
    );
    // No orientation interval: the route's heading at the goal (0).
    let g = s.goal.expect("goal");
    close(g.x, 150.0 - to_centre(), 1e-9, "goal x");
    close(g.yaw, 0.0, 1e-12, "goal yaw from the route");
}

#[test]
fn merge_truck_is_resampled_from_the_files_finer_steps() {
    let s = load("merge_chain");
    assert_eq!(s.actors.len(), 1);
    let a = &s.actors[0];
    assert_eq!((a.id, a.class), (300, ActorClass::Vehicle));
    close(a.length, 12.0, 0.0, "truck length");
    close(a.width, 2.5, 0.0, "truck width");
    close(a.t_start, 0.0, 0.0, "t_start");
    assert_eq!(
        a.track.len(),
        (TRUCK_STEPS as f64 * M_DT / SIM_DT).round() as usize + 1
    );
    for k in 0..=TRUCK_STEPS {
        // Every other file step is a track sample; the others lie between.
        let t = k as f64 * M_DT;
        let st = a.state_at(t).unwrap();
        close(
            st.x,
            TRUCK_X0 + TRUCK_V * k as f64 * M_DT,
            1e-6,
            "truck x at a file step",
        );
        close(st.y, 0.5 * LANE_W, 1e-9, "truck y");
    }
}

#[test]
fn read_dir_reads_every_fixture_sorted_by_name() {
    let all = read_dir(&data_dir(), &ReadOptions::default()).unwrap();
    let names: Vec<&str> = all
        .loaded
        .iter()
        .map(|(_, l)| l.scenario.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "curved_parked_oncoming",
            "merge_chain",
            "straight_lead_brake"
        ]
    );
    assert!(all.skipped.is_empty());
    assert!(read_dir(&data_dir().join("no_such_dir"), &ReadOptions::default()).is_err());
    assert!(read_scenario(&data_dir().join("missing.xml")).is_err());
}

#[test]
fn read_dir_skips_the_files_it_cannot_use_and_reads_the_rest() {
    let dir = std::env::temp_dir().join(format!("l2c-skip-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        data_dir().join("merge_chain.xml"),
        dir.join("b_merge_chain.xml"),
    )
    .unwrap();
    std::fs::write(dir.join("a_broken.xml"), "<commonRoad").unwrap();
    std::fs::write(
        dir.join("c_off_map.xml"),
        minimal("0.1", "", &PROBLEM.replace("<y>2</y>", "<y>200</y>")),
    )
    .unwrap();
    std::fs::write(dir.join("notes.txt"), "not a scenario").unwrap();
    let read = read_dir(&dir, &ReadOptions::default()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let loaded: Vec<&str> = read.loaded.iter().map(|(f, _)| f.as_str()).collect();
    assert_eq!(loaded, ["b_merge_chain.xml"]);
    let skipped: Vec<&str> = read.skipped.iter().map(|s| s.file.as_str()).collect();
    assert_eq!(skipped, ["a_broken.xml", "c_off_map.xml"]);
    assert!(
        read.skipped[0].reason.contains("not XML"),
        "{}",
        read.skipped[0].reason
    );
    assert!(
        read.skipped[1].reason.contains("no lanelet"),
        "{}",
        read.skipped[1].reason
    );
}

// --- hand-written files: edge cases and malformed input --------------------

/// A minimal valid file: one straight lanelet along +x (y in [0, 4]), one
/// obstacle given by `obstacle`, and the planning problem.
fn minimal(dt: &str, obstacle: &str, problem: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<commonRoad timeStepSize="{dt}" commonRoadVersion="2020a" benchmarkID="X" date="2020-01-01" author="" affiliation="" source="">
  <lanelet id="1">
    <leftBound><point><x>0</x><y>4</y></point><point><x>40</x><y>4</y></point></leftBound>
    <rightBound><point><x>0</x><y>0</y></point><point><x>40</x><y>0</y></point></rightBound>
    <laneletType>urban</laneletType>
  </lanelet>
  {obstacle}
  <planningProblem id="9">{problem}</planningProblem>
</commonRoad>"#
    )
}

const PROBLEM: &str = r#"<initialState><time><exact>0</exact></time>
  <position><point><x>10</x><y>2</y></point></position>
  <orientation><exact>0</exact></orientation><velocity><exact>5</exact></velocity></initialState>"#;

fn state(step: usize, x: f64, yaw: &str) -> String {
    format!(
        "<state><time><exact>{step}</exact></time><position><point><x>{x}</x><y>2</y></point></position>\
         <orientation>{yaw}</orientation><velocity><intervalStart>1</intervalStart><intervalEnd>3</intervalEnd></velocity></state>"
    )
}

#[test]
fn headings_interpolate_on_the_circle_and_intervals_give_midpoints() {
    let obstacle = format!(
        "<dynamicObstacle id=\"5\"><type>bicycle</type><shape><rectangle><length>2</length><width>0.8</width></rectangle></shape>\
         <initialState><time><exact>0</exact></time><position><point><x>30</x><y>2</y></point></position>\
         <orientation><exact>3.1</exact></orientation><velocity><exact>2</exact></velocity></initialState>\
         <trajectory>{}{}</trajectory></dynamicObstacle>",
        state(1, 29.0, "<exact>-3.1</exact>"),
        state(2, 28.0, "<intervalStart>3.0</intervalStart><intervalEnd>3.2</intervalEnd>")
    );
    let s = parse_scenario(&minimal("0.2", &obstacle, PROBLEM), "wrap").unwrap();
    let a = &s.actors[0];
    assert_eq!(a.class, ActorClass::Cyclist);
    assert_eq!(a.track.len(), 5);
    // Between 3.1 and -3.1 the short way round: pi, not 0.
    let mid = a.track[1];
    close(wrap_angle(mid.yaw - PI), 0.0, 1e-9, "heading through pi");
    close(mid.x, 29.5, 1e-9, "x between steps");
    close(
        mid.v,
        2.0,
        1e-9,
        "speed between 2 and the interval midpoint 2",
    );
    close(a.track[4].yaw, 3.1, 1e-9, "orientation interval midpoint");
    // No goal state: no goal; no sign: default limit.
    assert!(s.goal.is_none());
    close(
        s.speed_limit,
        DEFAULT_SPEED_LIMIT,
        0.0,
        "default speed limit",
    );
    // The route is the lanelet's centre line, extended.
    close(s.route[0][1], 2.0, 1e-12, "route y");
    close(
        s.route[s.route.len() - 1][0],
        90.0,
        1e-9,
        "route extended 50 m",
    );
}

#[test]
fn warm_up_keeps_the_initial_offset_and_relative_heading() {
    let problem = r#"<initialState><time><exact>0</exact></time>
      <position><point><x>10</x><y>3</y></point></position>
      <orientation><exact>0.1</exact></orientation><velocity><exact>4</exact></velocity></initialState>"#;
    let s = parse_scenario(&minimal("0.1", "", problem), "offset").unwrap();
    let (rx, ry) = (
        10.0 - to_centre() * 0.1f64.cos(),
        3.0 - to_centre() * 0.1f64.sin(),
    );
    check_log_shape(&s, 4.0);
    for (k, e) in s.ego_log.iter().enumerate() {
        close(e.x, rx + 4.0 * k as f64 * SIM_DT, 1e-9, "warm-up x");
        close(e.y, ry, 1e-9, "warm-up keeps the lateral offset");
        close(e.yaw, 0.1, 1e-12, "warm-up keeps the relative heading");
    }
    // Off every lanelet but within 10 m of a centreline: still routed.
    let near = problem.replace("<y>3</y>", "<y>7</y>");
    assert!(parse_scenario(&minimal("0.1", "", &near), "near").is_ok());
}

#[test]
fn late_obstacles_start_at_their_initial_step_relative_to_the_ego() {
    // dt = 0.05 s, states at steps 7..=11 with uneven motion.
    let xs = [0.0, 1.0, 3.0, 6.0, 10.0];
    let obstacle = format!(
        "<dynamicObstacle id=\"6\"><type>car</type><shape><rectangle><length>4</length><width>2</width></rectangle></shape>\
         <initialState><time><exact>7</exact></time><position><point><x>0</x><y>2</y></point></position>\
         <orientation><exact>0</exact></orientation></initialState><trajectory>{}</trajectory></dynamicObstacle>",
        (1..xs.len())
            .map(|k| state(7 + k, xs[k], "<exact>0</exact>"))
            .collect::<String>()
    );
    for (ego_step, t_start) in [(0, 0.35), (5, 0.1)] {
        let problem = PROBLEM.replace(
            "<time><exact>0</exact></time>",
            &format!("<time><exact>{ego_step}</exact></time>"),
        );
        let s = parse_scenario(&minimal("0.05", &obstacle, &problem), "late").unwrap();
        let a = &s.actors[0];
        close(
            a.t_start,
            t_start,
            1e-12,
            "t_start = (initial step - ego step) * dt",
        );
        assert!(a.state_at(t_start - 0.01).is_none());
        // Samples at steps 7, 9, 11.
        let x: Vec<f64> = a.track.iter().map(|s| s.x).collect();
        assert_eq!(x.len(), 3);
        for (got, want) in x.iter().zip([xs[0], xs[2], xs[4]]) {
            close(*got, want, 1e-9, "sample at an odd file step");
        }
    }
    // An obstacle that leaves before the ego's start is dropped.
    let problem = PROBLEM.replace(
        "<time><exact>0</exact></time>",
        "<time><exact>20</exact></time>",
    );
    let s = parse_scenario(&minimal("0.05", &obstacle, &problem), "gone").unwrap();
    assert!(s.actors.is_empty());
}

#[test]
fn static_obstacles_and_shapes() {
    let obstacles = r#"
      <staticObstacle id="7"><type>constructionZone</type><shape><circle><radius>0.5</radius></circle></shape>
        <initialState><time><exact>0</exact></time><position><point><x>20</x><y>1</y></point></position>
        <orientation><exact>0</exact></orientation></initialState></staticObstacle>
      <staticObstacle id="8"><type>unknown</type><shape><polygon>
        <point><x>-1</x><y>-0.5</y></point><point><x>1</x><y>-0.5</y></point><point><x>1</x><y>0.5</y></point></polygon></shape>
        <initialState><time><exact>0</exact></time><position><point><x>25</x><y>3</y></point></position>
        <orientation><exact>0</exact></orientation></initialState></staticObstacle>
      <dynamicObstacle id="9"><type>pedestrian</type><shape><rectangle><length>0.5</length><width>0.5</width></rectangle></shape>
        <initialState><time><exact>500</exact></time><position><point><x>5</x><y>1</y></point></position>
        <orientation><exact>0</exact></orientation></initialState><trajectory></trajectory></dynamicObstacle>"#;
    let s = parse_scenario(&minimal("0.1", obstacles, PROBLEM), "static").unwrap();
    // The pedestrian appears only at 50 s, after scenario and horizon: dropped.
    assert_eq!(s.actors.len(), 2);
    let horizon_samples = ((SCENARIO_DURATION + PREDICTION_HORIZON) / SIM_DT).round() as usize + 1;
    for a in &s.actors {
        assert_eq!(a.class, ActorClass::Static);
        assert_eq!(a.track.len(), horizon_samples);
        assert!(a.state_at(SCENARIO_DURATION + PREDICTION_HORIZON).is_some());
    }
    close(
        s.actors[0].length,
        1.0,
        1e-12,
        "circle -> square of its diameter",
    );
    close(
        s.actors[1].length,
        2.0,
        1e-12,
        "polygon bounding box length",
    );
    close(s.actors[1].width, 1.0, 1e-12, "polygon bounding box width");
}

/// A valid static obstacle.
const STATIC4: &str = "<staticObstacle id=\"4\"><type>unknown</type><shape><circle><radius>1</radius></circle></shape>\
    <initialState><time><exact>0</exact></time><position><point><x>20</x><y>1</y></point></position>\
    <orientation><exact>0</exact></orientation></initialState></staticObstacle>";

#[test]
fn malformed_inputs_give_errors_naming_what_is_wrong() {
    let ok = minimal("0.1", "", PROBLEM);
    assert!(parse_scenario(&ok, "ok").is_ok());
    let cases: Vec<(String, &str)> = vec![
        (String::new(), "not XML"),
        ("<commonRoad".into(), "not XML"),
        ("<other/>".into(), "commonRoad"),
        (ok.replace("timeStepSize=\"0.1\"", ""), "timeStepSize"),
        (ok.replace("timeStepSize=\"0.1\"", "timeStepSize=\"-1\""), "timeStepSize"),
        (ok.replace("timeStepSize=\"0.1\"", "timeStepSize=\"nan\""), "timeStepSize"),
        (minimal("0.1", "", "").replace("<planningProblem id=\"9\"></planningProblem>", ""), "planningProblem"),
        (minimal("0.1", "", ""), "initialState"),
        (ok.replace("<orientation><exact>0</exact></orientation>", ""), "orientation"),
        (ok.replace("<x>10</x>", "<x>ten</x>"), "<x>"),
        (ok.replace("<x>10</x>", "<x>1e400</x>"), "<x>"),
        (ok.replace("<x>10</x><y>2</y>", "<x>10</x><y>200</y>"), "no lanelet"),
        (ok.replace("<point><x>40</x><y>4</y></point>", ""), "leftBound"),
        (ok.replace("<rightBound>", "<rightBounds>").replace("</rightBound>", "</rightBounds>"), "rightBound"),
        (ok.replace("<lanelet id=\"1\">", "<lanelet>"), "id"),
        (
            ok.replace("<x>40</x>", "<x>4000000</x>")
                .replace("<exact>5</exact></velocity>", "<exact>5000</exact></velocity>"),
            "raster cells",
        ),
        (ok.replace("<exact>0</exact></time>", "<exact>-3</exact></time>"), "time"),
        (
            minimal(
                "0.1",
                "<dynamicObstacle id=\"3\"><type>car</type><initialState/></dynamicObstacle>",
                PROBLEM,
            ),
            "shape",
        ),
        (
            minimal(
                "0.1",
                "<dynamicObstacle id=\"3\"><type>car</type><shape><rectangle><length>0</length><width>1</width></rectangle></shape></dynamicObstacle>",
                PROBLEM,
            ),
            "length",
        ),
        (
            minimal("0.1", "<staticObstacle id=\"x\"/>", PROBLEM),
            "id",
        ),
        (minimal("0.1", "<obstacle id=\"4\"/>", PROBLEM), "2018"),
        (
            minimal("0.1", &format!("{STATIC4}{STATIC4}"), PROBLEM),
            "appears twice",
        ),
        (
            minimal("0.1", &STATIC4.replace("<time><exact>0</exact></time>", ""), PROBLEM),
            "<time>",
        ),
        (
            format!(
                "<commonRoad timeStepSize=\"0.1\">{}{}</commonRoad>",
                "<a>".repeat(100_000),
                "</a>".repeat(100_000)
            ),
            "no <lanelet>",
        ),
    ];
    for (xml, needle) in &cases {
        match parse_scenario(xml, "bad") {
            Ok(_) => panic!("accepted malformed input (expected an error about {needle}):\n{xml}"),
            Err(e) => assert!(
                e.contains(needle),
                "error {e:?} does not mention {needle:?}"
            ),
        }
    }
}

#[test]
fn truncated_and_corrupted_files_never_panic() {
    let xml = std::fs::read_to_string(data_dir().join("straight_lead_brake.xml")).unwrap();
    let n = xml.len();
    for k in 0..200 {
        let mut cut = n * k / 200;
        while !xml.is_char_boundary(cut) {
            cut -= 1;
        }
        assert!(parse_scenario(&xml[..cut], "cut").is_err());
    }
    // Corrupt one number at a time (every 37th occurrence of a digit run).
    let digits: Vec<usize> = xml
        .char_indices()
        .filter(|(i, c)| c.is_ascii_digit() && !xml[..*i].ends_with(|p: char| p.is_ascii_digit()))
        .map(|(i, _)| i)
        .collect();
    for (m, &i) in digits.iter().enumerate().step_by(37) {
        let bad = ["-", "x", "9e9", "", "0"][m % 5];
        let corrupted = format!("{}{}{}", &xml[..i], bad, &xml[i + 1..]);
        let _ = parse_scenario(&corrupted, "corrupt");
    }
}

// --- the time step, the 2018 format, the raster region ----------------------

/// A straight track of `n` states every `k` file steps, `v(i)` at state i,
/// moving `step` seconds' worth of the mean speed between states.
fn track(n: usize, k: i64, step: f64, v: impl Fn(usize) -> f64) -> Vec<StepSample> {
    let mut x = 0.0;
    (0..n)
        .map(|i| {
            if i > 0 {
                x += 0.5 * (v(i - 1) + v(i)) * step * k as f64;
            }
            StepSample {
                step: i as i64 * k,
                pos: [x, 0.0],
                v: v(i),
            }
        })
        .collect()
}

#[test]
fn the_implied_time_step_is_the_median_ratio_of_displacement_to_speed() {
    // True step 0.2 s: a car at 10 m/s (2 m per step), one accelerating from
    // 10 to 19 m/s (constant acceleration: the mean speed is exact), one every
    // second step; a parked car and a crawling one (below 2 m/s) do not count.
    let tracks = vec![
        track(11, 1, 0.2, |_| 10.0),
        track(10, 1, 0.2, |i| 10.0 + i as f64),
        track(6, 2, 0.2, |_| -15.0),
        track(30, 1, 0.2, |_| 0.0),
        track(30, 1, 0.2, |_| 1.5),
    ];
    // 10 + 9 + 5 = 24 pairs, every ratio 0.2.
    let (dt, pairs) = implied_time_step(&tracks).unwrap();
    assert_eq!(pairs, 24);
    close(dt, 0.2, 1e-12, "implied step");
    assert_eq!(choose_time_step(0.1, Some(dt)), 0.2);
    // The median ignores a minority of wrong velocities: 5 of 24 pairs report
    // half the speed (ratio 0.4); the median stays 0.2.
    let mut bad = tracks.clone();
    bad.push(track(6, 1, 0.4, |_| 5.0));
    let (dt, pairs) = implied_time_step(&bad).unwrap();
    assert_eq!(pairs, 29);
    close(dt, 0.2, 1e-12, "median with outliers");
    // Fewer than 20 pairs: no estimate, the declared step stays.
    assert_eq!(implied_time_step(&[track(20, 1, 0.5, |_| 8.0)]), None);
    assert_eq!(choose_time_step(0.1, None), 0.1);
    // Within 20 % of the declared step: kept; beyond: rounded to two digits.
    assert_eq!(choose_time_step(0.1, Some(0.115)), 0.1);
    assert_eq!(choose_time_step(0.1, Some(0.4953)), 0.5);
    assert_eq!(choose_time_step(0.2, Some(0.0402)), 0.04);
    assert_eq!(choose_time_step(0.1, Some(0.2493)), 0.25);
}

/// A dynamic obstacle along y = 2 at 10 m/s with `n` states, 2 m apart (a
/// true step of 0.2 s), as a 2020a `dynamicObstacle` or a 2018 `obstacle`.
fn moving_car(id: u32, n: usize, tag_2018: bool) -> String {
    let states: String = (1..n)
        .map(|k| {
            format!(
                "<state><time><exact>{k}</exact></time><position><point><x>{}</x><y>2</y></point></position>\
                 <orientation><exact>0</exact></orientation><velocity><exact>10</exact></velocity></state>",
                12.0 + 2.0 * k as f64
            )
        })
        .collect();
    let body = format!(
        "<type>car</type><shape><rectangle><length>4</length><width>2</width></rectangle></shape>\
         <initialState><time><exact>0</exact></time><position><point><x>12</x><y>2</y></point></position>\
         <orientation><exact>0</exact></orientation><velocity><exact>10</exact></velocity></initialState>\
         <trajectory>{states}</trajectory>"
    );
    if tag_2018 {
        format!("<obstacle id=\"{id}\"><role>dynamic</role>{body}</obstacle>")
    } else {
        format!("<dynamicObstacle id=\"{id}\">{body}</dynamicObstacle>")
    }
}

#[test]
fn a_declared_step_the_motion_contradicts_is_replaced() {
    // Declared 0.1 s; the positions (2 m per step at 10 m/s) imply 0.2 s.
    let xml = minimal("0.1", &moving_car(7, 25, false), PROBLEM);
    let l = parse_file(&xml, "wrong_dt", &ReadOptions::default()).unwrap();
    assert_eq!(l.info.declared_dt, 0.1);
    assert_eq!(l.info.step_pairs, 24);
    close(l.info.implied_dt.unwrap(), 0.2, 1e-12, "implied");
    assert_eq!(l.info.used_dt, 0.2);
    assert!(l.info.corrected());
    // Replayed at 0.2 s per file step: 10 m/s, at x = 12 + 10 t.
    let a = &l.scenario.actors[0];
    for t in [0.0, 1.0, 2.5, 4.8] {
        close(a.state_at(t).unwrap().x, 12.0 + 10.0 * t, 1e-9, "x");
    }
    // 24 file steps x 0.2 s = 4.8 s: 49 samples at SIM_DT.
    assert_eq!(a.track.len(), 49);
    // A consistent file is left alone.
    let xml = minimal("0.2", &moving_car(7, 25, false), PROBLEM);
    let l = parse_file(&xml, "right_dt", &ReadOptions::default()).unwrap();
    assert_eq!(l.info.used_dt, 0.2);
    assert!(!l.info.corrected());
}

#[test]
fn the_2018_format_reads_obstacles_by_role() {
    let obstacles = format!(
        "{}<obstacle id=\"8\"><role>static</role><type>parkedVehicle</type>\
         <shape><rectangle><length>4</length><width>2</width></rectangle></shape>\
         <initialState><time><exact>0</exact></time><position><point><x>30</x><y>1</y></point></position>\
         <orientation><exact>0</exact></orientation></initialState></obstacle>",
        moving_car(7, 25, true)
    );
    let xml = minimal("0.2", &obstacles, PROBLEM).replace("2020a", "2018b");
    let l = parse_file(&xml, "old", &ReadOptions::default()).unwrap();
    assert!(l.info.format_2018);
    assert_eq!(l.info.version, "2018b");
    let s = &l.scenario;
    assert_eq!(s.actors.len(), 2);
    assert_eq!(
        (s.actors[0].id, s.actors[0].class),
        (7, ActorClass::Vehicle)
    );
    close(
        s.actors[0].state_at(1.0).unwrap().x,
        22.0,
        1e-9,
        "dynamic x at 1 s",
    );
    assert_eq!(
        (s.actors[1].id, s.actors[1].class),
        (8, ActorClass::Vehicle)
    );
    close(s.actors[1].state_at(20.0).unwrap().x, 30.0, 0.0, "static x");
    // A role that is neither is an error naming the format.
    let bad = xml.replace("<role>static</role>", "<role>other</role>");
    let e = parse_file(&bad, "old", &ReadOptions::default()).unwrap_err();
    assert!(e.contains("2018") && e.contains("other"), "{e}");
}

#[test]
fn the_raster_covers_the_region_the_run_needs_not_the_network() {
    // One straight lanelet 3 km long (y in [0, 4]); the ego at x = 10 (its
    // centre), 5 m/s, below the default speed limit: it can cover
    // DEFAULT_SPEED_LIMIT x (duration + horizon) ahead of its rear axle.
    let xml = minimal("0.1", "", PROBLEM).replace("<x>40</x>", "<x>3000</x>");
    for duration in [SCENARIO_DURATION, 10.0] {
        let l = parse_file(&xml, "long", &ReadOptions { duration }).unwrap();
        let g = &l.scenario.map;
        let rear_x = 10.0 - to_centre();
        let reach = DEFAULT_SPEED_LIMIT * (duration + PREDICTION_HORIZON);
        // x: from the network's start minus its margin (the region reaches
        // further back) to the reach plus the region's margin.
        close(g.origin_x, -MAP_MARGIN, 1e-9, "origin x");
        let far = rear_x + reach + REGION_MARGIN;
        let width = ((far + MAP_MARGIN) / g.resolution).ceil();
        close(g.width as f64, width, 0.0, "width");
        // y: the lanelet plus the network's margin (narrower than the region's).
        close(g.origin_y, -MAP_MARGIN, 1e-9, "origin y");
        close(
            g.height as f64,
            ((4.0 + 2.0 * MAP_MARGIN) / g.resolution).ceil(),
            0.0,
            "height",
        );
        close(l.info.network_span[0], 3000.0, 1e-9, "network span");
        assert!(g.is_drivable(far - 1.0, 2.0) && !g.is_drivable(far + 1.0, 2.0));
    }
}
