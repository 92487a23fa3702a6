//! Fitted tables (`table T [..] -> [..] fit K { .. }`): the monotone least-squares spline of
//! noisy measurements, through compiled models, against things derived here: the closed form
//! of the cubic the points sample (which the fit must reproduce), Gauss–Legendre quadrature of
//! the model's own force (the potential), central differences of the force (the stiffness) and
//! of the stiffness (its rate, continuous across the knots: the spline is C²), monotonicity on
//! a dense grid, and the natural frequencies of a quarter car on the fitted spring, which do
//! not follow the noise where those on the interpolated spring do.

mod common;

use common::Rng;
use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::{
    EquilibriumOptions, Linearization, Model, State, find_equilibrium, undamped_modes,
};
use mbody_compiler::EvaluatedModel;

/// The elastomer the points sample: `F(δ) = k δ + k₃ δ³` (N, δ in m), progressive.
const K1: f64 = 20e3;
const K3: f64 = 2e7;

fn truth(d: f64) -> f64 {
    K1 * d + K3 * d.powi(3)
}

fn truth_slope(d: f64) -> f64 {
    K1 + 3.0 * K3 * d * d
}

fn truth_integral(d: f64) -> f64 {
    K1 * d * d / 2.0 + K3 * d.powi(4) / 4.0
}

/// The deflections of the measurement: every millimetre from −60 to 10 mm.
fn deflections() -> Vec<f64> {
    (-60..=10).map(|i| f64::from(i) * 1e-3).collect()
}

/// The points, in mm and N, with uniform noise of amplitude `noise` N (standard deviation
/// `noise/√3`) from the generator seeded `seed`.
fn points(noise: f64, seed: u64) -> Vec<(f64, f64)> {
    let mut rng = Rng(seed);
    deflections()
        .into_iter()
        .map(|d| (d * 1e3, truth(d) + noise * rng.next()))
        .collect()
}

fn table_text(p: &[(f64, f64)], fit: Option<usize>) -> String {
    let body: Vec<String> = p.iter().map(|(x, y)| format!("{x} {y}")).collect();
    let fit = fit.map_or(String::new(), |k| format!("fit {k} "));
    format!(
        "table elastomer [mm] -> [N] \"measured\" {fit}{{ {} }}",
        body.join(", ")
    )
}

/// A mass on the table's spring `on x`: `V(x) = ∫₀^x T`, `Q = −T(x)`, `K = T'(x)`.
fn oscillator(table: &str) -> EvaluatedModel {
    let text = format!(
        "model Osc \"a mass on a fitted spring\"
param m = 2 kg
coord x = 0 m
{table}
body b {{ mass m  inertia 1 [kg*m^2]  pose free(0 * x, x)  angle 0 }}
spring s on x table elastomer
"
    );
    EvaluatedModel::compile(&text).unwrap_or_else(|e| panic!("{}", e[0].render("osc", &text)))
}

/// The quarter car of `tests/models/elastomer_car.mbd` with a linear damper, on `table`.
fn quarter_car(table: &str) -> EvaluatedModel {
    let text = format!(
        "model Car \"quarter car on a fitted elastomer\"
param m_s = 300 kg
param m_u = 40 kg
param k_t = 200e3 N/m
param c_s = 1.5e3 N*s/m
param L_s = 0.3 m
param r = 0.3 m
param g = 9.81 m/s^2
coord z_s = 0.55 m
coord z_u = 0.28 m
input road m
gravity g
{table}
body chassis {{ mass m_s  inertia m_s * r^2  pose free(0, z_s)  angle 0 }}
body wheel {{ mass m_u  inertia m_u * r^2  pose free(0, z_u)  angle 0 }}
spring suspension on z_s - z_u table elastomer rest L_s
damper shock on z_s - z_u c c_s
contact tire deflection r + road - z_u force k_t * defl energy k_t * defl^2 / 2
"
    );
    EvaluatedModel::compile(&text).unwrap_or_else(|e| panic!("{}", e[0].render("car", &text)))
}

/// `[V, T, K, ∂K/∂x]` of the oscillator at `x`.
fn at<M: ParameterDerivatives>(m: &M, x: f64) -> [f64; 4] {
    let p = m.params();
    let mut s = m.scratch();
    let (q, one) = ([x], [1.0]);
    let c = State::configuration(&q);
    let v = m.potential_energy(&p, &c, &mut s).unwrap();
    let (mut f, mut k, mut dk) = ([0.0], [0.0], [0.0]);
    m.static_forces(&p, &c, &mut s, &mut f).unwrap();
    m.stiffness(&p, &c, &mut s, &mut k).unwrap();
    let along = State::new(0.0, &q, &one, &[], &[]);
    m.stiffness_rate(&p, &along, &mut s, &mut dk).unwrap();
    [v, -f[0], k[0], dk[0]]
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs())),
        "{what}: {a:e} against {b:e}"
    );
}

