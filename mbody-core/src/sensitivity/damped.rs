//! Derivatives of an exact damped pole's damping ratio and damped frequency, from the pole's
//! derivative `ds/dp` ([`super::PoleSensitivity`]).
//!
//! With `s = σ + iν`, `|s| = √(σ² + ν²)`, the damping ratio `ζ = −σ/|s|` and the damped
//! frequency `f_d = ν / 2π` (Hz) move as
//!
//! ```text
//! dζ = −dσ/|s| + σ (σ dσ + ν dν) / |s|³,    df_d = dν / 2π.
//! ```
//!
//! For a real pole (`ν = 0`) `ζ = ±1` and `dζ = 0`.

use std::f64::consts::TAU;

use super::PoleSensitivity;

impl PoleSensitivity {
    /// `ζ = −Re s / |s|`.
    pub fn damping_ratio(&self) -> f64 {
        -self.pole.re / self.pole.norm()
    }

    /// `f_d = Im s / 2π` (Hz).
    pub fn damped_frequency_hz(&self) -> f64 {
        self.pole.im / TAU
    }

    /// `dζ/dp_k`, one per parameter (empty when the pole is repeated; see the module docs).
    pub fn d_damping_ratio(&self) -> Vec<f64> {
        let (sr, si) = (self.pole.re, self.pole.im);
        let r = self.pole.norm();
        self.d_pole
            .iter()
            .map(|d| -d.re / r + sr * (sr * d.re + si * d.im) / (r * r * r))
            .collect()
    }

    /// `df_d/dp_k` (Hz per unit parameter), one per parameter (empty when repeated).
    pub fn d_damped_frequency_hz(&self) -> Vec<f64> {
        self.d_pole.iter().map(|d| d.im / TAU).collect()
    }
}
