//! The report as one self-contained HTML page: the evaluation's facts, Tables
//! I and II as HTML tables (rendered from the rows through the same
//! sections as the Markdown, so bolding agrees), the Markdown sources, and
//! the frame plots. No external assets: the style sheet is inline and the
//! plots are the SVG files next to the page, referenced by relative name.

use crate::report::escape_xml;
use crate::report::tables::{
    scenario_counts, table1_sections, table2_sections, Section, METRIC_HEADERS, NOTATION,
    SKETCH_NOTE,
};
use crate::report::ReportMeta;
use crate::results::TableRow;

/// The inline style sheet.
const STYLE: &str = "body{font-family:sans-serif;margin:2em;color:#222;max-width:1600px}\
table{border-collapse:collapse;margin:1em 0}\
th,td{padding:2px 10px;border-bottom:1px solid #ddd}\
td.num{text-align:right;font-variant-numeric:tabular-nums}\
tr.section td{text-align:center;background:#f0f0f0;border-top:1px solid #999}\
caption{font-weight:bold;text-align:left;padding-bottom:4px}\
p.note{font-size:0.9em;color:#555;max-width:60em}\
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ccc}\
pre{background:#f7f7f7;padding:8px;overflow-x:auto}";

/// One table as HTML.
fn table_html(caption: &str, sections: &[Section], empty: &str, note: &str) -> String {
    let mut s = String::new();
    s.push_str("<table>\n");
    s.push_str(&format!("<caption>{}</caption>\n", escape_xml(caption)));
    s.push_str("<thead><tr><th>Config</th>");
    for h in METRIC_HEADERS {
        s.push_str(&format!("<th>{}</th>", escape_xml(h)));
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    for sec in sections {
        s.push_str(&format!(
            "<tr class=\"section\"><td colspan=\"5\"><b>{}</b>{}</td></tr>\n",
            escape_xml(&sec.title),
            escape_xml(&sec.suffix)
        ));
        for line in &sec.lines {
            s.push_str(&format!("<tr><td>{}</td>", escape_xml(&line.label)));
            for c in &line.cells {
                if c.bold {
                    s.push_str(&format!(
                        "<td class=\"num\"><b>{}</b></td>",
                        escape_xml(&c.text)
                    ));
                } else {
                    s.push_str(&format!("<td class=\"num\">{}</td>", escape_xml(&c.text)));
                }
            }
            s.push_str("</tr>\n");
        }
    }
    if sections.is_empty() {
        s.push_str(&format!(
            "<tr><td colspan=\"5\"><i>{}</i></td></tr>\n",
            escape_xml(empty)
        ));
    }
    s.push_str("</tbody>\n</table>\n");
    s.push_str(&format!(
        "<p class=\"note\">{}{} Values averaged per row over the scenarios of the planner's set ({}).</p>\n",
        escape_xml(NOTATION),
        escape_xml(&if note.is_empty() { String::new() } else { format!(" {note}") }),
        escape_xml(&scenario_counts(sections))
    ));
    s
}

/// The report page: title, seed, scenario count and (if given) wall time;
/// Tables I and II rendered from `rows` (same content and bolding as
/// [`crate::report::table1_markdown`] / [`crate::report::table2_markdown`]);
/// the given Markdown texts in a collapsed block for copying; and one figure
/// per `(caption, relative SVG file name)` in `plots`. All text is escaped.
pub fn report_html(
    table1_md: &str,
    table2_md: &str,
    rows: &[TableRow],
    meta: &ReportMeta,
    plots: &[(String, String)],
) -> String {
    let mut s = String::new();
    let title = escape_xml(&meta.title);
    s.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    s.push_str(&format!(
        "<title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
    ));
    s.push_str(&format!("<h1>{title}</h1>\n<ul>\n"));
    s.push_str(&format!("<li>Seed: {}</li>\n", meta.seed));
    s.push_str(&format!("<li>Scenarios: {}</li>\n", meta.scenario_count));
    for (planner, label) in &meta.family_label {
        s.push_str(&format!(
            "<li>{}: {}</li>\n",
            escape_xml(planner.name()),
            escape_xml(label)
        ));
    }
    if let Some(w) = meta.wall_time_s {
        if w.is_finite() {
            s.push_str(&format!("<li>Wall time: {w:.1} s</li>\n"));
        }
    }
    s.push_str("</ul>\n<h2>Results</h2>\n");
    s.push_str(&table_html(
        "Table I: Closed-loop simulation results",
        &table1_sections(rows, meta),
        "No results.",
        SKETCH_NOTE,
    ));
    s.push_str(&table_html(
        "Table II: Closed-loop simulations with/without tracking",
        &table2_sections(rows, meta),
        "No planner was evaluated both with and without tracking.",
        "",
    ));
    s.push_str("<details>\n<summary>Markdown</summary>\n");
    s.push_str(&format!(
        "<pre>{}</pre>\n<pre>{}</pre>\n</details>\n",
        escape_xml(table1_md),
        escape_xml(table2_md)
    ));
    if !plots.is_empty() {
        s.push_str("<h2>Frames</h2>\n");
        for (caption, file) in plots {
            let c = escape_xml(caption);
            s.push_str(&format!(
                "<figure>\n<img src=\"{}\" alt=\"{c}\">\n<figcaption>{c}</figcaption>\n</figure>\n",
                escape_xml(&file.replace('%', "%25").replace(' ', "%20"))
            ));
        }
    }
    s.push_str("</body>\n</html>\n");
    s
}
