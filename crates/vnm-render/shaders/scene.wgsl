// The bake on the GPU (group 1, generated from crates/vnm-render/src/program/bindings.rs) and the
// accessors every pass shares.

#include "scene_bindings.wgsl"

// Texel of surface id `id` in the per-surface-voxel textures: (id % width, id / width).
fn surface_texel(id: u32) -> vec2<i32> {
    let width = textureDimensions(surface_points).x;
    return vec2<i32>(i32(id % width), i32(id / width));
}

// The LUT endpoint of surface id `id`.
fn surface_point(id: u32) -> vec3<f32> {
    return textureLoad(surface_points, surface_texel(id), 0).xyz;
}

// The unit outward normal of the surface at surface id `id`'s endpoint.
fn surface_normal(id: u32) -> vec3<f32> {
    return textureLoad(surface_normals, surface_texel(id), 0).xyz;
}

// Surface id of voxel `v` (in the grid), SENTINEL when it is not a surface voxel.
fn voxel_surface_id(v: vec3<i32>) -> u32 {
    return textureLoad(voxel_ids, v, 0).r;
}
