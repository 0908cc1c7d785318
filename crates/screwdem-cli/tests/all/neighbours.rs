//! The cell-list neighbour search against the O(N²) oracle, as a property test.

use proptest::array::uniform3;
use proptest::prelude::*;
use screwdem::DVec3;
use screwdem::domain::Domain;
use screwdem::neighbor::{CellGrid, Skins, brute_force_pairs, cell_list_pairs};

/// A random neighbour-search problem.
#[derive(Clone, Debug)]
struct Problem {
    positions: Vec<DVec3>,
    radii: Vec<f64>,
    skin: f64,
    /// The fast particles' skin.
    fast_skin: f64,
    is_fast: Vec<bool>,
    domain: Domain,
}

/// Random axes periodic or not; polydisperse radii (size ratio up to 1 : 3.3); a skin of 0 to
/// R_max/2, and 1 to 3.5 times that for the fast particles (none, a few or up to half of them);
/// box edges 2.05 to 12 times the largest pair cutoff 2·R_max + fast skin (the engine requires
/// periodic lengths above twice the cutoff); the box corner anywhere; points anywhere in the box,
/// up to one skin outside it along periodic axes (positions are wrapped only at rebuilds) and up
/// to 10 % of the box outside it along the others; 0 to 2,500 points, so sparse grids
/// (coarsened), dense ones and several parallel chunks all occur.
fn problem() -> impl Strategy<Value = Problem> {
    (
        any::<[bool; 3]>(),
        any::<bool>(),
        0.5e-3..2e-3f64,
        0.0..0.5f64,
        uniform3(2.05..12.0f64),
        uniform3(-5.0..5.0f64),
        prop::collection::vec((uniform3(-0.1..1.1f64), 0.3..1.0f64, 0.0..1.0f64), 0..2500),
        (1.0..3.5f64, prop_oneof![Just(0.0), 0.0..0.05f64, 0.0..0.5f64]),
    )
        .prop_map(|(periodic, bounded, r_max, skin_ratio, edges, corner, points, (fast_factor, fast_share))| {
            let skin = skin_ratio * r_max;
            let fast_skin = fast_factor * skin;
            let cutoff = 2.0 * r_max + fast_skin;
            let lo = DVec3::from_array(corner) * cutoff;
            let len = DVec3::from_array(edges) * cutoff;
            let bounded = bounded || periodic.iter().any(|&p| p);
            let domain = Domain { bounds: bounded.then_some((lo, lo + len)), periodic };
            let positions = points
                .iter()
                .map(|(f, _, _)| {
                    let mut x = DVec3::ZERO;
                    for a in 0..3 {
                        let offset = f[a] * len[a];
                        x[a] = lo[a] + if periodic[a] { offset.clamp(-skin, len[a] + skin) } else { offset };
                    }
                    x
                })
                .collect();
            let radii = points.iter().map(|(_, r, _)| r * r_max).collect();
            let is_fast = points.iter().map(|(_, _, u)| *u < fast_share).collect();
            Problem { positions, radii, skin, fast_skin, is_fast, domain }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// `cell_list_pairs` returns exactly the pairs (i < j, each once) whose minimum-image centre
    /// distance is below R_i + R_j + (s_i + s_j)/2, in order of i and then j, i.e. the same
    /// sorted list as `brute_force_pairs`; with the points in random order and with them sorted
    /// by cell (as after a re-sort, where the search skips the lower-numbered cells).
    #[test]
    fn cell_list_equals_brute_force(problem in problem()) {
        let Problem { positions, radii, skin, fast_skin, is_fast, domain } = &problem;
        search_equals_brute_force(positions, radii, &Skins { slow: *skin, fast: *fast_skin, is_fast }, domain)?;
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let order = CellGrid::build(positions, 2.0 * r_max + skin, domain).order;
        let positions: Vec<DVec3> = order.iter().map(|&k| positions[k as usize]).collect();
        let radii: Vec<f64> = order.iter().map(|&k| radii[k as usize]).collect();
        let is_fast: Vec<bool> = order.iter().map(|&k| is_fast[k as usize]).collect();
        let regrid = CellGrid::build(&positions, 2.0 * r_max + skin, domain).order;
        prop_assert!(regrid.iter().enumerate().all(|(k, &s)| s as usize == k), "sorted points keep their order");
        search_equals_brute_force(&positions, &radii, &Skins { slow: *skin, fast: *fast_skin, is_fast: &is_fast }, domain)?;
    }
}

fn search_equals_brute_force(
    positions: &[DVec3],
    radii: &[f64],
    skins: &Skins,
    domain: &Domain,
) -> Result<(), TestCaseError> {
    {
        let cells = cell_list_pairs(positions, radii, skins, domain);
        let mut oracle = brute_force_pairs(positions, radii, skins, domain);
        prop_assert!(cells.iter().all(|&(i, j)| i < j), "pairs must be ordered i < j");
        prop_assert!(cells.is_sorted(), "pairs must come in order of i, then j");
        let mut unique = cells.clone();
        unique.dedup();
        prop_assert_eq!(unique.len(), cells.len(), "duplicate pairs");
        oracle.sort_unstable();
        prop_assert_eq!(cells, oracle);
    }
    Ok(())
}

/// Contact counts on a known configuration: a 3×3×3 simple-cubic block of frozen spheres,
/// neighbours overlapping slightly, resting on a floor. Corner, edge, face and centre spheres
/// touch 3, 4, 5 and 6 others; the bottom layer touches the floor once each.
#[test]
fn coordination_counts_a_cubic_block() {
    use crate::common::{floor, settings, simulation, sphere, walton_law};
    use screwdem::DVec3;
    use screwdem::domain::Domain;
    let r = 1.5e-3;
    let pitch = 2.0 * r - 1e-5;
    let mut spheres = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                let mut s = sphere(
                    DVec3::new(i as f64, j as f64, k as f64) * pitch + DVec3::new(0.0, r - 1e-5, 0.0),
                    DVec3::ZERO,
                    r,
                );
                s.frozen = true;
                spheres.push(s);
            }
        }
    }
    let mut sim =
        simulation(settings(1e-5, 0.5e-3, Domain::default()), walton_law(375.0, 0.5, 0.29), vec![floor()], &spheres);
    sim.step().unwrap();
    let (pairs, walls) = sim.coordination();
    for (slot, x) in sim.particles.position.iter().enumerate() {
        let index = ((*x - DVec3::new(0.0, r - 1e-5, 0.0)) / pitch).round();
        let inner = [index.x, index.y, index.z].iter().filter(|&&c| c == 1.0).count();
        assert_eq!(pairs[slot] as usize, 3 + inner, "sphere at {index:?}");
        assert_eq!(walls[slot], u32::from(index.y == 0.0), "sphere at {index:?}");
    }
}
