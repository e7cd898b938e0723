// Light pass (MRT, the light camera: orthographic, or perspective from a point or spot light):
// irradiance map, Voxel Number Map, light-space position. Reads: mesh, voxel ids, surface
// points, the opaque surfaces' shadow map. Writes: irradiance (zero behind an opaque surface),
// vnm, position, depth.

#include "common.wgsl"
#include "surface_id.wgsl"
#include "light_targets.wgsl"
#include "opaque_light.wgsl"

struct LightOut {
    // rgb: E = Ft(eta, w_l) |N . w_l| I falloff (paper Eq. 2); a: Ft(eta, w_l), used by the
    // gather (which applies the falloff at each tap); both times the shadow map's visibility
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
    let w_l = towards_light(v.world);
    let eta = media.medium[v.medium].ior;
    let ft = fresnel_transmittance(eta, dot(n, w_l));
    var out: LightOut;
    // Behind an opaque surface, no light enters: both E and the Ft the gather weighs are 0.
    let ft_lit = shadow_visibility(v.world) * ft;
    let e = ft_lit * abs(dot(n, w_l)) * light_falloff(v.world);
    out.irradiance = vec4<f32>(e * frame.irradiance.rgb, ft_lit);
    out.vnm = surface_id(v.world);
    out.position = vec4<f32>(v.world, f32(v.medium + 1u));
    return out;
}
