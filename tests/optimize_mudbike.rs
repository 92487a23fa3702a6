//! The mud bike's `optimize` command (`examples/support/mudbike_optimize.rs`): the printed
//! optimum against an independent scan of the same objective in a small neighbourhood, the KKT
//! conditions there by central differences, every printed number against the library's
//! evaluation at the printed design, the README's table against the command, the fixed nodes'
//! `a_w` and tire deflections against the study's adaptive quadrature, and bad command lines.

use mbody::core::optimize::{DesignProblem, Evaluation};
use mbody::core::{Model, Parameters};
use serde_json::Value;

#[path = "../examples/support/mudbike_optimize.rs"]
mod mudbike_optimize;

mod mudbike {
    mbody::model!("models/mudbike.mbd");
}

use mudbike::MudBike;

fn run(args: &[&str]) -> (i32, String, String) {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = mudbike_optimize::main(&MudBike, &args, &mut out, &mut err);
    (
        code,
        String::from_utf8(out).unwrap(),
        String::from_utf8(err).unwrap(),
    )
}

fn values(j: &Value, names: &[String]) -> Vec<f64> {
    names
        .iter()
        .map(|n| j["values"][n].as_f64().unwrap())
        .collect()
}

/// `j`'s numbers are those of `e` (the library at the same design) to `1e-12` relative.
fn same(j: &Value, e: &Evaluation, contacts: &[String]) {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(close(j["a_w"].as_f64().unwrap(), e.weighted_rms));
    for (c, s) in contacts.iter().zip(&e.tire_rms) {
        assert!(close(j["tire_rms"][c].as_f64().unwrap(), *s), "{c}");
    }
}

#[test]
fn the_mudbike_optimum_is_the_least_feasible_a_w_around_it() {
    let (code, out, err) = run(&["--json"]);
    assert_eq!(code, 0, "{err}");
    let j: Value = serde_json::from_str(&out).unwrap();
    let args = mbody::cli::optimize::parse(&[], &mudbike_optimize::defaults()).unwrap();
    let problem = DesignProblem::new(
        &MudBike,
        &MudBike.params(),
        &mbody::cli::optimize::options(&args),
    )
    .unwrap();
    let names = problem.names().to_vec();
    let contacts = problem.contacts().to_vec();
    assert_eq!(names, ["c_sus", "c_arm"]);
    let bound = j["max_tire_deflection"].as_f64().unwrap();
    assert_eq!(bound, mudbike_optimize::DEFAULT_BOUND);
    // The start is the model's own damping, and the printed values are the library's.
    let start = values(&j["start"], &names);
    let p = MudBike.params();
    assert_eq!(start, [p.get("c_sus").unwrap(), p.get("c_arm").unwrap()]);
    same(
        &j["start"],
        &problem.evaluate(&start, false).unwrap(),
        &contacts,
    );
    let x = values(&j["optimum"], &names);
    let at_optimum = problem.evaluate(&x, true).unwrap();
    same(&j["optimum"], &at_optimum, &contacts);
    let f = at_optimum.weighted_rms;
    assert!(f < j["start"]["a_w"].as_f64().unwrap(), "a_w went down");
    // Feasible, with the rear tire's deflection on the bound (the start's rear tire deflection is
    // just above it, and the free optimum's further above).
    let worst = at_optimum.tire_rms.iter().fold(0.0f64, |a, s| a.max(*s));
    assert!(worst <= bound * (1.0 + 1e-6), "{worst} against {bound}");
    let active: Vec<&str> = j["active"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["contact"].as_str().unwrap_or("a bound"))
        .collect();
    assert_eq!(active, ["rear_ground"]);
    // The independent check: on a 9 x 9 grid spanning ±0.5 % of each range around the optimum,
    // no design that meets the bound has a lower a_w.
    let ranges: Vec<f64> = problem.bounds().iter().map(|(lo, hi)| hi - lo).collect();
    let mut feasible = 0;
    for i in -4..=4 {
        for k in -4..=4 {
            let y = [
                x[0] + 0.005 * ranges[0] * i as f64 / 4.0,
                x[1] + 0.005 * ranges[1] * k as f64 / 4.0,
            ];
            let e = problem.evaluate(&y, false).unwrap();
            if e.tire_rms.iter().all(|s| *s <= bound) {
                feasible += 1;
                assert!(
                    e.weighted_rms >= f * (1.0 - 1e-9),
                    "{y:?} is feasible with a_w {} below the optimum's {f}",
                    e.weighted_rms
                );
            }
        }
    }
    assert!(
        feasible >= 20,
        "{feasible} feasible designs around the optimum"
    );
    // KKT by central differences in the scaled variables: ∇F + μ ∇G = 0 with μ > 0, F the a_w
    // relative to the start's, G the rear tire's σ over the bound.
    let f0 = j["start"]["a_w"].as_f64().unwrap();
    let rear = contacts.iter().position(|c| c == "rear_ground").unwrap();
    let (mut df, mut dg) = (Vec::new(), Vec::new());
    for i in 0..2 {
        let h = 1e-5 * ranges[i];
        let (mut a, mut b) = (x.clone(), x.clone());
        a[i] += h;
        b[i] -= h;
        let (ea, eb) = (
            problem.evaluate(&a, false).unwrap(),
            problem.evaluate(&b, false).unwrap(),
        );
        df.push((ea.weighted_rms - eb.weighted_rms) / (2.0 * h) * ranges[i] / f0);
        dg.push((ea.tire_rms[rear] - eb.tire_rms[rear]) / (2.0 * h) * ranges[i] / bound);
    }
    let mu = -(df[0] * dg[0] + df[1] * dg[1]) / (dg[0] * dg[0] + dg[1] * dg[1]);
    assert!(mu > 0.0, "multiplier by differences {mu}");
    let residual = (0..2)
        .map(|i| (df[i] + mu * dg[i]).abs())
        .fold(0.0f64, f64::max);
    assert!(residual <= 1e-5, "KKT residual by differences {residual:e}");
    let printed_mu = j["multipliers"][0].as_f64().unwrap();
    assert!(
        (printed_mu - mu).abs() <= 1e-4 * mu,
        "multiplier {printed_mu} against {mu} by differences"
    );
    assert!(j["kkt_residual"].as_f64().unwrap() <= 1e-6);
    let (iterations, evaluations) = (
        j["iterations"].as_u64().unwrap(),
        j["evaluations"].as_u64().unwrap(),
    );
    assert!(iterations >= 2 && evaluations >= iterations);
    // The fixed nodes' a_w against the adaptive quadrature's at the optimum.
    let adaptive = j["adaptive_a_w"].as_f64().unwrap();
    assert!(
        (adaptive - f).abs() <= 1e-6 * adaptive,
        "{adaptive} against {f}"
    );
}

