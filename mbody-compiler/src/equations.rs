//! The equations of motion by Lagrange's equations, in the form `M(q) q̈ = Q(t, q, q̇, u, u̇)`.
//!
//! For body `b` with mass `m_b`, inertia `I_b`, centre `c_b(q)` and angle `θ_b(q)`, let
//! `J_b = ∂c_b/∂q` (2 × n) and `j_b = ∂θ_b/∂q` (1 × n). Then `v_b = J_b q̇`, `ω_b = j_b q̇` and
//!
//! ```text
//! T = Σ_b ½ m_b |v_b|² + ½ I_b ω_b²
//! M = Σ_b m_b J_bᵀ J_b + I_b j_bᵀ j_b
//! Q = −Σ_b (m_b J_bᵀ a_b + I_b j_bᵀ α_b) − ∂V/∂q − ∂D/∂q̇ + Q_laws + Q_generalized
//! ```
//!
//! where `a_b = Σ_k ∂v_b/∂q_k q̇_k` and `α_b = Σ_k ∂ω_b/∂q_k q̇_k` are the velocity-product parts of
//! the accelerations: `d/dt ∂T/∂q̇ − ∂T/∂q = M q̈ + Σ_b (m_b J_bᵀ a_b + I_b j_bᵀ α_b)`.
//! `V` holds gravity `Σ m_b g c_b,y` and the potentials; a force law `f` on a measure `x` adds
//! `−f ∂x/∂q` to `Q` and its energy `E(x)` to `V`. A unilateral contact only pushes: its force
//! is `step(δ) max(0, f(δ, δ̇))`, so it vanishes where the deflection `δ` is not positive and
//! where the law would pull (its damping term dominating as the body moves away). The tangent
//! stiffness is `∂²V/∂q²` with every contact closed (its smooth law, also where it would lift
//! off); the Jacobians differentiate `Q` itself, so they are zero where a contact is clamped
//! (`d max(0, f) = step(f) df`). About a loaded rest (`δ > 0`, `f > 0`) the clamp is inactive
//! and the linearization is that of the smooth law. Per contact the outputs also give its law
//! `f(δ, δ̇)` unclamped, its energy `E(δ)` and its damping power `(f(δ, δ̇) − f(δ, 0)) δ̇`, which
//! the simulation needs for its events and its energy account.
//! The deflection `δ` of a contact is its measure `x(t, q, u)`; its Jacobians `∂δ/∂q`, `∂δ/∂u`
//! differentiate that measure on the same graph (a deflection reads no rates: its rate is
//! `δ̇ = ∂δ/∂q q̇ + ∂δ/∂u u̇`).
//!
//! A friction element on a measure `s` adds `−f ∂s/∂q` with `f = max(N, 0) tanh(ṡ / V)` to `Q`
//! and nothing to `V`; its dissipated power `f ṡ` enters the dissipation output as `½ f ṡ` (the
//! power being `2 D` for every term). `∂Q/∂q̇` holds its steep `−max(N, 0) sech²(ṡ/V)/V ∂s/∂qᵀ
//! ∂s/∂q` for the simulation's Newton iteration. The linear analyses leave friction out: at rest
//! its force is zero (`tanh 0 = 0`, so `Q` at rest, `∂Q/∂q` and `∂Q/∂u` at rest and the tangent
//! stiffness hold none of it), and the damping `C = −∂Q/∂q̇` and `B_ud = ∂Q/∂u̇` that they take at
//! rest are those of the forces without the friction elements (their `N/V` would lock every
//! small motion that moves a friction measure).
//!
//! For sensitivities, with `C = −∂Q/∂q̇` at rest (`q̇ = 0`, `u̇ = 0`) and `K` the tangent
//! stiffness, the parameter derivatives `∂M/∂p_k`, `∂Q_static/∂p_k`, `∂K/∂p_k`, `∂C/∂p_k` for
//! every parameter, and the directional derivatives along `q̇` (the rate leaves stand for the
//! direction `v`): `Σ_k ∂M/∂q_k v_k`, `Σ_k ∂K/∂q_k v_k`, `Σ_k ∂C/∂q_k v_k`. With
//! `v = dq₀/dp` they move `M`, `K`, `C` with the equilibrium.
//!
//! For the closed loops, in the same way: `∂Φ/∂p_k`, `∂Φ_q/∂p_k` and `∂G(λ)/∂p_k` of the
//! geometric stiffness `G(λ) = ∂²(λᵀΦ)/∂q²` at fixed multipliers (the placeholders `λ_i` are
//! leaves, so they hold still), and the directional derivatives `Σ_k ∂Φ_q/∂q_k v_k` and
//! `Σ_k ∂G(λ)/∂q_k v_k`. `G` is linear in `λ`, so the total derivative of the geometric
//! stiffness of a loaded equilibrium is `∂G(λ)/∂p_k + G'(λ)[dq₀/dp_k] + G(dλ/dp_k)`.

