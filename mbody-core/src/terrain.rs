//! The road as terrain: each contact meets the road where it is now, not at a fixed offset.
//!
//! A [`ProfileInput`] puts channel `i` at the distance `v t + dᵢ` along a profile `h(s)`. A wheel
//! on a suspension does not stay there: a trailing arm swings its axle rearward as it rises, so
//! it meets a bump later than the fixed offset says, and a pitching frame moves both axles. A
//! [`Terrain`] names per channel the model point of the contact (the wheel's centre, from
//! [`Model::points`]) and a reference configuration `q_ref`, and evaluates the profile at the
//! contact's current position along the road:
//!
//! ```text
//! sᵢ(t, q) = v t + dᵢ + (xᵢ(q) − xᵢ(q_ref)),
//! uᵢ = h(sᵢ),      u̇ᵢ = h'(sᵢ) (v + ẋᵢ),      ẋᵢ = (∂xᵢ/∂q) q̇,
//! ```
//!
//! with `xᵢ` the point's horizontal coordinate. The model's `+x` is the direction of travel
//! (the road passes under it towards `−x`). At `q = q_ref`, and for a point whose `x` does not
//! depend on `q`, `sᵢ = v t + dᵢ`: the terrain is then the [`ProfileInput`] exactly.
//!
//! **Rates.** `ẋᵢ` is the directional forward difference of the positions along `q̇`,
//! `(xᵢ(q + ε q̇) − xᵢ(q)) / ε` with `ε ‖q̇‖∞ = 10⁻⁸ max(1, ‖q‖∞)`: truncation `O(ε ‖q̇‖² x'')` and
//! rounding both about `10⁻⁸` relative, one evaluation of the points besides the one `sᵢ` needs
//! (`ẋ = 0` exactly when `q̇ = 0` or the point does not move in `x`); the error enters `u̇`
//! multiplied by the road's slope. Points read `q` only ([`Model::points`]), so the point's
//! position is that of the configuration, whatever the inputs.
//!
//! **In the simulation.** Every evaluation of the inputs by [`simulate`](crate::simulate()) (the
//! stages, the samples, the contact events) reads the current `q` and `q̇`. The Newton iteration's
//! Jacobian holds `u` and `u̇` fixed: it leaves out `∂u/∂q = h' ∂x/∂q` and the corresponding
//! terms of `u̇`, which only slows the iteration (the residual, hence the accuracy, has them).
//! There are no breakpoints and no steps: when a contact crosses a kink of the profile depends on
//! the motion, so the step-size control meets the kinks of a sampled profile as it meets any
//! kink. A tire's envelope ([`crate::envelope`]) or a sum of cosines is C¹ and has none inside its
//! extent; a point-sampled profile should be enveloped first (a point follower over a 1 mm profile
//! is not a tire). The linear analyses read fixed offsets.

use crate::error::AnalysisError;
use crate::evaluate::{check_vector, coordinate_names};
use crate::model::{Model, State};
use crate::profile::invalid;
use crate::profile_input::ProfileInput;
use crate::road::{Side, TimeInput, point_index};

/// A profile under contacts at their current positions (see the module docs).
#[derive(Debug, Clone)]
pub struct Terrain {
    input: ProfileInput,
    points: Vec<String>,
    reference: Vec<f64>,
}

impl Terrain {
    /// The profile and speed of `input`, channel `i` under the model point `points[i]` (at the
    /// offset `dᵢ` of `input` when the model is at `reference`, its coordinates).
    pub fn new(
        input: ProfileInput,
        points: Vec<String>,
        reference: Vec<f64>,
    ) -> Result<Self, AnalysisError> {
        if points.len() != input.offsets().len() {
            return Err(invalid(
                "terrain points",
                format!(
                    "{} points for {} channels",
                    points.len(),
                    input.offsets().len()
                ),
                "one contact point per input channel",
            ));
        }
        if let Some(q) = reference.iter().find(|q| !q.is_finite()) {
            return Err(invalid(
                "terrain reference",
                q.to_string(),
                "finite reference coordinates",
            ));
        }
        Ok(Terrain {
            input,
            points,
            reference,
        })
    }

    /// The profile, speed and offsets.
    pub fn input(&self) -> &ProfileInput {
        &self.input
    }

    /// The contact points, one per channel.
    pub fn points(&self) -> &[String] {
        &self.points
    }

    /// The reference configuration `q_ref`.
    pub fn reference(&self) -> &[f64] {
        &self.reference
    }

    /// `v t + dᵢ + aᵢ` for every channel, `aᵢ = moved[i]`.
    fn distances(&self, t: f64, moved: &[f64]) -> Vec<f64> {
        let v = self.input.speed();
        self.input
            .offsets()
            .iter()
            .zip(moved)
            .map(|(d, a)| v * t + d + a)
            .collect()
    }

