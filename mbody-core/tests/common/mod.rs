//! Hand-coded test models with closed-form answers.
//!
//! Every model here has a constant mass matrix `M`, a potential `V(q, u)`, and a Rayleigh
//! function `D = ½ (q̇ − E u̇)ᵀ C (q̇ − E u̇)` with constant `C` and `E`, so
//!
//! ```text
//! Q = −∂V/∂q − C (q̇ − E u̇),  ∂Q/∂q = −∂²V/∂q²,  ∂Q/∂q̇ = −C,  ∂Q/∂u = −∂²V/∂q∂u,  ∂Q/∂u̇ = C E.
//! ```
//!
//! [`Simple`] states those pieces; [`Adapt`] turns them into a [`Model`] with the length checks.
#![allow(dead_code)]

use mbody_core::{Model, ModelInfo, ParamError, Parameters, SizeError, State, Symbol, check_len};
use nalgebra::{DMatrix, DVector};
use std::sync::LazyLock;

/// Declares a parameter struct with public `f64` fields and its [`Parameters`] impl.
macro_rules! params {
    ($name:ident { $($field:ident : $default:expr),* $(,)? }) => {
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name { $(pub $field: f64),* }
        impl Default for $name {
            fn default() -> Self { $name { $($field: $default),* } }
        }
        impl Parameters for $name {
            fn values(&self) -> Vec<f64> { vec![$(self.$field),*] }
            fn get(&self, name: &str) -> Result<f64, ParamError> {
                match name {
                    $(stringify!($field) => Ok(self.$field),)*
                    _ => Err(ParamError::Unknown {
                        name: name.to_string(),
                        valid: vec![$(stringify!($field).to_string()),*],
                    }),
                }
            }
            fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
                match name {
                    $(stringify!($field) => {
                        if !value.is_finite() {
                            return Err(ParamError::NotFinite {
                                name: stringify!($field).to_string(),
                                value,
                            });
                        }
                        self.$field = value;
                        Ok(())
                    })*
                    _ => Err(ParamError::Unknown {
                        name: name.to_string(),
                        valid: vec![$(stringify!($field).to_string()),*],
                    }),
                }
            }
        }
    };
}

pub fn sym(name: &str, default: f64) -> Symbol {
    Symbol {
        name: name.to_string(),
        unit: String::new(),
        si_unit: String::new(),
        doc: String::new(),
        default,
        range: None,
    }
}

pub fn info(
    name: &str,
    params: Vec<Symbol>,
    coordinates: Vec<Symbol>,
    inputs: Vec<Symbol>,
) -> ModelInfo {
    ModelInfo {
        name: name.to_string(),
        description: "hand-coded test model".to_string(),
        source: "<test>".to_string(),
        params,
        coordinates,
        inputs,
        bodies: Vec::new(),
        constraints: Vec::new(),
        points: Vec::new(),
        drawings: Vec::new(),
        contacts: Vec::new(),
        energy_terms: Vec::new(),
        op_counts: Vec::new(),
        loops: Vec::new(),
        independent_constraints: 0,
        param_kinds: Vec::new(),
    }
}

/// The pieces of a model with constant `M`, `C`, `E`.
pub trait Simple {
    type Params: Parameters + Default;
    fn params(&self) -> Self::Params {
        Self::Params::default()
    }
    fn info(&self) -> &ModelInfo;
    fn mass(&self, p: &Self::Params) -> DMatrix<f64>;
    fn damping(&self, p: &Self::Params) -> DMatrix<f64>;
    /// `E`, `n x m`.
    fn damping_input(&self, p: &Self::Params) -> DMatrix<f64>;
    fn potential(&self, p: &Self::Params, q: &[f64], u: &[f64]) -> f64;
    fn gradient(&self, p: &Self::Params, q: &[f64], u: &[f64]) -> DVector<f64>;
    fn hessian(&self, p: &Self::Params, q: &[f64], u: &[f64]) -> DMatrix<f64>;
    /// `∂²V/∂q∂u`, `n x m`.
    fn hessian_qu(&self, p: &Self::Params, q: &[f64], u: &[f64]) -> DMatrix<f64>;
}

/// A [`Simple`] model as a [`Model`].
pub struct Adapt<S>(pub S);

impl<S: Simple> Adapt<S> {
    fn n(&self) -> usize {
        self.0.info().coordinates.len()
    }
    fn m(&self) -> usize {
        self.0.info().inputs.len()
    }
    fn check(&self, q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]) -> Result<(), SizeError> {
        check_len("q", q.len(), self.n())?;
        check_len("qd", qd.len(), self.n())?;
        check_len("u", u.len(), self.m())?;
        check_len("ud", ud.len(), self.m())
    }
    fn write(out: &mut [f64], a: &DMatrix<f64>) -> Result<(), SizeError> {
        check_len("out", out.len(), a.len())?;
        out.copy_from_slice(a.as_slice());
        Ok(())
    }
}

