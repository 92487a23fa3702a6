//! The study's parameter sensitivities (`mbody::study::sensitivity`) against central
//! differences of the study's own results: `study::run` again at `p_k ± h` for every parameter,
//! and its natural frequencies, modal damping ratios (`Study::modes`) and ride-comfort `a_w`
//! (`Study::comfort`, adaptive quadrature) differenced, a path that shares nothing with the
//! derivatives but the model. On a quarter car whose file declares ranges (and has a zero
//! parameter without one), on the mud bike (no declared ranges: every range assumed, the rolling
//! direction pinned), and on the Horst-link suspension, whose closed loops the sensitivities take
//! in the bordered formulation.
//!
//! **Tolerances.** With the range `[lo, hi]` of width `w`, `h = 1e-5 w` and the change across the
//! range `ΔX = w dX/dp` compared: truncation `O(h²)` is about `1e-10` relative; the
//! equilibrium (Newton to rounding) and the eigenvalues carry about `1e-13` relative, which the
//! difference divides by `h / w = 1e-5`, so about `1e-8` of `X`; the largest `|ΔX|` is at least
//! a per cent of `X` here, so `1e-6` of the largest `|ΔX|` holds with a margin. `a_w` comes from an
//! adaptive quadrature to a relative `1e-12` of `a_w²` (asked for here), whose noise over
//! `h / w = 1e-3` is about `1e-9` of `a_w`, and the derivatives use fixed nodes
//! (`COMFORT_PANELS` x `COMFORT_ORDER` per piece), whose `a_w` agrees with the adaptive one to
//! `1e-6` relative (checked): compared to `1e-4` of the largest `|Δa_w|`.

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::{Model, ModelInfo, Parameters, RoadClass, Weighting};
use mbody::report::Block;
use mbody::study::sensitivity::{ASSUMED_FRACTION, Quantity, RangeSource, Ranking, TOP};
use mbody::study::{ComfortStudy, Study, StudyOptions, run};

mod ranged {
    mbody::model!("tests/fixtures/quarter_car_ranged.mbd");
}
mod mudbike {
    mbody::model!("models/mudbike.mbd");
}
mod horst {
    mbody::model!("models/horst_link.mbd");
}
mod pendulum {
    mbody::model!("models/pendulum.mbd");
}
#[path = "../examples/support/full_suspension_study.rs"]
mod full_suspension_study;

/// The range of parameter `k` derived here from the model's declarations: declared, else
/// `p ± 10 % |p|`, none for a zero without a declaration.
fn range(info: &ModelInfo, values: &[f64], k: usize) -> Option<(f64, f64, bool)> {
    let v = values[k];
    match info.params[k].range {
        Some((lo, hi)) => Some((lo, hi, false)),
        None if v != 0.0 => Some((v - 0.1 * v.abs(), v + 0.1 * v.abs(), true)),
        None => None,
    }
}

/// The study's own value of a ranked result.
fn result(study: &Study, q: Quantity) -> f64 {
    match q {
        Quantity::Frequency { mode } => study.modes.modes[mode].frequency_hz,
        Quantity::DampingRatio { mode } => study.modes.modes[mode]
            .damping_ratio
            .expect("an elastic mode"),
        Quantity::Comfort { speed, class } => {
            let c = study.comfort.as_ref().expect("comfort");
            let case = c.cases.iter().find(|c| c.speed == speed).expect("speed");
            case.results
                .iter()
                .find(|(r, _)| *r == class)
                .expect("class")
                .1
                .weighted_rms
        }
    }
}

/// For every ranking of `base`, `(X(p + h e_k) − X(p − h e_k)) / 2h` of every parameter `k`,
/// with `h = step` times the width of its range (`step` absolute for a parameter without one).
fn differences<M: ParameterDerivatives>(
    model: &M,
    options: &StudyOptions,
    base: &Study,
    step: f64,
) -> Vec<Vec<f64>> {
    let p0 = model.params();
    let info = model.info();
    let mut out = vec![vec![0.0; info.params.len()]; base.sensitivities.rankings.len()];
    for (k, s) in info.params.iter().enumerate() {
        let v = base.parameters[k];
        let h = range(info, &base.parameters, k).map_or(step, |(lo, hi, _)| step * (hi - lo));
        let at = |t: f64| {
            let mut p = p0.clone();
            p.set(&s.name, t).unwrap();
            run(model, &p, options).unwrap_or_else(|e| panic!("{} at {t}: {e}", s.name))
        };
        let (plus, minus) = (at(v + h), at(v - h));
        for (i, r) in base.sensitivities.rankings.iter().enumerate() {
            out[i][k] = (result(&plus, r.quantity) - result(&minus, r.quantity)) / (2.0 * h);
        }
    }
    out
}

