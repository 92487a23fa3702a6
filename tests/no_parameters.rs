//! A model without parameters: its generated code compiles without a warning (this file denies
//! them all), its parameters are empty, and setting or reading any name is the typed error that
//! lists the valid names (none).

#![deny(warnings)]

use mbody::core::{EquilibriumOptions, Model, ParamError, Parameters, find_equilibrium};

mbody::model!(
    "model Fixed \"a mass on a fixed spring, every value written out\"
coord y = 0.1 m \"height\"
gravity 9.81 [m/s^2]
body block {
  mass 2 [kg]
  inertia 0.01 [kg*m^2]
  pose free(0, y)
  angle 0
}
spring holder on y k 400 [N/m] rest 0 [m]
"
);

#[test]
fn a_model_without_parameters_compiles_cleanly_and_refuses_every_name() {
    let mut p = Fixed.params();
    assert!(p.values().is_empty());
    for result in [p.set("k", 1.0), p.get("k").map(|_| ())] {
        match result {
            Err(ParamError::Unknown { name, valid }) => {
                assert_eq!(name, "k");
                assert!(valid.is_empty());
            }
            other => panic!("expected an unknown-name error, got {other:?}"),
        }
    }
    // The spring carries the weight at y = −m g / k (its rest length is zero).
    let eq = find_equilibrium(&Fixed, &p, &EquilibriumOptions::default()).expect("rests");
    assert!((eq.q[0] + 2.0 * 9.81 / 400.0).abs() < 1e-12, "{:?}", eq.q);
}
