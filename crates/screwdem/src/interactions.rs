//! Contact bookkeeping: the candidate pairs and particle–wall entries of the current neighbour
//! list, their contact histories, the pairs' blocks and per-particle sums, and the wall
//! entries' gather table.
//!
//! Histories are the saved state; everything indexed by particle slot is workspace, rebuilt with
//! the neighbour list. A checkpoint holds the histories keyed by particle ids, so they survive
//! any re-ordering; a rebuild in a running simulation (which may remove, insert or re-order
//! particles) carries them over from the list it replaces through each particle's slot in that
//! list, which gives the same lists and histories as going through the ids.

use crate::contact::ContactHistory;
use crate::domain::{Domain, NearestImage, NoImages};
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

/// What one particle receives from the pairs at one evaluation (see [`PairContacts::sums`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairSum {
    /// Force (N).
    pub force: DVec3,
    /// Torque about the centre (N·m).
    pub torque: DVec3,
    /// Heat flow in (W).
    pub heat: f64,
}

/// Fewest particles per block of the pair evaluation (as body i) when the pairs reach no
/// farther around the ring of slots; a block is longer when they do ([`PairContacts`]). Blocks
/// depend only on the pair list, so the blocks, their contact pools and every sum are the same
/// whatever the thread count.
pub const MIN_PAIR_BLOCK: usize = 256;

/// The body i (owner) and body j (partner) of the pair of slots `a` and `b` among `n`: the
/// slot from which the other lies fewer slots ahead around the ring of slots (the lower slot on
/// a tie). A pair across a periodic face whose slots sit at the two ends of the list is owned
/// by the higher slot, its partner a few slots past the ring's end.
#[inline]
fn owner_and_partner(a: u32, b: u32, n: u32) -> (u32, u32) {
    let (low, high) = if a < b { (a, b) } else { (b, a) };
    if high - low <= n - (high - low) { (low, high) } else { (high, low) }
}

/// Slots from `owner` forward around the ring of `n` slots to `partner`.
#[inline]
fn ring_distance(owner: u32, partner: u32, n: u32) -> u32 {
    if partner >= owner { partner - owner } else { partner + n - owner }
}

/// The block starts for `n` slots whose pairs reach at most `reach` slots ahead: blocks of at
/// least `max(reach, MIN_PAIR_BLOCK)` slots each, of near-equal lengths, as many as fit rounded
/// down to a multiple of four once four fit (one at least). `starts` gets one entry per block and
/// one more (`n`).
///
/// Why a multiple of four: the blocks run in two phases of half the blocks each
/// ([`pair_phases`]), so every phase then splits evenly over two or four threads, and no block
/// is left to a third phase of its own, run on one thread while the others wait (with 13
/// blocks, two threads took 3 + 3 + 1 block-times where 12 longer blocks take 6 × 13/12).
/// The count depends on the pair list only, never on the thread count.
fn block_starts(starts: &mut Vec<u32>, n: usize, reach: usize) {
    let fit = (n / reach.max(MIN_PAIR_BLOCK)).max(1);
    let count = if fit >= 4 { fit - fit % 4 } else { fit };
    starts.clear();
    starts.extend((0..=count).map(|b| (b as u64 * n as u64 / count as u64) as u32));
}

/// Each block's slots (as body i), with its pairs' piece of a per-pair slice (`contacts`: the
/// list's contacts or partners; pairs of slot s are `first[s]..first[s + 1]`; the blocks start
/// at `block_start`, one entry more).
pub fn block_pieces<'a>(
    block_start: &'a [u32],
    first: &'a [u32],
    mut contacts: &'a mut [u32],
) -> impl Iterator<Item = (std::ops::Range<usize>, &'a mut [u32])> + 'a {
    block_start.windows(2).map(move |w| {
        let slots = w[0] as usize..w[1] as usize;
        let (piece, rest) =
            std::mem::take(&mut contacts).split_at_mut((first[slots.end] - first[slots.start]) as usize);
        contacts = rest;
        (slots, piece)
    })
}

/// The phases of the pair evaluation over `count` blocks: the blocks of one phase run in
/// parallel, and each writes only into itself and the next block around the ring, so no two
/// blocks of a phase write into the same block. Even blocks, then odd ones; with an odd count
/// (three or more) the last block, whose next is block 0, gets a third phase of its own.
pub fn pair_phases(count: usize) -> Vec<Vec<usize>> {
    if count == 1 {
        return vec![vec![0]];
    }
    let last_alone = !count.is_multiple_of(2);
    let mut phases: Vec<Vec<usize>> = vec![
        (0..count).step_by(2).filter(|&b| !(last_alone && b == count - 1)).collect(),
        (1..count).step_by(2).collect(),
    ];
    if last_alone {
        phases.push(vec![count - 1]);
    }
    phases
}

/// Marks a candidate pair that does not touch (it has no history in its block's pool).
pub const NOT_TOUCHING: u32 = u32::MAX;

/// Marks a particle that the list being replaced did not hold (inserted since it was built), in
/// the slots given to [`PairContacts::rebuild_from_previous`] and
/// [`WallContacts::rebuild_from_previous`].
pub const NOT_LISTED: u32 = u32::MAX;

/// The histories of the touching pairs of one block of particles (as body i).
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

    /// Empties the pool for a new list and opens, in pair order, a contact for each pair of the
    /// block's `slots` (as body i; slot i's pairs are `first[i]..first[i + 1]` of `j`, this
    /// block's starting at `contact[0]`) whose history `history_of(i, j)` was carried over,
    /// writing its index into `contact` (left [`NOT_TOUCHING`] for the others). Keeps an eighth
    /// more room, so that contacts starting before the next rebuild rarely grow the buffer.
    fn refill(
        &mut self,
        slots: std::ops::Range<usize>,
        first: &[u32],
        j: &[u32],
        contact: &mut [u32],
        history_of: &impl Fn(usize, usize) -> Option<ContactHistory>,
    ) {
        self.histories.clear();
        self.free.clear();
        let k0 = first[slots.start] as usize;
        for i in slots {
            for k in first[i] as usize..first[i + 1] as usize {
                if let Some(history) = history_of(i, j[k] as usize) {
                    contact[k - k0] = self.histories.len() as u32;
                    self.histories.push(history);
                }
            }
        }
        release_spare(&mut self.histories);
        release_spare(&mut self.free);
        self.histories.reserve_exact(self.histories.len() / 8);
    }
}

