//! Transmissibility (Bode) of the linearized model: the steady-state answer of a coordinate or
//! of a point's acceleration to a harmonic road.
//!
//! **Response.** For the road height `U e^{jωt}` under the first wheel, input channel `i` sees it
//! `τᵢ` later (each wheel its own lag, [`TransmissibilityOptions::delays`]), so the inputs are
//! `δu = E(ω) U` with `Eᵢ(ω) = e^{−jωτᵢ}`. The linearized model
//! `M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇` answers with `δq = H(ω) U`,
//!
//! ```text
//! H(ω) = (K − ω² M + jω C)⁻¹ (B_u + jω B_ud) E(ω)          (crate::comfort::frequency_response)
//! ```
//!
//! a coordinate's transmissibility is its row of `H`, and a point with linearized position
//! `p0 + J δq` accelerates by `−ω² J_p H(ω) U`, `J_p` the point's `x` or `y` row of the
//! [`PointJacobian`].
//!
//! **Reference.** Per unit road height ([`Reference::Height`]: m/m or rad/m for a coordinate,
//! 1/s² for an acceleration), or per unit road acceleration `−ω² U` ([`Reference::Acceleration`]:
//! the dimensionless acceleration transmissibility of a base-excited system, 1 at `ω → 0` for a
//! body that follows the road).
//!
//! **Bode.** Magnitude `|G|` and phase `arg G` (rad) on a logarithmic grid of
//! [`TransmissibilityOptions::samples`] frequencies over the band. The phase is unwrapped along
//! the grid: each value is shifted by the multiple of `2π` that puts it within `π` of its
//! predecessor, so a grid fine enough that the phase turns by less than `π` between neighbours
//! (the delays add `ω τ`) gives the continuous phase; the first value lies in `(−π, π]`.

use std::f64::consts::PI;

use nalgebra::Complex;

use crate::comfort::frequency_response;
use crate::error::AnalysisError;
use crate::linearize::Linearization;
use crate::quadrature::check_band;
use crate::response::PointJacobian;

/// A direction in the plane of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Horizontal, along the road.
    X,
    /// Vertical, up.
    Y,
}

/// What a [`transmissibility`] answers.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// A generalized coordinate, by name.
    Coordinate(String),
    /// The acceleration of a point (a name of `ModelInfo::points`) along a ground axis.
    Acceleration {
        /// The point.
        point: String,
        /// The direction.
        axis: Axis,
    },
}

/// What the response is divided by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reference {
    /// The road height `U`.
    #[default]
    Height,
    /// The road's acceleration `−ω² U`.
    Acceleration,
}

/// Options of [`transmissibility`].
#[derive(Debug, Clone, PartialEq)]
pub struct TransmissibilityOptions {
    /// Delay of each input channel behind the first (s), one per input.
    pub delays: Vec<f64>,
    /// Frequency band (Hz), `0 < lo < hi`.
    pub band: (f64, f64),
    /// Frequencies of the logarithmic grid, at least 2.
    pub samples: usize,
    /// What the response is divided by.
    pub reference: Reference,
}

impl Default for TransmissibilityOptions {
    fn default() -> Self {
        TransmissibilityOptions {
            delays: Vec::new(),
            band: (0.1, 100.0),
            samples: 801,
            reference: Reference::Height,
        }
    }
}

/// A Bode diagram: the complex response and its magnitude and unwrapped phase on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Bode {
    /// The frequencies (Hz), logarithmically spaced.
    pub frequencies: Vec<f64>,
    /// The complex response `G(j 2π f)`.
    pub response: Vec<Complex<f64>>,
    /// `|G|`.
    pub magnitude: Vec<f64>,
    /// `arg G` (rad), unwrapped along the grid (see the module docs).
    pub phase: Vec<f64>,
}

/// The row of `H` (or of `−ω² J H`) an output reads.
enum Row {
    Coordinate(usize),
    Point(Vec<f64>),
}

/// The complex response of `output` to the road at the frequency `f` (Hz), per unit road
/// height (see the module docs).
pub fn response_at(
    lin: &Linearization,
    points: Option<&PointJacobian>,
    output: &Output,
    delays: &[f64],
    f: f64,
) -> Result<Complex<f64>, AnalysisError> {
    lin.validate()?;
    let row = output_row(lin, points, output)?;
    evaluate(lin, &row, delays, f)
}

