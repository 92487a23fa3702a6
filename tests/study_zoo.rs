//! Every model of `models/` through the whole study: `study::run` with step cases at several
//! speeds, ride comfort where a point is named and the nonlinear run, the report files, the
//! JSON, the terminal summary and the page's compute endpoint. No panic, no empty figure, and
//! an honest answer: what does not apply is skipped with the reason said in the report, the
//! JSON and on the page. The settled states are checked against the statics of each vehicle
//! (a road step of height Y lifts every height by Y), the verdicts against the physics (the
//! inverted cart pendulum is unstable along its angle), and the bad parameters of the mud bike
//! (a negative suspension stiffness, gravity upwards, a frame without mass) give a typed
//! answer in bounded work.

mod common;
mod serve_support;

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::time::Duration;

use common::study::{SPEEDS, Y, zoo_options as options};
use mbody::cli;
use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::{AnalysisError, Model, Parameters};
use mbody::serve::ServeOptions;
use mbody::study::steps::NO_INPUTS;
use mbody::study::{Study, StudyError, StudyOptions, run, steps};
use serde_json::Value;

#[path = "../examples/support/mudbike_study.rs"]
mod mudbike_study;

mbody::model!("models/mudbike.mbd");
mbody::model!("models/pendulum.mbd");
mbody::model!("models/rolling_disk.mbd");
mbody::model!("models/two_mass_chain.mbd");
mbody::model!("models/bicycle_suspension.mbd");
mbody::model!("models/quarter_car.mbd");
mbody::model!("models/half_car.mbd");
mbody::model!("models/half_car_wheels.mbd");
mbody::model!("models/double_pendulum.mbd");
mbody::model!("models/cart_pendulum.mbd");
mbody::model!("models/cart_pendulum_inverted.mbd");
mbody::model!("models/ostrad_adagio.mbd");
mbody::model!("models/radical.mbd");
mbody::model!("models/horst_link.mbd");

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mbody-study-zoo-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The whole study of `model` with the command line's steps: run, step responses, files,
/// JSON and summary, with the checks that hold for every model.
fn whole_study<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    options: &StudyOptions,
) -> (Study, Value) {
    let name = &model.info().name;
    let study = run(model, p, options).unwrap_or_else(|e| panic!("{name}: {e}"));
    let dir = out_dir(name);
    let files = study
        .write_files(&dir)
        .unwrap_or_else(|e| panic!("{name}: files: {e}"));
    assert!(
        files.contains(&dir.join("report.html")),
        "{name}: {files:?}"
    );
    for f in &files {
        let bytes = std::fs::read(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(!bytes.is_empty(), "{name}: empty file {}", f.display());
        if f.extension().is_some_and(|e| e == "svg") {
            let text = String::from_utf8(bytes).expect("SVG is text");
            assert!(
                text.contains("<svg") && text.contains("</svg>"),
                "{}",
                f.display()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    // Every step case is computed or says why not.
    for c in &study.steps {
        let a = &c.analysis;
        assert!(
            !c.histories.is_empty() || !a.not_computed.is_empty(),
            "{name} at {} m/s: nothing computed and no reason",
            c.speed
        );
        for h in &c.histories {
            assert!(!h.time.is_empty(), "{name}: an empty history `{}`", h.label);
        }
        if model.info().inputs.is_empty() {
            assert_eq!(a.not_computed, vec![NO_INPUTS.to_string()], "{name}");
        }
    }
    let json = study.to_json();
    let text = json.to_string();
    let back: Value = serde_json::from_str(&text).expect("the JSON parses");
    assert_eq!(back["stable"], Value::Bool(study.is_stable()), "{name}");
    assert_eq!(back["stability"], Value::String(study.stability_sentence()));
    assert_eq!(
        back["on_ground"],
        Value::Bool(study.equilibrium.on_ground())
    );
    let summary = study.summary();
    assert!(
        summary.contains(&study.stability_sentence()[..40]),
        "{name}: the summary states the verdict"
    );
    if model.info().inputs.is_empty() {
        assert!(summary.contains("no inputs"), "{name}");
        assert!(json.get("step_response").is_none_or(|s| {
            s.as_object()
                .is_some_and(|o| o.values().all(|c| c["not_computed"][0] == NO_INPUTS))
        }));
    }
    (study, json)
}

/// The settled deviation of coordinate `name` at speed `v`.
fn settled(study: &Study, v: f64, name: &str) -> f64 {
    let i = study.info.coordinate_index(name).expect("coordinate");
    let c = study.steps.iter().find(|c| c.speed == v).expect("case");
    c.analysis.settled.as_ref().expect("settled")[i]
}

/// A road step of height Y lifts every listed height by Y and turns no listed angle.
fn lifted_by_the_step(study: &Study, heights: &[&str], angles: &[&str]) {
    for &v in &SPEEDS {
        for h in heights {
            let d = settled(study, v, h);
            assert!((d - Y).abs() <= 1e-9 * Y, "{h} settles at {d}, not {Y}");
        }
        for a in angles {
            let d = settled(study, v, a);
            assert!(d.abs() <= 1e-9, "{a} settles at {d}, not 0");
        }
    }
}

fn nonlinear_completed(study: &Study) {
    for c in &study.steps {
        let n = c.analysis.nonlinear.as_ref();
        let n = n.unwrap_or_else(|| panic!("a nonlinear run at {} m/s", c.speed));
        assert_eq!(n.stopped, None, "at {} m/s", c.speed);
        assert!(c.histories.iter().any(|h| h.label == steps::NONLINEAR));
    }
}

#[test]
fn vehicles_with_inputs_settle_a_step_higher() {
    let p = QuarterCarParams::default();
    let (s, _) = whole_study(&QuarterCar, &p, &options(None, Some("r"), "chassis", &[]));
    assert!(s.is_stable() && s.equilibrium.zero_stiffness.is_empty());
    lifted_by_the_step(&s, &["z_s", "z_u"], &[]);
    nonlinear_completed(&s);
    assert!(s.comfort.as_ref().is_some_and(|c| c.cases.len() == 3));
    // The README's quarter car with steps, on the command line: a report and exit 0.
    let dir = out_dir("quarter-car-cli");
    let defaults = cli::Defaults {
        program: "quarter_car".into(),
        out_dir: dir.clone(),
        options: options(None, Some("r"), "chassis", &[]),
    };
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = cli::main(&QuarterCar, &defaults, &[], &mut out, &mut err);
    assert_eq!(code, 0, "{}", String::from_utf8_lossy(&err));
    assert!(dir.join("report.html").is_file());
    let _ = std::fs::remove_dir_all(&dir);

    let p = HalfCarParams::default();
    let o = options(
        Some(("car.front_axle", "car.rear_axle")),
        None,
        "car.seat",
        &[],
    );
    let (s, _) = whole_study(&HalfCar, &p, &o);
    assert!(s.is_stable());
    lifted_by_the_step(&s, &["z"], &["th"]);
    for c in &s.steps {
        let a = &c.analysis;
        assert!(a.not_computed.iter().any(|w| w.contains("no tire radius")));
    }

    let p = HalfCarWheelsParams::default();
    let o = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r"),
        "car.seat",
        &[],
    );
    let (s, _) = whole_study(&HalfCarWheels, &p, &o);
    lifted_by_the_step(&s, &["z", "z_f", "z_r"], &["th"]);
    nonlinear_completed(&s);

    let p = BicycleSuspensionParams::default();
    let o = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r_w"),
        "rider",
        &[],
    );
    let (s, _) = whole_study(&BicycleSuspension, &p, &o);
    assert!(s.is_stable());
    lifted_by_the_step(&s, &["y_cf"], &["th_cf", "phi_fs", "phi_rs", "beta_r"]);

    let p = MudBikeParams::default();
    let mut o = mudbike_study::options();
    o.speeds = vec![1.0, 5.0];
    o.step.grid.t_end = 1.0;
    let (s, json) = whole_study(&MudBike, &p, &o);
    assert!(s.is_stable());
    assert_eq!(json["stable"], true);
    for v in [1.0, 5.0] {
        for h in ["y_f", "y_tF", "y_tB"] {
            let d = settled(&s, v, h);
            assert!((d - 0.1).abs() <= 1e-9 * 0.1, "{h} settles at {d}");
        }
    }
}

/// A stable model without inputs: its comfort is not computed, and says why.
fn stable_without_inputs(s: &Study) {
    assert!(s.is_stable(), "{}", s.stability_sentence());
    let c = s.comfort.as_ref().expect("comfort asked for");
    assert!(
        c.not_computed
            .as_deref()
            .is_some_and(|w| w.contains("no inputs")),
        "{:?}",
        c.not_computed
    );
}

#[test]
fn models_without_inputs_say_they_have_no_responses() {
    let o = |point| options(None, None, point, &[]);
    stable_without_inputs(&whole_study(&Pendulum, &PendulumParams::default(), &o("bar")).0);
    stable_without_inputs(&whole_study(&Disk, &DiskParams::default(), &o("disk")).0);
    stable_without_inputs(&whole_study(&Chain, &ChainParams::default(), &o("a")).0);
    let p = DoublePendulumParams::default();
    stable_without_inputs(&whole_study(&DoublePendulum, &p, &o("lower.tip")).0);
    let (s, json) = whole_study(&CartPendulum, &CartPendulumParams::default(), &o("bar.tip"));
    stable_without_inputs(&s);
    assert_eq!(json["stable"], true);
}

#[test]
fn the_inverted_cart_pendulum_is_unstable_along_its_angle() {
    let (s, json) = whole_study(
        &CartPendulumInverted,
        &CartPendulumInvertedParams::default(),
        &options(None, None, "bar.tip", &[]),
    );
    assert!(!s.is_stable());
    assert_eq!(json["stable"], false);
    let sentence = s.stability_sentence();
    assert!(sentence.contains("UNSTABLE"), "{sentence}");
    let why = s.unstable_reason().expect("a reason");
    assert!(
        why.contains("th"),
        "the divergent direction moves the angle: {why}"
    );
    // Said up front: the report's first note is the verdict.
    let summary = s.summary();
    let first_note = summary.find("NOTE:").expect("a note");
    assert!(
        summary[first_note..].starts_with("NOTE: K has"),
        "{summary}"
    );
    assert!(first_note < summary.find("Part 1").expect("part 1"));
}

/// The Horst-link bike, a model with a closed loop, rests stable with its ring layers unwound:
/// each rim is free on its hub but for the layer's torque 2π k r_rim r_tire sin(θ_tire − θ_rim),
/// so at rest the two angles agree (a stable minimum) or differ by π (a maximum). The report
/// counts the loop's two equations in the degrees of freedom.
#[test]
fn the_horst_link_bike_rests_stable_with_its_loop_counted() {
    let (s, json) = whole_study(
        &HorstLink,
        &HorstLinkParams::default(),
        &options(
            Some(("front_tire", "rear_tire")),
            Some("r_tire"),
            "rider",
            &["th_tF"],
        ),
    );
    assert!(s.is_stable(), "{}", s.stability_sentence());
    assert_eq!(json["stable"], true);
    let q = |name: &str| {
        let e = &s.equilibrium;
        e.q[e.coordinates.iter().position(|c| c == name).expect(name)]
    };
    for (rim, tire) in [("th_F", "th_tF"), ("th_B", "th_tB")] {
        let wound = q(tire) - q(rim);
        assert!(
            wound.sin().abs() < 1e-9 && wound.cos() > 0.0,
            "{rim}, {tire}: the layer is wound by {wound} rad at rest"
        );
    }
    let words = s.summary().split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(words.contains("14 - 2 = 12 degrees of freedom"), "{words}");
}

/// Sends one compute request and reads the answer: (status, JSON body).
fn post(addr: SocketAddr, body: &str) -> (u16, Value) {
    let mut s = TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(120)))
        .expect("timeout");
    let request = format!(
        "POST /api/compute HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\n\r\n{body}",
        body.len()
    );
    s.write_all(request.as_bytes()).expect("request sent");
    let mut answer = Vec::new();
    s.read_to_end(&mut answer).expect("answer read");
    let text = String::from_utf8(answer).expect("UTF-8 answer");
    let (head, body) = text.split_once("\r\n\r\n").expect("a head and a body");
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .expect("a status");
    let v = serde_json::from_str(body).unwrap_or_else(|e| panic!("not JSON ({e}): {body}"));
    (status, v)
}

