// Ground pass (compute, one invocation per output pixel): a diffuse plane under the object's
// bounds, seen where the object does not cover the pixel, lit by the directional light through
// the object and by the environment's diffuse radiance:
//   L = albedo / pi * E (n . w_l)+ T + albedo * ambient,
//   T = Ft(entry) exp(-tau(s_enter, s_exit)) Ft(exit)
// with s_enter, x_in, Ft(entry) from the light map (the VNM) and s_exit, x_exit, Ft(exit) from the
// light-exit map at the floor point's light texel, and tau the gather's LUT lookup scaled to the
// actual chord: |x_exit - x_in| tau_LUT(s_enter, s_exit) / |p_enter - p_exit| (a light bake's
// table row s_exit at s_enter; the entry medium's sigma_t within one voxel, without a surface id
// or where the table lacks the pair). The plane fades out over its last fifth.
// Reads: camera position (coverage), light maps, light-exit maps, LUT; frame, media, ground
// uniforms. Writes: out_ground (rgb radiance, a = the plane's weight over the background) and
// out_ground_shadow (rgb T, a = 1 on the plane).
// CPU twin: crates/vnm-render/src/cpu/ground.rs.

#include "common.wgsl"
#include "scene.wgsl"
#include "lut.wgsl"
#include "ground_targets.wgsl"

// The transmittance of the light's path through the object to floor point `p`.
fn shadow_transmittance(p: vec3<f32>) -> vec3<f32> {
    let t = light_texel((frame.light_from_world * vec4<f32>(p, 1.0)).xy);
    if (t.x < 0) {
        return vec3<f32>(1.0);
    }
    let entry = textureLoad(light_position, t, 0);
    let exit = textureLoad(exit_position, t, 0);
    if (entry.w <= 0.5 || exit.w <= 0.5) {
        return vec3<f32>(1.0);
    }
    // The object must lie between the light and the floor point.
    if (dot(exit.xyz - p, frame.light_dir) <= 0.0) {
        return vec3<f32>(1.0);
    }
    let ft_in = textureLoad(light_irradiance, t, 0).a;
    let ft_out = textureLoad(exit_ft, t, 0).r;
    let s_in = textureLoad(light_vnm, t, 0).r;
    let s_out = textureLoad(exit_id, t, 0).r;
    let chord = distance(entry.xyz, exit.xyz);
    var sigma = media.medium[u32(round(entry.w - 1.0))].sigma_t;
    // The pair LUT, or a light bake's table: row s_out (its footprint holds the entry texel's
    // id, see tables/cpu_search.rs) at s_in; the entry medium's sigma_t where the table lacks it.
    if (s_in != SENTINEL && s_out != SENTINEL && s_in != s_out) {
        let stored = distance(surface_point(s_in), surface_point(s_out));
        if (stored > 0.0) {
            if (scene.lut.mode == LUT_MODE_LIGHT) {
                let read = table_tau(s_out, s_in);
                if (read.found) {
                    sigma = read.value / stored;
                }
            } else {
                sigma = lut_tau(s_in, s_out) / stored;
            }
        }
    }
    return ft_in * ft_out * exp(-sigma * chord);
}

// The plane's radiance and weight and its shadow transmittance seen through pixel `gid` (zero
// where the object covers the pixel or the ray misses the plane).
fn shade_ground(gid: vec2<u32>) -> array<vec4<f32>, 2> {
    var out = array<vec4<f32>, 2>(vec4<f32>(0.0), vec4<f32>(0.0));
    if (textureLoad(cam_position, vec2<i32>(gid), 0).w > 0.5) {
        return out;
    }
    // A plane of no size draws nothing. (This uniform test ahead of the camera ray also keeps
    // llvmpipe (Mesa, LLVM 15) from crashing on this shader; see DECISIONS.)
    if (!(ground.radius > 0.0)) {
        return out;
    }
    let size = vec2<f32>(frame.output_size);
    let uv = (vec2<f32>(gid) + vec2<f32>(0.5)) / size;
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    let near = ground.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let far = ground.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let origin = frame.camera_position;
    let dir = far.xyz / far.w - near.xyz / near.w;
    // Seen from above only, in front of the camera.
    let above = select(0.0, 1.0, origin.y > ground.height);
    let down = select(0.0, 1.0, dir.y < 0.0);
    if (above * down < 0.5) {
        return out;
    }
    let p = origin + dir * ((ground.height - origin.y) / dir.y);
    let r = distance(p.xz, ground.centre.xz);
    let fade = clamp((r - 0.8 * ground.radius) / (0.2 * ground.radius), 0.0, 1.0);
    let weight = 1.0 - fade * fade * (3.0 - 2.0 * fade);
    if (weight <= 0.0) {
        return out;
    }
    var t = vec3<f32>(1.0);
    if (ground.shadow != 0u) {
        t = shadow_transmittance(p);
    }
    let direct = frame.irradiance * max(frame.light_dir.y, 0.0) * t * (1.0 / PI);
    out[0] = vec4<f32>(ground.albedo * (direct + ground.ambient), weight);
    out[1] = vec4<f32>(t, 1.0);
    return out;
}

@compute @workgroup_size(8, 8, 1)
fn cs_ground(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.output_size.x || gid.y >= frame.output_size.y) {
        return;
    }
    let px = vec2<i32>(gid.xy);
    let shaded = shade_ground(gid.xy);
    textureStore(out_ground, px, shaded[0]);
    textureStore(out_ground_shadow, px, shaded[1]);
}
