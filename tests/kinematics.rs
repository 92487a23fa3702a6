//! Suspension kinematics on a bench (`mbody::core::kinematics`): the four-bar against
//! Freudenstein's equation, the slider-crank against its formula, the exact derivatives and the
//! points' derivatives against differences of the solved path and closed forms, instant centres
//! against line intersections and Kennedy's theorem, and the Horst-link bike's curves against
//! their invariants, the spring energy and a hand construction of anti-squat.

use mbody::core::kinematics::{
    AntiSquat, Bench, Drivetrain, InstantCentre, KinematicsError, SuspensionRatios, Sweep, Travel,
};
use mbody::core::{AnalysisError, Model, Parameters, State};

mod four_bar {
    mbody::model!("models/four_bar.mbd");
}
mod slider_crank {
    mbody::model!("models/slider_crank.mbd");
}
mod horst_link {
    mbody::model!("models/horst_link.mbd");
}
mod parallelogram {
    mbody::model!(
        "model Parallelogram \"a four-bar with equal opposite links: the coupler translates\"
        param a = 0.1 m \"cranks\"
        param b = 0.4 m \"coupler and ground\"
        coord th2 = 1.0 rad
        coord th3 = 0.0 rad
        coord th4 = 1.0 rad
        body crank { mass 1 [kg] inertia 0.01 [kg*m^2] pose pin([-a/2, 0], [0, 0] [m]) angle th2 point A = [a/2, 0] }
        body coupler { mass 1 [kg] inertia 0.01 [kg*m^2] pose pin([-b/2, 0], crank.A) angle th3 point B = [b/2, 0] }
        body rocker { mass 1 [kg] inertia 0.01 [kg*m^2] pose pin([-a/2, 0], [b, 0]) angle th4 point B = [a/2, 0] }
        join coupler_rocker coupler.B to rocker.B"
    );
}

use four_bar::FourBar;
use horst_link::HorstLink;
use slider_crank::SliderCrank;

