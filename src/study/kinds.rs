//! What kind of motion a mode or a pole is, in one word for every view (the report, the
//! terminal summary, the JSON and the page), and which of its numbers exist.
//!
//! An undamped mode solves `(K − ω² M) φ = 0`: `ω² > 0` is an `elastic` vibration with the
//! frequency `ω / 2π`; `ω² ≈ 0` a `rigid` (or rolling) motion, of frequency 0; `ω² < 0` is
//! `unstable`: `δq = φ e^{±√(−ω²) t}` diverges and has no frequency.
//!
//! A pole `λ` of the damped first-order system: a complex pair with `Re λ < 0` (or on the
//! imaginary axis) is `oscillatory`, with the natural frequency `|λ| / 2π`, the damped frequency
//! `|Im λ| / 2π` and `ζ = −Re λ / |λ|`; a real pole `λ < 0` is `real`, a decay `e^{λ t}` with the
//! time constant `−1 / λ` and no frequency or damping ratio of its own; a pole with `Re λ > 0` is
//! `unstable` (a growing oscillation keeps its frequencies, a real one has none); `λ = 0` is a
//! `zero` pole of rigid or rolling motion.

use mbody_core::ModeKind;
use nalgebra::Complex;

/// The word for an undamped mode's kind (see the module docs).
pub fn mode_kind_name(kind: ModeKind) -> &'static str {
    match kind {
        ModeKind::Elastic => "elastic",
        ModeKind::Rigid => "rigid",
        ModeKind::Unstable => "unstable",
    }
}

/// A frequency of an undamped mode of `kind` (`f` in Hz or `ω` in rad/s): `None` for an
/// unstable mode, which has none.
pub fn mode_frequency(kind: ModeKind, frequency: f64) -> Option<f64> {
    match kind {
        ModeKind::Unstable => None,
        ModeKind::Elastic | ModeKind::Rigid => Some(frequency),
    }
}

/// The kind of a pole of the damped system (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoleKind {
    /// A decaying (or undamped) complex pair.
    Oscillatory,
    /// A real decaying pole.
    Real,
    /// A pole with a positive real part.
    Unstable,
    /// A zero pole.
    Zero,
}

impl PoleKind {
    /// The kind of the pole `l`.
    pub fn of(l: Complex<f64>) -> Self {
        if l.re > 0.0 {
            PoleKind::Unstable
        } else if l.im != 0.0 {
            PoleKind::Oscillatory
        } else if l.re < 0.0 {
            PoleKind::Real
        } else {
            PoleKind::Zero
        }
    }

    /// Its word.
    pub fn name(self) -> &'static str {
        match self {
            PoleKind::Oscillatory => "oscillatory",
            PoleKind::Real => "real",
            PoleKind::Unstable => "unstable",
            PoleKind::Zero => "zero",
        }
    }
}

/// The numbers of one pole that exist, as the views show them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoleNumbers {
    /// Its kind.
    pub kind: PoleKind,
    /// `|λ| / 2π` (Hz), for a pole with `Im λ ≠ 0`.
    pub frequency_hz: Option<f64>,
    /// `|Im λ| / 2π` (Hz), for a pole with `Im λ ≠ 0`.
    pub damped_frequency_hz: Option<f64>,
    /// `ζ = −Re λ / |λ|`, for a pole with `Im λ ≠ 0`.
    pub damping_ratio: Option<f64>,
    /// `1 / |Re λ|` (s): the time of decay (or growth) by the factor e; `None` for a zero pole.
    pub time_constant_s: Option<f64>,
}

impl PoleNumbers {
    /// The numbers of the pole `l` (see the module docs).
    pub fn of(l: Complex<f64>) -> Self {
        let two_pi = 2.0 * std::f64::consts::PI;
        let complex = l.im != 0.0;
        PoleNumbers {
            kind: PoleKind::of(l),
            frequency_hz: complex.then(|| l.norm() / two_pi),
            damped_frequency_hz: complex.then(|| l.im.abs() / two_pi),
            damping_ratio: complex.then(|| -l.re / l.norm()),
            time_constant_s: (l.re != 0.0).then(|| 1.0 / l.re.abs()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_only_the_numbers_it_has() {
        let two_pi = 2.0 * std::f64::consts::PI;
        // s = −ζω ± iω√(1−ζ²) with ω = 10, ζ = 0.1.
        let (w, z) = (10.0_f64, 0.1_f64);
        let p = PoleNumbers::of(Complex::new(-z * w, w * (1.0 - z * z).sqrt()));
        assert_eq!(p.kind, PoleKind::Oscillatory);
        assert!((p.frequency_hz.unwrap() - w / two_pi).abs() < 1e-12);
        assert!((p.damping_ratio.unwrap() - z).abs() < 1e-12);
        assert!((p.time_constant_s.unwrap() - 1.0 / (z * w)).abs() < 1e-12);
        let r = PoleNumbers::of(Complex::new(-2.0, 0.0));
        assert_eq!(
            (r.kind, r.frequency_hz, r.damping_ratio),
            (PoleKind::Real, None, None)
        );
        assert_eq!(r.time_constant_s, Some(0.5));
        let u = PoleNumbers::of(Complex::new(3.0, 0.0));
        assert_eq!((u.kind, u.frequency_hz), (PoleKind::Unstable, None));
        let g = PoleNumbers::of(Complex::new(0.5, 4.0));
        assert_eq!(g.kind, PoleKind::Unstable);
        assert!(g.damping_ratio.unwrap() < 0.0);
        assert_eq!(PoleKind::of(Complex::new(0.0, 0.0)), PoleKind::Zero);
        assert_eq!(mode_frequency(ModeKind::Unstable, 0.0), None);
        assert_eq!(mode_frequency(ModeKind::Rigid, 0.0), Some(0.0));
    }
}
