//! `mbody report`, `info` and `linearize` of the model files against the same work done
//! in-process on the generated code of `mbody::model!`: the study's JSON value by value (the
//! comparison of the facade's `tests/study_evaluated.rs`), the model information field by field,
//! the linear model to 1e-12 relative per matrix; and bad input: exit codes and messages.

#[path = "../../tests/common/agree.rs"]
mod agree;
#[path = "../../examples/support/mudbike_study.rs"]
mod mudbike_study;
#[allow(dead_code)]
#[path = "../../tests/common/study.rs"]
mod study;

use agree::{Count, same, study_json};
use mbody::core::{EquilibriumOptions, Linearization, Model, find_equilibrium};
use mbody::study::StudyOptions;
use nalgebra::DMatrix;
use serde_json::Value;
use std::process::{Command, Output};
use study::zoo_options;

mbody::model!("../models/mudbike.mbd");
mbody::model!("../models/pendulum.mbd");
mbody::model!("../models/rolling_disk.mbd");
mbody::model!("../models/two_mass_chain.mbd");
mbody::model!("../models/bicycle_suspension.mbd");
mbody::model!("../models/quarter_car.mbd");
mbody::model!("../models/half_car.mbd");
mbody::model!("../models/half_car_wheels.mbd");
mbody::model!("../models/double_pendulum.mbd");
mbody::model!("../models/cart_pendulum.mbd");
mbody::model!("../models/cart_pendulum_inverted.mbd");
mbody::model!("../models/ostrad_adagio.mbd");
mbody::model!("../models/radical.mbd");