/// The page of `model` answers a recomputation with its defaults and with `extra`
/// parameters: 200, the same verdict as the study, every step case computed or with notes.
fn page<M: ParameterDerivatives + Sync + 'static>(
    model: &'static M,
    options: StudyOptions,
    requests: &[&str],
) -> Vec<(u16, Value)> {
    let server = serve_support::start(model, ServeOptions::new(options.clone()), None);
    let mut answers = Vec::new();
    for body in ["{}"].iter().chain(requests) {
        let (status, v) = post(server.addr, body);
        if status == 200 {
            let cases = v["steps"]["cases"].as_array().expect("cases");
            assert_eq!(cases.len(), options.speeds.len(), "{body}");
            for c in cases {
                let notes = c["notes"].as_array().expect("notes");
                assert!(c["computed"] == true || !notes.is_empty(), "{c}");
                if c["computed"] == true {
                    assert!(c["plot"].as_str().is_some_and(|p| p.contains("<svg")));
                }
            }
            assert_eq!(
                v["steps"]["applies"],
                Value::Bool(!model.info().inputs.is_empty())
            );
        }
        answers.push((status, v));
    }
    server.stop();
    answers
}

#[test]
fn every_model_on_the_page() {
    let first = |a: Vec<(u16, Value)>| {
        assert_eq!(a[0].0, 200, "{}", a[0].1);
        a[0].1.clone()
    };
    let v = first(page(
        &QuarterCar,
        options(None, Some("r"), "chassis", &[]),
        &[],
    ));
    assert_eq!(v["stability"]["stable"], true);
    let v = first(page(
        &HalfCar,
        options(
            Some(("car.front_axle", "car.rear_axle")),
            None,
            "car.seat",
            &[],
        ),
        &[],
    ));
    assert_eq!(v["stability"]["stable"], true);
    let o = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r"),
        "car.seat",
        &[],
    );
    first(page(&HalfCarWheels, o, &[]));
    let o = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r_w"),
        "rider",
        &[],
    );
    first(page(&BicycleSuspension, o, &[]));
    for v in [
        first(page(&Pendulum, options(None, None, "bar", &[]), &[])),
        first(page(&Disk, options(None, None, "disk", &[]), &[])),
        first(page(&Chain, options(None, None, "a", &[]), &[])),
        first(page(
            &DoublePendulum,
            options(None, None, "lower.tip", &[]),
            &[],
        )),
        first(page(
            &CartPendulum,
            options(None, None, "bar.tip", &[]),
            &[],
        )),
    ] {
        assert_eq!(v["stability"]["stable"], true);
        for c in v["steps"]["cases"].as_array().expect("cases") {
            assert!(
                c["notes"][0]
                    .as_str()
                    .is_some_and(|n| n.contains("no inputs"))
            );
        }
    }
    let v = first(page(
        &CartPendulumInverted,
        options(None, None, "bar.tip", &[]),
        &[],
    ));
    assert_eq!(v["stability"]["stable"], false);
    assert!(
        v["stability"]["static"]
            .as_str()
            .is_some_and(|s| s.contains("UNSTABLE"))
    );
    assert!(
        v["stability"]["unstable"]
            .as_str()
            .is_some_and(|s| s.contains("th"))
    );
}

