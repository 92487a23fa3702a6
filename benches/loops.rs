//! Speed goal of the analyses of closed loops (issue "Closed kinematic loops"): constrained
//! equilibrium + linearization + undamped and damped modes of the four-bar at most twice the
//! time of a tree model of the same three coordinates (the same links with the loop open).

use criterion::{Criterion, criterion_group, criterion_main};
use mbody::core::{
    EquilibriumOptions, Linearization, Model, damped_mode_shapes, damped_modes, find_equilibrium,
    undamped_modes,
};
use std::hint::black_box;

mod four_bar {
    mbody::model!("models/four_bar.mbd");
}
mod four_bar_open {
    mbody::model!("tests/fixtures/four_bar_open.mbd");
}

fn analyses<M: Model>(model: &M, p: &M::Params) {
    let eq = find_equilibrium(model, p, &EquilibriumOptions::default()).expect("equilibrium");
    let lin = Linearization::at_equilibrium(model, p, &eq).expect("linearization");
    let und = undamped_modes(&lin).expect("undamped");
    let dam = damped_modes(&lin).expect("damped");
    black_box(damped_mode_shapes(&lin, &und, &dam).expect("shapes"));
}

fn loops(c: &mut Criterion) {
    let (closed, open) = (four_bar::FourBar, four_bar_open::FourBarOpen);
    let (pc, po) = (closed.params(), open.params());
    c.bench_function("four-bar (loop) equilibrium, linearization, modes", |b| {
        b.iter(|| analyses(&closed, black_box(&pc)))
    });
    c.bench_function(
        "four-bar open (tree) equilibrium, linearization, modes",
        |b| b.iter(|| analyses(&open, black_box(&po))),
    );
}

criterion_group!(benches, loops);
criterion_main!(benches);
