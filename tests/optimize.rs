//! The design optimization (`mbody::core::optimize`) and the RMS tire deflection's exact
//! gradient (`mbody::core::sensitivity::deflection`).
//!
//! - The deflection gradient against central differences of the same fixed-node quantity, the
//!   equilibrium, linearization and deflection Jacobians computed again at `p_k ± h`
//!   (`h = 1e-5 |p_k|`, compared as `p_k dσ/dp_k` to `1e-6` of the largest: truncation
//!   `O(h²) ≈ 1e-10`, rounding about `1e-13 / 1e-5`, the Jacobians' Richardson differences
//!   `1e-12`), every parameter of the quarter car. Its deflection Jacobian is constant (as the mud
//!   bike's is: the tire centres' heights are coordinates); the swingarm bicycle's moves with the
//!   equilibrium, and its chain test below checks `dD_q/dp` through the equilibrium's shift.
//! - The whole chain's gradient ([`DesignProblem::evaluate`]: `a_w` with its moving output row,
//!   every `σ_c`, on the mud bike also the wheelbase's delay) against Richardson-extrapolated
//!   central differences of the same evaluation, `(4 D(h/2) − D(h)) / 3` with `h = 1e-3` of
//!   the variable's range (truncation `O(h⁴)`, about `1e-12`), each derivative as the change
//!   across the range relative to the value, to `1e-6` of the largest over the variables (as
//!   `tests/sensitivity_response.rs` compares): the point Jacobian is a central difference in `q` with a rounding of about
//!   `1e-10` relative, which a step of `1e-3` of the range makes `1e-7` in the differences.
//! - On the quarter car, the one-parameter problem over the damper `c_s`: its optimum against
//!   a golden-section search of the same objective (unconstrained and with an inactive bound),
//!   against the root of `σ(c_s) = bound` found by bisection where the bound is active, and an
//!   infeasible bound below the least `σ` of a fine scan; the KKT conditions at each optimum with
//!   derivatives by central differences.
//! - On the linkage bicycle (closed loops): the chain's gradient as above, and the rear shock
//!   damping's optimum against a golden-section search, its adaptive `a_w` against the fixed
//!   nodes'.
//! - Bad input: a typed error each, no panic.

use mbody::core::Model;
use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::optimize::{
    Active, DesignProblem, OptimizeError, OptimizeOptions, Optimum, Variable,
};
use mbody::core::sensitivity::deflection::{
    DeflectionOutput, JacobianDerivatives, deflection_jacobian_derivatives, deflection_sensitivity,
};
use mbody::core::sensitivity::{
    FixedNodes, InputDerivatives, Sensitivities, input_derivatives, sensitivities,
};
use mbody::core::{
    EquilibriumOptions, Linearization, Parameters, RoadClass, find_equilibrium, resonance_features,
};

mod mudbike {
    mbody::model!("models/mudbike.mbd");
}
mod quarter_car {
    mbody::model!("models/quarter_car.mbd");
}
mod bicycle {
    mbody::model!("models/bicycle_suspension.mbd");
}
mod linkage {
    mbody::model!("models/bicycle_suspension_linkage.mbd");
}

use quarter_car::QuarterCar;

fn linearization<M: Model>(model: &M, p: &M::Params) -> Linearization {
    let eq = find_equilibrium(model, p, &EquilibriumOptions::default()).expect("equilibrium");
    Linearization::at_equilibrium(model, p, &eq).expect("linearization")
}

/// The quarter car's RMS tire deflection on `nodes` at `p`, without derivatives.
fn sigma(p: &<QuarterCar as Model>::Params, nodes: &FixedNodes, out: &DeflectionOutput) -> f64 {
    let lin = linearization(&QuarterCar, p);
    let jac = mbody::core::deflection::deflection_jacobians(
        &QuarterCar,
        p,
        lin.q0.as_slice(),
        lin.u0.as_slice(),
    )
    .unwrap();
    let none = Sensitivities::none(lin.dof());
    let inputs = InputDerivatives {
        b_u: Vec::new(),
        b_ud: Vec::new(),
    };
    let djac = JacobianDerivatives {
        dq: Vec::new(),
        du: Vec::new(),
    };
    deflection_sensitivity(&lin, &none, &inputs, &jac, &djac, out, &[], nodes)
        .unwrap()
        .rms[0]
}

