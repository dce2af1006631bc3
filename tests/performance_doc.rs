//! `docs/performance.md` cannot go stale on memory: its sizes block must be
//! exactly the table the code gives (`benches/sizes_table.rs`, printed by
//! `cargo run --example sizes -- --markdown`), and its instruction block
//! (written by `bash benches/instructions.sh --update-doc`) must name the
//! commit it was measured on.
#[path = "../benches/sizes_table.rs"]
mod sizes_table;

/// The text between `<!-- BEGIN name ... -->` and `<!-- END name -->`.
fn block<'a>(doc: &'a str, name: &str) -> &'a str {
    let begin = format!("<!-- BEGIN {name}");
    let end = format!("<!-- END {name} -->");
    let start = doc.find(&begin).unwrap_or_else(|| panic!("no {begin}"));
    let start = start + doc[start..].find("-->").expect("marker end") + 3;
    let stop = doc[start..]
        .find(&end)
        .unwrap_or_else(|| panic!("no {end}"))
        + start;
    doc[start..stop].trim_start_matches('\n')
}

fn document() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/performance.md");
    std::fs::read_to_string(path).expect("docs/performance.md")
}

#[test]
fn sizes_block_matches_the_code() {
    let doc = document();
    let expected = sizes_table::markdown();
    assert_eq!(
        block(&doc, "sizes"),
        expected,
        "docs/performance.md's sizes are stale: paste `cargo run --release --example sizes -- --markdown` between its markers"
    );
    // The table's figures are the size_of of the structs, independently of
    // the rendering: the workspace row is the C constant.
    assert!(expected.contains(&format!(
        "| `l2c_workspace` | {} |",
        lab2car::ffi::L2C_WORKSPACE_SIZE
    )));
}
#[test]
fn instruction_block_names_its_commit() {
    let doc = document();
    let b = block(&doc, "instructions");
    assert!(
        b.contains("measured at commit "),
        "the instruction counts must say which commit they were measured on \
         (bash benches/instructions.sh --update-doc)"
    );
}
