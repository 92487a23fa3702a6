//! The interface between a compiled model and the analyses.
//!
//! A model has `n` generalized coordinates `q`, `m` time inputs `u(t)` (road heights, say) and a
//! parameter set `p`. Its equations of motion are
//!
//! ```text
//! M(p, q) q̈ = Q(p, t, q, q̇, u, u̇)
//! ```
//!
//! where `M = ∂²T/∂q̇²` is the mass matrix and `Q` collects every generalized force: gravity,
//! springs, dampers, contacts and the velocity-product (centripetal and Coriolis) inertia terms.
//! The generated code also gives `∂Q/∂q`, `∂Q/∂q̇`, `∂Q/∂u`, `∂Q/∂u̇`, the energies `T`, `V`, the
//! dissipation function `D` (the dissipated power is `2 D`), the tangent stiffness `∂²V/∂q²`, and the deflections `δ`
//! of the unilateral contacts with their Jacobians `∂δ/∂q`, `∂δ/∂u` and their laws. A contact
//! only pushes: its force is `max(0, F(δ, δ̇))` while `δ > 0` and zero otherwise. A friction
//! element's force `N tanh(ṡ / V)` is zero at rest; the linear analyses take the damping and the
//! input-rate matrix at rest without it ([`Model::linear_damping`], [`Model::linear_forces_dud`]).
//!
//! A model with closed kinematic loops has `r` scleronomic constraint equations `Φ(q) = 0`
//! besides, and the equations of motion, with the multipliers `λ` (one per equation),
//!
//! ```text
//! M q̈ + Φ_qᵀ λ = Q,    Φ(q) = 0,    Φ_q q̈ = −γ,    γ = (Φ_q q̇)_q q̇
//! ```
//!
//! so that the force of the joints on the coordinates is `−Φ_qᵀ λ`. The model gives `Φ`, `Φ_q`,
//! `γ` and the geometric stiffness `∂²(λᵀΦ)/∂q²`; a tree model has `r = 0`, which is what the
//! default methods of [`Model`] say.
//!
//! Every evaluation takes the parameters, a [`State`] (`t, q, q̇, u, u̇`), the caller's scratch
//! buffers ([`Model::Scratch`]) and, for arrays, the output slice. Matrices are written
//! column-major into flat slices: entry `(i, j)` of an `r x c` matrix is at `i + j r`. Every
//! evaluation checks the lengths of the state fields it reads and of the output first, and
//! returns [`SizeError`] instead of panicking.

use std::fmt;

use crate::validate::ParamKind;

/// A slice passed to a model evaluation has the wrong length.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SizeError {
    /// Which argument (`p`, `q`, `qd`, `u`, `ud` or `out`).
    pub argument: &'static str,
    /// The length the model needs.
    pub expected: usize,
    /// The length it was given.
    pub found: usize,
}

impl fmt::Display for SizeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "argument `{}` has length {}, the model needs {}",
            self.argument, self.found, self.expected
        )
    }
}

impl std::error::Error for SizeError {}

/// Checks one slice length; used by the generated code.
pub fn check_len(argument: &'static str, found: usize, expected: usize) -> Result<(), SizeError> {
    if found == expected {
        Ok(())
    } else {
        Err(SizeError {
            argument,
            expected,
            found,
        })
    }
}

/// The variables of one evaluation: time, coordinates, their rates, inputs and their rates.
///
/// Each function of [`Model`] reads only some of the fields (its documentation says which) and
/// checks the lengths of exactly those; the others may be empty. [`State::at_rest`] and
/// [`State::configuration`] build the states of the functions that read fewer fields.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct State<'a> {
    /// Time `t` (s).
    pub t: f64,
    /// Coordinates `q`, length `n`.
    pub q: &'a [f64],
    /// Coordinate rates `q̇`, length `n`.
    pub qd: &'a [f64],
    /// Inputs `u`, length `m`.
    pub u: &'a [f64],
    /// Input rates `u̇`, length `m`.
    pub ud: &'a [f64],
}

