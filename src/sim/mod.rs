//! The kinematic plant: a stand-in for the robot that integrates the commanded
//! joints (perfect tracking or a first-order lag) and gives the floating base by
//! anchoring the support sole in the world, switching the anchor at touchdown.
//! Used in-process by the scenario runner and over IPC by `sidestep fake-hw`; with
//! the fault injector (`corrupt`) and the crate's one seeded generator (`rng`).

pub mod corrupt;
mod plant;
pub mod rng;

pub use plant::{KinematicPlant, PlantSettings, Tracking};
