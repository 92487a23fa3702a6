//! `mbody sensitivity` against central finite differences of what other subcommands print with
//! the parameter moved by `±h`: the natural frequencies, damped poles and equilibrium of
//! `mbody sweep` (a two-level grid `p−h`, `p+h`) for every parameter of the quarter car and
//! several of the mud bike, and the frequencies and poles of `mbody report --json --set p=p±h`.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_mbody");

fn model_file(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
        .join("models")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("mbody-cli-sensitivity")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

fn json(args: &[&str], dir: &Path) -> Value {
    let o: Output = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the mbody binary runs");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

/// `exact` agrees with the central difference `fd` of a quantity of size `x` in a parameter of
/// size `p`.
fn close(what: &str, exact: f64, fd: f64, x: f64, p: f64) {
    let tol = 1e-6 * (exact.abs() + x.abs() / p.abs());
    assert!(
        (exact - fd).abs() <= tol,
        "{what}: exact {exact:e}, central difference {fd:e} (tolerance {tol:e})"
    );
}

/// Checks every derivative of parameter `k` in `sens` against a sweep over `p ± h`, `h = rel |p|`.
fn check_parameter(file: &str, pins: &[&str], sens: &Value, k: usize, rel: f64, dir: &Path) {
    let param = &sens["parameters"][k];
    let name = param["name"].as_str().unwrap();
    let p = f(&param["value"]);
    let h = rel * p.abs();
    let vary = format!("{name}={:e}:{:e}:2", p - h, p + h);
    let mut args = vec![
        "sweep",
        file,
        "--vary",
        &vary,
        "--results",
        "equilibrium,modes,poles",
        "--json",
    ];
    for pin in pins {
        args.extend(["--pin", pin]);
    }
    let sweep = json(&args, dir);
    let (lo, hi) = (&sweep["cases"][0], &sweep["cases"][1]);
    assert!(lo["error"].is_null() && hi["error"].is_null(), "{sweep}");
    let step = f(&hi[name]) - f(&lo[name]);
    let diff = |col: &str| (f(&hi[col]) - f(&lo[col])) / step;
    // A coordinate at rest at 0 takes the size of the others (in their mixed units) as scale.
    let coordinates = sens["coordinates"].as_array().unwrap();
    let q_scale = coordinates
        .iter()
        .map(|c| f(&c["q0"]).abs())
        .fold(0.0, f64::max);
    for (i, c) in coordinates.iter().enumerate() {
        let col = format!("q0_{}", c["name"].as_str().unwrap());
        close(
            &format!("d {col} / d {name}"),
            f(&sens["equilibrium_shift"][i][k]),
            diff(&col),
            f(&c["q0"]).abs().max(1e-6 * q_scale),
            p,
        );
    }
    for m in sens["modes"].as_array().unwrap() {
        if m["kind"] != "elastic" || m["repeated"] == true {
            continue;
        }
        let col = format!("mode_{}_hz", m["mode"]);
        close(
            &format!("d {col} / d {name}"),
            f(&m["d_frequency_hz"][k]),
            diff(&col),
            f(&m["frequency_hz"]),
            p,
        );
    }
    let oscillatory = sens["poles"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| f(&s["im"]) > 0.0 && s["repeated"] == false);
    for (r, s) in oscillatory.enumerate() {
        let hz = format!("pole_{}_hz", r + 1);
        close(
            &format!("d {hz} / d {name}"),
            f(&s["d_natural_frequency_hz"][k]),
            diff(&hz),
            f(&s["natural_frequency_hz"]),
            p,
        );
        let zeta = format!("pole_{}_zeta", r + 1);
        close(
            &format!("d {zeta} / d {name}"),
            f(&s["d_damping_ratio"][k]),
            diff(&zeta),
            f(&s["damping_ratio"]),
            p,
        );
    }
}

#[test]
fn every_quarter_car_derivative_is_its_central_difference() {
    let dir = scratch("quarter_car");
    let qc = model_file("quarter_car.mbd");
    let sens = json(&["sensitivity", &qc, "--json"], &dir);
    let params = sens["parameters"].as_array().unwrap().len();
    assert_eq!(params, 9);
    assert_eq!(sens["modes"].as_array().unwrap().len(), 2);
    assert_eq!(sens["poles"].as_array().unwrap().len(), 2);
    for k in 0..params {
        check_parameter(&qc, &[], &sens, k, 1e-5, &dir);
    }
}

#[test]
fn mud_bike_derivatives_are_central_differences() {
    let dir = scratch("mudbike");
    let mb = model_file("mudbike.mbd");
    let sens = json(&["sensitivity", &mb, "--pin", "th_tF", "--json"], &dir);
    let names: Vec<&str> = sens["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    // A step of 1e-4: the damping ratio 6e-5 of the 32 Hz pole is the difference of nearly
    // equal parts of its pole, whose rounding (about 1e-14 of |s|) over a step of 1e-5 would be
    // as large as the derivative's last digits; the truncation error at 1e-4 is near 1e-8.
    for name in ["m_b", "k_sus", "c_sus", "k_tire", "X4"] {
        let k = names.iter().position(|n| *n == name).expect(name);
        check_parameter(&mb, &["th_tF"], &sens, k, 1e-4, &dir);
    }
}

#[test]
fn report_frequencies_move_as_the_derivatives_say() {
    let dir = scratch("report");
    let qc = model_file("quarter_car.mbd");
    let sens = json(&["sensitivity", &qc, "--json"], &dir);
    let (k, p) = (2, 20e3);
    assert_eq!(sens["parameters"][k]["name"], "k_s");
    let h = 1e-5 * p;
    let report = |v: f64| {
        json(
            &[
                "report",
                &qc,
                "--json",
                "--out",
                "r",
                "--set",
                &format!("k_s={v:e}"),
            ],
            &dir,
        )
    };
    let (lo, hi) = (report(p - h), report(p + h));
    for (r, m) in sens["modes"].as_array().unwrap().iter().enumerate() {
        let fd = (f(&hi["frequencies_hz"][r]) - f(&lo["frequencies_hz"][r])) / (2.0 * h);
        close(
            "d f / d k_s",
            f(&m["d_frequency_hz"][k]),
            fd,
            f(&m["frequency_hz"]),
            p,
        );
    }
    for (r, s) in sens["poles"].as_array().unwrap().iter().enumerate() {
        let (a, b) = (&lo["damped_modes"][r], &hi["damped_modes"][r]);
        let fd = (f(&b["frequency_hz"]) - f(&a["frequency_hz"])) / (2.0 * h);
        close(
            "d f_n / d k_s",
            f(&s["d_natural_frequency_hz"][k]),
            fd,
            f(&s["natural_frequency_hz"]),
            p,
        );
        let fd = (f(&b["damping_ratio"]) - f(&a["damping_ratio"])) / (2.0 * h);
        close(
            "d zeta / d k_s",
            f(&s["d_damping_ratio"][k]),
            fd,
            f(&s["damping_ratio"]),
            p,
        );
    }
}

#[test]
fn declared_ranges_normalize_the_frequency_derivatives() {
    let dir = scratch("ranges");
    let text = std::fs::read_to_string(model_file("quarter_car.mbd"))
        .unwrap()
        .replace(
            "param k_s = 20e3  N/m ",
            "param k_s = 20e3  N/m in [1e4, 4e4] ",
        );
    std::fs::write(dir.join("qc.mbd"), text).unwrap();
    let sens = json(&["sensitivity", "qc.mbd", "--json"], &dir);
    let range = &sens["parameters"][2]["range"];
    assert_eq!((f(&range[0]), f(&range[1])), (1e4, 4e4));
    for m in sens["modes"].as_array().unwrap() {
        let n = &m["normalized_d_frequency_hz"];
        let scaled = 3e4 * f(&m["d_frequency_hz"][2]);
        assert!((f(&n[2]) - scaled).abs() <= 4.0 * f64::EPSILON * scaled.abs());
        assert!(n[0].is_null(), "m_s declares no range: {n}");
    }
    let o = Command::new(BIN)
        .args(["sensitivity", "qc.mbd"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let table = String::from_utf8(o.stdout).unwrap();
    let normalized = table
        .split("across the declared ranges")
        .nth(1)
        .expect("a normalized table");
    let rows: Vec<&str> = normalized
        .lines()
        .skip(2)
        .take_while(|l| !l.is_empty())
        .collect();
    assert_eq!(rows.len(), 1, "only k_s has a range: {normalized}");
    assert!(rows[0].trim_start().starts_with("k_s"), "{}", rows[0]);
}

/// A model with closed loops (the bordered formulation): every derivative of the four-bar
/// against `mbody sweep`'s equilibrium, frequencies and poles at `p ± h`.
#[test]
fn four_bar_derivatives_are_central_differences() {
    let dir = scratch("four_bar");
    let fb = model_file("four_bar.mbd");
    let sens = json(&["sensitivity", &fb, "--json"], &dir);
    let params = sens["parameters"].as_array().unwrap().len();
    assert_eq!(params, 6);
    assert_eq!(sens["modes"].as_array().unwrap().len(), 1);
    for k in 0..params {
        check_parameter(&fb, &[], &sens, k, 1e-5, &dir);
    }
}