/// The width of parameter `k`'s range, 1 (SI) for one without.
fn width(info: &ModelInfo, values: &[f64], k: usize) -> f64 {
    range(info, values, k).map_or(1.0, |(lo, hi, _)| hi - lo)
}

/// Every ranking of `study` against the differences `fd`: the derivatives of every parameter
/// (as changes across the range, to `tolerance` of the largest), the ranked entries' ends and
/// their order, against a ranking by the differences.
fn check(study: &Study, fd: &[Vec<f64>], tolerance: f64) {
    let info = &study.info;
    let values = &study.parameters;
    assert!(
        !study.sensitivities.rankings.is_empty(),
        "{}: no rankings",
        info.name
    );
    for (r, fd) in study.sensitivities.rankings.iter().zip(fd) {
        let what = format!("{}: {:?}", info.name, r.quantity);
        assert_eq!(r.value, result(study, r.quantity), "{what}");
        let changes: Vec<f64> = (0..values.len())
            .map(|k| fd[k] * width(info, values, k))
            .collect();
        let scale = changes.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(scale > 0.0, "{what}: nothing moves it");
        for (k, (&d, &c)) in r.derivatives.iter().zip(&changes).enumerate() {
            let e = d * width(info, values, k);
            assert!(
                (e - c).abs() <= tolerance * scale,
                "{what}, {}: exact change {e:e}, central differences {c:e} (largest {scale:e})",
                info.params[k].name
            );
        }
        check_ranking(info, values, r, &changes, tolerance * scale, &what);
    }
}

/// The ranked entries of `r`: their ends `dX/dp (lo − p)`, `dX/dp (hi − p)` over the ranges
/// derived here, longest first, and the `TOP` of a ranking by the differences' `changes`
/// (equal within `slack`).
fn check_ranking(
    info: &ModelInfo,
    values: &[f64],
    r: &Ranking,
    changes: &[f64],
    slack: f64,
    what: &str,
) {
    let ranked: Vec<usize> = (0..values.len())
        .filter(|&k| range(info, values, k).is_some())
        .collect();
    assert_eq!(r.top.len(), ranked.len().min(TOP), "{what}");
    for e in &r.top {
        let (lo, hi, _) = range(info, values, e.parameter).expect("a ranked parameter");
        let p = values[e.parameter];
        assert_eq!(e.derivative, r.derivatives[e.parameter]);
        assert!((e.low - e.derivative * (lo - p)).abs() <= 1e-12 * e.change().abs().max(1e-300));
        assert!((e.high - e.derivative * (hi - p)).abs() <= 1e-12 * e.change().abs().max(1e-300));
    }
    for w in r.top.windows(2) {
        assert!(
            w[0].change().abs() >= w[1].change().abs(),
            "{what}: {} ranked before {}",
            info.params[w[0].parameter].name,
            info.params[w[1].parameter].name
        );
    }
    // Every parameter left out moves the result (by the differences) no more than the last
    // one kept.
    let last = r.top.last().map_or(0.0, |e| e.change().abs());
    for &k in &ranked {
        if r.top.iter().all(|e| e.parameter != k) {
            assert!(
                changes[k].abs() <= last + slack,
                "{what}: {} (change {:e}) left out of the top {TOP} (last {last:e})",
                info.params[k].name,
                changes[k]
            );
        }
    }
}

