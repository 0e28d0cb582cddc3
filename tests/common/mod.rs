//! Helpers shared by the integration tests (`mod common;` in each test file that
//! needs one). Each test binary compiles its own copy and uses part of it.
#![allow(dead_code)]

pub mod kinematics;
pub mod mujoco;
pub mod procs;
pub mod python;
pub mod recording;
pub mod walks;
