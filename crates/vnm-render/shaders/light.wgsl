// Light pass (MRT, orthographic light camera): irradiance map, Voxel Number Map, light-space
// position. Reads: mesh, voxel ids, surface points. Writes: irradiance, vnm, position, depth.

#include "common.wgsl"
#include "surface_id.wgsl"

struct LightOut {
    // rgb: E = Ft(eta, w_l) |N . w_l| I (paper Eq. 2); a: Ft(eta, w_l), used by the gather
    @location(0) irradiance: vec4<f32>,
    // surface id, SENTINEL where the light sees no surface
    @location(1) vnm: u32,
    // xyz: world position, w: 1 + medium index (0 where there is no surface)
    @location(2) position: vec4<f32>,
}

@vertex
fn vs_light(v: VertexIn) -> Varyings {
    return transform_vertex(v, frame.light_from_world);
}

@fragment
fn fs_light(v: Varyings) -> LightOut {
    let n = safe_normalize(v.normal);
    let w_l = frame.light_dir;
    let eta = media.medium[v.medium].ior;
    let ft = fresnel_transmittance(eta, dot(n, w_l));
    var out: LightOut;
    out.irradiance = vec4<f32>(ft * abs(dot(n, w_l)) * frame.irradiance.rgb, ft);
    out.vnm = surface_id(v.world);
    out.position = vec4<f32>(v.world, f32(v.medium + 1u));
    return out;
}
