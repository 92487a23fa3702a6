//! `mbody serve FILE` as a user runs it: the built binary on a copy of the pendulum's file, its
//! page in headless Chromium. A parameter edited in the file shows its new frequency on the
//! page (against the closed form ω² = g l / (r_g² + l²)); a syntax error shows up located
//! (file:line:column, the line, the caret, the message) with the last good results kept; its
//! fix clears it; the page reports no error on its console. The child process is killed on
//! every path, a failed assertion included.

// The page tests' support modules, shared with the facade's tests (each uses a part).
#[allow(dead_code)]
#[path = "../../tests/browser/mod.rs"]
mod browser;
#[path = "../../tests/zoo_support/mod.rs"]
mod zoo_support;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use browser::Browser;
use browser::shown::assert_shows;
use browser::tables::rows;
use serde_json::Value;

const WAIT: Duration = Duration::from_secs(30);

const PENDULUM: &str = include_str!("../../models/pendulum.mbd");

/// A running `mbody serve`, killed when dropped.
struct Served {
    child: Child,
    /// `http://127.0.0.1:PORT/`, as the command printed it.
    url: String,
}

impl Served {
    /// Starts `mbody serve --port 0 FILE` and reads the address it prints.
    fn start(file: &Path) -> Served {
        let child = Command::new(env!("CARGO_BIN_EXE_mbody"))
            .args(["serve", "--port", "0"])
            .arg(file)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("starts mbody serve");
        let mut served = Served {
            child,
            url: String::new(),
        };
        let stdout = served.child.stdout.take().expect("its standard output");
        let mut line = String::new();
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("reads the first line");
        let start = line
            .find("http://")
            .unwrap_or_else(|| panic!("an address: {line:?}"));
        let end = start
            + line[start..]
                .find("/,")
                .expect("the address ends with `/,`")
            + 1;
        served.url = line[start..end].to_string();
        assert!(
            line.contains(&format!("following {}", file.display())),
            "{line}"
        );
        served
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Writes `text` to `path` as an editor saving by rename does.
fn save(path: &Path, text: &str) {
    let tmp = path.with_extension("mbd.tmp");
    std::fs::write(&tmp, text).expect("writes the new text");
    std::fs::rename(&tmp, path).expect("moves it over the model file");
}

fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbody-cli-serve-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The shown frequency (Hz) of the one mode.
fn shown_frequency(b: &mut Browser) -> String {
    let rows = rows(b, "#modes");
    assert_eq!(rows.len(), 1, "one mode: {rows:?}");
    rows[0][1].clone()
}

/// The pendulum's frequency, Hz, with `l` and the file's other values.
fn frequency(l: f64) -> f64 {
    let (r_g, g) = (0.2, 9.81);
    (g * l / (r_g * r_g + l * l)).sqrt() / (2.0 * std::f64::consts::PI)
}

#[test]
fn the_served_page_follows_edits_of_the_file() {
    let dir = scratch();
    let path = dir.join("pendulum.mbd");
    std::fs::write(&path, PENDULUM).unwrap();
    let served = Served::start(&path);
    let mut b = Browser::start(&dir, 1200, 900);
    b.open(&served.url);
    b.wait_for(
        "Number(document.body.dataset.computed || 0) > 0",
        "the first results",
        WAIT,
    );
    assert_shows(
        "f at l = 0.5",
        &shown_frequency(&mut b),
        frequency(0.5),
        0.0,
        3,
    );

    // A parameter edited in the file: the form and the modes follow.
    let edited = PENDULUM.replace("param l = 0.5 m", "param l = 0.6 m");
    assert_ne!(edited, PENDULUM);
    save(&path, &edited);
    b.wait_for(
        "document.getElementById('f-l').dataset.default === '0.6'",
        "the edited parameter in the form",
        WAIT,
    );
    let f = frequency(0.6);
    b.wait_for(
        &format!(
            "(() => {{ const r = document.querySelector('#modes tbody tr'); \
             return r !== null && Math.abs(Number(r.cells[1].textContent) - {f}) < 1e-3; }})()"
        ),
        "the recomputed frequency",
        WAIT,
    );
    assert_shows("f at l = 0.6", &shown_frequency(&mut b), f, 0.0, 3);

    // A syntax error: shown located, the last good results kept.
    let broken = edited.replace("param m = 3 kg", "param m = = 3 kg");
    let line = broken.lines().position(|l| l.contains("= = 3 kg")).unwrap() + 1;
    let column = broken
        .lines()
        .nth(line - 1)
        .unwrap()
        .find("= 3 kg")
        .unwrap()
        + 1;
    save(&path, &broken);
    b.wait_for(
        "document.body.dataset.diagnostics === '1'",
        "the errors on the page",
        WAIT,
    );
    assert_eq!(
        b.eval("document.getElementById('diagnostics-section').hidden"),
        false
    );
    let location = b.eval("document.querySelector('#diagnostics .location').textContent");
    assert_eq!(
        location,
        Value::from(format!("{}:{line}:{column}", path.display()))
    );
    let shown = b.eval("document.querySelector('#diagnostics pre').textContent");
    let shown = shown.as_str().unwrap().to_string();
    let line_text = shown
        .lines()
        .find(|l| l.contains("param m = = 3 kg"))
        .unwrap_or_else(|| panic!("the line: {shown}"));
    let caret = shown
        .lines()
        .find(|l| l.trim_end().ends_with('^'))
        .unwrap_or_else(|| panic!("a caret: {shown}"));
    let gutter = line_text.find("param").unwrap();
    assert_eq!(caret.find('^').unwrap() - gutter + 1, column, "{shown}");
    let message = b.eval("document.querySelector('#diagnostics p').textContent");
    let message = message.as_str().unwrap();
    assert!(
        message.len() > location.as_str().unwrap().len() + 2,
        "a message: {message}"
    );
    assert_shows("the last good f", &shown_frequency(&mut b), f, 0.0, 3);

    // The fix clears the errors.
    save(&path, &edited);
    b.wait_for(
        "document.body.dataset.diagnostics === '0'",
        "the errors cleared",
        WAIT,
    );
    assert_eq!(
        b.eval("document.getElementById('diagnostics-section').hidden"),
        true
    );
    assert_shows("f after the fix", &shown_frequency(&mut b), f, 0.0, 3);

    let errors = b.take_console_errors();
    assert!(errors.is_empty(), "the page reported errors: {errors:#?}");
    drop(b);
    drop(served);
    // Best effort: Chromium's helper processes may still be writing their profile under `dir`
    // as it goes (a leftover stays in the system's temporary directory).
    let _ = std::fs::remove_dir_all(&dir);
}
