//! The mud bike example's logic, called as the example calls it (`mbody::cli::main`):
//! the spec's numbers through the JSON, the step responses (`step_response`: the exact settled
//! state, the rate jumps of the ideal step, settling, lift-off in the nonlinear run), the files
//! of the report, `--set`, and bad input.

mod common;
mod zoo_support;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use common::modal::{envelope, modal_damping_ratios};
use common::study::{ideal_step, mudbike_linearization, mudbike_spec};
use mbody::cli;
use mbody::core::{
    ComfortOptions, Complex, Model, PointJacobian, RoadClass, SampleGrid, Weighting, comfort,
};
use mbody::study::steps;
use mudbike_hand::{N, hand};
use serde_json::Value;
use zoo_support::{assert_poles, generalized_eigen};

mbody::model!("models/mudbike.mbd");

#[path = "zoo_support/mudbike_hand.rs"]
mod mudbike_hand;

#[path = "../examples/support/mudbike_study.rs"]
mod mudbike_study;

fn defaults(out: &Path) -> cli::Defaults {
    cli::Defaults {
        program: "mudbike".into(),
        out_dir: out.to_path_buf(),
        options: mudbike_study::options(),
    }
}

/// Arguments that keep a run short in the unoptimized test build: one speed, 0.5 s.
const SHORT: [&str; 4] = ["--speed", "5", "--t-end", "0.5"];

/// A fresh directory under the target directory's temp area.
fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs the command line; returns (exit code, stdout, stderr).
fn run(args: &[&str], out: &Path) -> (i32, String, String) {
    let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    let (mut o, mut e) = (Vec::new(), Vec::new());
    let code = cli::main(&MudBike, &defaults(out), &args, &mut o, &mut e);
    (
        code,
        String::from_utf8(o).expect("utf8"),
        String::from_utf8(e).expect("utf8"),
    )
}

