// See-through pass (compute, one invocation per output pixel): what the camera sees through the
// object along its refracted path (docs/DECISIONS.md "Seeing through"). Per object pixel, the
// path traced on the CPU (crates/vnm-render/src/view_paths.rs) gives the direction it leaves
// in, the product of its Fresnel transmittances and its length in each LUT channel, so
//   L_see = throughput * exp(-sum_c sigma_t[c] len_c) * P(exit_dir, roughness) * intensity
// with P the environment prefiltered for the surface medium's roughness (0 without an
// environment), and its weight over the VNM term 1 - scatter of the surface medium (the one
// the camera sees first: the VNM term at x_out is the whole object's, so inner media's scatter
// cannot be told apart in it).
// The environment is what a path sees, unless the frame has a ground pass: that pass shades, on
// each object pixel, what the pixel's path meets after it leaves (an opaque surface or the
// plane), and the path sees that over the environment by its weight, with an opaque surface's
// reflection of the environment added.
// Reads: camera position (w = 1 + medium), view_paths[pixel]; the environment; the ground pass's
// output; frame, media, environment and see-through uniforms.
// Writes: out_see_through (rgb L_see, alpha its weight; 0 off the object).
// CPU twin: crates/vnm-render/src/cpu/see_through.rs.

#include "common.wgsl"
#include "see_through_bindings.wgsl"
#include "env_lookup.wgsl"

// What the path of pixel `px`, leaving along unit `d`, sees for a surface of `roughness`.
fn seen_behind(px: vec2<i32>, d: vec3<f32>, roughness: f32) -> vec3<f32> {
    var sky = vec3<f32>(0.0);
    if (env.reflect != 0u || env.background != 0u) {
        sky = env_specular(d, roughness) * env.intensity;
    }
    if (seen.has_ground == 0u) {
        return sky;
    }
    let behind = textureLoad(ground, px, 0);
    return mix(sky, behind.rgb, behind.a);
}

// The environment an opaque surface the path meets reflects back along it (the ground pass
// gives its diffuse and direct light): as the environment pass has it for a surface in view.
// Left out with the ground plane, which may lie in front of the surface.
fn seen_reflection(path: ViewPath) -> vec3<f32> {
    if (path.hit_surface == NO_SURFACE || env.reflect == 0u || seen.has_plane != 0u) {
        return vec3<f32>(0.0);
    }
    var m = opaque_materials[path.hit_surface];
    m.base_color *= srgb8_to_linear(path.hit_texture);
    return opaque_environment(path.hit_normal, -path.exit_dir, m) * env.intensity;
}

@compute @workgroup_size(8, 8, 1)
fn cs_see_through(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.output_size.x || gid.y >= frame.output_size.y) {
        return;
    }
    let px = vec2<i32>(gid.xy);
    let pos = textureLoad(cam_position, px, 0);
    if (pos.w <= 0.5) {
        textureStore(out_see_through, px, vec4<f32>(0.0));
        return;
    }
    let surface = media.medium[u32(round(pos.w - 1.0))];
    let path = view_paths[gid.y * frame.output_size.x + gid.x];
    var tau = vec3<f32>(0.0);
    for (var k = 0u; k < 3u; k++) {
        let c = (path.channels >> (8u * k)) & 0xFFu;
        if (c != 0xFFu) {
            tau += media.channel_sigma_t[c].rgb * path.lengths[k];
        }
    }
    let weight = 1.0 - surface.scatter;
    var l = path.throughput * exp(-tau)
        * (seen_behind(px, path.exit_dir, surface.roughness) + seen_reflection(path));
    l = select(vec3<f32>(0.0), l, l >= vec3<f32>(0.0) & l < vec3<f32>(3.0e38));
    textureStore(out_see_through, px, vec4<f32>(l, weight));
}
