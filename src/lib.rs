//! mbody: planar multibody models for vehicle and machine dynamics.
//!
//! A model is written in the mbody model language (see the README) and compiled at build time by
//! [`model!`]; the analyses of [`core`] answer equilibrium, stability, vibration and response
//! questions about it. That much is always built. The rest is behind cargo features, both on by
//! default:
//!
//! - `report`: the module `report` draws, plots and tabulates the results of any model, and
//!   `study` runs a whole ride-dynamics study and writes its report (SVG, PNG through resvg, HTML,
//!   JSON).
//! - `serve` (implies `report`): the module `serve` gives any model a local web page to explore
//!   it (a tokio server), and `cli` is the command line of the examples, above both: a study
//!   report, or `serve` for the page.
//!
//! A crate that only wants [`model!`] and the analyses depends on
//! `mbody = { version = "...", default-features = false }` and builds neither the renderer, its
//! font, the JSON writer nor the server.
//!
//! # A quarter car, from text to frequencies
//!
//! The car body (sprung mass `m_s`) on its suspension over the wheel (unsprung mass `m_u`) on
//! its tire. [`model!`] compiles the text into the type `QuarterCar`; the analyses find the
//! static equilibrium and the modes, and `Display` prints them. With `M = diag(m_s, m_u)` and
//! `K = [[k_s, −k_s], [−k_s, k_s + k_t]]` the squared frequencies are the roots of
//! `m_s m_u ω⁴ − (k_s m_u + (k_s + k_t) m_s) ω² + k_s k_t = 0`:
//!
//! ```
//! use mbody::core::{
//!     EquilibriumOptions, Linearization, Model, Parameters, damped_modes, find_equilibrium,
//!     undamped_modes,
//! };
//!
//! mbody::model!(
//!     r#"
//! model QuarterCar "quarter car: sprung mass, suspension, unsprung mass, tire"
//! param m_s = 300   kg     "sprung mass"
//! param m_u = 40    kg     "unsprung mass"
//! param k_s = 20e3  N/m    "suspension stiffness"
//! param c_s = 1.5e3 N*s/m  "suspension damping"
//! param k_t = 200e3 N/m    "tire stiffness"
//! param r   = 0.3   m      "tire radius"
//! param L_s = 0.3   m      "suspension free length"
//! param g   = 9.81  m/s^2  "gravity"
//! coord z_s = 0.6 m "body height"
//! coord z_u = 0.3 m "wheel centre height"
//! input road m "road height under the tire"
//! gravity g
//! body chassis {
//!   mass m_s
//!   inertia m_s * r^2
//!   pose free(0, z_s)
//!   angle 0
//! }
//! body wheel {
//!   mass m_u
//!   inertia m_u * r^2
//!   pose free(0, z_u)
//!   angle 0
//! }
//! spring suspension on z_s - z_u k k_s rest L_s
//! damper shock on z_s - z_u c c_s
//! contact tire deflection r + road - z_u
//!   force k_t * defl
//!   energy k_t * defl^2 / 2
//! draw line chassis, wheel
//! draw circle wheel radius r
//! "#
//! );
//!
//! let mut p = QuarterCar.params();
//! p.set("k_s", 25e3)?; // any parameter, by name, in SI units
//! let eq = find_equilibrium(&QuarterCar, &p, &EquilibriumOptions::default())?;
//! print!("{}", eq.with_units(QuarterCar.info())); // z_s = … m, z_u = … m, the residual
//! let lin = Linearization::at_equilibrium(&QuarterCar, &p, &eq)?;
//! let modes = undamped_modes(&lin)?;
//! print!("{modes}"); // the frequency table
//! print!("{}", damped_modes(&lin)?); // the damped poles, ζ, f_d
//!
//! let [ms, mu, ks, kt] = ["m_s", "m_u", "k_s", "k_t"].map(|n| p.get(n).unwrap());
//! let b = ks * mu + (ks + kt) * ms;
//! let root = (b * b - 4.0 * ms * mu * ks * kt).sqrt();
//! let body_hz = ((b - root) / (2.0 * ms * mu)).sqrt() / std::f64::consts::TAU;
//! let wheel_hz = ((b + root) / (2.0 * ms * mu)).sqrt() / std::f64::consts::TAU;
//! let f = modes.frequencies_hz();
//! assert!((f[0] - body_hz).abs() < 1e-9 * body_hz, "{} Hz, not {body_hz}", f[0]);
//! assert!((f[1] - wheel_hz).abs() < 1e-9 * wheel_hz, "{} Hz, not {wheel_hz}", f[1]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

extern crate self as mbody;

pub use mbody_core as core;
pub use mbody_macros::model;

#[cfg(feature = "serve")]
pub mod cli;
#[cfg(feature = "report")]
pub mod report;
#[cfg(feature = "serve")]
pub mod serve;
#[cfg(feature = "report")]
pub mod study;
