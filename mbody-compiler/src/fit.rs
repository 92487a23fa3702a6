//! The smooth monotone least-squares fit of a table's points (`table T [..] -> [..] fit K {..}`):
//! a cubic spline on `K` equally spaced knots, constrained monotone, for measurements with
//! noise, which an interpolant would follow.
//!
//! **The curve.** Knots `u₀ < … < u_{K−1}` equally spaced over the points' range `[x₀, x_{N−1}]`,
//! spacing `h`; on each interval the cubic Hermite piece with knot values `yᵢ` and slopes `dᵢ`
//! (the representation of [`crate::pchip`], so the law is evaluated, integrated and
//! differentiated exactly as an interpolated table is). The slopes are tied to the values by
//! continuity of the second derivative at the inner knots,
//! `dᵢ₋₁ + 4dᵢ + dᵢ₊₁ = 3(yᵢ₊₁ − yᵢ₋₁)/h` (`i = 1 … K−2`), which leaves `K + 2` free numbers
//! `w = (y₀ … y_{K−1}, d₀, d_{K−1})`: the curve is a C² cubic spline, its force and stiffness
//! continuous and its stiffness without corners (`T''` continuous, `T'''` jumps at the knots).
//!
//! **Monotone.** The direction is the sign of the least-squares line's slope through the
//! points (rising if it is 0); for falling data the fit is that of `−y`, negated. A rising
//! Hermite piece is monotone when `α = dᵢ/Δᵢ ≥ 0`, `β = dᵢ₊₁/Δᵢ ≥ 0` and `α + β ≤ 3`
//! (the triangle inside Fritsch and Carlson's monotonicity region), `Δᵢ` the piece's secant
//! slope: linear in `w` as `dᵢ ≥ 0` at every knot and `3(yᵢ₊₁ − yᵢ) − h(dᵢ + dᵢ₊₁) ≥ 0` on every
//! interval (which also makes `yᵢ₊₁ ≥ yᵢ`). A cubic polynomial that meets these at the knots,
//! and so any straight line, is reproduced exactly.
//!
//! **The least-squares problem** `min ‖E w − b‖²` subject to `G w ≥ 0` (`E` the values of the
//! curve's basis at the points, `b` the values) is solved in scaled variables (`x` mapped to
//! `[0, 1]`, `y` centred and divided by its largest deviation) by Lawson and Hanson's
//! reduction (Solving Least Squares Problems, 1974, ch. 23): the points' rows are folded into
//! an upper triangle `R` by Givens rotations, `E = Q R`, `g = Qᵀ b`; with `v = R w − g` the
//! problem is the least-distance problem `min ‖v‖` subject to `G R⁻¹ v ≥ −G R⁻¹ g`, whose
//! solution is `v = −r₁…ₙ / rₙ₊₁`, `r = F u − eₙ₊₁` the residual of the non-negative least
//! squares problem `min ‖F u − eₙ₊₁‖`, `u ≥ 0`, `F = [G R⁻¹ | −G R⁻¹ g]ᵀ`, solved by Lawson and
//! Hanson's active-set algorithm (finite, a few dozen steps for these sizes). The constraints
//! hold to rounding; the slopes are then clamped into the triangle (a change of the order of
//! rounding) so that the curve is monotone exactly.
//!
//! The fit needs `R` of full rank: at least `K + 2` points, spread so that the spline is
//! determined (no knot interval without points, roughly); otherwise [`FitError`] says so.

use crate::pchip::{self, Knot};
use crate::svd;

/// Fewest knots of a fit (one cubic).
pub const MIN_KNOTS: usize = 2;

/// Most knots of a fit.
pub const MAX_KNOTS: usize = 100;

/// Why a fit cannot be made.
#[derive(Debug, Clone, PartialEq)]
pub enum FitError {
    /// Fewer points than the fit's free numbers.
    TooFewPoints { points: usize, needed: usize },
    /// The points leave the spline undetermined (knot intervals with too few points).
    Undetermined,
    /// A derived number overflows, or the active-set iteration does not end.
    Numerical,
}

/// Relative size below which a singular value of `R` counts as zero.
const RANK_TOL: f64 = 1e-10;

