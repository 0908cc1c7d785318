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

/// Per-step output of one pair, kept for body j's gather: the force on i (on j it is the
/// opposite), the torque on j, and the heat flow into i (j receives the opposite). Body i's
/// share is summed while the pairs are evaluated ([`PairContacts::i_sums`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairOutput {
    /// Force on i (N).
    pub force: DVec3,
    /// Torque on j about its centre (N·m).
    pub torque_j: DVec3,
    /// Heat flow into i (W).
    pub heat: f64,
}

/// What one particle receives from the pairs in which it is body i, summed in pair order.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairSum {
    /// Force (N).
    pub force: DVec3,
    /// Torque about the centre (N·m).
    pub torque: DVec3,
    /// Heat flow in (W).
    pub heat: f64,
}

/// Candidate pairs of the neighbour list with their histories, sorted by body i (a half
/// list: i < j by slot), so the pairs of slot s as body i are the contiguous range
/// `first[s]..first[s + 1]`.
#[derive(Clone, Debug, Default)]
pub struct PairContacts {
    pub j: Vec<u32>,
    pub first: Vec<u32>,
    pub history: Vec<ContactHistory>,
    /// Whether the pair touched at the last evaluation (its history is live).
    pub touching: Vec<bool>,
    /// Per pair, body j's share of the last evaluation (slots of pairs that do not touch hold
    /// stale values and are never read).
    pub output: Vec<PairOutput>,
    /// Per particle slot, its share as body i of the last evaluation.
    pub i_sums: Vec<PairSum>,
    /// Gather table of body j: the pairs in which slot s is body j are
    /// `j_refs[j_offsets[s]..j_offsets[s + 1]]`, in pair order.
    pub j_offsets: Vec<u32>,
    pub j_refs: Vec<u32>,
}

impl PairContacts {
    /// The candidate pairs as (pair index, slot i, slot j), in pair order.
    pub fn ends(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.first
            .windows(2)
            .enumerate()
            .flat_map(move |(i, w)| (w[0] as usize..w[1] as usize).map(move |k| (k, i, self.j[k] as usize)))
    }

    /// Histories of the touching pairs, keyed by ids and sorted by key.
    pub fn saved(&self, ids: &[ParticleId]) -> Vec<SavedPair> {
        let mut saved: Vec<SavedPair> = self
            .ends()
            .filter(|&(k, _, _)| self.touching[k])
            .map(|(k, i, j)| {
                let (x, y) = (ids[i], ids[j]);
                SavedPair { a: x.min(y), b: x.max(y), history: self.history[k] }
            })
            .collect();
        // Keys are unique, so the parallel sort gives the one order whatever the thread count.
        saved.par_sort_unstable_by_key(|s| (s.a, s.b));
        saved
    }

    /// Replaces the candidate list, carrying over the histories in `saved` (sorted by key).
    /// `pairs` are (slot i, slot j) with i < j; they are put in order of i if they are not.
    ///
    /// Each candidate finds its history among the saved entries of its lower id: the slots in id
    /// order (`order`, [`IdOrder::of`]`(ids)`) are walked alongside `saved`, giving each slot the range of entries
    /// whose lower id is its own (a few entries, scanned for the other id), instead of a binary
    /// search over all entries per candidate. Buffers are reused from the previous list.
    pub fn rebuild(&mut self, pairs: &[(u32, u32)], ids: &[ParticleId], order: &IdOrder, saved: &[SavedPair]) {
        if !pairs.is_sorted_by_key(|p| p.0) {
            let mut sorted = pairs.to_vec();
            sorted.sort_by_key(|p| p.0);
            return self.rebuild(&sorted, ids, order, saved);
        }
        let n = ids.len();
        let ranges = saved_ranges(ids, order, saved, |s| s.a);
        self.j.clear();
        self.j.extend(pairs.iter().map(|p| p.1));
        counting_offsets(&mut self.first, n, pairs.iter().map(|p| p.0));
        // Each candidate looks up its history independently; collecting in pair order keeps the
        // result the same for any thread count.
        pairs
            .par_iter()
            .with_min_len(1024)
            .map(|&(i, j)| {
                let (x, y) = (ids[i as usize], ids[j as usize]);
                let (low, high) = if x < y { (i, y) } else { (j, x) };
                let (start, end) = ranges[low as usize];
                match saved[start as usize..end as usize].iter().find(|s| s.b == high) {
                    Some(s) => (s.history, true),
                    None => (ContactHistory::default(), false),
                }
            })
            .unzip_into_vecs(&mut self.history, &mut self.touching);
        self.output.resize(pairs.len(), PairOutput::default());
        self.i_sums.clear();
        self.i_sums.resize(n, PairSum::default());
        // Counting sort of the pairs by body j, in pair order.
        counting_offsets(&mut self.j_offsets, n, pairs.iter().map(|p| p.1));
        let mut fill = self.j_offsets[..n].to_vec();
        self.j_refs.resize(pairs.len(), 0);
        for (k, &(_, j)) in pairs.iter().enumerate() {
            self.j_refs[fill[j as usize] as usize] = k as u32;
            fill[j as usize] += 1;
        }
        release_spare(&mut self.j);
        release_spare(&mut self.history);
        release_spare(&mut self.touching);
        release_spare(&mut self.output);
        release_spare(&mut self.j_refs);
    }

