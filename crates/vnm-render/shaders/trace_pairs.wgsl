// The pair-trace pass: per pair of points, the exact per-channel lengths of the segment between
// them through the meshes (mesh_trace.wgsl). Layouts: crates/vnm-render/src/trace/gpu_tracer.rs.

#include "mesh_trace.wgsl"
#include "trace_pairs_bindings.wgsl"

const TRACE_GROUP_SIZE: u32 = 64u;

@compute @workgroup_size(64)
fn cs_trace_pairs(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    let i = gid.x + gid.y * groups.x * TRACE_GROUP_SIZE;
    if i >= pairs_info.pair_count {
        return;
    }
    var lengths: array<f32, MAX_TRACE_MEDIA>;
    let status = trace_segment(pairs[2u * i].xyz, pairs[2u * i + 1u].xyz, &lengths);
    let base = i * pairs_info.stride;
    for (var c = 0u; c < trace.channel_count; c++) {
        pair_out[base + c] = bitcast<u32>(lengths[c]);
    }
    pair_out[base + trace.channel_count] = status;
}
