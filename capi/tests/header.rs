//! Header drift check: regenerates `include/lab2car.h` with cbindgen from the
//! core crate's sources and compares it with the committed file.
//! `L2C_BLESS=1` rewrites the committed header instead.
//!
//! The header is curated by an allow list: `export.include` in
//! `cbindgen.toml` names the only constants (and the enums no signature
//! reaches) it exposes. cbindgen itself only knows a deny list, so the
//! generation runs twice: once to learn every constant the crate defines,
//! then with every constant not on the allow list excluded.

use std::collections::BTreeSet;
use std::path::PathBuf;

/// cbindgen names enum values after their type (`L2C_STATUS_OK`); the C
/// contract uses the shorter `L2C_OK`, `L2C_ERR_NULL_POINTER`, ... for
/// statuses and `L2C_DOMAIN_...` / `L2C_EXTENSION_...` for the others.
fn shorten(header: &str) -> String {
    header
        .replace("L2C_STATUS_", "L2C_")
        .replace("L2C_DOMAIN_FLAG_", "L2C_DOMAIN_")
        .replace("L2C_EXTENSION_DIRECTION_", "L2C_EXTENSION_")
        .replace("L2C_CONFIGURATION_", "L2C_CONFIG_")
        .replace("L2C_OBSTACLE_CLASS_", "L2C_CLASS_")
}

fn generate(root: &PathBuf, config: cbindgen::Config) -> String {
    let mut bytes = Vec::new();
    cbindgen::Builder::new()
        .with_crate(root)
        .with_config(config)
        .generate()
        .expect("cbindgen generation")
        .write(&mut bytes);
    String::from_utf8(bytes).expect("utf-8 header")
}

/// Names of the object-like macros (`#define NAME value`) of a header.
fn defined_names(header: &str) -> BTreeSet<String> {
    header
        .lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|rest| rest.split_whitespace().next())
        .filter(|name| !name.contains('('))
        .map(str::to_string)
        .collect()
}

/// Marker in `after_includes` (cbindgen.toml) where the functions go.
const FUNCTIONS_MARKER: &str = "/* L2C_FUNCTIONS_HERE */";

/// Puts the function prototypes first, right after the `l2c_init` macro:
/// cbindgen writes them last, after every type. They need only the status
/// enum, the scalar typedef and incomplete struct types, so a block of
/// forward declarations precedes them (a repeated identical typedef is
/// valid C11 and C++); the constants and the full types follow.
fn functions_first(header: &str) -> String {
    let begin = "#ifdef __cplusplus\nextern \"C\" {\n#endif // __cplusplus\n";
    let end = "#ifdef __cplusplus\n}  // extern \"C\"\n#endif  // __cplusplus\n";
    let (Some(b), Some(e)) = (header.find(begin), header.find(end)) else {
        panic!("cbindgen's extern \"C\" block not found");
    };
    let e = e + end.len();
    let functions = &header[b..e];
    let rest = format!("{}{}", &header[..b], &header[e..]);
    let mut structs: Vec<&str> = rest
        .lines()
        .filter_map(|l| l.strip_prefix("typedef struct "))
        .filter_map(|l| l.strip_suffix(" {"))
        .collect();
    structs.dedup();
    let mut forward = String::from(
        "/* The types the functions name, declared here, defined below. */\n\
         typedef double l2c_real;\n\
         #if defined(__cplusplus) || __STDC_VERSION__ >= 202311L\n\
         enum l2c_status : uint32_t;\n\
         #endif\n\
         #ifndef __cplusplus\n\
         #if __STDC_VERSION__ >= 202311L\n\
         typedef enum l2c_status l2c_status;\n\
         #else\n\
         typedef uint32_t l2c_status;\n\
         #endif\n\
         #endif\n",
    );
    for name in structs {
        forward.push_str(&format!("typedef struct {name} {name};\n"));
    }
    let block = format!("{forward}\n{functions}");
    assert!(
        rest.contains(FUNCTIONS_MARKER),
        "marker missing from after_includes"
    );
    rest.replacen(FUNCTIONS_MARKER, block.trim_end(), 1)
}

/// The Rust `# Safety` sections as C reads them: the generic pointer
/// contract (stated once, in the preamble) is dropped; a specific one is
/// kept under the heading "Pointers:".
fn safety_sections(header: &str) -> String {
    let lines: Vec<&str> = header.lines().collect();
    let mut out: Vec<String> = Vec::with_capacity(lines.len());
    let mut i = 0;
    while i < lines.len() {
        if lines[i] == " # Safety" {
            let end = (i..lines.len())
                .find(|&j| lines[j] == " */")
                .unwrap_or(lines.len());
            let text: String = lines[i + 1..end].join(" ");
            if text.trim_start().starts_with("Each pointer is NULL") && !text.contains('`') {
                if out.last().is_some_and(|l| l.is_empty()) {
                    out.pop();
                }
                i = end;
                continue;
            }
            out.push(" Pointers:".to_string());
            i += 1;
            continue;
        }
        out.push(lines[i].to_string());
        i += 1;
    }
    let mut s = out.join("\n");
    s.push('\n');
    s
}

/// The curated header: the allow list applied over cbindgen's deny list.
fn curated(root: &PathBuf) -> String {
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml");
    let allow: BTreeSet<String> = config.export.include.iter().cloned().collect();
    let mut everything = config.clone();
    everything.export.exclude.clear();
    let all = defined_names(&generate(root, everything));
    let mut config = config;
    // cbindgen.toml's own exclusions (types declared to C another way), then
    // every generated name outside the allow list.
    let mut exclude = config.export.exclude.clone();
    exclude.extend(
        all.into_iter()
            .filter(|n| !allow.contains(n) && n != "LAB2CAR_H"),
    );
    config.export.exclude = exclude;
    safety_sections(&functions_first(&shorten(&generate(root, config))))
}

#[test]
fn committed_header_matches_generated() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let generated = curated(&root);
    let path = root.join("include").join("lab2car.h");
    if std::env::var_os("L2C_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write header");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/lab2car.h is out of date: run `L2C_BLESS=1 cargo test -p lab2car-capi --test header`"
    );
}

/// The committed header is what a C user reads: every macro in the
/// library's namespace, no internal scratch struct of the workspace, and no
/// comment that names a Rust item, a source file or a design document.
#[test]
fn header_is_curated() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let header = std::fs::read_to_string(root.join("include").join("lab2car.h")).expect("header");
    let mut problems = Vec::new();
    for name in defined_names(&header) {
        if !(name.starts_with("L2C_") || name == "LAB2CAR_H") {
            problems.push(format!("unprefixed macro {name}"));
        }
    }
    for internal in [
        "l2c_maneuver_scratch",
        "l2c_mpc_storage",
        "l2c_ray_samples",
        "l2c_obstacle_samples",
        "l2c_fit_scratch",
    ] {
        if header.contains(internal) {
            problems.push(format!("internal struct {internal}"));
        }
    }
    for (i, line) in header.lines().enumerate() {
        let leaks = [
            ("[`", "a Rust intra-doc link"),
            ("::", "a Rust path"),
            (".rs", "a source file"),
            ("DESIGN.md", "a design document"),
            ("src/", "a source directory"),
            ("tests/", "a test directory"),
        ];
        for (pattern, what) in leaks {
            if line.contains(pattern) {
                problems.push(format!("line {}: {what}: {}", i + 1, line.trim()));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "include/lab2car.h is not curated ({} problems):\n{}",
        problems.len(),
        problems.join("\n")
    );
}
