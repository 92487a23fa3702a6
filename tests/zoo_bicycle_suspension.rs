//! The bicycle-suspension model (`models/bicycle_suspension.mbd`, 7 DOF) against a separate
//! derivation: its kinematics written out by hand below, body by body as the model file states
//! it, and differentiated exactly with hyper-dual numbers (`a + b ε₁ + c ε₂ + d ε₁ε₂`,
//! `ε₁² = ε₂² = 0`: `f(q + ε₁ eᵢ + ε₂ eⱼ)` carries `∂f/∂qᵢ` in `b` and `∂²f/∂qᵢ∂qⱼ` in `d`, to
//! round-off, with no step size). From them
//!
//! ```text
//! M = Σ_bodies m J_cᵀ J_c + I j_θᵀ j_θ          (J_c = ∂c/∂q, j_θ = ∂θ/∂q)
//! V = Σ m g c_y + Σ_springs ½ k (ℓ − L)² + ½ k_hip (β_r − α_hip)² + Σ_tires ½ k_t d²
//! K = ∂²V/∂q²,   C = Σ_dampers c ∇ℓ ∇ℓᵀ + Σ_tires c_t ∇d ∇dᵀ
//! B_u = −k_t [∇d_F, ∇d_B],   B_ud = −c_t [∇d_F, ∇d_B]   (d = r_w + u − y_wheel)
//! ```
//!
//! are compared entry by entry with mbody's at its equilibrium, where the hand-written `∂V/∂q`
//! vanishes; the frequencies and shapes with the generalized eigenproblem of the hand-written
//! `M`, `K` (one rigid mode: rolling along the road), the poles with the hand-written
//! first-order system.

mod zoo_support;

use mbody::core::Model;
use nalgebra::DMatrix;
use zoo_support::hyperdual::{Body, H, P2, add, distance, mass_matrix, rot, seeded, sub};
use zoo_support::{analyse, assert_linearization, assert_modes, assert_poles, generalized_eigen};

mbody::model!("models/bicycle_suspension.mbd");

const N: usize = 7;

/// The model's bodies and the spring and damper lengths, at `q` (hyper-dual).
struct Kinematics {
    bodies: Vec<Body>,
    /// `(stiffness, damping, free length, length)` of the saddle, arm, front and rear springs.
    springs: Vec<(f64, f64, f64, H)>,
    /// The trunk angle to the frame, `β_r`.
    beta: H,
    /// The tire deflections `r_w − y_wheel` (front, rear), inputs at zero.
    tires: [H; 2],
}

/// The kinematics of `models/bicycle_suspension.mbd`, written out from its poses.
fn kinematics(p: &BicycleSuspensionParams, q: &[H; N]) -> Kinematics {
    let [z_r, beta_r, x_cf, y_cf, th_cf, phi_fs, phi_rs] = *q;
    let frame_c = [x_cf, y_cf];
    let on_frame = |r: [f64; 2]| add(frame_c, rot(th_cf, r));
    let saddle = on_frame([0.15, 0.35]);
    let handlebar = on_frame([-0.45, 0.45]);
    let front_pivot = on_frame([-0.45, 0.15]);
    let front_mount = on_frame([-0.35, 0.3]);
    let rear_pivot = on_frame([0.1, -0.1]);
    let rear_mount = on_frame([0.2, 0.25]);
    let up = rot(th_cf, [0.0, 1.0]);

    // Rider: the body point [0, −l_r] (the hip) at the saddle moved by z_r along the frame's up.
    let th_r = th_cf + beta_r;
    let hip = add(saddle, [z_r * up[0], z_r * up[1]]);
    let rider_c = sub(hip, rot(th_r, [0.0, -p.l_r]));
    let shoulder = add(rider_c, rot(th_r, [0.0, p.l_sh - p.l_r]));

    // Swingarms: their pivot points on the frame's pivots.
    let th_fa = th_cf + phi_fs;
    let front_arm_c = sub(front_pivot, rot(th_fa, [0.1, 0.1]));
    let front_top = add(front_arm_c, rot(th_fa, [0.05, 0.15]));
    let front_axle = add(front_arm_c, rot(th_fa, [-0.1, -0.2]));
    let th_ra = th_cf + phi_rs;
    let rear_arm_c = sub(rear_pivot, rot(th_ra, [-0.2, 0.0]));
    let rear_top = add(rear_arm_c, rot(th_ra, [0.0, 0.15]));
    let rear_axle = add(rear_arm_c, rot(th_ra, [0.25, -0.05]));

    // Wheels on the axles, rolling: θ = −x / r_w.
    let roll = -1.0 / p.r_w;
    let body = |m: f64, i: f64, c: P2, th: H| Body { m, i, c, th };
    Kinematics {
        bodies: vec![
            body(p.m_f, p.I_f, frame_c, th_cf),
            body(p.m_r, p.I_r, rider_c, th_r),
            body(p.m_s, p.I_s, front_arm_c, th_fa),
            body(p.m_s, p.I_s, rear_arm_c, th_ra),
            body(p.m_w, p.I_w, front_axle, front_axle[0] * roll),
            body(p.m_w, p.I_w, rear_axle, rear_axle[0] * roll),
        ],
        springs: vec![
            (p.k_seat, p.c_seat, 0.0, z_r),
            (p.k_arm, p.c_arm, p.L_arm, distance(shoulder, handlebar)),
            (p.k_fs, p.c_fs, p.L_fs, distance(front_top, front_mount)),
            (p.k_rs, p.c_rs, p.L_rs, distance(rear_top, rear_mount)),
        ],
        beta: beta_r,
        tires: [H::c(p.r_w) - front_axle[1], H::c(p.r_w) - rear_axle[1]],
    }
}

