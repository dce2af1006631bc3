//! Seeded procedural scenarios covering the paper's families (supplement
//! "Scenarios"): nominal lane follow / ACC (lead cruising, braking hard,
//! stop-and-go), cut-ins, and the goal-directed set for A* (overtaking a
//! parked car, yield-then-overtake, a narrow gap, unstructured pick-up /
//! drop-off lots with irregularly parked cars, slow traffic, cones and
//! jaywalking pedestrians). Actors are non-reactive: their tracks are
//! fixed when the scenario is made.
//!
//! Two families cover what recorded traffic has and the paper's families do
//! not: faster traffic from behind (overtakers in the adjacent lane, a
//! follower in the ego's lane that pulls out, passes and may cut back in) and
//! dense three-lane highway traffic (30 to 45 actors: more than the former
//! obstacle capacity of 32, fewer than 64; cut-ins from both sides).
//!
//! Roads: the ego lane's centreline is the route (a straight, a constant-
//! curvature arc, a straight); lanes are 3.5 m wide, the adjacent lane is
//! to the left, and the drivable area is both lanes plus a 0.25 m shoulder
//! (the dense highway: a lane on either side of the ego's).

use crate::geometry::Pose;
use crate::rng::Rng;
use crate::world::{
    Actor, ActorClass, ActorState, EgoShape, EgoState, Family, Grid, Scenario, PREDICTION_HORIZON,
    SCENARIO_DURATION, SIM_DT, WARMUP,
};

/// Lane width [m].
pub const LANE_WIDTH: f64 = 3.5;
/// Shoulder beyond the outer lane edges that is still drivable [m].
pub const SHOULDER: f64 = 0.25;
/// Raster resolution of generated maps [m].
pub const MAP_RESOLUTION: f64 = 0.2;
/// Spacing of the route's samples [m].
const ROUTE_SPACING: f64 = 0.5;
/// Arc length of the ego's start on the route [m] (road behind it for the baseline).
const EGO_START_S: f64 = 20.0;

/// The families of the trajectory planners (IDM, stand-in, constant velocity).
pub const STRUCTURED_FAMILIES: [Family; 7] = [
    Family::LaneFollow,
    Family::AccCruise,
    Family::AccBrake,
    Family::StopAndGo,
    Family::CutIn,
    Family::Overtakers,
    Family::DenseHighway,
];
/// Arc length of the ego's start on the dense highway [m] (traffic behind it).
const HIGHWAY_EGO_START_S: f64 = 220.0;
/// Range of the dense highway's traffic around the ego's start [m] (behind, ahead).
const HIGHWAY_TRAFFIC: (f64, f64) = (150.0, 250.0);

/// The families of the goal-directed path planner (A*).
pub const GOAL_FAMILIES: [Family; 4] = [
    Family::Lot,
    Family::ParkedCar,
    Family::YieldOvertake,
    Family::NarrowGap,
];

/// A route sampled every `ROUTE_SPACING` metres of arc length, with headings.
struct Road {
    points: Vec<[f64; 2]>,
    headings: Vec<f64>,
}

impl Road {
    /// Straight `l1`, arc of signed curvature `kappa` over angle `angle`, then
    /// straight up to `length` in total, from the origin heading +x.
    fn new(l1: f64, kappa: f64, angle: f64, length: f64) -> Road {
        let arc_len = if kappa.abs() > 1e-9 {
            angle / kappa.abs()
        } else {
            0.0
        };
        let count = (length / ROUTE_SPACING).ceil() as usize + 1;
        let mut points = Vec::with_capacity(count);
        let mut headings = Vec::with_capacity(count);
        let (mut x, mut y, mut h) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..count {
            points.push([x, y]);
            headings.push(h);
            let s = i as f64 * ROUTE_SPACING;
            // Midpoint rule for the heading over the next sample.
            let sm = s + 0.5 * ROUTE_SPACING;
            let k = if sm > l1 && sm < l1 + arc_len {
                kappa
            } else {
                0.0
            };
            let hm = h + 0.5 * k * ROUTE_SPACING;
            x += ROUTE_SPACING * hm.cos();
            y += ROUTE_SPACING * hm.sin();
            h += k * ROUTE_SPACING;
        }
        Road { points, headings }
    }

    /// The pose at arc length s and lateral offset n (left positive), clamped to the route.
    fn at(&self, s: f64, n: f64) -> Pose {
        let last = self.points.len() - 1;
        let u = (s / ROUTE_SPACING).clamp(0.0, last as f64);
        let i = (u.floor() as usize).min(last.saturating_sub(1));
        let f = u - i as f64;
        let a = self.points[i];
        let b = self.points[(i + 1).min(last)];
        let ha = self.headings[i];
        let hb = self.headings[(i + 1).min(last)];
        let h = ha + f * (hb - ha);
        let (sh, ch) = h.sin_cos();
        Pose {
            x: a[0] + f * (b[0] - a[0]) - n * sh,
            y: a[1] + f * (b[1] - a[1]) + n * ch,
            yaw: h,
        }
    }

