//! `sidestep demo`: the service graph (fake-hw or the MuJoCo HAL) started as child
//! processes, and the MuJoCo figures against the in-process scenario run. It sits
//! above both `service` and `scenario`, the only module that uses both.

pub mod mujoco_batch;
pub mod mujoco_figures;
pub mod mujoco_graph;
pub mod mujoco_zmp_figure;
mod process;
mod run;
pub mod walk_report;

pub use run::{
    run_demo, run_mujoco_demo, DemoOptions, DemoReport, MujocoDemoOptions, MujocoDemoReport,
};
