//! Configuration: typed, validated once at start-up, then frozen.
//!
//! `load_controller_config` reads `config/coman.toml`, resolves the URDF next to it,
//! builds the kinematic model and reports **every** problem it finds (file, key,
//! reason) before anything runs. Nothing here is used after start-up.

mod keys;
mod problems;
pub mod schema;
mod validate;

pub use problems::{ConfigError, Problem};
pub use schema::ControllerConfig;
pub use validate::{load_controller_config, LoadedConfig, MAX_OBSTACLES_LIMIT, SEGMENT_PARTS};

/// The controller config shipped with the crate.
pub fn default_config_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/coman.toml")
}
