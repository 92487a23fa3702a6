//! Symbolic differentiation on the shared graph, memoized per (node, variable), so that the
//! derivatives of every output with respect to one variable share their work.
//!
//! Rules: sum, product and quotient rules; `d(x^n) = n x^(n−1) dx`; `d(x^y) = x^y (y' ln x + y x'/x)`;
//! `d sin x = cos x dx`, `d cos x = −sin x dx`, `d tan x = (1 + tan² x) dx`, `d √x = dx / (2√x)`,
//! `d eˣ = eˣ dx`, `d ln x = dx / x`, `d|x| = sign(x) dx`, `d atan2(y, x) = (x dy − y dx)/(x² + y²)`,
//! `d min(a, b) = step(b − a) da + step(a − b) db` (the max likewise); `sign` and `step` are piecewise
//! constant, their derivative is 0. A table's interpolant gives its next part,
//! `d T⁽ᵏ⁾(x) = T⁽ᵏ⁺¹⁾(x) dx` and `d ∫T = T dx`, down to the piecewise constant `T'''`, whose
//! derivative is 0 between knots.

use crate::graph::{Fun, Fun2, Graph, Id, Node};
use std::collections::HashMap;

/// Differentiates graph expressions, remembering every derivative taken.
#[derive(Default)]
pub struct Differentiator {
    memo: HashMap<(Id, Id), Id>,
}

impl Differentiator {
    pub fn new() -> Self {
        Self::default()
    }

    /// `∂e/∂var`, where `var` is a leaf node.
    pub fn diff(&mut self, g: &mut Graph, e: Id, var: Id) -> Id {
        // Iterative post-order walk, so that long chains cannot overflow the stack.
        let mut stack = vec![(e, false)];
        while let Some((n, ready)) = stack.pop() {
            if self.memo.contains_key(&(n, var)) {
                continue;
            }
            let node = g.node(n);
            if !ready && !node.is_leaf() {
                stack.push((n, true));
                for a in node.args() {
                    if !self.memo.contains_key(&(a, var)) {
                        stack.push((a, false));
                    }
                }
                continue;
            }
            let d = self.rule(g, n, node, var);
            self.memo.insert((n, var), d);
        }
        self.memo[&(e, var)]
    }

