//! Tests of the report: tables (means, bolding, Table II's selection), the
//! CSV round trip, the baseline mapping, the frame SVG and the HTML page.

use lab2car_sim::frame::{Frame, FrameActor, FramePoint, ManeuverStep};
use lab2car_sim::geometry::{OrientedBox, Pose};
use lab2car_sim::planners::{PlannerKind, PlannerSketch};
use lab2car_sim::report::{
    baseline_point, frame_svg, parse_runs_csv, report_html, rows_csv, runs_csv, table1_markdown,
    table2_markdown, ReportMeta,
};
use lab2car_sim::results::{aggregate, Metrics, Mode, PlanCounts, RunResult, TableRow, TimeStep};
use lab2car_sim::world::{EgoShape, EgoState, Family, Grid, Scenario};

fn meta() -> ReportMeta {
    ReportMeta {
        seed: 7,
        scenario_count: 42,
        title: "Lab2Car <sim> & co".to_string(),
        family_label: vec![
            (PlannerKind::Idm, "lane follow".to_string()),
            (PlannerKind::AStar, "unstructured".to_string()),
        ],
        wall_time_s: Some(12.34),
    }
}

fn row(planner: PlannerKind, mode: Mode, v: [f64; 4]) -> TableRow {
    TableRow {
        planner,
        mode,
        scenarios: 3,
        collisions: v[0],
        off_road: v[1],
        accel: v[2],
        distance: v[3],
    }
}

fn run(scenario: &str, planner: PlannerKind, mode: Mode, m: (u32, u32, u32, f64)) -> RunResult {
    RunResult {
        scenario: scenario.to_string(),
        family: Family::LaneFollow,
        planner,
        mode,
        metrics: Metrics {
            collisions: m.0,
            off_road: m.1,
            accel: m.2,
            distance: m.3,
        },
        plans: PlanCounts::default(),
        time_step: None,
    }
}

/// Rows of two planners with known values: IDM's Baseline is the mean of
/// three runs; its Stay-behind and Stay-ahead tie on the printed Coll and
/// Road; A*'s two rows tie on Road.
fn table_rows() -> Vec<TableRow> {
    use PlannerKind::{AStar, Idm};
    let runs = vec![
        run("b", Idm, Mode::Baseline, (0, 0, 2, 251.0)),
        run("a", Idm, Mode::Baseline, (1, 0, 2, 250.0)),
        run("c", Idm, Mode::Baseline, (0, 1, 3, 249.5)),
    ];
    let baseline = aggregate(&runs);
    assert_eq!(baseline.len(), 1);
    let mut rows = vec![
        row(AStar, Mode::StayBehind, [0.01, 0.0, 0.99, 26.83]),
        row(
            Idm,
            Mode::StayAheadNoTracking,
            [0.029, 0.003, 2.717, 188.236],
        ),
        row(Idm, Mode::StayAhead, [0.0099, 0.0014, 1.0, 150.0]),
        row(AStar, Mode::Baseline, [0.02, 0.0, 0.98, 35.4]),
        row(Idm, Mode::StayBehind, [0.0104, 0.0011, 0.9, 100.0]),
        row(Idm, Mode::SketchOnly, [0.0, 0.0, 0.0, 300.0]),
    ];
    rows.extend(baseline);
    rows
}

/// The table lines of a Markdown text (those starting with '|').
fn table_lines(md: &str) -> Vec<&str> {
    md.lines().filter(|l| l.starts_with('|')).collect()
}

#[test]
fn table1_means_order_and_bolding() {
    let md = table1_markdown(&table_rows(), &meta());
    let expected = [
        "| Config | Coll (#) ↓ | Road (#) ↓ | Accel (#) ↓ | Dist (m) ↑ |",
        "|:--|--:|--:|--:|--:|",
        "| **Lab2Car + IDM** (lane follow) | | | | |",
        // Sketch only: best everywhere but never ranked.
        "| Sketch only | 0.000 | 0.000 | 0.000 | 300.000 |",
        // Means of (1,0,0), (0,0,1), (2,2,3), (250,251,249.5).
        "| Baseline | 0.333 | 0.333 | 2.333 | **250.167** |",
        // 0.0104 and 0.0099 both print 0.010; 0.0011 and 0.0014 both 0.001.
        "| Stay-behind | **0.010** | **0.001** | **0.900** | 100.000 |",
        "| Stay-ahead | **0.010** | **0.001** | 1.000 | 150.000 |",
        "| **Lab2Car + A\\*** (unstructured) | | | | |",
        "| Baseline | 0.020 | **0.000** | **0.980** | **35.400** |",
        "| Stay-behind | **0.010** | **0.000** | 0.990 | 26.830 |",
    ];
    assert_eq!(table_lines(&md), expected, "{md}");
    assert!(
        !md.contains("w/o tracking"),
        "Table I excludes the ablation"
    );
    assert!(md.contains("seed 7, 42 scenarios"), "{md}");
    assert!(md.contains("(IDM 3, A\\* 3)"), "{md}");
    assert!(!md.contains("12.3"), "no wall time in the tables");
    // Deterministic and independent of the row order.
    let mut rev = table_rows();
    rev.reverse();
    assert_eq!(table1_markdown(&rev, &meta()), md);
}

