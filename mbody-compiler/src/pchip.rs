//! The interpolant of a table of measured points: monotone piecewise-cubic Hermite interpolation
//! (PCHIP), built at compile time, and its evaluation for the compiler's own constant folding
//! and checks.
//!
//! Points `(xᵢ, yᵢ)`, `x` strictly increasing, secant slopes `Δᵢ = (yᵢ₊₁ − yᵢ)/hᵢ`,
//! `hᵢ = xᵢ₊₁ − xᵢ`. The slopes at the knots are Fritsch and Carlson's monotone choice in the
//! form of Fritsch and Butland (as in SciPy's `PchipInterpolator`):
//! - inside, `dᵢ = 0` where `Δᵢ₋₁ Δᵢ ≤ 0` (a local extremum of the data stays one), else the
//!   weighted harmonic mean `dᵢ = (w₁ + w₂)/(w₁/Δᵢ₋₁ + w₂/Δᵢ)`, `w₁ = 2hᵢ + hᵢ₋₁`,
//!   `w₂ = hᵢ + 2hᵢ₋₁`;
//! - at the ends, the one-sided three-point slope `d₀ = ((2h₀ + h₁)Δ₀ − h₀Δ₁)/(h₀ + h₁)`, set to 0
//!   if its sign differs from `Δ₀`'s and to `3Δ₀` if `Δ₀` and `Δ₁` differ in sign and
//!   `|d₀| > 3|Δ₀|` (likewise at the last knot); with two points, `d = Δ₀`.
//!
//! Each interval is the Hermite cubic with those end values and slopes, so the interpolant `T` is
//! C¹, monotone on every interval where the data are, and reproduces a straight line exactly.
//! Its stiffness `T'` is only C⁰: it has corners at the knots, and `T''` jumps there. Anything
//! that differentiates the stiffness (parameter and configuration sensitivities of modes, the
//! rate of change of `K`) sees those jumps; the one-sided value to the right of a knot is used.
//! Outside the measured range `T` is extended linearly with its end slope. The knots carry the
//! integral `Iᵢ = ∫_{x₀}^{xᵢ} T`, exact, so that a potential is the interpolant's own integral.
//!
//! A table of a rate (a damper's law, [`rate_knots`]) differs at a point at `v = 0` between
//! intervals of different slopes `s₋ ≠ s₊`: its slope there is their mean `(s₋ + s₊)/2`
//! (limited to `3 min(|s₋|, |s₊|)`), the equivalent linear damping of the two-slope law by
//! harmonic balance, which the linear analyses then use as the tangent at rest.
//!
//! The same evaluation is `mbody_core::table`, which the generated code and the evaluated model
//! call; this copy lets the compiler fold and check expressions without depending on the runtime
//! (the model feature's tape test checks that both agree).

/// One knot: abscissa, value, slope, and the integral of the interpolant from the first knot.
pub type Knot = [f64; 4];

/// The knots of the PCHIP interpolant through `points` (at least two, abscissae strictly
/// increasing, all finite: the caller checks), or `None` if a derived number overflows.
pub fn knots(points: &[(f64, f64)]) -> Option<Vec<Knot>> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let h: Vec<f64> = points.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let delta: Vec<f64> = points
        .windows(2)
        .zip(&h)
        .map(|(w, h)| (w[1].1 - w[0].1) / h)
        .collect();
    let mut d = vec![0.0; n];
    if n == 2 {
        d = vec![delta[0]; 2];
    } else {
        for i in 1..n - 1 {
            let (a, b) = (delta[i - 1], delta[i]);
            if (a > 0.0 && b > 0.0) || (a < 0.0 && b < 0.0) {
                let w1 = 2.0 * h[i] + h[i - 1];
                let w2 = h[i] + 2.0 * h[i - 1];
                d[i] = (w1 + w2) / (w1 / a + w2 / b);
            }
        }
        d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
        d[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    }
    let (x, y): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    hermite(&x, &y, &d)
}

/// The knots of the piecewise-cubic Hermite curve with values `y` and slopes `d` at the
/// abscissae `x` (strictly increasing, equal lengths), each with the exact integral of the curve
/// from the first; `None` if a number is not finite.
pub fn hermite(x: &[f64], y: &[f64], d: &[f64]) -> Option<Vec<Knot>> {
    let n = x.len();
    let mut out = Vec::with_capacity(n);
    let mut integral = 0.0;
    for i in 0..n {
        out.push([x[i], y[i], d[i], integral]);
        if i + 1 < n {
            let [s, y0, dd, c2, c3, i0] =
                piece_on(&out[i], (x[i + 1], y[i + 1]), d[i + 1], x[i + 1] - x[i]);
            integral = integrate(s, y0, dd, c2, c3, i0);
        }
    }
    let finite = out.iter().flatten().all(|v| v.is_finite());
    finite.then_some(out)
}

