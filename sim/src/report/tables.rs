//! The paper's tables as Markdown (Table I: planner x configuration;
//! Table II: stay-ahead with / without tracking), the table rows and the
//! individual runs as CSV, and the inverse of the runs CSV for merging the
//! shards of an evaluation.
//!
//! Conventions (shared by the Markdown and the HTML tables, which render the
//! same [`Section`]s):
//! * Means are printed with 3 decimals (`{:.3}`), as in the paper; a
//!   non-finite mean prints as `n/a`.
//! * Bold marks the best value of a column within a planner's section:
//!   lowest Coll, Road and Accel, highest Dist. Ties are decided on the
//!   printed value, so every cell that reads the same as the best is bold.
//! * The "Sketch only" row is the unwrapped reference, not a lab2car
//!   configuration: it is listed first but never ranked (never bold, and
//!   its values do not keep a configuration from being bold).
//! * Table I lists every mode but "Stay-ahead w/o tracking", which is the
//!   ablation of Table II (as in the paper).
//! * Planners appear in `PlannerKind` order and rows in `Mode` order,
//!   whatever the order of the input rows.

use crate::planners::PlannerKind;
use crate::report::ReportMeta;
use crate::results::{Metrics, Mode, PlanCounts, RunResult, TableRow, TimeStep};
use crate::world::Family;

/// Every mode, in `Mode` order.
pub const ALL_MODES: [Mode; 7] = Mode::ALL;

/// Every planner, in `PlannerKind` order.
pub const ALL_PLANNERS: [PlannerKind; 4] = [
    PlannerKind::Idm,
    PlannerKind::StandIn,
    PlannerKind::ConstantVelocity,
    PlannerKind::AStar,
];

/// Every scenario family, in `Family` order.
pub const ALL_FAMILIES: [Family; 12] = [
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

/// The mode whose `Mode::label` is `label`.
pub fn mode_from_label(label: &str) -> Option<Mode> {
    ALL_MODES.into_iter().find(|m| m.label() == label)
}

/// The planner whose `PlannerKind::name` is `name`.
pub fn planner_from_name(name: &str) -> Option<PlannerKind> {
    ALL_PLANNERS.into_iter().find(|p| p.name() == name)
}

/// The family whose `Family::name` is `name`.
pub fn family_from_name(name: &str) -> Option<Family> {
    ALL_FAMILIES.into_iter().find(|f| f.name() == name)
}

/// Column headers of the tables after "Config" (with the paper's arrows).
pub const METRIC_HEADERS: [&str; 4] = ["Coll (#) ↓", "Road (#) ↓", "Accel (#) ↓", "Dist (m) ↑"];

/// One printed metric value.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The value as printed (`{:.3}` or `n/a`).
    pub text: String,
    /// Whether it is the best of its column in its section.
    pub bold: bool,
}

/// One row of a table section.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// Row label ("Baseline", "With tracking", ...).
    pub label: String,
    /// Coll, Road, Accel, Dist.
    pub cells: [Cell; 4],
    /// Scenarios averaged in this row.
    pub scenarios: usize,
}

/// A planner's section of a table: a header row and its rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// The planner.
    pub planner: PlannerKind,
    /// The bold part of the header ("Lab2Car + IDM").
    pub title: String,
    /// The rest of the header (" (lane follow)", ", Stay-ahead"), may be empty.
    pub suffix: String,
    /// The rows.
    pub lines: Vec<Line>,
}

/// A metric mean as printed in the tables.
fn fmt3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "n/a".to_string()
    }
}

/// The four printed means of a row.
fn values(row: &TableRow) -> [f64; 4] {
    [row.collisions, row.off_road, row.accel, row.distance]
}

/// Builds a section's lines from (label, row, ranked) triples: bold marks,
/// per column, the ranked cells whose printed value equals the best printed
/// value (lowest for the first three columns, highest for Dist).
fn build_lines(items: &[(String, &TableRow, bool)]) -> Vec<Line> {
    let mut best: [Option<f64>; 4] = [None; 4];
    for (_, row, ranked) in items {
        if !*ranked {
            continue;
        }
        for (c, v) in values(row).into_iter().enumerate() {
            if !v.is_finite() {
                continue;
            }
            // Rank on the printed value so that ties read as ties.
            let p: f64 = fmt3(v).parse().unwrap_or(v);
            best[c] = Some(match best[c] {
                None => p,
                Some(b) if c == 3 => b.max(p),
                Some(b) => b.min(p),
            });
        }
    }
    items
        .iter()
        .map(|(label, row, ranked)| {
            let vals = values(row);
            let cell = |c: usize| {
                let text = fmt3(vals[c]);
                let bold = *ranked
                    && vals[c].is_finite()
                    && best[c] == Some(text.parse().unwrap_or(vals[c]));
                Cell { text, bold }
            };
            Line {
                label: label.clone(),
                cells: [cell(0), cell(1), cell(2), cell(3)],
                scenarios: row.scenarios,
            }
        })
        .collect()
}

