//! # screwdem I/O
//!
//! Scenario files, output files and the run driver around the `screwdem` engine.

pub mod output;
pub mod run;
pub mod scenario;
