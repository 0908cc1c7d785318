//! The simulation box: optional bounds, and periodic boundaries along any axis.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Box bounds and periodicity. Along a periodic axis a particle leaving through one face
/// re-enters through the opposite one and interacts across it (minimum-image convention).
/// Along a bounded, non-periodic axis a particle whose centre leaves the box has escaped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// Lower corner (m), or `None` for an unbounded domain.
    pub bounds: Option<(DVec3, DVec3)>,
    /// Periodic axes (x, y, z); a periodic axis needs bounds.
    pub periodic: [bool; 3],
}

impl Domain {
    /// True when some axis is periodic.
    pub fn any_periodic(&self) -> bool {
        self.periodic.iter().any(|&p| p)
    }

    /// Box edge lengths (m); zero for an unbounded domain.
    pub fn lengths(&self) -> DVec3 {
        self.bounds.map_or(DVec3::ZERO, |(lo, hi)| hi - lo)
    }

    /// The separation vector `d` reduced to its nearest periodic image.
    /// Valid for |d| below half a box length plus the box length along each periodic axis.
    #[inline]
    pub fn minimum_image(&self, mut d: DVec3) -> DVec3 {
        if let Some((lo, hi)) = self.bounds {
            let len = hi - lo;
            for axis in 0..3 {
                if self.periodic[axis] {
                    let l = len[axis];
                    if d[axis] > 0.5 * l {
                        d[axis] -= l;
                    } else if d[axis] < -0.5 * l {
                        d[axis] += l;
                    }
                }
            }
        }
        d
    }

    /// [`Domain::minimum_image`] worked out once for many separations: see [`Images`].
    pub fn images(&self) -> Images {
        let (mut half, mut length) = (DVec3::INFINITY, DVec3::ZERO);
        if let Some((lo, hi)) = self.bounds {
            for a in (0..3).filter(|&a| self.periodic[a]) {
                length[a] = hi[a] - lo[a];
                half[a] = 0.5 * length[a];
            }
        }
        Images { half, length }
    }

    /// Maps a position into the box along the periodic axes.
    #[inline]
    pub fn wrap(&self, p: DVec3) -> DVec3 {
        match self.bounds {
            Some((lo, hi)) if self.any_periodic() => self.wrap_periodic(p, lo, hi),
            _ => p,
        }
    }

    /// [`Self::wrap`] along the periodic axes of the box `lo`–`hi`. Not inlined: a float
    /// remainder is one LLVM instruction (`frem`), which the compiler is free to evaluate before
    /// the branches that guard it, so inlined into the integration pass it computed three
    /// library remainders per particle and step of a machine with no periodic axis.
    #[inline(never)]
    fn wrap_periodic(&self, mut p: DVec3, lo: DVec3, hi: DVec3) -> DVec3 {
        let len = hi - lo;
        for axis in 0..3 {
            if self.periodic[axis] {
                let shifted = (p[axis] - lo[axis]).rem_euclid(len[axis]);
                // rem_euclid may round up to exactly len.
                p[axis] = lo[axis] + if shifted >= len[axis] { 0.0 } else { shifted };
            }
        }
        p
    }

    /// The box a particle centre may occupy without having escaped: the bounds along the
    /// non-periodic axes, (−∞, ∞) along periodic ones and everywhere in an unbounded domain.
    pub fn interior(&self) -> Interior {
        let (mut lo, mut hi) = (DVec3::NEG_INFINITY, DVec3::INFINITY);
        if let Some((blo, bhi)) = self.bounds {
            for a in (0..3).filter(|&a| !self.periodic[a]) {
                lo[a] = blo[a];
                hi[a] = bhi[a];
            }
        }
        Interior { lo, hi }
    }
}

/// The minimum-image reduction of [`Domain::minimum_image`], without branches: along a periodic
/// axis of length L a component beyond ±L/2 is shifted by ∓L; along the others the bound is
/// infinite and the shift zero, so every axis takes the same two compares and selects. The
/// results are those of `minimum_image`, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Images {
    half: DVec3,
    length: DVec3,
}

/// How a kernel takes the separation of two centres to its nearest image, chosen once per
/// evaluation: [`Images`] in a domain with a periodic axis, [`NoImages`] in one without, where
/// every separation is its own nearest image and the compares and selects, which would leave it
/// as it is (bit for bit), only lengthen every candidate's chain of dependent operations.
pub trait NearestImage: Sync {
    /// The separation `d` reduced to its nearest periodic image (valid as for
    /// [`Domain::minimum_image`]).
    fn nearest(&self, d: DVec3) -> DVec3;
}

