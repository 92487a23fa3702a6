//! The numbers of the report read back: every cell of the equilibrium, matrix, undamped-mode,
//! modal-damping, exact-damped-mode and comfort tables of the terminal summary and of the HTML
//! report, parsed as numbers and compared, within the rounding of the digits shown, with the
//! JSON and with references derived here independently of the study:
//!
//! - the quarter car (`models/quarter_car.mbd`): its equilibrium from the static deflections,
//!   `M`, `K`, `C` by hand (as in `tests/zoo_quarter_car.rs`), and the ride comfort integrated
//!   here by Simpson's rule from the hand-written frequency response;
//! - the inverted cart pendulum (`models/cart_pendulum_inverted.mbd`), unstable: `x = L`,
//!   `θ = 0`, `M` and `K` by hand, no damping, a real pole pair `±√(m g l / …)`;
//! - the mud bike: the assignment's reference numbers (six digits) for the equilibrium and the
//!   frequencies, and for the damping the eigen solutions of its linearization solved here
//!   directly with nalgebra (`K x = ω² M x` by Cholesky, the poles of the first-order matrix
//!   assembled here).
//!
//! Each display must carry at least the digits asserted (six for the equilibrium and the
//! frequencies, five for poles, four for damping ratios and matrix entries, three for comfort).

mod common;
mod zoo_support;

use std::f64::consts::PI;

use common::modal::modal_damping_ratios;
use common::study::{mudbike_spec, zoo_options};
use common::tables::{ReadTable, Shown, assert_shows, html_table, text_table};
use mbody::core::{ComfortOptions, Complex, RoadClass, Weighting};
use mbody::study::{Study, StudyOptions, run};
use nalgebra::{DMatrix, dmatrix};
use serde_json::Value;
use zoo_support::{assert_poles, generalized_eigen};

#[path = "../examples/support/mudbike_study.rs"]
mod mudbike_study;

mbody::model!("models/quarter_car.mbd");
mbody::model!("models/cart_pendulum_inverted.mbd");
mbody::model!("models/mudbike.mbd");

/// The study with its step responses, its summary, its HTML report and its JSON.
fn outputs<M: mbody::core::derivatives::ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    options: &StudyOptions,
) -> (Study, String, String, Value) {
    let study = run(model, p, options).expect("study");
    let (summary, html, json) = (study.summary(), study.to_html(), study.to_json());
    (study, summary, html, json)
}

