// Environment pass (compute, one invocation per output pixel): the environment reflected by the
// visible surface, F(n.v) P(R, roughness) with F = 1 - Ft (the transmission's Fresnel) and P the
// prefiltered environment (split sum, docs/DECISIONS.md "Environment"), and on pixels the object does
// not cover the environment in the camera ray's direction (the background); on an opaque surface
// (position w = -(1 + surface)) the environment its metallic-roughness lobe reflects, F P(R, r)
// with Schlick's F from F0 = mix(0.04, base, metallic) (its diffuse part is the ground pass's).
// Reads: camera position (w = 1 + medium), camera normal; the environment's level 0 (the map)
// and its prefiltered levels (2D array: roughness 0.25, 0.5, 0.75, 1, then diffuse), filtered
// by a sampler that wraps in u and clamps in v; frame, media and environment uniforms.
// Writes: out_environment (rgb radiance; alpha 1 on the object and on opaque surfaces, 0 on the
// background).
// CPU twin: crates/vnm-render/src/model/env_prefilter.rs (`reflect_environment`) and cpu/environment.rs.

#include "common.wgsl"
#include "environment_bindings.wgsl"
#include "env_lookup.wgsl"

// The world direction of the camera ray through pixel `px` (centre).
fn camera_ray(px: vec2<u32>) -> vec3<f32> {
    let size = vec2<f32>(frame.output_size);
    let uv = (vec2<f32>(px) + vec2<f32>(0.5)) / size;
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    let near = env.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let far = env.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    return far.xyz / far.w - near.xyz / near.w;
}

@compute @workgroup_size(8, 8, 1)
fn cs_environment(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.output_size.x || gid.y >= frame.output_size.y) {
        return;
    }
    let px = vec2<i32>(gid.xy);
    let pos = textureLoad(cam_position, px, 0);
    if (pos.w < -0.5) {
        var l = vec3<f32>(0.0);
        if (env.reflect != 0u) {
            var m = opaque_materials[u32(round(-pos.w - 1.0))];
            m.base_color *= srgb8_to_linear(textureLoad(cam_texture, px, 0).r);
            let n = textureLoad(cam_normal, px, 0).xyz;
            l = opaque_environment(n, frame.camera_position - pos.xyz, m) * env.intensity;
        }
        textureStore(out_environment, px, vec4<f32>(l, 1.0));
        return;
    }
    if (pos.w <= 0.5) {
        var bg = vec3<f32>(0.0);
        if (env.background != 0u) {
            bg = env_level(env_uv(camera_ray(gid.xy)), 0u) * env.intensity;
        }
        textureStore(out_environment, px, vec4<f32>(bg, 0.0));
        return;
    }
    var l = vec3<f32>(0.0);
    if (env.reflect != 0u) {
        let medium = media.medium[u32(round(pos.w - 1.0))];
        let n = textureLoad(cam_normal, px, 0).xyz;
        l = reflect_environment(n, frame.camera_position - pos.xyz, medium.ior, medium.roughness)
            * env.intensity;
    }
    textureStore(out_environment, px, vec4<f32>(l, 1.0));
}
