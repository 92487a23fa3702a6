//! The frequency weightings of human vibration as digital filters: ISO 2631-1 (1997, Annex A)
//! `Wk`, `Wd`, `Wf`, `Wc`, `We`, `Wj`, BS 6841 / ISO 2631-4 `Wb` and ISO 5349-1 (hand–arm) `Wh`,
//! each with its analog definition and its discretization at a sample rate.
//!
//! **Analog definition.** Every weighting is a cascade of at most four analog sections and a
//! gain `K` (parameters in [`WeightingParameters`], as tabulated in ISO 8041 Table 3.1 /
//! ISO 2631-1 Table A.1 / ISO 5349-1 Table A.1), `W(s) = K H_h H_l H_t H_s`, `ωᵢ = 2π fᵢ`:
//!
//! ```text
//! band limit, high pass   H_h = s² / (s² + ω₁ s / Q₁ + ω₁²)
//! band limit, low pass    H_l = ω₂² / (s² + ω₂ s / Q₂ + ω₂²)
//! a–v transition          H_t = (1 + s/ω₃) / (1 + s/(Q₄ ω₄) + s²/ω₄²)     (1/ω₃ = 0 for f₃ = ∞)
//! upward step             H_s = (1 + s/(Q₅ ω₅) + s²/ω₅²) / (1 + s/(Q₆ ω₆) + s²/ω₆²) · ω₅²/ω₆²
//! ```
//!
//! `Q₁ = Q₂ = 1/√2` (Butterworth); a weighting without a transition (`Wj`) or an upward step
//! has that section equal to one. [`FrequencyWeighting::gain`] is `|W(j 2π f)|`, the one
//! definition that [`crate::comfort`](mod@crate::comfort) uses too.
//!
//! **Discretization.** Each analog section becomes one digital second-order section
//! `(b₀ + b₁ z⁻¹ + b₂ z⁻²) / (1 + a₁ z⁻¹ + a₂ z⁻²)` (direct form I, from rest) by
//! one of three maps:
//!
//! * the bilinear transform prewarped at `ω₀`: `s = ω₀ / tan(ω₀ T/2) · (1 − z⁻¹)/(1 + z⁻¹)`,
//!   exact at `ω₀` and elsewhere the analog response at the warped frequency
//!   `ω' = ω₀ tan(ω T/2) / tan(ω₀ T/2)`, with `ω₀` either the section's corner (`ω₁`, `ω₂`,
//!   `ω₄` for the transition, `√(ω₅ ω₆)` for the step) or the upper edge of the band;
//! * the matched z-transform: each pole and zero `r` maps to `e^{r T}`, the gain matched to the
//!   analog magnitude at the lower edge of the band.
//!
//! Their leading errors differ in sign (matched, a low pass of relative degree two lies
//! `≈ (ωT/2)²/3` above its analog response; bilinear at its corner, a section falling like
//! `1/ω` lies as much below), so the filter takes, of the `3ⁿ` combinations, the one whose
//! magnitude deviates least from the analog `|W|` over the weighting's band
//! ([`FrequencyWeighting::band`]), measured on a logarithmic grid of [`ERROR_GRID`]
//! frequencies, and reports that deviation ([`WeightingFilter::max_error`]). A rate at which the
//! deviation exceeds [`TOLERANCE`] (1 %) is refused ([`WeightingError::SampleRateTooLow`], with
//! a rate that is enough, found by bisection). Measured deviations over 0.5–80 Hz: `Wk` 0.38 %
//! at 500 Hz, 0.06 % at 1 kHz (413 Hz needed); `Wd`, `We` 0.50 %, `Wc` 0.46 %, `Wb` 0.44 % at
//! 500 Hz (429, 429, 423 and 378 Hz needed); `Wj`, whose low pass no transition balances,
//! 0.90 % at 500 Hz (476 Hz needed); `Wf` over 0.1–0.5 Hz 0.75 % at 8 Hz (7 Hz needed); `Wh`
//! over 8–1000 Hz 0.18 % at 8 kHz (5.4 kHz needed).
//!
//! At rates far above the band (beyond about 10⁷ Hz for `Wk`, 10⁶ Hz for `Wf`) the poles lie
//! within rounding of `z = 1` and the coefficients no longer resolve the band; such a rate is
//! refused too ([`WeightingError::SampleRateTooHigh`], with a rate to decimate to).
//!
//! **The 2002 bicycle paper's weightings are not here.** Waechter, Riess and Zacharias (2002)
//! weighted their spectra by the ISO 2631 (1985) and VDI 2057 (1987) weight functions (their
//! Fig. 4, a figure only) and report "K-values" (VDI 2057's *bewertete Schwingstärke*). Neither
//! definition could be established from a public source: the public pages found (the VDI's own
//! abstracts of VDI 2057 Blatt 1 and a German state's notice of its 2002 edition) say only that
//! the 2002 edition replaced the K-value by the weighted RMS `a_w` and the filters by those of
//! ISO 2631-1:1997, and give no 1987 curve, no K scaling; ISO 2631:1985 itself is not public.
//! So neither is implemented and no scaling is invented: the paper's K-values cannot be
//! reproduced here, and its numbers are compared, where at all, with the 1997 `Wk` (vertical)
//! and `Wh` (hand) values, said as such.

use std::f64::consts::{PI, SQRT_2};
use std::fmt;

use nalgebra::Complex;

use crate::comfort::Weighting;

/// The largest relative deviation of the digital from the analog magnitude over the band that a
/// filter may have (1 %).
pub const TOLERANCE: f64 = 0.01;