    /// The drivable raster: cells whose centre lies within [n_right, n_left] of the route.
    fn raster(&self, n_right: f64, n_left: f64) -> Grid {
        let reach = n_right.abs().max(n_left.abs()) + 1.0;
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in &self.points {
            x0 = x0.min(p[0] - reach);
            y0 = y0.min(p[1] - reach);
            x1 = x1.max(p[0] + reach);
            y1 = y1.max(p[1] + reach);
        }
        let r = MAP_RESOLUTION;
        let width = ((x1 - x0) / r).ceil() as usize;
        let height = ((y1 - y0) / r).ceil() as usize;
        let mut grid = Grid::new(width, height, r, x0, y0);
        // Per route segment, the cells of its bounding box whose centre projects
        // onto the segment (with a half-spacing overlap at the joints) inside the lanes.
        for i in 0..self.points.len().saturating_sub(1) {
            let a = self.points[i];
            let b = self.points[i + 1];
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = (dx * dx + dy * dy).sqrt();
            if len <= 0.0 {
                continue;
            }
            let (tx, ty) = (dx / len, dy / len);
            let lo_x = a[0].min(b[0]) - reach;
            let hi_x = a[0].max(b[0]) + reach;
            let lo_y = a[1].min(b[1]) - reach;
            let hi_y = a[1].max(b[1]) + reach;
            let i0 = ((lo_x - x0) / r).floor().max(0.0) as usize;
            let i1 = (((hi_x - x0) / r).ceil() as usize).min(width);
            let j0 = ((lo_y - y0) / r).floor().max(0.0) as usize;
            let j1 = (((hi_y - y0) / r).ceil() as usize).min(height);
            for j in j0..j1 {
                let cy = y0 + (j as f64 + 0.5) * r;
                for ii in i0..i1 {
                    let cx = x0 + (ii as f64 + 0.5) * r;
                    let along = (cx - a[0]) * tx + (cy - a[1]) * ty;
                    if along < -0.5 * ROUTE_SPACING || along > len + 0.5 * ROUTE_SPACING {
                        continue;
                    }
                    let n = -(cx - a[0]) * ty + (cy - a[1]) * tx;
                    if n >= n_right && n <= n_left {
                        grid.cells[j * width + ii] = 1;
                    }
                }
            }
        }
        grid
    }
}

/// Number of track samples covering the scenario and the prediction horizon.
fn track_len() -> usize {
    ((SCENARIO_DURATION + PREDICTION_HORIZON) / SIM_DT).round() as usize + 1
}

/// A track along the road: arc length from integrating `speed(t)` from `s0`,
/// lateral offset `lateral(t)`; heading follows the road (reversed when
/// `oncoming`) plus the lateral motion's angle.
fn road_track(
    road: &Road,
    s0: f64,
    oncoming: bool,
    speed: impl Fn(f64) -> f64,
    lateral: impl Fn(f64) -> f64,
) -> Vec<ActorState> {
    let mut s = s0;
    let mut out = Vec::with_capacity(track_len());
    for k in 0..track_len() {
        let t = k as f64 * SIM_DT;
        let v = speed(t).max(0.0);
        let n = lateral(t);
        let dn = (lateral(t + 0.05) - lateral(t - 0.05)) / 0.1;
        let p = road.at(s, n);
        let base = if oncoming {
            p.yaw + std::f64::consts::PI
        } else {
            p.yaw
        };
        let slip = if v > 0.1 { (dn / v).atan() } else { 0.0 };
        out.push(ActorState {
            x: p.x,
            y: p.y,
            yaw: if oncoming { base - slip } else { base + slip },
            v,
        });
        // Trapezoid on the speed over the step.
        let v_next = speed(t + SIM_DT).max(0.0);
        let ds = 0.5 * (v + v_next) * SIM_DT;
        s += if oncoming { -ds } else { ds };
    }
    out
}

/// A constant track (parked car, cone) at a pose.
fn parked_track(pose: Pose) -> Vec<ActorState> {
    vec![
        ActorState {
            x: pose.x,
            y: pose.y,
            yaw: pose.yaw,
            v: 0.0,
        };
        track_len()
    ]
}

/// The ego's logged warm-up: constant speed along the road from `EGO_START_S`.
fn road_ego_log(road: &Road, v: f64, shape: &EgoShape) -> Vec<EgoState> {
    road_ego_log_from(road, EGO_START_S, v, shape)
}

/// The ego's logged warm-up: constant speed along the road from `s0`.
fn road_ego_log_from(road: &Road, s0: f64, v: f64, shape: &EgoShape) -> Vec<EgoState> {
    let n = (WARMUP / SIM_DT).round() as usize + 1;
    (0..n)
        .map(|k| {
            let s = s0 + v * k as f64 * SIM_DT;
            let p = road.at(s, 0.0);
            let q = road.at(s + 1.0, 0.0);
            let curvature = crate::geometry::wrap_angle(q.yaw - p.yaw);
            EgoState {
                x: p.x,
                y: p.y,
                yaw: p.yaw,
                v,
                a: 0.0,
                steer: (shape.wheelbase * curvature).atan(),
            }
        })
        .collect()
}

/// A vehicle actor.
fn vehicle(id: u32, rng: &mut Rng, track: Vec<ActorState>) -> Actor {
    Actor {
        id,
        class: ActorClass::Vehicle,
        length: rng.uniform_in(4.2, 5.2),
        width: rng.uniform_in(1.8, 2.0),
        t_start: 0.0,
        track,
    }
}

/// A smooth step from 0 to 1 over [t0, t0 + duration] (cosine ramp).
fn ramp(t: f64, t0: f64, duration: f64) -> f64 {
    let u = ((t - t0) / duration).clamp(0.0, 1.0);
    0.5 - 0.5 * (std::f64::consts::PI * u).cos()
}

