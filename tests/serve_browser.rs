//! The explorer page in a real browser: headless Chromium (Debian's `chromium`, started here)
//! loads the mud bike's page, recomputes after a change of the suspension stiffness, plays a
//! mode animation, shows the real step responses with the nonlinear run's warnings and the ride
//! comfort table, shows errors next to bad values while the page keeps
//! working, and saves a screenshot; then the same server code serves a second model (the
//! compound pendulum of the closed-form tests).
//!
//! Chromium missing is a failure with a message that says how to install it, never a skip.

mod browser;
mod serve_support;

use std::path::PathBuf;
use std::time::Duration;

use browser::Browser;
use mbody::core::{Model, RoadClass, SampleGrid, Weighting};
use mbody::serve::ServeOptions;
use mbody::study::{ComfortStudy, StepOptions, StudyOptions, steps};
use serde_json::Value;
use serve_support::start;

mbody::model!("models/mudbike.mbd");

mbody::model!("models/pendulum.mbd");

const WAIT: Duration = Duration::from_secs(30);

/// Sets the form field `name` to `value` as a user would (input, then change).
fn set_field(b: &mut Browser, name: &str, value: &str) {
    b.eval(&format!(
        "(() => {{ const i = document.getElementById('f-' + {n}); i.focus(); i.value = {v}; \
         i.dispatchEvent(new Event('input', {{bubbles: true}})); \
         i.dispatchEvent(new Event('change', {{bubbles: true}})); return true; }})()",
        n = Value::from(name),
        v = Value::from(value)
    ));
}

/// The request number of the last good recomputation (0 before the first).
fn computed(b: &mut Browser) -> u64 {
    b.eval("Number(document.body.dataset.computed || 0)")
        .as_u64()
        .unwrap_or(0)
}

/// The request number of the last rejected recomputation (0 before the first).
fn failures(b: &mut Browser) -> u64 {
    b.eval("Number(document.body.dataset.failed || 0)")
        .as_u64()
        .unwrap_or(0)
}

/// Waits for a good recomputation after request number `before`.
fn wait_computed(b: &mut Browser, before: u64) {
    b.wait_for(
        &format!("Number(document.body.dataset.computed || 0) > {before}"),
        "a recomputation",
        WAIT,
    );
}

/// Waits for a rejected recomputation after request number `before`.
fn wait_failed(b: &mut Browser, before: u64) {
    b.wait_for(
        &format!("Number(document.body.dataset.failed || 0) > {before}"),
        "a rejected recomputation",
        WAIT,
    );
}

/// The f (Hz) cell of the mode whose strain energy is mostly in `coordinate`.
fn frequency_of_mode_in(b: &mut Browser, coordinate: &str) -> f64 {
    let text = b.eval(&format!(
        "(() => {{ const r = [...document.querySelectorAll('#modes tbody tr')]\
         .find(tr => tr.dataset.energy === {c}); return r ? r.children[1].textContent : null; }})()",
        c = Value::from(coordinate)
    ));
    text.as_str()
        .and_then(|t| t.trim().parse().ok())
        .unwrap_or_else(|| panic!("no mode row is dominated by `{coordinate}`: {text}"))
}

/// Whether the first moving element of the shown mode picture is at a different place 400 ms
/// later (the animation plays), and how many moving elements carry frames.
fn animation_moves(b: &mut Browser) -> (bool, u64) {
    let v = b.eval(
        "(async () => { const svg = document.querySelector('#animation svg.mode-animation'); \
         if (!svg) return [false, 0]; \
         const moving = [...svg.querySelectorAll('g.moving > *')]; \
         const at = () => moving.map(e => e.getAttribute('points') || \
           e.getAttribute('cx') + ',' + e.getAttribute('cy')).join(' '); \
         const a = at(); await new Promise(r => setTimeout(r, 400)); const c = at(); \
         const framed = moving.filter(e => e.hasAttribute('data-points') || \
           e.hasAttribute('data-cx')).length; \
         return [a !== c, framed]; })()",
    );
    (v[0] == true, v[1].as_u64().unwrap_or(0))
}

