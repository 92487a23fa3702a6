//! Parsing: model text to the syntax tree of [`crate::ast`], with the grammar of `model.pest`.
//!
//! Operator precedence, loosest first: `+ -`, `* /`, unary `-`, `^` (right associative), so
//! `-x^2 = -(x^2)` and `a^b^c = a^(b^c)`. The grammar has operator chains as repetitions, and the
//! tree is built from them by operator precedence with explicit stacks, so that a chain of any
//! length costs no stack. Nesting is bounded twice: brackets by a scan before the grammar runs
//! (the grammar recurses on brackets) to [`MAX_BRACKETS`], and the depth of every tree by
//! [`MAX_DEPTH`] while it is built, so that no later stage, nor dropping the tree, recurses
//! deeper.

use crate::ast::*;
use crate::diag::{Diagnostic, Result, Span};
use pest::Parser as _;
use pest::iterators::Pair;

#[derive(pest_derive::Parser)]
#[grammar = "model.pest"]
struct Grammar;

/// Deepest expression tree accepted: every operator of a chain, call, vector, member and unit is
/// a level, parentheses alone are not: `a + b + c` is three deep, `-(-x)` three, `v.x` one more
/// than `v`.
pub const MAX_DEPTH: usize = 200;

fn too_deep(span: Span) -> Diagnostic {
    Diagnostic::new(
        span,
        format!("expression nested deeper than {MAX_DEPTH} levels"),
    )
    .with_hint(
        "each operator of a chain, call, vector and member is one level; split the expression into `let`s",
    )
}

/// Deepest nesting of brackets accepted. The grammar recurses on brackets, and so does the
/// building of the tree, with frames much larger than those of later stages.
pub const MAX_BRACKETS: usize = 64;

