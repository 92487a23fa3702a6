//! Name resolution, dimension checking and kinematics: the syntax tree becomes expressions of the
//! coordinates on the shared graph.
//!
//! Every body gets its centre `c(q)` and absolute angle `θ(q)` from its pose; a body point with
//! body-axes position `r` is at `c + R(θ) r`, with `R(θ)(a, b) = (a cos θ − b sin θ, a sin θ + b cos θ)`.
//! Poses:
//! - `free(x, y)`: `c = (x, y)`;
//! - `pin(r, P)`: the body point `r` sits at the point `P`, so `c = P − R(θ) r`;
//! - `slider(O, e, s)`: `c = O + s e`;
//! - `rolling(ρ, y)`: rolling without slipping on flat ground, `ẋ + ρ θ̇ = 0`, integrated to
//!   `c = (−ρ θ, y)`: holonomic;
//! - `at v`: `c = v`.
//!
//! A body eliminates `3 − k` of its three planar coordinates, `k` being the number of generalized
//! coordinates its pose brings in first (in declaration order).
//!
//! Loop-closing statements (`join`, `constraint`) become the rows `Φ(q)` of [`crate::loops`],
//! over bodies that are already posed; once the model is lowered without errors,
//! [`crate::assemble`] closes them at the reference configuration.
//!
//! Force elements become terms: potentials `V`, dissipation functions `D`, force laws
//! `f(x, ẋ)` acting on a measure `x(q, u, t)` (generalized force `−f ∂x/∂q`, potential `E(x)`),
//! friction `f = max(N, 0) tanh(ẋ / V)` on a measure (generalized force `−f ∂x/∂q`, no
//! potential, power `f ẋ ≥ 0`; [`FrictionTerm`]), and generalized forces.
//!
//! A table ([`crate::tables`], [`crate::pchip`]) is a function `T` of one quantity. As a spring's
//! law, `spring s ... table T`, its force is `T(δ)` and its potential the interpolant's exact
//! integral from the rest length, `V = ∫₀^δ T`; as a damper's law, `damper d ... table T`, its
//! force is `T(ẋ)` and its Rayleigh function `D = ∫₀^ẋ T`, so that `∂D/∂ẋ = T(ẋ)`. `T(x)` is
//! also an expression. `T` is the interpolant of the points ([`crate::pchip`]; a table of a rate
//! takes the mean of its one-sided slopes at a point at 0, [`crate::pchip::rate_knots`]) or,
//! with `fit K`, their monotone least-squares spline ([`crate::fit`]). Each table law is
//! recorded with its argument and measured range ([`TableUse`]) for the simulation's range
//! warnings, and a damper's term says what its linearization takes (`T'(0)` and why).

use crate::ast::{self, BinOp, Damping, Draw, ElementKind, Expr, ExprKind, Law, Measure, Pose};
use crate::diag::{Diagnostic, Result, Span};
use crate::diff::Differentiator;
use crate::fit::{self, FitError};
use crate::graph::{Env, Fun, Fun2, Graph, Id, Node};
use crate::loops::{self, Loops};
use crate::pchip::Part;
use crate::units::{self, Dim};
use crate::{pchip, tables};
use std::collections::HashMap;

/// A declared parameter, coordinate or input, values SI.
#[derive(Debug, Clone)]
pub struct Symbol {
    pub name: String,
    pub unit: String,
    pub dim: Dim,
    pub doc: String,
    pub default: f64,
    /// The declared range of a parameter, SI.
    pub range: Option<(f64, f64)>,
    /// A coordinate's `held` mark: where it is written.
    pub held: Option<Span>,
    pub span: Span,
}

/// What a parameter is, where its use fixes its sign: a body's mass or moment of inertia
/// (positive), a spring's or contact's stiffness or a damper's coefficient (not negative).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Mass,
    Inertia,
    Stiffness,
    Damping,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstraintKind {
    Free,
    Pin,
    Slider,
    Rolling,
    Explicit,
}

#[derive(Debug, Clone)]
pub struct Body {
    pub name: String,
    pub mass: Id,
    pub inertia: Id,
    pub centre: [Id; 2],
    pub angle: Id,
    pub points: Vec<(String, [Id; 2])>,
    pub kind: ConstraintKind,
    pub constraints: usize,
    pub description: String,
    pub own_coords: Vec<usize>,
    pub mass_text: String,
    pub inertia_text: String,
    /// Where the mass and the inertia are given.
    pub mass_span: Span,
    pub inertia_span: Span,
}

/// A force law on a measure `x`: generalized force `−f ∂x/∂q` (times `step(x)` when unilateral),
/// potential `energy`, dissipation `dissipation`.
#[derive(Debug, Clone)]
pub struct LawTerm {
    pub measure: Id,
    pub force: Id,
    pub energy: Id,
    pub dissipation: Id,
    pub unilateral: bool,
}

/// A friction element on a measure `x`: the force `f = max(N, 0) tanh(ẋ / V)` opposing `ẋ`
/// (generalized force `−f ∂x/∂q`, no potential) and its dissipated power `f ẋ ≥ 0`, recorded as
/// `dissipation = ½ f ẋ` so that, as for every other term, the power is twice the dissipation
/// function.
#[derive(Debug, Clone)]
pub struct FrictionTerm {
    pub measure: Id,
    pub force: Id,
    pub dissipation: Id,
}

#[derive(Debug, Clone)]
pub enum TermKind {
    Potential(Id),
    Dissipation(Id),
    Law(LawTerm),
    Friction(FrictionTerm),
    Generalized(usize, Id),
}

/// The creep rate of a friction element that names none, in SI units of its measure per second
/// (1 mm/s for a length, 0.001 rad/s for an angle).
pub const DEFAULT_CREEP: f64 = 1e-3;

#[derive(Debug, Clone)]
pub struct Term {
    pub element: String,
    pub formula: String,
    pub kind: TermKind,
}

#[derive(Debug, Clone)]
pub enum Drawing {
    /// Point indices.
    Line(Vec<usize>),
    Circle {
        centre: usize,
        radius_param: usize,
        body: usize,
    },
}

/// A table of the model: its knots are the graph's table of the same number.
#[derive(Debug, Clone)]
pub struct Table {
    pub name: String,
    /// Its description.
    pub doc: String,
    /// The absolute path of the file it was read from.
    pub file: Option<String>,
    /// The knots of a least-squares fit; `None` for the interpolant.
    pub fit: Option<usize>,
    /// A rate table's different slopes on either side of a point at 0, and the slope used.
    pub kink: Option<pchip::Kink>,
}

/// A table used as a spring's or a damper's law: its argument (the deflection or the rate) as
/// an expression, and the measured range that argument is watched against.
#[derive(Debug, Clone)]
pub struct TableUse {
    /// The table's name.
    pub table: String,
    /// The force element.
    pub element: String,
    /// `δ` of a spring, `ẋ` of a damper, SI.
    pub argument: Id,
    /// The first and last abscissae of the table (of its points, or of its fit's knots), SI.
    pub range: (f64, f64),
    /// The argument's SI unit.
    pub unit: String,
}

/// The model, resolved and checked, as expressions on one graph.
pub struct Model {
    pub name: String,
    pub description: String,
    pub params: Vec<Symbol>,
    pub coords: Vec<Symbol>,
    pub inputs: Vec<Symbol>,
    pub graph: Graph,
    pub diff: Differentiator,
    pub gravity: Option<Id>,
    pub gravity_text: String,
    pub bodies: Vec<Body>,
    pub terms: Vec<Term>,
    pub drawings: Vec<Drawing>,
    /// Names of the unilateral contacts.
    pub contacts: Vec<String>,
    /// The closed kinematic loops: constraint equations, their derivatives, and the assembled
    /// reference configuration.
    pub loops: Loops,
    /// What each parameter is, by index, where its use fixes its sign ([`Lowerer::mark`]).
    pub quantities: Vec<Option<Quantity>>,
    /// The tables, by graph table number.
    pub tables: Vec<Table>,
    /// The tables used as force laws, in element order.
    pub table_uses: Vec<TableUse>,
}

impl Model {
    /// Every point: the centre of each body, then its named points: (name, body index, position).
    pub fn points(&self) -> Vec<(String, usize, [Id; 2])> {
        let mut v = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            v.push((b.name.clone(), i, b.centre));
            for (n, p) in &b.points {
                v.push((format!("{}.{n}", b.name), i, *p));
            }
        }
        v
    }
}

/// `ẋ = Σ ∂x/∂q_j q̇_j + Σ ∂x/∂u_k u̇_k + ∂x/∂t`.
fn rate(g: &mut Graph, d: &mut Differentiator, x: Id, n: usize, m: usize) -> Id {
    let mut acc = Vec::new();
    for j in 0..n {
        let v = g.leaf(Node::Coord(j as u16));
        let dx = d.diff(g, x, v);
        let r = g.leaf(Node::Rate(j as u16));
        acc.push(g.mul(dx, r));
    }
    for k in 0..m {
        let v = g.leaf(Node::Input(k as u16));
        let dx = d.diff(g, x, v);
        let r = g.leaf(Node::InputRate(k as u16));
        acc.push(g.mul(dx, r));
    }
    let t = g.leaf(Node::Time);
    acc.push(d.diff(g, x, t));
    g.sum(acc)
}

/// A typed value. A dimension of `None` is a literal zero, which fits any dimension.
#[derive(Debug, Clone, Copy)]
enum Val {
    S(Id, Option<Dim>),
    V([Id; 2], Option<Dim>),
    Body(usize),
    /// An error was already reported for this value.
    Err,
}

#[derive(Debug, Clone, Copy)]
enum State<T> {
    Todo,
    InProgress,
    Done(T),
}

struct Lowerer<'a> {
    text: &'a str,
    file: &'a ast::File,
    /// The model file's directory, where tables are read from.
    dir: Option<&'a std::path::Path>,
    /// Each declared table's graph number and the dimensions of its argument and value;
    /// `None` where its declaration failed (and was reported).
    tables: Vec<Option<(u16, Dim, Dim)>>,
    /// The tables added to the graph.
    table_info: Vec<Table>,
    /// The tables used as force laws.
    table_uses: Vec<TableUse>,
    g: Graph,
    d: Differentiator,
    errors: Vec<Diagnostic>,
    params: Vec<Symbol>,
    coords: Vec<Symbol>,
    inputs: Vec<Symbol>,
    names: HashMap<String, Name>,
    lets: Vec<State<Val>>,
    /// Each body's centre and angle; `None` where its pose failed (and was reported).
    bodies: Vec<State<Option<BodyGeom>>>,
    /// Each body's points by name: the first of each name.
    point_index: Vec<HashMap<&'a str, usize>>,
    /// Active recursion of [`Lowerer::expr`], through expressions and the definitions they name.
    depth: usize,
    /// Whether that recursion was already reported too deep.
    too_deep: bool,
    /// Unknown names met so far, and where the first one beyond the reported ones is.
    unknown: usize,
    first_unreported: Option<Span>,
    /// `defl`, `defl_rate` inside force laws.
    locals: HashMap<&'static str, Val>,
    /// Declarations whose unit did not resolve: their uses are not checked again.
    bad_units: std::collections::HashSet<String>,
    /// What parameters are, from their uses ([`Lowerer::mark`]).
    quantities: HashMap<usize, Quantity>,
}

#[derive(Debug, Clone, Copy)]
enum Name {
    Param(usize),
    Coord(usize),
    Input(usize),
    Let(usize),
    Body(usize),
    Table(usize),
}

#[derive(Debug, Clone, Copy)]
struct BodyGeom {
    centre: [Id; 2],
    angle: Id,
}

/// Deepest recursion of lowering, through nested expressions and the definitions they name, so
/// that no model can overflow the stack of the compiler (rustc's, in a proc-macro). Definitions
/// are resolved in dependency order first, so only a cycle or an expression deeper than this
/// through several definitions reaches it.
pub const MAX_LOWER_DEPTH: usize = 2 * crate::syntax::MAX_DEPTH;

/// Unknown names reported one by one; beyond, one error counts the rest, and each costs no
/// search for a suggestion.
pub const MAX_UNKNOWN_NAMES: usize = 20;

/// Longest unknown name for which a similar defined name is searched.
const MAX_SUGGESTED_LEN: usize = 64;

/// Most coordinates of a model: its mass matrix has this squared entries, each derived
/// symbolically.
pub const MAX_COORDS: usize = 1000;