fn json(args: &[&str], out: &Path) -> Value {
    let mut all = vec!["--json"];
    all.extend_from_slice(args);
    let (code, stdout, stderr) = run(&all, out);
    assert_eq!(code, 0, "{stderr}");
    serde_json::from_str(&stdout).expect("stdout is one JSON object")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// `a` equals `b` to 6 significant digits (rounding of the spec's printed value).
fn six(a: f64, b: f64) {
    let tol = 0.5e-5 * b.abs();
    assert!((a - b).abs() <= tol, "{a} vs spec {b}");
}

#[test]
fn spec_numbers_through_json() {
    let j = json(&[], &temp_dir("mudbike_spec"));
    let names: Vec<&str> = j["coordinates"]
        .as_array()
        .expect("coordinates")
        .iter()
        .map(|v| v.as_str().expect("name"))
        .collect();
    assert_eq!(
        names,
        [
            "x_f", "y_f", "th_f", "s", "beta", "th_F", "th_B", "th_tF", "th_tB", "y_tF", "y_tB"
        ]
    );
    let eq = &j["equilibrium"];
    for (name, value) in mudbike_spec::EQUILIBRIUM {
        six(f(&eq[name]), value);
    }
    assert!(f(&eq["th_F"]).abs() < 1e-9 && f(&eq["th_tF"]) == 0.0);
    assert!(f(&j["equilibrium_residual"]) < 1e-10);
    let k: Vec<f64> = j["stiffness_eigenvalues"]
        .as_array()
        .expect("eigenvalues")
        .iter()
        .map(f)
        .collect();
    assert!(k[0].abs() < 1e-6, "rolling mode {}", k[0]);
    for (a, b) in k[1..].iter().zip(mudbike_spec::STIFFNESS_EIGENVALUES) {
        six(*a, b);
    }
    let freq: Vec<f64> = j["frequencies_hz"]
        .as_array()
        .expect("frequencies")
        .iter()
        .map(f)
        .collect();
    assert_eq!(freq.len(), 1 + mudbike_spec::FREQUENCIES_HZ.len());
    assert_eq!(freq[0], 0.0);
    for (a, b) in freq[1..].iter().zip(&mudbike_spec::FREQUENCIES_HZ) {
        six(*a, *b);
    }
    six(f(&j["wheelbase"]), mudbike_spec::WHEELBASE);
    assert_eq!(j["stable"], Value::Bool(true));
    // The modal damping ratios and the exact poles against the eigen solutions of the
    // linearization solved here (nalgebra directly): ζ_r = x_rᵀ C x_r / (2 ω_r), and the
    // eigenvalues of the first-order matrix assembled here.
    let (lin, _) = mudbike_linearization(&MudBike, &MudBikeParams::default());
    let (m, c, k) = (&lin.mass, &lin.damping, &lin.stiffness);
    let (omega2, x) = generalized_eigen(m, k);
    let modal = modal_damping_ratios(&omega2, &x, c);
    let ratios = j["modal_damping_ratios"].as_array().expect("ratios");
    assert_eq!(ratios.len(), modal.len());
    for (got, want) in ratios.iter().zip(&modal) {
        match want {
            Some(z) => assert!((f(got) - z).abs() <= 1e-9 * z, "modal ζ {got} vs {z}"),
            None => assert!(got.is_null(), "the rolling mode has no ratio: {got}"),
        }
    }
    let poles = assert_poles(&lin, m, c, k);
    let damped = j["damped_modes"].as_array().expect("damped modes");
    assert!(!damped.is_empty());
    for d in damped {
        let l = Complex::new(f(&d["eigenvalue"][0]), f(&d["eigenvalue"][1]));
        let near = poles
            .iter()
            .map(|p| (p - l).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near <= 1e-9 * l.norm(),
            "pole {l}: {near:e} from the nearest"
        );
        // A real pole has no damping ratio of its own.
        match d["damping_ratio"].as_f64() {
            Some(z) => assert!((z - -l.re / l.norm()).abs() <= 1e-12, "{d}"),
            None => assert!(l.im == 0.0 && d["kind"] != "oscillatory", "{d}"),
        }
        if let Some(hz) = d["frequency_hz"].as_f64() {
            assert!((hz - l.norm() / (2.0 * PI)).abs() <= 1e-12 * l.norm());
        } else {
            assert!(l.im == 0.0, "only a real pole has no frequency: {d}");
        }
    }
    for c in j["step_cases"].as_array().expect("cases") {
        assert_eq!(c["computed"], Value::Bool(true));
        six(
            f(&c["rear_delay"]) * f(&c["speed"]),
            mudbike_spec::WHEELBASE,
        );
    }
    check_step_response(&j);
    check_comfort(&j);
}

/// The `comfort` of the full run against an independent call of `mbody::core::comfort`: the
/// equilibrium, linearization, point Jacobian and wheelbase computed here, the front input at
/// 0 and the rear `wheelbase / v` later.
fn check_comfort(j: &Value) {
    let c = &j["comfort"];
    assert_eq!(c["point"], "rider");
    assert_eq!(c["weighting"], "Wk");
    assert_eq!(c["classes"], serde_json::json!(["A", "B", "C", "D"]));
    let p = MudBikeParams::default();
    let (lin, wb) = mudbike_linearization(&MudBike, &p);
    let points = PointJacobian::of(&MudBike, &p, lin.q0.as_slice()).expect("point Jacobian");
    let by_speed = c["by_speed"].as_object().expect("by_speed");
    let mut keys: Vec<&str> = by_speed.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["1", "10", "5"]);
    for (key, v) in [("1", 1.0), ("5", 5.0), ("10", 10.0)] {
        let at = &by_speed[key];
        for (name, road) in [
            ("A", RoadClass::A),
            ("B", RoadClass::B),
            ("C", RoadClass::C),
            ("D", RoadClass::D),
        ] {
            let direct = comfort(
                &lin,
                &points,
                &ComfortOptions {
                    point: "rider".into(),
                    road,
                    speed: v,
                    delays: vec![0.0, wb / v],
                    weighting: Weighting::Wk,
                    ..ComfortOptions::default()
                },
            )
            .expect("comfort");
            for (field, expected) in [("weighted_rms", direct.weighted_rms), ("rms", direct.rms)] {
                let got = f(&at[name][field]);
                assert!(
                    (got - expected).abs() <= 1e-12 * expected,
                    "{key} m/s class {name} {field}: {got} vs {expected}"
                );
            }
            assert!(at[name]["scale"].as_str().is_some_and(|s| !s.is_empty()));
        }
        // A class rougher is a road spectrum 4× larger: a_w exactly twice (linear model).
        let (b, cc) = (f(&at["B"]["weighted_rms"]), f(&at["C"]["weighted_rms"]));
        assert!((cc / b - 2.0).abs() < 1e-12, "{key}: C/B = {}", cc / b);
        // The delays are the step responses' delays.
        let d = c["delays"][key].as_array().expect("delays");
        assert_eq!(f(&d[0]), 0.0);
        assert!((f(&d[1]) - f(&j["step_response"][key]["t0"])).abs() < 1e-15);
        // Both tires touch at equilibrium; their RMS deflection grows with the road.
        for tire in ["front_ground", "rear_ground"] {
            let t = &c["tire_deflection"][key][tire];
            assert!(f(&t["static"]) > 0.0, "{key} {tire}: {t}");
            assert!(f(&t["rms"]["D"]) > f(&t["rms"]["A"]), "{key} {tire}: {t}");
        }
    }
    let text = c["interpretation"].as_array().expect("interpretation");
    assert!(
        text.iter()
            .any(|t| t.as_str().is_some_and(|t| t.contains("ISO 2631-1 Annex C"))),
        "{text:?}"
    );
    assert!(c["caveat"].as_str().is_some_and(|t| t.contains("linear")));
}