    /// Number of pairs touching now.
    pub fn touching_count(&self) -> usize {
        self.touching.iter().filter(|&&t| t).count()
    }

    /// Sum of the pair forces, torques and heat flows acting on particle slot `s`, in a fixed
    /// order: its pairs as body j in pair order (touching pairs only), then its sum as body i.
    #[inline]
    pub fn gather(&self, s: usize) -> (DVec3, DVec3, f64) {
        let mut f = DVec3::ZERO;
        let mut t = DVec3::ZERO;
        let mut q = 0.0;
        for &k in &self.j_refs[self.j_offsets[s] as usize..self.j_offsets[s + 1] as usize] {
            let k = k as usize;
            if !self.touching[k] {
                continue;
            }
            let out = &self.output[k];
            f -= out.force;
            t += out.torque_j;
            q -= out.heat;
        }
        let own = &self.i_sums[s];
        (f + own.force, t + own.torque, q + own.heat)
    }
}

/// Gives back a reused buffer's spare capacity once it is a third or more unused, so that a
/// list that was once much longer (a denser start, a fuller machine) does not keep its memory.
fn release_spare<T>(v: &mut Vec<T>) {
    if v.capacity() > v.len() + v.len() / 2 {
        v.shrink_to_fit();
    }
}

/// The offsets of a counting sort of `keys` (each below `n`) into `offsets`: key s's items are
/// `offsets[s]..offsets[s + 1]`.
fn counting_offsets(offsets: &mut Vec<u32>, n: usize, keys: impl Iterator<Item = u32>) {
    offsets.clear();
    offsets.resize(n + 1, 0);
    for k in keys {
        offsets[k as usize + 1] += 1;
    }
    for s in 0..n {
        offsets[s + 1] += offsets[s];
    }
}

/// The particle slots in order of their ids, computed once per neighbour rebuild and shared by
/// the pair and wall-entry carry-overs.
pub struct IdOrder(Vec<u32>);

impl IdOrder {
    /// The slots of `ids` sorted by id.
    pub fn of(ids: &[ParticleId]) -> Self {
        let mut by_id: Vec<u32> = (0..ids.len() as u32).collect();
        // Ids are unique, so the parallel sort gives the one order whatever the thread count.
        by_id.par_sort_unstable_by_key(|&s| ids[s as usize]);
        Self(by_id)
    }
}

/// For each particle slot, the range `start..end` of the entries of `saved` (sorted by `key`)
/// whose key is the slot's id: the slots in id order, walked alongside `saved`.
fn saved_ranges<T>(
    ids: &[ParticleId],
    order: &IdOrder,
    saved: &[T],
    key: impl Fn(&T) -> ParticleId,
) -> Vec<(u32, u32)> {
    let mut ranges = vec![(0u32, 0u32); ids.len()];
    let mut k = 0;
    for &s in &order.0 {
        let id = ids[s as usize];
        while k < saved.len() && key(&saved[k]) < id {
            k += 1;
        }
        let start = k;
        while k < saved.len() && key(&saved[k]) == id {
            k += 1;
        }
        ranges[s as usize] = (start as u32, k as u32);
    }
    ranges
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
    /// Heat flow into the particle (W).
    pub heat: f64,
    /// Sum of the normal force magnitudes N of the features touching (N).
    pub normal_force: f64,
    /// Sum of the tangential (friction) forces F_t on the particle of the features touching
    /// (N): with `normal_force`, the friction mobilised at the wall, and its direction.
    pub friction: DVec3,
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
    pub fn rebuild(&mut self, entries: &[(u32, u16)], ids: &[ParticleId], order: &IdOrder, saved: &[SavedWallContact]) {
        let n = ids.len();
        let ranges = saved_ranges(ids, order, saved, |c| c.particle);
        self.particle = entries.iter().map(|e| e.0).collect();
        self.wall = entries.iter().map(|e| e.1).collect();
        self.slots = entries
            .par_iter()
            .with_min_len(1024)
            .map(|&(s, w)| {
                let (start, end) = ranges[s as usize];
                let mut slots = [FeatureSlot::default(); MAX_FEATURES];
                for (slot, c) in
                    slots.iter_mut().zip(saved[start as usize..end as usize].iter().filter(|c| c.wall == w))
                {
                    *slot = FeatureSlot { feature: c.feature, history: c.history };
                }
                slots
            })
            .collect();
        self.output = vec![WallOutput::default(); entries.len()];
        counting_offsets(&mut self.offsets, n, entries.iter().map(|e| e.0));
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
