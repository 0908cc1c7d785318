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

/// History of a touching pair, keyed by the ids of its two particles (`a` < `b`) and seen from
/// `a` (as if `a` were body i), so that it survives any re-ordering of the slots: a pair whose
/// body i is `b` in the list carries [`ContactHistory::seen_from_other_body`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedPair {
    pub a: ParticleId,
    pub b: ParticleId,
    pub history: ContactHistory,
}

/// A pair's history as listed (seen from body i, whose id is `id_i`) from its saved form (seen
/// from the lower id), or back: the same change both ways.
#[inline]
fn oriented(history: ContactHistory, id_i: ParticleId, id_j: ParticleId) -> ContactHistory {
    if id_i < id_j { history } else { history.seen_from_other_body() }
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
/// opposite), the opposite of the torque on j, and the heat flow into i (j receives the
/// opposite). Body j subtracts every field, so a zero output (a pair not touching) leaves its
/// sums exactly as they were, −0.0 included. Body i's share is summed while the pairs are
/// evaluated ([`PairContacts::block_sums`]), and so is body j's when j is in the same block as
/// i; only pairs across blocks keep their output.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairOutput {
    /// Force on i (N).
    pub force: DVec3,
    /// −τ_j, the opposite of the torque on j about its centre (N·m).
    pub minus_torque_j: DVec3,
    /// Heat flow into i (W).
    pub heat: f64,
}

/// What one particle receives from the pairs of its own block (see [`PairContacts::block_sums`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairSum {
    /// Force (N).
    pub force: DVec3,
    /// Torque about the centre (N·m).
    pub torque: DVec3,
    /// Heat flow in (W).
    pub heat: f64,
}

/// Particles per block of the pair evaluation (as body i): a fixed size, so the blocks, their
/// contact pools and every sum are the same whatever the thread count.
pub const PAIR_BLOCK: usize = 256;

/// The pairs of block `block` (slots `block·PAIR_BLOCK..` as body i) in a list whose pairs of
/// slot s are `first[s]..first[s + 1]`.
pub fn block_pairs(first: &[u32], block: usize) -> std::ops::Range<usize> {
    let n = first.len() - 1;
    first[block * PAIR_BLOCK] as usize..first[((block + 1) * PAIR_BLOCK).min(n)] as usize
}

/// Whether the pair of slots i and j has its bodies in different blocks of [`PAIR_BLOCK`]; such
/// a pair keeps body j's share in [`PairContacts::output`] for j's gather.
#[inline]
pub fn across_blocks(i: usize, j: usize) -> bool {
    i / PAIR_BLOCK != j / PAIR_BLOCK
}

/// Marks a candidate pair that does not touch (it has no history in its block's pool).
pub const NOT_TOUCHING: u32 = u32::MAX;

/// The histories of the touching pairs of one block of [`PAIR_BLOCK`] particles (as body i).
/// A contact that ends frees its entry, and the next contact to start in the block takes it,
/// so the pool holds about as many histories as the block has touching pairs (48 bytes each),
/// not one per candidate. Only the block's own sequential evaluation opens and closes entries,
/// so the layout is the same whatever the thread count.
#[derive(Clone, Debug, Default)]
pub struct ContactPool {
    histories: Vec<ContactHistory>,
    free: Vec<u32>,
}

impl ContactPool {
    /// Opens a contact with an empty history and returns its index.
    #[inline]
    pub fn open(&mut self) -> u32 {
        match self.free.pop() {
            Some(k) => {
                self.histories[k as usize] = ContactHistory::default();
                k
            }
            None => {
                self.histories.push(ContactHistory::default());
                (self.histories.len() - 1) as u32
            }
        }
    }

    /// Frees the entry of a contact that ended.
    #[inline]
    pub fn close(&mut self, k: u32) {
        self.free.push(k);
    }

    /// The history of contact `k` (an index returned by [`Self::open`] and not closed since).
    #[inline]
    pub fn get(&self, k: u32) -> &ContactHistory {
        &self.histories[k as usize]
    }

    #[inline]
    pub fn get_mut(&mut self, k: u32) -> &mut ContactHistory {
        &mut self.histories[k as usize]
    }

    /// Number of open contacts.
    pub fn live(&self) -> usize {
        self.histories.len() - self.free.len()
    }

    /// Empties the pool for a new list and opens, in pair order, a contact for each pair whose
    /// history was carried over (`carried`, one item per pair of the block), writing its index
    /// into `contact` (left [`NOT_TOUCHING`] for the others). Keeps an eighth more room, so
    /// that contacts starting before the next rebuild rarely grow the buffer.
    fn refill(&mut self, contact: &mut [u32], carried: impl Iterator<Item = Option<ContactHistory>>) {
        self.histories.clear();
        self.free.clear();
        for (c, history) in contact.iter_mut().zip(carried) {
            if let Some(history) = history {
                *c = self.histories.len() as u32;
                self.histories.push(history);
            }
        }
        release_spare(&mut self.histories);
        release_spare(&mut self.free);
        self.histories.reserve_exact(self.histories.len() / 8);
    }
}

