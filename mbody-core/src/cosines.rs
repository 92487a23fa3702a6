//! A sum of cosines on a harmonic grid: the road height
//!
//! ```text
//! h(s) = Σₖ Aₖ cos(2π nₖ s + φₖ),   nₖ = k / L,   k = k₀, k₀ + 1, …, k₀ + m − 1   (k₀ >= 1)
//! h'(s) = −Σₖ 2π nₖ Aₖ sin(2π nₖ s + φₖ)
//! ```
//!
//! Every spatial frequency is a whole multiple of `1 / L`, so `L` is a common period: over
//! `[0, L]` the cosines are orthogonal, the mean of `h` is 0 and its mean square is exactly
//! `σ² = Σ Aₖ² / 2` ([`CosineSum::variance`]); the mean square of the slope is
//! `Σ (2π nₖ Aₖ)² / 2`.
//!
//! **Evaluation.** With `x = frac(s / L)` and `z = e^{j2πx}`, `h = Re Σ cₖ zᵏ` and
//! `h' = −(2π / L) Im Σ k cₖ zᵏ` for `cₖ = Aₖ e^{jφₖ}`. The powers `zᵏ` are advanced by one
//! complex multiplication per term (four interleaved chains stepped by `z⁴`) and re-seeded from
//! `sin`/`cos` of the reduced phase `frac(k x)` every 128 terms, so the rounding error stays
//! within about a hundred ulps of `Σ |Aₖ|` while most terms cost a few multiply-adds instead
//! of a cosine.

use std::f64::consts::TAU;

use crate::error::AnalysisError;
use crate::profile::invalid;

/// Terms between two exact evaluations of `zᵏ`.
const BLOCK: usize = 128;

/// Independent chains of powers (`BLOCK` is a multiple).
const LANES: usize = 4;

/// `Σ Aₖ cos(2π k s / L + φₖ)` (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct CosineSum {
    length: f64,
    first: usize,
    amplitude: Vec<f64>,
    phase: Vec<f64>,
    /// `Aₖ cos φₖ`, `Aₖ sin φₖ`, padded with zeros to a multiple of [`LANES`].
    re: Vec<f64>,
    im: Vec<f64>,
}

impl CosineSum {
    /// The harmonics `k = first_harmonic, first_harmonic + 1, …` of the period `length` (m),
    /// with the amplitudes `Aₖ` (m) and phases `φₖ` (rad), one each per harmonic.
    pub fn new(
        length: f64,
        first_harmonic: usize,
        amplitudes: Vec<f64>,
        phases: Vec<f64>,
    ) -> Result<Self, AnalysisError> {
        if !(length.is_finite() && length > 0.0) {
            return Err(invalid(
                "cosine sum length",
                length.to_string(),
                "a positive finite length in m",
            ));
        }
        if first_harmonic == 0 {
            return Err(invalid(
                "first harmonic",
                "0".into(),
                "a harmonic index of at least 1 (a profile has no constant term)",
            ));
        }
        if amplitudes.is_empty() || amplitudes.len() != phases.len() {
            return Err(invalid(
                "cosine sum",
                format!("{} amplitudes, {} phases", amplitudes.len(), phases.len()),
                "as many phases as amplitudes, at least one",
            ));
        }
        if let Some(a) = amplitudes.iter().find(|a| !a.is_finite()) {
            return Err(invalid(
                "amplitude",
                a.to_string(),
                "a finite amplitude in m",
            ));
        }
        if let Some(p) = phases.iter().find(|p| !p.is_finite()) {
            return Err(invalid("phase", p.to_string(), "a finite phase in rad"));
        }
        let re: Vec<f64> = amplitudes
            .iter()
            .zip(&phases)
            .map(|(a, p)| a * p.cos())
            .collect();
        let im: Vec<f64> = amplitudes
            .iter()
            .zip(&phases)
            .map(|(a, p)| a * p.sin())
            .collect();
        // Zero terms up to a multiple of the lanes, so that every chain has whole groups.
        let padded = amplitudes.len().next_multiple_of(LANES);
        let (mut re, mut im) = (re, im);
        re.resize(padded, 0.0);
        im.resize(padded, 0.0);
        Ok(CosineSum {
            length,
            first: first_harmonic,
            amplitude: amplitudes,
            phase: phases,
            re,
            im,
        })
    }

    /// The common period `L` (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The index `k₀` of the first harmonic.
    pub fn first_harmonic(&self) -> usize {
        self.first
    }

    /// The spatial frequencies `nₖ = k / L` (cycles/m), one per term.
    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.amplitude.len())
            .map(|i| (self.first + i) as f64 / self.length)
            .collect()
    }

    /// The amplitudes `Aₖ` (m).
    pub fn amplitudes(&self) -> &[f64] {
        &self.amplitude
    }

    /// The phases `φₖ` (rad).
    pub fn phases(&self) -> &[f64] {
        &self.phase
    }

    /// `Σ Aₖ² / 2`, the mean square of `h` over a period (m²).
    pub fn variance(&self) -> f64 {
        self.amplitude.iter().map(|a| a * a).sum::<f64>() / 2.0
    }

    /// The same harmonics with each amplitude multiplied by `gain(nₖ)`.
    pub(crate) fn filtered(&self, gain: impl Fn(f64) -> f64) -> Result<CosineSum, AnalysisError> {
        let amplitudes = self
            .frequencies()
            .iter()
            .zip(&self.amplitude)
            .map(|(&n, a)| a * gain(n))
            .collect();
        CosineSum::new(self.length, self.first, amplitudes, self.phase.clone())
    }

    /// `(h(s), h'(s))`, for every `s` (the sum is periodic).
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let x = s / self.length;
        let x = x - x.floor();
        let power = |k: f64| {
            let p = k * x;
            let (sin, cos) = (TAU * (p - p.floor())).sin_cos();
            [cos, sin]
        };
        let mul = |a: [f64; 2], b: [f64; 2]| [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]];
        // Four interleaved chains of powers, each advanced by z⁴, so that the multiplications
        // of consecutive terms do not wait for each other.
        let z1 = power(1.0);
        let z2 = mul(z1, z1);
        let step = [[1.0, 0.0], z1, z2, mul(z2, z1)];
        let [zr, zi] = mul(z2, z2);
        let (mut h, mut d) = ([0.0; LANES], [0.0; LANES]);
        let (re, _) = self.re.as_chunks::<LANES>();
        let (im, _) = self.im.as_chunks::<LANES>();
        let per_block = BLOCK / LANES;
        for (b, (re, im)) in re.chunks(per_block).zip(im.chunks(per_block)).enumerate() {
            let k0 = self.first + b * BLOCK;
            // The first block of a sum that starts at the fundamental starts at `z` itself.
            let seed = if k0 == 1 { z1 } else { power(k0 as f64) };
            let mut w: [[f64; 2]; LANES] = std::array::from_fn(|j| mul(seed, step[j]));
            let mut k: [f64; LANES] = std::array::from_fn(|j| (k0 + j) as f64);
            for (re, im) in re.iter().zip(im) {
                for j in 0..LANES {
                    let [wr, wi] = w[j];
                    h[j] += re[j] * wr - im[j] * wi;
                    d[j] += k[j] * (re[j] * wi + im[j] * wr);
                    w[j] = [wr * zr - wi * zi, wr * zi + wi * zr];
                    k[j] += LANES as f64;
                }
            }
        }
        (h.iter().sum(), -TAU / self.length * d.iter().sum::<f64>())
    }
}