/// Candidate pairs of the neighbour list with their contacts, sorted by body i, so the pairs of
/// slot s as body i are the contiguous range `first[s]..first[s + 1]`. Each pair is listed once
/// (a half list), owned by the slot from which the other lies fewer slots ahead around the ring
/// of slots (`owner_and_partner`): body j is body i's slot plus at most `reach` slots, modulo
/// the particle count.
///
/// The slots are cut into blocks at least `reach` (and [`MIN_PAIR_BLOCK`]) long, so each pair's
/// body j lies in body i's block or the next one around the ring. The pair kernel evaluates the
/// blocks in phases ([`pair_phases`]), the blocks of a phase in parallel, each writing both
/// bodies' shares straight into `sums` of its own block and the next: no two blocks of a phase
/// write into one block, and every particle's sum is added up in one fixed order (by phase,
/// then pair order) whatever the thread count. Per candidate the list keeps 8 bytes (`j`,
/// `contact`); histories are kept only for touching pairs, in per-block [`ContactPool`]s.
#[derive(Clone, Debug, Default)]
pub struct PairContacts {
    pub j: Vec<u32>,
    pub first: Vec<u32>,
    /// Per pair, the index of its history in the pool of body i's block, or [`NOT_TOUCHING`].
    pub contact: Vec<u32>,
    /// Block b is slots `block_start[b]..block_start[b + 1]` (one more entry: the particle
    /// count).
    pub block_start: Vec<u32>,
    /// Per block (as body i), the histories of its touching pairs.
    pub pools: Vec<ContactPool>,
    /// Per particle slot, what it received from all its pairs at the last evaluation.
    pub sums: Vec<PairSum>,
    /// Per particle slot as body i, in a periodic domain, whether one of its candidates may
    /// meet another image than its separation as it is before the next rebuild
    /// ([`Self::mark_wrapping`]); empty when not known, and then every candidate is reduced to
    /// its nearest image.
    pub wraps: Vec<bool>,
}

impl PairContacts {
    /// The candidate pairs as (pair index, slot i, slot j), in pair order.
    pub fn ends(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.first
            .windows(2)
            .enumerate()
            .flat_map(move |(i, w)| (w[0] as usize..w[1] as usize).map(move |k| (k, i, self.j[k] as usize)))
    }

    /// Number of blocks of the pair evaluation.
    pub fn block_count(&self) -> usize {
        self.pools.len()
    }

    /// The block that holds slot `s`.
    pub fn block_of(&self, s: usize) -> usize {
        self.block_start.partition_point(|&start| start as usize <= s) - 1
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
        (c != NOT_TOUCHING).then(|| self.pools[self.block_of(i)].get(c))
    }

    /// The history of pair `k`, if it touched at the last evaluation.
    pub fn history_of(&self, k: usize) -> Option<&ContactHistory> {
        let i = self.first.partition_point(|&f| f as usize <= k) - 1;
        self.history_with_i(k, i)
    }

    /// Histories of the touching pairs, keyed by ids, seen from the lower id ([`SavedPair`]) and
    /// sorted by key.
    pub fn saved(&self, ids: &[ParticleId]) -> Vec<SavedPair> {
        // Block by block in parallel, each from its own pool.
        let per_block: Vec<Vec<SavedPair>> = (0..self.pools.len())
            .into_par_iter()
            .map(|b| {
                let pool = &self.pools[b];
                let mut out = Vec::with_capacity(pool.live());
                for i in self.block_start[b] as usize..self.block_start[b + 1] as usize {
                    for k in self.first[i] as usize..self.first[i + 1] as usize {
                        let c = self.contact[k];
                        if c == NOT_TOUCHING {
                            continue;
                        }
                        let (x, y) = (ids[i], ids[self.j[k] as usize]);
                        out.push(SavedPair { a: x.min(y), b: x.max(y), history: oriented(*pool.get(c), x, y) });
                    }
                }
                out
            })
            .collect();
        let mut saved = per_block.concat();
        // Keys are unique, so the parallel sort gives the one order whatever the thread count.
        saved.par_sort_unstable_by_key(|s| (s.a, s.b));
        saved
    }

    /// Replaces the candidate list, carrying over the histories in `saved` (sorted by key).
    /// `pairs` are distinct pairs of distinct slots, in any order and either way round; each is
    /// listed from its owner (`owner_and_partner`), the pairs of one owner in the order of
    /// `pairs`, and the blocks are cut to the farthest reach.
    ///
    /// Each candidate finds its history among the saved entries of its lower id: the slots in id
    /// order (`order`, [`IdOrder::of`]`(ids)`) are walked alongside `saved`, giving each slot the range of entries
    /// whose lower id is its own (a few entries, scanned for the other id), instead of a binary
    /// search over all entries per candidate. A history is turned to be seen from the pair's
    /// body i ([`SavedPair`]). The found histories fill the blocks' pools in pair order.
    /// Buffers are reused from the previous list.
    pub fn rebuild(&mut self, pairs: &[(u32, u32)], ids: &[ParticleId], order: &IdOrder, saved: &[SavedPair]) {
        let ranges = saved_ranges(ids, order, saved, |s| s.a);
        let history_of = |i: usize, j: usize| {
            let (x, y) = (ids[i], ids[j]);
            let (low, high) = if x < y { (i, y) } else { (j, x) };
            let (start, end) = ranges[low];
            saved[start as usize..end as usize].iter().find(|s| s.b == high).map(|s| oriented(s.history, x, y))
        };
        self.replace(pairs, ids.len(), history_of);
    }

