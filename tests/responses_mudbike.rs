//! Responses of the mud bike (specs/mudbike.md, sections Vibration, Step and The step in the
//! nonlinear model): damped modes, exact linear step responses, and the nonlinear simulation
//! against the linear response.

use mbody::core::{
    CoordinateRange, DistanceLimit, EquilibriumOptions, Linearization, PointJacobian, Profile,
    ResponseOptions, RoadInput, SampleGrid, SimulationOptions, TimeHistory, WarningKind,
    WarningLimits, damped_mode_shapes, damped_modes, find_equilibrium, horizontal_distance,
    linear_response, simulate, undamped_modes,
};

mod common;
mod zoo_support;

use common::modal::{envelope, modal_damping_ratios};
use common::study::ideal_step;
use mbody::core::{Complex, Model};
use zoo_support::{assert_poles, generalized_eigen};

mbody::model!("models/mudbike.mbd");

#[path = "../examples/support/mudbike_study.rs"]
mod mudbike_study;
use mudbike_study::options as mudbike_study_options;

fn setup() -> (MudBikeParams, Linearization) {
    setup_with(MudBikeParams::default())
}

fn setup_with(p: MudBikeParams) -> (MudBikeParams, Linearization) {
    let eq = find_equilibrium(&MudBike, &p, &EquilibriumOptions::default().pin("th_tF"))
        .expect("equilibrium");
    let lin = Linearization::at_equilibrium(&MudBike, &p, &eq).expect("linearization");
    (p, lin)
}

fn wheelbase(p: &MudBikeParams, lin: &Linearization) -> f64 {
    horizontal_distance(&MudBike, p, &lin.q0, "front_tire", "rear_tire").expect("wheelbase")
}

