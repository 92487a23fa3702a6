//! The bench: which coordinates are held, driven, solved and carried; the continuation through
//! the travel by Newton on the square solved block; the exact derivatives `q'`, `q''` at every
//! position and the points' derivatives along the path (see the parent module for the maths).

use nalgebra::{DMatrix, DVector};

use super::error::KinematicsError;
use crate::error::AnalysisError;
use crate::model::{Model, ModelInfo, State};

/// A residual this fraction of the tolerance needs no polishing Newton step.
const POLISHED: f64 = 1e-3;

/// The most positions a travel may ask for.
const MAX_POSITIONS: usize = 1_000_000;

/// The most continuation steps (before halvings) from the start to the travel's first value.
const APPROACH_STEPS: f64 = 64.0;

/// Halvings of a continuation step before the bench gives up on a position.
const MAX_HALVINGS: usize = 16;

/// `|det Φ_d|` relative to the product of the norms of its rows below which `Φ_d` is singular.
const SINGULAR: f64 = 1e-12;

/// The configuration change, as a fraction of the model's size, of the difference step of the
/// points' derivatives.
const POINT_STEP: f64 = 1e-3;

/// What the bench holds and drives.
#[derive(Debug, Clone, PartialEq)]
pub struct Bench {
    /// The held coordinates: the frame's, at their start values.
    pub held: Vec<String>,
    /// The driving coordinate, moved through the travel.
    pub driver: String,
    /// Newton's tolerance on `|Φ|∞` (the units of the loop equations: m for a pin).
    pub tolerance: f64,
    /// Newton iterations per step before the step is halved.
    pub max_iterations: usize,
}

impl Bench {
    /// A bench that holds `held` and drives `driver`, with `|Φ|∞ ≤ 10⁻¹²` and 20 iterations.
    pub fn new(held: &[&str], driver: &str) -> Self {
        Bench {
            held: held.iter().map(|s| s.to_string()).collect(),
            driver: driver.to_string(),
            tolerance: 1e-12,
            max_iterations: 20,
        }
    }

    /// A bench that holds the coordinates that the pose of the body `frame` brings in (its
    /// [`BodyInfo::own_coordinates`](crate::model::BodyInfo::own_coordinates)) and drives
    /// `driver`.
    pub fn holding_body(
        info: &ModelInfo,
        frame: &str,
        driver: &str,
    ) -> Result<Self, KinematicsError> {
        let body = info
            .bodies
            .iter()
            .find(|b| b.name == frame)
            .ok_or_else(|| AnalysisError::InvalidOption {
                option: "frame",
                value: format!("`{frame}`"),
                expected: "the name of a body of the model",
            })?;
        let held: Vec<&str> = body.own_coordinates.iter().map(String::as_str).collect();
        Ok(Bench::new(&held, driver))
    }

    /// Moves the linkage from `start` (every coordinate, SI; the loops closed or nearly: the
    /// bench first closes them at the start's driver value, and that closed configuration
    /// fixes the branch) to the travel's first value, in at most 64 steps or the travel's own
    /// step, and then through `travel`. The held and carried coordinates keep their start
    /// values throughout.
    pub fn sweep<M: Model>(
        &self,
        model: &M,
        p: &M::Params,
        start: &[f64],
        travel: &Travel,
    ) -> Result<Sweep, KinematicsError> {
        let info = model.info();
        let names = info.coordinate_names();
        let n = names.len();
        if start.len() != n {
            return Err(AnalysisError::InvalidOption {
                option: "start",
                value: format!("{} values", start.len()),
                expected: "one value per coordinate of the model",
            }
            .into());
        }
        if let Some(i) = start.iter().position(|v| !v.is_finite()) {
            return Err(AnalysisError::NotFinite {
                what: "start coordinate",
                name: names[i].clone(),
                index: i,
                value: start[i],
            }
            .into());
        }
        travel.check()?;
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(AnalysisError::InvalidOption {
                option: "tolerance",
                value: format!("{}", self.tolerance),
                expected: "a positive finite number",
            }
            .into());
        }
        let index = |name: &str| {
            info.coordinate_index(name)
                .ok_or_else(|| AnalysisError::UnknownCoordinate {
                    name: name.to_string(),
                    valid: names.clone(),
                })
        };
        let driver = index(&self.driver)?;
        let mut held = Vec::new();
        for h in &self.held {
            let i = index(h)?;
            if i == driver {
                return Err(AnalysisError::InvalidOption {
                    option: "held",
                    value: format!("`{h}`, the driver"),
                    expected: "coordinates other than the driver",
                }
                .into());
            }
            held.push(i);
        }
        let mut solver = Solver::new(model, p, driver, self);
        let in_loops = solver.loop_coordinates(start)?;
        let solved: Vec<usize> = (0..n)
            .filter(|&i| in_loops[i] && i != driver && !held.contains(&i))
            .collect();
        let carried: Vec<usize> = (0..n)
            .filter(|&i| !in_loops[i] && i != driver && !held.contains(&i))
            .collect();
        if solved.len() != solver.r {
            return Err(KinematicsError::NotSquare {
                solved: solved.iter().map(|&i| names[i].clone()).collect(),
                equations: solver.r,
            });
        }
        solver.solved = solved.clone();

