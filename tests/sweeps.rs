//! Designs of experiments and sweeps: the designs' defining properties, and a sweep of the
//! quarter car checked case by case against its two-mass closed form, and its step peaks and
//! ride comfort against the library's analyses run directly on each case.

use mbody::core::design::{Design, DesignError, Factor, Sampling};
use mbody::core::sensitivity::response::{StepPeakOptions, step_peak_value};
use mbody::core::sweep::{SweepComfort, SweepOptions, SweepStep, run_case, sweep, write_csv};
use mbody::core::{
    ComfortOptions, EquilibriumOptions, Linearization, ModeKind, Model, Parameters, PointJacobian,
    RoadClass, comfort, find_equilibrium,
};

mbody::model!("models/quarter_car.mbd");

fn factors(d: usize) -> Vec<Factor> {
    (0..d)
        .map(|j| Factor::new(&format!("f{j}"), -1.0 - j as f64, 2.0 + j as f64).unwrap())
        .collect()
}

#[test]
fn a_grid_is_the_mixed_radix_count_of_its_levels() {
    let d = Design::new(factors(3), Sampling::Grid(vec![2, 3, 1])).unwrap();
    assert_eq!(d.len(), 6);
    for i in 0..6 {
        let (k0, k1) = (i % 2, i / 2);
        assert_eq!(
            d.unit_point(i).unwrap(),
            vec![k0 as f64, k1 as f64 / 2.0, 0.5]
        );
    }
    // The values span each factor's range.
    assert_eq!(d.case(0).unwrap(), vec![-1.0, -2.0, 0.5]);
    assert_eq!(d.case(5).unwrap(), vec![2.0, 3.0, 0.5]);
}

#[test]
fn halton_points_are_radical_inverses_of_the_index() {
    let d = Design::new(factors(2), Sampling::Halton(5)).unwrap();
    // Base 2: 1/2, 1/4, 3/4, 1/8, 5/8; base 3: 1/3, 2/3, 1/9, 4/9, 7/9 (indices 1 to 5).
    let expect = [
        [0.5, 1.0 / 3.0],
        [0.25, 2.0 / 3.0],
        [0.75, 1.0 / 9.0],
        [0.125, 4.0 / 9.0],
        [0.625, 7.0 / 9.0],
    ];
    for (i, e) in expect.iter().enumerate() {
        let x = d.unit_point(i).unwrap();
        assert!(
            (x[0] - e[0]).abs() < 1e-15 && (x[1] - e[1]).abs() < 1e-15,
            "{i}"
        );
    }
    // Extensible: a longer design starts with the same points.
    let longer = Design::new(factors(2), Sampling::Halton(1000)).unwrap();
    for i in 0..5 {
        assert_eq!(longer.unit_point(i).unwrap(), d.unit_point(i).unwrap());
    }
}

/// Hickernell's centred L2 discrepancy squared of points in the unit cube (closed form).
fn centred_discrepancy2(points: &[Vec<f64>]) -> f64 {
    let (n, d) = (points.len() as f64, points[0].len() as i32);
    let a = |x: f64| (x - 0.5).abs();
    let single: f64 = points
        .iter()
        .map(|p| {
            p.iter()
                .map(|&x| 1.0 + 0.5 * a(x) - 0.5 * a(x) * a(x))
                .product::<f64>()
        })
        .sum();
    let mut pairs = 0.0;
    for p in points {
        for q in points {
            pairs += p
                .iter()
                .zip(q)
                .map(|(&x, &y)| 1.0 + 0.5 * a(x) + 0.5 * a(y) - 0.5 * (x - y).abs())
                .product::<f64>();
        }
    }
    (13.0f64 / 12.0).powi(d) - 2.0 / n * single + pairs / (n * n)
}