impl<'a> State<'a> {
    /// The full state, read by the forces, their Jacobians and the dissipation function.
    pub fn new(t: f64, q: &'a [f64], qd: &'a [f64], u: &'a [f64], ud: &'a [f64]) -> Self {
        State { t, q, qd, u, ud }
    }

    /// A configuration at rest: `t`, `q` and `u` with no rates given (empty `q̇`, `u̇`). It is all
    /// that the functions of statics read ([`Model::static_forces`], [`Model::potential_energy`],
    /// [`Model::stiffness`], [`Model::contact_deflections`]); the functions that read rates
    /// refuse it with a [`SizeError`] for `qd`.
    pub fn at_rest(t: f64, q: &'a [f64], u: &'a [f64]) -> Self {
        State {
            t,
            q,
            qd: &[],
            u,
            ud: &[],
        }
    }

    /// The coordinates alone (`t = 0`, everything else empty): what [`Model::mass_matrix`] and
    /// [`Model::points`] read.
    pub fn configuration(q: &'a [f64]) -> Self {
        State {
            t: 0.0,
            q,
            qd: &[],
            u: &[],
            ud: &[],
        }
    }
}

/// A parameter could not be read or set.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamError {
    /// No parameter has that name.
    Unknown {
        /// The name asked for.
        name: String,
        /// Every valid name, in declaration order.
        valid: Vec<String>,
    },
    /// The value is NaN or infinite.
    NotFinite {
        /// The parameter.
        name: String,
        /// The value given.
        value: f64,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::Unknown { name, valid } => write!(
                f,
                "no parameter is named `{name}`; the parameters are: {}",
                valid.join(", ")
            ),
            ParamError::NotFinite { name, value } => {
                write!(f, "parameter `{name}` must be a finite number, got {value}")
            }
        }
    }
}

impl std::error::Error for ParamError {}

/// A set of named run-time parameter values, SI units; [`Model::params`] builds the model file's.
pub trait Parameters: Clone + fmt::Debug + Send + Sync {
    /// The values in declaration order (the order of [`ModelInfo::params`]).
    fn values(&self) -> Vec<f64>;
    /// The value of the parameter `name`.
    fn get(&self, name: &str) -> Result<f64, ParamError>;
    /// Sets the parameter `name` to `value` (SI units); the value must be finite.
    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError>;
}

/// A parameter, coordinate or input as declared in the model file.
#[derive(Debug, Clone, PartialEq)]
pub struct Symbol {
    /// Its name in the model file.
    pub name: String,
    /// Its unit as written in the model file (values at run time are SI).
    pub unit: String,
    /// Its SI unit, such as `kg m^2` or `1` for dimensionless.
    pub si_unit: String,
    /// The one-line description from the model file (may be empty).
    pub doc: String,
    /// Default value (parameters) or reference value (coordinates), SI; 0 for inputs.
    pub default: f64,
    /// The values a parameter may take, `[lo, hi]` in SI units, as declared with
    /// `in [lo, hi]` in the model file (`None`: any value that describes a physical model).
    pub range: Option<(f64, f64)>,
}

/// The kind of kinematic constraint that a joint eliminates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstraintKind {
    /// Two positions fixed to a point of another body (holonomic, scleronomic).
    Pin,
    /// The position fixed to a line of another body (holonomic, scleronomic).
    Slider,
    /// Rolling without slipping on flat ground, `ẋ + r θ̇ = 0`: a velocity constraint that
    /// integrates to `x = x0 − r θ`, so it is holonomic.
    Rolling,
    /// A pose given by explicit expressions of the coordinates (holonomic).
    Explicit,
}

/// The constraints that one body's pose eliminates.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Constraint {
    /// The body.
    pub body: String,
    /// How it is constrained.
    pub kind: ConstraintKind,
    /// How many of its three planar coordinates are eliminated.
    pub count: usize,
    /// A sentence that says what the constraint is and why it is holonomic.
    pub description: String,
}