#[test]
fn the_papers_bicycles_through_the_whole_study_and_the_page() {
    // Waechter, Riess and Zacharias's two bicycles: the whole study, the saddle's comfort, and
    // the page; each rises by the step in its frame height while its angles and the saddle
    // spring settle back.
    let o = || {
        options(
            Some(("front_wheel", "rear_wheel")),
            Some("r_fw"),
            "frame.seat",
            &[],
        )
    };
    let settles = ["z_r", "beta_r", "th_cf", "phi_fs", "phi_rs"];
    let (s, _) = whole_study(&OstradAdagio, &OstradAdagioParams::default(), &o());
    assert!(s.is_stable() && s.equilibrium.on_ground());
    lifted_by_the_step(&s, &["y_cf"], &settles);
    let (s, _) = whole_study(&Radical, &RadicalParams::default(), &o());
    assert!(s.is_stable() && s.equilibrium.on_ground());
    lifted_by_the_step(&s, &["y_cf"], &settles);
    for answers in [page(&OstradAdagio, o(), &[]), page(&Radical, o(), &[])] {
        let (status, v) = &answers[0];
        assert_eq!(*status, 200, "{v}");
        assert_eq!(v["stability"]["stable"], true);
        assert_eq!(v["stability"]["on_ground"], true);
    }
}

