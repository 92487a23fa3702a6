//! Speed goals of the analyses on the mud bike (issue "Analyses in mbody-core"):
//! * equilibrium + linearization + undamped + damped modes (with the complex shapes) < 500 µs;
//! * the exact linear response to the lagged ideal step, 3 s at 1e-4 s, every coordinate, rate,
//!   acceleration and point < 10 ms;
//! * the nonlinear simulation of 3 s after the 0.1 m enveloped step at 5 m/s (default options,
//!   sampled at 1e-3 s) at least 100 times faster than real time, < 30 ms.

use criterion::{Criterion, criterion_group, criterion_main};
use mbody::core::{
    EquilibriumOptions, Linearization, PointJacobian, Profile, ResponseOptions, RoadInput,
    SampleGrid, SimulationOptions, damped_mode_shapes, damped_modes, find_equilibrium,
    horizontal_distance, linear_response, simulate, undamped_modes,
};
use std::hint::black_box;

mbody::model!("models/mudbike.mbd");

fn linearization(p: &MudBikeParams) -> Linearization {
    let eq = find_equilibrium(&MudBike, p, &EquilibriumOptions::default().pin("th_tF"))
        .expect("equilibrium");
    Linearization::at_equilibrium(&MudBike, p, &eq).expect("linearization")
}

fn modes(c: &mut Criterion) {
    let p = MudBikeParams::default();
    c.bench_function(
        "mudbike equilibrium, linearization, undamped and damped modes",
        |b| {
            b.iter(|| {
                let lin = linearization(black_box(&p));
                let und = undamped_modes(&lin).expect("undamped");
                let dam = damped_modes(&lin).expect("damped");
                black_box(damped_mode_shapes(&lin, &und, &dam).expect("shapes"))
            })
        },
    );
}

fn responses(c: &mut Criterion) {
    let p = MudBikeParams::default();
    let lin = linearization(&p);
    let wb =
        horizontal_distance(&MudBike, &p, &lin.q0, "front_tire", "rear_tire").expect("wheelbase");
    let v = 5.0;
    let step = RoadInput::front_rear(
        &Profile::Step {
            height: 0.1,
            time: 0.0,
        },
        wb,
        v,
    )
    .expect("road");
    let points = PointJacobian::of(&MudBike, &p, &lin.q0).expect("point Jacobian");
    let options = ResponseOptions {
        grid: SampleGrid {
            t_end: 3.0,
            dt: 1e-4,
        },
        ..Default::default()
    };
    c.bench_function("mudbike linear step response 3 s at 1e-4 s", |b| {
        b.iter(|| {
            black_box(linear_response(&lin, &step, Some(&points), &options).expect("response"))
        })
    });
    let enveloped = Profile::EnvelopedStep {
        height: 0.1,
        radius: 0.25,
        speed: v,
        start: 0.0,
    };
    let road = RoadInput::front_rear(&enveloped, wb, v).expect("road");
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: 3.0,
            dt: 1e-3,
        },
        ..Default::default()
    };
    let qd0 = vec![0.0; lin.dof()];
    let mut group = c.benchmark_group("mudbike nonlinear");
    group.sample_size(10);
    group.bench_function("3 s after the 0.1 m enveloped step at 5 m/s", |b| {
        b.iter(|| {
            black_box(simulate(&MudBike, &p, &lin.q0, &qd0, &road, &options).expect("simulation"))
        })
    });
    group.finish();
}

criterion_group!(benches, modes, responses);
criterion_main!(benches);