#[test]
fn damped_modes_pair_with_the_undamped_ones() {
    let (_, lin) = setup();
    let und = undamped_modes(&lin).expect("undamped");
    let dam = damped_modes(&lin).expect("damped");
    let shapes = damped_mode_shapes(&lin, &und, &dam).expect("shapes");
    println!("{}", shapes.comparison_table());
    // 22 poles: the rolling mode's double zero, 9 oscillatory pairs, 2 real poles.
    assert_eq!(shapes.zero_poles, 2);
    assert_eq!(shapes.modes.len(), 11);
    assert_eq!(shapes.modes.iter().filter(|m| m.oscillatory).count(), 9);
    let (m, c, k) = (&lin.mass, &lin.damping, &lin.stiffness);
    let n = lin.dof();
    for d in &shapes.modes {
        // (λ² M + λ C + K) ψ = 0, independent of the state-space form.
        let l = d.eigenvalue;
        let scale = l.norm_sqr() * m.amax() + l.norm() * c.amax() + k.amax();
        for i in 0..n {
            let r: mbody::core::Complex<f64> = (0..n)
                .map(|j| d.shape[j] * (l * l * m[(i, j)] + l * c[(i, j)] + k[(i, j)]))
                .sum();
            assert!(r.norm() <= 1e-10 * scale, "row {i} of mode {l}: {r}");
        }
        assert!(d.residual <= 1e-12, "residual {}", d.residual);
        if d.oscillatory {
            assert!(d.mac > 0.9, "MAC {} of {l}", d.mac);
        }
    }
    // Every modal damping ratio against x_rᵀ C x_r / (2 ω_r) of the M-normalized shapes solved
    // here (nalgebra's Cholesky and symmetric eigen of M, K), to round-off of the eigen solution.
    let (omega2, x) = generalized_eigen(m, k);
    let modal = modal_damping_ratios(&omega2, &x, c);
    let exact = assert_poles(&lin, m, c, k);
    let scale = exact.iter().fold(0.0_f64, |a, p| a.max(p.norm()));
    let nearest = |l: Complex<f64>| {
        *exact
            .iter()
            .min_by(|a, b| (*a - l).norm().total_cmp(&(*b - l).norm()))
            .expect("poles")
    };
    for r in &shapes.comparison {
        let want = modal[r.undamped_mode].expect("an elastic mode");
        assert!(
            (r.modal_damping_ratio - want).abs() <= 1e-9 * want,
            "mode {}: modal ζ {} vs {want}",
            r.undamped_mode,
            r.modal_damping_ratio
        );
        // The exact ratio from the poles of the first-order matrix assembled here: −Re λ / |λ|
        // of an oscillatory pole; of an overdamped pair λ₁, λ₂ (the roots of
        // λ² + 2ζωλ + ω² with ω² = λ₁λ₂), ζ = −(λ₁ + λ₂) / (2 √(λ₁λ₂)).
        let poles: Vec<Complex<f64>> = r
            .damped_modes
            .iter()
            .map(|&i| nearest(shapes.modes[i].eigenvalue))
            .collect();
        for (&i, p) in r.damped_modes.iter().zip(&poles) {
            let l = shapes.modes[i].eigenvalue;
            assert!((l - p).norm() <= 1e-9 * scale, "pole {l} vs {p}");
        }
        let zeta = match poles.as_slice() {
            [p] => -p.re / p.norm(),
            [a, b] if a.im == 0.0 && b.im == 0.0 => -(a.re + b.re) / (2.0 * (a.re * b.re).sqrt()),
            other => panic!("mode {}: poles {other:?}", r.undamped_mode),
        };
        let got = r.exact_damping_ratio.expect("exact ζ");
        assert!((got - zeta).abs() <= 1e-9 * zeta, "exact ζ {got} vs {zeta}");
        let d = r.difference.expect("difference");
        assert!((d - (zeta - want)).abs() <= 1e-9 * zeta.max(want), "{r:?}");
    }
    // The suspension mode (mostly s) is the one whose modal ratio exceeds 1: in truth two real
    // poles, one of them the pole that pairs by MAC with the suspension.
    let row = shapes
        .comparison
        .iter()
        .find(|r| r.modal_damping_ratio > 1.0)
        .expect("overdamped mode");
    assert_eq!(row.damped_modes.len(), 2);
    assert!(
        row.damped_modes
            .iter()
            .all(|&i| !shapes.modes[i].oscillatory)
    );
}

fn deviation(h: &TimeHistory, q0: &[f64], i: usize, k: usize) -> f64 {
    h.q[(i, k)] - q0[i]
}

