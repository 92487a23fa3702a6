//! Physical dimensions and units.
//!
//! A dimension is `kg^a m^b s^c`, kept as the exponents `(a, b, c)`. Angles are dimensionless: a
//! radian is 1 and a degree π/180. A unit as written (`N*m/rad`, `m/s^2`) has a dimension and a
//! factor to SI, so `35 deg` is stored as 0.6109 and `20 mm` as 0.02.
//!
//! Exponents are kept within ±[`MAX_EXPONENT`] by the checked operations that build dimensions
//! from what the model writes (units, products, quotients, powers), so that the few fixed
//! derivations on top of them (a stiffness is an energy per measure squared) cannot overflow.

use crate::ast::Unit;
use crate::diag::Diagnostic;
use std::fmt;

/// Largest exponent of a base unit in any dimension: far beyond any physical quantity, far
/// below where `i32` arithmetic on a few of them could overflow.
pub const MAX_EXPONENT: i32 = 1 << 20;

/// Exponents of kilogram, metre and second.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dim(pub [i32; 3]);

impl Dim {
    pub const NONE: Dim = Dim([0, 0, 0]);
    pub const MASS: Dim = Dim([1, 0, 0]);
    pub const LENGTH: Dim = Dim([0, 1, 0]);
    pub const TIME: Dim = Dim([0, 0, 1]);
    pub const ENERGY: Dim = Dim([1, 2, -2]);
    pub const POWER: Dim = Dim([1, 2, -3]);
    pub const ACCELERATION: Dim = Dim([0, 1, -2]);
    pub const INERTIA: Dim = Dim([1, 2, 0]);

    /// `self · o`, `None` if an exponent leaves ±[`MAX_EXPONENT`].
    pub fn checked_mul(self, o: Dim) -> Option<Dim> {
        Dim::checked(|i| i64::from(self.0[i]) + i64::from(o.0[i]))
    }

    /// `self / o`, `None` if an exponent leaves ±[`MAX_EXPONENT`].
    pub fn checked_div(self, o: Dim) -> Option<Dim> {
        Dim::checked(|i| i64::from(self.0[i]) - i64::from(o.0[i]))
    }

    /// `selfⁿ`, `None` if an exponent leaves ±[`MAX_EXPONENT`].
    pub fn checked_pow(self, n: i32) -> Option<Dim> {
        Dim::checked(|i| i64::from(self.0[i]) * i64::from(n))
    }

    fn checked(e: impl Fn(usize) -> i64) -> Option<Dim> {
        let mut d = [0; 3];
        for (i, x) in d.iter_mut().enumerate() {
            let v = e(i);
            if v.abs() > i64::from(MAX_EXPONENT) {
                return None;
            }
            *x = v as i32;
        }
        Some(Dim(d))
    }

