//! The sensitivities of models with closed loops (the bordered formulation of
//! `mbody::core::sensitivity::loops`) against central finite differences of the whole analysis:
//! the bordered equilibrium solved again, the model linearized again in its independent
//! directions and its modes and poles found again at `p_k ± h`, on the four-bar, the pendulum
//! written as a loop, the slider-crank (a slider joint), the Horst-link bike (its front tire's
//! rolling pinned) and the bicycle-suspension model's linkage variant (its frame's horizontal
//! position pinned). Checked: the
//! equilibrium's shift `dq0/dp`, the joint forces' shift `dλ/dp`, `dω²/dp` of every elastic
//! mode, the modal damping ratios' and the shapes' derivatives, and the damped poles'.
//!
//! As in `tests/sensitivity_modal.rs`, each comparison is of `p_k dX/dp_k` with
//! `h = 1e-5 |p_k|`, to `1e-6` of the largest over the parameters (truncation `O(h²) ≈ 1e-10`
//! relative, rounding `ε / 1e-5 ≈ 1e-11`; the equilibrium is solved to the Newton iteration's
//! tolerance, far below either after its quadratic last steps). Then the two derivations of
//! `dω²` — the bordered identity in every coordinate and the reduced problem with the basis'
//! own derivative — against each other to `1e-9`, and a free rolling direction refused with its
//! coordinates named.

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::sensitivity::sensitivities;
use mbody::core::{
    AnalysisError, Complex, EquilibriumOptions, Linearization, ModeKind, Model, Parameters,
    damped_modes, find_equilibrium, undamped_modes,
};

mod four_bar {
    mbody::model!("models/four_bar.mbd");
}
mod pendulum_loop {
    mbody::model!("models/pendulum_loop.mbd");
}
mod horst {
    mbody::model!("models/horst_link.mbd");
}
mod slider_crank {
    mbody::model!("models/slider_crank.mbd");
}
mod linkage {
    mbody::model!("models/bicycle_suspension_linkage.mbd");
}

/// What one whole analysis gives.
struct Analysis {
    q: Vec<f64>,
    lambda: Vec<f64>,
    omega2: Vec<f64>,
    zeta: Vec<f64>,
    shapes: Vec<Vec<f64>>,
    poles: Vec<Complex<f64>>,
}

fn linearization<M: Model>(model: &M, p: &M::Params, pins: &[&str]) -> Linearization {
    let mut opts = EquilibriumOptions::default();
    for pin in pins {
        opts = opts.pin(pin);
    }
    let eq = find_equilibrium(model, p, &opts).expect("equilibrium");
    assert_eq!(eq.lambda.len(), model.info().equation_count());
    Linearization::at_equilibrium(model, p, &eq).expect("linearization")
}

fn analyse<M: Model>(model: &M, p: &M::Params, pins: &[&str]) -> Analysis {
    let lin = linearization(model, p, pins);
    let modes = undamped_modes(&lin).unwrap();
    let elastic: Vec<_> = modes
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Elastic)
        .collect();
    let dm = damped_modes(&lin).unwrap();
    Analysis {
        q: lin.q0.clone(),
        lambda: lin.loops.as_ref().unwrap().lambda.clone(),
        omega2: elastic.iter().map(|m| m.omega_squared).collect(),
        zeta: elastic.iter().map(|m| m.damping_ratio.unwrap()).collect(),
        shapes: elastic.iter().map(|m| m.shape.clone()).collect(),
        poles: dm
            .oscillatory
            .iter()
            .map(|p| p.eigenvalue)
            .chain(dm.overdamped.iter().map(|&r| Complex::new(r, 0.0)))
            .collect(),
    }
}

