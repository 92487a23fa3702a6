//! Assembly of the closed loops at compile time, and the checks on their structure, all with the
//! default parameters.
//!
//! **Scaling.** Rows and coordinates are made dimensionless with the model's characteristic
//! length `L` (see [`Loops::length_scale`]): a row in m^k is divided by `L^k`, a coordinate in
//! m^k is measured in units of `L^k`, so the scaled residual `r̃ = S_r Φ` and Jacobian
//! `J̃ = S_r Φ_q S_c` weigh a radian of a coordinate like a displacement of `L`. `L` is the
//! largest distance between two points of the model (body centres and named points) at the
//! written reference: a turn by one radian moves the far end of the largest lever by about `L`,
//! so the entries of `J̃` are of order one however the model is sized; a model whose points all
//! coincide takes `L = 1 m`.
//!
//! **Assembly.** Gauss–Newton from the written reference values with minimum-norm steps,
//! `x ← x − J̃⁺ r̃` (the pseudo-inverse by the SVD, singular values below [`RANK_TOL`] of the
//! largest dropped), halved until `|r̃|` decreases: each step is the smallest change of the
//! coordinates that closes the loops to first order, so the branch nearest to the written values
//! is kept (an open four-bar stays open, a crossed one crossed). A coordinate marked `held` keeps
//! its written value: its column of `J̃` is left out of the steps (`x_k` fixed), so the others
//! close the loops around it (the frame's attitude held, say, where the smallest change of all
//! coordinates would turn the frame rather than the links). Only the steps hold it; the rank and
//! the degrees of freedom are the mechanism's.
//! Converged when every `|r̃_i| ≤` [`ASSEMBLED`], within [`MAX_ITERATIONS`]; the assembled values
//! become the model's reference configuration. Otherwise the configuration nearest to closing
//! is sought from where it stopped (Levenberg–Marquardt on `|r̃|²`), and each loop still open
//! there is reported with its miss, in the model's own terms.
//!
//! **Rank.** The rank of `J̃` at the reference, relative tolerance [`RANK_TOL`], counts the
//! independent constraint equations: `dof = n − rank`. A rank below the number of equations is
//! told apart by probing: a step of [`PROBE_STEP`] along each direction of the null space of `J̃`
//! (both signs), assembled again, and the rank taken there. A drop that every nearby assembled
//! configuration shares is redundancy: the left null vectors of `J̃` there combine the dependent
//! equations, and the loops whose rows carry them are named. A drop at the reference only is a
//! toggle (dead-centre) position: the configuration space branches there. `dof = 0` is an error:
//! nothing could move.

use crate::diag::Diagnostic;
use crate::graph::{Env, Id};
use crate::loops::{Kind, Loop};
use crate::lower::Model;
use crate::svd::svd;
use crate::units::Dim;

/// Largest `|r̃_i|` of an assembled configuration: `10⁻¹²` of the model's size, some ten
/// thousand roundings of the evaluation.
pub const ASSEMBLED: f64 = 1e-12;

/// Most Gauss–Newton iterations; a regular configuration converges quadratically in a handful,
/// a singular one (a toggle) linearly, halving its error per step.
pub const MAX_ITERATIONS: usize = 100;

/// Relative tolerance of the rank: singular values of `J̃` at most this times the largest count
/// as zero. Far above the rounding of `J̃` (about 10⁻¹⁶) and of an assembled configuration, far
/// below the smallest singular value a sound mechanism has at a distance `10⁻⁸ L` from a toggle.
pub const RANK_TOL: f64 = 1e-8;

/// The step of the probes along the null space, in scaled coordinates: `10⁻³ L` or a
/// milliradian, far above [`RANK_TOL`] so that a toggle's rank is full there, small enough to
/// stay on the branch.
pub const PROBE_STEP: f64 = 1e-3;

/// Most iterations of the search for the configuration nearest to closing.
const MAX_CLOSEST_ITERATIONS: usize = 2000;

/// Scaled residual above which a loop counts as open when assembly fails.
const OPEN: f64 = 1e-9;