#[test]
fn ideal_step_settles_with_every_height_raised() {
    let (p, lin) = setup();
    let wb = wheelbase(&p, &lin);
    assert!((wb - 0.849845).abs() < 1e-6, "wheelbase {wb}");
    let y = 0.1;
    let heights = ["y_f", "y_tF", "y_tB"];
    let eq = find_equilibrium(&MudBike, &p, &EquilibriumOptions::default().pin("th_tF"))
        .expect("equilibrium");
    assert_eq!(eq.zero_stiffness.len(), 1);
    let z = &eq.zero_stiffness[0].vector;
    for v in [1.0, 5.0, 10.0] {
        let road = RoadInput::front_rear(
            &Profile::Step {
                height: y,
                time: 0.0,
            },
            wb,
            v,
        )
        .expect("road");
        // The slowest mode (32 Hz, ζ = 1e-4) decays as exp(−0.012 t): 3000 s leave 1e-15 of
        // it. The response is exact on any grid, so a coarse one will do.
        let options = ResponseOptions {
            grid: SampleGrid {
                t_end: 3000.0,
                dt: 2.5,
            },
            ..Default::default()
        };
        let r = linear_response(&lin, &road, None, &options).expect("response");
        let last = r.len() - 1;
        // Y higher: the heights by Y, nothing else. Along the rolling mode (the zero-stiffness
        // direction z, a double zero pole) the exact answer is 0 too (zᵀB_u = zᵀB_ud = 0), but
        // the rounding of B_u along z (1e-16 of its size) is integrated twice: after 3000 s it
        // has rolled the bike by less than 1e-5 m. Off that direction everything is back to
        // 1e-9.
        let d: Vec<f64> = (0..lin.dof())
            .map(|i| {
                let raised = if heights.contains(&lin.coordinates[i].as_str()) {
                    y
                } else {
                    0.0
                };
                deviation(&r, &lin.q0, i, last) - raised
            })
            .collect();
        let along: f64 = d.iter().zip(z).map(|(a, b)| a * b).sum();
        assert!(along.abs() < 1e-5, "v = {v}: rolled by {along}");
        for i in 0..lin.dof() {
            let off = d[i] - along * z[i];
            assert!(
                off.abs() < 1e-9,
                "v = {v}: {} off by {off}",
                lin.coordinates[i]
            );
            assert!(
                r.qd[(i, last)].abs() < 1e-8,
                "v = {v}: {} rate",
                lin.coordinates[i]
            );
        }
    }
    // Through the contact damper the step launches the front tire ring at c_cont Y / m_tire.
    let road = RoadInput::front_rear(
        &Profile::Step {
            height: y,
            time: 0.0,
        },
        wb,
        5.0,
    )
    .expect("road");
    let pj = PointJacobian::of(&MudBike, &p, &lin.q0).expect("point Jacobian");
    let options = ResponseOptions {
        grid: SampleGrid {
            t_end: 0.01,
            dt: 1e-3,
        },
        ..Default::default()
    };
    let r = linear_response(&lin, &road, Some(&pj), &options).expect("response");
    let i = |name| {
        lin.coordinates
            .iter()
            .position(|c| *c == name)
            .expect("coordinate")
    };
    assert!((r.qd[(i("y_tF"), 0)] - 200.0 * y / 1.0).abs() < 1e-9);
    assert_eq!(r.qd[(i("y_tB"), 0)], 0.0);
    // The linearized centre of the front tire is its height coordinate.
    let (_, ty) = r.point("front_tire").expect("point");
    for (k, &yk) in ty.iter().enumerate() {
        assert!((yk - r.q[(i("y_tF"), k)]).abs() < 1e-9);
    }
}

/// The largest `|nonlinear − linear|` over the heights and angles, relative to the largest
/// linear deviation of the same coordinate.
fn disagreement(y: f64, p: MudBikeParams) -> f64 {
    let (p, lin) = setup_with(p);
    let v = 5.0;
    let profile = Profile::EnvelopedStep {
        height: y,
        radius: 0.25,
        speed: v,
        start: 0.0,
    };
    let road = RoadInput::front_rear(&profile, wheelbase(&p, &lin), v).expect("road");
    // dt = 5e-5 s keeps the first-order-hold error of the curved input below 0.03 % at
    // Y = 0.1 mm (dt² v² / (8 r) against the peak).
    let grid = SampleGrid {
        t_end: 0.25,
        dt: 5e-5,
    };
    let lr = linear_response(
        &lin,
        &road,
        None,
        &ResponseOptions {
            grid,
            ..Default::default()
        },
    )
    .expect("linear");
    let options = SimulationOptions {
        grid,
        rtol: 1e-8,
        atol: 1e-11,
        ..Default::default()
    };
    let zero = vec![0.0; lin.dof()];
    let s = simulate(&MudBike, &p, &lin.q0, &zero, &road, &options).expect("simulation");
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let mut worst = 0.0_f64;
    for name in ["y_f", "th_f", "s", "beta", "y_tF", "y_tB"] {
        let i = lin
            .coordinates
            .iter()
            .position(|c| *c == name)
            .expect("coordinate");
        let mut peak = 0.0_f64;
        let mut err = 0.0_f64;
        for k in 0..lr.len() {
            peak = peak.max(deviation(&lr, &lin.q0, i, k).abs());
            err = err.max((lr.q[(i, k)] - s.history.q[(i, k)]).abs());
        }
        println!(
            "Y = {y}: {name} peak {peak:.3e}, disagreement {:.3e}",
            err / peak
        );
        worst = worst.max(err / peak);
    }
    worst
}

