// Surface id of a rasterised point: the voxel-to-surface-id map, with a search of the 26
// neighbours (nearest surface point) when the containing voxel is not a surface voxel.
// Used by the light pass (the VNM) and the camera pass (s_out).

@group(1) @binding(0) var<storage, read> voxel_ids: array<u32>;
@group(1) @binding(1) var<storage, read> surface_points: array<f32>;

fn voxel_linear(v: vec3<i32>) -> u32 {
    let d = frame.grid_dims;
    return u32(v.x) + d.x * (u32(v.y) + d.y * u32(v.z));
}

fn surface_point(id: u32) -> vec3<f32> {
    return vec3<f32>(surface_points[3u * id], surface_points[3u * id + 1u], surface_points[3u * id + 2u]);
}

fn surface_id(p: vec3<f32>) -> u32 {
    let dims = vec3<i32>(frame.grid_dims.xyz);
    let g = (p - frame.grid_origin.xyz) / frame.grid_origin.w;
    let v = clamp(vec3<i32>(floor(g)), vec3<i32>(0), dims - vec3<i32>(1));
    let own = voxel_ids[voxel_linear(v)];
    if (own != SENTINEL) {
        return own;
    }
    var best = SENTINEL;
    var best_d2 = 3.4e38;
    for (var dz = -1; dz <= 1; dz++) {
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                let u = v + vec3<i32>(dx, dy, dz);
                if (any(u < vec3<i32>(0)) || any(u >= dims)) {
                    continue;
                }
                let s = voxel_ids[voxel_linear(u)];
                if (s == SENTINEL) {
                    continue;
                }
                let d = surface_point(s) - p;
                let d2 = dot(d, d);
                if (d2 < best_d2) {
                    best_d2 = d2;
                    best = s;
                }
            }
        }
    }
    return best;
}
