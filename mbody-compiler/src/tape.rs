//! The instruction tape: the graph outputs of one function as a flat list of `f64` operations on
//! numbered slots, run by a loop instead of compiled.
//!
//! A tape reads the same graph, after the same hash-consing (so after the same common
//! subexpression elimination), as the Rust emitter: the nodes that an output reaches, in arena
//! order, which is a topological order. Every operation is the one the emitter writes for that
//! node, with the same `f64` functions, so a tape computes the generated code's numbers.
//!
//! Slots hold, in order, the leaves ([`Leaves`]: parameters, `t`, `q`, `q̇`, `u`, `u̇`, the
//! multipliers `λ` of the constraint equations (the placeholders `Local(i)`), a zero and
//! every constant of the model's tapes), then the results of the operations: operation `k` of a
//! tape writes slot `base + k`. Leaves are written by the caller; a tape only writes its results.

use crate::functions::Arg;
use crate::graph::{Fun, Fun2, Graph, Id, Node, apply, apply2};
use crate::pchip::{Knot, Part};
use mbody_core::table;
use std::collections::HashMap;

/// One operation; its operands are slot numbers, its result goes to the next slot.
#[derive(Debug, Clone, Copy)]
enum Op {
    Add(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    PowI(u32, i32),
    Call(Fun, u32),
    Call2(Fun2, u32, u32),
    Table(u16, Part, u32),
}

/// Where the leaves of a model live among the slots, and the constants its tapes read.
#[derive(Debug, Clone)]
pub struct Leaves {
    pub params: usize,
    pub coords: usize,
    pub inputs: usize,
    /// Constraint equations, one multiplier each.
    pub equations: usize,
    /// Constant values by node, each with its slot.
    constants: HashMap<Id, u32>,
    values: Vec<f64>,
}

impl Leaves {
    pub fn new(params: usize, coords: usize, inputs: usize, equations: usize) -> Self {
        Self {
            params,
            coords,
            inputs,
            equations,
            constants: HashMap::new(),
            values: Vec::new(),
        }
    }

    /// First slot of an argument.
    pub fn start(&self, a: Arg) -> usize {
        let (n, m) = (self.coords, self.inputs);
        self.params
            + match a {
                Arg::T => 0,
                Arg::Q => 1,
                Arg::Qd => 1 + n,
                Arg::U => 1 + 2 * n,
                Arg::Ud => 1 + 2 * n + m,
                Arg::Lambda => 1 + 2 * n + 2 * m,
            }
    }

    /// The slot that always holds zero.
    pub fn zero(&self) -> usize {
        self.start(Arg::Lambda) + self.equations
    }

    /// Number of leaf slots so far: the results of a tape start here.
    pub fn len(&self) -> usize {
        self.zero() + 1 + self.values.len()
    }

    /// Writes the zero and the constants into their slots.
    pub fn write_constants(&self, slots: &mut [f64]) {
        let z = self.zero();
        slots[z] = 0.0;
        slots[z + 1..z + 1 + self.values.len()].copy_from_slice(&self.values);
    }

