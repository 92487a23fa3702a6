//! The bicycle with its rear swingarm replaced by a four-bar (`models/bicycle_suspension_linkage.mbd`)
//! against the swingarm model (`models/bicycle_suspension.mbd`).
//!
//! At the design angle `phi_0` the four-bar's links point at the swingarm's pivot, so the rear
//! arm's instant centre is that pivot and every point of the arm moves as on the swingarm, to
//! first order. Where the kinematics agree to first order:
//!
//! - the static balance is the same (virtual work along the same first-order motion), so with
//!   the design angle at the swingarm model's rest and the links nearly massless the linkage
//!   rests where the swingarm does;
//! - the mass matrix is the same (the same velocities), and the stiffness differs in one entry
//!   only: the arm's path has another curvature (its centre of curvature is not the pivot), so
//!   the loads on the arm (coil, tire, weight) give another second derivative of the potential
//!   energy along the arm's angle, `ΔK_φφ = V_link'' − V_swingarm''`. The linkage's frequencies
//!   are those of `(K + ΔK_φφ e_φ e_φᵀ, M)` of the swingarm model.
//!
//! With the default link masses and design angle (0.184 rad, the rest rounded) the linkage
//! rests close to the swingarm model and its frequencies differ by the links' inertia and the
//! path's curvature.

mod zoo_support;

use mbody::core::kinematics::{Bench, InstantCentre, Travel};
use mbody::core::{
    EquilibriumOptions, Linearization, Model, Parameters, State, find_equilibrium, undamped_modes,
};
use nalgebra::DMatrix;

mod tree {
    mbody::model!("models/bicycle_suspension.mbd");
}
mod linkage {
    mbody::model!("models/bicycle_suspension_linkage.mbd");
}

use linkage::BicycleSuspensionLinkage as Linkage;
use tree::BicycleSuspension as Tree;

fn points<M: Model>(m: &M, p: &M::Params, q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; 2 * m.info().points.len()];
    m.points(p, &State::configuration(q), &mut m.scratch(), &mut out)
        .expect("sizes");
    out
}

fn point<M: Model>(m: &M, p: &M::Params, q: &[f64], name: &str) -> [f64; 2] {
    let i = m.info().point_index(name).expect("point");
    let all = points(m, p, q);
    [all[2 * i], all[2 * i + 1]]
}

/// The linkage's coordinates for the swingarm's `q` with the arm at the design angle
/// `phi_0`: the links at `phi_0 − π/2` and `phi_0 + π/4`.
fn linkage_q(q: &[f64], phi_0: f64) -> Vec<f64> {
    let mut out = q.to_vec();
    out.extend([
        phi_0 - std::f64::consts::FRAC_PI_2,
        phi_0 + std::f64::consts::FRAC_PI_4,
    ]);
    out
}

/// The swingarm model's rest.
fn tree_rest() -> Vec<f64> {
    find_equilibrium(&Tree, &Tree.params(), &EquilibriumOptions::default())
        .expect("equilibrium")
        .q
}

/// The linkage's parameters with the design angle at `phi_0` and links of mass `m_l`.
fn linkage_params(phi_0: f64, m_l: f64) -> <Linkage as Model>::Params {
    let mut p = Linkage.params();
    p.set("phi_0", phi_0).unwrap();
    p.set("m_l", m_l).unwrap();
    p
}