#[test]
fn small_enveloped_steps_agree_with_the_linear_response() {
    // What is left is mostly the cubic contact law (k_cont2 δ³ about δ0 = 6 mm changes the
    // contact stiffness by 3 k_cont2 δ0 Δ for a deflection change Δ): the disagreement
    // shrinks with Y. At 1 mm it is 2.6 % of the peak in the tire heights, below 1 % in the
    // frame and rider motion.
    let p = MudBikeParams::default;
    let (big, small) = (disagreement(1e-3, p()), disagreement(1e-4, p()));
    assert!(big < 0.03, "1 mm step: {big}");
    assert!(small < 0.005, "0.1 mm step: {small}");
    let ratio = big / small;
    assert!(ratio > 5.0, "ratio {ratio}");
}

/// Without the cubic term of the contact law (the linear term raised to the same contact
/// stiffness at the default static deflection), a 1 mm step gives nonlinear and linear responses
/// within 1 % of the peak: what separates them with the cubic law is that law.
#[test]
fn with_a_linear_contact_law_a_1_mm_step_agrees_to_1_percent() {
    let (p0, lin0) = setup();
    let i = lin0
        .coordinates
        .iter()
        .position(|c| *c == "y_tF")
        .expect("y_tF");
    let delta0 = p0.r_tire - lin0.q0[i];
    let mut p = MudBikeParams::default();
    p.k_cont0 += 3.0 * p.k_cont2 * delta0 * delta0;
    p.k_cont2 = 0.0;
    let d = disagreement(1e-3, p);
    assert!(d < 0.01, "1 mm step with a linear contact law: {d}");
}

/// The excursions of a sampled quantity beyond a limit, as the warnings define them: each opens
/// at the first sample outside, closes at the first sample inside again (`None`: outside to
/// the end), and records the sample that is furthest outside: `(start, end, worst, its time)`.
fn excursions(
    t: &[f64],
    value: &[f64],
    excess: impl Fn(f64) -> f64,
) -> Vec<(f64, Option<f64>, f64, f64)> {
    let mut out: Vec<(f64, Option<f64>, f64, f64)> = Vec::new();
    let mut open: Option<(f64, f64, f64)> = None;
    for (k, (&tk, &v)) in t.iter().zip(value).enumerate() {
        match (&mut open, excess(v) > 0.0) {
            (None, true) => open = Some((tk, v, tk)),
            (Some((_, worst, at)), true) => {
                if excess(v) > excess(*worst) {
                    (*worst, *at) = (v, tk);
                }
            }
            (Some((start, worst, at)), false) => {
                out.push((*start, Some(tk), *worst, *at));
                open = None;
            }
            (None, false) => {}
        }
        if k + 1 == t.len()
            && let Some((start, worst, at)) = open
        {
            out.push((start, None, worst, at));
        }
    }
    out
}