    fn rule(&mut self, g: &mut Graph, n: Id, node: Node, var: Id) -> Id {
        let d = |s: &Self, a: Id| s.memo[&(a, var)];
        match node {
            _ if n == var => g.num(1.0),
            Node::Const(_)
            | Node::Param(_)
            | Node::Coord(_)
            | Node::Rate(_)
            | Node::Input(_)
            | Node::InputRate(_)
            | Node::Time
            | Node::Local(_) => g.num(0.0),
            Node::Add(a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                g.add(da, db)
            }
            Node::Mul(a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                let t1 = g.mul(da, b);
                let t2 = g.mul(a, db);
                g.add(t1, t2)
            }
            Node::Neg(a) => {
                let da = d(self, a);
                g.neg(da)
            }
            Node::Div(a, b) => {
                // (a/b)' = (a' − (a/b) b') / b
                let (da, db) = (d(self, a), d(self, b));
                let q = g.mul(n, db);
                let num = g.sub(da, q);
                g.div(num, b)
            }
            Node::PowI(a, k) => {
                let da = d(self, a);
                if g.is_zero(da) {
                    return da;
                }
                let p = g.powi(a, k - 1);
                let c = g.num(k as f64);
                let t = g.mul(c, p);
                g.mul(t, da)
            }
            Node::Call(f, a) => {
                let da = d(self, a);
                if g.is_zero(da) {
                    return da;
                }
                let outer = match f {
                    Fun::Sin => g.call(Fun::Cos, a),
                    Fun::Cos => {
                        let s = g.call(Fun::Sin, a);
                        g.neg(s)
                    }
                    Fun::Tan => {
                        let one = g.num(1.0);
                        let t2 = g.powi(n, 2);
                        g.add(one, t2)
                    }
                    Fun::Sqrt => {
                        let two = g.num(2.0);
                        let den = g.mul(two, n);
                        let one = g.num(1.0);
                        g.div(one, den)
                    }
                    Fun::Exp => n,
                    // sech² a = 1 − tanh² a, finite for every a.
                    Fun::Tanh => {
                        let one = g.num(1.0);
                        let t2 = g.powi(n, 2);
                        g.sub(one, t2)
                    }
                    Fun::Ln => {
                        let one = g.num(1.0);
                        g.div(one, a)
                    }
                    Fun::Abs => g.call(Fun::Sign, a),
                    Fun::Sign | Fun::Step => return g.num(0.0),
                };
                g.mul(outer, da)
            }
            Node::Call2(f, a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                match f {
                    Fun2::Atan2 => {
                        // atan2(y = a, x = b)
                        let t1 = g.mul(b, da);
                        let t2 = g.mul(a, db);
                        let num = g.sub(t1, t2);
                        let a2 = g.powi(a, 2);
                        let b2 = g.powi(b, 2);
                        let den = g.add(a2, b2);
                        g.div(num, den)
                    }
                    Fun2::Min | Fun2::Max => {
                        let (first, second) = if f == Fun2::Min { (b, a) } else { (a, b) };
                        // min: a wins where b − a > 0; max: a wins where a − b > 0.
                        let wa = g.sub(first, second);
                        let sa = g.call(Fun::Step, wa);
                        let wb = g.neg(wa);
                        let sb = g.call(Fun::Step, wb);
                        let t1 = g.mul(sa, da);
                        let t2 = g.mul(sb, db);
                        g.add(t1, t2)
                    }
                    Fun2::Pow => {
                        let ln = g.call(Fun::Ln, a);
                        let t1 = g.mul(db, ln);
                        let ratio = g.div(da, a);
                        let t2 = g.mul(b, ratio);
                        let s = g.add(t1, t2);
                        g.mul(n, s)
                    }
                }
            }
            Node::Table(t, part, a) => {
                let da = d(self, a);
                match part.derivative() {
                    Some(next) if !g.is_zero(da) => {
                        let outer = g.table(t, next, a);
                        g.mul(outer, da)
                    }
                    _ => g.num(0.0),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Env;

    /// Central differences of every function the language has against the symbolic derivative.
    #[test]
    fn derivatives_match_central_differences() {
        let mut g = Graph::new();
        let x = g.leaf(Node::Coord(0));
        let y = g.leaf(Node::Coord(1));
        let xy = g.mul(x, y);
        let exprs = {
            let mut v = Vec::new();
            for f in [
                Fun::Sin,
                Fun::Cos,
                Fun::Tan,
                Fun::Sqrt,
                Fun::Exp,
                Fun::Tanh,
                Fun::Ln,
                Fun::Abs,
            ] {
                v.push(g.call(f, xy));
            }
            for f in [Fun2::Atan2, Fun2::Min, Fun2::Max, Fun2::Pow] {
                v.push(g.call2(f, x, y));
            }
            let q = g.div(x, y);
            v.push(q);
            let p = g.powi(xy, -3);
            v.push(p);
            let s = g.sub(x, y);
            let m = g.mul(s, q);
            v.push(m);
            v
        };
        let mut d = Differentiator::new();
        let dx: Vec<Id> = exprs.iter().map(|&e| d.diff(&mut g, e, x)).collect();
        let dy: Vec<Id> = exprs.iter().map(|&e| d.diff(&mut g, e, y)).collect();
        for (x0, y0) in [(0.7, 1.3), (1.9, 0.4), (0.35, 2.2)] {
            let env = |a: f64, b: f64| Env {
                coords: vec![a, b],
                ..Env::default()
            };
            let h = 1e-6;
            let sym_x = g.eval(&dx, &env(x0, y0));
            let sym_y = g.eval(&dy, &env(x0, y0));
            let f = |a, b| g.eval(&exprs, &env(a, b));
            let (fxp, fxm) = (f(x0 + h, y0), f(x0 - h, y0));
            let (fyp, fym) = (f(x0, y0 + h), f(x0, y0 - h));
            for i in 0..exprs.len() {
                let fd_x = (fxp[i] - fxm[i]) / (2.0 * h);
                let fd_y = (fyp[i] - fym[i]) / (2.0 * h);
                let tol = 1e-6 * (1.0 + fd_x.abs().max(fd_y.abs()));
                assert!(
                    (sym_x[i] - fd_x).abs() < tol,
                    "d/dx of {i}: {} vs {fd_x}",
                    sym_x[i]
                );
                assert!(
                    (sym_y[i] - fd_y).abs() < tol,
                    "d/dy of {i}: {} vs {fd_y}",
                    sym_y[i]
                );
            }
        }
    }

    #[test]
    fn derivative_of_a_constant_expression_is_zero() {
        let mut g = Graph::new();
        let x = g.leaf(Node::Coord(0));
        let p = g.leaf(Node::Param(0));
        let s = g.call(Fun::Sin, p);
        let mut d = Differentiator::new();
        let ds = d.diff(&mut g, s, x);
        assert!(g.is_zero(ds));
    }
}
