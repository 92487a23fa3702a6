//! The mud bike (`models/mudbike.mbd`, 11 DOF) against a separate derivation to 1e-9: the
//! hand-derived `∂V/∂q`, `M`, `K`, `C`, `B_u`, `B_ud` of `zoo_support/mudbike_hand.rs` (its
//! kinematics written out from the model's poses, differentiated exactly with hyper-dual numbers)
//! are compared entry by entry with mbody's at its equilibrium (front tire rotation pinned, as
//! the assignment asks), where the hand-written `∂V/∂q` vanishes in every coordinate (the pin
//! carries no force); the frequencies and shapes with the generalized eigenproblem of the
//! hand-written `M`, `K` (one rigid mode: rolling), the poles with the hand-written first-order
//! system.

mod zoo_support;

use mbody::core::{EquilibriumOptions, Linearization, Model, find_equilibrium, undamped_modes};
use mudbike_hand::{N, hand};
use zoo_support::{assert_linearization, assert_modes, assert_poles, generalized_eigen};

mbody::model!("models/mudbike.mbd");

#[path = "zoo_support/mudbike_hand.rs"]
mod mudbike_hand;

#[test]
fn mud_bike_against_a_separate_derivation() {
    let p = MudBikeParams::default();
    assert_eq!(MudBike.info().dof(), N);
    let options = EquilibriumOptions::default().pin("th_tF");
    let eq = find_equilibrium(&MudBike, &p, &options).expect("equilibrium");
    let lin = Linearization::at_equilibrium(&MudBike, &p, &eq).expect("linearizes");
    let modes = undamped_modes(&lin).expect("modes");
    let (gradient, [m, k, c, b_u, b_ud]) = hand(&p, &eq.q);

    // mbody's equilibrium is a root of the hand-written ∂V/∂q, the pinned coordinate's too.
    let weight = p.g * (p.m_f + p.m_b + 2.0 * (p.m_wheel + p.m_tire));
    for (i, g) in gradient.iter().enumerate() {
        assert!(
            g.abs() <= 1e-9 * weight,
            "∂V/∂q[{i}] = {g:e} at mbody's equilibrium"
        );
    }
    assert_linearization(&lin, [&m, &k, &c, &b_u, &b_ud]);

    let (omega2, shapes) = generalized_eigen(&m, &k);
    assert_modes(&modes, &omega2, &shapes);
    assert_eq!(modes.rigid_count(), 1, "rolling along the ground");
    assert_poles(&lin, &m, &c, &k);
}
