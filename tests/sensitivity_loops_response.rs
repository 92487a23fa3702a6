//! The step peak's, the ISO 2631 `a_w`'s and the RMS tire deflections' derivatives of models
//! with closed loops (`mbody::core::sensitivity::{response, comfort, deflection}` on the reduced
//! model, with the partitioning basis' derivative in the output rows and the input matrices),
//! against central finite differences of the whole analysis at `p_k ± h` (bordered equilibrium,
//! linearization in the independent directions, peak or the same fixed-node quadrature), on the
//! Horst-link bike (its front tire's rolling pinned) and the bicycle-suspension model's linkage
//! variant (its frame's horizontal position pinned). The outputs are sums of coordinates: the
//! loops' angles (among them dependent coordinates, whose rows of the basis move) and a frame's
//! height.
//!
//! As in `tests/sensitivity_loops.rs`, each comparison is of `p_k dX/dp_k` with
//! `h = 1e-5 |p_k|` (`h = 1e-5` for a parameter at 0), to `1e-6` of the largest over the
//! parameters. The values themselves are checked independently of the basis: the fixed-node
//! `a_w` and `σ_c` against the bordered frequency response in every coordinate,
//! `[A Φ_qᵀ; Φ_q 0] [X; Λ] = [b; 0]`, and the step peak against the sampled exact response of
//! `mbody::core::linear_response`. A mutation is checked to fail: the same derivatives with the
//! basis held in the output row and the input matrices (`Nᵀ c`, `Nᵀ B_u`, `Nᵀ B_ud` fixed, only
//! `M_r`, `K_r`, `C_r` moving) miss the finite differences.

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::sensitivity::comfort::fixed_weighted_rms;
use mbody::core::sensitivity::deflection::{
    DeflectionOutput, JacobianDerivatives, deflection_jacobian_derivatives, deflection_sensitivity,
};
use mbody::core::sensitivity::{
    ComfortOutput, FixedNodes, InputDerivatives, Sensitivities, StepPeakOptions,
    comfort_sensitivity, input_derivatives, sensitivities, step_peak, step_peak_value,
};
use mbody::core::{
    Complex, EquilibriumOptions, Linearization, Model, Parameters, Profile, ResponseOptions,
    RoadClass, RoadInput, SampleGrid, Weighting, deflection::deflection_jacobians,
    find_equilibrium, linear_response, resonance_features,
};
use nalgebra::{DMatrix, DVector};

mod horst {
    mbody::model!("models/horst_link.mbd");
}
mod linkage {
    mbody::model!("models/bicycle_suspension_linkage.mbd");
}

fn linearization<M: Model>(model: &M, p: &M::Params, pins: &[&str]) -> Linearization {
    let mut opts = EquilibriumOptions::default();
    for pin in pins {
        opts = opts.pin(pin);
    }
    let eq = find_equilibrium(model, p, &opts).expect("equilibrium");
    let lin = Linearization::at_equilibrium(model, p, &eq).expect("linearization");
    assert!(
        lin.loops.is_some(),
        "{}: a model with loops",
        model.info().name
    );
    lin
}

/// `exact[k]` against `fd[k]` to `1e-6` of the largest over the parameters; `false` (with the
/// worst parameter) instead of a panic when `strict` is off.
fn agrees(what: &str, exact: &[f64], fd: &[f64], names: &[String], strict: bool) -> bool {
    let scale = exact.iter().chain(fd).fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(scale > 0.0, "{what}: nothing moves");
    for (k, (e, f)) in exact.iter().zip(fd).enumerate() {
        if (e - f).abs() > 1e-6 * scale {
            assert!(
                !strict,
                "{what}, parameter {}: exact {e:e}, finite differences {f:e} (scale {scale:e})",
                names[k]
            );
            return false;
        }
    }
    true
}

/// `p_k (X(p + h e_k) − X(p − h e_k)) / 2h` for every parameter, `X` a vector of results.
fn differences<M: Model>(
    model: &M,
    pins: &[&str],
    x: impl Fn(&M::Params, &Linearization) -> Vec<f64>,
) -> Vec<Vec<f64>> {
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
                x(&q, &linearization(model, &q, pins))
            };
            let (a, b) = (at(v + h), at(v - h));
            a.iter()
                .zip(&b)
                .map(|(a, b)| scale * (a - b) / (2.0 * h))
                .collect()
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

