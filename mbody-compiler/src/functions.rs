//! The one list of a compiled model's functions: for each, its name, its argument layout, whether
//! it returns one number, and which graph outputs it computes. The Rust emitter
//! (`generate.rs`) and the instruction tape (`evaluated.rs`) both walk this list, so a function
//! added here appears in both back ends.
//!
//! Every function also takes the parameters `p`; array outputs are written into `out`, matrices
//! column-major (entry `(i, j)` of an `r × c` matrix at `i + j r`). With `n` coordinates, `m`
//! inputs, `P` points, `C` contacts and `r` constraint equations of closed loops the output
//! lengths are `n²` (M, ∂Q/∂q, ∂Q/∂q̇, the linear damping C, K, the geometric stiffness), `n` (Q,
//! Q at rest), `n m` (∂Q/∂u, ∂Q/∂u̇ and its linear share at rest), `2 P` (points), `C` (contact deflections), `C n` and `C m` (their Jacobians), `3 C` (the contact laws), `r` (Φ, the velocity product),
//! `r n` (Φ_q) and 1 (the energies and the dissipation function). A tree model has `r = 0`.
//! The parameter derivatives of the `P` parameters are `n² P` (∂M/∂p, ∂K/∂p, ∂C/∂p) and
//! `n P` (∂Q_static/∂p), parameter slowest; the directional derivatives of M, K and C along a
//! direction `v`, given in the place of `q̇`, are `n²`. For the loops, `r P` (∂Φ/∂p), `r n P`
//! (∂Φ_q/∂p) and `n² P` (∂G(λ)/∂p at fixed `λ`), and along `v` `r n` (of Φ_q) and `n²` (of G).

use crate::equations::Equations;
use crate::graph::Id;

/// One argument of a model function besides the parameters, in the order of the signature.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arg {
    /// Time `t` (s).
    T,
    /// Coordinates `q`, length `n`.
    Q,
    /// Coordinate rates `q̇`, length `n`.
    Qd,
    /// Inputs `u`, length `m`.
    U,
    /// Input rates `u̇`, length `m`.
    Ud,
    /// Multipliers `λ` of the constraint equations, length `r`, with `M q̈ + Φ_qᵀ λ = Q`.
    Lambda,
}

impl Arg {
    /// The argument's name in the generated code and in size errors.
    pub fn name(self) -> &'static str {
        match self {
            Arg::T => "t",
            Arg::Q => "q",
            Arg::Qd => "qd",
            Arg::U => "u",
            Arg::Ud => "ud",
            Arg::Lambda => "lambda",
        }
    }
}

/// A function of a compiled model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Function {
    /// `M(q)`, `n × n`.
    MassMatrix,
    /// `Q(t, q, q̇, u, u̇)`, length `n`, with `M q̈ = Q`.
    Forces,
    /// `Q` at rest (`q̇ = 0`, `u̇ = 0`) with every contact closed.
    StaticForces,
    /// `∂Q/∂q`, `n × n`.
    ForcesDq,
    /// `∂Q/∂q̇`, `n × n`.
    ForcesDqd,
    /// `∂Q/∂u`, `n × m`.
    ForcesDu,
    /// `∂Q/∂u̇`, `n × m`.
    ForcesDud,
    /// `C = −∂Q/∂q̇` at rest with the friction elements left out, `n × n`: the linear analyses'
    /// damping.
    LinearDamping,
    /// `∂Q/∂u̇` at rest with the friction elements left out, `n × m`.
    LinearForcesDud,
    /// Kinetic energy `T(q, q̇)`.
    KineticEnergy,
    /// Potential energy `V(t, q, u)`.
    PotentialEnergy,
    /// Rayleigh dissipation function `D`.
    Dissipation,
    /// Tangent stiffness `∂²V/∂q²` with every contact closed, `n × n`.
    Stiffness,
    /// Positions of every point, `x, y` pairs.
    Points,
    /// Deflection of every unilateral contact, positive in contact.
    ContactDeflections,
    /// `∂δ/∂q` of the contact deflections, `C × n`.
    ContactDeflectionsDq,
    /// `∂δ/∂u` of the contact deflections, `C × m`.
    ContactDeflectionsDu,
    /// Per contact, `C × 3`: its law `f(δ, δ̇)` unclamped, its energy `E(δ)` and its damping
    /// power `(f(δ, δ̇) − f(δ, 0)) δ̇`.
    ContactLaws,
    /// The constraint equations `Φ(q)` of the closed loops, length `r`.
    Constraints,
    /// Their Jacobian `Φ_q`, `r × n`.
    ConstraintJacobian,
    /// The velocity product `γ = (Φ_q q̇)_q q̇`, length `r`: `Φ_q q̈ = −γ`.
    VelocityProduct,
    /// The geometric stiffness `∂²(λᵀΦ)/∂q² = Σ_i λ_i ∂²Φ_i/∂q²`, `n × n`, symmetric.
    GeometricStiffness,
    /// `∂M/∂p_k` for every parameter, `n × n × P` (entry `i + j n + k n²`).
    MassMatrixDp,
    /// `∂Q_static/∂p_k`, `n × P` (entry `i + k n`).
    StaticForcesDp,
    /// `∂K/∂p_k` of the tangent stiffness, `n × n × P`.
    StiffnessDp,
    /// `∂C/∂p_k` of the damping `C = −∂Q/∂q̇` at rest, `n × n × P`.
    DampingDp,
    /// `Σ_k ∂M/∂q_k v_k` with the direction `v` read from `q̇`, `n × n`.
    MassMatrixRate,
    /// `Σ_k ∂K/∂q_k v_k`, `v` from `q̇`, `n × n`.
    StiffnessRate,
    /// `Σ_k ∂C/∂q_k v_k` of `C` at rest, `v` from `q̇`, `n × n`.
    DampingRate,
    /// `∂Φ/∂p_k` of the constraint equations, `r × P` (entry `i + k r`).
    ConstraintsDp,
    /// `∂Φ_q/∂p_k`, `r × n × P` (entry `i + j r + k r n`).
    ConstraintJacobianDp,
    /// `∂G(λ)/∂p_k` of the geometric stiffness at fixed multipliers, `n × n × P`.
    GeometricStiffnessDp,
    /// `Σ_k ∂Φ_q/∂q_k v_k`, `v` from `q̇`, `r × n`.
    ConstraintJacobianRate,
    /// `Σ_k ∂G(λ)/∂q_k v_k` at fixed multipliers, `v` from `q̇`, `n × n`.
    GeometricStiffnessRate,
}