/// `exact[k][i]` against `fd[k][i]` to `1e-6` of the largest over the parameters `k`, per
/// quantity `i` (a quantity that is zero for every parameter must be zero to `1e-9` of `floor`).
fn compare(what: &str, exact: &[Vec<f64>], fd: &[Vec<f64>], names: &[String], floor: f64) {
    let quantities = exact.first().map_or(0, Vec::len);
    for i in 0..quantities {
        let scale = exact
            .iter()
            .chain(fd)
            .map(|d| d[i].abs())
            .fold(0.0, f64::max);
        let tol = (1e-6 * scale).max(1e-9 * floor);
        for (k, (e, f)) in exact.iter().zip(fd).enumerate() {
            assert!(
                (e[i] - f[i]).abs() <= tol,
                "{what} {i}, parameter {}: exact {:e}, finite differences {:e} (scale {scale:e})",
                names[k],
                e[i],
                f[i]
            );
        }
    }
}

/// Every sensitivity of `model` (with `pins` held) against central differences; returns the
/// number of parameters that move the joint forces (`|p_k dλ/dp_k|` above `1e-9` of `|λ|`).
fn check<M: ParameterDerivatives>(model: &M, pins: &[&str]) -> usize {
    let info = model.info();
    let names: Vec<String> = info.params.iter().map(|s| s.name.clone()).collect();
    let p = model.params();
    let lin = linearization(model, &p, pins);
    let base = analyse(model, &p, pins);
    let pinned: Vec<usize> = pins
        .iter()
        .map(|n| info.coordinate_index(n).unwrap())
        .collect();
    let sens = sensitivities(model, &p, &lin, &pinned).unwrap();
    let ls = sens.loops.as_ref().expect("the loops' part");
    assert_eq!(ls.lambda, base.lambda);
    let freqs = sens.frequencies(&lin).unwrap();
    let elastic: Vec<_> = freqs
        .iter()
        .filter(|f| !f.d_frequency_hz.is_empty())
        .collect();
    assert_eq!(elastic.len(), base.omega2.len(), "{}", info.name);
    assert!(elastic.iter().all(|f| !f.repeated));
    let modal = sens.modal_damping(&lin).unwrap();
    assert_eq!(modal.len(), base.zeta.len());
    for (m, z) in modal.iter().zip(&base.zeta) {
        assert!(
            (m.damping_ratio - z).abs() <= 1e-12,
            "{} vs {z}",
            m.damping_ratio
        );
    }
    let poles = sens.poles(&lin).unwrap();
    assert_eq!(poles.len(), base.poles.len());
    let (mut exact, mut fd) = (vec![Vec::new(); 6], vec![Vec::new(); 6]);
    let mut moving_joints = 0;
    for (k, name) in names.iter().enumerate() {
        let v = p.get(name).unwrap();
        let (h, scale) = if v == 0.0 {
            (1e-5, 1.0)
        } else {
            (1e-5 * v.abs(), v)
        };
        let run = |x: f64| {
            let mut q = p.clone();
            q.set(name, x).unwrap();
            analyse(model, &q, pins)
        };
        let (a, b) = (run(v + h), run(v - h));
        let d = |x: &[f64], y: &[f64]| -> Vec<f64> {
            x.iter()
                .zip(y)
                .map(|(x, y)| scale * (x - y) / (2.0 * h))
                .collect()
        };
        let col = |m: &nalgebra::DMatrix<f64>| -> Vec<f64> {
            m.column(k).iter().map(|x| scale * x).collect()
        };
        exact[0].push(col(&sens.equilibrium));
        fd[0].push(d(&a.q, &b.q));
        exact[1].push(col(&ls.multipliers));
        fd[1].push(d(&a.lambda, &b.lambda));
        if (scale * ls.multipliers.column(k).amax()).abs()
            > 1e-9 * ls.lambda.iter().fold(0.0_f64, |a, x| a.max(x.abs()))
        {
            moving_joints += 1;
        }
        exact[2].push(
            elastic
                .iter()
                .map(|f| scale * f.d_omega_squared[k])
                .collect(),
        );
        fd[2].push(d(&a.omega2, &b.omega2));
        exact[3].push(modal.iter().map(|m| scale * m.d_damping_ratio[k]).collect());
        fd[3].push(d(&a.zeta, &b.zeta));
        // The shapes, the perturbed ones with the base's signs.
        let (mut ex, mut f) = (Vec::new(), Vec::new());
        for (r, m) in modal.iter().enumerate() {
            let align = |s: &[f64]| {
                let dot: f64 = s.iter().zip(&base.shapes[r]).map(|(x, y)| x * y).sum();
                s.iter().map(|x| x * dot.signum()).collect::<Vec<f64>>()
            };
            ex.extend(m.d_shape[k].iter().map(|x| scale * x));
            f.extend(d(&align(&a.shapes[r]), &align(&b.shapes[r])));
        }
        exact[4].push(ex);
        fd[4].push(f);
        let parts =
            |s: &[Complex<f64>]| -> Vec<f64> { s.iter().flat_map(|z| [z.re, z.im]).collect() };
        exact[5].push(
            poles
                .iter()
                .flat_map(|s| [scale * s.d_pole[k].re, scale * s.d_pole[k].im])
                .collect(),
        );
        fd[5].push(d(&parts(&a.poles), &parts(&b.poles)));
    }
    let what = ["dq0/dp", "dλ/dp", "dω²/dp", "dζ/dp", "dφ/dp", "ds/dp"];
    let floors = [
        base.q.iter().fold(0.0_f64, |a, x| a.max(x.abs())),
        // A force scale for multipliers that are zero (a joint that carries no load): the
        // largest stiffness over a metre or radian.
        base.lambda.iter().fold(0.0_f64, |a, x| a.max(x.abs())) + lin.stiffness.amax(),
        base.omega2.iter().fold(0.0_f64, |a, x| a.max(x.abs())),
        1.0,
        1.0,
        base.poles.iter().fold(0.0_f64, |a, x| a.max(x.norm())),
    ];
    for i in 0..6 {
        compare(
            &format!("{}: {}", info.name, what[i]),
            &exact[i],
            &fd[i],
            &names,
            floors[i],
        );
    }

    // The bordered identity against the reduced problem with the basis' derivative.
    let (lin_r, sens_r) = sens.reduced(&lin).unwrap();
    assert!(lin_r.loops.is_none() && sens_r.loops.is_none());
    let reduced = sens_r.frequencies(&lin_r).unwrap();
    assert_eq!(reduced.len(), freqs.len());
    for (b, r) in freqs.iter().zip(&reduced) {
        assert_eq!(b.mode, r.mode);
        let big = b
            .d_omega_squared
            .iter()
            .fold(0.0_f64, |a, x| a.max(x.abs()));
        for (k, (x, y)) in b.d_omega_squared.iter().zip(&r.d_omega_squared).enumerate() {
            assert!(
                (x - y).abs() <= 1e-9 * big,
                "{} mode {}, {}: bordered {x:e}, reduced {y:e}",
                info.name,
                b.mode,
                names[k]
            );
        }
    }
    moving_joints
}