/// The first bracket nested deeper than [`MAX_BRACKETS`], outside comments and strings.
fn deep_brackets(text: &str) -> Option<Diagnostic> {
    let (mut depth, mut comment, mut string) = (0usize, false, false);
    for (i, c) in text.char_indices() {
        match c {
            '\n' => (comment, string) = (false, false),
            _ if comment => {}
            '"' => string = !string,
            _ if string => {}
            '#' => comment = true,
            '(' | '[' => {
                depth += 1;
                if depth > MAX_BRACKETS {
                    return Some(
                        Diagnostic::new(
                            Span::new(i, i + 1),
                            format!("brackets nested deeper than {MAX_BRACKETS} levels"),
                        )
                        .with_hint("split the expression into `let`s"),
                    );
                }
            }
            ')' | ']' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

/// How tightly an operator binds its left operand (pest's Pratt numbering).
fn precedence(r: Rule) -> usize {
    match r {
        Rule::add | Rule::sub => 10,
        Rule::mul | Rule::div => 20,
        Rule::neg => 30,
        _ => 40,
    }
}

/// How tightly a pending operator holds its right operand: an operator binding less tightly
/// than this reduces it first. `^` is right associative.
fn right_power(r: Rule) -> usize {
    match r {
        Rule::neg | Rule::pow => precedence(r) - 1,
        _ => precedence(r),
    }
}

fn span(p: &Pair<Rule>) -> Span {
    Span::new(p.as_span().start(), p.as_span().end())
}

fn is_keyword(r: Rule) -> bool {
    format!("{r:?}").starts_with("kw_")
}

/// The children of a pair without its keywords.
fn parts(p: Pair<Rule>) -> Vec<Pair<Rule>> {
    p.into_inner()
        .filter(|c| !is_keyword(c.as_rule()))
        .collect()
}

fn rule_name(r: Rule) -> String {
    let s = format!("{r:?}");
    if let Some(k) = s.strip_prefix("kw_") {
        return format!("`{k}`");
    }
    match r {
        Rule::EOI => "end of file".into(),
        Rule::ident => "a name".into(),
        Rule::number | Rule::signed_number => "a number".into(),
        Rule::string => "a \"description\"".into(),
        Rule::expr | Rule::postfixed | Rule::paren => "an expression".into(),
        Rule::unit | Rule::unit_atom => "a unit".into(),
        Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::pow => "an operator".into(),
        Rule::member => "`.`".into(),
        Rule::args => "`(`".into(),
        Rule::int => "an integer".into(),
        Rule::between | Rule::on => "`between` or `on`".into(),
        Rule::stiffness => "`k`".into(),
        Rule::damping => "`c`".into(),
        Rule::rest => "`rest`".into(),
        Rule::force => "`force`".into(),
        Rule::energy => "`energy`".into(),
        Rule::creep => "`creep`".into(),
        Rule::unit_op => "`*` or `/`".into(),
        Rule::range => "a range `in [lo, hi]`".into(),
        Rule::join_to | Rule::join_along => "`to` or `along`".into(),
        Rule::unit_annot => "a unit `[...]`".into(),
        Rule::table_law => "`table`".into(),
        Rule::table_points => "points `{ x y, ... }`".into(),
        Rule::table_point => "a point `x y`".into(),
        Rule::table_file => "`from`".into(),
        Rule::table_fit => "`fit`".into(),
        _ => {
            let s = s.trim_end_matches("_decl").trim_end_matches("_stmt");
            let s = s.strip_prefix("pose_").unwrap_or(s);
            let s = s.strip_prefix("draw_").unwrap_or(s);
            format!("`{s}`")
        }
    }
}

/// The keywords that start a top-level statement.
const STATEMENTS: &[Rule] = &[
    Rule::kw_model,
    Rule::kw_gravity,
    Rule::kw_param,
    Rule::kw_coord,
    Rule::kw_input,
    Rule::kw_let,
    Rule::kw_body,
    Rule::kw_spring,
    Rule::kw_torsion,
    Rule::kw_damper,
    Rule::kw_friction,
    Rule::kw_ring,
    Rule::kw_contact,
    Rule::kw_table,
    Rule::kw_potential,
    Rule::kw_dissipation,
    Rule::kw_generalized,
    Rule::kw_draw,
    Rule::kw_join,
    Rule::kw_constraint,
];

fn syntax_error(e: pest::error::Error<Rule>, text: &str) -> Diagnostic {
    use pest::error::{ErrorVariant, InputLocation};
    let at = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let end = text[at..]
        .char_indices()
        .find(|(_, c)| c.is_whitespace())
        .map_or(text.len(), |(i, _)| at + i)
        .max(at + 1);
    let message = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let statements = positives
                .iter()
                .filter(|r| format!("{r:?}").starts_with("kw_") && STATEMENTS.contains(r))
                .count();
            let mut names: Vec<String> = positives
                .iter()
                .filter(|r| statements < 4 || !STATEMENTS.contains(r))
                .map(|r| rule_name(*r))
                .collect();
            if statements >= 4 {
                names.push("a new statement".into());
            }
            names.sort();
            names.dedup();
            let found = match text[at..].split_whitespace().next() {
                Some(w) => format!("`{}`", w.chars().take(20).collect::<String>()),
                None => "end of file".into(),
            };
            match names.len() {
                0 => format!("syntax error: unexpected {found}"),
                1 => format!("syntax error: expected {}, found {found}", names[0]),
                _ => {
                    let last = names.pop().unwrap_or_default();
                    format!(
                        "syntax error: expected {} or {last}, found {found}",
                        names.join(", ")
                    )
                }
            }
        }
        ErrorVariant::CustomError { message } => format!("syntax error: {message}"),
    };
    Diagnostic::new(Span::new(at, end.min(text.len())), message)
}

/// Parses a whole model file.
///
/// A syntax error does not stop the search for more: the statement that holds it is blanked out
/// (its characters become spaces, so positions stay) and the rest is parsed again, up to
/// [`MAX_SYNTAX_ERRORS`] errors.
pub fn parse(text: &str) -> Result<File> {
    if let Some(d) = deep_brackets(text) {
        return Err(vec![d]);
    }
    let mut pairs = match Grammar::parse(Rule::file, text) {
        Ok(p) => p,
        Err(e) => return Err(recover(text, syntax_error(e, text))),
    };
    let mut b = Builder {
        errors: Vec::new(),
        deep: false,
    };
    let mut file = File::default();
    if let Some(top) = pairs.next() {
        for item in top.into_inner() {
            b.item(item, &mut file);
        }
    }
    if b.errors.is_empty() {
        Ok(file)
    } else {
        Err(b.errors)
    }
}

/// Most syntax errors reported from one file.
const MAX_SYNTAX_ERRORS: usize = 10;

/// The words that start a top-level statement, for finding statement boundaries in broken text.
const STATEMENT_WORDS: &[&str] = &[
    "model",
    "gravity",
    "param",
    "coord",
    "input",
    "let",
    "body",
    "spring",
    "torsion",
    "damper",
    "friction",
    "ring",
    "contact",
    "table",
    "potential",
    "dissipation",
    "generalized",
    "draw",
    "join",
    "constraint",
];

/// The byte offsets of the lines that start with a statement word.
fn statement_starts(text: &str) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        let word: String = line
            .trim_start()
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if STATEMENT_WORDS.contains(&word.as_str()) {
            starts.push(at);
        }
        at += line.len();
    }
    starts
}

/// Collects further syntax errors after `first` by blanking the broken statements one by one.
fn recover(text: &str, first: Diagnostic) -> Vec<Diagnostic> {
    let starts = statement_starts(text);
    let mut masked = text.to_string();
    let mut errors = vec![first];
    while errors.len() < MAX_SYNTAX_ERRORS {
        let at = errors[errors.len() - 1].span.start;
        // An error found at the start of a statement ends the statement before it.
        let begin = starts.iter().rev().find(|&&s| s < at).copied().unwrap_or(0);
        let end = starts
            .iter()
            .find(|&&s| s > at)
            .copied()
            .unwrap_or(text.len());
        masked = masked
            .char_indices()
            .map(|(i, c)| {
                if (begin..end).contains(&i) && c != '\n' {
                    ' '
                } else {
                    c
                }
            })
            .collect();
        match Grammar::parse(Rule::file, &masked) {
            Ok(_) => break,
            Err(e) => {
                let d = syntax_error(e, &masked);
                // Stop where blanking made no progress, or reached the end of the file.
                if d.span.start < end || end >= text.len() {
                    break;
                }
                errors.push(d);
            }
        }
    }
    errors
}

