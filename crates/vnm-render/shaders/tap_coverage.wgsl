// Coverage pass (compute, one thread per block of 2^coverage_level light-map texels): what the
// gather's coverage-weighted taps read (crates/vnm-render/src/model/tap_coverage.rs). Per block: the
// share of its texels on the object, that share times their mean Ft, and that share times their
// mean light NDC position (texels past the map's edge count as off the object).
// Reads: the VNM and the irradiance map. Writes: the coverage map.
// CPU twin: `tap_coverage::coverage_map` (the same sums in the same order).

#include "common.wgsl"
#include "tap_coverage_targets.wgsl"

@compute @workgroup_size(8, 8, 1)
fn cs_coverage(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (any(gid.xy >= textureDimensions(out_coverage))) {
        return;
    }
    let block = 1u << frame.coverage_level;
    let size = frame.light_map_size;
    var acc = vec4<f32>(0.0);
    for (var dy = 0u; dy < block; dy++) {
        for (var dx = 0u; dx < block; dx++) {
            let t = gid.xy * block + vec2<u32>(dx, dy);
            if (any(t >= size)) {
                continue;
            }
            if (textureLoad(light_vnm, t, 0).r == SENTINEL) {
                continue;
            }
            let ft = textureLoad(light_irradiance, t, 0).a;
            let x = (f32(t.x) + 0.5) / f32(size.x) * 2.0 - 1.0;
            let y = 1.0 - (f32(t.y) + 0.5) / f32(size.y) * 2.0;
            acc += vec4<f32>(1.0, ft, x, y);
        }
    }
    textureStore(out_coverage, gid.xy, acc / f32(block * block));
}