/// A speed profile that starts at `v0` and moves with bounded acceleration
/// towards piecewise-constant targets `(from time, target)`.
fn profile(v0: f64, targets: Vec<(f64, f64)>, accel: f64, decel: f64) -> impl Fn(f64) -> f64 {
    // Tabulate at a fine step once; the closure interpolates.
    let step = 0.01;
    let n = ((SCENARIO_DURATION + PREDICTION_HORIZON + 1.0) / step) as usize + 2;
    let mut table = Vec::with_capacity(n);
    let mut v = v0;
    for i in 0..n {
        let t = i as f64 * step;
        table.push(v);
        let target = targets
            .iter()
            .rev()
            .find(|(from, _)| *from <= t)
            .map(|(_, tv)| *tv)
            .unwrap_or(v0);
        if v < target {
            v = (v + accel * step).min(target);
        } else {
            v = (v - decel * step).max(target);
        }
    }
    move |t: f64| {
        let u = (t / step).max(0.0);
        let i = (u.floor() as usize).min(table.len() - 2);
        let f = (u - i as f64).min(1.0);
        table[i] + f * (table[i + 1] - table[i])
    }
}

/// One generated scenario of `family` from `seed` (same inputs, same scenario).
pub fn generate(family: Family, seed: u64) -> Scenario {
    let mut rng = Rng::new(seed ^ (family as u64).wrapping_mul(0xA24B_AED4_963E_E407));
    let name = format!("{}_{:016x}", family.name(), seed);
    match family {
        Family::Lot => lot(name, &mut rng),
        Family::ParkedCar | Family::YieldOvertake | Family::NarrowGap => {
            obstructed_road(name, family, &mut rng)
        }
        Family::Overtakers => overtakers(name, &mut rng),
        Family::DenseHighway => dense_highway(name, &mut rng),
        _ => lane_follow(name, family, &mut rng),
    }
}

/// A road with the given speed limit long enough for the scenario.
fn make_road(rng: &mut Rng, speed_limit: f64) -> Road {
    let length = EGO_START_S + speed_limit * (SCENARIO_DURATION + PREDICTION_HORIZON) + 120.0;
    make_road_of(rng, length)
}

/// A road of `length` [m]: a straight, an arc, a straight.
fn make_road_of(rng: &mut Rng, length: f64) -> Road {
    let l1 = rng.uniform_in(60.0, 160.0);
    let radius = rng.uniform_in(90.0, 400.0);
    let sign = if rng.next_u64() & 1 == 0 { 1.0 } else { -1.0 };
    let angle = rng.uniform_in(15.0, 70.0).to_radians();
    Road::new(l1, sign / radius, angle, length)
}

/// Lane follow, ACC (cruise, hard braking, stop-and-go) and cut-in.
fn lane_follow(name: String, family: Family, rng: &mut Rng) -> Scenario {
    let shape = EgoShape::lab2car_default();
    let speed_limit = rng.uniform_in(11.0, 15.0);
    let road = make_road(rng, speed_limit);
    let map = road.raster(-0.5 * LANE_WIDTH - SHOULDER, 1.5 * LANE_WIDTH + SHOULDER);
    let v_ego = rng.uniform_in(0.7, 0.95) * speed_limit;
    let ego_front_s = EGO_START_S + shape.front;
    let mut actors = Vec::new();
    let mut id = 1;
    // Traffic in the adjacent lane, without conflict.
    for _ in 0..rng.range(0, 2) {
        let s0 = EGO_START_S + rng.uniform_in(-30.0, 120.0);
        let v = rng.uniform_in(0.6, 1.0) * speed_limit;
        let track = road_track(&road, s0, false, move |_| v, |_| LANE_WIDTH);
        actors.push(vehicle(id, rng, track));
        id += 1;
    }
    let lead_jitter = rng.uniform_in(-0.3, 0.3);
    match family {
        Family::AccCruise => {
            let gap = rng.uniform_in(20.0, 40.0);
            let v = rng.uniform_in(0.45, 0.85) * speed_limit;
            let mut lead = vehicle(id, rng, Vec::new());
            let s0 = ego_front_s + gap + 0.5 * lead.length;
            lead.track = road_track(&road, s0, false, move |_| v, move |_| lead_jitter);
            actors.push(lead);
        }
        Family::AccBrake => {
            let gap = rng.uniform_in(18.0, 35.0);
            let v0 = v_ego * rng.uniform_in(0.9, 1.05);
            let t_brake = rng.uniform_in(6.0, 12.0);
            let decel = rng.uniform_in(4.0, 7.0);
            let v_end = if rng.next_u64() % 3 == 0 { 3.0 } else { 0.0 };
            let speed = profile(v0, vec![(t_brake, v_end)], 2.0, decel);
            let mut lead = vehicle(id, rng, Vec::new());
            let s0 = ego_front_s + gap + 0.5 * lead.length;
            lead.track = road_track(&road, s0, false, speed, move |_| lead_jitter);
            actors.push(lead);
        }
        Family::StopAndGo => {
            let gap = rng.uniform_in(15.0, 30.0);
            let v_go = rng.uniform_in(6.0, 9.0);
            let mut targets = Vec::new();
            let mut t = rng.uniform_in(2.0, 5.0);
            while t < SCENARIO_DURATION + PREDICTION_HORIZON {
                targets.push((t, 0.0));
                t += rng.uniform_in(5.0, 8.0);
                targets.push((t, v_go));
                t += rng.uniform_in(5.0, 8.0);
            }
            let speed = profile(v_go, targets, 1.5, 2.5);
            let mut lead = vehicle(id, rng, Vec::new());
            let s0 = ego_front_s + gap + 0.5 * lead.length;
            lead.track = road_track(&road, s0, false, speed, move |_| lead_jitter);
            actors.push(lead);
        }
        Family::CutIn => {
            let ahead = rng.uniform_in(4.0, 15.0);
            let v = v_ego * rng.uniform_in(0.6, 0.95);
            let t_cut = rng.uniform_in(WARMUP + 1.0, WARMUP + 5.0);
            let duration = rng.uniform_in(2.0, 3.5);
            let mut cutter = vehicle(id, rng, Vec::new());
            // Placed so that it is `ahead` metres ahead of the ego's front when
            // the cut-in starts, with the ego at its logged speed.
            let s0 = ego_front_s + ahead + 0.5 * cutter.length + (v_ego - v) * t_cut;
            cutter.track = road_track(
                &road,
                s0,
                false,
                move |_| v,
                move |t| LANE_WIDTH * (1.0 - ramp(t, t_cut, duration)),
            );
            actors.push(cutter);
        }
        _ => {}
    }
    Scenario {
        name,
        family,
        map,
        route: road.points.clone(),
        speed_limit,
        ego_log: road_ego_log(&road, v_ego, &shape),
        ego_shape: shape,
        goal: None,
        actors,
        duration: SCENARIO_DURATION,
    }
}

