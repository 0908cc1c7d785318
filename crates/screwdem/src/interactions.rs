//! Contact bookkeeping: the candidate pairs and particle–wall entries of the current neighbour
//! list, their contact histories, and the per-particle gather tables.
//!
//! Histories are the saved state; everything indexed by particle slot is workspace, rebuilt with
//! the neighbour list. Across a rebuild (which may remove, insert or re-order particles) the
//! histories travel keyed by particle ids, so they survive any re-ordering.

use crate::contact::ContactHistory;
use crate::particles::ParticleId;
use crate::walls::MAX_FEATURES;
use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// History of a touching pair, keyed by the ids of its two particles (`a` < `b`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedPair {
    pub a: ParticleId,
    pub b: ParticleId,
    pub history: ContactHistory,
}

/// History of a touching particle–wall feature contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedWallContact {
    pub particle: ParticleId,
    pub wall: u16,
    pub feature: u32,
    pub history: ContactHistory,
}

/// Per-step output of one pair: force on i (on j it is the opposite) and both torques.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairOutput {
    pub force: DVec3,
    pub torque_i: DVec3,
    pub torque_j: DVec3,
    /// Heat flow into i (W); j receives the opposite.
    pub heat: f64,
}

/// Candidate pairs of the neighbour list with their histories.
#[derive(Clone, Debug, Default)]
pub struct PairContacts {
    pub i: Vec<u32>,
    pub j: Vec<u32>,
    pub history: Vec<ContactHistory>,
    /// Whether the pair touched at the last evaluation (its history is live).
    pub touching: Vec<bool>,
    pub output: Vec<PairOutput>,
    /// Gather table: the pairs of particle slot s are `refs[offsets[s]..offsets[s + 1]]`,
    /// each `2·pair + side` with side 0 when s is the pair's i, 1 when it is j.
    pub offsets: Vec<u32>,
    pub refs: Vec<u32>,
}

impl PairContacts {
    /// Histories of the touching pairs, keyed by ids and sorted by key.
    pub fn saved(&self, ids: &[ParticleId]) -> Vec<SavedPair> {
        let mut saved: Vec<SavedPair> = (0..self.i.len())
            .filter(|&k| self.touching[k])
            .map(|k| {
                let (x, y) = (ids[self.i[k] as usize], ids[self.j[k] as usize]);
                SavedPair { a: x.min(y), b: x.max(y), history: self.history[k] }
            })
            .collect();
        // Keys are unique, so the parallel sort gives the one order whatever the thread count.
        saved.par_sort_unstable_by_key(|s| (s.a, s.b));
        saved
    }

    /// Replaces the candidate list, carrying over the histories in `saved` (sorted by key).
    pub fn rebuild(&mut self, pairs: &[(u32, u32)], ids: &[ParticleId], saved: &[SavedPair]) {
        let n = ids.len();
        self.i = pairs.iter().map(|p| p.0).collect();
        self.j = pairs.iter().map(|p| p.1).collect();
        // Each candidate looks up its history independently; collecting in pair order keeps the
        // result the same for any thread count.
        (self.history, self.touching) = pairs
            .par_iter()
            .with_min_len(1024)
            .map(|&(i, j)| {
                let (x, y) = (ids[i as usize], ids[j as usize]);
                match saved.binary_search_by_key(&(x.min(y), x.max(y)), |s| (s.a, s.b)) {
                    Ok(k) => (saved[k].history, true),
                    Err(_) => (ContactHistory::default(), false),
                }
            })
            .unzip();
        self.output = vec![PairOutput::default(); pairs.len()];
        // Counting sort of pair ends by particle slot, in pair order.
        let mut counts = vec![0u32; n + 1];
        for &(i, j) in pairs {
            counts[i as usize + 1] += 1;
            counts[j as usize + 1] += 1;
        }
        for s in 0..n {
            counts[s + 1] += counts[s];
        }
        let mut fill = counts.clone();
        let mut refs = vec![0u32; 2 * pairs.len()];
        for (k, &(i, j)) in pairs.iter().enumerate() {
            refs[fill[i as usize] as usize] = 2 * k as u32;
            fill[i as usize] += 1;
            refs[fill[j as usize] as usize] = 2 * k as u32 + 1;
            fill[j as usize] += 1;
        }
        self.offsets = counts;
        self.refs = refs;
    }

    /// Number of pairs touching now.
    pub fn touching_count(&self) -> usize {
        self.touching.iter().filter(|&&t| t).count()
    }