    /// Replaces the candidate list as [`Self::rebuild`] does, carrying the histories over from
    /// the list it replaces: `previous[s]` is the slot that particle s had in that list
    /// ([`NOT_LISTED`] for one inserted since). A pair of two listed particles takes the history
    /// it had there, from whichever of the two owned it, turned to be seen from its new body i.
    /// The same lists and histories as [`Self::saved`] followed by [`Self::rebuild`], without
    /// the saved list, its sort and the slots' id order. Only the touching pairs are copied out
    /// of the old list ([`TouchingPairs`]); its buffers are refilled in place.
    pub fn rebuild_from_previous(&mut self, pairs: &[(u32, u32)], previous: &[u32]) {
        let old = self.touching_by_owner();
        self.replace(pairs, previous.len(), |i, j| match (previous[i], previous[j]) {
            (NOT_LISTED, _) | (_, NOT_LISTED) => None,
            (a, b) => old.history(a, b),
        });
    }

    /// The touching pairs of this list by the slot that owns them, with their histories (seen
    /// from the owner), in pair order. Block by block in parallel: a count per slot, its prefix
    /// sum, then each block copies its pairs into its own range. The pools stay in the list, to
    /// be refilled in place.
    fn touching_by_owner(&self) -> TouchingPairs {
        let n = self.first.len().saturating_sub(1);
        let (first, j, contact) = (&self.first, &self.j, &self.contact);
        let touching_of =
            |i: usize| contact[first[i] as usize..first[i + 1] as usize].iter().filter(|&&c| c != NOT_TOUCHING);
        let mut offsets = vec![0u32; n + 1];
        offsets[1..]
            .par_iter_mut()
            .with_min_len(1024)
            .enumerate()
            .for_each(|(i, o)| *o = touching_of(i).count() as u32);
        running_sum(&mut offsets);
        let total = offsets[n] as usize;
        let (mut partner, mut history) = (vec![0u32; total], vec![ContactHistory::default(); total]);
        // Each block's piece: the entries of its slots, which are contiguous.
        let mut pieces = Vec::with_capacity(self.pools.len());
        let (mut partner_rest, mut history_rest) = (&mut partner[..], &mut history[..]);
        for (pool, w) in self.pools.iter().zip(self.block_start.windows(2)) {
            let len = (offsets[w[1] as usize] - offsets[w[0] as usize]) as usize;
            let (p, p_rest) = std::mem::take(&mut partner_rest).split_at_mut(len);
            let (h, h_rest) = std::mem::take(&mut history_rest).split_at_mut(len);
            (partner_rest, history_rest) = (p_rest, h_rest);
            pieces.push((pool, w[0] as usize..w[1] as usize, p, h));
        }
        pieces.into_par_iter().for_each(|(pool, slots, partner, history)| {
            let mut at = 0;
            for i in slots {
                for k in first[i] as usize..first[i + 1] as usize {
                    if contact[k] != NOT_TOUCHING {
                        partner[at] = j[k];
                        history[at] = *pool.get(contact[k]);
                        at += 1;
                    }
                }
            }
        });
        TouchingPairs { offsets, partner, history }
    }

    /// Lists `pairs` (distinct pairs of distinct slots among `n`, see [`Self::rebuild`]), each
    /// pair (i, j) with the history `history_of(i, j)` seen from its body i.
    fn replace(
        &mut self,
        pairs: &[(u32, u32)],
        n: usize,
        history_of: impl Fn(usize, usize) -> Option<ContactHistory> + Sync,
    ) {
        let ring = n as u32;
        // Counting sort of the pairs by owner, in the order given.
        counting_offsets(&mut self.first, n, pairs.iter().map(|&(a, b)| owner_and_partner(a, b, ring).0));
        self.j.clear();
        self.j.resize(pairs.len(), 0);
        let mut fill = self.first[..n].to_vec();
        let mut reach = 0;
        for &(a, b) in pairs {
            let (owner, partner) = owner_and_partner(a, b, ring);
            self.j[fill[owner as usize] as usize] = partner;
            fill[owner as usize] += 1;
            reach = reach.max(ring_distance(owner, partner, ring));
        }
        drop(fill);
        block_starts(&mut self.block_start, n, reach as usize);
        // Each block looks up the histories of its own pairs; the pools are filled in pair
        // order, so the result is the same for any thread count.
        let count = self.block_start.len() - 1;
        self.pools.resize_with(count, ContactPool::default);
        self.contact.clear();
        self.contact.resize(pairs.len(), NOT_TOUCHING);
        let (first, j, history_of) = (&self.first, &self.j, &history_of);
        let blocks: Vec<_> =
            self.pools.iter_mut().zip(block_pieces(&self.block_start, first, &mut self.contact)).collect();
        blocks.into_par_iter().for_each(|(pool, (slots, contact))| pool.refill(slots, first, j, contact, history_of));
        self.sums.clear();
        self.sums.resize(n, PairSum::default());
        release_spare(&mut self.j);
        release_spare(&mut self.contact);
    }

