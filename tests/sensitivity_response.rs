//! The derivatives of a linear step response's peak and of the ISO 2631 `a_w` on fixed
//! quadrature nodes (`mbody::core::sensitivity::{response, comfort}`), against central finite
//! differences of the same quantities computed again at `p_k ± h` (equilibrium, linearization,
//! peak or quadrature), on the quarter car and the mud bike (rolling direction pinned). The
//! step response itself is checked against the exact sampled response of
//! `mbody::core::linear_response`, and the fixed-node `a_w` against the adaptive quadrature of
//! `mbody::core::comfort` on the same model.
//!
//! As in `tests/sensitivity.rs`, each comparison is of `p_k dX/dp_k` with `h = 1e-5 |p_k|`
//! (`h = 1e-5` for a parameter at 0), to `1e-6` of the largest over the parameters: truncation
//! `O(h²) ≈ 1e-10` relative, rounding of the differenced quantity (about `1e-13` relative) over
//! `1e-5`, `1e-8`. The input matrices' derivatives, by extrapolated differences
//! ([`mbody::core::sensitivity::inputs`]), add about `1e-12` relative.

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::sensitivity::{
    ComfortOutput, FixedNodes, StepPeakOptions, comfort_sensitivity, input_derivatives,
    sensitivities, step_peak, step_peak_value,
};
use mbody::core::{
    EquilibriumOptions, Linearization, Model, Parameters, Profile, ResponseOptions, RoadClass,
    RoadInput, SampleGrid, Weighting, find_equilibrium, linear_response, resonance_features,
};

mod mudbike {
    mbody::model!("models/mudbike.mbd");
}
mod quarter_car {
    mbody::model!("models/quarter_car.mbd");
}

fn linearization<M: Model>(model: &M, p: &M::Params, pins: &[&str]) -> Linearization {
    let mut opts = EquilibriumOptions::default();
    for pin in pins {
        opts = opts.pin(pin);
    }
    let eq = find_equilibrium(model, p, &opts).expect("equilibrium");
    Linearization::at_equilibrium(model, p, &eq).expect("linearization")
}

/// `exact[k]` against `fd[k]` to `1e-6` of the largest over the parameters.
fn compare(what: &str, exact: &[f64], fd: &[f64], names: &[String]) {
    let scale = exact.iter().chain(fd).fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(scale > 0.0, "{what}: nothing moves");
    for (k, (e, f)) in exact.iter().zip(fd).enumerate() {
        assert!(
            (e - f).abs() <= 1e-6 * scale,
            "{what}, parameter {}: exact {e:e}, finite differences {f:e} (scale {scale:e})",
            names[k]
        );
    }
}

/// `p_k (X(p + h e_k) − X(p − h e_k)) / 2h` for every parameter.
fn differences<M: Model>(model: &M, pins: &[&str], x: impl Fn(&Linearization) -> f64) -> Vec<f64> {
    let p = model.params();
    model
        .info()
        .params
        .iter()
        .map(|s| {
            let v = p.get(&s.name).unwrap();
            let (h, scale) = if v == 0.0 {
                (1e-5, 1.0)
            } else {
                (1e-5 * v.abs(), v)
            };
            let at = |t: f64| {
                let mut q = p.clone();
                q.set(&s.name, t).unwrap();
                x(&linearization(model, &q, pins))
            };
            scale * (at(v + h) - at(v - h)) / (2.0 * h)
        })
        .collect()
}

/// `p_k dX/dp_k` from the exact derivatives `d`.
fn logarithmic<M: Model>(model: &M, d: &[f64]) -> Vec<f64> {
    let p = model.params();
    model
        .info()
        .params
        .iter()
        .zip(d)
        .map(|(s, d)| {
            let v = p.get(&s.name).unwrap();
            if v == 0.0 { *d } else { v * d }
        })
        .collect()
}

fn unit(n: usize, i: usize) -> Vec<f64> {
    (0..n).map(|j| if j == i { 1.0 } else { 0.0 }).collect()
}

fn check_step<M: ParameterDerivatives>(model: &M, pins: &[&str], output: &str) {
    let info = model.info();
    let names: Vec<String> = info.params.iter().map(|s| s.name.clone()).collect();
    let p = model.params();
    let lin = linearization(model, &p, pins);
    let pinned: Vec<usize> = pins
        .iter()
        .map(|n| info.coordinate_index(n).unwrap())
        .collect();
    let sens = sensitivities(model, &p, &lin, &pinned).unwrap();
    let inputs = input_derivatives(model, &p, &lin, &sens).unwrap();
    let out = info.coordinate_index(output).unwrap();
    let options = StepPeakOptions {
        input: 0,
        height: 0.01,
        output: unit(info.dof(), out),
        t_end: 2.0,
        samples: 400,
    };
    for samples in [1, 1_000_001] {
        let absurd = StepPeakOptions {
            samples,
            output: options.output.clone(),
            ..options
        };
        assert!(
            step_peak(&lin, &sens, &inputs, &absurd).is_err(),
            "{samples} samples"
        );
    }
    let peak = step_peak(&lin, &sens, &inputs, &options).unwrap();
    assert!(
        peak.time > 0.0 && peak.time < options.t_end,
        "{}: an interior peak",
        info.name
    );

    // The response against the sampled exact response: the peak is at least the largest
    // sample, and exceeds it by no more than the curvature over half a step allows.
    let mut profiles = vec![Profile::Zero; info.inputs.len()];
    profiles[0] = Profile::Step {
        height: options.height,
        time: 0.0,
    };
    let road = RoadInput::new(profiles).unwrap();
    let grid = SampleGrid {
        t_end: options.t_end,
        dt: options.t_end / options.samples as f64,
    };
    let hist = linear_response(
        &lin,
        &road,
        None,
        &ResponseOptions {
            grid,
            initial: None,
        },
    )
    .unwrap();
    let sampled = (0..hist.t.len())
        .map(|k| hist.q[(out, k)] - lin.q0[out])
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap();
    assert_eq!(sampled.signum(), peak.value.signum());
    assert!(peak.value.abs() >= sampled.abs() * (1.0 - 1e-12));
    assert!(
        peak.value.abs() <= sampled.abs() * (1.0 + 1e-2),
        "{} {}",
        peak.value,
        sampled
    );
    let fd = differences(model, pins, |l| step_peak_value(l, &options).unwrap().value);
    compare(
        &format!("{}: step peak of {output}", info.name),
        &logarithmic(model, &peak.d_value),
        &fd,
        &names,
    );
}