/// Faster traffic from behind on a two-lane road, the ego slower than the
/// limit: one to three overtakers in the adjacent lane start 20 to 90 m
/// behind the ego, 4 to 10 m/s faster; a follower in the ego's lane, 3 to
/// 6 m/s faster, pulls out into the adjacent lane when it is `8 + 1.5 dv`
/// metres behind the ego (at the ego's logged speed), 1.5 to 6 s after the
/// warm-up, passes, and with probability 0.6 cuts back in 10 m ahead of the
/// ego's front. Non-reactive, as recorded traffic: a follower the ego brakes
/// for closes in from behind.
fn overtakers(name: String, rng: &mut Rng) -> Scenario {
    let shape = EgoShape::lab2car_default();
    let speed_limit = rng.uniform_in(13.0, 20.0);
    let road = make_road(rng, speed_limit);
    let map = road.raster(-0.5 * LANE_WIDTH - SHOULDER, 1.5 * LANE_WIDTH + SHOULDER);
    let v_ego = rng.uniform_in(0.6, 0.8) * speed_limit;
    let ego_rear_s = EGO_START_S - shape.rear;
    let mut actors = Vec::new();
    let mut id = 1;
    let mut behind = rng.uniform_in(20.0, 40.0);
    for _ in 0..rng.range(1, 4) {
        let v = v_ego + rng.uniform_in(4.0, 10.0);
        let mut car = vehicle(id, rng, Vec::new());
        let s0 = ego_rear_s - behind - 0.5 * car.length;
        car.track = road_track(&road, s0, false, move |_| v, |_| LANE_WIDTH);
        actors.push(car);
        id += 1;
        behind += rng.uniform_in(15.0, 40.0);
    }
    let dv = rng.uniform_in(3.0, 6.0);
    let v = v_ego + dv;
    let t_out = WARMUP + rng.uniform_in(1.5, 6.0);
    let ramp_time = rng.uniform_in(2.0, 3.0);
    let gap_out = 8.0 + 1.5 * dv;
    let mut follower = vehicle(id, rng, Vec::new());
    let s0 = ego_rear_s - gap_out - dv * t_out - 0.5 * follower.length;
    // Its rear 10 m ahead of the ego's front (at the ego's logged speed).
    let pass = gap_out + shape.front + shape.rear + follower.length + 10.0;
    let t_in = if rng.uniform() < 0.6 {
        t_out + pass / dv
    } else {
        f64::INFINITY
    };
    follower.track = road_track(
        &road,
        s0,
        false,
        move |_| v,
        move |t| LANE_WIDTH * (ramp(t, t_out, ramp_time) - ramp(t, t_in, ramp_time)),
    );
    actors.push(follower);
    Scenario {
        name,
        family: Family::Overtakers,
        map,
        route: road.points.clone(),
        speed_limit,
        ego_log: road_ego_log(&road, v_ego, &shape),
        ego_shape: shape,
        goal: None,
        actors,
        duration: SCENARIO_DURATION,
    }
}

