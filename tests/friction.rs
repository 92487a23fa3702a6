//! Friction elements: `tests/fixtures/coulomb_oscillator.mbd`, a block of mass `m` on a spring `k`
//! with dry friction `F = μ m g` regularized as `F tanh(ẋ / V)`.
//!
//! - **Coulomb oscillator** (base at rest, no damper), released from rest at `x₀`: each half
//!   cycle is a half period `π sqrt(m/k)` of the undamped oscillator about `±F/k`, so the
//!   extremes fall by `2F/k` each, `|x_j| = |x_{j−1}| − 2F/k` (by `4F/k` per cycle), until
//!   `|x| ≤ F/k`, where the spring cannot overcome the friction: the block sticks. The
//!   regularized block creeps there at `ẋ = −V atanh(k x / F)` (quasi-static balance of spring
//!   and friction), which the test checks too. The error of the extremes falls with `V`.
//! - **Energy**: `T + V + W` stays at its start value, `W` the integrated power `F ẋ tanh(ẋ/V)`.
//! - **Stick–slip**: a base moving as `B sin Ωt` slowly drags the block through the spring and
//!   the damper `c`: at each reversal the block sticks (the tie's force `P = k(b − x) + c(ḃ − ẋ)`
//!   inside `±F`) until the rigid-stick force `k(b(t) − x_s) + c ḃ(t)` reaches `∓F`, then slips.
//! - Both back ends agree, the Jacobians are the derivatives of `Q` (finite differences), and
//!   the linear analyses equal those of the same model without its friction line.
//! - Bad input: located errors.

use mbody::core::{
    EquilibriumOptions, Jump, Model, Parameters, SampleGrid, Side, Simulation, SimulationOptions,
    State, TimeInput, find_equilibrium, linearize, simulate,
};
use mbody_compiler::EvaluatedModel;

mbody::model!("tests/fixtures/coulomb_oscillator.mbd");

const SOURCE: &str = include_str!("fixtures/coulomb_oscillator.mbd");
const FRICTION_LINE: &str = "friction floor on x force mu * m * g creep V_c\n";

/// The base's position `B sin Ωt` (or at rest, `B = 0`).
struct Sine {
    amplitude: f64,
    omega: f64,
}

impl TimeInput for Sine {
    fn channel_count(&self) -> usize {
        1
    }

    fn eval_into(&self, t: f64, _: Side, u: &mut [f64], ud: &mut [f64]) {
        u[0] = self.amplitude * (self.omega * t).sin();
        ud[0] = self.amplitude * self.omega * (self.omega * t).cos();
    }

    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    fn jumps(&self) -> Vec<Jump> {
        Vec::new()
    }
}

const AT_REST: Sine = Sine {
    amplitude: 0.0,
    omega: 1.0,
};

fn run<M: Model>(model: &M, p: &M::Params, x0: f64, base: &Sine, t_end: f64) -> Simulation {
    let options = SimulationOptions {
        grid: SampleGrid { t_end, dt: 1e-4 },
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    };
    simulate(model, p, &[x0], &[0.0], base, &options).expect("simulation")
}

/// The closed form's extremes `(t_j, x_j)` of the Coulomb oscillator from `x0` and where it sticks.
fn coulomb_extremes(m: f64, k: f64, f: f64, x0: f64) -> Vec<(f64, f64)> {
    let half = std::f64::consts::PI * (m / k).sqrt();
    let mut out = vec![(0.0, x0)];
    let mut x = x0;
    while x.abs() > f / k {
        let next = -(x.abs() - 2.0 * f / k) * x.signum();
        out.push((out.len() as f64 * half, next));
        x = next;
    }
    out
}

/// The simulated extremes: the samples where ẋ changes sign, refined by the parabola through
/// the neighbouring samples. Only those before the block sticks (while |ẋ| is large on both
/// sides) count: `count` of them.
fn simulated_extremes(h: &mbody::core::TimeHistory, count: usize) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, h.q[(0, 0)])];
    for k in 1..h.len() - 1 {
        if out.len() > count {
            break;
        }
        let (a, b) = (h.qd[(0, k)], h.qd[(0, k + 1)]);
        if a != 0.0 && a.signum() != b.signum() {
            // Linear interpolation of ẋ for the time, the parabola x + ẋ τ + ẍ τ²/2 for x.
            let tau = a / (a - b) * (h.t[k + 1] - h.t[k]);
            let x = h.q[(0, k)] + a * tau + 0.5 * h.qdd[(0, k)] * tau * tau;
            out.push((h.t[k] + tau, x));
        }
    }
    out
}