fn mudbike(set: &[(&str, f64)]) -> MudBikeParams {
    let mut p = MudBikeParams::default();
    for (name, v) in set {
        p.set(name, *v).expect("a parameter");
    }
    p
}

/// A negative stiffness is no physical model: the study refuses it before any analysis,
/// naming the parameter and what would be right.
#[test]
fn a_negative_suspension_stiffness_is_refused() {
    let p = mudbike(&[("k_sus", -1e5)]);
    let err = run(&MudBike, &p, &mudbike_study::options())
        .expect_err("a study with a negative stiffness")
        .to_string();
    assert!(
        err.contains("`k_sus`") && err.contains("a stiffness must not be negative"),
        "{err}"
    );
}

mod inverted_on_road {
    mbody::model!("tests/fixtures/inverted_on_road.mbd");
}

/// The bar's angle at equilibrium, from `k_b (θ − 0.2) = m g l sin θ` by bisection on
/// `[−0.5, 0]` (the fixture's docs).
fn leaning_angle(p: &inverted_on_road::InvertedOnRoadParams) -> f64 {
    let v = |n: &str| p.get(n).unwrap();
    let f = |t: f64| v("k_b") * (t - 0.2) - v("m") * v("g") * v("l") * t.sin();
    let (mut a, mut b) = (-0.5, 0.0);
    for _ in 0..100 {
        let c = 0.5 * (a + b);
        if f(a) * f(c) <= 0.0 { b = c } else { a = c }
    }
    0.5 * (a + b)
}