#[test]
fn sobol_points_are_nets_of_low_discrepancy_addressable_by_index() {
    let (m, d) = (10, 4);
    let n = 1 << m;
    let sobol = |count, seed| Design::new(factors(d), Sampling::Sobol { count, seed }).unwrap();
    let s = sobol(n, 5);
    let points: Vec<Vec<f64>> = (0..n).map(|i| s.unit_point(i).unwrap()).collect();
    // A (t, m, d)-net: every one-dimensional projection has one point in each of the 2^m
    // intervals, and the first two coordinates (a (0, 2)-sequence) one point in every
    // elementary box of area 2^-m, whatever its shape 2^-a by 2^-(m-a).
    for j in 0..d {
        let mut cells: Vec<usize> = points.iter().map(|p| (p[j] * n as f64) as usize).collect();
        cells.sort_unstable();
        assert_eq!(cells, (0..n).collect::<Vec<_>>(), "coordinate {j}");
    }
    for a in 0..=m {
        let mut boxes: Vec<usize> = points
            .iter()
            .map(|p| {
                let (u, v) = (
                    (p[0] * (1 << a) as f64) as usize,
                    (p[1] * (1 << (m - a)) as f64) as usize,
                );
                u * (1 << (m - a)) + v
            })
            .collect();
        boxes.sort_unstable();
        assert_eq!(
            boxes,
            (0..n).collect::<Vec<_>>(),
            "boxes 2^-{a} by 2^-{}",
            m - a
        );
    }
    // Discrepancy: Monte Carlo's expected centred L2 discrepancy squared is
    // ((5/4)^d − (13/12)^d) / N; a seeded Monte Carlo design has about that, the Sobol design
    // (the net's error falls nearly as 1/N) far less.
    let expected_mc = (1.25f64.powi(d as i32) - (13.0f64 / 12.0).powi(d as i32)) / n as f64;
    let mc = Design::new(factors(d), Sampling::MonteCarlo { count: n, seed: 5 }).unwrap();
    let mc_points: Vec<Vec<f64>> = (0..n).map(|i| mc.unit_point(i).unwrap()).collect();
    let mc_d2 = centred_discrepancy2(&mc_points);
    assert!(
        mc_d2 > expected_mc / 3.0 && mc_d2 < 3.0 * expected_mc,
        "Monte Carlo {mc_d2} against its expectation {expected_mc}"
    );
    let sobol_d2 = centred_discrepancy2(&points);
    assert!(
        sobol_d2 < expected_mc / 20.0,
        "Sobol {sobol_d2} against Monte Carlo's {expected_mc}"
    );
    // The error of integrating Π (π/2) sin(π x_j), whose integral is 1: Monte Carlo's standard
    // error is σ/√N with σ² = (π²/8)^d − 1; the net's is far below it.
    let f = |p: &Vec<f64>| {
        p.iter()
            .map(|&x| std::f64::consts::FRAC_PI_2 * (std::f64::consts::PI * x).sin())
            .product::<f64>()
    };
    let sigma = ((std::f64::consts::PI.powi(2) / 8.0).powi(d as i32) - 1.0).sqrt();
    let mc_error = sigma / (n as f64).sqrt();
    let sobol_error = (points.iter().map(f).sum::<f64>() / n as f64 - 1.0).abs();
    assert!(
        sobol_error < mc_error / 10.0,
        "Sobol error {sobol_error} against Monte Carlo's {mc_error}"
    );
    // Extensible and addressable by index: a case of a short design is that of a long one, and
    // a case alone is the case of a whole design; another seed is another sequence.
    let short = sobol(3, 5);
    for i in 0..3 {
        assert_eq!(short.case(i).unwrap(), s.case(i).unwrap());
    }
    assert_ne!(sobol(n, 6).unit_point(0).unwrap(), points[0]);
}

#[test]
fn a_latin_hypercube_puts_one_case_in_every_stratum() {
    let n = 257;
    let d = Design::new(factors(4), Sampling::LatinHypercube { count: n, seed: 42 }).unwrap();
    for j in 0..4 {
        let mut seen = vec![false; n];
        for i in 0..n {
            let x = d.unit_point(i).unwrap()[j];
            assert!((0.0..1.0).contains(&x));
            let s = (x * n as f64) as usize;
            assert!(!seen[s], "stratum {s} of factor {j} twice");
            seen[s] = true;
        }
    }
    // The same seed gives the same design, another seed another one.
    let again = Design::new(factors(4), Sampling::LatinHypercube { count: n, seed: 42 }).unwrap();
    let other = Design::new(factors(4), Sampling::LatinHypercube { count: n, seed: 43 }).unwrap();
    assert_eq!(again, d);
    assert_ne!(other.unit_point(0).unwrap(), d.unit_point(0).unwrap());
}