#[test]
fn four_bar_against_finite_differences() {
    // Every link length, the spring and gravity move the joint forces.
    assert_eq!(check(&four_bar::FourBar, &[]), 6);
}

#[test]
fn pendulum_loop_against_finite_differences() {
    // The pivot carries the weight `m g`: the lengths do not move it.
    assert_eq!(check(&pendulum_loop::PendulumLoop, &[]), 2);
}

#[test]
fn horst_link_bike_against_finite_differences() {
    assert!(check(&horst::HorstLink, &["th_tF"]) >= 10);
}

#[test]
fn slider_crank_against_finite_differences() {
    assert!(check(&slider_crank::SliderCrank, &[]) >= 3);
}

#[test]
fn bicycle_suspension_linkage_against_finite_differences() {
    assert!(check(&linkage::BicycleSuspensionLinkage, &["x_cf"]) >= 10);
}

/// A pendulum written as a loop has the frequency `ω² = m g l / (m (r_g² + l²))` of the compound
/// pendulum: its derivatives in closed form.
#[test]
fn pendulum_loop_frequency_in_closed_form() {
    let model = pendulum_loop::PendulumLoop;
    let p = model.params();
    let lin = linearization(&model, &p, &[]);
    let sens = sensitivities(&model, &p, &lin, &[]).unwrap();
    let f = sens.frequencies(&lin).unwrap();
    let f: Vec<_> = f.iter().filter(|f| !f.d_frequency_hz.is_empty()).collect();
    assert_eq!(f.len(), 1);
    let get = |n: &str| p.get(n).unwrap();
    let (r_g, l, g) = (get("r_g"), get("l"), get("g"));
    let j = r_g * r_g + l * l;
    let w2 = g * l / j;
    assert!((f[0].omega_squared - w2).abs() <= 1e-10 * w2);
    let want = [
        ("m", 0.0),
        ("r_g", -g * l * 2.0 * r_g / (j * j)),
        ("l", g / j - g * l * 2.0 * l / (j * j)),
        ("g", l / j),
    ];
    let names: Vec<&str> = model
        .info()
        .params
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    for (name, d) in want {
        let k = names.iter().position(|n| *n == name).unwrap();
        assert!(
            (f[0].d_omega_squared[k] - d).abs() <= 1e-9 * w2,
            "{name}: {} vs {d}",
            f[0].d_omega_squared[k]
        );
    }
}