/// The rate, in multiples of the band's upper edge, above which a failing design is taken to
/// fail from the precision of its coefficients rather than from warping (10⁵: 8 MHz for `Wk`).
pub const PRECISION_LIMIT: f64 = 1e5;

/// The number of logarithmically spaced frequencies over the band at which the deviation is
/// measured.
pub const ERROR_GRID: usize = 512;

/// A frequency weighting of human vibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrequencyWeighting {
    /// BS 6841 / ISO 2631-4 vertical seat vibration (rail passengers), with the gain 1.024.
    Wb,
    /// ISO 2631-1 seat-back fore–aft vibration.
    Wc,
    /// ISO 2631-1 horizontal vibration.
    Wd,
    /// ISO 2631-1 rotational vibration (roll, pitch, yaw; acceleration in rad/s²).
    We,
    /// ISO 2631-1 vertical vibration for motion sickness.
    Wf,
    /// ISO 5349-1 hand-transmitted vibration.
    Wh,
    /// ISO 2631-1 vertical vibration under the head of a recumbent person.
    Wj,
    /// ISO 2631-1 vertical vibration, seated or standing.
    Wk,
}

/// The a–v transition `H_t` of a weighting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// `f₃` (Hz); `None` for `f₃ = ∞` (no zero).
    pub f3: Option<f64>,
    /// `f₄` (Hz).
    pub f4: f64,
    /// `Q₄`.
    pub q4: f64,
}

/// The upward step `H_s` of a weighting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpwardStep {
    /// `f₅` (Hz).
    pub f5: f64,
    /// `Q₅`.
    pub q5: f64,
    /// `f₆` (Hz).
    pub f6: f64,
    /// `Q₆`.
    pub q6: f64,
}

/// The parameters of a weighting's transfer function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightingParameters {
    /// High-pass corner `f₁` (Hz).
    pub f1: f64,
    /// High-pass quality `Q₁`.
    pub q1: f64,
    /// Low-pass corner `f₂` (Hz).
    pub f2: f64,
    /// Low-pass quality `Q₂`.
    pub q2: f64,
    /// The a–v transition, if any.
    pub transition: Option<Transition>,
    /// The upward step, if any.
    pub step: Option<UpwardStep>,
    /// The gain `K`.
    pub gain: f64,
}

impl FrequencyWeighting {
    /// Every weighting.
    pub const ALL: [FrequencyWeighting; 8] = [
        FrequencyWeighting::Wb,
        FrequencyWeighting::Wc,
        FrequencyWeighting::Wd,
        FrequencyWeighting::We,
        FrequencyWeighting::Wf,
        FrequencyWeighting::Wh,
        FrequencyWeighting::Wj,
        FrequencyWeighting::Wk,
    ];

    /// The parameters of the standards as ISO 8041 Table 3.1 collects them (reproduced in the
    /// Larson Davis HVM200 reference manual, Table 3.1), with `Q₁ = Q₂ = 1/√2` and the `Wh`
    /// corners `10^0.8`, `10^3.1`, `100/(2π)` Hz exact where ISO 2631-4 and ISO 5349-1 print them
    /// rounded. `Wb` as in BS 6841 (`Q₄ = 0.55`, `Q₅ = 0.9`, `Q₆ = 0.95`, `K = 1.024`).
    pub fn parameters(self) -> WeightingParameters {
        let q = 1.0 / SQRT_2;
        let band = |f1: f64, f2: f64| WeightingParameters {
            f1,
            q1: q,
            f2,
            q2: q,
            transition: None,
            step: None,
            gain: 1.0,
        };
        let transition = |f3: Option<f64>, f4: f64, q4: f64| Some(Transition { f3, f4, q4 });
        let step = |f5: f64, q5: f64, f6: f64, q6: f64| Some(UpwardStep { f5, q5, f6, q6 });
        match self {
            FrequencyWeighting::Wb => WeightingParameters {
                transition: transition(Some(16.0), 16.0, 0.55),
                step: step(2.5, 0.9, 4.0, 0.95),
                gain: 1.024,
                ..band(0.4, 100.0)
            },
            FrequencyWeighting::Wc => WeightingParameters {
                transition: transition(Some(8.0), 8.0, 0.63),
                ..band(0.4, 100.0)
            },
            FrequencyWeighting::Wd => WeightingParameters {
                transition: transition(Some(2.0), 2.0, 0.63),
                ..band(0.4, 100.0)
            },
            FrequencyWeighting::We => WeightingParameters {
                transition: transition(Some(1.0), 1.0, 0.63),
                ..band(0.4, 100.0)
            },
            FrequencyWeighting::Wf => WeightingParameters {
                transition: transition(None, 0.25, 0.86),
                step: step(0.0625, 0.80, 0.1, 0.80),
                ..band(0.08, 0.63)
            },
            FrequencyWeighting::Wh => {
                let f3 = 100.0 / (2.0 * PI);
                WeightingParameters {
                    transition: transition(Some(f3), f3, 0.64),
                    ..band(10f64.powf(0.8), 10f64.powf(3.1))
                }
            }
            FrequencyWeighting::Wj => WeightingParameters {
                step: step(3.75, 0.91, 5.32, 0.91),
                ..band(0.4, 100.0)
            },
            FrequencyWeighting::Wk => WeightingParameters {
                transition: transition(Some(12.5), 12.5, 0.63),
                step: step(2.37, 0.91, 3.35, 0.91),
                ..band(0.4, 100.0)
            },
        }
    }

