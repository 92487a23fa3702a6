//! Independent numbers for the page tests, from `M`, `K`, `C` (and `B_u`, `B_ud` and a point's
//! height row) only, without mbody's analyses: the modal damping ratios of a generalized
//! eigenproblem solved here, the poles of the first-order matrix built here, and the ride
//! comfort integrated here from the transfer function with the ISO 2631-1 `W_k` weighting
//! written from the standard.

use std::f64::consts::PI;

use mbody::core::{Complex, RoadClass};
use nalgebra::{DMatrix, DVector};

use super::shown::parse;
use crate::zoo_support::generalized_eigen;

/// A number of the spec's printed tables with the half unit of its last printed digit.
pub fn printed(text: &str) -> (f64, f64) {
    let s = parse(text).expect("a printed number");
    (s.value, s.half_unit)
}

/// The modal damping ratios of the `M`-normalized shapes of `K x = ω² M x` (solved here, from
/// `M`, `K` and `C` only), `None` for `ω² <= 0`.
pub fn modal_zetas(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Vec<(f64, Option<f64>)> {
    let (omega2, shapes) = generalized_eigen(m, k);
    let floor = 1e-9 * omega2.iter().fold(0.0_f64, |a, w| a.max(w.abs()));
    omega2
        .iter()
        .enumerate()
        .map(|(r, &w2)| {
            let x = shapes.column(r);
            let zeta = (w2 > floor).then(|| (x.transpose() * c * x)[0] / (2.0 * w2.sqrt()));
            (w2, zeta)
        })
        .collect()
}

/// The eigenvalues of `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` (nalgebra's Schur decomposition).
pub fn first_order_poles(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Vec<Complex<f64>> {
    let n = m.nrows();
    let chol = m.clone().cholesky().expect("M positive definite");
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&-chol.solve(k));
    a.view_mut((n, n), (n, n)).copy_from(&-chol.solve(c));
    a.complex_eigenvalues().iter().copied().collect()
}

/// `|W_k(j 2π f)|` of ISO 2631-1 Annex A, written here from the standard's filters (band
/// limits f₁ = 0.4, f₂ = 100 Hz; a–v transition f₃ = f₄ = 12.5 Hz, Q₄ = 0.63; upward step
/// f₅ = 2.37 Hz, Q₅ = 0.91, f₆ = 3.35 Hz, Q₆ = 0.91).
pub fn wk(f: f64) -> f64 {
    let s = Complex::new(0.0, 2.0 * PI * f);
    let w = |f: f64| 2.0 * PI * f;
    let one = Complex::new(1.0, 0.0);
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let high = s * s / (s * s + s * (2f64.sqrt() * w1) + w1 * w1);
    let low = Complex::new(w2 * w2, 0.0) / (s * s + s * (2f64.sqrt() * w2) + w2 * w2);
    let transition = (one + s / w3) / (one + s / (0.63 * w4) + s * s / (w4 * w4));
    let step = (one + s / (0.91 * w5) + s * s / (w5 * w5))
        / (one + s / (0.91 * w6) + s * s / (w6 * w6))
        * (w5 * w5 / (w6 * w6));
    (high * low * transition * step).norm()
}

/// How much rougher than class A a road class is in RMS terms: `G_d(n₀)` grows by 4 a class,
/// so every RMS by 2.
pub fn class_factor(class: RoadClass) -> f64 {
    let k = [RoadClass::A, RoadClass::B, RoadClass::C, RoadClass::D]
        .iter()
        .position(|c| *c == class)
        .unwrap_or_else(|| panic!("{class:?} is not used here"));
    2f64.powi(k as i32)
}

/// The references of the comfort tables at `speeds`, from [`comfort_by_hand`].
pub fn comfort_references(
    lm: &LinearModel,
    speeds: &[f64],
) -> impl Fn(f64, RoadClass) -> (f64, f64) {
    let class_a: Vec<(f64, (f64, f64))> = speeds
        .iter()
        .map(|&v| (v, comfort_by_hand(lm, v)))
        .collect();
    move |v, class| {
        let (_, (aw, rms)) = class_a
            .iter()
            .find(|(s, _)| *s == v)
            .expect("a studied speed");
        (aw * class_factor(class), rms * class_factor(class))
    }
}

/// A linear model as the comfort reference needs it: `M`, `K`, `C`, `B_u`, `B_ud`, the row
/// `J_y` of the comfort point's height (`δy = J_y δq`) and the delay factor of each input at a
/// speed (`τᵢ = dᵢ / v`, `dᵢ` the input's distance behind the first).
pub struct LinearModel {
    pub m: DMatrix<f64>,
    pub k: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub b_u: DMatrix<f64>,
    pub b_ud: DMatrix<f64>,
    pub j_y: Vec<f64>,
    pub behind: Vec<f64>,
}

/// The comfort point's vertical acceleration on an ISO 8608 road of class A at speed `v`:
/// `(a_w, rms)` over the comfort band 0.5–80 Hz, from
/// `(K − ω²M + jωC) X = Σᵢ (B_u + jω B_ud) eᵢ e^{−jωτᵢ}` (solved by LU), the road's one-sided
/// spectrum `S_u(f) = G_d(n₀) n₀² v / f²` (`n₀ = 0.1 /m`, `G_d(n₀) = 16e-6 · 4^k m³` for class
/// A, B, … (k = 0, 1, …)), and composite Simpson's rule in `ln f` on 20 000 intervals (the
/// steps are below 1/40 of every resonance's width and of the delay's period in f here, so the
/// rule's error is far below the 3 shown digits).
pub fn comfort_by_hand(lm: &LinearModel, v: f64) -> (f64, f64) {
    let g0 = 16e-6;
    let n = lm.m.nrows();
    let spectrum = |f: f64| {
        let w = 2.0 * PI * f;
        let a = DMatrix::from_fn(n, n, |i, j| {
            Complex::new(lm.k[(i, j)] - w * w * lm.m[(i, j)], w * lm.c[(i, j)])
        });
        let rhs = DVector::from_fn(n, |i, _| {
            lm.behind
                .iter()
                .enumerate()
                .map(|(col, d)| {
                    Complex::new(lm.b_u[(i, col)], w * lm.b_ud[(i, col)])
                        * Complex::from_polar(1.0, -w * d / v)
                })
                .sum::<Complex<f64>>()
        });
        let x = a.lu().solve(&rhs).expect("K − ω²M + jωC is regular");
        let y: Complex<f64> = x.iter().zip(&lm.j_y).map(|(x, j)| x * *j).sum();
        (w * w * y).norm_sqr() * g0 * 0.01 * v / (f * f)
    };
    let (lo, hi) = (0.5f64.ln(), 80f64.ln());
    let n = 20_000;
    let h = (hi - lo) / n as f64;
    let (mut weighted, mut plain) = (0.0, 0.0);
    for i in 0..=n {
        let f = (lo + i as f64 * h).exp();
        let simpson = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let g = spectrum(f) * f * simpson * h / 3.0;
        plain += g;
        weighted += g * wk(f).powi(2);
    }
    (weighted.sqrt(), plain.sqrt())
}

#[test]
fn wk_weighting_written_here_matches_the_standards_table() {
    // ISO 2631-1 Table 3 (Wk, × 1000) at band centre frequencies: the filter above reproduces
    // the tabulated values to their printed rounding (the table uses the nominal frequencies).
    for (f, table) in [
        (1.0, 482.0),
        (2.0, 531.0),
        (4.0, 967.0),
        (6.3, 1054.0),
        (8.0, 1036.0),
        (16.0, 768.0),
    ] {
        let got = 1000.0 * wk(f);
        assert!(
            (got - table).abs() <= 0.02 * table,
            "Wk({f} Hz) = {got:.1}, table {table}"
        );
    }
}