/// Scaled component above which a row carries a left null vector (of unit length).
const CARRIES: f64 = 1e-6;

/// The scaled constraint equations of a model, evaluated on its graph.
struct Scaled<'m> {
    model: &'m Model,
    outputs: Vec<Id>,
    env: Env,
    rows: usize,
    cols: usize,
    row_scale: Vec<f64>,
    coord_scale: Vec<f64>,
    /// The coordinates marked `held`, which no step moves.
    held: Vec<bool>,
}

impl Scaled<'_> {
    /// `r̃(q)` and `J̃(q)` (column-major).
    fn eval(&mut self, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
        self.env.coords = q.to_vec();
        let v = self.model.graph.eval(&self.outputs, &self.env);
        let (m, n) = (self.rows, self.cols);
        let r = (0..m).map(|i| v[i] * self.row_scale[i]).collect();
        let j = (0..m * n)
            .map(|k| v[m + k] * self.row_scale[k % m] * self.coord_scale[k / m])
            .collect();
        (r, j)
    }

    /// `J̃` with the held coordinates' columns zeroed: the Jacobian of the steps.
    fn steps_jacobian(&self, mut j: Vec<f64>) -> Vec<f64> {
        for (k, column) in j.chunks_mut(self.rows).enumerate() {
            if self.held[k] {
                column.fill(0.0);
            }
        }
        j
    }

    /// Gauss–Newton with minimum-norm steps from `q0`: the assembled configuration and the
    /// iterations taken, or the last configuration reached.
    fn assemble(&mut self, q0: &[f64]) -> Result<(Vec<f64>, usize), Vec<f64>> {
        let norm = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut q = q0.to_vec();
        let (mut r, mut j) = self.eval(&q);
        for it in 0..=MAX_ITERATIONS {
            if r.iter().all(|x| x.abs() <= ASSEMBLED) {
                return Ok((q, it));
            }
            let f0 = norm(&r);
            if it == MAX_ITERATIONS || !f0.is_finite() {
                break;
            }
            let dx = svd(&self.steps_jacobian(j), self.rows, self.cols).solve(&r, RANK_TOL);
            let mut t = 1.0;
            let mut step = None;
            for _ in 0..40 {
                let qn: Vec<f64> = (0..self.cols)
                    .map(|k| q[k] - t * self.coord_scale[k] * dx[k])
                    .collect();
                let (rn, jn) = self.eval(&qn);
                if norm(&rn) < f0 {
                    step = Some((qn, rn, jn));
                    break;
                }
                t *= 0.5;
            }
            let Some((qn, rn, jn)) = step else { break };
            (q, r, j) = (qn, rn, jn);
        }
        Err(q)
    }

    /// The configuration nearest to closing from `q0`: a local minimum of `|r̃|²` by
    /// Levenberg–Marquardt (`x ← x − (J̃ᵀJ̃ + μ I)⁻¹ J̃ᵀ r̃`, `μ` divided by 3 after a step that
    /// lowers `|r̃|`, multiplied by 4 after one that does not). Where the loops cannot close,
    /// Gauss–Newton's steps grow without bound along the directions in which `J̃` vanishes at
    /// the minimum (a linkage stretched straight); the damping keeps them short.
    fn closest(&mut self, q0: &[f64]) -> Vec<f64> {
        let norm2 = |r: &[f64]| r.iter().map(|x| x * x).sum::<f64>();
        let mut q = q0.to_vec();
        let (mut r, mut j) = self.eval(&q);
        let mut f = norm2(&r);
        let mut mu = 1e-3;
        for _ in 0..MAX_CLOSEST_ITERATIONS {
            if !f.is_finite() || f == 0.0 || mu > 1e20 {
                break;
            }
            let dx =
                svd(&self.steps_jacobian(j.clone()), self.rows, self.cols).solve_damped(&r, mu);
            let qn: Vec<f64> = (0..self.cols)
                .map(|k| q[k] - self.coord_scale[k] * dx[k])
                .collect();
            let (rn, jn) = self.eval(&qn);
            let fnew = norm2(&rn);
            if fnew < f {
                let small = f - fnew <= 1e-15 * f;
                (q, r, j, f) = (qn, rn, jn, fnew);
                mu /= 3.0;
                if small {
                    break;
                }
            } else {
                mu *= 4.0;
            }
        }
        q
    }

    /// The rank of `J̃(q)`.
    fn rank(&mut self, q: &[f64]) -> usize {
        let (_, j) = self.eval(q);
        svd(&j, self.rows, self.cols).rank(RANK_TOL)
    }

    /// Unit left null vectors of `J̃(q)`: the combinations of rows that vanish.
    fn left_null(&mut self, q: &[f64]) -> Vec<Vec<f64>> {
        let (_, j) = self.eval(q);
        let (m, n) = (self.rows, self.cols);
        let jt: Vec<f64> = (0..m * n).map(|k| j[k / n + (k % n) * m]).collect();
        svd(&jt, n, m).null_space(RANK_TOL)
    }
}