struct Builder {
    errors: Vec<Diagnostic>,
    /// Whether the current statement's expression was already reported too deep.
    deep: bool,
}

/// An expression and its depth.
type WithDepth = (Expr, usize);

fn placeholder(span: Span) -> Expr {
    Expr {
        kind: ExprKind::Number(0.0),
        span,
    }
}

fn ident(p: Pair<Rule>) -> Ident {
    Ident {
        name: p.as_str().to_string(),
        span: span(&p),
    }
}

fn string(p: Pair<Rule>) -> String {
    p.as_str()
        .trim_start_matches('"')
        .trim_end_matches('"')
        .to_string()
}

impl Builder {
    fn number(&mut self, p: &Pair<Rule>) -> f64 {
        match p.as_str().parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                self.errors.push(Diagnostic::new(
                    span(p),
                    format!("`{}` is not a finite number", p.as_str()),
                ));
                0.0
            }
        }
    }

    fn item(&mut self, p: Pair<Rule>, f: &mut File) {
        let sp = span(&p);
        let rule = p.as_rule();
        let mut it = parts(p).into_iter();
        let mut next = || it.next();
        match rule {
            Rule::model_decl => {
                let (Some(n), Some(d)) = (next(), next()) else {
                    return;
                };
                if f.model.is_some() {
                    f.repeated.push(("model", sp));
                }
                f.model = Some((ident(n), string(d)));
            }
            Rule::gravity_decl => {
                let Some(e) = next() else { return };
                if f.gravity.is_some() {
                    f.repeated.push(("gravity", sp));
                }
                f.gravity = Some(self.expr(e));
            }
            Rule::param_decl | Rule::coord_decl | Rule::input_decl => {
                let rest: Vec<Pair<Rule>> = it.collect();
                let q = self.quantity(rest);
                match rule {
                    Rule::param_decl => f.params.push(q),
                    Rule::coord_decl => f.coords.push(q),
                    _ => f.inputs.push(q),
                }
            }
            Rule::let_decl => {
                let (Some(n), Some(e)) = (next(), next()) else {
                    return;
                };
                let e = self.expr(e);
                f.lets.push((ident(n), e));
            }
            Rule::body_decl => {
                let b = self.body(it.collect());
                f.bodies.push(b);
            }
            Rule::draw_decl => {
                let Some(d) = next() else { return };
                let draw = match d.as_rule() {
                    Rule::draw_line => {
                        Draw::Line(parts(d).into_iter().map(|e| self.expr(e)).collect())
                    }
                    _ => {
                        let mut c = parts(d).into_iter();
                        let (Some(b), Some(r)) = (c.next(), c.next()) else {
                            return;
                        };
                        Draw::Circle {
                            body: ident(b),
                            radius: ident(r),
                        }
                    }
                };
                f.draws.push((draw, sp));
            }
            Rule::table_decl => {
                if let Some(t) = self.table(it.collect(), sp) {
                    f.tables.push(t);
                }
            }
            Rule::join_decl | Rule::constraint_decl => {
                if let Some(l) = self.loop_decl(rule, it.collect(), sp) {
                    f.loops.push(l);
                }
            }
            Rule::EOI => {}
            _ => {
                if let Some(e) = self.element(rule, it.collect(), sp) {
                    f.elements.push(e);
                }
            }
        }
    }

    fn quantity(&mut self, children: Vec<Pair<Rule>>) -> Quantity {
        let mut q = Quantity {
            name: Ident {
                name: String::new(),
                span: Span::default(),
            },
            value: None,
            unit: Unit {
                factors: Vec::new(),
                span: Span::default(),
                text: String::new(),
            },
            range: None,
            held: None,
            doc: String::new(),
        };
        for p in children {
            match p.as_rule() {
                Rule::ident => q.name = ident(p),
                Rule::signed_number => q.value = Some((self.number(&p), span(&p))),
                Rule::held => q.held = Some(span(&p)),
                Rule::range => {
                    let at = span(&p);
                    let bounds: Vec<Pair<Rule>> = p
                        .into_inner()
                        .filter(|b| b.as_rule() == Rule::signed_number)
                        .collect();
                    if let [lo, hi] = bounds.as_slice() {
                        q.range = Some((self.number(lo), self.number(hi), at));
                    }
                }
                Rule::unit => q.unit = self.unit(p),
                Rule::string => q.doc = string(p),
                _ => {}
            }
        }
        q
    }

    fn body(&mut self, children: Vec<Pair<Rule>>) -> Body {
        let mut b = Body {
            name: Ident {
                name: String::new(),
                span: Span::default(),
            },
            doc: String::new(),
            mass: None,
            inertia: None,
            points: Vec::new(),
            pose: None,
            angle: None,
            repeated: Vec::new(),
        };
        for p in children {
            let sp = span(&p);
            match p.as_rule() {
                Rule::ident => b.name = ident(p),
                Rule::string => b.doc = string(p),
                Rule::mass_stmt | Rule::inertia_stmt | Rule::angle_stmt => {
                    let rule = p.as_rule();
                    let Some(e) = parts(p).pop() else { continue };
                    let e = self.expr(e);
                    let (slot, kw) = match rule {
                        Rule::mass_stmt => (&mut b.mass, "mass"),
                        Rule::inertia_stmt => (&mut b.inertia, "inertia"),
                        _ => (&mut b.angle, "angle"),
                    };
                    if slot.is_some() {
                        b.repeated.push((kw, sp));
                    }
                    *slot = Some(e);
                }
                Rule::point_stmt => {
                    let mut c = parts(p).into_iter();
                    if let (Some(n), Some(e)) = (c.next(), c.next()) {
                        let e = self.expr(e);
                        b.points.push((ident(n), e));
                    }
                }
                Rule::pose_stmt => {
                    let Some(pose) = parts(p).pop() else {
                        continue;
                    };
                    let rule = pose.as_rule();
                    let mut es: Vec<Expr> = parts(pose).into_iter().map(|e| self.expr(e)).collect();
                    let pose = match (rule, es.len()) {
                        (Rule::pose_free, 2) => {
                            let y = es.remove(1);
                            Pose::Free(es.remove(0), y)
                        }
                        (Rule::pose_pin, 2) => {
                            let target = es.remove(1);
                            Pose::Pin {
                                local: es.remove(0),
                                target,
                            }
                        }
                        (Rule::pose_slider, 3) => {
                            let distance = es.remove(2);
                            let direction = es.remove(1);
                            Pose::Slider {
                                origin: es.remove(0),
                                direction,
                                distance,
                            }
                        }
                        (Rule::pose_rolling, 2) => {
                            let height = es.remove(1);
                            Pose::Rolling {
                                radius: es.remove(0),
                                height,
                            }
                        }
                        (_, 1) => Pose::At(es.remove(0)),
                        _ => continue,
                    };
                    if b.pose.is_some() {
                        b.repeated.push(("pose", sp));
                    }
                    b.pose = Some((pose, sp));
                }
                _ => {}
            }
        }
        b
    }

    fn element(&mut self, rule: Rule, children: Vec<Pair<Rule>>, sp: Span) -> Option<Element> {
        let mut name = None;
        let mut idents = Vec::new();
        let mut exprs = Vec::new();
        let mut measure = None;
        let (mut k, mut c, mut rest, mut force, mut energy) = (None, None, None, None, None);
        let mut creep = None;
        let mut table = None;
        for p in children {
            match p.as_rule() {
                Rule::ident if name.is_none() => name = Some(ident(p)),
                Rule::ident => idents.push(ident(p)),
                Rule::expr => exprs.push(self.expr(p)),
                Rule::between => {
                    let mut es: Vec<Expr> = parts(p).into_iter().map(|e| self.expr(e)).collect();
                    if es.len() == 2 {
                        let b = es.remove(1);
                        measure = Some(Measure::Between(es.remove(0), b));
                    }
                }
                Rule::on => {
                    let e = parts(p).pop().map(|e| self.expr(e));
                    measure = e.map(Measure::On);
                }
                Rule::stiffness
                | Rule::damping
                | Rule::rest
                | Rule::force
                | Rule::energy
                | Rule::creep => {
                    let slot = match p.as_rule() {
                        Rule::stiffness => &mut k,
                        Rule::creep => &mut creep,
                        Rule::damping => &mut c,
                        Rule::rest => &mut rest,
                        Rule::force => &mut force,
                        _ => &mut energy,
                    };
                    *slot = parts(p).pop().map(|e| self.expr(e));
                }
                Rule::table_law => table = parts(p).pop().map(ident),
                _ => {}
            }
        }
        let name = name?;
        let mut exprs = exprs.into_iter();
        let kind = match rule {
            Rule::spring_decl => ElementKind::Spring {
                measure: measure?,
                law: match (k, force, energy, table) {
                    (Some(k), _, _, _) => Law::Linear(k),
                    (None, Some(force), Some(energy), _) => Law::Nonlinear { force, energy },
                    (None, _, _, Some(t)) => Law::Table(t),
                    _ => return None,
                },
                rest,
            },
            Rule::torsion_decl => {
                let mut ids = idents.into_iter();
                ElementKind::Torsion {
                    a: ids.next()?,
                    b: ids.next()?,
                    k: k?,
                    rest,
                }
            }
            Rule::damper_decl => ElementKind::Damper {
                measure: measure?,
                law: match (c, table) {
                    (Some(c), _) => Damping::Linear(c),
                    (None, Some(t)) => Damping::Table(t),
                    _ => return None,
                },
            },
            Rule::friction_decl => ElementKind::Friction {
                measure: measure?,
                force: force?,
                creep,
            },
            Rule::ring_decl => {
                let mut ids = idents.into_iter();
                ElementKind::Ring {
                    a: ids.next()?,
                    b: ids.next()?,
                    k: k?,
                    ra: exprs.next()?,
                    rb: exprs.next()?,
                }
            }
            Rule::contact_decl => ElementKind::Contact {
                deflection: exprs.next()?,
                force: force?,
                energy: energy?,
            },
            Rule::potential_decl => ElementKind::Potential(exprs.next()?),
            Rule::dissipation_decl => ElementKind::Dissipation(exprs.next()?),
            Rule::generalized_decl => ElementKind::Generalized {
                coord: idents.into_iter().next()?,
                force: exprs.next()?,
            },
            _ => return None,
        };
        Some(Element {
            name,
            kind,
            span: sp,
        })
    }

    /// A `table` declaration: its name, units, description and points or file.
    fn table(&mut self, children: Vec<Pair<Rule>>, sp: Span) -> Option<TableDecl> {
        let mut name = None;
        let mut units = Vec::new();
        let mut doc = String::new();
        let mut data = None;
        let mut fit = None;
        for p in children {
            match p.as_rule() {
                Rule::ident => name = Some(ident(p)),
                Rule::unit_annot => {
                    if let Some(u) = p.into_inner().find(|u| u.as_rule() == Rule::unit) {
                        units.push(self.unit(u));
                    }
                }
                Rule::string => doc = string(p),
                Rule::table_points => {
                    let mut points = Vec::new();
                    for point in p.into_inner() {
                        let at = span(&point);
                        let xy: Vec<Pair<Rule>> = point.into_inner().collect();
                        if let [x, y] = xy.as_slice() {
                            points.push((self.number(x), self.number(y), at));
                        }
                    }
                    data = Some(TableData::Points(points));
                }
                Rule::table_file => {
                    let f = parts(p).pop()?;
                    data = Some(TableData::File(string(f.clone()), span(&f)));
                }
                Rule::table_fit => {
                    let k = parts(p).pop()?;
                    fit = self.knot_count(&k);
                }
                _ => {}
            }
        }
        let mut units = units.into_iter();
        Some(TableDecl {
            name: name?,
            x_unit: units.next()?,
            y_unit: units.next()?,
            doc,
            fit,
            data: data?,
            span: sp,
        })
    }

    /// The `K` of `fit K`: an integer from [`crate::fit::MIN_KNOTS`] to
    /// [`crate::fit::MAX_KNOTS`].
    fn knot_count(&mut self, p: &Pair<Rule>) -> Option<(usize, Span)> {
        use crate::fit::{MAX_KNOTS, MIN_KNOTS};
        match p.as_str().parse::<usize>() {
            Ok(k) if (MIN_KNOTS..=MAX_KNOTS).contains(&k) => Some((k, span(p))),
            _ => {
                self.errors.push(
                    Diagnostic::new(
                        span(p),
                        format!(
                            "a fit has from {MIN_KNOTS} to {MAX_KNOTS} knots, not `{}`",
                            p.as_str()
                        ),
                    )
                    .with_hint("`fit 6` fits a monotone spline on 6 equally spaced knots"),
                );
                None
            }
        }
    }

    /// A `join` or `constraint` statement.
    fn loop_decl(&mut self, rule: Rule, children: Vec<Pair<Rule>>, sp: Span) -> Option<LoopDecl> {
        let mut it = children.into_iter();
        let name = ident(it.next()?);
        let first = self.expr(it.next()?);
        let rest = it.next()?;
        let kind = match (rule, rest.as_rule()) {
            (Rule::constraint_decl, Rule::expr) => LoopKind::Equation {
                lhs: first,
                rhs: self.expr(rest),
            },
            (_, Rule::join_to) => LoopKind::Pin {
                p: first,
                q: self.expr(parts(rest).pop()?),
            },
            (_, Rule::join_along) => {
                let mut es = parts(rest).into_iter();
                let origin = self.expr(es.next()?);
                let direction = self.expr(es.next()?);
                LoopKind::Slider {
                    p: first,
                    origin,
                    direction,
                }
            }
            _ => return None,
        };
        Some(LoopDecl {
            name,
            kind,
            span: sp,
        })
    }

    /// The expression of a statement.
    fn expr(&mut self, p: Pair<Rule>) -> Expr {
        self.deep = false;
        self.expr_sized(p).0
    }

    /// A node of depth `depth`, or a placeholder and an error (once per statement) if that is
    /// deeper than [`MAX_DEPTH`].
    fn node(&mut self, kind: ExprKind, span: Span, depth: usize) -> WithDepth {
        if depth <= MAX_DEPTH {
            return (Expr { kind, span }, depth);
        }
        if !std::mem::replace(&mut self.deep, true) {
            self.errors.push(too_deep(span));
        }
        (placeholder(span), 1)
    }

    /// Operator precedence over the flat chain `prefix* operand (infix prefix* operand)*`, with
    /// a stack of operands and a stack of pending operators.
    fn expr_sized(&mut self, p: Pair<Rule>) -> WithDepth {
        let sp = span(&p);
        let mut operands: Vec<WithDepth> = Vec::new();
        let mut pending: Vec<(Rule, usize)> = Vec::new();
        for c in p.into_inner() {
            match c.as_rule() {
                Rule::neg => pending.push((Rule::neg, span(&c).start)),
                Rule::postfixed => {
                    let e = self.postfixed(c);
                    operands.push(e);
                }
                op => {
                    while pending
                        .last()
                        .is_some_and(|&(top, _)| right_power(top) >= precedence(op))
                    {
                        self.reduce(&mut operands, &mut pending);
                    }
                    pending.push((op, span(&c).start));
                }
            }
        }
        while !pending.is_empty() {
            self.reduce(&mut operands, &mut pending);
        }
        operands.pop().unwrap_or((placeholder(sp), 1))
    }

    /// Applies the last pending operator to the last operands.
    fn reduce(&mut self, operands: &mut Vec<WithDepth>, pending: &mut Vec<(Rule, usize)>) {
        let Some((op, start)) = pending.pop() else {
            return;
        };
        let Some((rhs, dr)) = operands.pop() else {
            return;
        };
        let e = if op == Rule::neg {
            let sp = Span::new(start, rhs.span.end);
            self.node(ExprKind::Neg(Box::new(rhs)), sp, dr + 1)
        } else {
            let Some((lhs, dl)) = operands.pop() else {
                return;
            };
            let op = match op {
                Rule::add => BinOp::Add,
                Rule::sub => BinOp::Sub,
                Rule::mul => BinOp::Mul,
                Rule::div => BinOp::Div,
                _ => BinOp::Pow,
            };
            let sp = Span::new(lhs.span.start, rhs.span.end);
            self.node(
                ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
                sp,
                dl.max(dr) + 1,
            )
        };
        operands.push(e);
    }

    fn postfixed(&mut self, p: Pair<Rule>) -> WithDepth {
        let mut inner = p.into_inner();
        let Some(first) = inner.next() else {
            return (placeholder(Span::default()), 1);
        };
        let (mut e, mut depth) = self.primary(first);
        for m in inner {
            let end = span(&m).end;
            if m.as_rule() == Rule::unit_annot {
                let Some(u) = m.into_inner().next() else {
                    continue;
                };
                let sp = Span::new(e.span.start, end);
                let u = self.unit(u);
                (e, depth) = self.node(ExprKind::WithUnit(Box::new(e), u), sp, depth + 1);
                continue;
            }
            let mut c = m.into_inner();
            let Some(name) = c.next() else { continue };
            let args = c.next().map(|a| self.args(a));
            let inner_depth = args.as_ref().map_or(depth, |(_, d)| depth.max(*d));
            let sp = Span::new(e.span.start, end);
            let kind = ExprKind::Member(Box::new(e), ident(name), args.map(|a| a.0));
            (e, depth) = self.node(kind, sp, inner_depth + 1);
        }
        (e, depth)
    }

    /// The arguments and the depth of the deepest.
    fn args(&mut self, p: Pair<Rule>) -> (Vec<Expr>, usize) {
        let mut depth = 0;
        let mut args = Vec::new();
        for e in p.into_inner() {
            let (e, d) = self.expr_sized(e);
            depth = depth.max(d);
            args.push(e);
        }
        (args, depth)
    }

    fn primary(&mut self, p: Pair<Rule>) -> WithDepth {
        let sp = span(&p);
        let kind = match p.as_rule() {
            Rule::number => ExprKind::Number(self.number(&p)),
            Rule::degrees => {
                let n = p.into_inner().next();
                let v = n.map_or(0.0, |n| self.number(&n));
                ExprKind::Number(v.to_radians())
            }
            Rule::ident => ExprKind::Name(p.as_str().to_string()),
            Rule::vector => {
                let (mut es, depth) = self.args(p);
                if es.len() != 2 {
                    return (placeholder(sp), 1);
                }
                let y = es.remove(1);
                return self.node(
                    ExprKind::Vector(Box::new(es.remove(0)), Box::new(y)),
                    sp,
                    depth + 1,
                );
            }
            Rule::call => {
                let mut c = p.into_inner();
                let (Some(name), Some(args)) = (c.next(), c.next()) else {
                    return (placeholder(sp), 1);
                };
                let (args, depth) = self.args(args);
                return self.node(ExprKind::Call(ident(name), args), sp, depth + 1);
            }
            Rule::paren => {
                let Some(inner) = p.into_inner().next() else {
                    return (placeholder(sp), 1);
                };
                let (mut e, depth) = self.expr_sized(inner);
                e.span = sp;
                return (e, depth);
            }
            _ => return self.expr_sized(p),
        };
        (Expr { kind, span: sp }, 1)
    }

    /// A unit as written; an exponent that does not fit is an error, never a default.
    fn unit(&mut self, p: Pair<Rule>) -> Unit {
        let sp = span(&p);
        let text = p.as_str().trim().to_string();
        let mut factors = Vec::new();
        let mut sign = 1;
        for c in p.into_inner() {
            match c.as_rule() {
                Rule::unit_op => sign = if c.as_str() == "/" { -1 } else { 1 },
                Rule::unit_atom => {
                    let mut inner = c.into_inner();
                    let Some(n) = inner.next().filter(|n| n.as_rule() == Rule::ident) else {
                        continue;
                    };
                    let power = match inner.next() {
                        None => Some(1),
                        Some(pw) => pw.as_str().parse::<i32>().ok(),
                    };
                    let Some(power) = power.and_then(|v| v.checked_mul(sign)) else {
                        self.errors.push(Diagnostic::new(
                            span(&n),
                            format!(
                                "the exponent of `{}` in `{text}` is out of range",
                                n.as_str()
                            ),
                        ));
                        continue;
                    };
                    factors.push((ident(n), power));
                }
                _ => {}
            }
        }
        Unit {
            factors,
            span: sp,
            text,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::line_col;

    fn expr_of(src: &str) -> Expr {
        let f = parse(&format!("let a = {src}")).expect("parses");
        f.lets[0].1.clone()
    }

    fn show(e: &Expr) -> String {
        match &e.kind {
            ExprKind::Number(v) => format!("{v}"),
            ExprKind::Name(n) => n.clone(),
            ExprKind::Neg(a) => format!("(-{})", show(a)),
            ExprKind::Binary(op, a, b) => format!("({} {op:?} {})", show(a), show(b)),
            ExprKind::Call(f, args) => format!(
                "{}({})",
                f.name,
                args.iter().map(show).collect::<Vec<_>>().join(",")
            ),
            ExprKind::Vector(a, b) => format!("[{},{}]", show(a), show(b)),
            ExprKind::WithUnit(e, u) => format!("{} [{}]", show(e), u.text),
            ExprKind::Member(b, m, args) => match args {
                Some(a) => format!(
                    "{}.{}({})",
                    show(b),
                    m.name,
                    a.iter().map(show).collect::<Vec<_>>().join(",")
                ),
                None => format!("{}.{}", show(b), m.name),
            },
        }
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(show(&expr_of("1 + 2 * 3")), "(1 Add (2 Mul 3))");
        assert_eq!(show(&expr_of("-x^2")), "(-(x Pow 2))");
        assert_eq!(show(&expr_of("a^b^c")), "(a Pow (b Pow c))");
        assert_eq!(show(&expr_of("a - b - c")), "((a Sub b) Sub c)");
        assert_eq!(show(&expr_of("a / b * c")), "((a Div b) Mul c)");
        assert_eq!(show(&expr_of("x^-1")), "(x Pow (-1))");
        assert_eq!(show(&expr_of("a^-b*c")), "((a Pow (-b)) Mul c)");
        assert_eq!(show(&expr_of("2*-x^2+1")), "((2 Mul (-(x Pow 2))) Add 1)");
        assert_eq!(show(&expr_of("-a+b")), "((-a) Add b)");
        assert_eq!(show(&expr_of("--a")), "(-(-a))");
        assert_eq!(
            show(&expr_of("a-b*c^d^e/f")),
            "(a Sub ((b Mul (c Pow (d Pow e))) Div f))"
        );
    }

    #[test]
    fn members_calls_vectors_and_degrees() {
        assert_eq!(
            show(&expr_of("frame.dir([sin(a), 1e-3]).x")),
            "frame.dir([sin(a),0.001]).x"
        );
        assert_eq!(show(&expr_of("atan2(y, x)")), "atan2(y,x)");
        assert_eq!(
            show(&expr_of("[1, 2] [m] + 3 [m/s^2] * t")),
            "([1,2] [m] Add (3 [m/s^2] Mul t))"
        );
        let e = expr_of("90deg");
        assert_eq!(e.kind, ExprKind::Number(std::f64::consts::FRAC_PI_2));
        let e = expr_of("45°");
        assert_eq!(e.kind, ExprKind::Number(std::f64::consts::FRAC_PI_4));
    }

    #[test]
    fn spans_cover_the_source() {
        let src = "let a = 2 * foo.bar";
        let f = parse(src).expect("parses");
        let e = &f.lets[0].1;
        assert_eq!(&src[e.span.start..e.span.end], "2 * foo.bar");
    }

    #[test]
    fn declarations_and_units() {
        let f = parse(
            "model M \"doc\"\nparam k = 1e5 N/m \"stiffness\"\nparam g = 9.81 m/s^2\ncoord x = 0.5 m\ninput u m \"road\"\nparam z = 2 1",
        )
        .expect("parses");
        assert_eq!(f.model.as_ref().map(|m| m.0.name.as_str()), Some("M"));
        assert_eq!(f.params.len(), 3);
        assert_eq!(f.params[0].doc, "stiffness");
        let names: Vec<(String, i32)> = f.params[1]
            .unit
            .factors
            .iter()
            .map(|(n, p)| (n.name.clone(), *p))
            .collect();
        assert_eq!(names, vec![("m".to_string(), 1), ("s".to_string(), -2)]);
        assert!(f.params[2].unit.factors.is_empty());
        assert_eq!(f.coords[0].value.map(|v| v.0), Some(0.5));
        assert_eq!(f.inputs[0].doc, "road");
    }

    #[test]
    fn keywords_end_at_word_boundaries() {
        let f = parse("let model_x = 1\nlet kk = model_x").expect("parses");
        assert_eq!(f.lets[0].0.name, "model_x");
        assert_eq!(f.lets[1].0.name, "kk");
    }

    #[test]
    fn bodies_and_elements() {
        let f = parse(
            "body b \"a body\" {\n mass m\n inertia m*r^2\n point p = [1, 2]\n pose pin([0, -l], a.p)\n angle th\n}\n\
             spring s1 between b.p and a.p k k1 rest 0.5\n spring s2 on x force 2*defl energy defl^2\n\
             damper d on x c c1\n torsion t between a and b k kt rest 35deg\n\
             ring r between a and b k kr radii 0.1, 0.2\n\
             contact g deflection r - b.centre.y force k*defl + c*defl_rate energy k*defl^2/2\n\
             potential v m*x\n dissipation w c*x^2\n generalized f on x 2*x\n draw line a.p, b.p, b\n draw circle b radius r",
        )
        .expect("parses");
        assert_eq!(f.bodies[0].points.len(), 1);
        assert!(matches!(f.bodies[0].pose, Some((Pose::Pin { .. }, _))));
        assert_eq!(f.elements.len(), 9);
        assert!(matches!(
            f.elements[1].kind,
            ElementKind::Spring {
                law: Law::Nonlinear { .. },
                ..
            }
        ));
        assert_eq!(f.draws.len(), 2);
    }

    #[test]
    fn joins_and_constraints() {
        let f = parse(
            "join j rocker.D to seatstay.D\n join s slider.P along frame.O, frame.dir([1, 0])\n\
             constraint c norm(a.p - b.q) = 0.3 [m]",
        )
        .expect("parses");
        assert_eq!(f.loops.len(), 3);
        assert!(matches!(&f.loops[0].kind, LoopKind::Pin { p, q }
            if show(p) == "rocker.D" && show(q) == "seatstay.D"));
        assert!(
            matches!(&f.loops[1].kind, LoopKind::Slider { origin, direction, .. }
            if show(origin) == "frame.O" && show(direction) == "frame.dir([1,0])")
        );
        assert!(matches!(&f.loops[2].kind, LoopKind::Equation { .. }));
        assert_eq!(f.loops[2].name.name, "c");
        let e = parse("join j a.p b.q").unwrap_err();
        assert!(e[0].message.contains("expected"), "{}", e[0].message);
        assert!(e[0].message.contains("`along`, `to`"), "{}", e[0].message);
        // The clause words stay free for names, `join` and `constraint` start statements.
        let f = parse("let to = 1\nlet along = [1, 0]\njoin j a.p along along, to * along")
            .expect("parses");
        assert!(
            matches!(&f.loops[0].kind, LoopKind::Slider { origin, .. } if show(origin) == "along")
        );
        assert!(parse("let join = 1").is_err());
    }

    #[test]
    fn syntax_errors_say_what_was_expected() {
        let e = parse("param k = N/m").unwrap_err();
        assert_eq!(e.len(), 1);
        assert!(
            e[0].message.contains("expected a number"),
            "{}",
            e[0].message
        );
        assert_eq!(line_col("param k = N/m", e[0].span.start), (1, 11));
        let e = parse("body b {\n mass m\n spin x\n}").unwrap_err();
        assert_eq!(
            line_col("body b {\n mass m\n spin x\n}", e[0].span.start),
            (3, 2)
        );
        assert!(e[0].message.contains("found `spin`"), "{}", e[0].message);
    }

    #[test]
    fn syntax_errors_in_several_statements_are_all_reported() {
        let src = "param a = 1 kg\nparam b = kg\nbody x {\n mass a\n mass\n}\nspring s on a k\nparam c = 2 m\nlet d = c +\n";
        let e = parse(src).unwrap_err();
        let at: Vec<(usize, usize)> = e.iter().map(|d| line_col(src, d.span.start)).collect();
        assert_eq!(at, vec![(2, 11), (6, 1), (8, 1), (10, 1)], "{e:#?}");
        assert!(e[0].message.contains("expected a number"));
    }

    /// An expression that ends in parentheses spans them: its text, which the model's
    /// information prints, and a caret under it are whole.
    #[test]
    fn a_parenthesized_expression_spans_its_parentheses() {
        let src = "let a = k * (L - (x - y))\nlet b = (p + q)";
        let f = parse(src).unwrap();
        let texts: Vec<&str> = f
            .lets
            .iter()
            .map(|(_, e)| &src[e.span.start..e.span.end])
            .collect();
        assert_eq!(texts, ["k * (L - (x - y))", "(p + q)"]);
        let ExprKind::Binary(_, _, rhs) = &f.lets[0].1.kind else {
            panic!("a product")
        };
        assert_eq!(&src[rhs.span.start..rhs.span.end], "(L - (x - y))");
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let src = format!("let a = {}1{}", "(".repeat(300), ")".repeat(300));
        let e = parse(&src).unwrap_err();
        assert!(e[0].message.contains("nested deeper"));
        assert_eq!(e[0].span.start, 8 + MAX_BRACKETS);
        // Comments and strings do not count.
        let src = format!("# {}\nmodel M \"{}\"", "(".repeat(300), "[".repeat(300));
        assert!(parse(&src).is_ok());
    }
}
