//! Linked-cell search with cells at least as wide as the largest pair cutoff of the slow
//! particles, 2·R_max + skin.
//!
//! Polydisperse beds are handled by sizing cells for the largest pair; for the size ratios of
//! pellet feeds (≤ 3) that costs little. Cells wider than needed keep the 27-cell stencil exact.
//!
//! A few fast particles (falling from a feeder, leaving through a sink) would otherwise set the
//! life of the whole list. They get a wider skin ([`Skins`]): a pair's cutoff is
//! R_i + R_j + (s_i + s_j)/2, so the list stays valid while every particle has moved less than
//! half its own skin. Slow particles scan the 27 cells around theirs for slow partners; each fast
//! particle scans as many cells as its wider cutoff needs (5 × 5 × 5 for twice the skin) and
//! lists all its pairs with slow particles and those with higher-numbered fast ones.

use crate::domain::{Domain, NearestImage, NoImages};
use glam::DVec3;
use rayon::prelude::*;

/// A uniform grid of cells covering the particles (or the periodic box).
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    origin: DVec3,
    cell_size: DVec3,
    dims: [usize; 3],
    periodic: [bool; 3],
    /// Particles sorted by cell: `order[cell_start[c]..cell_start[c + 1]]` are in cell c.
    pub cell_start: Vec<u32>,
    /// Particle slots in cell order.
    pub order: Vec<u32>,
    /// Cell index of each particle slot.
    pub cell_of: Vec<u32>,
}

/// Cells per particle above which the grid is coarsened (sparse systems).
const MAX_CELLS_PER_PARTICLE: usize = 4;

impl CellGrid {
    /// Bins the particles into cells of edge ≥ `min_cell` (m).
    pub fn build(positions: &[DVec3], min_cell: f64, domain: &Domain) -> Self {
        let n = positions.len();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if n == 0 {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let mut dims = [1usize; 3];
        let mut size = DVec3::splat(min_cell);
        let mut origin = lo;
        for a in 0..3 {
            if domain.periodic[a] {
                let (blo, bhi) = domain.bounds.expect("periodic axis without bounds");
                origin[a] = blo[a];
                let len = bhi[a] - blo[a];
                dims[a] = ((len / min_cell).floor() as usize).max(1);
                size[a] = len / dims[a] as f64;
            } else {
                let span = (hi[a] - lo[a]).max(0.0);
                dims[a] = ((span / min_cell).floor() as usize + 1).max(1);
            }
        }
        // Coarsen sparse grids (a few particles spread over a huge box).
        let limit = (MAX_CELLS_PER_PARTICLE * n).max(27);
        while dims.iter().product::<usize>() > limit {
            let a = (0..3).filter(|&a| dims[a] > 1).max_by_key(|&a| dims[a]).unwrap_or(0);
            let len = size[a] * dims[a] as f64;
            dims[a] = dims[a].div_ceil(2);
            size[a] = if domain.periodic[a] { len / dims[a] as f64 } else { size[a] * 2.0 };
        }
        let periodic = domain.periodic;
        let mut grid = Self {
            origin,
            cell_size: size,
            dims,
            periodic,
            cell_start: Vec::new(),
            order: Vec::new(),
            cell_of: Vec::new(),
        };
        grid.cell_of = positions.par_iter().map(|p| grid.cell_index(*p) as u32).collect();
        let cells = dims.iter().product::<usize>();
        let mut counts = vec![0u32; cells + 1];
        for &c in &grid.cell_of {
            counts[c as usize + 1] += 1;
        }
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut order = vec![0u32; n];
        for (slot, &c) in grid.cell_of.iter().enumerate() {
            order[fill[c as usize] as usize] = slot as u32;
            fill[c as usize] += 1;
        }
        grid.cell_start = counts;
        grid.order = order;
        grid
    }

    fn coords(&self, p: DVec3) -> [usize; 3] {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let t = (p[a] - self.origin[a]) / self.cell_size[a];
            // ⌊t⌋ in integers: `f64::floor` and `f64::rem_euclid` are library calls on the
            // x86-64 baseline, which has no rounding instruction. `as` saturates (NaN gives 0),
            // and the clamp below keeps any such cell inside the grid. Positions lie at most a
            // skin outside a periodic box, one cell: the integer division of `rem_euclid` (tens
            // of cycles) is left for the rest.
            let truncated = t as i64;
            let k = truncated - i64::from((truncated as f64) > t);
            let n = self.dims[a] as i64;
            let k = match k {
                _ if !self.periodic[a] || (0..n).contains(&k) => k,
                _ if (-n..0).contains(&k) => k + n,
                _ if (n..2 * n).contains(&k) => k - n,
                _ => k.rem_euclid(n),
            };
            c[a] = k.clamp(0, n - 1) as usize;
        }
        c
    }