use crate::graph::{Fun, Fun2, Graph, Id, Node};
use crate::lower::{Model, TermKind};

/// Every output of the generated code, as graph nodes. Matrices are column-major.
pub struct Equations {
    pub mass: Vec<Id>,
    pub forces: Vec<Id>,
    /// `Q` at rest with every contact closed.
    pub static_forces: Vec<Id>,
    pub forces_dq: Vec<Id>,
    pub forces_dqd: Vec<Id>,
    pub forces_du: Vec<Id>,
    pub forces_dud: Vec<Id>,
    /// `C = −∂Q/∂q̇` and `B_ud = ∂Q/∂u̇` at rest with the friction elements left out: the linear
    /// analyses' damping and input-rate matrices.
    pub linear_damping: Vec<Id>,
    pub linear_forces_dud: Vec<Id>,
    pub kinetic: Id,
    pub potential: Id,
    pub dissipation: Id,
    pub stiffness: Vec<Id>,
    pub points: Vec<Id>,
    pub deflections: Vec<Id>,
    /// `∂δ/∂q` (`C × n`) and `∂δ/∂u` (`C × m`) of the contact deflections.
    pub deflections_dq: Vec<Id>,
    pub deflections_du: Vec<Id>,
    /// Per contact (`C × 3`, column-major): the law `f(δ, δ̇)` unclamped, the energy `E(δ)` and
    /// the damping power `(f(δ, δ̇) − f(δ, 0)) δ̇`.
    pub contact_laws: Vec<Id>,
    /// Parameter derivatives, parameter `k` slowest: `∂M/∂p_k` (entry `i + j n + k n²`),
    /// `∂Q_static/∂p_k` (`i + k n`), `∂K/∂p_k`, `∂C/∂p_k` with `C = −∂Q/∂q̇` at rest.
    pub mass_dp: Vec<Id>,
    pub static_forces_dp: Vec<Id>,
    pub stiffness_dp: Vec<Id>,
    pub damping_dp: Vec<Id>,
    /// The directional derivatives `Σ_k ∂X/∂q_k q̇_k` of `M`, `K` and `C` (at rest), `n × n`.
    pub mass_rate: Vec<Id>,
    pub stiffness_rate: Vec<Id>,
    pub damping_rate: Vec<Id>,
    /// The closed loops' `Φ`, `Φ_q`, `(Φ_q q̇)_q q̇` and `∂²(λᵀΦ)/∂q²` (`crate::loops`).
    pub phi: Vec<Id>,
    pub constraint_jacobian: Vec<Id>,
    pub velocity_product: Vec<Id>,
    pub geometric_stiffness: Vec<Id>,
    /// `∂Φ/∂p_k` (`i + k r`), `∂Φ_q/∂p_k` (`i + j r + k r n`), `∂G(λ)/∂p_k` (`i + j n + k n²`).
    pub phi_dp: Vec<Id>,
    pub constraint_jacobian_dp: Vec<Id>,
    pub geometric_stiffness_dp: Vec<Id>,
    /// `Σ_k ∂Φ_q/∂q_k q̇_k` (`r × n`) and `Σ_k ∂G(λ)/∂q_k q̇_k` (`n × n`).
    pub constraint_jacobian_rate: Vec<Id>,
    pub geometric_stiffness_rate: Vec<Id>,
}

fn leaves(g: &mut Graph, n: usize, f: fn(u16) -> Node) -> Vec<Id> {
    (0..n).map(|i| g.leaf(f(i as u16))).collect()
}

