//! The evaluation report: the paper's tables (Table I: planner x
//! configuration; Table II: stay-ahead with / without tracking) as Markdown,
//! CSV and HTML, the runs as CSV (written by shards, read back for merging),
//! and SVG plots of single planning cycles in the style of the paper's
//! Fig. 3 (map frame) and Fig. 2 right (spline space).
//!
//! Everything is written as plain strings, deterministically: the same
//! inputs give byte-identical outputs (the wall time, which is not
//! deterministic, appears only in the HTML page).

pub mod html;
pub mod svg;
pub mod tables;

pub use html::report_html;
pub use svg::{baseline_point, frame_svg};
pub use tables::{parse_runs_csv, rows_csv, runs_csv, table1_markdown, table2_markdown};

use crate::planners::PlannerKind;

/// What the report says about the evaluation besides the numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportMeta {
    /// The evaluation's seed (scenario generation and planners).
    pub seed: u64,
    /// Number of scenarios evaluated (all families).
    pub scenario_count: usize,
    /// Title of the report (HTML page title and heading).
    pub title: String,
    /// The scenario set each planner was evaluated on, as printed in the
    /// section headers ("lane follow", "unstructured"); planners missing
    /// here get a header without the parenthesis.
    pub family_label: Vec<(PlannerKind, String)>,
    /// Wall time of the evaluation (s); printed only in the HTML page (and
    /// by the caller on the console), never in the deterministic tables.
    pub wall_time_s: Option<f64>,
}

impl ReportMeta {
    /// The family-set label of a planner, if given.
    pub fn label_of(&self, planner: PlannerKind) -> Option<&str> {
        self.family_label
            .iter()
            .find(|(p, _)| *p == planner)
            .map(|(_, l)| l.as_str())
    }
}

/// Escapes text for XML / HTML character data and attribute values
/// (`&`, `<`, `>`, `"`, `'`).
pub fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}
