//! Ride comfort: the ISO 2631-1 weighting against the standard's table, the frequency response
//! against the closed form of a base-excited oscillator, the RMS integral against closed forms,
//! and the band integral on a sharp resonance against its antiderivative and a brute-force rule.

use mbody_core::{
    AnalysisError, ComfortOptions, Linearization, PointJacobian, RoadClass, Weighting,
    band_integral, comfort, frequency_response,
};
use nalgebra::{Complex, DMatrix, DVector};

/// A mass `m` on a spring `k` and damper `c` to a base that follows the road.
fn oscillator(m: f64, k: f64, c: f64) -> (Linearization, PointJacobian) {
    let one = |v: f64| DMatrix::from_element(1, 1, v);
    let lin = Linearization {
        coordinates: vec!["y".into()],
        inputs: vec!["u".into()],
        q0: vec![0.0],
        u0: vec![0.0],
        mass: one(m),
        stiffness: one(k),
        damping: one(c),
        b_u: one(k),
        b_ud: one(c),
        static_forces: vec![0.0],
        stiffness_mismatch: 0.0,
        loops: None,
    };
    let points = PointJacobian {
        points: vec!["mass".into()],
        p0: DVector::zeros(2),
        jacobian: DMatrix::from_column_slice(2, 1, &[0.0, 1.0]),
    };
    (lin, points)
}

/// ISO 2631-1:1997 Table 3, `Wk` at the one-third-octave band centres 1 to 80 Hz.
const WK_TABLE: [(f64, f64); 20] = [
    (1.0, 0.482),
    (1.25, 0.484),
    (1.6, 0.494),
    (2.0, 0.531),
    (2.5, 0.631),
    (3.15, 0.804),
    (4.0, 0.967),
    (5.0, 1.039),
    (6.3, 1.054),
    (8.0, 1.036),
    (10.0, 0.988),
    (12.5, 0.902),
    (16.0, 0.768),
    (20.0, 0.636),
    (25.0, 0.513),
    (31.5, 0.405),
    (40.0, 0.314),
    (50.0, 0.246),
    (63.0, 0.186),
    (80.0, 0.132),
];

#[test]
fn wk_follows_the_standard_table() {
    for (f, w) in WK_TABLE {
        // The table gives three decimals at the nominal band centres.
        let g = Weighting::Wk.gain(f);
        assert!((g - w).abs() <= 0.001, "Wk({f} Hz) = {g}, table {w}");
    }
    // Horizontal weighting: flat at 1 Hz, falling as 1/f above the 2 Hz transition.
    let ratio = Weighting::Wd.gain(40.0) / Weighting::Wd.gain(20.0);
    assert!((ratio - 0.5).abs() < 0.02, "{ratio}");
    assert!((Weighting::Wd.gain(1.0) - 1.0).abs() < 0.02);
}

#[test]
fn frequency_response_of_a_base_excited_oscillator() {
    let (m, k, c) = (2.0, 800.0, 6.0);
    let (lin, _) = oscillator(m, k, c);
    for f in [0.3, 3.18, 10.0, 40.0] {
        let w = 2.0 * std::f64::consts::PI * f;
        let exact = Complex::new(k, w * c) / Complex::new(k - m * w * w, w * c);
        let x = frequency_response(&lin, &[0.0], f).expect("response");
        assert!((x[0] - exact).norm() < 1e-12 * exact.norm(), "{f} Hz");
        // A delay only turns the phase.
        let xd = frequency_response(&lin, &[0.1], f).expect("response");
        assert!((xd[0] - exact * Complex::from_polar(1.0, -w * 0.1)).norm() < 1e-12 * exact.norm());
    }
}

#[test]
fn rms_of_a_point_that_follows_the_road() {
    // A very stiff, light suspension: the mass follows the road, |X| = 1 to 3e-7 in the band,
    // so a² S_u = (2πf)⁴ G n₀² v / f² and the RMS over [f_lo, f_hi] is closed form.
    let (lin, points) = oscillator(1e-6, 1e6, 1e-3);
    let options = ComfortOptions {
        point: "mass".into(),
        road: RoadClass::C,
        speed: 8.0,
        delays: vec![0.0],
        ..Default::default()
    };
    let r = comfort(&lin, &points, &options).expect("comfort");
    let g = RoadClass::C.reference_density() * 0.1f64.powi(2) * 8.0;
    let (lo, hi) = options.band;
    let exact = ((2.0 * std::f64::consts::PI).powi(4) * g * (hi.powi(3) - lo.powi(3)) / 3.0).sqrt();
    assert!((r.rms - exact).abs() < 1e-6 * exact, "{} vs {exact}", r.rms);
    assert!(r.weighted_rms < r.rms);
}

#[test]
fn a_rougher_road_class_doubles_the_weighted_rms() {
    let (lin, points) = oscillator(300.0, 2e4, 1.5e3);
    let run = |road| {
        let options = ComfortOptions {
            point: "mass".into(),
            road,
            delays: vec![0.0],
            ..Default::default()
        };
        comfort(&lin, &points, &options)
            .expect("comfort")
            .weighted_rms
    };
    let (b, c) = (run(RoadClass::B), run(RoadClass::C));
    assert!((c / b - 2.0).abs() < 1e-12, "{}", c / b);
}

