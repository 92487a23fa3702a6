//! A mass bouncing on a unilateral contact spring: events, lift-off intervals, warnings.
//!
//! `m ÿ = −m g + H(δ) max(0, k δ + c δ̇)`, `δ = u − y`. Dropped from rest at `y₀ > 0` with `c = 0` it
//! falls for `t₁ = sqrt(2 y₀ / g)` and touches down at `v₁ = −sqrt(2 g y₀)`; in contact
//! `Y = y − y_s`, `y_s = −m g / k`, is `R cos(ωτ + φ)` with `ω = sqrt(k/m)`,
//! `R = sqrt(Y₀² + (v₁/ω)²)`, `Y₀ = m g / k`, `φ = atan2(−v₁/ω, Y₀)`, so it lifts off after
//! `τ_c = (2π − 2φ)/ω` at `+|v₁|`, flies for `2 t₁` and touches down again. The deepest
//! deflection is `Y₀ + R`. `T + V` is conserved: the model's `V` holds the smooth contact energy
//! `k δ²/2` at every `δ` ([`Model::potential_energy`]), and the simulation stores it only while
//! the contact pushes.

#[macro_use]
mod common;

use common::{close, sym};
use mbody_core::{
    AnalysisError, CoordinateRange, DistanceLimit, Model, ModelInfo, ParamError, Parameters,
    PointInfo, Profile, RoadInput, SampleGrid, SimulationOptions, SizeError, State, WarningKind,
    WarningLimits, check_len, simulate,
};
use std::f64::consts::PI;
use std::sync::LazyLock;

params!(BouncerParams {
    m: 1.0,
    k: 1e4,
    c: 0.0,
    g: 9.81
});

static BOUNCER_INFO: LazyLock<ModelInfo> = LazyLock::new(|| ModelInfo {
    points: vec![
        PointInfo {
            name: "ground".into(),
            body: "ground".into(),
        },
        PointInfo {
            name: "mass".into(),
            body: "mass".into(),
        },
    ],
    contacts: vec!["floor".into()],
    ..common::info(
        "bouncer",
        vec![sym("m", 1.0), sym("k", 1e4), sym("c", 0.0), sym("g", 9.81)],
        vec![sym("y", 0.0)],
        vec![sym("u", 0.0)],
    )
});

struct Bouncer;

fn h(d: f64) -> f64 {
    if d > 0.0 { 1.0 } else { 0.0 }
}

/// 1 while the contact pushes (`δ > 0` and `k δ + c δ̇ > 0`), else 0: the force Jacobians'
/// switch.
fn pushing(p: &BouncerParams, q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]) -> f64 {
    let d = u[0] - q[0];
    h(d) * h(p.k * d + p.c * (ud[0] - qd[0]))
}

fn check(
    q: &[f64],
    qd: &[f64],
    u: &[f64],
    ud: &[f64],
    out: &[f64],
    n: usize,
) -> Result<(), SizeError> {
    check_len("q", q.len(), 1)?;
    check_len("qd", qd.len(), 1)?;
    check_len("u", u.len(), 1)?;
    check_len("ud", ud.len(), 1)?;
    check_len("out", out.len(), n)
}

