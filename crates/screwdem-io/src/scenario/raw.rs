//! The scenario file as written: TOML tables mapped one to one onto these structs.
//! Every table denies unknown keys. Units are SI except temperatures, which are °C.
//! `docs/scenario.md` documents every key; keep the two in step.

use serde::Deserialize;

/// A 3-vector written as `[x, y, z]`: exactly three numbers (a longer or shorter array is an
/// error, never truncated).
#[derive(Clone, Copy, PartialEq)]
pub struct Vec3(pub [f64; 3]);

impl std::fmt::Debug for Vec3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.0)
    }
}

impl<'de> Deserialize<'de> for Vec3 {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        let array: [f64; 3] =
            v.as_slice().try_into().map_err(|_| serde::de::Error::invalid_length(v.len(), &"3 numbers [x, y, z]"))?;
        Ok(Vec3(array))
    }
}

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    /// Schema version; must be 1.
    pub version: i64,
    /// Name used in outputs (default: the file name without extension).
    pub name: Option<String>,
    /// Seed of the run's random stream (default 1).
    pub seed: Option<u64>,
    pub time: RawTime,
    #[serde(default)]
    pub physics: RawPhysics,
    pub domain: Option<RawDomain>,
    #[serde(default, rename = "material")]
    pub materials: Vec<RawMaterial>,
    #[serde(default, rename = "contact")]
    pub contacts: Vec<RawContact>,
    #[serde(default, rename = "wall")]
    pub walls: Vec<RawWall>,
    #[serde(default)]
    pub particles: Vec<RawParticles>,
    #[serde(default, rename = "sink")]
    pub sinks: Vec<RawSink>,
    #[serde(default)]
    pub output: RawOutput,
    /// The extruder assembly (screw, barrel, throat, hopper, exit), if any.
    pub extruder: Option<RawExtruder>,
    /// Operating conditions of the extruder.
    pub operation: Option<RawOperation>,
    /// Pellet feed of the extruder (flood feeding, or the periodic section's fill).
    pub feed: Option<RawFeed>,
    /// Contact heat conduction; without this table temperatures stay fixed.
    pub heat: Option<RawHeat>,
    /// Measurements of an extruder run (all defaults without this table).
    pub probes: Option<RawProbes>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawExtruder {
    /// Barrel inner diameter D (m).
    pub barrel_diameter: f64,
    /// Channel depth H (m).
    pub channel_depth: f64,
    /// Lead L_s (m).
    pub lead: f64,
    /// Flight width e normal to the flank at the barrel (m).
    pub flight_width: f64,
    /// Number of flight starts (default 1).
    pub starts: Option<u32>,
    /// Flight clearance δ (m, default 0).
    pub flight_clearance: Option<f64>,
    /// Feed opening length along z (m, default 2 D).
    pub opening_length: Option<f64>,
    /// Feed opening width along x (m, default 0.98 D).
    pub opening_width: Option<f64>,
    /// Screw and barrel length downstream of the opening (m, default 5 D).
    pub conveying_length: Option<f64>,
    /// Throat height above the barrel top (m, default 0.5 D).
    pub throat_height: Option<f64>,
    /// Hopper height above the throat (m, default 0.5 D).
    pub hopper_height: Option<f64>,
    /// Hopper wall angle from vertical (degrees, default 30).
    pub hopper_angle: Option<f64>,
    /// Outward lean of the throat wall on the side where the flight turns down into the barrel
    /// (+x), from vertical (degrees, default 30; 0 = the vertical throat, which nips pellets).
    pub undercut_angle: Option<f64>,
    /// Material of the screw.
    pub screw_material: String,
    /// Material of the barrel, throat, hopper and back wall.
    pub barrel_material: String,
    /// A periodic section of the conveying zone instead of the whole machine.
    pub periodic: Option<RawPeriodicSection>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPeriodicSection {
    /// Number of leads in the periodic box.
    pub leads: u32,
    /// Fill degree: fraction of the channel volume occupied by bulk pellets (0–1).
    pub fill: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOperation {
    /// Screw speed (rev/min), conveying toward +z.
    pub screw_rpm: f64,
    /// "open" (free discharge) or "restricted" (torpedo with an annular gap), default "open".
    pub exit: Option<String>,
    /// Torpedo of the restricted exit.
    pub torpedo: Option<RawTorpedo>,
    /// Barrel and screw temperature (°C), default 80.
    pub wall_temperature: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTorpedo {
    /// Annular gap g between torpedo and barrel (m).
    pub gap: f64,
    /// Axial length of the cone from the root radius to R_b − g (m, default 0.5 D).
    pub cone_length: Option<f64>,
    /// Axial length of the cylinder after the cone (m, default 0.5 D).
    pub length: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFeed {
    pub material: String,
    /// Pellet radius (m) (exclusive with `size`).
    pub radius: Option<f64>,
    /// Pellet size distribution (exclusive with `radius`).
    pub size: Option<RawSize>,
    /// Feed temperature (°C), default 25.
    pub temperature: Option<f64>,
    /// Depth of the insertion slab at the top of the hopper (m, default 0.5 D).
    pub depth: Option<f64>,
    /// Solid volume fraction the feeder keeps in the slab (default 0.3).
    pub volume_fraction: Option<f64>,
    /// Interval between feeder checks (s, default 0.01).
    pub interval: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTime {
    /// Time step (s).
    pub dt: f64,
    /// Simulated time (s).
    pub duration: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPhysics {
    /// Gravity (m/s²), default [0, −9.81, 0].
    pub gravity: Option<Vec3>,
    /// Verlet skin (m), default 2/3 of the largest particle radius.
    pub skin: Option<f64>,
    /// Impact speed (m/s) used by `check` for contact durations, default 1.
    pub reference_speed: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDomain {
    pub min: Vec3,
    pub max: Vec3,
    /// Periodic axes among "x", "y", "z".
    #[serde(default)]
    pub periodic: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    pub name: String,
    /// Density (kg/m³).
    pub density: f64,
    /// Young's modulus (Pa): needed by Hertz and Mindlin.
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio: needed by Hertz, Mindlin and the Walton default k_t0.
    pub poisson_ratio: Option<f64>,
    /// Thermal conductivity k (W/(m·K)): needed with [heat].
    pub thermal_conductivity: Option<f64>,
    /// Specific heat capacity c_p (J/(kg·K)): needed with [heat].
    pub heat_capacity: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawHeat {
    /// "paper" (a = √(2αR − α²), the paper's eq. 24; default) or "intersection" (the exact
    /// radius of the circle where two spheres meet).
    pub contact_radius: Option<String>,
    /// Time between heat conduction steps (s), rounded to a whole number of time steps; default
    /// one time step (heat at every step).
    pub interval: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawContact {
    /// The two material names (may be equal).
    pub materials: Vec<String>,
    pub normal: RawNormal,
    #[serde(default)]
    pub tangential: Option<RawTangential>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RawNormal {
    /// Walton–Braun: k1 plus exactly one of restitution, k2, s.
    WaltonBraun { k1: f64, restitution: Option<f64>, k2: Option<f64>, s: Option<f64> },
    /// Hertz with restitution damping (default restitution 1 = elastic).
    Hertz { restitution: Option<f64> },
    /// Linear spring–dashpot: kn (N/m), damping γ_n (1/s, default 0).
    Linear { kn: f64, damping: Option<f64> },
}

#[derive(Debug, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RawTangential {
    None {},
    /// Walton incremental slip: friction μ, kt0 (N/m) default K1·2(1−ν)/(2−ν).
    Walton {
        friction: f64,
        kt0: Option<f64>,
    },
    /// Linear history spring: kt (N/m, default 2/7 of kn), damping γ_t (1/s, default 0).
    History {
        friction: f64,
        kt: Option<f64>,
        damping: Option<f64>,
    },
    /// Mindlin no-slip history spring k_t = 8G*a; damping from the normal restitution.
    Mindlin {
        friction: f64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawWall {
    pub name: String,
    pub material: String,
    pub plane: Option<RawPlane>,
    pub polygon: Option<RawPolygon>,
    pub cylinder: Option<RawCylinder>,
    pub cone: Option<RawCone>,
    pub rotation: Option<RawRotation>,
    pub translation: Option<RawTranslation>,
    /// Fixed wall temperature (°C); absent = adiabatic.
    pub temperature: Option<f64>,
    /// The wall acts from this time (s), default from the start.
    pub active_from: Option<f64>,
    /// The wall stops acting at this time (s), default never.
    pub active_until: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlane {
    pub point: Vec3,
    pub normal: Vec3,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPolygon {
    pub vertices: Vec<Vec3>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCylinder {
    /// A point on the axis; `start` and `end` are measured from it along `axis`.
    pub center: Vec3,
    pub axis: Vec3,
    pub radius: f64,
    pub start: f64,
    pub end: f64,
    /// "inside" or "outside".
    pub side: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCone {
    pub center: Vec3,
    pub axis: Vec3,
    pub start: f64,
    pub end: f64,
    pub radius_start: f64,
    pub radius_end: f64,
    pub side: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRotation {
    pub origin: Vec3,
    pub axis: Vec3,
    /// Revolutions per minute, counter-clockwise about `axis` (exclusive with `rate`).
    pub rpm: Option<f64>,
    /// Angular rate (rad/s) (exclusive with `rpm`).
    pub rate: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTranslation {
    /// Velocity (m/s) while moving.
    pub velocity: Vec3,
    /// Start of the motion (s), default 0.
    pub from: Option<f64>,
    /// End of the motion (s), default never.
    pub until: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParticles {
    pub material: String,
    /// Particles listed one by one.
    pub explicit: Option<Vec<RawExplicit>>,
    /// A simple-cubic lattice in a box.
    pub lattice: Option<RawLattice>,
    /// Random non-overlapping positions in a region.
    pub pour: Option<RawPour>,
    /// Radius (m) of every particle of this group (exclusive with `size`).
    pub radius: Option<f64>,
    /// Size distribution (exclusive with `radius`).
    pub size: Option<RawSize>,
    /// Initial velocity (m/s), default 0.
    pub velocity: Option<Vec3>,
    /// Initial angular velocity (rad/s), default 0.
    pub angular_velocity: Option<Vec3>,
    /// Initial temperature (°C), default 25.
    pub temperature: Option<f64>,
    /// Tracer tag, default 0.
    pub tracer: Option<u32>,
    /// Frozen particles never move, default false.
    pub frozen: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawExplicit {
    pub position: Vec3,
    pub velocity: Option<Vec3>,
    pub angular_velocity: Option<Vec3>,
    pub radius: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLattice {
    pub min: Vec3,
    pub max: Vec3,
    /// Lattice pitch (m), at least the largest diameter.
    pub spacing: f64,
    /// Fill at most this many sites (default: all).
    pub count: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPour {
    pub region: RawRegion,
    pub count: usize,
    /// Attempts per particle before giving up (default 1000).
    pub max_attempts: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRegion {
    #[serde(rename = "box")]
    pub box_: Option<RawBox>,
    pub cylinder: Option<RawRegionCylinder>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBox {
    pub min: Vec3,
    pub max: Vec3,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRegionCylinder {
    pub center: Vec3,
    pub axis: Vec3,
    pub radius: f64,
    pub start: f64,
    pub end: f64,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "distribution", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RawSize {
    Uniform {
        min: f64,
        max: f64,
    },
    /// Truncated to [min, max], default mean ± 3 std.
    Normal {
        mean: f64,
        std: f64,
        min: Option<f64>,
        max: Option<f64>,
    },
    /// Radii with number fractions summing to 1.
    Discrete {
        radii: Vec<f64>,
        fractions: Vec<f64>,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSink {
    pub name: String,
    pub region: RawRegion,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    /// Interval (s) between rows of `stats.csv`, default duration/100.
    pub interval: Option<f64>,
    pub trajectory: Option<RawTrajectory>,
    pub vtk: Option<RawVtk>,
    /// Wall-clock minutes between checkpoints (default 10; one is always written at the end and
    /// on interruption).
    pub checkpoint_minutes: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrajectory {
    /// Ids of the particles to track (ids are given in insertion order from 0).
    pub ids: Vec<u64>,
    /// Interval (s) between samples, default every step.
    pub interval: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawVtk {
    /// Interval (s) between frames.
    pub interval: f64,
}

/// `[probes]` (see `scenario/probes.rs` for units and defaults).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawProbes {
    /// Sampling interval (s), default a tenth of a screw revolution.
    pub interval: Option<f64>,
    /// Start of the averaging window (s), default half the duration.
    pub average_from: Option<f64>,
    pub velocity: Option<RawSlab>,
    pub temperature: Option<RawSlab>,
    pub pressure: Option<RawPressure>,
    pub rtd: Option<RawRtd>,
    pub throughput: Option<RawPlanes>,
    pub fill: Option<RawBin>,
    pub throat: Option<RawBin>,
    /// Times of the snapshot pictures (s).
    pub snapshots: Option<Vec<f64>>,
}

/// A mixing-cup slab: plane (s/D), thickness (D) and bins.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSlab {
    pub plane: Option<f64>,
    pub thickness: Option<f64>,
    /// Cross-channel bins of the velocity profile.
    pub bins: Option<i64>,
    /// Cross-channel bins of the temperature field.
    pub x_bins: Option<i64>,
    /// Depth bins of the temperature field.
    pub y_bins: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPressure {
    /// Transducer planes (s/D).
    pub planes: Option<Vec<f64>>,
    /// Transducer face diameter (m).
    pub diameter: Option<f64>,
    /// Further face diameters measured at the same planes, for the sensitivity to the face (m).
    pub compare_diameters: Option<Vec<f64>>,
    pub bins: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRtd {
    /// Crossing planes (s/D).
    pub planes: Option<Vec<f64>>,
    /// Tagging time (s).
    pub inject_at: Option<f64>,
    /// "feed_throat" and/or "screw_channel".
    pub injections: Option<Vec<String>>,
    /// Height of the feed-throat layer's centre above the barrel top (D).
    pub layer_height: Option<f64>,
    /// Thickness of the feed-throat layer (D).
    pub layer_thickness: Option<f64>,
    /// Length of the tagged channel section from s = 0 (D).
    pub channel_length: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlanes {
    /// Planes (s/D).
    pub planes: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBin {
    /// Bin size (D).
    pub bin: Option<f64>,
    /// Slab thickness (D), for the throat map.
    pub thickness: Option<f64>,
}