#[test]
fn monte_carlo_cases_are_uniform_and_pure_functions_of_seed_and_index() {
    let n = 20_000;
    let mc = |d| Design::new(factors(d), Sampling::MonteCarlo { count: n, seed: 7 }).unwrap();
    let d = mc(3);
    let (mut mean, mut square) = ([0.0; 3], [0.0; 3]);
    for i in 0..n {
        for (j, x) in d.unit_point(i).unwrap().into_iter().enumerate() {
            mean[j] += x / n as f64;
            square[j] += x * x / n as f64;
        }
    }
    // Uniform on [0, 1): mean 1/2 and mean square 1/3, each within 5 standard errors.
    let (se_mean, se_square) = (
        (1.0f64 / 12.0 / n as f64).sqrt(),
        (4.0f64 / 45.0 / n as f64).sqrt(),
    );
    for j in 0..3 {
        assert!((mean[j] - 0.5).abs() < 5.0 * se_mean, "{mean:?}");
        assert!(
            (square[j] - 1.0 / 3.0).abs() < 5.0 * se_square,
            "{square:?}"
        );
    }
    // Adding a factor leaves the others' numbers as they were.
    let wider = mc(4);
    for i in [0, 1, 999, n - 1] {
        assert_eq!(
            wider.unit_point(i).unwrap()[..3],
            d.unit_point(i).unwrap()[..]
        );
    }
}

#[test]
fn shards_are_disjoint_and_cover_the_design() {
    let d = Design::new(factors(1), Sampling::Halton(1001)).unwrap();
    for n in [1, 2, 3, 7, 1001, 2000] {
        let mut next = 0;
        for i in 0..n {
            let r = d.shard(i, n).unwrap();
            assert_eq!(r.start, next);
            assert!(r.len() + 1 >= 1001 / n && r.len() <= 1001 / n + 1);
            next = r.end;
        }
        assert_eq!(next, 1001);
    }
    assert_eq!(
        d.shard(3, 3),
        Err(DesignError::NoSuchShard { shard: 3, count: 3 })
    );
    assert!(d.shard(0, 0).is_err());
}

#[test]
fn bad_designs_are_typed_errors() {
    assert_eq!(
        Design::new(vec![], Sampling::Halton(3)),
        Err(DesignError::NoFactors)
    );
    assert!(matches!(
        Factor::new("k", 2.0, 1.0),
        Err(DesignError::BadRange { .. })
    ));
    assert!(Factor::new("k", 0.0, f64::INFINITY).is_err());
    assert!(matches!(
        Design::new(factors(2), Sampling::Grid(vec![3])),
        Err(DesignError::GridLevels { .. })
    ));
    assert!(matches!(
        Design::new(factors(2), Sampling::Grid(vec![1 << 20, 1 << 20])),
        Err(DesignError::CaseCount(_))
    ));
    assert!(Design::new(factors(2), Sampling::MonteCarlo { count: 0, seed: 1 }).is_err());
    let mut twice = factors(1);
    twice.push(twice[0].clone());
    assert!(matches!(
        Design::new(twice, Sampling::Halton(3)),
        Err(DesignError::DuplicateFactor(_))
    ));
    assert_eq!(
        Design::new(
            factors(1),
            Sampling::Sobol {
                count: 65537,
                seed: 0
            }
        ),
        Err(DesignError::TooManySobolCases(65537))
    );
    assert_eq!(
        Design::new(
            factors(1),
            Sampling::Sobol {
                count: 2,
                seed: 1 << 32
            }
        ),
        Err(DesignError::SobolSeed(1 << 32))
    );
    assert!(matches!(
        Design::new(factors(257), Sampling::Sobol { count: 2, seed: 0 }),
        Err(DesignError::TooManyFactors {
            sampling: "Sobol",
            max: 256,
            found: 257
        })
    ));
    let d = Design::new(factors(1), Sampling::Halton(3)).unwrap();
    assert!(matches!(
        d.case(3),
        Err(DesignError::NoSuchCase { index: 3, cases: 3 })
    ));
    // A parameter without a declared range needs its range given.
    let info = QuarterCar.info();
    assert_eq!(
        Factor::declared(info, "k_s"),
        Err(DesignError::NoRange("k_s".into()))
    );
    assert!(matches!(
        Factor::declared(info, "k_z"),
        Err(DesignError::UnknownParameter { .. })
    ));
}