    fn cell_index(&self, p: DVec3) -> usize {
        let c = self.coords(p);
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The distinct cells of the (2·reach + 1)³ block around cell `cell` (wrapping along
    /// periodic axes).
    fn stencil(&self, cell: usize, reach: isize, out: &mut Vec<usize>) {
        out.clear();
        let x = cell % self.dims[0];
        let y = (cell / self.dims[0]) % self.dims[1];
        let z = cell / (self.dims[0] * self.dims[1]);
        let interior = |v: usize, a: usize| v >= 1 && v + 1 < self.dims[a];
        if reach == 1 && interior(x, 0) && interior(y, 1) && interior(z, 2) {
            // Away from every face the 27 neighbours are the cell plus fixed offsets (in the
            // order of the loops below).
            let (nx, ny) = (self.dims[0] as isize, self.dims[1] as isize);
            for dz in -1..=1 {
                for dy in -1..=1 {
                    let row = cell as isize + (dz * ny + dy) * nx;
                    out.extend((row - 1..=row + 1).map(|c| c as usize));
                }
            }
            return;
        }
        // Wrapping can only list a cell twice along a periodic axis of fewer than 2·reach + 1
        // cells.
        let may_repeat = (0..3).any(|a| self.periodic[a] && (self.dims[a] as isize) < 2 * reach + 1);
        // Inside the grid no axis wraps; the integer remainder (tens of cycles, 81 times per
        // stencil) is paid only at a periodic face.
        let wrap = |v: isize, a: usize| -> Option<usize> {
            let n = self.dims[a] as isize;
            if (0..n).contains(&v) {
                Some(v as usize)
            } else if self.periodic[a] {
                Some(v.rem_euclid(n) as usize)
            } else {
                None
            }
        };
        for dz in -reach..=reach {
            let Some(cz) = wrap(z as isize + dz, 2) else { continue };
            for dy in -reach..=reach {
                let Some(cy) = wrap(y as isize + dy, 1) else { continue };
                for dx in -reach..=reach {
                    let Some(cx) = wrap(x as isize + dx, 0) else { continue };
                    let c = (cz * self.dims[1] + cy) * self.dims[0] + cx;
                    if !may_repeat || !out.contains(&c) {
                        out.push(c);
                    }
                }
            }
        }
    }

    /// True when the 27 cells around `cell` are reached without wrapping around any periodic
    /// axis and none of them is a face cell of one: along each periodic axis of n cells the
    /// cell's index c satisfies 2 ≤ c ≤ n − 3. A particle binned into a cell that is not a face
    /// cell lies inside it (only a centre outside the box, or rounded onto its far face, is
    /// binned by wrapping, into a face cell), so two such particles in neighbouring cells are
    /// less than 2 cells apart along the axis, below half the box (2.5 cells or more): their
    /// separation is its own nearest image, bit for bit.
    fn needs_no_image(&self, cell: usize) -> bool {
        let coords = [cell % self.dims[0], (cell / self.dims[0]) % self.dims[1], cell / (self.dims[0] * self.dims[1])];
        (0..3).all(|a| !self.periodic[a] || (coords[a] >= 2 && coords[a] + 3 <= self.dims[a]))
    }

    /// Updates the grid after the particles were permuted by [`CellGrid::order`]: slot k now
    /// holds the particle that was in slot `order[k]`, so the cells list slots in order.
    pub fn follow_permutation(&mut self) {
        self.cell_of = self.order.iter().map(|&k| self.cell_of[k as usize]).collect();
        self.order = (0..self.order.len() as u32).collect();
    }

    /// Number of cells along each axis.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Cells a search of radius `cutoff` (m) must reach on each side (cells at least
    /// `cutoff` wide: 1).
    fn reach(&self, cutoff: f64) -> isize {
        let narrowest = self.cell_size.min_element();
        ((cutoff / narrowest).ceil() as isize).max(1)
    }
}

/// The Verlet skin of each particle: `slow` (m) for most, `fast` (m, ≥ `slow`) for those
/// flagged in `is_fast` (none when it is empty).
#[derive(Clone, Copy, Debug)]
pub struct Skins<'a> {
    pub slow: f64,
    pub fast: f64,
    pub is_fast: &'a [bool],
}

impl Skins<'_> {
    /// The same skin for every particle.
    pub fn uniform(skin: f64) -> Self {
        Skins { slow: skin, fast: skin, is_fast: &[] }
    }