fn output_row(
    lin: &Linearization,
    points: Option<&PointJacobian>,
    output: &Output,
) -> Result<Row, AnalysisError> {
    match output {
        Output::Coordinate(name) => lin
            .coordinates
            .iter()
            .position(|c| c == name)
            .map(Row::Coordinate)
            .ok_or_else(|| AnalysisError::UnknownCoordinate {
                name: name.clone(),
                valid: lin.coordinates.clone(),
            }),
        Output::Acceleration { point, axis } => {
            let Some(pj) = points else {
                return Err(AnalysisError::InvalidOption {
                    option: "points",
                    value: "none".into(),
                    expected: "the point Jacobian at the equilibrium (PointJacobian::of) for a point's acceleration",
                });
            };
            if pj.jacobian.ncols() != lin.dof() || pj.jacobian.nrows() != 2 * pj.points.len() {
                return Err(AnalysisError::InvalidOption {
                    option: "points",
                    value: format!(
                        "a {} x {} Jacobian of {} points",
                        pj.jacobian.nrows(),
                        pj.jacobian.ncols(),
                        pj.points.len()
                    ),
                    expected: "the point Jacobian of the same model: 2 rows per point, one column per coordinate",
                });
            }
            let k = pj.points.iter().position(|p| p == point).ok_or_else(|| {
                AnalysisError::UnknownPoint {
                    name: point.clone(),
                    valid: pj.points.clone(),
                }
            })?;
            let r = 2 * k + usize::from(*axis == Axis::Y);
            Ok(Row::Point(pj.jacobian.row(r).iter().copied().collect()))
        }
    }
}

fn evaluate(
    lin: &Linearization,
    row: &Row,
    delays: &[f64],
    f: f64,
) -> Result<Complex<f64>, AnalysisError> {
    let x = frequency_response(lin, delays, f)?;
    Ok(match row {
        Row::Coordinate(i) => x[*i],
        Row::Point(r) => {
            let w = 2.0 * PI * f;
            let y: Complex<f64> = r.iter().zip(x.iter()).map(|(a, xi)| xi * *a).sum();
            -y * (w * w)
        }
    })
}

/// The Bode diagram of `output` (see the module docs). `points` is needed for an acceleration:
/// the point Jacobian of the same model at `lin.q0`.
pub fn transmissibility(
    lin: &Linearization,
    points: Option<&PointJacobian>,
    output: &Output,
    options: &TransmissibilityOptions,
) -> Result<Bode, AnalysisError> {
    lin.validate()?;
    check_band(options.band)?;
    if options.samples < 2 {
        return Err(AnalysisError::InvalidOption {
            option: "samples",
            value: options.samples.to_string(),
            expected: "at least 2 frequencies",
        });
    }
    if let Some(d) = options.delays.iter().find(|d| !d.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            option: "delays",
            value: d.to_string(),
            expected: "finite delays in s",
        });
    }
    let row = output_row(lin, points, output)?;
    let (lo, hi) = options.band;
    let ratio = (hi / lo).ln();
    let last = (options.samples - 1) as f64;
    let frequencies: Vec<f64> = (0..options.samples)
        .map(|i| lo * (ratio * i as f64 / last).exp())
        .collect();
    let response = frequencies
        .iter()
        .map(|&f| {
            let g = evaluate(lin, &row, &options.delays, f)?;
            Ok(match options.reference {
                Reference::Height => g,
                Reference::Acceleration => {
                    let w = 2.0 * PI * f;
                    -g / (w * w)
                }
            })
        })
        .collect::<Result<Vec<_>, AnalysisError>>()?;
    let magnitude = response.iter().map(|g| g.norm()).collect();
    let mut phase: Vec<f64> = Vec::with_capacity(response.len());
    for g in &response {
        let raw = g.arg();
        let p = match phase.last() {
            Some(&prev) => raw + 2.0 * PI * ((prev - raw) / (2.0 * PI)).round(),
            None => raw,
        };
        phase.push(p);
    }
    Ok(Bode {
        frequencies,
        response,
        magnitude,
        phase,
    })
}
