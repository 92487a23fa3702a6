//! Speed goals of the analyses of closed loops (issue "Closed kinematic loops"): constrained
//! equilibrium + linearization + undamped and damped modes of the four-bar at most twice the
//! time of a tree model of the same three coordinates (the same links with the loop open); the
//! nonlinear constrained simulation of the Horst-link bike over a road step at least 100 times
//! faster than real time (its run of 1 s of motion in at most 10 ms).

use criterion::{Criterion, criterion_group, criterion_main};
use mbody::core::{
    EquilibriumOptions, Linearization, Model, Parameters, Profile, RoadInput, SampleGrid,
    SimulationOptions, damped_mode_shapes, damped_modes, find_equilibrium, horizontal_distance,
    simulate, undamped_modes,
};
use std::hint::black_box;

mod four_bar {
    mbody::model!("models/four_bar.mbd");
}
mod four_bar_open {
    mbody::model!("tests/fixtures/four_bar_open.mbd");
}
mod horst_link {
    mbody::model!("models/horst_link.mbd");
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

/// The Horst-link bike from rest at its equilibrium over the 5 cm enveloped step of the study
/// at 5 m/s (front, then rear a wheelbase later), 1 s of motion sampled every millisecond, at
/// the simulation's default tolerances.
fn horst_link_step(c: &mut Criterion) {
    let model = horst_link::HorstLink;
    let p = model.params();
    let eq = find_equilibrium(&model, &p, &EquilibriumOptions::default().pin("th_tF"))
        .expect("equilibrium");
    let wb = horizontal_distance(&model, &p, &eq.q, "front_tire", "rear_tire").expect("wheelbase");
    let r = p.get("r_tire").expect("tire radius");
    let step = Profile::EnvelopedStep {
        height: 0.05,
        radius: r,
        speed: 5.0,
        start: 0.0,
    };
    let road = RoadInput::lagged(&step, &[0.0, wb / 5.0]).expect("road");
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: 1.0,
            dt: 1e-3,
        },
        ..Default::default()
    };
    let rest = vec![0.0; eq.q.len()];
    c.bench_function("horst link nonlinear run, 1 s over a 5 cm step", |b| {
        b.iter(|| {
            black_box(simulate(&model, black_box(&p), &eq.q, &rest, &road, &options).expect("run"))
        })
    });
}

criterion_group!(benches, loops, horst_link_step);
criterion_main!(benches);