struct Setup {
    m: f64,
    k: f64,
    f: f64,
}

fn setup<P: Parameters>(p: &P) -> Setup {
    let get = |n: &str| p.get(n).expect("parameter");
    Setup {
        m: get("m"),
        k: get("k"),
        f: get("mu") * get("m") * get("g"),
    }
}

#[test]
fn coulomb_oscillator_against_its_closed_form_the_error_falling_with_the_creep_rate() {
    let model = CoulombOscillator;
    let x0 = 0.02;
    let mut errors = Vec::new();
    for creep in [1e-2, 1e-3, 1e-4] {
        let mut p = model.params();
        p.set("V_c", creep).unwrap();
        let s = setup(&p);
        let want = coulomb_extremes(s.m, s.k, s.f, x0);
        assert_eq!(want.len(), 4, "three half cycles from 20 mm: {want:?}");
        let t_end = want[3].0 + 0.2;
        let sim = run(&model, &p, x0, &AT_REST, t_end);
        let h = &sim.history;
        let got = simulated_extremes(h, 3);
        assert_eq!(got.len(), 4, "V = {creep}: {got:?}");
        let (mut dx, mut dt) = (0.0_f64, 0.0_f64);
        for (g, w) in got.iter().zip(&want) {
            dx = dx.max((g.1 - w.1).abs());
            dt = dt.max((g.0 - w.0).abs());
        }
        // After the last extreme the block sticks inside |x| ≤ F/k and creeps at the
        // regularization's quasi-static rate ẋ = −V atanh(k x / F) (its inertia m ẍ, of
        // order V², shifts that by some per cent at V = 1 cm/s: checked from 1 mm/s down).
        let stop = want[3].0;
        let mut creeping = 0;
        for j in 0..h.len() {
            if h.t[j] < stop + 0.05 {
                continue;
            }
            let x = h.q[(0, j)];
            assert!(x.abs() < s.f / s.k, "V = {creep}: |x| = {x} at {}", h.t[j]);
            let law = -creep * (s.k * x / s.f).atanh();
            let v = h.qd[(0, j)];
            assert!(
                creep > 1e-3 || (v - law).abs() <= 0.01 * law.abs(),
                "V = {creep}: creep rate {v} against {law} at {}",
                h.t[j]
            );
            creeping += 1;
        }
        assert!(creeping > 1000, "{creeping} stick samples");
        println!(
            "V = {creep:e} m/s: extremes within {dx:.3e} m, times within {dt:.3e} s; steps {}",
            sim.stats.steps
        );
        errors.push((dx, dt));
    }
    // The error falls as V falls, roughly in proportion, and is small at 0.1 mm/s against the
    // 2F/k = 5.9 mm by which each extreme falls.
    // 2F/k = 5.9 mm by which each extreme falls (within 1e-5 of it); the times, read off the samples' ẋ, to within
    // the sample interval 0.1 ms at the smallest V.
    for w in errors.windows(2) {
        assert!(w[1].0 < 0.3 * w[0].0, "extremes: {errors:?}");
    }
    assert!(errors[1].1 < 0.3 * errors[0].1, "times: {errors:?}");
    let s = setup(&model.params());
    assert!(errors[2].0 < 1e-5 * 2.0 * s.f / s.k, "{errors:?}");
    assert!(errors[2].1 < 1e-4, "{errors:?}");
}

#[test]
fn energy_balance_closes_through_slip_and_stick() {
    let model = CoulombOscillator;
    let p = model.params();
    let s = setup(&p);
    let x0 = 0.02;
    let sim = run(&model, &p, x0, &AT_REST, 0.6);
    let e = sim.history.energy.as_ref().expect("energies");
    let e0 = 0.5 * s.k * x0 * x0;
    let balance = e.balance();
    let worst = balance
        .iter()
        .map(|b| (b - e0).abs())
        .fold(0.0_f64, f64::max);
    println!("T + V + W within {:.3e} of {e0:.4e} J", worst);
    assert!(worst < 1e-6 * e0, "{worst:e}");
    // The friction took at least what the spring held above the stick band |x| ≤ F/k, and
    // W never decreases.
    let last = *e.dissipated.last().unwrap();
    assert!(last > e0 - 0.5 * s.f * s.f / s.k, "{last}");
    assert!(e.dissipated.windows(2).all(|w| w[1] >= w[0] - 1e-15));
}