/// A let or a body, for ordering their resolution.
#[derive(Debug, Clone, Copy)]
enum Def {
    Let(usize),
    Body(usize),
}

/// The names an expression mentions, in source order, walked with an explicit stack.
fn names_in<'e>(exprs: &[&'e Expr], out: &mut Vec<&'e str>) {
    let mut stack: Vec<&Expr> = exprs.iter().rev().copied().collect();
    while let Some(e) = stack.pop() {
        match &e.kind {
            ExprKind::Name(n) => out.push(n),
            ExprKind::Number(_) => {}
            ExprKind::Neg(a) | ExprKind::WithUnit(a, _) => stack.push(a),
            ExprKind::Binary(_, a, b) | ExprKind::Vector(a, b) => {
                stack.push(b);
                stack.push(a);
            }
            ExprKind::Call(_, args) => stack.extend(args.iter().rev()),
            ExprKind::Member(base, _, args) => {
                if let Some(args) = args {
                    stack.extend(args.iter().rev());
                }
                stack.push(base);
            }
        }
    }
}

/// The expressions of a body's pose.
fn pose_exprs(b: &ast::Body) -> Vec<&Expr> {
    match &b.pose {
        Some((Pose::Free(x, y), _)) => vec![x, y],
        Some((Pose::Pin { local, target }, _)) => vec![local, target],
        Some((
            Pose::Slider {
                origin,
                direction,
                distance,
            },
            _,
        )) => vec![origin, direction, distance],
        Some((Pose::Rolling { radius, height }, _)) => vec![radius, height],
        Some((Pose::At(e), _)) => vec![e],
        None => Vec::new(),
    }
}

