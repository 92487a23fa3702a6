//! The live page in headless Chromium while its model file is edited: a changed default shows
//! up in the form and in the recomputed results, a typed value stays across the reload, a
//! syntax error shows up located (file:line:column, the line, the caret, the message) with the
//! last good results kept, a fix clears it, and the page reports no error on its console.

// The support modules are shared with other tests, each of which uses a part.
#[allow(dead_code)]
mod browser;
#[allow(dead_code)]
mod live_support;
mod zoo_support;

use std::time::Duration;

use browser::Browser;
use live_support::{Live, save, scratch_dir};
use mbody::serve::ServeOptions;
use mbody::study::StudyOptions;
use serde_json::Value;

const WAIT: Duration = Duration::from_secs(30);

const PENDULUM: &str = include_str!("../models/pendulum.mbd");

/// The number of good recomputations so far.
fn computed(b: &mut Browser) -> u64 {
    b.eval("Number(document.body.dataset.computed || 0)")
        .as_u64()
        .unwrap_or(0)
}

/// The equilibrium table's `reference` cell of the coordinate `th`.
fn shown_reference(b: &mut Browser) -> f64 {
    let text = b.eval(
        "(() => { const r = [...document.querySelectorAll('#equilibrium tbody tr')]\
         .find((tr) => tr.cells[0].textContent === 'th'); return r ? r.cells[3].textContent : ''; })()",
    );
    text.as_str()
        .and_then(|t| t.parse().ok())
        .unwrap_or(f64::NAN)
}

#[test]
fn the_page_follows_edits_of_its_model_file() {
    let dir = scratch_dir("live-browser");
    let path = dir.join("pendulum.mbd");
    std::fs::write(&path, PENDULUM).unwrap();
    let mut options = ServeOptions::new(StudyOptions::default());
    options.poll = Duration::from_millis(50);
    let live = Live::start(&path, options);
    let mut b = Browser::start(&dir, 1200, 900);
    b.open(&format!("http://{}/", live.addr));
    b.wait_for(
        "Number(document.body.dataset.computed || 0) > 0",
        "the first results",
        WAIT,
    );
    assert_eq!(shown_reference(&mut b), 0.3);
    // A typed value of a parameter that stays in the file.
    b.eval(
        "(() => { const i = document.getElementById('f-g'); i.value = '9.5'; \
         i.dispatchEvent(new Event('change', {bubbles: true})); return true; })()",
    );
    let before = computed(&mut b);
    b.wait_for(
        &format!("Number(document.body.dataset.computed || 0) > {before}"),
        "the recomputation of the typed value",
        WAIT,
    );

    // A changed default in the file: the form shows it, the results follow.
    let before = computed(&mut b);
    let edited = PENDULUM
        .replace("param m = 3 kg", "param m = 4.5 kg")
        .replace("coord th = 0.3 rad", "coord th = 0.25 rad");
    save(&path, &edited);
    b.wait_for(
        "document.body.dataset.version === '1'",
        "the new model",
        WAIT,
    );
    b.wait_for(
        &format!("Number(document.body.dataset.computed || 0) > {before}"),
        "the recomputation of the new model",
        WAIT,
    );
    assert_eq!(b.eval("document.getElementById('f-m').value"), "4.5");
    assert_eq!(
        b.eval("document.getElementById('f-m').dataset.default"),
        "4.5"
    );
    assert_eq!(
        b.eval("document.getElementById('f-g').value"),
        "9.5",
        "the typed value stays"
    );
    assert_eq!(shown_reference(&mut b), 0.25);

    // A syntax error: shown located; the last good results stay.
    let broken = edited.replace("param l = 0.5 m", "param l = = 0.5 m");
    let line = broken.lines().position(|l| l.contains("= = 0.5")).unwrap() + 1;
    let column = broken.lines().nth(line - 1).unwrap().find("= 0.5").unwrap() + 1;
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
    let shown = shown.as_str().unwrap();
    assert!(shown.contains("param l = = 0.5 m"), "the line: {shown}");
    let caret = shown
        .lines()
        .find(|l| l.trim_end().ends_with('^'))
        .unwrap_or_else(|| panic!("a caret: {shown}"));
    let line_text = shown
        .lines()
        .find(|l| l.contains("param l = = 0.5 m"))
        .unwrap();
    let gutter = line_text.find("param").unwrap();
    assert_eq!(caret.find('^').unwrap() - gutter + 1, column, "{shown}");
    let message = b.eval("document.querySelector('#diagnostics p').textContent");
    assert!(message.as_str().unwrap().len() > location.as_str().unwrap().len() + 2);
    assert_eq!(shown_reference(&mut b), 0.25, "the last good results stay");

    // The fix clears the errors.
    save(&path, &edited.replace("param l = 0.5 m", "param l = 0.6 m"));
    b.wait_for(
        "document.body.dataset.diagnostics === '0'",
        "the errors cleared",
        WAIT,
    );
    b.wait_for(
        "document.body.dataset.version === '2'",
        "the fixed model",
        WAIT,
    );
    assert_eq!(
        b.eval("document.getElementById('diagnostics-section').hidden"),
        true
    );
    b.wait_for(
        "document.getElementById('f-l').dataset.default === '0.6'",
        "the fixed model's form",
        WAIT,
    );

    let errors = b.take_console_errors();
    assert!(errors.is_empty(), "the page reported errors: {errors:#?}");
    drop(b);
    live.stop();
    // Best effort: Chromium's helper processes may still be writing their profile under `dir`
    // as it goes (a leftover stays in the system's temporary directory).
    let _ = std::fs::remove_dir_all(&dir);
}
