//! Tabulated force laws (`table` declarations) through compiled models, against independent
//! derivations written here: a Fritsch–Butland monotone Hermite interpolant in the Hermite
//! basis (the harmonic-mean form of Fritsch–Carlson, SciPy's `pchip`, with its end rule), its
//! integral by Gauss–Legendre quadrature, central differences of the model's own functions, the
//! linear laws a straight-line table must reproduce, and the evaluated model (instruction tapes)
//! against the generated code.

mod common;

use common::{Rng, jacobian_error};
use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::{
    EquilibriumOptions, Linearization, Model, Parameters, State, find_equilibrium, undamped_modes,
};
use mbody_compiler::{EvaluatedModel, Function};

mod curve {
    mbody::model!(
        "model Curve \"a mass on a tabulated spring\"
param m = 2 kg
coord x = 0 m
table t [mm] -> [kN] { -30 -2.0, -10 -0.5, 0 0, 4 0.09, 20 0.9, 50 1.5 }
body b { mass m  inertia 1 [kg*m^2]  pose free(0 * x, x)  angle 0 }
spring s on x table t
"
    );
}

mod bumpy {
    mbody::model!(
        "model Bumpy \"a mass on a tabulated spring whose data are not monotone\"
param m = 2 kg
coord x = 0 m
table t [m] -> [N] { 0 0, 0.01 300, 0.025 250, 0.03 260, 0.06 -100, 0.07 400 }
body b { mass m  inertia 1 [kg*m^2]  pose free(0 * x, x)  angle 0 }
spring s on x table t rest -0.02 [m]
"
    );
}

/// The quarter car, with linear laws and with tables of the same straight lines.
const QUARTER: &str = "model NAME \"quarter car\"
param m_s = 300 kg
param m_u = 40 kg
param k_s = 20e3 N/m
param c_s = 1.5e3 N*s/m
param k_t = 200e3 N/m
param L_s = 0.3 m
param r = 0.3 m
param g = 9.81 m/s^2
coord z_s = 0.6 m
coord z_u = 0.3 m
input road m
gravity g
table spring_line [m] -> [N] { -0.12 -2400, -0.07 -1400, -0.03 -600, 0 0, 0.05 1000 }
table damper_line [m/s] -> [N] { -1 -1500, -0.25 -375, 0.1 150, 0.6 900 }
body chassis { mass m_s  inertia m_s * r^2  pose free(0, z_s)  angle 0 }
body wheel { mass m_u  inertia m_u * r^2  pose free(0, z_u)  angle 0 }
SPRING
DAMPER
contact tire deflection r + road - z_u force k_t * defl energy k_t * defl^2 / 2
";

mod linear_laws {
    mbody::model!(
        "model LinearCar \"quarter car\"
param m_s = 300 kg
param m_u = 40 kg
param k_s = 20e3 N/m
param c_s = 1.5e3 N*s/m
param k_t = 200e3 N/m
param L_s = 0.3 m
param r = 0.3 m
param g = 9.81 m/s^2
coord z_s = 0.6 m
coord z_u = 0.3 m
input road m
gravity g
body chassis { mass m_s  inertia m_s * r^2  pose free(0, z_s)  angle 0 }
body wheel { mass m_u  inertia m_u * r^2  pose free(0, z_u)  angle 0 }
spring suspension on z_s - z_u k k_s rest L_s
damper shock on z_s - z_u c c_s
contact tire deflection r + road - z_u force k_t * defl energy k_t * defl^2 / 2
"
    );
}

mod elastomer {
    mbody::model!("tests/models/elastomer_car.mbd");
}

/// The points of `Curve`'s table, SI.
const CURVE: [(f64, f64); 6] = [
    (-0.03, -2000.0),
    (-0.01, -500.0),
    (0.0, 0.0),
    (0.004, 90.0),
    (0.02, 900.0),
    (0.05, 1500.0),
];

const BUMPY: [(f64, f64); 6] = [
    (0.0, 0.0),
    (0.01, 300.0),
    (0.025, 250.0),
    (0.03, 260.0),
    (0.06, -100.0),
    (0.07, 400.0),
];