    /// The slot of a leaf in a function with arguments `args`. A placeholder, or a variable the
    /// function does not take (which its generated code could not read), reads zero.
    fn slot(&mut self, g: &Graph, id: Id, args: &[Arg]) -> u32 {
        let has = |a: Arg| args.contains(&a);
        let s = match g.node(id) {
            Node::Const(bits) => {
                let next = self.len() as u32;
                if let Some(&s) = self.constants.get(&id) {
                    return s;
                }
                self.constants.insert(id, next);
                self.values.push(f64::from_bits(bits));
                return next;
            }
            Node::Param(k) => k as usize,
            Node::Time if has(Arg::T) => self.start(Arg::T),
            Node::Coord(k) if has(Arg::Q) => self.start(Arg::Q) + k as usize,
            Node::Rate(k) if has(Arg::Qd) => self.start(Arg::Qd) + k as usize,
            Node::Input(k) if has(Arg::U) => self.start(Arg::U) + k as usize,
            Node::InputRate(k) if has(Arg::Ud) => self.start(Arg::Ud) + k as usize,
            Node::Local(k) if has(Arg::Lambda) && (k as usize) < self.equations => {
                self.start(Arg::Lambda) + k as usize
            }
            _ => self.zero(),
        };
        s as u32
    }
}

/// The operations of one function and the slot of each of its outputs.
#[derive(Debug, Clone)]
pub struct Tape {
    ops: Vec<Op>,
    /// First result slot, after every leaf.
    base: u32,
    outputs: Vec<u32>,
}

/// The nodes that `outputs` reach, in arena order.
fn reached(g: &Graph, outputs: &[Id]) -> Vec<Id> {
    let size = outputs.iter().map(|i| i.0 as usize + 1).max().unwrap_or(0);
    let mut seen = vec![false; size];
    let mut stack = outputs.to_vec();
    while let Some(n) = stack.pop() {
        if !std::mem::replace(&mut seen[n.0 as usize], true) {
            stack.extend(g.node(n).args());
        }
    }
    (0..size as u32)
        .map(Id)
        .filter(|i| seen[i.0 as usize])
        .collect()
}

/// Registers the constants that `outputs` read, so that every tape of a model can share one leaf
/// layout. Call for every function before [`Tape::build`].
pub fn collect_constants(g: &Graph, outputs: &[Id], leaves: &mut Leaves) {
    for id in reached(g, outputs) {
        if matches!(g.node(id), Node::Const(_)) {
            leaves.slot(g, id, &[]);
        }
    }
}

impl Tape {
    /// The tape of a function with arguments `args` computing `outputs`. Its constants must have
    /// been collected into `leaves`.
    pub fn build(g: &Graph, outputs: &[Id], args: &[Arg], leaves: &mut Leaves) -> Tape {
        let base = leaves.len() as u32;
        let mut slot: HashMap<Id, u32> = HashMap::new();
        let mut ops = Vec::new();
        for id in reached(g, outputs) {
            let s = |a: Id| slot[&a];
            let op = match g.node(id) {
                Node::Add(a, b) => Op::Add(s(a), s(b)),
                Node::Mul(a, b) => Op::Mul(s(a), s(b)),
                Node::Div(a, b) => Op::Div(s(a), s(b)),
                Node::Neg(a) => Op::Neg(s(a)),
                Node::PowI(a, n) => Op::PowI(s(a), n),
                Node::Call(f, a) => Op::Call(f, s(a)),
                Node::Call2(f, a, b) => Op::Call2(f, s(a), s(b)),
                Node::Table(t, part, a) => Op::Table(t, part, s(a)),
                Node::Const(_)
                | Node::Param(_)
                | Node::Coord(_)
                | Node::Rate(_)
                | Node::Input(_)
                | Node::InputRate(_)
                | Node::Time
                | Node::Local(_) => {
                    let leaf = leaves.slot(g, id, args);
                    slot.insert(id, leaf);
                    continue;
                }
            };
            ops.push(op);
            slot.insert(id, base + ops.len() as u32 - 1);
        }
        debug_assert_eq!(
            base as usize,
            leaves.len(),
            "constants were collected first"
        );
        let outputs = outputs.iter().map(|o| slot[o]).collect();
        Tape { ops, base, outputs }
    }

    /// Number of slots the tape needs.
    pub fn slots(&self) -> usize {
        self.base as usize + self.ops.len()
    }

    /// Number of outputs.
    pub fn len(&self) -> usize {
        self.outputs.len()
    }

    /// Number of operations.
    pub fn operations(&self) -> usize {
        self.ops.len()
    }

