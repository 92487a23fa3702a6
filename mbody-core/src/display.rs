//! The text of results: `Display` for what users print, one rounding rule and one unit display.
//!
//! **Numbers.** [`significant`] writes a number to significant digits: fixed notation when the
//! rounded value `v` has `1e-3 ≤ |v| < 1e6` (every digit before the point shown), else
//! `d.ddde-N`. It rounds the double's exact decimal expansion, ties away from zero (`0.125` to
//! two digits is `0.13`, `2.5` to one is `3`, and `0.95` to one is `0.9` because that double is
//! 0.94999…), the rule of JavaScript's `toFixed`/`toExponential`, so the report and the page show
//! the same digits. The `Display` impls below use it with the formatter's precision as the digit
//! count (`{:.4}` gives four significant digits) and [`DIGITS`] without one.
//!
//! **Units.** [`unit`] is the unit a symbol's SI value is shown in: the SI unit, but `rad` for an
//! angle (SI `1`, written in `rad` or `deg`), `-` for another dimensionless value, and per
//! radian (`N m/rad`, `N m s/rad`) what the model file writes per angle where SI would say `J`
//! or `N m s`. [`force_unit`] is the unit of the generalized force `∂V/∂qᵢ` of a coordinate
//! (`N` for a length, `N m` for an angle).
//!
//! **Results.** [`Equilibrium`] (its coordinates with units through [`Equilibrium::with_units`],
//! the residual, the pinned coordinates and their residuals, lifted contacts), [`UndampedModes`]
//! (the frequency table), [`DampedModes`] and [`DampedShapes`] (poles, `ζ`, `f_d`, `f_n`, every
//! unstable or overdamped pole said so), and the verdicts [`StaticStability`],
//! [`DynamicStability`] and [`Stability`].

use std::fmt;

use nalgebra::Complex;

use crate::damped::DampedShapes;
use crate::equilibrium::Equilibrium;
use crate::model::{ModelInfo, Symbol};
use crate::modes::{DampedModes, ModeKind, UndampedModes};
use crate::stability::{
    DynamicStability, DynamicVerdict, Stability, StaticStability, StaticVerdict,
};

/// Significant digits of a result's numbers when the formatter gives no precision.
pub const DIGITS: usize = 6;

/// Largest digit count [`significant`] honours (as JavaScript's `toFixed` does).
pub const MAX_DIGITS: usize = 100;

/// `|x|`'s exact decimal digits `d₀d₁…` (`d₀ ≠ 0`) and the exponent `e` of `d₀.d₁… × 10ᵉ`,
/// for finite non-zero `x`. 780 digits hold every double's expansion (at most 767).
fn exact_digits(x: f64) -> (Vec<u8>, i32) {
    let text = format!("{:.779e}", x.abs());
    let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
    let digits = mantissa
        .bytes()
        .filter(u8::is_ascii_digit)
        .map(|b| b - b'0')
        .collect();
    (digits, exponent.parse().unwrap_or(0))
}

/// `digits` (of `d₀.d₁… × 10ᵉ`) rounded to their first `keep` digits, ties (and above) away
/// from zero. A carry into a new leading digit gives `keep + 1` digits and the exponent `e + 1`.
fn round_digits(digits: &[u8], e: i32, keep: usize) -> (Vec<u8>, i32) {
    let mut kept: Vec<u8> = (0..keep)
        .map(|i| digits.get(i).copied().unwrap_or(0))
        .collect();
    if digits.get(keep).is_some_and(|&d| d >= 5) {
        for i in (0..keep).rev() {
            if kept[i] == 9 {
                kept[i] = 0;
            } else {
                kept[i] += 1;
                return (kept, e);
            }
        }
        kept.insert(0, 1);
        return (kept, e + 1);
    }
    (kept, e)
}

