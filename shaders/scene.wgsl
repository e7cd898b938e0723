// The bake on the GPU (group 1, generated from crates/vnm-render/src/bindings.rs) and the
// accessors every pass shares.

#include "scene_bindings.wgsl"

// The LUT endpoint of surface id `id` (texel (id % width, id / width) of `surface_points`).
fn surface_point(id: u32) -> vec3<f32> {
    let width = textureDimensions(surface_points).x;
    return textureLoad(surface_points, vec2<i32>(i32(id % width), i32(id / width)), 0).xyz;
}

// Linear index of voxel `v`: x + nx (y + ny z).
fn voxel_linear(v: vec3<i32>) -> u32 {
    let d = scene.grid.dims;
    return u32(v.x) + d.x * (u32(v.y) + d.y * u32(v.z));
}