/// `mbody ARGS`, run in this crate's directory (the model files are `../models/NAME`, the path
/// that `mbody::model!` above was given, so that the model's source names agree).
fn mbody(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mbody"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run mbody")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh output directory for one report.
fn out_dir(name: &str) -> String {
    let dir = std::env::temp_dir().join(format!(
        "mbody-cli-model-files-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir.display().to_string()
}

/// The command-line options of `zoo_options(wheelbase, tire_radius, point, pinned)`.
fn zoo_args(
    wheelbase: Option<&str>,
    tire_radius: Option<&str>,
    point: &str,
    pinned: &[&str],
) -> Vec<String> {
    let mut a: Vec<String> = [
        "--speed", "1", "--speed", "5", "--speed", "10", "--step", "0.05",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.extend(["--t-end=1.5", "--dt=0.001", "--roads=A,C"].map(String::from));
    a.extend(["--comfort".to_string(), point.to_string()]);
    if let Some(w) = wheelbase {
        a.extend(["--wheelbase".to_string(), w.to_string()]);
    }
    if let Some(r) = tire_radius {
        a.extend(["--tire-radius".to_string(), r.to_string()]);
    }
    for p in pinned {
        a.extend(["--pin".to_string(), p.to_string()]);
    }
    a
}

/// `mbody report ../models/FILE --json ARGS` against the study of the generated `model` with
/// `options`.
fn report_agrees<M: mbody::core::derivatives::ParameterDerivatives>(
    model: &M,
    file: &str,
    args: &[String],
    options: &StudyOptions,
) -> Count {
    let path = format!("../models/{file}");
    let out = out_dir(file);
    let mut all = vec!["report", &path, "--json", "--out", &out];
    all.extend(args.iter().map(String::as_str));
    let o = mbody(&all);
    assert_eq!(o.status.code(), Some(0), "{file}: {}", stderr(&o));
    let mut got: Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    let files = got
        .as_object_mut()
        .and_then(|j| j.remove("files"))
        .expect("files");
    assert!(
        files.as_array().is_some_and(|f| f
            .iter()
            .any(|f| f.as_str().is_some_and(|f| f.ends_with("report.html")))),
        "{file}: {files}"
    );
    assert!(std::path::Path::new(&out).join("report.html").is_file());
    let mut count = Count::default();
    same(file, &got, &study_json(model, options), &mut count);
    assert!(
        count.numbers > 10 * model.info().dof(),
        "{file}: {} numbers",
        count.numbers
    );
    let _ = std::fs::remove_dir_all(&out);
    count
}

/// A zoo model through `report_agrees` with the zoo's options.
fn zoo<M: mbody::core::derivatives::ParameterDerivatives>(
    model: &M,
    file: &str,
    wheelbase: Option<(&str, &str)>,
    tire_radius: Option<&str>,
    point: &str,
) -> Count {
    let w = wheelbase.map(|(a, b)| format!("{a},{b}"));
    report_agrees(
        model,
        file,
        &zoo_args(w.as_deref(), tire_radius, point, &[]),
        &zoo_options(wheelbase, tire_radius, point, &[]),
    )
}

#[test]
fn every_model_file_is_reported_as_compiled() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".mbd"))
        .collect();
    files.sort();
    assert_eq!(
        files.len(),
        18,
        "a model file was added: add it below and here"
    );
    // Loop models: the study takes them (equilibrium with joint forces, the linearization in
    // the independent directions); `tests/study_evaluated.rs` compares their numbers with the
    // generated model's.
    for file in [
        "bicycle_suspension_linkage.mbd",
        "four_bar.mbd",
        "horst_link.mbd",
        "pendulum_loop.mbd",
        "slider_crank.mbd",
    ] {
        let path = format!("../models/{file}");
        let o = mbody(&["report", &path, "--json", "--out", &out_dir(file)]);
        assert_eq!(o.status.code(), Some(0), "{file}: {}", stderr(&o));
        let json: Value = serde_json::from_slice(&o.stdout)
            .unwrap_or_else(|e| panic!("{file}: {e}: {}", String::from_utf8_lossy(&o.stdout)));
        assert!(json["equilibrium"].is_object(), "{file}: {json}");
    }
    assert!(zoo(&QuarterCar, "quarter_car.mbd", None, Some("r"), "chassis").nonlinear > 0);
    zoo(
        &HalfCar,
        "half_car.mbd",
        Some(("car.front_axle", "car.rear_axle")),
        None,
        "car.seat",
    );
    let wheels = Some(("front_wheel", "rear_wheel"));
    assert!(
        zoo(
            &HalfCarWheels,
            "half_car_wheels.mbd",
            wheels,
            Some("r"),
            "car.seat"
        )
        .nonlinear
            > 0
    );
    zoo(
        &BicycleSuspension,
        "bicycle_suspension.mbd",
        wheels,
        Some("r_w"),
        "rider",
    );
    zoo(
        &OstradAdagio,
        "ostrad_adagio.mbd",
        wheels,
        Some("r_fw"),
        "frame.seat",
    );
    zoo(&Radical, "radical.mbd", wheels, Some("r_fw"), "frame.seat");
    zoo(&Pendulum, "pendulum.mbd", None, None, "bar");
    zoo(&Disk, "rolling_disk.mbd", None, None, "disk");
    zoo(&Chain, "two_mass_chain.mbd", None, None, "a");
    zoo(
        &DoublePendulum,
        "double_pendulum.mbd",
        None,
        None,
        "lower.tip",
    );
    zoo(&CartPendulum, "cart_pendulum.mbd", None, None, "bar.tip");
    zoo(
        &CartPendulumInverted,
        "cart_pendulum_inverted.mbd",
        None,
        None,
        "bar.tip",
    );
}

#[test]
fn the_mud_bike_with_the_examples_options() {
    let args: Vec<String> = [
        "--pin",
        "th_tF",
        "--wheelbase",
        "front_tire,rear_tire",
        "--speed",
        "1",
        "--speed",
        "5",
        "--step",
        "0.1",
        "--t-end",
        "1",
        "--tire-radius",
        "r_tire",
        "--comfort",
        "rider",
        "--roads",
        "A,B,C,D",
        "--max-distance",
        "front_rim,front_tire,0.1",
        "--max-distance",
        "rear_rim,rear_tire,0.1",
        "--range",
        "th_f,-0.5,0.5",
    ]
    .map(String::from)
    .to_vec();
    let mut o = mudbike_study::options();
    o.speeds = vec![1.0, 5.0];
    o.step.grid.t_end = 1.0;
    assert!(report_agrees(&MudBike, "mudbike.mbd", &args, &o).nonlinear > 0);
}

