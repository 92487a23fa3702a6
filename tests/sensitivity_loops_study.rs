//! The study's `a_w` sensitivities of a model with closed loops (`mbody::study::sensitivity`,
//! on the reduced model with the partitioning basis' derivative): the linkage bicycle's rider
//! (its frame's horizontal position pinned, the rear input delayed by the wheelbase) against
//! central differences of the study's own adaptive `a_w` (`Study::comfort`), `study::run` again
//! at `p_k ± h`, a path that shares nothing with the derivatives but the model.
//!
//! Tolerances as in `tests/study_sensitivity.rs`: `h = 1e-3` of the range's width (declared, or
//! `p ± 10 %`), changes across the range compared to `1e-4` of the largest (the adaptive
//! quadrature's noise, `1e-12` of `a_w²`, over `h`); the fixed nodes' `a_w` against the adaptive
//! one to `1e-6` relative.

use mbody::core::{Model, ModelInfo, Parameters, RoadClass, Weighting};
use mbody::study::sensitivity::Quantity;
use mbody::study::{ComfortStudy, Study, StudyOptions, run};

mod linkage {
    mbody::model!("models/bicycle_suspension_linkage.mbd");
}

/// The width of parameter `k`'s range: declared, else `20 %` of its value, 1 for a zero.
fn width(info: &ModelInfo, v: f64, k: usize) -> f64 {
    match info.params[k].range {
        Some((lo, hi)) => hi - lo,
        None if v != 0.0 => 0.2 * v.abs(),
        None => 1.0,
    }
}

fn weighted_rms(study: &Study) -> f64 {
    let c = study.comfort.as_ref().expect("comfort");
    c.cases[0].results[0].1.weighted_rms
}

#[test]
fn linkage_bicycle_comfort_against_differences_of_the_study() {
    let model = linkage::BicycleSuspensionLinkage;
    let mut options = StudyOptions {
        pinned: vec!["x_cf".into()],
        wheelbase_points: Some(("front_wheel".into(), "rear_wheel".into())),
        speeds: vec![5.0],
        step_height: 0.05,
        comfort: Some({
            let mut c =
                ComfortStudy::new("rider", &[RoadClass::C], Weighting::Wk).with_sensitivities();
            c.tolerance = 1e-12;
            c
        }),
        ..StudyOptions::default()
    };
    options.step.grid.t_end = 0.05;
    options.step.settling_horizon = 0.05;
    let p0 = model.params();
    let study = run(&model, &p0, &options).expect("study");
    let s = &study.sensitivities;
    assert!(s.not_computed.is_none(), "{:?}", s.not_computed);
    assert!(s.comfort_note.is_none(), "{:?}", s.comfort_note);
    let comfort: Vec<_> = s
        .rankings
        .iter()
        .filter(|r| matches!(r.quantity, Quantity::Comfort { .. }))
        .collect();
    assert_eq!(comfort.len(), 1);
    let r = comfort[0];
    let adaptive = weighted_rms(&study);
    assert!(
        (r.value - adaptive).abs() <= 1e-6 * adaptive,
        "fixed nodes {}, adaptive {adaptive}",
        r.value
    );

    let info = model.info();
    let changes: Vec<f64> = info
        .params
        .iter()
        .enumerate()
        .map(|(k, sp)| {
            let v = study.parameters[k];
            let w = width(info, v, k);
            let h = 1e-3 * w;
            let at = |t: f64| {
                let mut p = p0.clone();
                p.set(&sp.name, t).unwrap();
                weighted_rms(&run(&model, &p, &options).expect("study"))
            };
            (at(v + h) - at(v - h)) / (2.0 * h) * w
        })
        .collect();
    let scale = changes.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(scale > 0.0, "nothing moves a_w");
    for (k, &c) in changes.iter().enumerate() {
        let e = r.derivatives[k] * width(info, study.parameters[k], k);
        assert!(
            (e - c).abs() <= 1e-4 * scale,
            "a_w, {}: exact change {e:e}, central differences {c:e} (largest {scale:e})",
            info.params[k].name
        );
    }
}
