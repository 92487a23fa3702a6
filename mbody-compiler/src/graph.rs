//! The expression graph: every expression of a model, hash-consed into one arena so that equal
//! subexpressions are one node, shared by every output that needs them.
//!
//! Constructors simplify as they build, with rules that keep the value of every expression whose
//! operands are finite: constant folding, `x + 0 = x`, `x·1 = x`, `x·0 = 0`, `−(−x) = x`,
//! `x^0 = 1`, `x^1 = x`, `0/x = 0`. Operands of `+` and `·` are put in a canonical order, so `a + b`
//! and `b + a` are one node.
//!
//! The graph also holds the knots of the model's tables ([`crate::pchip`]): a node
//! `Table(t, part, x)` is the interpolant of table `t`, its derivatives or its integral at `x`.

use crate::pchip::{self, Knot, Part};
use std::collections::HashMap;

/// A node of the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

/// The functions of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fun {
    Sin,
    Cos,
    Tan,
    Sqrt,
    Exp,
    Ln,
    /// The hyperbolic tangent: the regularized sign of a friction element.
    Tanh,
    Abs,
    /// −1, 0 or 1.
    Sign,
    /// 1 for a positive argument, else 0: switches unilateral contacts.
    Step,
}

/// The functions of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fun2 {
    Atan2,
    Min,
    Max,
    /// `x^y` for a non-constant or non-integer exponent.
    Pow,
}

/// What a node computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, by its bits.
    Const(u64),
    Param(u16),
    Coord(u16),
    /// The rate `q̇` of a coordinate.
    Rate(u16),
    Input(u16),
    /// The rate `u̇` of an input.
    InputRate(u16),
    Time,
    /// A placeholder, such as the deflection inside a force law before it is substituted.
    Local(u16),
    Add(Id, Id),
    Mul(Id, Id),
    Neg(Id),
    Div(Id, Id),
    PowI(Id, i32),
    Call(Fun, Id),
    Call2(Fun2, Id, Id),
    /// A part of the interpolant of the graph's table number `.0`.
    Table(u16, Part, Id),
}

impl Node {
    /// The operands of the node.
    pub fn args(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Node::Add(a, b) | Node::Mul(a, b) | Node::Div(a, b) | Node::Call2(_, a, b) => {
                (Some(a), Some(b))
            }
            Node::Neg(a) | Node::PowI(a, _) | Node::Call(_, a) | Node::Table(_, _, a) => {
                (Some(a), None)
            }
            _ => (None, None),
        };
        a.into_iter().chain(b)
    }

    /// True for constants and variables.
    pub fn is_leaf(&self) -> bool {
        self.args().next().is_none()
    }
}

/// The arena.
#[derive(Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
    tables: Vec<Vec<Knot>>,
}