/// Candidate pairs of the neighbour list with their contacts, sorted by body i (a half list:
/// i < j by slot), so the pairs of slot s as body i are the contiguous range
/// `first[s]..first[s + 1]`. Per candidate the list keeps 8 bytes (`j`, `contact`), and 60 more
/// for a pair across blocks (`output`, `j_refs`); histories are kept only for touching pairs, in
/// per-block [`ContactPool`]s.
#[derive(Clone, Debug, Default)]
pub struct PairContacts {
    pub j: Vec<u32>,
    pub first: Vec<u32>,
    /// Per pair, the index of its history in the pool of its block (block = slot i /
    /// [`PAIR_BLOCK`]), or [`NOT_TOUCHING`].
    pub contact: Vec<u32>,
    /// Per block of [`PAIR_BLOCK`] particles (as body i), the histories of its touching pairs.
    pub pools: Vec<ContactPool>,
    /// Per pair across blocks (body j in a later block than body i), in pair order, body j's
    /// share of the last evaluation; zero for a pair not touching. Those of block b are
    /// `output[across_first[b]..across_first[b + 1]]`.
    pub output: Vec<PairOutput>,
    /// Per block, the index in `output` of its first pair across blocks (one more entry: the
    /// total).
    pub across_first: Vec<u32>,
    /// Per particle slot, what it received at the last evaluation from the pairs of its own
    /// block: as body j of the pairs whose body i is in the block (in pair order), then as
    /// body i (in pair order).
    pub block_sums: Vec<PairSum>,
    /// Gather table of body j for the pairs across blocks: the indices into `output` of those
    /// in which slot s is body j are `j_refs[j_offsets[s]..j_offsets[s + 1]]`, in pair order.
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

    /// Whether pair `k` touched at the last evaluation.
    #[inline]
    pub fn touching(&self, k: usize) -> bool {
        self.contact[k] != NOT_TOUCHING
    }

    /// The history of pair `k`, whose body i is slot `i`, if it touched at the last evaluation.
    #[inline]
    fn history_with_i(&self, k: usize, i: usize) -> Option<&ContactHistory> {
        let c = self.contact[k];
        (c != NOT_TOUCHING).then(|| self.pools[i / PAIR_BLOCK].get(c))
    }

    /// The history of pair `k`, if it touched at the last evaluation.
    pub fn history_of(&self, k: usize) -> Option<&ContactHistory> {
        let i = self.first.partition_point(|&f| f as usize <= k) - 1;
        self.history_with_i(k, i)
    }