    /// `sᵢ` of every channel at `t` and `q` (m), by [`Model::points`].
    pub fn contact_distances<M: Model>(
        &self,
        model: &M,
        p: &M::Params,
        t: f64,
        q: &[f64],
    ) -> Result<Vec<f64>, AnalysisError> {
        let mut contacts = Contacts::new(self, model, p)?;
        let mut scratch = model.scratch();
        let mut x = vec![0.0; self.points.len()];
        let (all, index) = (&mut contacts.all, &contacts.index);
        positions(model, p, &mut scratch, q, (all, index), &mut x)?;
        let moved: Vec<f64> = x.iter().zip(&contacts.x_ref).map(|(x, r)| x - r).collect();
        Ok(self.distances(t, &moved))
    }
}

impl TimeInput for Terrain {
    fn channel_count(&self) -> usize {
        self.points.len()
    }

    fn eval_into(&self, t: f64, side: Side, u: &mut [f64], ud: &mut [f64]) {
        self.input.eval_into(t, side, u, ud);
    }

    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    fn terrain(&self) -> Option<&Terrain> {
        Some(self)
    }
}

/// A terrain resolved against a model: the point indices, the reference positions and buffers.
#[derive(Debug)]
pub(crate) struct Contacts<'a> {
    terrain: &'a Terrain,
    index: Vec<usize>,
    x_ref: Vec<f64>,
    all: Vec<f64>,
    q_step: Vec<f64>,
    here: Vec<f64>,
    ahead: Vec<f64>,
    moved: Vec<f64>,
    rate: Vec<f64>,
}

impl<'a> Contacts<'a> {
    /// Checks the points and the reference configuration against `model`.
    pub(crate) fn new<M: Model>(
        terrain: &'a Terrain,
        model: &M,
        p: &M::Params,
    ) -> Result<Self, AnalysisError> {
        let names = coordinate_names(model);
        check_vector(
            "terrain reference",
            "reference coordinate",
            &names,
            &terrain.reference,
        )?;
        let index = terrain
            .points
            .iter()
            .map(|name| point_index(model, name))
            .collect::<Result<Vec<_>, _>>()?;
        let k = index.len();
        let mut contacts = Contacts {
            terrain,
            index,
            x_ref: vec![0.0; k],
            all: vec![0.0; 2 * model.info().points.len()],
            q_step: vec![0.0; names.len()],
            here: vec![0.0; k],
            ahead: vec![0.0; k],
            moved: vec![0.0; k],
            rate: vec![0.0; k],
        };
        let (all, index) = (&mut contacts.all, &contacts.index);
        let mut scratch = model.scratch();
        positions(
            model,
            p,
            &mut scratch,
            &terrain.reference,
            (all, index),
            &mut contacts.x_ref,
        )?;
        Ok(contacts)
    }

    /// `u`, `u̇` at `(t, q, q̇)` (see the module docs).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval<M: Model>(
        &mut self,
        model: &M,
        p: &M::Params,
        scratch: &mut M::Scratch,
        (t, side): (f64, Side),
        q: &[f64],
        qd: &[f64],
        (u, ud): (&mut [f64], &mut [f64]),
    ) -> Result<(), AnalysisError> {
        let (all, index) = (&mut self.all, &self.index);
        positions(model, p, scratch, q, (&mut *all, index), &mut self.here)?;
        for ((a, x), r) in self.moved.iter_mut().zip(&self.here).zip(&self.x_ref) {
            *a = x - r;
        }
        let speed = qd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if speed > 0.0 {
            let size = q.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            let eps = 1e-8 * size / speed;
            for (s, (q, v)) in self.q_step.iter_mut().zip(q.iter().zip(qd)) {
                *s = q + eps * v;
            }
            positions(
                model,
                p,
                scratch,
                &self.q_step,
                (all, index),
                &mut self.ahead,
            )?;
            for ((r, a), x) in self.rate.iter_mut().zip(&self.ahead).zip(&self.here) {
                *r = (a - x) / eps;
            }
        } else {
            self.rate.fill(0.0);
        }
        self.terrain
            .input
            .eval_moved(t, side, (&self.moved, &self.rate), u, ud);
        Ok(())
    }
}

/// The horizontal positions `x[i]` at `q` of the points `index[i]`, `all` a buffer of every
/// point's `x, y`.
fn positions<M: Model>(
    model: &M,
    p: &M::Params,
    scratch: &mut M::Scratch,
    q: &[f64],
    (all, index): (&mut [f64], &[usize]),
    x: &mut [f64],
) -> Result<(), AnalysisError> {
    model.points(p, &State::configuration(q), scratch, all)?;
    for (x, &k) in x.iter_mut().zip(index) {
        *x = all[2 * k];
    }
    Ok(())
}