/// The quarter car's two natural frequencies (Hz) from `det(K − ω²M) = 0` with
/// `M = diag(m_s, m_u)`, `K = [[k_s, −k_s], [−k_s, k_s + k_t]]`.
fn quarter_car_frequencies(m_s: f64, m_u: f64, k_s: f64, k_t: f64) -> [f64; 2] {
    let (a, b, c) = (m_s * m_u, -(m_s * (k_s + k_t) + m_u * k_s), k_s * k_t);
    let root = (b * b - 4.0 * a * c).sqrt();
    let w2 = [(-b - root) / (2.0 * a), 2.0 * c / (-b - root)];
    w2.map(|w| w.sqrt() / (2.0 * std::f64::consts::PI))
}

#[test]
fn a_sweep_of_the_quarter_car_matches_its_closed_form_case_by_case() {
    let design = Design::new(
        vec![
            Factor::new("k_s", 10e3, 40e3).unwrap(),
            Factor::new("m_s", 200.0, 400.0).unwrap(),
        ],
        Sampling::Grid(vec![4, 3]),
    )
    .unwrap();
    let base = QuarterCar.params();
    let options = SweepOptions {
        damped: true,
        ..SweepOptions::default()
    };
    let results = sweep(
        &QuarterCar,
        &base,
        &design,
        0..design.len(),
        &options,
        &|_| {},
    )
    .unwrap();
    assert_eq!(results.len(), 12);
    for r in &results {
        let o = r.outcome.as_ref().expect("every case computes");
        let (k_s, m_s) = (r.values[0], r.values[1]);
        let f = quarter_car_frequencies(m_s, base.m_u, k_s, base.k_t);
        for (m, f) in o.modes.iter().zip(f) {
            assert_eq!(m.kind, ModeKind::Elastic);
            assert!(
                (m.frequency_hz - f).abs() < 1e-9 * f,
                "{} vs {f}",
                m.frequency_hz
            );
        }
        assert_eq!(o.poles.len(), 2);
        // The equilibrium: the body's height above the wheel is the spring's free length less
        // its static deflection m_s g / k_s.
        let sag = m_s * base.g / k_s;
        assert!(((o.equilibrium[0] - o.equilibrium[1]) - (base.L_s - sag)).abs() < 1e-9);
    }
}

#[test]
fn step_peaks_and_comfort_of_a_sweep_are_those_of_each_case_run_directly() {
    let design = Design::new(
        vec![
            Factor::new("c_s", 800.0, 3000.0).unwrap(),
            Factor::new("k_s", 15e3, 30e3).unwrap(),
        ],
        Sampling::Sobol { count: 4, seed: 1 },
    )
    .unwrap();
    let base = QuarterCar.params();
    let step = SweepStep {
        input: 0,
        height: 0.05,
        t_end: 3.0,
        samples: 3000,
    };
    let ride = |road| ComfortOptions {
        point: "chassis".into(),
        road,
        speed: 10.0,
        delays: vec![0.0],
        samples: 2,
        ..ComfortOptions::default()
    };
    let options = |road| SweepOptions {
        step: Some(step.clone()),
        comfort: Some(SweepComfort {
            options: ride(road),
            wheelbase: None,
        }),
        ..SweepOptions::default()
    };
    let b = sweep(
        &QuarterCar,
        &base,
        &design,
        0..4,
        &options(RoadClass::B),
        &|_| {},
    )
    .unwrap();
    let c = sweep(
        &QuarterCar,
        &base,
        &design,
        0..4,
        &options(RoadClass::C),
        &|_| {},
    )
    .unwrap();
    for (rb, rc) in b.iter().zip(&c) {
        let (ob, oc) = (rb.outcome.as_ref().unwrap(), rc.outcome.as_ref().unwrap());
        let mut p = base.clone();
        p.set("c_s", rb.values[0]).unwrap();
        p.set("k_s", rb.values[1]).unwrap();
        let eq = find_equilibrium(&QuarterCar, &p, &EquilibriumOptions::default()).unwrap();
        let lin = Linearization::at_equilibrium(&QuarterCar, &p, &eq).unwrap();
        assert_eq!(ob.step_peaks.len(), 2);
        for (k, peak) in ob.step_peaks.iter().enumerate() {
            let mut output = vec![0.0; 2];
            output[k] = 1.0;
            let direct = step_peak_value(
                &lin,
                &StepPeakOptions {
                    input: 0,
                    height: step.height,
                    output,
                    t_end: step.t_end,
                    samples: step.samples,
                },
            )
            .unwrap();
            assert_eq!((peak.value, peak.time), (direct.value, direct.time));
            // Both masses settle a step height up; the underdamped body mode overshoots.
            assert!(peak.value > step.height && peak.time > 0.0, "{peak:?}");
        }
        let points = PointJacobian::of(&QuarterCar, &p, &eq.q).unwrap();
        let direct = comfort(&lin, &points, &ride(RoadClass::B)).unwrap();
        let cb = ob.comfort.unwrap();
        assert_eq!((cb.weighted_rms, cb.rms), (direct.weighted_rms, direct.rms));
        // ISO 8608: class C has four times class B's spectrum, so twice its RMS values.
        let cc = oc.comfort.unwrap();
        assert!((cc.weighted_rms / cb.weighted_rms - 2.0).abs() < 1e-6);
        assert!((cc.rms / cb.rms - 2.0).abs() < 1e-6);
    }
    // A wheelbase needs two inputs; the quarter car has one: every case says so, and the sweep
    // goes on.
    let wrong = SweepOptions {
        comfort: Some(SweepComfort {
            options: ride(RoadClass::B),
            wheelbase: Some(("chassis".into(), "wheel".into())),
        }),
        ..SweepOptions::default()
    };
    let results = sweep(&QuarterCar, &base, &design, 0..4, &wrong, &|_| {}).unwrap();
    for r in &results {
        let e = r.outcome.as_ref().unwrap_err();
        assert!(
            e.contains("the ride comfort") && e.contains("two inputs"),
            "{e}"
        );
    }
}