    /// Moves the candidates that touch at the centres `positions` (radii `radii`, nearest images
    /// in `domain`) ahead of the others in each slot with two or more of them (and at most 64
    /// candidates), both groups keeping their order; the histories stay where they are in the
    /// pools.
    ///
    /// Whether a candidate touches is the pair kernel's branch from one candidate to the next:
    /// in a packed bed about half touch, in no order a branch predictor can follow, and each
    /// misprediction throws away the work begun on the pairs after it. Contacts last many
    /// steps, so with the pairs that touched when the list was built first, that branch mostly
    /// changes its outcome once per slot. A slot with a single touching candidate keeps its
    /// pairs in the order of their partners' slots: that candidate breaks the run of the common
    /// outcome once wherever it stands, and moving it too made the dilute chute's pair stage up
    /// to 6 % slower (docs/performance.md, round 30). The rebuild passes the test at the centres
    /// the list was built from, which a restored run rebuilds its list from too: the order, and
    /// so every sum, is the same after a restart.
    pub fn order_touching_first(&mut self, positions: &[DVec3], radii: &[f64], domain: &Domain) {
        fn touching_at<'a>(
            positions: &'a [DVec3],
            radii: &'a [f64],
            images: &'a impl NearestImage,
        ) -> impl Fn(usize, usize) -> bool + Sync + 'a {
            move |i, j| {
                let contact = radii[i] + radii[j];
                images.nearest(positions[i] - positions[j]).length_squared() < contact * contact
            }
        }
        if domain.any_periodic() {
            self.order_first(touching_at(positions, radii, &domain.images()));
        } else {
            self.order_first(touching_at(positions, radii, &NoImages));
        }
    }

    /// [`Self::order_touching_first`] with the test `touches` (body i, body j).
    fn order_first(&mut self, touches: impl Fn(usize, usize) -> bool + Sync) {
        let first = &self.first;
        let blocks: Vec<_> = block_pieces(&self.block_start, first, &mut self.j)
            .zip(block_pieces(&self.block_start, first, &mut self.contact))
            .collect();
        blocks.into_par_iter().for_each(|((slots, j), (_, contact))| {
            let k0 = first[slots.start] as usize;
            for i in slots {
                let pairs = first[i] as usize - k0..first[i + 1] as usize - k0;
                // A slot of more than 64 candidates (a fast particle's wide skin) keeps its
                // order: its touching candidates are held as the bits of one word.
                if pairs.len() < 2 || pairs.len() > 64 {
                    continue;
                }
                let touch = pairs
                    .clone()
                    .fold(0u64, |mask, k| mask | u64::from(touches(i, j[k] as usize)) << (k - pairs.start));
                let touching = touch.count_ones();
                // Left as it is: a slot with one touching candidate or none, or one in order.
                if touching < 2 || touch.trailing_ones() == touching {
                    continue;
                }
                let mut items = [(0u32, 0u32); 64];
                for (item, k) in items.iter_mut().zip(pairs.clone()) {
                    *item = (j[k], contact[k]);
                }
                let (mut ahead, mut behind) = (pairs.start, pairs.start + touching as usize);
                for (n, &(partner, c)) in items[..pairs.len()].iter().enumerate() {
                    let at = if touch >> n & 1 == 1 { &mut ahead } else { &mut behind };
                    (j[*at], contact[*at]) = (partner, c);
                    *at += 1;
                }
            }
        });
    }

    /// Marks the slots ([`Self::wraps`]) with a candidate whose separation d = x_i − x_j at the
    /// centres `positions` (those the list was built from) comes within `largest_skin` of half
    /// the box along a periodic axis, |d_a| + s ≥ L_a/2. Positions are wrapped into the box only
    /// at a rebuild, and while the list lives d moves by less than the two centres' half skins
    /// together, so for every other slot each separation stays below half the box along every
    /// axis: it is its own nearest image, and the pair kernel leaves out the reduction, bit for
    /// bit the same. Clears the marks in a domain without periodic axes (none is needed).
    pub fn mark_wrapping(&mut self, positions: &[DVec3], domain: &Domain, largest_skin: f64) {
        self.wraps.clear();
        if domain.any_periodic() {
            let lengths = domain.lengths();
            let limit = DVec3::from_array(std::array::from_fn(|a| {
                if domain.periodic[a] { 0.5 * lengths[a] - largest_skin } else { f64::INFINITY }
            }));
            let (first, j) = (&self.first, &self.j);
            (0..positions.len())
                .into_par_iter()
                .with_min_len(1024)
                .map(|i| {
                    (first[i]..first[i + 1])
                        .any(|k| (positions[i] - positions[j[k as usize] as usize]).abs().cmpge(limit).any())
                })
                .collect_into_vec(&mut self.wraps);
        }
        release_spare(&mut self.wraps);
    }

    /// Number of pairs touching now.
    pub fn touching_count(&self) -> usize {
        self.pools.iter().map(ContactPool::live).sum()
    }

    /// Sum of the pair forces, torques and heat flows acting on particle slot `s` at the last
    /// evaluation.
    #[inline]
    pub fn gather(&self, s: usize) -> (DVec3, DVec3, f64) {
        let sum = &self.sums[s];
        (sum.force, sum.torque, sum.heat)
    }
}

/// The touching pairs of a list a rebuild replaces ([`PairContacts::rebuild_from_previous`]):
/// those owned by old slot s are `offsets[s]..offsets[s + 1]` of `partner` and `history`, each
/// history seen from s.
struct TouchingPairs {
    offsets: Vec<u32>,
    partner: Vec<u32>,
    history: Vec<ContactHistory>,
}