/// The `step_response` of the full run (1, 5 and 10 m/s over 3 s at 1 ms).
fn check_step_response(j: &Value) {
    let steps = j["step_response"].as_object().expect("step_response");
    let mut keys: Vec<&str> = steps.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["1", "10", "5"]);
    let wheelbase = f(&j["wheelbase"]);
    let p = &j["parameters"];
    let y = 0.1;
    // The impulse of the contact damper launches the tire ring: c_cont Y / m_tire.
    let launch = f(&p["c_cont"]) * y / f(&p["m_tire"]);
    assert!((launch - 20.0).abs() < 1e-12);
    let heights = ["y_f", "y_tF", "y_tB"];
    let (lin, wb) = mudbike_linearization(&MudBike, &MudBikeParams::default());
    for (key, v) in [("1", 1.0), ("5", 5.0), ("10", 10.0)] {
        let s = &steps[key];
        assert!(
            (f(&s["t0"]) - wheelbase / v).abs() < 1e-9,
            "{key}: t0 {}",
            s["t0"]
        );
        assert_eq!(f(&s["t_end"]), 3.0);
        for name in j["coordinates"].as_array().expect("coordinates") {
            let name = name.as_str().expect("name");
            let c = &s["coordinates"][name];
            let (max, min, last) = (f(&c["max"]), f(&c["min"]), f(&c["final"]));
            assert!(min <= last && last <= max, "{key} {name}: {c}");
            // The exact settled state K δq = B_u Y (independent of the time response): every
            // height Y higher, nothing else moved (momentum keeps the rolling direction at 0).
            let settled = f(&c["settled"]);
            let expected = if heights.contains(&name) { y } else { 0.0 };
            assert!(
                (settled - expected).abs() < 1e-9,
                "{key} {name}: settled {settled}"
            );
            // The response moves every coordinate but the rolling one's equilibrium value.
            assert!(max - min > 1e-4, "{key} {name} does not move: {c}");
        }
        assert!(f(&s["settled_residual"]) < 1e-9);
        // The ideal step's heights start at the equilibrium: the minimum of y_f is 0 at t = 0.
        assert_eq!(f(&s["coordinates"]["y_f"]["min"]), 0.0);
        // The rates jump at each step by M⁻¹ B_ud Y: only the stepped tire ring, at 20 m/s.
        let jumps = s["rate_jumps"].as_array().expect("rate jumps");
        assert_eq!(jumps.len(), 2, "{key}: both steps within 3 s");
        for (jump, (input, tire, time)) in jumps
            .iter()
            .zip([("u_F", "y_tF", 0.0), ("u_B", "y_tB", wheelbase / v)])
        {
            assert_eq!(jump["input"], input);
            assert!((f(&jump["time"]) - time).abs() < 1e-9);
            for (name, rate) in jump["rates"].as_object().expect("rates") {
                let expected = if name == tire { launch } else { 0.0 };
                assert!(
                    (f(rate) - expected).abs() < 1e-9,
                    "{key} {input}: {name} {rate}"
                );
            }
        }
        // The heights settle to the exact settled state within the 30 s followed (2 % of Y).
        let settling = &s["settling"];
        assert_eq!(
            settling["settled_within_horizon"],
            Value::Bool(true),
            "{key}"
        );
        assert!((f(&settling["band"]) - 0.02 * y).abs() < 1e-15);
        // The settling time is the last sample outside the band of the exact response followed
        // here over the 30 s: its envelope, fitted to the pole that carries it, is checked in
        // tests/responses_mudbike.rs.
        let t = f(&settling["time"]);
        let dt = 1e-3;
        let r = ideal_step(&lin, y, wb, v, 30.0, dt);
        let rows: Vec<(usize, f64)> = heights
            .iter()
            .map(|h| {
                (
                    lin.coordinates.iter().position(|c| c == h).expect("height"),
                    y,
                )
            })
            .collect();
        let env = envelope(&r, lin.q0.as_slice(), &rows, (5.0, 25.0), 0.02 * y);
        assert!(
            (t - env.last_outside).abs() <= dt + 1e-9,
            "{key}: settling time {t} vs {}",
            env.last_outside
        );
        let mut settled: Vec<&str> = settling["coordinates"]
            .as_object()
            .expect("settling coordinates")
            .keys()
            .map(String::as_str)
            .collect();
        settled.sort_unstable();
        assert_eq!(settled, ["y_f", "y_tB", "y_tF"]);
        // The modal energies: one per mode; the dominant ones are named.
        let e = &s["modal_energy"];
        assert_eq!(e["peak"].as_array().expect("peak").len(), 11);
        assert!(e["most_at_steps"]["mode"].as_u64().is_some());
        assert!(e["most_at_end"]["label"].as_str().is_some());
        // The enveloped step has no impulse: its tire heights stay below the ideal step's.
        for tire in ["y_tF", "y_tB"] {
            let env = f(&s["enveloped"][tire]["max"]);
            let ideal = f(&s["coordinates"][tire]["max"]);
            assert!(env > 0.09 && env < ideal, "{key} {tire}: {env} vs {ideal}");
        }
        // The nonlinear run: same grid, every coordinate, warnings as sentences.
        let nl = &s["nonlinear"];
        let lift = nl["lift_off"].as_array().expect("lift-off");
        let warnings = nl["warnings"].as_array().expect("warnings");
        if v >= 5.0 {
            // Lift-off is flagged at 5 and 10 m/s: both tires leave the ground.
            for contact in ["front_ground", "rear_ground"] {
                assert!(
                    lift.iter().any(|l| l["contact"] == contact),
                    "{key}: {contact} never lifts off"
                );
            }
            assert_eq!(nl["within_limits"], Value::Bool(false));
            assert!(
                warnings
                    .iter()
                    .any(|w| w.as_str().is_some_and(|w| w.contains("lifts off"))),
                "{key}: {warnings:?}"
            );
            assert!(
                nl["validity"]
                    .as_str()
                    .is_some_and(|t| t.contains("OUTSIDE its range of validity")
                        && t.contains("recover its shape at once")
                        && t.contains("the rolling constraint of")),
                "{key}: {}",
                nl["validity"]
            );
            // And the frame pitches beyond the stated ±0.5 rad.
            assert!(
                warnings
                    .iter()
                    .any(|w| w.as_str().is_some_and(|w| w.contains("`th_f` leaves"))),
                "{key}: {warnings:?}"
            );
        }
        for l in lift {
            let start = f(&l["start"]);
            assert!(start > 0.0 && l["end"].as_f64().is_none_or(|e| e > start));
        }
        assert!(nl["coordinates"]["y_f"]["max"].as_f64().is_some());
        assert_eq!(s["not_computed"].as_array().map(Vec::len), Some(0));
    }
}