    /// Whether particle slot `s` has the fast skin.
    #[inline]
    pub fn fast_at(&self, s: usize) -> bool {
        self.is_fast.get(s).copied().unwrap_or(false)
    }

    /// Skin (m) of particle slot `s`.
    #[inline]
    pub fn of(&self, s: usize) -> f64 {
        if self.fast_at(s) { self.fast } else { self.slow }
    }
}

/// Candidate pairs (i < j) with centre distance below R_i + R_j + (s_i + s_j)/2 (s: the
/// particles' skins), grouped by i in ascending order, j ascending within. Deterministic for any
/// thread count.
pub fn cell_list_pairs(positions: &[DVec3], radii: &[f64], skins: &Skins, domain: &Domain) -> Vec<(u32, u32)> {
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    let grid = CellGrid::build(positions, 2.0 * r_max + skins.slow, domain);
    pairs_from_grid(&grid, positions, radii, skins, domain)
}

/// Candidate pairs from an already built grid (cells at least 2·R_max + `skins.slow` wide).
pub fn pairs_from_grid(
    grid: &CellGrid,
    positions: &[DVec3],
    radii: &[f64],
    skins: &Skins,
    domain: &Domain,
) -> Vec<(u32, u32)> {
    if domain.any_periodic() {
        pairs_with_images(grid, positions, radii, skins, &domain.images())
    } else {
        pairs_with_images(grid, positions, radii, skins, &NoImages)
    }
}

/// One slow particle's search of its stencil ([`pairs_with_images`]).
struct SlowSearch<'a> {
    grid: &'a CellGrid,
    positions: &'a [DVec3],
    radii: &'a [f64],
    skins: &'a Skins<'a>,
    /// The slots are in cell order (right after a re-sort).
    in_cell_order: bool,
    /// The particle's slot, centre, radius plus the slow skin, and cell.
    i: usize,
    x_i: DVec3,
    r_i: f64,
    cell: usize,
}

impl SlowSearch<'_> {
    /// Writes the members of the `stencil` cells into `found` and returns how many of the first
    /// are the slow partners of higher slot within the cutoff R_i + R_j + skin, in stencil
    /// order (nearest images by `images`). In cell order the lower-numbered cells are skipped:
    /// their pairs with particle i are found from the other side.
    ///
    /// Every member is tested and written; only a slow partner of higher slot within the
    /// cutoff advances the count. Without branches on the outcome, which is close to a coin
    /// toss for j > i when the slots are not in cell order, the test costs less than the
    /// mispredictions it would take.
    #[inline(always)]
    fn scan(&self, stencil: &[usize], images: &impl NearestImage, found: &mut Vec<u32>) -> usize {
        let Self { grid, positions, radii, skins, in_cell_order, i, x_i, r_i, cell } = *self;
        let mut count = 0;
        for &c in stencil {
            if in_cell_order && c < cell {
                continue;
            }
            let members = &grid.order[grid.cell_start[c] as usize..grid.cell_start[c + 1] as usize];
            if found.len() < count + members.len() {
                found.resize(count + members.len(), 0);
            }
            for &j in members {
                let s = j as usize;
                // Both slow: (s_i + s_j)/2 is the slow skin itself.
                let cutoff = r_i + radii[s];
                let near = images.nearest(x_i - positions[s]).length_squared() < cutoff * cutoff;
                found[count] = j;
                count += usize::from(near & (s > i) & !skins.fast_at(s));
            }
        }
        count
    }
}

