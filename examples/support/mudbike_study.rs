//! The mud bike study's choices, shared by `examples/mudbike.rs`, its tests and benchmarks.

use mbody::core::{CoordinateRange, DistanceLimit, RoadClass, WarningLimits, Weighting};
use mbody::study::{ComfortStudy, StepOptions, StudyOptions};

/// The options of the mud bike study: the assignment's pin, step case and speeds, the spec's
/// limits of the nonlinear model, and the rider's ride comfort.
pub fn options() -> StudyOptions {
    StudyOptions {
        // The rolling mode makes K singular: pin the front tire's rotation (spec).
        pinned: vec!["th_tF".into()],
        wheelbase_points: Some(("front_tire".into(), "rear_tire".into())),
        speeds: vec![1.0, 5.0, 10.0],
        step_height: 0.1,
        step: step_options(),
        // The rider's ride comfort on good to poor roads at the step speeds.
        kinematics: None,
        comfort: Some(ComfortStudy::new(
            "rider",
            &[RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D],
            Weighting::Wk,
        )),
    }
}

/// The step responses (specs/mudbike.md, "The step in the nonlinear model"): the enveloped step
/// of the tire radius `r_tire`, and the limits beyond which the nonlinear model means nothing:
/// lift-off, a contact deflection beyond 0.05 m, a tire ring further than the 0.1 m between
/// ring and rim (r_tire − r_wheel) from its rim's centre, a frame pitch beyond ±0.5 rad.
fn step_options() -> StepOptions {
    let ring = |side: &str| DistanceLimit {
        a: format!("{side}_rim"),
        b: format!("{side}_tire"),
        max: 0.1,
    };
    StepOptions {
        tire_radius: Some("r_tire".into()),
        limits: WarningLimits {
            distances: vec![ring("front"), ring("rear")],
            ranges: vec![CoordinateRange {
                coordinate: "th_f".into(),
                min: -0.5,
                max: 0.5,
            }],
            ..WarningLimits::default()
        },
        ..StepOptions::default()
    }
}