/// Dense traffic on a three-lane highway, the ego in the middle lane: every
/// lane filled from `HIGHWAY_TRAFFIC` behind to ahead of the ego's start
/// with cars at time headways of 0.6 to 1.6 s (right lane at 70-85 % of the
/// limit, the ego's at 80-95 %, left at 90-105 %; each car's speed varies by
/// up to 5 % with a period of 10 to 30 s); the ego lane's cars nearest the
/// ego at least 20 m ahead of its front and 15 m behind its rear; one or two
/// cars from the side lanes cut in 15 to 40 m ahead of the ego between 1 and
/// 12 s after the warm-up. The lead in the ego's lane slows to 60-80 % of its
/// speed once, for 4 to 8 s.
fn dense_highway(name: String, rng: &mut Rng) -> Scenario {
    use std::f64::consts::TAU;
    let shape = EgoShape::lab2car_default();
    let speed_limit = rng.uniform_in(25.0, 33.0);
    let length = HIGHWAY_EGO_START_S
        + HIGHWAY_TRAFFIC.1
        + 1.05 * speed_limit * (SCENARIO_DURATION + PREDICTION_HORIZON)
        + 120.0;
    let road = make_road_of(rng, length);
    let map = road.raster(-1.5 * LANE_WIDTH - SHOULDER, 1.5 * LANE_WIDTH + SHOULDER);
    let lane_speed = [
        rng.uniform_in(0.7, 0.85) * speed_limit,
        rng.uniform_in(0.8, 0.95) * speed_limit,
        rng.uniform_in(0.9, 1.05) * speed_limit,
    ];
    let v_ego = lane_speed[1] * rng.uniform_in(0.95, 1.0);
    let ego_s = HIGHWAY_EGO_START_S;
    let (ego_rear, ego_front) = (ego_s - shape.rear, ego_s + shape.front);
    let mut actors: Vec<Actor> = Vec::new();
    let mut id = 1;
    // Cut-ins: (lane, time) of one or two cars from the side lanes.
    let mut cut_ins = Vec::new();
    for _ in 0..rng.range(1, 3) {
        let lane = if rng.next_u64() & 1 == 0 { 0 } else { 2 };
        cut_ins.push((
            lane,
            WARMUP + rng.uniform_in(1.0, 12.0),
            rng.uniform_in(15.0, 40.0),
        ));
    }
    for (lane, &v_lane) in lane_speed.iter().enumerate() {
        let n = (lane as f64 - 1.0) * LANE_WIDTH;
        let mut s = ego_s - HIGHWAY_TRAFFIC.0 + rng.uniform_in(0.0, 10.0);
        let mut lead_placed = false;
        while s < ego_s + HIGHWAY_TRAFFIC.1 {
            let mut car = vehicle(id, rng, Vec::new());
            let half = 0.5 * car.length;
            if lane == 1 {
                // Keep the ego's surroundings free: 15 m behind, 20 m ahead.
                if s + half > ego_rear - 15.0 && s - half < ego_front + 20.0 {
                    s = ego_front + 20.0 + half + rng.uniform_in(0.0, 15.0);
                }
            }
            let amp = rng.uniform_in(0.0, 0.05) * v_lane;
            let period = rng.uniform_in(10.0, 30.0);
            let phase = rng.uniform_in(0.0, TAU);
            let wobble = move |t: f64| v_lane + amp * (TAU * t / period + phase).sin();
            let s0 = s;
            if lane == 1 && !lead_placed && s > ego_s {
                lead_placed = true;
                let t_slow = rng.uniform_in(WARMUP + 2.0, WARMUP + 15.0);
                let slow = rng.uniform_in(0.6, 0.8) * v_lane;
                let hold = rng.uniform_in(4.0, 8.0);
                let speed = profile(
                    v_lane,
                    vec![(t_slow, slow), (t_slow + hold, v_lane)],
                    1.5,
                    3.0,
                );
                car.track = road_track(&road, s0, false, speed, move |_| n);
            } else if let Some(k) = cut_ins.iter().position(|&(l, t, ahead)| {
                l == lane && s0 - half + (v_lane - v_ego) * t > ego_front + ahead
            }) {
                // The first car of the lane ahead of the cut-in point at its time.
                let (_, t_cut, _) = cut_ins.remove(k);
                let duration = rng.uniform_in(2.5, 4.0);
                car.track = road_track(&road, s0, false, wobble, move |t| {
                    n - n * ramp(t, t_cut, duration)
                });
            } else {
                car.track = road_track(&road, s0, false, wobble, move |_| n);
            }
            actors.push(car);
            id += 1;
            let headway = rng.uniform_in(0.6, 1.6);
            s += half + v_lane * headway + rng.uniform_in(2.1, 2.6);
        }
    }
    Scenario {
        name,
        family: Family::DenseHighway,
        map,
        route: road.points.clone(),
        speed_limit,
        ego_log: road_ego_log_from(&road, ego_s, v_ego, &shape),
        ego_shape: shape,
        goal: None,
        actors,
        duration: SCENARIO_DURATION,
    }
}

/// A road blocked in the ego lane, with a goal beyond: a parked car (overtake
/// through the adjacent lane), the same with oncoming traffic (yield, then
/// overtake), or a gap barely wider than the ego between two obstacles.
fn obstructed_road(name: String, family: Family, rng: &mut Rng) -> Scenario {
    let shape = EgoShape::lab2car_default();
    let speed_limit = rng.uniform_in(8.0, 11.0);
    let road = make_road(rng, speed_limit);
    let map = road.raster(-0.5 * LANE_WIDTH - SHOULDER, 1.5 * LANE_WIDTH + SHOULDER);
    let v_ego = rng.uniform_in(0.6, 0.9) * speed_limit;
    let obstacle_s = EGO_START_S + v_ego * WARMUP + rng.uniform_in(40.0, 80.0);
    let mut actors = Vec::new();
    let mut id = 1;
    let mut parked = vehicle(id, rng, Vec::new());
    id += 1;
    match family {
        Family::NarrowGap => {
            // Right obstacle reaching into the ego lane, left one in the adjacent
            // lane: the gap between them is the ego's width plus 0.5 to 1.2 m.
            let gap = shape.width + rng.uniform_in(0.5, 1.2);
            let centre = rng.uniform_in(0.8, 1.6);
            let right_n = centre - 0.5 * gap - 0.5 * parked.width;
            parked.track = parked_track(road.at(obstacle_s, right_n));
            let mut left = vehicle(id, rng, Vec::new());
            let left_n = centre + 0.5 * gap + 0.5 * left.width;
            left.track = parked_track(road.at(obstacle_s + rng.uniform_in(-2.0, 2.0), left_n));
            actors.push(parked);
            actors.push(left);
        }
        _ => {
            parked.track = parked_track(road.at(obstacle_s, rng.uniform_in(-0.4, 0.2)));
            actors.push(parked);
            if family == Family::YieldOvertake {
                // Oncoming car in the adjacent lane passing the parked car at about
                // the time the ego reaches it.
                let v = rng.uniform_in(6.0, 10.0);
                let t_meet = (obstacle_s - EGO_START_S) / v_ego + rng.uniform_in(-1.5, 1.5);
                let s0 = obstacle_s + v * t_meet;
                let track = road_track(&road, s0, true, move |_| v, |_| LANE_WIDTH);
                actors.push(vehicle(id, rng, track));
            }
        }
    }
    let goal_s = obstacle_s + rng.uniform_in(30.0, 50.0);
    Scenario {
        name,
        family,
        map,
        route: road.points.clone(),
        speed_limit,
        ego_log: road_ego_log(&road, v_ego, &shape),
        ego_shape: shape,
        goal: Some(road.at(goal_s, 0.0)),
        actors,
        duration: SCENARIO_DURATION,
    }
}

