//! A pressure transducer: a circular patch flush with a wall.
//!
//! The pellets press on the wall with the opposite of the wall's force F on them. The patch
//! reads p = Σ (−F_k)·n / (π a²) over the pellets k whose centres project onto the patch
//! disc along its normal n (unit, from the pellets into the wall), a being the patch radius,
//! and lie within `depth` of the face (so that pellets touching the wall elsewhere along the
//! normal line, e.g. at the bottom of the barrel under a top transducer, do not count).
//! On the curved barrel a 6 mm patch spans ±7° of the 50.8 mm bore, so the normal component
//! differs from the radial one by under 1 %.

use glam::DVec3;

/// A circular patch of radius `radius` (m) centred at `centre` on a wall whose inward normal
/// (from the pellets into the wall) is `normal`; pellet centres up to `depth` (m) from the face
/// count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    pub centre: DVec3,
    pub normal: DVec3,
    pub radius: f64,
    pub depth: f64,
}

impl Patch {
    /// Area π a² (m²).
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }

    /// Whether a pellet centred at `x` presses on the patch: the centre projects into the disc
    /// and lies within `depth` of the face.
    pub fn covers(&self, x: DVec3) -> bool {
        let d = x - self.centre;
        let along = d.dot(self.normal);
        along.abs() <= self.depth && (d - along * self.normal).length_squared() <= self.radius * self.radius
    }

    /// Pressure (Pa) from (pellet centre, wall force on the pellet) pairs; pellets outside the
    /// patch are ignored.
    pub fn pressure(&self, loads: impl IntoIterator<Item = (DVec3, DVec3)>) -> f64 {
        let force: f64 = loads.into_iter().filter(|(x, _)| self.covers(*x)).map(|(_, f)| -f.dot(self.normal)).sum();
        force / self.area()
    }
}

#[cfg(test)]
mod tests {
    use super::Patch;
    use glam::DVec3;

    /// A square layer of pellets of weight W resting on a floor at spacing s: the patch counts
    /// the pellets whose centres lie within its radius and reads n·W/(π a²).
    #[test]
    fn reads_the_weight_of_the_pellets_it_covers() {
        let patch = Patch { centre: DVec3::new(0.0, 0.0, 0.0), normal: -DVec3::Y, radius: 0.0071, depth: 0.003 };
        let (spacing, weight) = (0.005, 1.3e-4);
        let mut loads = Vec::new();
        let mut inside = 0;
        for i in -4..=4 {
            for k in -4..=4 {
                let x = DVec3::new(i as f64 * spacing, 0.0015, k as f64 * spacing);
                if (x.x * x.x + x.z * x.z).sqrt() <= 0.0071 {
                    inside += 1;
                }
                loads.push((x, DVec3::new(0.0, weight, 0.0)));
            }
        }
        assert_eq!(inside, 9, "the 3 × 3 pellets nearest the centre");
        let expected = inside as f64 * weight / patch.area();
        // A pellet pressing from the far side of a thin wall along the same normal line is not
        // under the patch.
        loads.push((DVec3::new(0.0, -0.02, 0.0), DVec3::new(0.0, -weight, 0.0)));
        assert!((patch.pressure(loads) / expected - 1.0).abs() < 1e-12);
    }
}