#[test]
fn table2_picks_the_stay_ahead_pairs() {
    use PlannerKind::{AStar, StandIn};
    let mut rows = table_rows();
    // The stand-in has only the ablation, A* only the ablation and Stay-behind.
    rows.push(row(
        StandIn,
        Mode::StayAheadNoTracking,
        [1.0, 1.0, 1.0, 1.0],
    ));
    rows.push(row(AStar, Mode::StayAheadNoTracking, [1.0, 1.0, 1.0, 1.0]));
    rows.push(row(StandIn, Mode::Map, [1.0, 1.0, 1.0, 1.0]));
    let md = table2_markdown(&rows, &meta());
    let expected = [
        "| Config | Coll (#) ↓ | Road (#) ↓ | Accel (#) ↓ | Dist (m) ↑ |",
        "|:--|--:|--:|--:|--:|",
        "| **Lab2Car + IDM**, Stay-ahead | | | | |",
        "| With tracking | **0.010** | **0.001** | **1.000** | 150.000 |",
        "| W/o tracking | 0.029 | 0.003 | 2.717 | **188.236** |",
    ];
    assert_eq!(table_lines(&md), expected, "{md}");
    // Without any pair: only the header and a note.
    let md = table2_markdown(&rows[..1], &meta());
    assert_eq!(table_lines(&md).len(), 2, "{md}");
    assert!(md.contains("No planner was evaluated both"), "{md}");
}

#[test]
fn rows_csv_is_fixed_format() {
    let rows = vec![row(
        PlannerKind::StandIn,
        Mode::StayAheadNoTracking,
        [0.1 + 0.2, 0.0, 1.0 / 3.0, 123456.789],
    )];
    assert_eq!(
        rows_csv(&rows),
        "planner,mode,scenarios,collisions,off_road,accel,distance\n\
         ML stand-in,Stay-ahead w/o tracking,3,0.300000,0.000000,0.333333,123456.789000\n"
    );
}

