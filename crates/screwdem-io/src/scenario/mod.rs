//! Scenario files: TOML in, validated [`Scenario`] out, with errors that point at the key.

mod error;
mod extruder;
mod laws;
mod messages;
mod overrides;
mod placement;
pub mod probes;
pub mod raw;
mod resolve;
mod walls;

pub use error::{KeyPath, ScenarioError, Seg};
pub use extruder::{ExtruderInfo, FeedThroat};
pub use messages::did_you_mean;
pub use overrides::apply_overrides;
pub use placement::{ParticleGroup, Placement};
pub use resolve::{CELSIUS_TO_KELVIN, ContactTiming, Material, NamedLaw, OutputSpec, Scenario, WallShape, WallSpec};
