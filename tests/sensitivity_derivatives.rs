//! The generated parameter derivatives (`mbody::core::derivatives::ParameterDerivatives`)
//! against central finite differences of the model's own functions, on every model in
//! `models/` (through the evaluated model, which `tests/tape_agreement.rs` holds to the
//! generated code): `∂M/∂p`, `∂Q_static/∂p`, `∂K/∂p` and `∂C/∂p` (`C = −∂Q/∂q̇` at rest without
//! the friction elements, `Model::linear_damping`) for
//! every parameter, and the directional derivatives `M'[v]`, `K'[v]`, `C'[v]` along a direction
//! `v`. The step is `h = 1e-6 (1 + |x|)`; see `close` for the tolerance.

mod zoo_files;

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::sensitivity::sensitivities;
use mbody::core::{EquilibriumOptions, Linearization, Model, Parameters, SizeError, State};
use mbody_compiler::{EvaluatedModel, Params};

fn models() -> Vec<(String, EvaluatedModel)> {
    zoo_files::evaluated()
}

type Eval<'a> = dyn Fn(&Params, &State, &mut [f64]) -> Result<(), SizeError> + 'a;

fn call(f: &Eval, p: &Params, s: &State, len: usize) -> Vec<f64> {
    let mut out = vec![0.0; len];
    f(p, s, &mut out).unwrap();
    out
}

/// `exact` against the central difference `fd` of a function whose values reach `values` in
/// magnitude, with step `h`: to `1e-6` of the derivative's scale plus the rounding of the
/// difference, `1e-13 values / h` (the values carry a relative rounding of about `500 ε`, the
/// cancellation in a stiffness matrix included).
fn close(what: &str, exact: &[f64], fd: &[f64], values: f64, h: f64) {
    let scale = exact.iter().chain(fd).fold(0.0f64, |a, b| a.max(b.abs()));
    let rounding = 1e-13 * values / h;
    for (i, (e, f)) in exact.iter().zip(fd).enumerate() {
        assert!(
            (e - f).abs() <= 1e-6 * scale + rounding + 1e-300,
            "{what}[{i}]: exact {e:e}, finite differences {f:e} (scale {scale:e})"
        );
    }
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

#[test]
fn the_parameter_derivatives_are_those_of_the_functions() {
    for (file, m) in models() {
        let info = m.info();
        let (n, np, k) = (info.dof(), info.params.len(), info.inputs.len());
        let q: Vec<f64> = info
            .coordinates
            .iter()
            .enumerate()
            .map(|(i, c)| c.default + 0.01 * (i as f64 + 1.0).cos())
            .collect();
        let u: Vec<f64> = (0..k).map(|i| 0.002 * (i as f64 + 1.0)).collect();
        let zero_n = vec![0.0; n];
        let zero_k = vec![0.0; k];
        let s = State::new(0.0, &q, &zero_n, &u, &zero_k);
        let p = m.params();
        let mut sc = m.scratch();
        let mut sc2 = m.scratch();
        let mass = |p: &Params, s: &State, o: &mut [f64]| m.mass_matrix(p, s, &mut m.scratch(), o);
        let stat =
            |p: &Params, s: &State, o: &mut [f64]| m.static_forces(p, s, &mut m.scratch(), o);
        let stiff = |p: &Params, s: &State, o: &mut [f64]| m.stiffness(p, s, &mut m.scratch(), o);
        let damp =
            |p: &Params, s: &State, o: &mut [f64]| m.linear_damping(p, s, &mut m.scratch(), o);
        let cases: [(&str, &Eval, usize, Vec<f64>); 4] = [
            ("dM/dp", &mass, n * n, {
                let mut o = vec![0.0; n * n * np];
                m.mass_matrix_dp(&p, &s, &mut sc, &mut o).unwrap();
                o
            }),
            ("dQ_static/dp", &stat, n, {
                let mut o = vec![0.0; n * np];
                m.static_forces_dp(&p, &s, &mut sc, &mut o).unwrap();
                o
            }),
            ("dK/dp", &stiff, n * n, {
                let mut o = vec![0.0; n * n * np];
                m.stiffness_dp(&p, &s, &mut sc, &mut o).unwrap();
                o
            }),
            ("dC/dp", &damp, n * n, {
                let mut o = vec![0.0; n * n * np];
                m.damping_dp(&p, &s, &mut sc2, &mut o).unwrap();
                o
            }),
        ];
        for (what, f, len, exact) in &cases {
            for (j, sym) in info.params.iter().enumerate() {
                let v = p.get(&sym.name).unwrap();
                let h = 1e-6 * (1.0 + v.abs());
                let at = |x: f64| {
                    let mut pp = p.clone();
                    pp.set(&sym.name, x).unwrap();
                    call(*f, &pp, &s, *len)
                };
                let (a, b) = (at(v + h), at(v - h));
                let fd: Vec<f64> = a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h)).collect();
                close(
                    &format!("{file}: {what} {}", sym.name),
                    &exact[j * len..(j + 1) * len],
                    &fd,
                    largest(&a),
                    h,
                );
            }
        }
        // The directional derivatives along v, by differences along q.
        let v: Vec<f64> = (0..n).map(|i| 0.3 + 0.1 * i as f64).collect();
        let sv = State::new(0.0, &q, &v, &u, &zero_k);
        let rates: [(&str, &Eval, Vec<f64>); 3] = [
            ("M'[v]", &mass, {
                let mut o = vec![0.0; n * n];
                m.mass_matrix_rate(&p, &sv, &mut sc, &mut o).unwrap();
                o
            }),
            ("K'[v]", &stiff, {
                let mut o = vec![0.0; n * n];
                m.stiffness_rate(&p, &sv, &mut sc, &mut o).unwrap();
                o
            }),
            ("C'[v]", &damp, {
                let mut o = vec![0.0; n * n];
                m.damping_rate(&p, &sv, &mut sc, &mut o).unwrap();
                o
            }),
        ];
        for (what, f, exact) in &rates {
            let h = 1e-6;
            let at = |t: f64| {
                let qt: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q + t * v).collect();
                call(*f, &p, &State::new(0.0, &qt, &zero_n, &u, &zero_k), n * n)
            };
            let (a, b) = (at(h), at(-h));
            let fd: Vec<f64> = a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h)).collect();
            close(&format!("{file}: {what}"), exact, &fd, largest(&a), h);
        }
    }
}

