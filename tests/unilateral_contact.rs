//! A contact only pushes: the damped bounce of `tests/fixtures/bouncing_mass.mbd` against its
//! closed form, in both back ends (the generated code and the model evaluated from the text).
//!
//! The mass `m` falls from rest at height `y₀` onto the floor contact `δ = −y`, force
//! `max(0, k δ + c δ̇)` while `δ > 0`. It touches down at `t₁ = sqrt(2 y₀ / g)` with
//! `ẏ = v₁ = −sqrt(2 g y₀)`; the force jumps to `c |v₁|`. In contact `Y = y − y_s`,
//! `y_s = −m g / k`, is the underdamped free vibration
//! `Y = e^{−στ} (Y₀ cos ω_d τ + (v₁ + σ Y₀)/ω_d sin ω_d τ)`, `Y₀ = m g / k`, `σ = ζ ω_n`,
//! `ω_d = ω_n sqrt(1 − ζ²)`. The force `F = m g − k Y − c Ẏ` reaches zero at `τ_c` while still
//! deflected (`δ = c ẏ / k > 0`): the contact lets go there (a pulling law would hold it down
//! until `δ = 0`), and the mass flies ballistically, `y = y_r + ẏ_r s − g s²/2`, first with
//! the contact clamped (deflected, no force) until `δ = 0`, then lifted off until it touches
//! down again. Energy: `m g y₀ = T + V + W`, with `W` the damper's `∫ c Ẏ² dτ` plus the
//! contact energy `k δ_r²/2` released when it let go (the tire recovers its shape at once).

use mbody::core::{
    EquilibriumOptions, Model, Parameters, Profile, RoadInput, SampleGrid, Simulation,
    SimulationOptions, State, find_equilibrium, linearize, simulate,
};
use mbody_compiler::EvaluatedModel;

mbody::model!("tests/fixtures/bouncing_mass.mbd");

const SOURCE: &str = include_str!("fixtures/bouncing_mass.mbd");

/// The closed form of the first bounce (see the module docs).
struct Bounce {
    m: f64,
    k: f64,
    c: f64,
    g: f64,
    y0: f64,
    t1: f64,
    v1: f64,
    sigma: f64,
    wd: f64,
    /// Contact duration `τ_c` up to the force reaching zero.
    tc: f64,
    /// Height and rate when the contact lets go.
    y_r: f64,
    yd_r: f64,
    /// From letting go to `δ = 0`, and to the second touchdown.
    s0: f64,
    s1: f64,
    /// `∫ c Ẏ² dτ` over the contact.
    damped: f64,
}

