use screwdem::walls::{ContactBuf, Screw, ScrewDimensions, WallGeometry};
use glam::DVec3;
fn main() {
    let rb = 0.0254; let lead = 0.0508; let phib = (lead / (std::f64::consts::PI * 2.0 * rb)).atan();
    let b = 0.00508 / phib.cos();
    let s = Screw::new(ScrewDimensions { root_radius: rb - 0.01016, flight_radius: rb, lead, axial_flight_width: b, starts: 1, phase_offset: 0.0, start: -0.05, end: 0.3 }).unwrap();
    let c = lead / (2.0 * std::f64::consts::PI);
    // brute force: sample flank surfaces z = c θ ± b/2 (+ k lead), r in [rs, rf], land r = rf, root r = rs
    let mut worst: f64 = 0.0;
    let mut seed = 12345u64;
    let mut rnd = || { seed ^= seed << 13; seed ^= seed >> 7; seed ^= seed << 17; (seed % 1_000_000) as f64 / 1e6 };
    for _ in 0..300 {
        let rho = 0.0154 + rnd() * 0.0115; let psi = rnd() * 6.28; let z = 0.05 + rnd() * 0.05;
        let p = DVec3::new(rho * psi.cos(), rho * psi.sin(), z);
        let mut buf = ContactBuf::default();
        s.contacts(p, 0.0015, &mut buf);
        let analytic = buf.iter().map(|c| c.distance).fold(f64::INFINITY, f64::min);
        if analytic == f64::INFINITY { continue; }
        // brute force over flight surfaces near psi
        let mut best = f64::INFINITY;
        let n = 4000; let m = 60;
        for i in 0..n { let th = psi - 1.0 + 2.0 * i as f64 / n as f64;
            for k in -3i32..=3 { for side in [-1.0, 1.0] {
                let z0 = c * th + k as f64 * lead + side * b / 2.0;
                for j in 0..=m { let r = (rb - 0.01016) + 0.01016 * j as f64 / m as f64;
                    let q = DVec3::new(r * th.cos(), r * th.sin(), z0);
                    best = best.min((p - q).length()); } }
                // land
                for j in 0..=20 { let zz = c*th + k as f64*lead - b/2.0 + b * j as f64/20.0; let q = DVec3::new(rb*th.cos(), rb*th.sin(), zz); best = best.min((p-q).length()); }
            } }
        // root: only in channel; analytic root distance
        let inside = s.escaped(p);
        let root = rho - (rb - 0.01016);
        let u_ok = buf.iter().any(|c| c.feature == 0);
        let bf = if u_ok { best.min(root) } else { best };
        let bf = if inside { -bf } else { bf };
        let err = (analytic - bf).abs();
        if err > 2e-5 { println!("rho {:.3}mm psi {:.3} z {:.3}: analytic {:.4}mm brute {:.4}mm feats {:?}", rho*1e3, psi, z*1e3, analytic*1e3, bf*1e3, buf.iter().map(|c|(c.feature, c.distance*1e3)).collect::<Vec<_>>()); }
        worst = worst.max(err);
    }
    println!("worst {:.3e} m", worst);
}