#[test]
fn tire_deflection_gradient_against_differences() {
    let model = QuarterCar;
    let p = model.params();
    let lin = linearization(&model, &p);
    let sens = sensitivities(&model, &p, &lin, &[]).unwrap();
    let inputs = input_derivatives(&model, &p, &lin, &sens).unwrap();
    let jac = mbody::core::deflection::deflection_jacobians(
        &model,
        &p,
        lin.q0.as_slice(),
        lin.u0.as_slice(),
    )
    .unwrap();
    let djac = deflection_jacobian_derivatives(&model, &p, &lin, &sens).unwrap();
    let out = DeflectionOutput {
        road: RoadClass::C,
        speed: 10.0,
        delays: vec![0.0],
    };
    let nodes = FixedNodes::new(
        RoadClass::time_band(out.speed),
        &resonance_features(&lin).unwrap(),
        8,
        12,
    )
    .unwrap();
    let zeros = vec![vec![0.0]; sens.params.len()];
    let exact =
        deflection_sensitivity(&lin, &sens, &inputs, &jac, &djac, &out, &zeros, &nodes).unwrap();
    assert_eq!(exact.contacts, ["tire"]);
    assert!(exact.static_deflection[0] > 0.0, "the tire touches");
    assert!((sigma(&p, &nodes, &out) - exact.rms[0]).abs() <= 1e-15 * exact.rms[0]);
    let names = &sens.params;
    let scaled: Vec<f64> = names
        .iter()
        .zip(&exact.d_rms[0])
        .map(|(n, d)| p.get(n).unwrap() * d)
        .collect();
    let fd: Vec<f64> = names
        .iter()
        .map(|n| {
            let v = p.get(n).unwrap();
            let h = 1e-5 * v.abs();
            let at = |t: f64| {
                let mut q = p.clone();
                q.set(n, t).unwrap();
                sigma(&q, &nodes, &out)
            };
            v * (at(v + h) - at(v - h)) / (2.0 * h)
        })
        .collect();
    let scale = scaled.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(scale > 0.0);
    for (k, (e, f)) in scaled.iter().zip(&fd).enumerate() {
        assert!(
            (e - f).abs() <= 1e-6 * scale,
            "σ of the tire, parameter {}: exact {e:e}, differences {f:e}",
            names[k]
        );
    }
    // The derivatives that must not vanish: the damper, the tire and the masses move σ.
    for n in ["c_s", "k_t", "m_u", "m_s"] {
        let k = names.iter().position(|a| a == n).unwrap();
        assert!(scaled[k].abs() > 1e-3 * scale, "{n} moves σ");
    }
}

/// Every derivative of [`DesignProblem::evaluate`] at the start against Richardson-extrapolated
/// differences of its values (module docs).
fn check_chain<M: ParameterDerivatives>(problem: &DesignProblem<'_, M>) {
    let x0 = problem.start().to_vec();
    let e = problem.evaluate(&x0, true).unwrap();
    let g = e.gradient.clone().unwrap();
    let values = |x: &[f64]| -> Vec<f64> {
        let e = problem.evaluate(x, false).unwrap();
        std::iter::once(e.weighted_rms).chain(e.tire_rms).collect()
    };
    let mut exact: Vec<Vec<f64>> = vec![g.weighted_rms.clone()];
    exact.extend(g.tire_rms.iter().cloned());
    let base = values(&x0);
    assert_eq!(base.len(), exact.len());
    // Each result's derivatives as the change across the range relative to the value, compared
    // to 1e-6 of the largest over the variables.
    let ranges: Vec<f64> = problem.bounds().iter().map(|(lo, hi)| hi - lo).collect();
    let largest: Vec<f64> = exact
        .iter()
        .zip(&base)
        .map(|(d, b)| {
            d.iter()
                .zip(&ranges)
                .fold(0.0f64, |a, (d, r)| a.max((d * r / b).abs()))
        })
        .collect();
    for (r, l) in largest.iter().enumerate() {
        assert!(*l > 1e-3, "result {r} moves with the variables: {l:e}");
    }
    for (i, (lo, hi)) in problem.bounds().iter().enumerate() {
        let range = hi - lo;
        let central = |h: f64| -> Vec<f64> {
            let mut a = x0.clone();
            let mut b = x0.clone();
            a[i] += h;
            b[i] -= h;
            values(&a)
                .iter()
                .zip(values(&b))
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        };
        let h = 1e-3 * range;
        let (coarse, fine) = (central(h), central(h / 2.0));
        for (r, (c, f)) in coarse.iter().zip(&fine).enumerate() {
            let fd = (4.0 * f - c) / 3.0;
            let (e, d) = (exact[r][i] * range / base[r], fd * range / base[r]);
            assert!(
                (e - d).abs() <= 1e-6 * largest[r],
                "result {r} by {}: exact {e:e}, differences {d:e}",
                problem.names()[i]
            );
        }
    }
}

