//! Per-stage wall-clock timers of the time step.

use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The named stages of one time step, in execution order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Neighbours,
    PairForces,
    WallForces,
    Integrate,
    Bookkeeping,
}

/// Accumulated time per stage (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimers {
    pub neighbours: f64,
    pub pair_forces: f64,
    pub wall_forces: f64,
    pub integrate: f64,
    pub bookkeeping: f64,
    /// Number of neighbour-list rebuilds.
    pub rebuilds: u64,
    /// Of those, the rebuilds at which some particles got the wider skin of the fast ones
    /// ([`crate::simulation::FAST_SKIN_FACTOR`]).
    pub fast_skin_rebuilds: u64,
}

impl StageTimers {
    /// Adds the time since `since` to `stage` and returns now.
    pub fn lap(&mut self, stage: Stage, since: Instant) -> Instant {
        let now = Instant::now();
        let dt = now.duration_since(since).as_secs_f64();
        *match stage {
            Stage::Neighbours => &mut self.neighbours,
            Stage::PairForces => &mut self.pair_forces,
            Stage::WallForces => &mut self.wall_forces,
            Stage::Integrate => &mut self.integrate,
            Stage::Bookkeeping => &mut self.bookkeeping,
        } += dt;
        now
    }
}