/// The knots `[x, y, d, ∫]` of the monotone C² least-squares spline with `knots` equally spaced
/// knots through `points` (abscissae strictly increasing, finite, `knots` in
/// [`MIN_KNOTS`]`..=`[`MAX_KNOTS`]: the caller checks).
pub fn fit(points: &[(f64, f64)], knots: usize) -> Result<Vec<Knot>, FitError> {
    let k = knots;
    let n = k + 2;
    if points.len() < n {
        return Err(FitError::TooFewPoints {
            points: points.len(),
            needed: n,
        });
    }
    let (x0, x1) = (points[0].0, points[points.len() - 1].0);
    let len = x1 - x0;
    let mean = points.iter().map(|p| p.1).sum::<f64>() / points.len() as f64;
    let spread = points
        .iter()
        .map(|p| (p.1 - mean).abs())
        .fold(0.0, f64::max);
    let scale = if spread > 0.0 { spread } else { 1.0 };
    if !(len.is_finite() && len > 0.0 && mean.is_finite() && scale.is_finite()) {
        return Err(FitError::Numerical);
    }
    let t: Vec<f64> = points.iter().map(|p| (p.0 - x0) / len).collect();
    let y: Vec<f64> = points.iter().map(|p| (p.1 - mean) / scale).collect();
    let tm = t.iter().sum::<f64>() / t.len() as f64;
    let trend: f64 = t.iter().zip(&y).map(|(t, y)| (t - tm) * y).sum();
    let sign = if trend < 0.0 { -1.0 } else { 1.0 };
    let h = 1.0 / (k - 1) as f64;
    let slopes = slope_map(k, h);

    // E w − b, folded row by row into the upper triangle [R g] ((n + 1) × (n + 1)).
    let mut tri = vec![0.0; (n + 1) * (n + 1)];
    let mut row = vec![0.0; n + 1];
    for (&tj, &yj) in t.iter().zip(&y) {
        basis_row(&slopes, k, h, tj, &mut row[..n]);
        row[n] = sign * yj;
        givens_fold(&mut tri, n + 1, &mut row);
    }
    let r: Vec<f64> = (0..n * n)
        .map(|c| tri[(c % n) + (c / n) * (n + 1)])
        .collect();
    let g: Vec<f64> = (0..n).map(|i| tri[i + n * (n + 1)]).collect();
    let s = svd::svd(&r, n, n);
    let largest = s.sigma.iter().copied().fold(0.0, f64::max);
    if !(largest.is_finite() && s.sigma.iter().all(|&v| v > RANK_TOL * largest)) {
        return Err(FitError::Undetermined);
    }

    // The constraints G w ≥ 0, and Ĝ = G R⁻¹ row by row (Rᵀ ĝ = gᵀ).
    let cons = constraints(&slopes, k, h);
    let w_ls = back_solve(&r, n, &g);
    let m = cons.len();
    // F = [Ĝᵀ; ĥᵀ], (n + 1) × m, column-major: column i is (ĝᵢ, ĥᵢ), ĥᵢ = −Gᵢ w_ls.
    let mut f = vec![0.0; (n + 1) * m];
    for (i, c) in cons.iter().enumerate() {
        let gh = forward_solve_transposed(&r, n, c);
        f[i * (n + 1)..i * (n + 1) + n].copy_from_slice(&gh);
        f[i * (n + 1) + n] = -dot(c, &w_ls);
    }
    let u = nnls(&f, n + 1, m).ok_or(FitError::Numerical)?;
    let mut resid = vec![0.0; n + 1];
    for (i, &ui) in u.iter().enumerate() {
        for (rj, fj) in resid.iter_mut().zip(&f[i * (n + 1)..(i + 1) * (n + 1)]) {
            *rj += fj * ui;
        }
    }
    resid[n] -= 1.0;
    if resid[n].abs() <= f64::EPSILON {
        return Err(FitError::Numerical);
    }
    let v: Vec<f64> = resid[..n].iter().map(|ri| -ri / resid[n]).collect();
    let dw = back_solve(&r, n, &v);
    let w: Vec<f64> = w_ls.iter().zip(&dw).map(|(a, b)| a + b).collect();

    // The knots' values and slopes, clamped into the monotone triangle, then in SI.
    let yk = &w[..k];
    let mut dk: Vec<f64> = (0..k).map(|i| dot(&slopes[i], &w).max(0.0)).collect();
    for i in 0..k - 1 {
        let room = (3.0 * (yk[i + 1] - yk[i]) / h).max(0.0);
        let sum = dk[i] + dk[i + 1];
        if sum > room {
            let c = if sum > 0.0 { room / sum } else { 0.0 };
            dk[i] *= c;
            dk[i + 1] *= c;
        }
    }
    let xs: Vec<f64> = (0..k).map(|i| x0 + len * i as f64 * h).collect();
    let ys: Vec<f64> = yk.iter().map(|v| mean + sign * scale * v).collect();
    let ds: Vec<f64> = dk.iter().map(|v| sign * scale * v / len).collect();
    let mut xs = xs;
    xs[k - 1] = x1;
    pchip::hermite(&xs, &ys, &ds).ok_or(FitError::Numerical)
}

