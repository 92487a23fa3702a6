//! Seeded random road profiles of an ISO 8608 class: a sum of cosines with deterministic
//! amplitudes and random phases.
//!
//! **Spectrum.** ISO 8608's displacement spectral density `G_d(n) = G_d(n₀) (n / n₀)^(−2)` of a
//! [`RoadClass`] (one-sided, m³, `n` in cycles/m), taken from
//! [`RoadClass::time_density`] at `v = 1 m/s` ([`spatial_density`]), so the frequency-domain
//! comfort and these profiles share one definition. The band is the standard's
//! [`RoadClass::SPATIAL_BAND`], 0.011 to 2.83 cycles/m, unless stated otherwise: the same band
//! the frequency domain integrates a road's response over ([`RoadClass::time_band`]).
//!
//! **Grid.** A profile of length `L` has the lines `nₖ = k / L` for the whole numbers `k` with
//! `n_lo <= nₖ <= n_hi` (an edge within a part in 10¹² counts as inside). Each line stands for
//! the cell from halfway to its lower neighbour to halfway to its upper one, the first cell
//! reaching down to `n_lo` and the last up to `n_hi`, so the cells tile the band; `Δnₖ` is the
//! cell's width ([`spectral_lines`]). A uniform grid, not a logarithmic one, because `L` is then
//! a common period of every line: over the profile's length the mean square of `h` is exactly
//! `Σ Aₖ² / 2` ([`CosineSum::variance`]), a linear model's response to the road at speed `v`
//! is exactly a sum of sinusoids at `v nₖ`, and the profile joins itself seamlessly end to end.
//! The price is `L (n_hi − n_lo)` lines (2819 for 1 km over the standard band) where a
//! logarithmic grid would resolve the band's low end with fewer.
//!
//! **Amplitudes.** `Aₖ = √(2 G_d(nₖ) Δnₖ)`, so `Σ Aₖ² / 2 = Σ G_d(nₖ) Δnₖ` is a one-point
//! quadrature of `σ² = ∫ G_d dn` over the band, exact to `O(Δn²)`: its error is largest at the
//! low edge, where `G_d` is steepest, and it is large for a profile shorter than `1 / n_lo`
//! (91 m for the standard band), whose first line stands for all the wavelengths it cannot
//! hold: over the standard band `Σ Aₖ² / 2` is 58 % below `σ²` for 20 m, 18 % for 100 m,
//! 0.14 % above for 1 km and 0.006 % for 5 km (tests/profiles.rs). For 20 m the missing part
//! is the first cell's, wavelengths of 13 to 91 m: 0.08 to 0.5 Hz at 7 m/s, below the comfort
//! band's 0.5 Hz.
//!
//! **Phases.** `φₖ = 2π Uₖ` with `Uₖ = ⌊wₖ / 2¹¹⌋ · 2⁻⁵³` in `[0, 1)`, `wₖ` the `k`-th 64-bit
//! word (two 32-bit words, the first the low half) of the ChaCha20 keystream
//! ([`rand_chacha::ChaCha20Rng`]) whose key is the seed's 8 little-endian bytes followed by 24
//! zero bytes, nonce and counter 0, the lines taken in increasing frequency. ChaCha20 is
//! specified with test vectors (RFC 8439), so a seed gives the same road on every machine.
//!
//! **The paper's surfaces.** Waechter, Riess and Zacharias (2002) measured four surfaces of
//! everyday cycle traffic but publish their spectra only as figures in relative units, so their
//! ISO classes are a judgement, not a fit ([`Surface::class`]): old asphalt layer B (good),
//! concrete paving stones C (average), brick pavement C (average), cobblestones D (poor). A
//! pavement of stones has a spectral peak at its joint spacing (the paper's Fig. 10 shows one
//! for the concrete stones near 30–35 Hz at about 7 m/s, a wavelength near 0.2 m) that the
//! standard's power law does not have; a measured profile ([`crate::profile_csv`]) keeps it.
//!
//! ```
//! use mbody_core::{ProfileInput, RandomRoadOptions, RoadProfile, Surface, random_road};
//!
//! // 100 m of the paper's brick pavement, as its class, under a bicycle at 6.8 m/s.
//! let road = random_road(&RandomRoadOptions {
//!     class: Surface::BrickPavement.class(),
//!     length: 100.0,
//!     seed: 7,
//!     ..RandomRoadOptions::default()
//! })?;
//! let sigma = road.variance().sqrt();
//! let input = ProfileInput::front_rear(RoadProfile::from(road), 6.8, 1.1)?;
//! let (t0, t1) = input.on_profile();
//! assert!(t0 == 0.0 && t1 > 14.0);
//! let u = input.values(1.0);
//! assert!(u.iter().all(|h| h.abs() < 6.0 * sigma));
//! # Ok::<(), mbody_core::AnalysisError>(())
//! ```

use std::f64::consts::TAU;

use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::comfort::RoadClass;
use crate::cosines::CosineSum;
use crate::error::AnalysisError;
use crate::profile::invalid;

