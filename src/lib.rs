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