/// One row of the table.
struct Spec {
    name: &'static str,
    args: &'static [Arg],
    scalar: bool,
    outputs: fn(&Equations) -> &[Id],
    /// A function of `mbody::core::derivatives::ParameterDerivatives` rather than of `Model`.
    derivative: bool,
}

const ALL_ARGS: &[Arg] = &[Arg::T, Arg::Q, Arg::Qd, Arg::U, Arg::Ud];
const STATIC_ARGS: &[Arg] = &[Arg::T, Arg::Q, Arg::U];
/// The static arguments and a direction `v` in the place of `q̇`.
const RATE_ARGS: &[Arg] = &[Arg::T, Arg::Q, Arg::Qd, Arg::U];

/// The table, in the order of [`Function::ALL`].
const SPECS: [Spec; 34] = [
    Spec {
        name: "mass_matrix",
        args: &[Arg::Q],
        scalar: false,
        outputs: |e| &e.mass,
        derivative: false,
    },
    Spec {
        name: "forces",
        args: ALL_ARGS,
        scalar: false,
        outputs: |e| &e.forces,
        derivative: false,
    },
    Spec {
        name: "static_forces",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.static_forces,
        derivative: false,
    },
    Spec {
        name: "forces_dq",
        args: ALL_ARGS,
        scalar: false,
        outputs: |e| &e.forces_dq,
        derivative: false,
    },
    Spec {
        name: "forces_dqd",
        args: ALL_ARGS,
        scalar: false,
        outputs: |e| &e.forces_dqd,
        derivative: false,
    },
    Spec {
        name: "forces_du",
        args: ALL_ARGS,
        scalar: false,
        outputs: |e| &e.forces_du,
        derivative: false,
    },
    Spec {
        name: "forces_dud",
        args: ALL_ARGS,
        scalar: false,
        outputs: |e| &e.forces_dud,
        derivative: false,
    },
    Spec {
        name: "linear_damping",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.linear_damping,
        derivative: false,
    },
    Spec {
        name: "linear_forces_dud",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.linear_forces_dud,
        derivative: false,
    },
    Spec {
        name: "kinetic_energy",
        args: &[Arg::Q, Arg::Qd],
        scalar: true,
        outputs: |e| std::slice::from_ref(&e.kinetic),
        derivative: false,
    },
    Spec {
        name: "potential_energy",
        args: STATIC_ARGS,
        scalar: true,
        outputs: |e| std::slice::from_ref(&e.potential),
        derivative: false,
    },
    Spec {
        name: "dissipation",
        args: ALL_ARGS,
        scalar: true,
        outputs: |e| std::slice::from_ref(&e.dissipation),
        derivative: false,
    },
    Spec {
        name: "stiffness",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.stiffness,
        derivative: false,
    },
    Spec {
        name: "points",
        args: &[Arg::Q],
        scalar: false,
        outputs: |e| &e.points,
        derivative: false,
    },
    Spec {
        name: "contact_deflections",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.deflections,
        derivative: false,
    },
    Spec {
        name: "contact_deflections_dq",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.deflections_dq,
        derivative: false,
    },
    Spec {
        name: "contact_deflections_du",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.deflections_du,
        derivative: false,
    },
    Spec {
        name: "contact_laws",
        args: ALL_ARGS,
        scalar: false,
        outputs: |e| &e.contact_laws,
        derivative: false,
    },
    Spec {
        name: "constraints",
        args: &[Arg::Q],
        scalar: false,
        outputs: |e| &e.phi,
        derivative: false,
    },
    Spec {
        name: "constraint_jacobian",
        args: &[Arg::Q],
        scalar: false,
        outputs: |e| &e.constraint_jacobian,
        derivative: false,
    },
    Spec {
        name: "velocity_product",
        args: &[Arg::Q, Arg::Qd],
        scalar: false,
        outputs: |e| &e.velocity_product,
        derivative: false,
    },
    Spec {
        name: "geometric_stiffness",
        args: &[Arg::Q, Arg::Lambda],
        scalar: false,
        outputs: |e| &e.geometric_stiffness,
        derivative: false,
    },
    Spec {
        name: "mass_matrix_dp",
        args: &[Arg::Q],
        scalar: false,
        outputs: |e| &e.mass_dp,
        derivative: true,
    },
    Spec {
        name: "static_forces_dp",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.static_forces_dp,
        derivative: true,
    },
    Spec {
        name: "stiffness_dp",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.stiffness_dp,
        derivative: true,
    },
    Spec {
        name: "damping_dp",
        args: STATIC_ARGS,
        scalar: false,
        outputs: |e| &e.damping_dp,
        derivative: true,
    },
    Spec {
        name: "mass_matrix_rate",
        args: &[Arg::Q, Arg::Qd],
        scalar: false,
        outputs: |e| &e.mass_rate,
        derivative: true,
    },
    Spec {
        name: "stiffness_rate",
        args: RATE_ARGS,
        scalar: false,
        outputs: |e| &e.stiffness_rate,
        derivative: true,
    },
    Spec {
        name: "damping_rate",
        args: RATE_ARGS,
        scalar: false,
        outputs: |e| &e.damping_rate,
        derivative: true,
    },
    Spec {
        name: "constraints_dp",
        args: &[Arg::Q],
        scalar: false,
        outputs: |e| &e.phi_dp,
        derivative: true,
    },
    Spec {
        name: "constraint_jacobian_dp",
        args: &[Arg::Q],
        scalar: false,
        outputs: |e| &e.constraint_jacobian_dp,
        derivative: true,
    },
    Spec {
        name: "geometric_stiffness_dp",
        args: &[Arg::Q, Arg::Lambda],
        scalar: false,
        outputs: |e| &e.geometric_stiffness_dp,
        derivative: true,
    },
    Spec {
        name: "constraint_jacobian_rate",
        args: &[Arg::Q, Arg::Qd],
        scalar: false,
        outputs: |e| &e.constraint_jacobian_rate,
        derivative: true,
    },
    Spec {
        name: "geometric_stiffness_rate",
        args: &[Arg::Q, Arg::Qd, Arg::Lambda],
        scalar: false,
        outputs: |e| &e.geometric_stiffness_rate,
        derivative: true,
    },
];