/// Column `i` of the per-parameter rows.
fn column(rows: &[Vec<f64>], i: usize) -> Vec<f64> {
    rows.iter().map(|r| r[i]).collect()
}

/// The output `y = Σ q_i` over the coordinates named `names` (joined with `+`).
fn sum_of<M: Model>(model: &M, names: &str) -> Vec<f64> {
    let info = model.info();
    let mut c = vec![0.0; info.dof()];
    for name in names.split('+') {
        c[info.coordinate_index(name).unwrap()] += 1.0;
    }
    c
}

struct Setup {
    names: Vec<String>,
    lin: Linearization,
    sens: Sensitivities,
    inputs: InputDerivatives,
}

fn setup<M: ParameterDerivatives>(model: &M, pins: &[&str]) -> Setup {
    let info = model.info();
    let p = model.params();
    let lin = linearization(model, &p, pins);
    let pinned: Vec<usize> = pins
        .iter()
        .map(|n| info.coordinate_index(n).unwrap())
        .collect();
    let sens = sensitivities(model, &p, &lin, &pinned).unwrap();
    let inputs = input_derivatives(model, &p, &lin, &sens).unwrap();
    Setup {
        names: info.params.iter().map(|s| s.name.clone()).collect(),
        lin,
        sens,
        inputs,
    }
}

/// The bordered frequency response `X(ω)` in every coordinate, `Φ_q X = 0`, of the road with
/// `delays`: independent of any basis of the constrained motions.
fn bordered_response(
    lin: &Linearization,
    jac: &DMatrix<f64>,
    delays: &[f64],
    f: f64,
) -> Vec<Complex<f64>> {
    let (n, r) = (lin.dof(), jac.nrows());
    let w = std::f64::consts::TAU * f;
    let jw = Complex::new(0.0, w);
    let mut a = DMatrix::<Complex<f64>>::zeros(n + r, n + r);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = Complex::new(lin.stiffness[(i, j)] - w * w * lin.mass[(i, j)], 0.0)
                + jw * lin.damping[(i, j)];
        }
    }
    for l in 0..r {
        for j in 0..n {
            a[(n + l, j)] = Complex::new(jac[(l, j)], 0.0);
            a[(j, n + l)] = Complex::new(jac[(l, j)], 0.0);
        }
    }
    let mut b = DVector::<Complex<f64>>::zeros(n + r);
    for i in 0..n {
        for (k, t) in delays.iter().enumerate() {
            b[i] += (Complex::new(lin.b_u[(i, k)], 0.0) + jw * lin.b_ud[(i, k)])
                * Complex::from_polar(1.0, -w * t);
        }
    }
    let x = a.lu().solve(&b).expect("a regular bordered system");
    x.iter().take(n).copied().collect()
}

fn check_step<M: ParameterDerivatives>(model: &M, pins: &[&str], output: &str) {
    let info = model.info();
    let s = setup(model, pins);
    let options = StepPeakOptions {
        input: 0,
        height: 0.01,
        output: sum_of(model, output),
        t_end: 1.0,
        samples: 400,
    };
    let peak = step_peak(&s.lin, &s.sens, &s.inputs, &options).unwrap();
    assert!(
        peak.time > 0.0 && peak.time < options.t_end,
        "an interior peak"
    );
    assert_eq!(peak.value, step_peak_value(&s.lin, &options).unwrap().value);

    // The peak against the sampled exact response of the model with loops.
    let mut profiles = vec![Profile::Zero; info.inputs.len()];
    profiles[0] = Profile::Step {
        height: options.height,
        time: 0.0,
    };
    let grid = SampleGrid {
        t_end: options.t_end,
        dt: options.t_end / options.samples as f64,
    };
    let hist = linear_response(
        &s.lin,
        &RoadInput::new(profiles).unwrap(),
        None,
        &ResponseOptions {
            grid,
            initial: None,
        },
    )
    .unwrap();
    let sampled = (0..hist.t.len())
        .map(|k| {
            (0..info.dof())
                .map(|i| options.output[i] * (hist.q[(i, k)] - s.lin.q0[i]))
                .sum::<f64>()
        })
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap();
    assert_eq!(sampled.signum(), peak.value.signum());
    assert!(peak.value.abs() >= sampled.abs() * (1.0 - 1e-9));
    assert!(
        peak.value.abs() <= sampled.abs() * (1.0 + 1e-2),
        "peak {} against the largest sample {sampled}",
        peak.value
    );

    let fd = differences(model, pins, |_, l| {
        vec![step_peak_value(l, &options).unwrap().value]
    });
    let what = format!("{}: step peak of {output}", info.name);
    let fd = column(&fd, 0);
    agrees(
        &what,
        &logarithmic(model, &peak.d_value),
        &fd,
        &s.names,
        true,
    );

    // The mutation: the basis held in the output row and the input matrices.
    let (lin_r, sens_r, held, row) = held_basis(&s, &options.output);
    let reduced = StepPeakOptions {
        output: row,
        ..options.clone()
    };
    let mutated = step_peak(&lin_r, &sens_r, &held, &reduced).unwrap();
    assert_eq!(mutated.value, peak.value);
    assert!(
        !agrees(
            &what,
            &logarithmic(model, &mutated.d_value),
            &fd,
            &s.names,
            false
        ),
        "{what}: the basis' derivative should matter"
    );
}