/// What kind of statement closes a loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopKind {
    /// `join j P to Q`: two equations, the points coincide.
    Pin,
    /// `join j P along O, D`: one equation, the point on a line of another body.
    Slider,
    /// `constraint c L = R`: one equation.
    Constraint,
}

/// One loop-closing statement: its rows of `Φ`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoopInfo {
    /// Its name in the model file.
    pub name: String,
    /// What kind of statement it is.
    pub kind: LoopKind,
    /// The bodies it closes, in the order its expressions name them (`ground` for a fixed point).
    pub bodies: Vec<String>,
    /// Its rows of [`Model::constraints`]: `first..first + equations`.
    pub first: usize,
    /// How many equations it adds.
    pub equations: usize,
}

/// A rigid body of the model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BodyInfo {
    /// Its name.
    pub name: String,
    /// Index of its centre in the point list of [`Model::points`].
    pub centre: usize,
    /// The coordinates first introduced by its pose.
    pub own_coordinates: Vec<String>,
    /// The coordinate that is the body's absolute angle, where the angle is one coordinate
    /// (`None` where it is an expression or constant).
    pub angle_coordinate: Option<String>,
}

/// A named point (a body point or a body centre) of [`Model::points`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PointInfo {
    /// `body.point`, or `body` for the centre.
    pub name: String,
    /// The body it is fixed in.
    pub body: String,
}

/// A drawing hint for mode-shape plots and animations.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Drawing {
    /// A polyline through points (indices into the point list).
    Line(Vec<usize>),
    /// A circle about a body centre (point index), its radius the value of a parameter (index into
    /// the parameter list), drawn with a radial mark that shows the body's angle (body index).
    Circle {
        /// Point index of the centre.
        centre: usize,
        /// Parameter index of the radius.
        radius_param: usize,
        /// Body index whose angle the mark shows.
        body: usize,
    },
}

/// One term of an energy or of the generalized forces, for reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EnergyTerm {
    /// `T`, `V`, `D` or `Q`.
    pub kind: String,
    /// The body or element it belongs to.
    pub element: String,
    /// The term as a formula in the model's own names.
    pub formula: String,
}

/// The size of a compiled function after common-subexpression elimination.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OpCount {
    /// Function name.
    pub function: String,
    /// Arithmetic operations and function calls.
    pub operations: usize,
}

/// Everything a compiled model knows about itself. It owns its data, so a model built at run
/// time owns its information and frees it when dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// Model name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The model file (as named in the macro call), or `<inline>`.
    pub source: String,
    /// Parameters in declaration order.
    pub params: Vec<Symbol>,
    /// Generalized coordinates in declaration order.
    pub coordinates: Vec<Symbol>,
    /// Time inputs in declaration order.
    pub inputs: Vec<Symbol>,
    /// Rigid bodies.
    pub bodies: Vec<BodyInfo>,
    /// The constraints eliminated by the poses.
    pub constraints: Vec<Constraint>,
    /// Every body centre and named point, in the order of [`Model::points`].
    pub points: Vec<PointInfo>,
    /// Drawing hints.
    pub drawings: Vec<Drawing>,
    /// Names of the unilateral contacts, in the order of [`Model::contact_deflections`].
    pub contacts: Vec<String>,
    /// Energy and force terms, body by body and element by element.
    pub energy_terms: Vec<EnergyTerm>,
    /// Operation counts of the compiled functions.
    pub op_counts: Vec<OpCount>,
    /// The closed loops, in statement order: their rows are those of [`Model::constraints`].
    pub loops: Vec<LoopInfo>,
    /// The rank of the constraint Jacobian `Φ_q` at the reference configuration: the
    /// independent constraint equations (0 for a tree model).
    pub independent_constraints: usize,
    /// What each parameter is, in the order of [`ModelInfo::params`], where its use fixes its
    /// sign (`None`: no sign rule). May be shorter than the parameters (a hand-written model
    /// need not say): a missing entry is `None`; see [`ModelInfo::param_kind`].
    pub param_kinds: Vec<Option<ParamKind>>,
}

