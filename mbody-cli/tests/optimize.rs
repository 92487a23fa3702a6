//! `mbody optimize FILE.mbd`, the binary, on model files:
//!
//! - the mud bike with the example's choices gives the example's optimum (`mudbike optimize`,
//!   `examples/support/mudbike_optimize.rs`, on the model generated at compile time, where the
//!   command evaluates the file): every printed number to `1e-9` relative (the evaluated and
//!   generated models agree to about `1e-12`; the optimizer's steps amplify that a little);
//! - the quarter car's damper, and the linkage bicycle's rear shock damping (a model with closed
//!   loops), against a golden-section search of the same fixed-node objective
//!   (`DesignProblem::evaluate` on the evaluated model, the options parsed as the command parses
//!   them), to `1e-3` relative in the damping, the gradient at the optimum near zero;
//! - a bound on named contacts only (`--contact`): the other contact is neither bounded nor
//!   printed;
//! - bad command lines: exit code 2 and a message that says what is wrong, no panic.

use mbody::cli::optimize::{Defaults, options, parse};
use mbody::core::Model;
use mbody::core::optimize::DesignProblem;
use serde_json::Value;
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_mbody");

#[path = "../../examples/support/mudbike_optimize.rs"]
mod mudbike_optimize;

mod mudbike {
    mbody::model!("../models/mudbike.mbd");
}

fn workspace_file(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
        .join(path)
        .to_string_lossy()
        .into_owned()
}