fn out_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("serve_browser")
}

#[test]
fn page_in_chromium() {
    // The real step responses (the study's page hook), on a short grid for the unoptimized
    // test build.
    let mudbike = StudyOptions {
        pinned: vec!["th_tF".into()],
        wheelbase_points: Some(("front_tire".into(), "rear_tire".into())),
        speeds: vec![1.0, 5.0, 10.0],
        step_height: 0.1,
        step: StepOptions {
            grid: SampleGrid {
                t_end: 0.5,
                dt: 1e-3,
            },
            settling_horizon: 1.0,
            tire_radius: Some("r_tire".into()),
            ..StepOptions::default()
        },
        comfort: Some(ComfortStudy::new(
            "rider",
            &[RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D],
            Weighting::Wk,
        )),
    };
    let server = start(
        &MudBike,
        ServeOptions::new(mudbike),
        Some(steps::full_page_hook::<MudBike>),
    );
    let addr = server.addr;
    let dir = out_dir();
    let mut b = Browser::start(&dir, 1400, 2000);
    b.open(&format!("http://{addr}/"));
    wait_computed(&mut b, 0);

    // The form is the model's metadata: every parameter, with its default and doc.
    for p in MudBike.info().params {
        let v = b.eval(&format!(
            "(() => {{ const i = document.getElementById('f-{}'); \
             return i ? [i.value, i.closest('.field').textContent] : null; }})()",
            p.name
        ));
        assert_eq!(
            v[0].as_str(),
            Some(p.default.to_string().as_str()),
            "{}",
            p.name
        );
        assert!(
            v[1].as_str().is_some_and(|t| t.contains(p.doc)),
            "{} shows its doc",
            p.name
        );
    }
    let status = b.eval("document.getElementById('status').textContent");
    assert!(
        status
            .as_str()
            .is_some_and(|s| s.contains("ms of server time")),
        "{status}"
    );
    assert_eq!(
        b.eval("document.getElementById('verdict').textContent"),
        "Stable"
    );

    // The ride comfort: a_w and the unweighted RMS, one row per speed, read on the ISO scale.
    let rows = b.eval("document.querySelectorAll('#comfort table tbody tr').length");
    assert_eq!(rows.as_u64(), Some(6), "two comfort tables of three speeds");
    let comfort = b.eval("document.getElementById('comfort').textContent");
    assert!(
        comfort
            .as_str()
            .is_some_and(|t| t.contains("class B") && t.contains("ISO 2631-1 Annex C")),
        "{comfort}"
    );

    // A mode animation plays, and the step plots are drawn (one per speed).
    let (moves, animates) = animation_moves(&mut b);
    assert!(animates > 0, "the mode picture has animated elements");
    assert!(moves, "the animation plays: the bike moves");
    let plots = b.eval("document.querySelectorAll('#steps .step-plot svg polyline').length");
    assert!(plots.as_u64().unwrap_or(0) >= 3, "step plots: {plots}");
    let steps_text = b.eval("document.getElementById('steps').textContent");
    assert!(
        steps_text
            .as_str()
            .is_some_and(|t| t.contains("OUTSIDE its range of validity") && t.contains("lifts off")),
        "the nonlinear run's warnings are next to the plots: {steps_text}"
    );

    // Stiffer suspension: the suspension mode's frequency rises, about as √2 for twice the
    // stiffness (its strain energy is almost all in the suspension).
    let f0 = frequency_of_mode_in(&mut b, "s");
    let n = computed(&mut b);
    set_field(&mut b, "k_sus", "2e5");
    wait_computed(&mut b, n);
    let f1 = frequency_of_mode_in(&mut b, "s");
    let ratio = f1 / f0;
    assert!(
        ratio > 1.25 && ratio < 1.45,
        "suspension mode {f0} Hz -> {f1} Hz for twice k_sus (ratio {ratio})"
    );
    // Picking that mode animates it.
    let number = b.eval(
        "(() => { const r = [...document.querySelectorAll('#modes tbody tr')]\
         .find(tr => tr.dataset.energy === 's'); r.click(); return r.children[0].textContent; })()",
    );
    let title = b.eval("document.querySelector('#animation svg text').textContent");
    assert!(
        title
            .as_str()
            .zip(number.as_str())
            .is_some_and(|(t, n)| t.starts_with(&format!("mode {n}:"))),
        "the animation shows the picked mode {number}: {title}"
    );
    assert!(animation_moves(&mut b).0, "the picked mode plays");

    // Bad values: the error is next to the field, the last good results stay.
    let before = failures(&mut b);
    set_field(&mut b, "m_b", "-70");
    wait_failed(&mut b, before);
    let e = b.eval("document.getElementById('e-m_b').textContent");
    assert!(
        e.as_str()
            .is_some_and(|t| t.contains("mass must be positive")),
        "{e}"
    );
    assert_eq!(
        b.eval("document.getElementById('f-m_b').classList.contains('invalid')"),
        true
    );
    assert_eq!(
        frequency_of_mode_in(&mut b, "s"),
        f1,
        "last good results stay"
    );
    let before = failures(&mut b);
    set_field(&mut b, "k_sus", "stiff");
    wait_failed(&mut b, before);
    let e = b.eval("document.getElementById('e-k_sus').textContent");
    assert!(
        e.as_str().is_some_and(|t| t.contains("not a number")),
        "{e}"
    );
    b.screenshot(&dir.join("mudbike_errors.png"));

    // The page keeps working: fix the values, and it recomputes with no error left.
    let n = computed(&mut b);
    set_field(&mut b, "m_b", "70");
    set_field(&mut b, "k_sus", "2e5");
    wait_computed(&mut b, n);
    let errors =
        b.eval("[...document.querySelectorAll('.error')].map(e => e.textContent).join('')");
    assert_eq!(errors, "", "no error left");
    assert!((frequency_of_mode_in(&mut b, "s") - f1).abs() < 1e-9);
    // Reset brings the defaults back.
    let n = computed(&mut b);
    b.eval("document.getElementById('reset').click()");
    wait_computed(&mut b, n);
    assert_eq!(b.eval("document.getElementById('f-k_sus').value"), "100000");
    assert!((frequency_of_mode_in(&mut b, "s") - f0).abs() < 1e-9);
    b.screenshot(&dir.join("mudbike.png"));
    server.stop();

    // A second model, served by the same code with one line: its own form and results.
    let none = StudyOptions {
        pinned: Vec::new(),
        wheelbase_points: None,
        speeds: Vec::new(),
        step_height: 0.0,
        ..StudyOptions::default()
    };
    let server = start(&Pendulum, ServeOptions::new(none), None);
    let addr = server.addr;
    b.open(&format!("http://{addr}/"));
    wait_computed(&mut b, 0);
    assert_eq!(
        b.eval("document.querySelector('h1').textContent"),
        "Pendulum"
    );
    let fields = b.eval("[...document.querySelectorAll('#parameters input')].map(i => i.name)");
    assert_eq!(fields, serde_json::json!(["m", "r_g", "l", "g"]));
    // f = √(g l / (r_g² + l²)) / 2π.
    let expected = (9.81_f64 * 0.5 / (0.04 + 0.25)).sqrt() / (2.0 * std::f64::consts::PI);
    let f = frequency_of_mode_in(&mut b, "th");
    assert!((f - expected).abs() < 1e-4, "{f} vs {expected}");
    assert!(animation_moves(&mut b).0, "the pendulum swings");
    let steps = b.eval("document.getElementById('steps').textContent");
    assert!(
        steps.as_str().is_some_and(|t| t.contains("no inputs")),
        "{steps}"
    );
    b.screenshot(&dir.join("pendulum.png"));
    server.stop();
}