#[test]
fn a_failing_case_records_its_error_and_the_sweep_goes_on() {
    let design = Design::new(
        vec![Factor::new("m_s", -300.0, 300.0).unwrap()],
        Sampling::Grid(vec![3]),
    )
    .unwrap();
    let results = sweep(
        &QuarterCar,
        &QuarterCar.params(),
        &design,
        0..3,
        &SweepOptions::default(),
        &|_| {},
    )
    .unwrap();
    let e = results[0].outcome.as_ref().unwrap_err();
    assert!(
        e.contains("m_s") && e.contains("mass must be positive"),
        "{e}"
    );
    assert!(results[1].outcome.is_err(), "a zero mass");
    assert!(results[2].outcome.is_ok());
    // The CSV says it in the error column and leaves that row's results empty.
    let mut csv = Vec::new();
    write_csv(&QuarterCar, &design, &results, &mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "case,m_s [kg],error,mode_1_hz,mode_1_zeta,mode_2_hz,mode_2_zeta"
    );
    assert!(lines[1].starts_with("0,-300,"));
    assert!(lines[1].ends_with(",,,,"));
    let last: Vec<&str> = lines[3].split(',').collect();
    let Ok(o) = &results[2].outcome else {
        unreachable!()
    };
    assert_eq!(last[0], "2");
    assert_eq!(last[1].parse::<f64>().unwrap(), 300.0);
    assert_eq!(last[2], "");
    assert_eq!(last[3].parse::<f64>().unwrap(), o.modes[0].frequency_hz);
}

#[test]
fn threads_and_shards_change_nothing() {
    let factors = vec![
        Factor::new("k_s", 10e3, 40e3).unwrap(),
        Factor::new("c_s", 500.0, 3000.0).unwrap(),
    ];
    let samplings = [
        Sampling::LatinHypercube { count: 40, seed: 3 },
        Sampling::Sobol { count: 40, seed: 3 },
    ];
    let base = QuarterCar.params();
    for sampling in samplings {
        let design = Design::new(factors.clone(), sampling).unwrap();
        let run = |threads, cases| {
            let options = SweepOptions {
                damped: true,
                threads: Some(threads),
                ..SweepOptions::default()
            };
            sweep(&QuarterCar, &base, &design, cases, &options, &|_| {}).unwrap()
        };
        let one = run(1, 0..40);
        assert_eq!(run(2, 0..40), one);
        let mut sharded = Vec::new();
        for i in 0..3 {
            sharded.extend(run(2, design.shard(i, 3).unwrap()));
        }
        assert_eq!(sharded, one);
        // A case alone is the same case.
        let options = SweepOptions {
            damped: true,
            ..SweepOptions::default()
        };
        assert_eq!(run_case(&QuarterCar, &base, &design, 17, &options), one[17]);
    }
}