impl Model for Bouncer {
    type Params = BouncerParams;
    type Scratch = ();
    fn params(&self) -> BouncerParams {
        BouncerParams::default()
    }
    fn scratch(&self) {}
    fn info(&self) -> &ModelInfo {
        &BOUNCER_INFO
    }
    fn mass_matrix(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        check(q, &[0.0], &[0.0], &[0.0], out, 1)?;
        out[0] = p.m;
        Ok(())
    }
    fn forces(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        check(q, qd, u, ud, out, 1)?;
        let d = u[0] - q[0];
        out[0] = -p.m * p.g + h(d) * (p.k * d + p.c * (ud[0] - qd[0])).max(0.0);
        Ok(())
    }
    /// `Q` at rest as [`Model::forces`] gives it (the hand-coded bouncer has one contact law).
    fn static_forces(
        &self,
        p: &Self::Params,
        s: &State,
        scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        check_len("q", s.q.len(), 1)?;
        check_len("u", s.u.len(), 1)?;
        self.forces(p, &State::new(s.t, s.q, &[0.0], s.u, &[0.0]), scratch, out)
    }
    fn forces_dq(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        check(q, qd, u, ud, out, 1)?;
        out[0] = -pushing(p, q, qd, u, ud) * p.k;
        Ok(())
    }
    fn forces_dqd(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        check(q, qd, u, ud, out, 1)?;
        out[0] = -pushing(p, q, qd, u, ud) * p.c;
        Ok(())
    }
    fn forces_du(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        check(q, qd, u, ud, out, 1)?;
        out[0] = pushing(p, q, qd, u, ud) * p.k;
        Ok(())
    }
    fn forces_dud(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        check(q, qd, u, ud, out, 1)?;
        out[0] = pushing(p, q, qd, u, ud) * p.c;
        Ok(())
    }
    fn kinetic_energy(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let qd = s.qd;
        check(q, qd, &[0.0], &[0.0], &[], 0)?;
        Ok(0.5 * p.m * qd[0] * qd[0])
    }
    fn potential_energy(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let u = s.u;
        check(q, &[0.0], u, &[0.0], &[], 0)?;
        let d = u[0] - q[0];
        Ok(p.m * p.g * q[0] + 0.5 * p.k * d * d)
    }
    fn dissipation(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
    ) -> Result<f64, SizeError> {
        let q = s.q;
        let qd = s.qd;
        let u = s.u;
        let ud = s.ud;
        check(q, qd, u, ud, &[], 0)?;
        let dd = ud[0] - qd[0];
        Ok(h(u[0] - q[0]) * 0.5 * p.c * dd * dd)
    }
    fn stiffness(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        check(q, &[0.0], u, &[0.0], out, 1)?;
        out[0] = h(u[0] - q[0]) * p.k;
        Ok(())
    }
    fn points(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        check(q, &[0.0], &[0.0], &[0.0], out, 4)?;
        out.copy_from_slice(&[0.0, 0.0, 0.0, q[0]]);
        Ok(())
    }
    fn contact_deflections(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        let q = s.q;
        let u = s.u;
        check(q, &[0.0], u, &[0.0], out, 1)?;
        out[0] = u[0] - q[0];
        Ok(())
    }
    fn contact_deflections_dq(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        check(s.q, &[0.0], s.u, &[0.0], out, 1)?;
        out[0] = -1.0;
        Ok(())
    }
    fn contact_deflections_du(
        &self,
        _p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        check(s.q, &[0.0], s.u, &[0.0], out, 1)?;
        out[0] = 1.0;
        Ok(())
    }
    fn contact_laws(
        &self,
        p: &Self::Params,
        s: &State,
        _scratch: &mut Self::Scratch,
        out: &mut [f64],
    ) -> Result<(), SizeError> {
        check(s.q, s.qd, s.u, s.ud, out, 3)?;
        let (d, dd) = (s.u[0] - s.q[0], s.ud[0] - s.qd[0]);
        out.copy_from_slice(&[p.k * d + p.c * dd, 0.5 * p.k * d * d, p.c * dd * dd]);
        Ok(())
    }
}

struct Bounce {
    t1: f64,
    tc: f64,
    deepest: f64,
}

fn bounce(p: &BouncerParams, y0: f64) -> Bounce {
    let t1 = (2.0 * y0 / p.g).sqrt();
    let v1 = -(2.0 * p.g * y0).sqrt();
    let w = (p.k / p.m).sqrt();
    let y_0 = p.m * p.g / p.k;
    let r = (y_0 * y_0 + (v1 / w).powi(2)).sqrt();
    let phi = (-v1 / w).atan2(y_0);
    Bounce {
        t1,
        tc: (2.0 * PI - 2.0 * phi) / w,
        deepest: y_0 + r,
    }
}

fn no_road() -> RoadInput {
    RoadInput::new(vec![Profile::Zero]).expect("road")
}

#[test]
fn lift_off_and_touchdown_are_located_and_energy_is_kept() {
    let p = BouncerParams::default();
    let y0 = 0.05;
    let b = bounce(&p, y0);
    let t_end = 3.0 * b.t1 + b.tc + 0.02;
    let options = SimulationOptions {
        grid: SampleGrid { t_end, dt: 1e-4 },
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    };
    let s = simulate(&Bouncer, &p, &[y0], &[0.0], &no_road(), &options).expect("sim");
    let c = &s.contacts[0];
    assert_eq!(c.name, "floor");
    assert_eq!(c.lift_off.len(), 2, "{:?}", c.lift_off);
    assert_eq!(c.lift_off[0].0, 0.0);
    let touch = c.lift_off[0].1.expect("touchdown");
    close(touch, b.t1, 1e-8, "first touchdown");
    close(c.lift_off[1].0, b.t1 + b.tc, 1e-7, "lift-off");
    close(
        c.lift_off[1].1.expect("second touchdown"),
        3.0 * b.t1 + b.tc,
        1e-7,
        "second touchdown",
    );
    // Three switches, each of both functions: with `c = 0` the law pushes exactly while
    // `δ > 0`, so the contact never clamps.
    assert_eq!(s.stats.events, 6);
    assert!(c.clamped.is_empty(), "{:?}", c.clamped);
    let e = s.history.energy.as_ref().expect("energy").total();
    let e0 = p.m * p.g * y0;
    let drift = e.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0;
    assert!(drift <= 1e-6, "energy drift {drift:e}");
    let deepest = c.deflection.iter().copied().fold(0.0, f64::max);
    close(
        deepest,
        b.deepest,
        1e-3 * b.deepest,
        "deepest deflection (sampled)",
    );
}

