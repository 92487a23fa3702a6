//! The mud bike example's logic, called as the example calls it (`mbody::study::cli::main`):
//! the spec's numbers through the JSON, the files of the report, `--set`, and bad input.

use std::path::{Path, PathBuf};

use mbody::study::{StudyOptions, cli};
use serde_json::Value;

mbody::model!("models/mudbike.mbd");

fn defaults(out: &Path) -> cli::Defaults {
    cli::Defaults {
        program: "mudbike".into(),
        out_dir: out.to_path_buf(),
        options: StudyOptions {
            pinned: vec!["th_tF".into()],
            wheelbase_points: Some(("front_tire".into(), "rear_tire".into())),
            speeds: vec![1.0, 5.0, 10.0],
            step_height: 0.1,
        },
    }
}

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
    for (name, value) in [
        ("x_f", 0.434572),
        ("y_f", 0.457254),
        ("th_f", 0.0644581),
        ("s", 0.495762),
        ("beta", 0.538483),
        ("th_B", -3.399378),
        ("th_tB", -3.399378),
        ("y_tF", 0.244049),
        ("y_tB", 0.244574),
    ] {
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
    let spec_k = [
        636.39, 2363.85, 3554.27, 3788.05, 42394.8, 46786.6, 73560.1, 129615.0, 211944.0, 256160.0,
    ];
    for (a, b) in k[1..].iter().zip(spec_k) {
        six(*a, b);
    }
    let freq: Vec<f64> = j["frequencies_hz"]
        .as_array()
        .expect("frequencies")
        .iter()
        .map(f)
        .collect();
    let spec_f = [
        0.0, 2.99839, 4.14311, 14.2357, 15.7985, 19.8411, 32.2352, 32.5619, 41.2063, 72.0986,
        77.9561,
    ];
    assert_eq!(freq.len(), spec_f.len());
    assert_eq!(freq[0], 0.0);
    for (a, b) in freq[1..].iter().zip(&spec_f[1..]) {
        six(*a, *b);
    }
    six(f(&j["wheelbase"]), 0.849845);
    assert_eq!(j["stable"], Value::Bool(true));
    // One modal damping ratio is about 5 (spec): damping far from proportional.
    let zmax = j["modal_damping_ratios"]
        .as_array()
        .expect("ratios")
        .iter()
        .filter_map(Value::as_f64)
        .fold(0.0, f64::max);
    assert!(
        (4.0..6.0).contains(&zmax),
        "largest modal damping ratio {zmax}"
    );
    let damped = j["damped_modes"].as_array().expect("damped modes");
    assert!(!damped.is_empty());
    for d in damped {
        assert!(
            f(&d["frequency_hz"]) > 0.0 && f(&d["damping_ratio"]) > 0.0,
            "{d}"
        );
    }
    // Step responses are not computed yet, so the key is absent and no case claims them.
    assert!(j.get("step_response").is_none());
    for c in j["step_cases"].as_array().expect("cases") {
        assert_eq!(c["computed"], Value::Bool(false));
        six(f(&c["rear_delay"]) * f(&c["speed"]), 0.849845);
    }
}

#[test]
fn report_and_figures_are_written() {
    let dir = temp_dir("mudbike_files");
    let j = json(&["--out", dir.to_str().expect("path")], &temp_dir("unused"));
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
        html.matches("<svg").count() >= 12,
        "configuration and 11 mode shapes inline"
    );
    assert!(
        html.contains("not computed"),
        "the report says the step responses are missing"
    );
    for stem in ["configuration", "mode_02", "mode_11"] {
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("svg");
        assert!(svg.starts_with("<svg") && svg.contains("<circle"));
        let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("png");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert!(png.len() > 2000);
    }
    let files = j["files"].as_array().expect("files");
    assert_eq!(files.len(), 2 * 12 + 1);
}

#[test]
fn stiffer_suspension_raises_the_suspension_mode() {
    let suspension_frequency = |args: &[&str]| {
        let j = json(args, &temp_dir("mudbike_set"));
        let s = j["coordinates"]
            .as_array()
            .expect("coordinates")
            .iter()
            .position(|c| c == "s")
            .expect("s");
        let shares = j["modal_energy_shares"].as_array().expect("shares");
        let (r, _) = shares
            .iter()
            .enumerate()
            .filter_map(|(r, sh)| sh.as_array().and_then(|v| v.get(s)).map(|x| (r, f(x))))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("an elastic mode");
        f(&j["frequencies_hz"][r])
    };
    let base = suspension_frequency(&[]);
    let stiff = suspension_frequency(&["--set", "k_sus=2e5"]);
    assert!(
        stiff > 1.05 * base,
        "suspension mode {base} Hz -> {stiff} Hz"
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
    let (code, _, err) = run(&["--frobnicate"], &dir);
    assert_eq!(code, 2);
    assert!(err.contains("usage"), "{err}");
    let (code, out, _) = run(&["--help"], &dir);
    assert_eq!(code, 0);
    assert!(out.contains("--set NAME=VALUE") && out.contains("k_cont0"));
}

#[test]
fn summary_has_the_three_parts() {
    let (code, out, err) = run(&[], &temp_dir("mudbike_summary"));
    assert_eq!(code, 0, "{err}");
    for text in [
        "Part 1",
        "Part 2",
        "Part 3",
        "Newton–Raphson iterations",
        "Eigenvalues of K",
        "Modal damping ratios",
        "Exact damped modes",
        "not computed",
    ] {
        assert!(out.contains(text), "summary lacks `{text}`");
    }
}