/// Edit distance between `a` and `b` if it is at most 2, computed in the band `|i − j| ≤ 2`.
fn distance_within_two(a: &[char], b: &[char]) -> Option<usize> {
    const K: usize = 2;
    if a.len().abs_diff(b.len()) > K {
        return None;
    }
    let far = usize::MAX / 2;
    let mut prev: Vec<usize> = (0..=b.len())
        .map(|j| if j <= K { j } else { far })
        .collect();
    let mut cur = vec![far; b.len() + 1];
    for i in 1..=a.len() {
        cur.fill(far);
        let (lo, hi) = (i.saturating_sub(K), (i + K).min(b.len()));
        if lo == 0 {
            cur[0] = i;
        }
        for j in lo.max(1)..=hi {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        if cur[lo..=hi].iter().all(|&d| d > K) {
            return None;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    Some(prev[b.len()]).filter(|&d| d <= K)
}

const BUILTINS: &[&str] = &[
    "pi",
    "time",
    "sin",
    "cos",
    "tan",
    "tanh",
    "sqrt",
    "exp",
    "ln",
    "atan2",
    "abs",
    "min",
    "max",
    "dot",
    "norm",
    "cross",
    "rot",
    "rate",
    "defl",
    "defl_rate",
];

fn dim_str(d: Option<Dim>) -> String {
    match d {
        Some(d) => d.to_string(),
        None => "0 (any unit)".into(),
    }
}

/// Resolves, checks and lowers a parsed model file.
pub fn lower(text: &str, file: &ast::File, dir: Option<&std::path::Path>) -> Result<Model> {
    let mut l = Lowerer {
        text,
        file,
        dir,
        tables: Vec::new(),
        table_info: Vec::new(),
        table_uses: Vec::new(),
        g: Graph::new(),
        d: Differentiator::new(),
        errors: Vec::new(),
        params: Vec::new(),
        coords: Vec::new(),
        inputs: Vec::new(),
        names: HashMap::new(),
        lets: vec![State::Todo; file.lets.len()],
        bodies: vec![State::Todo; file.bodies.len()],
        locals: HashMap::new(),
        bad_units: Default::default(),
        quantities: HashMap::new(),
        point_index: file
            .bodies
            .iter()
            .map(|b| {
                let mut m = HashMap::new();
                for (k, (n, _)) in b.points.iter().enumerate() {
                    m.entry(n.name.as_str()).or_insert(k);
                }
                m
            })
            .collect(),
        depth: 0,
        too_deep: false,
        unknown: 0,
        first_unreported: None,
    };
    l.declare();
    let mut model = l.build();
    if let Some(span) = l.first_unreported {
        let more = l.unknown - MAX_UNKNOWN_NAMES;
        l.err(span, format!("and {more} more unknown names"));
    }
    if l.errors.is_empty() {
        crate::assemble::assemble(&mut model, &mut l.errors);
    }
    if l.errors.is_empty() {
        Ok(model)
    } else {
        // A definition that is lowered at each of its uses (a body point named by a joint, a
        // spring and a damper) reports its error once.
        let mut seen = std::collections::HashSet::new();
        l.errors
            .retain(|e| seen.insert((e.span, e.message.clone())));
        l.errors.sort_by_key(|e| e.span.start);
        Err(l.errors)
    }
}

impl<'a> Lowerer<'a> {
    fn err(&mut self, span: Span, msg: impl Into<String>) {
        self.errors.push(Diagnostic::new(span, msg));
    }

    fn src(&self, span: Span) -> String {
        self.text
            .get(span.start..span.end)
            .unwrap_or("")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn define(&mut self, name: &ast::Ident, what: Name) {
        if BUILTINS.contains(&name.name.as_str()) {
            self.err(
                name.span,
                format!("`{}` is a built-in name and cannot be redefined", name.name),
            );
            return;
        }
        if self.names.contains_key(&name.name) {
            self.err(name.span, format!("`{}` is defined twice", name.name));
            return;
        }
        self.names.insert(name.name.clone(), what);
    }

    fn symbol(&mut self, q: &ast::Quantity, value: f64) -> Symbol {
        let (dim, factor) = match units::resolve(&q.unit) {
            Ok(r) => r,
            Err(e) => {
                self.errors.push(e);
                self.bad_units.insert(q.name.name.clone());
                (Dim::NONE, 1.0)
            }
        };
        let default = value * factor;
        if !default.is_finite() {
            let at = q.value.map_or(q.name.span, |v| v.1);
            self.errors.push(
                Diagnostic::new(
                    at,
                    format!(
                        "the default of `{}` is not finite: {value:e} {} is {default:e} in SI units",
                        q.name.name, q.unit.text
                    ),
                )
                .with_hint("give a value that a 64-bit float holds in SI units"),
            );
        }
        let range = q
            .range
            .and_then(|(lo, hi, at)| self.range(q, value, (lo, hi), at, factor));
        Symbol {
            name: q.name.name.clone(),
            unit: if q.unit.text.is_empty() {
                "1".into()
            } else {
                q.unit.text.clone()
            },
            dim,
            doc: q.doc.clone(),
            default,
            range,
            held: q.held,
            span: q.name.span,
        }
    }

    /// The declared range `[lo, hi]` of `q` in SI units, when it is one: finite, not empty, and
    /// holding the default `value` (all in the quantity's own unit).
    fn range(
        &mut self,
        q: &ast::Quantity,
        value: f64,
        (lo, hi): (f64, f64),
        at: Span,
        factor: f64,
    ) -> Option<(f64, f64)> {
        let unit = &q.unit.text;
        let name = &q.name.name;
        if lo >= hi {
            self.errors.push(
                Diagnostic::new(
                    at,
                    format!("the range of `{name}` is empty: {lo} is not below {hi}"),
                )
                .with_hint("write the lower bound first: `in [lo, hi]` with lo < hi"),
            );
            return None;
        }
        if !(lo..=hi).contains(&value) {
            let at = q.value.map_or(at, |v| v.1);
            self.errors.push(
                Diagnostic::new(
                    at,
                    format!(
                        "the default {value} {unit} of `{name}` lies outside its declared range [{lo}, {hi}] {unit}"
                    ),
                )
                .with_hint("change the default or widen the range"),
            );
            return None;
        }
        let si = (lo * factor, hi * factor);
        if !(si.0.is_finite() && si.1.is_finite()) {
            self.errors.push(
                Diagnostic::new(
                    at,
                    format!("the range of `{name}` is not finite in SI units"),
                )
                .with_hint("give bounds that a 64-bit float holds in SI units"),
            );
            return None;
        }
        Some(si)
    }

    fn declare(&mut self) {
        let file = self.file;
        for (i, q) in file.params.iter().enumerate() {
            self.define(&q.name, Name::Param(i));
            let v = q.value.map_or(0.0, |v| v.0);
            let s = self.symbol(q, v);
            self.params.push(s);
        }
        for (i, q) in file.coords.iter().enumerate() {
            self.define(&q.name, Name::Coord(i));
            let v = q.value.map_or(0.0, |v| v.0);
            let s = self.symbol(q, v);
            self.coords.push(s);
        }
        for (i, q) in file.inputs.iter().enumerate() {
            self.define(&q.name, Name::Input(i));
            let s = self.symbol(q, 0.0);
            self.inputs.push(s);
        }
        for (i, (n, _)) in file.lets.iter().enumerate() {
            self.define(n, Name::Let(i));
        }
        for (i, b) in file.bodies.iter().enumerate() {
            self.define(&b.name, Name::Body(i));
        }
        for (i, t) in file.tables.iter().enumerate() {
            self.define(&t.name, Name::Table(i));
            let table = self.table(t);
            self.tables.push(table);
        }
        for (kw, sp) in &file.repeated {
            self.err(*sp, format!("`{kw}` is given twice; a model has one"));
        }
        let index = u16::MAX as usize + 1;
        for (list, what, max) in [
            (&file.params, "parameters", index),
            (&file.coords, "coordinates", MAX_COORDS),
            (&file.inputs, "inputs", index),
        ] {
            if let Some(q) = list.get(max) {
                self.err(
                    q.name.span,
                    format!("too many {what}: a model has at most {max}"),
                );
            }
        }
    }

    /// A table's points, read and checked, as the graph's next table.
    fn table(&mut self, t: &ast::TableDecl) -> Option<(u16, Dim, Dim)> {
        let mut resolve = |u: &ast::Unit| match units::resolve(u) {
            Ok(r) => Some(r),
            Err(d) => {
                self.errors.push(d);
                None
            }
        };
        let (x, y) = (resolve(&t.x_unit), resolve(&t.y_unit));
        let ((dx, fx), (dy, fy)) = (x?, y?);
        if self.table_info.len() > u16::MAX as usize {
            self.err(t.name.span, "too many tables: a model has at most 65536");
            return None;
        }
        let points = match tables::points(t, self.dir, fx, fy) {
            Ok(p) => p,
            Err(d) => {
                self.errors.push(d);
                return None;
            }
        };
        // A table of a rate (m/s or rad/s) is a damper's law: a kink at v = 0 gets the mean slope.
        let rate = dx == Dim::LENGTH.div(Dim::TIME) || dx == Dim::NONE.div(Dim::TIME);
        let mut kink = None;
        let knots = match t.fit {
            None if rate => pchip::rate_knots(&points.points)
                .map(|(k, found)| {
                    kink = found;
                    k
                })
                .ok_or(FitError::Numerical),
            None => pchip::knots(&points.points).ok_or(FitError::Numerical),
            Some((k, _)) => fit::fit(&points.points, k),
        };
        let knots = match knots {
            Ok(k) => k,
            Err(e) => {
                let name = &t.name.name;
                let d = match (e, t.fit) {
                    (FitError::TooFewPoints { points, needed }, Some((k, at))) => Diagnostic::new(
                        at,
                        format!(
                            "table `{name}` has {points} points; a fit with {k} knots has {needed} free numbers and needs at least {needed} points"
                        ),
                    )
                    .with_hint("fit fewer knots, or interpolate the points (leave out `fit`)"),
                    (FitError::Undetermined, Some((k, at))) => Diagnostic::new(
                        at,
                        format!(
                            "the points of table `{name}` do not determine a fit with {k} knots: some of the {} intervals between the knots, equally spaced over the points' range, hold too few points",
                            k - 1
                        ),
                    )
                    .with_hint("fit fewer knots"),
                    _ => Diagnostic::new(
                        t.span,
                        format!(
                            "the numbers of table `{name}` are too large for its {}: a slope or its integral overflows",
                            if t.fit.is_some() { "fit" } else { "interpolant" }
                        ),
                    ),
                };
                self.errors.push(d);
                return None;
            }
        };
        let k = self.g.add_table(knots);
        self.table_info.push(Table {
            name: t.name.name.clone(),
            doc: t.doc.clone(),
            file: points.file.map(|f| f.display().to_string()),
            fit: t.fit.map(|f| f.0),
            kink,
        });
        Some((k, dx, dy))
    }

    /// Records the use of table number `k` as the law of `element`, its argument `x` of
    /// dimension `dim`.
    fn use_table(&mut self, k: u16, element: &str, x: Id, dim: Dim) {
        let knots = &self.g.tables()[k as usize];
        self.table_uses.push(TableUse {
            table: self.table_info[k as usize].name.clone(),
            element: element.to_string(),
            argument: x,
            range: (knots[0][0], knots[knots.len() - 1][0]),
            unit: dim.to_string(),
        });
    }

    /// What the linear analyses take for the damper table number `k` on a measure of dimension
    /// `dim`: its tangent at rest, `T'(0)`, and where that comes from.
    fn damper_linearization(&self, k: u16, dim: Dim) -> String {
        let info = &self.table_info[k as usize];
        let knots = &self.g.tables()[k as usize];
        let unit = Dim::ENERGY.div(dim).div(dim.div(Dim::TIME));
        let c = pchip::eval(knots, Part::Slope, 0.0);
        let head = format!("linear analyses: c = {}'(0) = {} {unit}", info.name, sig(c));
        let (lo, hi) = (knots[0][0], knots[knots.len() - 1][0]);
        let why = match (info.kink, info.fit) {
            (_, Some(n)) => format!("the slope of the {n}-knot fit"),
            (Some(kink), None) if kink.below * kink.above <= 0.0 => format!(
                "the slopes below and above v = 0 ({} and {}) differ in sign, so the tangent is 0",
                sig(kink.below),
                sig(kink.above)
            ),
            (Some(kink), None) => format!(
                "the mean of the slopes below and above v = 0 ({} and {}), their harmonic-balance equivalent{}",
                sig(kink.below),
                sig(kink.above),
                if kink.limited {
                    ", limited to 3 times the smaller to keep the law monotone"
                } else {
                    ""
                }
            ),
            (None, None) if lo > 0.0 || hi < 0.0 => {
                "v = 0 is outside the measured range: the slope of its straight extension"
                    .to_string()
            }
            (None, None) => "the interpolant's slope at v = 0".to_string(),
        };
        format!("{head}, {why}")
    }

    /// The declared table `t` of a law, with the dimensions its argument and value must have.
    fn table_law(&mut self, t: &ast::Ident, x: Dim, y: Dim, what: &str) -> Option<u16> {
        let Some(Name::Table(i)) = self.names.get(&t.name).copied() else {
            let mut d = Diagnostic::new(t.span, format!("unknown table `{}`", t.name));
            if self.names.contains_key(&t.name) {
                d = d.with_hint(format!("`{}` is not a table", t.name));
            } else if let Some(close) = self.closest(&t.name) {
                d = d.with_hint(format!("did you mean `{close}`?"));
            } else {
                d = d.with_hint("declare it: `table name [m] -> [N] { 0 0, 0.01 800 }`");
            }
            self.errors.push(d);
            return None;
        };
        let (k, dx, dy) = self.tables[i]?;
        if dx != x || dy != y {
            self.err(
                t.span,
                format!(
                    "unit mismatch: {what} needs a table from {x} to {y}, `{}` is from {dx} to {dy}",
                    t.name
                ),
            );
            return None;
        }
        Some(k)
    }

    fn build(&mut self) -> Model {
        let file = self.file;
        let (name, description) = match &file.model {
            Some((n, d)) => (n.name.clone(), d.clone()),
            None => {
                self.err(
                    Span::new(0, 0),
                    "the model has no name: start it with `model Name \"what it is\"`",
                );
                (String::new(), String::new())
            }
        };
        if file.coords.is_empty() {
            let at = file.model.as_ref().map_or(Span::new(0, 0), |m| m.0.span);
            self.errors.push(
                Diagnostic::new(
                    at,
                    "the model has no degrees of freedom: it declares no coordinate",
                )
                .with_hint(
                    "declare what moves, such as `coord x = 0 m`, and use it in a body's pose",
                ),
            );
        }
        for def in self.definition_order() {
            match def {
                Def::Let(i) => {
                    self.let_value(i);
                }
                Def::Body(i) => {
                    self.body_geom(i, file.bodies[i].name.span);
                }
            }
        }
        for i in 0..file.lets.len() {
            self.let_value(i);
        }
        let gravity = file.gravity.as_ref().and_then(|e| {
            let v = self.expr(e);
            self.scalar_of(v, Dim::ACCELERATION, e.span, "gravity")
        });
        let mut bodies = Vec::new();
        let mut seen_coords = vec![false; self.coords.len()];
        for i in 0..file.bodies.len() {
            if let Some(b) = self.body(i, &mut seen_coords) {
                bodies.push(b);
            }
        }
        if file.bodies.is_empty() {
            self.err(Span::new(0, 0), "the model has no bodies");
        }
        let mut terms = Vec::new();
        let mut contacts = Vec::new();
        let mut element_names: HashMap<String, Span> = HashMap::new();
        for el in &file.elements {
            if let Some(prev) = element_names.insert(el.name.name.clone(), el.name.span) {
                let _ = prev;
                self.err(
                    el.name.span,
                    format!("two force elements are named `{}`", el.name.name),
                );
            }
            if let Some(t) = self.element(el) {
                if matches!(&t.kind, TermKind::Law(l) if l.unilateral) {
                    contacts.push(t.element.clone());
                }
                terms.push(t);
            }
        }
        let drawings = self.drawings(&bodies);
        let (decls, phi) = self.loops(&element_names);
        let loops = Loops::new(&mut self.g, &mut self.d, decls, phi, self.coords.len());
        let n_params = self.params.len();
        Model {
            name,
            description,
            params: std::mem::take(&mut self.params),
            coords: std::mem::take(&mut self.coords),
            inputs: std::mem::take(&mut self.inputs),
            graph: std::mem::take(&mut self.g),
            diff: std::mem::take(&mut self.d),
            gravity,
            gravity_text: file
                .gravity
                .as_ref()
                .map_or(String::new(), |e| self.src(e.span)),
            bodies,
            terms,
            drawings,
            contacts,
            loops,
            quantities: (0..n_params)
                .map(|k| self.quantities.get(&k).copied())
                .collect(),
            tables: std::mem::take(&mut self.table_info),
            table_uses: std::mem::take(&mut self.table_uses),
        }
    }

    /// Records that `id`, if it is a parameter itself, is a quantity `q` (the first use wins).
    fn mark(&mut self, id: Id, q: Quantity) {
        if let Node::Param(k) = self.g.node(id) {
            self.quantities.entry(k as usize).or_insert(q);
        }
    }

    /// Records the coefficients of a force law `f` in `defl` (dimension `dim`) and `defl_rate`:
    /// a parameter it reads with the dimension of force per `defl^k` (`k` = 1..4) is a
    /// stiffness, one of force per `defl_rate` a damping coefficient, unless its own value in
    /// the file is negative (a softening term, whose sign the physics does not fix).
    fn mark_law(&mut self, f: Id, dim: Dim) {
        let force = Dim::ENERGY.div(dim);
        let mut seen = std::collections::HashSet::new();
        let mut stack = vec![f];
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            let node = self.g.node(n);
            if let Node::Param(k) = node {
                let Some(p) = self.params.get(k as usize) else {
                    continue;
                };
                let q = if (1..=4).any(|e| p.dim == force.div(dim.pow(e))) {
                    Some(Quantity::Stiffness)
                } else if p.dim == force.div(dim.div(Dim::TIME)) {
                    Some(Quantity::Damping)
                } else {
                    None
                };
                if let Some(q) = q.filter(|_| p.default >= 0.0) {
                    self.quantities.entry(k as usize).or_insert(q);
                }
            }
            stack.extend(node.args());
        }
    }

    // ---- values -----------------------------------------------------------------------------

    fn scalar_of(&mut self, v: Val, want: Dim, span: Span, what: &str) -> Option<Id> {
        match v {
            Val::S(id, d) => {
                if d.is_some_and(|d| d != want) {
                    self.err(
                        span,
                        format!(
                            "unit mismatch: {what} must be in {want}, this is in {}",
                            dim_str(d)
                        ),
                    );
                    return None;
                }
                Some(id)
            }
            Val::Err => None,
            _ => {
                self.err(span, format!("{what} must be a scalar in {want}"));
                None
            }
        }
    }

    fn vector_of(&mut self, v: Val, want: Dim, span: Span, what: &str) -> Option<[Id; 2]> {
        match v {
            Val::V(ids, d) => {
                if d.is_some_and(|d| d != want) {
                    self.err(
                        span,
                        format!(
                            "unit mismatch: {what} must be a vector in {want}, this is in {}",
                            dim_str(d)
                        ),
                    );
                    return None;
                }
                Some(ids)
            }
            Val::Err => None,
            _ => {
                self.err(span, format!("{what} must be a vector `[x, y]` in {want}"));
                None
            }
        }
    }

    fn scalar_any(&mut self, v: Val, span: Span, what: &str) -> Option<(Id, Option<Dim>)> {
        match v {
            Val::S(id, d) => Some((id, d)),
            Val::Err => None,
            _ => {
                self.err(span, format!("{what} must be a scalar"));
                None
            }
        }
    }

    /// The lets and bodies in an order that resolves each after the definitions it names: a
    /// depth-first post-order over the names in their expressions (a body's angle, pose and
    /// points), in the order that recursive resolution would visit them, walked with an explicit
    /// stack. A cycle of lets alone is reported here, at the let where resolution would meet it
    /// again. Definitions on a cycle through a body, and those that lead to one, are left out:
    /// recursive resolution reports those (and [`MAX_LOWER_DEPTH`] bounds it).
    fn definition_order(&mut self) -> Vec<Def> {
        let file = self.file;
        let (nl, nb) = (file.lets.len(), file.bodies.len());
        let node = |names: &HashMap<String, Name>, n: &str| match names.get(n) {
            Some(Name::Let(j)) => Some(*j),
            Some(Name::Body(j)) => Some(nl + *j),
            _ => None,
        };
        let mut deps: Vec<Vec<usize>> = Vec::with_capacity(nl + nb);
        let mut found = Vec::new();
        for (_, e) in &file.lets {
            found.clear();
            names_in(&[e], &mut found);
            deps.push(found.iter().filter_map(|n| node(&self.names, n)).collect());
        }
        for b in &file.bodies {
            let mut exprs: Vec<&Expr> = b.angle.iter().collect();
            exprs.extend(pose_exprs(b));
            exprs.extend(b.points.iter().map(|(_, e)| e));
            found.clear();
            names_in(&exprs, &mut found);
            deps.push(found.iter().filter_map(|n| node(&self.names, n)).collect());
        }
        // 0: not seen, 1: on the stack, 2: finished.
        let mut state = vec![0u8; nl + nb];
        let mut tainted = vec![false; nl + nb];
        // Where each node on the stack is, and how many bodies the stack holds up to there.
        let mut at = vec![0usize; nl + nb];
        let mut bodies_to: Vec<usize> = Vec::new();
        let mut order = Vec::new();
        for root in 0..nl + nb {
            if state[root] != 0 {
                continue;
            }
            let mut stack = vec![(root, 0usize)];
            state[root] = 1;
            at[root] = 0;
            bodies_to.clear();
            bodies_to.push(usize::from(root >= nl));
            while let Some(&(v, k)) = stack.last() {
                if let Some(&w) = deps[v].get(k) {
                    if let Some(top) = stack.last_mut() {
                        top.1 += 1;
                    }
                    match state[w] {
                        0 => {
                            state[w] = 1;
                            at[w] = stack.len();
                            let below = bodies_to.last().copied().unwrap_or(0);
                            bodies_to.push(below + usize::from(w >= nl));
                            stack.push((w, 0));
                        }
                        1 => {
                            let before = if at[w] == 0 { 0 } else { bodies_to[at[w] - 1] };
                            let lets_only = bodies_to[stack.len() - 1] == before;
                            if lets_only && matches!(self.lets[w], State::Todo) {
                                let n = &file.lets[w].0;
                                self.err(
                                    n.span,
                                    format!(
                                        "`{}` is defined in terms of itself (a cycle of definitions)",
                                        n.name
                                    ),
                                );
                                self.lets[w] = State::Done(Val::Err);
                            } else if !lets_only {
                                tainted[v] = true;
                            }
                        }
                        _ => tainted[v] |= tainted[w],
                    }
                    continue;
                }
                stack.pop();
                bodies_to.pop();
                state[v] = 2;
                if let Some(&(u, _)) = stack.last() {
                    tainted[u] |= tainted[v];
                }
                if !tainted[v] {
                    order.push(if v < nl {
                        Def::Let(v)
                    } else {
                        Def::Body(v - nl)
                    });
                }
            }
        }
        order
    }

    fn let_value(&mut self, i: usize) -> Val {
        match self.lets[i] {
            State::Done(v) => v,
            State::InProgress => {
                let (n, _) = &self.file.lets[i];
                let (sp, name) = (n.span, n.name.clone());
                self.err(
                    sp,
                    format!("`{name}` is defined in terms of itself (a cycle of definitions)"),
                );
                self.lets[i] = State::Done(Val::Err);
                Val::Err
            }
            State::Todo => {
                self.lets[i] = State::InProgress;
                let e = &self.file.lets[i].1;
                let v = self.expr(e);
                if let State::InProgress = self.lets[i] {
                    self.lets[i] = State::Done(v);
                }
                match self.lets[i] {
                    State::Done(v) => v,
                    _ => Val::Err,
                }
            }
        }
    }

    fn body_geom(&mut self, i: usize, at: Span) -> Option<BodyGeom> {
        match self.bodies[i] {
            State::Done(g) => g,
            State::InProgress => {
                let name = self.file.bodies[i].name.name.clone();
                self.err(
                    at,
                    format!("the pose of `{name}` depends on itself (a cycle of definitions)"),
                );
                None
            }
            State::Todo => {
                self.bodies[i] = State::InProgress;
                let g = self.pose(i);
                self.bodies[i] = State::Done(g);
                g
            }
        }
    }

    /// The centre and angle of body `i`.
    fn pose(&mut self, i: usize) -> Option<BodyGeom> {
        let b = &self.file.bodies[i];
        let Some(angle_e) = &b.angle else {
            self.err(
                b.name.span,
                format!(
                    "body `{}` has no `angle`: give its absolute angle, such as `angle th`",
                    b.name.name
                ),
            );
            return None;
        };
        let av = self.expr(angle_e);
        let angle = self.scalar_of(av, Dim::NONE, angle_e.span, "an angle")?;
        let Some((pose, pose_span)) = &b.pose else {
            self.err(
                b.name.span,
                format!(
                    "body `{}` has no `pose`: use free(x, y), pin(r, P), slider(O, e, s), rolling(r, y) or at [x, y]",
                    b.name.name
                ),
            );
            return None;
        };
        let _ = pose_span;
        let centre = match pose {
            Pose::Free(x, y) => {
                let (vx, vy) = (self.expr(x), self.expr(y));
                let cx = self.scalar_of(vx, Dim::LENGTH, x.span, "a position");
                let cy = self.scalar_of(vy, Dim::LENGTH, y.span, "a position");
                [cx?, cy?]
            }
            Pose::Pin { local, target } => {
                let (vl, vt) = (self.expr(local), self.expr(target));
                let r = self.vector_of(vl, Dim::LENGTH, local.span, "a body-axes point");
                let p = self.vector_of(vt, Dim::LENGTH, target.span, "a pin point");
                let (r, p) = (r?, p?);
                let rr = self.rotate(angle, r);
                [self.g.sub(p[0], rr[0]), self.g.sub(p[1], rr[1])]
            }
            Pose::Slider {
                origin,
                direction,
                distance,
            } => {
                let (vo, ve, vs) = (self.expr(origin), self.expr(direction), self.expr(distance));
                let o = self.vector_of(vo, Dim::LENGTH, origin.span, "the slider origin");
                let e = self.vector_of(ve, Dim::NONE, direction.span, "the slider direction");
                let s = self.scalar_of(vs, Dim::LENGTH, distance.span, "the slider distance");
                let (o, e, s) = (o?, e?, s?);
                let ex = self.g.mul(s, e[0]);
                let ey = self.g.mul(s, e[1]);
                [self.g.add(o[0], ex), self.g.add(o[1], ey)]
            }
            Pose::Rolling { radius, height } => {
                let (vr, vh) = (self.expr(radius), self.expr(height));
                let r = self.scalar_of(vr, Dim::LENGTH, radius.span, "the rolling radius");
                let h = self.scalar_of(vh, Dim::LENGTH, height.span, "the centre height");
                let (r, h) = (r?, h?);
                let x = self.g.mul(r, angle);
                [self.g.neg(x), h]
            }
            Pose::At(e) => {
                let v = self.expr(e);
                self.vector_of(v, Dim::LENGTH, e.span, "a position")?
            }
        };
        Some(BodyGeom { centre, angle })
    }

    fn rotate(&mut self, angle: Id, r: [Id; 2]) -> [Id; 2] {
        let c = self.g.call(Fun::Cos, angle);
        let s = self.g.call(Fun::Sin, angle);
        let (ac, bs) = (self.g.mul(r[0], c), self.g.mul(r[1], s));
        let (as_, bc) = (self.g.mul(r[0], s), self.g.mul(r[1], c));
        [self.g.sub(ac, bs), self.g.add(as_, bc)]
    }

    fn body(&mut self, i: usize, seen: &mut [bool]) -> Option<Body> {
        let b = &self.file.bodies[i];
        for (kw, sp) in &b.repeated {
            self.err(
                *sp,
                format!("`{kw}` is given twice in body `{}`", b.name.name),
            );
        }
        let geom = self.body_geom(i, b.name.span);
        let mass = match &b.mass {
            Some(e) => {
                let v = self.expr(e);
                let id = self.scalar_of(v, Dim::MASS, e.span, "a mass");
                if let Some(id) = id {
                    self.mark(id, Quantity::Mass);
                }
                id
            }
            None => {
                self.err(b.name.span, format!("body `{}` has no `mass`", b.name.name));
                None
            }
        };
        let inertia = match &b.inertia {
            Some(e) => {
                let v = self.expr(e);
                let id = self.scalar_of(v, Dim::INERTIA, e.span, "a moment of inertia");
                if let Some(id) = id {
                    self.mark(id, Quantity::Inertia);
                }
                id
            }
            None => {
                self.err(
                    b.name.span,
                    format!(
                        "body `{}` has no `inertia` (about its centre of mass, kg m^2)",
                        b.name.name
                    ),
                );
                None
            }
        };
        let geom = geom?;
        let mut points = Vec::new();
        let mut names: std::collections::HashSet<&str> = std::collections::HashSet::new();
        for (n, e) in &b.points {
            if names.contains(&n.name.as_str())
                || ["centre", "angle", "dir", "at"].contains(&n.name.as_str())
            {
                self.err(
                    n.span,
                    format!("body `{}` already has a member `{}`", b.name.name, n.name),
                );
                continue;
            }
            names.insert(&n.name);
            let v = self.expr(e);
            if let Some(r) = self.vector_of(v, Dim::LENGTH, e.span, "a body point") {
                let p = self.world_point(geom, r);
                points.push((n.name.clone(), p));
            }
        }
        for (id, e) in [(mass, &b.mass), (inertia, &b.inertia)] {
            if let (Some(id), Some(e)) = (id, e)
                && self.depends_on_state(id)
            {
                self.err(
                    e.span,
                    "masses and inertias may depend on parameters only, not on coordinates or inputs",
                );
            }
        }
        let deps = geom.centre.iter().chain([&geom.angle]).any(|&id| {
            self.g.depends_on(id, |n| {
                matches!(
                    n,
                    Node::Input(_) | Node::InputRate(_) | Node::Time | Node::Rate(_)
                )
            })
        });
        if deps {
            self.err(
                b.pose.as_ref().map_or(b.name.span, |p| p.1),
                "a pose may depend on coordinates and parameters only (no inputs, rates or time)",
            );
        }
        let mut own = Vec::new();
        for (j, s) in seen.iter_mut().enumerate() {
            let c = Node::Coord(j as u16);
            let uses = geom
                .centre
                .iter()
                .chain([&geom.angle])
                .any(|&id| self.g.depends_on(id, |n| n == c));
            if uses && !*s {
                *s = true;
                own.push(j);
            }
        }
        let kind = match &b.pose {
            Some((Pose::Free(..), _)) => ConstraintKind::Free,
            Some((Pose::Pin { .. }, _)) => ConstraintKind::Pin,
            Some((Pose::Slider { .. }, _)) => ConstraintKind::Slider,
            Some((Pose::Rolling { .. }, _)) => ConstraintKind::Rolling,
            _ => ConstraintKind::Explicit,
        };
        let constraints = 3usize.saturating_sub(own.len());
        let description = match (&b.pose, kind) {
            (Some((Pose::Pin { target, .. }, _)), _) => format!(
                "pinned at {}: its pin point follows that point (holonomic, scleronomic)",
                self.src(target.span)
            ),
            (
                Some((
                    Pose::Slider {
                        origin, direction, ..
                    },
                    _,
                )),
                _,
            ) => format!(
                "slides from {} along {} (holonomic, scleronomic)",
                self.src(origin.span),
                self.src(direction.span)
            ),
            (Some((Pose::Rolling { radius, .. }, _)), _) => format!(
                "rolls without slipping on flat ground, ẋ + ({}) θ̇ = 0: integrable to x = −({}) θ, so holonomic",
                self.src(radius.span),
                self.src(radius.span)
            ),
            (Some((Pose::Free(..), _)), _) if constraints == 0 => "free in the plane".to_string(),
            _ => "pose given by explicit expressions of the coordinates (holonomic)".to_string(),
        };
        Some(Body {
            name: b.name.name.clone(),
            mass: mass?,
            inertia: inertia?,
            centre: geom.centre,
            angle: geom.angle,
            points,
            kind,
            constraints,
            description,
            own_coords: own,
            mass_text: b.mass.as_ref().map_or(String::new(), |e| self.src(e.span)),
            inertia_text: b
                .inertia
                .as_ref()
                .map_or(String::new(), |e| self.src(e.span)),
            mass_span: b.mass.as_ref().map_or(b.name.span, |e| e.span),
            inertia_span: b.inertia.as_ref().map_or(b.name.span, |e| e.span),
        })
    }

    fn depends_on_state(&self, id: Id) -> bool {
        self.g.depends_on(id, |n| {
            matches!(
                n,
                Node::Coord(_) | Node::Rate(_) | Node::Input(_) | Node::InputRate(_) | Node::Time
            )
        })
    }

    fn world_point(&mut self, geom: BodyGeom, r: [Id; 2]) -> [Id; 2] {
        let rr = self.rotate(geom.angle, r);
        [
            self.g.add(geom.centre[0], rr[0]),
            self.g.add(geom.centre[1], rr[1]),
        ]
    }

    // ---- closed loops -------------------------------------------------------------------------

    /// The loop-closing statements and their rows `Φ`, in statement order. `elements` holds the
    /// force elements' names, which loops may not take.
    fn loops(&mut self, elements: &HashMap<String, Span>) -> (Vec<loops::Loop>, Vec<Id>) {
        let file = self.file;
        let mut out = Vec::new();
        let mut phi = Vec::new();
        let mut names: HashMap<&str, Span> = HashMap::new();
        for decl in &file.loops {
            let name = &decl.name;
            if elements.contains_key(&name.name) {
                self.err(
                    name.span,
                    format!("`{}` already names a force element", name.name),
                );
            } else if names.insert(&name.name, name.span).is_some() {
                self.err(
                    name.span,
                    format!("two joints or constraints are named `{}`", name.name),
                );
            }
            let Some((kind, rows, power, exprs)) = self.loop_rows(decl) else {
                continue;
            };
            let start = phi.len();
            if start + rows.len() > loops::MAX_EQUATIONS {
                self.err(
                    decl.span,
                    format!(
                        "too many constraint equations: a model has at most {}",
                        loops::MAX_EQUATIONS
                    ),
                );
                break;
            }
            phi.extend(rows);
            let bodies = self.loop_bodies(&exprs);
            out.push(loops::Loop {
                name: name.name.clone(),
                kind,
                span: decl.span,
                bodies,
                rows: start..phi.len(),
                length_power: power,
                texts: exprs.iter().map(|e| self.src(e.span)).collect(),
            });
        }
        (out, phi)
    }

    /// The rows of one loop statement, the power of the length they are in, and its
    /// expressions; `None` where an error was reported.
    fn loop_rows(
        &mut self,
        decl: &'a ast::LoopDecl,
    ) -> Option<(loops::Kind, Vec<Id>, i32, Vec<&'a Expr>)> {
        let name = &decl.name.name;
        let (kind, rows, power, exprs) = match &decl.kind {
            ast::LoopKind::Pin { p, q } => {
                let (vp, vq) = (self.expr(p), self.expr(q));
                let a = self.vector_of(vp, Dim::LENGTH, p.span, "a joint's point");
                let b = self.vector_of(vq, Dim::LENGTH, q.span, "a joint's point");
                let (a, b) = (a?, b?);
                self.scleronomic(name, &[(p, &a[..]), (q, &b[..])])?;
                if let (Some(i), Some(j)) = (self.point_body(p), self.point_body(q))
                    && i == j
                {
                    let body = &self.file.bodies[i].name.name;
                    self.errors.push(
                        Diagnostic::new(
                            q.span,
                            format!(
                                "both points of the pin `{name}` are on `{body}`: a pin joins two bodies"
                            ),
                        )
                        .with_hint("name a point of the other body, such as `seatstay.D`"),
                    );
                    return None;
                }
                let rows = vec![self.g.sub(a[0], b[0]), self.g.sub(a[1], b[1])];
                (loops::Kind::Pin, rows, 1, vec![p, q])
            }
            ast::LoopKind::Slider {
                p,
                origin,
                direction,
            } => {
                let (vp, vo, vd) = (self.expr(p), self.expr(origin), self.expr(direction));
                let a = self.vector_of(vp, Dim::LENGTH, p.span, "the sliding point");
                let o = self.vector_of(vo, Dim::LENGTH, origin.span, "a point of the line");
                let dir = match vd {
                    Val::V(v, Some(_)) if !v.iter().all(|&c| self.g.is_zero(c)) => Some(v),
                    Val::V(..) => {
                        self.err(direction.span, "the direction of a slider cannot be zero");
                        None
                    }
                    Val::Err => None,
                    _ => {
                        self.err(
                            direction.span,
                            "the direction of a slider must be a vector `[x, y]` (of any unit)",
                        );
                        None
                    }
                };
                let (a, o, dir) = (a?, o?, dir?);
                self.scleronomic(
                    name,
                    &[(p, &a[..]), (origin, &o[..]), (direction, &dir[..])],
                )?;
                let rel = [self.g.sub(a[0], o[0]), self.g.sub(a[1], o[1])];
                let len = self.norm(dir);
                let c1 = self.g.mul(dir[0], rel[1]);
                let c2 = self.g.mul(dir[1], rel[0]);
                let cross = self.g.sub(c1, c2);
                let row = self.g.div(cross, len);
                (
                    loops::Kind::Slider,
                    vec![row],
                    1,
                    vec![p, origin, direction],
                )
            }
            ast::LoopKind::Equation { lhs, rhs } => {
                let (vl, vr) = (self.expr(lhs), self.expr(rhs));
                let l = self.scalar_any(vl, lhs.span, "a side of a constraint");
                let r = self.scalar_any(vr, rhs.span, "a side of a constraint");
                let ((l, dl), (r, dr)) = (l?, r?);
                self.scleronomic(name, &[(lhs, &[l][..]), (rhs, &[r][..])])?;
                let dim = match unify(dl, dr) {
                    Ok(Some(d)) => d,
                    Ok(None) => {
                        self.err(decl.span, format!("the constraint `{name}` is `0 = 0`"));
                        return None;
                    }
                    Err(()) => {
                        self.err(
                            decl.span,
                            format!(
                                "unit mismatch: the sides of the constraint `{name}` are in {} and {}",
                                dim_str(dl),
                                dim_str(dr)
                            ),
                        );
                        return None;
                    }
                };
                let Dim([0, k, 0]) = dim else {
                    self.errors.push(
                        Diagnostic::new(
                            decl.span,
                            format!(
                                "the constraint `{name}` is in {dim}: a geometric constraint is a length, an angle or a power of a length"
                            ),
                        )
                        .with_hint("write it in positions and angles, such as `norm(a.P - b.Q) = 0.3 [m]`"),
                    );
                    return None;
                };
                (
                    loops::Kind::Constraint,
                    vec![self.g.sub(l, r)],
                    k,
                    vec![lhs, rhs],
                )
            }
        };
        let moves = rows
            .iter()
            .any(|&r| self.g.depends_on(r, |n| matches!(n, Node::Coord(_))));
        if !moves {
            self.errors.push(
                Diagnostic::new(
                    decl.span,
                    format!("`{name}` depends on no coordinate: it constrains nothing"),
                )
                .with_hint("a joint or constraint closes a loop between bodies that move"),
            );
            return None;
        }
        Some((kind, rows, power, exprs))
    }

    /// Reports the first expression of `name` whose value depends on time, an input or a
    /// rate: constraints are functions of the coordinates and parameters only.
    fn scleronomic(&mut self, name: &str, values: &[(&Expr, &[Id])]) -> Option<()> {
        for (e, ids) in values {
            let mut what = None;
            for &id in *ids {
                let inputs = &self.inputs;
                let found = if self.g.depends_on(id, |n| n == Node::Time) {
                    Some("`time`".to_string())
                } else if let Some(k) = (0..inputs.len()).find(|&k| {
                    self.g.depends_on(id, |n| {
                        n == Node::Input(k as u16) || n == Node::InputRate(k as u16)
                    })
                }) {
                    Some(format!("the input `{}`", inputs[k].name))
                } else if self.g.depends_on(id, |n| matches!(n, Node::Rate(_))) {
                    Some("a rate".to_string())
                } else {
                    None
                };
                what = what.or(found);
            }
            if let Some(what) = what {
                self.errors.push(
                    Diagnostic::new(
                        e.span,
                        format!(
                            "`{name}` depends on {what}: a joint or constraint must be scleronomic, a function of the coordinates and parameters only"
                        ),
                    )
                    .with_hint(
                        "a prescribed motion is written as a force element acting on the input,                          such as a stiff spring to the input's position; write the constraint                          without time and inputs",
                    ),
                );
                return None;
            }
        }
        Some(())
    }

    /// The body whose member `e` is, when it is written `body.member`.
    fn point_body(&self, e: &Expr) -> Option<usize> {
        let ExprKind::Member(base, _, _) = &e.kind else {
            return None;
        };
        match &base.kind {
            ExprKind::Name(n) => match self.names.get(n) {
                Some(Name::Body(i)) => Some(*i),
                _ => None,
            },
            _ => None,
        }
    }

    /// The bodies a loop closes: following each body its expressions name back through the
    /// bodies its pose names, the bodies on one path but not on all, and the last body that all
    /// share, or `ground` when they share none (in declaration order, `ground` last).
    fn loop_bodies(&self, exprs: &[&Expr]) -> Vec<String> {
        let nb = self.file.bodies.len();
        let ancestry = |i: usize| {
            let mut seen = vec![false; nb];
            let mut todo = vec![i];
            while let Some(b) = todo.pop() {
                if std::mem::replace(&mut seen[b], true) {
                    continue;
                }
                todo.extend(self.bodies_named(&pose_exprs(&self.file.bodies[b])));
            }
            seen
        };
        let named = self.bodies_named(exprs);
        let paths: Vec<Vec<bool>> = named.iter().map(|&i| ancestry(i)).collect();
        let on = |b: usize| paths.iter().filter(|p| p[b]).count();
        let all = named.len().max(2);
        let shared: Vec<usize> = (0..nb).filter(|&b| on(b) == all).collect();
        // The shared bodies that no other shared body hangs from.
        let hangs: Vec<Vec<bool>> = shared.iter().map(|&d| ancestry(d)).collect();
        let last_shared = shared.iter().copied().filter(|&c| {
            !shared
                .iter()
                .zip(&hangs)
                .any(|(&d, from)| d != c && from[c])
        });
        let mut out: Vec<usize> = (0..nb).filter(|&b| (1..all).contains(&on(b))).collect();
        out.extend(last_shared);
        out.sort_unstable();
        let mut names: Vec<String> = out
            .into_iter()
            .map(|b| self.file.bodies[b].name.name.clone())
            .collect();
        if shared.is_empty() {
            names.push("ground".into());
        }
        names
    }

    /// The indices of the bodies that expressions name, directly or through lets, in order of
    /// appearance.
    fn bodies_named(&self, exprs: &[&Expr]) -> Vec<usize> {
        let mut out: Vec<usize> = Vec::new();
        let mut seen_lets = vec![false; self.file.lets.len()];
        let mut todo: Vec<&Expr> = exprs.iter().rev().copied().collect();
        let mut found = Vec::new();
        while let Some(e) = todo.pop() {
            found.clear();
            names_in(&[e], &mut found);
            for n in &found {
                match self.names.get(*n) {
                    Some(Name::Body(i)) if !out.contains(i) => out.push(*i),
                    Some(Name::Let(i)) if !std::mem::replace(&mut seen_lets[*i], true) => {
                        todo.push(&self.file.lets[*i].1);
                    }
                    _ => {}
                }
            }
        }
        out
    }

    // ---- force elements ---------------------------------------------------------------------

    /// The measure of a spring or damper and its source text.
    fn measure(&mut self, m: &Measure) -> Option<(Id, Dim, String)> {
        match m {
            Measure::Between(a, b) => {
                let (va, vb) = (self.expr(a), self.expr(b));
                let pa = self.vector_of(va, Dim::LENGTH, a.span, "a point");
                let pb = self.vector_of(vb, Dim::LENGTH, b.span, "a point");
                let (pa, pb) = (pa?, pb?);
                let dx = self.g.sub(pa[0], pb[0]);
                let dy = self.g.sub(pa[1], pb[1]);
                let len = self.norm([dx, dy]);
                let text = format!("|{} − {}|", self.src(a.span), self.src(b.span));
                Some((len, Dim::LENGTH, text))
            }
            Measure::On(e) => {
                let v = self.expr(e);
                let (id, d) = self.scalar_any(v, e.span, "the measure of a spring or damper")?;
                Some((
                    id,
                    d.unwrap_or(Dim::NONE),
                    format!("({})", self.src(e.span)),
                ))
            }
        }
    }

    fn norm(&mut self, v: [Id; 2]) -> Id {
        let a = self.g.powi(v[0], 2);
        let b = self.g.powi(v[1], 2);
        let s = self.g.add(a, b);
        self.g.call(Fun::Sqrt, s)
    }

    fn check(&mut self, e: &Expr, want: Dim, what: &str) -> Option<Id> {
        let v = self.expr(e);
        self.scalar_of(v, want, e.span, what)
    }

    fn element(&mut self, el: &ast::Element) -> Option<Term> {
        let name = el.name.name.clone();
        let (formula, kind) = match &el.kind {
            ElementKind::Spring { measure, law, rest } => {
                let (x, dim, text) = self.measure(measure)?;
                let rest_id = match rest {
                    Some(r) => self.check(r, dim, "the rest value")?,
                    None => self.g.num(0.0),
                };
                let defl = self.g.sub(x, rest_id);
                let rest_text = rest
                    .as_ref()
                    .map_or(String::new(), |r| format!(" − {}", self.src(r.span)));
                match law {
                    Law::Linear(k) => {
                        let k_id = self.check(k, Dim::ENERGY.div(dim.pow(2)), "the stiffness")?;
                        self.mark(k_id, Quantity::Stiffness);
                        let force = self.g.mul(k_id, defl);
                        let half = self.g.num(0.5);
                        let sq = self.g.powi(defl, 2);
                        let e1 = self.g.mul(k_id, sq);
                        let energy = self.g.mul(half, e1);
                        let zero = self.g.num(0.0);
                        (
                            format!("V = ½ {} ({text}{rest_text})²", self.src(k.span)),
                            TermKind::Law(LawTerm {
                                measure: x,
                                force,
                                energy,
                                dissipation: zero,
                                unilateral: false,
                            }),
                        )
                    }
                    Law::Table(t) => {
                        let k = self.table_law(t, dim, Dim::ENERGY.div(dim), "a spring")?;
                        self.use_table(k, &name, defl, dim);
                        let force = self.g.table(k, Part::Value, defl);
                        let at = self.g.table(k, Part::Integral, defl);
                        let zero = self.g.num(0.0);
                        let at_rest = self.g.table(k, Part::Integral, zero);
                        let energy = self.g.sub(at, at_rest);
                        (
                            format!(
                                "V = ∫₀^δ {} with δ = {text}{rest_text}; force {}(δ)",
                                t.name, t.name
                            ),
                            TermKind::Law(LawTerm {
                                measure: x,
                                force,
                                energy,
                                dissipation: zero,
                                unilateral: false,
                            }),
                        )
                    }
                    Law::Nonlinear { force, energy } => {
                        let (f, en) = self.law(defl, None, dim, force, energy)?;
                        let zero = self.g.num(0.0);
                        (
                            format!(
                                "V = {} with defl = {text}{rest_text}; force {}",
                                self.src(energy.span),
                                self.src(force.span)
                            ),
                            TermKind::Law(LawTerm {
                                measure: x,
                                force: f,
                                energy: en,
                                dissipation: zero,
                                unilateral: false,
                            }),
                        )
                    }
                }
            }
            ElementKind::Torsion { a, b, k, rest } => {
                let ga = self.body_ref(a)?;
                let gb = self.body_ref(b)?;
                let rel = self.g.sub(gb.angle, ga.angle);
                let rest_id = match rest {
                    Some(r) => self.check(r, Dim::NONE, "the rest angle")?,
                    None => self.g.num(0.0),
                };
                let defl = self.g.sub(rel, rest_id);
                let k_id = self.check(k, Dim::ENERGY, "a torsion stiffness (N m/rad)")?;
                self.mark(k_id, Quantity::Stiffness);
                let force = self.g.mul(k_id, defl);
                let sq = self.g.powi(defl, 2);
                let half = self.g.num(0.5);
                let e1 = self.g.mul(k_id, sq);
                let energy = self.g.mul(half, e1);
                let zero = self.g.num(0.0);
                (
                    format!(
                        "V = ½ {} (θ_{} − θ_{}{})²",
                        self.src(k.span),
                        b.name,
                        a.name,
                        rest.as_ref()
                            .map_or(String::new(), |r| format!(" − {}", self.src(r.span)))
                    ),
                    TermKind::Law(LawTerm {
                        measure: rel,
                        force,
                        energy,
                        dissipation: zero,
                        unilateral: false,
                    }),
                )
            }
            ElementKind::Damper {
                measure,
                law: Damping::Table(t),
            } => {
                let (x, dim, text) = self.measure(measure)?;
                let k = self.table_law(t, dim.div(Dim::TIME), Dim::ENERGY.div(dim), "a damper")?;
                let xd = rate(
                    &mut self.g,
                    &mut self.d,
                    x,
                    self.coords.len(),
                    self.inputs.len(),
                );
                self.use_table(k, &name, xd, dim.div(Dim::TIME));
                let at = self.g.table(k, Part::Integral, xd);
                let zero = self.g.num(0.0);
                let at_rest = self.g.table(k, Part::Integral, zero);
                let d = self.g.sub(at, at_rest);
                let linear = self.damper_linearization(k, dim);
                (
                    format!(
                        "D = ∫₀^v {} with v = d/dt {text}; force {}(v); {linear}",
                        t.name, t.name
                    ),
                    TermKind::Dissipation(d),
                )
            }
            ElementKind::Damper {
                measure,
                law: Damping::Linear(c),
            } => {
                let (x, dim, text) = self.measure(measure)?;
                let c_id = self.check(
                    c,
                    Dim::POWER.div(dim.div(Dim::TIME).pow(2)),
                    "the damping coefficient",
                )?;
                self.mark(c_id, Quantity::Damping);
                let xd = rate(
                    &mut self.g,
                    &mut self.d,
                    x,
                    self.coords.len(),
                    self.inputs.len(),
                );
                let sq = self.g.powi(xd, 2);
                let half = self.g.num(0.5);
                let e1 = self.g.mul(c_id, sq);
                let d = self.g.mul(half, e1);
                (
                    format!("D = ½ {} (d/dt {text})²", self.src(c.span)),
                    TermKind::Dissipation(d),
                )
            }
            ElementKind::Friction {
                measure,
                force,
                creep,
            } => {
                let (x, dim, text) = self.measure(measure)?;
                let (f, diss, formula) = self.friction(x, dim, &text, force, creep.as_ref())?;
                (
                    formula,
                    TermKind::Friction(FrictionTerm {
                        measure: x,
                        force: f,
                        dissipation: diss,
                    }),
                )
            }
            ElementKind::Ring { a, b, k, ra, rb } => {
                let ga = self.body_ref(a)?;
                let gb = self.body_ref(b)?;
                let k_id = self.check(k, Dim([1, 0, -2]), "the ring stiffness (N/m per radian)")?;
                self.mark(k_id, Quantity::Stiffness);
                let ra_id = self.check(ra, Dim::LENGTH, "a ring radius")?;
                let rb_id = self.check(rb, Dim::LENGTH, "a ring radius")?;
                // V = π k (|cb − ca|² + ra² + rb² − 2 ra rb cos(θb − θa))
                let dx = self.g.sub(gb.centre[0], ga.centre[0]);
                let dy = self.g.sub(gb.centre[1], ga.centre[1]);
                let dx2 = self.g.powi(dx, 2);
                let dy2 = self.g.powi(dy, 2);
                let ra2 = self.g.powi(ra_id, 2);
                let rb2 = self.g.powi(rb_id, 2);
                let rel = self.g.sub(gb.angle, ga.angle);
                let cos = self.g.call(Fun::Cos, rel);
                let two = self.g.num(2.0);
                let rr = self.g.mul(ra_id, rb_id);
                let t = self.g.mul(two, rr);
                let t = self.g.mul(t, cos);
                let s = self.g.sum([dx2, dy2, ra2, rb2]);
                let s = self.g.sub(s, t);
                let pi = self.g.num(std::f64::consts::PI);
                let pk = self.g.mul(pi, k_id);
                let v = self.g.mul(pk, s);
                (
                    format!(
                        "V = π {k} (|c_{b} − c_{a}|² + ({ra})² + ({rb})² − 2 ({ra}) ({rb}) cos(θ_{b} − θ_{a}))",
                        k = self.src(k.span),
                        a = a.name,
                        b = b.name,
                        ra = self.src(ra.span),
                        rb = self.src(rb.span)
                    ),
                    TermKind::Potential(v),
                )
            }
            ElementKind::Contact {
                deflection,
                force,
                energy,
            } => {
                let dv = self.expr(deflection);
                let (x, dim) = self.scalar_any(dv, deflection.span, "a contact deflection")?;
                let dim = dim.unwrap_or(Dim::LENGTH);
                let xd = rate(
                    &mut self.g,
                    &mut self.d,
                    x,
                    self.coords.len(),
                    self.inputs.len(),
                );
                let (f, en) = self.law(x, Some(xd), dim, force, energy)?;
                // D = ½ (f(x, ẋ) − f(x, 0)) ẋ: exactly ½ c ẋ² for a linear damper.
                let zero = self.g.num(0.0);
                let f0 = self.g.substitute(f, &[(xd, zero)]);
                let fd = self.g.sub(f, f0);
                let p = self.g.mul(fd, xd);
                let half = self.g.num(0.5);
                let diss = self.g.mul(half, p);
                (
                    format!(
                        "defl = {}; force {} while defl > 0; V = {}",
                        self.src(deflection.span),
                        self.src(force.span),
                        self.src(energy.span)
                    ),
                    TermKind::Law(LawTerm {
                        measure: x,
                        force: f,
                        energy: en,
                        dissipation: diss,
                        unilateral: true,
                    }),
                )
            }
            ElementKind::Potential(e) => {
                let v = self.check(e, Dim::ENERGY, "a potential energy")?;
                (format!("V = {}", self.src(e.span)), TermKind::Potential(v))
            }
            ElementKind::Dissipation(e) => {
                let v = self.check(e, Dim::POWER, "a dissipation function")?;
                (
                    format!("D = {}", self.src(e.span)),
                    TermKind::Dissipation(v),
                )
            }
            ElementKind::Generalized { coord, force } => {
                let Some(Name::Coord(j)) = self.names.get(&coord.name).copied() else {
                    self.err(coord.span, format!("`{}` is not a coordinate", coord.name));
                    return None;
                };
                let want = Dim::ENERGY.div(self.coords[j].dim);
                let f = self.check(force, want, "this generalized force")?;
                (
                    format!("Q_{} += {}", coord.name, self.src(force.span)),
                    TermKind::Generalized(j, f),
                )
            }
        };
        Some(Term {
            element: name,
            formula,
            kind,
        })
    }

    /// A friction element's force `max(N, 0) tanh(ẋ / V)` on the measure `x` (its dimension
    /// `dim`, its text `text`), its dissipation function `½ f ẋ` and its formula. The magnitude
    /// `N` is a force (a torque for an angle) of parameters and coordinates; one that reads no
    /// coordinate, input or time must not be negative at the default parameters. The creep rate
    /// `V` is a rate of the measure of parameters and numbers only, positive at the defaults;
    /// [`DEFAULT_CREEP`] where none is written.
    fn friction(
        &mut self,
        x: Id,
        dim: Dim,
        text: &str,
        force: &Expr,
        creep: Option<&Expr>,
    ) -> Option<(Id, Id, String)> {
        let n = self.check(force, Dim::ENERGY.div(dim), "a friction force's magnitude");
        let rate_dim = dim.div(Dim::TIME);
        let v = match creep {
            Some(c) => self.check(c, rate_dim, "a friction element's creep rate"),
            None => Some(self.g.num(DEFAULT_CREEP)),
        };
        let (n, v) = (n?, v?);
        let params: Vec<f64> = self.params.iter().map(|p| p.default).collect();
        let env = Env {
            params,
            ..Env::default()
        };
        if !self.depends_on_state(n) {
            let value = self.g.eval(&[n], &env)[0];
            if value.is_nan() || value < 0.0 {
                self.errors.push(
                    Diagnostic::new(
                        force.span,
                        format!(
                            "a friction force's magnitude must not be negative; this one is {value:e} (SI) at the default parameters"
                        ),
                    )
                    .with_hint("write the magnitude N ≥ 0 of the force: its direction is always against the motion"),
                );
                return None;
            }
        }
        if let Some(c) = creep {
            if self.depends_on_state(v) {
                self.errors.push(
                    Diagnostic::new(
                        c.span,
                        "a friction element's creep rate must be a constant: parameters and numbers only",
                    )
                    .with_hint("write the rate below which the friction grows from zero, such as `creep 1 [mm/s]`"),
                );
                return None;
            }
            let value = self.g.eval(&[v], &env)[0];
            if value.is_nan() || value <= 0.0 {
                self.errors.push(
                    Diagnostic::new(
                        c.span,
                        format!(
                            "a friction element's creep rate must be positive; this one is {value:e} (SI) at the default parameters"
                        ),
                    )
                    .with_hint("write the small rate below which the friction grows from zero, such as `creep 1 [mm/s]`"),
                );
                return None;
            }
        }
        let xd = rate(
            &mut self.g,
            &mut self.d,
            x,
            self.coords.len(),
            self.inputs.len(),
        );
        let zero = self.g.num(0.0);
        let magnitude = self.g.call2(Fun2::Max, n, zero);
        let z = self.g.div(xd, v);
        let sign = self.g.call(Fun::Tanh, z);
        let f = self.g.mul(magnitude, sign);
        let p = self.g.mul(f, xd);
        let half = self.g.num(0.5);
        let diss = self.g.mul(half, p);
        let creep_text = creep.map_or_else(
            || format!("{DEFAULT_CREEP} (SI, the default)"),
            |c| self.src(c.span),
        );
        let formula = format!(
            "friction F = max(N, 0) tanh(v / V) against v = d/dt {text}, N = {}, V = {creep_text}; power F v = 2 D; left out of the linear analyses",
            self.src(force.span)
        );
        Some((f, diss, formula))
    }

    /// A force law and its energy, with `defl` bound to `defl_id` and `defl_rate` to `rate_id`.
    ///
    /// Both are lowered over placeholders first, so that the energy can be checked to be the
    /// integral of the static force, `dE/d(defl) = f(defl, 0)`, at the default parameters.
    fn law(
        &mut self,
        defl_id: Id,
        rate_id: Option<Id>,
        dim: Dim,
        force: &Expr,
        energy: &Expr,
    ) -> Option<(Id, Id)> {
        let x = self.g.leaf(Node::Local(0));
        let xd = self.g.leaf(Node::Local(1));
        self.locals.insert("defl", Val::S(x, Some(dim)));
        if rate_id.is_some() {
            self.locals
                .insert("defl_rate", Val::S(xd, Some(dim.div(Dim::TIME))));
        }
        let f = self.check(force, Dim::ENERGY.div(dim), "a force law");
        self.locals.remove("defl_rate");
        let e = self.check(energy, Dim::ENERGY, "the energy of a force law");
        self.locals.clear();
        let (f, e) = (f?, e?);
        self.mark_law(f, dim);
        let de = self.d.diff(&mut self.g, e, x);
        let zero = self.g.num(0.0);
        let f0 = self.g.substitute(f, &[(xd, zero)]);
        let params: Vec<f64> = self.params.iter().map(|p| p.default).collect();
        for sample in [1e-3, 1e-2, 0.1, -0.05] {
            let env = Env {
                params: params.clone(),
                locals: vec![sample, 0.0],
                ..Env::default()
            };
            let v = self.g.eval(&[de, f0], &env);
            if (v[0] - v[1]).abs() > 1e-8 * (v[0].abs() + v[1].abs()) + 1e-300 {
                self.errors.push(
                    Diagnostic::new(
                        energy.span,
                        format!(
                            "this energy does not belong to the force law: at defl = {sample} its derivative is {:.6e} but the static force is {:.6e}",
                            v[0], v[1]
                        ),
                    )
                    .with_hint("the energy must be the integral of the force at zero rate, so that dE/d(defl) = force"),
                );
                return None;
            }
        }
        let rate_id = rate_id.unwrap_or(zero);
        let f = self.g.substitute(f, &[(x, defl_id), (xd, rate_id)]);
        let e = self.g.substitute(e, &[(x, defl_id)]);
        Some((f, e))
    }

    fn body_ref(&mut self, n: &ast::Ident) -> Option<BodyGeom> {
        match self.names.get(&n.name).copied() {
            Some(Name::Body(i)) => self.body_geom(i, n.span),
            _ => {
                self.err(n.span, format!("`{}` is not a body", n.name));
                None
            }
        }
    }

    fn drawings(&mut self, bodies: &[Body]) -> Vec<Drawing> {
        let mut points = Vec::new();
        for b in bodies {
            points.push(b.name.clone());
            for (n, _) in &b.points {
                points.push(format!("{}.{n}", b.name));
            }
        }
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            index.entry(p.as_str()).or_insert(i);
        }
        let body_index: HashMap<&str, usize> = bodies
            .iter()
            .enumerate()
            .rev()
            .map(|(i, b)| (b.name.as_str(), i))
            .collect();
        let mut out = Vec::new();
        for (d, _) in &self.file.draws {
            match d {
                Draw::Line(es) => {
                    let mut idx = Vec::new();
                    for e in es {
                        let name = self.src(e.span);
                        match index.get(name.as_str()).copied() {
                            Some(i) => idx.push(i),
                            None => self.err(
                                e.span,
                                format!("`{name}` is not a body or a named body point; a drawn line joins those"),
                            ),
                        }
                    }
                    out.push(Drawing::Line(idx));
                }
                Draw::Circle { body, radius } => {
                    let b = body_index.get(body.name.as_str()).copied();
                    let r = self.params.iter().position(|p| p.name == radius.name);
                    match (b, r) {
                        (Some(b), Some(r)) => {
                            let centre = index.get(body.name.as_str()).copied().unwrap_or_default();
                            if self.params[r].dim != Dim::LENGTH {
                                self.err(
                                    radius.span,
                                    "a circle's radius must be a length parameter",
                                );
                            }
                            out.push(Drawing::Circle {
                                centre,
                                radius_param: r,
                                body: b,
                            });
                        }
                        (None, _) => self.err(body.span, format!("`{}` is not a body", body.name)),
                        (_, None) => {
                            self.err(radius.span, format!("`{}` is not a parameter", radius.name))
                        }
                    }
                }
            }
        }
        out
    }

    // ---- expressions ------------------------------------------------------------------------

    fn expr(&mut self, e: &Expr) -> Val {
        if self.depth >= MAX_LOWER_DEPTH {
            if !std::mem::replace(&mut self.too_deep, true) {
                self.errors.push(
                    Diagnostic::new(
                        e.span,
                        format!(
                            "expression nested deeper than {MAX_LOWER_DEPTH} levels through the definitions it names"
                        ),
                    )
                    .with_hint("a definition that names itself through others, or a chain of deep expressions: split or reorder them"),
                );
            }
            return Val::Err;
        }
        self.depth += 1;
        let v = self.expr_at_depth(e);
        self.depth -= 1;
        v
    }

    fn expr_at_depth(&mut self, e: &Expr) -> Val {
        match &e.kind {
            ExprKind::Number(v) => {
                let id = self.g.num(*v);
                Val::S(id, if *v == 0.0 { None } else { Some(Dim::NONE) })
            }
            ExprKind::Name(n) => self.name(n, e.span),
            ExprKind::Neg(a) => match self.expr(a) {
                Val::S(id, d) => Val::S(self.g.neg(id), d),
                Val::V([x, y], d) => Val::V([self.g.neg(x), self.g.neg(y)], d),
                Val::Body(_) => {
                    self.err(e.span, "a body is not a number");
                    Val::Err
                }
                Val::Err => Val::Err,
            },
            ExprKind::Binary(op, a, b) => {
                let va = self.expr(a);
                let vb = self.expr(b);
                self.binary(*op, va, vb, a, b, e.span)
            }
            ExprKind::Vector(a, b) => {
                let (va, vb) = (self.expr(a), self.expr(b));
                match (va, vb) {
                    (Val::S(x, dx), Val::S(y, dy)) => match unify(dx, dy) {
                        Ok(d) => Val::V([x, y], d),
                        Err(()) => {
                            self.err(
                                e.span,
                                format!(
                                    "unit mismatch: the components of a vector must agree, here {} and {}",
                                    dim_str(dx),
                                    dim_str(dy)
                                ),
                            );
                            Val::Err
                        }
                    },
                    (Val::Err, _) | (_, Val::Err) => Val::Err,
                    _ => {
                        self.err(e.span, "the components of a vector must be scalars");
                        Val::Err
                    }
                }
            }
            ExprKind::Call(f, args) => self.call(f, args, e.span),
            ExprKind::Member(base, m, args) => self.member(base, m, args.as_deref(), e.span),
            ExprKind::WithUnit(inner, unit) => {
                let v = self.expr(inner);
                let (dim, factor) = match units::resolve(unit) {
                    Ok(r) => r,
                    Err(d) => {
                        self.errors.push(d);
                        return Val::Err;
                    }
                };
                let f = self.g.num(factor);
                let dimensionless = |d: Option<Dim>| d.is_none_or(|d| d == Dim::NONE);
                match v {
                    Val::S(x, d) if dimensionless(d) => Val::S(self.g.mul(x, f), Some(dim)),
                    Val::V([x, y], d) if dimensionless(d) => {
                        Val::V([self.g.mul(x, f), self.g.mul(y, f)], Some(dim))
                    }
                    Val::Err => Val::Err,
                    _ => {
                        self.err(
                            e.span,
                            "a unit can be given to a dimensionless number or vector only",
                        );
                        Val::Err
                    }
                }
            }
        }
    }

    fn name(&mut self, n: &str, span: Span) -> Val {
        if let Some(v) = self.locals.get(n) {
            return *v;
        }
        if self.bad_units.contains(n) {
            return Val::Err;
        }
        match n {
            "pi" => return Val::S(self.g.num(std::f64::consts::PI), Some(Dim::NONE)),
            "time" => return Val::S(self.g.leaf(Node::Time), Some(Dim::TIME)),
            _ => {}
        }
        match self.names.get(n).copied() {
            Some(Name::Param(i)) => {
                Val::S(self.g.leaf(Node::Param(i as u16)), Some(self.params[i].dim))
            }
            Some(Name::Coord(i)) => {
                Val::S(self.g.leaf(Node::Coord(i as u16)), Some(self.coords[i].dim))
            }
            Some(Name::Input(i)) => {
                Val::S(self.g.leaf(Node::Input(i as u16)), Some(self.inputs[i].dim))
            }
            Some(Name::Let(i)) => self.let_value(i),
            Some(Name::Body(i)) => Val::Body(i),
            Some(Name::Table(_)) => {
                self.errors.push(
                    Diagnostic::new(span, format!("`{n}` is a table, not a value")).with_hint(
                        format!(
                            "evaluate it as `{n}(x)`, or make it a law: `spring s ... table {n}`"
                        ),
                    ),
                );
                Val::Err
            }
            None => {
                self.unknown += 1;
                if self.unknown > MAX_UNKNOWN_NAMES {
                    self.first_unreported.get_or_insert(span);
                    return Val::Err;
                }
                let mut d = Diagnostic::new(span, format!("unknown name `{n}`"));
                if n == "defl" || n == "defl_rate" {
                    d = d.with_hint(
                        "`defl` and `defl_rate` exist only inside a force law or its energy",
                    );
                } else if let Some(close) = self.closest(n) {
                    d = d.with_hint(format!("did you mean `{close}`?"));
                }
                self.errors.push(d);
                Val::Err
            }
        }
    }

    /// The defined name nearest to `n` by edit distance, if it is close: at most 2 edits, and
    /// fewer than the name is long. Costs at most a few hundred steps per defined name.
    fn closest(&self, n: &str) -> Option<String> {
        let a: Vec<char> = n.chars().collect();
        if a.len() > MAX_SUGGESTED_LEN {
            return None;
        }
        self.names
            .keys()
            .filter(|k| k.len() <= 4 * (MAX_SUGGESTED_LEN + 2))
            .filter_map(|k| {
                let b: Vec<char> = k.chars().collect();
                distance_within_two(&a, &b)
                    .filter(|&d| d < b.len())
                    .map(|d| (d, k))
            })
            .min()
            .map(|(_, k)| k.clone())
    }

    /// Reports a product or quotient whose unit exponents leave ±[`units::MAX_EXPONENT`].
    fn exponent_overflow(&mut self, div: bool, va: Val, vb: Val, span: Span) -> bool {
        let dim = |v: Val| match v {
            Val::S(_, d) | Val::V(_, d) => d,
            _ => None,
        };
        let (Some(x), Some(y)) = (dim(va), dim(vb)) else {
            return false;
        };
        let r = if div {
            x.checked_div(y)
        } else {
            x.checked_mul(y)
        };
        if r.is_none() {
            self.err(
                span,
                format!(
                    "unit exponent out of range: {x} {} {y} has a power beyond {}",
                    if div { "/" } else { "times" },
                    units::MAX_EXPONENT
                ),
            );
        }
        r.is_none()
    }

    fn binary(&mut self, op: BinOp, va: Val, vb: Val, a: &Expr, b: &Expr, span: Span) -> Val {
        use Val::*;
        if matches!(op, BinOp::Mul | BinOp::Div)
            && self.exponent_overflow(op == BinOp::Div, va, vb, span)
        {
            return Err;
        }
        let g = &mut self.g;
        match (op, va, vb) {
            (_, Err, _) | (_, _, Err) => Err,
            (_, Body(_), _) | (_, _, Body(_)) => {
                self.err(
                    span,
                    "a body is not a value; use one of its members, such as `b.centre`",
                );
                Err
            }
            (BinOp::Add | BinOp::Sub, S(x, dx), S(y, dy)) => match unify(dx, dy) {
                Ok(d) => S(
                    if op == BinOp::Add {
                        g.add(x, y)
                    } else {
                        g.sub(x, y)
                    },
                    d,
                ),
                _ => self.mismatch(op, dx, dy, a, b, span),
            },
            (BinOp::Add | BinOp::Sub, V(x, dx), V(y, dy)) => match unify(dx, dy) {
                Ok(d) => {
                    let f = |g: &mut Graph, p, q| {
                        if op == BinOp::Add {
                            g.add(p, q)
                        } else {
                            g.sub(p, q)
                        }
                    };
                    let r = [f(g, x[0], y[0]), f(g, x[1], y[1])];
                    V(r, d)
                }
                _ => self.mismatch(op, dx, dy, a, b, span),
            },
            (BinOp::Add | BinOp::Sub, _, _) => {
                self.err(span, "cannot add a scalar and a vector");
                Err
            }
            (BinOp::Mul, S(x, dx), S(y, dy)) => S(g.mul(x, y), mul_dim(dx, dy)),
            (BinOp::Mul, S(s, ds), V(v, dv)) | (BinOp::Mul, V(v, dv), S(s, ds)) => {
                V([g.mul(s, v[0]), g.mul(s, v[1])], mul_dim(ds, dv))
            }
            (BinOp::Mul, V(..), V(..)) => {
                self.err(
                    span,
                    "cannot multiply two vectors; use dot(a, b) or cross(a, b)",
                );
                Err
            }
            (BinOp::Div, S(x, dx), S(y, dy)) => S(g.div(x, y), div_dim(dx, dy)),
            (BinOp::Div, V(v, dv), S(s, ds)) => {
                V([g.div(v[0], s), g.div(v[1], s)], div_dim(dv, ds))
            }
            (BinOp::Div, _, V(..)) => {
                self.err(span, "cannot divide by a vector");
                Err
            }
            (BinOp::Pow, S(x, dx), S(y, dy)) => {
                if dy.is_some_and(|d| d != Dim::NONE) {
                    self.err(
                        b.span,
                        format!(
                            "an exponent must be dimensionless, this is in {}",
                            dim_str(dy)
                        ),
                    );
                    return Err;
                }
                let r = g.pow(x, y);
                match dx {
                    None => S(r, None),
                    Some(d) if d == Dim::NONE => S(r, Some(d)),
                    Some(d) => match g.constant(y) {
                        Some(n) if n == n.trunc() && n.abs() <= 64.0 => {
                            match d.checked_pow(n as i32) {
                                Some(p) => S(r, Some(p)),
                                None => {
                                    self.err(
                                        span,
                                        format!(
                                            "unit exponent out of range: ({d})^{n} has a power beyond {}",
                                            units::MAX_EXPONENT
                                        ),
                                    );
                                    Err
                                }
                            }
                        }
                        Some(n) if n == 0.5 && d.sqrt().is_some() => S(r, d.sqrt()),
                        _ => {
                            self.err(
                                b.span,
                                format!(
                                    "a quantity in {d} can only be raised to a constant integer power"
                                ),
                            );
                            Err
                        }
                    },
                }
            }
            (BinOp::Pow, _, _) => {
                self.err(span, "only scalars can be raised to a power");
                Err
            }
        }
    }

    fn mismatch(
        &mut self,
        op: BinOp,
        dx: Option<Dim>,
        dy: Option<Dim>,
        a: &Expr,
        b: &Expr,
        span: Span,
    ) -> Val {
        let verb = if op == BinOp::Add { "add" } else { "subtract" };
        let d = Diagnostic::new(
            span,
            format!(
                "unit mismatch: cannot {verb} `{}` in {} and `{}` in {}",
                self.src(a.span),
                dim_str(dx),
                self.src(b.span),
                dim_str(dy)
            ),
        );
        self.errors.push(d);
        Val::Err
    }

    /// `T(x)` for the declared table number `i`.
    fn table_call(
        &mut self,
        i: usize,
        f: &ast::Ident,
        vals: &[Val],
        args: &[Expr],
        span: Span,
    ) -> Val {
        let [v] = vals else {
            self.err(
                span,
                format!("table `{}` takes 1 argument, got {}", f.name, vals.len()),
            );
            return Val::Err;
        };
        let Some((k, dx, dy)) = self.tables[i] else {
            return Val::Err;
        };
        let what = format!("the argument of table `{}`", f.name);
        match self.scalar_of(*v, dx, args[0].span, &what) {
            Some(x) => Val::S(self.g.table(k, Part::Value, x), Some(dy)),
            None => Val::Err,
        }
    }

    fn call(&mut self, f: &ast::Ident, args: &[Expr], span: Span) -> Val {
        let vals: Vec<Val> = args.iter().map(|a| self.expr(a)).collect();
        if vals.iter().any(|v| matches!(v, Val::Err)) {
            return Val::Err;
        }
        if let Some(Name::Table(i)) = self.names.get(&f.name).copied() {
            return self.table_call(i, f, &vals, args, span);
        }
        let arity = match f.name.as_str() {
            "sin" | "cos" | "tan" | "tanh" | "sqrt" | "exp" | "ln" | "abs" | "norm" | "rate" => 1,
            "atan2" | "min" | "max" | "dot" | "cross" | "rot" => 2,
            _ => {
                let mut d = Diagnostic::new(f.span, format!("unknown function `{}`", f.name))
                    .with_hint("the functions are sin cos tan sqrt exp ln abs atan2 min max dot norm cross rot rate");
                if self.names.contains_key(&f.name) {
                    d = d.with_hint(format!("`{}` is a value, not a function", f.name));
                }
                self.errors.push(d);
                return Val::Err;
            }
        };
        if vals.len() != arity {
            self.err(
                span,
                format!(
                    "`{}` takes {arity} argument{}, got {}",
                    f.name,
                    if arity == 1 { "" } else { "s" },
                    vals.len()
                ),
            );
            return Val::Err;
        }
        let name = f.name.as_str();
        match (name, vals.as_slice()) {
            ("sin" | "cos" | "tan" | "tanh" | "exp" | "ln", [Val::S(x, d)]) => {
                if d.is_some_and(|d| d != Dim::NONE) {
                    self.err(
                        args[0].span,
                        format!(
                            "unit mismatch: the argument of `{name}` must be dimensionless, this is in {}",
                            dim_str(*d)
                        ),
                    );
                    return Val::Err;
                }
                let fun = match name {
                    "sin" => Fun::Sin,
                    "cos" => Fun::Cos,
                    "tan" => Fun::Tan,
                    "tanh" => Fun::Tanh,
                    "exp" => Fun::Exp,
                    _ => Fun::Ln,
                };
                Val::S(self.g.call(fun, *x), Some(Dim::NONE))
            }
            ("sqrt", [Val::S(x, d)]) => match d.map(|d| d.sqrt()) {
                Some(None) => {
                    self.err(
                        args[0].span,
                        format!(
                            "the square root of a quantity in {} has no unit",
                            dim_str(*d)
                        ),
                    );
                    Val::Err
                }
                dd => Val::S(self.g.call(Fun::Sqrt, *x), dd.flatten()),
            },
            ("abs", [Val::S(x, d)]) => Val::S(self.g.call(Fun::Abs, *x), *d),
            ("rate", [v]) => {
                let (n, m) = (self.coords.len(), self.inputs.len());
                let per_time = |d: &Option<Dim>| d.map(|d| d.div(Dim::TIME));
                match v {
                    Val::S(x, d) => Val::S(rate(&mut self.g, &mut self.d, *x, n, m), per_time(d)),
                    Val::V([x, y], d) => {
                        let rx = rate(&mut self.g, &mut self.d, *x, n, m);
                        let ry = rate(&mut self.g, &mut self.d, *y, n, m);
                        Val::V([rx, ry], per_time(d))
                    }
                    _ => {
                        self.err(span, "`rate` takes a scalar or a vector");
                        Val::Err
                    }
                }
            }
            ("norm", [Val::V(v, d)]) => Val::S(self.norm(*v), *d),
            ("atan2" | "min" | "max", [Val::S(a, da), Val::S(b, db)]) => match unify(*da, *db) {
                Ok(d) => {
                    let (fun, d) = match name {
                        "atan2" => (Fun2::Atan2, Some(Dim::NONE)),
                        "min" => (Fun2::Min, d),
                        _ => (Fun2::Max, d),
                    };
                    Val::S(self.g.call2(fun, *a, *b), d)
                }
                Err(()) => {
                    self.err(
                        span,
                        format!(
                            "unit mismatch: the arguments of `{name}` must agree, here {} and {}",
                            dim_str(*da),
                            dim_str(*db)
                        ),
                    );
                    Val::Err
                }
            },
            ("dot" | "cross", [Val::V(a, da), Val::V(b, db)]) => {
                let (p, q) = if name == "dot" {
                    (self.g.mul(a[0], b[0]), self.g.mul(a[1], b[1]))
                } else {
                    let p = self.g.mul(a[0], b[1]);
                    let q = self.g.mul(a[1], b[0]);
                    (p, self.g.neg(q))
                };
                if self.exponent_overflow(false, vals[0], vals[1], span) {
                    return Val::Err;
                }
                Val::S(self.g.add(p, q), mul_dim(*da, *db))
            }
            ("rot", [Val::S(th, dt), Val::V(v, dv)]) => {
                if dt.is_some_and(|d| d != Dim::NONE) {
                    self.err(args[0].span, "the angle of `rot` must be dimensionless");
                    return Val::Err;
                }
                Val::V(self.rotate(*th, *v), *dv)
            }
            _ => {
                let want = match name {
                    "norm" => "a vector",
                    "dot" | "cross" => "two vectors",
                    "rot" => "an angle and a vector",
                    _ => "scalars",
                };
                self.err(span, format!("`{name}` takes {want}"));
                Val::Err
            }
        }
    }

    fn member(&mut self, base: &Expr, m: &ast::Ident, args: Option<&[Expr]>, span: Span) -> Val {
        let b = self.expr(base);
        match (b, m.name.as_str(), args) {
            (Val::Err, _, _) => Val::Err,
            (Val::V(v, d), "x", None) => Val::S(v[0], d),
            (Val::V(v, d), "y", None) => Val::S(v[1], d),
            (Val::Body(i), member, args) => {
                let Some(geom) = self.body_geom(i, span) else {
                    return Val::Err;
                };
                let body = &self.file.bodies[i];
                match (member, args) {
                    ("centre", None) => Val::V(geom.centre, Some(Dim::LENGTH)),
                    ("angle", None) => Val::S(geom.angle, Some(Dim::NONE)),
                    ("dir", Some([e])) => {
                        let v = self.expr(e);
                        match self.vector_of(v, Dim::NONE, e.span, "a body-fixed direction") {
                            Some(r) => Val::V(self.rotate(geom.angle, r), Some(Dim::NONE)),
                            None => Val::Err,
                        }
                    }
                    ("at", Some([e])) => {
                        let v = self.expr(e);
                        match self.vector_of(v, Dim::LENGTH, e.span, "a body-axes point") {
                            Some(r) => Val::V(self.world_point(geom, r), Some(Dim::LENGTH)),
                            None => Val::Err,
                        }
                    }
                    (p, None) => {
                        let Some(&k) = self.point_index[i].get(p) else {
                            let mut names: Vec<&str> = body
                                .points
                                .iter()
                                .take(20)
                                .map(|(n, _)| n.name.as_str())
                                .collect();
                            if body.points.len() > 20 {
                                names.push("…");
                            }
                            self.errors.push(
                                Diagnostic::new(
                                    m.span,
                                    format!("body `{}` has no point `{p}`", body.name.name),
                                )
                                .with_hint(format!(
                                    "its members: centre, angle, dir([a, b]), at([x, y]){}{}",
                                    if names.is_empty() { "" } else { ", " },
                                    names.join(", ")
                                )),
                            );
                            return Val::Err;
                        };
                        let local = &body.points[k].1;
                        let v = self.expr(local);
                        match self.vector_of(v, Dim::LENGTH, local.span, "a body point") {
                            Some(r) => Val::V(self.world_point(geom, r), Some(Dim::LENGTH)),
                            None => Val::Err,
                        }
                    }
                    _ => {
                        self.err(m.span, format!("`{member}(...)` is not a member of a body; dir([a, b]) and at([x, y]) are"));
                        Val::Err
                    }
                }
            }
            (Val::V(..), _, _) => {
                self.err(
                    m.span,
                    format!("a vector has members `x` and `y`, not `{}`", m.name),
                );
                Val::Err
            }
            _ => {
                self.err(m.span, format!("a scalar has no member `{}`", m.name));
                Val::Err
            }
        }
    }
}

/// The common dimension of two operands that must agree; a literal zero fits any.
fn unify(a: Option<Dim>, b: Option<Dim>) -> std::result::Result<Option<Dim>, ()> {
    match (a, b) {
        (None, d) | (d, None) => Ok(d),
        (Some(x), Some(y)) if x == y => Ok(Some(x)),
        _ => Err(()),
    }
}

fn mul_dim(a: Option<Dim>, b: Option<Dim>) -> Option<Dim> {
    Some(a?.mul(b?))
}

fn div_dim(a: Option<Dim>, b: Option<Dim>) -> Option<Dim> {
    match (a, b) {
        (None, _) => None,
        (Some(a), None) => Some(a),
        (Some(a), Some(b)) => Some(a.div(b)),
    }
}

/// `x` to six significant digits, without trailing zeros.
fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (5 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
