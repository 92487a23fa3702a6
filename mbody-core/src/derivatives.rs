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
//!
//! **Closed loops.** With `r` constraint equations `Φ(q) = 0`
//! ([`ModelInfo::equation_count`](crate::ModelInfo::equation_count)), their Jacobian `Φ_q` and
//! the geometric stiffness `G(λ) = Σ_i λ_i ∂²Φ_i/∂q²` of [`Model`], the model also gives
//!
//! ```text
//! ∂Φ/∂p_k  (r × P, entry i + k r),   ∂Φ_q/∂p_k  (r × n × P, entry i + j r + k r n),
//! ∂G(λ)/∂p_k  (n × n × P, at fixed λ),
//! Φ_q'[v] = Σ_j ∂Φ_q/∂q_j v_j  (r × n),   G'(λ)[v] = Σ_j ∂G(λ)/∂q_j v_j  (n × n),
//! ```
//!
//! which the bordered sensitivities of [`crate::sensitivity`] need. A tree model (`r = 0`) has
//! no rows and a zero geometric stiffness: the provided methods say so (they check the
//! arguments and write zeros), so a model without loops need not give them.

use crate::model::{Model, SizeError, State, tree_loop_default};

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

    /// `∂Φ/∂p_k` of the constraint equations, `r x P`. Reads `q`. A tree model has no rows.
    fn constraints_dp(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        tree_loop_default(self, s, None, false, 0, out)
    }

    /// `∂Φ_q/∂p_k` of the constraint Jacobian, `r x n x P`. Reads `q`. A tree model has no
    /// rows.
    fn constraint_jacobian_dp(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        tree_loop_default(self, s, None, false, 0, out)
    }

    /// `∂G(λ)/∂p_k` of the geometric stiffness at fixed multipliers `lambda` (length `r`),
    /// `n x n x P`. Reads `q`. Zero for a tree model.
    fn geometric_stiffness_dp(
        &self,
        p: &Self::Params,
        s: &State,
        lambda: &[f64],
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        let (n, np) = (self.info().coordinates.len(), self.info().params.len());
        tree_loop_default(self, s, Some(lambda), false, n * n * np, out)
    }

    /// `Φ_q'[v] = Σ_j ∂Φ_q/∂q_j v_j`, `r x n`, `v` given as `s.qd`. Reads `q, qd`. A tree
    /// model has no rows.
    fn constraint_jacobian_rate(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        tree_loop_default(self, s, None, true, 0, out)
    }

    /// `G'(λ)[v] = Σ_j ∂G(λ)/∂q_j v_j` at fixed multipliers `lambda`, `n x n`, `v` given as
    /// `s.qd`. Reads `q, qd`. Zero for a tree model.
    fn geometric_stiffness_rate(
        &self,
        p: &Self::Params,
        s: &State,
        lambda: &[f64],
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        let n = self.info().coordinates.len();
        tree_loop_default(self, s, Some(lambda), true, n * n, out)
    }
}
