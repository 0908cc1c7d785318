use glam::DVec3;
use screwdem::walls::{ContactBuf, Housing, HousingDimensions, WallGeometry};
fn main() {
    let d = 0.0508;
    let h = Housing::new(HousingDimensions {
        barrel_radius: d / 2.0,
        back: -d,
        end: 6.0 * d,
        opening_length: 2.0 * d,
        opening_width: 0.98 * d,
        throat_top: d,
        hopper_top: 1.5 * d,
        hopper_angle: 30f64.to_radians(),
        undercut_angle: 0.0,
    })
    .unwrap();
    for p in [[24.78, 6.06, -37.6], [24.88, 5.1, -37.5], [23.0, 8.0, -37.6]] {
        let p = DVec3::from_array(p) * 1e-3;
        let mut buf = ContactBuf::default();
        h.contacts(p, 0.0015, &mut buf);
        println!("{:?} contains={}", p * 1e3, h.contains(p));
        for c in buf.iter() {
            println!("   f{} d={:.4}mm n={:?}", c.feature, c.distance * 1e3, c.normal);
        }
    }
}
