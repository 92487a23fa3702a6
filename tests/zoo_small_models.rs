//! The three small models of `tests/closed_form.rs` (compound pendulum, two-mass chain, rolling
//! disk) with their linearizations entry by entry against a hand derivation:
//!
//! ```text
//! pendulum, θ:        M = m (r_g² + l²),              K = m g l              (θ0 = 0)
//! chain, (x1, x2):    M = diag(m, m),                 K = [[2k, −k], [−k, 2k]] (x0 = (L, 2L))
//! disk, θ (x = −r θ): M = m r² + I,                   K = k r²               (θ0 = 0)
//! ```
//!
//! and their frequencies, shapes and poles from these matrices.

mod zoo_support;

use mbody::core::Model;
use nalgebra::{DMatrix, dmatrix};
use zoo_support::{
    analyse, assert_close, assert_matrix, assert_modes, assert_near, assert_poles, closed_form_2x2,
};

mbody::model!("models/pendulum.mbd");

mbody::model!("models/two_mass_chain.mbd");

mbody::model!("models/rolling_disk.mbd");

/// One coordinate: `ω² = K / M`, the shape `1/√M`, the poles `±i ω`.
fn one_dof<Md: Model>(model: &Md, p: &Md::Params, q0: f64, scale: f64, m: f64, k: f64) {
    let (eq, lin, modes) = analyse(model, p);
    assert_near("q0", eq.q[0], q0, scale);
    let (m, k) = (
        DMatrix::from_element(1, 1, m),
        DMatrix::from_element(1, 1, k),
    );
    assert_matrix("M", &lin.mass, &m);
    assert_matrix("K", &lin.stiffness, &k);
    assert_matrix("C", &lin.damping, &DMatrix::zeros(1, 1));
    let shape = DMatrix::from_element(1, 1, 1.0 / m[(0, 0)].sqrt());
    assert_modes(&modes, &[k[(0, 0)] / m[(0, 0)]], &shape);
    assert_poles(&lin, &m, &DMatrix::zeros(1, 1), &k);
}

#[test]
fn compound_pendulum() {
    let p = PendulumParams::default();
    let m = p.m * (p.r_g * p.r_g + p.l * p.l);
    one_dof(&Pendulum, &p, 0.0, 1.0, m, p.m * p.g * p.l);
}

#[test]
fn rolling_disk() {
    let p = DiskParams::default();
    let m = p.m * p.r * p.r + p.I;
    one_dof(&Disk, &p, 0.0, 1.0, m, p.k * p.r * p.r);
}

#[test]
fn two_mass_chain() {
    let p = ChainParams::default();
    let (eq, lin, modes) = analyse(&Chain, &p);
    assert_close("x1", eq.q[0], p.L);
    assert_close("x2", eq.q[1], 2.0 * p.L);
    let m = dmatrix![p.m, 0.0; 0.0, p.m];
    let k = dmatrix![2.0 * p.k, -p.k; -p.k, 2.0 * p.k];
    assert_matrix("M", &lin.mass, &m);
    assert_matrix("K", &lin.stiffness, &k);
    assert_matrix("C", &lin.damping, &DMatrix::zeros(2, 2));
    let (omega2, shapes) = closed_form_2x2(&m, &k);
    assert_close("in phase", omega2[0], p.k / p.m);
    assert_close("out of phase", omega2[1], 3.0 * p.k / p.m);
    assert_modes(&modes, &omega2, &shapes);
    assert_poles(&lin, &m, &DMatrix::zeros(2, 2), &k);
}