/// A grid over the measured range and 20 % beyond each end.
fn grid(n: usize) -> Vec<f64> {
    (0..=n)
        .map(|i| -0.074 + 0.098 * i as f64 / n as f64)
        .collect()
}

/// The cubic the points sample lies inside the fit's monotone set at 6 knots, so the fit of
/// noise-free points is that cubic: force, stiffness, its rate and potential to rounding inside
/// the range; beyond it, the straight line with the end slope.
#[test]
fn a_fit_of_exact_points_reproduces_the_cubic() {
    let m = oscillator(&table_text(&points(0.0, 1), Some(6)));
    for x in grid(97) {
        let [v, t, k, dk] = at(&m, x);
        let what = format!("at x = {x}");
        let (lo, hi) = (-0.06, 0.01);
        let end = x.clamp(lo, hi);
        let (f, s) = (truth(end) + truth_slope(end) * (x - end), truth_slope(end));
        close(t, f, 1e-9, &format!("{what}: force"));
        close(k, s, 1e-9, &format!("{what}: stiffness"));
        let curvature = if x > lo && x < hi { 6.0 * K3 * x } else { 0.0 };
        close(dk, curvature, 1e-8, &format!("{what}: ∂K/∂x"));
        let v_end = truth_integral(end) + truth(end) * (x - end) + s * (x - end).powi(2) / 2.0;
        close(v, v_end, 1e-9, &format!("{what}: potential"));
    }
}

/// Noisy monotone points: their interpolant is not monotone, the fit is (its values rise on a
/// dense grid and its stiffness is nowhere negative), and it lies closer to the curve the
/// points sample than the noise does.
#[test]
fn the_fit_of_noisy_monotone_points_is_monotone_and_near_the_truth() {
    let noisy = points(100.0, 7);
    let interpolated = oscillator(&table_text(&noisy, None));
    let fitted = oscillator(&table_text(&noisy, Some(6)));
    let xs = grid(2000);
    let falls = xs
        .windows(2)
        .filter(|w| at(&interpolated, w[1])[1] < at(&interpolated, w[0])[1])
        .count();
    assert!(falls > 0, "the noisy points' interpolant is monotone");
    let mut prev = f64::NEG_INFINITY;
    for &x in &xs {
        let [_, t, k, _] = at(&fitted, x);
        assert!(t >= prev, "the fit falls at x = {x}: {t} after {prev}");
        assert!(k >= 0.0, "negative stiffness {k} at x = {x}");
        prev = t;
    }
    let inside: Vec<f64> = deflections();
    let rms = |f: &dyn Fn(f64) -> f64| {
        (inside.iter().map(|&d| f(d).powi(2)).sum::<f64>() / inside.len() as f64).sqrt()
    };
    let noise = rms(&|d| {
        let i = inside.iter().position(|&e| e == d).unwrap();
        noisy[i].1 - truth(d)
    });
    let error = rms(&|d| at(&fitted, d)[1] - truth(d));
    assert!(
        error < 0.5 * noise,
        "fit error {error} N RMS against noise {noise} N RMS"
    );
}

