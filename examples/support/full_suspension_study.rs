//! The Horst-link bike's study choices, shared by `examples/full_suspension.rs` and its test.

use mbody::core::kinematics::Travel;
use mbody::core::{DistanceLimit, ModelInfo, RoadClass, WarningLimits, Weighting};
use mbody::study::{
    ChainOptions, ComfortStudy, KinematicOptions, ShockSpring, StepOptions, StudyOptions,
};

/// The chainstay's rotation from top-out through the travel (rad): 140 mm at the axle.
pub const TRAVEL: f64 = 0.36;

/// The options of the Horst-link study of `models/horst_link.mbd` (`info`): the front tire's
/// rolling pinned, the wheelbase between the tires, steps at 1, 5 and 10 m/s, the rider's ride
/// comfort, and the kinematic sweep of the rear suspension from top-out (the chainstay angle of
/// the model's reference configuration) through its travel.
pub fn options(info: &ModelInfo) -> StudyOptions {
    let top_out = info
        .coordinates
        .iter()
        .find(|c| c.name == "th_cs")
        .map_or(0.0, |c| c.default);
    let ring = |side: &str| DistanceLimit {
        a: format!("{side}_rim"),
        b: format!("{side}_tire"),
        max: 0.06,
    };
    let bodies = [
        ("frame", "m_f"),
        ("chainstay", "m_cs"),
        ("seatstay", "m_ss"),
        ("rocker", "m_rk"),
        ("front_rim", "m_rim"),
        ("rear_rim", "m_rim"),
        ("front_tire", "m_tire"),
        ("rear_tire", "m_tire"),
        ("rider", "m_b"),
    ];
    StudyOptions {
        // The rolling direction makes K singular: pin the front tire's rotation.
        pinned: vec!["th_tF".into()],
        wheelbase_points: Some(("front_tire".into(), "rear_tire".into())),
        speeds: vec![1.0, 5.0, 10.0],
        step_height: 0.05,
        step: StepOptions {
            tire_radius: Some("r_tire".into()),
            limits: WarningLimits {
                distances: vec![ring("front"), ring("rear")],
                ..WarningLimits::default()
            },
            ..StepOptions::default()
        },
        comfort: Some(ComfortStudy::new(
            "rider",
            &[RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D],
            Weighting::Wk,
        )),
        kinematics: Some(KinematicOptions {
            frame: "frame".into(),
            driver: "th_cs".into(),
            travel: Travel {
                from: top_out,
                to: top_out - TRAVEL,
                positions: 145,
            },
            axle: "seatstay.axle".into(),
            shock: ShockSpring {
                eyes: ("frame.shock_mount".into(), "rocker.eye".into()),
                rate: "k_shock".into(),
                free_length: "L_shock".into(),
            },
            chain: Some(ChainOptions {
                chainring: "frame.bb".into(),
                chainring_radius: "r_ring".into(),
                cogs: vec!["r_cog_low".into(), "r_cog_high".into()],
                axle_link: "seatstay.link".into(),
                rear_radius: "r_tire".into(),
                front_contact: "front_rim".into(),
                centre_of_mass: bodies
                    .iter()
                    .map(|(b, m)| (b.to_string(), m.to_string()))
                    .collect(),
            }),
        }),
    }
}