/// The reduced linearization and sensitivities, the input matrices' derivatives and the output
/// row `Nᵀ c` with the basis `N` held where it multiplies `c`, `B_u` and `B_ud`.
fn held_basis(s: &Setup, c: &[f64]) -> (Linearization, Sensitivities, InputDerivatives, Vec<f64>) {
    let nt = s.lin.loops.as_ref().unwrap().basis.transpose();
    let (lin_r, sens_r) = s.sens.reduced(&s.lin).unwrap();
    let held = InputDerivatives {
        b_u: s.inputs.b_u.iter().map(|d| &nt * d).collect(),
        b_ud: s.inputs.b_ud.iter().map(|d| &nt * d).collect(),
    };
    let row = (&nt * DVector::from_column_slice(c))
        .iter()
        .copied()
        .collect();
    (lin_r, sens_r, held, row)
}

fn comfort_output<M: Model>(model: &M, output: &str) -> ComfortOutput {
    ComfortOutput {
        output: sum_of(model, output),
        road: RoadClass::C,
        speed: 5.0,
        delays: vec![0.0, 1.1 / 5.0],
        weighting: Weighting::Wk,
    }
}

fn check_comfort<M: ParameterDerivatives>(model: &M, pins: &[&str], output: &str) {
    let info = model.info();
    let s = setup(model, pins);
    let nodes = FixedNodes::new((0.5, 80.0), &resonance_features(&s.lin).unwrap(), 2, 8).unwrap();
    let out = comfort_output(model, output);
    let exact = comfort_sensitivity(&s.lin, &s.sens, &s.inputs, &out, &nodes).unwrap();
    assert_eq!(
        exact.weighted_rms,
        fixed_weighted_rms(&s.lin, &out, &nodes).unwrap()
    );

    // The value against the bordered response in every coordinate.
    let jac = &s.sens.loops.as_ref().unwrap().jacobian;
    let bordered: f64 = nodes
        .frequencies
        .iter()
        .zip(&nodes.weights)
        .map(|(&f, &wq)| {
            let x = bordered_response(&s.lin, jac, &out.delays, f);
            let y: Complex<f64> = out.output.iter().zip(&x).map(|(c, x)| x * *c).sum();
            let w = std::f64::consts::TAU * f;
            wq * out.weighting.gain(f).powi(2)
                * out.road.time_density(f, out.speed)
                * w.powi(4)
                * y.norm_sqr()
        })
        .sum::<f64>()
        .sqrt();
    assert!(
        (exact.weighted_rms - bordered).abs() <= 1e-9 * bordered,
        "{}: a_w {} reduced, {bordered} bordered",
        info.name,
        exact.weighted_rms
    );

    let fd = differences(model, pins, |_, l| {
        vec![fixed_weighted_rms(l, &out, &nodes).unwrap()]
    });
    let what = format!("{}: a_w of {output}", info.name);
    let fd = column(&fd, 0);
    agrees(
        &what,
        &logarithmic(model, &exact.d_weighted_rms),
        &fd,
        &s.names,
        true,
    );

    // The mutation: the basis held in the output row and the input matrices.
    let (lin_r, sens_r, held, row) = held_basis(&s, &out.output);
    let out_r = ComfortOutput {
        output: row,
        ..out.clone()
    };
    let mutated = comfort_sensitivity(&lin_r, &sens_r, &held, &out_r, &nodes).unwrap();
    assert_eq!(mutated.weighted_rms, exact.weighted_rms);
    assert!(
        !agrees(
            &what,
            &logarithmic(model, &mutated.d_weighted_rms),
            &fd,
            &s.names,
            false
        ),
        "{what}: the basis' derivative should matter"
    );
}