#[test]
fn warnings_report_each_excursion() {
    let p = BouncerParams::default();
    let y0 = 0.05;
    let b = bounce(&p, y0);
    let t_end = b.t1 + 0.5 * b.tc;
    let dt = 1e-4;
    let limits = WarningLimits {
        lift_off: true,
        max_contact_deflection: Some(0.5 * b.deepest),
        distances: vec![DistanceLimit {
            a: "ground".into(),
            b: "mass".into(),
            max: 0.04,
        }],
        ranges: vec![CoordinateRange {
            coordinate: "y".into(),
            min: -1.0,
            max: 0.03,
        }],
    };
    let options = SimulationOptions {
        grid: SampleGrid { t_end, dt },
        rtol: 1e-9,
        atol: 1e-12,
        limits,
        ..Default::default()
    };
    let s = simulate(&Bouncer, &p, &[y0], &[0.0], &no_road(), &options).expect("sim");
    // Falling: y = y0 − g t²/2 passes 0.04 and 0.03 at these times.
    let t_at = |y: f64| (2.0 * (y0 - y) / p.g).sqrt();
    let find = |f: &dyn Fn(&WarningKind) -> bool| {
        s.warnings
            .iter()
            .find(|w| f(&w.kind))
            .unwrap_or_else(|| panic!("missing warning in {:?}", s.warnings))
    };
    let lift = find(&|k| matches!(k, WarningKind::LiftOff { contact } if contact == "floor"));
    assert_eq!(lift.start, 0.0);
    close(lift.end.expect("end"), b.t1, 1e-8, "lift-off warning end");
    close(lift.worst, y0, 1e-12, "largest gap");
    let dist = find(&|k| matches!(k, WarningKind::Distance { .. }));
    assert_eq!(dist.start, 0.0);
    close(
        dist.end.expect("end"),
        t_at(0.04),
        dt,
        "distance warning end",
    );
    let range = find(&|k| {
        matches!(
            k,
            WarningKind::OutOfRange {
                coordinate,
                ..
            } if coordinate == "y"
        )
    });
    close(range.end.expect("end"), t_at(0.03), dt, "range warning end");
    close(range.worst, y0, 1e-12, "worst y");
    let pen = find(&|k| {
        matches!(
            k,
            WarningKind::Penetration {
                contact,
                ..
            } if contact == "floor"
        )
    });
    assert!(pen.start > b.t1 && pen.end.is_none(), "{pen:?}");
    assert!(pen.to_string().contains("floor"));
    assert_eq!(s.warnings.len(), 4, "{:?}", s.warnings);
}

#[test]
fn bad_simulation_input_is_a_typed_error() {
    let p = BouncerParams::default();
    let options = SimulationOptions {
        grid: SampleGrid {
            t_end: 0.01,
            dt: 1e-3,
        },
        ..Default::default()
    };
    let run = |q: &[f64], road: &RoadInput, o: &SimulationOptions| {
        simulate(&Bouncer, &p, q, &[0.0], road, o)
    };
    assert!(matches!(
        run(&[f64::NAN], &no_road(), &options),
        Err(AnalysisError::NotFinite { .. })
    ));
    assert!(matches!(
        run(&[0.0, 1.0], &no_road(), &options),
        Err(AnalysisError::Size(_))
    ));
    let two = RoadInput::new(vec![Profile::Zero, Profile::Zero]).expect("road");
    assert!(matches!(
        run(&[0.0], &two, &options),
        Err(AnalysisError::Size(_))
    ));
    let bad = SimulationOptions {
        rtol: 0.0,
        ..options.clone()
    };
    assert!(matches!(
        run(&[0.0], &no_road(), &bad),
        Err(AnalysisError::InvalidOption { option: "rtol", .. })
    ));
    let bad = SimulationOptions {
        grid: SampleGrid {
            t_end: 1.0,
            dt: 0.0,
        },
        ..options.clone()
    };
    assert!(matches!(
        run(&[0.0], &no_road(), &bad),
        Err(AnalysisError::InvalidOption { option: "dt", .. })
    ));
    let mut bad = options.clone();
    bad.limits.ranges.push(CoordinateRange {
        coordinate: "z".into(),
        min: 0.0,
        max: 1.0,
    });
    assert!(matches!(
        run(&[0.0], &no_road(), &bad),
        Err(AnalysisError::UnknownCoordinate { .. })
    ));
    let mut bad = options.clone();
    bad.limits.distances.push(DistanceLimit {
        a: "ground".into(),
        b: "nowhere".into(),
        max: 1.0,
    });
    assert!(matches!(
        run(&[0.0], &no_road(), &bad),
        Err(AnalysisError::UnknownPoint { .. })
    ));
    // The step budget is no error: the run stops with its reason.
    let short = SimulationOptions {
        max_steps: 3,
        ..options.clone()
    };
    assert!(matches!(
        run(&[0.0], &no_road(), &short),
        Ok(mbody_core::Simulation {
            outcome: mbody_core::Outcome::Stopped {
                reason: mbody_core::Divergence::StepLimit { steps: 3 },
                ..
            },
            ..
        })
    ));
    let mut bad = options.clone();
    bad.divergence.max_kinetic_energy = Some(-1.0);
    assert!(matches!(
        run(&[0.0], &no_road(), &bad),
        Err(AnalysisError::InvalidOption {
            option: "max_kinetic_energy",
            ..
        })
    ));
}
