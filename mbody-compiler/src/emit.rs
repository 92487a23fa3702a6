//! Code generation: graph outputs to flat `let` chains of plain `f64` arithmetic.
//!
//! Nodes are emitted in arena order, which is a topological order (a node is interned after its
//! operands). A node used more than once, or that would nest deeper than [`MAX_INLINE_DEPTH`], gets
//! its own `let`; a node used once is written inline in its user. Nothing allocates.

use crate::graph::{Fun, Fun2, Graph, Id, Node};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

/// Deepest inline nesting before a subexpression is bound to a `let`.
const MAX_INLINE_DEPTH: usize = 6;

/// How leaves are read in the generated function.
pub struct Leaves<'a> {
    pub params: &'a [syn::Ident],
    pub coords: usize,
    pub inputs: usize,
    /// Constraint equations: the placeholder `Local(i)` is the multiplier `lambda_i`.
    pub equations: usize,
    /// The knots of each table, as an expression of type `&[[f64; 4]]`.
    pub tables: &'a [TokenStream],
}

/// The statements computing `outputs` and an expression for each, plus the operation count.
pub struct Emitted {
    pub body: TokenStream,
    pub outputs: Vec<TokenStream>,
    /// Which outputs are the constant zero.
    pub zero: Vec<bool>,
    pub operations: usize,
    /// Which of q, qd, u, ud and t the code reads.
    pub uses: Uses,
}

/// Which elements of `q`, `qd`, `u`, `ud`, `lambda`, and whether `t`, the code reads.
#[derive(Default, Clone)]
pub struct Uses {
    pub q: Vec<bool>,
    pub qd: Vec<bool>,
    pub u: Vec<bool>,
    pub ud: Vec<bool>,
    pub lambda: Vec<bool>,
    pub t: bool,
}

