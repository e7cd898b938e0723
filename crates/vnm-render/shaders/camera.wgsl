// Camera pass (G-buffer): the nearest surface from the camera, the translucent object's exterior
// or an opaque surface (vertices with OPAQUE_FLAG), depth-tested together.
// Reads: mesh, voxel ids, surface points. Writes: position, normal, surface id, depth.

#include "common.wgsl"
#include "surface_id.wgsl"

struct CameraOut {
    // xyz: world position x_out, w: 1 + medium index, -(1 + opaque surface index), 0 = none
    @location(0) position: vec4<f32>,
    // xyz: unit shading normal
    @location(1) normal: vec4<f32>,
    // s_out, SENTINEL when no surface voxel is found
    @location(2) id: u32,
}

@vertex
fn vs_camera(v: VertexIn) -> Varyings {
    return transform_vertex(v, frame.clip_from_world);
}

@fragment
fn fs_camera(v: Varyings) -> CameraOut {
    var out: CameraOut;
    out.normal = vec4<f32>(safe_normalize(v.normal), 1.0);
    if ((v.medium & OPAQUE_FLAG) != 0u) {
        out.position = vec4<f32>(v.world, -f32((v.medium & ~OPAQUE_FLAG) + 1u));
        out.id = SENTINEL;
        return out;
    }
    out.position = vec4<f32>(v.world, f32(v.medium + 1u));
    out.id = surface_id(v.world);
    return out;
}