    /// Histories of the touching pairs, keyed by ids, seen from the lower id ([`SavedPair`]) and
    /// sorted by key.
    pub fn saved(&self, ids: &[ParticleId]) -> Vec<SavedPair> {
        let mut saved: Vec<SavedPair> = self
            .ends()
            .filter_map(|(k, i, j)| {
                let (x, y) = (ids[i], ids[j]);
                let history = oriented(*self.history_with_i(k, i)?, x, y);
                Some(SavedPair { a: x.min(y), b: x.max(y), history })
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
    /// search over all entries per candidate. A history is turned to be seen from the pair's
    /// body i ([`SavedPair`]). The found histories fill the blocks' pools in pair order.
    /// Buffers are reused from the previous list.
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
        let history_of = |&(i, j): &(u32, u32)| {
            let (x, y) = (ids[i as usize], ids[j as usize]);
            let (low, high) = if x < y { (i, y) } else { (j, x) };
            let (start, end) = ranges[low as usize];
            saved[start as usize..end as usize].iter().find(|s| s.b == high).map(|s| oriented(s.history, x, y))
        };
        // Each block looks up the histories of its own pairs; the pools are filled in pair
        // order, so the result is the same for any thread count.
        self.pools.resize_with(n.div_ceil(PAIR_BLOCK), ContactPool::default);
        self.contact.clear();
        self.contact.resize(pairs.len(), NOT_TOUCHING);
        let first = &self.first;
        let mut rest = &mut self.contact[..];
        let mut blocks = Vec::with_capacity(self.pools.len());
        for (b, pool) in self.pools.iter_mut().enumerate() {
            let range = block_pairs(first, b);
            let (contact, tail) = std::mem::take(&mut rest).split_at_mut(range.len());
            rest = tail;
            blocks.push((pool, contact, &pairs[range]));
        }
        blocks.into_par_iter().for_each(|(pool, contact, pairs)| pool.refill(contact, pairs.iter().map(history_of)));
        self.block_sums.clear();
        self.block_sums.resize(n, PairSum::default());
        // The pairs across blocks, numbered in pair order, and counted per block.
        let across = |&(i, j): &(u32, u32)| across_blocks(i as usize, j as usize);
        counting_offsets(
            &mut self.across_first,
            self.pools.len(),
            pairs.iter().filter(|p| across(p)).map(|p| p.0 / PAIR_BLOCK as u32),
        );
        self.output.clear();
        self.output.resize(self.across_first[self.pools.len()] as usize, PairOutput::default());
        // Counting sort of the pairs across blocks by body j, in pair order.
        counting_offsets(&mut self.j_offsets, n, pairs.iter().filter(|p| across(p)).map(|p| p.1));
        let mut fill = self.j_offsets[..n].to_vec();
        self.j_refs.resize(self.j_offsets[n] as usize, 0);
        for (c, &(_, j)) in pairs.iter().filter(|p| across(p)).enumerate() {
            self.j_refs[fill[j as usize] as usize] = c as u32;
            fill[j as usize] += 1;
        }
        release_spare(&mut self.j);
        release_spare(&mut self.contact);
        release_spare(&mut self.output);
        release_spare(&mut self.j_refs);
    }

    /// Number of pairs touching now.
    pub fn touching_count(&self) -> usize {
        self.pools.iter().map(ContactPool::live).sum()
    }

    /// Sum of the pair forces, torques and heat flows acting on particle slot `s`, in a fixed
    /// order: its pairs across blocks as body j in pair order (those not touching give zero),
    /// then its block's sum.
    #[inline]
    pub fn gather(&self, s: usize) -> (DVec3, DVec3, f64) {
        let mut f = DVec3::ZERO;
        let mut t = DVec3::ZERO;
        let mut q = 0.0;
        for &c in &self.j_refs[self.j_offsets[s] as usize..self.j_offsets[s + 1] as usize] {
            let out = &self.output[c as usize];
            f -= out.force;
            t -= out.minus_torque_j;
            q -= out.heat;
        }
        let own = &self.block_sums[s];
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
        // The buffers are refilled in place, so the old entries' memory is not held beside the
        // new ones.
        self.particle.clear();
        self.particle.extend(entries.iter().map(|e| e.0));
        self.wall.clear();
        self.wall.extend(entries.iter().map(|e| e.1));
        self.slots.clear();
        self.slots.par_extend(entries.par_iter().with_min_len(1024).map(|&(s, w)| {
            let (start, end) = ranges[s as usize];
            let mut slots = [FeatureSlot::default(); MAX_FEATURES];
            for (slot, c) in slots.iter_mut().zip(saved[start as usize..end as usize].iter().filter(|c| c.wall == w)) {
                *slot = FeatureSlot { feature: c.feature, history: c.history };
            }
            slots
        }));
        self.output.clear();
        self.output.resize(entries.len(), WallOutput::default());
        release_spare(&mut self.particle);
        release_spare(&mut self.wall);
        release_spare(&mut self.slots);
        release_spare(&mut self.output);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A history told apart by its value `x`, with a tangential vector that shows which body it
    /// is seen from.
    fn history(x: f64) -> ContactHistory {
        let mut h = ContactHistory { max_overlap: x, ..ContactHistory::default() };
        h.tangential.vector = DVec3::new(x, 1.0, 0.0);
        h
    }

    /// A chain of `n` slots whose ids run backwards (slot s has id n − 1 − s), listed as the
    /// pairs (s, s + 1) and (s, s + 2).
    fn chain(n: u32) -> (Vec<ParticleId>, Vec<(u32, u32)>) {
        let ids = (0..n).map(|s| ParticleId::from(n - 1 - s)).collect();
        let pairs = (0..n).flat_map(|s| [(s, s + 1), (s, s + 2)]).filter(|&(_, j)| j < n).collect();
        (ids, pairs)
    }

    /// Over several blocks, the carried histories land in the pools of their body i's block,
    /// each pair finds its own, seen from its body i, and saving gives back exactly what was
    /// carried.
    #[test]
    fn rebuild_carries_histories_into_the_blocks_pools_and_saves_them_back() {
        let n = 3 * PAIR_BLOCK as u32 + 17;
        let (ids, pairs) = chain(n);
        // Every third pair touches; its history holds the sum of its ids.
        let mut saved: Vec<SavedPair> = pairs
            .iter()
            .step_by(3)
            .map(|&(i, j)| {
                let (x, y) = (ids[i as usize], ids[j as usize]);
                SavedPair { a: x.min(y), b: x.max(y), history: history((x + y) as f64) }
            })
            .collect();
        saved.sort_by_key(|s| (s.a, s.b));
        let mut contacts = PairContacts::default();
        contacts.rebuild(&pairs, &ids, &IdOrder::of(&ids), &saved);
        assert_eq!(contacts.pools.len(), (n as usize).div_ceil(PAIR_BLOCK));
        assert_eq!(contacts.touching_count(), saved.len());
        // The ids run backwards, so every body i has the higher id: its history is turned.
        for (k, i, j) in contacts.ends() {
            let expected = (k % 3 == 0).then(|| history((ids[i] + ids[j]) as f64).seen_from_other_body());
            assert_eq!(contacts.history_of(k).copied(), expected, "pair {k} ({i}, {j})");
            assert_eq!(contacts.touching(k), k % 3 == 0);
        }
        for (b, pool) in contacts.pools.iter().enumerate() {
            let in_block = contacts.ends().filter(|&(k, i, _)| i / PAIR_BLOCK == b && k % 3 == 0).count();
            assert_eq!(pool.live(), in_block, "block {b}");
        }
        assert_eq!(contacts.saved(&ids), saved);
        // A second rebuild from the saved list (the slots reversed) keeps every history.
        let reversed: Vec<ParticleId> = ids.iter().rev().copied().collect();
        let flipped: Vec<(u32, u32)> = pairs.iter().map(|&(i, j)| (n - 1 - j, n - 1 - i)).collect();
        contacts.rebuild(&flipped, &reversed, &IdOrder::of(&reversed), &saved);
        for (k, i, j) in contacts.ends() {
            let carried = saved.iter().find(|s| (s.a, s.b) == (reversed[i], reversed[j])).map(|s| s.history);
            assert_eq!(contacts.history_of(k).copied(), carried, "pair {k}: body i has the lower id now");
        }
        assert_eq!(contacts.saved(&reversed), saved);
    }

    /// A freed entry is taken by the next contact that opens, reset; the pool does not grow.
    #[test]
    fn a_pool_reuses_freed_entries() {
        let mut pool = ContactPool::default();
        let (a, b) = (pool.open(), pool.open());
        *pool.get_mut(a) = history(1.0);
        *pool.get_mut(b) = history(2.0);
        pool.close(a);
        assert_eq!(pool.live(), 1);
        let c = pool.open();
        assert_eq!(c, a);
        assert_eq!(*pool.get(c), ContactHistory::default());
        assert_eq!(*pool.get(b), history(2.0));
        assert_eq!((pool.live(), pool.histories.len()), (2, 2));
    }

    /// Body j gathers exactly the outputs of its pairs across blocks, in pair order, then its
    /// block's sum; the pairs within a block are left to the block's sum. A rebuild leaves every
    /// output zero.
    #[test]
    fn gather_reads_body_js_pairs_across_blocks() {
        let n = 2 * PAIR_BLOCK as u32 + 5;
        let (ids, pairs) = chain(n);
        let mut contacts = PairContacts::default();
        contacts.rebuild(&pairs, &ids, &IdOrder::of(&ids), &[]);
        let across = |i: usize, j: usize| i / PAIR_BLOCK != j / PAIR_BLOCK;
        assert_eq!(contacts.j_refs.len(), contacts.ends().filter(|&(_, i, j)| across(i, j)).count());
        assert_eq!(contacts.j_refs.len(), 2 + 1 + 2 + 1, "(s, s + 1) and (s, s + 2) across two boundaries");
        assert_eq!(contacts.across_first, [0, 3, 6, 6]);
        assert!((0..n as usize).all(|s| contacts.gather(s) == (DVec3::ZERO, DVec3::ZERO, 0.0)));
        // Give every pair across blocks whose body j is odd a force (k, 0, 0) on body i, and
        // each slot a block sum of (0, s, 0).
        let across_pairs: Vec<(usize, usize, usize)> = contacts.ends().filter(|&(_, i, j)| across(i, j)).collect();
        for (c, &(k, _, j)) in across_pairs.iter().enumerate() {
            if j % 2 == 1 {
                contacts.output[c].force = DVec3::new(k as f64, 0.0, 0.0);
            }
        }
        for (s, sum) in contacts.block_sums.iter_mut().enumerate() {
            sum.force = DVec3::new(0.0, s as f64, 0.0);
        }
        for s in 0..n as usize {
            let expected: f64 = contacts
                .ends()
                .filter(|&(_, i, j)| j == s && j % 2 == 1 && across(i, j))
                .map(|(k, _, _)| -(k as f64))
                .sum();
            assert_eq!(contacts.gather(s).0, DVec3::new(expected, s as f64, 0.0), "slot {s}");
        }
    }
}
