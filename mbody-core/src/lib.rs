//! The mbody runtime: the [`Model`] trait that compiled models implement, and the analyses that
//! answer ride-dynamics questions about any model.
//!
//! The analyses, each generic over `M: Model`:
//! * [`equilibrium`](mod@equilibrium): static equilibrium `∂V/∂q = 0` by Newton–Raphson with a line search,
//!   pinned coordinates and zero-stiffness (null-space) directions;
//! * [`linearize`](mod@linearize): `M δq̈ + C δq̇ + K δq = B_u δu + B_ud δu̇` about an equilibrium, and its
//!   first-order form;
//! * [`stability`](mod@stability): verdicts from the stiffness eigenvalues and from the damped poles;
//! * [`modes`]: undamped modes (`K x = ω² M x`), modal damping, and the exact damped poles;
//! * [`damped`]: complex damped mode shapes, their pairing with the undamped modes (MAC) and
//!   modal against exact damping ratios; [`pairing`]: the one pole matcher every view uses;
//! * [`energy`]: strain-energy shares of the modes and modal energies of a response;
//! * [`dampers`]: the part of `C` each damping coefficient makes;
//! * [`road`]: road inputs per channel (steps, ramps, bumps, sampled and enveloped steps), and
//!   [`TimeInput`], what [`simulate()`] reads;
//! * [`profile`]: longitudinal road profiles `h(s)`: sampled ([`profile_csv`] reads them from a
//!   file), sums of cosines ([`cosines`]), seeded random ISO 8608 roads
//!   ([`random_road`](mod@random_road)), the tire's envelope ([`envelope`]), and a profile under
//!   wheels at fixed offsets as time inputs ([`profile_input`]), or under contacts at their current
//!   positions ([`terrain`]);
//! * [`response`]: exact linear time responses (matrix exponential, first-order hold, ideal steps
//!   as state jumps);
//! * [`simulate`](mod@simulate): nonlinear simulation with an L-stable implicit integrator, contact lift-off
//!   and touchdown located as events, and warnings;
//! * [`history`]: the sampled time histories both give;
//! * [`settled`]: the settled deviation after a constant input step, `K δq = B_u δu`;
//! * [`ground`]: whether an equilibrium rests on its unilateral contacts;
//! * [`validate`]: whether a parameter set is physical (finite, positive masses and inertias,
//!   a positive definite mass matrix).
//!
//! Errors are typed ([`AnalysisError`]); no analysis panics on bad input. [`display`] is the
//! text of results: `Display` for the equilibrium, the modes, the poles and the verdicts, with
//! one rounding rule and one unit display.
//!
//! # A model by hand, and its analyses
//!
//! `mbody::model!` writes the [`Model`] implementation from a model file; any type can implement
//! it. Here a mass `m` hangs on a spring `k` of free length `L` with a damper `c`, its height `y`
//! the one coordinate: `T = ½ m ẏ²`, `V = m g y + ½ k (y − L)²`, `D = ½ c ẏ²`, so `M = m`,
//! `Q = −m g − k (y − L) − c ẏ` and `∂²V/∂y² = k`. Its equilibrium is `y = L − m g / k` and its
//! frequency `√(k/m) / 2π`:
//!
//! ```
//! use mbody_core::{
//!     EquilibriumOptions, Linearization, Model, ModelInfo, ParamError, Parameters, SizeError,
//!     State, Symbol, check_len, find_equilibrium, undamped_modes,
//! };
//!
//! #[derive(Debug, Clone)]
//! struct Values { m: f64, k: f64, c: f64, l: f64, g: f64 }
//!
//! struct Hanging(ModelInfo);
//!
//! impl Model for Hanging {
//!     type Params = Values;
//!     type Scratch = ();
//!     fn info(&self) -> &ModelInfo { &self.0 }
//!     fn params(&self) -> Values { Values { m: 2.0, k: 800.0, c: 4.0, l: 0.5, g: 9.81 } }
//!     fn scratch(&self) {}
//!     fn mass_matrix(&self, p: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> {
//!         one(s.q, out)?;
//!         out[0] = p.m;
//!         Ok(())
//!     }
//!     fn forces(&self, p: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> {
//!         one(s.q, out)?;
//!         check_len("qd", s.qd.len(), 1)?;
//!         out[0] = -p.m * p.g - p.k * (s.q[0] - p.l) - p.c * s.qd[0];
//!         Ok(())
//!     }
//!     fn static_forces(&self, p: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> {
//!         one(s.q, out)?;
//!         out[0] = -p.m * p.g - p.k * (s.q[0] - p.l);
//!         Ok(())
//!     }
//!     fn stiffness(&self, p: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> {
//!         one(s.q, out)?;
//!         out[0] = p.k;
//!         Ok(())
//!     }
//!     fn forces_dq(&self, p: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> {
//!         one(s.q, out)?;
//!         out[0] = -p.k;
//!         Ok(())
//!     }
//!     fn forces_dqd(&self, p: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> {
//!         one(s.q, out)?;
//!         out[0] = -p.c;
//!         Ok(())
//!     }
//!     // No inputs: `∂Q/∂u` and `∂Q/∂u̇` have no columns; no points, no contacts.
//!     fn forces_du(&self, _: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> { none(s.q, out) }
//!     fn forces_dud(&self, _: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> { none(s.q, out) }
//!     fn points(&self, _: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> { none(s.q, out) }
//!     fn contact_deflections(&self, _: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> { none(s.q, out) }
//!     fn contact_deflections_dq(&self, _: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> { none(s.q, out) }
//!     fn contact_deflections_du(&self, _: &Values, s: &State, _: &mut (), out: &mut [f64])
//!         -> Result<(), SizeError> { none(s.q, out) }
//!     fn kinetic_energy(&self, p: &Values, s: &State, _: &mut ()) -> Result<f64, SizeError> {
//!         check_len("qd", s.qd.len(), 1)?;
//!         Ok(0.5 * p.m * s.qd[0] * s.qd[0])
//!     }
//!     fn potential_energy(&self, p: &Values, s: &State, _: &mut ()) -> Result<f64, SizeError> {
//!         check_len("q", s.q.len(), 1)?;
//!         Ok(p.m * p.g * s.q[0] + 0.5 * p.k * (s.q[0] - p.l).powi(2))
//!     }
//!     fn dissipation(&self, p: &Values, s: &State, _: &mut ()) -> Result<f64, SizeError> {
//!         check_len("qd", s.qd.len(), 1)?;
//!         Ok(0.5 * p.c * s.qd[0] * s.qd[0])
//!     }
//! }
//!
//! /// One coordinate in, one value out.
//! fn one(q: &[f64], out: &[f64]) -> Result<(), SizeError> {
//!     check_len("q", q.len(), 1)?;
//!     check_len("out", out.len(), 1)
//! }
//!
//! /// One coordinate in, nothing out.
//! fn none(q: &[f64], out: &[f64]) -> Result<(), SizeError> {
//!     check_len("q", q.len(), 1)?;
//!     check_len("out", out.len(), 0)
//! }
//! # const NAMES: [&str; 5] = ["m", "k", "c", "L", "g"];
//! # impl Parameters for Values {
//! #     fn values(&self) -> Vec<f64> { vec![self.m, self.k, self.c, self.l, self.g] }
//! #     fn get(&self, name: &str) -> Result<f64, ParamError> {
//! #         let i = NAMES.iter().position(|n| *n == name).ok_or_else(|| ParamError::Unknown {
//! #             name: name.into(), valid: NAMES.iter().map(|n| n.to_string()).collect(),
//! #         })?;
//! #         Ok(self.values()[i])
//! #     }
//! #     fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
//! #         self.get(name)?;
//! #         if !value.is_finite() {
//! #             return Err(ParamError::NotFinite { name: name.into(), value });
//! #         }
//! #         let slot = match name {
//! #             "m" => &mut self.m, "k" => &mut self.k, "c" => &mut self.c,
//! #             "L" => &mut self.l, _ => &mut self.g,
//! #         };
//! #         *slot = value;
//! #         Ok(())
//! #     }
//! # }
//! # let symbol = |name: &str, unit: &str, default: f64| Symbol {
//! #     name: name.into(), unit: unit.into(), si_unit: unit.into(), doc: String::new(),
//! #     default, range: None,
//! # };
//! # let info = ModelInfo {
//! #     name: "Hanging".into(), description: "a mass on a spring".into(), source: "<doc>".into(),
//! #     params: vec![symbol("m", "kg", 2.0), symbol("k", "N/m", 800.0), symbol("c", "N s/m", 4.0),
//! #         symbol("L", "m", 0.5), symbol("g", "m/s^2", 9.81)],
//! #     coordinates: vec![symbol("y", "m", 0.5)],
//! #     inputs: vec![], bodies: vec![], constraints: vec![], points: vec![], drawings: vec![],
//! #     contacts: vec![], energy_terms: vec![], op_counts: vec![], loops: vec![],
//! #     independent_constraints: 0, param_kinds: vec![],
//! # };
//!
//! let model = Hanging(info);
//! let p = model.params();
//! let eq = find_equilibrium(&model, &p, &EquilibriumOptions::default())?;
//! assert!((eq.q[0] - (p.l - p.m * p.g / p.k)).abs() < 1e-12);
//! print!("{}", eq.with_units(model.info()));
//!
//! let lin = Linearization::at_equilibrium(&model, &p, &eq)?;
//! let modes = undamped_modes(&lin)?;
//! let f = (p.k / p.m).sqrt() / std::f64::consts::TAU;
//! assert!((modes.modes[0].frequency_hz - f).abs() < 1e-12 * f);
//! print!("{modes}");
//! # Ok::<(), mbody_core::AnalysisError>(())
//! ```
#![warn(missing_docs)]

