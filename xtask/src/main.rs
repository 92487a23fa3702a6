//! `cargo xtask`: the project's chores, run with nothing installed but the Rust toolchain.
//!
//! - `cargo xtask test [ARGS…]`: makes sure the system tools the tests need are there, then runs
//!   the whole test suite, `cargo test --workspace --all-targets [ARGS…]`, then the documentation's
//!   examples, `cargo test --workspace --doc [ARGS…]`, and exits with the first failing code.
//!
//! The one system tool is Chromium, which `tests/serve_browser.rs` drives headless. When it is
//! missing and this process runs as root on a machine with `apt-get`, it is installed from the
//! distribution's packages (`apt-get update`, then `apt-get install -y chromium`,
//! non-interactive); otherwise the task stops before any test runs and prints the command that
//! installs it. The browser test is never skipped: without Chromium it fails.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// Where the browser test looks for Chromium (tests/browser/mod.rs).
const CHROMIUM: [&str; 2] = ["/usr/bin/chromium", "/usr/bin/chromium-browser"];

const USAGE: &str = "usage: cargo xtask <task>

tasks:
  test [ARGS...]   install what the tests need (Chromium, when missing and run as root), then run
                   `cargo test --workspace --all-targets [ARGS...]`, then the doc tests,
                   `cargo test --workspace --doc [ARGS...]`
  help             this text";

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    match args.next().as_deref() {
        Some("test") => test(args.collect()),
        Some("help" | "--help" | "-h") => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("xtask: unknown task `{other}`\n\n{USAGE}");
            ExitCode::from(2)
        }
        None => {
            eprintln!("{USAGE}");
            ExitCode::from(2)
        }
    }
}

/// `cargo xtask test`.
fn test(extra: Vec<String>) -> ExitCode {
    if let Err(message) = ensure_chromium() {
        eprintln!("xtask: {message}");
        return ExitCode::FAILURE;
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    // `--all-targets` builds and runs every test, example and bench target but not the
    // documentation's examples, so those run second.
    for targets in ["--all-targets", "--doc"] {
        let status = Command::new(&cargo)
            .current_dir(workspace_root())
            .args(["test", "--workspace", targets])
            .args(&extra)
            .status();
        match status {
            Ok(s) if s.success() => {}
            Ok(s) => {
                return ExitCode::from(s.code().and_then(|c| u8::try_from(c).ok()).unwrap_or(1));
            }
            Err(e) => {
                eprintln!("xtask: could not run cargo: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}

/// The workspace root: the parent of this crate's manifest directory.
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// The installed Chromium, if any.
fn chromium() -> Option<&'static str> {
    CHROMIUM.into_iter().find(|p| Path::new(p).exists())
}

/// Chromium is there, or is installed now, or the error says how to install it.
fn ensure_chromium() -> Result<(), String> {
    if let Some(path) = chromium() {
        println!("xtask: Chromium found at {path}");
        return Ok(());
    }
    let how = "install Debian's `chromium` package (as root: `apt-get update && apt-get install -y \
               chromium`), then run `cargo xtask test` again";
    if !is_root() {
        return Err(format!(
            "Chromium is missing and the browser test needs it; not root, so not installing it: {how}"
        ));
    }
    if !Path::new("/usr/bin/apt-get").exists() {
        return Err(format!(
            "Chromium is missing and this machine has no apt-get: {how}, or your system's \
             equivalent, providing /usr/bin/chromium"
        ));
    }
    println!("xtask: Chromium is missing; installing Debian's `chromium` package");
    for args in [
        &["update", "-q"][..],
        &["install", "-y", "-q", "chromium"][..],
    ] {
        let status = Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .map_err(|e| format!("could not run apt-get: {e}"))?;
        if !status.success() {
            return Err(format!(
                "`apt-get {}` failed ({status}): {how}",
                args.join(" ")
            ));
        }
    }
    chromium()
        .map(|path| println!("xtask: Chromium installed at {path}"))
        .ok_or_else(|| {
            format!("apt-get installed `chromium` but /usr/bin/chromium is missing: {how}")
        })
}

/// Whether this process runs as root (effective user id 0, from `/proc/self/status`).
fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Uid:"))
                .and_then(|ids| ids.split_whitespace().nth(1).map(|e| e == "0"))
        })
        .unwrap_or(false)
}