/// Fritsch–Butland slopes: the weighted harmonic mean of the neighbouring secants inside (0 at a
/// change of sign), the shape-preserving three-point formula at the ends.
fn slopes(p: &[(f64, f64)]) -> Vec<f64> {
    let n = p.len();
    let h = |i: usize| p[i + 1].0 - p[i].0;
    let secant = |i: usize| (p[i + 1].1 - p[i].1) / h(i);
    let mut d = vec![0.0; n];
    for (i, di) in d.iter_mut().enumerate().take(n - 1).skip(1) {
        let (a, b) = (secant(i - 1), secant(i));
        if a.signum() == b.signum() && a != 0.0 && b != 0.0 {
            let (w1, w2) = (2.0 * h(i) + h(i - 1), h(i) + 2.0 * h(i - 1));
            *di = (w1 + w2) / (w1 / a + w2 / b);
        }
    }
    let end = |h0: f64, h1: f64, m0: f64, m1: f64| {
        let e = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
        if e.signum() != m0.signum() {
            0.0
        } else if m0.signum() != m1.signum() && e.abs() > 3.0 * m0.abs() {
            3.0 * m0
        } else {
            e
        }
    };
    d[0] = end(h(0), h(1), secant(0), secant(1));
    d[n - 1] = end(h(n - 2), h(n - 3), secant(n - 2), secant(n - 3));
    d
}

/// The slopes of a rate table (a damper's): at a point at `v = 0`, the mean of the secants on
/// either side, the harmonic-balance equivalent of the two-slope law, in place of
/// Fritsch–Butland's harmonic mean (the secants here have one sign and differ by less than 5×,
/// so the mean needs no limit).
fn rate_slopes(p: &[(f64, f64)]) -> Vec<f64> {
    let mut d = slopes(p);
    let i = p.iter().position(|q| q.0 == 0.0).expect("a point at 0");
    let secant = |i: usize| (p[i + 1].1 - p[i].1) / (p[i + 1].0 - p[i].0);
    let (a, b) = (secant(i - 1), secant(i));
    assert!(a > 0.0 && b > 0.0 && a.max(b) < 5.0 * a.min(b));
    d[i] = (a + b) / 2.0;
    d
}

/// `T(x)`, `T'(x)`, `T''(x)` of the Hermite interpolant in the Hermite basis, extended linearly
/// with the end slopes.
fn hermite(p: &[(f64, f64)], x: f64) -> [f64; 3] {
    hermite_with(p, &slopes(p), x)
}

/// [`hermite`] with the slopes `d` at the points.
fn hermite_with(p: &[(f64, f64)], d: &[f64], x: f64) -> [f64; 3] {
    let n = p.len();
    if x < p[0].0 {
        return [p[0].1 + d[0] * (x - p[0].0), d[0], 0.0];
    }
    if x >= p[n - 1].0 {
        return [p[n - 1].1 + d[n - 1] * (x - p[n - 1].0), d[n - 1], 0.0];
    }
    let i = (0..n - 1).rfind(|&i| p[i].0 <= x).unwrap_or(0);
    let h = p[i + 1].0 - p[i].0;
    let t = (x - p[i].0) / h;
    let (y0, y1, m0, m1) = (p[i].1, p[i + 1].1, h * d[i], h * d[i + 1]);
    let v = (2.0 * t.powi(3) - 3.0 * t * t + 1.0) * y0
        + (t.powi(3) - 2.0 * t * t + t) * m0
        + (-2.0 * t.powi(3) + 3.0 * t * t) * y1
        + (t.powi(3) - t * t) * m1;
    let dv = (6.0 * t * t - 6.0 * t) * y0
        + (3.0 * t * t - 4.0 * t + 1.0) * m0
        + (-6.0 * t * t + 6.0 * t) * y1
        + (3.0 * t * t - 2.0 * t) * m1;
    let ddv =
        (12.0 * t - 6.0) * y0 + (6.0 * t - 4.0) * m0 + (6.0 - 12.0 * t) * y1 + (6.0 * t - 2.0) * m1;
    [v, dv / h, ddv / (h * h)]
}