fn variable(name: &str, lo: f64, hi: f64) -> Variable {
    Variable {
        name: name.into(),
        bounds: Some((lo, hi)),
    }
}

#[test]
fn quarter_car_chain_gradient_against_differences() {
    let model = QuarterCar;
    let vars = vec![
        variable("c_s", 500.0, 5000.0),
        variable("k_s", 1e4, 4e4),
        variable("m_u", 20.0, 60.0),
        variable("k_t", 1e5, 3e5),
        variable("r", 0.25, 0.35),
    ];
    let options = OptimizeOptions::new(vars, "chassis", RoadClass::B, 15.0);
    check_chain(&DesignProblem::new(&model, &model.params(), &options).unwrap());
}

#[test]
fn mudbike_chain_gradient_against_differences() {
    let model = mudbike::MudBike;
    // The dampers, a stiffness and a mass that move the equilibrium, and the rear axle's frame
    // x that moves the wheelbase and so the rear input's delay.
    let vars = vec![
        variable("c_sus", 2e3, 8e3),
        variable("c_arm", 500.0, 3e3),
        variable("k_sus", 5e4, 2e5),
        variable("m_b", 50.0, 90.0),
        variable("X4", 0.35, 0.45),
    ];
    let mut options = OptimizeOptions::new(vars, "rider", RoadClass::C, 5.0);
    options.objective.wheelbase = Some(("front_tire".into(), "rear_tire".into()));
    options.pinned = vec!["th_tF".into()];
    check_chain(&DesignProblem::new(&model, &model.params(), &options).unwrap());
}

#[test]
fn swingarm_bicycle_chain_gradient_against_differences() {
    // The wheels ride on swingarms, so the deflection Jacobian D_q moves with the equilibrium:
    // the springs, the rider's mass and the tire stiffness shift it.
    let model = bicycle::BicycleSuspension;
    let vars = vec![
        variable("c_fs", 300.0, 1200.0),
        variable("k_fs", 1.5e4, 6e4),
        variable("k_rs", 2e4, 8e4),
        variable("m_r", 40.0, 70.0),
        variable("k_t", 8e4, 2e5),
    ];
    let mut options = OptimizeOptions::new(vars, "rider", RoadClass::C, 5.0);
    options.objective.wheelbase = Some(("front_wheel".into(), "rear_wheel".into()));
    options.pinned = vec!["x_cf".into()];
    let problem = DesignProblem::new(&model, &model.params(), &options).unwrap();
    check_chain(&problem);
}

#[test]
fn linkage_bicycle_chain_gradient_against_differences() {
    // Closed loops: the rear wheel on a four-bar, the partitioning basis moving with the
    // equilibrium in the output row, the deflection rows and the input matrices.
    let model = linkage::BicycleSuspensionLinkage;
    let vars = vec![
        variable("c_rs", 300.0, 2000.0),
        variable("k_rs", 2e4, 8e4),
        variable("c_fs", 300.0, 1200.0),
        variable("l_lo", 0.28, 0.32),
        variable("k_t", 8e4, 2e5),
    ];
    let mut options = OptimizeOptions::new(vars, "rider", RoadClass::C, 5.0);
    options.objective.wheelbase = Some(("front_wheel".into(), "rear_wheel".into()));
    options.pinned = vec!["x_cf".into()];
    options.max_tire_deflection = Some(1e-3);
    let problem = DesignProblem::new(&model, &model.params(), &options).unwrap();
    assert_eq!(problem.contacts(), ["front_tire", "rear_tire"]);
    check_chain(&problem);
}

