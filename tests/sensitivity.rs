//! Exact sensitivities (`mbody::core::sensitivity`) against central finite differences of the
//! whole analysis: for each parameter `p_k`, the equilibrium is solved again and the model
//! linearized again at `p_k ± h`, and the equilibrium, the undamped natural frequencies and the
//! damped poles differenced. On the mud bike (with its rolling direction pinned), the quarter car
//! and the half car.
//!
//! Each comparison is of the logarithmic sensitivity `p_k dX/dp_k` (a change of `X` per relative
//! change of `p_k`), to `1e-6` of the largest over the parameters: with `h = 1e-5 |p_k|` the
//! central difference's truncation error is `O(h²) ≈ 1e-10` relative, and its rounding error
//! `ε |X| / (h / |p_k|) ≈ 1e-11` relative to `X`, both well inside. A parameter whose value is
//! 0 gets `h = 1e-5` in its own unit and the comparison `1 · dX/dp_k`.

use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::sensitivity::{Sensitivities, sensitivities};
use mbody::core::{
    Complex, EquilibriumOptions, Linearization, ModeKind, Model, Parameters, damped_modes,
    find_equilibrium, undamped_modes,
};

/// The equilibrium is solved to a residual of `1e-10` N (the default), so a coordinate with a
/// stiffness of `1e3` or more is found to `1e-13` m or rad, and its central difference over
/// `2h = 2e-5 |p_k|` carries `p_k` times a noise of `1e-13 / 2e-5 |p_k|`, `5e-9`: a
/// coordinate that does not move is compared to `1e-6 x 1e-2 = 1e-8`, twice that noise.
const EQ_FLOOR: f64 = 1e-2;

mod mudbike {
    mbody::model!("models/mudbike.mbd");
}
mod quarter_car {
    mbody::model!("models/quarter_car.mbd");
}
mod half_car {
    mbody::model!("models/half_car.mbd");
}

/// What one analysis gives: the equilibrium, the elastic `ω` (rad/s) and the poles with
/// `Im s ≥ 0` (oscillatory ascending, then real).
struct Analysis {
    q0: Vec<f64>,
    omega: Vec<f64>,
    poles: Vec<Complex<f64>>,
}

fn analyse<M: Model>(model: &M, p: &M::Params, pins: &[&str]) -> (Linearization, Analysis) {
    let mut opts = EquilibriumOptions::default();
    for pin in pins {
        opts = opts.pin(pin);
    }
    let eq = find_equilibrium(model, p, &opts).expect("equilibrium");
    let lin = Linearization::at_equilibrium(model, p, &eq).expect("linearization");
    let modes = undamped_modes(&lin).unwrap();
    let omega = modes
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Elastic)
        .map(|m| m.omega)
        .collect();
    let dm = damped_modes(&lin).unwrap();
    let poles = dm
        .oscillatory
        .iter()
        .map(|p| p.eigenvalue)
        .chain(dm.overdamped.iter().map(|&r| Complex::new(r, 0.0)))
        .collect();
    let q0 = eq.q.clone();
    (lin, Analysis { q0, omega, poles })
}

