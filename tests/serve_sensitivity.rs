//! The page's parameter sensitivities: the section is on the page, and the compute API's
//! `sensitivities` are the study's JSON at the request's parameters, value for value, with each
//! ranking's tornado chart the study's own, also for a model with closed loops.

#[path = "serve_support/api.rs"]
mod api;
mod serve_support;

use api::{compute, page};
use mbody::core::{Model, Parameters, RoadClass, Weighting};
use mbody::serve::ServeOptions;
use mbody::study::sensitivity::CHART_WIDTH;
use mbody::study::{ComfortStudy, StudyOptions, run};
use serde_json::Value;
use serve_support::start;

mod ranged {
    mbody::model!("tests/fixtures/quarter_car_ranged.mbd");
}
mod horst {
    mbody::model!("models/horst_link.mbd");
}
#[path = "../examples/support/full_suspension_study.rs"]
mod full_suspension_study;

/// `v` as the test reads an answer: written as JSON text and parsed again (serde_json's parser
/// may round a number's last digit, which it does the same on both sides).
fn as_sent(v: &Value) -> Value {
    serde_json::from_str(&v.to_string()).expect("JSON")
}

fn ranged_study() -> StudyOptions {
    StudyOptions {
        speeds: vec![5.0],
        step_height: 0.05,
        comfort: Some(
            ComfortStudy::new("chassis", &[RoadClass::B], Weighting::Wk).with_sensitivities(),
        ),
        ..StudyOptions::default()
    }
}

#[test]
fn the_page_shows_the_studys_sensitivities_at_the_requests_parameters() {
    let model = &ranged::QuarterCarRanged;
    let server = start(model, ServeOptions::new(ranged_study()), None);
    assert!(page(server.addr).contains("id=\"sensitivities\""));
    let r = compute(
        server.addr,
        r#"{"parameters": {"k_s": "2.5e4", "m_u": 45}}"#,
    );
    server.stop();
    let mut p = model.params();
    p.set("k_s", 2.5e4).unwrap();
    p.set("m_u", 45.0).unwrap();
    let study = run(model, &p, &ranged_study()).expect("study");
    let mut shown = r["sensitivities"].clone();
    let rankings = shown["rankings"].as_array_mut().expect("rankings");
    // Frequency and damping ratio of the two modes, and a_w at 5 m/s.
    assert_eq!(rankings.len(), 5);
    for (json, ranking) in rankings.iter_mut().zip(&study.sensitivities.rankings) {
        let title = study.sensitivities.title(&study.modes, ranking);
        let chart = study
            .sensitivities
            .chart(&study.info, &title, ranking)
            .expect("a chart")
            .to_svg(CHART_WIDTH)
            .expect("svg")
            .finish();
        assert_eq!(json["chart"].as_str(), Some(chart.as_str()), "{title}");
        json.as_object_mut().expect("object").remove("chart");
    }
    assert_eq!(shown, as_sent(&study.to_json()["sensitivities"]));
    // The request's parameters moved the results.
    let default = run(model, &model.params(), &ranged_study()).expect("study");
    assert_ne!(
        study.sensitivities.rankings[0].value,
        default.sensitivities.rankings[0].value
    );
}

/// A model with closed loops (the bordered sensitivities): the page's rankings are the study's.
#[test]
fn a_model_with_closed_loops_gets_the_studys_rankings() {
    let model = &horst::HorstLink;
    let mut study = full_suspension_study::options(model.info());
    study.speeds.clear();
    study.comfort = None;
    study.kinematics = None;
    let server = start(model, ServeOptions::new(study.clone()), None);
    let r = compute(server.addr, "{}");
    server.stop();
    let expected = run(model, &model.params(), &study).expect("study");
    assert!(expected.sensitivities.not_computed.is_none());
    let mut shown = r["sensitivities"].clone();
    let rankings = shown["rankings"].as_array_mut().expect("rankings");
    assert_eq!(rankings.len(), expected.sensitivities.rankings.len());
    assert!(!rankings.is_empty());
    for json in rankings.iter_mut() {
        assert!(
            json["chart"]
                .as_str()
                .is_some_and(|c| c.starts_with("<svg"))
        );
        json.as_object_mut().expect("object").remove("chart");
    }
    assert_eq!(shown, as_sent(&expected.to_json()["sensitivities"]));
}