/// An unstructured pick-up / drop-off lot: a 70 m x 40 m drivable area
/// entered from the left, parked cars along the top and bottom edges placed
/// irregularly (gaps, angles), one to three cars parked in the aisle, cones,
/// slow traffic along the aisle and pedestrians crossing it; the goal is at
/// the far side.
fn lot(name: String, rng: &mut Rng) -> Scenario {
    let shape = EgoShape::lab2car_default();
    let (lx, ly) = (70.0, 40.0);
    let r = MAP_RESOLUTION;
    let margin = 4.0;
    let mut map = Grid::new(
        ((lx + 2.0 * margin) / r).round() as usize,
        ((ly + 2.0 * margin) / r).round() as usize,
        r,
        -margin,
        -margin,
    );
    let aisle_y = 0.5 * ly;
    // The lot and its entrance (an 8 m wide driveway from the left edge).
    map.fill_where(1, |x, y| {
        ((0.0..=lx).contains(&x) && (0.0..=ly).contains(&y)) || (y - aisle_y).abs() <= 4.0
    });
    let mut actors = Vec::new();
    let mut id = 1;
    // Parking rows: perpendicular spots 2.7 m wide along both long edges.
    for (row_y, yaw) in [
        (3.0, std::f64::consts::FRAC_PI_2),
        (ly - 3.0, -std::f64::consts::FRAC_PI_2),
    ] {
        let mut x = rng.uniform_in(8.0, 12.0);
        while x < lx - 4.0 {
            if rng.uniform_in(0.0, 1.0) < 0.7 {
                let mut car = vehicle(id, rng, Vec::new());
                let pose = Pose {
                    x: x + rng.uniform_in(-0.3, 0.3),
                    y: row_y + rng.uniform_in(-0.5, 0.5),
                    yaw: yaw + rng.uniform_in(-0.25, 0.25),
                };
                car.track = parked_track(pose);
                actors.push(car);
                id += 1;
            }
            x += 2.7;
        }
    }
    // Irregularly parked cars in the aisle (double-parked, angled).
    for _ in 0..rng.range(1, 3) {
        let mut car = vehicle(id, rng, Vec::new());
        let pose = Pose {
            x: rng.uniform_in(18.0, lx - 15.0),
            y: aisle_y + rng.uniform_in(-9.0, 9.0),
            yaw: rng.uniform_in(-0.6, 0.6),
        };
        car.track = parked_track(pose);
        actors.push(car);
        id += 1;
    }
    // Cones.
    for _ in 0..rng.range(2, 5) {
        let pose = Pose {
            x: rng.uniform_in(12.0, lx - 8.0),
            y: aisle_y + rng.uniform_in(-10.0, 10.0),
            yaw: 0.0,
        };
        actors.push(Actor {
            id,
            class: ActorClass::Static,
            length: 0.4,
            width: 0.4,
            t_start: 0.0,
            track: parked_track(pose),
        });
        id += 1;
    }
    // Slow traffic along the aisle (towards or away from the ego).
    for _ in 0..rng.range(0, 2) {
        let v = rng.uniform_in(1.5, 3.0);
        let towards = rng.next_u64() & 1 == 0;
        let y = aisle_y + rng.uniform_in(-4.0, 4.0);
        let x0 = if towards {
            lx + rng.uniform_in(0.0, 30.0)
        } else {
            rng.uniform_in(20.0, 40.0)
        };
        let dir = if towards { -1.0 } else { 1.0 };
        let track = (0..track_len())
            .map(|k| ActorState {
                x: x0 + dir * v * k as f64 * SIM_DT,
                y,
                yaw: if towards { std::f64::consts::PI } else { 0.0 },
                v,
            })
            .collect();
        actors.push(vehicle(id, rng, track));
        id += 1;
    }
    // Jaywalking pedestrians crossing the aisle at seeded times and places.
    for _ in 0..rng.range(1, 3) {
        let v = rng.uniform_in(1.0, 1.5);
        let x = rng.uniform_in(15.0, lx - 10.0);
        let t_cross = rng.uniform_in(WARMUP, 20.0);
        let up = rng.next_u64() & 1 == 0;
        let (y0, dir) = if up {
            (aisle_y - 10.0, 1.0)
        } else {
            (aisle_y + 10.0, -1.0)
        };
        let track = (0..track_len())
            .map(|k| {
                let t = k as f64 * SIM_DT;
                let walked = (v * (t - t_cross)).clamp(0.0, 20.0);
                let moving = t > t_cross && walked < 20.0;
                ActorState {
                    x,
                    y: y0 + dir * walked,
                    yaw: dir * std::f64::consts::FRAC_PI_2,
                    v: if moving { v } else { 0.0 },
                }
            })
            .collect();
        actors.push(Actor {
            id,
            class: ActorClass::Pedestrian,
            length: 0.6,
            width: 0.6,
            t_start: 0.0,
            track,
        });
        id += 1;
    }
    let v_ego = rng.uniform_in(1.5, 3.0);
    let start_y = aisle_y + rng.uniform_in(-2.0, 2.0);
    let n_log = (WARMUP / SIM_DT).round() as usize + 1;
    let ego_log: Vec<EgoState> = (0..n_log)
        .map(|k| EgoState {
            x: 2.0 + v_ego * k as f64 * SIM_DT,
            y: start_y,
            yaw: 0.0,
            v: v_ego,
            a: 0.0,
            steer: 0.0,
        })
        .collect();
    let goal = Pose {
        x: lx - 6.0,
        y: aisle_y + rng.uniform_in(-8.0, 8.0),
        yaw: 0.0,
    };
    // Reference route: the straight line from the start to the goal and on.
    let start = ego_log[0];
    let (dx, dy) = (goal.x - start.x, goal.y - start.y);
    let len = (dx * dx + dy * dy).sqrt();
    let route = (0..=((len + 20.0) / ROUTE_SPACING) as usize)
        .map(|i| {
            let f = i as f64 * ROUTE_SPACING / len;
            [start.x + f * dx, start.y + f * dy]
        })
        .collect();
    Scenario {
        name,
        family: Family::Lot,
        map,
        route,
        speed_limit: 5.0,
        ego_log,
        ego_shape: shape,
        goal: Some(goal),
        actors,
        duration: SCENARIO_DURATION,
    }
}