/// An inverted pendulum on a wheel over the road, its torsion spring too weak to hold it
/// (`k_b − m g l cos θ₀ < 0`): said unstable up front, no steady state and no linear
/// responses, and its nonlinear run after the road step shows the bar falling.
#[test]
fn an_unstable_model_on_the_road_is_said_unstable_and_its_bar_falls() {
    let model = inverted_on_road::InvertedOnRoad;
    let p = model.params();
    let v = |n: &str| p.get(n).unwrap();
    let mgl = v("m") * v("g") * v("l");
    let (th, k) = (leaning_angle(&p), v("k_b"));
    assert!(
        k - mgl * th.cos() < 0.0,
        "the test's premise: K = {} N m/rad",
        k - mgl * th.cos()
    );
    let mut o = options(None, Some("r"), "bar.tip", &[]);
    o.comfort = None;
    o.speeds = vec![5.0];
    o.step.nonlinear = steps::Nonlinear::Simulate;
    let s = run(&model, &p, &o).expect("a study of an unstable equilibrium");
    assert!(
        (s.equilibrium.q[1] - th).abs() < 1e-9,
        "{:?} vs {th}",
        s.equilibrium.q
    );
    assert!(!s.is_stable());
    assert!(s.unstable_reason().is_some());
    assert!(
        s.stability_sentence().contains("UNSTABLE"),
        "{}",
        s.stability_sentence()
    );
    let a = &s.steps[0].analysis;
    assert!(a.settled.is_none() && a.ideal.is_empty());
    assert!(
        a.not_computed.iter().any(|w| w.contains("no steady state")),
        "{:?}",
        a.not_computed
    );
    let n = a
        .nonlinear
        .as_ref()
        .unwrap_or_else(|| panic!("no nonlinear run: {:?}", a.not_computed));
    // The step sets the leaning bar falling: it leaves its unstable balance by far more than
    // the linear range, and swings about its hanging position (bounded: no divergence).
    let fall = n.extremes[1].peak();
    assert!(fall > 0.5, "the bar moved only {fall} rad");
    assert!(n.stopped.is_none(), "{:?}", n.stopped);
    let json = s.to_json();
    assert_eq!(json["stable"], false);
    assert!(s.summary().contains("UNSTABLE"));
}

