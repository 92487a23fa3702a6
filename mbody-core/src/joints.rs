//! The forces of the loop-closing joints at an equilibrium, from the multipliers.
//!
//! Convention, as everywhere: `M q̈ + Φ_qᵀ λ = Q`, so the joints act on the coordinates with the
//! generalized force `−Φ_qᵀ λ`, and each loop statement with its own rows of `Φ` and `λ`.
//!
//! * `join j P to Q` has the rows `Φ = P − Q` (world `x`, `y`). The virtual work of the force
//!   `F` that the joint puts on the body of `P` (and `−F` on that of `Q`) is
//!   `F · (δP − δQ) = F · Φ_q δq`, so `F = −λ`: the force on the body of the joint's first
//!   point, in the world frame (N).
//! * `join j P along O, D` has one row, the signed distance of `P` from the line,
//!   `Φ = (D × (P − O)) / |D|`, positive to the left of `D`; its gradient in `P` is the unit
//!   normal `n` to the left of `D`, so the force on the body of `P` is `−λ n`: a normal force
//!   `−λ` (N), positive pushing `P` to the left of the line's direction.
//! * `constraint c L = R` has one row `L − R`; its multiplier is a generalized force per unit
//!   of the constraint, reported as it is.

use crate::model::{LoopKind, ModelInfo};

/// The force of one loop-closing statement (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct JointForce {
    /// The statement's name in the model file.
    pub name: String,
    /// What kind of statement it is.
    pub kind: LoopKind,
    /// The bodies the loop closes (as [`LoopInfo::bodies`](crate::LoopInfo)).
    pub bodies: Vec<String>,
    /// Its multipliers `λ`, one per row.
    pub multipliers: Vec<f64>,
    /// A pin: the force `F = −λ` on the body of the joint's first point, world `x, y` (N).
    pub force: Option<[f64; 2]>,
    /// A slider: the normal force `−λ` on the sliding point, positive to the left of the
    /// line's direction (N).
    pub normal_force: Option<f64>,
    /// `−Φ_qᵀ λ` of its rows alone: what it contributes to each coordinate's balance.
    pub generalized: Vec<f64>,
}

/// The joint forces of every loop statement of `info`, from the multipliers `lambda` and the
/// constraint Jacobian `jac` (`r × n`, column-major).
pub fn joint_forces(info: &ModelInfo, lambda: &[f64], jac: &[f64]) -> Vec<JointForce> {
    let n = info.coordinates.len();
    let r = lambda.len();
    info.loops
        .iter()
        .map(|l| {
            let rows = l.first..(l.first + l.equations).min(r);
            let multipliers = lambda[rows.clone()].to_vec();
            let generalized = (0..n)
                .map(|j| {
                    -rows
                        .clone()
                        .map(|i| jac[i + j * r] * lambda[i])
                        .sum::<f64>()
                })
                .collect();
            let (force, normal_force) = match (l.kind, multipliers.as_slice()) {
                (LoopKind::Pin, &[x, y]) => (Some([-x, -y]), None),
                (LoopKind::Slider, &[s]) => (None, Some(-s)),
                _ => (None, None),
            };
            JointForce {
                name: l.name.clone(),
                kind: l.kind,
                bodies: l.bodies.clone(),
                multipliers,
                force,
                normal_force,
                generalized,
            }
        })
        .collect()
}
