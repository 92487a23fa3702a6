//! The checks both bicycles' tests run: mbody's equilibrium, `M`, `K`, `C`, `B_u`, `B_ud` and modes
//! against the hand
//! derivation of [`super`], its static loads and deflections against free-body diagrams, its
//! motion ratios (central differences of its own kinematics) against the closed form, and the
//! tables of docs/paper_bicycles.md, printed beside the paper's numbers.

use super::{
    Bike, N, PHI_FS, PHI_RS, PaperWheel, Support, at, body_frequency, hand_matrices, hop_frequency,
    motion_ratio_by_hand, seat_deflection_from_balance, spring_deflection_from_balance,
    support_deflection_from_balance, wheel_loads_from_balance,
};
use crate::zoo_support::{
    TOL, analyse, assert_close, assert_linearization, assert_modes, assert_near, generalized_eigen,
    point,
};
use mbody::core::{Equilibrium, Linearization, Model, UndampedModes};

/// mbody's deflection of the named contact at `q`, road at zero.
pub fn contact<M: Model>(model: &M, p: &M::Params, q: &[f64], name: &str) -> f64 {
    let names = &model.info().contacts;
    let mut d = vec![0.0; names.len()];
    model
        .contact_deflections(
            p,
            &mbody::core::State::at_rest(0.0, q, &[0.0; 2]),
            &mut model.scratch(),
            &mut d,
        )
        .expect("sizes");
    let i = names.iter().position(|n| *n == name).expect("contact");
    d[i]
}

/// The distance between two named points at `q`, from mbody's `points`.
pub fn length<M: Model>(model: &M, p: &M::Params, q: &[f64], a: &str, b: &str) -> f64 {
    let (pa, pb) = (point(model, p, q, a), point(model, p, q, b));
    (pa[0] - pb[0]).hypot(pa[1] - pb[1])
}

/// mbody's equilibrium, linearization and modes, checked against the hand derivation: the
/// hand-written `∂V/∂q` vanishes there, `M`, `K`, `C`, `B_u`, `B_ud` agree entry by entry, and so
/// do the
/// frequencies and shapes (the hand eigenproblem solved separately); one rigid mode, `x_cf`.
pub fn against_the_hand_derivation<M: Model>(
    model: &M,
    p: &M::Params,
    bike: &Bike,
) -> (Equilibrium, Linearization, UndampedModes) {
    let (eq, lin, modes) = analyse(model, p);
    assert!(eq.residual < 1e-9, "equilibrium residual {:e}", eq.residual);
    let (gradient, [m, k, c, b_u, b_ud]) = hand_matrices(bike, &eq.q);
    for (i, g) in gradient.iter().enumerate() {
        assert!(
            g.abs() <= TOL * bike.weight(),
            "∂V/∂q[{i}] = {g:e} at mbody's equilibrium"
        );
    }
    assert_linearization(&lin, [&m, &k, &c, &b_u, &b_ud]);
    let (omega2, shapes) = generalized_eigen(&m, &k);
    assert_modes(&modes, &omega2, &shapes);
    assert_eq!(modes.rigid_count(), 1, "rolling along the road");
    let rigid = &modes.modes[0].shape_unit_max;
    assert!(
        (rigid[2].abs() - 1.0).abs() < 1e-12,
        "the rigid mode is x_cf: {rigid:?}"
    );
    (eq, lin, modes)
}

/// The statics of mbody's equilibrium, body by body, with every contact pushing.
pub struct Statics {
    pub loads: [f64; 2],
    pub spring_deflections: [f64; 2],
    pub support_deflection: f64,
    pub z_r: f64,
    /// The equilibrium coordinates.
    pub q: Vec<f64>,
}

pub fn statics<M: Model>(model: &M, p: &M::Params, bike: &Bike, q: &[f64]) -> Statics {
    let k = at(bike, q);
    let tires = [
        contact(model, p, q, "front_tire"),
        contact(model, p, q, "rear_tire"),
    ];
    for c in &model.info().contacts {
        assert!(contact(model, p, q, c) > 0.0, "contact {c} in tension");
    }
    let loads = [bike.front.k_t * tires[0], bike.rear.k_t * tires[1]];
    assert_close("weight on the tires", loads[0] + loads[1], bike.weight());
    let balance = wheel_loads_from_balance(bike, &k);
    assert_close("front load", loads[0], balance[0]);
    assert_close("rear load", loads[1], balance[1]);

    let names = [
        ("front_arm.mount", "frame.front_mount"),
        ("rear_arm.mount", "frame.rear_mount"),
    ];
    let mut spring_deflections = [0.0; 2];
    for (w, (a, b)) in names.iter().enumerate() {
        let arm = bike.arm(w == 0);
        let mbody = length(model, p, q, a, b) - arm.free_length();
        let hand = spring_deflection_from_balance(bike, &k, w == 0, loads[w]);
        assert_close(&format!("{a} spring deflection"), mbody, hand);
        spring_deflections[w] = mbody;
    }

    let support_deflection = match bike.support {
        Support::Arms { free_length, .. } => {
            length(model, p, q, "rider.shoulder", "frame.handlebar") - free_length
        }
        Support::Backrest { .. } => contact(model, p, q, "backrest"),
    };
    let hand = support_deflection_from_balance(bike, &k);
    assert_close("support deflection", support_deflection, hand);
    let z_r = seat_deflection_from_balance(bike, &k, hand);
    assert_close("seat spring z_r", q[0], z_r);
    Statics {
        loads,
        spring_deflections,
        support_deflection,
        z_r: q[0],
        q: q.to_vec(),
    }
}