/// `x` with `digits` significant digits (1 to [`MAX_DIGITS`]; see the module docs): exact zero
/// is `0`, infinities `inf` and `-inf`, NaN `NaN`.
///
/// ```
/// use mbody_core::display::significant;
/// assert_eq!(significant(0.125, 2), "0.13"); // an exact tie, away from zero
/// assert_eq!(significant(-2.5, 1), "-3");
/// assert_eq!(significant(9.9995, 3), "10.0"); // the rounded value's exponent
/// assert_eq!(significant(123456.7, 3), "123457"); // every digit before the point
/// assert_eq!(significant(0.000123, 3), "1.23e-4");
/// ```
pub fn significant(x: f64, digits: usize) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let digits = digits.clamp(1, MAX_DIGITS);
    let sign = if x < 0.0 { "-" } else { "" };
    let (exact, e0) = exact_digits(x);
    let (m, e) = round_digits(&exact, e0, digits);
    if (-3..6).contains(&e) {
        // Fixed notation: rounded at the place 10^-decimals, which keeps every digit before
        // the point; the rounded value's own exponent `e` then places the point.
        let decimals = (digits as i32 - 1 - e).max(0);
        let (m, e) = round_digits(&exact, e0, (e0 + 1 + decimals).max(0) as usize);
        let text: String = m.iter().map(|d| char::from(b'0' + d)).collect();
        let text = format!("{text:0<width$}", width = (e + 1).max(0) as usize);
        let body = if e >= 0 {
            let (int, frac) = text.split_at((e + 1) as usize);
            if frac.is_empty() {
                int.to_string()
            } else {
                format!("{int}.{frac}")
            }
        } else {
            format!("0.{}{text}", "0".repeat((-e - 1) as usize))
        };
        format!("{sign}{body}")
    } else {
        let text: String = m[..digits].iter().map(|d| char::from(b'0' + d)).collect();
        let (lead, rest) = text.split_at(1);
        let dot = if rest.is_empty() { "" } else { "." };
        format!("{sign}{lead}{dot}{rest}e{e}")
    }
}

/// The unit a symbol's SI value is shown in (see the module docs).
///
/// ```
/// use mbody_core::{Symbol, display::unit};
/// let s = |si: &str, written: &str| Symbol {
///     name: "k".into(), unit: written.into(), si_unit: si.into(), doc: String::new(),
///     default: 0.0, range: None,
/// };
/// assert_eq!(unit(&s("J", "N*m/rad")), "N m/rad");
/// assert_eq!(unit(&s("1", "deg")), "rad");
/// assert_eq!(unit(&s("N/m", "N/m")), "N/m");
/// ```
pub fn unit(s: &Symbol) -> &str {
    let per_angle = s.unit.contains("rad") || s.unit.contains("deg");
    match (s.si_unit.trim(), s.unit.trim()) {
        ("1", "rad" | "deg") => "rad",
        ("J", _) if per_angle => "N m/rad",
        ("N m s", _) if per_angle => "N m s/rad",
        ("1", _) => "-",
        (si, _) => si,
    }
}

/// The unit of the generalized force `∂V/∂q` of a coordinate with the symbol `s`: `N` for a
/// length, `N m` for an angle, else `J/(SI unit)`.
pub fn force_unit(s: &Symbol) -> String {
    match (s.si_unit.trim(), s.unit.trim()) {
        ("m", _) => "N".into(),
        ("1", "rad" | "deg") => "N m".into(),
        ("1", _) => "J".into(),
        (si, _) => format!("J/({si})"),
    }
}

/// The digit count of a formatter: its precision, else [`DIGITS`].
fn digits(f: &fmt::Formatter<'_>) -> usize {
    f.precision().unwrap_or(DIGITS)
}

/// A complex pole as `a ± bi` (the pair) or `a` (a real pole).
fn pole(l: Complex<f64>, d: usize) -> String {
    if l.im == 0.0 {
        significant(l.re, d)
    } else {
        format!("{} ± {}i", significant(l.re, d), significant(l.im.abs(), d))
    }
}

/// An [`Equilibrium`] with the units of its model's coordinates, for printing.
#[derive(Debug, Clone, Copy)]
pub struct WithUnits<'a> {
    equilibrium: &'a Equilibrium,
    info: Option<&'a ModelInfo>,
}

impl Equilibrium {
    /// The equilibrium with the units of `info`'s coordinates (`info` the model's
    /// [`ModelInfo`]), for printing; `Display` of the equilibrium itself shows no units.
    pub fn with_units<'a>(&'a self, info: &'a ModelInfo) -> WithUnits<'a> {
        WithUnits {
            equilibrium: self,
            info: Some(info),
        }
    }
}