    /// The band (Hz) the weighting is for, over which its filter must match the analog
    /// response: 0.5–80 Hz for comfort and health (ISO 2631-1 §6.2, BS 6841), 0.1–0.5 Hz for
    /// motion sickness (`Wf`), the octave bands 8–1000 Hz for the hand (ISO 5349-1 §1).
    pub fn band(self) -> (f64, f64) {
        match self {
            FrequencyWeighting::Wf => (0.1, 0.5),
            FrequencyWeighting::Wh => (8.0, 1000.0),
            _ => (0.5, 80.0),
        }
    }

    /// The analog sections, in the order high pass, low pass, transition, step, the gain folded
    /// into the first.
    fn sections(self) -> Vec<AnalogSection> {
        let p = self.parameters();
        let w = |f: f64| 2.0 * PI * f;
        let (w1, w2) = (w(p.f1), w(p.f2));
        let mut sections = vec![
            AnalogSection {
                num: [0.0, 0.0, p.gain],
                den: [w1 * w1, w1 / p.q1, 1.0],
                corner: w1,
            },
            AnalogSection {
                num: [w2 * w2, 0.0, 0.0],
                den: [w2 * w2, w2 / p.q2, 1.0],
                corner: w2,
            },
        ];
        if let Some(t) = p.transition {
            let w4 = w(t.f4);
            let zero = t.f3.map_or(0.0, |f3| 1.0 / w(f3));
            sections.push(AnalogSection {
                num: [1.0, zero, 0.0],
                den: [1.0, 1.0 / (t.q4 * w4), 1.0 / (w4 * w4)],
                corner: w4,
            });
        }
        if let Some(s) = p.step {
            let (w5, w6) = (w(s.f5), w(s.f6));
            let k = w5 * w5 / (w6 * w6);
            sections.push(AnalogSection {
                num: [k, k / (s.q5 * w5), k / (w5 * w5)],
                den: [1.0, 1.0 / (s.q6 * w6), 1.0 / (w6 * w6)],
                corner: (w5 * w6).sqrt(),
            });
        }
        sections
    }

    /// The analog transfer function `W(j 2π f)` at the frequency `f` (Hz).
    pub fn response(self, f: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * PI * f);
        self.sections().iter().map(|sec| sec.at(s)).product()
    }

    /// `|W(j 2π f)|` at the frequency `f` (Hz).
    pub fn gain(self, f: f64) -> f64 {
        self.response(f).norm()
    }

    /// The weighting's name as the standards write it (`Wk`).
    pub fn name(self) -> &'static str {
        match self {
            FrequencyWeighting::Wb => "Wb",
            FrequencyWeighting::Wc => "Wc",
            FrequencyWeighting::Wd => "Wd",
            FrequencyWeighting::We => "We",
            FrequencyWeighting::Wf => "Wf",
            FrequencyWeighting::Wh => "Wh",
            FrequencyWeighting::Wj => "Wj",
            FrequencyWeighting::Wk => "Wk",
        }
    }
}

impl From<Weighting> for FrequencyWeighting {
    fn from(w: Weighting) -> Self {
        match w {
            Weighting::Wk => FrequencyWeighting::Wk,
            Weighting::Wd => FrequencyWeighting::Wd,
        }
    }
}

impl fmt::Display for FrequencyWeighting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `(n₀ + n₁ s + n₂ s²) / (d₀ + d₁ s + d₂ s²)`, with the corner its bilinear map is prewarped at.
#[derive(Debug, Clone, Copy)]
struct AnalogSection {
    num: [f64; 3],
    den: [f64; 3],
    corner: f64,
}

impl AnalogSection {
    fn at(&self, s: Complex<f64>) -> Complex<f64> {
        let poly = |c: &[f64; 3]| s * (s * c[2] + c[1]) + c[0];
        poly(&self.num) / poly(&self.den)
    }

    /// Bilinear transform prewarped at the angular frequency `w0`; `None` unless `w0` is below
    /// Nyquist.
    fn bilinear(&self, t: f64, w0: f64) -> Option<Biquad> {
        let half = w0 * t / 2.0;
        if half >= 0.999 * PI / 2.0 {
            return None;
        }
        let k = w0 / half.tan();
        let map = |c: &[f64; 3]| {
            [
                c[0] + c[1] * k + c[2] * k * k,
                2.0 * c[0] - 2.0 * c[2] * k * k,
                c[0] - c[1] * k + c[2] * k * k,
            ]
        };
        let (b, a) = (map(&self.num), map(&self.den));
        Some(Biquad {
            b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
            a: [a[1] / a[0], a[2] / a[0]],
        })
    }

    /// Matched z-transform, the gain matched at the angular frequency `w_ref`.
    fn matched(&self, t: f64, w_ref: f64) -> Biquad {
        let map = |c: &[f64; 3]| {
            let e: Vec<Complex<f64>> = roots(c).into_iter().map(|r| (r * t).exp()).collect();
            match e.as_slice() {
                [] => [1.0, 0.0, 0.0],
                [r] => [1.0, -r.re, 0.0],
                [r1, r2] => [1.0, -(r1 + r2).re, (r1 * r2).re],
                _ => unreachable!("a quadratic has at most two roots"),
            }
        };
        let (b, a) = (map(&self.num), map(&self.den));
        let raw = Biquad { b, a: [a[1], a[2]] };
        let ratio = self.at(Complex::new(0.0, w_ref)) / raw.at(w_ref * t);
        let g = ratio.norm() * ratio.re.signum();
        Biquad {
            b: [b[0] * g, b[1] * g, b[2] * g],
            a: raw.a,
        }
    }
}

