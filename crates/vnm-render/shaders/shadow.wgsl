// Shadow pass (from the light, `shadow_from_world` fitted to the whole scene: orthographic, or
// perspective from a point or spot light): the opaque surfaces only, each texel the height
// towards the light, `light_height` (common.wgsl), of the surface nearest the light (depth-tested), -3e38 where there is none (the clear value).
// Reads: the opaque surfaces' mesh. Writes: shadow height, shadow depth.
// Read by the light pass and the ground pass through `shadow_visibility` (opaque_light.wgsl).

#include "common.wgsl"

@vertex
fn vs_shadow(v: VertexIn) -> Varyings {
    return transform_vertex(v, frame.shadow_from_world);
}

@fragment
fn fs_shadow(v: Varyings) -> @location(0) f32 {
    return light_height(v.world);
}
