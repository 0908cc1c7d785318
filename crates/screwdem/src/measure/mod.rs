//! Measurements: closed-form references, probe arithmetic and signal analysis (no I/O).

pub mod channel;
pub mod moments;
pub mod plug_flow;
pub mod pressure;
pub mod rtd;
pub mod signal;