impl ModelInfo {
    /// The number of generalized coordinates `n`: the degrees of freedom of a tree model (see
    /// [`ModelInfo::mobility`] for a model with closed loops).
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Degrees of freedom: coordinates − independent constraint equations of the loops.
    pub fn mobility(&self) -> usize {
        self.coordinates.len() - self.independent_constraints.min(self.coordinates.len())
    }

    /// The number of constraint equations `r` of the loops (the length of [`Model::constraints`]).
    pub fn equation_count(&self) -> usize {
        self.loops.iter().map(|l| l.equations).sum()
    }

    /// Total number of eliminated constraints.
    pub fn constraint_count(&self) -> usize {
        self.constraints.iter().map(|c| c.count).sum()
    }

    /// What parameter `k` is, where its use fixes its sign.
    pub fn param_kind(&self, k: usize) -> Option<ParamKind> {
        self.param_kinds.get(k).copied().flatten()
    }

    /// Index of the coordinate `name`.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c.name == name)
    }

    /// Index of the point `name` (`body.point` or `body`).
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p.name == name)
    }

    /// The coordinate names, in declaration order.
    pub fn coordinate_names(&self) -> Vec<String> {
        self.coordinates.iter().map(|c| c.name.clone()).collect()
    }

    /// The input names, in declaration order.
    pub fn input_names(&self) -> Vec<String> {
        self.inputs.iter().map(|c| c.name.clone()).collect()
    }

    /// The structure summary: bodies, constraints, coordinates, degrees of freedom.
    pub fn structure_summary(&self) -> String {
        let mut s = format!("model {}: {}\n", self.name, self.description);
        // With loops, the bodies' count gives the tree's coordinates, not the degrees of freedom.
        let what = if self.loops.is_empty() {
            "degrees of freedom"
        } else {
            "coordinates in the tree"
        };
        s += &format!(
            "{} bodies, {} constraints, {} {what} (3 x {} - {} = {})\n",
            self.bodies.len(),
            self.constraint_count(),
            self.dof(),
            self.bodies.len(),
            self.constraint_count(),
            3 * self.bodies.len() - self.constraint_count()
        );
        for c in &self.constraints {
            s += &format!("  {} ({}): {}\n", c.body, c.count, c.description);
        }
        let names: Vec<&str> = self.coordinates.iter().map(|c| c.name.as_str()).collect();
        s += &format!("coordinates: {}\n", names.join(", "));
        if !self.loops.is_empty() {
            s += &format!(
                "{} closed loop{}, {} constraint equations, {} independent: {} degrees of freedom ({} - {} = {})\n",
                self.loops.len(),
                if self.loops.len() == 1 { "" } else { "s" },
                self.equation_count(),
                self.independent_constraints,
                self.mobility(),
                self.dof(),
                self.independent_constraints,
                self.mobility()
            );
            for l in &self.loops {
                s += &format!(
                    "  loop {} ({}): closes {}\n",
                    l.name,
                    l.equations,
                    l.bodies.join(", ")
                );
            }
        }
        s
    }
}

/// A compiled model: the functions the model compiler generates, or evaluates at run time.
///
/// Every evaluation takes the parameters `p`, a [`State`] `s`, the caller's scratch buffers (from
/// [`Model::scratch`], made once per run and reused) and, for arrays, `out`. Each function reads
/// only the state fields its documentation names and checks the lengths of exactly those, and
/// of `out`: `n` coordinates (`q`, `qd`), `m` inputs (`u`, `ud`). Matrices are column-major.
/// Models are `Send + Sync`, so one model serves analyses on several threads, each with its
/// own scratch.
pub trait Model: Send + Sync {
    /// The parameter set.
    type Params: Parameters;