pub mod assembly;
pub mod comfort;
pub mod constrained;
pub mod constrained_motion;
pub mod cosines;
pub mod damped;
pub mod dampers;
pub mod deflection;
pub mod derivatives;
pub mod design;
pub mod direction;
pub mod display;
mod divergence;
mod eigen;
pub mod energy;
pub mod envelope;
pub mod equilibrium;
pub mod error;
pub mod evaluate;
pub mod ground;
pub mod history;
pub mod joints;
pub mod kinematics;
pub mod linearize;
mod model;
pub mod modes;
pub mod optimize;
pub mod pairing;
pub mod partition;
pub mod profile;
pub mod profile_csv;
pub mod profile_input;
pub mod quadrature;
pub mod random_road;
pub mod record;
pub mod response;
pub mod road;
pub mod sensitivity;
pub mod settled;
pub mod simulate;
pub mod specific_force;
pub mod spectrum;
pub mod stability;
pub mod sweep;
pub mod table;
pub mod terrain;
pub mod transmissibility;
mod trbdf2;
pub mod uncertainty;
pub mod validate;
pub mod vibration;
mod warnings;
pub mod weighting;

pub use comfort::{Comfort, ComfortOptions, RoadClass, Weighting, comfort, frequency_response};
pub use constrained::{ConstrainedEquilibrium, ReducedLinearization, constrained_equilibrium};
pub use cosines::CosineSum;
pub use damped::{DampedShape, DampedShapes, DampingComparison, damped_mode_shapes};
pub use dampers::{DamperContribution, damper_contributions};
pub use direction::CoordinateDirection;
pub use energy::{energy_shares, modal_energies};
pub use envelope::TireEnvelope;
pub use equilibrium::{Equilibrium, EquilibriumOptions, PinnedCoordinate, find_equilibrium};
pub use error::AnalysisError;
pub use ground::{ContactAtRest, contacts_at_rest};
pub use history::{Energies, SampleGrid, TimeHistory};
pub use linearize::{Linearization, LoopMap, StateSpace, linearize};
pub use model::{
    BodyInfo, Constraint, ConstraintKind, Drawing, EnergyTerm, LoopInfo, LoopKind, Model,
    ModelInfo, OpCount, ParamError, Parameters, PointInfo, SizeError, State, Symbol, check_len,
};
pub use modes::{
    DampedModes, DampedPole, Mode, ModeKind, ModeOptions, UndampedModes, damped_modes,
    damped_modes_with, undamped_modes, undamped_modes_with,
};
pub use nalgebra::Complex;
pub use profile::RoadProfile;
pub use profile_csv::{CsvError, parse_profile_csv, read_profile_csv};
pub use profile_input::ProfileInput;
pub use quadrature::{BandIntegral, band_integral, resonance_features};
pub use random_road::{RandomRoadOptions, SpectralLine, Surface, random_road, spatial_density};
pub use record::{Record, RecordAnalysis, RecordError, RecordOptions};
pub use response::{PointJacobian, ResponseOptions, linear_response};
pub use road::{Jump, Profile, RoadInput, Side, TimeInput, enveloped_width, horizontal_distance};
pub use settled::{SettledState, settled_state};
pub use simulate::{
    ContactHistory, CoordinateRange, DistanceLimit, Divergence, DivergenceLimits, Outcome,
    Simulation, SimulationOptions, SolverStats, Warning, WarningKind, WarningLimits, simulate,
};
pub use specific_force::{SensorAxes, SpecificForce, linear_specific_force, specific_force};
pub use spectrum::{Spectrum, welch};
pub use stability::{
    DynamicStability, DynamicVerdict, Stability, StabilityOptions, StaticStability, StaticVerdict,
    dynamic_stability, dynamic_stability_with, stability, static_stability, static_stability_with,
};
pub use terrain::Terrain;
pub use transmissibility::{
    Axis, Bode, Output, Reference, TransmissibilityOptions, response_at, transmissibility,
};
pub use validate::validate_parameters;
pub use vibration::{SignalError, VibrationMeasures, running_rms, vibration_measures};
pub use weighting::{FrequencyWeighting, WeightingError, WeightingFilter};