/// The `a_w` ranking `r` of `study` against central differences of the study's own adaptive
/// `a_w` (`h = 1e-3` of each range: see the module docs), to `1e-4` of the largest change.
fn check_comfort<M: ParameterDerivatives>(
    model: &M,
    options: &StudyOptions,
    study: &Study,
    r: &Ranking,
) {
    // Differences of a_w only: the study's other rankings are checked elsewhere.
    let only = Study {
        sensitivities: mbody::study::SensitivityAnalysis {
            rankings: vec![r.clone()],
            ..study.sensitivities.clone()
        },
        ..study.clone()
    };
    let fd = differences(model, options, &only, 1e-3);
    let info = model.info();
    let values = &study.parameters;
    let changes: Vec<f64> = (0..values.len())
        .map(|k| fd[0][k] * width(info, values, k))
        .collect();
    let scale = changes.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(scale > 0.0, "{}: nothing moves a_w", info.name);
    for (k, &c) in changes.iter().enumerate() {
        let e = r.derivatives[k] * width(info, values, k);
        assert!(
            (e - c).abs() <= 1e-4 * scale,
            "{}: a_w, {}: exact change {e:e}, central differences {c:e} (largest {scale:e})",
            info.name,
            info.params[k].name
        );
    }
    check_ranking(info, values, r, &changes, 1e-4 * scale, "a_w");
}

fn ranged_options(comfort: bool) -> StudyOptions {
    StudyOptions {
        speeds: if comfort { vec![5.0] } else { Vec::new() },
        step_height: 0.05,
        comfort: comfort.then(|| {
            let mut c = ComfortStudy::new("chassis", &[RoadClass::B, RoadClass::C], Weighting::Wk)
                .with_sensitivities();
            c.tolerance = 1e-12;
            c
        }),
        ..StudyOptions::default()
    }
}

#[test]
fn quarter_car_frequencies_and_damping_ratios_against_differences_of_the_study() {
    let model = ranged::QuarterCarRanged;
    let options = ranged_options(false);
    let study = run(&model, &model.params(), &options).expect("study");
    let s = &study.sensitivities;
    assert!(s.not_computed.is_none(), "{:?}", s.not_computed);
    // Two elastic modes, each with its frequency and its damping ratio.
    let kinds: Vec<Quantity> = s.rankings.iter().map(|r| r.quantity).collect();
    assert_eq!(
        kinds,
        [
            Quantity::Frequency { mode: 0 },
            Quantity::DampingRatio { mode: 0 },
            Quantity::Frequency { mode: 1 },
            Quantity::DampingRatio { mode: 1 },
        ]
    );
    // Declared ranges where the file declares them, ±10 % elsewhere, none for x_t at 0.
    let info = model.info();
    for (k, sym) in info.params.iter().enumerate() {
        let expected = range(info, &study.parameters, k);
        let got = s.ranges[k].map(|g| (g.lo, g.hi, g.source == RangeSource::Assumed));
        assert_eq!(got, expected, "{}", sym.name);
    }
    assert_eq!(s.unranked(info), ["x_t"]);
    assert_eq!(ASSUMED_FRACTION, 0.1);
    let fd = differences(&model, &options, &study, 1e-5);
    check(&study, &fd, 1e-6);
    // The body's bounce is the first mode: its frequency moves most with the suspension
    // stiffness and the sprung mass over their declared ranges.
    let bounce = &s.rankings[0];
    let first: Vec<&str> = bounce.top[..2]
        .iter()
        .map(|e| info.params[e.parameter].name.as_str())
        .collect();
    assert_eq!(first, ["k_s", "m_s"]);
    // The report says how the ranges were taken and names the unranked parameter.
    let sentences = s.sentences(info).join(" ");
    assert!(
        sentences.contains("5 parameters declare a range; 4 declare none"),
        "{sentences}"
    );
    assert!(sentences.contains("not ranked: x_t"), "{sentences}");
    let blocks = study.blocks();
    for t in s.sentences(info) {
        assert!(blocks.contains(&Block::Paragraph(t.clone())), "{t}");
    }
    let tables = blocks
        .iter()
        .filter(|b| matches!(b, Block::Table(t) if t.header.first().is_some_and(|h| h == "rank")))
        .count();
    assert_eq!(tables, 4);
    let json = study.to_json();
    let j = &json["sensitivities"];
    assert_eq!(j["rankings"].as_array().unwrap().len(), 4);
    assert_eq!(j["rankings"][0]["top"][0]["parameter"], "k_s");
    assert_eq!(
        j["rankings"][0]["top"][0]["change"].as_f64(),
        Some(bounce.top[0].change())
    );
}

