//! Transmissibility against closed forms: the base-excited oscillator's
//! `|H| = √((k² + (cω)²) / ((k − mω²)² + (cω)²))` and its phase, a mass between two road
//! inputs one of them delayed (the continuous phase with the delay's `−ωτ`), and bad options.

use std::f64::consts::PI;

use mbody_core::{
    AnalysisError, Axis, Linearization, Output, PointJacobian, Reference, TransmissibilityOptions,
    response_at, transmissibility,
};
use nalgebra::{Complex, DMatrix, DVector};

/// A mass `m` on springs `kᵢ` and dampers `cᵢ` to bases that follow input `i`.
fn oscillator(m: f64, springs: &[(f64, f64)]) -> (Linearization, PointJacobian) {
    let one = |v: f64| DMatrix::from_element(1, 1, v);
    let row = |f: fn(&(f64, f64)) -> f64| {
        DMatrix::from_row_slice(1, springs.len(), &springs.iter().map(f).collect::<Vec<_>>())
    };
    let lin = Linearization {
        coordinates: vec!["y".into()],
        inputs: (0..springs.len()).map(|i| format!("u{i}")).collect(),
        q0: vec![0.0],
        u0: vec![0.0; springs.len()],
        mass: one(m),
        stiffness: one(springs.iter().map(|s| s.0).sum()),
        damping: one(springs.iter().map(|s| s.1).sum()),
        b_u: row(|s| s.0),
        b_ud: row(|s| s.1),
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

fn vertical() -> Output {
    Output::Acceleration {
        point: "mass".into(),
        axis: Axis::Y,
    }
}

#[test]
fn base_excited_oscillator_follows_its_closed_form() {
    let (m, k, c) = (2.5, 4.0e4, 30.0);
    let (lin, points) = oscillator(m, &[(k, c)]);
    let options = TransmissibilityOptions {
        delays: vec![0.0],
        band: (0.1, 200.0),
        samples: 1001,
        reference: Reference::Acceleration,
    };
    let bode = transmissibility(&lin, Some(&points), &vertical(), &options).unwrap();
    let coordinate = transmissibility(
        &lin,
        None,
        &Output::Coordinate("y".into()),
        &TransmissibilityOptions {
            reference: Reference::Height,
            ..options.clone()
        },
    )
    .unwrap();
    // The resonance, √(k/m)/2π ≈ 20.1 Hz, lies inside the band, with ζ ≈ 0.05.
    let peak = bode.magnitude.iter().cloned().fold(0.0, f64::max);
    assert!(peak > 9.0, "the resonance peak {peak}");
    for (i, &f) in bode.frequencies.iter().enumerate() {
        let w = 2.0 * PI * f;
        let closed =
            ((k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2))).sqrt();
        let phase = (c * w).atan2(k) - (c * w).atan2(k - m * w * w);
        for (what, got) in [("acceleration", &bode), ("coordinate", &coordinate)] {
            let err = (got.magnitude[i] - closed).abs() / closed;
            assert!(
                err < 1e-12,
                "{what} |H| at {f} Hz: {} against {closed} ({err:e})",
                got.magnitude[i]
            );
            assert!(
                (got.phase[i] - phase).abs() < 1e-12,
                "{what} phase at {f} Hz: {} against {phase}",
                got.phase[i]
            );
        }
    }
    // Per unit road height the acceleration is ω² times as large, with the sign of −ω².
    let f = 7.0;
    let w = 2.0 * PI * f;
    let per_height = response_at(&lin, Some(&points), &vertical(), &[0.0], f).unwrap();
    let h = Complex::new(k, c * w) / Complex::new(k - m * w * w, c * w);
    assert!((per_height - (-h * w * w)).norm() < 1e-12 * (h * w * w).norm());
}

#[test]
fn a_delayed_wheel_adds_its_lag_and_the_phase_stays_continuous() {
    let (m, k1, c1, k2, c2, tau) = (3.0, 1.0e4, 20.0, 2.5e4, 45.0, 0.37);
    let (lin, points) = oscillator(m, &[(k1, c1), (k2, c2)]);
    let options = TransmissibilityOptions {
        delays: vec![0.0, tau],
        band: (0.2, 60.0),
        samples: 4001,
        reference: Reference::Acceleration,
    };
    let bode = transmissibility(&lin, Some(&points), &vertical(), &options).unwrap();
    for (i, &f) in bode.frequencies.iter().enumerate() {
        let w = 2.0 * PI * f;
        let closed = (Complex::new(k1, c1 * w)
            + Complex::new(k2, c2 * w) * Complex::from_polar(1.0, -w * tau))
            / Complex::new(k1 + k2 - m * w * w, (c1 + c2) * w);
        assert!(
            (bode.response[i] - closed).norm() < 1e-12 * closed.norm(),
            "at {f} Hz: {} against {closed}",
            bode.response[i]
        );
    }
    // Only the delayed wheel: the phase is the oscillator's minus ωτ, continuous over the
    // band although ωτ turns through 2π many times (0.37 s · 60 Hz ≈ 22 turns).
    let (lin, points) = oscillator(m, &[(0.0, 0.0), (k2, c2)]);
    let bode = transmissibility(&lin, Some(&points), &vertical(), &options).unwrap();
    let first = bode.frequencies[0];
    let w0 = 2.0 * PI * first;
    let continuous = |f: f64| {
        let w = 2.0 * PI * f;
        (c2 * w).atan2(k2) - (c2 * w).atan2(k2 - m * w * w) - w * tau
    };
    // The first value is the principal one; from there on the unwrapped phase is continuous.
    let offset = bode.phase[0] - continuous(first);
    assert!((offset / (2.0 * PI)).fract().abs() < 1e-9 && w0 * tau < PI);
    for (i, &f) in bode.frequencies.iter().enumerate() {
        let want = continuous(f) + offset;
        assert!(
            (bode.phase[i] - want).abs() < 1e-9,
            "phase at {f} Hz: {} against {want}",
            bode.phase[i]
        );
    }
    assert!(bode.phase.last().unwrap() < &(-40.0 * PI));
}

#[test]
fn bad_options_are_typed_errors() {
    let (lin, points) = oscillator(1.0, &[(1.0e3, 1.0)]);
    let options = TransmissibilityOptions {
        delays: vec![0.0],
        ..TransmissibilityOptions::default()
    };
    let run = |output: &Output, points: Option<&PointJacobian>, o: &TransmissibilityOptions| {
        transmissibility(&lin, points, output, o).unwrap_err()
    };
    assert!(matches!(
        run(&Output::Coordinate("z".into()), None, &options),
        AnalysisError::UnknownCoordinate { .. }
    ));
    let wheel = Output::Acceleration {
        point: "wheel".into(),
        axis: Axis::X,
    };
    assert!(matches!(
        run(&wheel, Some(&points), &options),
        AnalysisError::UnknownPoint { .. }
    ));
    assert!(matches!(
        run(&vertical(), None, &options),
        AnalysisError::InvalidOption {
            option: "points",
            ..
        }
    ));
    let wrong = PointJacobian {
        jacobian: DMatrix::zeros(2, 3),
        ..points.clone()
    };
    assert!(matches!(
        run(&vertical(), Some(&wrong), &options),
        AnalysisError::InvalidOption {
            option: "points",
            ..
        }
    ));
    for (o, name) in [
        (
            TransmissibilityOptions {
                delays: vec![],
                ..options.clone()
            },
            "delays",
        ),
        (
            TransmissibilityOptions {
                delays: vec![f64::NAN],
                ..options.clone()
            },
            "delays",
        ),
        (
            TransmissibilityOptions {
                samples: 1,
                ..options.clone()
            },
            "samples",
        ),
    ] {
        let e = run(&vertical(), Some(&points), &o);
        assert!(
            matches!(e, AnalysisError::InvalidOption { option, .. } if option == name),
            "{name}: {e}"
        );
    }
    for band in [(0.0, 10.0), (10.0, 1.0), (1.0, f64::INFINITY)] {
        let o = TransmissibilityOptions {
            band,
            ..options.clone()
        };
        assert!(transmissibility(&lin, Some(&points), &vertical(), &o).is_err());
    }
    let mut broken = lin.clone();
    broken.mass[(0, 0)] = f64::NAN;
    assert!(matches!(
        transmissibility(&broken, Some(&points), &vertical(), &options).unwrap_err(),
        AnalysisError::NotFinite { .. }
    ));
}
