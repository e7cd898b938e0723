// Caster pass (compute, one invocation per caster-map texel, the light map's or every other
// one past MAX_CASTER_SIDE): this object's caster map, what the other objects' frames read of
// its coloured shadow (casters.wgsl): rgb the transmittance of the light's ray through the
// object at the light-map texel under the texel's centre (object_shadow.wgsl), alpha the
// height towards the light (`light_height`) of where it leaves; 1 and -3e38 where it misses.
// Reads: the light maps and light-exit maps, the bake's LUT. Writes: the caster map.

#include "common.wgsl"
#include "scene.wgsl"
#include "lut.wgsl"
#include "caster_targets.wgsl"
#include "object_shadow.wgsl"

@compute @workgroup_size(8, 8, 1)
fn cs_caster(@builtin(global_invocation_id) gid: vec3<u32>) {
    let side = textureDimensions(out_caster);
    if (any(gid.xy >= side)) {
        return;
    }
    let scale = vec2<f32>(frame.light_map_size) / vec2<f32>(side);
    let t = vec2<i32>((vec2<f32>(gid.xy) + vec2<f32>(0.5)) * scale);
    let through = transmittance_at_texel(t);
    var out = vec4<f32>(1.0, 1.0, 1.0, -3.0e38);
    if (through.hit) {
        out = vec4<f32>(through.transmittance, light_height(through.exit));
    }
    textureStore(out_caster, vec2<i32>(gid.xy), out);
}