/// The roots of `c₀ + c₁ s + c₂ s²`.
fn roots(c: &[f64; 3]) -> Vec<Complex<f64>> {
    if c[2] != 0.0 {
        let disc = Complex::new(c[1] * c[1] - 4.0 * c[2] * c[0], 0.0).sqrt();
        vec![(-c[1] + disc) / (2.0 * c[2]), (-c[1] - disc) / (2.0 * c[2])]
    } else if c[1] != 0.0 {
        vec![Complex::new(-c[0] / c[1], 0.0)]
    } else {
        Vec::new()
    }
}

/// A digital second-order section `(b₀ + b₁ z⁻¹ + b₂ z⁻²) / (1 + a₁ z⁻¹ + a₂ z⁻²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// `[b₀, b₁, b₂]`.
    pub b: [f64; 3],
    /// `[a₁, a₂]`.
    pub a: [f64; 2],
}

impl Biquad {
    /// The response at the normalized angular frequency `θ = ω T` (rad per sample).
    pub fn at(&self, theta: f64) -> Complex<f64> {
        let z1 = Complex::from_polar(1.0, -theta);
        let z2 = z1 * z1;
        (z1 * self.b[1] + z2 * self.b[2] + self.b[0]) / (z1 * self.a[0] + z2 * self.a[1] + 1.0)
    }
}

/// How an analog section was discretized.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretization {
    /// Bilinear transform prewarped at the section's corner.
    BilinearAtCorner,
    /// Bilinear transform prewarped at the upper edge of the weighting's band.
    BilinearAtBandEdge,
    /// Matched z-transform.
    Matched,
}

/// Why a weighting filter cannot be built.
#[derive(Debug, Clone, PartialEq)]
pub enum WeightingError {
    /// The sample rate is not a positive finite number.
    InvalidSampleRate {
        /// The rate given (Hz).
        value: f64,
    },
    /// At this rate no discretization matches the analog weighting to [`TOLERANCE`] over the
    /// band.
    SampleRateTooLow {
        /// The weighting.
        weighting: FrequencyWeighting,
        /// The rate given (Hz).
        sample_rate: f64,
        /// The band (Hz).
        band: (f64, f64),
        /// The smallest deviation reached at this rate (relative; infinite when the band
        /// reaches Nyquist).
        deviation: f64,
        /// A rate that is enough (Hz).
        needed: f64,
    },
    /// At this rate the second-order sections' coefficients cannot resolve the band (poles
    /// within rounding of `z = 1`): the record should be decimated.
    SampleRateTooHigh {
        /// The weighting.
        weighting: FrequencyWeighting,
        /// The rate given (Hz).
        sample_rate: f64,
        /// The band (Hz).
        band: (f64, f64),
        /// The smallest deviation reached at this rate (relative).
        deviation: f64,
        /// A rate that works (Hz).
        at_most: f64,
    },
    /// No rate near this one meets the tolerance.
    NoDiscretization {
        /// The weighting.
        weighting: FrequencyWeighting,
        /// The rate given (Hz).
        sample_rate: f64,
        /// The smallest deviation reached at this rate (relative).
        deviation: f64,
    },
}

impl fmt::Display for WeightingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WeightingError::InvalidSampleRate { value } => {
                write!(
                    f,
                    "sample rate {value} Hz: expected a positive finite rate in Hz"
                )
            }
            WeightingError::SampleRateTooLow {
                weighting,
                sample_rate,
                band,
                deviation,
                needed,
            } => {
                write!(
                    f,
                    "{weighting} at {sample_rate} Hz: the digital filter deviates from the \
                     analog weighting by "
                )?;
                if deviation.is_finite() {
                    write!(f, "{:.2} %", 100.0 * deviation)?;
                } else {
                    write!(f, "an unbounded amount (the band reaches Nyquist)")?;
                }
                write!(
                    f,
                    " over {}–{} Hz (at most {} % allowed); sample at {needed:.0} Hz or more",
                    band.0,
                    band.1,
                    100.0 * TOLERANCE
                )
            }
            WeightingError::SampleRateTooHigh {
                weighting,
                sample_rate,
                band,
                deviation,
                at_most,
            } => write!(
                f,
                "{weighting} at {sample_rate} Hz: second-order sections at this rate cannot \
                 resolve {}–{} Hz (deviation {:.2} %, at most {} % allowed); decimate the \
                 record to {at_most:.0} Hz or less",
                band.0,
                band.1,
                100.0 * deviation.min(1e9),
                100.0 * TOLERANCE
            ),
            WeightingError::NoDiscretization {
                weighting,
                sample_rate,
                deviation,
            } => write!(
                f,
                "{weighting} at {sample_rate} Hz: no discretization found within {} % \
                 (deviation {:.2} %) at this or any nearby rate",
                100.0 * TOLERANCE,
                100.0 * deviation.min(1e9)
            ),
        }
    }
}

impl std::error::Error for WeightingError {}

/// A weighting as a cascade of digital second-order sections at a sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightingFilter {
    weighting: FrequencyWeighting,
    sample_rate: f64,
    sections: Vec<Biquad>,
    methods: Vec<Discretization>,
    max_error: f64,
}

