//! The cargo features of the facade: without its default features `mbody` is `model!` and the
//! analyses only, and its dependency tree has no renderer, font, JSON writer or server in it.
//! Read from `cargo tree` offline (the lock file pins every crate, so no registry is asked).

use std::collections::BTreeSet;
use std::process::Command;

/// What `report` and `serve` bring in, and what a crate without them must not build.
const BEHIND_FEATURES: [&str; 4] = ["resvg", "epaint_default_fonts", "serde_json", "tokio"];

/// The crate names of `mbody`'s normal dependency tree, with `features` as cargo flags.
fn normal_tree(features: &[&str]) -> BTreeSet<String> {
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    let out = Command::new(env!("CARGO"))
        .args(["tree", "--offline", "--locked", "--manifest-path", manifest])
        .args(["-p", "mbody", "-e", "normal", "--prefix", "none"])
        .args(["--format", "{p}"])
        .args(features)
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let names: BTreeSet<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_string)
        .collect();
    assert!(
        names.contains("mbody") && names.contains("mbody-core") && names.contains("mbody-macros"),
        "the tree is mbody's: {names:?}"
    );
    names
}

#[test]
fn without_default_features_no_renderer_font_json_or_server_is_built() {
    let names = normal_tree(&["--no-default-features"]);
    for name in BEHIND_FEATURES {
        assert!(!names.contains(name), "{name} is built without features");
    }
    // The analyses are all there: the model compiler and the linear algebra.
    for name in ["mbody-compiler", "nalgebra"] {
        assert!(names.contains(name), "{name} is missing: {names:?}");
    }
}

#[test]
fn each_feature_brings_in_its_own_crates_only() {
    let all = normal_tree(&[]);
    for name in BEHIND_FEATURES {
        assert!(all.contains(name), "{name} is in the default build");
    }
    let report = normal_tree(&["--no-default-features", "--features", "report"]);
    for name in ["resvg", "epaint_default_fonts", "serde_json"] {
        assert!(report.contains(name), "{name} comes with `report`");
    }
    assert!(!report.contains("tokio"), "the server is not in `report`");
    let serve = normal_tree(&["--no-default-features", "--features", "serve"]);
    assert_eq!(
        serve, all,
        "`serve` implies `report`: it is the default build"
    );
}
