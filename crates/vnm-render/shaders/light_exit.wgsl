// Light exit pass (MRT, the light camera, depth reversed so the nearest fragment is
// the one farthest from the light): where each light ray leaves the object. Its Fresnel
// transmittance, surface id and position, for the ground's coloured shadow (ground.wgsl).
// Reads: mesh, voxel ids, surface points. Writes: exit Ft, exit surface id, exit position, depth.

#include "common.wgsl"
#include "surface_id.wgsl"

struct ExitOut {
    // r: Ft(eta, w_l) at the exit surface (the same function as at the entry)
    @location(0) ft: vec4<f32>,
    // surface id of the exit point, SENTINEL where the light sees no surface
    @location(1) id: u32,
    // xyz: world position, w: 1 + medium index (0 where there is no surface)
    @location(2) position: vec4<f32>,
}

@vertex
fn vs_light_exit(v: VertexIn) -> Varyings {
    var out = transform_vertex(v, frame.light_from_world);
    // Depth 1 - z/w (w = 1 for the orthographic camera), so the depth test keeps the farthest
    // surface.
    out.clip.z = out.clip.w - out.clip.z;
    return out;
}

@fragment
fn fs_light_exit(v: Varyings) -> ExitOut {
    let n = safe_normalize(v.normal);
    let eta = media.medium[v.medium].ior;
    var out: ExitOut;
    out.ft = vec4<f32>(fresnel_transmittance(eta, dot(n, towards_light(v.world))), 0.0, 0.0, 1.0);
    out.id = surface_id(v.world);
    out.position = vec4<f32>(v.world, f32(v.medium + 1u));
    return out;
}
