// Ground pass (compute, one invocation per output pixel): what lies around the object, lit by
// the directional light through it and by the environment's diffuse radiance: the opaque
// surfaces of the camera G-buffer (position w = -(1 + surface)) and the ground plane under the
// object's bounds, wherever the camera ray meets it nearer than any opaque surface.
//   plane:  L = albedo / pi * E (n . w_l)+ T V + albedo * ambient
//   opaque: L = f(v, w_l) (n . w_l)+ E T V + c_diff * ambient   (glTF metallic-roughness: GGX
//           with Schlick's Fresnel from F0 = mix(0.04, base, metallic), (1 - F) c_diff / pi)
//   T = Ft(entry) exp(-tau(s_enter, s_exit)) Ft(exit)
// with s_enter, x_in, Ft(entry) from the light map (the VNM) and s_exit, x_exit, Ft(exit) from the
// light-exit map at the point's light texel, and tau the gather's LUT lookup scaled to the
// actual chord: |x_exit - x_in| tau_LUT(s_enter, s_exit) / |p_enter - p_exit| (a light bake's
// table row s_exit at s_enter; the entry medium's sigma_t within one voxel, without a surface id
// or where the table lacks the pair; object_shadow.wgsl); V the opaque surfaces' shadow map
// (opaque_light.wgsl) times the other translucent objects' coloured shadows (casters.wgsl).
// The plane fades out over its last fifth, over the opaque surface behind it if there is one.
// Reads: camera position and normal, light maps, light-exit maps, the shadow map, LUT; frame,
// media, ground uniforms, the opaque surfaces' materials. Writes: out_ground (rgb radiance, a =
// the weight over the background: 1 on an opaque surface) and out_ground_shadow (rgb T V, a = 1
// where the plane or an opaque surface is seen).
// CPU twin: crates/vnm-render/src/cpu/ground.rs.

#include "common.wgsl"
#include "scene.wgsl"
#include "lut.wgsl"
#include "ground_targets.wgsl"
#include "ggx.wgsl"
#include "opaque_light.wgsl"
#include "object_shadow.wgsl"
#include "casters.wgsl"

// The transmittance of the light's path through the object to floor point `p`.
fn shadow_transmittance(p: vec3<f32>) -> vec3<f32> {
    let q = light_ndc(p);
    let t = light_texel(q.xy);
    if (t.x < 0 || !(q.z > 0.0)) {
        return vec3<f32>(1.0);
    }
    let through = transmittance_at_texel(t);
    // The object must lie between the light and the floor point.
    if (through.hit && dot(through.exit - p, towards_light(p)) > 0.0) {
        return through.transmittance;
    }
    return vec3<f32>(1.0);
}

// The glTF metallic-roughness BRDF times (n . l) at a surface of normal `n_in` (turned to the
// viewer), seen from `v_in` and lit from `l_in`: radiance per unit perpendicular irradiance.
// Zero when the light is behind the surface; never NaN. CPU mirror: `opaque_reflectance` in
// crates/vnm-render/src/model/specular.rs.
fn opaque_reflectance(n_in: vec3<f32>, v_in: vec3<f32>, l_in: vec3<f32>, m: OpaqueMaterial) -> vec3<f32> {
    let v = normalize_or_zero(v_in);
    let l = normalize_or_zero(l_in);
    var n = normalize_or_zero(n_in);
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let n_dot_l_raw = dot(n, l);
    if (!(n_dot_l_raw > 0.0)) {
        return vec3<f32>(0.0);
    }
    let n_dot_l = min(n_dot_l_raw, 1.0);
    let n_dot_v = clamp(dot(n, v), 0.0, 1.0);
    let vl = v + l;
    var h = n;
    if (dot(vl, vl) > 1e-30) {
        h = vl * inverseSqrt(dot(vl, vl));
    }
    let n_dot_h = clamp(dot(n, h), 0.0, 1.0);
    let v_dot_h = clamp(dot(v, h), 0.0, 1.0);
    let alpha = ggx_alpha(m.roughness);
    let f0 = mix(vec3<f32>(0.04), m.base_color, m.metallic);
    let f = f0 + (vec3<f32>(1.0) - f0) * pow(1.0 - v_dot_h, 5.0);
    let c = cross(n, h);
    let specular = f * ggx_distribution(n_dot_h, dot(c, c), alpha)
        * smith_visibility(n_dot_v, n_dot_l, alpha);
    let diffuse = (vec3<f32>(1.0) - f) * (1.0 - m.metallic) * m.base_color * (1.0 / PI);
    let value = (diffuse + specular) * n_dot_l;
    // Finite and >= 0 (a NaN fails both comparisons).
    if (all(value >= vec3<f32>(0.0)) && all(value < vec3<f32>(3.0e38))) {
        return value;
    }
    return vec3<f32>(0.0);
}

// The shadow map's visibility of a point on an opaque surface of normal `n`: looked up a texel
// and a half along the normal turned to the light, so the surface does not shadow itself.
fn opaque_visibility(p: vec3<f32>, n: vec3<f32>) -> f32 {
    let texel = shadow_bias_at(p) / 1.5;
    var towards = safe_normalize(n);
    if (dot(towards, towards_light(p)) < 0.0) {
        towards = -towards;
    }
    return shadow_visibility(p + towards * (1.5 * texel));
}

