//! The 2002 paper's two bicycles (`models/ostrad_adagio.mbd`, `models/radical.mbd`) worked by
//! hand, independently of the model compiler, from the paper's tables as the parameters hold them.
//!
//! - Kinematics: each body's centre and angle written out from the poses (rotation about the
//!   pivots, the rider's pivot on the seat moved by `z_r` along the frame's up), in hyper-dual
//!   numbers, so that `∂V/∂q`, `K = ∂²V/∂q²`, `M = Σ m J_cᵀ J_c + I j_θᵀ j_θ`, `C`, `B_u` and
//!   `B_ud` come exactly.
//! - Statics at mbody's equilibrium, body by body (free-body diagrams): the tires carry the
//!   weight and its moment; each swingarm's moment about its pivot gives its spring's force, the
//!   rider's moment about the seat point the hand-arm or backrest force, the rider's balance along
//!   the frame's up the seat spring's.
//! - Motion ratio with the frame held, `i = −dℓ/dy_hub = ((A − P) × u) / (x_hub − x_P)` for a
//!   swingarm turning about `P`, `A` its mounting hole, `u` the unit vector from `A` to the
//!   frame's mounting hole.
//! - The paper's section 3.4.1 estimates: a point mass `W / g` on the wheel's suspension
//!   stiffness in series with the tire, `f = √(k_w k_t / (k_w + k_t) · g / W) / 2π`; the swingarm
//!   turning about its pivot between tire and suspension, `f = √((k_w + k_t) l² / (I + m d²)) / 2π`
//!   (`l` the horizontal pivot–hub distance, `d` the pivot–centre-of-gravity distance), each with
//!   the paper's `k_w = k i` and with the physical `k_w = k i²`.
// Each bicycle's test builds one `Support` variant; the other is the other bicycle's.
#![allow(dead_code)]

pub mod checks;
#[path = "../../examples/support/bicycle_paper.rs"]
pub mod paper;

pub use paper::{PaperWheel, body_frequency};

use crate::zoo_support::hyperdual::{Body, H, P2, add, distance, mass_matrix, rot, seeded, sub};
use nalgebra::DMatrix;

/// The coordinates, in the models' (and the paper's) order.
pub const N: usize = 7;
pub const PHI_FS: usize = 5;
pub const PHI_RS: usize = 6;

/// One swingarm system: vectors from its pivot (swingarm axes) and on the frame (from the
/// frame's centre of gravity), all in the reference configuration.
#[derive(Clone, Copy)]
pub struct Arm {
    pub m: f64,
    pub i: f64,
    pub cg: [f64; 2],
    pub hub: [f64; 2],
    pub mount: [f64; 2],
    pub pivot_on_frame: [f64; 2],
    pub mount_on_frame: [f64; 2],
    pub k_spring: f64,
    /// The suspension damper on the spring's line (0: none).
    pub c_damper: f64,
    pub r_w: f64,
    pub i_w: f64,
    pub k_t: f64,
    pub c_t: f64,
}

impl Arm {
    /// The spring's free length: the mounting holes' distance in the reference configuration.
    pub fn free_length(&self) -> f64 {
        let d = [
            self.mount_on_frame[0] - self.pivot_on_frame[0] - self.mount[0],
            self.mount_on_frame[1] - self.pivot_on_frame[1] - self.mount[1],
        ];
        d[0].hypot(d[1])
    }
}

/// What holds the trunk's angle.
#[derive(Clone, Copy)]
pub enum Support {
    /// The hand-arm spring from the shoulder to the handlebars.
    Arms {
        k: f64,
        c: f64,
        free_length: f64,
        handlebar: [f64; 2],
    },
    /// The backrest plane through the seat point at `angle` to the road, pressed at the trunk's
    /// point `length` up from the seat.
    Backrest {
        k: f64,
        c: f64,
        angle: f64,
        length: f64,
    },
}

/// A bicycle as the paper's tables give it.
#[derive(Clone, Copy)]
pub struct Bike {
    pub g: f64,
    pub m_r: f64,
    pub i_r: f64,
    /// Seat point to the rider's centre of gravity and to the shoulder.
    pub rider_cg: [f64; 2],
    pub shoulder: [f64; 2],
    pub m_cf: f64,
    pub i_cf: f64,
    /// Frame's centre of gravity to the seat point.
    pub seat: [f64; 2],
    pub k_seat: f64,
    pub c_seat: f64,
    pub support: Support,
    pub front: Arm,
    pub rear: Arm,
}