#[test]
fn runs_csv_round_trips_exactly() {
    let distances = [
        0.1 + 0.2,
        1e-300,
        123456.789,
        5e-324,
        f64::MAX,
        1.0 / 3.0,
        0.0,
        -0.0,
        2.5e17,
    ];
    let planners = [
        PlannerKind::Idm,
        PlannerKind::StandIn,
        PlannerKind::ConstantVelocity,
        PlannerKind::AStar,
    ];
    let modes = Mode::ALL;
    let families = [
        Family::LaneFollow,
        Family::AccCruise,
        Family::AccBrake,
        Family::StopAndGo,
        Family::CutIn,
        Family::ParkedCar,
        Family::YieldOvertake,
        Family::NarrowGap,
        Family::Lot,
        Family::CommonRoad,
        Family::Overtakers,
        Family::DenseHighway,
    ];
    let names = ["plain", "with, comma", "with \"quotes\"", "multi\nline", ""];
    let runs: Vec<RunResult> = (0..40u32)
        .map(|i| RunResult {
            scenario: format!("{}{}", names[i as usize % names.len()], i),
            family: families[i as usize % families.len()],
            planner: planners[i as usize % planners.len()],
            mode: modes[i as usize % modes.len()],
            metrics: Metrics {
                collisions: i,
                off_road: 2 * i,
                accel: u32::MAX - i,
                distance: distances[i as usize % distances.len()],
            },
            plans: PlanCounts {
                cycles: 270 + i,
                ok: 200,
                violated: i % 3,
                fallback: i % 5,
                stationary: i % 7,
                error: i % 2,
                checked: 260 + i,
                off_ego: i % 11,
                limit_lateral: i % 13,
                overlap_map: u32::MAX - i,
                truncated: i % 4,
                max_obstacles: 30 + i,
                not_connected: i % 5,
                fallback_runaway: i % 6,
                dropped_narrow: 1000 * i,
                ..PlanCounts::default()
            },
            time_step: (i % 3 == 0).then_some(TimeStep {
                declared: 0.1,
                used: [0.1, 0.2, 0.5][(i as usize / 3) % 3],
            }),
        })
        .collect();
    let text = runs_csv(&runs);
    let back = parse_runs_csv(&text).expect("parses");
    assert_eq!(back, runs);
    for (a, b) in back.iter().zip(&runs) {
        assert_eq!(a.metrics.distance.to_bits(), b.metrics.distance.to_bits());
    }
    // Writing what was read gives the same bytes; CRLF line ends read alike.
    assert_eq!(runs_csv(&back), text);
    let crlf = parse_runs_csv(&text.replace('\n', "\r\n")).expect("CRLF parses");
    assert_eq!(crlf.len(), runs.len());
    assert_eq!(crlf[7].metrics, runs[7].metrics);
    // Errors name what is wrong.
    let header = text.lines().next().unwrap();
    assert!(parse_runs_csv("").is_err());
    assert!(parse_runs_csv("scenario,family\n")
        .unwrap_err()
        .contains("header"));
    let bad_mode = format!(
        "{header}\ns,lane_follow,IDM,Nope,0,0,0,1e0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,,\n"
    );
    assert!(parse_runs_csv(&bad_mode)
        .unwrap_err()
        .contains("line 2: unknown mode"));
    let short = format!("{header}\ns,lane_follow,IDM,Map,0,0\n");
    assert!(parse_runs_csv(&short)
        .unwrap_err()
        .contains("expected 39 fields"));
    let bad_count = format!(
        "{header}\ns,lane_follow,IDM,Map,-1,0,0,1e0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,,\n"
    );
    assert!(parse_runs_csv(&bad_count)
        .unwrap_err()
        .contains("collisions"));
    assert_eq!(parse_runs_csv(&format!("{header}\n")), Ok(vec![]));
    let bad_step = format!("{header}\ns,commonroad,IDM,Map,0,0,0,1e0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,1e-1,x\n");
    assert!(parse_runs_csv(&bad_step).unwrap_err().contains("used_dt"));
}

#[test]
fn baseline_point_on_a_straight_line_is_exact() {
    // A line at 0.6 rad through (3, -2), unevenly sampled in s.
    let (x0, y0, th) = (3.0, -2.0, 0.6f64);
    let (sn, cs) = th.sin_cos();
    let ss = [0.0, 0.7, 1.0, 2.5, 2.6, 4.0, 7.5, 8.0];
    let bl: Vec<[f64; 3]> = ss.iter().map(|&s| [s, x0 + s * cs, y0 + s * sn]).collect();
    for &s in &[0.0, 0.35, 1.0, 2.55, 5.0, 7.9, 8.0] {
        for &n in &[-3.0, 0.0, 1.25] {
            let p = baseline_point(&bl, s, n).expect("inside");
            let e = [x0 + s * cs - n * sn, y0 + s * sn + n * cs];
            // Tolerance: rounding only (the interpolation is exact on lines).
            assert!(
                (p[0] - e[0]).abs() < 1e-9 && (p[1] - e[1]).abs() < 1e-9,
                "s {s} n {n}: {p:?} vs {e:?}"
            );
        }
    }
    assert_eq!(baseline_point(&bl, -0.01, 0.0), None);
    assert_eq!(baseline_point(&bl, 8.01, 0.0), None);
    assert_eq!(baseline_point(&bl, 1.0, f64::INFINITY), None);
    assert_eq!(baseline_point(&bl, f64::NAN, 0.0), None);
    assert_eq!(baseline_point(&bl[..1], 0.0, 0.0), None);
}

