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
//! * [`road`]: road inputs per channel (steps, ramps, bumps, sampled and enveloped steps);
//! * [`profile`]: longitudinal road profiles `h(s)`: sampled ([`profile_csv`] reads them from a
//!   file), sums of cosines ([`cosines`]), seeded random ISO 8608 roads
//!   ([`random_road`](mod@random_road)), the tire's envelope ([`envelope`]), and a profile under
//!   wheels at fixed offsets as time inputs ([`profile_input`]);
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
//! Errors are typed ([`AnalysisError`]); no analysis panics on bad input.
#![warn(missing_docs)]

pub mod comfort;
pub mod constrained;
pub mod cosines;
pub mod damped;
pub mod dampers;
pub mod design;
pub mod direction;
mod divergence;
mod eigen;
pub mod energy;
pub mod envelope;
pub mod equilibrium;
pub mod error;
pub mod evaluate;
pub mod ground;
pub mod history;
pub mod kinematics;
pub mod linearize;
mod model;
pub mod modes;
pub mod pairing;
pub mod profile;
pub mod profile_csv;
pub mod profile_input;
pub mod quadrature;
pub mod random_road;
pub mod record;
pub mod response;
pub mod road;
pub mod settled;
pub mod simulate;
pub mod spectrum;
pub mod stability;
pub mod sweep;
mod trbdf2;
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
pub use linearize::{Linearization, StateSpace, linearize};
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
pub use road::{Jump, Profile, RoadInput, Side, enveloped_width, horizontal_distance};
pub use settled::{SettledState, settled_state};
pub use simulate::{
    ContactHistory, CoordinateRange, DistanceLimit, Divergence, DivergenceLimits, Outcome,
    Simulation, SimulationOptions, SolverStats, Warning, WarningKind, WarningLimits, simulate,
};
pub use spectrum::{Spectrum, welch};
pub use stability::{
    DynamicStability, DynamicVerdict, Stability, StabilityOptions, StaticStability, StaticVerdict,
    dynamic_stability, dynamic_stability_with, stability, static_stability, static_stability_with,
};
pub use validate::validate_parameters;
pub use vibration::{SignalError, VibrationMeasures, running_rms, vibration_measures};
pub use weighting::{FrequencyWeighting, WeightingError, WeightingFilter};