#[test]
fn large_enveloped_step_is_flagged() {
    let (p, lin) = setup();
    let v = 5.0;
    let profile = Profile::EnvelopedStep {
        height: 0.1,
        radius: 0.25,
        speed: v,
        start: 0.0,
    };
    let road = RoadInput::front_rear(&profile, wheelbase(&p, &lin), v).expect("road");
    let limits = WarningLimits {
        distances: vec![
            DistanceLimit {
                a: "front_rim".into(),
                b: "front_tire".into(),
                max: 0.1,
            },
            DistanceLimit {
                a: "rear_rim".into(),
                b: "rear_tire".into(),
                max: 0.1,
            },
        ],
        ranges: vec![CoordinateRange {
            coordinate: "th_f".into(),
            min: -0.5,
            max: 0.5,
        }],
        ..Default::default()
    };
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: 2.0,
            dt: 1e-3,
        },
        limits,
        ..Default::default()
    };
    let zero = vec![0.0; lin.dof()];
    let s = simulate(&MudBike, &p, &lin.q0, &zero, &road, &options).expect("simulation");
    for w in &s.warnings {
        println!("{w}");
    }
    let h = &s.history;
    let samples = h.len();
    // Each limit's warnings are exactly the excursions of the time history beyond it.
    let th_f: Vec<f64> = (0..samples).map(|k| h.q[(2, k)]).collect();
    assert_eq!(h.coordinates[2], "th_f");
    let range = excursions(&h.t, &th_f, |x| (x - 0.5).max(-0.5 - x));
    let info = MudBike.info();
    let distance = |a: &str, b: &str| -> Vec<f64> {
        let (ia, ib) = (
            info.point_index(a).expect("point"),
            info.point_index(b).expect("point"),
        );
        let mut pts = vec![0.0; 2 * info.points.len()];
        (0..samples)
            .map(|k| {
                let q: Vec<f64> = h.q.column(k).iter().copied().collect();
                MudBike
                    .points(
                        &p,
                        &mbody::core::State::configuration(&q),
                        &mut MudBike.scratch(),
                        &mut pts,
                    )
                    .expect("sizes");
                (pts[2 * ia] - pts[2 * ib]).hypot(pts[2 * ia + 1] - pts[2 * ib + 1])
            })
            .collect()
    };
    let mut checked = 0;
    for (kind, expected) in [
        ("th_f", range),
        (
            "front",
            excursions(&h.t, &distance("front_rim", "front_tire"), |d| d - 0.1),
        ),
        (
            "rear",
            excursions(&h.t, &distance("rear_rim", "rear_tire"), |d| d - 0.1),
        ),
    ] {
        let got: Vec<(f64, Option<f64>, f64, f64)> = s
            .warnings
            .iter()
            .filter(|w| match &w.kind {
                WarningKind::OutOfRange { coordinate, .. } => kind == *coordinate,
                WarningKind::Distance { a, .. } => a.starts_with(kind),
                _ => false,
            })
            .map(|w| (w.start, w.end, w.worst, w.worst_time))
            .collect();
        assert!(
            !expected.is_empty(),
            "{kind}: the 0.1 m step at 5 m/s exceeds it"
        );
        assert_eq!(got, expected, "{kind}");
        checked += got.len();
    }
    // The frame pitches beyond ±0.5 rad within the first second (the README's claim at 5 m/s).
    assert!(
        s.warnings
            .iter()
            .any(|w| matches!(w.kind, WarningKind::OutOfRange { .. }) && w.start < 1.0)
    );
    // Lift-off: the warnings are the located intervals, and the deflections of the samples
    // agree with them: negative inside an interval, positive outside (the event is between
    // samples, so the samples next to it may be either).
    let lift: Vec<(f64, Option<f64>)> = s
        .warnings
        .iter()
        .filter(|w| matches!(w.kind, WarningKind::LiftOff { .. }))
        .map(|w| (w.start, w.end))
        .collect();
    let mut located: Vec<(f64, Option<f64>)> =
        s.contacts.iter().flat_map(|c| c.lift_off.clone()).collect();
    located.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(lift, located);
    checked += lift.len();
    let dt = options.grid.dt;
    for c in &s.contacts {
        assert!(!c.lift_off.is_empty(), "{} never lifts off", c.name);
        for (k, (&t, &d)) in h.t.iter().zip(&c.deflection).enumerate() {
            let off = c
                .lift_off
                .iter()
                .any(|&(a, b)| t > a + dt && b.is_none_or(|b| t < b - dt));
            let on = c
                .lift_off
                .iter()
                .all(|&(a, b)| t < a - dt || b.is_some_and(|b| t > b + dt));
            assert!(
                !off || d < 0.0,
                "{} at sample {k} ({t} s): {d} while lifted",
                c.name
            );
            assert!(
                !on || d > 0.0,
                "{} at sample {k} ({t} s): {d} in contact",
                c.name
            );
        }
    }
    // No deflection passes the default 0.05 m limit, and no such warning is given.
    let deepest = s
        .contacts
        .iter()
        .flat_map(|c| c.deflection.iter().copied())
        .fold(0.0, f64::max);
    assert!(deepest < 0.05, "deepest deflection {deepest}");
    assert_eq!(checked, s.warnings.len(), "every warning accounted for");
    // Both tires leave the ground; the front one first, shortly after it meets the edge
    // (t = 0 .. 0.04 s) and before the rear one does (t0 = 0.17 s).
    let first = s.contacts[0].lift_off[0].0;
    assert!(first > 0.04 && first < 0.17, "front lift-off at {first}");
}