impl fmt::Display for WithUnits<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let eq = self.equilibrium;
        let d = digits(f);
        let symbol = |i: usize| {
            self.info
                .and_then(|info| info.coordinates.get(i))
                .filter(|s| s.name == eq.coordinates[i])
        };
        writeln!(
            f,
            "equilibrium: residual |∂V/∂q| {} (SI) after {} Newton–Raphson iteration(s)",
            significant(eq.residual, 3),
            eq.iterations
        )?;
        let width = eq.coordinates.iter().map(|n| n.len()).max().unwrap_or(0);
        for (i, (name, q)) in eq.coordinates.iter().zip(&eq.q).enumerate() {
            let u = symbol(i).map_or("", unit);
            let sep = if u.is_empty() { "" } else { " " };
            write!(f, "  {name:<width$} = {}{sep}{u}", significant(*q, d))?;
            if let Some(p) = eq.pinned.iter().find(|p| p.index == i) {
                let fu = symbol(i).map(force_unit);
                let fu = fu.as_deref().map_or(String::new(), |u| format!(" {u}"));
                write!(
                    f,
                    "  (pinned; its residual ∂V/∂q {}{fu})",
                    significant(p.residual, 3)
                )?;
            }
            writeln!(f)?;
        }
        if let Some(note) = eq.ground_note() {
            writeln!(f, "NOT RESTING ON THE GROUND: {note}")?;
        }
        if let Some(note) = eq.uniqueness_note() {
            writeln!(f, "{note}")?;
        }
        Ok(())
    }
}

impl fmt::Display for Equilibrium {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(
            &WithUnits {
                equilibrium: self,
                info: None,
            },
            f,
        )
    }
}

impl fmt::Display for UndampedModes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = digits(f);
        writeln!(
            f,
            "{:>4}  {:<8}  {:>14}  {:>14}  {:>10}  mostly",
            "mode", "kind", "f (Hz)", "ω (rad/s)", "ζ modal"
        )?;
        for (r, m) in self.modes.iter().enumerate() {
            let (kind, freq, omega) = match m.kind {
                ModeKind::Elastic => (
                    "elastic",
                    significant(m.frequency_hz, d),
                    significant(m.omega, d),
                ),
                ModeKind::Rigid => ("rigid", "0".into(), "0".into()),
                ModeKind::Unstable => ("UNSTABLE", "-".into(), "-".into()),
            };
            let zeta = m.damping_ratio.map_or("-".into(), |z| significant(z, 3));
            let mostly = m.direction.components.first().map_or("", |c| c.0.as_str());
            write!(
                f,
                "{:>4}  {kind:<8}  {freq:>14}  {omega:>14}  {zeta:>10}  {mostly}",
                r + 1
            )?;
            if m.kind == ModeKind::Unstable {
                write!(
                    f,
                    "  (ω² = {} rad²/s²: diverges)",
                    significant(m.omega_squared, d)
                )?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

/// What a pole is: `UNSTABLE` with a positive real part, `overdamped` for a negative real one,
/// else empty.
fn pole_note(l: Complex<f64>) -> &'static str {
    if l.re > 0.0 {
        if l.im == 0.0 {
            "UNSTABLE (diverges)"
        } else {
            "UNSTABLE (grows)"
        }
    } else if l.im == 0.0 {
        "overdamped"
    } else {
        ""
    }
}

/// One pole row: number, `λ`, `ζ`, `f_d`, `f_n`, note.
fn pole_row(
    f: &mut fmt::Formatter<'_>,
    number: usize,
    l: Complex<f64>,
    zeta: f64,
    extra: &str,
) -> fmt::Result {
    let d = digits(f);
    let tau = std::f64::consts::TAU;
    let fd = if l.im == 0.0 {
        "-".into()
    } else {
        significant(l.im.abs() / tau, d)
    };
    write!(
        f,
        "{number:>4}  {:>30}  {:>10}  {fd:>14}  {:>14}  {}{extra}",
        pole(l, d),
        significant(zeta, 3),
        significant(l.norm() / tau, d),
        pole_note(l)
    )
}

/// The header of the pole tables.
fn pole_header(f: &mut fmt::Formatter<'_>, extra: &str) -> fmt::Result {
    writeln!(
        f,
        "{:>4}  {:>30}  {:>10}  {:>14}  {:>14}  {extra}",
        "pole", "λ (1/s)", "ζ", "f_d (Hz)", "f_n (Hz)"
    )
}

/// The line that counts the zero poles.
fn zero_pole_line(f: &mut fmt::Formatter<'_>, zero_poles: usize) -> fmt::Result {
    if zero_poles > 0 {
        writeln!(
            f,
            "and {zero_poles} zero pole(s): rigid-body or rolling motions"
        )?;
    }
    Ok(())
}

impl fmt::Display for DampedModes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        pole_header(f, "")?;
        let mut number = 0;
        for p in &self.oscillatory {
            number += 1;
            pole_row(f, number, p.eigenvalue, p.damping_ratio, "")?;
            writeln!(f)?;
        }
        for &re in &self.overdamped {
            number += 1;
            // A real pole's ζ: 1 when it decays, −1 when it grows.
            pole_row(f, number, Complex::new(re, 0.0), -re.signum(), "")?;
            writeln!(f)?;
        }
        zero_pole_line(f, self.zero_poles)
    }
}