/// The linkage bicycle's rear shock damping `c_rs` alone, no bound: its optimum against a
/// golden-section search of the same fixed-node objective.
#[test]
fn linkage_bicycle_shock_damping_optimum() {
    let model = linkage::BicycleSuspensionLinkage;
    let mut options = OptimizeOptions::new(
        vec![variable("c_rs", 100.0, 5000.0)],
        "rider",
        RoadClass::C,
        5.0,
    );
    options.objective.wheelbase = Some(("front_wheel".into(), "rear_wheel".into()));
    options.pinned = vec!["x_cf".into()];
    let problem = DesignProblem::new(&model, &model.params(), &options).unwrap();
    let o = problem.minimize().unwrap();
    let f = |c: f64| problem.evaluate(&[c], false).unwrap().weighted_rms;
    let c_star = golden(f, 100.0, 5000.0, 1e-3);
    let c = o.optimum.values[0];
    assert!(c > 100.0 && c < 5000.0, "an interior optimum: {c}");
    assert!(
        (c - c_star).abs() <= 1e-3 * c_star,
        "SLSQP {c}, golden section {c_star}"
    );
    assert!(o.optimum.weighted_rms <= f(c_star) * (1.0 + 1e-12));
    assert!(o.kkt_residual <= 1e-6, "{}", o.kkt_residual);
    // The adaptive a_w of the reduced response agrees with the fixed nodes.
    assert!(
        (o.adaptive_weighted_rms - o.optimum.weighted_rms).abs() <= 1e-6 * o.adaptive_weighted_rms,
        "adaptive {} against fixed {}",
        o.adaptive_weighted_rms,
        o.optimum.weighted_rms
    );
}

/// The quarter car's problem over `c_s` in `[200, 6000]` N s/m on a class B road at 15 m/s.
fn damper_problem(bound: Option<f64>) -> OptimizeOptions {
    let mut o = OptimizeOptions::new(
        vec![variable("c_s", 200.0, 6000.0)],
        "chassis",
        RoadClass::B,
        15.0,
    );
    o.max_tire_deflection = bound;
    o
}

/// `(a_w, σ)` of the quarter car with the damper `c`, on the problem's fixed nodes.
fn at(problem: &DesignProblem<'_, QuarterCar>, c: f64) -> (f64, f64) {
    let e = problem.evaluate(&[c], false).unwrap();
    (e.weighted_rms, e.tire_rms[0])
}