    /// Sum of the pair forces, torques and heat flows acting on particle slot `s`, in a fixed
    /// order (touching pairs only).
    #[inline]
    pub fn gather(&self, s: usize) -> (DVec3, DVec3, f64) {
        let mut f = DVec3::ZERO;
        let mut t = DVec3::ZERO;
        let mut q = 0.0;
        for &r in &self.refs[self.offsets[s] as usize..self.offsets[s + 1] as usize] {
            let k = (r >> 1) as usize;
            if !self.touching[k] {
                continue;
            }
            let out = &self.output[k];
            if r & 1 == 0 {
                f += out.force;
                t += out.torque_i;
                q += out.heat;
            } else {
                f -= out.force;
                t += out.torque_j;
                q -= out.heat;
            }
        }
        (f, t, q)
    }
}

/// Marks an empty feature slot.
pub const NO_FEATURE: u32 = u32::MAX;

/// History of one wall feature a particle may touch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeatureSlot {
    pub feature: u32,
    pub history: ContactHistory,
}

impl Default for FeatureSlot {
    fn default() -> Self {
        Self { feature: NO_FEATURE, history: ContactHistory::default() }
    }
}

/// Per-step output of one particle–wall entry.
#[derive(Clone, Copy, Debug, Default)]
pub struct WallOutput {
    /// Force on the particle (N); the wall receives the opposite.
    pub force: DVec3,
    /// Torque on the particle about its centre (N·m).
    pub torque: DVec3,
    /// Torque on the wall about its rotation origin (world origin if static) (N·m).
    pub wall_torque: DVec3,
    /// Heat flow into the particle (W).
    pub heat: f64,
    /// Number of features touching.
    pub touching: u8,
}

/// Particle–wall entries of the neighbour list (walls within reach of each particle).
#[derive(Clone, Debug, Default)]
pub struct WallContacts {
    /// Particle slot of each entry; entries are grouped by slot in ascending order.
    pub particle: Vec<u32>,
    pub wall: Vec<u16>,
    pub slots: Vec<[FeatureSlot; MAX_FEATURES]>,
    pub output: Vec<WallOutput>,
    /// Entries of particle slot s are `offsets[s]..offsets[s + 1]`.
    pub offsets: Vec<u32>,
}

impl WallContacts {
    /// Histories of touching wall features, keyed by (particle id, wall, feature), sorted.
    pub fn saved(&self, ids: &[ParticleId]) -> Vec<SavedWallContact> {
        let mut saved = Vec::new();
        for (k, slots) in self.slots.iter().enumerate() {
            for slot in slots.iter().filter(|s| s.feature != NO_FEATURE) {
                saved.push(SavedWallContact {
                    particle: ids[self.particle[k] as usize],
                    wall: self.wall[k],
                    feature: slot.feature,
                    history: slot.history,
                });
            }
        }
        saved.par_sort_unstable_by_key(|s| (s.particle, s.wall, s.feature));
        saved
    }

    /// Replaces the entries (grouped by particle slot), carrying over `saved` histories.
    pub fn rebuild(&mut self, entries: &[(u32, u16)], ids: &[ParticleId], saved: &[SavedWallContact]) {
        let n = ids.len();
        self.particle = entries.iter().map(|e| e.0).collect();
        self.wall = entries.iter().map(|e| e.1).collect();
        self.slots = entries
            .par_iter()
            .with_min_len(1024)
            .map(|&(s, w)| {
                let id = ids[s as usize];
                let first = saved.partition_point(|c| (c.particle, c.wall) < (id, w));
                let mut slots = [FeatureSlot::default(); MAX_FEATURES];
                for (slot, c) in
                    slots.iter_mut().zip(saved[first..].iter().take_while(|c| c.particle == id && c.wall == w))
                {
                    *slot = FeatureSlot { feature: c.feature, history: c.history };
                }
                slots
            })
            .collect();
        self.output = vec![WallOutput::default(); entries.len()];
        let mut offsets = vec![0u32; n + 1];
        for &(s, _) in entries {
            offsets[s as usize + 1] += 1;
        }
        for s in 0..n {
            offsets[s + 1] += offsets[s];
        }
        self.offsets = offsets;
    }

    /// Sum of wall forces, torques and heat flows on particle slot `s`.
    #[inline]
    pub fn gather(&self, s: usize) -> (DVec3, DVec3, f64) {
        let range = self.offsets[s] as usize..self.offsets[s + 1] as usize;
        self.output[range]
            .iter()
            .fold((DVec3::ZERO, DVec3::ZERO, 0.0), |(f, t, q), o| (f + o.force, t + o.torque, q + o.heat))
    }

    /// Number of touching particle–wall feature contacts.
    pub fn touching_count(&self) -> usize {
        self.output.iter().map(|o| o.touching as usize).sum()
    }
}