/// The rows of `rows` for (planner, mode), in input order.
fn find(rows: &[TableRow], planner: PlannerKind, mode: Mode) -> Vec<&TableRow> {
    rows.iter()
        .filter(|r| r.planner == planner && r.mode == mode)
        .collect()
}

/// Table I's sections: per planner with rows, every mode but
/// `StayAheadNoTracking` in `Mode` order, "Sketch only" not ranked.
pub fn table1_sections(rows: &[TableRow], meta: &ReportMeta) -> Vec<Section> {
    let mut out = Vec::new();
    for planner in ALL_PLANNERS {
        let mut items: Vec<(String, &TableRow, bool)> = Vec::new();
        for mode in ALL_MODES {
            if mode == Mode::StayAheadNoTracking {
                continue;
            }
            for r in find(rows, planner, mode) {
                items.push((mode.label().to_string(), r, mode != Mode::SketchOnly));
            }
        }
        if items.is_empty() {
            continue;
        }
        out.push(Section {
            planner,
            title: format!("Lab2Car + {}", planner.name()),
            suffix: match meta.label_of(planner) {
                Some(l) => format!(" ({l})"),
                None => String::new(),
            },
            lines: build_lines(&items),
        });
    }
    out
}

/// Table II's sections: per planner with both a `StayAhead` and a
/// `StayAheadNoTracking` row, "With tracking" then "W/o tracking" (the
/// first row of each mode if there are several).
pub fn table2_sections(rows: &[TableRow], _meta: &ReportMeta) -> Vec<Section> {
    let mut out = Vec::new();
    for planner in ALL_PLANNERS {
        let with = find(rows, planner, Mode::StayAhead);
        let without = find(rows, planner, Mode::StayAheadNoTracking);
        let (Some(w), Some(wo)) = (with.first(), without.first()) else {
            continue;
        };
        let items = [
            ("With tracking".to_string(), *w, true),
            ("W/o tracking".to_string(), *wo, true),
        ];
        out.push(Section {
            planner,
            title: format!("Lab2Car + {}", planner.name()),
            suffix: format!(", {}", Mode::StayAhead.label()),
            lines: build_lines(&items),
        });
    }
    out
}