fn check_comfort<M: ParameterDerivatives>(
    model: &M,
    pins: &[&str],
    output: &str,
    delays: Vec<f64>,
) {
    let info = model.info();
    let names: Vec<String> = info.params.iter().map(|s| s.name.clone()).collect();
    let p = model.params();
    let lin = linearization(model, &p, pins);
    let pinned: Vec<usize> = pins
        .iter()
        .map(|n| info.coordinate_index(n).unwrap())
        .collect();
    let sens = sensitivities(model, &p, &lin, &pinned).unwrap();
    let inputs = input_derivatives(model, &p, &lin, &sens).unwrap();
    let nodes = FixedNodes::new((0.5, 80.0), &resonance_features(&lin).unwrap(), 8, 12).unwrap();
    let out = ComfortOutput {
        output: unit(info.dof(), info.coordinate_index(output).unwrap()),
        road: RoadClass::B,
        speed: 5.0,
        delays,
        weighting: Weighting::Wk,
    };
    let exact = comfort_sensitivity(&lin, &sens, &inputs, &out, &nodes).unwrap();
    assert!(exact.weighted_rms > 0.0);
    let fd = differences(model, pins, |l| {
        let s = sensitivities(model, &p, l, &pinned).unwrap();
        let i = mbody::core::sensitivity::InputDerivatives {
            b_u: vec![l.b_u.clone(); s.params.len()],
            b_ud: vec![l.b_ud.clone(); s.params.len()],
        };
        comfort_sensitivity(l, &s, &i, &out, &nodes)
            .unwrap()
            .weighted_rms
    });
    compare(
        &format!("{}: a_w of {output}", info.name),
        &logarithmic(model, &exact.d_weighted_rms),
        &fd,
        &names,
    );
}

#[test]
fn quarter_car_step_peak() {
    check_step(&quarter_car::QuarterCar, &[], "z_s");
}

#[test]
fn mudbike_step_peak() {
    check_step(&mudbike::MudBike, &["th_tF"], "y_f");
}

#[test]
fn quarter_car_comfort() {
    check_comfort(&quarter_car::QuarterCar, &[], "z_s", vec![0.0]);
}

#[test]
fn mudbike_comfort() {
    check_comfort(&mudbike::MudBike, &["th_tF"], "y_f", vec![0.0, 1.1 / 5.0]);
}

/// The fixed nodes integrate the quarter car's `a_w²` as the adaptive quadrature of
/// `mbody::core::comfort` does (to `1e-9` relative), for the body's centre, whose vertical
/// position is the coordinate `z_s`.
#[test]
fn fixed_nodes_agree_with_the_adaptive_quadrature() {
    let model = quarter_car::QuarterCar;
    let p = model.params();
    let lin = linearization(&model, &p, &[]);
    let points = mbody::core::PointJacobian::of(&model, &p, &lin.q0).unwrap();
    let Some(k) = points.points.iter().position(|n| n.contains("chassis")) else {
        panic!("a chassis point among {:?}", points.points);
    };
    let row: Vec<f64> = points.jacobian.row(2 * k + 1).iter().copied().collect();
    let opts = mbody::core::ComfortOptions {
        point: points.points[k].clone(),
        delays: vec![0.0],
        ..Default::default()
    };
    let adaptive = mbody::core::comfort(&lin, &points, &opts).unwrap();
    let sens = sensitivities(&model, &p, &lin, &[]).unwrap();
    let inputs = input_derivatives(&model, &p, &lin, &sens).unwrap();
    let nodes = FixedNodes::new(opts.band, &resonance_features(&lin).unwrap(), 8, 12).unwrap();
    let out = ComfortOutput {
        output: row,
        road: opts.road,
        speed: opts.speed,
        delays: opts.delays.clone(),
        weighting: opts.weighting,
    };
    let fixed = comfort_sensitivity(&lin, &sens, &inputs, &out, &nodes).unwrap();
    let (a, b) = (fixed.weighted_rms.powi(2), adaptive.weighted_rms.powi(2));
    assert!((a - b).abs() <= 1e-9 * b, "fixed {a:e}, adaptive {b:e}");
    // Bad options are refused.
    assert!(FixedNodes::new((1.0, 0.5), &[], 8, 12).is_err());
    assert!(FixedNodes::new((0.5, 80.0), &[], 0, 12).is_err());
    assert!(FixedNodes::new((0.5, 80.0), &[], 4097, 12).is_err());
    assert!(FixedNodes::new((0.5, 80.0), &[], 4096, 65).is_err());
}
