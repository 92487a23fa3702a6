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
//! Rayleigh dissipation function `D` and the tangent stiffness `∂²V/∂q²`.
//!
//! Matrices are written column-major into flat slices: entry `(i, j)` of an `r x c` matrix is at
//! `i + j r`. Every evaluation checks the slice lengths first and returns [`SizeError`] instead of
//! panicking.

use std::fmt;

/// A slice passed to a model evaluation has the wrong length.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SizeError {
    /// Which argument (`q`, `qd`, `u`, `out`, ...).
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

/// A parameter could not be read or set.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamError {
    /// No parameter has that name.
    Unknown {
        /// The name asked for.
        name: String,
        /// Every valid name, in declaration order.
        valid: Vec<&'static str>,
    },
    /// The value is NaN or infinite.
    NotFinite {
        /// The parameter.
        name: &'static str,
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

/// A set of named run-time parameter values, SI units.
///
/// The generated parameter struct implements it; its `Default` holds the model file's values.
pub trait Parameters: Clone + Default + fmt::Debug {
    /// The values in declaration order (the order of [`ModelInfo::params`]).
    fn values(&self) -> Vec<f64>;
    /// The value of the parameter `name`.
    fn get(&self, name: &str) -> Result<f64, ParamError>;
    /// Sets the parameter `name` to `value` (SI units); the value must be finite.
    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError>;
}

/// A parameter, coordinate or input as declared in the model file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Symbol {
    /// Its name in the model file.
    pub name: &'static str,
    /// Its unit as written in the model file (values at run time are SI).
    pub unit: &'static str,
    /// Its SI unit, such as `kg m^2` or `1` for dimensionless.
    pub si_unit: &'static str,
    /// The one-line description from the model file (may be empty).
    pub doc: &'static str,
    /// Default value (parameters) or reference value (coordinates), SI; 0 for inputs.
    pub default: f64,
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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Constraint {
    /// The body.
    pub body: &'static str,
    /// How it is constrained.
    pub kind: ConstraintKind,
    /// How many of its three planar coordinates are eliminated.
    pub count: usize,
    /// A sentence that says what the constraint is and why it is holonomic.
    pub description: &'static str,
}

/// A rigid body of the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyInfo {
    /// Its name.
    pub name: &'static str,
    /// Index of its centre in the point list of [`Model::points`].
    pub centre: usize,
    /// The coordinates first introduced by its pose.
    pub own_coordinates: &'static [&'static str],
    /// The coordinate that is the body's absolute angle, where the angle is one coordinate
    /// (`None` where it is an expression or constant).
    pub angle_coordinate: Option<&'static str>,
}

/// A named point (a body point or a body centre) of [`Model::points`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PointInfo {
    /// `body.point`, or `body` for the centre.
    pub name: &'static str,
    /// The body it is fixed in.
    pub body: &'static str,
}

/// A drawing hint for mode-shape plots and animations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drawing {
    /// A polyline through points (indices into the point list).
    Line(&'static [usize]),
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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnergyTerm {
    /// `T`, `V`, `D` or `Q`.
    pub kind: &'static str,
    /// The body or element it belongs to.
    pub element: &'static str,
    /// The term as a formula in the model's own names.
    pub formula: &'static str,
}

/// The size of a generated function after common-subexpression elimination.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OpCount {
    /// Function name.
    pub function: &'static str,
    /// Arithmetic operations and function calls.
    pub operations: usize,
}

/// Everything a compiled model knows about itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    /// Model name.
    pub name: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// The model file (as named in the macro call), or `<inline>`.
    pub source: &'static str,
    /// Parameters in declaration order.
    pub params: &'static [Symbol],
    /// Generalized coordinates in declaration order.
    pub coordinates: &'static [Symbol],
    /// Time inputs in declaration order.
    pub inputs: &'static [Symbol],
    /// Rigid bodies.
    pub bodies: &'static [BodyInfo],
    /// The constraints eliminated by the poses.
    pub constraints: &'static [Constraint],
    /// Every body centre and named point, in the order of [`Model::points`].
    pub points: &'static [PointInfo],
    /// Drawing hints.
    pub drawings: &'static [Drawing],
    /// Names of the unilateral contacts, in the order of [`Model::contact_deflections`].
    pub contacts: &'static [&'static str],
    /// Energy and force terms, body by body and element by element.
    pub energy_terms: &'static [EnergyTerm],
    /// Operation counts of the generated functions.
    pub op_counts: &'static [OpCount],
}

