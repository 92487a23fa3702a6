//! The derivatives of the modal damping ratios (through Nelson's eigenvector derivatives), of
//! the mode shapes themselves, and of the exact damped poles' damping ratios and damped
//! frequencies, against central finite differences of the whole analysis (the equilibrium
//! solved again, the model linearized again and its modes found again at `p_k ± h`), on the
//! quarter car, the half car and the mud bike (its rolling direction pinned). Then the
//! first-order standard deviations of the quarter car's frequencies and damping ratios against a
//! seeded Monte Carlo run.
//!
//! As in `tests/sensitivity.rs`, each comparison is of `p_k dX/dp_k` with `h = 1e-5 |p_k|` (`h =
//! 1e-5` and `dX/dp_k` for a parameter at 0), to `1e-6` of the largest over the parameters:
//! the central difference's truncation error is `O(h²) ≈ 1e-10` relative and its rounding
//! `ε / 1e-5 ≈ 1e-11`; the shapes, solved to rounding by the eigensolver, carry a noise of
//! about `1e-13` per component, `1e-8` after the difference, so they are compared to `1e-6` of
//! the largest shape derivative over the parameters and components of the mode.

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::sensitivity::sensitivities;
use mbody::core::uncertainty::first_order;
use mbody::core::{
    Complex, EquilibriumOptions, Linearization, ModeKind, Model, Parameters, damped_modes,
    find_equilibrium, undamped_modes,
};

mod mudbike {
    mbody::model!("models/mudbike.mbd");
}
mod quarter_car {
    mbody::model!("models/quarter_car.mbd");
}
mod half_car {
    mbody::model!("models/half_car.mbd");
}

/// What one analysis gives: the elastic modes' `ζ` and mass-normalized shapes, and the poles
/// with `Im s ≥ 0` (oscillatory ascending, then real).
struct Analysis {
    zeta: Vec<f64>,
    omega: Vec<f64>,
    shapes: Vec<Vec<f64>>,
    poles: Vec<Complex<f64>>,
}

fn linearization<M: Model>(model: &M, p: &M::Params, pins: &[&str]) -> Linearization {
    let mut opts = EquilibriumOptions::default();
    for pin in pins {
        opts = opts.pin(pin);
    }
    let eq = find_equilibrium(model, p, &opts).expect("equilibrium");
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
        zeta: elastic.iter().map(|m| m.damping_ratio.unwrap()).collect(),
        omega: elastic.iter().map(|m| m.omega).collect(),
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
/// quantity `i`.
fn compare(what: &str, exact: &[Vec<f64>], fd: &[Vec<f64>], names: &[String]) {
    let quantities = exact.first().map_or(0, Vec::len);
    for i in 0..quantities {
        let scale = exact
            .iter()
            .chain(fd)
            .map(|d| d[i].abs())
            .fold(0.0, f64::max);
        for (k, (e, f)) in exact.iter().zip(fd).enumerate() {
            assert!(
                (e[i] - f[i]).abs() <= 1e-6 * scale,
                "{what} {i}, parameter {}: exact {:e}, finite differences {:e} (scale {scale:e})",
                names[k],
                e[i],
                f[i]
            );
        }
    }
}

fn check<M: ParameterDerivatives>(model: &M, pins: &[&str]) {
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
    let modal = sens.modal_damping(&lin).unwrap();
    assert_eq!(modal.len(), base.zeta.len(), "{}", info.name);
    assert!(modal.iter().all(|m| !m.repeated));
    for (m, z) in modal.iter().zip(&base.zeta) {
        assert_eq!(m.damping_ratio, *z);
    }
    let poles = sens.poles(&lin).unwrap();
    assert_eq!(poles.len(), base.poles.len());

    let (mut z_exact, mut z_fd) = (Vec::new(), Vec::new());
    let (mut x_exact, mut x_fd) = (Vec::new(), Vec::new());
    let (mut d_exact, mut d_fd) = (Vec::new(), Vec::new());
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
        let d = |x: f64, y: f64| scale * (x - y) / (2.0 * h);
        z_exact.push(modal.iter().map(|m| scale * m.d_damping_ratio[k]).collect());
        z_fd.push(a.zeta.iter().zip(&b.zeta).map(|(x, y)| d(*x, *y)).collect());
        // The shapes: every component of every mode, the perturbed ones with the base's signs.
        let mut ex = Vec::new();
        let mut fd = Vec::new();
        for (r, m) in modal.iter().enumerate() {
            let align = |s: &[f64]| {
                let dot: f64 = s.iter().zip(&base.shapes[r]).map(|(x, y)| x * y).sum();
                s.iter().map(|x| x * dot.signum()).collect::<Vec<f64>>()
            };
            let (sa, sb) = (align(&a.shapes[r]), align(&b.shapes[r]));
            ex.extend(m.d_shape[k].iter().map(|x| scale * x));
            fd.extend(sa.iter().zip(&sb).map(|(x, y)| d(*x, *y)));
        }
        x_exact.push(ex);
        x_fd.push(fd);
        // The damped poles' ζ and f_d, paired with the nearest pole of each perturbed run.
        let near = |list: &[Complex<f64>], s: Complex<f64>| {
            *list
                .iter()
                .min_by(|x, y| (**x - s).norm().total_cmp(&(**y - s).norm()))
                .unwrap()
        };
        let (mut ex, mut fd) = (Vec::new(), Vec::new());
        for ps in poles.iter().filter(|ps| ps.pole.im > 0.0) {
            let s = ps.pole;
            let (sa, sb) = (near(&a.poles, s), near(&b.poles, s));
            let zeta = |s: Complex<f64>| -s.re / s.norm();
            let fd_hz = |s: Complex<f64>| s.im / std::f64::consts::TAU;
            ex.extend([
                scale * ps.d_damping_ratio()[k],
                scale * ps.d_damped_frequency_hz()[k],
            ]);
            fd.extend([d(zeta(sa), zeta(sb)), d(fd_hz(sa), fd_hz(sb))]);
        }
        d_exact.push(ex);
        d_fd.push(fd);
    }
    let model_name = &info.name;
    compare(
        &format!("{model_name}: modal ζ of elastic mode"),
        &z_exact,
        &z_fd,
        &names,
    );
    // The shapes per mode: one scale for all components of a mode.
    let n = info.dof();
    for r in 0..modal.len() {
        let pick = |all: &[Vec<f64>]| -> Vec<Vec<f64>> {
            all.iter().map(|v| v[r * n..(r + 1) * n].to_vec()).collect()
        };
        let (e, f) = (pick(&x_exact), pick(&x_fd));
        let scale = e
            .iter()
            .chain(&f)
            .flatten()
            .fold(0.0f64, |a, b| a.max(b.abs()));
        for (k, (ek, fk)) in e.iter().zip(&f).enumerate() {
            for (i, (x, y)) in ek.iter().zip(fk).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-6 * scale,
                    "{model_name}: shape {r}[{i}], parameter {}: exact {x:e}, finite \
                     differences {y:e} (scale {scale:e})",
                    names[k]
                );
            }
        }
    }
    compare(
        &format!("{model_name}: damped pole (ζ, f_d)"),
        &d_exact,
        &d_fd,
        &names,
    );
    // Something moves: each modal damping ratio depends on some parameter.
    for (i, z) in base.zeta.iter().enumerate() {
        assert!(z_exact.iter().any(|d| d[i].abs() > 1e-3 * z));
    }
}