/// Escapes Markdown's inline specials (`\ * _ | `` ` ``) in table text.
pub fn md_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if matches!(c, '\\' | '*' | '_' | '|' | '`') {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// The per-planner scenario counts of a table's rows, e.g. "IDM 30, A* 12"
/// ("IDM 28-30" when the rows of a planner average different counts).
pub fn scenario_counts(sections: &[Section]) -> String {
    let parts: Vec<String> = sections
        .iter()
        .map(|s| {
            let lo = s.lines.iter().map(|l| l.scenarios).min().unwrap_or(0);
            let hi = s.lines.iter().map(|l| l.scenarios).max().unwrap_or(0);
            if lo == hi {
                format!("{} {lo}", s.planner.name())
            } else {
                format!("{} {lo}-{hi}", s.planner.name())
            }
        })
        .collect();
    parts.join(", ")
}

/// The explanation printed under both tables.
pub const NOTATION: &str = "Coll, front collisions. Road, off-road instances. \
Accel, longitudinal acceleration violations. Dist, distance travelled. \
Bold: best lab2car configuration per planner and column (ties on the printed value all bold).";

/// The note on the "Sketch only" rows (Table I).
pub const SKETCH_NOTE: &str =
    "Sketch only: the planner's sketch followed without lab2car (a reference, not ranked).";

/// Renders sections as a Markdown table under a caption, with a footnote.
fn sections_markdown(
    caption: &str,
    sections: &[Section],
    meta: &ReportMeta,
    empty: &str,
    note: &str,
) -> String {
    let mut s = String::new();
    s.push_str(&format!("**{caption}**\n\n"));
    s.push_str("| Config |");
    for h in METRIC_HEADERS {
        s.push_str(&format!(" {} |", md_escape(h)));
    }
    s.push_str("\n|:--|--:|--:|--:|--:|\n");
    for sec in sections {
        s.push_str(&format!(
            "| **{}**{} | | | | |\n",
            md_escape(&sec.title),
            md_escape(&sec.suffix)
        ));
        for line in &sec.lines {
            s.push_str(&format!("| {} |", md_escape(&line.label)));
            for c in &line.cells {
                if c.bold {
                    s.push_str(&format!(" **{}** |", c.text));
                } else {
                    s.push_str(&format!(" {} |", c.text));
                }
            }
            s.push('\n');
        }
    }
    s.push('\n');
    if sections.is_empty() {
        s.push_str(&format!("_{empty}_\n\n"));
    }
    s.push_str(NOTATION);
    if !note.is_empty() {
        s.push(' ');
        s.push_str(note);
    }
    s.push_str(&format!(
        " Values averaged per row over the scenarios of the planner's set ({}); seed {}, {} scenarios in total.\n",
        md_escape(&scenario_counts(sections)),
        meta.seed,
        meta.scenario_count
    ));
    s
}

/// Table I (paper: "Closed-loop simulation results") as Markdown: per
/// planner a header row "**Lab2Car + IDM** (lane follow)" (the set label
/// from `meta.family_label`), then one row per mode in `Mode` order from
/// "Sketch only" (all but "Stay-ahead w/o tracking"), columns Config | Coll
/// (#) | Road (#) | Accel (#) | Dist (m), 3 decimals, the best lab2car value
/// per column and planner in bold (see the module notes). Deterministic: no
/// wall time.
pub fn table1_markdown(rows: &[TableRow], meta: &ReportMeta) -> String {
    sections_markdown(
        "Table I: Closed-loop simulation results",
        &table1_sections(rows, meta),
        meta,
        "No results.",
        SKETCH_NOTE,
    )
}

/// Table II (paper: "Closed-loop simulations with/without tracking") as
/// Markdown: per planner that has both a `StayAhead` and a
/// `StayAheadNoTracking` row, a header "**Lab2Car + IDM**, Stay-ahead" and
/// the rows "With tracking" and "W/o tracking", bold as in Table I.
pub fn table2_markdown(rows: &[TableRow], meta: &ReportMeta) -> String {
    sections_markdown(
        "Table II: Closed-loop simulations with/without tracking",
        &table2_sections(rows, meta),
        meta,
        "No planner was evaluated both with and without tracking.",
        "",
    )
}

/// Quotes a CSV field when it holds a comma, a quote or a line break.
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Header of [`rows_csv`].
pub const ROWS_CSV_HEADER: &str = "planner,mode,scenarios,collisions,off_road,accel,distance";

/// The table rows as CSV: the header [`ROWS_CSV_HEADER`], then one line per
/// row in input order; means with 6 decimals (`{:.6}`), so the file is
/// byte-reproducible from the same rows.
pub fn rows_csv(rows: &[TableRow]) -> String {
    let mut s = String::from(ROWS_CSV_HEADER);
    s.push('\n');
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{:.6},{:.6},{:.6},{:.6}\n",
            csv_field(r.planner.name()),
            csv_field(r.mode.label()),
            r.scenarios,
            r.collisions,
            r.off_road,
            r.accel,
            r.distance
        ));
    }
    s
}

/// Header of [`runs_csv`].
pub const RUNS_CSV_HEADER: &str =
    "scenario,family,planner,mode,collisions,off_road,accel,distance,\
cycles,ok,violated,fallback,stationary,error,\
checked,off_ego,non_finite,limit_speed,limit_accel,limit_jerk,limit_steer,limit_steer_rate,\
limit_lateral,limit_loop,non_kinematic,overlap_obstacle,overlap_map,\
truncated,max_obstacles,not_connected,fallback_lateral,fallback_loop,fallback_runaway,\
fallback_other,clamped_upper,dropped_lower,dropped_narrow,declared_dt,used_dt";

