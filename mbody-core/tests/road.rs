//! Road profiles against their formulas (see `mbody_core::road`), and their typed errors.

mod common;

use common::close;
use mbody_core::{AnalysisError, Profile, RoadInput, Side, enveloped_width};
use std::f64::consts::PI;

/// Central difference of `u` at `t` (away from breakpoints).
fn rate(p: &Profile, t: f64) -> f64 {
    let h = 1e-7;
    (p.eval(t + h, Side::Right).0 - p.eval(t - h, Side::Right).0) / (2.0 * h)
}

#[test]
fn enveloped_step_of_the_spec() {
    // Y = 0.1 m, r = 0.25 m: w = sqrt(0.25² − 0.15²) = 0.2 m (specs/mudbike.md).
    let (y, r, v) = (0.1, 0.25, 5.0);
    close(enveloped_width(y, r), 0.2, 1e-15, "w");
    let p = Profile::EnvelopedStep {
        height: y,
        radius: r,
        speed: v,
        start: 0.5,
    };
    assert_eq!(p.eval(0.5, Side::Left), (0.0, 0.0));
    assert_eq!(p.eval(0.4, Side::Right), (0.0, 0.0));
    close(p.eval(0.5, Side::Right).0, 0.0, 1e-15, "u at first touch");
    // First touch: u̇ = v w / sqrt(r² − w²) = 5 · 0.2 / 0.15.
    close(
        p.eval(0.5, Side::Right).1,
        v * 0.2 / 0.15,
        1e-12,
        "u̇ at first touch",
    );
    // Half way, d = 0.1: u = Y − r + sqrt(r² − d²).
    let t = 0.5 + 0.1 / v;
    close(
        p.eval(t, Side::Right).0,
        0.1 - 0.25 + (0.0625_f64 - 0.01).sqrt(),
        1e-15,
        "u(d = 0.1)",
    );
    for t in [0.51, 0.52, 0.53, 0.539] {
        close(
            p.eval(t, Side::Right).1,
            rate(&p, t),
            1e-6,
            "u̇ against a difference",
        );
    }
    // On the edge, d = 0: u = Y, u̇ = 0 from both sides.
    let t_top = 0.5 + 0.2 / v;
    close(p.eval(t_top, Side::Left).0, y, 1e-15, "u at the edge");
    close(p.eval(t_top, Side::Left).1, 0.0, 1e-12, "u̇ at the edge");
    assert_eq!(p.eval(t_top, Side::Right), (y, 0.0));
    assert_eq!(p.eval(9.0, Side::Right), (y, 0.0));
    let road = RoadInput::new(vec![p]).expect("road");
    assert_eq!(road.breakpoints(), vec![0.5, t_top]);
    assert!(road.jumps().is_empty());
}

#[test]
fn bumps_ramps_and_steps() {
    let (y, l, v) = (0.04, 2.0, 4.0);
    let half = Profile::half_sine_bump(y, l, v, 1.0);
    let cosine = Profile::cosine_bump(y, l, v, 1.0);
    let t_b = l / v;
    for tau in [0.1, 0.2, 0.33, 0.45] {
        let t = 1.0 + tau;
        close(
            half.eval(t, Side::Right).0,
            y * (PI * tau / t_b).sin(),
            1e-15,
            "half-sine",
        );
        close(
            half.eval(t, Side::Right).1,
            rate(&half, t),
            1e-6,
            "half-sine rate",
        );
        let c = 0.5 * y * (1.0 - (2.0 * PI * tau / t_b).cos());
        close(cosine.eval(t, Side::Right).0, c, 1e-15, "cosine bump");
        close(
            cosine.eval(t, Side::Right).1,
            rate(&cosine, t),
            1e-6,
            "cosine rate",
        );
    }
    // The half-sine's rate jumps at its ends, the cosine bump's does not.
    close(
        half.eval(1.0, Side::Right).1,
        y * PI / t_b,
        1e-12,
        "half-sine start rate",
    );
    assert_eq!(half.eval(1.0, Side::Left), (0.0, 0.0));
    close(
        cosine.eval(1.0, Side::Right).1,
        0.0,
        1e-15,
        "cosine start rate",
    );
    let ramp = Profile::Ramp {
        height: y,
        start: 0.0,
        duration: 0.5,
    };
    assert_eq!(ramp.eval(0.25, Side::Right), (0.02, 0.08));
    assert_eq!(ramp.eval(0.5, Side::Left), (y, 0.08));
    assert_eq!(ramp.eval(0.5, Side::Right), (y, 0.0));
    let step = Profile::Step {
        height: y,
        time: 0.3,
    };
    assert_eq!(step.eval(0.3, Side::Left), (0.0, 0.0));
    assert_eq!(step.eval(0.3, Side::Right), (y, 0.0));
}

