//! Complex damped mode shapes of the 2-DOF chain (common model (b), masses `m`, three springs
//! `k`), against closed forms.
//!
//! * Damping `C = c I = (c/m) M` (a damper from each mass to ground, `c1 = c3 = c`) is
//!   proportional: the damped shapes are the undamped ones, `(1, 1)/√2` and `(1, −1)/√2`, real
//!   after the phase normalization, with MAC 1, and `ζᵣ = c / (2 m ωᵣ)` both modally and
//!   exactly.
//! * Damping on the first mass only, `C = diag(c, 0)`: every shape must satisfy the quadratic
//!   eigenproblem `(λ² M + λ C + K) ψ = 0`, a check independent of the state-space method.

mod common;

use common::{CHAIN, ChainParams, close};
use mbody_core::{Complex, damped_mode_shapes, damped_modes, linearize, undamped_modes};

fn chain(c1: f64, c3: f64) -> ChainParams {
    ChainParams {
        c1,
        c3,
        ..ChainParams::default()
    }
}

#[test]
fn proportional_damping_keeps_the_real_shapes() {
    let p = chain(3.0, 3.0);
    let lin = linearize(&CHAIN, &p, &[0.0, 0.0], &[]).expect("lin");
    let und = undamped_modes(&lin).expect("modes");
    let dam = damped_modes(&lin).expect("damped");
    let shapes = damped_mode_shapes(&lin, &und, &dam).expect("shapes");
    assert_eq!(shapes.modes.len(), 2);
    assert_eq!(shapes.zero_poles, 0);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    for (r, (expected, w2)) in [([s, s], p.k1 / p.m1), ([s, -s], 3.0 * p.k1 / p.m1)]
        .into_iter()
        .enumerate()
    {
        let d = &shapes.modes[r];
        assert!(d.oscillatory);
        assert_eq!(d.paired_mode, Some(r));
        close(d.mac, 1.0, 1e-12, "MAC");
        assert!(d.residual <= 1e-14, "residual {}", d.residual);
        for (c, e) in d.shape.iter().zip(expected) {
            close(c.re, e, 1e-12, "shape re");
            close(c.im, 0.0, 1e-12, "shape im");
        }
        let zeta = p.c1 / (2.0 * p.m1 * w2.sqrt());
        close(d.damping_ratio, zeta, 1e-12, "exact ζ");
        let row = &shapes.comparison[r];
        assert_eq!(row.undamped_mode, r);
        assert_eq!(row.damped_modes, vec![r]);
        close(row.modal_damping_ratio, zeta, 1e-12, "modal ζ");
        close(
            row.exact_damping_ratio.expect("exact"),
            zeta,
            1e-12,
            "exact ζ",
        );
        assert!(row.difference.expect("difference").abs() <= 1e-12);
    }
    assert!(shapes.comparison_table().contains("zeta_modal"));
}

#[test]
fn non_proportional_shapes_solve_the_quadratic_eigenproblem() {
    let p = chain(3.0, 0.0);
    let lin = linearize(&CHAIN, &p, &[0.0, 0.0], &[]).expect("lin");
    let und = undamped_modes(&lin).expect("modes");
    let dam = damped_modes(&lin).expect("damped");
    let shapes = damped_mode_shapes(&lin, &und, &dam).expect("shapes");
    assert_eq!(shapes.modes.len(), 2);
    let (m, k, c) = (p.m1, p.k1, p.c1);
    for (r, d) in shapes.modes.iter().enumerate() {
        let l = d.eigenvalue;
        let (a, b) = (d.shape[0], d.shape[1]);
        // [[m λ² + c λ + 2k, −k], [−k, m λ² + 2k]] ψ = 0
        let r1 = (l * l * m + l * c + 2.0 * k) * a - b * k;
        let r2 = -a * k + (l * l * m + 2.0 * k) * b;
        let scale = m * l.norm_sqr() + 2.0 * k;
        assert!(
            r1.norm() <= 1e-12 * scale && r2.norm() <= 1e-12 * scale,
            "{r1} {r2}"
        );
        close(a.norm_sqr() + b.norm_sqr(), 1.0, 1e-13, "unit length");
        let big = if a.norm() >= b.norm() { a } else { b };
        assert!(big.im.abs() <= 1e-14 && big.re > 0.0, "phase {big}");
        // Light damping: each shape stays near its undamped mode.
        assert_eq!(d.paired_mode, Some(r));
        assert!(d.mac > 0.99, "MAC {}", d.mac);
        assert!(d.shape.iter().any(|z: &Complex<f64>| z.im.abs() > 1e-6));
    }
}