#[test]
fn at_the_design_angle_the_arm_turns_about_the_swingarms_pivot() {
    let q = tree_rest();
    let phi = q[6];
    let (pt, pl) = (Tree.params(), linkage_params(phi, 0.15));
    let ql = linkage_q(&q, phi);
    // The loop is closed there, and the arm's points are the swingarm's.
    let mut phi_res = [0.0; 2];
    Linkage
        .constraints(&pl, &State::configuration(&ql), &mut (), &mut phi_res)
        .unwrap();
    assert!(phi_res.iter().all(|r| r.abs() < 1e-15), "{phi_res:?}");
    for name in ["rear_arm", "rear_arm.axle", "rear_arm.top", "rear_wheel"] {
        let (a, b) = (point(&Tree, &pt, &q, name), point(&Linkage, &pl, &ql, name));
        assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-15, "{name}");
    }
    // On the bench (the frame held), the arm's instant centre is the pivot and the axle's and
    // spring eye's velocities per unit arm angle are the swingarm's.
    let s = Bench::holding_body(Linkage.info(), "frame", "phi_rs")
        .unwrap()
        .sweep(
            &Linkage,
            &pl,
            &ql,
            &Travel {
                from: phi - 0.01,
                to: phi + 0.01,
                positions: 3,
            },
        )
        .unwrap();
    let pivot = point(&Tree, &pt, &q, "frame.rear_pivot");
    match s
        .instant_centre(("rear_arm", "rear_arm.axle"), None)
        .unwrap()[1]
    {
        InstantCentre::At(c) => {
            assert!(
                (c[0] - pivot[0]).hypot(c[1] - pivot[1]) < 1e-9,
                "{c:?} vs {pivot:?}"
            )
        }
        other => panic!("{other:?}"),
    }
    let h = 1e-6;
    for name in ["rear_arm.axle", "rear_arm.top"] {
        let at = |d: f64| {
            let mut qq = q.clone();
            qq[6] += d;
            point(&Tree, &pt, &qq, name)
        };
        let (plus, minus) = (at(h), at(-h));
        let path = s.point(name).unwrap();
        for (c, d) in [(0, &path.x), (1, &path.y)] {
            let fd = (plus[c] - minus[c]) / (2.0 * h);
            assert!(
                (d.d[1] - fd).abs() < 1e-8,
                "{name}[{c}]: {} vs {fd}",
                d.d[1]
            );
        }
    }
    // Away from it the paths part: the arm's centre of curvature is not the pivot.
    let far = s.point("rear_arm.axle").unwrap();
    let mut qq = q.clone();
    qq[6] += 0.01;
    let swing = point(&Tree, &pt, &qq, "rear_arm.axle");
    let gap = (far.x.value[2] - swing[0]).hypot(far.y.value[2] - swing[1]);
    assert!(gap > 1e-7, "the second-order paths coincide: {gap}");
}

/// The second derivative of the potential energy along the arm's angle about `q`, the frame
/// and the other coordinates held, by the five-point stencil: the swingarm's by moving
/// `phi_rs`, the linkage's on the bench (its links solved).
fn energy_curvature<M: Model>(m: &M, p: &M::Params, q: &[f64], bench: bool) -> f64 {
    let h = 1e-3;
    let phi = q[6];
    let qs: Vec<Vec<f64>> = if bench {
        Bench::holding_body(m.info(), "frame", "phi_rs")
            .unwrap()
            .sweep(
                m,
                p,
                q,
                &Travel {
                    from: phi - 2.0 * h,
                    to: phi + 2.0 * h,
                    positions: 5,
                },
            )
            .unwrap()
            .positions
            .into_iter()
            .map(|pos| pos.q)
            .collect()
    } else {
        (-2..=2)
            .map(|k| {
                let mut qq = q.to_vec();
                qq[6] += k as f64 * h;
                qq
            })
            .collect()
    };
    let v: Vec<f64> = qs
        .iter()
        .map(|qq| {
            m.potential_energy(p, &State::at_rest(0.0, qq, &[0.0, 0.0]), &mut m.scratch())
                .unwrap()
        })
        .collect();
    (16.0 * (v[1] + v[3]) - (v[0] + v[4]) - 30.0 * v[2]) / (12.0 * h * h)
}