/// The range scale of a declared range normalizes the derivatives; a parameter without one is
/// left in its own unit.
#[test]
fn sensitivities_are_normalized_by_the_declared_range() {
    let path = format!("{}/models/quarter_car.mbd", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap().replacen(
        "param k_s = 20e3  N/m ",
        "param k_s = 20e3  N/m in [1e4, 5e4] ",
        1,
    );
    let m = EvaluatedModel::compile(&text).unwrap();
    let p = m.params();
    let eq = mbody::core::find_equilibrium(&m, &p, &EquilibriumOptions::default()).unwrap();
    let lin = Linearization::at_equilibrium(&m, &p, &eq).unwrap();
    let s = sensitivities(&m, &p, &lin, &[]).unwrap();
    let k = s.params.iter().position(|n| n == "k_s").unwrap();
    assert_eq!(s.range_scale[k], Some(4e4));
    assert!(
        s.range_scale
            .iter()
            .enumerate()
            .all(|(j, r)| j == k || r.is_none())
    );
    let f = &s.frequencies(&lin).unwrap()[0];
    let normalized = s.normalized(&f.d_omega_squared);
    for (j, (a, b)) in normalized.iter().zip(&f.d_omega_squared).enumerate() {
        let want = if j == k { b * 4e4 } else { *b };
        assert_eq!(*a, want);
    }
    // A pinned index past the coordinates is refused.
    assert!(sensitivities(&m, &p, &lin, &[7]).is_err());
}