/// Contiguous sample ranges where |ẋ| < `limit`.
fn stick_intervals(h: &mbody::core::TimeHistory, limit: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for k in 0..h.len() {
        let stuck = h.qd[(0, k)].abs() < limit;
        match (stuck, start) {
            (true, None) => start = Some(k),
            (false, Some(a)) => {
                out.push((a, k));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(a) = start {
        out.push((a, h.len()));
    }
    out
}

#[test]
fn a_slowly_driven_block_sticks_and_slips() {
    let model = CoulombOscillator;
    let mut p = model.params();
    let creep = 1e-4;
    p.set("V_c", creep).unwrap();
    p.set("c", 12.0).unwrap();
    let s = setup(&p);
    let c = p.get("c").unwrap();
    let base = Sine {
        amplitude: 0.01,
        omega: std::f64::consts::PI,
    };
    let sim = run(&model, &p, 0.0, &base, 4.0);
    let h = &sim.history;
    let speed = base.amplitude * base.omega;
    let limit = 20.0 * creep;
    let sticks = stick_intervals(h, limit);
    let long: Vec<_> = sticks
        .iter()
        .filter(|(a, b)| h.t[b - 1] - h.t[*a] > 0.1)
        .collect();
    // One at each of the four reversals of the base (at the start the block slips within
    // 0.1 s: the base moves at its fastest).
    assert_eq!(long.len(), 4, "{:?}", long);
    let tie = |k: usize| {
        let (x, xd, b, bd) = (h.q[(0, k)], h.qd[(0, k)], h.u[(0, k)], 0.0);
        let bd = bd + base.amplitude * base.omega * (base.omega * h.t[k]).cos();
        s.k * (b - x) + c * (bd - xd)
    };
    for &&(a, b) in &long {
        let x_s = h.q[(0, (a + b) / 2)];
        // The rigid block's tie force k (b(t) − x_s) + c ḃ(t) reaches ∓F where the slip
        // starts; then, from rest with the excess force growing at the rate Ṗ, the block
        // reaches the speed `limit` after sqrt(2 m limit / |Ṗ|).
        let rigid = |t: f64| {
            let b = base.amplitude * (base.omega * t).sin();
            let bd = base.amplitude * base.omega * (base.omega * t).cos();
            s.k * (b - x_s) + c * bd
        };
        let (mut lo, mut hi) = (h.t[a], h.t[b - 1] + 0.2);
        assert!(rigid(lo).abs() < s.f && rigid(hi).abs() > s.f);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if rigid(mid).abs() < s.f {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        // Until then the tie's force stays inside ±F and the block hardly moves (it creeps
        // at a few V).
        let mut moved = 0.0_f64;
        for k in a..b {
            if h.t[k] < lo {
                assert!(tie(k).abs() < s.f, "tie force {} at {}", tie(k), h.t[k]);
                moved = moved.max((h.q[(0, k)] - x_s).abs());
            }
        }
        // The base travels about 2F/k while the block sticks; the block, under 2 % of that.
        assert!(moved < 0.02 * 2.0 * s.f / s.k, "moved {moved} while stuck");
        let dp = (rigid(lo + 1e-6) - rigid(lo - 1e-6)).abs() / 2e-6;
        let predicted = lo + (2.0 * s.m * limit / dp).sqrt();
        let ended = h.t[b];
        println!(
            "stick {:.4}–{:.4} s at x = {:.4e} m (moved {moved:.2e} m); slip predicted at {predicted:.4} s",
            h.t[a], ended, x_s
        );
        assert!(
            (ended - predicted).abs() < 5e-3,
            "slip at {ended} against {predicted}"
        );
    }
    // Between the sticks it slips at speeds of the base's, far above the creep rate.
    let fastest = (0..h.len())
        .map(|k| h.qd[(0, k)].abs())
        .fold(0.0_f64, f64::max);
    assert!(
        fastest > 0.5 * speed && fastest > 100.0 * creep,
        "{fastest}"
    );
}

/// The text without its friction element.
fn frictionless() -> EvaluatedModel {
    assert!(SOURCE.contains(FRICTION_LINE));
    EvaluatedModel::compile(&SOURCE.replace(FRICTION_LINE, "")).expect("compiles")
}

#[test]
fn linear_analyses_leave_the_friction_out_and_say_so() {
    let model = CoulombOscillator;
    let tape = EvaluatedModel::compile(SOURCE).expect("compiles");
    let plain = frictionless();
    let mut p = model.params();
    p.set("c", 3.0).unwrap();
    let mut tp = tape.params();
    tp.set("c", 3.0).unwrap();
    let mut pp = plain.params();
    pp.set("c", 3.0).unwrap();
    let opts = EquilibriumOptions::default();
    let e = find_equilibrium(&model, &p, &opts).expect("equilibrium");
    let ep = find_equilibrium(&plain, &pp, &opts).expect("equilibrium");
    assert_eq!(e.q, ep.q, "the equilibrium is that without friction");
    let lin = linearize(&model, &p, &e.q, &e.u).unwrap();
    let lin_t = linearize(&tape, &tp, &e.q, &e.u).unwrap();
    let lin_p = linearize(&plain, &pp, &ep.q, &ep.u).unwrap();
    for l in [&lin, &lin_t] {
        assert_eq!(l.mass, lin_p.mass);
        assert_eq!(l.stiffness, lin_p.stiffness);
        assert_eq!(l.damping, lin_p.damping);
        assert_eq!(l.b_u, lin_p.b_u);
        assert_eq!(l.b_ud, lin_p.b_ud);
    }
    assert_eq!(lin.damping[(0, 0)], 3.0);
    assert_eq!(lin.b_ud[(0, 0)], 3.0);
    // The full ∂Q/∂q̇ at rest holds the friction's steep N/V, which the simulation needs.
    let s = setup(&p);
    let v = p.get("V_c").unwrap();
    let mut dqd = [0.0];
    let st = State::new(0.0, &e.q, &[0.0], &e.u, &[0.0]);
    model.forces_dqd(&p, &st, &mut (), &mut dqd).unwrap();
    assert!((dqd[0] + 3.0 + s.f / v).abs() < 1e-9 * s.f / v, "{dqd:?}");
    // The model's information says so, for `mbody info` and the report.
    let term = model
        .info()
        .energy_terms
        .iter()
        .find(|t| t.element == "floor")
        .expect("the friction's term");
    assert_eq!(term.kind, "D");
    assert!(term.formula.contains("left out of the linear analyses"));
    assert!(term.formula.contains("tanh(v / V)"));
}

/// Generated and evaluated agree, and the Jacobians and the dissipation are those of the law.
#[test]
fn back_ends_agree_and_jacobians_are_the_law_s_derivatives() {
    let model = CoulombOscillator;
    let tape = EvaluatedModel::compile(SOURCE).expect("compiles");
    let mut p = model.params();
    let mut tp = tape.params();
    for (n, v) in [("c", 2.5), ("V_c", 2e-3)] {
        p.set(n, v).unwrap();
        tp.set(n, v).unwrap();
    }
    let s = setup(&p);
    let (c, v) = (2.5, 2e-3);
    let mut sc = tape.scratch();
    for (x, xd, b, bd) in [
        (0.01, 0.0, 0.0, 0.0),
        (0.01, 1e-3, 0.002, -4e-3),
        (-0.003, -0.4, 0.0, 0.1),
        (0.02, 2.0, -0.01, 0.0),
    ] {
        let (qa, qda, ua, uda) = ([x], [xd], [b], [bd]);
        let st = State::new(0.3, &qa, &qda, &ua, &uda);
        let (mut f, mut ft) = ([0.0], [0.0]);
        model.forces(&p, &st, &mut (), &mut f).unwrap();
        tape.forces(&tp, &st, &mut sc, &mut ft).unwrap();
        let rel = xd - bd;
        let want = -s.k * (x - b) - c * rel - s.f * (xd / v).tanh();
        assert!((f[0] - want).abs() < 1e-12 * want.abs().max(1.0));
        assert!((ft[0] - f[0]).abs() < 1e-12 * f[0].abs().max(1.0));
        // 2 D is the dissipated power c v² + F ẋ tanh(ẋ / V).
        let d = model.dissipation(&p, &st, &mut ()).unwrap();
        let dt = tape.dissipation(&tp, &st, &mut sc).unwrap();
        let power = c * rel * rel + s.f * xd * (xd / v).tanh();
        assert!((2.0 * d - power).abs() < 1e-12 * power.abs().max(1e-9));
        assert!((dt - d).abs() < 1e-12 * d.abs().max(1e-9));
        // ∂Q/∂ẋ and ∂Q/∂u̇ against central differences.
        let h = 1e-7 * v + 1e-6 * xd.abs();
        let force_at = |xd: f64, bd: f64| {
            let mut o = [0.0];
            model
                .forces(
                    &p,
                    &State::new(0.3, &[x], &[xd], &[b], &[bd]),
                    &mut (),
                    &mut o,
                )
                .unwrap();
            o[0]
        };
        let (mut dqd, mut dud, mut tdqd) = ([0.0], [0.0], [0.0]);
        model.forces_dqd(&p, &st, &mut (), &mut dqd).unwrap();
        model.forces_dud(&p, &st, &mut (), &mut dud).unwrap();
        tape.forces_dqd(&tp, &st, &mut sc, &mut tdqd).unwrap();
        let fd = (force_at(xd + h, bd) - force_at(xd - h, bd)) / (2.0 * h);
        assert!((dqd[0] - fd).abs() < 1e-6 * fd.abs().max(c), "{dqd:?} {fd}");
        assert!((tdqd[0] - dqd[0]).abs() < 1e-12 * dqd[0].abs());
        let fd = (force_at(xd, bd + h) - force_at(xd, bd - h)) / (2.0 * h);
        assert!(
            (dud[0] - fd).abs() < 1e-6 * fd.abs().max(1.0),
            "{dud:?} {fd}"
        );
        // The linear analyses' matrices read no rates and hold no friction.
        let (mut cl, mut bl, mut tcl) = ([0.0], [0.0], [0.0]);
        model.linear_damping(&p, &st, &mut (), &mut cl).unwrap();
        model.linear_forces_dud(&p, &st, &mut (), &mut bl).unwrap();
        tape.linear_damping(&tp, &st, &mut sc, &mut tcl).unwrap();
        assert_eq!((cl[0], bl[0], tcl[0]), (c, c, c));
    }
}

/// A friction magnitude that would be negative acts as zero (no force along the motion).
#[test]
fn a_negative_magnitude_acts_as_none() {
    let text = SOURCE.replace(FRICTION_LINE, "friction floor on x force k * x creep V_c\n");
    let tape = EvaluatedModel::compile(&text).expect("compiles");
    let p = tape.params();
    let mut sc = tape.scratch();
    let mut f = [0.0];
    let st = State::new(0.0, &[-0.01], &[0.5], &[0.0], &[0.0]);
    tape.forces(&p, &st, &mut sc, &mut f).unwrap();
    assert!((f[0] - 10.0).abs() < 1e-12, "{f:?}");
    let st = State::new(0.0, &[0.01], &[0.5], &[0.0], &[0.0]);
    tape.forces(&p, &st, &mut sc, &mut f).unwrap();
    assert!(
        (f[0] + 10.0 + 10.0 * (0.5f64 / 1e-3).tanh()).abs() < 1e-9,
        "{f:?}"
    );
}

/// Bad input: located errors that say what is wrong and what would be right.
#[test]
fn bad_friction_elements_are_located_errors() {
    let cases: [(&str, &str, &str); 6] = [
        (
            "friction floor on x force mu * m creep V_c",
            "mu * m",
            "unit mismatch",
        ),
        (
            "friction floor on x force -2 [N] creep V_c",
            "-2 [N]",
            "must not be negative",
        ),
        (
            "friction floor on x force mu * m * g creep 0 [m/s]",
            "0 [m/s]",
            "must be positive",
        ),
        (
            "friction floor on x force mu * m * g creep -V_c",
            "-V_c",
            "must be positive",
        ),
        (
            "friction floor on x force mu * m * g creep 1 [m]",
            "1 [m]",
            "unit mismatch",
        ),
        (
            "friction floor on x force mu * m * g creep x / (1 [s])",
            "x / (1 [s])",
            "must be a constant",
        ),
    ];
    for (line, at, says) in cases {
        let text = SOURCE.replace(FRICTION_LINE.trim_end(), line);
        let Err(errs) = EvaluatedModel::compile(&text) else {
            panic!("{line} compiles")
        };
        let e = &errs[0];
        let rendered = e.render("coulomb.mbd", &text);
        println!("{rendered}");
        assert!(e.message.contains(says), "{line}: {}", e.message);
        let start = text.find(line).unwrap() + line.find(at).unwrap();
        assert_eq!(e.span.start, start, "{line}: {rendered}");
        let lc = format!("coulomb.mbd:{}:", text[..start].lines().count());
        assert!(rendered.contains(&lc), "{rendered}");
    }
    // A missing magnitude is a syntax error at the place.
    let text = SOURCE.replace(FRICTION_LINE.trim_end(), "friction floor on x creep V_c");
    let Err(errs) = EvaluatedModel::compile(&text) else {
        panic!("compiles without its force")
    };
    assert!(errs[0].message.contains("`force`"), "{}", errs[0].message);
}