#[test]
fn gravity_upwards_is_no_equilibrium_on_the_ground() {
    let p = mudbike(&[("g", -9.81)]);
    let o = mudbike_study::options();
    let s = run(&MudBike, &p, &o).expect("a study");
    assert!(!s.is_stable() && !s.equilibrium.on_ground());
    let off = s.equilibrium.off_ground();
    let names: Vec<&str> = off.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["front_ground", "rear_ground"]);
    // The two tires would have to hold the whole weight down: ΣF = m_total g (g < 0).
    let total = p.m_f + p.m_b + 2.0 * p.m_wheel + 2.0 * p.m_tire;
    let pull: f64 = off.iter().map(|c| c.force.expect("a force")).sum();
    assert!(
        (pull - total * p.g).abs() <= 1e-6 * total * p.g.abs(),
        "{pull}"
    );
    assert!(off.iter().all(|c| c.force.is_some_and(|f| f < 0.0)));
    let sentence = s.stability_sentence();
    assert!(
        sentence.starts_with("NOT RESTING ON THE GROUND"),
        "{sentence}"
    );
    assert!(sentence.contains("`front_ground`") && sentence.contains("pull"));
    for c in &s.steps {
        assert!(c.histories.is_empty());
        let why = &c.analysis.not_computed[0];
        assert!(why.contains("not an equilibrium on the ground"), "{why}");
    }
    let json = s.to_json();
    assert_eq!(json["stable"], false);
    assert_eq!(json["on_ground"], false);
    assert!(
        json["contacts"][0]["force"]
            .as_f64()
            .is_some_and(|f| f < 0.0)
    );
    assert!(
        s.comfort
            .as_ref()
            .and_then(|c| c.not_computed.as_deref())
            .is_some_and(|w| w.contains("not an equilibrium on the ground"))
    );
    assert!(s.summary().contains("NOT RESTING ON THE GROUND"));
}

#[test]
fn a_frame_without_mass_is_refused_by_the_study_the_command_line_and_the_page() {
    let p = mudbike(&[("m_f", 0.0)]);
    match run(&MudBike, &p, &mudbike_study::options()) {
        Err(StudyError::Analysis(AnalysisError::NonPhysicalParameter { name, .. })) => {
            assert_eq!(name, "m_f")
        }
        other => panic!("expected a refused mass, got {:?}", other.map(|_| ())),
    }
    let defaults = cli::Defaults {
        program: "mudbike".into(),
        out_dir: out_dir("cli"),
        options: mudbike_study::options(),
    };
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let args: Vec<String> = ["--set", "m_f=0"].iter().map(|s| s.to_string()).collect();
    let code = cli::main(&MudBike, &defaults, &args, &mut out, &mut err);
    let err = String::from_utf8(err).expect("text");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`m_f`") && err.contains("a mass must be positive"),
        "{err}"
    );
    assert!(!Path::new(&defaults.out_dir).exists(), "nothing written");

    let mut o = mudbike_study::options();
    o.speeds = vec![5.0];
    let answers = page(
        &MudBike,
        o,
        &[
            r#"{"parameters": {"m_f": "0"}}"#,
            r#"{"parameters": {"g": "-9.81"}}"#,
        ],
    );
    assert_eq!(answers[1].0, 422, "{}", answers[1].1);
    let field = answers[1].1["field_errors"]["m_f"].as_str().expect("m_f");
    assert!(field.contains("a mass must be positive"), "{field}");
    let (status, v) = &answers[2];
    assert_eq!(*status, 200, "{v}");
    assert_eq!(v["stability"]["stable"], false);
    assert_eq!(v["stability"]["on_ground"], false);
    let ground = v["stability"]["ground"].as_str().expect("a ground note");
    assert!(ground.contains("`front_ground`") && ground.contains("`rear_ground`"));
    assert!(
        v["stability"]["static"]
            .as_str()
            .is_some_and(|s| s.starts_with("NOT RESTING ON THE GROUND"))
    );
}

/// Words of particular models that the generic study text must not say of another model: its
/// names come from the model (bodies, points, contacts) and the options (named points).
const OTHER_MODELS_WORDS: [&str; 8] = [
    "bike",
    "rider",
    "front tire",
    "rear tire",
    "front wheel",
    "rear wheel",
    "frame",
    "assignment",
];

