//! The derivatives of a compiled model that sensitivities need: with respect to its
//! parameters, and along a direction in coordinate space.
//!
//! With the linearization about an equilibrium `q0` (`t = 0`, inputs `u0`) of
//! [`crate::linearize`], `M = M(q)`, `K = ∂²V/∂q²(t, q, u)` and `C = −∂Q/∂q̇` at rest
//! (`q̇ = 0`, `u̇ = 0`), the model gives, for every parameter `p_k` (`P` of them, in the order
//! of [`ModelInfo::params`](crate::ModelInfo::params)),
//!
//! ```text
//! ∂M/∂p_k,   ∂Q_static/∂p_k,   ∂K/∂p_k,   ∂C/∂p_k
//! ```
//!
//! and, along a direction `v` (read from the `qd` field of the [`State`]),
//!
//! ```text
//! M'[v] = Σ_j ∂M/∂q_j v_j,   K'[v] = Σ_j ∂K/∂q_j v_j,   C'[v] = Σ_j ∂C/∂q_j v_j,
//! ```
//!
//! the contractions that the total derivative `dX/dp_k = ∂X/∂p_k + X'[dq0/dp_k]` of a matrix
//! `X` that moves with the equilibrium needs. Matrices are column-major; the parameter index is
//! the slowest: entry `(i, j)` of `∂M/∂p_k` is at `i + j n + k n²`, entry `i` of
//! `∂Q_static/∂p_k` at `i + k n`. The compiler generates them from the same graph as the
//! model's other functions; every evaluation checks its argument lengths first.

use crate::model::{Model, SizeError, State};

/// Parameter derivatives and directional derivatives of a model (see the module docs).
pub trait ParameterDerivatives: Model {
    /// `∂M/∂p_k` for every parameter, `n x n x P`. Reads `q`.
    fn mass_matrix_dp(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂Q_static/∂p_k` of [`Model::static_forces`], `n x P`. Reads `t, q, u`.
    fn static_forces_dp(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂K/∂p_k` of the tangent stiffness [`Model::stiffness`], `n x n x P`. Reads `t, q, u`.
    fn stiffness_dp(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂C/∂p_k` of the damping `C = −∂Q/∂q̇` at rest, `n x n x P`. Reads `t, q, u`.
    fn damping_dp(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `M'[v] = Σ_j ∂M/∂q_j v_j`, `n x n`, with the direction `v` given as `s.qd`. Reads
    /// `q, qd`.
    fn mass_matrix_rate(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `K'[v] = Σ_j ∂K/∂q_j v_j`, `n x n`, `v` given as `s.qd`. Reads `t, q, qd, u`.
    fn stiffness_rate(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `C'[v] = Σ_j ∂C/∂q_j v_j` of `C` at rest, `n x n`, `v` given as `s.qd`. Reads
    /// `t, q, qd, u`.
    fn damping_rate(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;
}
