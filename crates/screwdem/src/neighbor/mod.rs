//! Neighbour search: which particle pairs may touch before the next rebuild.
//!
//! A pair (i, j) is a candidate when its centre distance (minimum image across periodic faces)
//! is below R_i + R_j + (s_i + s_j)/2, with s the particles' skins ([`Skins`]: one value, or a
//! wider one for a few fast particles). The list stays valid until some particle has moved more
//! than half its skin since the build. [`cell_list_pairs`] is the fast search;
//! [`brute_force_pairs`] the O(N²) oracle it is tested against.

pub mod cell_list;

pub use cell_list::{CellGrid, Skins, cell_list_pairs};

use crate::domain::Domain;
use glam::DVec3;

/// Every candidate pair (i < j) by testing all pairs; the reference for [`cell_list_pairs`].
pub fn brute_force_pairs(positions: &[DVec3], radii: &[f64], skins: &Skins, domain: &Domain) -> Vec<(u32, u32)> {
    let n = positions.len();
    let mut pairs = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let cutoff = radii[i] + radii[j] + 0.5 * (skins.of(i) + skins.of(j));
            let d = domain.minimum_image(positions[i] - positions[j]);
            if d.length_squared() < cutoff * cutoff {
                pairs.push((i as u32, j as u32));
            }
        }
    }
    pairs
}