fn potential(p: &BicycleSuspensionParams, k: &Kinematics) -> H {
    let mut v = H::c(0.0);
    for b in &k.bodies {
        v = v + b.c[1] * (b.m * p.g);
    }
    for &(stiffness, _, rest, length) in &k.springs {
        let d = length - H::c(rest);
        v = v + d * d * (0.5 * stiffness);
    }
    let hip = k.beta - H::c(p.a_hip);
    v = v + hip * hip * (0.5 * p.k_hip);
    for &d in &k.tires {
        v = v + d * d * (0.5 * p.k_t);
    }
    v
}

/// The hand-derived `∂V/∂q` and `M, K, C, B_u, B_ud` at `q`.
fn hand(p: &BicycleSuspensionParams, q: &[f64]) -> (Vec<f64>, [DMatrix<f64>; 5]) {
    // First derivatives, one coordinate at a time: column i of every Jacobian.
    let columns: Vec<Kinematics> = (0..N)
        .map(|i| kinematics(p, &seeded::<N>(q, Some(i), None)))
        .collect();
    let gradient = columns.iter().map(|k| potential(p, k).a).collect();
    let bodies: Vec<&[Body]> = columns.iter().map(|k| k.bodies.as_slice()).collect();
    let m = mass_matrix(&bodies);
    let mut c = DMatrix::zeros(N, N);
    let mut b_u = DMatrix::zeros(N, 2);
    let mut b_ud = DMatrix::zeros(N, 2);
    for i in 0..N {
        for j in 0..N {
            let (ki, kj) = (&columns[i], &columns[j]);
            for (si, sj) in ki.springs.iter().zip(&kj.springs) {
                c[(i, j)] += si.1 * si.3.a * sj.3.a;
            }
            for (di, dj) in ki.tires.iter().zip(&kj.tires) {
                c[(i, j)] += p.c_t * di.a * dj.a;
            }
        }
        for t in 0..2 {
            b_u[(i, t)] = -p.k_t * columns[i].tires[t].a;
            b_ud[(i, t)] = -p.c_t * columns[i].tires[t].a;
        }
    }
    let k = DMatrix::from_fn(N, N, |i, j| {
        potential(p, &kinematics(p, &seeded::<N>(q, Some(i), Some(j)))).ab
    });
    (gradient, [m, k, c, b_u, b_ud])
}

#[test]
fn bicycle_suspension_against_a_separate_derivation() {
    let p = BicycleSuspensionParams::default();
    assert_eq!(BicycleSuspension.info().dof(), N);
    let (eq, lin, modes) = analyse(&BicycleSuspension, &p);
    let (gradient, [m, k, c, b_u, b_ud]) = hand(&p, &eq.q);

    // mbody's equilibrium is a root of the hand-written ∂V/∂q.
    let weight = p.g * (p.m_f + p.m_r + 2.0 * p.m_s + 2.0 * p.m_w);
    for (i, g) in gradient.iter().enumerate() {
        assert!(
            g.abs() <= 1e-9 * weight,
            "∂V/∂q[{i}] = {g:e} at mbody's equilibrium"
        );
    }
    assert_linearization(&lin, [&m, &k, &c, &b_u, &b_ud]);

    let (omega2, shapes) = generalized_eigen(&m, &k);
    assert_modes(&modes, &omega2, &shapes);
    assert_eq!(modes.rigid_count(), 1, "rolling along the road");
    assert_poles(&lin, &m, &c, &k);
}