impl<S: Simple + Send + Sync> Model for Adapt<S> {
    type Params = S::Params;
    type Scratch = ();

    fn params(&self) -> Self::Params {
        self.0.params()
    }

    fn scratch(&self) {}

    /// `Q` at rest: these models have no contacts.
    fn static_forces(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        check_len("q", s.q.len(), self.n())?;
        check_len("u", s.u.len(), self.m())?;
        let (qd, ud) = (vec![0.0; self.n()], vec![0.0; self.m()]);
        self.forces(p, &State::new(s.t, s.q, &qd, s.u, &ud), scratch, out)
    }

    fn info(&self) -> &ModelInfo {
        self.0.info()
    }

    fn mass_matrix(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        check_len("q", q.len(), self.n())?;
        Self::write(out, &self.0.mass(p))
    }

    fn forces(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        self.check(q, qd, u, ud)?;
        let rel = DVector::from_column_slice(qd)
            - self.0.damping_input(p) * DVector::from_column_slice(ud);
        let f = -self.0.gradient(p, q, u) - self.0.damping(p) * rel;
        Self::write(out, &DMatrix::from_column_slice(f.len(), 1, f.as_slice()))
    }

    fn forces_dq(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        self.check(q, qd, u, ud)?;
        Self::write(out, &-self.0.hessian(p, q, u))
    }

    fn forces_dqd(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        self.check(q, qd, u, ud)?;
        Self::write(out, &-self.0.damping(p))
    }

    fn forces_du(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        self.check(q, qd, u, ud)?;
        Self::write(out, &-self.0.hessian_qu(p, q, u))
    }

    fn forces_dud(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        self.check(q, qd, u, ud)?;
        Self::write(out, &(self.0.damping(p) * self.0.damping_input(p)))
    }

    fn kinetic_energy(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let qd = s.qd;
        check_len("q", q.len(), self.n())?;
        check_len("qd", qd.len(), self.n())?;
        let v = DVector::from_column_slice(qd);
        Ok(0.5 * v.dot(&(self.0.mass(p) * &v)))
    }

    fn potential_energy(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let u = s.u;
        check_len("q", q.len(), self.n())?;
        check_len("u", u.len(), self.m())?;
        Ok(self.0.potential(p, q, u))
    }

    fn dissipation(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        self.check(q, qd, u, ud)?;
        let rel = DVector::from_column_slice(qd)
            - self.0.damping_input(p) * DVector::from_column_slice(ud);
        Ok(0.5 * rel.dot(&(self.0.damping(p) * &rel)))
    }

    fn stiffness(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        check_len("q", q.len(), self.n())?;
        check_len("u", u.len(), self.m())?;
        Self::write(out, &self.0.hessian(p, q, u))
    }

    fn points(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        check_len("q", q.len(), self.n())?;
        check_len("out", out.len(), 0)
    }

    fn contact_deflections(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        check_len("q", q.len(), self.n())?;
        check_len("u", u.len(), self.m())?;
        check_len("out", out.len(), 0)
    }
    fn contact_deflections_dq(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        check_len("q", s.q.len(), self.n())?;
        check_len("u", s.u.len(), self.m())?;
        check_len("out", out.len(), 0)
    }
    fn contact_deflections_du(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        check_len("q", s.q.len(), self.n())?;
        check_len("u", s.u.len(), self.m())?;
        check_len("out", out.len(), 0)
    }
}

// ---------------------------------------------------------------------------------------------
// (a) A mass on a spring to a moving base, with a damper, under gravity.
//     V = m g y + ½ k (y − u)²,  D = ½ c (ẏ − u̇)².

params!(SpringMassParams {
    m: 2.0,
    k: 800.0,
    c: 8.0,
    g: 9.81
});

static SPRING_MASS_INFO: LazyLock<ModelInfo> = LazyLock::new(|| {
    info(
        "spring_mass",
        vec![
            sym("m", 2.0),
            sym("k", 800.0),
            sym("c", 8.0),
            sym("g", 9.81),
        ],
        vec![sym("y", 0.0)],
        vec![sym("u", 0.0)],
    )
});

pub struct SpringMassSpec;

impl Simple for SpringMassSpec {
    type Params = SpringMassParams;
    fn info(&self) -> &ModelInfo {
        &SPRING_MASS_INFO
    }
    fn mass(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, p.m)
    }
    fn damping(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, p.c)
    }
    fn damping_input(&self, _p: &Self::Params) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, 1.0)
    }
    fn potential(&self, p: &Self::Params, q: &[f64], u: &[f64]) -> f64 {
        p.m * p.g * q[0] + 0.5 * p.k * (q[0] - u[0]).powi(2)
    }
    fn gradient(&self, p: &Self::Params, q: &[f64], u: &[f64]) -> DVector<f64> {
        DVector::from_element(1, p.m * p.g + p.k * (q[0] - u[0]))
    }
    fn hessian(&self, p: &Self::Params, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, p.k)
    }
    fn hessian_qu(&self, p: &Self::Params, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, -p.k)
    }
}

