//! Darnell & Mol (1956) plug-flow solids conveying, in the Tadmor–Klein form with curvature
//! (REFERENCES.md §C): the throughput of a rigid solid plug sliding in a full channel, for
//! open discharge (no pressure rise).
//!
//! With barrel diameter D_b, depth H, mean diameter D̄ = D_b − H, root D_s = D_b − 2H, lead L,
//! p flights of normal width e, helix angles tan φ = L/(πD) at D_b, D̄, D_s, channel widths
//! W = (L/p)·cos φ − e, and barrel/screw friction f_b, f_s:
//! - K = (D̄/D_b)·(sin φ̄ + f_s cos φ̄)/(cos φ̄ − f_s sin φ̄)
//! - M = 2(H/W_b)(f_s/f_b) sin φ_b [K + (D̄/D_b) cot φ̄] + (W_s/W_b)(f_s/f_b) sin φ_b [K + (D_s/D_b) cot φ_s]
//! - solids conveying angle θ = arcsin{[√(1 + K² − M²) − K·M]/(1 + K²)}
//! - G = ρ_b·π²·N·H·D_b(D_b − H)·[tan θ tan φ_b/(tan θ + tan φ_b)]·[1 − p·e/(π(D_b − H) sin φ̄)]

use std::f64::consts::PI;

/// Inputs of the plug-flow prediction (SI; N in rev/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlugFlowInput {
    pub barrel_diameter: f64,
    pub channel_depth: f64,
    pub lead: f64,
    pub flight_width: f64,
    pub starts: u32,
    /// Pellet–barrel friction f_b.
    pub barrel_friction: f64,
    /// Pellet–screw friction f_s.
    pub screw_friction: f64,
    /// Bulk density of the plug ρ_b (kg/m³).
    pub bulk_density: f64,
    /// Screw speed N (rev/s).
    pub speed: f64,
}

/// The prediction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlugFlow {
    /// Solids conveying angle θ (rad).
    pub conveying_angle: f64,
    /// Mass throughput G (kg/s).
    pub throughput: f64,
    /// The solid-nut bound (θ = 90°) ρ_b·N·L·[πH(D_b − H) − p·e·H/sin φ̄] (kg/s).
    pub solid_nut: f64,
}

/// Darnell–Mol throughput, or `None` when the plug does not convey (M² > 1 + K²).
pub fn darnell_mol(i: &PlugFlowInput) -> Option<PlugFlow> {
    let (db, h, l, e, p) = (i.barrel_diameter, i.channel_depth, i.lead, i.flight_width, i.starts as f64);
    let (fb, fs) = (i.barrel_friction, i.screw_friction);
    let dm = db - h;
    let ds = db - 2.0 * h;
    let angle = |d: f64| (l / (PI * d)).atan();
    let (phi_b, phi_m, phi_s) = (angle(db), angle(dm), angle(ds));
    let width = |phi: f64| (l / p) * phi.cos() - e;
    let (wb, ws) = (width(phi_b), width(phi_s));
    let k = (dm / db) * (phi_m.sin() + fs * phi_m.cos()) / (phi_m.cos() - fs * phi_m.sin());
    let cot = |x: f64| 1.0 / x.tan();
    let m = 2.0 * (h / wb) * (fs / fb) * phi_b.sin() * (k + (dm / db) * cot(phi_m))
        + (ws / wb) * (fs / fb) * phi_b.sin() * (k + (ds / db) * cot(phi_s));
    let disc = 1.0 + k * k - m * m;
    if disc < 0.0 || !(fb > 0.0) {
        return None;
    }
    let theta = ((disc.sqrt() - k * m) / (1.0 + k * k)).asin();
    let velocity_ratio = theta.tan() * phi_b.tan() / (theta.tan() + phi_b.tan());
    let flight_fraction = 1.0 - p * e / (PI * dm * phi_m.sin());
    let g = i.bulk_density * PI * PI * i.speed * h * db * dm * velocity_ratio * flight_fraction;
    let solid_nut = i.bulk_density * i.speed * l * (PI * h * dm - p * e * h / phi_m.sin());
    Some(PlugFlow { conveying_angle: theta, throughput: g, solid_nut })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The worked case of REFERENCES.md §C: D_b = 50.8 mm, H = 10.16 mm, L = 50.8 mm,
    /// e = 5.08 mm, f_b = 0.28, f_s = 0.25: θ = 19.34°; at ρ_b = 519.8 kg/m³ G = 48.1, 72.1,
    /// 96.2 kg/h at 50, 75, 100 rpm (0.96 kg/h per rpm), solid nut 183 kg/h at 100 rpm.
    #[test]
    fn worked_example() {
        let mut input = PlugFlowInput {
            barrel_diameter: 0.0508,
            channel_depth: 0.01016,
            lead: 0.0508,
            flight_width: 0.00508,
            starts: 1,
            barrel_friction: 0.28,
            screw_friction: 0.25,
            bulk_density: 519.8,
            speed: 100.0 / 60.0,
        };
        let r = darnell_mol(&input).unwrap();
        assert!((r.conveying_angle.to_degrees() - 19.34).abs() < 0.01, "θ = {}°", r.conveying_angle.to_degrees());
        for (rpm, kg_h) in [(50.0, 48.1), (75.0, 72.1), (100.0, 96.2)] {
            input.speed = rpm / 60.0;
            let g = darnell_mol(&input).unwrap().throughput * 3600.0;
            assert!((g / kg_h - 1.0).abs() < 2e-3, "{rpm} rpm: {g} kg/h vs {kg_h}");
        }
        assert!((r.solid_nut * 3600.0 / 183.0 - 1.0).abs() < 5e-3, "solid nut {} kg/h", r.solid_nut * 3600.0);
        // Equal frictions convey less (REFERENCES sensitivity: 13.1°, 77.5 kg/h).
        input.speed = 100.0 / 60.0;
        input.barrel_friction = 0.25;
        let same = darnell_mol(&input).unwrap();
        assert!((same.conveying_angle.to_degrees() - 13.1).abs() < 0.05);
        assert!((same.throughput * 3600.0 / 77.5 - 1.0).abs() < 3e-3);
    }
}