#[test]
fn quarter_car_comfort_against_differences_of_the_study() {
    let model = ranged::QuarterCarRanged;
    let options = ranged_options(true);
    let study = run(&model, &model.params(), &options).expect("study");
    let s = &study.sensitivities;
    assert!(s.comfort_note.is_none(), "{:?}", s.comfort_note);
    let comfort: Vec<&Ranking> = s
        .rankings
        .iter()
        .filter(|r| matches!(r.quantity, Quantity::Comfort { .. }))
        .collect();
    assert_eq!(comfort.len(), 1);
    assert_eq!(
        comfort[0].quantity,
        Quantity::Comfort {
            speed: 5.0,
            class: RoadClass::B
        }
    );
    // The fixed nodes' a_w against the study's adaptive one.
    let adaptive = result(&study, comfort[0].quantity);
    assert!(
        (comfort[0].value - adaptive).abs() <= 1e-6 * adaptive,
        "fixed nodes {}, adaptive {adaptive}",
        comfort[0].value
    );
    check_comfort(&model, &options, &study, comfort[0]);
    // Without the option, no a_w ranking.
    let plain = ranged_options(true);
    let plain = StudyOptions {
        comfort: plain.comfort.map(|c| ComfortStudy {
            sensitivities: false,
            ..c
        }),
        ..plain
    };
    let without = run(&model, &model.params(), &plain).expect("study");
    assert_eq!(
        without.sensitivities.comfort_note.as_deref(),
        Some(mbody::study::sensitivity::NOT_ASKED)
    );
    assert!(
        without
            .sensitivities
            .rankings
            .iter()
            .all(|r| !matches!(r.quantity, Quantity::Comfort { .. }))
    );
}

fn mudbike_options() -> StudyOptions {
    StudyOptions {
        pinned: vec!["th_tF".into()],
        ..StudyOptions::default()
    }
}