#[test]
fn ideal_step_settles_to_the_exact_settled_state() {
    // The exact linear response is exact on any grid: followed for 3000 s (the slowest pole
    // decays as exp(−0.012 t)), every coordinate ends at the settled state solved from
    // K δq = B_u Y, the rolling direction included.
    let p = MudBikeParams::default();
    let mut o = mudbike_study::options();
    o.speeds = vec![5.0];
    o.step.grid = SampleGrid {
        t_end: 3000.0,
        dt: 2.5,
    };
    o.step.tire_radius = None;
    let study = mbody::study::run(&MudBike, &p, &o).expect("study");
    let a = &study.steps[0].analysis;
    let settled = a.settled.as_ref().expect("settled state");
    for (i, e) in a.ideal.iter().enumerate() {
        assert!(
            (e.last - settled[i]).abs() < 2e-5,
            "{}: {} vs {}",
            study.linearization.coordinates[i],
            e.last,
            settled[i]
        );
    }
    let y = study
        .linearization
        .coordinates
        .iter()
        .position(|c| *c == "y_f");
    let i = y.expect("y_f");
    assert!((a.ideal[i].last - 0.1).abs() < 1e-9);
    // Without a tire radius the enveloped step and the nonlinear run say why they are missing.
    assert!(a.enveloped.is_none() && a.nonlinear.is_none());
    assert!(a.not_computed.iter().any(|w| w.contains("no tire radius")));
}

