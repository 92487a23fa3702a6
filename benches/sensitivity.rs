//! Exact sensitivities of the mud bike: every undamped natural frequency with respect to every
//! parameter (the equilibrium shift, the total `dM/dp`, `dK/dp`, `dC/dp` and the modes), from
//! the linearization about its equilibrium (goal: at most 1 ms).

use criterion::{Criterion, criterion_group, criterion_main};
use mbody::core::sensitivity::sensitivities;
use mbody::core::{EquilibriumOptions, Linearization, Model, find_equilibrium};
use std::hint::black_box;

mbody::model!("models/mudbike.mbd");

fn frequency_sensitivities(c: &mut Criterion) {
    let p = MudBike.params();
    let eq = find_equilibrium(&MudBike, &p, &EquilibriumOptions::default().pin("th_tF"))
        .expect("equilibrium");
    let lin = Linearization::at_equilibrium(&MudBike, &p, &eq).expect("linearization");
    let pinned = [MudBike.info().coordinate_index("th_tF").expect("th_tF")];
    c.bench_function("mudbike frequency sensitivities, all parameters", |b| {
        b.iter(|| {
            let s = sensitivities(&MudBike, &p, black_box(&lin), &pinned).expect("sensitivities");
            black_box(s.frequencies(&lin).expect("modes"))
        })
    });
}

criterion_group!(benches, frequency_sensitivities);
criterion_main!(benches);