        let mut q = start.to_vec();
        let residual = solver.close(&mut q, 0.0)?;
        let mut at = solver.derivatives(&q, residual)?;
        let branch = at.det.signum();
        let points = PointDifferences::new(&mut solver, info, &q)?;

        let mut positions = Vec::with_capacity(travel.positions);
        let step = travel.step();
        for k in 0..travel.positions {
            let target = travel.value(k);
            let step = if k == 0 {
                step.max((target - q[driver]).abs() / APPROACH_STEPS)
            } else {
                step
            };
            solver.advance(&mut q, &mut at, target, step, branch)?;
            positions.push(points.position(&mut solver, &q, &at)?);
        }
        Ok(Sweep {
            coordinates: names,
            points: info.points.iter().map(|p| p.name.clone()).collect(),
            driver,
            held,
            solved,
            carried,
            branch,
            positions,
        })
    }
}

/// The driver's values: `positions` evenly spaced from `from` to `to` (both included).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Travel {
    /// The first driver value (SI).
    pub from: f64,
    /// The last driver value (SI).
    pub to: f64,
    /// How many positions, from 2 to 1 000 000.
    pub positions: usize,
}

impl Travel {
    fn check(&self) -> Result<(), AnalysisError> {
        if !(self.from.is_finite() && self.to.is_finite()) || self.from == self.to {
            return Err(AnalysisError::InvalidOption {
                option: "travel",
                value: format!("from {} to {}", self.from, self.to),
                expected: "two different finite driver values",
            });
        }
        if !(2..=MAX_POSITIONS).contains(&self.positions) {
            return Err(AnalysisError::InvalidOption {
                option: "travel.positions",
                value: format!("{}", self.positions),
                expected: "at least 2 and at most 1 000 000",
            });
        }
        Ok(())
    }

    fn step(&self) -> f64 {
        (self.to - self.from).abs() / (self.positions - 1) as f64
    }

    fn value(&self, k: usize) -> f64 {
        if k + 1 == self.positions {
            self.to
        } else {
            self.from + (self.to - self.from) * k as f64 / (self.positions - 1) as f64
        }
    }
}

/// One position of the travel.
#[derive(Debug, Clone, PartialEq)]
pub struct Position {
    /// The driver's value.
    pub driver: f64,
    /// Every coordinate.
    pub q: Vec<f64>,
    /// `dq/de`, exact: 1 for the driver, 0 for the held and carried coordinates.
    pub dq: Vec<f64>,
    /// `d²q/de²`, exact.
    pub ddq: Vec<f64>,
    /// The points of [`ModelInfo::points`], `x, y` pairs.
    pub points: Vec<f64>,
    /// Their first derivatives with respect to the driver (central differences along the
    /// path, see the module docs).
    pub dpoints: Vec<f64>,
    /// Their second derivatives.
    pub ddpoints: Vec<f64>,
    /// `|Φ|∞` at the position.
    pub residual: f64,
    /// `det Φ_d`: its sign is the branch.
    pub det: f64,
}