#[test]
fn the_summary_says_what_the_json_says() {
    let (code, out, err) = run(&["--no-bound", "--road", "B", "--speed", "8"]);
    assert_eq!(code, 0, "{err}");
    let (_, json, _) = run(&["--no-bound", "--road", "B", "--speed", "8", "--json"]);
    let j: Value = serde_json::from_str(&json).unwrap();
    assert!(out.contains("class B road at 8 m/s"), "{out}");
    assert!(out.contains("active constraints: none"), "{out}");
    let a_w = j["optimum"]["a_w"].as_f64().unwrap();
    assert!(out.contains(&format!("a_w {a_w:.6} m/s²")), "{out}");
    assert!(j["max_tire_deflection"].is_null());
    assert!(j["kkt_residual"].as_f64().unwrap() <= 1e-4);
}

#[test]
fn bad_command_lines_exit_2_and_say_why() {
    for (args, says) in [
        (vec!["--vary", "c_x=1:2"], "not a parameter"),
        (vec!["--vary", "c_sus=2e3:1e3"], "empty"),
        (vec!["--vary", "c_sus"], "declares no range"),
        (vec!["--vary", "c_sus=1e3"], "NAME=LO:HI"),
        (vec!["--vary", "c_sus=6e3:9e3"], "outside its bounds"),
        (vec!["--max-tire-deflection", "-1"], "positive"),
        (vec!["--max-tire-deflection", "1e-4"], "infeasible"),
        (vec!["--road", "F"], "road class"),
        (vec!["--speed", "fast"], "finite number"),
        (vec!["--set", "m_b=-70"], "--set"),
        (vec!["--bogus"], "unknown option"),
    ] {
        let (code, out, err) = run(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    let (code, out, _) = run(&["--help"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("usage: mudbike optimize"));
}

/// The cells of the README's optimization table row whose first cell is `label`, as numbers.
fn readme_row(label: &str) -> Vec<f64> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let heading = "\n### Optimization with exact gradients\n";
    let start = readme
        .find(heading)
        .expect("the README's optimization section")
        + heading.len();
    let body = &readme[start..];
    let body = &body[..body.find("\n## ").unwrap_or(body.len())];
    let line = body
        .lines()
        .find(|l| l.starts_with(&format!("| {label} |")))
        .unwrap_or_else(|| panic!("the README's table has no row `{label}`"));
    line.split('|')
        .skip(2)
        .flat_map(|cell| cell.split(','))
        .filter_map(|v| v.trim().parse::<f64>().ok())
        .collect()
}

/// `shown` is `value` to the rounding of the digits shown (`digits` after the point).
fn shown(shown: f64, value: f64, digits: i32) -> bool {
    (shown - value).abs() <= 0.5 * 10f64.powi(-digits) * (1.0 + 1e-9)
}

#[test]
fn the_readme_table_is_the_command_s_output() {
    let (_, bounded, _) = run(&["--json"]);
    let (_, free, _) = run(&["--no-bound", "--json"]);
    let (b, f): (Value, Value) = (
        serde_json::from_str(&bounded).unwrap(),
        serde_json::from_str(&free).unwrap(),
    );
    for (label, e, design_digits) in [
        ("start (the model's values)", &b["start"], 0),
        ("optimum, no bound", &f["optimum"], 2),
        ("optimum, rear `σ ≤ 2.54 mm`", &b["optimum"], 2),
    ] {
        let row = readme_row(label);
        assert_eq!(row.len(), 5, "{label}: {row:?}");
        let expect = [
            (e["values"]["c_sus"].as_f64().unwrap(), design_digits),
            (e["values"]["c_arm"].as_f64().unwrap(), design_digits),
            (e["a_w"].as_f64().unwrap(), 6),
            (e["tire_rms"]["front_ground"].as_f64().unwrap() * 1e3, 6),
            (e["tire_rms"]["rear_ground"].as_f64().unwrap() * 1e3, 6),
        ];
        for (k, (value, digits)) in expect.iter().enumerate() {
            assert!(
                shown(row[k], *value, *digits),
                "{label}, column {k}: the README shows {}, the command gives {value}",
                row[k]
            );
        }
    }
    assert_eq!(
        b["iterations"].as_u64(),
        Some(12),
        "the README's 12 iterations"
    );
    assert_eq!(
        b["evaluations"].as_u64(),
        Some(20),
        "the README's 20 evaluations"
    );
    assert_eq!(
        f["iterations"].as_u64(),
        Some(8),
        "the README's 8 iterations"
    );
    assert_eq!(
        f["evaluations"].as_u64(),
        Some(8),
        "the README's 8 evaluations"
    );
    assert!(shown(0.754, b["multipliers"][0].as_f64().unwrap(), 3));
}

/// The fixed-node `a_w` and tire deflections at the start against the study's adaptive
/// quadrature of the same quantities (`mbody::study::comfort`, relative accuracy `1e-9`), to
/// `1e-6` relative: the nodes' error.
#[test]
fn fixed_nodes_agree_with_the_study_s_adaptive_comfort_and_tire_deflections() {
    use mbody::core::{
        EquilibriumOptions, Linearization, PointJacobian, RoadClass, Weighting, find_equilibrium,
    };
    use mbody::study::ComfortStudy;
    let args = mbody::cli::optimize::parse(&[], &mudbike_optimize::defaults()).unwrap();
    let p = MudBike.params();
    let problem = DesignProblem::new(&MudBike, &p, &mbody::cli::optimize::options(&args)).unwrap();
    let e = problem.evaluate(problem.start(), false).unwrap();
    let eq = find_equilibrium(&MudBike, &p, &EquilibriumOptions::default().pin("th_tF")).unwrap();
    let lin = Linearization::at_equilibrium(&MudBike, &p, &eq).unwrap();
    let points = PointJacobian::of(&MudBike, &p, &eq.q).unwrap();
    let x = |name: &str| points.p0[2 * points.points.iter().position(|n| n == name).unwrap()];
    let wheelbase = (x("rear_tire") - x("front_tire")).abs();
    let study = mbody::study::comfort::compute(
        &MudBike,
        &p,
        &lin,
        &[5.0],
        Some(wheelbase),
        &ComfortStudy::new("rider", &[RoadClass::C], Weighting::Wk),
    )
    .unwrap();
    let case = &study.cases[0];
    let a_w = case.results[0].1.weighted_rms;
    assert!(
        (e.weighted_rms - a_w).abs() <= 1e-6 * a_w,
        "a_w {} against the study's {a_w}",
        e.weighted_rms
    );
    assert_eq!(case.tires.len(), e.tire_rms.len());
    for (t, s) in case.tires.iter().zip(&e.tire_rms) {
        assert!(
            (s - t.rms[0]).abs() <= 1e-6 * t.rms[0],
            "{}: {s} against the study's {}",
            t.contact,
            t.rms[0]
        );
    }
}
