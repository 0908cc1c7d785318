//! Measurements: closed-form references and signal analysis (no I/O).

pub mod plug_flow;
pub mod signal;