impl Bounce {
    fn new<P: Parameters>(p: &P, y0: f64) -> Bounce {
        let get = |n: &str| p.get(n).expect("parameter");
        let (m, k, c, g) = (get("m"), get("k"), get("c"), get("g"));
        let wn = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let (sigma, wd) = (zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
        let t1 = (2.0 * y0 / g).sqrt();
        let v1 = -(2.0 * g * y0).sqrt();
        let mut b = Bounce {
            m,
            k,
            c,
            g,
            y0,
            t1,
            v1,
            sigma,
            wd,
            tc: 0.0,
            y_r: 0.0,
            yd_r: 0.0,
            s0: 0.0,
            s1: 0.0,
            damped: 0.0,
        };
        // The first root of F(τ): a scan, then bisection to round-off.
        let dt = 2.0 * std::f64::consts::PI / wd / 4000.0;
        let mut hi = dt;
        while b.force(hi) > 0.0 {
            hi += dt;
        }
        let mut lo = hi - dt;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if b.force(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        b.tc = 0.5 * (lo + hi);
        let (yy, yd) = b.contact(b.tc);
        b.y_r = yy - m * g / k;
        b.yd_r = yd;
        let root = (yd * yd + 2.0 * g * b.y_r).sqrt();
        b.s0 = (yd - root) / g;
        b.s1 = (yd + root) / g;
        // Composite Simpson on 20000 intervals of the smooth closed form.
        let steps = 20_000;
        let h = b.tc / steps as f64;
        let sum: f64 = (0..=steps)
            .map(|i| {
                let w = if i == 0 || i == steps {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * b.contact(i as f64 * h).1.powi(2)
            })
            .sum();
        b.damped = c * sum * h / 3.0;
        b
    }

    /// `Y(τ)`, `Ẏ(τ)` in contact.
    fn contact(&self, tau: f64) -> (f64, f64) {
        let y0 = self.m * self.g / self.k;
        let (a, bb) = (y0, (self.v1 + self.sigma * y0) / self.wd);
        let (s, co) = (self.wd * tau).sin_cos();
        let e = (-self.sigma * tau).exp();
        let y = e * (a * co + bb * s);
        let yd = e * ((-self.sigma * a + self.wd * bb) * co + (-self.sigma * bb - self.wd * a) * s);
        (y, yd)
    }

    /// The law `k δ + c δ̇` in contact.
    fn force(&self, tau: f64) -> f64 {
        let (y, yd) = self.contact(tau);
        self.m * self.g - self.k * y - self.c * yd
    }

    /// `(y, ẏ, force)` at time `t` up to the second touchdown.
    fn at(&self, t: f64) -> (f64, f64, f64) {
        if t < self.t1 {
            return (self.y0 - 0.5 * self.g * t * t, -self.g * t, 0.0);
        }
        let tau = t - self.t1;
        if tau < self.tc {
            let (y, yd) = self.contact(tau);
            return (y - self.m * self.g / self.k, yd, self.force(tau));
        }
        let s = tau - self.tc;
        (
            self.y_r + self.yd_r * s - 0.5 * self.g * s * s,
            self.yd_r - self.g * s,
            0.0,
        )
    }

    fn release(&self) -> f64 {
        self.t1 + self.tc
    }
}

fn run<M: Model>(model: &M, p: &M::Params, t_end: f64) -> Simulation {
    let options = SimulationOptions {
        grid: SampleGrid { t_end, dt: 1e-4 },
        rtol: 1e-10,
        atol: 1e-13,
        ..Default::default()
    };
    let road = RoadInput::new(vec![Profile::Zero]).expect("road");
    simulate(model, p, &[0.05], &[0.0], &road, &options).expect("simulation")
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} against {b} (tolerance {tol:e})"
    );
}

/// Every check of the bounce on one back end.
fn check_bounce<M: Model>(model: &M, p: &M::Params, name: &str) {
    let b = Bounce::new(p, 0.05);
    // The closed form's own energy balance at letting go.
    let e0 = b.m * b.g * b.y0;
    let delta_r = -b.y_r;
    let released = 0.5 * b.k * delta_r * delta_r;
    let at_release = 0.5 * b.m * b.yd_r * b.yd_r + b.m * b.g * b.y_r + released + b.damped;
    close(at_release, e0, 1e-10 * e0, "closed-form energy at release");
    assert!(delta_r > 1e-3, "the contact lets go deflected by {delta_r}");

    let t_end = b.release() + b.s1 + 0.005;
    let s = run(model, p, t_end);
    let c = &s.contacts[0];
    let what = |w: &str| format!("{name}: {w}");
    // Touchdown, letting go while deflected, δ = 0, the second touchdown: located events.
    assert_eq!(c.lift_off.len(), 2, "{:?}", c.lift_off);
    close(
        c.lift_off[0].1.expect("touchdown"),
        b.t1,
        1e-9,
        &what("touchdown"),
    );
    assert_eq!(c.clamped.len(), 1, "{:?}", c.clamped);
    close(c.clamped[0].0, b.release(), 1e-8, &what("letting go"));
    let zero = b.release() + b.s0;
    close(
        c.clamped[0].1.expect("end of clamping"),
        zero,
        1e-8,
        &what("clamping ends at δ = 0"),
    );
    close(c.lift_off[1].0, zero, 1e-8, &what("lift-off at δ = 0"));
    close(
        c.lift_off[1].1.expect("second touchdown"),
        b.release() + b.s1,
        1e-8,
        &what("second touchdown"),
    );
    // Samples against the closed form; the force is exactly zero while clamped or off.
    let h = &s.history;
    let energy = h.energy.as_ref().expect("energies");
    let balance = energy.balance();
    let speed = b.v1.abs();
    let mut clamped_samples = 0;
    for (k, &t) in h.t.iter().enumerate() {
        if t > b.release() + b.s1 - 1e-6 {
            break;
        }
        let (y, yd, f) = b.at(t);
        close(h.q[(0, k)], y, 1e-8, &what(&format!("y at {t}")));
        close(h.qd[(0, k)], yd, 1e-6 * speed, &what(&format!("ẏ at {t}")));
        let kept = if t < b.t1 {
            assert_eq!(c.force[k], 0.0, "{name}: force at {t}");
            0.0
        } else if t < b.release() {
            close(
                c.force[k],
                f,
                1e-6 * b.c * speed,
                &what(&format!("force at {t}")),
            );
            0.0
        } else {
            assert_eq!(c.force[k], 0.0, "{name}: force at {t}");
            if t > b.release() + 1e-6 && t < zero - 1e-6 {
                assert!(c.deflection[k] > 0.0, "{name}: deflected while clamped");
                clamped_samples += 1;
            }
            b.damped + released
        };
        close(
            balance[k],
            e0,
            1e-7 * e0,
            &what(&format!("T + V + W at {t}")),
        );
        if t < b.t1 || t > b.release() {
            close(
                energy.dissipated[k],
                kept,
                1e-7 * e0,
                &what(&format!("W at {t}")),
            );
        }
    }
    assert!(clamped_samples > 5, "{clamped_samples} clamped samples");
    // Restitution of the bounce: the rebound speed at δ = 0 over the touchdown speed.
    let rebound = b.yd_r - b.g * b.s0;
    let k =
        h.t.iter()
            .position(|&t| t > zero)
            .expect("a sample after δ = 0");
    let sampled = h.qd[(0, k)] + b.g * (h.t[k] - zero);
    close(sampled, rebound, 1e-6 * speed, &what("rebound velocity"));
    assert!(rebound > 0.0 && rebound < speed);
}

#[test]
fn the_damped_bounce_lets_go_when_the_force_reaches_zero() {
    check_bounce(&BouncingMass, &BouncingMassParams::default(), "generated");
    let evaluated = EvaluatedModel::compile(SOURCE).expect("the fixture compiles");
    check_bounce(&evaluated, &evaluated.params(), "evaluated");
}

/// The clamped force and its Jacobians: zero where the law would pull, the smooth law's where
/// it pushes (against central differences), and the static forces and the linearization about
/// the loaded rest those of the smooth law.
#[test]
fn the_jacobians_are_those_of_the_clamped_force() {
    let p = BouncingMassParams::default();
    let (m, k, c, g) = (p.m, p.k, p.c, p.g);
    let model = BouncingMass;
    let eval = |q: f64, qd: f64| -> [f64; 3] {
        let (q, qd) = ([q], [qd]);
        let s = State::new(0.0, &q, &qd, &[0.0], &[0.0]);
        let (mut f, mut dq, mut dqd) = ([0.0], [0.0], [0.0]);
        model.forces(&p, &s, &mut (), &mut f).expect("forces");
        model.forces_dq(&p, &s, &mut (), &mut dq).expect("dq");
        model.forces_dqd(&p, &s, &mut (), &mut dqd).expect("dqd");
        [f[0], dq[0], dqd[0]]
    };
    // Deflected by 1 mm and moving up at 1 m/s: the law k δ + c δ̇ = 10 − 40 N would pull.
    assert_eq!(eval(-1e-3, 1.0), [-m * g, 0.0, 0.0]);
    // In the air the law's value does not matter.
    assert_eq!(eval(1e-3, -1.0), [-m * g, 0.0, 0.0]);
    // Pushing: the smooth law, its Jacobians against central differences.
    let (q, qd) = (-1e-3, -0.5);
    let [f, dq, dqd] = eval(q, qd);
    close(f, -m * g + k * 1e-3 + c * 0.5, 1e-9, "pushing force");
    let h = 1e-7;
    let fd_q = (eval(q + h, qd)[0] - eval(q - h, qd)[0]) / (2.0 * h);
    let fd_qd = (eval(q, qd + h)[0] - eval(q, qd - h)[0]) / (2.0 * h);
    close(dq, -k, 1e-9 * k, "∂Q/∂q");
    close(fd_q, dq, 1e-6 * k, "∂Q/∂q by differences");
    close(dqd, -c, 1e-9 * c, "∂Q/∂q̇");
    close(fd_qd, dqd, 1e-6 * c, "∂Q/∂q̇ by differences");
    // The contact's law, energy and damping power as the simulation reads them.
    let mut laws = [0.0; 3];
    let (qs, qds) = ([q], [qd]);
    let s = State::new(0.0, &qs, &qds, &[0.0], &[0.0]);
    model
        .contact_laws(&p, &s, &mut (), &mut laws)
        .expect("laws");
    close(laws[0], k * 1e-3 + c * 0.5, 1e-9, "law");
    close(laws[1], 0.5 * k * 1e-6, 1e-15, "energy");
    close(laws[2], c * 0.25, 1e-12, "damping power");
    // At the loaded rest nothing is clamped: stiffness k, damping c.
    let eq = find_equilibrium(&model, &p, &EquilibriumOptions::default()).expect("rest");
    close(eq.q[0], -m * g / k, 1e-12, "static deflection");
    let lin = linearize(&model, &p, &eq.q, &[0.0]).expect("linearization");
    close(lin.stiffness[(0, 0)], k, 1e-9 * k, "linear stiffness");
    close(lin.damping[(0, 0)], c, 1e-9 * c, "linear damping");
}

/// A closed contact whose law pulls at the static root is in tension: no equilibrium on the
/// ground. With the spring `k_s` relaxed at `y_r`, gravity and the law `k δ − p₀` (`δ = −y`),
/// the root is `y* = (k_s y_r − m g − p₀) / (k_s + k)` and the law there `−k y* − p₀`.
#[test]
fn a_contact_in_tension_at_rest_is_no_equilibrium_on_the_ground() {
    let model = EvaluatedModel::compile(include_str!("fixtures/preloaded_pad.mbd"))
        .expect("the fixture compiles");
    let p = model.params();
    let get = |n: &str| p.get(n).expect("parameter");
    let (m, k, p0, k_s, y_r, g) = (
        get("m"),
        get("k"),
        get("p0"),
        get("k_s"),
        get("y_r"),
        get("g"),
    );
    let y = (k_s * y_r - m * g - p0) / (k_s + k);
    let law = -k * y - p0;
    assert!(
        y < 0.0 && law < 0.0,
        "the fixture is deflected ({y}) and pulls ({law})"
    );
    let eq = find_equilibrium(&model, &p, &EquilibriumOptions::default()).expect("a static root");
    close(eq.q[0], y, 1e-12, "static root");
    assert!(!eq.on_ground());
    let off = eq.off_ground();
    assert_eq!(off.len(), 1);
    assert!(off[0].in_tension() && !off[0].lifted(), "{:?}", off[0]);
    close(
        off[0].force.expect("the law"),
        law,
        1e-9 * law.abs(),
        "law at rest",
    );
    let note = eq.ground_note().expect("a note");
    assert!(
        note.contains("`pad`") && note.contains("in contact but its law pulls"),
        "{note}"
    );
    // Without the preload and the spring's lift the same contact pushes: an equilibrium on
    // the ground.
    let mut free = p.clone();
    free.set("p0", 0.0).expect("finite");
    free.set("y_r", 0.0).expect("finite");
    let eq = find_equilibrium(&model, &free, &EquilibriumOptions::default()).expect("a rest");
    assert!(eq.on_ground(), "{:?}", eq.contacts);
    let force = eq.contacts[0].force.expect("the law");
    close(force, -k * eq.q[0], 1e-9 * force.abs(), "pushing law");
    assert!(force > 0.0);
}