/// The linkage through its travel.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The coordinate names.
    pub coordinates: Vec<String>,
    /// The point names, in the order of [`Position::points`].
    pub points: Vec<String>,
    /// The driver's index.
    pub driver: usize,
    /// The held coordinates' indices.
    pub held: Vec<usize>,
    /// The solved coordinates' indices (the columns of `Φ_d`).
    pub solved: Vec<usize>,
    /// The carried coordinates' indices: the loops do not depend on them, they keep their
    /// start values.
    pub carried: Vec<usize>,
    /// The branch: the sign of `det Φ_d` at the start, kept at every position.
    pub branch: f64,
    /// The positions, in travel order.
    pub positions: Vec<Position>,
}

impl Sweep {
    /// The largest `|Φ|∞` over the travel.
    pub fn max_residual(&self) -> f64 {
        self.positions
            .iter()
            .map(|p| p.residual)
            .fold(0.0, f64::max)
    }

    /// The driver values.
    pub fn driver_values(&self) -> Vec<f64> {
        self.positions.iter().map(|p| p.driver).collect()
    }
}

/// The exact derivatives at a closed position.
struct Derivatives {
    dq: Vec<f64>,
    ddq: Vec<f64>,
    det: f64,
    /// `|Φ|∞` at the position.
    residual: f64,
}

/// The model's evaluations and buffers for the bench.
struct Solver<'a, M: Model> {
    model: &'a M,
    p: &'a M::Params,
    scratch: M::Scratch,
    n: usize,
    r: usize,
    driver: usize,
    solved: Vec<usize>,
    tolerance: f64,
    max_iterations: usize,
    phi: Vec<f64>,
    jac: Vec<f64>,
}

impl<'a, M: Model> Solver<'a, M> {
    fn new(model: &'a M, p: &'a M::Params, driver: usize, bench: &Bench) -> Self {
        let info = model.info();
        let n = info.coordinates.len();
        let r = info.equation_count();
        Solver {
            model,
            p,
            scratch: model.scratch(),
            n,
            r,
            driver,
            solved: Vec::new(),
            tolerance: bench.tolerance,
            max_iterations: bench.max_iterations,
            phi: vec![0.0; r],
            jac: vec![0.0; r * n],
        }
    }

    /// The coordinates on which `Φ` depends: a column of `Φ_q` that is not zero at `q` or at
    /// a configuration moved off it in every coordinate (so that a column zero at one
    /// configuration by chance still counts).
    fn loop_coordinates(&mut self, q: &[f64]) -> Result<Vec<bool>, KinematicsError> {
        let mut moved = q.to_vec();
        for (i, v) in moved.iter_mut().enumerate() {
            *v += 1e-3 * (1.0 + 0.37 * i as f64).sin() * v.abs().max(1.0);
        }
        let mut used = vec![false; self.n];
        for at in [q, moved.as_slice()] {
            self.jacobian(at)?;
            let scale = self.jac.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (j, u) in used.iter_mut().enumerate() {
                let col = &self.jac[j * self.r..(j + 1) * self.r];
                *u |= col.iter().any(|v| v.abs() > 1e-13 * scale);
            }
        }
        Ok(used)
    }

    fn residual(&mut self, q: &[f64]) -> Result<f64, KinematicsError> {
        self.model.constraints(
            self.p,
            &State::configuration(q),
            &mut self.scratch,
            &mut self.phi,
        )?;
        Ok(self.phi.iter().fold(
            0.0_f64,
            |m, v| if v.is_nan() { f64::NAN } else { m.max(v.abs()) },
        ))
    }

    fn points(&mut self, q: &[f64], out: &mut [f64]) -> Result<(), KinematicsError> {
        self.model
            .points(self.p, &State::configuration(q), &mut self.scratch, out)?;
        Ok(())
    }

    fn jacobian(&mut self, q: &[f64]) -> Result<(), KinematicsError> {
        self.model.constraint_jacobian(
            self.p,
            &State::configuration(q),
            &mut self.scratch,
            &mut self.jac,
        )?;
        Ok(())
    }

    /// `Φ_d` from the last Jacobian, and its determinant relative to its rows' norms.
    fn dependent_block(&self) -> (DMatrix<f64>, f64) {
        let r = self.r;
        let block = DMatrix::from_fn(r, r, |i, j| self.jac[i + self.solved[j] * r]);
        let rows: f64 = (0..r).map(|i| block.row(i).norm()).product();
        let det = block.determinant();
        let relative = if rows > 0.0 { det.abs() / rows } else { 0.0 };
        (block, relative)
    }

