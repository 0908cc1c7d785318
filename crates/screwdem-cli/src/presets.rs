//! Built-in scenarios, compiled into the binary from `scenarios/`.

/// A named built-in scenario.
pub struct Preset {
    pub name: &'static str,
    pub description: &'static str,
    pub toml: &'static str,
}

/// The preset `screwdem run` uses without a scenario.
pub const DEFAULT: &str = "moysey2005-open";

/// All presets.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "moysey2005-open",
        description: "the paper's extruder, open discharge, 100 rpm, 20 s (Moysey & Thompson 2005, Table 1)",
        toml: include_str!("../../../scenarios/moysey2005-open.toml"),
    },
    Preset {
        name: "moysey2005-restricted",
        description: "the paper's extruder with a torpedo restricting the exit, 100 rpm, 20 s",
        toml: include_str!("../../../scenarios/moysey2005-restricted.toml"),
    },
    Preset {
        name: "screw-section",
        description: "periodic section of the conveying zone: 3 leads, 55 % fill, 100 rpm",
        toml: include_str!("../../../scenarios/screw-section.toml"),
    },
    Preset {
        name: "hopper-discharge",
        description: "HDPE pellets poured into a conical hopper, discharging through its orifice",
        toml: include_str!("../../../scenarios/hopper-discharge.toml"),
    },
    Preset {
        name: "oblique-impact",
        description: "one pellet hitting a steel plane obliquely (sliding regime)",
        toml: include_str!("../../../scenarios/oblique-impact.toml"),
    },
    Preset {
        name: "bench-bed",
        description: "20,000 paper pellets settling in a box: the whole-run benchmark",
        toml: include_str!("../../../scenarios/bench-bed.toml"),
    },
];

/// The preset called `name`.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// Names of all presets.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.name).collect()
}
