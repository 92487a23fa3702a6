//! The bicycle study example's command line (`examples/support/bicycle_cli.rs`, called as the
//! example calls it), its numbers checked against separate computations:
//!
//! - the static tire loads carry the weight (the masses of the model file times `g`) and its
//!   moment about the origin (the bodies' centres at the printed equilibrium, from the model's
//!   points): the whole bicycle's free-body diagram;
//! - the linear model's time-domain saddle `a_w` against the frequency domain on the same road:
//!   the road rebuilt here from its class, length and seed, each line times the tire envelope's
//!   `sin(πnℓ)/(πnℓ)` with `ℓ` the mean of the tires' chords `2√(2rδ − δ²)` at the printed
//!   static loads, the linearization's response per line (`frequency_response`), the digital
//!   `Wk` filter's own response and the road interpolant's `sinc²` per line,
//!   `a_w² = Σ |W_d H_a|² sinc⁴ (H Aₖ)²/2`; and against the printed analog line sum within the
//!   filter's deviation and the interpolation's `(ωT)²/12`;
//! - the linear wheel loads average to the static loads over a whole road period (every line
//!   averages to zero; a constant road offset lifts the bicycle rigidly), and the nonlinear
//!   ones together to the weight;
//! - on a nearly smooth road no tire lifts off or lets go, in either model;
//! - JSON keys per bicycle, the report's files, `--help`, bad input (exit 2, saying what is
//!   valid).

use std::f64::consts::PI;
use std::path::PathBuf;

use mbody::core::{
    EquilibriumOptions, FrequencyWeighting, Linearization, Model, Parameters, PointJacobian,
    RandomRoadOptions, RoadClass, State, WeightingFilter, find_equilibrium, frequency_response,
    horizontal_distance, random_road,
};
use serde_json::Value;

#[path = "../examples/support/bicycle_cli.rs"]
mod bicycle_cli;
#[path = "../examples/support/bicycle_paper.rs"]
mod bicycle_paper;
#[path = "../examples/support/bicycle_report.rs"]
mod bicycle_report;
#[path = "../examples/support/bicycle_ride.rs"]
mod bicycle_ride;
#[path = "../examples/support/bicycle_study.rs"]
mod bicycle_study;

mbody::model!("models/ostrad_adagio.mbd");
mbody::model!("models/radical.mbd");

fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run(args: &[&str]) -> (i32, String, String) {
    let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    let (mut o, mut e) = (Vec::new(), Vec::new());
    let code = bicycle_cli::main(&OstradAdagio, &Radical, &args, &mut o, &mut e);
    (
        code,
        String::from_utf8(o).expect("utf8"),
        String::from_utf8(e).expect("utf8"),
    )
}

