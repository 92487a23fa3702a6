//! What a compiled model says about itself (the data of `mbody::core::ModelInfo`), computed once
//! from the checked model: names with their SI units, the bodies with their centres and angle
//! coordinates, the constraints, the point list, the drawing hints, the contacts, what each
//! parameter is where its use fixes its sign (a mass, an inertia, a stiffness, a damping), the
//! energy terms as formulas and the operation count of every function. The generated code writes it
//! out as a `ModelInfo` built on first use (`generate.rs`); the evaluated model converts it into
//! its own `ModelInfo` (`evaluated.rs`). Both read this one description.

use crate::functions::Function;
use crate::graph::Node;
use crate::lower::{self, ConstraintKind, Model, TermKind};
use crate::units::Dim;

/// A parameter, coordinate or input.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Symbol {
    pub name: String,
    pub unit: String,
    pub si_unit: String,
    pub doc: String,
    pub default: f64,
    pub range: Option<(f64, f64)>,
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Body {
    pub name: String,
    /// Index of its centre in the point list.
    pub centre: usize,
    pub own_coordinates: Vec<String>,
    pub angle_coordinate: Option<String>,
}

/// The constraints that one body's pose eliminates (`kind` is never `Free`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Constraint {
    pub body: String,
    pub kind: ConstraintKind,
    pub count: usize,
    pub description: String,
}

/// A named point and the body it is fixed in.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Point {
    pub name: String,
    pub body: String,
}

/// One energy or force term: `T`, `V`, `D` or `Q`, its element and its formula.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct EnergyTerm {
    pub kind: &'static str,
    pub element: String,
    pub formula: String,
}

/// One loop-closing statement and its rows.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Loop {
    pub name: String,
    pub kind: crate::loops::Kind,
    pub bodies: Vec<String>,
    pub first: usize,
    pub equations: usize,
}

/// Everything a compiled model knows about itself.
#[derive(Debug, Clone)]
pub(crate) struct Info {
    pub name: String,
    pub description: String,
    pub source: String,
    pub params: Vec<Symbol>,
    pub coordinates: Vec<Symbol>,
    pub inputs: Vec<Symbol>,
    pub bodies: Vec<Body>,
    pub constraints: Vec<Constraint>,
    pub points: Vec<Point>,
    pub drawings: Vec<lower::Drawing>,
    pub contacts: Vec<String>,
    pub energy_terms: Vec<EnergyTerm>,
    /// Operations of each function, in the order of [`Function::ALL`].
    pub op_counts: Vec<(&'static str, usize)>,
    pub loops: Vec<Loop>,
    /// The rank of `Φ_q` at the reference.
    pub independent_constraints: usize,
    /// What each parameter is, where its use fixes its sign.
    pub param_kinds: Vec<Option<lower::Quantity>>,
}

/// The SI unit of a symbol as `ModelInfo` shows it: `1` for dimensionless, `J` for `J (N m)`.
fn si_unit(sym: &lower::Symbol) -> String {
    if sym.dim == Dim::NONE {
        "1".into()
    } else {
        let t = sym.dim.to_string();
        t.split(" (").next().unwrap_or_default().to_string()
    }
}

fn symbols(list: &[lower::Symbol]) -> Vec<Symbol> {
    list.iter()
        .map(|s| Symbol {
            name: s.name.clone(),
            unit: s.unit.clone(),
            si_unit: si_unit(s),
            doc: s.doc.clone(),
            default: s.default,
            range: s.range,
        })
        .collect()
}

impl Info {
    /// The information of `m`, read from `source` (as named in the macro call, or `<inline>`),
    /// with `operations(f)` the operation count of each function.
    pub fn new(m: &Model, source: &str, operations: impl Fn(Function) -> usize) -> Info {
        let points: Vec<Point> = m
            .points()
            .into_iter()
            .map(|(name, b, _)| Point {
                name,
                body: m.bodies[b].name.clone(),
            })
            .collect();
        let centre = |name: &str| points.iter().position(|p| p.name == name).unwrap_or(0);
        let bodies = m
            .bodies
            .iter()
            .map(|b| Body {
                name: b.name.clone(),
                centre: centre(&b.name),
                own_coordinates: b
                    .own_coords
                    .iter()
                    .map(|&j| m.coords[j].name.clone())
                    .collect(),
                angle_coordinate: match m.graph.node(b.angle) {
                    Node::Coord(j) => Some(m.coords[j as usize].name.clone()),
                    _ => None,
                },
            })
            .collect();
        let constraints = m
            .bodies
            .iter()
            .filter(|b| b.constraints > 0)
            .map(|b| Constraint {
                body: b.name.clone(),
                kind: match b.kind {
                    ConstraintKind::Free => ConstraintKind::Explicit,
                    k => k,
                },
                count: b.constraints,
                description: b.description.clone(),
            })
            .collect();
        let mut energy_terms = Vec::new();
        for b in &m.bodies {
            energy_terms.push(EnergyTerm {
                kind: "T",
                element: b.name.clone(),
                formula: format!(
                    "T = ½ ({}) |v_{}|² + ½ ({}) ω_{}²",
                    b.mass_text, b.name, b.inertia_text, b.name
                ),
            });
            if m.gravity.is_some() {
                energy_terms.push(EnergyTerm {
                    kind: "V",
                    element: b.name.clone(),
                    formula: format!("V = ({}) ({}) y_{}", b.mass_text, m.gravity_text, b.name),
                });
            }
        }
        for t in &m.terms {
            let kind = match &t.kind {
                TermKind::Potential(_) | TermKind::Law(_) => "V",
                TermKind::Dissipation(_) | TermKind::Friction(_) => "D",
                TermKind::Generalized(..) => "Q",
            };
            energy_terms.push(EnergyTerm {
                kind,
                element: t.element.clone(),
                formula: t.formula.clone(),
            });
        }
        Info {
            name: m.name.clone(),
            description: m.description.clone(),
            source: source.to_string(),
            params: symbols(&m.params),
            coordinates: symbols(&m.coords),
            inputs: symbols(&m.inputs),
            bodies,
            constraints,
            points,
            drawings: m.drawings.clone(),
            contacts: m.contacts.clone(),
            energy_terms,
            op_counts: Function::ALL
                .iter()
                .map(|&f| (f.name(), operations(f)))
                .collect(),
            loops: m
                .loops
                .loops
                .iter()
                .map(|l| Loop {
                    name: l.name.clone(),
                    kind: l.kind,
                    bodies: l.bodies.clone(),
                    first: l.rows.start,
                    equations: l.rows.len(),
                })
                .collect(),
            independent_constraints: m.loops.rank,
            param_kinds: m.quantities.clone(),
        }
    }
}