impl WeightingFilter {
    /// The filter of `weighting` at `sample_rate` (Hz): the discretization that deviates least
    /// from the analog magnitude over the band, refused if that is more than [`TOLERANCE`].
    pub fn new(weighting: FrequencyWeighting, sample_rate: f64) -> Result<Self, WeightingError> {
        if !(sample_rate > 0.0 && sample_rate.is_finite()) {
            return Err(WeightingError::InvalidSampleRate { value: sample_rate });
        }
        let best = design(weighting, sample_rate);
        let deviation = best.as_ref().map_or(f64::INFINITY, |f| f.max_error);
        if let Some(filter) = best.filter(|f| f.max_error <= TOLERANCE) {
            return Ok(filter);
        }
        let band = weighting.band();
        if let Some(needed) = rate_above(weighting, sample_rate) {
            Err(WeightingError::SampleRateTooLow {
                weighting,
                sample_rate,
                band,
                deviation,
                needed,
            })
        } else if let Some(at_most) = rate_below(weighting, sample_rate) {
            Err(WeightingError::SampleRateTooHigh {
                weighting,
                sample_rate,
                band,
                deviation,
                at_most,
            })
        } else {
            Err(WeightingError::NoDiscretization {
                weighting,
                sample_rate,
                deviation,
            })
        }
    }

    /// The weighting.
    pub fn weighting(&self) -> FrequencyWeighting {
        self.weighting
    }

    /// The sample rate (Hz).
    pub fn sample_rate(&self) -> f64 {
        self.sample_rate
    }

    /// The second-order sections, in cascade order.
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// How each section was discretized.
    pub fn methods(&self) -> &[Discretization] {
        &self.methods
    }

    /// The largest relative deviation of `|H(e^{jωT})|` from the analog `|W(jω)|` over the
    /// band, measured on [`ERROR_GRID`] frequencies.
    pub fn max_error(&self) -> f64 {
        self.max_error
    }

    /// The digital response `H(e^{j 2π f T})` at the frequency `f` (Hz).
    pub fn response(&self, f: f64) -> Complex<f64> {
        let theta = 2.0 * PI * f / self.sample_rate;
        self.sections.iter().map(|s| s.at(theta)).product()
    }

    /// The weighted history of the samples `x` (uniform at the filter's rate), the filter
    /// starting from rest. A non-finite sample makes the rest of the output non-finite.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        self.apply_in_place(&mut y);
        y
    }

    /// [`apply`](Self::apply) in place.
    pub fn apply_in_place(&self, x: &mut [f64]) {
        // The cascade runs sample by sample through every section, the section count known to
        // the compiler, so that the sections' recursions overlap in the pipeline.
        match *self.sections.as_slice() {
            [a, b] => cascade(&[a, b], x),
            [a, b, c] => cascade(&[a, b, c], x),
            [a, b, c, d] => cascade(&[a, b, c, d], x),
            ref other => other.iter().for_each(|s| cascade(&[*s], x)),
        }
    }
}

/// The sections `sections` in cascade over `x`, in place, from rest.
fn cascade<const N: usize>(sections: &[Biquad; N], x: &mut [f64]) {
    // Direct form I: per section the last two inputs and outputs.
    let mut past = [[0.0f64; 4]; N];
    for v in x.iter_mut() {
        let mut u = *v;
        for (s, p) in sections.iter().zip(past.iter_mut()) {
            let y = (s.b[0] * u + s.b[1] * p[0] + s.b[2] * p[1]) - (s.a[0] * p[2] + s.a[1] * p[3]);
            *p = [u, p[0], y, p[2]];
            u = y;
        }
        *v = u;
    }
}

/// A discretized section with its response on the design grid.
type Candidate = (Discretization, Biquad, Vec<Complex<f64>>);

/// The best of the `3ⁿ` discretizations at `sample_rate`, or `None` if the band reaches Nyquist.
fn design(weighting: FrequencyWeighting, sample_rate: f64) -> Option<WeightingFilter> {
    let (lo, hi) = weighting.band();
    if hi >= 0.5 * sample_rate {
        return None;
    }
    let t = 1.0 / sample_rate;
    let grid: Vec<f64> = (0..ERROR_GRID)
        .map(|i| lo * (hi / lo).powf(i as f64 / (ERROR_GRID - 1) as f64))
        .collect();
    let analog: Vec<f64> = grid.iter().map(|&f| weighting.gain(f)).collect();
    // Every candidate of every section, with its response on the grid.
    let candidates: Vec<Vec<Candidate>> = weighting
        .sections()
        .iter()
        .map(|sec| {
            let mut v = vec![(Discretization::Matched, sec.matched(t, 2.0 * PI * lo))];
            let edges = [
                (Discretization::BilinearAtCorner, sec.corner),
                (Discretization::BilinearAtBandEdge, 2.0 * PI * hi),
            ];
            for (method, w0) in edges {
                if let Some(b) = sec.bilinear(t, w0) {
                    v.push((method, b));
                }
            }
            v.into_iter()
                .map(|(m, b)| {
                    let h = grid.iter().map(|&f| b.at(2.0 * PI * f * t)).collect();
                    (m, b, h)
                })
                .collect()
        })
        .collect();
    let combinations: usize = candidates.iter().map(Vec::len).product();
    (0..combinations)
        .map(|mut index| {
            let chosen: Vec<&Candidate> = candidates
                .iter()
                .map(|c| {
                    let pick = &c[index % c.len()];
                    index /= c.len();
                    pick
                })
                .collect();
            let error = (0..grid.len())
                .map(|i| {
                    let h: Complex<f64> = chosen.iter().map(|c| c.2[i]).product();
                    let e = (h.norm() / analog[i] - 1.0).abs();
                    if e.is_finite() { e } else { f64::INFINITY }
                })
                .fold(0.0, f64::max);
            WeightingFilter {
                weighting,
                sample_rate,
                sections: chosen.iter().map(|c| c.1).collect(),
                methods: chosen.iter().map(|c| c.0).collect(),
                max_error: error,
            }
        })
        .min_by(|a, b| a.max_error.total_cmp(&b.max_error))
}