/// `∫_a^b T` by five-point Gauss–Legendre on every piece between the knots in `[a, b]`:
/// exact for the cubics and the linear extensions, to rounding.
fn gauss_integral(p: &[(f64, f64)], a: f64, b: f64) -> f64 {
    let (lo, hi, sign) = if a <= b { (a, b, 1.0) } else { (b, a, -1.0) };
    let mut cuts = vec![lo];
    cuts.extend(p.iter().map(|q| q.0).filter(|&x| x > lo && x < hi));
    cuts.push(hi);
    let nodes = [
        (0.0, 128.0 / 225.0),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    let mut sum = 0.0;
    for w in cuts.windows(2) {
        let (c, r) = ((w[0] + w[1]) / 2.0, (w[1] - w[0]) / 2.0);
        for (z, wt) in nodes {
            sum += wt * r * hermite(p, c + r * z)[0];
        }
    }
    sign * sum
}

/// One coordinate's `[V, Q_static, K, Σ ∂K/∂q v]` at `x` with `v = 1`.
fn spring_functions<M: ParameterDerivatives>(m: &M, x: f64) -> [f64; 4] {
    let p = m.params();
    let mut s = m.scratch();
    let (q, one) = ([x], [1.0]);
    let at = State::configuration(&q);
    let v = m.potential_energy(&p, &at, &mut s).unwrap();
    let (mut f, mut k, mut dk) = ([0.0], [0.0], [0.0]);
    m.static_forces(&p, &at, &mut s, &mut f).unwrap();
    m.stiffness(&p, &at, &mut s, &mut k).unwrap();
    let along = State::new(0.0, &q, &one, &[], &[]);
    m.stiffness_rate(&p, &along, &mut s, &mut dk).unwrap();
    [v, f[0], k[0], dk[0]]
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs())),
        "{what}: {a:e} against {b:e}"
    );
}

/// Sample abscissae: inside every piece, on the knots, and beyond both ends.
fn samples(p: &[(f64, f64)]) -> Vec<f64> {
    let (lo, hi) = (p[0].0, p[p.len() - 1].0);
    let mut xs: Vec<f64> = (0..=60)
        .map(|i| lo - 0.3 * (hi - lo) + 1.6 * (hi - lo) * f64::from(i) / 60.0)
        .collect();
    xs.extend(p.iter().map(|q| q.0));
    xs
}

/// A spring `on x` with table `p` and rest length `rest`: `V = ∫₀^δ T`, `Q = −T(δ)`, `K = T'(δ)`
/// and `∂K/∂x = T''(δ)`, `δ = x − rest`, against the interpolant and quadrature written here.
fn matches_the_interpolant(name: &str, f: impl Fn(f64) -> [f64; 4], p: &[(f64, f64)], rest: f64) {
    for d in samples(p) {
        let [v, q, k, dk] = f(d + rest);
        let [t, dt, ddt] = hermite(p, d);
        let what = format!("{name} at δ = {d}");
        close(-q, t, 1e-12, &format!("{what}: force"));
        close(k, dt, 1e-12, &format!("{what}: stiffness"));
        close(dk, ddt, 1e-10, &format!("{what}: ∂K/∂x"));
        close(
            v,
            gauss_integral(p, 0.0, d),
            1e-12,
            &format!("{what}: potential"),
        );
    }
}

#[test]
fn the_law_is_the_monotone_hermite_interpolant_with_its_derivatives_and_integral() {
    matches_the_interpolant("curve", |x| spring_functions(&curve::Curve, x), &CURVE, 0.0);
    matches_the_interpolant(
        "bumpy",
        |x| spring_functions(&bumpy::Bumpy, x),
        &BUMPY,
        -0.02,
    );
    // The end rule's two branches are met: a zero end slope and a limited one.
    let d = slopes(&BUMPY);
    assert!(d[1] == 0.0 && d[2] == 0.0 && d[4] == 0.0, "{d:?}");
}

