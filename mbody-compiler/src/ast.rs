//! The syntax tree of a model file, every node with its span.

use crate::diag::Span;

/// A name with its place in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    Number(f64),
    Name(String),
    Neg(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Call(Ident, Vec<Expr>),
    Vector(Box<Expr>, Box<Expr>),
    /// `base.name` or `base.name(args)`.
    Member(Box<Expr>, Ident, Option<Vec<Expr>>),
    /// A dimensionless value with a unit: `0.15 [m]`.
    WithUnit(Box<Expr>, Unit),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

/// A unit as written: factors with integer powers, `1` for none.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// `(name, power)`; `1` is an empty list.
    pub factors: Vec<(Ident, i32)>,
    pub span: Span,
    pub text: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    pub name: Ident,
    pub value: Option<(f64, Span)>,
    pub unit: Unit,
    /// The declared range `in [lo, hi]`, in the quantity's own unit, and where it is written.
    pub range: Option<(f64, f64, Span)>,
    /// A coordinate's `held` mark (the loops' assembly keeps its written value), and where.
    pub held: Option<Span>,
    pub doc: String,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Pose {
    /// Centre at `(x, y)`.
    Free(Expr, Expr),
    /// The body point with body-axes position `local` sits at the point `target`.
    Pin { local: Expr, target: Expr },
    /// Centre at `origin + distance * direction`.
    Slider {
        origin: Expr,
        direction: Expr,
        distance: Expr,
    },
    /// Rolling without slipping on flat ground: centre at `(-radius * angle, height)`.
    Rolling { radius: Expr, height: Expr },
    /// Centre at an explicit vector expression.
    At(Expr),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: Ident,
    pub doc: String,
    pub mass: Option<Expr>,
    pub inertia: Option<Expr>,
    pub points: Vec<(Ident, Expr)>,
    pub pose: Option<(Pose, Span)>,
    pub angle: Option<Expr>,
    /// Statements given twice: (keyword, span of the second).
    pub repeated: Vec<(&'static str, Span)>,
}

/// Where a spring or damper acts.
#[derive(Debug, Clone, PartialEq)]
pub enum Measure {
    /// The distance between two points.
    Between(Expr, Expr),
    /// Any length or angle expression.
    On(Expr),
}

#[derive(Debug, Clone, PartialEq)]
pub enum Law {
    /// Linear, with this stiffness.
    Linear(Expr),
    /// A force law in `defl` (and `defl_rate` for contacts), with its potential energy in `defl`.
    Nonlinear { force: Expr, energy: Expr },
    /// The interpolant of a table in the deflection, its integral the potential.
    Table(Ident),
}

/// How a damper's force follows its rate.
#[derive(Debug, Clone, PartialEq)]
pub enum Damping {
    /// Linear, with this coefficient.
    Linear(Expr),
    /// The interpolant of a table in the rate.
    Table(Ident),
}

/// Where the points of a table come from.
#[derive(Debug, Clone, PartialEq)]
pub enum TableData {
    /// Written in the model file: each point `(x, y)` in the declared units, with its span.
    Points(Vec<(f64, f64, Span)>),
    /// A CSV file named relative to the model file, and where the name is written.
    File(String, Span),
}

/// `table name [x unit] -> [y unit] "doc" fit K { x y, ... }` or `... from "file.csv"`, `fit K`
/// optional.
#[derive(Debug, Clone, PartialEq)]
pub struct TableDecl {
    pub name: Ident,
    pub x_unit: Unit,
    pub y_unit: Unit,
    pub doc: String,
    /// `fit K`: the number of knots of a least-squares fit, and where it is written; `None`
    /// for the interpolant.
    pub fit: Option<(usize, Span)>,
    pub data: TableData,
    /// The whole declaration.
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ElementKind {
    Spring {
        measure: Measure,
        law: Law,
        rest: Option<Expr>,
    },
    Torsion {
        a: Ident,
        b: Ident,
        k: Expr,
        rest: Option<Expr>,
    },
    Damper {
        measure: Measure,
        law: Damping,
    },
    /// `friction name measure force N creep V`: the force `N tanh(ẋ / V)` opposing the measure's
    /// rate, `creep` optional.
    Friction {
        measure: Measure,
        force: Expr,
        creep: Option<Expr>,
    },
    Ring {
        a: Ident,
        b: Ident,
        k: Expr,
        ra: Expr,
        rb: Expr,
    },
    Contact {
        deflection: Expr,
        force: Expr,
        energy: Expr,
    },
    Potential(Expr),
    Dissipation(Expr),
    Generalized {
        coord: Ident,
        force: Expr,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    pub name: Ident,
    pub kind: ElementKind,
    pub span: Span,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Draw {
    Line(Vec<Expr>),
    Circle { body: Ident, radius: Ident },
}

/// How a loop-closing statement constrains the coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum LoopKind {
    /// `join name p to q`: the points coincide.
    Pin { p: Expr, q: Expr },
    /// `join name p along origin, direction`: `p` lies on the line through `origin` along
    /// `direction`.
    Slider {
        p: Expr,
        origin: Expr,
        direction: Expr,
    },
    /// `constraint name lhs = rhs`.
    Equation { lhs: Expr, rhs: Expr },
}

/// A statement that closes a kinematic loop.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopDecl {
    pub name: Ident,
    pub kind: LoopKind,
    pub span: Span,
}

/// A whole model file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    pub model: Option<(Ident, String)>,
    pub gravity: Option<Expr>,
    pub params: Vec<Quantity>,
    pub coords: Vec<Quantity>,
    pub inputs: Vec<Quantity>,
    pub lets: Vec<(Ident, Expr)>,
    /// Tabulated laws.
    pub tables: Vec<TableDecl>,
    pub bodies: Vec<Body>,
    pub elements: Vec<Element>,
    pub draws: Vec<(Draw, Span)>,
    /// Joints and constraints that close loops.
    pub loops: Vec<LoopDecl>,
    /// Top-level statements given twice where only one is allowed: (keyword, span).
    pub repeated: Vec<(&'static str, Span)>,
}
