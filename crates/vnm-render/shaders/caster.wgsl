// Caster pass (compute, one invocation per light-map texel): this object's caster map, what
// the other objects' frames read of its coloured shadow (casters.wgsl): rgb the transmittance
// of the light's ray through the object at the texel (object_shadow.wgsl), alpha the height
// towards the light (`light_height`) of where it leaves; 1 and -3e38 where the ray misses.
// Reads: the light maps and light-exit maps, the bake's LUT. Writes: the caster map.

#include "common.wgsl"
#include "scene.wgsl"
#include "lut.wgsl"
#include "caster_targets.wgsl"
#include "object_shadow.wgsl"

@compute @workgroup_size(8, 8, 1)
fn cs_caster(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (any(gid.xy >= frame.light_map_size)) {
        return;
    }
    let t = vec2<i32>(gid.xy);
    let through = transmittance_at_texel(t);
    var out = vec4<f32>(1.0, 1.0, 1.0, -3.0e38);
    if (through.hit) {
        out = vec4<f32>(through.transmittance, light_height(through.exit));
    }
    textureStore(out_caster, t, out);
}
