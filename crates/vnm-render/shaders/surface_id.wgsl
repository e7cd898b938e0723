// Surface id of a rasterised point: the voxel-to-surface-id map, with a search of the 26
// neighbours (nearest surface point) when the containing voxel is not a surface voxel.
// Used by the light pass (the VNM) and the camera pass (s_out).

#include "scene.wgsl"

fn surface_id(p: vec3<f32>) -> u32 {
    let dims = vec3<i32>(scene.grid.dims);
    let g = (p - scene.grid.origin) / scene.grid.voxel_size;
    let v = clamp(vec3<i32>(floor(g)), vec3<i32>(0), dims - vec3<i32>(1));
    let own = voxel_surface_id(v);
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
                let s = voxel_surface_id(u);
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
