//! The explorer page in a real browser: headless Chromium (Debian's `chromium`, started here)
//! loads a model's page, and every number of its equilibrium, modes and comfort tables is read
//! back from the DOM and compared with the JSON of `study::run` for the same parameters and
//! with references derived without mbody's analyses (browser/tables.rs says how many digits
//! the page shows and how a cell is compared): the mud bike's spec tables (specs/mudbike.md),
//! closed forms of the quarter car, the pendulum and the inverted cart pendulum, and the
//! eigenvalues, modal damping ratios and ride comfort computed in browser/references.rs.
//!
//! The mud bike's session also recomputes after a change of the suspension stiffness, plays a
//! mode animation, shows the real step responses with the nonlinear run's warnings, shows
//! errors next to bad values while the page keeps working, and saves a screenshot. The page's
//! number formatting is checked on a table of inputs, and the unstable inverted cart pendulum
//! is shown as unstable, with its divergent direction and without steady results. Every page
//! session ends with no uncaught exception and no console error (the `422` answers to the bad
//! values that the test types are the only failed loads, and are counted).
//!
//! Chromium missing is a failure with a message that says how to install it, never a skip.

mod browser;
mod serve_support;
mod zoo_support;

use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::Duration;

use browser::Browser;
use browser::references::{
    LinearModel, comfort_references, first_order_poles, modal_zetas, printed,
};
use browser::shown::{assert_shows, parse};
use browser::tables::{
    REFERENCE_DIGITS, References, check_comfort, check_equilibrium, check_modes,
};
use mbody::core::{Complex, Linearization, Model, Parameters, RoadClass, SampleGrid, Weighting};
use mbody::serve::ServeOptions;
use mbody::study::{ComfortStudy, StepOptions, StudyOptions, run};
use nalgebra::{DMatrix, dmatrix};
use serde_json::Value;
use serve_support::start;
use zoo_support::closed_form_2x2;

mbody::model!("models/mudbike.mbd");

mbody::model!("models/pendulum.mbd");

mbody::model!("models/quarter_car.mbd");

mbody::model!("models/cart_pendulum_inverted.mbd");

const WAIT: Duration = Duration::from_secs(30);

/// The absolute accuracy of an equilibrium coordinate that is zero by symmetry: the
/// Newton–Raphson residual is below 1e-10 and every stiffness along such a coordinate in these
/// models is above 1 in magnitude (N/m, N m/rad), so the solution is within 1e-10 of zero.
const ZERO_BY_SYMMETRY: f64 = 1e-10;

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

/// Asserts that the page reported no uncaught exception and no console error since the last
/// check, and that its only failed loads are `rejected` answers `422` of `/api/compute` (the
/// bad values the test typed).
fn assert_console_clean(b: &mut Browser, rejected: usize) {
    let (refused, other): (Vec<_>, Vec<_>) = b.take_console_errors().into_iter().partition(|e| {
        e.source == "network" && e.url.ends_with("/api/compute") && e.text.contains("422")
    });
    assert!(other.is_empty(), "the page reported errors: {other:#?}");
    assert_eq!(
        refused.len(),
        rejected,
        "refused computations: {refused:#?}"
    );
}

fn out_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("serve_browser")
}

/// The study options of the mud bike's page: the real step responses (the study's page hook)
/// on a short grid for the unoptimized test build, and the comfort of the rider.
fn mudbike_options() -> StudyOptions {
    StudyOptions {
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
        kinematics: None,
        comfort: Some(ComfortStudy::new(
            "rider",
            &[RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D],
            Weighting::Wk,
        )),
    }
}

