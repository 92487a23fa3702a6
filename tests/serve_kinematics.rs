//! The page of a study with a kinematic sweep: the suspension-kinematics section, and the
//! compute API's curves (sentences, table, plots) equal to the study's at the request's
//! parameters; a study without the sweep has neither.

#[path = "serve_support/api.rs"]
mod api;
mod serve_support;

use api::{compute, page};
use mbody::core::{Model, Parameters};
use mbody::serve::ServeOptions;
use mbody::study::run;
use serve_support::start;

mbody::model!("models/horst_link.mbd");

#[path = "../examples/support/full_suspension_study.rs"]
mod full_suspension_study;

fn options(kinematics: bool) -> ServeOptions {
    let mut o = full_suspension_study::options(HorstLink.info());
    o.speeds = vec![5.0];
    o.comfort = None;
    if !kinematics {
        o.kinematics = None;
    }
    ServeOptions::new(o)
}

#[test]
fn the_page_shows_the_studys_curves_at_the_requests_parameters() {
    let server = start(&HorstLink, options(true), None);
    assert!(page(server.addr).contains("id=\"kinematics\""));
    let r = compute(server.addr, r#"{"parameters": {"k_shock": "1.1e5"}}"#);
    server.stop();
    let k = &r["kinematics"];
    assert!(k["not_computed"].is_null(), "{k}");
    let mut p = HorstLink.params();
    p.set("k_shock", 1.1e5).unwrap();
    let study = run(&HorstLink, &p, &options(true).study).expect("study");
    let curves = study
        .kinematics
        .as_ref()
        .and_then(|k| k.curves.as_ref())
        .expect("curves");
    let table = curves.table();
    let rows: Vec<Vec<String>> = serde_json::from_value(k["table"]["rows"].clone()).unwrap();
    assert_eq!(rows, table.rows);
    let sentences: Vec<String> = serde_json::from_value(k["sentences"].clone()).unwrap();
    assert_eq!(sentences, curves.sentences());
    let plots = k["plots"].as_array().expect("plots");
    assert_eq!(plots.len(), curves.plots().len());
    assert!(
        plots
            .iter()
            .all(|p| p["svg"].as_str().unwrap().starts_with("<svg"))
    );
}

#[test]
fn without_the_sweep_the_page_has_no_kinematics() {
    let server = start(&HorstLink, options(false), None);
    assert!(!page(server.addr).contains("id=\"kinematics\""));
    let r = compute(server.addr, "{}");
    server.stop();
    assert!(r["kinematics"].is_null());
}
