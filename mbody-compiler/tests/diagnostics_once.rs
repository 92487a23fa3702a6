//! A definition that is lowered at each of its uses reports each of its errors once, at the
//! definition.

use mbody_compiler::{check, line_col, parse};

/// A frame point without a unit, used by a pin, a spring and a damper.
const MODEL: &str = "model Once \"a point without a unit, used three times\"
param k = 1000 N/m \"spring\"
param c = 10 N*s/m \"damper\"
coord y = 0.5 m \"height\"
coord th = 0.1 rad \"arm angle\"
body frame \"frame\" {
  mass 1 [kg]
  inertia 1 [kg*m^2]
  pose free(0 [m], y)
  angle 0 [rad]
  point mount = [0.1, 0.2]
}
body arm \"arm\" {
  mass 1 [kg]
  inertia 0.1 [kg*m^2]
  pose pin([0, 0] [m], frame.mount)
  angle th
  point tip = [0.3, 0] [m]
}
spring s between frame.mount and arm.tip k k rest 0.2 [m]
damper d between frame.mount and arm.tip c c
";

#[test]
fn a_point_used_three_times_reports_its_unit_error_once() {
    let errors = match parse(MODEL).and_then(|s| check(MODEL, &s)) {
        Ok(_) => panic!("a point without a unit compiled"),
        Err(e) => e,
    };
    let at_point: Vec<_> = errors
        .iter()
        .filter(|e| e.message.contains("must be a vector in m"))
        .collect();
    assert_eq!(at_point.len(), 1, "{errors:#?}");
    let (line, col) = line_col(MODEL, at_point[0].span.start);
    assert_eq!((line, col), (11, 17));
    let mut keys: Vec<_> = errors.iter().map(|e| (e.span, e.message.clone())).collect();
    let all = keys.len();
    keys.dedup();
    assert_eq!(keys.len(), all, "a repeated diagnostic: {errors:#?}");
}