pub type SpringMass = Adapt<SpringMassSpec>;
pub const SPRING_MASS: SpringMass = Adapt(SpringMassSpec);

// ---------------------------------------------------------------------------------------------
// (b), (c) Two masses in a line: wall –k1– x1 –k2 (rest length len)– x2 –k3– wall, with a
// damper beside each spring. V = ½ k1 x1² + ½ k2 (x2 − x1 − len)² + ½ k3 x2².

params!(ChainParams {
    m1: 1.5,
    m2: 1.5,
    k1: 600.0,
    k2: 600.0,
    k3: 600.0,
    c1: 0.0,
    c2: 0.0,
    c3: 0.0,
    len: 0.0,
});

static CHAIN_INFO: LazyLock<ModelInfo> = LazyLock::new(|| {
    info(
        "chain",
        vec![
            sym("m1", 1.5),
            sym("m2", 1.5),
            sym("k1", 600.0),
            sym("k2", 600.0),
            sym("k3", 600.0),
            sym("c1", 0.0),
            sym("c2", 0.0),
            sym("c3", 0.0),
            sym("len", 0.0),
        ],
        vec![sym("x1", 0.0), sym("x2", 0.0)],
        vec![],
    )
});

pub struct ChainSpec;

impl Simple for ChainSpec {
    type Params = ChainParams;
    fn info(&self) -> &ModelInfo {
        &CHAIN_INFO
    }
    fn mass(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[p.m1, 0.0, 0.0, p.m2])
    }
    fn damping(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[p.c1 + p.c2, -p.c2, -p.c2, p.c2 + p.c3])
    }
    fn damping_input(&self, _p: &Self::Params) -> DMatrix<f64> {
        DMatrix::zeros(2, 0)
    }
    fn potential(&self, p: &Self::Params, q: &[f64], _u: &[f64]) -> f64 {
        0.5 * p.k1 * q[0].powi(2)
            + 0.5 * p.k2 * (q[1] - q[0] - p.len).powi(2)
            + 0.5 * p.k3 * q[1].powi(2)
    }
    fn gradient(&self, p: &Self::Params, q: &[f64], _u: &[f64]) -> DVector<f64> {
        let s = q[1] - q[0] - p.len;
        DVector::from_column_slice(&[p.k1 * q[0] - p.k2 * s, p.k2 * s + p.k3 * q[1]])
    }
    fn hessian(&self, p: &Self::Params, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[p.k1 + p.k2, -p.k2, -p.k2, p.k2 + p.k3])
    }
    fn hessian_qu(&self, _p: &Self::Params, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::zeros(2, 0)
    }
}

pub type Chain = Adapt<ChainSpec>;
pub const CHAIN: Chain = Adapt(ChainSpec);

// ---------------------------------------------------------------------------------------------
// (d) A saturating spring: force −f0 atan(x/x0), so
//     V = f0 x0 (s atan s − ½ ln(1 + s²)), s = x/x0,  K = (f0/x0) / (1 + s²).
//     Plain Newton x ← x − (1 + s²) x0 atan s diverges for |s| > 1.39.

params!(SaturatingParams {
    m: 0.5,
    f0: 50.0,
    x0: 0.02
});

static SATURATING_INFO: LazyLock<ModelInfo> = LazyLock::new(|| {
    info(
        "saturating_spring",
        vec![sym("m", 0.5), sym("f0", 50.0), sym("x0", 0.02)],
        vec![sym("x", 0.2)],
        vec![],
    )
});

pub struct SaturatingSpec;

impl Simple for SaturatingSpec {
    type Params = SaturatingParams;
    fn info(&self) -> &ModelInfo {
        &SATURATING_INFO
    }
    fn mass(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, p.m)
    }
    fn damping(&self, _p: &Self::Params) -> DMatrix<f64> {
        DMatrix::zeros(1, 1)
    }
    fn damping_input(&self, _p: &Self::Params) -> DMatrix<f64> {
        DMatrix::zeros(1, 0)
    }
    fn potential(&self, p: &Self::Params, q: &[f64], _u: &[f64]) -> f64 {
        let s = q[0] / p.x0;
        p.f0 * p.x0 * (s * s.atan() - 0.5 * (1.0 + s * s).ln())
    }
    fn gradient(&self, p: &Self::Params, q: &[f64], _u: &[f64]) -> DVector<f64> {
        DVector::from_element(1, p.f0 * (q[0] / p.x0).atan())
    }
    fn hessian(&self, p: &Self::Params, q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        let s = q[0] / p.x0;
        DMatrix::from_element(1, 1, p.f0 / p.x0 / (1.0 + s * s))
    }
    fn hessian_qu(&self, _p: &Self::Params, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::zeros(1, 0)
    }
}

