//! One module per top-level subcommand.

pub mod audio;
pub mod bvh;
pub mod dataset;
pub mod model;
pub mod render;
