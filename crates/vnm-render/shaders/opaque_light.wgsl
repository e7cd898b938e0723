// What the opaque surfaces do to the light: the shadow map's visibility of a point (1 lit, 0
// behind an opaque surface as seen from the light). The including shader binds `shadow_height`
// (Slot::ShadowHeight). Mirrored on the CPU by `cpu::opaque::shadow_visibility`.

// Texel of the shadow map under world point `p`, or (-1, -1) outside the map (or behind a
// point or spot light).
fn shadow_texel(p: vec3<f32>) -> vec2<i32> {
    var c = frame.shadow_from_world * vec4<f32>(p, 1.0);
    if (frame.shadow_cube_far > 0.0) {
        let d = p - frame.light_position;
        c = cube_clip(cube_face(d), d);
    }
    if (!(c.w > 0.0)) {
        return vec2<i32>(-1);
    }
    let q = c.xy / c.w;
    let size = f32(frame.shadow_map_size);
    let t = floor(vec2<f32>(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * size);
    if (any(t < vec2<f32>(0.0)) || any(t >= vec2<f32>(size))) {
        return vec2<i32>(-1);
    }
    return vec2<i32>(t);
}

// 1 where no opaque surface lies more than `shadow_bias_at(p)` above `p` towards the light, 0
// where one does. Without opaque surfaces, 1.
fn shadow_visibility(p: vec3<f32>) -> f32 {
    if (frame.opaque_count == 0u) {
        return 1.0;
    }
    let t = shadow_texel(p);
    if (t.x < 0) {
        return 1.0;
    }
    let occluder = textureLoad(shadow_height, t, 0).r;
    return select(1.0, 0.0, occluder > light_height(p) + shadow_bias_at(p));
}
