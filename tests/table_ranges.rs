//! Leaving a table's measured range: a simulation warns, per table law, for each excursion of
//! its argument (a spring's deflection, a damper's rate) beyond the table's first and last
//! abscissae, naming the table, the element, the range and the value reached. Checked against
//! a scan of the simulated coordinates and rates written here, for the generated and the
//! evaluated model alike; a run that stays inside warns of nothing.

use mbody::core::table::TableRange;
use mbody::core::{
    Model, RoadInput, SampleGrid, SimulationOptions, State, Warning, WarningKind, simulate,
};
use mbody_compiler::EvaluatedModel;

const TEXT: &str = "model Ranged \"a mass on a table spring and a table damper\"
param m = 1 kg
coord x = 0 m
table spring_curve [mm] -> [N] \"spring\" { -50 -50, 0 0, 50 50 }
table damper_curve [m/s] -> [N] \"damper\" { -0.5 -1, 0 0, 0.5 1 }
body b { mass m  inertia 1 [kg*m^2]  pose free(0 * x, x)  angle 0 }
spring s on x table spring_curve rest 0.002 [m]
damper d on x table damper_curve
";

mbody::model!(
    "model Ranged \"a mass on a table spring and a table damper\"
param m = 1 kg
coord x = 0 m
table spring_curve [mm] -> [N] \"spring\" { -50 -50, 0 0, 50 50 }
table damper_curve [m/s] -> [N] \"damper\" { -0.5 -1, 0 0, 0.5 1 }
body b { mass m  inertia 1 [kg*m^2]  pose free(0 * x, x)  angle 0 }
spring s on x table spring_curve rest 0.002 [m]
damper d on x table damper_curve
"
);

fn options() -> SimulationOptions {
    SimulationOptions {
        grid: SampleGrid {
            t_end: 2.0,
            dt: 1e-3,
        },
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    }
}

/// The excursions of `values` beyond `[lo, hi]` over the sample times `t`: (start, end, worst,
/// time of the worst), as a scan of the samples.
fn excursions(t: &[f64], values: &[f64], lo: f64, hi: f64) -> Vec<(f64, Option<f64>, f64, f64)> {
    let mut out: Vec<(f64, Option<f64>, f64, f64)> = Vec::new();
    let mut open = false;
    for (&ti, &v) in t.iter().zip(values) {
        let excess = (lo - v).max(v - hi);
        if excess > 0.0 {
            if !open {
                out.push((ti, None, v, ti));
                open = true;
            }
            let last = out.last_mut().expect("open");
            if excess > (lo - last.2).max(last.2 - hi) {
                last.2 = v;
                last.3 = ti;
            }
        } else if open {
            out.last_mut().expect("open").1 = Some(ti);
            open = false;
        }
    }
    out
}

/// The table warnings of `element` in `ws`, as (start, end, worst, time of the worst).
fn warned(ws: &[Warning], element: &str) -> Vec<(f64, Option<f64>, f64, f64)> {
    ws.iter()
        .filter(|w| matches!(&w.kind, WarningKind::TableRange { element: e, .. } if e == element))
        .map(|w| (w.start, w.end, w.worst, w.worst_time))
        .collect()
}

/// The run from `x0` at rest, and its warnings against the scans of `δ = x − 0.002` and `ẋ`.
fn check_run<M: Model>(model: &M, x0: f64) -> Vec<Warning> {
    let p = model.params();
    let road = RoadInput::new(Vec::new()).unwrap();
    let sim = simulate(model, &p, &[x0], &[0.0], &road, &options()).expect("simulates");
    let h = &sim.history;
    let defl: Vec<f64> = h.q.row(0).iter().map(|x| x - 0.002).collect();
    let rate: Vec<f64> = h.qd.row(0).iter().copied().collect();
    let spring = excursions(&h.t, &defl, -0.05, 0.05);
    let damper = excursions(&h.t, &rate, -0.5, 0.5);
    assert_eq!(warned(&sim.warnings, "s"), spring, "spring");
    assert_eq!(warned(&sim.warnings, "d"), damper, "damper");
    let tables = sim
        .warnings
        .iter()
        .filter(|w| matches!(w.kind, WarningKind::TableRange { .. }))
        .count();
    assert_eq!(tables, spring.len() + damper.len());
    sim.warnings
}

#[test]
fn the_model_exposes_its_table_laws_and_their_arguments() {
    let evaluated = EvaluatedModel::compile(TEXT).expect("compiles");
    let want = vec![
        TableRange {
            table: "spring_curve".into(),
            element: "s".into(),
            min: -0.05,
            max: 0.05,
            unit: "m".into(),
        },
        TableRange {
            table: "damper_curve".into(),
            element: "d".into(),
            min: -0.5,
            max: 0.5,
            unit: "m/s".into(),
        },
    ];
    assert_eq!(Ranged.table_ranges(), want);
    assert_eq!(evaluated.table_ranges(), want);
    let s = State::new(0.0, &[0.031], &[-0.7], &[], &[]);
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    Ranged
        .table_arguments(&Ranged.params(), &s, &mut (), &mut a)
        .unwrap();
    evaluated
        .table_arguments(&evaluated.params(), &s, &mut evaluated.scratch(), &mut b)
        .unwrap();
    assert_eq!(a, [0.031 - 0.002, -0.7]);
    assert_eq!(a, b);
    assert!(
        Ranged
            .table_arguments(&Ranged.params(), &s, &mut (), &mut [0.0; 1])
            .is_err()
    );
}

/// From 60 mm the spring leaves its ±50 mm twice (the first swing and the one after, the
/// amplitude decaying as e^(−t)), the damper its ±0.5 m/s at each swing until the amplitude is
/// below 0.5/ω; from 10 mm neither leaves.
#[test]
fn a_run_that_leaves_the_range_warns_and_one_inside_does_not() {
    let evaluated = EvaluatedModel::compile(TEXT).expect("compiles");
    for ws in [check_run(&Ranged, 0.062), check_run(&evaluated, 0.062)] {
        let spring: Vec<&Warning> = ws
            .iter()
            .filter(
                |w| matches!(&w.kind, WarningKind::TableRange { element, .. } if element == "s"),
            )
            .collect();
        assert_eq!(spring.len(), 2, "{ws:#?}");
        assert_eq!(spring[0].start, 0.0);
        assert!((spring[0].worst - 0.06).abs() < 1e-12);
        assert!(spring[1].worst < -0.05);
        let text = spring[0].to_string();
        for piece in [
            "`s`",
            "[-0.05, 0.05] m",
            "table `spring_curve`",
            "reaching 0.060000 m",
        ] {
            assert!(text.contains(piece), "{text}");
        }
        assert!(
            ws.len() > 4,
            "the damper leaves its range at several swings"
        );
    }
    assert!(check_run(&Ranged, 0.012).is_empty());
    assert!(check_run(&evaluated, 0.012).is_empty());
}