#[test]
fn the_readme_quarter_car_defaults() {
    // No option: the defaults of a model file (steps of 0.05 m at 1, 5, 10 m/s over 3 s, no
    // tire radius, no comfort).
    let mut o = zoo_options(None, None, "chassis", &[]);
    o.comfort = None;
    o.step.grid = mbody::core::SampleGrid::default();
    report_agrees(&QuarterCar, "quarter_car.mbd", &[], &o);
}

#[test]
fn an_unstable_model_is_reported_unstable() {
    let o = mbody(&[
        "report",
        "../models/cart_pendulum_inverted.mbd",
        "--out",
        &out_dir("unstable"),
        "--t-end",
        "0.2",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("unstable"), "{text}");
}

#[test]
fn bad_input_is_named() {
    let file = "../models/quarter_car.mbd";
    let cases: [(&[&str], &str); 5] = [
        (&["report", file, "--set", "nope=1"], "nope"),
        (&["report", file, "--set", "m_s=heavy"], "heavy"),
        (&["report", file, "--set", "m_s=0"], "m_s"),
        (&["report", file, "--comfort", "seat"], "seat"),
        (&["linearize", file, "--set", "m_u=-1"], "m_u"),
    ];
    for (args, named) in cases {
        let o = mbody(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(named), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    let broken = std::env::temp_dir().join(format!("mbody-cli-broken-{}.mbd", std::process::id()));
    // The line after `model` must be its description.
    std::fs::write(&broken, "model Broken\nbody b {\n}\n").unwrap();
    for sub in ["report", "info", "linearize"] {
        let o = mbody(&[sub, &broken.display().to_string()]);
        assert_eq!(o.status.code(), Some(1), "{sub}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(".mbd:2:1: syntax error") && e.contains("^^^^"),
            "{sub}: {e}"
        );
    }
    let _ = std::fs::remove_file(broken);
}

#[test]
fn info_is_the_model_information() {
    for (file, info) in [
        ("quarter_car.mbd", QuarterCar.info()),
        ("mudbike.mbd", MudBike.info()),
    ] {
        let o = mbody(&["info", &format!("../models/{file}"), "--json"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let j: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["name"], info.name.as_str());
        assert_eq!(j["dof"], info.dof());
        let names = |key: &str| -> Vec<String> {
            j[key]
                .as_array()
                .unwrap()
                .iter()
                .map(|s| s["name"].as_str().unwrap().to_string())
                .collect()
        };
        assert_eq!(names("coordinates"), info.coordinate_names());
        assert_eq!(names("inputs"), info.input_names());
        let params: Vec<String> = info.params.iter().map(|p| p.name.clone()).collect();
        assert_eq!(names("parameters"), params);
        for (p, s) in j["parameters"].as_array().unwrap().iter().zip(&info.params) {
            assert_eq!(p["default"].as_f64(), Some(s.default), "{}", s.name);
            assert_eq!(p["si_unit"], s.si_unit.as_str());
        }
        let terms = j["energy_terms"].as_array().unwrap();
        assert_eq!(terms.len(), info.energy_terms.len());
        for (t, e) in terms.iter().zip(&info.energy_terms) {
            assert_eq!(
                (t["kind"].as_str(), t["formula"].as_str()),
                (Some(e.kind.as_str()), Some(e.formula.as_str()))
            );
        }
        let ops = j["op_counts"].as_array().unwrap();
        assert_eq!(ops.len(), info.op_counts.len());
        for (c, e) in ops.iter().zip(&info.op_counts) {
            assert_eq!(c["function"], e.function.as_str());
            assert_eq!(c["operations"], e.operations);
        }
        let text = mbody(&["info", &format!("../models/{file}")]);
        let text = String::from_utf8_lossy(&text.stdout);
        assert!(text.starts_with(&info.structure_summary()), "{text}");
    }
}

/// The matrix `key` of the JSON, with its row and column names.
fn read(j: &Value, rows: &[String], columns: &[String]) -> DMatrix<f64> {
    let names = |v: &Value| -> Vec<String> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(names(&j["rows"]), rows);
    assert_eq!(names(&j["columns"]), columns);
    let values: Vec<Vec<f64>> = j["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(values.len(), rows.len());
    DMatrix::from_fn(rows.len(), columns.len(), |i, k| values[i][k])
}

/// `a` equals `b` to 1e-12 relative to the larger norm.
fn close(what: &str, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let scale = a.norm().max(b.norm()).max(f64::MIN_POSITIVE);
    assert!((a - b).norm() <= 1e-12 * scale, "{what}: {a} against {b}");
}

/// `mbody linearize` of `file` against the linearization of the generated `model`.
fn linearize_agrees<M: Model>(model: &M, file: &str, pin: &[&str]) {
    let path = format!("../models/{file}");
    let mut args = vec!["linearize", &path];
    for p in pin {
        args.extend(["--pin", p]);
    }
    let o = mbody(&args);
    assert_eq!(o.status.code(), Some(0), "{file}: {}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = model.params();
    let mut eo = EquilibriumOptions::default();
    for name in pin {
        eo = eo.pin(name);
    }
    let eq = find_equilibrium(model, &p, &eo).unwrap();
    let lin = Linearization::at_equilibrium(model, &p, &eq).unwrap();
    let (q, u) = (&lin.coordinates, &lin.inputs);
    for (key, m, cols) in [
        ("M", &lin.mass, q),
        ("K", &lin.stiffness, q),
        ("C", &lin.damping, q),
        ("B_u", &lin.b_u, q),
        ("B_ud", &lin.b_ud, q),
    ] {
        let cols = if key.starts_with('B') { u } else { cols };
        close(&format!("{file} {key}"), &read(&j[key], q, cols), m);
    }
    // The first-order form, built here from M, K, C, B_u, B_ud by a solve of its own.
    let n = q.len();
    let minv = lin.mass.clone().try_inverse().unwrap();
    let states: Vec<String> = q
        .iter()
        .cloned()
        .chain(q.iter().map(|c| format!("{c}_dot")))
        .collect();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n))
        .copy_from(&(-&minv * &lin.stiffness));
    a.view_mut((n, n), (n, n))
        .copy_from(&(-&minv * &lin.damping));
    let rates = lin.b_ud.iter().any(|&v| v != 0.0);
    let inputs: Vec<String> = if rates {
        u.iter()
            .cloned()
            .chain(u.iter().map(|c| format!("{c}_dot")))
            .collect()
    } else {
        u.clone()
    };
    let mut b = DMatrix::zeros(2 * n, inputs.len());
    b.view_mut((n, 0), (n, u.len()))
        .copy_from(&(&minv * &lin.b_u));
    if rates {
        b.view_mut((n, u.len()), (n, u.len()))
            .copy_from(&(&minv * &lin.b_ud));
    }
    let ss = &j["state_space"];
    close(&format!("{file} A"), &read(&ss["A"], &states, &states), &a);
    close(&format!("{file} B"), &read(&ss["B"], &states, &inputs), &b);
    close(
        &format!("{file} C"),
        &read(&ss["C"], &states, &states),
        &DMatrix::identity(2 * n, 2 * n),
    );
    assert_eq!(read(&ss["D"], &states, &inputs).amax(), 0.0);
    let q0: Vec<f64> = j["q0"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    close(
        &format!("{file} q0"),
        &DMatrix::from_row_slice(1, n, &q0),
        &DMatrix::from_row_slice(1, n, &lin.q0),
    );
}

#[test]
fn linearize_is_the_linearization() {
    linearize_agrees(&QuarterCar, "quarter_car.mbd", &[]);
    linearize_agrees(&MudBike, "mudbike.mbd", &["th_tF"]);
    linearize_agrees(&Pendulum, "pendulum.mbd", &[]);
    linearize_agrees(&HalfCarWheels, "half_car_wheels.mbd", &[]);
}