/// The mud bike's references: the equilibrium and undamped frequencies of
/// specs/mudbike.md as printed there (th_F, th_tF: zero, the rims do not turn and
/// th_tF is pinned), and the modal damping ratios and poles solved here from the linearization
/// at the study's equilibrium (its `M`, `K`, `C` are checked against finite differences and the
/// spec's stiffness eigenvalues in tests/mudbike.rs). For the comfort: that linearization with
/// the rider's height row by central differences of the model's point positions and the
/// wheelbase from the tire centres' positions.
fn mudbike_references(p: &MudBikeParams, options: &StudyOptions) -> (References, LinearModel) {
    let eq = run(
        &MudBike,
        p,
        &StudyOptions {
            comfort: None,
            ..options.clone()
        },
    )
    .expect("the mud bike's study")
    .equilibrium;
    let lin = Linearization::at_equilibrium(&MudBike, p, &eq).expect("linearizes");
    let spec = |t: &str| printed(t);
    let th_b = spec("-3.399378");
    let equilibrium = vec![
        ("x_f", spec("0.434572")),
        ("y_f", spec("0.457254")),
        ("th_f", spec("0.0644581")),
        ("s", spec("0.495762")),
        ("beta", spec("0.538483")),
        ("th_F", (0.0, ZERO_BY_SYMMETRY)),
        ("th_B", th_b),
        ("th_tF", (0.0, 0.0)),
        ("th_tB", th_b),
        ("y_tF", spec("0.244049")),
        ("y_tB", spec("0.244574")),
    ]
    .into_iter()
    .map(|(n, (v, h))| (n.to_string(), v, h))
    .collect();
    let f_spec = [
        "0", "2.99839", "4.14311", "14.2357", "15.7985", "19.8411", "32.2352", "32.5619",
        "41.2063", "72.0986", "77.9561",
    ];
    let modes = f_spec
        .iter()
        .map(|t| {
            let (f, h) = spec(t);
            ((2.0 * PI * f).powi(2), h)
        })
        .collect();
    let zetas = modal_zetas(&lin.mass, &lin.stiffness, &lin.damping);
    let j_y = (0..eq.q.len())
        .map(|i| {
            let h = 1e-6;
            let at = |d: f64| {
                let mut q = eq.q.clone();
                q[i] += d;
                zoo_support::point(&MudBike, p, &q, "rider")[1]
            };
            (at(h) - at(-h)) / (2.0 * h)
        })
        .collect();
    let x = |name| zoo_support::point(&MudBike, p, &eq.q, name)[0];
    let comfort = LinearModel {
        m: lin.mass.clone(),
        k: lin.stiffness.clone(),
        c: lin.damping.clone(),
        b_u: lin.b_u.clone(),
        b_ud: lin.b_ud.clone(),
        j_y,
        behind: vec![0.0, (x("rear_tire") - x("front_tire")).abs()],
    };
    let references = References {
        equilibrium,
        modes,
        modal_zeta: zetas.iter().map(|z| z.1).collect(),
        poles: first_order_poles(&lin.mass, &lin.stiffness, &lin.damping),
    };
    (references, comfort)
}