/// The report, the summary, the JSON and the page's answer of `model`, none with a word of
/// [`OTHER_MODELS_WORDS`].
fn says_only_its_own_names<M: ParameterDerivatives + Sync + 'static>(
    model: &'static M,
    options: StudyOptions,
) {
    let name = &model.info().name;
    let (s, json) = whole_study(model, &model.params(), &options);
    let (status, page) = post_once(model, options);
    assert_eq!(status, 200, "{name}: {page}");
    for (what, text) in [
        ("summary", s.summary()),
        ("report", s.to_html()),
        ("JSON", json.to_string()),
        ("page", page.to_string()),
    ] {
        let lower = text.to_lowercase();
        for w in OTHER_MODELS_WORDS {
            if let Some(at) = lower.find(w) {
                let from = lower[..at]
                    .char_indices()
                    .rev()
                    .nth(60)
                    .map_or(0, |(i, _)| i);
                panic!(
                    "{name}: the {what} says `{w}`: …{}…",
                    &text[from..at + w.len()]
                );
            }
        }
    }
}

/// The page's answer to one compute request with the defaults of `options`.
fn post_once<M: ParameterDerivatives + Sync + 'static>(
    model: &'static M,
    options: StudyOptions,
) -> (u16, Value) {
    let server = serve_support::start(model, ServeOptions::new(options), None);
    let answer = post(server.addr, "{}");
    server.stop();
    answer
}

#[test]
fn the_generic_study_text_names_only_the_models_own_parts() {
    says_only_its_own_names(&QuarterCar, options(None, Some("r"), "chassis", &[]));
    says_only_its_own_names(&DoublePendulum, options(None, None, "lower.tip", &[]));
}

#[test]
fn the_report_the_json_and_the_page_say_the_same_stability_words_and_units() {
    // The bicycle suspension's hip stiffness is written in N*m/rad: SI would say J.
    let o = options(
        Some(("front_wheel", "rear_wheel")),
        Some("r_w"),
        "rider",
        &[],
    );
    let p = BicycleSuspensionParams::default();
    let (s, json) = whole_study(&BicycleSuspension, &p, &o);
    assert_eq!(json["parameter_units"]["k_hip"], "N m/rad");
    let summary = s.summary();
    let row = summary
        .lines()
        .find(|l| l.trim_start().starts_with("k_hip"))
        .expect("a row of k_hip in the parameter table");
    assert!(row.contains("N m/rad") && !row.contains(" J "), "{row}");
    let (status, page) = post_once(&BicycleSuspension, o);
    assert_eq!(status, 200, "{page}");
    let html = serve_page(&BicycleSuspension);
    let field = html.find("name=\"k_hip\"").expect("the k_hip field");
    let label = &html[html[..field].rfind("<label").expect("its label")..field];
    assert!(label.contains("N m/rad"), "{label}");
    // One stability sentence: the report's, the JSON's and the page's two halves.
    let words = s.stability_words();
    assert_eq!(json["stability"], s.stability_sentence());
    assert_eq!(
        s.stability_sentence(),
        format!("{} {}", words.statics, words.dynamics)
    );
    assert_eq!(page["stability"]["static"], words.statics.as_str());
    assert_eq!(page["stability"]["dynamic"], words.dynamics.as_str());
    assert!(summary.contains(&s.stability_sentence()[..60]), "{summary}");
}

/// The page's HTML (`GET /`) of `model`.
fn serve_page<M: ParameterDerivatives + Sync + 'static>(model: &'static M) -> String {
    let server = serve_support::start(model, ServeOptions::new(StudyOptions::default()), None);
    let mut s = TcpStream::connect(server.addr).expect("connects");
    write!(s, "GET / HTTP/1.1\r\nHost: {}\r\n\r\n", server.addr).expect("sent");
    let mut answer = String::new();
    s.read_to_string(&mut answer).expect("the page");
    server.stop();
    answer
}

