use mbody::core::{Model, Parameters};

mbody::model!("models/mudbike.mbd");

#[test]
fn structure() {
    let info = MudBike.info();
    println!("{}", info.structure_summary());
    assert_eq!(info.bodies.len(), 6);
    assert_eq!(info.constraint_count(), 7);
    assert_eq!(info.dof(), 11);
    let p = MudBikeParams::default();
    assert_eq!(p.get("k_sus"), Ok(1e5));
}

#[test]
fn spec_numbers() {
    let p = MudBikeParams::default();
    let eq = mbody::core::find_equilibrium(
        &MudBike,
        &p,
        &mbody::core::EquilibriumOptions::default().pin("th_tF"),
    )
    .expect("equilibrium");
    println!("{:?}", eq.q);
    println!("res {} hist {:?}", eq.residual, eq.history);
    println!("K eig {:?}", eq.stiffness_eigenvalues);
    let lin = mbody::core::Linearization::at_equilibrium(&MudBike, &p, &eq).expect("lin");
    let modes = mbody::core::undamped_modes(&lin).expect("modes");
    println!("f {:?}", modes.frequencies_hz());
    panic!();
}