// An opaque surface of material `m` at `p`, normal `n`, seen from direction `v` (towards the
// viewer): radiance (a = 1) and its T V (a = 1).
fn shade_opaque_at(p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, m: OpaqueMaterial) -> array<vec4<f32>, 2> {
    let t = shadow_transmittance(p) * opaque_visibility(p, n) * caster_transmittance(p);
    let direct = opaque_reflectance(n, v, towards_light(p), m) * frame.irradiance
        * (light_falloff(p) * t);
    let c_diff = (1.0 - m.metallic) * m.base_color;
    return array<vec4<f32>, 2>(vec4<f32>(direct + c_diff * ground.ambient, 1.0), vec4<f32>(t, 1.0));
}

// What lies around the object through pixel `gid`: the plane (where the camera ray meets it
// nearer than an opaque surface) over the opaque surface; on the object's pixels, with the
// frame's see-through paths, the opaque surface or the plane the pixel's path meets after it
// leaves (what the see-through pass shows); zero where nothing is seen.
fn shade_ground(gid: vec2<u32>) -> array<vec4<f32>, 2> {
    var out = array<vec4<f32>, 2>(vec4<f32>(0.0), vec4<f32>(0.0));
    let px = vec2<i32>(gid);
    let pos = textureLoad(cam_position, px, 0);
    let along_path = pos.w > 0.5 && ground.paths != 0u;
    // Without a path nothing reads the object's pixels.
    if (pos.w > 0.5 && !along_path) {
        return out;
    }
    let path = view_paths[select(0u, gid.y * frame.output_size.x + gid.x, along_path)];
    // How far along the ray an opaque surface is seen (< 0: none).
    var behind = -1.0;
    if (pos.w < -0.5) {
        var m = opaque_materials[u32(round(-pos.w - 1.0))];
        m.base_color *= srgb8_to_linear(textureLoad(cam_texture, px, 0).r);
        let n = textureLoad(cam_normal, px, 0).xyz;
        out = shade_opaque_at(pos.xyz, n, frame.camera_position - pos.xyz, m);
        behind = distance(frame.camera_position, pos.xyz);
    }
    if (along_path && path.hit_surface != NO_SURFACE) {
        var m = opaque_materials[path.hit_surface];
        m.base_color *= srgb8_to_linear(path.hit_texture);
        out = shade_opaque_at(path.hit_point, path.hit_normal, -path.exit_dir, m);
        behind = distance(path.exit_point, path.hit_point);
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
    let origin = select(frame.camera_position, path.exit_point, along_path);
    let dir = select(far.xyz / far.w - near.xyz / near.w, path.exit_dir, along_path);
    // Seen from above only, in front of the camera (`up`: the scene's up in the frame).
    let o_up = dot(origin, ground.up);
    let d_up = dot(dir, ground.up);
    let above = select(0.0, 1.0, o_up > ground.height);
    let down = select(0.0, 1.0, d_up < 0.0);
    if (above * down < 0.5) {
        return out;
    }
    let p = origin + dir * ((ground.height - o_up) / d_up);
    // An opaque surface nearer than the plane hides it.
    if (behind >= 0.0 && behind <= distance(origin, p)) {
        return out;
    }
    let q = p - ground.centre;
    let r = length(q - ground.up * dot(q, ground.up));
    let fade = clamp((r - 0.8 * ground.radius) / (0.2 * ground.radius), 0.0, 1.0);
    let weight = 1.0 - fade * fade * (3.0 - 2.0 * fade);
    if (weight <= 0.0) {
        return out;
    }
    var t = vec3<f32>(1.0);
    if (ground.shadow != 0u) {
        t = shadow_transmittance(p);
    }
    t = t * shadow_visibility(p) * caster_transmittance(p);
    let lit = max(dot(towards_light(p), ground.up), 0.0) * light_falloff(p);
    let direct = frame.irradiance * lit * t * (1.0 / PI);
    let plane = ground.albedo * (direct + ground.ambient);
    if (behind >= 0.0) {
        // The plane's faded edge over the opaque surface behind it.
        out[0] = vec4<f32>(mix(out[0].rgb, plane, weight), 1.0);
        out[1] = vec4<f32>(mix(out[1].rgb, t, weight), 1.0);
        return out;
    }
    out[0] = vec4<f32>(plane, weight);
    out[1] = vec4<f32>(t, 1.0);
    return out;
}

@compute @workgroup_size(8, 8, 1)
fn cs_ground(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.output_size.x || gid.y >= frame.output_size.y) {
        return;
    }
    let px = vec2<i32>(gid.xy);
    var shaded = shade_ground(gid.xy);
    // The frame's lights before this one (the weight in alpha is the same for every light).
    if (frame.light_index > 0u) {
        shaded[0] += vec4<f32>(textureLoad(previous_ground, px, 0).rgb, 0.0);
    }
    textureStore(out_ground, px, shaded[0]);
    textureStore(out_ground_shadow, px, shaded[1]);
}