    /// Newton on the solved coordinates; `Ok(residual)` when closed, `Err(residual)` if not.
    /// Once within the tolerance, unless already within a thousandth of it, it takes one more
    /// step, so that the solved coordinates are exact to rounding rather than to the tolerance.
    fn newton(&mut self, q: &mut [f64]) -> Result<Result<f64, f64>, KinematicsError> {
        let mut polished = false;
        for iteration in 0..=self.max_iterations + 1 {
            let res = self.residual(q)?;
            if !res.is_finite() {
                return Ok(Err(res));
            }
            if res <= self.tolerance {
                if polished || res <= POLISHED * self.tolerance || iteration > self.max_iterations {
                    return Ok(Ok(res));
                }
                polished = true;
            } else if iteration >= self.max_iterations {
                return Ok(Err(res));
            }
            self.jacobian(q)?;
            let (block, _) = self.dependent_block();
            let rhs = DVector::from_iterator(self.r, self.phi.iter().map(|v| -v));
            let Some(step) = block.lu().solve(&rhs) else {
                return Ok(Err(res));
            };
            for (k, &i) in self.solved.iter().enumerate() {
                q[i] += step[k];
            }
        }
        unreachable!("the loop returns at its last iteration")
    }

    /// Closes the loops at `q`'s driver value, from `q` itself.
    fn close(&mut self, q: &mut [f64], step: f64) -> Result<f64, KinematicsError> {
        match self.newton(q)? {
            Ok(residual) => Ok(residual),
            Err(residual) => Err(KinematicsError::NoConvergence {
                driver: q[self.driver],
                step,
                residual,
            }),
        }
    }

    /// `q'`, `q''` and `det Φ_d` at the position `q`, closed to `residual`.
    fn derivatives(&mut self, q: &[f64], residual: f64) -> Result<Derivatives, KinematicsError> {
        let (n, r) = (self.n, self.r);
        self.jacobian(q)?;
        let (block, relative) = self.dependent_block();
        let det = block.determinant();
        if r > 0 && (relative.is_nan() || relative <= SINGULAR) {
            return Err(KinematicsError::Singular {
                driver: q[self.driver],
                relative_determinant: relative,
            });
        }
        let lu = block.lu();
        let mut dq = vec![0.0; n];
        dq[self.driver] = 1.0;
        let mut ddq = vec![0.0; n];
        if r > 0 {
            let phi_e = DVector::from_iterator(r, (0..r).map(|i| -self.jac[i + self.driver * r]));
            let singular = || KinematicsError::Singular {
                driver: q[self.driver],
                relative_determinant: relative,
            };
            let first = lu.solve(&phi_e).ok_or_else(singular)?;
            for (k, &i) in self.solved.iter().enumerate() {
                dq[i] = first[k];
            }
            let mut gamma = vec![0.0; r];
            self.model.velocity_product(
                self.p,
                &State {
                    q,
                    qd: &dq,
                    ..State::default()
                },
                &mut self.scratch,
                &mut gamma,
            )?;
            let rhs = DVector::from_iterator(r, gamma.iter().map(|g| -g));
            let second = lu.solve(&rhs).ok_or_else(singular)?;
            for (k, &i) in self.solved.iter().enumerate() {
                ddq[i] = second[k];
            }
        }
        Ok(Derivatives {
            dq,
            ddq,
            det: if r > 0 { det } else { 1.0 },
            residual,
        })
    }

