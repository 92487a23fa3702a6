//! A separate crate that depends on mbody by path compiles a model file of its own; editing the
//! file rebuilds it; a broken file fails the build with errors that name the file, line and
//! column and show the line.

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/user-crate")
}

/// A copy of the fixture crate in the test scratch folder, depending on this checkout by path
/// without the default features (it wants `model!` and the analyses only, as the README says).
fn setup() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("user-crate");
    std::fs::create_dir_all(dir.join("src")).expect("scratch folder");
    std::fs::create_dir_all(dir.join("models")).expect("scratch folder");
    std::fs::copy(fixture().join("src/main.rs"), dir.join("src/main.rs")).expect("copy");
    let root = env!("CARGO_MANIFEST_DIR");
    let manifest = format!(
        "[package]\nname = \"user-crate\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\n\
         [dependencies]\nmbody = {{ path = {root:?}, default-features = false }}\n\n[workspace]\n"
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).expect("manifest");
    // The workspace's lock file pins the same versions, so the build needs no registry.
    std::fs::copy(Path::new(root).join("Cargo.lock"), dir.join("Cargo.lock")).expect("lock");
    dir
}

fn cargo(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO"))
        .args(args)
        .args(["--offline", "--quiet"])
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("RUSTFLAGS")
        .output()
        .expect("cargo runs")
}

fn write_model(dir: &Path, text: &str) {
    std::fs::write(dir.join("models/quarter_car.mbd"), text).expect("model file");
}

#[test]
fn a_separate_crate_compiles_edits_and_reports_errors() {
    let dir = setup();
    let good = std::fs::read_to_string(fixture().join("models/quarter_car.mbd")).expect("model");
    write_model(&dir, &good);
    let out = cargo(&dir, &["run"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("2 bodies, 4 constraints, 2 degrees of freedom"),
        "{stdout}"
    );
    let first = stdout.lines().last().unwrap_or_default().to_string();

    // A broken file: two independent errors, both reported, each with file, line, column, caret.
    let broken = good
        .replace("param c_s = 1.5e3 N*s/m", "param c_s = 1.5e3 N*s/mm^3")
        .replace("  mass m_u", "  mass k_t");
    write_model(&dir, &broken);
    let out = cargo(&dir, &["build"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("models/quarter_car.mbd:33:29: unit mismatch: the damping coefficient must be in N s/m, this is in kg/(m^2 s)"),
        "{stderr}"
    );
    assert!(
        stderr.contains(
            "models/quarter_car.mbd:26:8: unit mismatch: a mass must be in kg, this is in N/m"
        ),
        "{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().map(str::trim).collect();
    let at = lines
        .iter()
        .position(|l| *l == "26 |   mass k_t")
        .expect("the line is shown");
    assert_eq!(lines[at + 1], "|        ^^^", "the caret is under `k_t`");

    // Edited again: the crate rebuilds and sees the new value.
    write_model(&dir, &good.replace("param k_s = 20e3", "param k_s = 40e3"));
    let out = cargo(&dir, &["run"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let second = stdout.lines().last().unwrap_or_default().to_string();
    assert_ne!(
        first, second,
        "a stiffer suspension changes the frequencies"
    );
}
