//! # screwdem I/O
//!
//! Scenario files, output files and the run driver around the `screwdem` engine.

// Validation writes `!(x > 0.0)` on purpose: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod chart;
pub mod checkpoint;
pub mod figures;
pub mod geometry;
pub mod manifest;
pub mod memory;
pub mod output;
pub mod probes;
pub mod render;
pub mod report;
pub mod run;
pub mod scenario;
#[cfg(test)]
mod test_support;