/// Whether the weighting meets [`TOLERANCE`] at `fs`.
fn passes(weighting: FrequencyWeighting, fs: f64) -> bool {
    design(weighting, fs).is_some_and(|f| f.max_error <= TOLERANCE)
}

/// Refines a passing rate `good` towards a failing one `bad` to 0.1 % by geometric bisection.
fn bisect(weighting: FrequencyWeighting, mut good: f64, mut bad: f64) -> f64 {
    while (good / bad - 1.0).abs() > 1e-3 {
        let mid = (good * bad).sqrt();
        if passes(weighting, mid) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    good
}

/// A rate above the failing `fs` at which the weighting meets [`TOLERANCE`], rounded up to a
/// whole Hz; `None` if none is found below [`PRECISION_LIMIT`] times the band's upper edge.
fn rate_above(weighting: FrequencyWeighting, fs: f64) -> Option<f64> {
    let ceiling = PRECISION_LIMIT * weighting.band().1;
    let mut bad = fs;
    let mut good = fs.max(2.0 * weighting.band().1) * 2.0;
    while !passes(weighting, good) {
        if good >= ceiling {
            return None;
        }
        bad = good;
        good *= 2.0;
    }
    Some(refined(
        weighting,
        good,
        bisect(weighting, good, bad).ceil(),
    ))
}

/// `candidate` if it passes, else the verified `good` (near the precision limit the deviation
/// is not monotone in the rate, so a bisected rate rounded to whole Hz may fail).
fn refined(weighting: FrequencyWeighting, good: f64, candidate: f64) -> f64 {
    if passes(weighting, candidate) {
        candidate
    } else {
        good
    }
}

/// A rate below the failing `fs` (and above twice the band's upper edge) at which the weighting
/// meets [`TOLERANCE`], rounded down to a whole Hz.
fn rate_below(weighting: FrequencyWeighting, fs: f64) -> Option<f64> {
    let floor = 2.0 * weighting.band().1;
    let mut bad = fs;
    let mut good = fs / 2.0;
    while !passes(weighting, good) {
        if good <= floor {
            return None;
        }
        bad = good;
        good /= 2.0;
    }
    Some(refined(
        weighting,
        good,
        bisect(weighting, good, bad).floor(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comfort::Weighting;

    /// `(nominal frequency in Hz, weighting factor × 1000 as printed)`.
    type Table = &'static [(f64, &'static str)];

    // ISO 2631-1:1997 Table 3 (Wk, Wd, Wf) and Table 4 (Wc, We, Wj), weighting factors × 1000
    // at the nominal one-third-octave frequencies, as transcribed in public code: a Python
    // `ISO2631Analyzer` class ("Exact frequency weightings from ISO 2631-1 Tables 3 and 4")
    // found by text search of public GitHub sources (the index does not name its repository).
    // Two of its entries are typing errors against everything else: Wd at 10 Hz reads 212
    // where a second public transcription (an ADXL343 logger's `REF_WD`, Wk and Wd 0.5–80 Hz,
    // agreeing with the first elsewhere) reads 0.201, used here; Wj at 4 Hz reads 528 between
    // 524 (3.15 Hz) and 793 (5 Hz), left out, as no second source was found.
    #[rustfmt::skip]
    const WK: Table = &[
        (0.1, "31.2"), (0.125, "48.6"), (0.16, "79.0"), (0.2, "121"), (0.25, "182"),
        (0.315, "263"), (0.4, "352"), (0.5, "418"), (0.63, "459"), (0.8, "477"), (1.0, "482"),
        (1.25, "484"), (1.6, "494"), (2.0, "531"), (2.5, "631"), (3.15, "804"), (4.0, "967"),
        (5.0, "1039"), (6.3, "1054"), (8.0, "1036"), (10.0, "988"), (12.5, "902"), (16.0, "768"),
        (20.0, "636"), (25.0, "513"), (31.5, "405"), (40.0, "314"), (50.0, "246"), (63.0, "186"),
        (80.0, "132"),
    ];
    #[rustfmt::skip]
    const WD: Table = &[
        (0.1, "62.4"), (0.125, "97.3"), (0.16, "158"), (0.2, "243"), (0.25, "365"), (0.315, "530"),
        (0.4, "713"), (0.5, "853"), (0.63, "944"), (0.8, "992"), (1.0, "1011"), (1.25, "1008"),
        (1.6, "968"), (2.0, "890"), (2.5, "776"), (3.15, "642"), (4.0, "512"), (5.0, "409"),
        (6.3, "323"), (8.0, "253"), (10.0, "201"), (12.5, "161"), (16.0, "125"), (20.0, "100"),
        (25.0, "80.0"), (31.5, "63.2"), (40.0, "49.4"), (50.0, "38.8"), (63.0, "29.5"),
        (80.0, "21.1"),
    ];
    #[rustfmt::skip]
    const WF: Table = &[
        (0.02, "24.2"), (0.025, "37.7"), (0.0315, "59.7"), (0.04, "97.1"), (0.05, "157"),
        (0.063, "267"), (0.08, "461"), (0.1, "695"), (0.125, "895"), (0.16, "1006"), (0.2, "992"),
        (0.25, "854"), (0.315, "619"), (0.4, "384"), (0.5, "224"), (0.63, "116"), (0.8, "53.0"),
        (1.0, "23.5"), (1.25, "9.98"), (1.6, "3.77"), (2.0, "1.55"), (2.5, "0.64"), (3.15, "0.25"),
        (4.0, "0.097"),
    ];
    #[rustfmt::skip]
    const WC: Table = &[
        (0.1, "62.4"), (0.125, "97.2"), (0.16, "158"), (0.2, "243"), (0.25, "364"), (0.315, "527"),
        (0.4, "708"), (0.5, "843"), (0.63, "929"), (0.8, "972"), (1.0, "991"), (1.25, "1000"),
        (1.6, "1007"), (2.0, "1012"), (2.5, "1017"), (3.15, "1022"), (4.0, "1024"), (5.0, "1013"),
        (6.3, "974"), (8.0, "891"), (10.0, "776"), (12.5, "647"), (16.0, "512"), (20.0, "409"),
        (25.0, "325"), (31.5, "256"), (40.0, "199"), (50.0, "156"), (63.0, "118"), (80.0, "84.4"),
    ];
    #[rustfmt::skip]
    const WE: Table = &[
        (0.1, "62.5"), (0.125, "97.5"), (0.16, "159"), (0.2, "245"), (0.25, "368"), (0.315, "536"),
        (0.4, "723"), (0.5, "862"), (0.63, "939"), (0.8, "941"), (1.0, "880"), (1.25, "772"),
        (1.6, "632"), (2.0, "512"), (2.5, "409"), (3.15, "323"), (4.0, "253"), (5.0, "202"),
        (6.3, "160"), (8.0, "125"), (10.0, "100"), (12.5, "80.1"), (16.0, "62.5"), (20.0, "50.0"),
        (25.0, "39.9"), (31.5, "31.6"), (40.0, "24.7"), (50.0, "19.4"), (63.0, "14.8"),
        (80.0, "10.5"),
    ];
    #[rustfmt::skip]
    const WJ: Table = &[
        (0.1, "31.0"), (0.125, "48.3"), (0.16, "78.5"), (0.2, "120"), (0.25, "181"),
        (0.315, "262"), (0.4, "351"), (0.5, "417"), (0.63, "458"), (0.8, "478"), (1.0, "484"),
        (1.25, "485"), (1.6, "483"), (2.0, "482"), (2.5, "489"), (3.15, "524"), (5.0, "793"),
        (6.3, "946"), (8.0, "1017"), (10.0, "1030"), (12.5, "1026"), (16.0, "1018"),
        (20.0, "1012"), (25.0, "1007"), (31.5, "1001"), (40.0, "991"), (50.0, "972"),
        (63.0, "931"), (80.0, "843"),
    ];

    /// One unit of the last digit printed.
    fn unit(printed: &str) -> f64 {
        printed
            .split_once('.')
            .map_or(1.0, |(_, decimals)| 10f64.powi(-(decimals.len() as i32)))
    }

    #[test]
    fn the_analog_weightings_reproduce_iso_2631_1_tables_3_and_4() {
        // The tables print |W| rounded, computed at the nominal frequencies (at the exact band
        // centres 10^(n/10) the low-frequency entries would differ by up to 2 %).
        for (w, table) in [
            (FrequencyWeighting::Wk, WK),
            (FrequencyWeighting::Wd, WD),
            (FrequencyWeighting::Wf, WF),
            (FrequencyWeighting::Wc, WC),
            (FrequencyWeighting::We, WE),
            (FrequencyWeighting::Wj, WJ),
        ] {
            for &(f, printed) in table {
                let value: f64 = printed.parse().unwrap();
                let computed = 1000.0 * w.gain(f);
                assert!(
                    (computed - value).abs() <= unit(printed),
                    "{w} at {f} Hz: {computed} against the table's {printed}"
                );
            }
        }
    }

    #[test]
    fn the_analog_wh_reproduces_iso_5349_1_table_a2() {
        // ISO 5349-1:2001 Table A.2, Wh for one-third-octave bands i = 8 … 31, as reproduced
        // (JIS B 7761-3 extract) in Japan's MHLW guideline on hand–arm vibration, attachment 3,
        // https://621617.o9qnc.group/horei/hor1-50/hor1-50-28-1-4.html (mirror). This table is
        // computed at the exact band centres 10^(i/10) Hz.
        #[rustfmt::skip]
        let table: &[(i32, &str)] = &[
            (8, "0.727"), (9, "0.873"), (10, "0.951"), (11, "0.958"), (12, "0.896"), (13, "0.782"),
            (14, "0.647"), (15, "0.519"), (16, "0.411"), (17, "0.324"), (18, "0.256"),
            (19, "0.202"), (20, "0.160"), (21, "0.127"), (22, "0.101"), (23, "0.0799"),
            (24, "0.0634"), (25, "0.0503"), (26, "0.0398"), (27, "0.0314"), (28, "0.0245"),
            (29, "0.0186"), (30, "0.0135"), (31, "0.00894"),
        ];
        for &(i, printed) in table {
            let f = 10f64.powf(i as f64 / 10.0);
            let value: f64 = printed.parse().unwrap();
            let computed = FrequencyWeighting::Wh.gain(f);
            assert!(
                (computed - value).abs() <= 0.5 * unit(printed),
                "Wh band {i} ({f} Hz): {computed} against the table's {printed}"
            );
        }
    }

    #[test]
    fn comfort_uses_the_same_definition() {
        for f in [0.3, 1.0, 4.0, 8.0, 30.0, 90.0] {
            assert_eq!(Weighting::Wk.gain(f), FrequencyWeighting::Wk.gain(f));
            assert_eq!(Weighting::Wd.gain(f), FrequencyWeighting::Wd.gain(f));
        }
    }

    #[test]
    fn the_filters_match_the_analog_weightings_over_their_bands() {
        // 2000 frequencies over each band, none on the design grid, at typical rates.
        for (w, rates) in [
            (
                FrequencyWeighting::Wk,
                &[413.0, 500.0, 512.0, 1000.0, 2000.0, 5000.0][..],
            ),
            (FrequencyWeighting::Wd, &[500.0, 1000.0, 4096.0][..]),
            (FrequencyWeighting::Wc, &[500.0, 1000.0][..]),
            (FrequencyWeighting::We, &[500.0, 1000.0][..]),
            (FrequencyWeighting::Wb, &[500.0, 1000.0][..]),
            (FrequencyWeighting::Wj, &[500.0, 1000.0, 2000.0][..]),
            (FrequencyWeighting::Wf, &[8.0, 20.0, 100.0, 1000.0][..]),
            (FrequencyWeighting::Wh, &[8000.0, 10000.0, 20000.0][..]),
        ] {
            let (lo, hi) = w.band();
            for &fs in rates {
                let filter = WeightingFilter::new(w, fs).unwrap();
                assert!(filter.max_error() <= TOLERANCE);
                let mut worst = 0.0f64;
                for i in 0..2000 {
                    let f = lo * (hi / lo).powf((i as f64 + 0.37) / 2000.0);
                    let analog = if w == FrequencyWeighting::Wk {
                        Weighting::Wk.gain(f)
                    } else if w == FrequencyWeighting::Wd {
                        Weighting::Wd.gain(f)
                    } else {
                        w.gain(f)
                    };
                    worst = worst.max((filter.response(f).norm() / analog - 1.0).abs());
                }
                assert!(worst <= TOLERANCE, "{w} at {fs} Hz deviates by {worst}");
                // The stated deviation is the deviation (the grid misses nothing).
                assert!(
                    (worst - filter.max_error()).abs() <= 0.02 * filter.max_error() + 1e-9,
                    "{w} at {fs} Hz: {worst} against the stated {}",
                    filter.max_error()
                );
            }
        }
    }

    #[test]
    fn the_measured_deviations_that_the_module_docs_state() {
        let e = |w, fs| WeightingFilter::new(w, fs).map(|f| f.max_error());
        let wk500 = e(FrequencyWeighting::Wk, 500.0).unwrap();
        assert!((0.003..0.0045).contains(&wk500), "{wk500}");
        assert!(e(FrequencyWeighting::Wk, 1000.0).unwrap() < 0.001);
        assert!(e(FrequencyWeighting::Wh, 8000.0).unwrap() < 0.002);
        assert!(e(FrequencyWeighting::Wh, 5000.0).is_err());
    }

    #[test]
    fn a_rate_too_low_says_which_rate_is_enough() {
        for (w, fs) in [
            (FrequencyWeighting::Wk, 250.0),
            (FrequencyWeighting::Wk, 100.0),
            (FrequencyWeighting::Wj, 400.0),
            (FrequencyWeighting::Wh, 2000.0),
            (FrequencyWeighting::Wf, 1.0),
        ] {
            let Err(WeightingError::SampleRateTooLow {
                needed, deviation, ..
            }) = WeightingFilter::new(w, fs)
            else {
                panic!("{w} at {fs} Hz should be refused");
            };
            assert!(deviation > TOLERANCE);
            assert!(needed > fs);
            assert!(WeightingFilter::new(w, needed).is_ok(), "{w}: {needed} Hz");
            assert!(
                WeightingFilter::new(w, needed / 1.01).is_err(),
                "{w}: {needed} Hz"
            );
        }
        for (w, fs) in [
            (FrequencyWeighting::Wk, 1e8),
            (FrequencyWeighting::Wf, 1e7),
            (FrequencyWeighting::Wf, 1e8),
        ] {
            let Err(WeightingError::SampleRateTooHigh { at_most, .. }) =
                WeightingFilter::new(w, fs)
            else {
                panic!("{w} at {fs} Hz should be refused as too high");
            };
            assert!(at_most < fs);
            assert!(
                WeightingFilter::new(w, at_most).is_ok(),
                "{w}: {at_most} Hz"
            );
        }
        let message = WeightingFilter::new(FrequencyWeighting::Wk, 100.0)
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("Nyquist") && message.contains("sample at"),
            "{message}"
        );
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                WeightingFilter::new(FrequencyWeighting::Wk, bad),
                Err(WeightingError::InvalidSampleRate { .. })
            ));
        }
    }

    #[test]
    fn the_filter_state_space_is_the_stated_response() {
        // The impulse response's DFT over a long window is the digital response (checks the
        // recursion against the coefficients, independently of any sinusoid).
        let filter = WeightingFilter::new(FrequencyWeighting::Wk, 1000.0).unwrap();
        let n = 1 << 16;
        let mut x = vec![0.0; n];
        x[0] = 1.0;
        let h = filter.apply(&x);
        for f in [0.5, 3.0, 10.0, 55.0] {
            let theta = 2.0 * PI * f / 1000.0;
            let dft: Complex<f64> = h
                .iter()
                .enumerate()
                .map(|(k, v)| Complex::from_polar(*v, -theta * k as f64))
                .sum();
            assert!((dft - filter.response(f)).norm() < 1e-9, "{f} Hz");
        }
    }
}