fn check_deflection<M: ParameterDerivatives>(model: &M, pins: &[&str]) {
    let info = model.info();
    let p = model.params();
    let s = setup(model, pins);
    let road = DeflectionOutput {
        road: RoadClass::C,
        speed: 5.0,
        delays: vec![0.0, 1.1 / 5.0],
    };
    let nodes = FixedNodes::new(
        RoadClass::time_band(road.speed),
        &resonance_features(&s.lin).unwrap(),
        2,
        8,
    )
    .unwrap();
    let np = s.names.len();
    let sigma = |q: &M::Params, l: &Linearization| -> Vec<f64> {
        let jac = deflection_jacobians(model, q, &l.q0, &l.u0).unwrap();
        let none = Sensitivities::none(l.dof());
        let empty = InputDerivatives {
            b_u: Vec::new(),
            b_ud: Vec::new(),
        };
        let djac = JacobianDerivatives {
            dq: Vec::new(),
            du: Vec::new(),
        };
        deflection_sensitivity(l, &none, &empty, &jac, &djac, &road, &[], &nodes)
            .unwrap()
            .rms
    };
    let jac = deflection_jacobians(model, &p, &s.lin.q0, &s.lin.u0).unwrap();
    let djac = deflection_jacobian_derivatives(model, &p, &s.lin, &s.sens).unwrap();
    let exact = deflection_sensitivity(
        &s.lin,
        &s.sens,
        &s.inputs,
        &jac,
        &djac,
        &road,
        &vec![vec![0.0; 2]; np],
        &nodes,
    )
    .unwrap();
    assert_eq!(exact.rms, sigma(&p, &s.lin));
    assert_eq!(exact.rms.len(), info.contacts.len());

    // The values against the bordered response in every coordinate.
    let phi_q = &s.sens.loops.as_ref().unwrap().jacobian;
    for (c, rms) in exact.rms.iter().enumerate() {
        let bordered: f64 = nodes
            .frequencies
            .iter()
            .zip(&nodes.weights)
            .map(|(&f, &wq)| {
                let x = bordered_response(&s.lin, phi_q, &road.delays, f);
                let w = std::f64::consts::TAU * f;
                let mut d: Complex<f64> = (0..s.lin.dof()).map(|i| x[i] * jac.dq[(c, i)]).sum();
                for (m, t) in road.delays.iter().enumerate() {
                    d += Complex::from_polar(jac.du[(c, m)], -w * t);
                }
                wq * road.road.time_density(f, road.speed) * d.norm_sqr()
            })
            .sum::<f64>()
            .sqrt();
        assert!(
            (rms - bordered).abs() <= 1e-9 * bordered,
            "{} {}: σ {rms} reduced, {bordered} bordered",
            info.name,
            info.contacts[c]
        );
    }

    let fd = differences(model, pins, sigma);
    for (c, d) in exact.d_rms.iter().enumerate() {
        agrees(
            &format!("{}: RMS deflection of {}", info.name, info.contacts[c]),
            &logarithmic(model, d),
            &column(&fd, c),
            &s.names,
            true,
        );
    }
}

#[test]
fn horst_link_step_peak() {
    check_step(&horst::HorstLink, &["th_tF"], "th_cs+th_ss+th_rk");
}

#[test]
fn linkage_step_peak() {
    check_step(
        &linkage::BicycleSuspensionLinkage,
        &["x_cf"],
        "phi_rs+chi+psi",
    );
}

#[test]
fn horst_link_comfort() {
    check_comfort(&horst::HorstLink, &["th_tF"], "th_cs+th_ss+th_rk");
}

#[test]
fn linkage_comfort() {
    check_comfort(&linkage::BicycleSuspensionLinkage, &["x_cf"], "y_cf");
}

#[test]
fn horst_link_tire_deflections() {
    check_deflection(&horst::HorstLink, &["th_tF"]);
}

#[test]
fn linkage_tire_deflections() {
    check_deflection(&linkage::BicycleSuspensionLinkage, &["x_cf"]);
}
