// The `raymarch` baseline's tau (part of gather.wgsl): the label volume's sigma_t along a
// segment.

fn label_sigma(v: vec3<i32>) -> vec3<f32> {
    let label = textureLoad(labels, v, 0).r;
    if (label == 0u) {
        return vec3<f32>(0.0);
    }
    return media.medium[label - 1u].sigma_t;
}

// Amanatides-Woo DDA through the label volume from a to b: sum of sigma_t * length per voxel;
// with `frame.raymarch_steps` = n > 0, n equal midpoint steps instead.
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
        // Fixed step count: n equal steps over the clipped segment, label at each midpoint.
        let dt = (t1 - t0) / f32(steps);
        var acc = vec3<f32>(0.0);
        for (var i = 0u; i < steps; i++) {
            let q = g0 + dir * (t0 + (f32(i) + 0.5) * dt);
            acc += label_sigma(clamp(vec3<i32>(floor(q)), vec3<i32>(0), hi));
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
        tau += label_sigma(v) * (max(t_next - t, 0.0) * vs);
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
