//! The closed loop end to end with a planner written here (independent of
//! the library's planners): a route follower at a fixed speed.
use lab2car_sim::closed_loop::{run, RunOptions};
use lab2car_sim::planners::{Observation, Planner, PlannerKind, PlannerSketch};
use lab2car_sim::results::Mode;
use lab2car_sim::scenarios::generate;
use lab2car_sim::world::Family;

/// Drives along the route at `speed`, ignoring everything (17 waypoints at 2 Hz).
struct RouteAtSpeed {
    speed: f64,
}

impl Planner for RouteAtSpeed {
    fn name(&self) -> &'static str {
        "route at speed"
    }
    fn sketch(&mut self, obs: &Observation) -> Option<PlannerSketch> {
        let r = &obs.scenario.route;
        // Nearest route vertex, then walk along the polyline.
        let (mut best, mut bd) = (0, f64::INFINITY);
        for (i, p) in r.iter().enumerate() {
            let d = (p[0] - obs.ego.x).powi(2) + (p[1] - obs.ego.y).powi(2);
            if d < bd {
                bd = d;
                best = i;
            }
        }
        let mut pts = Vec::new();
        let mut i = best;
        let mut travelled = 0.0;
        for k in 0..=16 {
            let want = self.speed * 0.5 * k as f64;
            while travelled < want && i + 1 < r.len() {
                travelled +=
                    ((r[i + 1][0] - r[i][0]).powi(2) + (r[i + 1][1] - r[i][1]).powi(2)).sqrt();
                i += 1;
            }
            pts.push([r[i][0], r[i][1], 0.5 * k as f64]);
        }
        Some(PlannerSketch {
            points: pts,
            timed: true,
        })
    }
}

#[test]
fn lane_follow_runs_without_events_and_lab2car_slows_for_a_braking_lead() {
    let s = generate(Family::LaneFollow, 3);
    let v = s.ego_log[0].v;
    let mut p = RouteAtSpeed { speed: v };
    let out = run(
        &s,
        PlannerKind::Idm,
        &mut p,
        Mode::StayAhead,
        &RunOptions::default(),
    );
    let m = out.result.metrics;
    eprintln!("{:?} {:?}", m, out.result.plans);
    assert_eq!(m.collisions, 0);
    assert_eq!(m.off_road, 0);
    // 30 s at about the logged speed.
    assert!(
        (m.distance - 30.0 * v).abs() < 0.1 * 30.0 * v,
        "{}",
        m.distance
    );

    // A lead braking to a stop: the sketch drives through it; Sketch-only
    // collides, lab2car (stay-behind) does not.
    let s = generate(Family::AccBrake, 5);
    let v = s.ego_log[0].v;
    let raw = run(
        &s,
        PlannerKind::Idm,
        &mut RouteAtSpeed { speed: v },
        Mode::SketchOnly,
        &RunOptions::default(),
    );
    let wrapped = run(
        &s,
        PlannerKind::Idm,
        &mut RouteAtSpeed { speed: v },
        Mode::StayBehind,
        &RunOptions::default(),
    );
    eprintln!(
        "raw {:?}\nwrapped {:?} {:?}",
        raw.result.metrics, wrapped.result.metrics, wrapped.result.plans
    );
    assert_eq!(raw.result.metrics.collisions, 1);
    assert_eq!(wrapped.result.metrics.collisions, 0);
}

#[test]
fn a_recorded_cycle_replays_bit_for_bit_through_a_fresh_workspace() {
    use lab2car_sim::record::{parse_record, replay, write_record};
    let mut s = generate(Family::AccBrake, 5);
    s.duration = 7.0;
    let v = s.ego_log[0].v;
    // A cycle in closed loop (the warm start is the previous cycle's plan).
    let opts = RunOptions {
        record_time: Some(6.0),
        ..RunOptions::default()
    };
    let out = run(
        &s,
        PlannerKind::Idm,
        &mut RouteAtSpeed { speed: v },
        Mode::StayBehind,
        &opts,
    );
    let rec = out.record.expect("the cycle at 6 s is recorded");
    assert_eq!(rec.warm.valid, 1);
    let text = write_record(&rec);
    let parsed = parse_record(&text).unwrap();
    let (status, output, same) = replay(&parsed).unwrap();
    if !same {
        eprintln!(
            "status {:?} vs {:?}\nstats {:?}\nvs    {:?}",
            status, rec.status, output.stats, rec.output.stats
        );
        eprintln!("p5 {:?}\nvs {:?}", output.points[5], rec.output.points[5]);
        eprintln!("ego {:?} vs {:?}", parsed.input.ego, rec.ego);
    }
    assert!(same);
    assert_eq!(status, rec.status);
    assert_eq!(*output, *rec.output);
    // Without the warm start the same input gives a different output (the
    // record would be incomplete without it).
    let mut cold = parse_record(&text).unwrap();
    cold.input.warm.valid = 0;
    let (_, cold_out, cold_same) = replay(&cold).unwrap();
    assert!(!cold_same && *cold_out != *rec.output);
    // A corrupted file is an error, not a panic.
    assert!(parse_record(&text.replace("obstacles", "obstaclez")).is_err());
    assert!(parse_record(&text[..text.len() / 2]).is_err());
}

#[test]
fn beyond_the_obstacle_capacity_the_nearest_actors_are_kept_and_the_cycles_counted() {
    use lab2car::config::L2C_MAX_OBSTACLES;
    use lab2car::obstacles::ObstacleSet;
    use lab2car_sim::closed_loop::fill_obstacles;
    use lab2car_sim::world::{Actor, ActorClass, ActorState};
    let mut s = generate(Family::LaneFollow, 3);
    s.actors.clear();
    let ego = s.ego_log[0];
    // L2C_MAX_OBSTACLES + 8 cones 100 m to the side of the ego, the k-th
    // 100 + k metres from it, listed farthest first (ids 1, 2, ... from the farthest).
    let extra = L2C_MAX_OBSTACLES + 8;
    let cone = |k: usize| Actor {
        id: (extra - k) as u32,
        class: ActorClass::Static,
        length: 0.5,
        width: 0.5,
        t_start: 0.0,
        track: vec![
            ActorState {
                x: ego.x,
                y: ego.y + 100.0 + k as f64,
                yaw: 0.0,
                v: 0.0,
            };
            400
        ],
    };
    s.actors = (0..extra).rev().map(cone).collect();
    let mut set = Box::new(ObstacleSet::EMPTY);
    let present = fill_obstacles(&mut set, &s, &ego, 0.0, 0.2, None);
    assert_eq!(present, extra);
    assert_eq!(set.count as usize, L2C_MAX_OBSTACLES);
    // Kept: the nearest, nearest first: ids extra, extra - 1, ... (distances 100, 101, ...).
    let ids: Vec<u32> = set.obstacles[..L2C_MAX_OBSTACLES]
        .iter()
        .map(|o| o.id)
        .collect();
    let expected: Vec<u32> = (0..L2C_MAX_OBSTACLES).map(|k| (extra - k) as u32).collect();
    assert_eq!(ids, expected);
    // A 4 s run: 10 cycles after the warm-up, each with `extra` actors present.
    s.duration = 4.0;
    let v = ego.v;
    let out = run(
        &s,
        PlannerKind::Idm,
        &mut RouteAtSpeed { speed: v },
        Mode::StayBehind,
        &RunOptions::default(),
    );
    let p = out.result.plans;
    assert_eq!(p.cycles, 10);
    assert_eq!(p.truncated, 10);
    assert_eq!(p.max_obstacles as usize, extra);
}
