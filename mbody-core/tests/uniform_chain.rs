//! A uniform fixed-fixed chain of 11 masses (the mud bike's size) with stiff springs and
//! proportional damping to ground:
//! `ω_j = 2 sqrt(k/m) sin(j π / (2 (n + 1)))`, `ζ_j = c / (2 m ω_j)`, poles
//! `−ζ_j ω_j ± i ω_j sqrt(1 − ζ_j²)`.

mod common;

use common::{UniformChainParams, close, uniform_chain};
use mbody_core::{
    DynamicVerdict, EquilibriumOptions, Linearization, damped_modes, find_equilibrium, stability,
    undamped_modes,
};
use std::f64::consts::PI;

#[test]
fn eleven_mass_chain_matches_closed_form() {
    let n = 11;
    let model = uniform_chain(n);
    let p = UniformChainParams::default();
    let (m, k, c) = (p.m, p.k, p.c);
    let start: Vec<f64> = (0..n).map(|i| 0.01 * (i as f64 + 1.0)).collect();
    let eq = find_equilibrium(&model, &p, &EquilibriumOptions::default().start(start)).expect("eq");
    assert!(eq.q.iter().all(|x| x.abs() <= 1e-14));
    assert!(eq.residual <= 1e-10);

    let lin = Linearization::at_equilibrium(&model, &p, &eq).expect("lin");
    let modes = undamped_modes(&lin).expect("modes");
    let damped = damped_modes(&lin).expect("damped");
    assert_eq!(damped.oscillatory.len(), n);
    for j in 1..=n {
        let w = 2.0 * (k / m).sqrt() * (j as f64 * PI / (2.0 * (n as f64 + 1.0))).sin();
        let zeta = c / (2.0 * m * w);
        let mode = &modes.modes[j - 1];
        close(mode.frequency_hz, w / (2.0 * PI), 1e-12, "f_j");
        close(mode.damping_ratio.expect("ζ"), zeta, 1e-12, "ζ_j");
        let pole = damped.oscillatory[j - 1];
        close(
            pole.natural_frequency_hz,
            w / (2.0 * PI),
            1e-11,
            "exact f_j",
        );
        close(pole.damping_ratio, zeta, 1e-10, "exact ζ_j");
    }
    assert!(modes.mass_orthogonality_error <= 1e-12);
    assert!(modes.stiffness_orthogonality_error <= 1e-12 * 4.0 * k / m);
    assert!(modes.non_proportionality <= 1e-12);
    let s = stability(&lin).expect("stability");
    assert_eq!(
        s.dynamics.verdict,
        DynamicVerdict::AsymptoticallyStable { zero_poles: 0 }
    );
}
