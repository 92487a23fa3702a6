//! Speed goal of the bicycle study (issue 12): the nonlinear Radical over a 20 m track of the
//! paper's cobblestone pavement (ISO 8608 class D, the study's seed) at 6 m/s, 3.33 s of ride
//! sampled as the study samples it (about 8 kHz, the road every 1 ms), with its tires leaving
//! the ground and touching down again: at least 200 times faster than real time, i.e. at most
//! 16.7 ms per run. The number of contact switches of the run is printed with the setup. The
//! road is the rides' piecewise-linear input, whose kink every 1 ms ends a step and restarts the
//! integrator; the same run sampled at 1 kHz shows what the 8 kHz samples cost.

use criterion::{Criterion, criterion_group, criterion_main};
use mbody::core::{
    EquilibriumOptions, Model, SimulationOptions, Surface, find_equilibrium, simulate,
};
use std::hint::black_box;

// The bench drives the rides' road and grid only.
#[allow(dead_code)]
#[path = "../examples/support/bicycle_ride.rs"]
mod bicycle_ride;

use bicycle_ride::{Grid, Road, road_input};

mbody::model!("models/radical.mbd");

fn nonlinear_ride(c: &mut Criterion) {
    let p = Radical.params();
    let eq = find_equilibrium(&Radical, &p, &EquilibriumOptions::default().pin("x_cf"))
        .expect("equilibrium");
    let road = Road::new(Surface::Cobblestones, 6.0, 20.0, 2002, 1.0).expect("road");
    let mut grid = Grid::of(&road);
    grid.samples = grid.per_period;
    let wheelbase =
        mbody::core::horizontal_distance(&Radical, &p, &eq.q, "front_wheel", "rear_wheel")
            .expect("wheelbase");
    let input = road_input(&road, &grid, wheelbase).expect("road input");
    let options = SimulationOptions {
        grid: grid.sample_grid(),
        ..SimulationOptions::default()
    };
    let qd = vec![0.0; eq.q.len()];
    let run = simulate(&Radical, &p, &eq.q, &qd, &input, &options).expect("runs");
    let lift_offs: usize = run.contacts.iter().map(|c| c.lift_off.len()).sum();
    eprintln!(
        "Radical, cobblestones (class D), 20 m at 6 m/s: {:.3} s of ride, {} samples, {} steps, \
         {} contact switches, {lift_offs} lift-offs",
        grid.sample_grid().t_end,
        grid.samples + 1,
        run.stats.steps,
        run.stats.events
    );
    c.bench_function("Radical nonlinear, 20 m of cobblestones at 6 m/s", |b| {
        b.iter(|| simulate(&Radical, &p, black_box(&eq.q), &qd, &input, &options).expect("runs"))
    });
    // The same run sampled at the road's 1 kHz: what the 8 kHz samples cost.
    let coarse = SimulationOptions {
        grid: mbody::core::SampleGrid {
            t_end: options.grid.t_end,
            dt: options.grid.dt * bicycle_ride::ROAD_EVERY as f64,
        },
        ..SimulationOptions::default()
    };
    c.bench_function(
        "Radical nonlinear, 20 m of cobblestones at 6 m/s, sampled at 1 kHz",
        |b| {
            b.iter(|| simulate(&Radical, &p, black_box(&eq.q), &qd, &input, &coarse).expect("runs"))
        },
    );
}

criterion_group!(benches, nonlinear_ride);
criterion_main!(benches);