#[test]
fn baseline_point_on_a_circle_matches_the_analytic_offset_curve() {
    // A counter-clockwise circle of radius 50 about (10, 60), starting at
    // (10, 10) heading +x, sampled every metre over 100 m (about 115 deg).
    let (cx, cy, r) = (10.0, 60.0, 50.0f64);
    let at = |s: f64, n: f64| {
        let phi = s / r;
        // The left normal points to the centre: offset n shrinks the radius.
        [cx + (r - n) * phi.sin(), cy - (r - n) * phi.cos()]
    };
    let bl: Vec<[f64; 3]> = (0..=100)
        .map(|k| {
            let s = k as f64;
            let p = at(s, 0.0);
            [s, p[0], p[1]]
        })
        .collect();
    let mut worst: f64 = 0.0;
    for k in 0..=400 {
        let s = 0.25 * k as f64;
        for &n in &[-3.0, 0.0, 2.5] {
            let p = baseline_point(&bl, s, n).expect("inside");
            let e = at(s, n);
            worst = worst.max((p[0] - e[0]).hypot(p[1] - e[1]));
        }
    }
    // Tolerance 1e-4 m: Hermite interpolation with second-order tangents at
    // 1 m spacing on a 50 m radius (the sagitta of a chord is 2.5e-3 m).
    assert!(worst < 1e-4, "worst error {worst} m");
}

fn straight_scenario() -> Scenario {
    // A road |y| < 5 along x in [-40, 110), raster 0.5 m.
    let mut map = Grid::new(300, 40, 0.5, -40.0, -10.0);
    map.fill_where(1, |_, y| y.abs() < 5.0);
    Scenario {
        name: "straight".to_string(),
        family: Family::ParkedCar,
        map,
        route: (0..150).map(|k| [-40.0 + k as f64, 0.0]).collect(),
        speed_limit: 15.0,
        ego_log: vec![EgoState::default()],
        ego_shape: shape(),
        goal: None,
        actors: vec![],
        duration: 30.0,
    }
}

fn shape() -> EgoShape {
    EgoShape {
        front: 3.8,
        rear: 1.0,
        width: 1.9,
        wheelbase: 2.8,
    }
}

fn boxed(x: f64, y: f64) -> OrientedBox {
    OrientedBox::centred(Pose { x, y, yaw: 0.0 }, 4.5, 1.8)
}

fn hand_frame() -> Frame {
    let steps = 31;
    let maneuver: Vec<ManeuverStep> = (0..steps)
        .map(|k| {
            let t = 0.1 * k as f64;
            ManeuverStep {
                t,
                s_lower: if k < 5 { f64::NEG_INFINITY } else { -20.0 + t },
                // Unbounded at one step: a gap, and isolated points around it.
                s_upper: if k == 20 || k == 22 {
                    f64::INFINITY
                } else {
                    40.0 + 2.0 * t
                },
                s_ref: if k < 25 { Some(10.0 * t) } else { None },
                tube: (0..=80)
                    .map(|j| {
                        let s = j as f64;
                        let left_hard = if (30..35).contains(&j) {
                            f64::INFINITY
                        } else {
                            4.0
                        };
                        [s, left_hard, -4.0, 3.0, f64::NEG_INFINITY]
                    })
                    .collect(),
            }
        })
        .collect();
    let trajectory: Vec<FramePoint> = (0..steps)
        .map(|k| {
            let t = 0.1 * k as f64;
            FramePoint {
                t,
                x: 10.0 * t,
                y: 0.1 * t * t,
                yaw: 0.0,
                v: 10.0,
                s: 10.0 * t,
                n: 0.1 * t * t,
            }
        })
        .collect();
    let actors = vec![
        FrameActor {
            id: 1,
            footprint: boxed(30.0, 0.0),
            prediction: (0..steps)
                .map(|k| Some(boxed(30.0 + 0.5 * k as f64, 0.0)))
                .collect(),
        },
        FrameActor {
            id: 2,
            footprint: boxed(-15.0, 3.0),
            prediction: (0..steps)
                .map(|k| {
                    if k < 12 {
                        Some(boxed(-15.0 + k as f64, 3.0))
                    } else {
                        None
                    }
                })
                .collect(),
        },
    ];
    Frame {
        scenario: "straight".to_string(),
        planner: "IDM".to_string(),
        mode: "Stay-ahead".to_string(),
        time: 12.3,
        ego: EgoState {
            v: 10.0,
            ..EgoState::default()
        },
        ego_shape: shape(),
        sketch: PlannerSketch {
            // Eight waypoints, the last two equal (a stop).
            points: vec![
                [0.0, 0.0, 0.0],
                [10.0, 0.0, 1.0],
                [20.0, 0.5, 2.0],
                [30.0, 1.0, 3.0],
                [40.0, 1.0, 4.0],
                [50.0, 0.5, 5.0],
                [55.0, 0.0, 6.0],
                [55.0, 0.0, 7.0],
            ],
            timed: true,
        },
        baseline: (0..=80).map(|j| [j as f64, j as f64, 0.0]).collect(),
        maneuver,
        trajectory,
        status: "Ok".to_string(),
        actors,
    }
}