/// Five-point Gauss–Legendre on each of `n` equal pieces of `[a, b]`.
fn gauss(a: f64, b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let nodes = [
        (0.0, 128.0 / 225.0),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    let h = (b - a) / n as f64;
    let mut sum = 0.0;
    for i in 0..n {
        let c = a + h * (i as f64 + 0.5);
        for (z, w) in nodes {
            sum += w * h / 2.0 * f(c + h / 2.0 * z);
        }
    }
    sum
}

/// The fitted law's potential is the integral of its force (quadrature of the model's force,
/// exact for the cubic pieces once the pieces are cut at the knots: 70 pieces of 1 mm land on
/// the six knots 14 mm apart), its stiffness the force's derivative and the stiffness' rate
/// the stiffness' derivative (central differences); the rate has no jump at the knots (C²).
#[test]
fn the_fitted_laws_potential_and_derivatives_are_its_own() {
    let noisy = points(100.0, 11);
    let m = oscillator(&table_text(&noisy, Some(6)));
    for x in [
        -0.074, -0.06, -0.046, -0.03, -0.011, 0.0, 0.004, 0.01, 0.024,
    ] {
        let v = at(&m, x)[0];
        let pieces = (x.abs() / 1e-3).round().max(1.0) as usize * 4;
        let q = gauss(0.0, x, pieces, |y| at(&m, y)[1]);
        close(v, q, 1e-12, &format!("potential at {x}"));
    }
    let h = 1e-6;
    for x in [-0.0713, -0.052, -0.0391, -0.02, -0.0043, 0.0077, 0.019] {
        let [_, _, k, dk] = at(&m, x);
        let fd = (at(&m, x + h)[1] - at(&m, x - h)[1]) / (2.0 * h);
        close(k, fd, 1e-7, &format!("stiffness at {x}"));
        let fd = (at(&m, x + h)[2] - at(&m, x - h)[2]) / (2.0 * h);
        close(dk, fd, 1e-6, &format!("∂K/∂x at {x}"));
    }
    // The inner knots, 14 mm apart from −60 mm: ∂K/∂x on either side agrees to the change over
    // 1e-9 m, which a jump of T'' would exceed by orders.
    for knot in [-0.046, -0.032, -0.018, -0.004] {
        let (l, r) = (at(&m, knot - 1e-9)[3], at(&m, knot + 1e-9)[3]);
        let scale = at(&m, -0.06 + 1e-9)[3]
            .abs()
            .max(at(&m, 0.01 - 1e-9)[3].abs());
        assert!(
            (l - r).abs() < 1e-6 * scale,
            "T'' jumps at {knot}: {l} | {r}"
        );
    }
}

/// The quarter car's natural frequencies: on the fit of noisy points within 1 % of those on
/// the fit of the noise-free points (which is the cubic itself), for two realizations of the
/// noise; on the interpolant of the noisy points the body mode moves further than that.
#[test]
fn frequencies_on_the_fitted_law_do_not_follow_the_noise() {
    let freqs = |table: String| {
        let car = quarter_car(&table);
        let p = car.params();
        let eq = find_equilibrium(&car, &p, &EquilibriumOptions::default()).unwrap();
        let lin = Linearization::at_equilibrium(&car, &p, &eq).unwrap();
        let mut f = undamped_modes(&lin).unwrap().frequencies_hz();
        f.sort_by(f64::total_cmp);
        (f, eq.q[0] - eq.q[1] - 0.3)
    };
    let (clean, sag) = freqs(table_text(&points(0.0, 1), Some(6)));
    assert!((-0.06..0.0).contains(&sag), "equilibrium deflection {sag}");
    // The body mode against the cubic's stiffness in series with the tire's, from the masses.
    let ks = truth_slope(sag);
    let series = ks * 200e3 / (ks + 200e3);
    let rough = (series / 300.0).sqrt() / std::f64::consts::TAU;
    assert!(
        (clean[0] / rough - 1.0).abs() < 0.05,
        "{clean:?} against {rough}"
    );
    let mut moved = 0.0_f64;
    for seed in [3, 5] {
        let noisy = points(100.0, seed);
        let (fit, _) = freqs(table_text(&noisy, Some(6)));
        for (a, b) in fit.iter().zip(&clean) {
            assert!(
                (a / b - 1.0).abs() < 0.01,
                "seed {seed}: {fit:?} against {clean:?}"
            );
        }
        let (interp, _) = freqs(table_text(&noisy, None));
        moved = moved.max((interp[0] / clean[0] - 1.0).abs());
    }
    assert!(
        moved > 0.01,
        "the interpolant's body mode moved only {moved}"
    );
}

/// The model's force at equilibrium is the fit's, so the equilibrium and the stiffness the
/// linearization uses are read from one curve: `K = T'(δ)` at the equilibrium deflection.
#[test]
fn the_linearization_uses_the_fits_slope() {
    let noisy = points(100.0, 3);
    let table = table_text(&noisy, Some(6));
    let car = quarter_car(&table);
    let osc = oscillator(&table);
    let p = car.params();
    let eq = find_equilibrium(&car, &p, &EquilibriumOptions::default()).unwrap();
    let sag = eq.q[0] - eq.q[1] - 0.3;
    let [_, force, k, _] = at(&osc, sag);
    close(-force, 300.0 * 9.81, 1e-9, "the spring carries the body");
    let lin = Linearization::at_equilibrium(&car, &p, &eq).unwrap();
    close(lin.stiffness[(0, 0)], k, 1e-9, "K_ss");
    close(lin.stiffness[(0, 1)], -k, 1e-9, "K_su");
}