/// Derives all outputs of a lowered model.
pub fn derive(m: &mut Model) -> Equations {
    let n = m.coords.len();
    let ni = m.inputs.len();
    let g = &mut m.graph;
    let d = &mut m.diff;
    let q = leaves(g, n, Node::Coord);
    let r = leaves(g, n, Node::Rate);
    let u = leaves(g, ni, Node::Input);
    let ud = leaves(g, ni, Node::InputRate);

    let mut mass = vec![g.num(0.0); n * n];
    let mut inertial = vec![Vec::new(); n];
    let mut kinetic = Vec::new();
    let mut gravity_v = Vec::new();
    let half = g.num(0.5);
    for b in &m.bodies {
        // Rows of the Jacobians: x, y, θ.
        let coords = [b.centre[0], b.centre[1], b.angle];
        let jac: Vec<Vec<Id>> = coords
            .iter()
            .map(|&c| q.iter().map(|&qj| d.diff(g, c, qj)).collect())
            .collect();
        let weights = [b.mass, b.mass, b.inertia];
        for i in 0..n {
            for j in i..n {
                let mut terms = Vec::new();
                for k in 0..3 {
                    let p = g.mul(jac[k][i], jac[k][j]);
                    terms.push(g.mul(weights[k], p));
                }
                let s = g.sum(terms);
                let e = g.add(mass[i + j * n], s);
                mass[i + j * n] = e;
                mass[j + i * n] = e;
            }
        }
        for k in 0..3 {
            let vel_terms: Vec<Id> = (0..n).map(|j| g.mul(jac[k][j], r[j])).collect();
            let vel = g.sum(vel_terms);
            let v2 = g.powi(vel, 2);
            let t = g.mul(weights[k], v2);
            kinetic.push(g.mul(half, t));
            let acc_terms: Vec<Id> = (0..n)
                .map(|j| {
                    let dv = d.diff(g, vel, q[j]);
                    g.mul(dv, r[j])
                })
                .collect();
            let acc = g.sum(acc_terms);
            let ma = g.mul(weights[k], acc);
            for i in 0..n {
                let t = g.mul(jac[k][i], ma);
                inertial[i].push(g.neg(t));
            }
        }
        if let Some(gr) = m.gravity {
            let w = g.mul(b.mass, gr);
            gravity_v.push(g.mul(w, b.centre[1]));
        }
    }

    // Potentials (gravity and escape-hatch potentials and rings) enter Q through −∂V/∂q.
    let mut grad_terms = gravity_v.clone();
    let mut v_terms = gravity_v;
    let mut d_terms = Vec::new();
    let mut d_force_terms = Vec::new();
    let mut q_terms: Vec<Vec<Id>> = inertial;
    // The same forces with every contact closed, for the static residual.
    let mut smooth_terms: Vec<Vec<Id>> = vec![Vec::new(); n];
    // The friction elements' share of Q, which the linear analyses leave out.
    let mut friction_terms: Vec<Vec<Id>> = vec![Vec::new(); n];
    let mut deflections = Vec::new();
    let (mut laws, mut energies, mut powers) = (Vec::new(), Vec::new(), Vec::new());
    for t in &m.terms {
        match &t.kind {
            TermKind::Potential(v) => {
                v_terms.push(*v);
                grad_terms.push(*v);
            }
            TermKind::Dissipation(dd) => {
                d_terms.push(*dd);
                d_force_terms.push(*dd);
            }
            TermKind::Law(l) => {
                v_terms.push(l.energy);
                d_terms.push(l.dissipation);
                let f = if l.unilateral {
                    deflections.push(l.measure);
                    laws.push(l.force);
                    energies.push(l.energy);
                    // D = ½ (f − f₀) δ̇ for a contact law: the damping power is 2 D.
                    let two = g.num(2.0);
                    powers.push(g.mul(two, l.dissipation));
                    let s = g.call(Fun::Step, l.measure);
                    let zero = g.num(0.0);
                    let push = g.call2(Fun2::Max, l.force, zero);
                    g.mul(s, push)
                } else {
                    l.force
                };
                for (i, &qi) in q.iter().enumerate() {
                    let dx = d.diff(g, l.measure, qi);
                    let fq = g.mul(f, dx);
                    q_terms[i].push(g.neg(fq));
                    let fq = g.mul(l.force, dx);
                    smooth_terms[i].push(g.neg(fq));
                }
            }
            TermKind::Friction(fr) => {
                d_terms.push(fr.dissipation);
                for (i, &qi) in q.iter().enumerate() {
                    let dx = d.diff(g, fr.measure, qi);
                    let fq = g.mul(fr.force, dx);
                    friction_terms[i].push(g.neg(fq));
                }
            }
            TermKind::Generalized(j, f) => {
                q_terms[*j].push(*f);
                smooth_terms[*j].push(*f);
            }
        }
    }
    let grad_v = g.sum(grad_terms);
    let d_force = g.sum(d_force_terms);
    for i in 0..n {
        let dv = d.diff(g, grad_v, q[i]);
        q_terms[i].push(g.neg(dv));
        smooth_terms[i].push(g.neg(dv));
        let dd = d.diff(g, d_force, r[i]);
        q_terms[i].push(g.neg(dd));
        smooth_terms[i].push(g.neg(dd));
    }
    // Q less its friction, and Q (the same node where there is no friction).
    let linear_forces: Vec<Id> = q_terms.into_iter().map(|t| g.sum(t)).collect();
    let forces: Vec<Id> = linear_forces
        .iter()
        .zip(friction_terms)
        .map(|(&l, t)| {
            let f = g.sum(t);
            g.add(l, f)
        })
        .collect();
    let zero = g.num(0.0);
    let at_rest: Vec<(Id, Id)> = r.iter().chain(&ud).map(|&v| (v, zero)).collect();
    let static_forces: Vec<Id> = smooth_terms
        .into_iter()
        .map(|t| {
            let s = g.sum(t);
            g.substitute(s, &at_rest)
        })
        .collect();
    let potential = g.sum(v_terms);
    let kinetic = g.sum(kinetic);
    let dissipation = g.sum(d_terms);

    let jac = |g: &mut Graph, d: &mut crate::diff::Differentiator, vars: &[Id]| {
        let mut out = Vec::with_capacity(n * vars.len());
        for &v in vars {
            for &f in &forces {
                out.push(d.diff(g, f, v));
            }
        }
        out
    };
    let forces_dq = jac(g, d, &q);
    let forces_dqd = jac(g, d, &r);
    let forces_du = jac(g, d, &u);
    let forces_dud = jac(g, d, &ud);
    // The rate Jacobians at rest of Q less its friction.
    let at_rest_jac = |g: &mut Graph, d: &mut crate::diff::Differentiator, vars: &[Id]| {
        let mut out = Vec::with_capacity(n * vars.len());
        for &v in vars {
            for &f in &linear_forces {
                let df = d.diff(g, f, v);
                out.push(g.substitute(df, &at_rest));
            }
        }
        out
    };
    let linear_forces_dqd = at_rest_jac(g, d, &r);
    let linear_forces_dud = at_rest_jac(g, d, &ud);

    let grad: Vec<Id> = q.iter().map(|&qi| d.diff(g, potential, qi)).collect();
    let mut stiffness = vec![g.num(0.0); n * n];
    for i in 0..n {
        for j in i..n {
            let k = d.diff(g, grad[i], q[j]);
            stiffness[i + j * n] = k;
            stiffness[j + i * n] = k;
        }
    }
    let dvars = |g: &mut Graph, d: &mut crate::diff::Differentiator, vars: &[Id]| {
        let mut out = Vec::with_capacity(deflections.len() * vars.len());
        for &v in vars {
            for &e in &deflections {
                out.push(d.diff(g, e, v));
            }
        }
        out
    };
    let deflections_dq = dvars(g, d, &q);
    let deflections_du = dvars(g, d, &u);
    let params: Vec<Id> = (0..m.params.len())
        .map(|k| g.leaf(Node::Param(k as u16)))
        .collect();
    let dp = |g: &mut Graph, d: &mut crate::diff::Differentiator, outs: &[Id]| {
        let mut out = Vec::with_capacity(outs.len() * params.len());
        for &pk in &params {
            for &e in outs {
                out.push(d.diff(g, e, pk));
            }
        }
        out
    };
    let damping: Vec<Id> = linear_forces_dqd.iter().map(|&c| g.neg(c)).collect();
    let mass_dp = dp(g, d, &mass);
    let static_forces_dp = dp(g, d, &static_forces);
    let stiffness_dp = dp(g, d, &stiffness);
    let damping_dp = dp(g, d, &damping);
    let rate = |g: &mut Graph, d: &mut crate::diff::Differentiator, outs: &[Id]| -> Vec<Id> {
        outs.iter()
            .map(|&e| {
                let terms: Vec<Id> = q
                    .iter()
                    .zip(&r)
                    .map(|(&qk, &rk)| {
                        let de = d.diff(g, e, qk);
                        g.mul(de, rk)
                    })
                    .collect();
                g.sum(terms)
            })
            .collect()
    };
    let mass_rate = rate(g, d, &mass);
    let stiffness_rate = rate(g, d, &stiffness);
    let damping_rate = rate(g, d, &damping);
    let phi_dp = dp(g, d, &m.loops.phi);
    let constraint_jacobian_dp = dp(g, d, &m.loops.jacobian);
    let geometric_stiffness_dp = dp(g, d, &m.loops.geometric_stiffness);
    let constraint_jacobian_rate = rate(g, d, &m.loops.jacobian);
    let geometric_stiffness_rate = rate(g, d, &m.loops.geometric_stiffness);
    let points = m.points().iter().flat_map(|p| p.2).collect();
    Equations {
        mass,
        forces,
        static_forces,
        forces_dq,
        forces_dqd,
        forces_du,
        forces_dud,
        linear_damping: damping.clone(),
        linear_forces_dud,
        kinetic,
        potential,
        dissipation,
        stiffness,
        points,
        deflections,
        deflections_dq,
        deflections_du,
        contact_laws: laws.into_iter().chain(energies).chain(powers).collect(),
        mass_dp,
        static_forces_dp,
        stiffness_dp,
        damping_dp,
        mass_rate,
        stiffness_rate,
        damping_rate,
        phi: m.loops.phi.clone(),
        constraint_jacobian: m.loops.jacobian.clone(),
        velocity_product: m.loops.velocity_product.clone(),
        geometric_stiffness: m.loops.geometric_stiffness.clone(),
        phi_dp,
        constraint_jacobian_dp,
        geometric_stiffness_dp,
        constraint_jacobian_rate,
        geometric_stiffness_rate,
    }
}
