// Camera pass (G-buffer): the nearest surface from the camera, the translucent object's exterior
// or an opaque surface (vertices with OPAQUE_FLAG), depth-tested together.
// Reads: mesh, voxel ids, surface points, the opaque surfaces' textures. Writes: position,
// normal, surface id, base-colour texture, depth.

#include "common.wgsl"
#include "surface_id.wgsl"
#include "opaque_texture.wgsl"

struct CameraOut {
    // xyz: world position x_out, w: 1 + medium index, -(1 + opaque surface index), 0 = none
    @location(0) position: vec4<f32>,
    // xyz: unit shading normal
    @location(1) normal: vec4<f32>,
    // s_out, SENTINEL when no surface voxel is found
    @location(2) id: u32,
    // an opaque surface's base-colour texture, sRGB-encoded RGBA8 (0xFFFFFFFF, white, without
    // one and on the object)
    @location(3) texture: u32,
}

@vertex
fn vs_camera(v: VertexIn) -> Varyings {
    return transform_vertex(v, frame.clip_from_world);
}

@fragment
fn fs_camera(v: Varyings) -> CameraOut {
    var out: CameraOut;
    let duv_dx = dpdx(v.uv);
    let duv_dy = dpdy(v.uv);
    out.normal = vec4<f32>(safe_normalize(v.normal), 1.0);
    out.texture = 0xFFFFFFFFu;
    if ((v.medium & OPAQUE_FLAG) != 0u) {
        let surface = v.medium & ~OPAQUE_FLAG;
        out.position = vec4<f32>(v.world, -f32(surface + 1u));
        out.id = SENTINEL;
        out.texture = linear_to_srgb8(opaque_texel(surface, v.uv, duv_dx, duv_dy).rgb);
        return out;
    }
    out.position = vec4<f32>(v.world, f32(v.medium + 1u));
    out.id = surface_id(v.world);
    return out;
}