/// Values of the leaves, for evaluating a graph at compile time.
#[derive(Debug, Clone, Default)]
pub struct Env {
    pub params: Vec<f64>,
    pub coords: Vec<f64>,
    pub rates: Vec<f64>,
    pub inputs: Vec<f64>,
    pub input_rates: Vec<f64>,
    pub time: f64,
    pub locals: Vec<f64>,
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.0 as usize]
    }

    fn intern(&mut self, n: Node) -> Id {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(n);
        self.index.insert(n, id);
        id
    }

    pub fn constant(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    pub fn is_zero(&self, id: Id) -> bool {
        self.constant(id) == Some(0.0)
    }

    pub fn num(&mut self, v: f64) -> Id {
        // One node for 0 and -0.
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v.to_bits()))
    }

    pub fn leaf(&mut self, n: Node) -> Id {
        self.intern(n)
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) => return self.num(x + y),
            (Some(0.0), _) => return b,
            (_, Some(0.0)) => return a,
            _ => {}
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if a == b {
            return self.num(0.0);
        }
        let nb = self.neg(b);
        self.add(a, nb)
    }

    pub fn neg(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(bits) => self.num(-f64::from_bits(bits)),
            Node::Neg(x) => x,
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) => return self.num(x * y),
            (Some(x), _) | (_, Some(x)) if x == 0.0 => return self.num(0.0),
            (Some(1.0), _) => return b,
            (_, Some(1.0)) => return a,
            (Some(-1.0), _) => return self.neg(b),
            (_, Some(-1.0)) => return self.neg(a),
            _ => {}
        }
        // Pull signs out so that -a*b and a*-b share a*b.
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), Node::Neg(y)) => return self.mul(x, y),
            (Node::Neg(x), _) => {
                let m = self.mul(x, b);
                return self.neg(m);
            }
            (_, Node::Neg(y)) => {
                let m = self.mul(a, y);
                return self.neg(m);
            }
            _ => {}
        }
        if a == b {
            return self.powi(a, 2);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) if y != 0.0 => return self.num(x / y),
            (Some(0.0), _) => return self.num(0.0),
            (_, Some(1.0)) => return a,
            _ => {}
        }
        if a == b {
            return self.num(1.0);
        }
        self.intern(Node::Div(a, b))
    }

    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        if let Some(x) = self.constant(a) {
            return self.num(x.powi(n));
        }
        match n {
            0 => self.num(1.0),
            1 => a,
            _ => match self.node(a) {
                Node::Neg(x) if n % 2 == 0 => self.powi(x, n),
                _ => self.intern(Node::PowI(a, n)),
            },
        }
    }

    pub fn pow(&mut self, a: Id, b: Id) -> Id {
        if let Some(y) = self.constant(b) {
            if y == y.trunc() && y.abs() <= 64.0 {
                return self.powi(a, y as i32);
            }
            if y == 0.5 {
                return self.call(Fun::Sqrt, a);
            }
        }
        self.call2(Fun2::Pow, a, b)
    }

    pub fn call(&mut self, f: Fun, a: Id) -> Id {
        if let Some(x) = self.constant(a) {
            return self.num(apply(f, x));
        }
        match (f, self.node(a)) {
            (Fun::Cos, Node::Neg(x)) => return self.call(Fun::Cos, x),
            (Fun::Sin, Node::Neg(x)) => {
                let s = self.call(Fun::Sin, x);
                return self.neg(s);
            }
            _ => {}
        }
        self.intern(Node::Call(f, a))
    }

    pub fn call2(&mut self, f: Fun2, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.num(apply2(f, x, y));
        }
        if a == b && matches!(f, Fun2::Min | Fun2::Max) {
            return a;
        }
        self.intern(Node::Call2(f, a, b))
    }

    /// Adds a table's knots; its number for [`Graph::table`].
    pub fn add_table(&mut self, knots: Vec<Knot>) -> u16 {
        self.tables.push(knots);
        (self.tables.len() - 1) as u16
    }

    /// The knots of every table, by number.
    pub fn tables(&self) -> &[Vec<Knot>] {
        &self.tables
    }

    /// A part of table `t`'s interpolant at `a`.
    pub fn table(&mut self, t: u16, part: Part, a: Id) -> Id {
        if let Some(x) = self.constant(a) {
            return self.num(pchip::eval(&self.tables[t as usize], part, x));
        }
        self.intern(Node::Table(t, part, a))
    }

    /// Sum of many terms.
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Id>) -> Id {
        let zero = self.num(0.0);
        terms.into_iter().fold(zero, |acc, t| self.add(acc, t))
    }

    /// `e` with every leaf `from` replaced by `to`, for each pair `(from, to)`.
    pub fn substitute(&mut self, e: Id, map: &[(Id, Id)]) -> Id {
        let mut memo: HashMap<Id, Id> = map.iter().copied().collect();
        let mut stack = vec![(e, false)];
        while let Some((n, ready)) = stack.pop() {
            if memo.contains_key(&n) {
                continue;
            }
            let node = self.node(n);
            if node.is_leaf() {
                memo.insert(n, n);
                continue;
            }
            if !ready {
                stack.push((n, true));
                stack.extend(node.args().map(|a| (a, false)));
                continue;
            }
            let m = |a: Id| memo[&a];
            let r = match node {
                Node::Add(a, b) => self.add(m(a), m(b)),
                Node::Mul(a, b) => self.mul(m(a), m(b)),
                Node::Neg(a) => self.neg(m(a)),
                Node::Div(a, b) => self.div(m(a), m(b)),
                Node::PowI(a, k) => self.powi(m(a), k),
                Node::Call(f, a) => self.call(f, m(a)),
                Node::Call2(f, a, b) => self.call2(f, m(a), m(b)),
                Node::Table(t, part, a) => self.table(t, part, m(a)),
                leaf => self.intern(leaf),
            };
            memo.insert(n, r);
        }
        memo[&e]
    }

    /// Evaluates nodes with `f64` arithmetic, in the order of the arena (operands come first).
    pub fn eval(&self, outputs: &[Id], env: &Env) -> Vec<f64> {
        let Some(max) = outputs.iter().max() else {
            return Vec::new();
        };
        let mut v = vec![0.0; max.0 as usize + 1];
        let get = |xs: &[f64], i: u16| xs.get(i as usize).copied().unwrap_or(0.0);
        for i in 0..v.len() {
            let x = |id: Id, v: &[f64]| v[id.0 as usize];
            v[i] = match self.nodes[i] {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Param(k) => get(&env.params, k),
                Node::Coord(k) => get(&env.coords, k),
                Node::Rate(k) => get(&env.rates, k),
                Node::Input(k) => get(&env.inputs, k),
                Node::InputRate(k) => get(&env.input_rates, k),
                Node::Time => env.time,
                Node::Local(k) => get(&env.locals, k),
                Node::Add(a, b) => x(a, &v) + x(b, &v),
                Node::Mul(a, b) => x(a, &v) * x(b, &v),
                Node::Neg(a) => -x(a, &v),
                Node::Div(a, b) => x(a, &v) / x(b, &v),
                Node::PowI(a, n) => x(a, &v).powi(n),
                Node::Call(f, a) => apply(f, x(a, &v)),
                Node::Call2(f, a, b) => apply2(f, x(a, &v), x(b, &v)),
                Node::Table(t, part, a) => pchip::eval(&self.tables[t as usize], part, x(a, &v)),
            };
        }
        outputs.iter().map(|id| v[id.0 as usize]).collect()
    }

    /// True if the expression `id` depends on a leaf for which `is_var` holds.
    pub fn depends_on(&self, id: Id, is_var: impl Fn(Node) -> bool) -> bool {
        let mut seen = vec![false; id.0 as usize + 1];
        let mut stack = vec![id];
        while let Some(n) = stack.pop() {
            if std::mem::replace(&mut seen[n.0 as usize], true) {
                continue;
            }
            let node = self.node(n);
            if is_var(node) {
                return true;
            }
            stack.extend(node.args());
        }
        false
    }
}