#[test]
fn quarter_car() {
    check(&quarter_car::QuarterCar, &[]);
}

#[test]
fn half_car() {
    check(&half_car::HalfCar, &[]);
}

#[test]
fn mudbike() {
    check(&mudbike::MudBike, &["th_tF"]);
}

/// A seeded normal sample: SplitMix64 and the Box–Muller transform.
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn sample(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The quarter car's masses, stiffnesses and dampers each with a standard deviation of 1 % of
/// its value: the first-order σ of both natural frequencies and both modal damping ratios
/// against the sample standard deviation of `N = 4000` seeded Monte Carlo cases. The sample
/// standard deviation of `N` normal values has a relative standard error of `1/√(2(N − 1))`,
/// 1.1 %; the results are not linear in the parameters, which changes σ by a relative `O(σ_p²)`,
/// about `1e-4`. They must agree to 4 standard errors, 4.5 %.
#[test]
fn first_order_deviations_match_a_monte_carlo_run() {
    let model = quarter_car::QuarterCar;
    let p = model.params();
    let names: Vec<String> = model.info().params.iter().map(|s| s.name.clone()).collect();
    let uncertain = ["m_s", "m_u", "k_s", "c_s", "k_t", "c_t"];
    let sigmas: Vec<f64> = names
        .iter()
        .map(|n| {
            if uncertain.contains(&n.as_str()) {
                0.01 * p.get(n).unwrap()
            } else {
                0.0
            }
        })
        .collect();
    let lin = linearization(&model, &p, &[]);
    let sens = sensitivities(&model, &p, &lin, &[]).unwrap();
    let freqs = sens.frequencies(&lin).unwrap();
    let modal = sens.modal_damping(&lin).unwrap();
    let base = analyse(&model, &p, &[]);
    // Results: ω₁, ω₂, ζ₁, ζ₂.
    let mut predicted = Vec::new();
    for (f, w) in freqs.iter().zip(&base.omega) {
        let d: Vec<f64> = f.d_omega_squared.iter().map(|x| x / (2.0 * w)).collect();
        predicted.push(first_order(&d, &sigmas).unwrap().sigma);
    }
    for m in &modal {
        predicted.push(first_order(&m.d_damping_ratio, &sigmas).unwrap().sigma);
    }
    assert_eq!(predicted.len(), 4);

    let count = 4000;
    let mut rng = Normal(20_261_215);
    let mut samples: Vec<Vec<f64>> = (0..4).map(|_| Vec::with_capacity(count)).collect();
    for _ in 0..count {
        let mut q = p.clone();
        for (n, s) in names.iter().zip(&sigmas) {
            if *s > 0.0 {
                q.set(n, p.get(n).unwrap() + s * rng.sample()).unwrap();
            }
        }
        let a = analyse(&model, &q, &[]);
        for (i, x) in a.omega.iter().chain(&a.zeta).enumerate() {
            samples[i].push(*x);
        }
    }
    let standard_error = 1.0 / (2.0 * (count as f64 - 1.0)).sqrt();
    for (i, (s, want)) in samples.iter().zip(&predicted).enumerate() {
        let mean = s.iter().sum::<f64>() / count as f64;
        let var = s.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (count as f64 - 1.0);
        let sd = var.sqrt();
        assert!(
            (sd - want).abs() <= 4.0 * standard_error * want,
            "result {i}: Monte Carlo σ {sd:e}, first order {want:e}"
        );
        assert!(*want > 0.0);
    }
}