    /// Continues from the closed `q` (derivatives `at`) to the driver value `target`, in steps
    /// of at most `step`, halved where Newton fails, keeping the `branch`.
    fn advance(
        &mut self,
        q: &mut [f64],
        at: &mut Derivatives,
        target: f64,
        step: f64,
        branch: f64,
    ) -> Result<(), KinematicsError> {
        let mut trial = q.to_vec();
        while q[self.driver] != target {
            let here = q[self.driver];
            let mut delta = (target - here).clamp(-step, step);
            let mut halvings = 0;
            let residual = loop {
                let to = if (target - here).abs() <= delta.abs() {
                    target
                } else {
                    here + delta
                };
                let h = to - here;
                for i in 0..self.n {
                    trial[i] = q[i] + h * at.dq[i] + 0.5 * h * h * at.ddq[i];
                }
                trial[self.driver] = to;
                match self.newton(&mut trial)? {
                    Ok(residual) => break residual,
                    Err(residual) => {
                        halvings += 1;
                        if halvings > MAX_HALVINGS {
                            return Err(KinematicsError::NoConvergence {
                                driver: to,
                                step: h,
                                residual,
                            });
                        }
                        delta *= 0.5;
                    }
                }
            };
            let next = self.derivatives(&trial, residual)?;
            if next.det.signum() != branch {
                return Err(KinematicsError::BranchFlip {
                    from: here,
                    to: trial[self.driver],
                });
            }
            q.copy_from_slice(&trial);
            *at = next;
        }
        Ok(())
    }
}

/// The points' derivatives along the path by Richardson-extrapolated central differences of
/// the Taylor arc.
struct PointDifferences {
    /// Per coordinate, the weight that makes its change dimensionless: `1/L` for a length
    /// (`L` the model's size, the largest distance between two of its points at the start), 1
    /// otherwise.
    weights: Vec<f64>,
    /// `2 ×` the number of points.
    len: usize,
}

impl PointDifferences {
    fn new<M: Model>(
        solver: &mut Solver<'_, M>,
        info: &ModelInfo,
        q: &[f64],
    ) -> Result<Self, KinematicsError> {
        let len = 2 * info.points.len();
        let mut at = vec![0.0; len];
        solver.points(q, &mut at)?;
        let mut size = 0.0_f64;
        for a in at.chunks_exact(2) {
            for b in at.chunks_exact(2) {
                size = size.max((a[0] - b[0]).hypot(a[1] - b[1]));
            }
        }
        let size = if size > 0.0 && size.is_finite() {
            size
        } else {
            1.0
        };
        let weights = info
            .coordinates
            .iter()
            .map(|c| if c.si_unit == "m" { 1.0 / size } else { 1.0 })
            .collect();
        Ok(PointDifferences { weights, len })
    }

    /// The position at the closed `q` with its exact derivatives `at`.
    fn position<M: Model>(
        &self,
        solver: &mut Solver<'_, M>,
        q: &[f64],
        at: &Derivatives,
    ) -> Result<Position, KinematicsError> {
        let len = self.len;
        let speed = at
            .dq
            .iter()
            .zip(&self.weights)
            .fold(0.0_f64, |m, (d, w)| m.max((d * w).abs()));
        let h = POINT_STEP / speed;
        let mut points = vec![0.0; len];
        solver.points(q, &mut points)?;
        let mut arc = vec![0.0; q.len()];
        let mut samples = vec![0.0; 4 * len];
        for (t, out) in [h, -h, 2.0 * h, -2.0 * h]
            .into_iter()
            .zip(samples.chunks_exact_mut(len))
        {
            for i in 0..q.len() {
                arc[i] = q[i] + t * at.dq[i] + 0.5 * t * t * at.ddq[i];
            }
            solver.points(&arc, out)?;
        }
        let (plus, rest) = samples.split_at(len);
        let (minus, rest) = rest.split_at(len);
        let (plus2, minus2) = rest.split_at(len);
        let mut dpoints = vec![0.0; len];
        let mut ddpoints = vec![0.0; len];
        for i in 0..len {
            let d1 = (plus[i] - minus[i]) / (2.0 * h);
            let d1_2 = (plus2[i] - minus2[i]) / (4.0 * h);
            dpoints[i] = (4.0 * d1 - d1_2) / 3.0;
            let d2 = (plus[i] - 2.0 * points[i] + minus[i]) / (h * h);
            let d2_2 = (plus2[i] - 2.0 * points[i] + minus2[i]) / (4.0 * h * h);
            ddpoints[i] = (4.0 * d2 - d2_2) / 3.0;
        }
        Ok(Position {
            driver: q[solver.driver],
            q: q.to_vec(),
            dq: at.dq.clone(),
            ddq: at.ddq.clone(),
            points,
            dpoints,
            ddpoints,
            residual: at.residual,
            det: at.det,
        })
    }
}
