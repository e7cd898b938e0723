// The `raymarch` baseline's tau (part of gather.wgsl): sigma_t integrated along a segment
// through the ray-march's volumes (crates/vnm-render/src/model/raymarch_field.rs): a cell code
// per voxel (its label, or RAYMARCH_MIXED where a medium's surface may pass through it) and
// each medium's signed distance at the voxel corners, four media per texel.
// CPU twin: crates/vnm-render/src/cpu/raymarch.rs.

fn label_sigma(label: u32) -> vec3<f32> {
    if (label == 0u) {
        return vec3<f32>(0.0);
    }
    return media.medium[label - 1u].sigma_t;
}

// The eight corners of voxel `cell` in field layer `layer` (media 4 layer .. 4 layer + 3), in
// quantization steps from each surface (negative inside), x fastest.
fn layer_corners(cell: vec3<i32>, layer: u32) -> array<vec4<f32>, 8> {
    let base = cell + vec3<i32>(0, 0, i32(layer * (scene.grid.dims.z + 1u)));
    let zero = vec4<f32>(f32(FIELD_ZERO));
    var c: array<vec4<f32>, 8>;
    for (var k = 0; k < 8; k++) {
        let at = base + vec3<i32>(k & 1, (k >> 1u) & 1, k >> 2u);
        c[k] = vec4<f32>(textureLoad(raymarch_field, at, 0)) - zero;
    }
    return c;
}

// Trilinear interpolation of `c` at f in [0, 1]^3.
fn trilinear(c: array<vec4<f32>, 8>, f: vec3<f32>) -> vec4<f32> {
    let x00 = c[0] + (c[1] - c[0]) * f.x;
    let x10 = c[2] + (c[3] - c[2]) * f.x;
    let x01 = c[4] + (c[5] - c[4]) * f.x;
    let x11 = c[6] + (c[7] - c[6]) * f.x;
    let y0 = x00 + (x10 - x00) * f.y;
    let y1 = x01 + (x11 - x01) * f.y;
    return y0 + (y1 - y0) * f.z;
}

// The last medium of layer `layer` whose distance `d` says inside: (its sigma_t, 1), or
// (0, 0) when there is none.
fn layer_sigma(d: vec4<f32>, layer: u32) -> vec4<f32> {
    for (var c = 3; c >= 0; c--) {
        let m = layer * 4u + u32(c);
        if (m < scene.raymarch.media && d[c] < FIELD_INSIDE_BELOW_STEPS) {
            return vec4<f32>(media.medium[m].sigma_t, 1.0);
        }
    }
    return vec4<f32>(0.0);
}

// Where grid point q lies in voxel `cell`, in [0, 1]^3.
fn in_cell(cell: vec3<i32>, q: vec3<f32>) -> vec3<f32> {
    return clamp(q - vec3<f32>(cell), vec3<f32>(0.0), vec3<f32>(1.0));
}

// sigma_t at grid point q of mixed voxel `cell`: the last medium (painter's order) whose
// interpolated distance says inside, as the bake's labels decide a voxel centre.
fn mixed_sigma(cell: vec3<i32>, q: vec3<f32>) -> vec3<f32> {
    let f = in_cell(cell, q);
    for (var layer = i32(scene.raymarch.layers) - 1; layer >= 0; layer--) {
        let s = layer_sigma(trilinear(layer_corners(cell, u32(layer)), f), u32(layer));
        if (s.w > 0.0) {
            return s.xyz;
        }
    }
    return vec3<f32>(0.0);
}

// sum of sigma_t over MIXED_VOXEL_SAMPLES midpoints of the chord [t, t + chord] of mixed voxel
// `v` along g0 + dir * t (one field layer: its corners read once).
fn mixed_chord(v: vec3<i32>, g0: vec3<f32>, dir: vec3<f32>, t: f32, chord: f32) -> vec3<f32> {
    let dt = chord / f32(MIXED_VOXEL_SAMPLES);
    var acc = vec3<f32>(0.0);
    if (scene.raymarch.layers == 1u) {
        let c = layer_corners(v, 0u);
        for (var j = 0u; j < MIXED_VOXEL_SAMPLES; j++) {
            let q = g0 + dir * (t + (f32(j) + 0.5) * dt);
            acc += layer_sigma(trilinear(c, in_cell(v, q)), 0u).xyz;
        }
    } else {
        for (var j = 0u; j < MIXED_VOXEL_SAMPLES; j++) {
            acc += mixed_sigma(v, g0 + dir * (t + (f32(j) + 0.5) * dt));
        }
    }
    return acc;
}