/// Each knot's slope as a linear function of `w = (y₀ … y_{K−1}, d₀, d_{K−1})` (rows of length
/// `K + 2`): the ends are free, the inner slopes solve the C² system
/// `dᵢ₋₁ + 4dᵢ + dᵢ₊₁ = 3(yᵢ₊₁ − yᵢ₋₁)/h` (diagonally dominant, by elimination).
fn slope_map(k: usize, h: f64) -> Vec<Vec<f64>> {
    let n = k + 2;
    let mut rows = vec![vec![0.0; n]; k];
    rows[0][k] = 1.0;
    rows[k - 1][k + 1] = 1.0;
    if k == 2 {
        return rows;
    }
    // Unknowns d₁ … d_{K−2}; right sides as rows in w.
    let inner = k - 2;
    let mut rhs: Vec<Vec<f64>> = (1..k - 1)
        .map(|i| {
            let mut r = vec![0.0; n];
            r[i + 1] += 3.0 / h;
            r[i - 1] -= 3.0 / h;
            r
        })
        .collect();
    rhs[0][k] -= 1.0;
    rhs[inner - 1][k + 1] -= 1.0;
    // Thomas' algorithm on the tridiagonal (1, 4, 1), right sides as vectors.
    let mut diag = vec![4.0; inner];
    for i in 1..inner {
        let c = 1.0 / diag[i - 1];
        diag[i] -= c;
        let prev = rhs[i - 1].clone();
        for (a, b) in rhs[i].iter_mut().zip(&prev) {
            *a -= c * b;
        }
    }
    for i in (0..inner).rev() {
        if i + 1 < inner {
            let next = rhs[i + 1].clone();
            for (a, b) in rhs[i].iter_mut().zip(&next) {
                *a -= b;
            }
        }
        let c = diag[i];
        for a in rhs[i].iter_mut() {
            *a /= c;
        }
    }
    for (i, r) in rhs.into_iter().enumerate() {
        rows[i + 1] = r;
    }
    rows
}

/// The curve's value at the scaled abscissa `t ∈ [0, 1]` as a row in `w`.
fn basis_row(slopes: &[Vec<f64>], k: usize, h: f64, t: f64, out: &mut [f64]) {
    let i = ((t / h) as usize).min(k - 2);
    let s = ((t - i as f64 * h) / h).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = (s3 - 2.0 * s2 + s) * h;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = (s3 - s2) * h;
    for (j, o) in out.iter_mut().enumerate() {
        *o = h10 * slopes[i][j] + h11 * slopes[i + 1][j];
    }
    out[i] += h00;
    out[i + 1] += h01;
}

/// The rows of `G w ≥ 0`: `dᵢ ≥ 0` at each knot, `3(yᵢ₊₁ − yᵢ) − h(dᵢ + dᵢ₊₁) ≥ 0` on each
/// interval.
fn constraints(slopes: &[Vec<f64>], k: usize, h: f64) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = slopes.to_vec();
    for i in 0..k - 1 {
        let mut r: Vec<f64> = slopes[i]
            .iter()
            .zip(&slopes[i + 1])
            .map(|(a, b)| -h * (a + b))
            .collect();
        r[i + 1] += 3.0;
        r[i] -= 3.0;
        out.push(r);
    }
    out
}

/// Folds `row` into the upper triangle `tri` (`size × size`, column-major) by Givens rotations.
fn givens_fold(tri: &mut [f64], size: usize, row: &mut [f64]) {
    for j in 0..size {
        let (a, b) = (tri[j + j * size], row[j]);
        if b == 0.0 {
            continue;
        }
        let rad = a.hypot(b);
        let (c, s) = (a / rad, b / rad);
        for l in j..size {
            let (t, r) = (tri[j + l * size], row[l]);
            tri[j + l * size] = c * t + s * r;
            row[l] = c * r - s * t;
        }
    }
}

/// `R⁻¹ b`, `R` upper triangular `n × n` column-major.
fn back_solve(r: &[f64], n: usize, b: &[f64]) -> Vec<f64> {
    let mut x = b.to_vec();
    for i in (0..n).rev() {
        let mut v = x[i];
        for j in i + 1..n {
            v -= r[i + j * n] * x[j];
        }
        x[i] = v / r[i + i * n];
    }
    x
}

