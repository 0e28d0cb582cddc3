//! Configuration: typed, validated once at start-up, then frozen.
//!
//! `load_controller_config` reads `config/robots/coman.toml`, resolves the URDF next to it,
//! builds the kinematic model and reports **every** problem it finds (file, key,
//! reason) before anything runs. The scenario files (`gait::load_scenario`) go
//! through the same loader (`loader.rs`) and the same problem type. Nothing here
//! is used after start-up.

mod key_path;
pub(crate) mod loader;
mod problems;
pub mod schema;
mod schema_shape;
mod validate;

pub(crate) use problems::{read_text, Problems};
pub use problems::{ConfigError, Problem};
pub use schema::ControllerConfig;
pub use validate::{load_controller_config, LoadedConfig, MAX_OBSTACLES_LIMIT, SEGMENT_PARTS};

/// The controller config shipped with the crate.
pub fn default_config_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/robots/coman.toml")
}