/// The minimum of `f` on `[a, b]` by golden-section search to `tol` in `x`.
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > tol {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// The root of `g` between `a` and `b` (signs differ) by bisection to `tol`.
fn bisect(g: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let ga = g(a);
    assert!(ga * g(b) < 0.0, "a bracket");
    while (b - a).abs() > tol {
        let m = 0.5 * (a + b);
        if (g(m) < 0.0) == (ga < 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// `(f'(c), σ'(c))` by central differences of the fixed-node values, scaled as the optimizer's
/// problem (relative to the start's `a_w`, the bound, per unit of the range).
fn scaled_slopes(
    problem: &DesignProblem<'_, QuarterCar>,
    c: f64,
    f0: f64,
    bound: f64,
) -> (f64, f64) {
    let range = 5800.0;
    let h = 1e-5 * range;
    let (fp, sp) = at(problem, c + h);
    let (fm, sm) = at(problem, c - h);
    (
        (fp - fm) / (2.0 * h) * range / f0,
        (sp - sm) / (2.0 * h) * range / bound,
    )
}

/// The golden-section optimum of the unconstrained problem and `σ` there.
fn unconstrained(problem: &DesignProblem<'_, QuarterCar>) -> (f64, f64) {
    let c = golden(|c| at(problem, c).0, 200.0, 6000.0, 1e-7 * 5800.0);
    (c, at(problem, c).1)
}

fn check_interior_optimum(o: &Optimum, problem: &DesignProblem<'_, QuarterCar>, c_star: f64) {
    let c = o.optimum.values[0];
    // The optimizer stops when a step changes a_w by less than 1e-10 relative; near a minimum
    // that leaves the design within about √(1e-10) of the range.
    assert!(
        (c - c_star).abs() <= 1e-4 * 5800.0,
        "optimum {c} against the golden section's {c_star}"
    );
    assert!(o.optimum.weighted_rms <= at(problem, c_star).0 * (1.0 + 1e-9));
    let (fp, _) = scaled_slopes(problem, c, o.start.weighted_rms, 1.0);
    assert!(fp.abs() <= 1e-4, "stationary by differences: {fp:e}");
    assert!(o.kkt_residual <= 1e-4, "KKT residual {}", o.kkt_residual);
    assert!(
        !o.active
            .iter()
            .any(|a| matches!(a, Active::TireDeflection(_))),
        "{:?}",
        o.active
    );
    assert!(o.iterations >= 1 && o.evaluations >= o.iterations);
}

#[test]
fn quarter_car_damper_optimum_unconstrained_and_inactive() {
    let model = QuarterCar;
    let p = model.params();
    let free = DesignProblem::new(&model, &p, &damper_problem(None)).unwrap();
    let (c_star, s_star) = unconstrained(&free);
    assert!(
        c_star > 200.0 + 58.0 && c_star < 6000.0 - 58.0,
        "an interior optimum: {c_star}"
    );
    let o = free.minimize().unwrap();
    check_interior_optimum(&o, &free, c_star);
    assert!(o.active.is_empty(), "{:?}", o.active);
    // The adaptive quadrature's a_w at the optimum agrees with the fixed nodes'.
    let rel = (o.adaptive_weighted_rms - o.optimum.weighted_rms).abs() / o.adaptive_weighted_rms;
    assert!(rel < 1e-6, "fixed nodes against adaptive: {rel:e}");
    // A bound above the unconstrained optimum's deflection changes nothing.
    let loose = DesignProblem::new(&model, &p, &damper_problem(Some(1.5 * s_star))).unwrap();
    let o = loose.minimize().unwrap();
    check_interior_optimum(&o, &loose, c_star);
    assert!(o.multipliers.is_empty());
}

#[test]
fn quarter_car_damper_optimum_on_an_active_bound() {
    let model = QuarterCar;
    let p = model.params();
    let free = DesignProblem::new(&model, &p, &damper_problem(None)).unwrap();
    let (c_star, s_star) = unconstrained(&free);
    let bound = 0.97 * s_star;
    let problem = DesignProblem::new(&model, &p, &damper_problem(Some(bound))).unwrap();
    // The independent answer: scan for the feasible points, then bisect σ(c) = bound between the
    // feasible point nearest the unconstrained optimum and its infeasible neighbour.
    let grid: Vec<f64> = (0..=580).map(|i| 200.0 + 10.0 * i as f64).collect();
    let feasible: Vec<f64> = grid
        .iter()
        .copied()
        .filter(|&c| at(&problem, c).1 <= bound)
        .collect();
    assert!(!feasible.is_empty(), "the bound is feasible");
    let nearest = feasible
        .iter()
        .copied()
        .min_by(|a, b| (a - c_star).abs().total_cmp(&(b - c_star).abs()))
        .unwrap();
    let toward = if nearest > c_star {
        nearest - 10.0
    } else {
        nearest + 10.0
    };
    let root = bisect(
        |c| at(&problem, c).1 - bound,
        nearest,
        toward,
        1e-9 * 5800.0,
    );
    // The constrained optimum is the feasible point of least a_w: on the scan, no feasible point
    // is better than the root.
    let f_root = at(&problem, root).0;
    assert!(
        feasible
            .iter()
            .all(|&c| at(&problem, c).0 >= f_root * (1.0 - 1e-12))
    );
    let o = problem.minimize().unwrap();
    let c = o.optimum.values[0];
    assert!(
        (c - root).abs() <= 1e-6 * 5800.0,
        "optimum {c} against the root {root}"
    );
    assert!(o.optimum.tire_rms[0] <= bound * (1.0 + 1e-6));
    assert!(
        o.active.contains(&Active::TireDeflection(0)),
        "{:?}",
        o.active
    );
    // KKT by differences: f' + μ σ' = 0 with μ > 0.
    let (fp, sp) = scaled_slopes(&problem, c, o.start.weighted_rms, bound);
    let mu = -fp / sp;
    assert!(mu > 0.0, "a positive multiplier by differences: {mu}");
    assert_eq!(o.multipliers.len(), 1);
    assert!(
        (o.multipliers[0] - mu).abs() <= 1e-4 * mu,
        "multiplier {} against differences {mu}",
        o.multipliers[0]
    );
    assert!(o.kkt_residual <= 1e-6, "KKT residual {}", o.kkt_residual);
}

#[test]
fn an_infeasible_bound_is_an_error_that_says_so() {
    let model = QuarterCar;
    let p = model.params();
    let free = DesignProblem::new(&model, &p, &damper_problem(None)).unwrap();
    let least = (0..=580)
        .map(|i| at(&free, 200.0 + 10.0 * i as f64).1)
        .fold(f64::INFINITY, f64::min);
    let problem = DesignProblem::new(&model, &p, &damper_problem(Some(0.5 * least))).unwrap();
    match problem.minimize() {
        Err(OptimizeError::Infeasible {
            bound,
            least: found,
            contact,
            at,
        }) => {
            assert_eq!(bound, 0.5 * least);
            assert!(
                found >= least * (1.0 - 1e-3),
                "{found} below the scan's {least}"
            );
            assert_eq!(contact, "tire");
            assert_eq!(at[0].0, "c_s");
            let text = OptimizeError::Infeasible {
                bound,
                least: found,
                contact,
                at,
            }
            .to_string();
            assert!(text.starts_with("infeasible"), "{text}");
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let model = QuarterCar;
    let p = model.params();
    let with = |vars: Vec<Variable>| OptimizeOptions::new(vars, "chassis", RoadClass::B, 15.0);
    let err = |o: &OptimizeOptions| match DesignProblem::new(&model, &p, o) {
        Err(e) => e,
        Ok(_) => panic!("accepted {o:?}"),
    };
    assert_eq!(err(&with(vec![])), OptimizeError::NoVariables);
    assert!(matches!(
        err(&with(vec![variable("c_x", 1.0, 2.0)])),
        OptimizeError::UnknownParameter { name, valid } if name == "c_x" && valid.contains(&"c_s".to_string())
    ));
    assert!(matches!(
        err(&with(vec![
            variable("c_s", 1.0, 2e4),
            variable("c_s", 1.0, 2e4)
        ])),
        OptimizeError::RepeatedParameter { .. }
    ));
    assert!(matches!(
        err(&with(vec![Variable { name: "c_s".into(), bounds: None }])),
        OptimizeError::NoRange { name } if name == "c_s"
    ));
    for (lo, hi) in [(2e3, 1e3), (1e3, 1e3), (f64::NAN, 1e3)] {
        assert!(matches!(
            err(&with(vec![variable("c_s", lo, hi)])),
            OptimizeError::EmptyRange { .. }
        ));
    }
    assert!(matches!(
        err(&with(vec![variable("m_s", -10.0, 400.0)])),
        OptimizeError::InvalidBound { name, .. } if name == "m_s"
    ));
    assert!(matches!(
        err(&with(vec![variable("c_s", 2e3, 4e3)])),
        OptimizeError::StartOutsideRange { value, .. } if value == 1.5e3
    ));
    for b in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let mut o = damper_problem(Some(b));
        o.max_tire_deflection = Some(b);
        assert!(matches!(
            err(&o),
            OptimizeError::InvalidDeflectionBound { .. }
        ));
    }
    let mut o = damper_problem(None);
    o.objective.point = "nowhere".into();
    assert!(matches!(
        err(&o),
        OptimizeError::Analysis(mbody::core::AnalysisError::UnknownPoint { .. })
    ));
    let mut o = damper_problem(None);
    o.pinned = vec!["z_x".into()];
    assert!(matches!(
        err(&o),
        OptimizeError::Analysis(mbody::core::AnalysisError::UnknownCoordinate { .. })
    ));
    let mut o = damper_problem(None);
    o.objective.speed = -1.0;
    assert!(matches!(err(&o), OptimizeError::Analysis(_)));
    // A model of two inputs without the wheelbase that delays the second.
    let bike = mudbike::MudBike;
    let mut o = OptimizeOptions::new(
        vec![variable("c_sus", 1e3, 1e4)],
        "rider",
        RoadClass::C,
        5.0,
    );
    o.pinned = vec!["th_tF".into()];
    match DesignProblem::new(&bike, &bike.params(), &o) {
        Err(e @ OptimizeError::Delays { .. }) => assert!(e.to_string().contains("wheelbase")),
        other => panic!("expected the delays' error, got {:?}", other.err()),
    }
    // The bounded contacts: a name the model lacks, names without a bound.
    let mut o = damper_problem(Some(1e-3));
    o.contacts = vec!["tyre".into()];
    assert!(matches!(
        err(&o),
        OptimizeError::UnknownContact { name, valid } if name == "tyre" && valid == ["tire"]
    ));
    let mut o = damper_problem(None);
    o.contacts = vec!["tire".into()];
    assert_eq!(err(&o), OptimizeError::ContactsWithoutBound);
    // A rolling direction left free: the gradients cannot be computed, refused at the start.
    o = OptimizeOptions::new(
        vec![variable("c_sus", 1e3, 1e4)],
        "rider",
        RoadClass::C,
        5.0,
    );
    o.objective.wheelbase = Some(("front_tire".into(), "rear_tire".into()));
    match DesignProblem::new(&bike, &bike.params(), &o) {
        Err(e @ OptimizeError::Gradients(_)) => {
            assert!(
                e.to_string().contains("gradients cannot be computed"),
                "{e}"
            )
        }
        other => panic!("expected the gradients' error, got {:?}", other.err()),
    }
}
