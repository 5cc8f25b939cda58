//! The glTF export's checks (feature `gltf`), shared by `crates/gltf-export/tests` and the
//! CLI's `tests/cli_gltf.rs`: the reader of a written file, the comparison with the BVH's own
//! world positions, and the outside players (Blender, three.js) that load it.

pub mod blender;
pub mod compare;
pub mod reader;
pub mod threejs;