/// `scale_k dX/dp_k` (`exact[k]`, one entry per quantity `X`) against the central differences
/// `fd[k]`, to `1e-6` of the largest over the parameters or of `floor`, the noise of the
/// differenced quantity.
fn compare(what: &str, exact: &[Vec<f64>], fd: &[Vec<f64>], names: &[String], floor: f64) {
    let quantities = exact.first().map_or(0, Vec::len);
    for i in 0..quantities {
        let scale = exact
            .iter()
            .chain(fd)
            .map(|d| d[i].abs())
            .fold(floor, f64::max);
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
    let (lin, base) = analyse(model, &p, pins);
    let pinned: Vec<usize> = pins
        .iter()
        .map(|n| info.coordinate_index(n).unwrap())
        .collect();
    let sens: Sensitivities = sensitivities(model, &p, &lin, &pinned).unwrap();
    let freqs = sens.frequencies(&lin).unwrap();
    let elastic: Vec<_> = freqs
        .iter()
        .filter(|f| f.omega_squared > 0.0 && !f.repeated)
        .collect();
    assert_eq!(elastic.len(), base.omega.len(), "{}", info.name);
    let poles = sens.poles(&lin).unwrap();
    assert_eq!(poles.len(), base.poles.len());
    assert!(poles.iter().all(|p| !p.repeated));

    let (mut eq_exact, mut eq_fd) = (Vec::new(), Vec::new());
    let (mut w_exact, mut w_fd) = (Vec::new(), Vec::new());
    let (mut s_exact, mut s_fd) = (Vec::new(), Vec::new());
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
            analyse(model, &q, pins).1
        };
        let (a, b) = (run(v + h), run(v - h));
        let d = |x: f64, y: f64| scale * (x - y) / (2.0 * h);
        eq_exact.push(
            sens.equilibrium
                .column(k)
                .iter()
                .map(|x| scale * x)
                .collect(),
        );
        eq_fd.push(a.q0.iter().zip(&b.q0).map(|(x, y)| d(*x, *y)).collect());
        w_exact.push(
            elastic
                .iter()
                .zip(&base.omega)
                .map(|(f, w)| scale * f.d_omega_squared[k] / (2.0 * w))
                .collect(),
        );
        w_fd.push(
            a.omega
                .iter()
                .zip(&b.omega)
                .map(|(x, y)| d(*x, *y))
                .collect(),
        );
        // The poles, paired with the nearest of each perturbed run; re and im side by side.
        let near = |list: &[Complex<f64>], s: Complex<f64>| {
            *list
                .iter()
                .min_by(|x, y| (**x - s).norm().total_cmp(&(**y - s).norm()))
                .unwrap()
        };
        let mut ex = Vec::new();
        let mut fd = Vec::new();
        for (ps, &s) in poles.iter().zip(&base.poles) {
            assert!((ps.pole - s).norm() <= 1e-12 * s.norm());
            let (sa, sb) = (near(&a.poles, s), near(&b.poles, s));
            ex.extend([scale * ps.d_pole[k].re, scale * ps.d_pole[k].im]);
            fd.extend([d(sa.re, sb.re), d(sa.im, sb.im)]);
        }
        s_exact.push(ex);
        s_fd.push(fd);
    }
    let model_name = &info.name;
    compare(
        &format!("{model_name}: equilibrium coordinate"),
        &eq_exact,
        &eq_fd,
        &names,
        EQ_FLOOR,
    );
    compare(
        &format!("{model_name}: ω of elastic mode"),
        &w_exact,
        &w_fd,
        &names,
        0.0,
    );
    compare(
        &format!("{model_name}: damped pole (re, im)"),
        &s_exact,
        &s_fd,
        &names,
        0.0,
    );
    // Something moves: each frequency depends on some parameter.
    for i in 0..base.omega.len() {
        assert!(
            w_exact
                .iter()
                .any(|d: &Vec<f64>| d[i].abs() > 1e-3 * base.omega[i])
        );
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

/// The quarter car's `dω²/dk_s` and `dω²/dm_s` against implicit differentiation of its
/// characteristic polynomial `F(λ) = det(K − λ M)`, `dλ/dp = −F_p / F_λ`, an independent route
/// (no eigenvectors).
#[test]
fn quarter_car_frequencies_match_the_characteristic_polynomial() {
    let model = quarter_car::QuarterCar;
    let p = model.params();
    let (lin, base) = analyse(&model, &p, &[]);
    let sens = sensitivities(&model, &p, &lin, &[]).unwrap();
    let freqs = sens.frequencies(&lin).unwrap();
    // det(K − λ M) = 0 for 2 x 2 diagonal M = diag(m_s, m_u) and K = [[k, −k], [−k, k + k_t]]:
    // F(λ) = (k − λ m_s)(k + k_t − λ m_u) − k². dλ/dk_s = −F_k / F_λ.
    let (ms, mu, ks, kt) = (p.m_s, p.m_u, p.k_s, p.k_t);
    let names = &sens.params;
    let idx = |n: &str| names.iter().position(|m| m == n).unwrap();
    for (f, w) in freqs
        .iter()
        .filter(|f| f.omega_squared > 0.0)
        .zip(&base.omega)
    {
        let l = w * w;
        let f_l = -ms * (ks + kt - l * mu) - mu * (ks - l * ms);
        let f_k = (ks + kt - l * mu) + (ks - l * ms) - 2.0 * ks;
        let f_ms = -l * (ks + kt - l * mu);
        let want_k = -f_k / f_l;
        let want_ms = -f_ms / f_l;
        let got_k = f.d_omega_squared[idx("k_s")];
        let got_ms = f.d_omega_squared[idx("m_s")];
        assert!(
            (got_k - want_k).abs() <= 1e-9 * want_k.abs(),
            "{got_k} {want_k}"
        );
        assert!(
            (got_ms - want_ms).abs() <= 1e-9 * want_ms.abs(),
            "{got_ms} {want_ms}"
        );
    }
}