#[test]
fn lagged_channels_and_jumps() {
    // The spec's wheelbase at 5 m/s: the rear follows 0.849845 / 5 s later.
    let step = Profile::Step {
        height: 0.1,
        time: 0.0,
    };
    let road = RoadInput::front_rear(&step, 0.849845, 5.0).expect("road");
    let jumps = road.jumps();
    assert_eq!(jumps.len(), 2);
    assert_eq!(
        (jumps[0].time, jumps[0].channel, jumps[0].height),
        (0.0, 0, 0.1)
    );
    assert_eq!((jumps[1].channel, jumps[1].height), (1, 0.1));
    close(jumps[1].time, 0.169969, 1e-15, "rear step time");
    assert_eq!(road.values(0.1), vec![0.1, 0.0]);
    assert_eq!(road.values(0.2), vec![0.1, 0.1]);
    assert_eq!(road.rates(0.2), vec![0.0, 0.0]);
    let l = RoadInput::lagged(
        &Profile::half_sine_bump(0.01, 1.0, 10.0, 0.0),
        &[0.0, 0.05, 0.2],
    )
    .expect("three channels");
    assert_eq!(l.channels().len(), 3);
    let b = l.breakpoints();
    assert_eq!(b.len(), 6);
    for (x, e) in b.iter().zip([0.0, 0.05, 0.1, 0.15, 0.2, 0.3]) {
        close(*x, e, 1e-15, "breakpoint");
    }
}

#[test]
fn sampled_profile_interpolates_linearly() {
    let p = Profile::Sampled {
        start: 1.0,
        speed: 2.0,
        distance: vec![0.0, 1.0, 3.0],
        height: vec![0.0, 0.1, -0.1],
    };
    // x = 2 (t − 1).
    assert_eq!(p.eval(0.5, Side::Right), (0.0, 0.0));
    close(p.eval(1.25, Side::Right).0, 0.05, 1e-15, "first segment");
    close(p.eval(1.25, Side::Right).1, 0.2, 1e-15, "first slope · v");
    // At the knot x = 1 (t = 1.5) the slope changes: left and right rates differ.
    close(p.eval(1.5, Side::Left).1, 0.2, 1e-15, "left rate");
    close(p.eval(1.5, Side::Right).1, -0.2, 1e-15, "right rate");
    close(p.eval(2.0, Side::Right).0, 0.0, 1e-15, "second segment");
    assert_eq!(p.eval(3.0, Side::Right), (-0.1, 0.0));
    let road = RoadInput::new(vec![p]).expect("road");
    assert_eq!(road.breakpoints(), vec![1.0, 1.5, 2.5]);
}

#[test]
fn bad_profiles_are_typed_errors() {
    let bad = [
        Profile::Step {
            height: f64::NAN,
            time: 0.0,
        },
        Profile::Ramp {
            height: 0.1,
            start: 0.0,
            duration: 0.0,
        },
        Profile::half_sine_bump(0.1, 1.0, 0.0, 0.0),
        Profile::Sampled {
            start: 0.0,
            speed: 1.0,
            distance: vec![0.0, 1.0, 1.0],
            height: vec![0.0; 3],
        },
        Profile::Sampled {
            start: 0.0,
            speed: 1.0,
            distance: vec![0.0, 1.0],
            height: vec![0.0],
        },
        Profile::EnvelopedStep {
            height: 0.3,
            radius: 0.25,
            speed: 5.0,
            start: 0.0,
        },
        Profile::EnvelopedStep {
            height: 0.1,
            radius: 0.25,
            speed: -1.0,
            start: 0.0,
        },
    ];
    for p in bad {
        let e = RoadInput::new(vec![p.clone()]).expect_err("must be rejected");
        assert!(
            matches!(e, AnalysisError::InvalidOption { .. }),
            "{p:?}: {e}"
        );
        assert!(!e.to_string().is_empty());
    }
    assert!(RoadInput::front_rear(&Profile::Zero, 1.0, 0.0).is_err());
    assert!(RoadInput::lagged(&Profile::Zero, &[f64::INFINITY]).is_err());
}
