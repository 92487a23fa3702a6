//! Exact sensitivities of the mud bike with respect to all of its parameters, from the
//! linearization about its equilibrium: every undamped natural frequency (the equilibrium
//! shift, the total `dM/dp`, `dK/dp`, `dC/dp` and the modes; goal: at most 1 ms), every modal
//! damping ratio (Nelson's eigenvector derivatives), every exact damped pole, the frame's step
//! peak and its `a_w` on fixed nodes (both with the input matrices' derivatives).

use criterion::{Criterion, criterion_group, criterion_main};
use mbody::core::sensitivity::{
    ComfortOutput, FixedNodes, StepPeakOptions, comfort_sensitivity, input_derivatives,
    sensitivities, step_peak,
};
use mbody::core::{
    EquilibriumOptions, Linearization, Model, RoadClass, Weighting, find_equilibrium,
    resonance_features,
};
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
    c.bench_function("mudbike modal damping sensitivities, all parameters", |b| {
        b.iter(|| {
            let s = sensitivities(&MudBike, &p, black_box(&lin), &pinned).expect("sensitivities");
            black_box(s.modal_damping(&lin).expect("modes"))
        })
    });
    c.bench_function("mudbike damped pole sensitivities, all parameters", |b| {
        b.iter(|| {
            let s = sensitivities(&MudBike, &p, black_box(&lin), &pinned).expect("sensitivities");
            black_box(s.poles(&lin).expect("poles"))
        })
    });
    let sens = sensitivities(&MudBike, &p, &lin, &pinned).expect("sensitivities");
    let n = lin.dof();
    let y_f = MudBike.info().coordinate_index("y_f").expect("y_f");
    let output: Vec<f64> = (0..n).map(|i| if i == y_f { 1.0 } else { 0.0 }).collect();
    c.bench_function("mudbike input matrix derivatives, all parameters", |b| {
        b.iter(|| black_box(input_derivatives(&MudBike, &p, black_box(&lin), &sens)))
    });
    let inputs = input_derivatives(&MudBike, &p, &lin, &sens).expect("input derivatives");
    let step = StepPeakOptions {
        input: 0,
        height: 0.01,
        output: output.clone(),
        t_end: 2.0,
        samples: 400,
    };
    c.bench_function("mudbike step peak sensitivity, all parameters", |b| {
        b.iter(|| black_box(step_peak(black_box(&lin), &sens, &inputs, &step)))
    });
    let features = resonance_features(&lin).expect("features");
    let nodes = FixedNodes::new((0.5, 80.0), &features, 8, 12).expect("nodes");
    let out = ComfortOutput {
        output,
        road: RoadClass::B,
        speed: 5.0,
        delays: vec![0.0, 1.1 / 5.0],
        weighting: Weighting::Wk,
    };
    c.bench_function(
        "mudbike a_w sensitivity on fixed nodes, all parameters",
        |b| {
            b.iter(|| {
                black_box(comfort_sensitivity(
                    black_box(&lin),
                    &sens,
                    &inputs,
                    &out,
                    &nodes,
                ))
            })
        },
    );
}

criterion_group!(benches, frequency_sensitivities);
criterion_main!(benches);