#[test]
fn mudbike_frequencies_and_damping_ratios_against_differences_of_the_study() {
    let model = mudbike::MudBike;
    let options = mudbike_options();
    let study = run(&model, &model.params(), &options).expect("study");
    let s = &study.sensitivities;
    assert!(s.not_computed.is_none(), "{:?}", s.not_computed);
    let elastic = study
        .modes
        .modes
        .iter()
        .filter(|m| m.kind == mbody::core::ModeKind::Elastic)
        .count();
    assert_eq!(s.rankings.len() + 2 * s.repeated.len(), 2 * elastic);
    // The mud bike declares no range: every non-zero parameter's is assumed.
    for (k, g) in s.ranges.iter().enumerate() {
        assert_eq!(
            g.map(|g| g.source),
            (study.parameters[k] != 0.0).then_some(RangeSource::Assumed),
            "{}",
            model.info().params[k].name
        );
    }
    let fd = differences(&model, &options, &study, 1e-5);
    check(&study, &fd, 1e-6);
    // The figures: one tornado chart per ranking, written beside the report.
    let dir = std::env::temp_dir().join(format!("mbody-sensitivity-{}", std::process::id()));
    let files = study.write_files(&dir).expect("files");
    let charts = files
        .iter()
        .filter(|f| {
            let n = f.file_name().unwrap().to_string_lossy();
            n.starts_with("sensitivity_") && n.ends_with(".svg")
        })
        .count();
    assert_eq!(charts, s.rankings.len());
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report");
    assert!(html.contains("Parameter sensitivities"));
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// The Horst-link bike's closed loops (its front tire's rolling pinned): the frequencies' and
/// damping ratios' rankings against differences of the whole study, as for a tree.
#[test]
fn horst_link_frequencies_and_damping_ratios_against_differences_of_the_study() {
    let model = horst::HorstLink;
    let mut options = full_suspension_study::options(model.info());
    options.speeds.clear();
    options.comfort = None;
    let study = run(&model, &model.params(), &options).expect("study");
    let s = &study.sensitivities;
    assert!(s.not_computed.is_none(), "{:?}", s.not_computed);
    let elastic = study
        .modes
        .modes
        .iter()
        .filter(|m| m.kind == mbody::core::ModeKind::Elastic)
        .count();
    assert_eq!(s.rankings.len(), 2 * elastic - 2 * s.repeated.len());
    check(&study, &differences(&model, &options, &study, 1e-5), 1e-6);
    let json = study.to_json();
    assert!(json["sensitivities"]["not_computed"].is_null());
}

/// One coordinate (Nelson's method strikes out the only row): the compound pendulum's
/// `f = √(g l / (r_g² + l²)) / 2π` differentiated by hand, and no damper, so `ζ = 0` and every
/// `dζ/dp = 0`.
#[test]
fn the_pendulum_against_its_closed_form() {
    let model = pendulum::Pendulum;
    let study = run(&model, &model.params(), &StudyOptions::default()).expect("study");
    let s = &study.sensitivities;
    assert!(s.not_computed.is_none(), "{:?}", s.not_computed);
    assert_eq!(s.rankings.len(), 2);
    let (m, r_g, l, g): (f64, f64, f64, f64) = (3.0, 0.2, 0.5, 9.81);
    let f = (g * l / (r_g * r_g + l * l)).sqrt() / std::f64::consts::TAU;
    let d2 = r_g * r_g + l * l;
    // d ln f = ½ (d ln g + d ln l − d ln(r_g² + l²)).
    let expected = [0.0, -f * r_g / d2, f * (0.5 / l - l / d2), f / (2.0 * g)];
    let names: Vec<&str> = model
        .info()
        .params
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(names, ["m", "r_g", "l", "g"]);
    assert!((study.parameters[0] - m).abs() < 1e-15);
    let r = &s.rankings[0];
    assert_eq!(r.quantity, Quantity::Frequency { mode: 0 });
    assert!((r.value - f).abs() <= 1e-12 * f);
    for (k, (d, e)) in r.derivatives.iter().zip(expected).enumerate() {
        assert!(
            (d - e).abs() <= 1e-9 * f,
            "{}: exact {d:e}, closed form {e:e}",
            names[k]
        );
    }
    let z = &s.rankings[1];
    assert_eq!(z.quantity, Quantity::DampingRatio { mode: 0 });
    assert_eq!(z.value, 0.0);
    assert!(
        z.derivatives.iter().all(|d| *d == 0.0),
        "{:?}",
        z.derivatives
    );
}

/// A rolling direction that is not pinned leaves the equilibrium's shift undetermined: one
/// sentence that says to pin it, and the study goes on.
#[test]
fn an_unpinned_rolling_direction_is_said() {
    let model = mudbike::MudBike;
    let study = run(&model, &model.params(), &StudyOptions::default()).expect("study");
    let s = &study.sensitivities;
    let why = s.not_computed.as_deref().expect("a reason");
    assert!(why.contains("pin that coordinate"), "{why}");
    assert!(why.contains("th_tF"), "{why}");
    assert!(s.rankings.is_empty());
    assert_eq!(s.sentences(model.info()).len(), 1);
}

/// The rider's `a_w` on the mud bike (both wheels' inputs, the rear one delayed by the
/// wheelbase): the fixed nodes' `a_w` against the study's adaptive one at 1, 5 and 10 m/s (the
/// figures the README gives), and the derivatives at 5 m/s against central differences.
#[test]
fn mudbike_comfort_against_differences_of_the_study() {
    let model = mudbike::MudBike;
    let mut options = StudyOptions {
        wheelbase_points: Some(("front_tire".into(), "rear_tire".into())),
        speeds: vec![1.0, 5.0, 10.0],
        step_height: 0.1,
        comfort: Some({
            let mut c =
                ComfortStudy::new("rider", &[RoadClass::B], Weighting::Wk).with_sensitivities();
            c.tolerance = 1e-12;
            c
        }),
        ..mudbike_options()
    };
    options.step.grid.t_end = 0.05;
    options.step.settling_horizon = 0.05;
    let study = run(&model, &model.params(), &options).expect("study");
    let s = &study.sensitivities;
    assert!(s.comfort_note.is_none(), "{:?}", s.comfort_note);
    let comfort: Vec<&Ranking> = s
        .rankings
        .iter()
        .filter(|r| matches!(r.quantity, Quantity::Comfort { .. }))
        .collect();
    assert_eq!(comfort.len(), 3);
    for (r, bound) in comfort.iter().zip([2e-5, 1e-7, 1e-7]) {
        let adaptive = result(&study, r.quantity);
        assert!(
            (r.value - adaptive).abs() <= bound * adaptive,
            "{:?}: fixed nodes {}, adaptive {adaptive}",
            r.quantity,
            r.value
        );
    }
    options.speeds = vec![5.0];
    let study = run(&model, &model.params(), &options).expect("study");
    let r = study
        .sensitivities
        .rankings
        .iter()
        .find(|r| matches!(r.quantity, Quantity::Comfort { .. }))
        .expect("a_w");
    check_comfort(&model, &options, &study, r);
}
