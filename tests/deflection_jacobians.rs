//! The generated contact-deflection Jacobians `D_q = ∂δ/∂q`, `D_u = ∂δ/∂u` against central
//! finite differences of the deflections themselves, on every model in `models/` (through the
//! evaluated model, which `tests/tape_agreement.rs` holds to the generated code), and
//! `mbody_core::deflection::deflection_jacobians` against the model's own functions.
//!
//! The step `h = 1e-5 (1 + |x|)` leaves a truncation error `h² δ'''/6` and a rounding error
//! `ε |δ| / h`; both are below `1e-7` of the entries' scale for these smooth measures.

mod zoo_files;

use mbody::core::deflection::deflection_jacobians;
use mbody::core::{AnalysisError, Model, SizeError, State};
use mbody_compiler::EvaluatedModel;

fn models() -> Vec<(String, EvaluatedModel)> {
    zoo_files::evaluated()
}

fn deflections(m: &EvaluatedModel, q: &[f64], u: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; m.info().contacts.len()];
    m.contact_deflections(
        &m.params(),
        &State::at_rest(0.0, q, u),
        &mut m.scratch(),
        &mut out,
    )
    .unwrap();
    out
}

/// `∂δ/∂x_i` by central differences, `x` being `q` (`is_q`) or `u`.
fn central(m: &EvaluatedModel, q: &[f64], u: &[f64], i: usize, is_q: bool) -> Vec<f64> {
    let x = if is_q { q } else { u };
    let h = 1e-5 * (1.0 + x[i].abs());
    let (mut plus, mut minus) = (x.to_vec(), x.to_vec());
    plus[i] += h;
    minus[i] -= h;
    let (a, b) = if is_q {
        (deflections(m, &plus, u), deflections(m, &minus, u))
    } else {
        (deflections(m, q, &plus), deflections(m, q, &minus))
    };
    a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h)).collect()
}

#[test]
fn the_deflection_jacobians_are_the_derivatives_of_the_deflections() {
    let mut with_contacts = 0;
    for (file, m) in models() {
        let info = m.info();
        let (c, n, k) = (info.contacts.len(), info.dof(), info.inputs.len());
        with_contacts += usize::from(c > 0);
        // Off the reference, so that no derivative vanishes by symmetry.
        let q: Vec<f64> = info
            .coordinates
            .iter()
            .enumerate()
            .map(|(i, s)| s.default + 0.01 * (i as f64 + 1.0).sin())
            .collect();
        let u: Vec<f64> = (0..k).map(|i| 0.003 * (i as f64 + 1.0)).collect();
        let jac = deflection_jacobians(&m, &m.params(), &q, &u).unwrap();
        assert_eq!(jac.contacts, info.contacts, "{file}");
        assert_eq!(jac.deflections, deflections(&m, &q, &u), "{file}");
        assert_eq!((jac.dq.nrows(), jac.dq.ncols()), (c, n), "{file}");
        assert_eq!((jac.du.nrows(), jac.du.ncols()), (c, k), "{file}");
        let scale = jac.dq.amax().max(jac.du.amax()).max(1e-300);
        for i in 0..n {
            for (r, fd) in central(&m, &q, &u, i, true).into_iter().enumerate() {
                let e = (jac.dq[(r, i)] - fd).abs();
                assert!(
                    e <= 1e-7 * scale,
                    "{file}: D_q[{r},{i}] = {} by finite differences {fd}",
                    jac.dq[(r, i)]
                );
            }
        }
        for i in 0..k {
            for (r, fd) in central(&m, &q, &u, i, false).into_iter().enumerate() {
                let e = (jac.du[(r, i)] - fd).abs();
                assert!(
                    e <= 1e-7 * scale,
                    "{file}: D_u[{r},{i}] = {} by finite differences {fd}",
                    jac.du[(r, i)]
                );
            }
        }
        if c > 0 {
            // A contact feels the road under it: some D_u entry is 1 in magnitude or so.
            assert!(jac.du.amax() > 0.5, "{file}: D_u = {}", jac.du);
        }
    }
    assert!(with_contacts >= 4, "{with_contacts} models with contacts");
}

#[test]
fn bad_arguments_are_typed_errors() {
    let (_, m) = models()
        .into_iter()
        .find(|(f, _)| f == "quarter_car.mbd")
        .unwrap();
    let n = m.info().dof();
    let k = m.info().inputs.len();
    let q = vec![0.0; n + 1];
    let u = vec![0.0; k];
    match deflection_jacobians(&m, &m.params(), &q, &u) {
        Err(AnalysisError::Size(SizeError {
            argument, found, ..
        })) => assert_eq!((argument, found), ("q", n + 1)),
        other => panic!("{other:?}"),
    }
    let mut q = vec![0.0; n];
    q[0] = f64::NAN;
    assert!(matches!(
        deflection_jacobians(&m, &m.params(), &q, &u),
        Err(AnalysisError::NotFinite { .. })
    ));
}
