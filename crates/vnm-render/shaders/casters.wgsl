// The other translucent objects' coloured shadows on this object's frame
// (crates/vnm-render/src/objects): each caster's map holds, per texel of its light map, the
// transmittance of the light's ray through it and the height towards the light where the ray
// leaves it. A point farther from the light than that exit takes the texel's transmittance.
// The including shader binds `casters` (Casters) and `caster_maps` (texture_2d_array<f32>).
// CPU twin: `objects::casters::caster_transmittance`.

// The product of the transmittances of the casters between point `p` (this frame) and the
// frame's light; 1 without casters.
fn caster_transmittance(p: vec3<f32>) -> vec3<f32> {
    var t = vec3<f32>(1.0);
    for (var i = 0u; i < min(casters.count, MAX_CASTERS); i++) {
        let c = casters.casters[frame.light_index * MAX_CASTERS + i];
        let side = vec2<f32>(f32(c.side));
        let q = (c.caster_from_here * vec4<f32>(p, 1.0)).xyz;
        let clip = c.light_from_caster * vec4<f32>(q, 1.0);
        if (!(clip.w > 0.0)) {
            continue;
        }
        let ndc = clip.xy / clip.w;
        let texel = floor(vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * side);
        if (any(texel < vec2<f32>(0.0)) || any(texel >= side)) {
            continue;
        }
        let m = textureLoad(caster_maps, vec2<i32>(texel), i32(c.layer), 0);
        var height = -distance(q, c.light_position);
        if (c.light_type == LIGHT_DIRECTIONAL) {
            height = dot(q, c.light_dir);
        }
        // The caster's exit lies between the light and the point (a thousandth of its
        // distance from the light's reference as a margin).
        if (m.a > height + 1e-4 * max(abs(height), 1.0)) {
            t *= m.rgb;
        }
    }
    return t;
}
