//! Speed goal of the bicycle study (issue 12): the nonlinear Radical over a 20 m track of the
//! paper's cobblestone pavement (ISO 8608 class D, the study's seed) at 6 m/s, 3.33 s of ride
//! sampled as the study samples it (about 8 kHz), with its tires leaving the ground and touching
//! down again: at least 200 times faster than real time, i.e. at most 16.7 ms per run. The run
//! is the study's: the enveloped sum of cosines read as terrain under the moving hubs, from the
//! linear periodic steady state. The number of contact switches of the run is printed with the
//! setup. Beside it: the same run sampled at 1 kHz (what the 8 kHz samples cost), and the road
//! as the piecewise-linear fixed-offset input the linear model reads (a kink every 1 ms, each
//! ending a step and restarting the integrator), for the comparison with the smooth road.

use criterion::{Criterion, criterion_group, criterion_main};
use mbody::core::{
    EquilibriumOptions, Linearization, Model, SampleGrid, Simulation, SimulationOptions, Surface,
    find_equilibrium, horizontal_distance, simulate,
};
use std::hint::black_box;

// The bench drives the rides' road, grid and start only.
#[allow(dead_code)]
#[path = "../examples/support/bicycle_paper.rs"]
mod bicycle_paper;
#[allow(dead_code)]
#[path = "../examples/support/bicycle_ride.rs"]
mod bicycle_ride;
#[allow(dead_code)]
#[path = "../examples/support/bicycle_study.rs"]
mod bicycle_study;

use bicycle_ride::{Grid, Road, contact_length, road_input, steady_start, terrain};

mbody::model!("models/radical.mbd");

fn describe(what: &str, grid: &SampleGrid, run: &Simulation) {
    let lift_offs: usize = run.contacts.iter().map(|c| c.lift_off.len()).sum();
    eprintln!(
        "Radical, cobblestones (class D), 20 m at 6 m/s, {what}: {:.3} s of ride, {} samples, \
         {} steps, {} rejected, {} contact switches, {lift_offs} lift-offs",
        grid.t_end,
        grid.times().expect("grid").len(),
        run.stats.steps,
        run.stats.rejected,
        run.stats.events
    );
}

fn nonlinear_ride(c: &mut Criterion) {
    let p = Radical.params();
    let eq = find_equilibrium(&Radical, &p, &EquilibriumOptions::default().pin("x_cf"))
        .expect("equilibrium");
    let lin = Linearization::at_equilibrium(&Radical, &p, &eq).expect("linearization");
    let loads = bicycle_study::tire_loads(&Radical, &p, &eq.q).expect("loads");
    let ell = contact_length(&p, loads).expect("contact length");
    let road = Road::new(Surface::Cobblestones, 6.0, 20.0, 2002, 1.0, ell).expect("road");
    let mut grid = Grid::of(&road);
    grid.samples = grid.per_period;
    let wheelbase =
        horizontal_distance(&Radical, &p, &eq.q, "front_wheel", "rear_wheel").expect("wheelbase");
    let under_hubs = terrain(&road, &grid, wheelbase, &eq.q).expect("terrain");
    let (dq, qd) = steady_start(&lin, &road, wheelbase).expect("steady state");
    let q: Vec<f64> = eq.q.iter().zip(&dq).map(|(q, d)| q + d).collect();
    let options = SimulationOptions {
        grid: grid.sample_grid(),
        ..SimulationOptions::default()
    };
    let run = simulate(&Radical, &p, &q, &qd, &under_hubs, &options).expect("runs");
    describe("terrain, 8 kHz samples", &options.grid, &run);
    c.bench_function(
        "Radical nonlinear, 20 m of cobblestones at 6 m/s, terrain",
        |b| {
            b.iter(|| {
                simulate(&Radical, &p, black_box(&q), &qd, &under_hubs, &options).expect("runs")
            })
        },
    );
    let coarse = SimulationOptions {
        grid: SampleGrid {
            t_end: options.grid.t_end,
            dt: options.grid.dt * bicycle_ride::ROAD_EVERY as f64,
        },
        ..SimulationOptions::default()
    };
    let run = simulate(&Radical, &p, &q, &qd, &under_hubs, &coarse).expect("runs");
    describe("terrain, 1 kHz samples", &coarse.grid, &run);
    c.bench_function(
        "Radical nonlinear, 20 m of cobblestones at 6 m/s, terrain, sampled at 1 kHz",
        |b| {
            b.iter(|| {
                simulate(&Radical, &p, black_box(&q), &qd, &under_hubs, &coarse).expect("runs")
            })
        },
    );
    let fixed = under_hubs.input().clone();
    let run = simulate(&Radical, &p, &q, &qd, &fixed, &options).expect("runs");
    describe(
        "smooth road at fixed offsets, 8 kHz samples",
        &options.grid,
        &run,
    );
    c.bench_function(
        "Radical nonlinear, 20 m of cobblestones at 6 m/s, smooth road at fixed offsets",
        |b| b.iter(|| simulate(&Radical, &p, black_box(&q), &qd, &fixed, &options).expect("runs")),
    );
    let kinked = road_input(&road, &grid, wheelbase).expect("road input");
    let run = simulate(&Radical, &p, &q, &qd, &kinked, &options).expect("runs");
    describe(
        "piecewise-linear fixed offsets, 8 kHz samples",
        &options.grid,
        &run,
    );
    c.bench_function(
        "Radical nonlinear, 20 m of cobblestones at 6 m/s, piecewise-linear road every 1 ms",
        |b| b.iter(|| simulate(&Radical, &p, black_box(&q), &qd, &kinked, &options).expect("runs")),
    );
}

criterion_group!(benches, nonlinear_ride);
criterion_main!(benches);