/// The runs as CSV: the header [`RUNS_CSV_HEADER`], then one line per run in
/// input order: scenario (quoted when needed), `Family::name`,
/// `PlannerKind::name`, `Mode::label`, the integer metrics, the distance in
/// Rust's shortest round-trip exponent form (`{:e}`, read back bit-exactly
/// by [`parse_runs_csv`]), the `PlanCounts` (the statuses, the independent
/// checker's counts, `checked` to `overlap_map`, then `truncated`, the
/// cycles with more actors than the obstacle capacity, and
/// `max_obstacles`), and, for scenarios read from files, the file's declared
/// and the used time step (`{:e}`; empty for generated scenarios).
pub fn runs_csv(runs: &[RunResult]) -> String {
    let mut s = String::from(RUNS_CSV_HEADER);
    s.push('\n');
    for r in runs {
        let m = &r.metrics;
        let p = &r.plans;
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{:e},{},{},{},{},{},{}",
            csv_field(&r.scenario),
            csv_field(r.family.name()),
            csv_field(r.planner.name()),
            csv_field(r.mode.label()),
            m.collisions,
            m.off_road,
            m.accel,
            m.distance,
            p.cycles,
            p.ok,
            p.violated,
            p.fallback,
            p.stationary,
            p.error
        ));
        // The checker's counts (`PlanCounts::checked` onwards), in header order.
        for c in [
            p.checked,
            p.off_ego,
            p.non_finite,
            p.limit_speed,
            p.limit_accel,
            p.limit_jerk,
            p.limit_steer,
            p.limit_steer_rate,
            p.limit_lateral,
            p.limit_loop,
            p.non_kinematic,
            p.overlap_obstacle,
            p.overlap_map,
            p.truncated,
            p.max_obstacles,
            p.not_connected,
            p.fallback_lateral,
            p.fallback_loop,
            p.fallback_runaway,
            p.fallback_other,
            p.clamped_upper,
            p.dropped_lower,
            p.dropped_narrow,
        ] {
            s.push_str(&format!(",{c}"));
        }
        let step = |f: fn(&TimeStep) -> f64| {
            r.time_step
                .map_or(String::new(), |t| format!("{:e}", f(&t)))
        };
        s.push_str(&format!(",{},{}\n", step(|t| t.declared), step(|t| t.used)));
    }
    s
}

/// Splits CSV text into records of fields (RFC 4180 quoting; `\n` or
/// `\r\n` line ends; blank lines skipped). Each record carries its 1-based
/// starting line.
fn csv_records(text: &str) -> Result<Vec<(usize, Vec<String>)>, String> {
    let mut records = Vec::new();
    let mut fields: Vec<String> = Vec::new();
    let mut field = String::new();
    let mut line = 1usize;
    let mut start = 1usize;
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    let mut end_record = |fields: &mut Vec<String>, field: &mut String, start: usize| {
        fields.push(std::mem::take(field));
        let rec = std::mem::take(fields);
        if !(rec.len() == 1 && rec[0].is_empty()) {
            records.push((start, rec));
        }
    };
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                '\n' => {
                    line += 1;
                    field.push(c);
                }
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' if field.is_empty() => quoted = true,
            '"' => return Err(format!("line {line}: quote inside an unquoted field")),
            ',' => fields.push(std::mem::take(&mut field)),
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                end_record(&mut fields, &mut field, start);
                line += 1;
                start = line;
            }
            _ => field.push(c),
        }
    }
    if quoted {
        return Err(format!("line {start}: unterminated quoted field"));
    }
    end_record(&mut fields, &mut field, start);
    Ok(records)
}

/// Parses an unsigned integer field.
fn parse_u32(line: usize, what: &str, text: &str) -> Result<u32, String> {
    text.parse()
        .map_err(|_| format!("line {line}: {what}: invalid count '{text}'"))
}

