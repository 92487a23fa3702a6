//! Independent routes to the damping numbers, solved with nalgebra directly, and the settling
//! of a step response read from its envelope.
//!
//! - The modal damping ratio `ζ_r = x_rᵀ C x_r / (2 ω_r)` of the `M`-normalized shapes.
//! - Settling: the deviation `e(t) = max_h |δq_h(t) − δq_h(∞)|` of the heights decays, once the
//!   fast modes are gone, as the envelope `A e^(−σ t)` of the slowest pole that carries them;
//!   its local maxima fitted by least squares in `ln e` give `σ` and `A`, and the envelope
//!   crosses the band `b` at `ln(A / b) / σ`.

use mbody::core::TimeHistory;
use nalgebra::DMatrix;

/// The modal damping ratio `x_rᵀ C x_r / (2 ω_r)` of every mode with `ω² > 0` (`None` else),
/// from `ω²` and the `M`-normalized shapes of `K x = ω² M x` solved independently
/// (`zoo_support::generalized_eigen`).
pub fn modal_damping_ratios(
    omega2: &[f64],
    shapes: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Vec<Option<f64>> {
    let floor = 1e-9 * omega2.iter().fold(0.0_f64, |a, w| a.max(w.abs()));
    omega2
        .iter()
        .enumerate()
        .map(|(r, &w2)| {
            (w2 > floor).then(|| {
                let x = shapes.column(r);
                (x.transpose() * c * x)[(0, 0)] / (2.0 * w2.sqrt())
            })
        })
        .collect()
}

/// The envelope of a step response's heights about their settled values.
#[derive(Debug, Clone, Copy)]
pub struct Envelope {
    /// The fitted decay rate `σ` (1/s).
    pub decay: f64,
    /// The envelope's crossing of the band, `ln(A / b) / σ` (s).
    pub crossing: f64,
    /// The last sample at which `e(t) > b` (s).
    pub last_outside: f64,
    /// The largest relative misfit of the local maxima from the fitted envelope.
    pub misfit: f64,
}

/// The envelope of `e(t) = max_h |q_h(t) − q0_h − settled_h|` over `rows`, fitted to its local
/// maxima at times in `fit` (s), against the band `band`.
pub fn envelope(
    h: &TimeHistory,
    q0: &[f64],
    rows: &[(usize, f64)],
    fit: (f64, f64),
    band: f64,
) -> Envelope {
    let e: Vec<f64> = (0..h.t.len())
        .map(|k| {
            rows.iter()
                .map(|&(i, s)| (h.q[(i, k)] - q0[i] - s).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let last_outside = (0..e.len())
        .rev()
        .find(|&k| e[k] > band)
        .map_or(0.0, |k| h.t[k]);
    let peaks: Vec<(f64, f64)> = (1..e.len() - 1)
        .filter(|&k| e[k] >= e[k - 1] && e[k] > e[k + 1])
        .filter(|&k| h.t[k] >= fit.0 && h.t[k] <= fit.1)
        .map(|k| (h.t[k], e[k].ln()))
        .collect();
    assert!(peaks.len() >= 4, "too few maxima to fit: {peaks:?}");
    let n = peaks.len() as f64;
    let (st, sy) = peaks
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, y)| (a + t, b + y));
    let (mt, my) = (st / n, sy / n);
    let (stt, sty) = peaks.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
        (a + (t - mt) * (t - mt), b + (t - mt) * (y - my))
    });
    let slope = sty / stt;
    let ln_a = my - slope * mt;
    let misfit = peaks
        .iter()
        .map(|(t, y)| (y - (ln_a + slope * t)).abs())
        .fold(0.0, f64::max);
    Envelope {
        decay: -slope,
        crossing: (ln_a - band.ln()) / -slope,
        last_outside,
        misfit: misfit.exp() - 1.0,
    }
}
