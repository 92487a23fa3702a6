//! The stability verdict in words: one sentence from `K`, one from the poles, and the ground
//! note first when the equilibrium does not rest on the ground. Every view says these same
//! words: the report and the terminal summary ([`Study::stability_sentence`]), the JSON
//! (`stability`) and the page (`stability.static`, `stability.dynamic`).
//!
//! From `K` (the static verdict of `mbody_core::static_stability`): positive definite, a strict
//! minimum of the potential energy `V`, stable; positive semidefinite, stable except along the
//! zero-stiffness directions (rigid or rolling motion), which are named; a negative eigenvalue,
//! `V` decreases along its direction, unstable. From the poles `λ` of the damped first-order
//! system: every non-zero pole with `Re λ < 0`, free motions decay; poles on the imaginary axis,
//! undamped oscillations remain; a pole with `Re λ > 0`, motions grow, unstable.

use mbody_core::{DynamicVerdict, StaticVerdict};

use super::Study;
use super::render::dominant;
use crate::report::sig;

/// The verdicts in words (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityWords {
    /// From `K`, after the ground note when the equilibrium does not rest on the ground.
    pub statics: String,
    /// From the poles.
    pub dynamics: String,
}

impl Study {
    /// The verdicts in words (see the module docs).
    pub fn stability_words(&self) -> StabilityWords {
        let list = |c: &[(String, f64)]| dominant(c, 3);
        let statics = match &self.static_stability.verdict {
            StaticVerdict::Stable => "K is positive definite: the equilibrium is a strict minimum \
                                      of the potential energy V, so it is stable."
                .to_string(),
            StaticVerdict::Neutral { zero_modes } => format!(
                "K is positive semidefinite with {} zero eigenvalue(s) of rigid or rolling \
                 motion, along {}, where nothing pulls back and nothing pushes away; every other \
                 eigenvalue is positive, so the equilibrium is stable (a minimum of V) for every \
                 deformation and neutral only along those directions.",
                zero_modes.len(),
                zero_modes
                    .iter()
                    .map(|d| format!("[{}]", list(&d.components)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            StaticVerdict::Unstable {
                direction,
                negative,
            } => format!(
                "K has {negative} negative eigenvalue(s): V decreases along [{}], so the \
                 equilibrium is UNSTABLE.",
                list(&direction.components)
            ),
        };
        let dynamics = match &self.dynamic_stability.verdict {
            DynamicVerdict::AsymptoticallyStable { zero_poles } => format!(
                "With damping every non-zero pole has a negative real part (the largest is {} \
                 1/s; {zero_poles} zero pole(s) of rigid or rolling motion): free motions decay.",
                sig(self.dynamic_stability.max_real_part, 3)
            ),
            DynamicVerdict::Marginal { undamped, .. } => format!(
                "{} pole pair(s) lie on the imaginary axis: undamped oscillations remain.",
                undamped.len()
            ),
            DynamicVerdict::Unstable { pole } => format!(
                "The pole {} {:+.4}i has a positive real part: motions grow (UNSTABLE).",
                sig(pole.re, 4),
                pole.im
            ),
        };
        let statics = match self.equilibrium.ground_note() {
            Some(note) => format!(
                "NOT RESTING ON THE GROUND: {note}. Of that static root with every contact \
                 closed, as a linear model: {statics}"
            ),
            None => statics,
        };
        StabilityWords { statics, dynamics }
    }

    /// The verdicts as one paragraph: [`Study::stability_words`], static then dynamic.
    pub fn stability_sentence(&self) -> String {
        let w = self.stability_words();
        format!("{} {}", w.statics, w.dynamics)
    }
}
