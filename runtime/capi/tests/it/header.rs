//! `include/faac.h` is what cbindgen generates from the crate's source with `cbindgen.toml`.
//! Rewrite it with `FAAC_BLESS=1 cargo test -p faac-capi --test it header`.

use std::path::Path;

/// The header cbindgen generates now.
fn generate() -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen reads the crate");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("UTF-8")
}

#[test]
fn the_committed_header_is_what_cbindgen_generates() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/faac.h");
    let now = generate();
    if std::env::var_os("FAAC_BLESS").is_some() {
        std::fs::write(&path, &now).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == now,
        "{} is not what cbindgen generates from the source; rewrite it with \
         FAAC_BLESS=1 cargo test -p faac-capi --test it header",
        path.display()
    );
    // Every entry point is declared, and nothing of the Rust side leaks into the header.
    for f in [
        "faac_controller_new",
        "faac_controller_step",
        "faac_controller_state",
        "faac_controller_reset",
        "faac_controller_free",
        "faac_controller_sample_time",
        "faac_map_eval",
        "faac_map_eval_many",
        "faac_map_info",
        "faac_map_count",
        "faac_map_name",
        "faac_variant_count",
        "faac_variant_name",
        "faac_status_message",
        "faac_abi_version",
    ] {
        assert!(now.contains(&format!("{f}(")), "{f} missing from the header");
    }
    assert!(now.contains("FAAC_STATUS_NON_FINITE_INPUT = 7"));
    assert!(now.contains("typedef struct FaacController FaacController;"));
}