pub type Saturating = Adapt<SaturatingSpec>;
pub const SATURATING: Saturating = Adapt(SaturatingSpec);

// ---------------------------------------------------------------------------------------------
// A pendulum: M = m l², V = −m g l cos θ, K = m g l cos θ, with a rotary damper c.

params!(PendulumParams {
    m: 1.2,
    l: 0.8,
    g: 9.81,
    c: 0.0
});

static PENDULUM_INFO: LazyLock<ModelInfo> = LazyLock::new(|| {
    info(
        "pendulum",
        vec![sym("m", 1.2), sym("l", 0.8), sym("g", 9.81), sym("c", 0.0)],
        vec![sym("theta", 0.0)],
        vec![],
    )
});

pub struct PendulumSpec;

impl Simple for PendulumSpec {
    type Params = PendulumParams;
    fn info(&self) -> &ModelInfo {
        &PENDULUM_INFO
    }
    fn mass(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, p.m * p.l * p.l)
    }
    fn damping(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, p.c)
    }
    fn damping_input(&self, _p: &Self::Params) -> DMatrix<f64> {
        DMatrix::zeros(1, 0)
    }
    fn potential(&self, p: &Self::Params, q: &[f64], _u: &[f64]) -> f64 {
        -p.m * p.g * p.l * q[0].cos()
    }
    fn gradient(&self, p: &Self::Params, q: &[f64], _u: &[f64]) -> DVector<f64> {
        DVector::from_element(1, p.m * p.g * p.l * q[0].sin())
    }
    fn hessian(&self, p: &Self::Params, q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, p.m * p.g * p.l * q[0].cos())
    }
    fn hessian_qu(&self, _p: &Self::Params, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::zeros(1, 0)
    }
}

pub type Pendulum = Adapt<PendulumSpec>;
pub const PENDULUM: Pendulum = Adapt(PendulumSpec);

/// `|a − b| <= tol · max(1, |b|)`, with a message.
#[track_caller]
pub fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * b.abs().max(1.0),
        "{what}: got {a:.15e}, expected {b:.15e} (tol {tol:e})"
    );
}

// ---------------------------------------------------------------------------------------------
// A uniform fixed-fixed chain of `n` masses `m` and `n + 1` springs `k`, each mass damped to
// ground by `c` (so `C = c I = (c/m) M`, proportional):
//     ω_j = 2 sqrt(k/m) sin(j π / (2 (n + 1))),  ζ_j = c / (2 m ω_j).

params!(UniformChainParams {
    m: 1.0,
    k: 1e5,
    c: 20.0
});

pub struct UniformChainSpec {
    info: ModelInfo,
    n: usize,
}

impl UniformChainSpec {
    fn tridiagonal(&self, d: f64, o: f64) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |i, j| {
            if i == j {
                d
            } else if i.abs_diff(j) == 1 {
                o
            } else {
                0.0
            }
        })
    }
}

impl Simple for UniformChainSpec {
    type Params = UniformChainParams;
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn mass(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::identity(self.n, self.n) * p.m
    }
    fn damping(&self, p: &Self::Params) -> DMatrix<f64> {
        DMatrix::identity(self.n, self.n) * p.c
    }
    fn damping_input(&self, _p: &Self::Params) -> DMatrix<f64> {
        DMatrix::zeros(self.n, 0)
    }
    fn potential(&self, p: &Self::Params, q: &[f64], u: &[f64]) -> f64 {
        let x = DVector::from_column_slice(q);
        0.5 * x.dot(&(self.hessian(p, q, u) * &x))
    }
    fn gradient(&self, p: &Self::Params, q: &[f64], u: &[f64]) -> DVector<f64> {
        self.hessian(p, q, u) * DVector::from_column_slice(q)
    }
    fn hessian(&self, p: &Self::Params, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        self.tridiagonal(2.0 * p.k, -p.k)
    }
    fn hessian_qu(&self, _p: &Self::Params, _q: &[f64], _u: &[f64]) -> DMatrix<f64> {
        DMatrix::zeros(self.n, 0)
    }
}

/// A uniform chain of `n` masses; it owns its model info.
pub fn uniform_chain(n: usize) -> Adapt<UniformChainSpec> {
    let names: Vec<Symbol> = (0..n).map(|i| sym(&format!("x{}", i + 1), 0.0)).collect();
    let params = vec![sym("m", 1.0), sym("k", 1e5), sym("c", 20.0)];
    let info = info("uniform_chain", params, names, Vec::new());
    Adapt(UniformChainSpec { info, n })
}
