//! The tie between the time and the frequency domain: on a sum-of-cosines road (ISO 8608 class C,
//! deterministic amplitudes, seeded random phases) the quarter car's linear time response,
//! weighted by the digital `Wk` filter and averaged over one whole period in steady state, gives
//! the frequency-domain `a_w` on the same spectral lines, `a_w² = Σ |W H_a|² Aₖ²/2`; and that
//! line sum approaches the continuous-spectrum integral of [`comfort`] as the lines get denser.
//!
//! **The same band in both.** The road's lines cover ISO 8608's spatial band, 0.011–2.83
//! cycles/m ([`RoadClass::SPATIAL_BAND`]); at `v` = 10 m/s that is 0.11–28.3 Hz, the band
//! [`comfort`] integrates over here ([`RoadClass::time_band`]).
//!
//! **Why the time domain is exact here.** The road is sampled every `T` and the linear response
//! is exact for the sampled road's linear interpolant ([`linear_response`]), whose line at `ω`
//! has the amplitude `sinc²(ωT/2)` of the line itself (the interpolating triangle's spectrum)
//! plus images near multiples of `2π/T`, which the quarter car filters out; the digital filter's
//! own response `W_d(e^{jωT})` is known. Over one common period `L/v` of the lines, sampled at
//! `N` points, distinct lines are orthogonal, so the mean square of the steady state is the sum
//! over lines exactly. The start (the road does not start at the equilibrium's height, the filter
//! starts from rest) decays within two periods: the slowest pole is the weighting's 0.4 Hz high
//! pass, `e^{−ζω·20 s} ≈ 4·10⁻¹⁶` (after one period, `2·10⁻⁸`, it is still visible).
//!
//! The quarter car is the README's (`models/quarter_car.mbd`, its matrices derived by hand in
//! `tests/zoo_quarter_car.rs`).

use std::f64::consts::PI;

use mbody_core::weighting::{FrequencyWeighting, WeightingFilter};
use mbody_core::{
    ComfortOptions, CosineSum, Linearization, PointJacobian, Profile, RandomRoadOptions,
    ResponseOptions, RoadClass, RoadInput, SampleGrid, Weighting, comfort, frequency_response,
    linear_response, random_road,
};
use nalgebra::{DMatrix, DVector, dmatrix};

const SPEED: f64 = 10.0;

/// The quarter car linearized about its equilibrium, and the chassis point.
fn quarter_car() -> (Linearization, PointJacobian) {
    let (m_s, m_u, k_s, c_s, k_t, c_t) = (300.0, 40.0, 20e3, 1.5e3, 200e3, 50.0);
    let lin = Linearization {
        coordinates: vec!["z_s".into(), "z_u".into()],
        inputs: vec!["road".into()],
        q0: vec![0.0, 0.0],
        u0: vec![0.0],
        mass: dmatrix![m_s, 0.0; 0.0, m_u],
        stiffness: dmatrix![k_s, -k_s; -k_s, k_s + k_t],
        damping: dmatrix![c_s, -c_s; -c_s, c_s + c_t],
        b_u: dmatrix![0.0; k_t],
        b_ud: dmatrix![0.0; c_t],
        static_forces: vec![0.0, 0.0],
        stiffness_mismatch: 0.0,
        loops: None,
    };
    let points = PointJacobian {
        points: vec!["chassis".into()],
        p0: DVector::zeros(2),
        jacobian: DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.0, 0.0]),
    };
    (lin, points)
}

fn road(length: f64) -> CosineSum {
    random_road(&RandomRoadOptions {
        class: RoadClass::C,
        length,
        band: RoadClass::SPATIAL_BAND,
        seed: 12,
    })
    .unwrap()
}

/// `|a(f)|` of the chassis per unit road height.
fn acceleration_gain(lin: &Linearization, f: f64) -> f64 {
    let x = frequency_response(lin, &[0.0], f).unwrap();
    let w = 2.0 * PI * f;
    x[0].norm() * w * w
}

/// `Σ |W(fₖ)|² |a(fₖ)|² Aₖ²/2 · factor(fₖ)` over the road's lines at `SPEED`.
fn line_sum(
    lin: &Linearization,
    road: &CosineSum,
    weight: impl Fn(f64) -> f64,
    factor: impl Fn(f64) -> f64,
) -> f64 {
    road.frequencies()
        .iter()
        .zip(road.amplitudes())
        .map(|(&n, &a)| {
            let f = SPEED * n;
            (weight(f) * acceleration_gain(lin, f)).powi(2) * a * a / 2.0 * factor(f)
        })
        .sum()
}