impl ModelInfo {
    /// Degrees of freedom: the number of generalized coordinates.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Total number of eliminated constraints.
    pub fn constraint_count(&self) -> usize {
        self.constraints.iter().map(|c| c.count).sum()
    }

    /// Index of the coordinate `name`.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c.name == name)
    }

    /// Index of the point `name` (`body.point` or `body`).
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p.name == name)
    }

    /// The structure summary: bodies, constraints, coordinates, degrees of freedom.
    pub fn structure_summary(&self) -> String {
        let mut s = format!("model {}: {}\n", self.name, self.description);
        s += &format!(
            "{} bodies, {} constraints, {} degrees of freedom (3 x {} - {} = {})\n",
            self.bodies.len(),
            self.constraint_count(),
            self.dof(),
            self.bodies.len(),
            self.constraint_count(),
            3 * self.bodies.len() - self.constraint_count()
        );
        for c in self.constraints {
            s += &format!("  {} ({}): {}\n", c.body, c.count, c.description);
        }
        let names: Vec<&str> = self.coordinates.iter().map(|c| c.name).collect();
        s += &format!("coordinates: {}\n", names.join(", "));
        s
    }
}

/// A compiled model: the functions the model compiler generates.
///
/// Arguments: `p` parameters, `t` time (s), `q` coordinates (length `n`), `qd` their rates, `u`
/// inputs (length `m`), `ud` their rates. Matrices are column-major.
pub trait Model {
    /// The parameter struct.
    type Params: Parameters;

    /// Names, units, structure and drawing hints.
    fn info(&self) -> &'static ModelInfo;

    /// Mass matrix `M(q)`, `n x n`, symmetric.
    fn mass_matrix(&self, p: &Self::Params, q: &[f64], out: &mut [f64]) -> Result<(), SizeError>;

    /// Generalized forces `Q`, length `n`, with `M q̈ = Q`.
    #[allow(clippy::too_many_arguments)]
    fn forces(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// The static generalized forces `Q(t, q, 0, u, 0)` with every unilateral contact closed
    /// (its smooth law, also where it has lifted off): the residual whose root is a static
    /// equilibrium, consistent with the tangent stiffness `∂²V/∂q²`.
    ///
    /// The default evaluates [`Model::forces`] at rest, which is the same for a model without
    /// unilateral contacts; the generated code overrides it.
    fn static_forces(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let qd = vec![0.0; q.len()];
        let ud = vec![0.0; u.len()];
        self.forces(p, t, q, &qd, u, &ud, out)
    }

    /// `∂Q/∂q`, `n x n`.
    #[allow(clippy::too_many_arguments)]
    fn forces_dq(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂Q/∂q̇`, `n x n`.
    #[allow(clippy::too_many_arguments)]
    fn forces_dqd(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂Q/∂u`, `n x m`.
    #[allow(clippy::too_many_arguments)]
    fn forces_du(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// `∂Q/∂u̇`, `n x m`.
    #[allow(clippy::too_many_arguments)]
    fn forces_dud(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// Kinetic energy `T`.
    fn kinetic_energy(&self, p: &Self::Params, q: &[f64], qd: &[f64]) -> Result<f64, SizeError>;

    /// Potential energy `V` (gravity, springs, the smooth contact energies).
    fn potential_energy(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        u: &[f64],
    ) -> Result<f64, SizeError>;

    /// Rayleigh dissipation function `D`.
    fn dissipation(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
    ) -> Result<f64, SizeError>;

    /// Tangent stiffness `∂²V/∂q²`, `n x n`, symmetric.
    fn stiffness(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> Result<(), SizeError>;

    /// Positions of every point of [`ModelInfo::points`]: `x, y` pairs, length `2 x points`.
    fn points(&self, p: &Self::Params, q: &[f64], out: &mut [f64]) -> Result<(), SizeError>;

    /// Deflection of every unilateral contact (positive in contact), length `contacts`.
    fn contact_deflections(
        &self,
        p: &Self::Params,
        t: f64,
        q: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> Result<(), SizeError>;
}
