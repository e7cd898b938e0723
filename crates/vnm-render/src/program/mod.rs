//! What the GPU runs: binding tables, shader sources and their includes.

pub(crate) mod bindings;
pub(crate) mod pipelines;
pub mod shaders;
pub(crate) mod slots;