impl Bike {
    pub fn mass(&self) -> f64 {
        self.m_r + self.m_cf + self.front.m + self.rear.m
    }

    pub fn weight(&self) -> f64 {
        self.g * self.mass()
    }

    pub fn arm(&self, front: bool) -> &Arm {
        if front { &self.front } else { &self.rear }
    }
}

/// One swingarm's points at `q`.
pub struct ArmPoints {
    pub pivot: P2,
    pub cg: P2,
    pub hub: P2,
    pub mount: P2,
    pub frame_mount: P2,
    pub th: H,
}

/// Everything the hand derivation needs at `q`.
pub struct Kinematics {
    pub bodies: Vec<Body>,
    pub up: P2,
    /// The rider's pivot (the seat point moved by `z_r`), centre of gravity and the point the
    /// support acts on (shoulder or back).
    pub rider_pivot: P2,
    pub rider_cg: P2,
    pub support_point: P2,
    /// Hand-arm: the shoulder–handlebar length; backrest: the trunk's penetration.
    pub support_measure: H,
    /// Unit direction of the support's force on the rider per unit of `k · (measure − rest)`,
    /// with its sign: the arm's force is `−k(ℓ − L) ∂ℓ/∂shoulder`, the backrest's `−k d ∂d/∂back`.
    pub support_gradient: P2,
    pub z_r: H,
    pub front: ArmPoints,
    pub rear: ArmPoints,
    /// Suspension spring lengths, front and rear.
    pub springs: [H; 2],
    /// Tire deflections `r − y_hub`, front and rear (road at zero).
    pub tires: [H; 2],
}

fn dot(a: P2, b: P2) -> H {
    a[0] * b[0] + a[1] * b[1]
}

fn scale(a: P2, k: H) -> P2 {
    [a[0] * k, a[1] * k]
}

fn arm_points(frame_c: P2, th_cf: H, phi: H, arm: &Arm) -> ArmPoints {
    let on_frame = |r: [f64; 2]| add(frame_c, rot(th_cf, r));
    let pivot = on_frame(arm.pivot_on_frame);
    let th = th_cf + phi;
    ArmPoints {
        pivot,
        cg: add(pivot, rot(th, arm.cg)),
        hub: add(pivot, rot(th, arm.hub)),
        mount: add(pivot, rot(th, arm.mount)),
        frame_mount: on_frame(arm.mount_on_frame),
        th,
    }
}

/// The models' kinematics, written out from their poses.
pub fn kinematics(b: &Bike, q: &[H; N]) -> Kinematics {
    let [z_r, beta_r, x_cf, y_cf, th_cf, phi_fs, phi_rs] = *q;
    let frame_c = [x_cf, y_cf];
    let seat = add(frame_c, rot(th_cf, b.seat));
    let up = rot(th_cf, [0.0, 1.0]);
    let rider_pivot = add(seat, scale(up, z_r));
    let th_r = th_cf + beta_r;
    let rider_cg = add(rider_pivot, rot(th_r, b.rider_cg));
    let (support_point, support_measure, support_gradient) = match b.support {
        Support::Arms { handlebar, .. } => {
            let shoulder = add(rider_pivot, rot(th_r, b.shoulder));
            let bar = add(frame_c, rot(th_cf, handlebar));
            let l = distance(shoulder, bar);
            let d = sub(shoulder, bar);
            // ∂ℓ/∂shoulder = (shoulder − bar) / ℓ; the force on the rider is −k(ℓ − L) times it.
            let inv = H::c(1.0 / l.v);
            (shoulder, l, [d[0] * inv, d[1] * inv])
        }
        Support::Backrest { angle, length, .. } => {
            let s = length / b.shoulder[0].hypot(b.shoulder[1]);
            let back = add(
                rider_pivot,
                rot(th_r, [s * b.shoulder[0], s * b.shoulder[1]]),
            );
            let n = rot(th_cf, [-angle.sin(), -angle.cos()]);
            (back, dot(sub(back, seat), n), n)
        }
    };
    let front = arm_points(frame_c, th_cf, phi_fs, &b.front);
    let rear = arm_points(frame_c, th_cf, phi_rs, &b.rear);
    let springs = [
        distance(front.mount, front.frame_mount),
        distance(rear.mount, rear.frame_mount),
    ];
    let tires = [
        H::c(b.front.r_w) - front.hub[1],
        H::c(b.rear.r_w) - rear.hub[1],
    ];
    let body = |m: f64, i: f64, c: P2, th: H| Body { m, i, c, th };
    let bodies = vec![
        body(b.m_cf, b.i_cf, frame_c, th_cf),
        body(b.m_r, b.i_r, rider_cg, th_r),
        body(b.front.m, b.front.i, front.cg, front.th),
        body(b.rear.m, b.rear.i, rear.cg, rear.th),
        body(
            0.0,
            b.front.i_w,
            front.hub,
            front.hub[0] * (-1.0 / b.front.r_w),
        ),
        body(0.0, b.rear.i_w, rear.hub, rear.hub[0] * (-1.0 / b.rear.r_w)),
    ];
    Kinematics {
        bodies,
        up,
        rider_pivot,
        rider_cg,
        support_point,
        support_measure,
        support_gradient,
        z_r,
        front,
        rear,
        springs,
        tires,
    }
}

