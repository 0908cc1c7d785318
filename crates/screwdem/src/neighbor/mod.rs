//! Neighbour search: which particle pairs may touch before the next rebuild.
//!
//! A pair (i, j) is a candidate when its centre distance (minimum image across periodic faces)
//! is below R_i + R_j + skin. The list stays valid until some particle has moved more than
//! skin/2 since the build. [`cell_list_pairs`] is the fast search; [`brute_force_pairs`] the
//! O(N²) oracle it is tested against.

pub mod cell_list;

pub use cell_list::{CellGrid, cell_list_pairs};

use crate::domain::Domain;
use glam::DVec3;

/// Every candidate pair (i < j) by testing all pairs; the reference for [`cell_list_pairs`].
pub fn brute_force_pairs(positions: &[DVec3], radii: &[f64], skin: f64, domain: &Domain) -> Vec<(u32, u32)> {
    let n = positions.len();
    let mut pairs = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let cutoff = radii[i] + radii[j] + skin;
            let d = domain.minimum_image(positions[i] - positions[j]);
            if d.length_squared() < cutoff * cutoff {
                pairs.push((i as u32, j as u32));
            }
        }
    }
    pairs
}