// sigma_t at grid point q (inside the grid).
fn field_sigma(q: vec3<f32>) -> vec3<f32> {
    let hi = vec3<i32>(scene.grid.dims) - vec3<i32>(1);
    let cell = clamp(vec3<i32>(floor(q)), vec3<i32>(0), hi);
    let code = textureLoad(raymarch_cells, cell, 0).r;
    if (code != RAYMARCH_MIXED) {
        return label_sigma(code);
    }
    return mixed_sigma(cell, q);
}

// tau from a to b. With `frame.raymarch_steps` = n > 0: n equal steps over the segment (clipped
// to the grid), sigma_t at each midpoint. With 0: an Amanatides-Woo DDA over the voxels,
// sigma_t * length in each voxel no surface crosses, MIXED_VOXEL_SAMPLES midpoint samples of
// the fields over its chord in each other one.
fn tau_raymarch(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    let vs = scene.grid.voxel_size;
    let dims_u = scene.grid.dims;
    let dims = vec3<f32>(dims_u);
    let g0 = (a - scene.grid.origin) / vs;
    let g1 = (b - scene.grid.origin) / vs;
    let d = g1 - g0;
    let len = length(d);
    if (!(len > 0.0)) {
        return vec3<f32>(0.0);
    }
    let dir = d / len;
    var t0 = 0.0;
    var t1 = len;
    for (var k = 0; k < 3; k++) {
        if (abs(dir[k]) < 1e-12) {
            if (g0[k] < 0.0 || g0[k] > dims[k]) {
                return vec3<f32>(0.0);
            }
        } else {
            let ta = (0.0 - g0[k]) / dir[k];
            let tb = (dims[k] - g0[k]) / dir[k];
            t0 = max(t0, min(ta, tb));
            t1 = min(t1, max(ta, tb));
        }
    }
    if (t0 >= t1) {
        return vec3<f32>(0.0);
    }
    let hi = vec3<i32>(dims_u) - vec3<i32>(1);
    let steps = frame.raymarch_steps;
    if (steps > 0u) {
        let dt = (t1 - t0) / f32(steps);
        var acc = vec3<f32>(0.0);
        for (var i = 0u; i < steps; i++) {
            acc += field_sigma(g0 + dir * (t0 + (f32(i) + 0.5) * dt));
        }
        return acc * (dt * vs);
    }
    let p = g0 + dir * t0;
    var v = clamp(vec3<i32>(floor(p)), vec3<i32>(0), hi);
    var step = vec3<i32>(0);
    var t_max = vec3<f32>(3.4e38);
    var t_delta = vec3<f32>(3.4e38);
    for (var k = 0; k < 3; k++) {
        if (abs(dir[k]) >= 1e-12) {
            if (dir[k] > 0.0) {
                step[k] = 1;
                t_max[k] = t0 + (f32(v[k] + 1) - p[k]) / dir[k];
            } else {
                step[k] = -1;
                t_max[k] = t0 + (f32(v[k]) - p[k]) / dir[k];
            }
            t_delta[k] = abs(1.0 / dir[k]);
        }
    }
    var tau = vec3<f32>(0.0);
    var t = t0;
    let max_steps = dims_u.x + dims_u.y + dims_u.z + 3u;
    for (var i = 0u; i < max_steps; i++) {
        let t_next = min(min(t_max.x, t_max.y), min(t_max.z, t1));
        let chord = max(t_next - t, 0.0);
        let code = textureLoad(raymarch_cells, v, 0).r;
        if (code != RAYMARCH_MIXED) {
            tau += label_sigma(code) * (chord * vs);
        } else {
            tau += mixed_chord(v, g0, dir, t, chord) * (chord / f32(MIXED_VOXEL_SAMPLES) * vs);
        }
        if (t_next >= t1) {
            break;
        }
        var axis = 2;
        if (t_max.x <= t_max.y && t_max.x <= t_max.z) {
            axis = 0;
        } else if (t_max.y <= t_max.z) {
            axis = 1;
        }
        v[axis] += step[axis];
        t_max[axis] += t_delta[axis];
        if (v[axis] < 0 || v[axis] >= i32(dims_u[axis])) {
            break;
        }
        t = t_next;
    }
    return tau;
}