impl NearestImage for Images {
    #[inline(always)]
    fn nearest(&self, d: DVec3) -> DVec3 {
        let above = DVec3::select(d.cmpgt(self.half), d - self.length, d);
        DVec3::select(d.cmplt(-self.half), d + self.length, above)
    }
}

/// The nearest image in a domain without periodic axes: the separation itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoImages;

impl NearestImage for NoImages {
    #[inline(always)]
    fn nearest(&self, d: DVec3) -> DVec3 {
        d
    }
}

/// See [`Domain::interior`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interior {
    lo: DVec3,
    hi: DVec3,
}

impl Interior {
    /// True when a centre at `p` lies outside the bounds along a non-periodic axis, or is not
    /// finite (a NaN compares false with both bounds).
    #[inline]
    pub fn escaped(&self, p: DVec3) -> bool {
        !(p.cmpge(self.lo) & p.cmple(self.hi) & finite_lanes(p)).all()
    }
}

/// Which components of `v` are finite, in one vector compare: x − x is 0 for a finite x and
/// NaN for an infinite or NaN one.
#[inline(always)]
#[allow(clippy::eq_op, reason = "x − x is the test: 0 exactly when x is finite")]
fn finite_lanes(v: DVec3) -> glam::BVec3 {
    (v - v).cmpeq(DVec3::ZERO)
}

/// True when every component of `v` is finite (`DVec3::is_finite`, without a branch per
/// component).
#[inline(always)]
pub fn all_finite(v: DVec3) -> bool {
    finite_lanes(v).all()
}

#[cfg(test)]
mod tests {
    use super::{Domain, NearestImage, all_finite};
    use glam::DVec3;

    /// The vector tests of finiteness and escape give what the per-component ones give, for
    /// every combination of finite, huge, tiny, signed-zero, infinite and NaN components, in a
    /// box bounded along two axes and unbounded (periodic) along the third.
    #[test]
    fn vector_finiteness_and_escape_match_the_component_tests() {
        let values = [0.0, -0.0, 0.5, -2.0, 1e308, -1e308, 5e-324, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        let domain = Domain {
            bounds: Some((DVec3::new(-1.0, -1.0, 0.0), DVec3::new(1.0, 1.0, 3.0))),
            periodic: [false, false, true],
        };
        let interior = domain.interior();
        for &x in &values {
            for &y in &values {
                for &z in &values {
                    let p = DVec3::new(x, y, z);
                    assert_eq!(all_finite(p), p.is_finite(), "{p}");
                    let inside = (-1.0..=1.0).contains(&p.x) && (-1.0..=1.0).contains(&p.y) && p.is_finite();
                    assert_eq!(interior.escaped(p), !inside, "{p}");
                }
            }
        }
    }

    /// Without a periodic axis a position is its own wrap; along a periodic one it is brought
    /// into the box.
    #[test]
    fn wrap_changes_only_periodic_axes() {
        let bounds = Some((DVec3::new(-1.0, -1.0, 0.0), DVec3::new(1.0, 1.0, 3.0)));
        let p = DVec3::new(7.0, -5.0, 10.25);
        assert_eq!(Domain { bounds, periodic: [false; 3] }.wrap(p), p);
        assert_eq!(Domain { bounds, periodic: [false, false, true] }.wrap(p), DVec3::new(7.0, -5.0, 1.25));
        assert_eq!(Domain { bounds, periodic: [true, false, false] }.wrap(p), DVec3::new(-1.0, -5.0, 10.25));
    }

    /// `Images::nearest` gives `Domain::minimum_image`'s vector bit for bit, for every
    /// combination of periodic axes, bounded and unbounded, over separations up to a box length
    /// plus half of one.
    #[test]
    fn branch_free_images_match_the_minimum_image() {
        let (lo, hi) = (DVec3::new(-0.3, 0.1, 2.0), DVec3::new(0.9, 0.6, 2.25));
        let len = hi - lo;
        for mask in 0..8u8 {
            let periodic = [mask & 1 != 0, mask & 2 != 0, mask & 4 != 0];
            for bounds in [Some((lo, hi)), None] {
                if bounds.is_none() && mask != 0 {
                    continue;
                }
                let domain = Domain { bounds, periodic };
                let images = domain.images();
                for k in 0..4000 {
                    let t = k as f64;
                    let f = DVec3::new((0.37 * t).sin(), (1.91 * t + 0.5).cos(), (2.3 * t).sin());
                    let d = f * len * 1.49;
                    let (a, b) = (domain.minimum_image(d), images.nearest(d));
                    assert_eq!(a.to_array().map(f64::to_bits), b.to_array().map(f64::to_bits), "{periodic:?} d = {d}");
                }
            }
        }
    }
}