impl Function {
    /// Every function, in the order of the table.
    pub const ALL: [Function; 34] = [
        Function::MassMatrix,
        Function::Forces,
        Function::StaticForces,
        Function::ForcesDq,
        Function::ForcesDqd,
        Function::ForcesDu,
        Function::ForcesDud,
        Function::LinearDamping,
        Function::LinearForcesDud,
        Function::KineticEnergy,
        Function::PotentialEnergy,
        Function::Dissipation,
        Function::Stiffness,
        Function::Points,
        Function::ContactDeflections,
        Function::ContactDeflectionsDq,
        Function::ContactDeflectionsDu,
        Function::ContactLaws,
        Function::Constraints,
        Function::ConstraintJacobian,
        Function::VelocityProduct,
        Function::GeometricStiffness,
        Function::MassMatrixDp,
        Function::StaticForcesDp,
        Function::StiffnessDp,
        Function::DampingDp,
        Function::MassMatrixRate,
        Function::StiffnessRate,
        Function::DampingRate,
        Function::ConstraintsDp,
        Function::ConstraintJacobianDp,
        Function::GeometricStiffnessDp,
        Function::ConstraintJacobianRate,
        Function::GeometricStiffnessRate,
    ];

    fn spec(self) -> &'static Spec {
        &SPECS[self as usize]
    }

    /// The name of the function, as in the generated code and `mbody::core::Model`.
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The arguments besides the parameters, in the order of the signature.
    pub fn args(self) -> &'static [Arg] {
        self.spec().args
    }

    /// True if the function returns one number rather than writing an array.
    pub fn is_scalar(self) -> bool {
        self.spec().scalar
    }

    /// True for the parameter derivatives and directional derivatives of
    /// `mbody::core::derivatives::ParameterDerivatives`, false for the functions of `Model`.
    pub fn is_derivative(self) -> bool {
        self.spec().derivative
    }

    /// The graph outputs that the function computes.
    pub(crate) fn outputs(self, eq: &Equations) -> &[Id] {
        (self.spec().outputs)(eq)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_in_the_order_of_all() {
        for (k, f) in Function::ALL.iter().enumerate() {
            assert_eq!(*f as usize, k);
        }
        let names: std::collections::HashSet<_> = Function::ALL.iter().map(|f| f.name()).collect();
        assert_eq!(names.len(), Function::ALL.len());
        assert!(Function::ALL.iter().all(|f| f.args().contains(&Arg::Q)));
    }
}