/// Checks that the tags of an XML text are balanced (skipping the XML
/// declaration and comments); returns the element names in order.
fn balanced_tags(text: &str) -> Result<Vec<String>, String> {
    let mut stack: Vec<String> = Vec::new();
    let mut names = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        if let Some(body) = rest.strip_prefix("<?") {
            let end = body.find("?>").ok_or("unterminated <?")?;
            rest = &body[end + 2..];
            continue;
        }
        if let Some(body) = rest.strip_prefix("<!--") {
            let end = body.find("-->").ok_or("unterminated comment")?;
            rest = &body[end + 3..];
            continue;
        }
        let end = rest.find('>').ok_or("unterminated tag")?;
        let tag = &rest[1..end];
        rest = &rest[end + 1..];
        if tag.contains('<') {
            return Err(format!("'<' inside tag {tag}"));
        }
        if tag.matches('"').count() % 2 != 0 {
            return Err(format!("unbalanced quotes in {tag}"));
        }
        if let Some(name) = tag.strip_prefix('/') {
            match stack.pop() {
                Some(open) if open == name.trim() => {}
                other => return Err(format!("</{name}> closes {other:?}")),
            }
            continue;
        }
        let name: String = tag
            .chars()
            .take_while(|c| !c.is_whitespace() && *c != '/')
            .collect();
        if name.is_empty() {
            return Err(format!("empty tag name in <{tag}>"));
        }
        names.push(name.clone());
        if !tag.ends_with('/') {
            stack.push(name);
        }
    }
    if stack.is_empty() {
        Ok(names)
    } else {
        Err(format!("unclosed {stack:?}"))
    }
}

#[test]
fn the_tag_checker_can_fail() {
    assert!(balanced_tags("<a><b/></a>").is_ok());
    assert!(balanced_tags("<a><b></a>").is_err());
    assert!(balanced_tags("<a>").is_err());
    assert!(balanced_tags("<a x=\"1></a>").is_err());
}

#[test]
fn frame_svg_is_well_formed_and_complete() {
    let frame = hand_frame();
    let svg = frame_svg(&frame, &straight_scenario());
    let names = balanced_tags(&svg).unwrap_or_else(|e| panic!("{e}\n{svg}"));
    assert_eq!(names.first().map(|s| s.as_str()), Some("svg"));
    assert!(svg.contains("xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(svg.contains("viewBox=\"0 0 1500 760\""));
    for bad in ["NaN", "nan", "inf"] {
        assert!(!svg.contains(bad), "contains {bad}");
    }
    // No exponent notation (a digit, then e and a sign or digit) after the
    // style sheet (whose hex colours would match).
    let body = &svg[svg.find("</style>").expect("style")..];
    let b = body.as_bytes();
    for i in 1..b.len() - 1 {
        let exp = b[i - 1].is_ascii_digit()
            && b[i] == b'e'
            && (b[i + 1].is_ascii_digit() || b[i + 1] == b'-' || b[i + 1] == b'+');
        assert!(
            !exp,
            "exponent at {i}: {}",
            &body[i.saturating_sub(20)..i + 5]
        );
    }
    let count = |pat: &str| svg.matches(pat).count();
    assert_eq!(count("<polygon class=\"actor\""), frame.actors.len());
    assert_eq!(
        count("<polygon class=\"sketch\""),
        frame.sketch.points.len()
    );
    assert_eq!(count("<polygon class=\"ego\""), 1);
    // Ego outlines at t = 1, 2, 3 s; actor 1 predicted at 1, 2, 3 s, actor 2 at 1 s.
    assert_eq!(count("<polygon class=\"trajfp\""), 3);
    assert_eq!(count("<polygon class=\"pred\""), 4);
    // The straight road: all rows of the window alike, merged into one rectangle.
    let start = svg.find("<g class=\"drivable\">").expect("raster group");
    let raster = &svg[start..start + svg[start..].find("</g>").unwrap()];
    assert_eq!(raster.matches("<rect").count(), 1, "{raster}");
    // Title line.
    assert!(svg.contains("straight | IDM | Stay-ahead | t = 12.30 s | Ok"));
    // The left hard tube has a gap (infinite knots): k = 0, mid, last and
    // the n-s plot (first and last step) each draw it in two pieces.
    assert!(count("class=\"hard") >= 2 * 3 + 2 * 2);
    // Deterministic.
    assert_eq!(frame_svg(&frame, &straight_scenario()), svg);
}