#[test]
fn report_and_figures_are_written() {
    let dir = temp_dir("mudbike_files");
    let mut args = vec!["--out", dir.to_str().expect("path")];
    args.extend(SHORT);
    let j = json(&args, &temp_dir("unused"));
    for key in [
        "coordinates",
        "equilibrium",
        "equilibrium_residual",
        "stiffness_eigenvalues",
        "stable",
        "frequencies_hz",
        "modal_damping_ratios",
        "damped_modes",
        "wheelbase",
        "files",
    ] {
        assert!(j.get(key).is_some(), "missing key {key}");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report");
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(
        html.matches("<svg").count() >= 12 + 11,
        "configuration, 11 mode shapes and 11 step plots inline"
    );
    for text in [
        "Step responses",
        "Comparison of the speeds",
        "Peaks of the ideal-step linear response",
        "OUTSIDE its range of validity",
        "lifts off",
        "front_ground off",
        "Ride comfort on random roads",
        "Wk-weighted RMS acceleration a_w of `rider`",
        "<th>class D</th>",
        "ISO 2631-1 Annex C",
        "Wk-weighted acceleration spectrum of `rider`, class B road",
        "RMS tire deflection over static deflection",
    ] {
        assert!(html.contains(text), "the report lacks `{text}`");
    }
    let spectrum = std::fs::read_to_string(dir.join("comfort_spectrum.svg")).expect("spectrum");
    assert!(spectrum.contains("<polyline") && spectrum.contains("f (Hz)"));
    assert!(
        html.contains("a_w² is the area under each curve"),
        "the spectrum's figure"
    );
    let plot = std::fs::read_to_string(dir.join("step_5ms_y_f.svg")).expect("step plot");
    assert!(plot.contains("<polyline") && plot.contains(steps::NONLINEAR));
    let csv = std::fs::read_to_string(dir.join("step_5ms.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 501, "a header and 501 samples");
    assert!(csv.starts_with("t,linear ideal step x_f"));
    for stem in ["configuration", "mode_02", "mode_11"] {
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("svg");
        assert!(svg.starts_with("<svg") && svg.contains("<circle"));
        let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("png");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert!(png.len() > 2000);
    }
    let files = j["files"].as_array().expect("files");
    let charts = j["sensitivities"]["rankings"]
        .as_array()
        .expect("rankings")
        .len();
    assert_eq!(
        files.len(),
        2 * (12 + 11 + 1 + charts) + 1 + 1,
        "figures (the comfort spectrum and the sensitivity charts too), the CSV, the report"
    );
    let c = &j["comfort"]["by_speed"]["5"];
    assert!(f(&c["B"]["weighted_rms"]) > 0.0 && f(&c["D"]["rms"]) > 0.0);
    assert_eq!(j["step_response"]["5"]["t_end"], 0.5);
}

/// `--set k_sus=2e5` against the hand derivation at that stiffness: the equilibrium the JSON
/// gives is a root of the hand-written `∂V/∂q`, and its frequencies are those of the
/// hand-written `M`, `K` there; the suspension mode rises.
#[test]
fn set_stiffness_against_the_hand_derivation() {
    let frequencies = |j: &Value| -> Vec<f64> {
        j["frequencies_hz"]
            .as_array()
            .expect("frequencies")
            .iter()
            .map(f)
            .collect()
    };
    let mut all = SHORT.to_vec();
    all.extend_from_slice(&["--set", "k_sus=2e5"]);
    let stiff = json(&all, &temp_dir("mudbike_set"));
    let p = MudBikeParams {
        k_sus: 2e5,
        ..MudBikeParams::default()
    };
    let q: Vec<f64> = MudBike
        .info()
        .coordinates
        .iter()
        .map(|c| f(&stiff["equilibrium"][&c.name]))
        .collect();
    assert_eq!(q.len(), N);
    let (gradient, [m, k, ..]) = hand(&p, &q);
    let weight = p.g * (p.m_f + p.m_b + 2.0 * (p.m_wheel + p.m_tire));
    for (i, g) in gradient.iter().enumerate() {
        assert!(g.abs() <= 1e-9 * weight, "∂V/∂q[{i}] = {g:e}");
    }
    let (omega2, _) = generalized_eigen(&m, &k);
    let shown = frequencies(&stiff);
    assert_eq!(shown.len(), omega2.len());
    for (got, w2) in shown.iter().zip(&omega2).skip(1) {
        let want = w2.sqrt() / (2.0 * PI);
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "{got} Hz against {want} Hz"
        );
    }
    let base = frequencies(&json(&SHORT, &temp_dir("mudbike_base")));
    let s = MudBike
        .info()
        .coordinates
        .iter()
        .position(|c| c.name == "s")
        .expect("s");
    let (_, shapes) = generalized_eigen(&m, &k);
    let suspension = (1..N)
        .max_by(|&a, &b| shapes[(s, a)].abs().total_cmp(&shapes[(s, b)].abs()))
        .expect("an elastic mode");
    assert!(
        shown[suspension] > base[suspension],
        "the mode that moves s most: {} Hz, {} Hz before",
        shown[suspension],
        base[suspension]
    );
}

#[test]
fn bad_input_is_an_error_listing_valid_names() {
    let dir = temp_dir("mudbike_bad");
    let (code, _, err) = run(&["--set", "k_suss=2e5"], &dir);
    assert_eq!(code, 2);
    assert!(
        err.contains("k_suss") && err.contains("k_sus") && err.contains("c_arm"),
        "{err}"
    );
    let (code, _, err) = run(&["--set", "k_sus=stiff"], &dir);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = run(&["--speed", "-1"], &dir);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = run(&["--t-end", "-1"], &dir);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("t_end"), "{err}");
    let (code, _, err) = run(&["--dt", "0"], &dir);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = run(&["--speed", "5", "--speed", "5"], &dir);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("given twice"), "{err}");
    let (code, _, err) = run(&["--frobnicate"], &dir);
    assert_eq!(code, 2);
    assert!(err.contains("usage"), "{err}");
    let (code, out, _) = run(&["--help"], &dir);
    assert_eq!(code, 0);
    assert!(out.contains("--set NAME=VALUE") && out.contains("k_cont0"));
}

#[test]
fn summary_has_the_three_parts() {
    let (code, out, err) = run(&SHORT, &temp_dir("mudbike_summary"));
    assert_eq!(code, 0, "{err}");
    for text in [
        "Part 1",
        "Part 2",
        "Part 3",
        "Newton–Raphson iterations",
        "Eigenvalues of K",
        "Modal damping ratios",
        "Exact damped modes",
        "Step responses",
        "Ideal step, rate jumps",
        "y_tF by 20.00 m/s",
        "Deviations from equilibrium at 5.000 m/s",
        "warnings of the nonlinear, enveloped step simulation",
        "Comparison of the speeds",
        "Settling, dominant modes and the nonlinear run",
        "Dominant modes",
        "Ride comfort on random roads",
        "speed (m/s)  class A  class B  class C  class D",
        "Against the comfort scale of ISO 2631-1 Annex C",
        "linear model's values",
    ] {
        assert!(out.contains(text), "summary lacks `{text}`");
    }
}
