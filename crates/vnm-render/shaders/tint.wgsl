// Tint pass (compute, one invocation per texel of the caster map's size; one texel in a scene
// of one object): what the other objects' coloured shadows leave of the light where it enters
// this object, the product of their transmittances at the surface point of the light-map
// texel under the texel's centre (casters.wgsl); 1 where the light map sees no surface. The
// gather weighs each tap's light by the tint over its light-map texel.
// Reads: the casters, the light map's positions. Writes: the light tint.

#include "common.wgsl"
#include "tint_targets.wgsl"
#include "casters.wgsl"

@compute @workgroup_size(8, 8, 1)
fn cs_tint(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = textureDimensions(out_tint);
    if (any(gid.xy >= size)) {
        return;
    }
    let scale = vec2<f32>(frame.light_map_size) / vec2<f32>(size);
    let t = vec2<i32>((vec2<f32>(gid.xy) + vec2<f32>(0.5)) * scale);
    var tint = vec3<f32>(1.0);
    if (casters.count > 0u) {
        let entry = textureLoad(light_position, t, 0);
        if (entry.w > 0.5) {
            tint = caster_transmittance(entry.xyz);
        }
    }
    textureStore(out_tint, vec2<i32>(gid.xy), vec4<f32>(tint, 1.0));
}
