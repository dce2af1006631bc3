//! Prints the sizes of the caller-owned structs and of the workspace's
//! internal parts (bytes): the table of `docs/performance.md`, which
//! `tests/performance_doc.rs` checks. `sizes --markdown` prints the
//! markdown rows to paste between the document's markers.
#[path = "../benches/sizes_table.rs"]
mod sizes_table;

fn main() {
    if std::env::args().any(|a| a == "--markdown") {
        print!("{}", sizes_table::markdown());
        return;
    }
    for (what, bytes, note) in sizes_table::rows() {
        let what = what.replace('`', "");
        if note.is_empty() {
            println!("{what:<80} {bytes:>8}");
        } else {
            println!("{what:<80} {bytes:>8}  ({note})");
        }
    }
}
