//! What Waechter, Riess and Zacharias (2002) print for their two bicycles, and the two
//! simplified formulas of their section 3.4.1, shared by `examples/bicycle_suspension.rs` and
//! the hand-derivation tests (`tests/paper_support`).
//!
//! - Table 3 (static load): per wheel the spring deflection, the "effective spring stiffness"
//!   `k`, the "spring deflection per wheel elevation" `i`, the "effective stiffness at the
//!   wheel" (which is `k i`, not the physical wheel rate `k i²`), the wheel load and the
//!   horizontal pivot–hub distance `l`.
//! - Section 3.4.1: the half bicycle as a point mass `W / g` on the wheel's suspension stiffness
//!   `k_w` in series with the tire `k_t`, `f = √(k_w k_t / (k_w + k_t) · g / W) / 2π`; the
//!   swingarm turning about its pivot between tire and suspension,
//!   `f = √((k_w + k_t) l² / I_P) / 2π`, `I_P = I + m d²` its inertia about the pivot (`d` the
//!   pivot–centre-of-gravity distance).
//! - Table 4: the natural frequencies and mode vectors (`z_r, β_r, x_cf, z_cf, θ_cf, φ_fs,
//!   φ_rs`).
//! - Figs. 6 and 7: the riding speeds on the four surfaces, as ranges (m/s).

use std::f64::consts::PI;

/// Table 3's suspension rows and the section 3.4.1 estimates as the paper prints them, for one
/// wheel.
pub struct PaperWheel {
    pub spring_deflection_mm: f64,
    pub spring_stiffness: f64,
    pub motion_ratio: f64,
    /// kN/m, as printed.
    pub wheel_stiffness: f64,
    pub load: f64,
    pub pivot_hub: f64,
    pub body_hz: f64,
    pub hop_hz: f64,
}

/// One bicycle as the paper prints it.
pub struct PaperBike {
    /// Table 3, front then rear.
    pub wheels: [PaperWheel; 2],
    /// Table 4: frequency (Hz) and mode vector.
    pub modes: [(f64, [f64; 7]); 7],
    /// The riding speed ranges (m/s) of Figs. 6 and 7 in the order old asphalt layer, concrete
    /// pavement, brick pavement, cobblestone pavement.
    pub speeds: [(f64, f64); 4],
}

/// The Ostrad Adagio recumbent.
pub const OSTRAD_ADAGIO: PaperBike = PaperBike {
    wheels: [
        PaperWheel {
            spring_deflection_mm: 4.65,
            spring_stiffness: 248e3,
            motion_ratio: 0.232,
            wheel_stiffness: 57.4,
            load: 241.0,
            pivot_hub: 0.141,
            body_hz: 6.8,
            hop_hz: 57.0,
        },
        PaperWheel {
            spring_deflection_mm: 59.8,
            spring_stiffness: 74.6e3,
            motion_ratio: 0.285,
            wheel_stiffness: 21.2,
            load: 895.0,
            pivot_hub: 0.500,
            body_hz: 2.3,
            hop_hz: 35.0,
        },
    ],
    modes: [
        (0.15, [-0.00, -0.00, -1.00, 0.00, -0.00, 0.01, 0.01]),
        (1.30, [-0.10, -0.16, 0.66, -0.35, 0.20, 1.00, -0.94]),
        (5.00, [-0.04, -0.08, -0.19, -0.02, -0.14, 1.00, 0.12]),
        (10.56, [0.13, -0.00, -0.01, -0.13, -0.02, 1.00, -0.20]),
        (51.18, [-0.03, 0.08, -0.02, 0.01, -0.08, -1.00, 0.62]),
        (55.69, [0.03, -0.01, -0.00, -0.04, 0.00, 0.10, -1.00]),
        (2603.0, [-0.04, 0.12, -0.06, -0.01, -0.18, 1.00, -0.18]),
    ],
    speeds: [(6.94, 7.22), (6.39, 6.94), (6.67, 6.94), (5.27, 6.53)],
};

/// The Radical city bicycle.
pub const RADICAL: PaperBike = PaperBike {
    wheels: [
        PaperWheel {
            spring_deflection_mm: 6.96,
            spring_stiffness: 111e3,
            motion_ratio: 0.457,
            wheel_stiffness: 50.6,
            load: 424.0,
            pivot_hub: 0.148,
            body_hz: 4.6,
            hop_hz: 56.0,
        },
        PaperWheel {
            spring_deflection_mm: 13.2,
            spring_stiffness: 70.4e3,
            motion_ratio: 0.437,
            wheel_stiffness: 30.8,
            load: 667.0,
            pivot_hub: 0.382,
            body_hz: 3.1,
            hop_hz: 34.0,
        },
    ],
    modes: [
        (0.19, [-0.00, 0.00, 1.00, -0.00, 0.01, -0.04, -0.02]),
        (1.91, [0.04, 0.16, 0.25, 0.06, 0.33, 1.00, 0.44]),
        (1.91, [0.04, 0.16, 0.25, 0.06, 0.33, 1.00, 0.44]),
        (16.06, [-0.18, 0.00, 0.01, 0.16, 0.01, -1.00, 0.35]),
        (38.59, [0.00, -0.07, 0.04, 0.03, 0.08, -0.37, 1.00]),
        (45.72, [-0.02, 0.07, -0.04, -0.01, -0.07, 1.00, -0.33]),
        (3374.0, [0.06, -0.26, 0.14, 0.05, 0.27, -1.00, 0.35]),
    ],
    speeds: [(6.94, 7.5), (6.67, 7.22), (6.67, 7.08), (6.67, 6.67)],
};

/// Section 3.4.1: the half bicycle as a point mass `W / g` on `k_w` in series with `k_t`.
pub fn body_frequency(k_w: f64, k_t: f64, load: f64, g: f64) -> f64 {
    (k_w * k_t / (k_w + k_t) * g / load).sqrt() / (2.0 * PI)
}

/// Section 3.4.1: the swingarm turning about its pivot (inertia `inertia_about_pivot`) between
/// the tire and the suspension, both acting at the pivot–hub distance `l`.
pub fn hop_frequency(k_w: f64, k_t: f64, l: f64, inertia_about_pivot: f64) -> f64 {
    ((k_w + k_t) * l * l / inertia_about_pivot).sqrt() / (2.0 * PI)
}