/// What the tables are checked against.
struct Reference {
    /// Equilibrium value of each coordinate, and the absolute accuracy of the reference.
    equilibrium: Vec<(&'static str, f64)>,
    equilibrium_accuracy: f64,
    /// Undamped frequencies (Hz), ascending, and their accuracy (relative).
    frequencies: Vec<f64>,
    frequency_accuracy: f64,
    /// `M`, `C`, `K` to compare the matrix tables with (entry by entry, to the digits shown).
    m: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
}

/// `text` shows `x` within its rounding widened by `accuracy` (the reference's own).
#[track_caller]
fn shows_reference(what: &str, text: &str, x: f64, accuracy: f64) {
    let s = Shown::parse(text).unwrap_or_else(|| panic!("{what}: `{text}` is not a number"));
    assert!(
        (s.value - x).abs() <= s.half_unit * (1.0 + 1e-9) + accuracy,
        "{what}: `{text}` against the reference {x:e} (±{accuracy:e})"
    );
}

/// How far Newton's answer may be from the exact equilibrium: its residual `|g|` over the
/// smallest `|eigenvalue|` of `K` (the first-order error of a root of `g`).
fn newton_accuracy(json: &Value, k: &DMatrix<f64>) -> f64 {
    let smallest = k
        .clone()
        .symmetric_eigenvalues()
        .iter()
        .fold(f64::INFINITY, |a, l| a.min(l.abs()));
    f(&json["equilibrium_residual"]) / smallest
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Both displays of the table titled `title`: the summary's and the report's, which must agree
/// cell for cell.
fn both(summary: &str, html: &str, title: &str) -> ReadTable {
    let text = text_table(summary, title);
    assert_eq!(
        text,
        html_table(html, title),
        "`{title}`: summary and report differ"
    );
    text
}

/// Every cell of the equilibrium, M, C, K, undamped-mode, modal-damping and exact-pole tables.
fn check_tables(study: &Study, summary: &str, html: &str, json: &Value, r: &Reference) {
    let names = &study.linearization.coordinates;
    // Equilibrium: against the JSON to its rounding, against the reference to its accuracy.
    let t = both(summary, html, "Equilibrium");
    assert_eq!(t.rows.len(), names.len());
    for (name, value) in &r.equilibrium {
        let cell = &t.row(name)[t.column("value")];
        assert_shows(name, cell, f(&json["equilibrium"][*name]), 6);
        shows_reference(name, cell, *value, r.equilibrium_accuracy);
    }
    // The matrices, every entry.
    for (title, reference) in [
        ("Mass matrix M = ∂²T/∂q̇² at equilibrium (SI)", &r.m),
        ("Stiffness matrix K (SI)", &r.k),
        ("Damping matrix C at equilibrium (SI)", &r.c),
    ] {
        let t = both(summary, html, title);
        let floor = 1e-9 * reference.amax().max(1e-300);
        for (i, row) in t.rows.iter().enumerate() {
            assert_eq!(row[0], names[i], "{title}");
            for (j, cell) in row[1..].iter().enumerate() {
                let what = format!("{title} ({}, {})", names[i], names[j]);
                let x = reference[(i, j)];
                let shown = Shown::parse(cell).expect("a number");
                if shown.value == 0.0 {
                    assert!(x.abs() <= floor, "{what}: `{cell}` for {x:e}");
                } else {
                    assert_shows(&what, cell, x, 4);
                }
            }
        }
    }
    // Undamped modes: f and ω against the JSON and the reference frequencies.
    let t = both(summary, html, "Undamped modes");
    let freq = json["frequencies_hz"].as_array().expect("frequencies");
    assert_eq!(t.rows.len(), freq.len());
    assert_eq!(r.frequencies.len(), freq.len());
    for (i, row) in t.rows.iter().enumerate() {
        assert_eq!(row[0], (i + 1).to_string());
        let (fc, wc) = (&row[t.column("f (Hz)")], &row[t.column("ω (rad/s)")]);
        if json["mode_kinds"][i] == "unstable" {
            // ω² < 0: no frequency, in the table as in the JSON.
            assert!(freq[i].is_null() && fc == "-" && wc == "-", "{row:?}");
            continue;
        }
        let fj = f(&freq[i]);
        assert_shows(&format!("f{}", i + 1), fc, fj, 6);
        assert_shows(&format!("ω{}", i + 1), wc, 2.0 * PI * fj, 6);
        let want = r.frequencies[i];
        shows_reference(
            &format!("f{}", i + 1),
            fc,
            want,
            r.frequency_accuracy * want.abs() + 1e-7,
        );
    }
    // Modal damping ratios against the JSON and against x_rᵀ C x_r / (2 ω_r) of the M-normalized
    // shapes solved here.
    let (omega2, shapes) = generalized_eigen(&r.m, &r.k);
    let zetas = modal_damping_ratios(&omega2, &shapes, &r.c);
    let t = both(
        summary,
        html,
        "Modal damping ratios ζ_r = φ_rᵀ C φ_r / (2 ω_r m_r)",
    );
    let modal = json["modal_damping_ratios"].as_array().expect("ratios");
    let shown_modes: Vec<usize> = t
        .rows
        .iter()
        .map(|row| row[0].parse::<usize>().expect("a mode number") - 1)
        .collect();
    let expected_modes: Vec<usize> = (0..modal.len()).filter(|&i| !modal[i].is_null()).collect();
    assert_eq!(
        shown_modes, expected_modes,
        "a row for every mode with a ratio"
    );
    for (row, &i) in t.rows.iter().zip(&shown_modes) {
        let cell = &row[t.column("ζ_r")];
        assert_shows(&format!("ζ{}", i + 1), cell, f(&modal[i]), 4);
        let zeta = zetas[i].expect("a ratio where the study has one");
        shows_reference(&format!("ζ{}", i + 1), cell, zeta, 1e-6 * zeta.abs());
        assert_shows(&format!("f{}", i + 1), &row[1], f(&freq[i]), 6);
    }
    // The exact poles: against the JSON and against the poles of the first-order matrix
    // assembled from the reference M, C, K (`zoo_support::assert_poles`, which also matches the
    // study's poles with them).
    let poles = assert_poles(&study.linearization, &r.m, &r.c, &r.k);
    let scale = poles.iter().fold(0.0_f64, |a, p| a.max(p.norm()));
    let t = both(
        summary,
        html,
        "Exact damped modes: eigenvalues λ of the first-order system",
    );
    let damped = json["damped_modes"].as_array().expect("damped modes");
    assert_eq!(t.rows.len(), damped.len());
    let zero_poles = json["zero_poles"].as_u64().unwrap_or(0) as usize;
    let nonzero = poles.iter().filter(|p| p.norm() > 1e-6 * scale).count();
    let pairs = damped.iter().filter(|d| d["kind"] == "oscillatory").count();
    assert_eq!(2 * pairs + (damped.len() - pairs), nonzero, "{poles:?}");
    assert_eq!(poles.len() - nonzero, zero_poles);
    for (row, d) in t.rows.iter().zip(damped) {
        let [re, im] = [f(&d["eigenvalue"][0]), f(&d["eigenvalue"][1])];
        let what = format!("pole {}", row[0]);
        assert_shows(&what, &row[1], re, 5);
        assert_shows(&what, &row[2], im, 5);
        assert_eq!(row[6], d["kind"].as_str().expect("a kind"), "{what}");
        if im == 0.0 {
            // A real pole has no frequency and no damping ratio of its own, in the table as in
            // the JSON; its time constant is 1 / |Re λ|.
            assert_eq!(&row[3..6], ["-", "-", "-"], "{what}");
            for none in ["frequency_hz", "damped_frequency_hz", "damping_ratio"] {
                assert!(d[none].is_null(), "{what}: {none}");
            }
            let tau = f(&d["time_constant_s"]);
            assert!((tau * re.abs() - 1.0).abs() < 1e-12, "{what}: {tau}");
            continue;
        }
        assert_shows(&what, &row[3], f(&d["frequency_hz"]), 5);
        assert_shows(&what, &row[5], f(&d["damping_ratio"]), 4);
        let shown = Complex::new(
            Shown::parse(&row[1]).expect("Re").value,
            Shown::parse(&row[2]).expect("Im").value,
        );
        let exact = poles
            .iter()
            .filter(|p| p.im >= 0.0)
            .min_by(|a, b| (*a - shown).norm().total_cmp(&(*b - shown).norm()))
            .expect("a pole");
        let accuracy = 1e-9 * exact.norm();
        shows_reference(&what, &row[1], exact.re, accuracy);
        shows_reference(&what, &row[2], exact.im, accuracy);
        shows_reference(&what, &row[3], exact.norm() / (2.0 * PI), accuracy);
        shows_reference(&what, &row[5], -exact.re / exact.norm(), 1e-9);
        assert_shows(&what, &row[4], f(&d["damped_frequency_hz"]), 5);
        shows_reference(&what, &row[4], exact.im / (2.0 * PI), accuracy);
    }
}

/// The comfort table's every cell against the JSON: `a_w` at each speed and class.
fn check_comfort_table(summary: &str, html: &str, json: &Value, point: &str, classes: &[&str]) {
    let title = format!(
        "Ride comfort: Wk-weighted RMS acceleration a_w of `{point}` (m/s²), ISO 8608 roads"
    );
    let t = both(summary, html, &title);
    let by_speed = json["comfort"]["by_speed"].as_object().expect("by_speed");
    assert_eq!(t.rows.len(), by_speed.len());
    for row in &t.rows {
        let v = Shown::parse(&row[0]).expect("a speed").value;
        let at = &by_speed[&format!("{v}")];
        for class in classes {
            let cell = &row[t.column(&format!("class {class}"))];
            assert_shows(
                &format!("a_w at {v} m/s, class {class}"),
                cell,
                f(&at[*class]["weighted_rms"]),
                3,
            );
        }
    }
}

/// The quarter car's `a_w` at its chassis, integrated here: `X(ω) = (K − ω²M + jωC)⁻¹
/// (B_u + jω B_ud)` from the hand-written matrices, `a = −ω² X_z_s`, weighted by `Wk` and the
/// road's time density, composite Simpson in `ln f` on 200 000 steps over the comfort band
/// (a step of 4e-5 in `ln f`, far below the half-width of the lightly damped wheel hop).
fn quarter_car_a_w(
    p: &QuarterCarParams,
    m: &DMatrix<f64>,
    c: &DMatrix<f64>,
    k: &DMatrix<f64>,
    road: RoadClass,
    speed: f64,
) -> f64 {
    let density = |fr: f64| {
        let w = 2.0 * PI * fr;
        let a = DMatrix::from_fn(2, 2, |i, j| {
            Complex::new(k[(i, j)] - w * w * m[(i, j)], w * c[(i, j)])
        });
        let b = nalgebra::DVector::from_vec(vec![
            Complex::new(0.0, 0.0),
            Complex::new(p.k_t, w * p.c_t),
        ]);
        let x = a.lu().solve(&b).expect("regular");
        let acc = x[0].norm() * w * w;
        Weighting::Wk.gain(fr).powi(2) * acc * acc * road.time_density(fr, speed)
    };
    let (lo, hi) = ComfortOptions::default().band;
    common::simpson_in_ln_f(lo, hi, 200_000, density).sqrt()
}

#[test]
fn quarter_car_tables_show_the_hand_derivation() {
    let p = QuarterCarParams::default();
    let (study, summary, html, json) = outputs(
        &QuarterCar,
        &p,
        &zoo_options(None, Some("r"), "chassis", &[]),
    );
    let z_u = p.r - (p.m_s + p.m_u) * p.g / p.k_t;
    let z_s = z_u + p.L_s - p.m_s * p.g / p.k_s;
    let m = dmatrix![p.m_s, 0.0; 0.0, p.m_u];
    let k = dmatrix![p.k_s, -p.k_s; -p.k_s, p.k_s + p.k_t];
    let c = dmatrix![p.c_s, -p.c_s; -p.c_s, p.c_s + p.c_t];
    let (omega2, _) = generalized_eigen(&m, &k);
    let r = Reference {
        equilibrium: vec![("z_s", z_s), ("z_u", z_u)],
        equilibrium_accuracy: newton_accuracy(&json, &k),
        frequencies: omega2.iter().map(|w2| w2.sqrt() / (2.0 * PI)).collect(),
        frequency_accuracy: 1e-12,
        m: m.clone(),
        c: c.clone(),
        k: k.clone(),
    };
    check_tables(&study, &summary, &html, &json, &r);
    check_comfort_table(&summary, &html, &json, "chassis", &["A", "C"]);
    // The JSON's a_w against the integral here (Simpson's error at this step: below 1e-9).
    for v in common::study::SPEEDS {
        for (name, class) in [("A", RoadClass::A), ("C", RoadClass::C)] {
            let want = quarter_car_a_w(&p, &m, &c, &k, class, v);
            let got = f(&json["comfort"]["by_speed"][format!("{v}")][name]["weighted_rms"]);
            assert!(
                (got - want).abs() <= 1e-8 * want,
                "a_w at {v} m/s, class {name}: {got} vs {want} by Simpson"
            );
        }
    }
}

#[test]
fn inverted_cart_tables_show_the_unstable_pole() {
    let p = CartPendulumInvertedParams::default();
    let (study, summary, html, json) = outputs(
        &CartPendulumInverted,
        &p,
        &zoo_options(None, None, "bar.tip", &[]),
    );
    let coupling = -p.m * p.l;
    let m = dmatrix![p.m_c + p.m, coupling; coupling, 4.0 * p.m * p.l * p.l / 3.0];
    let k = dmatrix![p.k, 0.0; 0.0, -p.m * p.g * p.l];
    let (omega2, _) = generalized_eigen(&m, &k);
    assert!(omega2[0] < 0.0);
    // An unstable mode (ω² < 0) has no frequency: it is shown as "-", its kind unstable, and
    // its growth rate √(−ω²) is the real pole of the exact-pole table (checked below).
    let t = text_table(&summary, "Undamped modes");
    assert_eq!(t.row("1")[t.column("kind")], "unstable");
    assert_eq!(t.row("1")[t.column("f (Hz)")], "-");
    assert_eq!(t.row("2")[t.column("kind")], "elastic");
    let r = Reference {
        equilibrium: vec![("x", p.L), ("th", 0.0)],
        equilibrium_accuracy: newton_accuracy(&json, &k),
        frequencies: omega2
            .iter()
            .map(|w2| w2.max(0.0).sqrt() / (2.0 * PI))
            .collect(),
        frequency_accuracy: 1e-12,
        m: m.clone(),
        c: DMatrix::zeros(2, 2),
        k: k.clone(),
    };
    check_tables(&study, &summary, &html, &json, &r);
    // The growing real pole √(−ω₁²): no frequency or damping ratio, in the table as in the
    // JSON.
    let t = text_table(
        &summary,
        "Exact damped modes: eigenvalues λ of the first-order system",
    );
    let growing = t
        .rows
        .iter()
        .find(|row| row[6] == "unstable")
        .expect("a growing pole");
    shows_reference("growth rate", &growing[1], (-omega2[0]).sqrt(), 1e-9);
    assert_eq!(growing[5], "-");
    assert!(html.contains("UNSTABLE") && summary.contains("UNSTABLE"));
}

#[test]
fn mudbike_tables_show_the_reference_numbers() {
    let p = MudBikeParams::default();
    let mut o = mudbike_study::options();
    o.step.grid.t_end = 0.3;
    let (study, summary, html, json) = outputs(&MudBike, &p, &o);
    let lin = &study.linearization;
    // The assignment's reference values, six significant digits.
    let r = Reference {
        equilibrium: mudbike_spec::EQUILIBRIUM
            .into_iter()
            .chain([("th_F", 0.0), ("th_tF", 0.0)])
            .collect(),
        equilibrium_accuracy: 5e-7,
        frequencies: [0.0]
            .into_iter()
            .chain(mudbike_spec::FREQUENCIES_HZ)
            .collect(),
        frequency_accuracy: 0.5e-5,
        m: lin.mass.clone(),
        c: lin.damping.clone(),
        k: lin.stiffness.clone(),
    };
    check_tables(&study, &summary, &html, &json, &r);
    check_comfort_table(&summary, &html, &json, "rider", &["A", "B", "C", "D"]);
}

#[test]
fn shown_numbers_carry_their_rounding() {
    let s = Shown::parse("0.434572").expect("number");
    assert_eq!(s.digits, 6);
    assert!(s.agrees(0.43457184) && !s.agrees(0.4345726));
    let s = Shown::parse("4.712e-4").expect("number");
    assert_eq!(s.digits, 4);
    assert!(s.agrees(4.7124e-4) && !s.agrees(4.7126e-4));
    let s = Shown::parse("16.0%").expect("number");
    assert!(s.agrees(0.1604) && !s.agrees(0.1606));
    assert_eq!(Shown::parse("-"), None);
    assert_eq!(Shown::parse("−1").map(|s| s.value), Some(-1.0));
}