fn json(args: &[&str], dir: &str) -> Value {
    let out = temp_dir(dir);
    let out = out.to_str().expect("path");
    let mut all = vec!["--json", "--out", out];
    all.extend_from_slice(args);
    let (code, stdout, stderr) = run(&all);
    assert_eq!(code, 0, "{stderr}");
    serde_json::from_str(&stdout).expect("stdout is one JSON object")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn equilibrium<M: Model>(model: &M, j: &Value) -> Vec<f64> {
    model
        .info()
        .coordinates
        .iter()
        .map(|c| f(&j["equilibrium"][&c.name]))
        .collect()
}

/// The printed tire loads against the bicycle's free-body diagram.
fn loads_balance<M: Model>(model: &M, j: &Value) {
    let p = model.params();
    let g = p.get("g").unwrap();
    let q = equilibrium(model, j);
    let info = model.info();
    let mut xy = vec![0.0; 2 * info.points.len()];
    model
        .points(&p, &State::configuration(&q), &mut model.scratch(), &mut xy)
        .unwrap();
    let x = |name: &str| xy[2 * info.point_index(name).expect(name)];
    let bodies = [
        ("frame", "m_cf"),
        ("rider", "m_r"),
        ("front_arm", "m_fs"),
        ("rear_arm", "m_rs"),
    ];
    let weight: f64 = bodies.iter().map(|(_, m)| g * p.get(m).unwrap()).sum();
    let moment: f64 = bodies
        .iter()
        .map(|(b, m)| g * p.get(m).unwrap() * x(b))
        .sum();
    let (front, rear) = (
        f(&j["wheels"]["front"]["load_N"]),
        f(&j["wheels"]["rear"]["load_N"]),
    );
    assert!(
        (front + rear - weight).abs() < 1e-9 * weight,
        "loads {front} + {rear} against the weight {weight}"
    );
    let (xf, xr) = (x("front_wheel"), x("rear_wheel"));
    let arm = xf - xr;
    assert!(
        (front * xf + rear * xr - moment).abs() < 1e-9 * weight * arm,
        "moment of the loads {} against the weight's {moment}",
        front * xf + rear * xr
    );
    assert!((f(&j["weight_N"]) - weight).abs() < 1e-12 * weight);
}

#[test]
fn radical_on_old_asphalt_statics_and_the_tie_between_time_and_frequency_domain() {
    let j = json(
        &["--bike", "radical", "--surface", "old_asphalt"],
        "bicycle_radical",
    );
    assert!(
        j.get("ostrad_adagio").is_none(),
        "only the bicycle asked for"
    );
    let b = &j["radical"];
    assert_eq!(b["name"], "Radical");
    loads_balance(&Radical, b);
    let files: Vec<&str> = j["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for name in [
        "report.html",
        "summary.txt",
        "study.json",
        "radical_wheel_loads.svg",
    ] {
        let file = files
            .iter()
            .find(|f| f.ends_with(name))
            .unwrap_or_else(|| panic!("{name} in {files:?}"));
        assert!(std::fs::metadata(file).unwrap().len() > 100, "{file}");
    }

    let ride = &b["rides"][0];
    assert_eq!(ride["surface"], "old_asphalt");
    // The middle of the paper's 6.94-7.5 m/s (Fig. 7).
    let v = 7.22;
    assert_eq!(f(&ride["speed_m_s"]), v);

    // The linearization, the road and the wheelbase, rebuilt here.
    let p = Radical.params();
    let eq = find_equilibrium(
        &Radical,
        &p,
        &EquilibriumOptions {
            pinned: vec!["x_cf".into()],
            ..EquilibriumOptions::default()
        },
    )
    .unwrap();
    let lin = Linearization::at_equilibrium(&Radical, &p, &eq).unwrap();
    let jac = PointJacobian::of(&Radical, &p, &eq.q).unwrap();
    let b_w = horizontal_distance(&Radical, &p, &eq.q, "front_wheel", "rear_wheel").unwrap();
    assert!((f(&ride["wheelbase_m"]) - b_w).abs() < 1e-12);
    let road = random_road(&RandomRoadOptions {
        class: RoadClass::B,
        length: 20.0,
        band: RoadClass::SPATIAL_BAND,
        seed: 2002,
    })
    .unwrap();
    // The tire envelope's contact length from the printed static loads.
    let mut ell = 0.0;
    for (side, k, r) in [("front", "k_ft", "r_fw"), ("rear", "k_rt", "r_rw")] {
        let delta = f(&b["wheels"][side]["load_N"]) / p.get(k).unwrap();
        let r = p.get(r).unwrap();
        ell += (2.0 * (2.0 * r * delta - delta * delta).sqrt()) / 2.0;
    }
    assert!(
        (f(&ride["road"]["contact_length_m"]) - ell).abs() < 1e-12,
        "{ell}"
    );
    let dt = f(&ride["sample_interval_s"]);
    let t_road = 8.0 * dt;
    let filter = WeightingFilter::new(FrequencyWeighting::Wk, 1.0 / dt).unwrap();
    let k = Radical.info().point_index("frame.seat").unwrap();
    let jy = jac.jacobian.row(2 * k + 1);
    let (mut digital, mut analog) = (0.0, 0.0);
    for (&n, &a) in road.frequencies().iter().zip(road.amplitudes()) {
        let a = a * (PI * n * ell).sin() / (PI * n * ell);
        let fr = v * n;
        let x = frequency_response(&lin, &[0.0, b_w / v], fr).unwrap();
        let w = 2.0 * PI * fr;
        let acc: mbody::core::Complex<f64> = jy.iter().zip(x.iter()).map(|(j, xi)| *xi * *j).sum();
        let acc = acc.norm() * w * w;
        let sinc = (PI * fr * t_road).sin() / (PI * fr * t_road);
        digital += (filter.response(fr).norm() * acc * sinc * sinc * a).powi(2) / 2.0;
        analog += (FrequencyWeighting::Wk.gain(fr) * acc * a).powi(2) / 2.0;
    }
    let (digital, analog) = (digital.sqrt(), analog.sqrt());
    let time = f(&ride["linear"]["saddle_wk"]["a_w"]);
    // The run starts from the linear periodic steady state of the exact road; its 1 ms
    // interpolant and the Wk filter's own start (it forgets it like e^(-1.78 t), 6e-5 after the
    // 5.5 s of two periods) are what is left.
    let rel = (time - digital).abs() / digital;
    assert!(
        rel < 1e-3,
        "linear time domain {time} against the digital line sum {digital}: {rel:e}"
    );
    eprintln!(
        "saddle a_w: time domain {time}, digital line sum {digital} ({rel:e}), analog {analog}"
    );
    let printed = f(&ride["frequency_domain"]["saddle_wk_lines"]);
    assert!(
        (printed - analog).abs() < 1e-9 * analog,
        "{printed} {analog}"
    );
    let bound = filter.max_error() + (2.0 * PI * 2.83 * v * t_road).powi(2) / 12.0 + 1e-3;
    assert!(
        (time - printed).abs() / printed < bound,
        "time {time} against the analog lines {printed}, bound {bound:e}"
    );

    // The wheel loads over one whole period.
    for side in ["front", "rear"] {
        let w = &ride["linear"]["wheels"][side];
        let (mean, st) = (f(&w["mean_N"]), f(&w["static_N"]));
        assert_eq!(st, f(&b["wheels"][side]["load_N"]));
        assert!(
            (mean - st).abs() < 1e-3 * st,
            "{side}: linear mean load {mean} against the static {st}"
        );
    }
    let total = f(&ride["nonlinear"]["wheels"]["front"]["mean_N"])
        + f(&ride["nonlinear"]["wheels"]["rear"]["mean_N"]);
    let weight = f(&b["weight_N"]);
    assert!(
        (total - weight).abs() < 1e-2 * weight,
        "nonlinear mean loads {total} against the weight {weight}"
    );
}

#[test]
fn ostrad_on_a_nearly_smooth_road_keeps_its_tires_down() {
    let j = json(
        &[
            "--bike",
            "ostrad_adagio",
            "--surface",
            "old_asphalt",
            "--scale",
            "0.01",
        ],
        "bicycle_ostrad_smooth",
    );
    assert!(j.get("radical").is_none());
    let b = &j["ostrad_adagio"];
    loads_balance(&OstradAdagio, b);
    let ride = &b["rides"][0];
    assert!(f(&ride["road"]["rms_height_m"]) < 1e-4);
    for model in ["linear", "nonlinear"] {
        for side in ["front", "rear"] {
            let w = &ride[model]["wheels"][side];
            assert_eq!(f(&w["lift_off_s"]), 0.0, "{model} {side}");
            assert_eq!(f(&w["clamped_s"]), 0.0, "{model} {side}");
            assert!(f(&w["min_N"]) > 0.5 * f(&w["static_N"]), "{model} {side}");
        }
    }
    assert_eq!(f(&ride["contact_events"]), 0.0);
}

#[test]
fn help_and_bad_input() {
    let (code, out, _) = run(&["--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("--bike NAME") && out.contains("serve --bike NAME"));
    for (args, says) in [
        (vec!["--bogus"], "unknown option"),
        (vec!["--bike", "bmx"], "valid: ostrad_adagio, radical"),
        (vec!["--surface", "gravel"], "valid: old_asphalt, concrete"),
        (vec!["--scale", "-1"], "expected a factor from 0 to 4"),
        (vec!["--scale", "5"], "expected a factor from 0 to 4"),
        (vec!["--scale", "big"], "is not a number"),
        (vec!["--length", "0"], "from 10 to 1000"),
        (vec!["--length", "1e9"], "from 10 to 1000"),
        (vec!["--seed", "1.5"], "whole number"),
        (vec!["--out"], "needs a value"),
        (vec!["--json=yes"], "takes no value"),
        (vec!["serve"], "serve needs --bike"),
        (vec!["serve", "--bike", "bmx"], "unknown bicycle"),
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