/// Central differences of the model's own functions: the force is −∂V/∂x, the stiffness
/// −∂Q/∂x, its rate ∂K/∂x, away from the knots (where `T''` jumps), inside and outside the table.
#[test]
fn derivatives_are_those_of_the_potential() {
    for (name, f, p, rest) in [
        (
            "curve",
            &(|x| spring_functions(&curve::Curve, x)) as &dyn Fn(f64) -> [f64; 4],
            &CURVE[..],
            0.0,
        ),
        (
            "bumpy",
            &|x| spring_functions(&bumpy::Bumpy, x),
            &BUMPY[..],
            -0.02,
        ),
    ] {
        let h = 1e-7;
        for d in samples(p) {
            if p.iter().any(|q| (q.0 - d).abs() < 1e-5) {
                continue;
            }
            let x = d + rest;
            let [_, q, k, dk] = f(x);
            let (plus, minus) = (f(x + h), f(x - h));
            let what = format!("{name} at δ = {d}");
            close(
                q,
                -(plus[0] - minus[0]) / (2.0 * h),
                1e-6,
                &format!("{what}: force"),
            );
            close(
                k,
                -(plus[1] - minus[1]) / (2.0 * h),
                1e-6,
                &format!("{what}: stiffness"),
            );
            close(
                dk,
                (plus[2] - minus[2]) / (2.0 * h),
                1e-5,
                &format!("{what}: ∂K/∂x"),
            );
        }
    }
}

/// Monotone data give a monotone law, on a fine grid across every piece and beyond.
#[test]
fn monotone_data_give_a_monotone_law() {
    let (lo, hi) = (-0.05, 0.07);
    let mut last = f64::NEG_INFINITY;
    for i in 0..=12_000 {
        let x = lo + (hi - lo) * f64::from(i) / 12_000.0;
        let t = -spring_functions(&curve::Curve, x)[1];
        assert!(t >= last, "T decreases at {x}: {t} after {last}");
        last = t;
        assert!(spring_functions(&curve::Curve, x)[2] >= 0.0, "K < 0 at {x}");
    }
}

/// Tables of the straight lines `k δ` and `c v` are the linear spring and damper: the same
/// equilibrium, stiffness, damping and frequencies, to 1e-12, with the equilibrium beyond the
/// table's range (on the linear extension).
#[test]
fn straight_line_tables_are_the_linear_laws() {
    let text = QUARTER
        .replace("NAME", "TableCar")
        .replace(
            "SPRING",
            "spring suspension on z_s - z_u table spring_line rest L_s",
        )
        .replace("DAMPER", "damper shock on z_s - z_u table damper_line");
    let table =
        EvaluatedModel::compile(&text).unwrap_or_else(|e| panic!("{}", e[0].render("q", &text)));
    let linear = linear_laws::LinearCar;
    let (pl, pt) = (linear.params(), table.params());
    let el = find_equilibrium(&linear, &pl, &EquilibriumOptions::default()).unwrap();
    let et = find_equilibrium(&table, &pt, &EquilibriumOptions::default()).unwrap();
    let sag = el.q[0] - el.q[1] - 0.3;
    assert!(sag < -0.12, "the equilibrium is beyond the table: {sag}");
    for (a, b) in el.q.iter().zip(&et.q) {
        close(*a, *b, 1e-12, "equilibrium");
    }
    let ll = Linearization::at_equilibrium(&linear, &pl, &el).unwrap();
    let lt = Linearization::at_equilibrium(&table, &pt, &et).unwrap();
    for (a, b) in ll.stiffness.iter().zip(lt.stiffness.iter()) {
        close(*a, *b, 1e-12, "stiffness");
    }
    for (a, b) in ll.damping.iter().zip(lt.damping.iter()) {
        close(*a, *b, 1e-12, "damping");
    }
    let (fl, ft) = (
        undamped_modes(&ll).unwrap().frequencies_hz(),
        undamped_modes(&lt).unwrap().frequencies_hz(),
    );
    for (a, b) in fl.iter().zip(&ft) {
        close(*a, *b, 1e-12, "frequency");
    }
}