/// Assembles the loops of `model` and checks their structure; on success the assembled values
/// become the coordinates' reference values.
pub fn assemble(model: &mut Model, errors: &mut Vec<Diagnostic>) {
    let n = model.coords.len();
    let written: Vec<f64> = model.coords.iter().map(|c| c.default).collect();
    model.loops.written = written.clone();
    model.loops.assembled = written.clone();
    model.loops.dof = n;
    let m = model.loops.phi.len();
    if m == 0 {
        for c in &model.coords {
            if let Some(at) = c.held {
                errors.push(
                    Diagnostic::new(
                        at,
                        format!(
                            "`{}` is held for the assembly of closed loops, and this model has none",
                            c.name
                        ),
                    )
                    .with_hint("`held` keeps a coordinate at its written value while `join` and `constraint` statements are closed; without them, remove it"),
                );
            }
        }
        return;
    }
    let held: Vec<bool> = model.coords.iter().map(|c| c.held.is_some()).collect();
    let params: Vec<f64> = model.params.iter().map(|p| p.default).collect();
    let length = characteristic_length(model, &params, &written);
    let row_scale: Vec<f64> = (0..m)
        .map(|i| {
            let l = &model.loops.loops[model.loops.loop_of(i)];
            length.powi(-l.length_power)
        })
        .collect();
    let coord_scale: Vec<f64> = model
        .coords
        .iter()
        .map(|c| match c.dim {
            Dim([0, k, 0]) => length.powi(k),
            _ => 1.0,
        })
        .collect();
    let mut outputs = model.loops.phi.clone();
    outputs.extend(&model.loops.jacobian);
    let mut s = Scaled {
        model,
        outputs,
        env: Env {
            params,
            ..Env::default()
        },
        rows: m,
        cols: n,
        row_scale: row_scale.clone(),
        coord_scale: coord_scale.clone(),
        held,
    };
    let (q, iterations) = match s.assemble(&written) {
        Ok(a) => a,
        Err(q) => {
            let q = s.closest(&q);
            let (r, _) = s.eval(&q);
            misses(s.model, &r, &row_scale, errors);
            return;
        }
    };
    let rank = s.rank(&q);
    if rank < m {
        classify(&mut s, &q, rank, errors);
        return;
    }
    let loops = &s.model.loops.loops;
    if rank >= n {
        let last = &loops[loops.len() - 1];
        errors.push(
            Diagnostic::new(
                last.span,
                format!(
                    "the loops remove every degree of freedom: {n} coordinate{}, {rank} independent constraint equations",
                    if n == 1 { "" } else { "s" }
                ),
            )
            .with_hint("a mechanism needs more coordinates than independent constraints: add a coordinate or remove a joint"),
        );
        return;
    }
    let moved = (0..n)
        .map(|j| (j, q[j] - written[j]))
        .filter(|&(j, d)| (d / coord_scale[j]).abs() > ASSEMBLED)
        .collect();
    let lp = &mut model.loops;
    lp.length_scale = length;
    lp.row_scale = row_scale;
    lp.coord_scale = coord_scale;
    lp.assembled = q.clone();
    lp.moved = moved;
    lp.iterations = iterations;
    lp.rank = rank;
    lp.dof = n - rank;
    for (c, v) in model.coords.iter_mut().zip(q) {
        c.default = v;
    }
}

