//! Throughput of the GPU mesh tracer against the CPU exact tracer (rayon) on a scene:
//! `cargo run -p vnm-render --example trace_bench -- SCENE [PAIRS] [RES]`.
//!
//! Pairs are random pairs of the bake's surface points, as the light-space table traces them
//! (`PairTracer::segment`: ends nudged a ten-thousandth of a voxel inside). Open meshes are resolved on their
//! winding lattices on both sides; the GPU flags what it leaves to the CPU (`TRACE_ASK` where
//! the CPU would ask the exact tree or f32 could decide otherwise, `TRACE_UNCERTAIN` for a
//! grazing crossing), and the bench reports that share and the throughput of the whole (GPU,
//! then the flagged pairs on the CPU), as the light-space table's build does. A scene the GPU
//! does not support (more than 16 media) is timed anyway, not exact.

use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or("usage: trace_bench SCENE [PAIRS] [RES]")?;
    let count: usize = args.get(1).map_or(Ok(100_000), |s| s.parse())?;
    let res: u32 = args.get(2).map_or(Ok(32), |s| s.parse())?;
    let scene = vnm_bake::load_scene(std::path::Path::new(path))?;
    // No LUT: only the meshes and the surface points are needed.
    let options = vnm_bake::BakeOptions {
        res,
        lut: vnm_bake::LutMode::Light,
        ..Default::default()
    };
    let bake = vnm_bake::bake(&scene, &options)?;
    let points = &bake.surface_points;
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    // The segments the light-space table traces: f64 ends nudged inside (the CPU's), rounded
    // to f32 for the GPU.
    let pair_tracer = vnm_bake::PairTracer::new(&bake)?;
    let segments: Vec<(glam::DVec3, glam::DVec3)> = (0..count)
        .map(|_| {
            let i = next(points.len()) as u32;
            pair_tracer.segment(i, next(points.len()) as u32)
        })
        .collect();
    let pairs: Vec<(Vec3, Vec3)> = segments
        .iter()
        .map(|(a, b)| (a.as_vec3(), b.as_vec3()))
        .collect();
    println!(
        "{}: {} triangles, {} surface points, {count} pairs",
        path,
        bake.mesh.triangles.len(),
        points.len()
    );

    let d = vnm_render::headless_device()?;
    let start = Instant::now();
    let mut bvh = vnm_render::trace::mesh_bvh::MeshBvh::build(&bake)?;
    let build = start.elapsed().as_secs_f64();
    if let Some(reason) = bvh.unsupported.take() {
        println!("GPU: not exact for this scene ({reason}); timing the traversal anyway");
    }
    let tracer = vnm_render::GpuPairTracer::from_bvh(&d.device, &d.queue, bvh)?;
    tracer.trace(&d.queue, &pairs[..count.min(1000)])?;
    let start = Instant::now();
    let gpu = tracer.trace(&d.queue, &pairs)?;
    let gpu_s = start.elapsed().as_secs_f64();
    let flagged: Vec<usize> = (0..count).filter(|i| gpu.status[*i] != 0).collect();
    let share = |bit: u32| {
        let n = gpu.status.iter().filter(|s| **s & bit != 0).count();
        format!("{:.2} %", 100.0 * n as f64 / count as f64)
    };
    use vnm_render::model::gpu_data::{TRACE_ASK, TRACE_OVERFLOW, TRACE_UNCERTAIN};
    println!(
        "GPU ({}): BVH and lattices {build:.3} s, {:.0} pairs/s; flagged {:.2} % (ask {}, \
         grazing {}, overflow {})",
        d.adapter.name,
        count as f64 / gpu_s,
        100.0 * flagged.len() as f64 / count as f64,
        share(TRACE_ASK),
        share(TRACE_UNCERTAIN),
        share(TRACE_OVERFLOW),
    );

    let meshes = vnm_bake::MeshTracer::from_bake(&bake)?;
    let channel_of_medium = bake.channel_of_medium();
    let start = Instant::now();
    let exact = vnm_bake::ExactTracer::bake_rule(&meshes, &channel_of_medium, &bake.grid);
    println!(
        "CPU: tracer and lattices {:.3} s",
        start.elapsed().as_secs_f64()
    );
    let channels = bake.channel_count();
    let start = Instant::now();
    let cpu: Vec<f64> = segments
        .par_chunks(256)
        .flat_map_iter(|chunk| {
            let mut scratch = vnm_bake::TraceScratch::default();
            let mut out = vec![0.0; chunk.len() * channels];
            for (k, (a, b)) in chunk.iter().enumerate() {
                exact.lengths(
                    *a,
                    *b,
                    &mut out[k * channels..(k + 1) * channels],
                    &mut scratch,
                );
            }
            out
        })
        .collect();
    let cpu_s = start.elapsed().as_secs_f64();
    println!(
        "CPU (rayon, {} threads): {:.0} pairs/s",
        rayon::current_num_threads(),
        count as f64 / cpu_s
    );
    // The GPU path as the table build runs it: every pair on the GPU, the flagged ones again on
    // the CPU.
    let redo: Vec<(glam::DVec3, glam::DVec3)> = flagged.iter().map(|i| segments[*i]).collect();
    let start = Instant::now();
    let redone: usize = redo
        .par_chunks(256)
        .map(|chunk| {
            let mut scratch = vnm_bake::TraceScratch::default();
            let mut out = vec![0.0; channels];
            for (a, b) in chunk {
                exact.lengths(*a, *b, &mut out, &mut scratch);
            }
            chunk.len()
        })
        .sum();
    let redo_s = start.elapsed().as_secs_f64();
    println!(
        "GPU + flagged on the CPU: {:.0} pairs/s ({redone} re-traced in {redo_s:.3} s)",
        count as f64 / (gpu_s + redo_s)
    );
    let worst = gpu
        .lengths
        .iter()
        .zip(&cpu)
        .zip(
            gpu.status
                .iter()
                .flat_map(|s| std::iter::repeat_n(*s, channels)),
        )
        .filter(|(_, s)| *s == 0)
        .map(|((g, c), _)| (f64::from(*g) - c).abs())
        .fold(0.0, f64::max);
    println!("largest |GPU - CPU| over unflagged pairs: {worst:.3e}");
    Ok(())
}