fn frequencies(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<f64> {
    zoo_support::generalized_eigen(m, k)
        .0
        .iter()
        .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect()
}

#[test]
fn designed_at_the_swingarms_rest_the_linkage_rests_there_and_differs_by_the_paths_curvature() {
    let q = tree_rest();
    let phi = q[6];
    // Links of 1 mg: their weight moves the rest by far less than 1e-7.
    let pl = linkage_params(phi, 1e-6);
    let eq = find_equilibrium(
        &Linkage,
        &pl,
        &EquilibriumOptions::default().start(linkage_q(&q, phi)),
    )
    .expect("the linkage's equilibrium");
    for (i, name) in ["z_r", "beta_r", "x_cf", "y_cf", "th_cf", "phi_fs", "phi_rs"]
        .iter()
        .enumerate()
    {
        assert!(
            (eq.q[i] - q[i]).abs() < 1e-7,
            "{name}: {} vs {}",
            eq.q[i],
            q[i]
        );
    }
    let lt = Linearization::at_equilibrium(
        &Tree,
        &Tree.params(),
        &find_equilibrium(&Tree, &Tree.params(), &EquilibriumOptions::default()).unwrap(),
    )
    .unwrap();
    let ll = Linearization::at_equilibrium(&Linkage, &pl, &eq).unwrap();
    let mine: Vec<f64> = undamped_modes(&ll)
        .unwrap()
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let dk = energy_curvature(&Linkage, &pl, &eq.q, true)
        - energy_curvature(&Tree, &Tree.params(), &q, false);
    let mut k = lt.stiffness.clone();
    k[(6, 6)] += dk;
    let predicted = frequencies(&lt.mass, &k);
    let swingarm = frequencies(&lt.mass, &lt.stiffness);
    assert_eq!(mine.len(), predicted.len());
    for ((a, b), c) in mine.iter().zip(&predicted).zip(&swingarm) {
        assert!(
            (a - b).abs() < 1e-6 * (1.0 + b),
            "{a} Hz vs {b} Hz predicted (swingarm {c} Hz)"
        );
    }
    // The curvature's part is real: the rear suspension's frequency moves.
    assert!(dk.abs() > 1.0, "ΔK_φφ = {dk}");
}

/// With the default design (the rest rounded to 0.184 rad) the linkage rests from its reference
/// and away from the swingarm's rest by the links' weight: the shift is linear in their mass
/// (half the mass, half the shift, to the second order of a 0.3 kg change on 84 kg).
#[test]
fn with_the_default_design_the_rest_moves_with_the_links_weight() {
    let rest = |m_l: f64| {
        let mut p = Linkage.params();
        p.set("m_l", m_l).unwrap();
        let eq = find_equilibrium(&Linkage, &p, &EquilibriumOptions::default())
            .expect("the linkage's equilibrium from its reference");
        assert!(eq.constraint_residual < 1e-9);
        assert_eq!(eq.joints[0].name, "upper_joint");
        eq.q
    };
    let (none, half, full) = (rest(1e-9), rest(0.075), rest(0.15));
    let q = tree_rest();
    let mut largest = 0.0_f64;
    // x_cf (2) rolls freely: the balance does not fix it.
    for i in [0, 1, 3, 4, 5, 6] {
        let (d1, d2) = (full[i] - none[i], half[i] - none[i]);
        largest = largest.max(d1.abs());
        assert!(
            (d1 - 2.0 * d2).abs() <= 0.01 * d1.abs() + 1e-12,
            "{i}: {d1} vs 2 x {d2}"
        );
        // Without the links' weight the rest is the swingarm's, but for the design angle's
        // rounding (0.1 mrad) acting through the path's curvature.
        assert!(
            (none[i] - q[i]).abs() < 1e-4,
            "{i}: {} vs {}",
            none[i],
            q[i]
        );
    }
    assert!(
        largest > 1e-4,
        "the links' weight moves the rest: {largest}"
    );
}

/// Links three times shorter (both links and their pivots' distances from the swingarm's pivot):
/// the same design, the links still pointing at the pivot at the design angle, so the loop
/// closes at the same reference angles. The bordered Newton matrix then mixes the short links'
/// small lever arms (m) with stiffnesses of 10⁵ N/m and unit rotations: a genuine singular value
/// far below 1e-9 of the largest, which a rank cut-off on the unscaled matrix drops (the step
/// then misses the loop and Newton stalls). The rest must be found, the loop closed to the
/// constraint tolerance, and the balance of forces checked independently of the solver.
#[test]
fn with_links_three_times_shorter_the_rest_is_found() {
    let mut p = Linkage.params();
    for name in ["a_lo", "l_lo", "a_up", "l_up"] {
        let v = p.get(name).unwrap();
        p.set(name, v / 3.0).unwrap();
    }
    let eq = find_equilibrium(&Linkage, &p, &EquilibriumOptions::default())
        .expect("the short-link linkage's equilibrium");
    assert!(eq.constraint_residual < 1e-9, "{}", eq.constraint_residual);
    // Independent check of the balance: Q_static = Φ_qᵀ λ by the model's own functions.
    let n = eq.q.len();
    let r = Linkage.info().equation_count();
    let mut qs = vec![0.0; n];
    let u = vec![0.0; Linkage.info().inputs.len()];
    Linkage
        .static_forces(
            &p,
            &State::at_rest(0.0, &eq.q, &u),
            &mut Linkage.scratch(),
            &mut qs,
        )
        .unwrap();
    let mut jac = vec![0.0; r * n];
    Linkage
        .constraint_jacobian(
            &p,
            &State::configuration(&eq.q),
            &mut Linkage.scratch(),
            &mut jac,
        )
        .unwrap();
    let lambda = &eq.lambda;
    for i in 0..n {
        let joint: f64 = (0..r).map(|k| jac[k + i * r] * lambda[k]).sum();
        assert!(
            (qs[i] - joint).abs() < 1e-6 * (1.0 + qs[i].abs()),
            "coordinate {i}: {} vs {}",
            qs[i],
            joint
        );
    }
}