/// The largest distance between two points of the model at the coordinates `q`, or 1 m.
fn characteristic_length(model: &Model, params: &[f64], q: &[f64]) -> f64 {
    let ids: Vec<Id> = model.points().iter().flat_map(|p| p.2).collect();
    let env = Env {
        params: params.to_vec(),
        coords: q.to_vec(),
        ..Env::default()
    };
    let v = model.graph.eval(&ids, &env);
    let mut largest: f64 = 0.0;
    for a in v.chunks(2) {
        for b in v.chunks(2) {
            let d = (a[0] - b[0]).hypot(a[1] - b[1]);
            if d.is_finite() {
                largest = largest.max(d);
            }
        }
    }
    if largest > 0.0 { largest } else { 1.0 }
}

/// A length with four significant digits, in mm below a metre.
fn length_text(x: f64) -> String {
    if x.abs() < 1.0 {
        format!("{} mm", significant(x * 1e3))
    } else {
        format!("{} m", significant(x))
    }
}

fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// Reports each loop left open at the scaled residual `r` of the closest configuration found.
fn misses(model: &Model, r: &[f64], row_scale: &[f64], errors: &mut Vec<Diagnostic>) {
    let loops = &model.loops.loops;
    let worst = |l: &Loop| {
        r[l.rows.clone()]
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max)
    };
    if let Some(l) = loops
        .iter()
        .find(|l| r[l.rows.clone()].iter().any(|x| !x.is_finite()))
    {
        errors.push(
            Diagnostic::new(
                l.span,
                format!(
                    "the equations of `{}` are not finite at the reference configuration with the default parameters",
                    l.name
                ),
            )
            .with_hint("check the expressions for a division by zero, a square root or logarithm of a negative value, or a zero slider direction"),
        );
        return;
    }
    let mut open: Vec<&Loop> = loops.iter().filter(|l| worst(l) > OPEN).collect();
    if open.is_empty()
        && let Some(l) = loops.iter().max_by(|a, b| worst(a).total_cmp(&worst(b)))
    {
        open.push(l);
    }
    let held: Vec<&str> = model
        .coords
        .iter()
        .filter(|c| c.held.is_some())
        .map(|c| c.name.as_str())
        .collect();
    let hint = if held.is_empty() {
        "the loops are assembled from the coordinates' reference values with the default \
         parameters (Gauss–Newton, minimum-norm steps), and this is as close as they come: \
         check the lengths and pivot points, or give reference values nearer to a closed \
         configuration"
            .to_string()
    } else {
        format!(
            "the loops are assembled from the coordinates' reference values with the default \
             parameters (Gauss–Newton, minimum-norm steps), {} held at {} written value{}, and \
             this is as close as they come: check the lengths and pivot points, give reference \
             values nearer to a closed configuration, or hold fewer coordinates",
            listing(&held),
            if held.len() == 1 { "its" } else { "their" },
            if held.len() == 1 { "" } else { "s" }
        )
    };
    for l in open {
        let raw: Vec<f64> = l.rows.clone().map(|i| r[i] / row_scale[i]).collect();
        let t = &l.texts;
        let message = match l.kind {
            Kind::Pin => {
                let d = length_text(raw[0].hypot(raw[1]));
                format!(
                    "the loop `{}` misses by {d}: {} is {d} from {}",
                    l.name, t[0], t[1]
                )
            }
            Kind::Slider => {
                let d = length_text(raw[0].abs());
                format!(
                    "the loop `{}` misses by {d}: {} is {d} from the line through {} along {}",
                    l.name, t[0], t[1], t[2]
                )
            }
            Kind::Constraint => {
                let miss = match l.length_power {
                    0 => significant(raw[0]),
                    1 => length_text(raw[0]),
                    k => format!("{} m^{k}", significant(raw[0])),
                };
                format!(
                    "the constraint `{}` cannot be met: ({}) − ({}) is {miss} at best",
                    l.name, t[0], t[1]
                )
            }
        };
        errors.push(Diagnostic::new(l.span, message).with_hint(hint.clone()));
    }
}

