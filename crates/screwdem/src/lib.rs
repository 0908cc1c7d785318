//! # screwdem engine
//!
//! A discrete element method (DEM) engine for spheres, analytic walls and periodic boxes, built
//! for the solids conveying zone of single-screw extruders. This crate does no I/O: scenario
//! files, outputs and the command line live in `screwdem-io` and `screwdem-cli`.
//!
//! SI units throughout (m, kg, s, N, K). Particles are stored as a structure of arrays with
//! stable ids ([`particles`]); contact laws are composed per material pair ([`contact`]); walls
//! are analytic surfaces in their own (possibly rotating) frame ([`walls`]); neighbours come from
//! a cell list with a Verlet skin ([`neighbor`]); [`simulation`] runs the leapfrog time step.

// Validation writes `!(x > 0.0)` on purpose: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod contact;
pub mod domain;
pub mod feeder;
pub mod forces;
pub mod insert;
pub mod interactions;
pub mod measure;
pub mod neighbor;
pub mod particles;
pub mod region;
pub mod simulation;
pub mod timers;
pub mod walls;

pub use glam::DVec3;
pub use simulation::{Settings, Simulation, Sink};