/// [`pairs_from_grid`] with the domain's nearest image.
fn pairs_with_images(
    grid: &CellGrid,
    positions: &[DVec3],
    radii: &[f64],
    skins: &Skins,
    images: &impl NearestImage,
) -> Vec<(u32, u32)> {
    const CHUNK: usize = 1024;
    let n = positions.len();
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    let fast_reach = grid.reach(2.0 * r_max + skins.fast);
    // Right after a re-sort the slots are in cell order: every particle of a lower-numbered cell
    // then has a lower slot, so a slow particle skips those cells of its stencil (their pairs
    // with it are found from the other side), about half the members it would scan.
    let in_cell_order = grid.order.iter().enumerate().all(|(k, &s)| s as usize == k);
    let near = |i: usize, j: usize| {
        let cutoff = radii[i] + radii[j] + 0.5 * (skins.of(i) + skins.of(j));
        images.nearest(positions[i] - positions[j]).length_squared() < cutoff * cutoff
    };
    // Per chunk: the pairs of its slow particles (in order) and those its fast ones found.
    type ChunkPairs = (Vec<(u32, u32)>, Vec<(u32, u32)>);
    let chunks: Vec<ChunkPairs> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|chunk| {
            let (mut local, mut from_fast) = (Vec::new(), Vec::new());
            let mut stencil = Vec::with_capacity(27);
            let mut wide = Vec::new();
            let mut found = Vec::new();
            let (mut stencil_of, mut no_image) = (usize::MAX, false);
            for i in chunk * CHUNK..((chunk + 1) * CHUNK).min(n) {
                let cell = grid.cell_of[i] as usize;
                if skins.fast_at(i) {
                    grid.stencil(cell, fast_reach, &mut wide);
                    for &c in &wide {
                        for &j in &grid.order[grid.cell_start[c] as usize..grid.cell_start[c + 1] as usize] {
                            let j = j as usize;
                            let listed_here = if skins.fast_at(j) { j > i } else { j != i };
                            if listed_here && near(i, j) {
                                from_fast.push((i.min(j) as u32, i.max(j) as u32));
                            }
                        }
                    }
                    continue;
                }
                // Particles sorted by cell share their stencil with the previous one.
                if cell != stencil_of {
                    grid.stencil(cell, 1, &mut stencil);
                    stencil_of = cell;
                    no_image = grid.needs_no_image(cell);
                }
                let (x_i, r_i) = (positions[i], radii[i] + skins.slow);
                let search = SlowSearch { grid, positions, radii, skins, in_cell_order, cell, i, x_i, r_i };
                let count = if no_image {
                    search.scan(&stencil, &NoImages, &mut found)
                } else {
                    search.scan(&stencil, images, &mut found)
                };
                let found = &mut found[..count];
                found.sort_unstable();
                local.extend(found.iter().map(|&j| (i as u32, j)));
            }
            (local, from_fast)
        })
        .collect();
    // Each pair with a fast particle was found once (by the fast one, or by the lower-numbered
    // of two fast ones); merged into the ordered list chunk by chunk, in parallel: a pair's lower
    // slot lies in one chunk, whose slow pairs are those of its slots in order.
    let mut from_fast: Vec<(u32, u32)> = chunks.iter().flat_map(|c| c.1.iter().copied()).collect();
    from_fast.sort_unstable();
    let from_fast = &from_fast;
    let fast_in = |chunk: usize| {
        let of_lower = |limit: usize| from_fast.partition_point(|&(a, _)| (a as usize) < limit);
        &from_fast[of_lower(chunk * CHUNK)..of_lower((chunk + 1) * CHUNK)]
    };
    let pieces: Vec<Vec<(u32, u32)>> = chunks
        .into_par_iter()
        .enumerate()
        .map(|(chunk, (slow, _))| {
            let fast = fast_in(chunk);
            if fast.is_empty() {
                return slow;
            }
            let mut merged = Vec::with_capacity(slow.len() + fast.len());
            let (mut a, mut b) = (slow.into_iter().peekable(), fast.iter().copied().peekable());
            while let (Some(x), Some(y)) = (a.peek(), b.peek()) {
                merged.push(if x < y { a.next() } else { b.next() }.expect("peeked"));
            }
            merged.extend(a);
            merged.extend(b);
            merged
        })
        .collect();
    pieces.concat()
}
