//! Time histories on a uniform sample grid: the common output of the linear response and the
//! nonlinear simulation, so that the two can be overlaid.
//!
//! Samples are at `t_k = k Δt`, `k = 0 … K`, `K = round(t_end / Δt)`. Every matrix holds one
//! column per sample: coordinates `q` (absolute, not deviations), rates `q̇`, accelerations `q̈`,
//! inputs `u`, `u̇` (right limits at a breakpoint; the Dirac of an ideal step is not sampled) and
//! point positions (`x, y` pairs, in the order of [`ModelInfo::points`](crate::ModelInfo)). At a
//! jump time the sample is the value just after the jump.

use nalgebra::DMatrix;

use crate::error::AnalysisError;

/// A uniform sample grid `t_k = k Δt` up to `t_end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleGrid {
    /// The last sample time (s), `>= 0`.
    pub t_end: f64,
    /// The sample interval `Δt > 0` (s).
    pub dt: f64,
}

impl Default for SampleGrid {
    fn default() -> Self {
        SampleGrid {
            t_end: 3.0,
            dt: 1e-3,
        }
    }
}

/// At most this many samples (a guard against a mistyped `Δt`).
pub const MAX_SAMPLES: usize = 100_000_000;

impl SampleGrid {
    /// The number of intervals `K`, checked.
    pub fn intervals(&self) -> Result<usize, AnalysisError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(AnalysisError::InvalidOption {
                option: "dt",
                value: self.dt.to_string(),
                expected: "a positive finite sample interval",
            });
        }
        let k = self.t_end / self.dt;
        if !(self.t_end.is_finite() && self.t_end >= 0.0) || k > MAX_SAMPLES as f64 {
            return Err(AnalysisError::InvalidOption {
                option: "t_end",
                value: self.t_end.to_string(),
                expected: "a finite end time >= 0 with at most 1e8 samples",
            });
        }
        Ok(k.round() as usize)
    }

    /// The sample times.
    pub fn times(&self) -> Result<Vec<f64>, AnalysisError> {
        let k = self.intervals()?;
        Ok((0..=k).map(|i| i as f64 * self.dt).collect())
    }
}

/// The energy account per sample of a nonlinear simulation.
///
/// `potential` is the energy stored: the model's `V` without the energy `E(δ)` of each
/// unilateral contact that does not push (lifted off, or deflected with its law clamped at zero
/// force). Such a contact is assumed to recover its shape at once: the energy it held when it
/// stopped pushing is booked in `dissipated`, and taken back out if it pushes again while still
/// deflected. `dissipated` also integrates the damping power of the dampers and of the pushing
/// contacts (`2 D`, exact for dampers and force laws, whose `D = ½ (f(x, ẋ) − f(x, 0)) ẋ`; a
/// dissipation function written directly counts as `2 D`, exact when it is quadratic in the
/// rates). With constant inputs `T + V + W` ([`Energies::balance`]) stays at its start value;
/// a moving input works on the model besides (not booked here).
#[derive(Debug, Clone, PartialEq)]
pub struct Energies {
    /// `T` (J).
    pub kinetic: Vec<f64>,
    /// `V` stored (J): without the energies of the contacts that do not push.
    pub potential: Vec<f64>,
    /// `W` (J): the energy dissipated since `t = 0`.
    pub dissipated: Vec<f64>,
}

impl Energies {
    /// `T + V` per sample: the mechanical energy.
    pub fn total(&self) -> Vec<f64> {
        self.kinetic
            .iter()
            .zip(&self.potential)
            .map(|(t, v)| t + v)
            .collect()
    }

    /// `T + V + W` per sample: constant for constant inputs (see the type docs).
    pub fn balance(&self) -> Vec<f64> {
        self.total()
            .iter()
            .zip(&self.dissipated)
            .map(|(e, w)| e + w)
            .collect()
    }
}

/// Sampled time histories (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeHistory {
    /// Coordinate names, the rows of `q`, `qd`, `qdd`.
    pub coordinates: Vec<String>,
    /// Input names, the rows of `u`, `ud`.
    pub inputs: Vec<String>,
    /// Point names; point `i` is rows `2i` (x) and `2i + 1` (y) of `positions`.
    pub points: Vec<String>,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Coordinates, `n x samples`.
    pub q: DMatrix<f64>,
    /// Rates, `n x samples`.
    pub qd: DMatrix<f64>,
    /// Accelerations, `n x samples`.
    pub qdd: DMatrix<f64>,
    /// Inputs, `m x samples`.
    pub u: DMatrix<f64>,
    /// Input rates, `m x samples`.
    pub ud: DMatrix<f64>,
    /// Point positions, `2 points x samples` (empty rows when no points were asked for).
    pub positions: DMatrix<f64>,
    /// `T`, `V` and the dissipated energy per sample (the nonlinear simulation gives them; the
    /// linear response not).
    pub energy: Option<Energies>,
}

fn row(m: &DMatrix<f64>, i: usize) -> Vec<f64> {
    m.row(i).iter().copied().collect()
}

impl TimeHistory {
    pub(crate) fn zeros(
        coordinates: Vec<String>,
        inputs: Vec<String>,
        points: Vec<String>,
        t: Vec<f64>,
    ) -> Self {
        let (n, m, p, k) = (coordinates.len(), inputs.len(), points.len(), t.len());
        TimeHistory {
            q: DMatrix::zeros(n, k),
            qd: DMatrix::zeros(n, k),
            qdd: DMatrix::zeros(n, k),
            u: DMatrix::zeros(m, k),
            ud: DMatrix::zeros(m, k),
            positions: DMatrix::zeros(2 * p, k),
            coordinates,
            inputs,
            points,
            t,
            energy: None,
        }
    }

    /// Keeps the first `k` samples.
    pub(crate) fn truncate(&mut self, k: usize) {
        let k = k.min(self.len());
        self.t.truncate(k);
        for m in [
            &mut self.q,
            &mut self.qd,
            &mut self.qdd,
            &mut self.u,
            &mut self.ud,
            &mut self.positions,
        ] {
            *m = m.columns(0, k).into_owned();
        }
        if let Some(e) = &mut self.energy {
            e.kinetic.truncate(k);
            e.potential.truncate(k);
            e.dissipated.truncate(k);
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// `true` when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| *c == name)
    }

    /// The history of the coordinate `name`.
    pub fn coordinate(&self, name: &str) -> Option<Vec<f64>> {
        self.index(name).map(|i| row(&self.q, i))
    }

    /// The history of the rate of `name`.
    pub fn velocity(&self, name: &str) -> Option<Vec<f64>> {
        self.index(name).map(|i| row(&self.qd, i))
    }

    /// The history of the acceleration of `name`.
    pub fn acceleration(&self, name: &str) -> Option<Vec<f64>> {
        self.index(name).map(|i| row(&self.qdd, i))
    }

    /// The history of the input `name`.
    pub fn input(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.inputs.iter().position(|c| *c == name)?;
        Some(row(&self.u, i))
    }

    /// The `x` and `y` histories of the point `name`.
    pub fn point(&self, name: &str) -> Option<(Vec<f64>, Vec<f64>)> {
        let i = self.points.iter().position(|c| *c == name)?;
        (2 * i + 1 < self.positions.nrows())
            .then(|| (row(&self.positions, 2 * i), row(&self.positions, 2 * i + 1)))
    }
}