pub fn emit(g: &Graph, outputs: &[Id], leaves: &Leaves) -> Emitted {
    let outputs_ids = outputs;
    let size = outputs.iter().map(|i| i.0 as usize + 1).max().unwrap_or(0);
    let mut reached = vec![false; size];
    let mut uses = vec![0usize; size];
    let mut stack: Vec<Id> = outputs.to_vec();
    for o in outputs {
        uses[o.0 as usize] += 1;
    }
    while let Some(n) = stack.pop() {
        if std::mem::replace(&mut reached[n.0 as usize], true) {
            continue;
        }
        let node = g.node(n);
        for a in node.args() {
            uses[a.0 as usize] += 1;
            // `sign` reads its operand twice.
            if matches!(node, Node::Call(Fun::Sign, _)) {
                uses[a.0 as usize] += 1;
            }
            stack.push(a);
        }
    }
    let mut e = Emitter {
        leaves,
        expr: vec![None; size],
        depth: vec![0; size],
        body: TokenStream::new(),
        operations: 0,
        uses: Uses {
            q: vec![false; leaves.coords],
            qd: vec![false; leaves.coords],
            u: vec![false; leaves.inputs],
            ud: vec![false; leaves.inputs],
            lambda: vec![false; leaves.equations],
            t: false,
        },
    };
    for i in 0..size {
        if !reached[i] {
            continue;
        }
        let id = Id(i as u32);
        let node = g.node(id);
        let (tokens, depth) = e.node(node);
        if !node.is_leaf() {
            e.operations += 1;
        }
        let bind = !node.is_leaf() && (uses[i] > 1 || depth > MAX_INLINE_DEPTH);
        if bind {
            let v = format_ident!("v{}", i);
            e.body.extend(quote! { let #v = #tokens; });
            e.expr[i] = Some(quote! { #v });
            e.depth[i] = 0;
        } else {
            e.expr[i] = Some(tokens);
            e.depth[i] = depth;
        }
    }
    let outputs = outputs
        .iter()
        .map(|o| e.expr[o.0 as usize].clone().unwrap_or_default())
        .collect();
    Emitted {
        body: e.body,
        outputs,
        zero: outputs_ids.iter().map(|&o| g.is_zero(o)).collect(),
        operations: e.operations,
        uses: e.uses,
    }
}

struct Emitter<'a> {
    leaves: &'a Leaves<'a>,
    expr: Vec<Option<TokenStream>>,
    depth: Vec<usize>,
    body: TokenStream,
    operations: usize,
    uses: Uses,
}

pub fn float(v: f64) -> TokenStream {
    if v.is_nan() {
        quote! { f64::NAN }
    } else if v.is_infinite() {
        if v > 0.0 {
            quote! { f64::INFINITY }
        } else {
            quote! { f64::NEG_INFINITY }
        }
    } else {
        let l = Literal::f64_suffixed(v.abs());
        if v.is_sign_negative() {
            quote! { (-#l) }
        } else {
            quote! { #l }
        }
    }
}

impl Emitter<'_> {
    fn arg(&self, a: Id) -> (TokenStream, usize) {
        (
            self.expr[a.0 as usize].clone().unwrap_or_default(),
            self.depth[a.0 as usize],
        )
    }

    fn node(&mut self, node: Node) -> (TokenStream, usize) {
        let leaf = |t: TokenStream| (t, 0);
        match node {
            Node::Const(bits) => leaf(float(f64::from_bits(bits))),
            Node::Param(k) => {
                let f = &self.leaves.params[k as usize];
                leaf(quote! { p.#f })
            }
            Node::Coord(k) => {
                self.uses.q[k as usize] = true;
                leaf(var("q", k))
            }
            Node::Rate(k) => {
                self.uses.qd[k as usize] = true;
                leaf(var("qd", k))
            }
            Node::Input(k) => {
                self.uses.u[k as usize] = true;
                leaf(var("u", k))
            }
            Node::InputRate(k) => {
                self.uses.ud[k as usize] = true;
                leaf(var("ud", k))
            }
            Node::Time => {
                self.uses.t = true;
                leaf(quote! { t })
            }
            // The only placeholders that reach an output are the multipliers of the geometric
            // stiffness; any other would read zero, as in the tape.
            Node::Local(k) if (k as usize) < self.leaves.equations => {
                self.uses.lambda[k as usize] = true;
                leaf(var("lambda", k))
            }
            Node::Local(_) => leaf(quote! { 0.0f64 }),
            Node::Add(a, b) => {
                let ((x, dx), (y, dy)) = (self.arg(a), self.arg(b));
                (quote! { (#x + #y) }, dx.max(dy) + 1)
            }
            Node::Mul(a, b) => {
                let ((x, dx), (y, dy)) = (self.arg(a), self.arg(b));
                (quote! { (#x * #y) }, dx.max(dy) + 1)
            }
            Node::Div(a, b) => {
                let ((x, dx), (y, dy)) = (self.arg(a), self.arg(b));
                (quote! { (#x / #y) }, dx.max(dy) + 1)
            }
            Node::Neg(a) => {
                let (x, dx) = self.arg(a);
                (quote! { (-#x) }, dx + 1)
            }
            Node::PowI(a, n) => {
                let (x, dx) = self.arg(a);
                let t = if n == 2 {
                    quote! { f64::powi(#x, 2) }
                } else {
                    let n = Literal::i32_unsuffixed(n);
                    quote! { f64::powi(#x, #n) }
                };
                (t, dx + 1)
            }
            Node::Call(f, a) => {
                let (x, dx) = self.arg(a);
                let t = match f {
                    Fun::Sin => quote! { f64::sin(#x) },
                    Fun::Cos => quote! { f64::cos(#x) },
                    Fun::Tan => quote! { f64::tan(#x) },
                    Fun::Sqrt => quote! { f64::sqrt(#x) },
                    Fun::Exp => quote! { f64::exp(#x) },
                    Fun::Tanh => quote! { f64::tanh(#x) },
                    Fun::Ln => quote! { f64::ln(#x) },
                    Fun::Abs => quote! { f64::abs(#x) },
                    Fun::Step => quote! { (if #x > 0.0f64 { 1.0f64 } else { 0.0f64 }) },
                    Fun::Sign => quote! {
                        (if #x > 0.0f64 { 1.0f64 } else if #x < 0.0f64 { -1.0f64 } else { 0.0f64 })
                    },
                };
                (t, dx + 1)
            }
            Node::Call2(f, a, b) => {
                let ((x, dx), (y, dy)) = (self.arg(a), self.arg(b));
                let t = match f {
                    Fun2::Atan2 => quote! { f64::atan2(#x, #y) },
                    Fun2::Min => quote! { f64::min(#x, #y) },
                    Fun2::Max => quote! { f64::max(#x, #y) },
                    Fun2::Pow => quote! { f64::powf(#x, #y) },
                };
                (t, dx.max(dy) + 1)
            }
            Node::Table(k, part, a) => {
                let (x, dx) = self.arg(a);
                let knots = &self.leaves.tables[k as usize];
                let f = format_ident!("{}", part.runtime_name());
                (quote! { ::mbody::core::table::#f(#knots, #x) }, dx + 1)
            }
        }
    }
}

pub fn var(prefix: &str, k: u16) -> TokenStream {
    let v = format_ident!("{}_{}", prefix, k);
    quote! { #v }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Fun;

    fn leaves() -> Leaves<'static> {
        Leaves {
            params: &[],
            coords: 2,
            inputs: 0,
            equations: 0,
            tables: &[],
        }
    }

    #[test]
    fn shared_nodes_get_one_let_and_single_uses_are_inlined() {
        let mut g = Graph::new();
        let x = g.leaf(Node::Coord(0));
        let y = g.leaf(Node::Coord(1));
        let s = g.call(Fun::Sin, x);
        let a = g.mul(s, y);
        let b = g.add(s, y);
        let e = emit(&g, &[a, b], &leaves());
        let body = e.body.to_string();
        assert_eq!(body.matches("let ").count(), 1, "{body}");
        assert!(body.contains("f64 :: sin (q_0)"), "{body}");
        // Operands are in canonical (arena) order: y was interned before sin(x).
        assert_eq!(
            e.outputs[0].to_string(),
            format!("(q_1 * {})", format_ident!("v{}", s.0))
        );
        assert_eq!(e.operations, 3);
        assert_eq!(e.uses.q, vec![true, true]);
        assert_eq!(e.zero, vec![false, false]);
    }

    #[test]
    fn long_chains_are_cut_into_lets() {
        let mut g = Graph::new();
        let mut e = g.leaf(Node::Coord(0));
        for _ in 0..40 {
            e = g.call(Fun::Sin, e);
        }
        let out = emit(&g, &[e], &leaves());
        let lets = out.body.to_string().matches("let ").count();
        // Inline nesting stays within the limit: one let per MAX_INLINE_DEPTH + 1 levels.
        assert_eq!(lets, 40 / (MAX_INLINE_DEPTH + 1));
    }

    #[test]
    fn constants_are_plain_literals() {
        assert_eq!(float(2.5).to_string(), "2.5f64");
        assert_eq!(float(-2.5).to_string(), "(- 2.5f64)");
        assert_eq!(float(f64::INFINITY).to_string(), "f64 :: INFINITY");
    }
}
