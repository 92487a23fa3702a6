//! Tabulated force laws at run time: the piecewise-cubic Hermite interpolant `T(x)` of a table of
//! measured points, its derivatives and its integral, as the generated code of a model calls them.
//!
//! A table is a slice of knots `[xᵢ, yᵢ, dᵢ, Iᵢ]`, abscissae strictly increasing: the value `yᵢ`
//! and slope `dᵢ` of `T` at `xᵢ`, and `Iᵢ = ∫_{x₀}^{xᵢ} T`. The model compiler builds them from
//! the points of a `table` declaration (monotone slopes after Fritsch and Carlson, the integrals
//! exactly); this module only evaluates. On `[xᵢ, xᵢ₊₁]`, with `h = xᵢ₊₁ − xᵢ`, `s = x − xᵢ`,
//! `Δ = (yᵢ₊₁ − yᵢ)/h`:
//!
//! `T(x) = yᵢ + dᵢ s + c₂ s² + c₃ s³`, `c₂ = (3Δ − 2dᵢ − dᵢ₊₁)/h`, `c₃ = (dᵢ + dᵢ₊₁ − 2Δ)/h²`,
//!
//! the cubic with those end values and slopes, so `T` is C¹. Its derivatives are those of the
//! cubic: `T'` is continuous but has corners at the knots and `T''` jumps there (one-sided
//! values: at a knot the piece to its right is used). `∫_{x₀}^{x} T = Iᵢ + yᵢ s + dᵢ s²/2 + c₂ s³/3
//! + c₃ s⁴/4`. Outside `[x₀, xₙ]` the law is extended linearly with the end slope,
//! `T(x) = y₀ + d₀ (x − x₀)` below and `yₙ + dₙ (x − xₙ)` above, which keeps `T` C¹ there too.
//!
//! These functions never panic: an empty table reads 0, a NaN abscissa gives NaN.
//!
//! The straight extension is a rule, not a measurement: [`TableRange`] is the measured range of
//! each table a model uses as a force law, which a simulation checks its samples against.

/// A table used as a force law, and its measured range: the simulation warns when the law's
/// argument leaves it ([`crate::Model::table_arguments`]), where the law is the straight
/// extension of the measured curve rather than a measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRange {
    /// The table.
    pub table: String,
    /// The force element whose law it is.
    pub element: String,
    /// The table's first abscissa (SI).
    pub min: f64,
    /// Its last abscissa (SI).
    pub max: f64,
    /// The SI unit of the argument: a spring's deflection (`m`, or `1` for an angle) or a
    /// damper's rate (`m/s`, `1/s`).
    pub unit: String,
}

/// One knot: abscissa, value, slope and the integral of the interpolant from the first abscissa.
pub type Knot = [f64; 4];

/// The cubic piece of `T` at `x`: `(s, y, d, c₂, c₃, I)` with `T = y + d s + c₂ s² + c₃ s³` and
/// `∫_{x₀}^{x} T = I + y s + d s²/2 + c₂ s³/3 + c₃ s⁴/4`.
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
    // The last knot at or left of x; NaN compares false and lands on the first piece.
    let i = knots
        .partition_point(|k| k[0] <= x)
        .saturating_sub(1)
        .min(knots.len() - 2);
    let ([x0, y0, d0, i0], [x1, y1, d1, _]) = (knots[i], knots[i + 1]);
    let h = x1 - x0;
    let delta = (y1 - y0) / h;
    let c2 = (3.0 * delta - 2.0 * d0 - d1) / h;
    let c3 = (d0 + d1 - 2.0 * delta) / (h * h);
    [x - x0, y0, d0, c2, c3, i0]
}

/// `T(x)`.
pub fn value(knots: &[Knot], x: f64) -> f64 {
    let [s, y, d, c2, c3, _] = piece(knots, x);
    y + s * (d + s * (c2 + s * c3))
}

/// `T'(x)`, continuous, with corners at the knots.
pub fn slope(knots: &[Knot], x: f64) -> f64 {
    let [s, _, d, c2, c3, _] = piece(knots, x);
    d + s * (2.0 * c2 + 3.0 * s * c3)
}

/// `T''(x)`, piecewise linear, jumping at the knots (the value of the piece to the right).
pub fn curvature(knots: &[Knot], x: f64) -> f64 {
    let [s, _, _, c2, c3, _] = piece(knots, x);
    2.0 * c2 + 6.0 * s * c3
}

/// `T'''(x)`, piecewise constant.
pub fn third(knots: &[Knot], x: f64) -> f64 {
    6.0 * piece(knots, x)[4]
}

/// `∫_{x₀}^{x} T`, exact for the interpolant and its linear extensions.
pub fn integral(knots: &[Knot], x: f64) -> f64 {
    let [s, y, d, c2, c3, i] = piece(knots, x);
    i + s * (y + s * (d / 2.0 + s * (c2 / 3.0 + s * c3 / 4.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hermite cubic through (0, 0) with slope 1 and (2, 4) with slope 3 is `x + x²/2`:
    /// checked against that closed form inside, and on the linear extensions outside.
    #[test]
    fn one_piece_is_the_hermite_cubic_and_extends_linearly() {
        // T = s + s²/2 on [0, 2]: T(2) = 4, T'(2) = 3, ∫₀² T = 2 + 4/3.
        let k = [[0.0, 0.0, 1.0, 0.0], [2.0, 4.0, 3.0, 2.0 + 4.0 / 3.0]];
        for x in [0.0, 0.5, 1.3, 1.999] {
            assert!((value(&k, x) - (x + x * x / 2.0)).abs() < 1e-14);
            assert!((slope(&k, x) - (1.0 + x)).abs() < 1e-14);
            assert!((curvature(&k, x) - 1.0).abs() < 1e-14);
            assert!(third(&k, x).abs() < 1e-14);
            assert!((integral(&k, x) - (x * x / 2.0 + x * x * x / 6.0)).abs() < 1e-14);
        }
        assert_eq!(value(&k, 3.0), 4.0 + 3.0);
        assert_eq!(slope(&k, 3.0), 3.0);
        assert_eq!(curvature(&k, 3.0), 0.0);
        assert!((integral(&k, 3.0) - (2.0 + 4.0 / 3.0 + 4.0 + 1.5)).abs() < 1e-14);
        assert_eq!(value(&k, -1.0), -1.0);
        assert_eq!(integral(&k, -1.0), 0.5);
        assert!(value(&k, f64::NAN).is_nan());
        assert_eq!(value(&[], 1.0), 0.0);
    }
}