#[test]
fn bad_options_are_errors() {
    let (lin, points) = oscillator(1.0, 1.0, 1.0);
    let base = ComfortOptions {
        point: "mass".into(),
        delays: vec![0.0],
        ..Default::default()
    };
    for options in [
        ComfortOptions {
            point: "nose".into(),
            ..base.clone()
        },
        ComfortOptions {
            speed: -1.0,
            ..base.clone()
        },
        ComfortOptions {
            band: (5.0, 1.0),
            ..base.clone()
        },
        ComfortOptions {
            samples: 1,
            ..base.clone()
        },
        ComfortOptions {
            tolerance: 0.0,
            ..base.clone()
        },
        ComfortOptions {
            delays: vec![],
            ..base.clone()
        },
    ] {
        assert!(comfort(&lin, &points, &options).is_err(), "{options:?}");
    }
    // An edited linearization is checked as every other analysis checks it.
    let mut nan = lin.clone();
    nan.damping[(0, 0)] = f64::NAN;
    assert!(matches!(
        comfort(&nan, &points, &base),
        Err(mbody_core::AnalysisError::NotFinite {
            what: "damping entry",
            ..
        })
    ));
    let mut wrong = lin;
    wrong.b_u = DMatrix::zeros(1, 2);
    assert!(matches!(
        comfort(&wrong, &points, &base),
        Err(mbody_core::AnalysisError::Size(_))
    ));
}

#[test]
fn band_integral_of_a_sharp_peak_matches_its_antiderivative() {
    // A Lorentzian of half-width 1e-4 Hz at 4.17 Hz: ∫ dγ/((f − f0)² + γ²) = atan((f − f0)/γ).
    let (f0, gamma): (f64, f64) = (4.17, 1e-4);
    let band = (0.5, 80.0);
    let exact = ((band.1 - f0) / gamma).atan() - ((band.0 - f0) / gamma).atan();
    let g = |f: f64| Ok(gamma / ((f - f0).powi(2) + gamma * gamma));
    let features = [
        f0 - 4.0 * gamma,
        f0 - gamma,
        f0,
        f0 + gamma,
        f0 + 4.0 * gamma,
    ];
    for tolerance in [1e-6, 1e-9, 1e-11] {
        let r = band_integral(band, &features, tolerance, g).expect("integral");
        let error = (r.value - exact).abs() / exact;
        assert!(
            error < tolerance,
            "tolerance {tolerance}: relative error {error:e}"
        );
        assert!(r.error_estimate <= tolerance * r.value, "{r:?}");
    }
    // An accuracy out of reach (a jump not given as a feature, at 1e-15) is an error, not a
    // number.
    let jump = band_integral(band, &[], 1e-15, |f: f64| {
        Ok(if f < 3.3 { 1.0 } else { 2.0 })
    });
    assert!(
        matches!(jump, Err(AnalysisError::QuadratureNotConverged { .. })),
        "{jump:?}"
    );
    // The integrand's own failure comes back as it is.
    let failing = band_integral(band, &[], 1e-6, |_| {
        Err(AnalysisError::InvalidOption {
            option: "probe",
            value: "x".into(),
            expected: "y",
        })
    });
    assert!(matches!(
        failing,
        Err(AnalysisError::InvalidOption {
            option: "probe",
            ..
        })
    ));
    for bad in [(0.0, 1.0), (2.0, 1.0), (1.0, f64::INFINITY)] {
        assert!(band_integral(bad, &[], 1e-6, g).is_err(), "{bad:?}");
    }
    assert!(band_integral(band, &[], 0.0, g).is_err());
    assert!(band_integral(band, &[], 1e-6, |_| Ok(f64::NAN)).is_err());
}

#[test]
fn rms_through_a_sharp_resonance_matches_a_brute_force_rule() {
    // ζ = 1e-3 at 3.18 Hz: a peak 0.003 Hz wide. The reference is the unweighted mean square
    // a² S_u of the closed-form transmissibility, by composite Simpson on 4·10⁶ equal steps.
    let (m, k): (f64, f64) = (2.0, 800.0);
    let zeta = 1e-3;
    let c = 2.0 * zeta * (k * m).sqrt();
    let (lin, points) = oscillator(m, k, c);
    let options = ComfortOptions {
        point: "mass".into(),
        road: RoadClass::B,
        speed: 5.0,
        delays: vec![0.0],
        ..Default::default()
    };
    let r = comfort(&lin, &points, &options).expect("comfort");
    let density = |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f;
        let h = Complex::new(k, w * c) / Complex::new(k - m * w * w, w * c);
        (w * w * h.norm()).powi(2) * RoadClass::B.time_density(f, 5.0)
    };
    let (lo, hi) = options.band;
    let n = 4_000_000;
    let step = (hi - lo) / n as f64;
    let sum: f64 = (0..=n)
        .map(|i| {
            let weight = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            weight * density(lo + step * i as f64)
        })
        .sum();
    let reference = (sum * step / 3.0).sqrt();
    let error = (r.rms - reference).abs() / reference;
    assert!(error < 1e-8, "rms {} vs {reference}: {error:e}", r.rms);
    assert!(
        r.error_estimate <= options.tolerance,
        "{}",
        r.error_estimate
    );
}
