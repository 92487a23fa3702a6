//! `mudbike optimize`: the suspension damping that minimizes the rider's ISO 2631-1 `a_w` on an
//! ISO 8608 road, subject to a bound on the RMS tire deflection ([`mbody::core::optimize`]).
//!
//! The command line is [`mbody::cli::optimize`]'s (the same as `mbody optimize FILE.mbd`), with
//! the mud bike's choices as its defaults ([`defaults`]): the rider's point, the tires' points
//! as the wheelbase, the front tire's rotation pinned, the damping of the fork and of the rear
//! arm as the variables and the bound [`DEFAULT_BOUND`] on both tires.

use std::io::Write;

use mbody::cli::optimize::{self, Defaults};
use mbody::core::RoadClass;
use mbody::core::derivatives::ParameterDerivatives;
use mbody::core::optimize::Variable;

/// The design variables without `--vary`: the front suspension's and the rear arm's damping.
pub const DEFAULT_VARY: [(&str, f64, f64); 2] = [("c_sus", 500.0, 2e4), ("c_arm", 100.0, 5e3)];

/// The RMS tire deflection bound without `--max-tire-deflection` (m): the rear tire's at the
/// model's own damping (2.5407 mm on class C at 5 m/s), so that the damping may not buy comfort
/// with a larger rear tire deflection.
pub const DEFAULT_BOUND: f64 = 0.00254;

/// The mud bike's choices.
pub fn defaults() -> Defaults {
    Defaults {
        program: "mudbike optimize".into(),
        vary: DEFAULT_VARY
            .iter()
            .map(|(n, lo, hi)| Variable {
                name: n.to_string(),
                bounds: Some((*lo, *hi)),
            })
            .collect(),
        comfort: Some("rider".into()),
        wheelbase: Some(("front_tire".into(), "rear_tire".into())),
        pin: vec!["th_tF".into()],
        bound: Some(DEFAULT_BOUND),
        road: RoadClass::C,
        speed: 5.0,
    }
}

/// Runs `optimize` on the mud bike; returns the exit code.
pub fn main<M: ParameterDerivatives>(
    model: &M,
    args: &[String],
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    optimize::main(model, &defaults(), args, out, err)
}