#[test]
fn time_domain_a_w_equals_the_line_sum_and_approaches_the_integral() {
    let (lin, points) = quarter_car();
    let length = 100.0;
    let road = road(length);
    let period = length / SPEED;
    let dt = 5e-5;
    let per_period = (period / dt).round() as usize;
    assert!((per_period as f64 * dt - period).abs() < 1e-9);
    // Two periods to settle, one to measure.
    let samples = 3 * per_period;
    let distance: Vec<f64> = (0..=samples).map(|i| i as f64 * dt * SPEED).collect();
    let height: Vec<f64> = distance.iter().map(|&s| road.eval(s).0).collect();
    let input = RoadInput::new(vec![Profile::Sampled {
        start: 0.0,
        speed: SPEED,
        distance,
        height,
    }])
    .unwrap();
    let history = linear_response(
        &lin,
        &input,
        Some(&points),
        &ResponseOptions {
            grid: SampleGrid {
                t_end: samples as f64 * dt,
                dt,
            },
            initial: None,
        },
    )
    .unwrap();
    let a = history.acceleration("z_s").unwrap();
    let filter = WeightingFilter::new(FrequencyWeighting::Wk, 1.0 / dt).unwrap();
    let weighted = filter.apply(&a);
    let last = &weighted[weighted.len() - per_period..];
    let time_domain = (last.iter().map(|x| x * x).sum::<f64>() / per_period as f64).sqrt();

    // The same lines in the frequency domain, with the digital filter's response and the
    // interpolant's sinc²: equal to 1e-8. The residual (7.5e-9 at T = 50 µs, 3e-8 at 100 µs)
    // falls like T²: the interpolant's images near 1/T, aliased back onto the lines.
    let digital = |f: f64| filter.response(f).norm();
    let sinc4 = |f: f64| {
        let x = PI * f * dt;
        (x.sin() / x).powi(4)
    };
    let exact = line_sum(&lin, &road, digital, sinc4).sqrt();
    let rel = (time_domain - exact).abs() / exact;
    assert!(
        rel < 1e-8,
        "time domain {time_domain} against the line sum {exact}: {rel:e}"
    );
    // With the analog weighting and the lines themselves the difference is the filter's
    // deviation from the analog |W| (at most its max_error over 0.5–80 Hz; the lines below
    // 0.5 Hz carry almost no weighted power) and the interpolation's (ωT)²/12 at most.
    let analog = |f: f64| Weighting::Wk.gain(f);
    let lines = line_sum(&lin, &road, analog, |_| 1.0).sqrt();
    let bound = filter.max_error() + (2.0 * PI * 2.83 * SPEED * dt).powi(2) / 12.0;
    let rel = (time_domain - lines).abs() / lines;
    assert!(
        rel < bound,
        "time domain {time_domain} against the analog line sum {lines}: {rel:e} (bound {bound:e})"
    );

    // The continuous spectrum over the same band.
    let continuous = comfort(
        &lin,
        &points,
        &ComfortOptions {
            point: "chassis".into(),
            road: RoadClass::C,
            speed: SPEED,
            delays: vec![0.0],
            weighting: Weighting::Wk,
            band: RoadClass::time_band(SPEED),
            tolerance: 1e-10,
            samples: 2,
        },
    )
    .unwrap()
    .weighted_rms;
    // Each line stands for a cell of width 1/L, centred on it inside the band: a midpoint rule
    // for the integral over n. By Euler–Maclaurin its interior curvature terms cancel, and what
    // is left is second order in the spacing with the slope of the weighted density at the band's
    // edges (and the two edge cells, whose lines are off centre), where that density is small:
    // 0.11 Hz lies far below the weighting's 0.4 Hz high pass. The stated tolerance at L = 100 m
    // (0.01 cycles/m, 0.1 Hz at 10 m/s) is 1e-5; the difference falls as the lines get denser
    // until it meets the integral's own accuracy (1e-10 in a_w², rounding of the sums).
    let errors: Vec<f64> = [100.0, 200.0, 400.0, 800.0]
        .iter()
        .map(|&l| {
            let sum = line_sum(&lin, &self::road(l), analog, |_| 1.0).sqrt();
            (sum - continuous) / continuous
        })
        .collect();
    assert!(
        errors[0].abs() < 1e-5,
        "lines at L = 100 m against the integral: {:e}",
        errors[0]
    );
    assert!(
        errors[1].abs() < errors[0].abs() / 4.0 && errors[2].abs() < errors[1].abs() / 4.0,
        "the line-spacing error falls at least like the spacing squared: {errors:?}"
    );
    assert!(errors[3].abs() < 1e-8, "at L = 800 m: {errors:?}");
    eprintln!(
        "a_w: time domain {time_domain}, digital line sum {exact}, analog line sum {lines}, \
         integral {continuous}; lines against the integral {errors:?}"
    );
}