/// Without the pin the bike rolls freely: the shift is undetermined and refused, naming the
/// rolling coordinates.
#[test]
fn a_free_rolling_direction_is_refused() {
    let model = horst::HorstLink;
    let p = model.params();
    let lin = linearization(&model, &p, &["th_tF"]);
    match sensitivities(&model, &p, &lin, &[]).unwrap_err() {
        AnalysisError::SingularStiffness { directions, .. } => {
            assert_eq!(directions.len(), 1);
            assert!(
                directions[0].iter().any(|(n, _)| n == "th_tF"),
                "{directions:?}"
            );
        }
        other => panic!("expected SingularStiffness, got {other:?}"),
    }
}

/// A static force that is no potential (a follower force on a double pendulum written as
/// loops, as in tests/loops_analyses.rs) makes `K = −∂Q/∂q + G` differ from `∂²V/∂q² + G`,
/// whose derivatives the model gives: refused with the mismatch said, not differentiated wrong.
#[test]
fn a_static_force_that_is_no_potential_is_refused() {
    let text = "model Follower \"a double pendulum of point masses on rods, pushed sideways\"\n\
        param m = 1 kg\nparam l = 1 m\nparam g = 9.81 m/s^2\nparam k = 5 N/m\n\
        coord x1 = 0 m\ncoord y1 = -1 m\ncoord x2 = 0 m\ncoord y2 = -2 m\ngravity g\n\
        body upper {\n  mass m\n  inertia 0 [kg*m^2]\n  pose free(x1, y1)\n  angle 0\n}\n\
        body lower {\n  mass m\n  inertia 0 [kg*m^2]\n  pose free(x2, y2)\n  angle 0\n}\n\
        constraint rod1 x1^2 + y1^2 = l^2\n\
        constraint rod2 (x2 - x1)^2 + (y2 - y1)^2 = l^2\n\
        generalized push on x2 -k * x1\n";
    let model =
        mbody_compiler::EvaluatedModel::compile(text).unwrap_or_else(|e| panic!("{:?}", e[0]));
    let p = model.params();
    let lin = linearization(&model, &p, &[]);
    assert!(lin.stiffness_mismatch > 1e-3);
    let err = sensitivities(&model, &p, &lin, &[]).unwrap_err();
    match &err {
        AnalysisError::InvalidOption { option, value, .. } => {
            assert_eq!(*option, "model");
            assert!(value.contains("not all potentials"), "{value}");
        }
        other => panic!("expected InvalidOption, got {other:?}"),
    }
}