pub fn apply(f: Fun, x: f64) -> f64 {
    match f {
        Fun::Sin => x.sin(),
        Fun::Cos => x.cos(),
        Fun::Tan => x.tan(),
        Fun::Sqrt => x.sqrt(),
        Fun::Exp => x.exp(),
        Fun::Tanh => x.tanh(),
        Fun::Ln => x.ln(),
        Fun::Abs => x.abs(),
        Fun::Sign => {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
        Fun::Step => {
            if x > 0.0 {
                1.0
            } else {
                0.0
            }
        }
    }
}

pub fn apply2(f: Fun2, x: f64, y: f64) -> f64 {
    match f {
        Fun2::Atan2 => x.atan2(y),
        Fun2::Min => x.min(y),
        Fun2::Max => x.max(y),
        Fun2::Pow => x.powf(y),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_expressions_are_one_node() {
        let mut g = Graph::new();
        let x = g.leaf(Node::Coord(0));
        let y = g.leaf(Node::Coord(1));
        let a = g.add(x, y);
        let b = g.add(y, x);
        assert_eq!(a, b);
        let s1 = g.call(Fun::Sin, a);
        let s2 = g.call(Fun::Sin, b);
        assert_eq!(s1, s2);
    }

    #[test]
    fn simplification_keeps_values() {
        let mut g = Graph::new();
        let x = g.leaf(Node::Coord(0));
        let zero = g.num(0.0);
        let one = g.num(1.0);
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.mul(x, one), x);
        let m = g.mul(x, zero);
        assert!(g.is_zero(m));
        let n = g.neg(x);
        assert_eq!(g.neg(n), x);
        let two = g.num(2.0);
        let three = g.num(3.0);
        let six = g.mul(two, three);
        assert_eq!(g.constant(six), Some(6.0));
        // -x * -x = x^2, and cos(-x) = cos(x)
        let sq = g.mul(n, n);
        assert_eq!(sq, g.powi(x, 2));
        let cn = g.call(Fun::Cos, n);
        assert_eq!(cn, g.call(Fun::Cos, x));
        // every rewrite agrees with direct evaluation
        let env = Env {
            coords: vec![0.7],
            ..Env::default()
        };
        let sn = g.call(Fun::Sin, n);
        let d = g.div(sn, three);
        let v = g.eval(&[sq, cn, d], &env);
        assert!((v[0] - 0.49).abs() < 1e-15);
        assert!((v[1] - 0.7f64.cos()).abs() < 1e-15);
        assert!((v[2] - (-0.7f64).sin() / 3.0).abs() < 1e-15);
    }

    #[test]
    fn dependencies() {
        let mut g = Graph::new();
        let x = g.leaf(Node::Coord(0));
        let p = g.leaf(Node::Param(0));
        let e = g.mul(x, p);
        assert!(g.depends_on(e, |n| n == Node::Coord(0)));
        assert!(!g.depends_on(e, |n| n == Node::Coord(1)));
    }
}
