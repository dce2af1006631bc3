//! Header drift check: regenerates `include/lab2car.h` with cbindgen from the
//! core crate's sources and compares it with the committed file.
//! `L2C_BLESS=1` rewrites the committed header instead.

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

#[test]
fn committed_header_matches_generated() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut bytes = Vec::new();
    cbindgen::Builder::new()
        .with_crate(&root)
        .with_config(config)
        .generate()
        .expect("cbindgen generation")
        .write(&mut bytes);
    let generated = shorten(&String::from_utf8(bytes).expect("utf-8 header"));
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