/// The motion ratio `−dℓ/dy_hub` from mbody's kinematics, by central differences of its points
/// in the swingarm angle with the frame held, against the closed form; returns `(i, l)`, `l` the
/// horizontal pivot–hub distance.
pub fn motion_ratio<M: Model>(
    model: &M,
    p: &M::Params,
    bike: &Bike,
    q: &[f64],
    front: bool,
) -> (f64, f64) {
    let (coord, mount, frame_mount, wheel) = if front {
        (
            PHI_FS,
            "front_arm.mount",
            "frame.front_mount",
            "front_wheel",
        )
    } else {
        (PHI_RS, "rear_arm.mount", "frame.rear_mount", "rear_wheel")
    };
    let h = 1e-5;
    let eval = |s: f64| {
        let mut qs = q.to_vec();
        qs[coord] += s;
        (
            length(model, p, &qs, mount, frame_mount),
            point(model, p, &qs, wheel)[1],
        )
    };
    let (plus, minus) = (eval(h), eval(-h));
    let i = -(plus.0 - minus.0) / (plus.1 - minus.1);
    let (hand, l) = motion_ratio_by_hand(&at(bike, q), front);
    // Central differences: truncation ~ h² ℓ'''/ℓ' and round-off ~ ε ℓ / (h ℓ'), both < 1e-9.
    assert!(
        (i - hand).abs() < 1e-8 * hand,
        "motion ratio: mbody {i:.12}, by hand {hand:.12}"
    );
    assert_near("pivot–hub distance", (plus.1 - minus.1) / (2.0 * h), l, 1.0);
    (i, l)
}

/// mbody's `K[φ, φ]` of a swingarm, split by hand: the suspension spring `k ℓ'²` (`= k i² l²`,
/// the physical wheel rate times `l²`) and its preload `k (ℓ − L) ℓ''`, the tire `k_t l²` and its
/// preload `−k_t d y_hub''`, the swingarm's weight `m g y_cg''`; returns `k i²` recovered from
/// mbody's `K` by subtracting everything else.
pub fn wheel_rate_from_stiffness(lin: &Linearization, bike: &Bike, q: &[f64], front: bool) -> f64 {
    let (coord, arm) = if front {
        (PHI_FS, &bike.front)
    } else {
        (PHI_RS, &bike.rear)
    };
    let kin = super::kinematics(
        bike,
        &crate::zoo_support::hyperdual::seeded::<N>(q, Some(coord), Some(coord)),
    );
    let w = if front { 0 } else { 1 };
    let pts = if front { &kin.front } else { &kin.rear };
    let spring = kin.springs[w];
    let tire = kin.tires[w];
    let others = arm.k_spring * (spring.v - arm.free_length()) * spring.ab
        + arm.k_t * (tire.a * tire.a + tire.v * tire.ab)
        + arm.m * bike.g * pts.cg[1].ab;
    let l = pts.hub[0].v - pts.pivot[0].v;
    (lin.stiffness[(coord, coord)] - others) / (l * l)
}

/// The section 3.4.1 estimates `(body, hop)` in Hz for a wheel's spring stiffness, motion
/// ratio, load and pivot–hub distance, with `k_w = k i` (the paper's) and `k_w = k i²`.
pub fn estimates(bike: &Bike, front: bool, k: f64, i: f64, load: f64, l: f64) -> [(f64, f64); 2] {
    let arm = bike.arm(front);
    [k * i, k * i * i].map(|k_w| {
        (
            body_frequency(k_w, arm.k_t, load, bike.g),
            hop_frequency(k_w, arm.k_t, l, arm),
        )
    })
}