/// Most names listed in one message.
const LISTED: usize = 8;

/// `` `a` ``, `` `a` and `b` ``, `` `a`, `b` and `c` ``, the first [`LISTED`] and a count.
fn listing(names: &[&str]) -> String {
    let mut quoted: Vec<String> = names
        .iter()
        .take(LISTED)
        .map(|n| format!("`{n}`"))
        .collect();
    if names.len() > LISTED {
        quoted.push(format!("{} more", names.len() - LISTED));
    }
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The loops whose rows carry one of the unit vectors `null` (over the rows).
fn carriers<'l>(loops: &'l [Loop], null: &[Vec<f64>]) -> Vec<&'l Loop> {
    loops
        .iter()
        .filter(|l| {
            null.iter()
                .any(|z| l.rows.clone().any(|i| z[i].abs() > CARRIES))
        })
        .collect()
}

/// Tells redundancy from a toggle position at the assembled `q`, where `J̃` has rank `rank`
/// below its number of rows, and reports which.
fn classify(s: &mut Scaled, q: &[f64], rank: usize, errors: &mut Vec<Diagnostic>) {
    let (m, n) = (s.rows, s.cols);
    let (_, j) = s.eval(q);
    let null = svd(&j, m, n).null_space(RANK_TOL);
    // The least rank drop among the nearby assembled configurations, and where.
    let mut persistent: Option<(usize, Vec<f64>)> = None;
    for z in null.iter().take(4) {
        for sign in [1.0, -1.0] {
            let q0: Vec<f64> = (0..n)
                .map(|k| q[k] + sign * PROBE_STEP * s.coord_scale[k] * z[k])
                .collect();
            let Ok((p, _)) = s.assemble(&q0) else {
                continue;
            };
            let drop = m - s.rank(&p);
            if persistent.as_ref().is_none_or(|(d, _)| drop < *d) {
                persistent = Some((drop, p));
            }
        }
    }
    let (drop, at) = persistent.unwrap_or((m - rank, q.to_vec()));
    let loops = &s.model.loops.loops;
    if drop > 0 {
        let set = carriers(loops, &s.left_null(&at));
        let names: Vec<&str> = set.iter().map(|l| l.name.as_str()).collect();
        let at = set.last().map_or(loops[0].span, |l| l.span);
        errors.push(
            Diagnostic::new(
                at,
                format!(
                    "redundant constraints: the equations of {} are dependent ({m} equations, {} independent, here and at every nearby configuration)",
                    listing(&names),
                    m - drop
                ),
            )
            .with_hint("remove the joint or constraint that repeats the others: a redundant one constrains nothing more and leaves its forces undetermined"),
        );
    } else {
        let set = carriers(loops, &s.left_null(q));
        let names: Vec<&str> = set.iter().map(|l| l.name.as_str()).collect();
        let at = set.first().map_or(loops[0].span, |l| l.span);
        errors.push(
            Diagnostic::new(
                at,
                format!(
                    "the reference configuration is a toggle (dead-centre) position of {} (closing {}): the constraint Jacobian has rank {rank} for {m} equations here and full rank at nearby configurations, so the mechanism can branch here",
                    listing(&names),
                    set.iter().flat_map(|l| &l.bodies).fold(Vec::<&str>::new(), |mut v, b| {
                        if !v.contains(&b.as_str()) {
                            v.push(b);
                        }
                        v
                    }).join(", ")
                ),
            )
            .with_hint("move the reference away from it: change the coordinates' reference values (assembly keeps the branch nearest to them)"),
        );
    }
}