/// `mbody optimize FILE args...`: the exit code, standard output and standard error.
fn run(file: &str, args: &[&str]) -> (i32, String, String) {
    let o = Command::new(BIN)
        .arg("optimize")
        .arg(workspace_file(file))
        .args(args)
        .output()
        .expect("the mbody binary runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn json(file: &str, args: &[&str]) -> Value {
    let mut all = args.to_vec();
    all.push("--json");
    let (code, out, err) = run(file, &all);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

/// Every number of `a` against `b`'s to `rel`, the rest equal (`seconds` left out).
fn same(a: &Value, b: &Value, rel: f64, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(close(x, y, rel), "{at}: {x} against {y}");
        }
        (Value::Object(x), Value::Object(y)) => {
            let keys: Vec<&String> = x.keys().filter(|k| *k != "seconds").collect();
            assert_eq!(
                keys,
                y.keys().filter(|k| *k != "seconds").collect::<Vec<_>>(),
                "{at}"
            );
            for k in keys {
                same(&x[k], &y[k], rel, &format!("{at}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                same(x, y, rel, &format!("{at}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[test]
fn the_mud_bike_file_gives_the_examples_optimum() {
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let args = vec!["--json".to_string()];
    let code = mudbike_optimize::main(&mudbike::MudBike, &args, &mut out, &mut err);
    assert_eq!(code, 0, "{}", String::from_utf8_lossy(&err));
    let example: Value = serde_json::from_slice(&out).unwrap();
    let file = json(
        "models/mudbike.mbd",
        &[
            "--vary",
            "c_sus=500:2e4",
            "--vary",
            "c_arm=100:5e3",
            "--comfort",
            "rider",
            "--wheelbase",
            "front_tire,rear_tire",
            "--pin",
            "th_tF",
            "--max-tire-deflection",
            &mudbike_optimize::DEFAULT_BOUND.to_string(),
        ],
    );
    same(&file, &example, 1e-9, "optimize");
    let active = file["active"][0]["contact"].as_str();
    assert_eq!(active, Some("rear_ground"), "{file}");
}

/// The optimum of `mbody optimize FILE args` over one variable against a golden-section search
/// of the same objective on the evaluated model; returns the JSON.
fn against_golden(file: &str, args: &[&str]) -> Value {
    let j = json(file, args);
    let text = std::fs::read_to_string(workspace_file(file)).unwrap();
    let model = mbody_compiler::EvaluatedModel::compile(&text).unwrap();
    let strings: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let parsed = parse(&strings, &Defaults::none("test")).unwrap();
    let problem = DesignProblem::new(&model, &model.params(), &options(&parsed)).unwrap();
    let (lo, hi) = problem.bounds()[0];
    let f = |x: f64| problem.evaluate(&[x], false).unwrap().weighted_rms;
    let star = golden(f, lo, hi, 1e-6 * (hi - lo));
    let name = &problem.names()[0];
    let x = j["optimum"]["values"][name].as_f64().unwrap();
    assert!(x > lo && x < hi, "{file}: an interior optimum {x}");
    assert!(
        close(x, star, 1e-3),
        "{file}: mbody optimize {x}, golden section {star}"
    );
    let a_w = j["optimum"]["a_w"].as_f64().unwrap();
    assert!(a_w <= f(star) * (1.0 + 1e-12), "{a_w} against {}", f(star));
    assert!(a_w < j["start"]["a_w"].as_f64().unwrap());
    let slope = j["optimum"]["gradient"]["a_w"][0].as_f64().unwrap();
    assert!(
        (slope * (hi - lo) / a_w).abs() <= 1e-4,
        "{file}: the gradient at the optimum {slope}"
    );
    j
}

/// The minimum of `f` on `[a, b]` by golden-section search to `tol` in `x`.
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > tol {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

#[test]
fn the_quarter_car_damper_against_a_golden_section_search() {
    let j = against_golden(
        "models/quarter_car.mbd",
        &[
            "--vary",
            "c_s=200:6000",
            "--comfort",
            "chassis",
            "--road",
            "B",
            "--speed",
            "15",
        ],
    );
    assert_eq!(j["objective"]["point"], "chassis");
    assert!(j["max_tire_deflection"].is_null());
    // Without a bound the contacts' deflections are reported, none bounded.
    assert!(j["optimum"]["tire_rms"]["tire"].as_f64().unwrap() > 0.0);
    assert_eq!(j["active"].as_array().unwrap().len(), 0);
}

#[test]
fn the_linkage_bicycles_shock_damping_against_a_golden_section_search() {
    let args = [
        "--vary",
        "c_rs=100:5000",
        "--comfort",
        "rider",
        "--wheelbase",
        "front_wheel,rear_wheel",
        "--pin",
        "x_cf",
    ];
    let j = against_golden("models/bicycle_suspension_linkage.mbd", &args);
    let (fixed, adaptive) = (
        j["optimum"]["a_w"].as_f64().unwrap(),
        j["adaptive_a_w"].as_f64().unwrap(),
    );
    assert!(close(fixed, adaptive, 1e-6), "{fixed} against {adaptive}");
    // A bound on the rear tire alone: the front one is neither bounded nor printed.
    let mut bounded = args.to_vec();
    bounded.extend(["--max-tire-deflection", "0.01", "--contact", "rear_tire"]);
    let (code, out, err) = run("models/bicycle_suspension_linkage.mbd", &bounded);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("the RMS deflection of rear_tire <= 10 mm"),
        "{out}"
    );
    assert!(!out.contains("front_tire"), "{out}");
}

#[test]
fn bad_command_lines_say_what_is_wrong() {
    let linkage = "models/bicycle_suspension_linkage.mbd";
    let loop_args = [
        "--vary",
        "c_rs=100:5000",
        "--comfort",
        "rider",
        "--wheelbase",
        "front_wheel,rear_wheel",
    ];
    let quarter = ["--vary", "c_s=200:6000", "--comfort", "chassis"];
    let with = |base: &[&'static str], more: &[&'static str]| -> Vec<&'static str> {
        base.iter().chain(more).copied().collect()
    };
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        (
            "models/quarter_car.mbd",
            vec!["--comfort", "chassis"],
            "--vary",
        ),
        (
            "models/quarter_car.mbd",
            vec!["--vary", "c_s=200:6000"],
            "--comfort",
        ),
        (
            "models/quarter_car.mbd",
            with(&quarter, &["--bogus"]),
            "unknown option",
        ),
        (
            "models/quarter_car.mbd",
            vec!["--vary", "c_x=1:2", "--comfort", "chassis"],
            "not a parameter",
        ),
        (
            "models/quarter_car.mbd",
            vec!["--vary", "c_s", "--comfort", "chassis"],
            "declares no range",
        ),
        (
            "tests/fixtures/quarter_car_ranged.mbd",
            vec!["--vary", "c_s=100:2000", "--comfort", "chassis"],
            "c_s",
        ),
        (
            "models/quarter_car.mbd",
            vec!["--vary", "c_s=200:6000", "--comfort", "nowhere"],
            "no point is named `nowhere`",
        ),
        (
            "models/quarter_car.mbd",
            with(
                &quarter,
                &["--max-tire-deflection", "1e-3", "--contact", "tyre"],
            ),
            "`tyre` is not a contact",
        ),
        (
            "models/quarter_car.mbd",
            with(&quarter, &["--no-bound", "--contact", "tire"]),
            "--no-bound",
        ),
        (
            "models/quarter_car.mbd",
            with(&quarter, &["--max-tire-deflection", "-1"]),
            "positive",
        ),
        (
            "models/quarter_car.mbd",
            with(&quarter, &["--max-tire-deflection", "1e-6"]),
            "infeasible",
        ),
        (
            "tests/fixtures/pendulum_driven.mbd",
            vec![
                "--vary",
                "l=0.4:0.6",
                "--comfort",
                "bob",
                "--max-tire-deflection",
                "1e-3",
            ],
            "no contacts",
        ),
        (
            linkage,
            vec!["--vary", "c_rs=100:5000", "--comfort", "rider"],
            "wheelbase",
        ),
        (linkage, loop_args.to_vec(), "pin a coordinate"),
        ("models/nonexistent.mbd", quarter.to_vec(), "nonexistent"),
    ];
    for (file, args, says) in cases {
        let (code, out, err) = run(file, &args);
        assert_eq!(code, 2, "{file} {args:?}: {out}{err}");
        assert!(err.contains(says), "{file} {args:?}: `{says}` in {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let o = Command::new(BIN)
        .args(["optimize", "--vary", "c_s=1:2"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no model file"));
    let (code, out, _) = run("models/quarter_car.mbd", &["--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("--contact NAME"), "{out}");
}
