//! The mud bike (`models/mudbike.mbd`) derived by hand, for the tests that check mbody's numbers
//! against it: its kinematics written out from the model's poses and differentiated exactly with
//! hyper-dual numbers (`zoo_support::hyperdual`). With `d = r_tire + u − y_tire` the contact
//! deflections and `ℓ_arm = |shoulder − handlebar|`,
//!
//! ```text
//! M = Σ_bodies m J_cᵀ J_c + I j_θᵀ j_θ
//! V = Σ m g c_y + ½ k_sus (s − L_sus)² + ½ k_arm (ℓ_arm − L_arm)² + ½ k_pel (β − θ_f − α_fb)²
//!     + Σ_sides π k_tire (|c_tire − c_rim|² + r_wheel² + r_tire²
//!                          − 2 r_wheel r_tire cos(θ_tire − θ_rim))
//!     + Σ_sides (k_cont0 d²/2 + k_cont2 d⁴/4)
//! K = ∂²V/∂q²,   C = c_sus ∇s ∇sᵀ + c_arm ∇ℓ_arm ∇ℓ_armᵀ + c_cont Σ ∇d ∇dᵀ
//! B_u = −(k_cont0 + 3 k_cont2 d²) [∇d_F, ∇d_B],   B_ud = −c_cont [∇d_F, ∇d_B]
//! ```
//!
//! A test crate that uses it declares `mod zoo_support;` and compiles the mud bike at its root
//! (`mbody::model!("models/mudbike.mbd")`), then includes this file with `#[path]`.

use nalgebra::DMatrix;

use crate::MudBikeParams;
use crate::zoo_support::hyperdual::{Body, H, P2, add, distance, mass_matrix, rot, seeded, sub};

/// The number of coordinates.
pub const N: usize = 11;

/// The bodies, the elements' lengths and the contact deflections at `q` (hyper-dual).
struct Kinematics {
    bodies: Vec<Body>,
    s: H,
    arm: H,
    saddle_twist: H,
    /// `(rim, tire)` body indices of the two tire layers.
    rings: [(usize, usize); 2],
    /// Contact deflections, front and rear, inputs at zero.
    contacts: [H; 2],
}

/// The kinematics of `models/mudbike.mbd`, written out from its poses.
fn kinematics(p: &MudBikeParams, q: &[H; N]) -> Kinematics {
    let [
        x_f,
        y_f,
        th_f,
        s,
        beta,
        th_rf,
        th_rb,
        th_tf,
        th_tb,
        y_tf,
        y_tb,
    ] = *q;
    let frame_c = [x_f, y_f];
    let on_frame = |r: [f64; 2]| add(frame_c, rot(th_f, r));
    let top = on_frame([p.X1, p.Y1]);
    let handlebar = on_frame([p.X2, p.Y2]);
    let saddle = on_frame([p.X3, p.Y3]);
    let axle = on_frame([p.X4, p.Y4]);
    // The fork slider: from the top along the frame direction (−sin a, −cos a), length s.
    let fork = rot(th_f, [-p.a_sus.sin(), -p.a_sus.cos()]);
    let front_rim_c = add(top, [s * fork[0], s * fork[1]]);
    // Tire rings rolling on the ground: centre (−r θ, y).
    let front_tire_c = [th_tf * -p.r_tire, y_tf];
    let rear_tire_c = [th_tb * -p.r_tire, y_tb];
    // Rider: the body point [0, −l_b] at the saddle, absolute angle β.
    let rider_c = sub(saddle, rot(beta, [0.0, -p.l_b]));
    let shoulder = add(rider_c, rot(beta, [0.0, p.L_b - p.l_b]));

    let body = |m: f64, r_g: f64, c: P2, th: H| Body {
        m,
        i: m * r_g * r_g,
        c,
        th,
    };
    Kinematics {
        bodies: vec![
            body(p.m_f, p.r_f, frame_c, th_f),
            body(p.m_wheel, p.r_wheel, front_rim_c, th_rf),
            body(p.m_wheel, p.r_wheel, axle, th_rb),
            body(p.m_tire, p.r_tire, front_tire_c, th_tf),
            body(p.m_tire, p.r_tire, rear_tire_c, th_tb),
            body(p.m_b, p.r_b, rider_c, beta),
        ],
        s,
        arm: distance(shoulder, handlebar),
        saddle_twist: beta - th_f - H::c(p.alpha_fb),
        rings: [(1, 3), (2, 4)],
        contacts: [H::c(p.r_tire) - y_tf, H::c(p.r_tire) - y_tb],
    }
}

fn potential(p: &MudBikeParams, k: &Kinematics) -> H {
    let mut v = H::c(0.0);
    for b in &k.bodies {
        v = v + b.c[1] * (b.m * p.g);
    }
    let spring = |x: H, rest: f64, stiffness: f64| {
        let d = x - H::c(rest);
        d * d * (0.5 * stiffness)
    };
    v = v + spring(k.s, p.L_sus, p.k_sus) + spring(k.arm, p.L_arm, p.k_arm);
    v = v + spring(k.saddle_twist, 0.0, p.k_pel);
    for &(rim, tire) in &k.rings {
        let (a, b) = (&k.bodies[rim], &k.bodies[tire]);
        let gap = sub(b.c, a.c);
        let radii = p.r_wheel * p.r_wheel + p.r_tire * p.r_tire;
        let layer = gap[0] * gap[0] + gap[1] * gap[1] + H::c(radii)
            - (b.th - a.th).cos() * (2.0 * p.r_wheel * p.r_tire);
        v = v + layer * (std::f64::consts::PI * p.k_tire);
    }
    for &d in &k.contacts {
        let d2 = d * d;
        v = v + d2 * (p.k_cont0 / 2.0) + d2 * d2 * (p.k_cont2 / 4.0);
    }
    v
}

/// The hand-derived `∂V/∂q` and `M, K, C, B_u, B_ud` at `q`.
pub fn hand(p: &MudBikeParams, q: &[f64]) -> (Vec<f64>, [DMatrix<f64>; 5]) {
    let columns: Vec<Kinematics> = (0..N)
        .map(|i| kinematics(p, &seeded::<N>(q, Some(i), None)))
        .collect();
    let gradient = columns.iter().map(|k| potential(p, k).a).collect();
    let bodies: Vec<&[Body]> = columns.iter().map(|k| k.bodies.as_slice()).collect();
    let m = mass_matrix(&bodies);
    let c = DMatrix::from_fn(N, N, |i, j| {
        let (ki, kj) = (&columns[i], &columns[j]);
        let contacts: f64 = (0..2).map(|t| ki.contacts[t].a * kj.contacts[t].a).sum();
        p.c_sus * ki.s.a * kj.s.a + p.c_arm * ki.arm.a * kj.arm.a + p.c_cont * contacts
    });
    let b_u = DMatrix::from_fn(N, 2, |i, t| {
        let d = columns[i].contacts[t];
        -(p.k_cont0 + 3.0 * p.k_cont2 * d.v * d.v) * d.a
    });
    let b_ud = DMatrix::from_fn(N, 2, |i, t| -p.c_cont * columns[i].contacts[t].a);
    let k = DMatrix::from_fn(N, N, |i, j| {
        potential(p, &kinematics(p, &seeded::<N>(q, Some(i), Some(j)))).ab
    });
    (gradient, [m, k, c, b_u, b_ud])
}