    /// `self · o` of dimensions within ±[`MAX_EXPONENT`] (a fixed derivation).
    pub fn mul(self, o: Dim) -> Dim {
        Dim([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }

    /// `self / o` of dimensions within ±[`MAX_EXPONENT`] (a fixed derivation).
    pub fn div(self, o: Dim) -> Dim {
        Dim([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }

    /// `selfⁿ` for a small fixed `n` of a dimension within ±[`MAX_EXPONENT`].
    pub fn pow(self, n: i32) -> Dim {
        Dim([self.0[0] * n, self.0[1] * n, self.0[2] * n])
    }

    /// The square root, if every exponent is even.
    pub fn sqrt(self) -> Option<Dim> {
        if self.0.iter().all(|e| e % 2 == 0) {
            Some(Dim([self.0[0] / 2, self.0[1] / 2, self.0[2] / 2]))
        } else {
            None
        }
    }
}

impl fmt::Display for Dim {
    /// In the most familiar named unit where there is one (`N`, `J`, `N/m`), else in base units.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(name) = NAMED.iter().find(|(_, d)| d == self).map(|(n, _)| n) {
            return f.write_str(name);
        }
        let names = ["kg", "m", "s"];
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (n, &e) in names.iter().zip(&self.0) {
            let part = |e: i32| {
                if e == 1 {
                    n.to_string()
                } else {
                    format!("{n}^{e}")
                }
            };
            if e > 0 {
                num.push(part(e));
            } else if e < 0 {
                den.push(part(-e));
            }
        }
        let num = if num.is_empty() {
            "1".to_string()
        } else {
            num.join(" ")
        };
        match den.len() {
            0 => f.write_str(&num),
            1 => write!(f, "{num}/{}", den[0]),
            _ => write!(f, "{num}/({})", den.join(" ")),
        }
    }
}

/// Dimensions with a familiar name, used when printing.
const NAMED: &[(&str, Dim)] = &[
    ("1 (dimensionless)", Dim([0, 0, 0])),
    ("kg", Dim([1, 0, 0])),
    ("m", Dim([0, 1, 0])),
    ("s", Dim([0, 0, 1])),
    ("1/s", Dim([0, 0, -1])),
    ("m/s", Dim([0, 1, -1])),
    ("m/s^2", Dim([0, 1, -2])),
    ("N", Dim([1, 1, -2])),
    ("J (N m)", Dim([1, 2, -2])),
    ("W", Dim([1, 2, -3])),
    ("N/m", Dim([1, 0, -2])),
    ("N s/m", Dim([1, 0, -1])),
    ("N/m^3", Dim([1, -2, -2])),
    ("kg m^2", Dim([1, 2, 0])),
    ("N m s", Dim([1, 2, -1])),
];

/// The units a model file may use: name, dimension, factor to SI.
const UNITS: &[(&str, Dim, f64)] = &[
    ("kg", Dim([1, 0, 0]), 1.0),
    ("g", Dim([1, 0, 0]), 1e-3),
    ("t", Dim([1, 0, 0]), 1e3),
    ("m", Dim([0, 1, 0]), 1.0),
    ("cm", Dim([0, 1, 0]), 1e-2),
    ("mm", Dim([0, 1, 0]), 1e-3),
    ("km", Dim([0, 1, 0]), 1e3),
    ("s", Dim([0, 0, 1]), 1.0),
    ("ms", Dim([0, 0, 1]), 1e-3),
    ("min", Dim([0, 0, 1]), 60.0),
    ("h", Dim([0, 0, 1]), 3600.0),
    ("Hz", Dim([0, 0, -1]), 1.0),
    ("N", Dim([1, 1, -2]), 1.0),
    ("kN", Dim([1, 1, -2]), 1e3),
    ("J", Dim([1, 2, -2]), 1.0),
    ("W", Dim([1, 2, -3]), 1.0),
    ("Pa", Dim([1, -1, -2]), 1.0),
    ("rad", Dim([0, 0, 0]), 1.0),
    ("deg", Dim([0, 0, 0]), std::f64::consts::PI / 180.0),
];

/// The dimension and SI factor of a unit as written.
pub fn resolve(unit: &Unit) -> Result<(Dim, f64), Diagnostic> {
    let mut dim = Dim::NONE;
    let mut factor = 1.0;
    for (name, power) in &unit.factors {
        let Some(&(_, d, f)) = UNITS.iter().find(|(n, _, _)| *n == name.name) else {
            let known: Vec<&str> = UNITS.iter().map(|u| u.0).collect();
            return Err(
                Diagnostic::new(name.span, format!("unknown unit `{}`", name.name)).with_hint(
                    format!(
                        "known units: {}; combine them with `*`, `/` and `^`, write `1` for none",
                        known.join(", ")
                    ),
                ),
            );
        };
        let Some(next) = d.checked_pow(*power).and_then(|p| dim.checked_mul(p)) else {
            return Err(Diagnostic::new(
                name.span,
                format!(
                    "the exponent of `{}` in `{}` is out of range (at most {MAX_EXPONENT} in size)",
                    name.name, unit.text
                ),
            ));
        };
        dim = next;
        factor *= f.powi(*power);
    }
    if !factor.is_finite() || factor == 0.0 {
        return Err(Diagnostic::new(
            unit.span,
            format!(
                "the unit `{}` is out of range: its factor to SI is {factor:e}",
                unit.text
            ),
        )
        .with_hint("use a unit whose powers are those of a physical quantity"));
    }
    Ok((dim, factor))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ast::Ident;
    use crate::diag::Span;

    fn unit(parts: &[(&str, i32)]) -> Unit {
        Unit {
            factors: parts
                .iter()
                .map(|(n, p)| {
                    (
                        Ident {
                            name: n.to_string(),
                            span: Span::default(),
                        },
                        *p,
                    )
                })
                .collect(),
            span: Span::default(),
            text: String::new(),
        }
    }

    #[test]
    fn derived_units() {
        let (d, f) = resolve(&unit(&[("N", 1), ("m", 1), ("rad", -1)])).expect("known");
        assert_eq!(d, Dim::ENERGY);
        assert_eq!(f, 1.0);
        let (d, f) = resolve(&unit(&[("deg", 1)])).expect("known");
        assert_eq!(d, Dim::NONE);
        assert!((f * 180.0 - std::f64::consts::PI).abs() < 1e-15);
        let (d, f) = resolve(&unit(&[("mm", 1), ("ms", -2)])).expect("known");
        assert_eq!(d, Dim::ACCELERATION);
        assert!((f - 1e3).abs() < 1e-9);
    }

    #[test]
    fn unknown_unit_names_the_known_ones() {
        let e = resolve(&unit(&[("furlong", 1)])).unwrap_err();
        assert!(e.message.contains("furlong"));
        assert!(e.hint.unwrap_or_default().contains("kg"));
    }

    #[test]
    fn display() {
        assert_eq!(Dim([0, 1, -1]).to_string(), "m/s");
        assert_eq!(Dim([2, 1, -4]).to_string(), "kg^2 m/s^4");
        assert_eq!(Dim([1, -2, -1]).to_string(), "kg/(m^2 s)");
        assert_eq!(Dim::ENERGY.to_string(), "J (N m)");
    }
}
