//! The one integration-test binary (one link on 2 cores): physics against closed forms,
//! conservation laws and brute-force oracles, and the command line end to end.

mod bad_input;
mod blocks;
mod chute;
mod cli;
mod common;
mod conservation;
mod escape;
mod extruder;
mod figures;
mod fingerprint;
mod guide;
mod heat;
mod hertz;
mod impact;
mod moving_wall;
mod neighbours;
mod oblique;
mod pour;
mod probes;
mod readers;
mod screw;
mod sink;
mod tangential;
mod validate;