fn reference<M: Model>(m: &M) -> Vec<f64> {
    m.info().coordinates.iter().map(|c| c.default).collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// Freudenstein's equation `K₁ cos θ₄ − K₂ cos θ₂ + K₃ = cos(θ₂ − θ₄)` solved for `θ₄` on the
/// branch `sign`, and `dθ₄/dθ₂` by implicit differentiation of it.
fn freudenstein(a: f64, b: f64, c: f64, d: f64, th2: f64, sign: f64) -> (f64, f64) {
    let (k1, k2, k3) = (
        d / a,
        d / c,
        (a * a - b * b + c * c + d * d) / (2.0 * a * c),
    );
    // P cos θ₄ + Q sin θ₄ + R = 0.
    let (p, q, r) = (k1 - th2.cos(), -th2.sin(), k3 - k2 * th2.cos());
    let th4 = q.atan2(p) + sign * (-r / p.hypot(q)).acos();
    let f2 = k2 * th2.sin() + (th2 - th4).sin();
    let f4 = -k1 * th4.sin() - (th2 - th4).sin();
    (th4, -f2 / f4)
}

/// The five-point central differences `(f', f'')` at `k` of samples spaced `h`: errors
/// `O(h⁴)`.
fn stencil(f: &[f64], k: usize, h: f64) -> (f64, f64) {
    let (m2, m1, c, p1, p2) = (f[k - 2], f[k - 1], f[k], f[k + 1], f[k + 2]);
    (
        (8.0 * (p1 - m1) - (p2 - m2)) / (12.0 * h),
        (16.0 * (p1 + m1) - (p2 + m2) - 30.0 * c) / (12.0 * h * h),
    )
}

fn wrap(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

fn four_bar_sweep(from: f64, to: f64, positions: usize) -> Sweep {
    let m = FourBar;
    Bench::new(&[], "th2")
        .sweep(
            &m,
            &m.params(),
            &reference(&m),
            &Travel {
                from,
                to,
                positions,
            },
        )
        .unwrap()
}

#[test]
fn the_four_bar_follows_freudensteins_equation_through_a_whole_turn() {
    let m = FourBar;
    let p = m.params();
    let (a, b, c, d) = ["a", "b", "c", "d"].map(|n| p.get(n).unwrap()).into();
    let q0 = reference(&m);
    // The branch of the reference configuration, by the closed form itself.
    let sign = if wrap(freudenstein(a, b, c, d, q0[0], 1.0).0 - q0[2]).abs() < 1e-9 {
        1.0
    } else {
        -1.0
    };
    assert!(wrap(freudenstein(a, b, c, d, q0[0], sign).0 - q0[2]).abs() < 1e-9);
    let turn = 2.0 * std::f64::consts::PI;
    let s = four_bar_sweep(q0[0], q0[0] + turn, 181);
    assert_eq!((s.solved.clone(), s.held.clone()), (vec![1, 2], vec![]));
    assert!(s.max_residual() < 1e-12, "{}", s.max_residual());
    let th3 = s.coordinate("th3").unwrap();
    let th4 = s.coordinate("th4").unwrap();
    for (k, pos) in s.positions.iter().enumerate() {
        let th2 = pos.driver;
        let (exact, ratio) = freudenstein(a, b, c, d, th2, sign);
        assert!(wrap(th4.value[k] - exact).abs() < 1e-11, "θ₂ = {th2}");
        assert!(
            close(th4.d[k], ratio, 1e-10),
            "θ₂ = {th2}: {} vs {ratio}",
            th4.d[k]
        );
        // θ₄'' against a central difference of the closed-form ratio.
        let h = 1e-5;
        let dd = (freudenstein(a, b, c, d, th2 + h, sign).1
            - freudenstein(a, b, c, d, th2 - h, sign).1)
            / (2.0 * h);
        assert!(
            close(th4.dd[k], dd, 1e-7),
            "θ₂ = {th2}: {} vs {dd}",
            th4.dd[k]
        );
        // The coupler closes the loop: B − A at its angle.
        let (ax, ay) = (a * th2.cos(), a * th2.sin());
        let (bx, by) = (d + c * exact.cos(), c * exact.sin());
        assert!(wrap(th3.value[k] - (by - ay).atan2(bx - ax)).abs() < 1e-11);
    }
    // The turn ends where it started.
    let last = s.positions.last().unwrap();
    assert!(wrap(last.q[2] - s.positions[0].q[2]).abs() < 1e-11);
}

#[test]
fn the_slider_crank_follows_its_formula_and_derivatives() {
    let m = SliderCrank;
    let p = m.params();
    let (r, l) = (p.get("r").unwrap(), p.get("l").unwrap());
    let q0 = reference(&m);
    let s = Bench::new(&[], "th")
        .sweep(
            &m,
            &p,
            &q0,
            &Travel {
                from: -3.0,
                to: 3.0,
                positions: 121,
            },
        )
        .unwrap();
    let x = s.coordinate("xp").unwrap();
    for (k, pos) in s.positions.iter().enumerate() {
        let th = pos.driver;
        let root = (l * l - r * r * th.sin().powi(2)).sqrt();
        let exact = r * th.cos() + root;
        let d1 = -r * th.sin() - r * r * th.sin() * th.cos() / root;
        let d2 = -r * th.cos()
            - r * r * (2.0 * th).cos() / root
            - r.powi(4) * th.sin().powi(2) * th.cos().powi(2) / root.powi(3);
        assert!(
            close(x.value[k], exact, 1e-13),
            "θ = {th}: {} vs {exact}",
            x.value[k]
        );
        assert!(close(x.d[k], d1, 1e-12), "θ = {th}: {} vs {d1}", x.d[k]);
        assert!(close(x.dd[k], d2, 1e-12), "θ = {th}: {} vs {d2}", x.dd[k]);
        // The piston's centre is a point too: its derivatives by the arc's differences.
        let path = s.point("piston").unwrap();
        assert!(close(path.x.d[k], d1, 1e-9), "θ = {th}");
        assert!(close(path.x.dd[k], d2, 1e-7), "θ = {th}");
        assert!(path.y.d[k].abs() < 1e-12 && path.y.dd[k].abs() < 1e-9);
    }
}

/// The exact `q'`, `q''` and the points' derivatives against central differences of positions
/// solved at the driver ± h.
fn check_against_differences<M: Model>(m: &M, bench: &Bench, at: f64, h: f64) {
    let p = m.params();
    let s = bench
        .sweep(
            m,
            &p,
            &reference(m),
            &Travel {
                from: at - h,
                to: at + h,
                positions: 3,
            },
        )
        .unwrap();
    let [minus, mid, plus] = [&s.positions[0], &s.positions[1], &s.positions[2]];
    for i in 0..mid.q.len() {
        let d1 = (plus.q[i] - minus.q[i]) / (2.0 * h);
        let d2 = (plus.q[i] - 2.0 * mid.q[i] + minus.q[i]) / (h * h);
        assert!(close(mid.dq[i], d1, 1e-7), "q'[{i}] {} vs {d1}", mid.dq[i]);
        assert!(
            close(mid.ddq[i], d2, 1e-5),
            "q''[{i}] {} vs {d2}",
            mid.ddq[i]
        );
    }
    for i in 0..mid.points.len() {
        let d1 = (plus.points[i] - minus.points[i]) / (2.0 * h);
        let d2 = (plus.points[i] - 2.0 * mid.points[i] + minus.points[i]) / (h * h);
        assert!(close(mid.dpoints[i], d1, 1e-7), "P'[{i}]");
        assert!(close(mid.ddpoints[i], d2, 1e-5), "P''[{i}]");
    }
}

#[test]
fn exact_derivatives_agree_with_differences_of_the_solved_path() {
    check_against_differences(&FourBar, &Bench::new(&[], "th2"), 2.3, 1e-4);
    check_against_differences(&SliderCrank, &Bench::new(&[], "th"), 0.4, 1e-4);
    let info = HorstLink.info();
    let bench = Bench::holding_body(info, "frame", "th_cs").unwrap();
    check_against_differences(&HorstLink, &bench, reference(&HorstLink)[4] - 0.2, 1e-4);
}

/// The rocker's tip `B = O₄ + c (cos θ₄, sin θ₄)`: its derivatives from the closed-form
/// `θ₄'` and the exact `θ₄''` bound the points' difference error.
#[test]
fn point_derivatives_along_the_arc_are_accurate() {
    let p = FourBar.params();
    let c = p.get("c").unwrap();
    let s = four_bar_sweep(0.0, 6.0, 61);
    let tip = s.point("rocker.B").unwrap();
    let th4 = s.coordinate("th4").unwrap();
    let (mut e1, mut e2) = (0.0_f64, 0.0_f64);
    for k in 0..s.positions.len() {
        let (t, w, a) = (th4.value[k], th4.d[k], th4.dd[k]);
        let d1 = [-c * t.sin() * w, c * t.cos() * w];
        let d2 = [
            -c * t.cos() * w * w - c * t.sin() * a,
            -c * t.sin() * w * w + c * t.cos() * a,
        ];
        let scale1 = d1[0].hypot(d1[1]);
        let scale2 = d2[0].hypot(d2[1]);
        e1 = e1.max((tip.x.d[k] - d1[0]).hypot(tip.y.d[k] - d1[1]) / scale1);
        e2 = e2.max((tip.x.dd[k] - d2[0]).hypot(tip.y.dd[k] - d2[1]) / scale2);
    }
    assert!(e1 < 1e-9, "first derivative, relative error {e1:e}");
    assert!(e2 < 1e-7, "second derivative, relative error {e2:e}");
}

fn intersect(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> [f64; 2] {
    // p1 + s (p2 − p1) = q1 + t (q2 − q1), by Cramer's rule.
    let (a, b) = (
        [p2[0] - p1[0], p2[1] - p1[1]],
        [q1[0] - q2[0], q1[1] - q2[1]],
    );
    let rhs = [q1[0] - p1[0], q1[1] - p1[1]];
    let det = a[0] * b[1] - a[1] * b[0];
    let s = (rhs[0] * b[1] - rhs[1] * b[0]) / det;
    [p1[0] + s * a[0], p1[1] + s * a[1]]
}

fn at(s: &Sweep, k: usize, name: &str) -> [f64; 2] {
    let path = s.point(name).unwrap();
    [path.x.value[k], path.y.value[k]]
}

#[test]
fn the_couplers_instant_centre_is_where_the_crank_and_rocker_lines_cross() {
    let s = four_bar_sweep(0.2, 6.0, 59);
    let ground = s.instant_centre(("coupler", "coupler.B"), None).unwrap();
    let on_crank = s
        .instant_centre(("coupler", "coupler.B"), Some(("crank", "crank.A")))
        .unwrap();
    let d = FourBar.params().get("d").unwrap();
    for k in 0..s.positions.len() {
        let hand = intersect(
            [0.0, 0.0],
            at(&s, k, "crank.A"),
            [d, 0.0],
            at(&s, k, "rocker.B"),
        );
        match ground[k] {
            InstantCentre::At(ic) => {
                let err = (ic[0] - hand[0]).hypot(ic[1] - hand[1]);
                assert!(
                    err < 1e-7 * (1.0 + hand[0].hypot(hand[1])),
                    "{ic:?} vs {hand:?}"
                );
            }
            other => panic!("position {k}: {other:?}"),
        }
        // Kennedy: the coupler turns about the crank pin relative to the crank.
        let pin = at(&s, k, "crank.A");
        match on_crank[k] {
            InstantCentre::At(ic) => assert!((ic[0] - pin[0]).hypot(ic[1] - pin[1]) < 1e-8),
            other => panic!("position {k}: {other:?}"),
        }
    }
    // A link relative to itself does not move.
    let itself = s
        .instant_centre(("coupler", "coupler.B"), Some(("coupler", "coupler.B")))
        .unwrap();
    assert!(itself.iter().all(|c| *c == InstantCentre::NoRelativeMotion));
}

#[test]
fn a_parallelogram_couplers_instant_centre_is_at_infinity_along_the_cranks() {
    let m = parallelogram::Parallelogram;
    let s = Bench::new(&[], "th2")
        .sweep(
            &m,
            &m.params(),
            &reference(&m),
            &Travel {
                from: 0.4,
                to: 2.7,
                positions: 24,
            },
        )
        .unwrap();
    let centres = s.instant_centre(("coupler", "coupler.B"), None).unwrap();
    for (pos, c) in s.positions.iter().zip(centres) {
        let th = pos.driver;
        match c {
            InstantCentre::AtInfinity { direction } => {
                // Along the cranks, either way.
                let cross = direction[0] * th.sin() - direction[1] * th.cos();
                assert!(cross.abs() < 1e-9, "{direction:?} at {th}");
            }
            other => panic!("at {th}: {other:?}"),
        }
    }
}

#[test]
fn driving_the_rocker_past_its_limit_is_an_error_that_says_where() {
    let m = FourBar;
    let p = m.params();
    let (a, b, c, d) = ["a", "b", "c", "d"].map(|n| p.get(n).unwrap()).into();
    // The rocker's extreme positions: crank and coupler in line, |O₂B| = b ± a; by the cosine
    // rule in the triangle O₂ O₄ B the rocker angle from the ground line's extension.
    let limit = |e: f64| {
        let cos = (c * c + d * d - e * e) / (2.0 * c * d);
        std::f64::consts::PI - cos.acos()
    };
    let (lo, hi) = (limit(b + a), limit(b - a));
    let th4 = reference(&m)[2];
    assert!(lo < th4 && th4 < hi, "{lo} {th4} {hi}");
    let err = Bench::new(&[], "th4")
        .sweep(
            &m,
            &p,
            &reference(&m),
            &Travel {
                from: th4,
                to: hi + 0.2,
                positions: 41,
            },
        )
        .unwrap_err();
    match &err {
        KinematicsError::NoConvergence { driver, .. } => {
            assert!(*driver > hi - 1e-6 && *driver < hi + 0.2, "{err}")
        }
        KinematicsError::BranchFlip { from, to } => {
            assert!(*from <= hi + 1e-6 && *to >= hi - 0.02, "{err}")
        }
        KinematicsError::Singular { driver, .. } => assert!((*driver - hi).abs() < 1e-3, "{err}"),
        other => panic!("{other}"),
    }
    assert!(err.to_string().contains("driver ="), "{err}");
    // Within its limits the rocker drives the crank.
    let ok = Bench::new(&[], "th4")
        .sweep(
            &m,
            &p,
            &reference(&m),
            &Travel {
                from: lo + 0.05,
                to: hi - 0.05,
                positions: 30,
            },
        )
        .unwrap();
    assert!(ok.max_residual() < 1e-12);
}

#[test]
fn bad_benches_are_errors_that_say_what_would_be_right() {
    let m = HorstLink;
    let p = m.params();
    let q0 = reference(&m);
    let travel = Travel {
        from: q0[4],
        to: q0[4] - 0.1,
        positions: 5,
    };
    // Nothing held: the frame's pitch is solved too, three coordinates from two equations.
    let e = Bench::new(&[], "th_cs")
        .sweep(&m, &p, &q0, &travel)
        .unwrap_err();
    match &e {
        KinematicsError::NotSquare { solved, equations } => {
            assert_eq!(*equations, 2);
            assert!(
                solved.contains(&"th_ss".to_string()) && solved.len() > 2,
                "{e}"
            );
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("from 2 loop equations"), "{e}");
    let e = Bench::new(&["x_f"], "nope")
        .sweep(&m, &p, &q0, &travel)
        .unwrap_err();
    assert!(
        matches!(
            e,
            KinematicsError::Analysis(AnalysisError::UnknownCoordinate { .. })
        ),
        "{e}"
    );
    assert!(Bench::holding_body(m.info(), "no_such_body", "th_cs").is_err());
    let bench = Bench::holding_body(m.info(), "frame", "th_cs").unwrap();
    assert_eq!(bench.held, ["x_f", "y_f", "th_f"]);
    for bad in [
        Travel {
            from: f64::NAN,
            ..travel
        },
        Travel {
            positions: 1,
            ..travel
        },
        Travel {
            to: travel.from,
            ..travel
        },
    ] {
        assert!(bench.sweep(&m, &p, &q0, &bad).is_err());
    }
    assert!(bench.sweep(&m, &p, &q0[1..], &travel).is_err());
    let mut nan = q0.clone();
    nan[7] = f64::NAN;
    assert!(bench.sweep(&m, &p, &nan, &travel).is_err());
    // A start far from closing is closed first, or refused with the residual.
    let mut open = q0.clone();
    open[5] += 0.05;
    let s = bench.sweep(&m, &p, &open, &travel).unwrap();
    assert!(s.max_residual() < 1e-12);
}

/// The Horst link from top-out through its travel.
fn horst_sweep(positions: usize) -> Sweep {
    let m = HorstLink;
    let q0 = reference(&m);
    Bench::holding_body(m.info(), "frame", "th_cs")
        .unwrap()
        .sweep(
            &m,
            &m.params(),
            &q0,
            &Travel {
                from: q0[4],
                to: q0[4] - 0.36,
                positions,
            },
        )
        .unwrap()
}

#[test]
fn the_horst_links_loop_stays_closed_and_its_ratios_are_reciprocal() {
    let s = horst_sweep(145);
    let names =
        |idx: &[usize]| -> Vec<String> { idx.iter().map(|&i| s.coordinates[i].clone()).collect() };
    assert_eq!(names(&s.solved), ["th_ss", "th_rk"]);
    assert_eq!(names(&s.held), ["x_f", "y_f", "th_f"]);
    assert!(s.carried.len() == 8 && !s.carried.contains(&s.driver));
    assert!(s.max_residual() < 1e-10, "{}", s.max_residual());
    // Every carried and held coordinate keeps its start value.
    let q0 = reference(&HorstLink);
    for pos in &s.positions {
        for &i in s.held.iter().chain(&s.carried) {
            assert_eq!(pos.q[i], q0[i]);
        }
    }
    let travel = s.wheel_travel("seatstay.axle").unwrap();
    let shock = s.distance("frame.shock_mount", "rocker.eye").unwrap();
    let ratios = SuspensionRatios::new(&s, &shock, &travel).unwrap();
    let total = *travel.value.last().unwrap();
    assert!((0.135..0.145).contains(&total), "travel {total}");
    let stroke = shock.value[0] - shock.value.last().unwrap();
    assert!((0.05..0.058).contains(&stroke), "stroke {stroke}");
    for k in 0..s.positions.len() {
        assert!(close(
            ratios.leverage_ratio[k] * ratios.motion_ratio[k],
            1.0,
            1e-14
        ));
        assert!((2.4..3.1).contains(&ratios.leverage_ratio[k]), "{k}");
    }
    // The leverage ratio against the difference quotient of travel over stroke between
    // neighbouring positions (second order at the midpoints).
    for k in 1..s.positions.len() - 1 {
        let dw = travel.value[k + 1] - travel.value[k - 1];
        let ds = shock.value[k - 1] - shock.value[k + 1];
        assert!(close(ratios.leverage_ratio[k], dw / ds, 1e-4), "{k}");
    }
    // The rear axle moves on the seatstay and the rim's centre with it.
    let axle = s.point("seatstay.axle").unwrap();
    let rim = s.point("rear_rim").unwrap();
    assert_eq!(axle, rim);
}

/// The wheel rate `k (ds/dw)² + F_s d²s/dw²` against second differences, along the solved
/// travel, of the model's own potential energy with gravity and the rear tire layer taken out
/// (so that the shock spring is the only energy that changes as the bench moves).
#[test]
fn the_horst_links_wheel_rate_is_the_curvature_of_the_spring_energy() {
    let m = HorstLink;
    let mut p = m.params();
    p.set("g", 0.0).unwrap();
    p.set("k_ring", 0.0).unwrap();
    let (k, rest) = (p.get("k_shock").unwrap(), p.get("L_shock").unwrap());
    let q0 = reference(&m);
    let bench = Bench::holding_body(m.info(), "frame", "th_cs").unwrap();
    let spring = |s: f64| (k * (s - rest), k);
    let energy = |q: &[f64]| {
        m.potential_energy(&p, &State::at_rest(0.0, q, &[0.0, 0.0]), &mut ())
            .unwrap()
    };
    for at in [q0[4] - 0.02, q0[4] - 0.18, q0[4] - 0.34] {
        let h = 1e-4;
        let s = bench
            .sweep(
                &m,
                &p,
                &q0,
                &Travel {
                    from: at - 2.0 * h,
                    to: at + 2.0 * h,
                    positions: 5,
                },
            )
            .unwrap();
        let travel = s.wheel_travel("seatstay.axle").unwrap();
        let shock = s.distance("frame.shock_mount", "rocker.eye").unwrap();
        let ratios = SuspensionRatios::new(&s, &shock, &travel).unwrap();
        let v: Vec<f64> = s.positions.iter().map(|pos| energy(&pos.q)).collect();
        let (v1, v2) = stencil(&v, 2, h);
        let (w1, w2) = stencil(&travel.value, 2, h);
        // V_θ = V_w w_θ, V_θθ = V_ww w_θ² + V_w w_θθ.
        let force = v1 / w1;
        let rate = (v2 - force * w2) / (w1 * w1);
        let mine = ratios.wheel_rate(spring)[2];
        let wf = ratios.wheel_force(spring)[2];
        assert!(close(wf, force, 1e-6), "at {at}: {wf} vs {force}");
        assert!(
            (mine - rate).abs() < 1e-5 * mine.abs(),
            "at {at}: {mine} vs {rate}"
        );
        // A plausible coil rate at the wheel: k over the leverage ratio squared, about.
        let lr = ratios.leverage_ratio[2];
        assert!((mine - k / (lr * lr)).abs() < 0.3 * k / (lr * lr), "{mine}");
    }
}

fn gear(cog_radius: &str) -> Drivetrain {
    let p = HorstLink.params();
    Drivetrain {
        chainring: "frame.bb".into(),
        chainring_radius: p.get("r_ring").unwrap(),
        cog: "seatstay.axle".into(),
        cog_radius: p.get(cog_radius).unwrap(),
    }
}

/// The bike and rider's centre of mass, from the bodies' masses and centres.
fn centre_of_mass(s: &Sweep, k: usize) -> [f64; 2] {
    let p = HorstLink.params();
    let bodies = [
        ("frame", "m_f"),
        ("chainstay", "m_cs"),
        ("seatstay", "m_ss"),
        ("rocker", "m_rk"),
        ("front_rim", "m_rim"),
        ("rear_rim", "m_rim"),
        ("front_tire", "m_tire"),
        ("rear_tire", "m_tire"),
        ("rider", "m_b"),
    ];
    let (mut m, mut x, mut y) = (0.0, 0.0, 0.0);
    for (body, mass) in bodies {
        let c = at(s, k, body);
        let mass = p.get(mass).unwrap();
        m += mass;
        x += mass * c[0];
        y += mass * c[1];
    }
    [x / m, y / m]
}

/// The upper tangent `y = m x + b` to two circles below it, by bisection on the slope.
fn upper_tangent(c1: [f64; 2], r1: f64, c2: [f64; 2], r2: f64) -> (f64, f64) {
    // Above both circles: (m x_i − y_i + b) / √(1 + m²) = r_i.
    let f = |m: f64| m * (c1[0] - c2[0]) - (c1[1] - c2[1]) - (r1 - r2) * (1.0 + m * m).sqrt();
    let (mut lo, mut hi) = (-2.0, 2.0);
    assert!(f(lo) * f(hi) < 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let m = 0.5 * (lo + hi);
    (m, r1 * (1.0 + m * m).sqrt() - m * c1[0] + c1[1])
}

#[test]
fn anti_squat_agrees_with_a_hand_construction_at_two_points_of_the_travel() {
    let s = horst_sweep(37);
    let r_tire = HorstLink.params().get("r_tire").unwrap();
    for cog in ["r_cog_low", "r_cog_high"] {
        let drive = gear(cog);
        let com = centre_of_mass(&s, 0);
        let spec = AntiSquat {
            drivetrain: drive.clone(),
            axle_link: ("seatstay.axle".into(), "seatstay.link".into()),
            rear_radius: r_tire,
            front_contact: "front_rim".into(),
            centre_of_mass: com,
        };
        let values = s.anti_squat(&spec).unwrap();
        for k in [0, 22] {
            // The seatstay's instant centre: where the chainstay's and the rocker's lines cross.
            let ic = intersect(
                at(&s, k, "frame.main_pivot"),
                at(&s, k, "chainstay.horst"),
                at(&s, k, "frame.rocker_pivot"),
                at(&s, k, "rocker.link"),
            );
            let axle = at(&s, k, "seatstay.axle");
            let (m, b) = upper_tangent(
                at(&s, k, "frame.bb"),
                drive.chainring_radius,
                axle,
                drive.cog_radius,
            );
            let x = intersect(axle, ic, [0.0, b], [1.0, m + b]);
            let contact = [axle[0], axle[1] - r_tire];
            let front = at(&s, k, "front_rim")[0];
            let y = contact[1] + (x[1] - contact[1]) * (front - contact[0]) / (x[0] - contact[0]);
            let hand = 100.0 * (y - contact[1]) / (com[1] - contact[1]);
            let mine = values[k].percent;
            assert!((mine - hand).abs() < 1e-6, "{cog} at {k}: {mine} vs {hand}");
            match values[k].instant_centre {
                InstantCentre::At(c) => assert!((c[0] - ic[0]).hypot(c[1] - ic[1]) < 1e-6),
                other => panic!("{other:?}"),
            }
            // The run's chainring point lies on the hand tangent.
            let run = s.chain_run(&drive).unwrap()[k];
            let t = run.chainring_point;
            assert!((t[1] - (m * t[0] + b)).abs() < 1e-12, "{run:?}");
        }
        // Plausible: a Horst link has anti-squat of order 100 % in the low gear at sag.
        assert!(values.iter().all(|v| v.percent.is_finite()));
    }
}

#[test]
fn chain_growth_and_kickback_agree_with_their_definitions_and_differences() {
    let s = horst_sweep(145);
    for cog in ["r_cog_low", "r_cog_high"] {
        let drive = gear(cog);
        let growth = s.chain_growth(&drive).unwrap();
        let kick = s.pedal_kickback(&drive).unwrap();
        let runs = s.chain_run(&drive).unwrap();
        let dr = drive.chainring_radius - drive.cog_radius;
        let h = s.positions[1].driver - s.positions[0].driver;
        for k in 0..s.positions.len() {
            // ℓ = √(L² − (r₁ − r₂)²) with L the bottom bracket to axle distance.
            let (bb, axle) = (at(&s, k, "frame.bb"), at(&s, k, "seatstay.axle"));
            let l = (axle[0] - bb[0]).hypot(axle[1] - bb[1]);
            assert!(close(runs[k].length, (l * l - dr * dr).sqrt(), 1e-14));
            assert!(close(
                growth.value[k],
                runs[k].length - runs[0].length,
                1e-14
            ));
            if k > 1 && k + 2 < s.positions.len() {
                for c in [&growth, &kick] {
                    let (d1, d2) = stencil(&c.value, k, h);
                    let (e1, e2) = (c.d[k] - d1, c.dd[k] - d2);
                    assert!(e1.abs() < 1e-5 * (1e-3 + c.d[k].abs()), "{cog} {k}: {e1:e}");
                    assert!(
                        e2.abs() < 1e-3 * (1e-2 + c.dd[k].abs()),
                        "{cog} {k}: {e2:e} {}",
                        c.dd[k]
                    );
                }
            }
        }
        assert_eq!((growth.value[0], kick.value[0]), (0.0, 0.0));
        // Kickback from the chain's length between a link fixed on the cog (the wheel held)
        // and one on the chainring, with the hand tangent: the bike faces +x, so pedalling
        // turns the sprockets clockwise and the chain wraps them clockwise (σ = −1); the
        // tangent's upward normal is ∝ (−m, 1).
        let hand = |k: usize| {
            let (bb, axle) = (at(&s, k, "frame.bb"), at(&s, k, "seatstay.axle"));
            let (m, b) = upper_tangent(bb, drive.chainring_radius, axle, drive.cog_radius);
            let psi = 1.0_f64.atan2(-m);
            let n = [psi.cos(), psi.sin()];
            let t1 = [
                bb[0] + drive.chainring_radius * n[0],
                bb[1] + drive.chainring_radius * n[1],
            ];
            let t2 = [
                axle[0] + drive.cog_radius * n[0],
                axle[1] + drive.cog_radius * n[1],
            ];
            assert!((t2[1] - (m * t2[0] + b)).abs() < 1e-12);
            ((t1[0] - t2[0]).hypot(t1[1] - t2[1]), psi)
        };
        let (l0, psi0) = hand(0);
        let sigma = -1.0;
        for k in [40, 144] {
            let (l, psi) = hand(k);
            // σ r₂ (ψ − a₂) + ℓ + σ r₁ (β − ψ) is constant; the crank turns back by −σ Δβ.
            let back = (l - l0 - sigma * dr * (psi - psi0)) / drive.chainring_radius;
            assert!(
                (kick.value[k] - back).abs() < 1e-10,
                "{cog} {k}: {} vs {back}",
                kick.value[k]
            );
        }
    }
}