impl TouchingPairs {
    /// The history of the pair of old slots `a` and `b`, seen from `a`, if it touched: the pair
    /// is listed once, under the slot that owned it in the old list (`owner_and_partner` over
    /// its slot count), so only that slot's pairs are searched.
    fn history(&self, a: u32, b: u32) -> Option<ContactHistory> {
        let ring = (self.offsets.len() - 1) as u32;
        let (owner, partner) = owner_and_partner(a, b, ring);
        let range = self.offsets[owner as usize] as usize..self.offsets[owner as usize + 1] as usize;
        let k = self.partner[range.clone()].iter().position(|&x| x == partner)?;
        let history = self.history[range.start + k];
        Some(if owner == a { history } else { history.seen_from_other_body() })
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
    running_sum(offsets);
}

/// Turns counts into offsets in place: each entry becomes the sum of itself and all before it
/// (with the count of item s in entry s + 1 and 0 in entry 0, entry s is where item s starts).
fn running_sum(offsets: &mut [u32]) {
    for s in 1..offsets.len() {
        offsets[s] += offsets[s - 1];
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

    /// Replaces the entries (grouped by particle slot), carrying over `saved` histories: an
    /// entry's features in the order of their ids.
    pub fn rebuild(&mut self, entries: &[(u32, u16)], ids: &[ParticleId], order: &IdOrder, saved: &[SavedWallContact]) {
        let ranges = saved_ranges(ids, order, saved, |c| c.particle);
        self.replace(entries, ids.len(), |s, w| {
            let (start, end) = ranges[s as usize];
            let mut slots = [FeatureSlot::default(); MAX_FEATURES];
            for (slot, c) in slots.iter_mut().zip(saved[start as usize..end as usize].iter().filter(|c| c.wall == w)) {
                *slot = FeatureSlot { feature: c.feature, history: c.history };
            }
            slots
        });
    }

    /// Replaces the entries as [`Self::rebuild`] does, carrying the histories over from the
    /// entries it replaces: `previous[s]` is the slot that particle s had in them
    /// ([`NOT_LISTED`] for one inserted since). The same entries and feature slots as
    /// [`Self::saved`] followed by [`Self::rebuild`], without the saved list and its sort. Only
    /// the touching features are copied out of the old entries; the buffers are refilled in
    /// place.
    pub fn rebuild_from_previous(&mut self, entries: &[(u32, u16)], previous: &[u32]) {
        // The touching features of each old slot's entries, in entry order.
        let n = self.offsets.len().saturating_sub(1);
        let mut offsets = Vec::with_capacity(n + 1);
        let mut held: Vec<(u16, FeatureSlot)> = Vec::new();
        offsets.push(0u32);
        for p in 0..n {
            for k in self.offsets[p] as usize..self.offsets[p + 1] as usize {
                held.extend(
                    self.slots[k].iter().filter(|slot| slot.feature != NO_FEATURE).map(|&slot| (self.wall[k], slot)),
                );
            }
            offsets.push(held.len() as u32);
        }
        self.replace(entries, previous.len(), |s, w| {
            let mut slots = [FeatureSlot::default(); MAX_FEATURES];
            let p = previous[s as usize];
            if p != NOT_LISTED {
                let mine = held[offsets[p as usize] as usize..offsets[p as usize + 1] as usize].iter();
                for (slot, (_, h)) in slots.iter_mut().zip(mine.filter(|(wall, _)| *wall == w)) {
                    *slot = *h;
                }
                // Features in the order of their ids, the empty slots (NO_FEATURE) last.
                slots.sort_by_key(|slot| slot.feature);
            }
            slots
        });
    }

    /// Lists `entries` (grouped by particle slot, among `n`), each entry (s, w) with the feature
    /// slots `slots_of(s, w)`.
    fn replace(
        &mut self,
        entries: &[(u32, u16)],
        n: usize,
        slots_of: impl Fn(u32, u16) -> [FeatureSlot; MAX_FEATURES] + Sync,
    ) {
        // The buffers are refilled in place, so the old entries' memory is not held beside the
        // new ones.
        self.particle.clear();
        self.particle.extend(entries.iter().map(|e| e.0));
        self.wall.clear();
        self.wall.extend(entries.iter().map(|e| e.1));
        self.slots.clear();
        self.slots.par_extend(entries.par_iter().with_min_len(1024).map(|&(s, w)| slots_of(s, w)));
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
        Self::sum(&self.output[self.offsets[s] as usize..self.offsets[s + 1] as usize])
    }

    /// Sum of the forces, torques and heat flows of `entries` (one particle's outputs), in
    /// order.
    #[inline]
    pub fn sum(entries: &[WallOutput]) -> (DVec3, DVec3, f64) {
        entries.iter().fold((DVec3::ZERO, DVec3::ZERO, 0.0), |(f, t, q), o| (f + o.force, t + o.torque, q + o.heat))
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
    /// pairs (s, s + 1) and (s, s + 2), and closed into a ring by the pair (0, n − 1), which
    /// slot n − 1 owns.
    fn chain(n: u32) -> (Vec<ParticleId>, Vec<(u32, u32)>) {
        let ids = (0..n).map(|s| ParticleId::from(n - 1 - s)).collect();
        let mut pairs: Vec<(u32, u32)> =
            (0..n).flat_map(|s| [(s, s + 1), (s, s + 2)]).filter(|&(_, j)| j < n).collect();
        pairs.push((0, n - 1));
        (ids, pairs)
    }

    /// Whether pair (i, j) of [`chain`] touches in the tests below: every third.
    fn touches(i: usize, j: usize) -> bool {
        (i + j).is_multiple_of(3)
    }

    /// The saved histories of the touching pairs of [`chain`], sorted by key, each holding
    /// `value` of its two ids.
    fn saved_touching(
        ids: &[ParticleId],
        pairs: &[(u32, u32)],
        value: impl Fn(ParticleId, ParticleId) -> f64,
    ) -> Vec<SavedPair> {
        let mut saved: Vec<SavedPair> = pairs
            .iter()
            .filter(|&&(i, j)| touches(i as usize, j as usize))
            .map(|&(i, j)| {
                let (x, y) = (ids[i as usize], ids[j as usize]);
                SavedPair { a: x.min(y), b: x.max(y), history: history(value(x, y)) }
            })
            .collect();
        saved.sort_by_key(|s| (s.a, s.b));
        saved
    }

    /// The candidates that pass the test move ahead of the others in each slot with two or more
    /// of them, both groups in their order, every candidate with its own history; other slots,
    /// and one of more than 64 candidates, keep their order; the list saves the same histories
    /// after as before. Over several blocks, with a test that is not the touching one.
    #[test]
    fn touching_first_keeps_each_slot_s_pairs_and_histories() {
        let n = 2000u32;
        let ids: Vec<ParticleId> = (0..n).map(|s| ParticleId::from(n - 1 - s)).collect();
        let pairs: Vec<(u32, u32)> =
            (0..n).flat_map(|s| (s + 1..s + 6).map(move |j| (s, j))).filter(|&(_, j)| j < n).collect();
        let saved = saved_touching(&ids, &pairs, |x, y| (x * 10_000 + y) as f64);
        let mut list = PairContacts::default();
        list.rebuild(&pairs, &ids, &IdOrder::of(&ids), &saved);
        assert!(list.block_count() > 2, "{} blocks", list.block_count());
        let slot_pairs = |list: &PairContacts, i: usize| -> Vec<(u32, Option<f64>)> {
            (list.first[i] as usize..list.first[i + 1] as usize)
                .map(|k| (list.j[k], list.history_of(k).map(|h| h.max_overlap)))
                .collect()
        };
        let before: Vec<_> = (0..ids.len()).map(|i| slot_pairs(&list, i)).collect();
        let test = |i: usize, j: usize| (i * 7 + j) % 5 < 3;
        list.order_first(test);
        let mut moved = 0;
        for (i, was) in before.iter().enumerate() {
            let (mut ahead, behind): (Vec<_>, Vec<_>) = was.iter().partition(|(j, _)| test(i, *j as usize));
            if ahead.len() < 2 {
                assert_eq!(&slot_pairs(&list, i), was, "slot {i}, with {} passing", ahead.len());
                continue;
            }
            moved += usize::from(!behind.is_empty() && was[0] != ahead[0]);
            ahead.extend(behind);
            assert_eq!(slot_pairs(&list, i), ahead, "slot {i}");
        }
        assert!(moved > 100, "only {moved} slots had a pair to move");
        assert_eq!(list.saved(&ids), saved);

        // A slot of more than 64 candidates keeps its order.
        let ids: Vec<ParticleId> = (0..200).collect();
        let wide: Vec<(u32, u32)> = (1..=70).map(|j| (0, j)).collect();
        let mut list = PairContacts::default();
        list.rebuild(&wide, &ids, &IdOrder::of(&ids), &[]);
        assert_eq!(list.first[1], 70, "slot 0 owns all 70");
        let before = list.j.clone();
        list.order_first(|_, j| j % 2 == 0);
        assert_eq!(list.j, before);
    }

    /// Over several blocks, the carried histories land in the pools of their body i's block,
    /// each pair finds its own, seen from its body i, and saving gives back exactly what was
    /// carried.
    #[test]
    fn rebuild_carries_histories_into_the_blocks_pools_and_saves_them_back() {
        let n = 3 * MIN_PAIR_BLOCK as u32 + 17;
        let (ids, pairs) = chain(n);
        // Its history holds the sum of its ids.
        let saved = saved_touching(&ids, &pairs, |x, y| (x + y) as f64);
        let mut contacts = PairContacts::default();
        contacts.rebuild(&pairs, &ids, &IdOrder::of(&ids), &saved);
        assert_eq!(contacts.block_count(), 3, "the pairs reach 2 slots: blocks of at least {MIN_PAIR_BLOCK}");
        assert_eq!(contacts.touching_count(), saved.len());
        assert!(contacts.ends().any(|(_, i, j)| (i, j) == (n as usize - 1, 0)), "the ring's pair is owned by n − 1");
        for (k, i, j) in contacts.ends() {
            let expected = touches(i, j).then(|| oriented(history((ids[i] + ids[j]) as f64), ids[i], ids[j]));
            assert_eq!(contacts.history_of(k).copied(), expected, "pair {k} ({i}, {j})");
            assert_eq!(contacts.touching(k), touches(i, j));
        }
        for (b, pool) in contacts.pools.iter().enumerate() {
            let in_block = contacts.ends().filter(|&(_, i, j)| contacts.block_of(i) == b && touches(i, j)).count();
            assert_eq!(pool.live(), in_block, "block {b}");
        }
        assert_eq!(contacts.saved(&ids), saved);
        // A second rebuild from the saved list (the slots reversed, each pair given the other
        // way round) keeps every history.
        let reversed: Vec<ParticleId> = ids.iter().rev().copied().collect();
        let flipped: Vec<(u32, u32)> = pairs.iter().map(|&(i, j)| (n - 1 - i, n - 1 - j)).collect();
        contacts.rebuild(&flipped, &reversed, &IdOrder::of(&reversed), &saved);
        for (k, i, j) in contacts.ends() {
            let (x, y) = (reversed[i], reversed[j]);
            let carried = saved.iter().find(|s| (s.a, s.b) == (x.min(y), x.max(y))).map(|s| oriented(s.history, x, y));
            assert_eq!(contacts.history_of(k).copied(), carried, "pair {k}");
        }
        assert_eq!(contacts.saved(&reversed), saved);
    }

    /// The slots of the particles that are left after removing those at `removed` (old slots)
    /// from `n`, appending `inserted` new ones and re-ordering by `order` (new slot k holds what
    /// was at `order[k]`): the slot each had before ([`NOT_LISTED`] for the new ones), and
    /// their ids (the new ones after the old ids).
    fn moved_slots(
        ids: &[ParticleId],
        removed: impl Fn(usize) -> bool,
        inserted: usize,
    ) -> (Vec<u32>, Vec<ParticleId>) {
        let n = ids.len();
        let kept: Vec<u32> = (0..n as u32).filter(|&s| !removed(s as usize)).collect();
        let before: Vec<(u32, ParticleId)> = kept
            .iter()
            .map(|&s| (s, ids[s as usize]))
            .chain((0..inserted).map(|k| (NOT_LISTED, ParticleId::from((n + k) as u32))))
            .collect();
        // A fixed scramble of the slots: new slot k takes old position 7k + 3 modulo the count
        // (7 does not divide it in the tests below).
        let m = before.len();
        assert!(!m.is_multiple_of(7));
        (0..m).map(|k| before[(7 * k + 3) % m]).unzip()
    }

    /// Carrying the histories over through the slots the particles had gives the same list,
    /// pools and histories as saving them by ids and rebuilding from that, after removals,
    /// insertions and a re-ordering that hands many pairs to their other body.
    #[test]
    fn carrying_over_by_previous_slots_matches_carrying_over_by_ids() {
        let n = 3 * MIN_PAIR_BLOCK as u32 + 17;
        let (ids, pairs) = chain(n);
        let saved = saved_touching(&ids, &pairs, |x, y| (x + 3 * y) as f64);
        let mut old = PairContacts::default();
        old.rebuild(&pairs, &ids, &IdOrder::of(&ids), &saved);

        let (previous, new_ids) = moved_slots(&ids, |s| s % 11 == 5, 9);
        let m = new_ids.len();
        let mut new_slot = vec![NOT_LISTED; n as usize];
        for (k, &p) in previous.iter().enumerate().filter(|&(_, &p)| p != NOT_LISTED) {
            new_slot[p as usize] = k as u32;
        }
        // The old pairs that are left, every other one given the other way round, then pairs
        // with the new particles and pairs not listed before.
        let mut new_pairs: Vec<(u32, u32)> = pairs
            .iter()
            .map(|&(i, j)| (new_slot[i as usize], new_slot[j as usize]))
            .filter(|&(a, b)| a != NOT_LISTED && b != NOT_LISTED)
            .enumerate()
            .map(|(k, (a, b))| if k % 2 == 0 { (a, b) } else { (b, a) })
            .collect();
        let first_new = previous.iter().position(|&p| p == NOT_LISTED).unwrap() as u32;
        new_pairs.extend((0..9).map(|k| (first_new, k)));
        new_pairs.extend((0..m as u32 - 3).step_by(5).map(|s| (s, s + 3)));
        new_pairs.sort_unstable_by_key(|&(a, b)| (a.min(b), a.max(b)));
        new_pairs.dedup_by_key(|&mut (a, b)| (a.min(b), a.max(b)));
        new_pairs.retain(|&(a, b)| a != b);

        let mut by_slots = old.clone();
        by_slots.rebuild_from_previous(&new_pairs, &previous);
        let mut by_ids = PairContacts::default();
        by_ids.rebuild(&new_pairs, &new_ids, &IdOrder::of(&new_ids), &old.saved(&ids));
        assert_eq!(
            (&by_slots.first, &by_slots.j, &by_slots.block_start),
            (&by_ids.first, &by_ids.j, &by_ids.block_start)
        );
        assert_eq!(by_slots.contact, by_ids.contact);
        assert_eq!(by_slots.pools.len(), by_ids.pools.len());
        for (a, b) in by_slots.pools.iter().zip(&by_ids.pools) {
            assert_eq!(a.histories, b.histories);
        }
        // Histories did travel, and many of them to a pair owned by the other body than before.
        let carried = by_slots.touching_count();
        let turned = by_slots
            .ends()
            .filter(|&(k, i, j)| {
                by_slots.touching(k) && {
                    let (pi, pj) = (previous[i] as usize, previous[j] as usize);
                    !old.j[old.first[pi] as usize..old.first[pi + 1] as usize].contains(&(pj as u32))
                }
            })
            .count();
        assert!(carried > 300 && turned > 100, "{carried} carried, {turned} turned");
        assert_eq!(
            by_slots.saved(&new_ids),
            old.saved(&ids)
                .into_iter()
                .filter(|s| {
                    let alive = |id: ParticleId| new_ids.contains(&id);
                    alive(s.a) && alive(s.b)
                })
                .collect::<Vec<_>>()
        );
    }

    /// The same for the wall entries: each entry takes its particle's feature slots on that wall
    /// from before, its features in the order of their ids as a rebuild from the saved list
    /// gives them, whatever slots the features had taken.
    #[test]
    fn wall_entries_carried_over_by_previous_slots_match_those_carried_over_by_ids() {
        let n = 400usize;
        let ids: Vec<ParticleId> = (0..n as u32).map(|s| ParticleId::from(n as u32 - 1 - s)).collect();
        // Particle s near walls s % 3 and, for even s, wall 3.
        let entries_of = |walls_of: &dyn Fn(usize) -> Vec<u16>, count: usize| -> Vec<(u32, u16)> {
            (0..count).flat_map(|s| walls_of(s).into_iter().map(move |w| (s as u32, w))).collect()
        };
        let walls_of = |s: usize| {
            let mut w = vec![(s % 3) as u16];
            if s.is_multiple_of(2) {
                w.push(3);
            }
            w
        };
        let mut old = WallContacts::default();
        old.rebuild(&entries_of(&walls_of, n), &ids, &IdOrder::of(&ids), &[]);
        // Features in the slots as contacts come and go: holes, and out of id order.
        for (k, slots) in old.slots.iter_mut().enumerate() {
            let f = |feature: u32, x: f64| FeatureSlot { feature, history: history(x + k as f64) };
            *slots = match k % 4 {
                0 => [FeatureSlot::default(), f(2, 0.5), f(0, 0.25)],
                1 => [f(1, 0.125), FeatureSlot::default(), FeatureSlot::default()],
                2 => [FeatureSlot::default(); MAX_FEATURES],
                _ => [f(3, 1.0), f(1, 2.0), f(0, 3.0)],
            };
        }
        let (previous, new_ids) = moved_slots(&ids, |s| s % 13 == 4, 5);
        // Each particle keeps its walls, and those listed before also meet wall 4 now.
        let new_walls_of = |s: usize| match previous[s] {
            NOT_LISTED => vec![1, 4],
            p => {
                let mut w = walls_of(p as usize);
                w.push(4);
                w
            }
        };
        let entries = entries_of(&new_walls_of, new_ids.len());
        let mut by_slots = old.clone();
        by_slots.rebuild_from_previous(&entries, &previous);
        let mut by_ids = WallContacts::default();
        by_ids.rebuild(&entries, &new_ids, &IdOrder::of(&new_ids), &old.saved(&ids));
        assert_eq!(
            (&by_slots.particle, &by_slots.wall, &by_slots.offsets),
            (&by_ids.particle, &by_ids.wall, &by_ids.offsets)
        );
        assert_eq!(by_slots.slots, by_ids.slots);
        let carried = by_slots.slots.iter().flatten().filter(|s| s.feature != NO_FEATURE).count();
        assert!(carried > 300, "{carried} feature histories carried");
    }

    /// Every pair's body j lies in body i's block or the next one around the ring, within half
    /// the ring of body i, and every block is at least as long as the farthest reach: for the
    /// chain and for pairs that reach far (a tenth of the slots, across the ring's end too).
    #[test]
    fn every_partner_lies_in_its_owners_block_or_the_next() {
        let n = 5000u32;
        let (ids, chain_pairs) = chain(n);
        let far: Vec<(u32, u32)> = (0..n).map(|s| (s, (s + 7 * s % 500) % n)).filter(|&(a, b)| a != b).collect();
        let mut far = far;
        far.sort_unstable_by_key(|&(a, b)| (a.min(b), a.max(b)));
        far.dedup_by_key(|&mut (a, b)| (a.min(b), a.max(b)));
        for (name, pairs) in [("chain", chain_pairs), ("far", far)] {
            let mut contacts = PairContacts::default();
            contacts.rebuild(&pairs, &ids, &IdOrder::of(&ids), &[]);
            let count = contacts.block_count();
            let reach = contacts.ends().map(|(_, i, j)| (j + n as usize - i) % n as usize).max().unwrap();
            assert!(reach <= n as usize / 2, "{name}: reach {reach}");
            assert!(count > 1, "{name}: {count} block(s)");
            for b in 0..count {
                let len = (contacts.block_start[b + 1] - contacts.block_start[b]) as usize;
                assert!(len >= reach.max(MIN_PAIR_BLOCK), "{name}: block {b} of {len} slots, reach {reach}");
            }
            assert_eq!(contacts.ends().count(), pairs.len(), "{name}: each pair listed once");
            for (k, i, j) in contacts.ends() {
                let (bi, bj) = (contacts.block_of(i), contacts.block_of(j));
                assert!(bj == bi || bj == (bi + 1) % count, "{name}: pair {k} ({i}, {j}) in blocks {bi}, {bj}");
            }
        }
    }

    /// Blocks come in multiples of four once four fit, each still at least the reach long, and
    /// cover the slots exactly.
    #[test]
    fn block_counts_are_multiples_of_four_once_four_fit() {
        let mut starts = Vec::new();
        for (n, reach, expected) in
            [(21_398, 1_216, 16), (21_398, 1_562, 12), (21_419, 879, 24), (200, 10, 1), (1_100, 300, 3), (2_000, 0, 4)]
        {
            block_starts(&mut starts, n, reach);
            assert_eq!(starts.len() - 1, expected, "n {n}, reach {reach}");
            assert_eq!((starts[0], *starts.last().unwrap()), (0, n as u32));
            assert!(
                starts.windows(2).all(|w| (w[1] - w[0]) as usize >= reach.max(MIN_PAIR_BLOCK).min(n)),
                "n {n}, reach {reach}"
            );
        }
    }

    /// The phases take every block once, and the blocks of one phase write into disjoint pairs
    /// of blocks (their own and the next around the ring).
    #[test]
    fn phases_never_write_into_one_block_twice() {
        for count in 1..12 {
            let phases = pair_phases(count);
            let mut all: Vec<usize> = phases.concat();
            all.sort_unstable();
            assert_eq!(all, (0..count).collect::<Vec<_>>(), "{count} blocks");
            for phase in &phases {
                let mut written: Vec<usize> = phase.iter().flat_map(|&b| [b, (b + 1) % count]).collect();
                written.sort_unstable();
                written.dedup();
                let expected = if count == 1 { 1 } else { 2 * phase.len() };
                assert_eq!(written.len(), expected, "{count} blocks, phase {phase:?}");
            }
        }
    }

    /// A slot is marked as wrapping when one of its candidates' separations comes within the
    /// largest skin of half the box along a periodic axis (there, before the next rebuild, the
    /// separation may need its nearest image), and only then; a domain without periodic axes
    /// marks none.
    #[test]
    fn slots_with_a_candidate_near_half_the_box_are_marked_wrapping() {
        let (skin, length) = (0.5, 10.0);
        let domain =
            Domain { bounds: Some((DVec3::ZERO, DVec3::new(length, length, length))), periodic: [true, false, false] };
        // Pair (0, 1): 4.6 apart along x, within the skin of 5; pair (2, 3): 4.4 apart along x
        // and 9 along y (not periodic); pair (4, 5): 9.8 along x, across the face.
        let positions = [
            DVec3::new(0.2, 1.0, 1.0),
            DVec3::new(4.8, 1.0, 1.0),
            DVec3::new(5.0, 0.5, 2.0),
            DVec3::new(0.6, 9.5, 2.0),
            DVec3::new(9.9, 5.0, 5.0),
            DVec3::new(0.1, 5.0, 5.0),
        ];
        let ids: Vec<ParticleId> = (0..6u32).map(ParticleId::from).collect();
        let mut contacts = PairContacts::default();
        contacts.rebuild(&[(0, 1), (2, 3), (4, 5)], &ids, &IdOrder::of(&ids), &[]);
        contacts.mark_wrapping(&positions, &domain, skin);
        assert_eq!(contacts.wraps, [true, false, false, false, true, false]);
        contacts.mark_wrapping(&positions, &Domain { periodic: [false; 3], ..domain }, skin);
        assert!(contacts.wraps.is_empty(), "no periodic axis, no marks");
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
}
