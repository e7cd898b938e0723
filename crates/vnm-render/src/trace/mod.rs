//! Exact segment lengths on the GPU: the BVH over the media's meshes and the pair tracer.

pub(crate) mod gpu_tracer;
pub mod mesh_bvh;