    /// Runs the tape on `slots` (at least [`Tape::slots`] long, leaves written) with the knots
    /// of the graph's tables and writes its outputs into `out` (exactly [`Tape::len`] long).
    /// Tables are evaluated by `mbody_core::table`, as in the generated code.
    pub fn run(&self, slots: &mut [f64], tables: &[Vec<Knot>], out: &mut [f64]) {
        let base = self.base as usize;
        let slots = &mut slots[..base + self.ops.len()];
        for (k, op) in self.ops.iter().enumerate() {
            let x = |i: u32| slots[i as usize];
            slots[base + k] = match *op {
                Op::Add(a, b) => x(a) + x(b),
                Op::Mul(a, b) => x(a) * x(b),
                Op::Div(a, b) => x(a) / x(b),
                Op::Neg(a) => -x(a),
                Op::PowI(a, n) => x(a).powi(n),
                Op::Call(f, a) => apply(f, x(a)),
                Op::Call2(f, a, b) => apply2(f, x(a), x(b)),
                Op::Table(t, part, a) => {
                    let k = &tables[t as usize];
                    match part {
                        Part::Integral => table::integral(k, x(a)),
                        Part::Value => table::value(k, x(a)),
                        Part::Slope => table::slope(k, x(a)),
                        Part::Curvature => table::curvature(k, x(a)),
                        Part::Third => table::third(k, x(a)),
                    }
                }
            };
        }
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = slots[s as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Env;

    /// Every kind of node, against the graph's own evaluator.
    #[test]
    fn a_tape_computes_what_the_graph_evaluates() {
        let mut g = Graph::new();
        let p = g.leaf(Node::Param(1));
        let t = g.leaf(Node::Time);
        let q0 = g.leaf(Node::Coord(0));
        let q1 = g.leaf(Node::Coord(1));
        let r1 = g.leaf(Node::Rate(1));
        let u = g.leaf(Node::Input(0));
        let ud = g.leaf(Node::InputRate(0));
        let c = g.num(2.5);
        let s = g.call(Fun::Sin, q0);
        let a = g.mul(s, p);
        let b = g.div(a, q1);
        let n = g.neg(b);
        let w = g.powi(n, 3);
        let x = g.call2(Fun2::Atan2, w, r1);
        let y = g.add(x, c);
        let z = g.call2(Fun2::Max, y, u);
        let sign = g.call(Fun::Sign, ud);
        let tt = g.mul(t, sign);
        let outputs = [z, tt, q1, c, s];
        let env = Env {
            params: vec![7.0, 1.3],
            coords: vec![0.4, -0.8],
            rates: vec![0.0, 2.0],
            inputs: vec![0.1],
            input_rates: vec![-0.2],
            time: 0.7,
            locals: Vec::new(),
        };
        let want = g.eval(&outputs, &env);

        let args = [Arg::T, Arg::Q, Arg::Qd, Arg::U, Arg::Ud];
        let mut leaves = Leaves::new(2, 2, 1, 0);
        collect_constants(&g, &outputs, &mut leaves);
        let tape = Tape::build(&g, &outputs, &args, &mut leaves);
        assert_eq!(tape.operations(), 10);
        let mut slots = vec![f64::NAN; tape.slots()];
        leaves.write_constants(&mut slots);
        slots[..2].copy_from_slice(&env.params);
        slots[leaves.start(Arg::T)] = env.time;
        let q = leaves.start(Arg::Q);
        slots[q..q + 2].copy_from_slice(&env.coords);
        let qd = leaves.start(Arg::Qd);
        slots[qd..qd + 2].copy_from_slice(&env.rates);
        slots[leaves.start(Arg::U)] = env.inputs[0];
        slots[leaves.start(Arg::Ud)] = env.input_rates[0];
        let mut got = vec![f64::NAN; tape.len()];
        tape.run(&mut slots, g.tables(), &mut got);
        assert_eq!(got, want);
    }

    /// Every part of a table's interpolant, run by `mbody_core::table` on the tape and by the
    /// compiler's own copy in the graph: inside, on the knots and beyond both ends.
    #[test]
    fn table_parts_agree_with_the_graphs_evaluation() {
        let mut g = Graph::new();
        let pts = [(-1.0, -3.0), (0.0, 0.0), (0.3, 0.2), (1.0, 4.0), (2.5, 4.5)];
        let t = g.add_table(crate::pchip::knots(&pts).expect("finite"));
        let x = g.leaf(Node::Coord(0));
        let parts = [
            Part::Integral,
            Part::Value,
            Part::Slope,
            Part::Curvature,
            Part::Third,
        ];
        let outputs: Vec<Id> = parts.iter().map(|&p| g.table(t, p, x)).collect();
        let mut leaves = Leaves::new(0, 1, 0, 0);
        collect_constants(&g, &outputs, &mut leaves);
        let tape = Tape::build(&g, &outputs, &[Arg::Q], &mut leaves);
        for q in [-2.0, -1.0, -0.4, 0.0, 0.1, 0.3, 0.99, 1.0, 2.0, 2.5, 3.0] {
            let env = Env {
                coords: vec![q],
                ..Env::default()
            };
            let want = g.eval(&outputs, &env);
            let mut slots = vec![f64::NAN; tape.slots()];
            leaves.write_constants(&mut slots);
            slots[leaves.start(Arg::Q)] = q;
            let mut got = vec![f64::NAN; tape.len()];
            tape.run(&mut slots, g.tables(), &mut got);
            assert_eq!(got, want, "at {q}");
        }
    }

    /// A variable that a function does not take reads zero, like a placeholder in the emitter.
    #[test]
    fn variables_outside_the_arguments_read_zero() {
        let mut g = Graph::new();
        let q = g.leaf(Node::Coord(0));
        let r = g.leaf(Node::Rate(0));
        let e = g.add(q, r);
        let mut leaves = Leaves::new(0, 1, 0, 0);
        collect_constants(&g, &[e], &mut leaves);
        let tape = Tape::build(&g, &[e], &[Arg::Q], &mut leaves);
        let mut slots = vec![5.0; tape.slots()];
        leaves.write_constants(&mut slots);
        slots[leaves.start(Arg::Q)] = 1.5;
        let mut out = [0.0];
        tape.run(&mut slots, g.tables(), &mut out);
        assert_eq!(out, [1.5]);
    }
}