#[test]
fn frame_svg_without_maneuver_or_trajectory_is_valid() {
    let mut frame = hand_frame();
    frame.maneuver.clear();
    frame.trajectory.clear();
    frame.baseline.clear();
    frame.actors[0].prediction.clear();
    frame.mode = "Sketch only".to_string();
    frame.scenario = "a<b & \"c\"".to_string();
    let svg = frame_svg(&frame, &straight_scenario());
    balanced_tags(&svg).unwrap_or_else(|e| panic!("{e}\n{svg}"));
    assert!(svg.contains("a&lt;b &amp; &quot;c&quot;"));
    assert!(svg.contains("no maneuver"));
    assert_eq!(svg.matches("<polygon class=\"sketch\"").count(), 8);
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
}

#[test]
fn html_escapes_text_and_embeds_plots() {
    let rows = table_rows();
    let m = meta();
    let t1 = table1_markdown(&rows, &m);
    let t2 = table2_markdown(&rows, &m);
    let plots = vec![
        (
            "Cut-in <t = 3 s> & more".to_string(),
            "frames/cut in.svg".to_string(),
        ),
        ("plain".to_string(), "b.svg".to_string()),
    ];
    let html = report_html(&t1, &t2, &rows, &m, &plots);
    assert!(html.contains("Cut-in &lt;t = 3 s&gt; &amp; more"));
    assert!(!html.contains("Cut-in <t"));
    assert!(html.contains("<title>Lab2Car &lt;sim&gt; &amp; co</title>"));
    assert!(html.contains("<img src=\"frames/cut%20in.svg\""));
    assert_eq!(html.matches("<figure>").count(), 2);
    assert!(html.contains("Wall time: 12.3 s"));
    // Tables from the rows, bold as in the Markdown.
    assert!(html.contains(
        "<tr class=\"section\"><td colspan=\"5\"><b>Lab2Car + IDM</b> (lane follow)</td></tr>"
    ));
    assert!(html.contains("<td>Baseline</td><td class=\"num\">0.333</td><td class=\"num\">0.333</td><td class=\"num\">2.333</td><td class=\"num\"><b>250.167</b></td>"));
    assert!(html.contains("<td>W/o tracking</td>"));
    // The Markdown sources, escaped ("A\*" stays, "|" is plain text).
    assert!(html.contains("Lab2Car + A\\*"));
    // Structure: balanced apart from the void elements of HTML.
    let voidless = html
        .replace("<meta charset=\"utf-8\">", "")
        .replace("<!DOCTYPE html>", "");
    let voidless = voidless
        .split("<img ")
        .enumerate()
        .map(|(i, part)| {
            if i == 0 {
                part.to_string()
            } else {
                part.split_once('>').map(|x| x.1).unwrap_or("").to_string()
            }
        })
        .collect::<String>();
    balanced_tags(&voidless).unwrap_or_else(|e| panic!("{e}\n{html}"));
}

#[test]
fn shards_merge_to_the_rows_of_the_whole() {
    let runs: Vec<RunResult> = (0..30u32)
        .map(|i| {
            let mode = if i % 2 == 0 {
                Mode::Map
            } else {
                Mode::StayAhead
            };
            let planner = if i % 3 == 0 {
                PlannerKind::AStar
            } else {
                PlannerKind::Idm
            };
            run(
                &format!("s{i:02}"),
                planner,
                mode,
                (i % 2, i % 3, i % 4, 0.1 * i as f64 + 1e-7),
            )
        })
        .collect();
    // Two shards written separately, read back, concatenated in the other order.
    let (a, b) = runs.split_at(13);
    let mut merged = parse_runs_csv(&runs_csv(b)).unwrap();
    merged.extend(parse_runs_csv(&runs_csv(a)).unwrap());
    let whole = aggregate(&runs);
    assert_eq!(aggregate(&merged), whole);
    assert_eq!(rows_csv(&aggregate(&merged)), rows_csv(&whole));
    assert_eq!(whole.len(), 4);
}