/// Whether the ego's logged warm-up overlaps an actor or leaves the map (a
/// generated scenario must start clean; `suite` skips seeds that do not).
pub fn warmup_is_clean(s: &Scenario) -> bool {
    for (k, e) in s.ego_log.iter().enumerate() {
        let t = k as f64 * SIM_DT;
        let fp = s.ego_shape.footprint(e).corners();
        if fp.iter().any(|c| !s.map.is_drivable(c[0], c[1])) {
            return false;
        }
        for (_, a) in s.actors_at(t) {
            if crate::geometry::convex_overlap(&fp, &a.corners()) {
                return false;
            }
        }
    }
    true
}

/// The seeds of `per_family` scenarios of each family in `families`,
/// derived from `seed`; seeds whose warm-up is not clean are skipped
/// (deterministically). Each scenario is generated once to check it and
/// dropped: `generate(family, seed)` makes it again where it is needed, so
/// a large suite never sits in memory.
pub fn suite_seeds(families: &[Family], per_family: usize, seed: u64) -> Vec<(Family, u64)> {
    let mut out = Vec::new();
    for &f in families {
        let mut rng = Rng::new(seed.wrapping_add(f as u64));
        let mut made = 0;
        let mut attempts = 0;
        while made < per_family && attempts < 20 * per_family + 20 {
            attempts += 1;
            let s = rng.next_u64();
            if warmup_is_clean(&generate(f, s)) {
                out.push((f, s));
                made += 1;
            }
        }
    }
    out
}