impl fmt::Display for DampedShapes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        pole_header(f, "paired undamped mode (MAC)")?;
        for (k, m) in self.modes.iter().enumerate() {
            let paired = m.paired_mode.map_or(String::new(), |i| {
                format!("  mode {} ({:.3})", i + 1, m.mac)
            });
            pole_row(f, k + 1, m.eigenvalue, m.damping_ratio, &paired)?;
            writeln!(f)?;
        }
        zero_pole_line(f, self.zero_poles)
    }
}

impl fmt::Display for StaticVerdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StaticVerdict::Stable => write!(f, "statically stable: K is positive definite"),
            StaticVerdict::Neutral { zero_modes } => {
                write!(
                    f,
                    "statically neutral: K is positive semidefinite with {} zero-stiffness \
                     direction(s)",
                    zero_modes.len()
                )?;
                for z in zero_modes {
                    write!(f, "; {z}")?;
                }
                Ok(())
            }
            StaticVerdict::Unstable {
                direction,
                negative,
            } => write!(
                f,
                "statically UNSTABLE: K has {negative} negative eigenvalue(s); the potential \
                 energy decreases along {direction}"
            ),
        }
    }
}

impl fmt::Display for StaticStability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = digits(f);
        let values: Vec<String> = self
            .eigenvalues
            .iter()
            .map(|&l| significant(l, d))
            .collect();
        write!(
            f,
            "{}\neigenvalues of K (SI): {}",
            self.verdict,
            values.join(", ")
        )
    }
}

impl fmt::Display for DynamicVerdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = digits(f);
        let zeros = |n: usize| {
            if n > 0 {
                format!(" ({n} zero pole(s): rigid-body or rolling motions)")
            } else {
                String::new()
            }
        };
        match self {
            DynamicVerdict::AsymptoticallyStable { zero_poles } => write!(
                f,
                "asymptotically stable: every non-zero pole has a negative real part{}",
                zeros(*zero_poles)
            ),
            DynamicVerdict::Marginal {
                undamped,
                zero_poles,
            } => {
                let poles: Vec<String> = undamped.iter().map(|&l| pole(l, d)).collect();
                write!(
                    f,
                    "marginally stable: no pole in the right half plane, but {} on the \
                     imaginary axis (1/s): {}{}",
                    undamped.len(),
                    poles.join(", "),
                    zeros(*zero_poles)
                )
            }
            DynamicVerdict::Unstable { pole: l } => write!(
                f,
                "dynamically UNSTABLE: the pole {} (1/s) is in the right half plane",
                pole(*l, d)
            ),
        }
    }
}

impl fmt::Display for DynamicStability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.verdict)?;
        if self.max_real_part.is_finite() {
            write!(
                f,
                "\nlargest real part of the non-zero poles: {} 1/s",
                significant(self.max_real_part, digits(f))
            )?;
        }
        Ok(())
    }
}

impl fmt::Display for Stability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = digits(f);
        write!(f, "{:.d$}\n{:.d$}", self.stiffness, self.dynamics)
    }
}

#[cfg(test)]
mod tests {
    use super::{round_digits, significant};

    #[test]
    fn a_carry_adds_a_leading_digit() {
        assert_eq!(round_digits(&[9, 9, 9, 5], 0, 3), (vec![1, 0, 0, 0], 1));
        assert_eq!(round_digits(&[9, 6], -1, 0), (vec![1], 0));
        assert_eq!(round_digits(&[1, 2, 4, 9], -2, 3), (vec![1, 2, 5], -2));
        assert_eq!(round_digits(&[1, 2], 3, 4), (vec![1, 2, 0, 0], 3));
    }

    #[test]
    fn ties_go_away_from_zero_and_the_rest_to_the_nearest() {
        for (x, digits, shown) in [
            (0.125, 2, "0.13"),
            (-0.125, 2, "-0.13"),
            (2.5, 1, "3"),
            (0.375, 2, "0.38"),
            (0.95, 1, "0.9"),
            (9.9995, 3, "10.0"),
            (0.000_099_996, 3, "1.00e-4"),
            (999_999.5, 3, "1.00e6"),
            (99_999.6, 3, "100000"),
            (99.5, 2, "100"),
            (99_960.0, 3, "99960"),
            (0.96, 1, "1"),
            (5e-324, 3, "4.94e-324"),
            (f64::MAX, 4, "1.798e308"),
            (-0.0, 3, "0"),
            (f64::NEG_INFINITY, 3, "-inf"),
        ] {
            assert_eq!(significant(x, digits), shown, "{x:e} to {digits} digits");
        }
    }
}
