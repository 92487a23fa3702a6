//! The pendulum on a cart with a spring, hanging (`models/cart_pendulum.mbd`, stable) and
//! standing up (`models/cart_pendulum_inverted.mbd`, unstable), against a hand derivation.
//!
//! Coordinates `q = (x, θ)`: the cart's position and the bar's angle from the downward
//! (hanging) or upward (inverted) vertical; `σ = +1` hanging, `−1` inverted. The bar's centre
//! is at `(x + σ l sin θ, y_pivot − σ l cos θ)`, its inertia about the centre `m l²/3` (a
//! uniform bar of length `2 l`), so
//!
//! ```text
//! T = ½ (m_c + m) ẋ² + σ m l cos θ ẋ θ̇ + ½ (4/3) m l² θ̇²
//! V = ½ k (x − L)² − σ m g l cos θ
//! M = [[m_c + m, σ m l cos θ], [·, 4 m l²/3]],   K = diag(k, σ m g l cos θ)
//! ```
//!
//! The equilibrium is `x = L`, `θ = 0`. Hanging, both `ω²` are positive and the poles are
//! `±iω`; inverted, `det K = −k m g l < 0`, so one `ω²` is negative: the static verdict is
//! unstable along `θ` (the eigenvector of `K` with eigenvalue `−m g l`) and the poles are
//! `±iω` and the real pair `±√(−ω²)`.

mod zoo_support;

use mbody::core::{
    DynamicVerdict, ModeKind, Model, StaticVerdict, dynamic_stability, linearize, static_stability,
};
use nalgebra::{DMatrix, dmatrix};
use zoo_support::{
    TOL, analyse, assert_close, assert_matrix, assert_modes, assert_near, assert_point,
    assert_poles, closed_form_2x2,
};

mbody::model!("models/cart_pendulum.mbd");

mbody::model!("models/cart_pendulum_inverted.mbd");

/// The parameters of either model, `sigma` +1 hanging, −1 inverted.
struct Cart {
    sigma: f64,
    m_c: f64,
    m: f64,
    l: f64,
    k: f64,
    g: f64,
}

impl Cart {
    /// `M(q)` and `K(q)` by hand, at the bar angle `th`.
    fn matrices(&self, th: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let (m, l) = (self.m, self.l);
        let coupling = self.sigma * m * l * th.cos();
        (
            dmatrix![self.m_c + m, coupling; coupling, 4.0 * m * l * l / 3.0],
            dmatrix![self.k, 0.0; 0.0, self.sigma * m * self.g * l * th.cos()],
        )
    }
}

#[test]
fn hanging_cart_pendulum_is_stable() {
    let p = CartPendulumParams::default();
    let hanging = Cart {
        sigma: 1.0,
        m_c: p.m_c,
        m: p.m,
        l: p.l,
        k: p.k,
        g: p.g,
    };
    assert_eq!(CartPendulum.info().dof(), 2);
    let (eq, lin, modes) = analyse(&CartPendulum, &p);
    assert_close("x", eq.q[0], p.L);
    assert_near("θ", eq.q[1], 0.0, 1.0);
    let (m, k) = hanging.matrices(0.0);
    assert_matrix("M", &lin.mass, &m);
    assert_matrix("K", &lin.stiffness, &k);
    assert_matrix("C", &lin.damping, &DMatrix::zeros(2, 2));
    let (omega2, shapes) = closed_form_2x2(&m, &k);
    assert!(omega2[0] > 0.0);
    assert_modes(&modes, &omega2, &shapes);
    assert!(modes.modes.iter().all(|md| md.kind == ModeKind::Elastic));
    let poles = assert_poles(&lin, &m, &DMatrix::zeros(2, 2), &k);
    assert!(poles.iter().all(|s| s.re.abs() <= TOL * s.norm()));
    assert_eq!(
        static_stability(&lin).expect("verdict").verdict,
        StaticVerdict::Stable
    );
    let dynamic = dynamic_stability(&lin).expect("verdict").verdict;
    assert!(
        matches!(dynamic, DynamicVerdict::Marginal { .. }),
        "undamped: {dynamic:?}"
    );

    // Away from equilibrium: the coupling cos θ in M, the bar's tip where the pin puts it.
    let q: [f64; 2] = [0.6, 0.9];
    let lin = linearize(&CartPendulum, &p, &q, &[]).expect("linearizes");
    let (m, k) = hanging.matrices(q[1]);
    assert_matrix("M(q)", &lin.mass, &m);
    assert_matrix("K(q)", &lin.stiffness, &k);
    let (s, c) = q[1].sin_cos();
    let at = |name: &str, want: [f64; 2]| assert_point(&CartPendulum, &p, &q, name, want, p.l);
    at("bar", [q[0] + p.l * s, p.H - p.l * c]);
    at("bar.tip", [q[0] + 2.0 * p.l * s, p.H - 2.0 * p.l * c]);
}