/// The most lines a profile may have (`L (n_hi − n_lo)`), 10⁷: 3500 km over the standard band.
pub const MAX_LINES: f64 = 1e7;

/// `G_d(n)` of `class` (m³) at the spatial frequency `n` (cycles/m).
pub fn spatial_density(class: RoadClass, n: f64) -> f64 {
    class.time_density(n, 1.0)
}

/// One line of the grid: its frequency and the cell it stands for (cycles/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralLine {
    /// `nₖ = k / L`.
    pub frequency: f64,
    /// The cell's lower edge.
    pub lower: f64,
    /// The cell's upper edge.
    pub upper: f64,
}

/// What [`random_road`] generates; by default 1 km of class C over the standard's band, whose
/// lines carry the band's variance to 0.14 %, seed 0.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomRoadOptions {
    /// The ISO 8608 class.
    pub class: RoadClass,
    /// Length `L` (m), also the common period.
    pub length: f64,
    /// Spatial band `(n_lo, n_hi)` (cycles/m).
    pub band: (f64, f64),
    /// The seed of the phases.
    pub seed: u64,
}

impl Default for RandomRoadOptions {
    fn default() -> Self {
        RandomRoadOptions {
            class: RoadClass::C,
            length: 1000.0,
            band: RoadClass::SPATIAL_BAND,
            seed: 0,
        }
    }
}

/// The first harmonic and the lines of a profile of `length` over `band` (see the module docs).
pub fn spectral_lines(
    length: f64,
    band: (f64, f64),
) -> Result<(usize, Vec<SpectralLine>), AnalysisError> {
    if !(length.is_finite() && length > 0.0) {
        return Err(invalid(
            "road length",
            length.to_string(),
            "a positive finite length in m",
        ));
    }
    let (lo, hi) = band;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(invalid(
            "spatial band",
            format!("{lo} to {hi} cycles/m"),
            "0 < n_lo < n_hi, finite (cycles/m)",
        ));
    }
    if length * (hi - lo) > MAX_LINES {
        return Err(invalid(
            "road length",
            length.to_string(),
            "a length with at most 1e7 lines in the band (length × band width)",
        ));
    }
    let first = (lo * length * (1.0 - 1e-12)).ceil().max(1.0);
    let last = (hi * length * (1.0 + 1e-12)).floor();
    if last < first {
        return Err(invalid(
            "road length",
            length.to_string(),
            "a length with a harmonic k / L inside the band (any length >= 1 / (n_hi − n_lo))",
        ));
    }
    let (first, last) = (first as usize, last as usize);
    let lines = (first..=last)
        .map(|k| SpectralLine {
            frequency: k as f64 / length,
            lower: if k == first {
                lo
            } else {
                (k as f64 - 0.5) / length
            },
            upper: if k == last {
                hi
            } else {
                (k as f64 + 0.5) / length
            },
        })
        .collect();
    Ok((first, lines))
}

/// `count` phases in `[0, 2π)` from `seed` (see the module docs).
pub fn phases(seed: u64, count: usize) -> Vec<f64> {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let mut rng = ChaCha20Rng::from_seed(key);
    (0..count)
        .map(|_| TAU * crate::design::unit(rng.next_u64()))
        .collect()
}

/// A random profile of `options.class` over `[0, L]` (see the module docs).
pub fn random_road(options: &RandomRoadOptions) -> Result<CosineSum, AnalysisError> {
    let (first, lines) = spectral_lines(options.length, options.band)?;
    let amplitudes = lines
        .iter()
        .map(|l| (2.0 * spatial_density(options.class, l.frequency) * (l.upper - l.lower)).sqrt())
        .collect();
    CosineSum::new(
        options.length,
        first,
        amplitudes,
        phases(options.seed, lines.len()),
    )
}

/// The four surfaces of the 2002 bicycle study (see the module docs for the class choice).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// Old asphalt layer.
    OldAsphalt,
    /// Concrete paving stones.
    ConcretePavement,
    /// Brick pavement.
    BrickPavement,
    /// Cobblestone pavement.
    Cobblestones,
}

impl Surface {
    /// The four, in the order the paper names them.
    pub const ALL: [Surface; 4] = [
        Surface::OldAsphalt,
        Surface::ConcretePavement,
        Surface::BrickPavement,
        Surface::Cobblestones,
    ];

    /// The surface's name in the paper.
    pub fn name(self) -> &'static str {
        match self {
            Surface::OldAsphalt => "old asphalt layer",
            Surface::ConcretePavement => "concrete pavement",
            Surface::BrickPavement => "brick pavement",
            Surface::Cobblestones => "cobblestone pavement",
        }
    }

    /// The ISO 8608 class chosen for it.
    pub fn class(self) -> RoadClass {
        match self {
            Surface::OldAsphalt => RoadClass::B,
            Surface::ConcretePavement | Surface::BrickPavement => RoadClass::C,
            Surface::Cobblestones => RoadClass::D,
        }
    }
}
