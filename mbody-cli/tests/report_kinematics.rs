//! `mbody report FILE --kinematics …`: the suspension's kinematic sweep from the command line.
//! A valid flag gives the sweep that the library's bench gives for the same frame, driver,
//! travel and shock about the reported equilibrium (computed here with
//! `mbody_core::kinematics::Bench`, not through the study); a malformed flag is a usage error
//! (exit 2) that says what is wrong and what the form is, before any analysis; a name the model
//! does not have is a usage error that lists the names it has.

use mbody_compiler::EvaluatedModel;
use mbody_core::Model;
use mbody_core::kinematics::{Bench, Travel};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_mbody");

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace")
        .to_path_buf()
}

fn mbody(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(workspace())
        .output()
        .expect("the mbody binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The Horst-link bike's sweep: the chainstay from its reference angle through 0.36 rad.
const SWEEP: &str = "frame=frame,driver=th_cs,travel=-2.936197:-3.296197:37,axle=seatstay.axle,\
                     shock=frame.shock_mount:rocker.eye,rate=k_shock,free-length=L_shock";

/// A short study of the Horst-link bike with `kinematics` as the flag's value.
fn report(kinematics: &str, out: &Path) -> Output {
    mbody(&[
        "report",
        "models/horst_link.mbd",
        "--pin",
        "th_tF",
        "--speed",
        "5",
        "--t-end",
        "0.2",
        "--kinematics",
        kinematics,
        "--json",
        "--out",
        out.to_str().unwrap(),
    ])
}

fn out_dir(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "mbody-report-kinematics-{name}-{}",
        std::process::id()
    ))
}

#[test]
fn the_flag_gives_the_benchs_sweep_about_the_equilibrium() {
    let dir = out_dir("valid");
    let o = report(SWEEP, &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_str(&String::from_utf8_lossy(&o.stdout)).expect("JSON");
    let k = &json["kinematics"];
    assert_eq!(k["frame"], "frame");
    assert_eq!(k["driver"], "th_cs");
    assert!(k["not_computed"].is_null(), "{}", k["not_computed"]);

    let text = std::fs::read_to_string(workspace().join("models/horst_link.mbd")).unwrap();
    let model = EvaluatedModel::compile(&text).expect("the model compiles");
    let p = model.params();
    let info = model.info();
    let q: Vec<f64> = info
        .coordinates
        .iter()
        .map(|c| {
            json["equilibrium"][c.name.as_str()]
                .as_f64()
                .expect("a coordinate")
        })
        .collect();
    let bench = Bench::holding_body(info, "frame", "th_cs").unwrap();
    let travel = Travel {
        from: -2.936197,
        to: -3.296197,
        positions: 37,
    };
    let sweep = bench.sweep(&model, &p, &q, &travel).unwrap();
    let shock = sweep.distance("frame.shock_mount", "rocker.eye").unwrap();
    let drivers = k["driver_values"].as_array().unwrap();
    let lengths = k["shock_length"].as_array().unwrap();
    assert_eq!(drivers.len(), 37);
    assert_eq!(lengths.len(), 37);
    for (i, (d, l)) in drivers.iter().zip(lengths).enumerate() {
        let d = d.as_f64().unwrap();
        assert!((d - sweep.positions[i].driver).abs() < 1e-12, "{i}: {d}");
        let l = l.as_f64().unwrap();
        assert!(
            (l - shock.value[i]).abs() < 1e-9,
            "{i}: {l} vs {}",
            shock.value[i]
        );
    }
    assert!((drivers[0].as_f64().unwrap() + 2.936197).abs() < 1e-12);
    assert!((drivers[36].as_f64().unwrap() + 3.296197).abs() < 1e-12);
    // The equilibrium is told as the loop model's: the bordered system, the residual with the
    // multipliers, the first Newton converged (no settling run).
    assert_eq!(json["equilibrium_settled"], false);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.contains("with the closed loops solves"),
        "the loop equilibrium"
    );
    assert!(
        html.contains("−(Q_static − Φ_qᵀλ) there"),
        "the loop residual's column"
    );
    assert!(
        html.contains("Linearization with the closed loops"),
        "the reduced form"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_malformed_flag_is_a_usage_error_that_shows_the_form() {
    let dir = out_dir("malformed");
    let cases = [
        (SWEEP.replace("axle=", "wheel="), "unknown key `wheel`"),
        (SWEEP.replace(",rate=k_shock", ""), "rate missing"),
        (
            SWEEP.replace("-3.296197:37", "-3.296197:many"),
            "travel needs FROM:TO:POSITIONS",
        ),
        (
            SWEEP.replace("frame.shock_mount:rocker.eye", "frame.shock_mount"),
            "shock needs EYE:EYE",
        ),
        (format!("{SWEEP},driver=th_ss"), "`driver` is given twice"),
        ("frame".to_string(), "`frame` is no KEY=VALUE"),
    ];
    for (flag, expected) in cases {
        let o = report(&flag, &dir);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(expected), "{flag}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    let o = mbody(&["report", "models/horst_link.mbd", "--kinematics"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--kinematics needs frame=BODY"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.exists(), "no report for a bad command line");
}

#[test]
fn a_name_the_model_does_not_have_is_a_usage_error_that_lists_the_names() {
    let dir = out_dir("names");
    let cases = [
        (
            SWEEP.replace("frame=frame", "frame=chassis"),
            "no body is named `chassis`",
        ),
        (
            SWEEP.replace("driver=th_cs", "driver=th_x"),
            "no coordinate is named `th_x`",
        ),
        (
            SWEEP.replace("axle=seatstay.axle", "axle=seatstay.hub"),
            "no point is named `seatstay.hub`",
        ),
        (
            SWEEP.replace("rate=k_shock", "rate=k_coil"),
            "no parameter is named `k_coil`",
        ),
    ];
    for (flag, expected) in cases {
        let o = report(&flag, &dir);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(expected), "{flag}: {e}");
    }
    let _ = std::fs::remove_dir_all(dir);
}