/// The 2 % settling time of the heights after the ideal 0.1 m step, at 1, 5 and 10 m/s, from
/// the envelope of the exact response (30 s at 1 ms) and the pole that carries it.
///
/// Once the fast modes have died out the heights' deviation from their settled values decays
/// as `A e^(−σ t)`; fitted to the local maxima of `e(t) = max_h |δq_h − Y|` between 5 and 25 s,
/// `σ` must be the decay rate `−Re λ` of one of the poles of the first-order matrix assembled
/// here (the 4.17 Hz bounce pole), within 1 %: what is left of the other poles in the heights
/// perturbs the fit by its misfit, asserted below 5 % of the envelope (it is 0.5 %). The
/// envelope crosses the band `b = 0.002 m` at `ln(A / b) / σ`; `|δq|` peaks twice a period, so
/// the last sample outside the band lies within half a period `π / Im λ` before that crossing
/// (widened by the fit's error in time), and the study's settling time is that sample.
#[test]
fn settling_follows_the_envelope_of_the_pole_that_carries_it() {
    let (p, lin) = setup();
    let wb = wheelbase(&p, &lin);
    let y = 0.1;
    let band = 0.02 * y;
    let rows: Vec<(usize, f64)> = ["y_f", "y_tF", "y_tB"]
        .iter()
        .map(|h| {
            let i = lin.coordinates.iter().position(|c| c == h).expect("height");
            (i, y)
        })
        .collect();
    let poles = assert_poles(&lin, &lin.mass, &lin.damping, &lin.stiffness);
    let mut o = mudbike_study_options();
    o.step.grid.t_end = 0.2;
    let study = mbody::study::run(&MudBike, &p, &o).expect("study");
    for (case, v) in study.steps.iter().zip([1.0, 5.0, 10.0]) {
        assert_eq!(case.speed, v);
        let r = ideal_step(&lin, y, wb, v, 30.0, 1e-3);
        let env = envelope(&r, lin.q0.as_slice(), &rows, (5.0, 25.0), band);
        let carrier = poles
            .iter()
            .filter(|l| l.im > 0.0)
            .min_by(|a, b| {
                (a.re + env.decay)
                    .abs()
                    .total_cmp(&(b.re + env.decay).abs())
            })
            .expect("an oscillatory pole");
        let period = 2.0 * std::f64::consts::PI / carrier.im;
        let settling = case
            .analysis
            .settling
            .as_ref()
            .and_then(|s| s.time())
            .flatten()
            .expect("settled within the horizon");
        println!(
            "{v} m/s: σ {:.4} (pole {carrier}), misfit {:.3}, envelope crosses at {:.2} s, \
             last outside {:.3} s, study {settling:.3} s",
            env.decay, env.misfit, env.crossing, env.last_outside
        );
        assert!(
            (env.decay + carrier.re).abs() <= 0.01 * -carrier.re,
            "{v} m/s: σ {} against the pole {carrier}",
            env.decay
        );
        assert!(env.misfit < 0.05, "{v} m/s: misfit {}", env.misfit);
        // The fit's own error in time: a misfit m in the envelope is ln(1 + m) / σ.
        let slack = env.misfit.ln_1p() / env.decay;
        assert!(
            env.last_outside <= env.crossing + slack
                && env.last_outside >= env.crossing - period / 2.0 - slack,
            "{v} m/s: last outside {} vs the envelope's crossing {} (half period {})",
            env.last_outside,
            env.crossing,
            period / 2.0
        );
        // The study follows the same exact response on its own grid: the same sample.
        assert!(
            (settling - env.last_outside).abs() <= 1e-3 + 1e-9,
            "{v} m/s: settling {settling} vs {}",
            env.last_outside
        );
    }
}