/// `suite_seeds`, generated.
pub fn suite(families: &[Family], per_family: usize, seed: u64) -> Vec<Scenario> {
    suite_seeds(families, per_family, seed)
        .into_iter()
        .map(|(f, s)| generate(f, s))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn road_geometry_matches_the_arc_it_was_built_from() {
        // Straight 50 m, then a left arc of radius 100 m over 90 degrees.
        let road = Road::new(50.0, 0.01, std::f64::consts::FRAC_PI_2, 250.0);
        // After the arc the heading is +90 degrees and the position is the
        // arc's end (50 + 100, 100) plus the straight part (0, s - 50 - 157.08).
        let s = 50.0 + 100.0 * std::f64::consts::FRAC_PI_2 + 20.0;
        let p = road.at(s, 0.0);
        assert!(
            (p.x - 150.0).abs() < 0.05 && (p.y - 120.0).abs() < 0.05,
            "{p:?}"
        );
        assert!((p.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-3);
        // Lateral offsets are to the left: at heading +90 degrees, left is -x.
        let q = road.at(s, 2.0);
        assert!((q.x - (p.x - 2.0)).abs() < 1e-5);
        // Drivable exactly within the lane span (cells 0.2 m: 0.15 m tolerance).
        let g = road.raster(-1.0, 3.0);
        let inside = road.at(30.0, 2.8);
        let outside = road.at(30.0, 3.2);
        let right_out = road.at(120.0, -1.2);
        assert!(g.is_drivable(inside.x, inside.y));
        assert!(!g.is_drivable(outside.x, outside.y));
        assert!(!g.is_drivable(right_out.x, right_out.y));
    }

    #[test]
    fn generation_is_deterministic_and_seed_dependent() {
        for f in STRUCTURED_FAMILIES.iter().chain(GOAL_FAMILIES.iter()) {
            let a = generate(*f, 7);
            let b = generate(*f, 7);
            let c = generate(*f, 8);
            assert_eq!(a, b, "{f:?}");
            assert_ne!(a, c, "{f:?}");
        }
    }

    #[test]
    fn suite_scenarios_start_clean_and_cover_the_horizon() {
        let s = suite(&[Family::AccBrake, Family::CutIn, Family::Lot], 3, 1);
        assert_eq!(s.len(), 9);
        for sc in &s {
            assert!(warmup_is_clean(sc), "{}", sc.name);
            assert_eq!(sc.ego_log.len(), 31);
            for a in &sc.actors {
                assert!(a.state_at(SCENARIO_DURATION + PREDICTION_HORIZON).is_some());
            }
        }
    }

    /// Arc length and signed lateral offset of p on the route (nearest sample).
    fn on_route(route: &[[f64; 2]], p: [f64; 2]) -> (f64, f64) {
        let i = (0..route.len() - 1)
            .min_by(|&a, &b| {
                let d = |k: usize| (route[k][0] - p[0]).hypot(route[k][1] - p[1]);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let (a, b) = (route[i], route[i + 1]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let (tx, ty) = ((b[0] - a[0]) / len, (b[1] - a[1]) / len);
        let along = (p[0] - a[0]) * tx + (p[1] - a[1]) * ty;
        let lat = -(p[0] - a[0]) * ty + (p[1] - a[1]) * tx;
        (i as f64 * ROUTE_SPACING + along, lat)
    }

    #[test]
    fn overtakers_come_from_behind_faster_and_the_follower_pulls_out() {
        for (_, seed) in suite_seeds(&[Family::Overtakers], 8, 3) {
            let sc = generate(Family::Overtakers, seed);
            assert!(warmup_is_clean(&sc), "{}", sc.name);
            let ego = sc.ego_log[0];
            let (ego_s, _) = on_route(&sc.route, [ego.x, ego.y]);
            let rear = ego_s - sc.ego_shape.rear;
            let follower = sc.actors.last().unwrap();
            for a in &sc.actors {
                let st = a.state_at(0.0).unwrap();
                let (s, n) = on_route(&sc.route, [st.x, st.y]);
                // Every actor starts behind the ego's rear bumper, faster than the ego.
                assert!(
                    s + 0.5 * a.length < rear,
                    "{}: actor {} at {s}",
                    sc.name,
                    a.id
                );
                assert!(
                    st.v >= ego.v + 3.0 - 1e-9,
                    "{}: {} vs {}",
                    sc.name,
                    st.v,
                    ego.v
                );
                let lane = if a.id == follower.id { 0.0 } else { LANE_WIDTH };
                assert!(
                    (n - lane).abs() < 0.01,
                    "{}: actor {} at n {n}",
                    sc.name,
                    a.id
                );
            }
            // The follower is in the adjacent lane at some time.
            let out = (0..380).any(|k| {
                let st = follower.state_at(k as f64 * SIM_DT).unwrap();
                (on_route(&sc.route, [st.x, st.y]).1 - LANE_WIDTH).abs() < 0.05
            });
            assert!(out, "{}: the follower never pulls out", sc.name);
        }
    }

    #[test]
    fn dense_highway_fills_three_lanes_around_a_free_ego() {
        let mut counts = Vec::new();
        for (_, seed) in suite_seeds(&[Family::DenseHighway], 6, 5) {
            let sc = generate(Family::DenseHighway, seed);
            assert!(warmup_is_clean(&sc), "{}", sc.name);
            let ego = sc.ego_log[0];
            let (ego_s, _) = on_route(&sc.route, [ego.x, ego.y]);
            assert!((ego_s - HIGHWAY_EGO_START_S).abs() < 1e-6);
            // The three lanes (and nothing beyond) are drivable.
            for n in [-LANE_WIDTH, 0.0, LANE_WIDTH] {
                let q = sc.route[(ego_s / ROUTE_SPACING) as usize];
                let h = ego.yaw;
                assert!(sc.map.is_drivable(q[0] - n * h.sin(), q[1] + n * h.cos()));
            }
            let mut per_lane = [0usize; 3];
            for a in &sc.actors {
                let st = a.state_at(0.0).unwrap();
                let (s, n) = on_route(&sc.route, [st.x, st.y]);
                let lane = ((n / LANE_WIDTH).round() + 1.0) as usize;
                // (Projected onto the chord between route samples: 1 cm.)
                assert!((n - (lane as f64 - 1.0) * LANE_WIDTH).abs() < 0.01, "n {n}");
                per_lane[lane] += 1;
                if lane == 1 {
                    let free = s + 0.5 * a.length <= ego_s - sc.ego_shape.rear - 15.0
                        || s - 0.5 * a.length >= ego_s + sc.ego_shape.front + 20.0;
                    assert!(free, "{}: actor {} at {s} next to the ego", sc.name, a.id);
                }
            }
            // At least a 0.6 s headway at 70 % of 25 m/s: at most 400 m / 10.5 m + 1 a lane.
            assert!(
                per_lane.iter().all(|&c| (4..=39).contains(&c)),
                "{per_lane:?}"
            );
            counts.push(sc.actors.len());
        }
        // Around the former obstacle capacity (32), below the present one (64).
        assert!(counts.iter().any(|&c| c > 32), "{counts:?}");
        assert!(counts.iter().all(|&c| c < 64), "{counts:?}");
    }

    #[test]
    fn braking_lead_reaches_its_final_speed_at_its_deceleration() {
        let v = profile(10.0, vec![(5.0, 0.0)], 2.0, 5.0);
        assert!((v(4.99) - 10.0).abs() < 1e-9);
        assert!((v(6.0) - 5.0).abs() < 0.06);
        assert!(v(7.1).abs() < 1e-9);
    }
}
