//! The unit a study shows for a symbol: one rule for every view (the report, the terminal
//! summary, the JSON and the page).
//!
//! Run-time values are SI, so the unit shown is the symbol's SI unit, except where SI hides what
//! the model file says: an angle's SI unit is `1`, shown as `rad`; a stiffness per angle
//! (written `N*m/rad` or `N*m/deg`) has the SI unit `J`, shown as `N m/rad`, and a damping per
//! angle (`N m s`) as `N m s/rad`. Other dimensionless values are shown as `-`.

use mbody_core::Symbol;

/// The unit shown for `s` (see the module docs).
pub fn display_unit(s: &Symbol) -> &str {
    let per_angle = s.unit.contains("rad") || s.unit.contains("deg");
    match (s.si_unit.trim(), s.unit.trim()) {
        ("1", "rad" | "deg") => "rad",
        ("J", _) if per_angle => "N m/rad",
        ("N m s", _) if per_angle => "N m s/rad",
        ("1", _) => "-",
        (si, _) => si,
    }
}
