// Shadow pass (from the light, `shadow_from_world` fitted to the whole scene: orthographic, or
// perspective from a point or spot light, or a point light's cube map: six faces in a 3 x 2
// atlas): the opaque surfaces only, each texel the height towards the light, `light_height`
// (common.wgsl), of the surface nearest the light (depth-tested), -3e38 where there is none
// (the clear value).
// Reads: the opaque surfaces' mesh. Writes: shadow height, shadow depth.
// Read by the light pass and the ground pass through `shadow_visibility` (opaque_light.wgsl).

#include "common.wgsl"

struct ShadowVaryings {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    // A cube map's face coordinates (s, t, m) of the point (`cube_face_coords`).
    @location(1) face: vec3<f32>,
}

// Instance i draws face i of a point light's cube map (`frame.shadow_cube_far` > 0), else
// instance 0 draws the map and the others nothing.
@vertex
fn vs_shadow(v: VertexIn, @builtin(instance_index) face: u32) -> ShadowVaryings {
    var out: ShadowVaryings;
    out.world = v.position;
    if (frame.shadow_cube_far > 0.0) {
        let d = v.position - frame.light_position;
        out.clip = cube_clip(face, d);
        out.face = cube_face_coords(face, d);
    } else if (face == 0u) {
        out.clip = frame.shadow_from_world * vec4<f32>(v.position, 1.0);
        out.face = vec3<f32>(0.0, 0.0, 1.0);
    } else {
        // Outside the view: the triangle is clipped away.
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
    }
    return out;
}

@fragment
fn fs_shadow(v: ShadowVaryings) -> @location(0) f32 {
    // A face keeps to its own cell of the atlas.
    if (abs(v.face.x) > v.face.z || abs(v.face.y) > v.face.z) {
        discard;
    }
    return light_height(v.world);
}