/// Reads runs written by [`runs_csv`] (e.g. to merge the shards of an
/// evaluation): the header must match [`RUNS_CSV_HEADER`]; every value
/// reads back exactly (`parse_runs_csv(&runs_csv(r)) == Ok(r)` for finite
/// distances). Errors name the line and the field.
pub fn parse_runs_csv(text: &str) -> Result<Vec<RunResult>, String> {
    let records = csv_records(text)?;
    let mut it = records.into_iter();
    let header: Vec<&str> = RUNS_CSV_HEADER.split(',').collect();
    match it.next() {
        None => return Err("empty input: missing the header".to_string()),
        Some((line, h)) => {
            if h != header {
                return Err(format!(
                    "line {line}: unexpected header '{}' (expected '{RUNS_CSV_HEADER}')",
                    h.join(",")
                ));
            }
        }
    }
    let mut runs = Vec::new();
    for (line, f) in it {
        if f.len() != header.len() {
            return Err(format!(
                "line {line}: expected {} fields, found {}",
                header.len(),
                f.len()
            ));
        }
        let family = family_from_name(&f[1])
            .ok_or_else(|| format!("line {line}: unknown family '{}'", f[1]))?;
        let planner = planner_from_name(&f[2])
            .ok_or_else(|| format!("line {line}: unknown planner '{}'", f[2]))?;
        let mode = mode_from_label(&f[3])
            .ok_or_else(|| format!("line {line}: unknown mode '{}'", f[3]))?;
        let distance: f64 = f[7]
            .parse()
            .map_err(|_| format!("line {line}: distance: invalid number '{}'", f[7]))?;
        let u = |i: usize| parse_u32(line, header[i], &f[i]);
        let step = |i: usize| -> Result<f64, String> {
            f[i].parse()
                .map_err(|_| format!("line {line}: {}: invalid number '{}'", header[i], f[i]))
        };
        let time_step = match (f[37].is_empty(), f[38].is_empty()) {
            (true, true) => None,
            _ => Some(TimeStep {
                declared: step(37)?,
                used: step(38)?,
            }),
        };
        runs.push(RunResult {
            scenario: f[0].clone(),
            family,
            planner,
            mode,
            metrics: Metrics {
                collisions: u(4)?,
                off_road: u(5)?,
                accel: u(6)?,
                distance,
            },
            plans: PlanCounts {
                cycles: u(8)?,
                ok: u(9)?,
                violated: u(10)?,
                fallback: u(11)?,
                stationary: u(12)?,
                error: u(13)?,
                checked: u(14)?,
                off_ego: u(15)?,
                non_finite: u(16)?,
                limit_speed: u(17)?,
                limit_accel: u(18)?,
                limit_jerk: u(19)?,
                limit_steer: u(20)?,
                limit_steer_rate: u(21)?,
                limit_lateral: u(22)?,
                limit_loop: u(23)?,
                non_kinematic: u(24)?,
                overlap_obstacle: u(25)?,
                overlap_map: u(26)?,
                truncated: u(27)?,
                max_obstacles: u(28)?,
                not_connected: u(29)?,
                fallback_lateral: u(30)?,
                fallback_loop: u(31)?,
                fallback_runaway: u(32)?,
                fallback_other: u(33)?,
                clamped_upper: u(34)?,
                dropped_lower: u(35)?,
                dropped_narrow: u(36)?,
            },
            time_step,
        });
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exhaustive matches: adding a variant breaks this test's build until
    /// the `ALL_*` lists (and so the name parsers) include it.
    #[test]
    fn variant_lists_are_complete() {
        for (i, m) in ALL_MODES.into_iter().enumerate() {
            let k = match m {
                Mode::SketchOnly => 0,
                Mode::Baseline => 1,
                Mode::Tracking => 2,
                Mode::Map => 3,
                Mode::StayBehind => 4,
                Mode::StayAhead => 5,
                Mode::StayAheadNoTracking => 6,
            };
            assert_eq!(i, k);
            assert_eq!(mode_from_label(m.label()), Some(m));
        }
        for (i, p) in ALL_PLANNERS.into_iter().enumerate() {
            let k = match p {
                PlannerKind::Idm => 0,
                PlannerKind::StandIn => 1,
                PlannerKind::ConstantVelocity => 2,
                PlannerKind::AStar => 3,
            };
            assert_eq!(i, k);
            assert_eq!(planner_from_name(p.name()), Some(p));
        }
        for (i, f) in ALL_FAMILIES.into_iter().enumerate() {
            let k = match f {
                Family::LaneFollow => 0,
                Family::AccCruise => 1,
                Family::AccBrake => 2,
                Family::StopAndGo => 3,
                Family::CutIn => 4,
                Family::ParkedCar => 5,
                Family::YieldOvertake => 6,
                Family::NarrowGap => 7,
                Family::Lot => 8,
                Family::CommonRoad => 9,
                Family::Overtakers => 10,
                Family::DenseHighway => 11,
            };
            assert_eq!(i, k);
            assert_eq!(family_from_name(f.name()), Some(f));
        }
        assert_eq!(mode_from_label("Stay-ahead "), None);
    }

    #[test]
    fn csv_records_handle_quotes_and_line_ends() {
        let r = csv_records("a,\"b,\"\"c\"\"\"\r\n\n\"x\ny\",z").unwrap();
        assert_eq!(
            r,
            vec![
                (1, vec!["a".to_string(), "b,\"c\"".to_string()]),
                (3, vec!["x\ny".to_string(), "z".to_string()]),
            ]
        );
        assert!(csv_records("\"open").is_err());
        assert!(csv_records("a\"b").is_err());
    }
}
