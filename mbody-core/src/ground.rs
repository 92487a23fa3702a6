//! Whether a static equilibrium rests on its unilateral contacts.
//!
//! The equilibrium search solves `∂V/∂q = 0` with every contact closed: its smooth force law
//! `F(δ)` acts also where the deflection `δ` is negative
//! ([`Model::static_forces`]). A unilateral contact only pushes: the real forces
//! ([`Model::forces`]) carry a contact's force only while `δ > 0`. A root with `δ < 0` at some
//! contact is therefore no rest state of the model: that contact would have lifted off, and
//! its smooth law pulls the body onto the ground with the force the ground cannot give.
//!
//! **The force of a lifted contact.** A contact contributes `−F(δ) ∂δ/∂q` to the static
//! forces. With `L` the contacts that have lifted off (`δ < 0`), the static forces with every
//! contact closed and the real forces at rest differ by exactly their contributions,
//!
//! ```text
//! Q_static(q) − Q(q, q̇ = 0) = −Σ_{c ∈ L} F_c ∂δ_c/∂qᵀ,
//! ```
//!
//! so with `A = [∂δ_c/∂qᵀ]_{c ∈ L}` (the deflection gradients, by central differences of
//! [`Model::contact_deflections`], exact for a deflection affine in `q`) the forces are the
//! least-squares solution `F = −(AᵀA)⁻¹ Aᵀ (Q_static − Q)`.
//!
//! **A closed contact in tension.** A closed contact (`δ > 0`) carries its law `F(δ, 0)`
//! ([`Model::contact_laws`] at rest) in the static forces; the real force is `max(0, F)`. A law
//! that is negative there (a preload pulling, say) holds the body down with a force the ground
//! cannot give: the contact is in tension and the static root is no equilibrium on the ground
//! either ([`ContactAtRest::pulls`]).

use std::fmt;

use nalgebra::{DMatrix, DVector};

use crate::error::AnalysisError;
use crate::evaluate;
use crate::model::{Model, State};

/// A unilateral contact at an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactAtRest {
    /// Its name ([`ModelInfo::contacts`](crate::ModelInfo::contacts)).
    pub name: String,
    /// Its deflection (m, positive in contact).
    pub deflection: f64,
    /// The force of its smooth law (N, positive pushing): from the force balance where it has
    /// lifted off (`δ < 0`), its law `F(δ, 0)` where it is closed (see the module docs); `None`
    /// where the balance does not determine it.
    pub force: Option<f64>,
}

impl ContactAtRest {
    /// `true` when the contact has lifted off at the equilibrium, so that the equilibrium with
    /// every contact closed is not a rest state on the ground.
    pub fn lifted(&self) -> bool {
        self.deflection < 0.0
    }

    /// `true` when the contact is closed but its law pulls (`δ >= 0`, `F < 0`).
    pub fn in_tension(&self) -> bool {
        !self.lifted() && self.force.is_some_and(|f| f < 0.0)
    }

    /// `true` when the equilibrium holds only with this contact pulling: lifted off or in
    /// tension.
    pub fn pulls(&self) -> bool {
        self.lifted() || self.in_tension()
    }
}

impl fmt::Display for ContactAtRest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: deflection {:.4e} m", self.name, self.deflection)?;
        match self.force {
            Some(force) if force < 0.0 && !self.lifted() => {
                write!(f, ", in contact but its law pulls with {:.4e} N", -force)
            }
            Some(force) if force < 0.0 => {
                write!(f, ", the ground would pull with {:.4e} N", -force)
            }
            Some(force) if self.lifted() => {
                write!(f, ", its law pushes with {force:.4e} N though it is off")
            }
            Some(force) => write!(f, ", in contact, pushing with {force:.4e} N"),
            None => write!(f, ", in contact"),
        }
    }
}

/// The contacts of `model` at the coordinates `q` with inputs `u` (see the module docs).
pub fn contacts_at_rest<M: Model>(
    model: &M,
    p: &M::Params,
    q: &[f64],
    u: &[f64],
    scratch: &mut M::Scratch,
) -> Result<Vec<ContactAtRest>, AnalysisError> {
    let names = &model.info().contacts;
    let nc = names.len();
    if nc == 0 {
        return Ok(Vec::new());
    }
    let deflections = |q: &[f64], scratch: &mut M::Scratch| -> Result<Vec<f64>, AnalysisError> {
        let mut d = vec![0.0; nc];
        model.contact_deflections(p, &State::at_rest(0.0, q, u), scratch, &mut d)?;
        evaluate::check_vector("contact_deflections", "contact deflection", names, &d)?;
        Ok(d)
    };
    let d = deflections(q, scratch)?;
    let lifted: Vec<usize> = (0..nc).filter(|&c| d[c] < 0.0).collect();
    let mut force = vec![None; nc];
    if lifted.len() < nc {
        let (qd, ud) = (vec![0.0; q.len()], vec![0.0; u.len()]);
        let mut laws = vec![0.0; 3 * nc];
        model.contact_laws(p, &State::new(0.0, q, &qd, u, &ud), scratch, &mut laws)?;
        for c in (0..nc).filter(|&c| d[c] >= 0.0) {
            force[c] = Some(laws[c]).filter(|v| v.is_finite());
        }
    }
    if !lifted.is_empty() {
        let n = q.len();
        let closed = evaluate::static_forces(model, p, &State::at_rest(0.0, q, u), scratch)?;
        let (qd, ud) = (vec![0.0; n], vec![0.0; u.len()]);
        let at_rest = evaluate::forces(model, p, &State::new(0.0, q, &qd, u, &ud), scratch)?;
        let difference = closed - at_rest;
        let mut a = DMatrix::zeros(n, lifted.len());
        let mut qh = q.to_vec();
        for i in 0..n {
            let h = 1e-6 * q[i].abs().max(1.0);
            qh[i] = q[i] + h;
            let plus = deflections(&qh, scratch)?;
            qh[i] = q[i] - h;
            let minus = deflections(&qh, scratch)?;
            qh[i] = q[i];
            for (k, &c) in lifted.iter().enumerate() {
                a[(i, k)] = (plus[c] - minus[c]) / (2.0 * h);
            }
        }
        let normal = a.transpose() * &a;
        if let Some(f) = normal.lu().solve(&-(a.transpose() * difference)) {
            let f: DVector<f64> = f;
            for (k, &c) in lifted.iter().enumerate() {
                force[c] = Some(f[k]).filter(|v| v.is_finite());
            }
        }
    }
    Ok(names
        .iter()
        .zip(d)
        .zip(force)
        .map(|((name, deflection), force)| ContactAtRest {
            name: name.clone(),
            deflection,
            force,
        })
        .collect())
}