/// The two swingarm hops (the two highest modes, each dominated by one swingarm angle) lie
/// nearer the section 3.4.1 estimate with the physical `k i²` than with the paper's `k i`,
/// each estimate from the model's own spring, motion ratio and pivot–hub distance.
pub fn hops_follow_the_physical_rate(
    modes: &UndampedModes,
    bike: &Bike,
    st: &Statics,
    ratios: [(f64, f64); 2],
) {
    for mode in &modes.modes[N - 2..] {
        let s = &mode.shape_unit_max;
        let front = s[PHI_FS].abs() == 1.0;
        assert!(front || s[PHI_RS].abs() == 1.0, "a hop mode: {s:?}");
        let w = if front { 0 } else { 1 };
        let arm = bike.arm(front);
        let [ki, ki2] = estimates(
            bike,
            front,
            arm.k_spring,
            ratios[w].0,
            st.loads[w],
            ratios[w].1.abs(),
        );
        let f = mode.frequency_hz;
        assert!(
            (f - ki2.1).abs() < (f - ki.1).abs(),
            "hop at {f} Hz: k i² estimate {}, k i estimate {}",
            ki2.1,
            ki.1
        );
    }
}

/// Prints Table 3, the section 3.4.1 estimates and Table 4 beside the paper's, as the Markdown
/// rows of docs/paper_bicycles.md.
pub fn print_tables(
    name: &str,
    bike: &Bike,
    st: &Statics,
    ratios: [(f64, f64); 2],
    modes: &UndampedModes,
    paper: &[PaperWheel; 2],
    paper_modes: &[(f64, [f64; N])],
) {
    println!("\n### {name}: Table 3 (static load)\n");
    println!("| | paper front | mbody front | paper rear | mbody rear |");
    println!("|---|---|---|---|---|");
    let row = |what: &str, pf: f64, mf: f64, pr: f64, mr: f64, prec: usize| {
        println!("| {what} | {pf:.prec$} | {mf:.prec$} | {pr:.prec$} | {mr:.prec$} |");
    };
    let (f, r) = (&paper[0], &paper[1]);
    row(
        "spring deflection (mm)",
        f.spring_deflection_mm,
        -1e3 * st.spring_deflections[0],
        r.spring_deflection_mm,
        -1e3 * st.spring_deflections[1],
        2,
    );
    row(
        "spring stiffness (kN/m)",
        f.spring_stiffness / 1e3,
        bike.front.k_spring / 1e3,
        r.spring_stiffness / 1e3,
        bike.rear.k_spring / 1e3,
        1,
    );
    row(
        "spring deflection per wheel elevation i",
        f.motion_ratio,
        ratios[0].0,
        r.motion_ratio,
        ratios[1].0,
        4,
    );
    let tables = [true, false].map(|front| motion_ratio_by_hand(&at(bike, &[0.0; N]), front));
    row(
        "i in the tables' geometry (closed form)",
        f.motion_ratio,
        tables[0].0,
        r.motion_ratio,
        tables[1].0,
        4,
    );
    row(
        "stiffness at the wheel k i (kN/m)",
        f.wheel_stiffness,
        bike.front.k_spring * ratios[0].0 / 1e3,
        r.wheel_stiffness,
        bike.rear.k_spring * ratios[1].0 / 1e3,
        2,
    );
    row(
        "physical wheel rate k i² (kN/m)",
        f.spring_stiffness * f.motion_ratio.powi(2) / 1e3,
        bike.front.k_spring * ratios[0].0.powi(2) / 1e3,
        r.spring_stiffness * r.motion_ratio.powi(2) / 1e3,
        bike.rear.k_spring * ratios[1].0.powi(2) / 1e3,
        2,
    );
    row(
        "wheel load (N)",
        f.load,
        st.loads[0],
        r.load,
        st.loads[1],
        1,
    );
    let reference = wheel_loads_from_balance(bike, &at(bike, &[0.0; N]));
    row(
        "wheel load, hand moment balance of the tables' geometry (N)",
        f.load,
        reference[0],
        r.load,
        reference[1],
        1,
    );
    row(
        "horizontal distance pivot–hub (m)",
        f.pivot_hub,
        ratios[0].1.abs(),
        r.pivot_hub,
        ratios[1].1.abs(),
        4,
    );
    println!(
        "\nweight {:.2} N; seat spring z_r {:.2} mm; support deflection {:.2} mm",
        bike.weight(),
        1e3 * st.z_r,
        1e3 * st.support_deflection
    );
    println!(
        "equilibrium: β_r {:.4} rad, y_cf {:.4} m, θ_cf {:.4} rad, φ_fs {:.4} rad ({:.2}°), φ_rs {:.4} rad ({:.2}°)",
        st.q[1],
        st.q[3],
        st.q[4],
        st.q[PHI_FS],
        st.q[PHI_FS].to_degrees(),
        st.q[PHI_RS],
        st.q[PHI_RS].to_degrees()
    );

    println!("\n### {name}: section 3.4.1 estimates (Hz)\n");
    println!("| | paper | paper's Table 3 inputs, k i | same, k i² | model, k i | model, k i² |");
    println!("|---|---|---|---|---|---|");
    for (w, (label, pw)) in [("front", f), ("rear", r)].into_iter().enumerate() {
        let front = w == 0;
        let arm = bike.arm(front);
        let table = estimates(
            bike,
            front,
            pw.spring_stiffness,
            pw.motion_ratio,
            pw.load,
            pw.pivot_hub,
        );
        let model = estimates(
            bike,
            front,
            arm.k_spring,
            ratios[w].0,
            st.loads[w],
            ratios[w].1.abs(),
        );
        println!(
            "| {label} body | {:.1} | {:.3} | {:.3} | {:.3} | {:.3} |",
            pw.body_hz, table[0].0, table[1].0, model[0].0, model[1].0
        );
        println!(
            "| {label} swingarm hop | {:.0} | {:.2} | {:.2} | {:.2} | {:.2} |",
            pw.hop_hz, table[0].1, table[1].1, model[0].1, model[1].1
        );
    }

    println!("\n### {name}: Table 4 (undamped modes; shapes scaled to their largest entry)\n");
    println!(
        "| paper (Hz) | mbody (Hz) | paper shape z_r β_r x_cf z_cf θ_cf φ_fs φ_rs | mbody shape |"
    );
    println!("|---|---|---|---|");
    let fmt = |s: &[f64]| {
        s.iter()
            .map(|x| format!("{x:+.2}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for (r, mode) in modes.modes.iter().enumerate() {
        let (pf, ps) = paper_modes[r];
        println!(
            "| {pf:.2} | {:.2} | {} | {} |",
            mode.frequency_hz,
            fmt(&ps),
            fmt(&mode.shape_unit_max)
        );
    }
}

/// The wheel rate mbody's stiffness matrix holds is the physical `k i²` at each wheel, `i` the
/// motion ratio of mbody's own kinematics.
pub fn wheel_rates_are_k_i_squared<M: Model>(model: &M, p: &M::Params, b: &Bike) {
    let (eq, lin, _) = against_the_hand_derivation(model, p, b);
    for front in [true, false] {
        let (i, _) = motion_ratio(model, p, b, &eq.q, front);
        let k = b.arm(front).k_spring;
        let rate = wheel_rate_from_stiffness(&lin, b, &eq.q, front);
        assert!(
            (rate - k * i * i).abs() < 1e-7 * k * i * i,
            "mbody's wheel rate {rate} against k i² {}",
            k * i * i
        );
    }
}

/// Table 3's "effective stiffness at the wheel" is its spring stiffness times its motion ratio
/// (to the rounding of three printed digits each, < 1 %), not `k i²` (a factor `i` off); the
/// section 3.4.1 body estimates reproduce to the printed 0.1 Hz only with `k i`, and with
/// `check_hops` so do the swingarm hops to the printed 1 Hz, with the hop formula as read here
/// (the swingarm about its pivot, `I + m d²`, on `(k_w + k_t) l²`).
pub fn estimates_follow_k_i(b: &Bike, paper: &[PaperWheel; 2], check_hops: bool) {
    for (w, pw) in paper.iter().enumerate() {
        let front = w == 0;
        let kw = pw.wheel_stiffness * 1e3;
        let (k, i) = (pw.spring_stiffness, pw.motion_ratio);
        assert!((k * i - kw).abs() < 0.01 * kw, "k i = {}", k * i);
        assert!((k * i * i - kw).abs() > 0.4 * kw, "k i² = {}", k * i * i);
        let [ki, ki2] = estimates(b, front, k, i, pw.load, pw.pivot_hub);
        assert!((ki.0 - pw.body_hz).abs() <= 0.05, "k i: {} Hz", ki.0);
        assert!((ki2.0 - pw.body_hz).abs() > 0.5, "k i²: {} Hz", ki2.0);
        if check_hops {
            assert!((ki.1 - pw.hop_hz).abs() <= 0.5, "k i: {} Hz", ki.1);
            assert!((ki2.1 - pw.hop_hz).abs() > 0.5, "k i²: {} Hz", ki2.1);
        }
    }
}

/// mbody's equilibrium, statics and motion ratios of `model`, for the checks that need them
/// all.
pub fn solved<M: Model>(
    model: &M,
    p: &M::Params,
    b: &Bike,
) -> (UndampedModes, Statics, [(f64, f64); 2]) {
    let (eq, _, modes) = against_the_hand_derivation(model, p, b);
    let st = statics(model, p, b, &eq.q);
    let ratios = [true, false].map(|front| motion_ratio(model, p, b, &eq.q, front));
    (modes, st, ratios)
}