/// The elastomer car rests where the table, inverted here by bisection of the interpolant
/// written here, carries the body's weight, and the tire the whole weight; the linear damping
/// is the interpolant's tangent at zero rate, the mean of the compression and rebound secants
/// (1800 and 3000 N s/m: 2400 N s/m).
#[test]
fn the_elastomer_car_rests_on_its_measured_spring() {
    let m = elastomer::ElastomerCar;
    let p = m.params();
    let eq = find_equilibrium(&m, &p, &EquilibriumOptions::default()).unwrap();
    let csv: Vec<(f64, f64)> = [
        (-60.0, -9000.0),
        (-45.0, -5200.0),
        (-30.0, -2900.0),
        (-20.0, -1800.0),
        (-10.0, -850.0),
        (0.0, 0.0),
        (10.0, 800.0),
        (20.0, 1700.0),
    ]
    .iter()
    .map(|&(x, y)| (x / 1000.0, y))
    .collect();
    let weight = 300.0 * 9.81;
    let (mut lo, mut hi) = (-0.06, 0.0);
    for _ in 0..200 {
        let mid = (lo + hi) / 2.0;
        if hermite(&csv, mid)[0] + weight > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    close(eq.q[0] - eq.q[1] - 0.3, lo, 1e-12, "spring deflection");
    close(
        0.3 - eq.q[1],
        340.0 * 9.81 / 200e3,
        1e-12,
        "tire deflection",
    );
    let lin = Linearization::at_equilibrium(&m, &p, &eq).unwrap();
    close(lin.damping[(0, 0)], 2400.0, 1e-12, "damping at rest");
    let terms = &m.info().energy_terms;
    let shock = terms.iter().find(|e| e.element == "shock").unwrap();
    assert!(
        shock.formula.contains(
            "linear analyses: c = shock_curve'(0) = 2400 N s/m, the mean of the slopes below and \
             above v = 0 (1800 and 3000), their harmonic-balance equivalent"
        ),
        "{}",
        shock.formula
    );
    let k = hermite(&csv, lo)[1];
    close(lin.stiffness[(0, 0)], k, 1e-12, "stiffness at rest");
}

/// The dissipation function of a table damper is `∫₀^v T`, so its rate derivative is the force
/// `T(v)`: checked by the generated Jacobians against central differences of the forces.
#[test]
fn the_damper_table_acts_through_its_dissipation_function() {
    let m = elastomer::ElastomerCar;
    let p = m.params();
    let mut rng = Rng(7);
    for _ in 0..20 {
        let s = common::State {
            t: 0.0,
            q: rng.around(&[0.57, 0.28], 0.01),
            qd: rng.around(&[0.0, 0.0], 1.5),
            u: vec![0.0],
            ud: vec![0.0],
        };
        let (mut forces, mut at_rest) = ([0.0; 2], [0.0; 2]);
        let state = State::new(0.0, &s.q, &s.qd, &s.u, &s.ud);
        m.forces(&p, &state, &mut m.scratch(), &mut forces).unwrap();
        let rest = State::new(0.0, &s.q, &[0.0, 0.0], &s.u, &s.ud);
        m.forces(&p, &rest, &mut m.scratch(), &mut at_rest).unwrap();
        // On the body: the tire does not act, so the damper's force is all the difference.
        let v = s.qd[0] - s.qd[1];
        let shock = [
            (-1.0, -1200.0),
            (-0.5, -700.0),
            (-0.2, -350.0),
            (-0.1, -180.0),
            (0.0, 0.0),
            (0.1, 300.0),
            (0.2, 560.0),
            (0.5, 1100.0),
            (1.0, 1700.0),
        ];
        close(
            at_rest[0] - forces[0],
            hermite_with(&shock, &rate_slopes(&shock), v)[0],
            1e-12,
            "damper force",
        );
        for which in 0..2 {
            let e = jacobian_error(&m, &p, &s, which);
            assert!(e < 1e-6, "Jacobian {which}: {e:e}");
        }
    }
}

/// One function of a model through the `Model` trait, as a vector of `len` (the geometric
/// stiffness with no multipliers: the model has no loops).
fn call<M: ParameterDerivatives>(
    model: &M,
    p: &M::Params,
    f: Function,
    s: &State,
    len: usize,
) -> Vec<f64> {
    let mut out = vec![0.0; len];
    let (o, sc) = (&mut out, &mut model.scratch());
    let scalar = match f {
        Function::MassMatrix => model.mass_matrix(p, s, sc, o).map(|()| None),
        Function::Forces => model.forces(p, s, sc, o).map(|()| None),
        Function::StaticForces => model.static_forces(p, s, sc, o).map(|()| None),
        Function::ForcesDq => model.forces_dq(p, s, sc, o).map(|()| None),
        Function::ForcesDqd => model.forces_dqd(p, s, sc, o).map(|()| None),
        Function::ForcesDu => model.forces_du(p, s, sc, o).map(|()| None),
        Function::ForcesDud => model.forces_dud(p, s, sc, o).map(|()| None),
        Function::LinearDamping => model.linear_damping(p, s, sc, o).map(|()| None),
        Function::LinearForcesDud => model.linear_forces_dud(p, s, sc, o).map(|()| None),
        Function::KineticEnergy => model.kinetic_energy(p, s, sc).map(Some),
        Function::PotentialEnergy => model.potential_energy(p, s, sc).map(Some),
        Function::Dissipation => model.dissipation(p, s, sc).map(Some),
        Function::Stiffness => model.stiffness(p, s, sc, o).map(|()| None),
        Function::Points => model.points(p, s, sc, o).map(|()| None),
        Function::ContactDeflections => model.contact_deflections(p, s, sc, o).map(|()| None),
        Function::ContactDeflectionsDq => model.contact_deflections_dq(p, s, sc, o).map(|()| None),
        Function::ContactDeflectionsDu => model.contact_deflections_du(p, s, sc, o).map(|()| None),
        Function::ContactLaws => model.contact_laws(p, s, sc, o).map(|()| None),
        Function::Constraints => model.constraints(p, s, sc, o).map(|()| None),
        Function::ConstraintJacobian => model.constraint_jacobian(p, s, sc, o).map(|()| None),
        Function::VelocityProduct => model.velocity_product(p, s, sc, o).map(|()| None),
        Function::GeometricStiffness => model.geometric_stiffness(p, s, &[], sc, o).map(|()| None),
        Function::MassMatrixDp => model.mass_matrix_dp(p, s, sc, o).map(|()| None),
        Function::StaticForcesDp => model.static_forces_dp(p, s, sc, o).map(|()| None),
        Function::StiffnessDp => model.stiffness_dp(p, s, sc, o).map(|()| None),
        Function::DampingDp => model.damping_dp(p, s, sc, o).map(|()| None),
        Function::MassMatrixRate => model.mass_matrix_rate(p, s, sc, o).map(|()| None),
        Function::StiffnessRate => model.stiffness_rate(p, s, sc, o).map(|()| None),
        Function::DampingRate => model.damping_rate(p, s, sc, o).map(|()| None),
        Function::ConstraintsDp => model.constraints_dp(p, s, sc, o).map(|()| None),
        Function::ConstraintJacobianDp => model.constraint_jacobian_dp(p, s, sc, o).map(|()| None),
        Function::GeometricStiffnessDp => model
            .geometric_stiffness_dp(p, s, &[], sc, o)
            .map(|()| None),
        Function::ConstraintJacobianRate => {
            model.constraint_jacobian_rate(p, s, sc, o).map(|()| None)
        }
        Function::GeometricStiffnessRate => model
            .geometric_stiffness_rate(p, s, &[], sc, o)
            .map(|()| None),
    }
    .unwrap_or_else(|e| panic!("{}: {e}", f.name()));
    scalar.map_or(out, |v| vec![v])
}

/// The evaluated model, compiled from the file with its CSV table, against the generated code:
/// every function at random states, beyond the tables' ranges too, to 1e-12 relative.
#[test]
fn generated_and_evaluated_agree() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let text = std::fs::read_to_string(dir.join("elastomer_car.mbd")).unwrap();
    let tape = EvaluatedModel::compile_in(&text, &dir)
        .unwrap_or_else(|e| panic!("{}", e[0].render("elastomer_car.mbd", &text)));
    let model = elastomer::ElastomerCar;
    let (p, tp) = (model.params(), tape.params());
    assert_eq!(tp.values(), p.values());
    let mut rng = Rng(11);
    for _ in 0..40 {
        let q = rng.around(&[0.55, 0.28], 0.06);
        let qd = rng.around(&[0.0, 0.0], 1.5);
        let u = rng.around(&[0.0], 0.02);
        let ud = rng.around(&[0.0], 1.0);
        let s = State::new(0.3, &q, &qd, &u, &ud);
        for f in Function::ALL {
            let len = tape.output_len(f);
            let want = call(&model, &p, f, &s, len);
            let got = call(&tape, &tp, f, &s, len);
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let diff: Vec<f64> = got.iter().zip(&want).map(|(a, b)| a - b).collect();
            assert!(
                norm(&diff) <= 1e-12 * norm(&want),
                "{}: tape {got:?}, generated {want:?}",
                f.name()
            );
        }
    }
}
