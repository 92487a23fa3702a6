//! Ride comfort of the mud bike's rider on ISO 8608 roads, ISO 2631-1 weighted.

mod common;

use common::study::mudbike_linearization;
use mbody::core::{
    ComfortOptions, Complex, Linearization, PointJacobian, RoadClass, Weighting, comfort,
    frequency_response,
};

mbody::model!("models/mudbike.mbd");

fn setup() -> (Linearization, PointJacobian, f64) {
    let p = MudBikeParams::default();
    let (lin, wb) = mudbike_linearization(&MudBike, &p);
    let points = PointJacobian::of(&MudBike, &p, lin.q0.as_slice()).expect("point Jacobian");
    (lin, points, wb)
}

#[test]
fn a_slow_road_lifts_the_whole_bike() {
    // Far below the first resonance the bike rides the road rigidly: every height moves with it.
    let (lin, _, _) = setup();
    let x = frequency_response(&lin, &[0.0, 0.0], 0.01).expect("response");
    for name in ["y_f", "y_tF", "y_tB"] {
        let i = lin
            .coordinates
            .iter()
            .position(|c| *c == name)
            .expect("coordinate");
        assert!(
            (x[i].re - 1.0).abs() < 1e-3 && x[i].im.abs() < 1e-2,
            "{name}: {}",
            x[i]
        );
    }
}

#[test]
fn rider_comfort_on_iso_roads() {
    let (lin, points, wb) = setup();
    let run = |road, speed: f64| {
        let options = ComfortOptions {
            point: "rider".into(),
            road,
            speed,
            delays: vec![0.0, wb / speed],
            ..Default::default()
        };
        comfort(&lin, &points, &options).expect("comfort")
    };
    for v in [1.0, 5.0, 10.0] {
        let b = run(RoadClass::B, v);
        println!(
            "class B at {v} m/s: a_w = {:.4} m/s², unweighted {:.4} m/s²",
            b.weighted_rms, b.rms
        );
        assert!(b.weighted_rms > 0.0 && b.weighted_rms < b.rms);
        let c = run(RoadClass::C, v);
        assert!((c.weighted_rms / b.weighted_rms - 2.0).abs() < 1e-12);
    }
    // Faster over the same road is rougher for the rider.
    assert!(run(RoadClass::B, 10.0).weighted_rms > run(RoadClass::B, 1.0).weighted_rms);
}

#[test]
fn a_w_is_integrated_to_its_stated_accuracy() {
    // The reference: composite Simpson in ln f on 400 000 equal steps over the comfort band
    // (steps of 1.3e-5 in ln f, 5e-5 Hz at the 4.17 Hz pole whose half-width is 0.035 Hz),
    // with the wheelbase delay, class B at 5 m/s.
    let (lin, points, wb) = setup();
    let speed = 5.0;
    let options = ComfortOptions {
        point: "rider".into(),
        road: RoadClass::B,
        speed,
        delays: vec![0.0, wb / speed],
        ..Default::default()
    };
    let r = comfort(&lin, &points, &options).expect("comfort");
    let k = points
        .points
        .iter()
        .position(|p| *p == "rider")
        .expect("rider");
    let row = points.jacobian.row(2 * k + 1);
    let density = |f: f64| {
        let x = frequency_response(&lin, &options.delays, f).expect("response");
        let w = 2.0 * std::f64::consts::PI * f;
        let y: Complex<f64> = row.iter().zip(x.iter()).map(|(r, xi)| xi * *r).sum();
        let a = y.norm() * w * w;
        Weighting::Wk.gain(f).powi(2) * a * a * RoadClass::B.time_density(f, speed)
    };
    let (lo, hi) = options.band;
    let reference = common::simpson_in_ln_f(lo, hi, 400_000, density).sqrt();
    let error = (r.weighted_rms - reference).abs() / reference;
    println!(
        "a_w {} m/s² in {} evaluations",
        r.weighted_rms, r.evaluations
    );
    assert!(
        error < 1e-8,
        "a_w {} vs {reference}: {error:e}",
        r.weighted_rms
    );
}