    /// The buffers of evaluations, owned by the caller and reused: `()` for the generated code,
    /// the instruction tape's slots for a model evaluated at run time.
    type Scratch: Send;

    /// Names, units, structure and drawing hints.
    fn info(&self) -> &ModelInfo;

    /// The model file's parameter values.
    fn params(&self) -> Self::Params;

    /// Fresh scratch buffers for evaluations of this model.
    fn scratch(&self) -> Self::Scratch;

    /// Mass matrix `M(q)`, `n x n`, symmetric. Reads `q`.
    fn mass_matrix(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// Generalized forces `Q`, length `n`, with `M q̈ = Q`. Reads `t, q, qd, u, ud`.
    fn forces(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// The static generalized forces `Q(t, q, 0, u, 0)` with every unilateral contact closed
    /// (its smooth law, also where it has lifted off): the residual whose root is a static
    /// equilibrium, consistent with the tangent stiffness `∂²V/∂q²`. Reads `t, q, u`.
    fn static_forces(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂Q/∂q`, `n x n`. Reads `t, q, qd, u, ud`.
    fn forces_dq(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂Q/∂q̇`, `n x n`. Reads `t, q, qd, u, ud`.
    fn forces_dqd(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂Q/∂u`, `n x m`. Reads `t, q, qd, u, ud`.
    fn forces_du(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂Q/∂u̇`, `n x m`. Reads `t, q, qd, u, ud`.
    fn forces_dud(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// The damping `C = −∂Q/∂q̇` at rest (`q̇ = 0`, `u̇ = 0`) that the linear analyses take,
    /// `n x n`: that of the forces without the model's friction elements, whose `N/V` at rest
    /// would lock every small motion (see [`Model::linear_forces_dud`]). Reads `t, q, u`. The
    /// default is that of a model without friction: `−∂Q/∂q̇` of [`Model::forces_dqd`] at rest.
    fn linear_damping(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let qd = vec![0.0; s.q.len()];
        let ud = vec![0.0; s.u.len()];
        self.forces_dqd(p, &State::new(s.t, s.q, &qd, s.u, &ud), scratch, out)?;
        out.iter_mut().for_each(|c| *c = -*c);
        Ok(())
    }

    /// `B_ud = ∂Q/∂u̇` at rest that the linear analyses take, `n x m`: that of the forces without
    /// the friction elements, as [`Model::linear_damping`]. Reads `t, q, u`. The default is that
    /// of a model without friction: [`Model::forces_dud`] at rest.
    fn linear_forces_dud(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let qd = vec![0.0; s.q.len()];
        let ud = vec![0.0; s.u.len()];
        self.forces_dud(p, &State::new(s.t, s.q, &qd, s.u, &ud), scratch, out)
    }

    /// Kinetic energy `T`. Reads `q, qd`.
    fn kinetic_energy(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError>;

    /// Potential energy `V` (gravity, springs, the smooth contact energies). Reads `t, q, u`.
    fn potential_energy(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError>;

    /// Rayleigh dissipation function `D`. Reads `t, q, qd, u, ud`.
    fn dissipation(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError>;

    /// Tangent stiffness `∂²V/∂q²` with every contact closed, `n x n`, symmetric. Reads `t, q, u`.
    fn stiffness(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// Positions of every point of [`ModelInfo::points`]: `x, y` pairs, length `2 x points`.
    /// Reads `q`.
    fn points(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// Deflection of every unilateral contact (positive in contact), length `contacts`. Reads
    /// `t, q, u`.
    fn contact_deflections(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `D_q = ∂δ/∂q` of the contact deflections of [`Model::contact_deflections`], `contacts x n`
    /// (column-major). Reads `t, q, u`. A deflection reads no rates, so its rate is
    /// `δ̇ = D_q q̇ + D_u u̇`. No default: a model with contacts must give its own.
    fn contact_deflections_dq(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `D_u = ∂δ/∂u` of the contact deflections, `contacts x m` (column-major). Reads `t, q, u`.
    fn contact_deflections_du(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// Per unilateral contact, `contacts x 3` (column-major): its force law `F(δ, δ̇)` as
    /// written, not clamped; its energy `E(δ)` (the smooth energy that
    /// [`Model::potential_energy`] holds at every `δ`); and its damping power
    /// `(F(δ, δ̇) − F(δ, 0)) δ̇`. The contact pushes with `max(0, F)` while `δ > 0` and not at
    /// all otherwise: that is the force in [`Model::forces`]. Reads `t, q, qd, u, ud`. The
    /// default is that of a model without contacts (no rows): a model with contacts must give
    /// its own, else the simulation's call fails with a [`SizeError`] for `out`.
    fn contact_laws(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        let info = self.info();
        check_len("q", s.q.len(), info.coordinates.len())?;
        check_len("qd", s.qd.len(), info.coordinates.len())?;
        check_len("u", s.u.len(), info.inputs.len())?;
        check_len("ud", s.ud.len(), info.inputs.len())?;
        check_len("out", out.len(), 0)
    }

    /// The tables this model uses as spring or damper laws, with their measured ranges, in the
    /// order of [`Model::table_arguments`]. The default is none.
    fn table_ranges(&self) -> Vec<crate::table::TableRange> {
        Vec::new()
    }

    /// The argument of each table law of [`Model::table_ranges`] at `s`: a spring's deflection,
    /// a damper's rate. Reads `t, q, qd, u, ud`. The default is that of a model without table
    /// laws (no rows).
    fn table_arguments(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        let info = self.info();
        check_len("q", s.q.len(), info.coordinates.len())?;
        check_len("qd", s.qd.len(), info.coordinates.len())?;
        check_len("u", s.u.len(), info.inputs.len())?;
        check_len("ud", s.ud.len(), info.inputs.len())?;
        check_len("out", out.len(), 0)
    }

    /// The constraint equations `Φ(q)` of the closed loops, length `r`
    /// ([`ModelInfo::equation_count`]). Reads `q`. A tree model has none.
    fn constraints(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        tree_loop_default(self, s, None, false, 0, out)
    }

    /// The constraint Jacobian `Φ_q`, `r x n`. Reads `q`. A tree model has no rows.
    fn constraint_jacobian(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        tree_loop_default(self, s, None, false, 0, out)
    }

    /// The velocity product `γ = (Φ_q q̇)_q q̇`, length `r`, so that `Φ_q q̈ = −γ`. Reads
    /// `q, qd`. A tree model has none.
    fn velocity_product(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        tree_loop_default(self, s, None, true, 0, out)
    }

    /// The geometric stiffness `∂²(λᵀΦ)/∂q² = Σ_i λ_i ∂²Φ_i/∂q²`, `n x n`, symmetric, for the
    /// multipliers `lambda` (length `r`). Reads `q`. Zero for a tree model.
    fn geometric_stiffness(
        &self,
        p: &Self::Params,
        s: &State,
        lambda: &[f64],
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let _ = (p, scratch);
        let n = self.info().coordinates.len();
        tree_loop_default(self, s, Some(lambda), false, n * n, out)
    }
}

/// The default of a loop function for a tree model: the argument checks (`q`, and `qd` where
/// `rates`, as long as the coordinates; `lambda`, where given, one per constraint equation: none)
/// and `out` of length `len` (0: no rows) filled with zeros.
pub(crate) fn tree_loop_default<M: Model + ?Sized>(
    model: &M,
    s: &State,
    lambda: Option<&[f64]>,
    rates: bool,
    len: usize,
    out: &mut [f64],
) -> Result<(), SizeError> {
    let n = model.info().coordinates.len();
    check_len("q", s.q.len(), n)?;
    if rates {
        check_len("qd", s.qd.len(), n)?;
    }
    if let Some(l) = lambda {
        check_len("lambda", l.len(), model.info().equation_count())?;
    }
    check_len("out", out.len(), len)?;
    out.fill(0.0);
    Ok(())
}
