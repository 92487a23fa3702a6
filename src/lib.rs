//! mbody: planar multibody models for vehicle and machine dynamics.
//!
//! A model is written in the mbody model language (see the README) and compiled at build time by
//! [`model!`]; the analyses of [`core`] answer equilibrium, stability, vibration and response
//! questions about it. [`report`] draws, plots and tabulates the results of any model, and
//! [`study`] runs a whole ride-dynamics study and writes its report; [`serve`] gives any model a
//! local web page to explore it.
#![warn(missing_docs)]

extern crate self as mbody;

pub use mbody_core as core;
pub use mbody_macros::model;

pub mod report;
pub mod serve;
pub mod study;