#[test]
fn the_inverted_cart_s_modes_and_poles_say_their_kind_and_have_no_frequency_they_lack() {
    // Upright, linearized: M = [[m_c + m, m l], [m l, 4/3 m l²]], K = diag(k, −m g l), no
    // damping. det(K − ω² M) = 0 is a quadratic in ω² with one negative root: the real pole
    // pair ±√(−ω²); the positive root ω² gives the oscillatory pair ±iω.
    let p = CartPendulumInvertedParams::default();
    let (m_c, m, l, k, g) = (p.m_c, p.m, p.l, p.k, p.g);
    let (m11, m12, m22) = (m_c + m, m * l, 4.0 / 3.0 * m * l * l);
    let (k11, k22) = (k, -m * g * l);
    let a = m11 * m22 - m12 * m12;
    let b = -(k11 * m22 + k22 * m11);
    let c = k11 * k22;
    let disc = (b * b - 4.0 * a * c).sqrt();
    let (w2_neg, w2_pos) = ((-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a));
    assert!(w2_neg < 0.0 && w2_pos > 0.0);
    let grow = (-w2_neg).sqrt();
    let f = w2_pos.sqrt() / (2.0 * std::f64::consts::PI);
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs();

    let o = options(None, None, "bar.tip", &[]);
    let (s, json) = whole_study(&CartPendulumInverted, &p, &o);
    let kinds: Vec<&str> = json["mode_kinds"]
        .as_array()
        .expect("mode kinds")
        .iter()
        .map(|k| k.as_str().expect("a word"))
        .collect();
    assert_eq!(kinds.len(), 2);
    let unstable = kinds.iter().position(|k| *k == "unstable").expect("one");
    let elastic = kinds.iter().position(|k| *k == "elastic").expect("one");
    assert_eq!(json["frequencies_hz"][unstable], Value::Null);
    let fe = json["frequencies_hz"][elastic]
        .as_f64()
        .expect("a frequency");
    assert!(close(fe, f), "{fe} vs {f}");
    let poles = json["damped_modes"].as_array().expect("poles");
    let of = |kind: &str| -> Vec<&Value> { poles.iter().filter(|v| v["kind"] == kind).collect() };
    let (up, down, osc) = (of("unstable"), of("real"), of("oscillatory"));
    assert_eq!((up.len(), down.len(), osc.len()), (1, 1, 1), "{poles:?}");
    for (v, re) in [(up[0], grow), (down[0], -grow)] {
        let l = v["eigenvalue"][0].as_f64().expect("Re λ");
        assert!(close(l, re), "{l} vs {re}");
        assert_eq!(v["eigenvalue"][1], 0.0);
        for none in ["frequency_hz", "damped_frequency_hz", "damping_ratio"] {
            assert_eq!(v[none], Value::Null, "{none} of a real pole: {v}");
        }
        let tau = v["time_constant_s"].as_f64().expect("a time constant");
        assert!(close(tau, 1.0 / grow), "{tau}");
    }
    let fo = osc[0]["frequency_hz"].as_f64().expect("a frequency");
    assert!(close(fo, f), "{fo} vs {f}");
    assert!(osc[0]["damping_ratio"].as_f64().expect("ζ").abs() < 1e-9);
    // The report says the same words, with "-" where a number does not exist.
    let summary = s.summary();
    let table = &summary[summary.find("Exact damped modes").expect("the pole table")..];
    let rows: Vec<&str> = table.lines().take(8).collect();
    let row = |kind: &str| {
        rows.iter()
            .find(|r| r.trim_end().ends_with(kind))
            .unwrap_or_else(|| panic!("no `{kind}` row in {rows:?}"))
            .split_whitespace()
            .collect::<Vec<_>>()
    };
    for kind in ["unstable", "real"] {
        let cells = row(kind);
        assert_eq!(&cells[3..6], ["-", "-", "-"], "{cells:?}");
    }
    let modes = &summary[summary.find("Undamped modes").expect("the mode table")..];
    assert!(
        modes.lines().take(6).any(|l| l.contains("unstable")),
        "{modes}"
    );
    // The page: the same kinds, no frequency for the unstable mode.
    let (status, page) = post_once(&CartPendulumInverted, o);
    assert_eq!(status, 200, "{page}");
    let m = &page["modes"][unstable];
    assert_eq!(m["kind"], "unstable");
    assert_eq!(m["frequency_hz"], Value::Null);
    // An exact pole paired with it can only be one of the real pair ±√(−ω²).
    assert!(
        m["exact"].is_null() || m["exact"]["damped_frequency_hz"].is_null(),
        "{m}"
    );
    assert_eq!(page["modes"][elastic]["kind"], "elastic");
}