/// The one-sided slopes of a rate table at a point at `v = 0`, and the slope its interpolant is
/// given there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kink {
    /// The secant slope of the interval below 0.
    pub below: f64,
    /// The secant slope of the interval above 0.
    pub above: f64,
    /// The interpolant's slope at 0: the mean of the two, or 3 times the smaller.
    pub slope: f64,
    /// Whether the mean was limited to 3 times the smaller slope.
    pub limited: bool,
}

/// The knots of a rate table (a damper's law): PCHIP, except that at a point at `v = 0` with
/// different slopes `s₋`, `s₊` of the intervals on either side (a damper whose compression and
/// rebound differ), the slope is their mean `(s₋ + s₊)/2`, the harmonic-balance equivalent
/// coefficient of the two-slope law (the first harmonic of `s± v` under `v = V cos ωt` is
/// `(s₋ + s₊)/2 · V cos ωt` at every amplitude), instead of Fritsch and Butland's harmonic
/// mean, so that the linear analyses, which use the tangent at rest, damp as the measured
/// law does over a cycle. The mean is limited to `3 min(|s₋|, |s₊|)` (with their sign), which
/// keeps both pieces monotone (Fritsch and Carlson's square `α, β ≤ 3`), and is 0 where the
/// slopes differ in sign, as in PCHIP.
pub fn rate_knots(points: &[(f64, f64)]) -> Option<(Vec<Knot>, Option<Kink>)> {
    let knots = knots(points)?;
    let at = points.iter().position(|p| p.0 == 0.0);
    let Some(i) = at.filter(|&i| i > 0 && i + 1 < points.len()) else {
        return Some((knots, None));
    };
    let secant = |a: (f64, f64), b: (f64, f64)| (b.1 - a.1) / (b.0 - a.0);
    let below = secant(points[i - 1], points[i]);
    let above = secant(points[i], points[i + 1]);
    if below == above {
        return Some((knots, None));
    }
    let (slope, limited) = if below * above <= 0.0 {
        (0.0, false)
    } else {
        let mean = (below + above) / 2.0;
        let cap = 3.0 * below.abs().min(above.abs());
        if mean.abs() > cap {
            (cap.copysign(mean), true)
        } else {
            (mean, false)
        }
    };
    let x: Vec<f64> = knots.iter().map(|k| k[0]).collect();
    let y: Vec<f64> = knots.iter().map(|k| k[1]).collect();
    let mut d: Vec<f64> = knots.iter().map(|k| k[2]).collect();
    d[i] = slope;
    let kink = Kink {
        below,
        above,
        slope,
        limited,
    };
    hermite(&x, &y, &d).map(|k| (k, Some(kink)))
}

/// The one-sided three-point slope at an end, kept monotone.
fn end_slope(h0: f64, h1: f64, delta0: f64, delta1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * delta0 - h0 * delta1) / (h0 + h1);
    if d.signum() != delta0.signum() || delta0 == 0.0 {
        0.0
    } else if delta0.signum() != delta1.signum() && d.abs() > 3.0 * delta0.abs() {
        3.0 * delta0
    } else {
        d
    }
}

/// The cubic piece from `k` to the point `next` with slope `d1` over `h`, at its right end.
fn piece_on(k: &Knot, next: (f64, f64), d1: f64, h: f64) -> [f64; 6] {
    let [_, y0, d0, i0] = *k;
    let delta = (next.1 - y0) / h;
    let c2 = (3.0 * delta - 2.0 * d0 - d1) / h;
    let c3 = (d0 + d1 - 2.0 * delta) / (h * h);
    [h, y0, d0, c2, c3, i0]
}

fn integrate(s: f64, y: f64, d: f64, c2: f64, c3: f64, i: f64) -> f64 {
    i + s * (y + s * (d / 2.0 + s * (c2 / 3.0 + s * c3 / 4.0)))
}

/// The piece of `T` at `x`: `(s, y, d, c₂, c₃, I)`, as in `mbody_core::table`.
fn piece(knots: &[Knot], x: f64) -> [f64; 6] {
    let (Some(first), Some(last)) = (knots.first(), knots.last()) else {
        return [0.0; 6];
    };
    if knots.len() == 1 || x < first[0] {
        return [x - first[0], first[1], first[2], 0.0, 0.0, first[3]];
    }
    if x >= last[0] {
        return [x - last[0], last[1], last[2], 0.0, 0.0, last[3]];
    }
    let i = knots
        .partition_point(|k| k[0] <= x)
        .saturating_sub(1)
        .min(knots.len() - 2);
    let next = (knots[i + 1][0], knots[i + 1][1]);
    let mut p = piece_on(&knots[i], next, knots[i + 1][2], next.0 - knots[i][0]);
    p[0] = x - knots[i][0];
    p
}