#[test]
fn mudbike_page_in_chromium() {
    let options = mudbike_options();
    let mut serve = ServeOptions::new(options.clone());
    serve.nonlinear = true;
    let server = start(&MudBike, serve, None);
    let addr = server.addr;
    let dir = out_dir().join("mudbike");
    let mut b = Browser::start(&dir, 1400, 2000);
    b.open(&format!("http://{addr}/"));
    wait_computed(&mut b, 0);

    // The form is the model's metadata: every parameter, with its default and doc.
    for p in &MudBike.info().params {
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
            v[1].as_str().is_some_and(|t| t.contains(p.doc.as_str())),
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

    // Every number of the equilibrium, modes and comfort tables, against the study's JSON for
    // the same parameters and the independent references.
    let p = MudBikeParams::default();
    let json = run(&MudBike, &p, &options)
        .expect("the mud bike's study")
        .to_json();
    let (references, comfort) = mudbike_references(&p, &options);
    check_equilibrium(&mut b, &json, MudBike.info(), &references);
    check_modes(&mut b, &json, &references);
    check_comfort(
        &mut b,
        &json,
        &options,
        Some(&comfort_references(&comfort, &options.speeds)),
    );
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

    // Stiffer suspension: the suspension mode's frequency rises to that of the stiffer model's
    // generalized eigenproblem solved here, and every cell of the equilibrium and modes tables
    // is the study's for the new value.
    let f0 = frequency_of_mode_in(&mut b, "s");
    let n = computed(&mut b);
    set_field(&mut b, "k_sus", "2e5");
    wait_computed(&mut b, n);
    let f1 = frequency_of_mode_in(&mut b, "s");
    let mut stiff = p.clone();
    stiff.set("k_sus", 2e5).expect("a parameter");
    let plain = StudyOptions {
        comfort: None,
        ..options.clone()
    };
    // The equilibrium is the study's (the spec has none for this value); the modal ζ and poles
    // are solved here from its linearization.
    let study = run(&MudBike, &stiff, &plain).expect("the stiffer study");
    let lin = &study.linearization;
    let zetas = modal_zetas(&lin.mass, &lin.stiffness, &lin.damping);
    let reference = zetas
        .iter()
        .map(|z| z.0.max(0.0).sqrt() / (2.0 * PI))
        .min_by(|a, b| (a - f1).abs().total_cmp(&(b - f1).abs()))
        .expect("a mode");
    // The page shows 5 significant digits: half a unit of the last.
    assert!(
        f1 > f0 && (f1 - reference).abs() <= 5e-5 * reference,
        "suspension mode {f0} Hz -> {f1} Hz for twice k_sus; solved here: {reference} Hz"
    );
    let stiff_references = References {
        equilibrium: MudBike
            .info()
            .coordinates
            .iter()
            .zip(&study.equilibrium.q)
            .map(|(c, &q)| (c.name.clone(), q, 0.0))
            .collect(),
        modes: zetas
            .iter()
            .map(|z| (z.0, 1e-9 * z.0.abs().sqrt() / (2.0 * PI)))
            .collect(),
        modal_zeta: zetas.iter().map(|z| z.1).collect(),
        poles: first_order_poles(&lin.mass, &lin.stiffness, &lin.damping),
    };
    let stiff_json = study.to_json();
    check_equilibrium(&mut b, &stiff_json, MudBike.info(), &stiff_references);
    check_modes(&mut b, &stiff_json, &stiff_references);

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
    assert_console_clean(&mut b, 0);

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
    assert_console_clean(&mut b, 2);

    // The page keeps working: fix the values, and it recomputes with no error left.
    let n = computed(&mut b);
    set_field(&mut b, "m_b", "70");
    set_field(&mut b, "k_sus", "2e5");
    wait_computed(&mut b, n);
    let errors =
        b.eval("[...document.querySelectorAll('.error')].map(e => e.textContent).join('')");
    assert_eq!(errors, "", "no error left");
    assert!((frequency_of_mode_in(&mut b, "s") - f1).abs() < 1e-9);
    // Reset brings the defaults back, and with them the default study's numbers.
    let n = computed(&mut b);
    b.eval("document.getElementById('reset').click()");
    wait_computed(&mut b, n);
    assert_eq!(b.eval("document.getElementById('f-k_sus').value"), "100000");
    assert!((frequency_of_mode_in(&mut b, "s") - f0).abs() < 1e-9);
    check_modes(&mut b, &json, &references);
    b.screenshot(&dir.join("mudbike.png"));
    assert_console_clean(&mut b, 0);
    server.stop();
}

/// The quarter car's `M`, `K`, `C` by hand (tests/zoo_quarter_car.rs derives them).
fn quarter_car_matrices(p: &QuarterCarParams) -> [DMatrix<f64>; 3] {
    [
        dmatrix![p.m_s, 0.0; 0.0, p.m_u],
        dmatrix![p.k_s, -p.k_s; -p.k_s, p.k_s + p.k_t],
        dmatrix![p.c_s, -p.c_s; -p.c_s, p.c_s + p.c_t],
    ]
}

#[test]
fn quarter_car_page_in_chromium() {
    let options = StudyOptions {
        speeds: vec![5.0, 20.0],
        step_height: 0.05,
        comfort: Some(ComfortStudy::new(
            "chassis",
            &[RoadClass::A, RoadClass::B],
            Weighting::Wk,
        )),
        ..StudyOptions::default()
    };
    let server = start(&QuarterCar, ServeOptions::new(options.clone()), None);
    let mut b = Browser::start(&out_dir().join("quarter_car"), 1400, 2000);
    b.open(&format!("http://{}/", server.addr));
    wait_computed(&mut b, 0);
    assert_eq!(
        b.eval("document.getElementById('verdict').textContent"),
        "Stable"
    );

    let p = QuarterCarParams::default();
    let json = run(&QuarterCar, &p, &options)
        .expect("the quarter car's study")
        .to_json();
    let [m, k, c] = quarter_car_matrices(&p);
    let z_u = p.r - (p.m_s + p.m_u) * p.g / p.k_t;
    let z_s = z_u + p.L_s - p.m_s * p.g / p.k_s;
    let (omega2, shapes) = closed_form_2x2(&m, &k);
    let modal_zeta = (0..2)
        .map(|r| {
            let x = shapes.column(r);
            Some((x.transpose() * &c * x)[0] / (2.0 * omega2[r].sqrt()))
        })
        .collect();
    let references = References {
        equilibrium: vec![("z_s".into(), z_s, 0.0), ("z_u".into(), z_u, 0.0)],
        modes: omega2.iter().map(|&w2| (w2, 0.0)).collect(),
        modal_zeta,
        poles: first_order_poles(&m, &k, &c),
    };
    // The body's height is z_s itself; the road acts through the tire's spring and damper.
    let by_hand = LinearModel {
        m: m.clone(),
        k: k.clone(),
        c: c.clone(),
        b_u: dmatrix![0.0; p.k_t],
        b_ud: dmatrix![0.0; p.c_t],
        j_y: vec![1.0, 0.0],
        behind: vec![0.0],
    };
    check_equilibrium(&mut b, &json, QuarterCar.info(), &references);
    check_modes(&mut b, &json, &references);
    check_comfort(
        &mut b,
        &json,
        &options,
        Some(&comfort_references(&by_hand, &options.speeds)),
    );
    b.screenshot(&out_dir().join("quarter_car.png"));

    // Gravity upwards: the tire would have to pull the wheel down, so the page says the car is
    // not on the ground rather than "stable".
    let n = computed(&mut b);
    set_field(&mut b, "g", "-9.81");
    wait_computed(&mut b, n);
    assert_eq!(
        b.eval("document.getElementById('verdict').textContent"),
        "NOT RESTING ON THE GROUND"
    );
    assert_console_clean(&mut b, 0);
    server.stop();
}

#[test]
fn pendulum_page_in_chromium() {
    // A second model, served by the same code with one line: its own form and results.
    let none = StudyOptions::default();
    let server = start(&Pendulum, ServeOptions::new(none.clone()), None);
    let mut b = Browser::start(&out_dir().join("pendulum"), 1400, 2000);
    b.open(&format!("http://{}/", server.addr));
    wait_computed(&mut b, 0);
    assert_eq!(
        b.eval("document.querySelector('h1').textContent"),
        "Pendulum"
    );
    let fields = b.eval("[...document.querySelectorAll('#parameters input')].map(i => i.name)");
    assert_eq!(fields, serde_json::json!(["m", "r_g", "l", "g"]));
    // The compound pendulum about its pivot: ω² = g l / (r_g² + l²), no damping, so the poles
    // are ±iω and both damping ratios zero.
    let p = PendulumParams::default();
    let w2 = p.g * p.l / (p.r_g * p.r_g + p.l * p.l);
    let references = References {
        equilibrium: vec![("th".into(), 0.0, ZERO_BY_SYMMETRY)],
        modes: vec![(w2, 0.0)],
        modal_zeta: vec![Some(0.0)],
        poles: vec![Complex::new(0.0, w2.sqrt()), Complex::new(0.0, -w2.sqrt())],
    };
    let json = run(&Pendulum, &p, &none)
        .expect("the pendulum's study")
        .to_json();
    check_equilibrium(&mut b, &json, Pendulum.info(), &references);
    check_modes(&mut b, &json, &references);
    assert!(animation_moves(&mut b).0, "the pendulum swings");
    let steps = b.eval("document.getElementById('steps').textContent");
    assert!(
        steps.as_str().is_some_and(|t| t.contains("no inputs")),
        "{steps}"
    );
    b.screenshot(&out_dir().join("pendulum.png"));
    assert_console_clean(&mut b, 0);
    server.stop();
}

#[test]
fn unstable_model_page_in_chromium() {
    // The inverted cart pendulum (tests/zoo_cart_pendulum.rs derives it): M = [[m_c + m,
    // −m l], [−m l, 4 m l²/3]], K = diag(k, −m g l) at x = L, θ = 0, no damping. det K < 0:
    // one ω² is negative, the potential falls along θ (K is diagonal and its negative
    // eigenvalue −m g l belongs to θ), and the poles are ±iω and the real pair ±√(−ω²).
    let none = StudyOptions::default();
    let server = start(&CartPendulumInverted, ServeOptions::new(none.clone()), None);
    let mut b = Browser::start(&out_dir().join("cart_pendulum_inverted"), 1400, 2000);
    b.open(&format!("http://{}/", server.addr));
    wait_computed(&mut b, 0);

    let p = CartPendulumInvertedParams::default();
    let m = dmatrix![p.m_c + p.m, -p.m * p.l; -p.m * p.l, 4.0 * p.m * p.l * p.l / 3.0];
    let k = dmatrix![p.k, 0.0; 0.0, -p.m * p.g * p.l];
    let c = DMatrix::zeros(2, 2);
    let (omega2, _) = closed_form_2x2(&m, &k);
    assert!(omega2[0] < 0.0 && omega2[1] > 0.0, "{omega2:?}");
    let json = run(&CartPendulumInverted, &p, &none)
        .expect("the study of an unstable model")
        .to_json();
    assert_eq!(json["stable"], false, "the JSON says unstable");
    let references = References {
        equilibrium: vec![("x".into(), p.L, 0.0), ("th".into(), 0.0, ZERO_BY_SYMMETRY)],
        modes: omega2.iter().map(|&w2| (w2, 0.0)).collect(),
        modal_zeta: vec![None, Some(0.0)],
        poles: first_order_poles(&m, &k, &c),
    };
    check_equilibrium(&mut b, &json, CartPendulumInverted.info(), &references);
    check_modes(&mut b, &json, &references);

    // The verdict: unstable, along θ, with the growing pole.
    assert_eq!(
        b.eval("document.getElementById('verdict').textContent"),
        "UNSTABLE"
    );
    let sentences = b.eval(
        "[...document.querySelectorAll('#stability p:not(.verdict)')].map(p => p.textContent)",
    );
    let [stat, dynamic] = [0, 1].map(|i| sentences[i].as_str().unwrap_or_default().to_string());
    assert!(
        stat.contains("negative eigenvalue")
            && stat.contains("UNSTABLE")
            && (stat.contains("along [th +1.00") || stat.contains("along [th -1.00")),
        "the static verdict names the divergent direction θ: {stat}"
    );
    let pole = dynamic
        .strip_prefix("The pole ")
        .and_then(|t| t.split_whitespace().next())
        .unwrap_or_else(|| panic!("the dynamic verdict names the growing pole: {dynamic}"));
    assert_shows(
        "the growing pole",
        pole,
        (-omega2[0]).sqrt(),
        0.0,
        REFERENCE_DIGITS,
    );
    assert!(dynamic.contains("UNSTABLE"), "{dynamic}");

    // No steady results: no step responses or comfort (no inputs), nothing that decays or
    // settles.
    let text = b.eval("document.getElementById('results').textContent");
    let text = text.as_str().unwrap_or_default();
    assert!(text.contains("no inputs"), "{text}");
    for claim in ["Stable", "decay", "settle", "steady"] {
        assert!(!text.contains(claim), "the page claims `{claim}`: {text}");
    }
    assert_eq!(
        b.eval("document.getElementById('comfort') === null"),
        true,
        "no comfort section"
    );
    // Its divergent mode can be shown: titled unstable, drawn as a sweep of its shape that
    // claims no frequency.
    b.eval("document.querySelector('#modes tbody tr').click()");
    let texts =
        b.eval("[...document.querySelectorAll('#animation svg text')].map(t => t.textContent)");
    let texts: Vec<String> = serde_json::from_value(texts).expect("texts");
    assert_eq!(
        texts.first().map(String::as_str),
        Some("mode 1: unstable"),
        "{texts:?}"
    );
    assert!(
        texts
            .last()
            .is_some_and(|t| t.contains("display sweep") && !t.contains("ω")),
        "{texts:?}"
    );
    b.screenshot(&out_dir().join("cart_pendulum_inverted.png"));
    assert_console_clean(&mut b, 0);
    server.stop();
}

#[test]
fn number_formatting_in_chromium() {
    // The page's `significant(x, digits)`, called in the page: (JavaScript input, digits, text).
    // The expected texts follow from the exact decimal value of each double (0.0995 is
    // 0.09950000000000000511…, 9.9995 is 9.99949999999999938…, 0.95 is 0.94999999999999995…);
    // exact ties (0.125, 2.5, 999999.5) round away from zero.
    let cases: &[(&str, usize, &str)] = &[
        ("0", 3, "0"),
        ("-0", 3, "0"),
        ("null", 3, "-"),
        ("undefined", 3, "-"),
        ("NaN", 3, "NaN"),
        ("Infinity", 3, "inf"),
        ("-Infinity", 3, "-inf"),
        ("1e-12", 3, "1.00e-12"),
        ("-1.2345e-7", 2, "-1.2e-7"),
        ("1e6", 3, "1.00e6"),
        ("-1e6", 3, "-1.00e6"),
        ("1e21", 3, "1.00e21"),
        ("999999", 6, "999999"),
        ("999999.5", 6, "1.00000e6"),
        ("123456.7", 3, "123457"),
        ("42", 3, "42.0"),
        ("100", 3, "100"),
        ("-0.5", 3, "-0.500"),
        ("-1234.5678", 5, "-1234.6"),
        ("0.0995", 3, "0.0995"),
        ("0.0995", 2, "0.10"),
        ("0.0996", 2, "0.10"),
        ("9.9995", 4, "9.999"),
        ("9.9995", 3, "10.0"),
        ("-9.9995", 3, "-10.0"),
        ("0.96", 1, "1"),
        ("0.95", 1, "0.9"),
        ("0.001", 3, "0.00100"),
        ("0.000999", 3, "9.99e-4"),
        ("0.00099996", 3, "0.00100"),
        ("0.125", 2, "0.13"),
        ("2.5", 1, "3"),
        ("-2.5", 1, "-3"),
        ("5e-324", 3, "4.94e-324"),
        ("1.7976931348623157e308", 4, "1.798e308"),
    ];
    let server = start(&Pendulum, ServeOptions::new(StudyOptions::default()), None);
    let mut b = Browser::start(&out_dir().join("format"), 800, 600);
    b.open(&format!("http://{}/", server.addr));
    wait_computed(&mut b, 0);
    let calls: Vec<String> = cases
        .iter()
        .map(|(x, d, _)| format!("significant({x}, {d})"))
        .collect();
    let got = b.eval(&format!("[{}]", calls.join(", ")));
    let wrong: Vec<String> = cases
        .iter()
        .zip(got.as_array().expect("texts"))
        .filter(|((_, _, want), got)| got != want)
        .map(|((x, d, want), got)| format!("significant({x}, {d}) = {got}, not \"{want}\""))
        .collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // Every finite non-zero text reads back as its input to within its rounding, with the
    // digits asked for (but `1.798e308`, which is above the largest double).
    for ((x, d, want), got) in cases.iter().zip(got.as_array().expect("texts")) {
        let Ok(value) = x.parse::<f64>() else {
            continue;
        };
        let readable = parse(want).is_ok_and(|s| s.value.is_finite());
        if value.is_finite() && value != 0.0 && readable {
            assert_shows(&format!("significant({x}, {d})"), want, value, 0.0, *d);
            assert_eq!(got, want);
        }
    }
    assert_console_clean(&mut b, 0);
    server.stop();
}
