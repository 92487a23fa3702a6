//! Speed goal of the suspension bench (issue 11): a kinematic sweep of 1000 positions of the
//! Horst-link bike in at most 5 ms, with the curves a designer reads (shock length, wheel
//! travel, motion and leverage ratios, wheel rate).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mbody::core::kinematics::{Bench, SuspensionRatios, Travel};
use mbody::core::{Model, Parameters};
use std::hint::black_box;

mbody::model!("models/horst_link.mbd");

fn sweep(c: &mut Criterion) {
    let model = HorstLink;
    let p = model.params();
    let start: Vec<f64> = model.info().coordinates.iter().map(|c| c.default).collect();
    let bench = Bench::holding_body(model.info(), "frame", "th_cs").expect("frame");
    let travel = Travel {
        from: start[4],
        to: start[4] - 0.36,
        positions: 1000,
    };
    let (k, rest) = (p.get("k_shock").expect("k"), p.get("L_shock").expect("L"));
    let mut group = c.benchmark_group("horst link bench");
    group.throughput(Throughput::Elements(travel.positions as u64));
    group.bench_function("sweep of 1000 positions with its curves", |b| {
        b.iter(|| {
            let s = bench.sweep(&model, &p, &start, &travel).expect("sweep");
            let shock = s
                .distance("frame.shock_mount", "rocker.eye")
                .expect("shock");
            let wheel = s.wheel_travel("seatstay.axle").expect("travel");
            let ratios = SuspensionRatios::new(&s, &shock, &wheel).expect("ratios");
            black_box(ratios.wheel_rate(|s| (k * (s - rest), k)))
        })
    });
    group.finish();
}

criterion_group!(benches, sweep);
criterion_main!(benches);