/// `V`: gravity, the seat, hand-arm or backrest, suspension and tire springs.
pub fn potential(b: &Bike, k: &Kinematics) -> H {
    let mut v = H::c(0.0);
    for body in &k.bodies {
        v = v + body.c[1] * (body.m * b.g);
    }
    let half_k = |stiffness: f64, d: H| d * d * (0.5 * stiffness);
    v = v + half_k(b.k_seat, k.z_r);
    v = v + match b.support {
        Support::Arms {
            k: ka, free_length, ..
        } => half_k(ka, k.support_measure - H::c(free_length)),
        Support::Backrest { k: kb, .. } => half_k(kb, k.support_measure),
    };
    for (arm, l) in [(&b.front, k.springs[0]), (&b.rear, k.springs[1])] {
        v = v + half_k(arm.k_spring, l - H::c(arm.free_length()));
    }
    v = v + half_k(b.front.k_t, k.tires[0]) + half_k(b.rear.k_t, k.tires[1]);
    v
}

/// The kinematics at `q` (real parts only).
pub fn at(b: &Bike, q: &[f64]) -> Kinematics {
    kinematics(b, &seeded::<N>(q, None, None))
}

/// The hand-derived `∂V/∂q` and `M`, `K`, `C`, `B_u`, `B_ud` at `q`: `C = Σ c ∇x ∇xᵀ` over the
/// seat (`x = z_r`), the hand-arm or backrest, the suspension dampers and the tires; the road
/// enters the tire deflections `r + u − y_hub`, so `B_u = −k_t ∇d`, `B_ud = −c_t ∇d`.
pub fn hand_matrices(b: &Bike, q: &[f64]) -> (Vec<f64>, [DMatrix<f64>; 5]) {
    let columns: Vec<Kinematics> = (0..N)
        .map(|i| kinematics(b, &seeded::<N>(q, Some(i), None)))
        .collect();
    let gradient = columns.iter().map(|k| potential(b, k).a).collect();
    let bodies: Vec<&[Body]> = columns.iter().map(|k| k.bodies.as_slice()).collect();
    let m = mass_matrix(&bodies);
    let k = DMatrix::from_fn(N, N, |i, j| {
        potential(b, &kinematics(b, &seeded::<N>(q, Some(i), Some(j)))).ab
    });
    let c_support = match b.support {
        Support::Arms { c, .. } | Support::Backrest { c, .. } => c,
    };
    // Each damped measure's gradient, with its coefficient.
    let damped = |k: &Kinematics| {
        [
            (b.c_seat, k.z_r.a),
            (c_support, k.support_measure.a),
            (b.front.c_damper, k.springs[0].a),
            (b.rear.c_damper, k.springs[1].a),
            (b.front.c_t, k.tires[0].a),
            (b.rear.c_t, k.tires[1].a),
        ]
    };
    let c = DMatrix::from_fn(N, N, |i, j| {
        damped(&columns[i])
            .iter()
            .zip(damped(&columns[j]))
            .map(|(&(coef, gi), (_, gj))| coef * gi * gj)
            .sum()
    });
    let arms = [&b.front, &b.rear];
    let b_u = DMatrix::from_fn(N, 2, |i, t| -arms[t].k_t * columns[i].tires[t].a);
    let b_ud = DMatrix::from_fn(N, 2, |i, t| -arms[t].c_t * columns[i].tires[t].a);
    (gradient, [m, k, c, b_u, b_ud])
}

/// `a × b` (the z component).
pub fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

pub fn v(p: P2) -> [f64; 2] {
    [p[0].v, p[1].v]
}