/// Which function of the interpolant a graph node computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// `∫_{x₀}^{x} T`.
    Integral,
    /// `T`.
    Value,
    /// `T'`.
    Slope,
    /// `T''`.
    Curvature,
    /// `T'''`, piecewise constant.
    Third,
}

impl Part {
    /// The derivative's part; `None` for the derivative of `T'''`, which is zero between knots.
    pub fn derivative(self) -> Option<Part> {
        match self {
            Part::Integral => Some(Part::Value),
            Part::Value => Some(Part::Slope),
            Part::Slope => Some(Part::Curvature),
            Part::Curvature => Some(Part::Third),
            Part::Third => None,
        }
    }

    /// The name of the function of `mbody_core::table` that computes this part.
    pub fn runtime_name(self) -> &'static str {
        match self {
            Part::Integral => "integral",
            Part::Value => "value",
            Part::Slope => "slope",
            Part::Curvature => "curvature",
            Part::Third => "third",
        }
    }
}

/// One part of the interpolant at `x`.
pub fn eval(knots: &[Knot], part: Part, x: f64) -> f64 {
    let [s, y, d, c2, c3, i] = piece(knots, x);
    match part {
        Part::Integral => integrate(s, y, d, c2, c3, i),
        Part::Value => y + s * (d + s * (c2 + s * c3)),
        Part::Slope => d + s * (2.0 * c2 + 3.0 * s * c3),
        Part::Curvature => 2.0 * c2 + 6.0 * s * c3,
        Part::Third => 6.0 * c3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_line_is_reproduced() {
        let pts: Vec<(f64, f64)> = [0.0, 0.1, 0.35, 0.4, 1.0]
            .iter()
            .map(|&x| (x, 3.0 * x - 1.0))
            .collect();
        let k = knots(&pts).expect("finite");
        for x in [-0.5, 0.0, 0.05, 0.2, 0.39, 0.7, 1.0, 2.0] {
            assert!((eval(&k, Part::Value, x) - (3.0 * x - 1.0)).abs() < 1e-14);
            assert!((eval(&k, Part::Slope, x) - 3.0).abs() < 1e-13);
            assert!(eval(&k, Part::Curvature, x).abs() < 1e-11);
            let exact = 1.5 * x * x - x;
            assert!((eval(&k, Part::Integral, x) - exact).abs() < 1e-14);
        }
    }

    /// A rate table's slope at 0 is the mean of its secants there (2400 between 1800 and 3000),
    /// limited to 3 times the smaller (3 × 100 for 100 and 1000), 0 where they differ in sign;
    /// the other slopes and a table without a point at 0 are PCHIP's, and the integrals follow.
    #[test]
    fn a_rate_tables_kink_at_zero_gets_the_mean_slope() {
        let shock = [
            (-0.2, -350.0),
            (-0.1, -180.0),
            (0.0, 0.0),
            (0.1, 300.0),
            (0.2, 560.0),
        ];
        let (k, kink) = rate_knots(&shock).expect("finite");
        let plain = knots(&shock).expect("finite");
        assert_eq!(k[2][2], 2400.0);
        assert!((plain[2][2] - 2.0 / (1.0 / 1800.0 + 1.0 / 3000.0)).abs() < 1e-9);
        for i in [0, 1, 3, 4] {
            assert_eq!(k[i][2], plain[i][2]);
        }
        let kink = kink.expect("a kink");
        assert!(kink.below == 1800.0 && kink.above == 3000.0 && !kink.limited);
        let exact = integrate(
            0.1,
            0.0,
            2400.0,
            (3.0 * 3000.0 - 2.0 * 2400.0 - k[3][2]) / 0.1,
            (2400.0 + k[3][2] - 2.0 * 3000.0) / 0.01,
            k[2][3],
        );
        assert!((k[3][3] - exact).abs() < 1e-12);
        let steep = [(-0.1, -10.0), (0.0, 0.0), (0.1, 100.0)];
        let (k, kink) = rate_knots(&steep).expect("finite");
        assert_eq!(k[1][2], 300.0);
        assert!(kink.expect("a kink").limited);
        let turn = [(-0.1, 10.0), (0.0, 0.0), (0.1, 100.0)];
        assert_eq!(rate_knots(&turn).expect("finite").0[1][2], 0.0);
        let off = [(-0.1, -180.0), (0.05, 150.0), (0.1, 300.0)];
        let (k, kink) = rate_knots(&off).expect("finite");
        assert!(kink.is_none() && k == knots(&off).expect("finite"));
    }

    #[test]
    fn an_extremum_of_the_data_stays_flat_and_overflow_is_refused() {
        let k = knots(&[(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)]).expect("finite");
        assert_eq!(k[1][2], 0.0);
        assert!(knots(&[(0.0, -1e308), (1e-300, 1e308)]).is_none());
        assert!(knots(&[(0.0, 1.0)]).is_none());
    }
}