#[test]
fn inverted_cart_pendulum_is_unstable() {
    let p = CartPendulumInvertedParams::default();
    let inverted = Cart {
        sigma: -1.0,
        m_c: p.m_c,
        m: p.m,
        l: p.l,
        k: p.k,
        g: p.g,
    };
    assert_eq!(CartPendulumInverted.info().dof(), 2);
    let (eq, lin, modes) = analyse(&CartPendulumInverted, &p);
    assert_close("x", eq.q[0], p.L);
    assert_near("θ", eq.q[1], 0.0, 1.0);
    let (m, k) = inverted.matrices(0.0);
    assert_matrix("M", &lin.mass, &m);
    assert_matrix("K", &lin.stiffness, &k);
    assert_matrix("C", &lin.damping, &DMatrix::zeros(2, 2));
    let (omega2, shapes) = closed_form_2x2(&m, &k);
    assert!(omega2[0] < 0.0 && omega2[1] > 0.0, "{omega2:?}");
    assert_modes(&modes, &omega2, &shapes);
    assert_eq!(modes.modes[0].kind, ModeKind::Unstable);
    assert_eq!(modes.modes[1].kind, ModeKind::Elastic);

    // The static verdict: K's negative eigenvalue −m g l, along θ alone.
    let verdict = static_stability(&lin).expect("verdict").verdict;
    let StaticVerdict::Unstable {
        direction,
        negative,
    } = verdict
    else {
        panic!("the upright bar must be statically unstable: {verdict:?}");
    };
    assert_eq!(negative, 1);
    assert_close(
        "K's negative eigenvalue",
        direction.eigenvalue,
        -p.m * p.g * p.l,
    );
    assert!(direction.vector[0].abs() <= TOL && (direction.vector[1].abs() - 1.0).abs() <= TOL);
    assert_eq!(direction.coordinates(), ["th"]);

    // The poles: ±√(−ω1²) on the real axis, ±iω2; the dynamic verdict names the positive one.
    let poles = assert_poles(&lin, &m, &DMatrix::zeros(2, 2), &k);
    let divergence = (-omega2[0]).sqrt();
    assert!(
        poles
            .iter()
            .any(|s| (s.re - divergence).abs() <= TOL * divergence)
    );
    let dynamic = dynamic_stability(&lin).expect("verdict");
    let DynamicVerdict::Unstable { pole } = dynamic.verdict else {
        panic!(
            "the upright bar must be dynamically unstable: {:?}",
            dynamic.verdict
        );
    };
    assert_close("the unstable pole", pole.re, divergence);
    assert!(pole.im.abs() <= TOL * divergence, "a real pole: {pole}");
    assert_close("largest real part", dynamic.max_real_part, divergence);

    // The bar stands above the pivot.
    let q: [f64; 2] = [0.6, 0.9];
    let (s, c) = q[1].sin_cos();
    let at =
        |name: &str, want: [f64; 2]| assert_point(&CartPendulumInverted, &p, &q, name, want, p.l);
    at("bar", [q[0] - p.l * s, p.h + p.l * c]);
    at("bar.tip", [q[0] - 2.0 * p.l * s, p.h + 2.0 * p.l * c]);
    let lin = linearize(&CartPendulumInverted, &p, &q, &[]).expect("linearizes");
    let (m, k) = inverted.matrices(q[1]);
    assert_matrix("M(q)", &lin.mass, &m);
    assert_matrix("K(q)", &lin.stiffness, &k);
}