pub fn minus(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// The tire loads from the whole bicycle's balance at the configuration `k`: vertical forces
/// under the hubs carry the weight, `F_f + F_r = W`, and its moment,
/// `F_f x_f + F_r x_r = Σ m g x_i`.
pub fn wheel_loads_from_balance(b: &Bike, k: &Kinematics) -> [f64; 2] {
    let moment: f64 = k.bodies.iter().map(|body| body.m * b.g * body.c[0].v).sum();
    let (xf, xr) = (k.front.hub[0].v, k.rear.hub[0].v);
    let w = b.weight();
    let front = (moment - w * xr) / (xf - xr);
    [front, w - front]
}

/// The suspension spring's deflection `ℓ − L` from the swingarm's moment balance about its
/// pivot at the configuration `k`, given the tire's load: the tire's vertical force at the hub,
/// the swingarm system's weight and the spring's force `−k(ℓ − L) u'` at the mounting hole
/// (`u'` from the frame's mounting hole towards the swingarm's).
pub fn spring_deflection_from_balance(b: &Bike, k: &Kinematics, front: bool, load: f64) -> f64 {
    let (arm, pts) = if front {
        (&b.front, &k.front)
    } else {
        (&b.rear, &k.rear)
    };
    let p = v(pts.pivot);
    let moment_tire = load * (pts.hub[0].v - p[0]);
    let moment_weight = -arm.m * b.g * (pts.cg[0].v - p[0]);
    let a = v(pts.mount);
    let e = minus(a, v(pts.frame_mount));
    let l = e[0].hypot(e[1]);
    let u = [e[0] / l, e[1] / l];
    // Moment of −k(ℓ − L) u at the mounting hole: −k(ℓ − L) (A − P) × u.
    (moment_tire + moment_weight) / (arm.k_spring * cross(minus(a, p), u))
}

/// The support's "deflection" `k`-law argument (hand-arm `ℓ − L`, backrest penetration) from the
/// rider's moment balance about its pivot at the configuration `k`: the rider's weight against
/// the support's force `−k s g` at its point (`g` the support's gradient, `s` the deflection).
pub fn support_deflection_from_balance(b: &Bike, k: &Kinematics) -> f64 {
    let p = v(k.rider_pivot);
    let weight_moment = -b.m_r * b.g * (k.rider_cg[0].v - p[0]);
    let stiffness = match b.support {
        Support::Arms { k, .. } | Support::Backrest { k, .. } => k,
    };
    weight_moment / (stiffness * cross(minus(v(k.support_point), p), v(k.support_gradient)))
}

/// The seat spring's `z_r` from the rider's balance along the frame's up, given the support's
/// deflection `s`: `−k_seat z_r − m_r g up_y − k s (g · up) = 0`.
pub fn seat_deflection_from_balance(b: &Bike, k: &Kinematics, s: f64) -> f64 {
    let up = v(k.up);
    let stiffness = match b.support {
        Support::Arms { k, .. } | Support::Backrest { k, .. } => k,
    };
    let g = v(k.support_gradient);
    (-b.m_r * b.g * up[1] - stiffness * s * (g[0] * up[0] + g[1] * up[1])) / b.k_seat
}

/// The motion ratio `i = −ℓ'/y_hub'` of a swingarm turning about its pivot with the frame held,
/// in closed form at the configuration `k`, and the horizontal pivot–hub distance `y_hub'`.
pub fn motion_ratio_by_hand(k: &Kinematics, front: bool) -> (f64, f64) {
    let pts = if front { &k.front } else { &k.rear };
    let p = v(pts.pivot);
    let a = v(pts.mount);
    let e = minus(v(pts.frame_mount), a);
    let l = e[0].hypot(e[1]);
    let u = [e[0] / l, e[1] / l];
    // dA/dφ = J (A − P), J the quarter turn; ℓ = |F − A| gives ℓ' = −u · dA/dφ.
    let da = [-(a[1] - p[1]), a[0] - p[0]];
    let dl = -(u[0] * da[0] + u[1] * da[1]);
    let dy = pts.hub[0].v - p[0];
    (-dl / dy, dy)
}

/// Section 3.4.1: the swingarm turning about its pivot between the tire and the suspension.
pub fn hop_frequency(k_w: f64, k_t: f64, l: f64, arm: &Arm) -> f64 {
    let inertia = arm.i + arm.m * (arm.cg[0] * arm.cg[0] + arm.cg[1] * arm.cg[1]);
    paper::hop_frequency(k_w, k_t, l, inertia)
}