/// The mud bike without any damping (`c_sus = c_arm = c_cont = 0`) dropped 5 cm onto flat
/// ground: both tires are off the ground at the start, touch down, lift off again and bounce
/// (some 25 intervals off the ground in 1.5 s). Nothing dissipates, so `T + V`, with each
/// contact's energy counted only while it touches, stays at its initial value through every
/// lift-off and touchdown. What changes it is the integrator: TR-BDF2 keeps each step's local
/// error below `rtol` of the states (`atol` a thousandth of it), so the energy, a smooth
/// function of the states, drifts by at most the sum of the local errors: the bound asserted is
/// `steps · rtol` of the drop's energy `m g h`. And the drift must grow with the tolerance:
/// one made by the switching (a force switched at the wrong deflection, an event missed) would
/// not shrink as the steps are refined.
#[test]
fn undamped_bike_keeps_its_energy_through_lift_off_and_touchdown() {
    let mut p = MudBikeParams::default();
    (p.c_sus, p.c_arm, p.c_cont) = (0.0, 0.0, 0.0);
    let (p, lin) = setup_with(p);
    assert_eq!(lin.damping.amax(), 0.0);
    let drop = 0.05;
    let mut q = lin.q0.as_slice().to_vec();
    for name in ["y_f", "y_tF", "y_tB"] {
        q[lin
            .coordinates
            .iter()
            .position(|c| *c == name)
            .expect("height")] += drop;
    }
    let total = p.m_f + p.m_b + 2.0 * p.m_wheel + 2.0 * p.m_tire;
    let scale = total * p.g * drop;
    let road = RoadInput::new(vec![Profile::Zero, Profile::Zero]).expect("road");
    let zero = vec![0.0; lin.dof()];
    let drift = |rtol: f64| {
        let options = SimulationOptions {
            grid: SampleGrid {
                t_end: 1.5,
                dt: 1e-3,
            },
            rtol,
            atol: 1e-3 * rtol,
            limits: WarningLimits::default(),
            ..Default::default()
        };
        let s = simulate(&MudBike, &p, &q, &zero, &road, &options).expect("simulation");
        // The history's V stores a contact's energy only while it pushes; with no damping
        // nothing is dissipated, so `T + V` alone is the balance.
        let energy = s.history.energy.as_ref().expect("energy");
        assert!(energy.dissipated.iter().all(|&w| w.abs() <= 1e-9 * scale));
        let e = energy.total();
        let d = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / scale;
        let switches: usize = s.contacts.iter().map(|c| c.lift_off.len()).sum();
        println!(
            "rtol {rtol:e}: drift {d:.3e} of m g h over {} steps, {} events, lift-offs {:?}",
            s.stats.steps,
            s.stats.events,
            s.contacts.iter().map(|c| &c.lift_off).collect::<Vec<_>>()
        );
        (d, s.stats.steps, switches)
    };
    let (fine, steps, switches) = drift(1e-9);
    // Both tires start in the air, touch down and lift off again at least once more.
    assert!(switches >= 4, "{switches} lift-off intervals");
    assert!(
        fine <= steps as f64 * 1e-9,
        "drift {fine:e} over {steps} steps"
    );
    let (coarse, _, _) = drift(1e-7);
    assert!(
        coarse > 2.0 * fine,
        "drift {coarse:e} at 1e-7 against {fine:e} at 1e-9"
    );
}