/// `(R⁻¹)ᵀ c`, i.e. the row `cᵀ R⁻¹` as a column: forward substitution with `Rᵀ`.
fn forward_solve_transposed(r: &[f64], n: usize, c: &[f64]) -> Vec<f64> {
    let mut x = c.to_vec();
    for i in 0..n {
        let mut v = x[i];
        for j in 0..i {
            v -= r[j + i * n] * x[j];
        }
        x[i] = v / r[i + i * n];
    }
    x
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

/// Lawson and Hanson's NNLS: `min ‖F u − eₙ‖`, `u ≥ 0`, `F` `rows × cols` column-major and
/// `eₙ` the last unit vector; `None` if the iteration does not end.
fn nnls(f: &[f64], rows: usize, cols: usize) -> Option<Vec<f64>> {
    let col = |j: usize| &f[j * rows..(j + 1) * rows];
    let norm = f.iter().map(|v| v * v).sum::<f64>().sqrt();
    let tol = 10.0 * f64::EPSILON * norm.max(1.0) * rows.max(cols) as f64;
    let mut u = vec![0.0; cols];
    let mut passive = vec![false; cols];
    let residual = |u: &[f64]| {
        let mut r = vec![0.0; rows];
        r[rows - 1] = 1.0;
        for (j, &uj) in u.iter().enumerate() {
            for (ri, fi) in r.iter_mut().zip(col(j)) {
                *ri -= fi * uj;
            }
        }
        r
    };
    for _ in 0..3 * cols + 10 {
        let r = residual(&u);
        let best = (0..cols)
            .filter(|&j| !passive[j])
            .map(|j| (j, dot(col(j), &r)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let Some((t, grad)) = best else {
            return Some(u);
        };
        if grad <= tol {
            return Some(u);
        }
        passive[t] = true;
        let mut inner = 0;
        loop {
            inner += 1;
            if inner > 3 * cols + 10 {
                return None;
            }
            let set: Vec<usize> = (0..cols).filter(|&j| passive[j]).collect();
            let sub: Vec<f64> = set.iter().flat_map(|&j| col(j).iter().copied()).collect();
            let mut e = vec![0.0; rows];
            e[rows - 1] = 1.0;
            let z = svd::svd(&sub, rows, set.len()).solve(&e, 1e-12);
            if z.iter().all(|&v| v > 0.0) {
                for (&j, &v) in set.iter().zip(&z) {
                    u[j] = v;
                }
                break;
            }
            let alpha = set
                .iter()
                .zip(&z)
                .filter(|&(_, &zj)| zj <= 0.0)
                .map(|(&j, &zj)| u[j] / (u[j] - zj))
                .fold(f64::INFINITY, f64::min);
            for (&j, &zj) in set.iter().zip(&z) {
                u[j] += alpha * (zj - u[j]);
                if u[j] <= tol {
                    u[j] = 0.0;
                    passive[j] = false;
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pchip::{Part, eval};

    fn samples(f: impl Fn(f64) -> f64, n: usize, a: f64, b: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let x = a + (b - a) * i as f64 / (n - 1) as f64;
                (x, f(x))
            })
            .collect()
    }

    #[test]
    fn a_line_and_a_monotone_cubic_are_reproduced() {
        let line = samples(|x| 40.0 - 2500.0 * x, 30, -0.02, 0.05);
        let k = fit(&line, 5).unwrap();
        for x in [-0.03, -0.02, 0.0, 0.013, 0.05, 0.08] {
            assert!((eval(&k, Part::Value, x) - (40.0 - 2500.0 * x)).abs() < 1e-9);
            assert!((eval(&k, Part::Slope, x) + 2500.0).abs() < 1e-7);
        }
        let cubic = |x: f64| x + x * x * x;
        let k = fit(&samples(cubic, 25, 0.0, 2.0), 4).unwrap();
        // The curvature of the last point is the linear extension's, 0.
        for x in [0.0, 0.3, 0.9, 1.41, 1.99] {
            assert!((eval(&k, Part::Value, x) - cubic(x)).abs() < 1e-11, "{x}");
            assert!((eval(&k, Part::Slope, x) - (1.0 + 3.0 * x * x)).abs() < 1e-9);
            assert!((eval(&k, Part::Curvature, x) - 6.0 * x).abs() < 1e-8);
        }
        assert!((eval(&k, Part::Value, 2.0) - 10.0).abs() < 1e-11);
    }

    #[test]
    fn the_slope_map_is_c2_and_too_few_points_are_refused() {
        let (k, h) = (6, 0.2);
        let rows = slope_map(k, h);
        let w: Vec<f64> = (0..k + 2).map(|i| ((i * 7) % 5) as f64 - 1.5).collect();
        let d: Vec<f64> = rows.iter().map(|r| dot(r, &w)).collect();
        for i in 1..k - 1 {
            let left = (-6.0 * (w[i] - w[i - 1]) / h + 2.0 * d[i - 1] + 4.0 * d[i]) / h;
            let right = (6.0 * (w[i + 1] - w[i]) / h - 4.0 * d[i] - 2.0 * d[i + 1]) / h;
            assert!((left - right).abs() < 1e-10);
        }
        let few = samples(|x| x, 5, 0.0, 1.0);
        assert_eq!(
            fit(&few, 4),
            Err(FitError::TooFewPoints {
                points: 5,
                needed: 6
            })
        );
        // Eight points, all in the first knot interval of seven: undetermined.
        let mut bunched = samples(|x| x, 8, 0.0, 0.1);
        bunched.push((1.0, 1.0));
        assert_eq!(fit(&bunched, 7), Err(FitError::Undetermined));
    }
}
