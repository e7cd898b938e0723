//! The GPU mesh tracer (`GpuPairTracer`, shaders/mesh_trace.wgsl) against its CPU twin
//! `vnm_bake::ExactTracer`: per-channel lengths of random segments between surface points of the
//! bundled scenes and of a synthetic scene with nested, overlapping and parity-ruled media agree
//! within 1e-4 of the grid diagonal (f32 on the GPU, f64 on the CPU) for every pair; a segment
//! with more crossings than the shader keeps is flagged, never silently wrong. Open meshes (an
//! open box, the Stanford bunny bare and in resin) against the CPU's winding-lattice rule:
//! every pair the GPU does not flag agrees within the same tolerance, and the flagged share is
//! bounded.

use crate::common;

use std::sync::Arc;

use glam::{DVec3, Vec3};
use vnm_bake::{shapes, Bake, BakeOptions, LutMethod, Medium, Mesh, Scene};
use vnm_render::model::gpu_data::{
    MAX_TRACE_CROSSINGS, TRACE_ASK, TRACE_OK, TRACE_OVERFLOW, TRACE_UNCERTAIN,
};
use vnm_render::GpuPairTracer;

/// Pairs traced per scene.
const PAIRS: usize = 3000;
/// Largest disagreement allowed, as a fraction of the grid diagonal (what the tracer flags
/// beyond).
const TOLERANCE: f64 = vnm_render::model::gpu_data::TRACE_TOLERANCE;

/// A bake whose LUT is not used here: the cheap DDA one.
fn bake(scene: Scene, res: u32) -> Arc<Bake> {
    let scene = scene
        .validate(std::path::Path::new("test scene"))
        .expect("valid test scene");
    let options = BakeOptions {
        res,
        method: LutMethod::Dda,
        ..Default::default()
    };
    common::bake_once(&scene, &options)
}

fn bundled(name: &str, res: u32) -> Arc<Bake> {
    let options = BakeOptions {
        res,
        method: LutMethod::Dda,
        ..Default::default()
    };
    common::bake_bundled(name, &options)
}

/// A deterministic xorshift generator.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % n as u64) as usize
    }
}

/// `PAIRS` random pairs of distinct surface points of `bake`.
fn surface_pairs(bake: &Bake, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut rng = Rng(seed);
    let n = bake.surface_points.len();
    assert!(n > 10, "{n} surface points");
    (0..PAIRS)
        .map(|_| {
            let a = Vec3::from(bake.surface_points[rng.below(n)]);
            let b = Vec3::from(bake.surface_points[rng.below(n)]);
            (a, b)
        })
        .collect()
}

/// The CPU exact tracer's lengths of `pairs`, `channels` per pair.
fn cpu_lengths(bake: &Bake, pairs: &[(Vec3, Vec3)]) -> Vec<f64> {
    let tracer = vnm_bake::MeshTracer::from_bake(bake).expect("tracer");
    let channel_of_medium = bake.channel_of_medium();
    let exact = vnm_bake::ExactTracer::new(&tracer, &channel_of_medium);
    let channels = bake.channel_count();
    let mut scratch = Default::default();
    let mut out = vec![0.0; pairs.len() * channels];
    for (i, (a, b)) in pairs.iter().enumerate() {
        exact.lengths(
            a.as_dvec3(),
            b.as_dvec3(),
            &mut out[i * channels..(i + 1) * channels],
            &mut scratch,
        );
    }
    out
}

/// Traces `pairs` on the GPU and on the CPU: every pair exact and within the tolerance.
/// Returns the largest error, relative to the grid diagonal.
fn assert_gpu_matches_cpu(name: &str, bake: &Bake, pairs: &[(Vec3, Vec3)]) -> f64 {
    let Some(d) = common::device() else {
        return 0.0;
    };
    let tracer = GpuPairTracer::new(&d.device, &d.queue, bake).expect("GPU tracer");
    assert!(
        tracer.supports_scene(),
        "{name}: {:?}",
        tracer.unsupported_reason()
    );
    assert_eq!(tracer.channels(), bake.channel_count());
    let gpu = tracer.trace(&d.queue, pairs).expect("trace");
    let cpu = cpu_lengths(bake, pairs);
    let g = &bake.grid;
    let diagonal = g.voxel_size * DVec3::from(g.dims.map(f64::from)).length();
    let channels = tracer.channels();
    let (mut worst, mut inside, mut uncertain) = (0.0f64, 0usize, 0usize);
    for (i, pair) in pairs.iter().enumerate() {
        if gpu.status[i] == TRACE_UNCERTAIN {
            // Left to the CPU by the caller; lengths zero.
            assert!(gpu.pair(i).iter().all(|l| *l == 0.0));
            uncertain += 1;
            continue;
        }
        assert_eq!(gpu.status[i], TRACE_OK, "{name}: pair {i} {pair:?}");
        for c in 0..channels {
            let (gl, cl) = (f64::from(gpu.pair(i)[c]), cpu[i * channels + c]);
            let err = (gl - cl).abs() / diagonal;
            assert!(
                err <= TOLERANCE,
                "{name}: pair {i} {pair:?} channel {c}: GPU {gl} CPU {cl} ({err:.2e} of the diagonal)"
            );
            worst = worst.max(err);
            inside += usize::from(cl > 0.0);
        }
    }
    // The pairs must exercise the media, not only the void around them.
    assert!(
        inside > pairs.len() / 4,
        "{name}: {inside} non-zero lengths"
    );
    eprintln!(
        "{name}: {} pairs, {uncertain} left to the CPU (grazing), worst error {worst:.2e} of the diagonal",
        pairs.len()
    );
    // Grazing segments are rare: at most 2 % go back to the CPU.
    assert!(
        uncertain * 50 <= pairs.len(),
        "{name}: {uncertain} uncertain pairs"
    );
    worst
}

#[test]
fn gpu_lengths_match_the_cpu_exact_tracer_on_the_cube_with_cavity() {
    let bake = bundled("cube_cavity.glb", 24);
    let pairs = surface_pairs(&bake, 0x9e37_79b9_7f4a_7c15);
    assert_gpu_matches_cpu("cube_cavity", &bake, &pairs);
}

#[test]
fn gpu_lengths_match_the_cpu_exact_tracer_on_the_wine_bottle() {
    let bake = bundled("bottle_wine.glb", 24);
    let pairs = surface_pairs(&bake, 0x2545_f491_4f6c_dd1d);
    assert_gpu_matches_cpu("bottle_wine", &bake, &pairs);
}

fn medium(name: &str, mesh: Mesh, is_void: bool) -> Medium {
    Medium {
        name: name.into(),
        mesh,
        sigma_t: [1.0; 3],
        ior: if is_void { 1.0 } else { 1.5 },
        roughness: vnm_bake::DEFAULT_ROUGHNESS,
        scatter: vnm_bake::DEFAULT_SCATTER,
        is_void,
    }
}

/// A block holding a sphere (nested), a cube overlapping its side and poking out, a void bubble
/// in the sphere, and a cube with one flipped triangle (decided by parity) overlapping the
/// sphere: painter's order decides every overlap.
fn nested_and_overlapping() -> Scene {
    let mut flipped = shapes::cube(DVec3::new(-0.2, -0.2, -0.15), 0.3);
    flipped.triangles[3].swap(1, 2);
    Scene {
        name: "nested and overlapping".into(),
        media: vec![
            medium("block", shapes::cube(DVec3::ZERO, 1.0), false),
            medium(
                "core",
                shapes::icosphere(DVec3::new(-0.1, 0.0, 0.05), 0.3, 2),
                false,
            ),
            medium(
                "bubble",
                shapes::icosphere(DVec3::new(-0.1, 0.1, 0.05), 0.1, 1),
                true,
            ),
            medium(
                "overlap",
                shapes::cube(DVec3::new(0.45, 0.1, 0.0), 0.5),
                false,
            ),
            medium("flipped", flipped, false),
        ],
        warnings: vec![],
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
}

#[test]
fn gpu_lengths_match_the_cpu_exact_tracer_on_nested_and_overlapping_media() {
    let bake = bake(nested_and_overlapping(), 24);
    let tracer = vnm_bake::MeshTracer::from_bake(&bake).expect("tracer");
    assert!(tracer.is_parity(4), "the flipped cube is decided by parity");
    assert!(!tracer.is_parity(0) && !tracer.has_open());
    let mut pairs = surface_pairs(&bake, 0xd1b5_4a32_d192_ed03);
    // Axis-aligned segments through every medium (the exact-axis projection basis).
    for k in 0..40 {
        let y = -0.45 + 0.9 * k as f32 / 39.0;
        pairs.push((Vec3::new(-0.6, y, 0.05), Vec3::new(0.8, y, 0.05)));
        pairs.push((Vec3::new(-0.1, y, -0.6), Vec3::new(-0.1, y, 0.6)));
    }
    assert_gpu_matches_cpu("nested and overlapping", &bake, &pairs);
}

/// A row of `n` small disjoint cubes along x: one medium, `2 n` crossings along the row.
fn cube_row(n: usize) -> Scene {
    let mut mesh = Mesh {
        positions: Vec::new(),
        normals: Vec::new(),
        triangles: Vec::new(),
    };
    for k in 0..n {
        let cube = shapes::cube(DVec3::new(k as f64 * 0.05, 0.0, 0.0), 0.03);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(cube.positions);
        mesh.normals.extend(cube.normals);
        mesh.triangles
            .extend(cube.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    Scene {
        name: "cube row".into(),
        media: vec![medium("row", mesh, false)],
        warnings: vec![],
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
}

#[test]
fn too_many_crossings_are_flagged_not_wrong() {
    let n = MAX_TRACE_CROSSINGS / 2 + 4;
    let bake = bake(cube_row(n), 16);
    let Some(d) = common::device() else {
        return;
    };
    let tracer = GpuPairTracer::new(&d.device, &d.queue, &bake).expect("GPU tracer");
    let end = n as f32 * 0.05;
    let pairs = [
        // Through every cube: more crossings than the shader keeps.
        (Vec3::new(-0.1, 0.001, 0.002), Vec3::new(end, 0.001, 0.002)),
        // Through the last four only: the crossings before it are counted, not kept.
        (
            Vec3::new(end - 0.225, 0.001, 0.002),
            Vec3::new(end, 0.001, 0.002),
        ),
    ];
    let gpu = tracer.trace(&d.queue, &pairs).expect("trace");
    assert_eq!(gpu.status[0], TRACE_OVERFLOW, "overflow not flagged");
    assert!(gpu.pair(0).iter().all(|l| *l == 0.0), "{:?}", gpu.pair(0));
    assert_eq!(gpu.status[1], TRACE_OK);
    let cpu = cpu_lengths(&bake, &pairs[1..]);
    assert!(
        (f64::from(gpu.pair(1)[0]) - cpu[0]).abs() < 1e-5,
        "{:?} {cpu:?}",
        gpu.pair(1)
    );
    assert!((cpu[0] - 4.0 * 0.03).abs() < 1e-6, "{cpu:?}");
}

/// Pairs of the open-mesh tests' scenes, and most of them the GPU may leave to the CPU.
const OPEN_PAIRS: usize = 3000;

/// Open meshes: `OPEN_PAIRS` random pairs of `bake`'s surface voxels, as the light-space table
/// traces them (`PairTracer::segment`: f64 ends nudged inside, rounded to f32 for the GPU),
/// against the CPU pair tracer's rule (`ExactTracer` with winding lattices on the bake's grid,
/// changes of side located to an eighth of a voxel), whose lattices the GPU tracer builds
/// itself. Every pair the GPU does not flag is within `TOLERANCE` of the grid diagonal in every
/// channel; flagged ones carry zero lengths. Returns the flagged fraction.
fn assert_open_gpu_matches_cpu(name: &str, bake: &Bake, seed: u64) -> f64 {
    let Some(d) = common::device() else {
        return 0.0;
    };
    let tracer = GpuPairTracer::new(&d.device, &d.queue, bake).expect("GPU tracer");
    assert!(
        tracer.supports_scene(),
        "{name}: {:?}",
        tracer.unsupported_reason()
    );
    let pair_tracer = vnm_bake::PairTracer::new(bake).expect("pair tracer");
    let meshes = vnm_bake::MeshTracer::from_bake(bake).expect("tracer");
    assert!(meshes.has_open(), "{name} has no open mesh");
    let channel_of_medium = bake.channel_of_medium();
    let exact = vnm_bake::ExactTracer::bake_rule(&meshes, &channel_of_medium, &bake.grid);
    let mut rng = Rng(seed);
    let n = bake.surface_points.len();
    let segments: Vec<(DVec3, DVec3)> = (0..OPEN_PAIRS)
        .map(|_| pair_tracer.segment(rng.below(n) as u32, rng.below(n) as u32))
        .collect();
    let f32_segments: Vec<(Vec3, Vec3)> = segments
        .iter()
        .map(|(a, b)| (a.as_vec3(), b.as_vec3()))
        .collect();
    let gpu = tracer.trace(&d.queue, &f32_segments).expect("trace");
    let g = &bake.grid;
    let diagonal = g.voxel_size * DVec3::from(g.dims.map(f64::from)).length();
    let channels = tracer.channels();
    let mut scratch = Default::default();
    let mut cpu = vec![0.0; channels];
    let (mut worst, mut inside, mut asked, mut grazing) = (0.0f64, 0usize, 0usize, 0usize);
    for (i, (a, b)) in segments.iter().enumerate() {
        let status = gpu.status[i];
        if status != TRACE_OK {
            assert!(
                status == TRACE_ASK || status == TRACE_UNCERTAIN,
                "{name}: pair {i} status {status}"
            );
            assert!(gpu.pair(i).iter().all(|l| *l == 0.0));
            asked += usize::from(status == TRACE_ASK);
            grazing += usize::from(status == TRACE_UNCERTAIN);
            continue;
        }
        cpu.iter_mut().for_each(|l| *l = 0.0);
        exact.lengths(*a, *b, &mut cpu, &mut scratch);
        for (c, (g, cl)) in gpu.pair(i).iter().zip(&cpu).enumerate() {
            let (gl, cl) = (f64::from(*g), *cl);
            let err = (gl - cl).abs() / diagonal;
            assert!(
                err <= TOLERANCE,
                "{name}: pair {i} {a} -> {b} channel {c}: GPU {gl} CPU {cl} ({err:.2e} of the \
                 diagonal)"
            );
            worst = worst.max(err);
            inside += usize::from(cl > 0.0);
        }
    }
    assert!(inside > OPEN_PAIRS / 4, "{name}: {inside} non-zero lengths");
    let flagged = (asked + grazing) as f64 / OPEN_PAIRS as f64;
    eprintln!(
        "{name}: {OPEN_PAIRS} pairs, {asked} asked (TRACE_ASK), {grazing} grazing, flagged {:.2} %, \
         worst unflagged error {worst:.2e} of the diagonal",
        100.0 * flagged
    );
    flagged
}

/// A unit cube without its top face (two triangles): open, decided by its winding number.
fn open_box() -> Scene {
    let mut mesh = shapes::cube(DVec3::ZERO, 1.0);
    let top = |t: &[u32; 3]| t.iter().all(|i| mesh.positions[*i as usize].y > 0.49);
    let kept: Vec<[u32; 3]> = mesh.triangles.iter().filter(|t| !top(t)).copied().collect();
    assert_eq!(kept.len() + 2, mesh.triangles.len());
    mesh.triangles = kept;
    Scene {
        name: "open box".into(),
        media: vec![medium("open", mesh, false)],
        warnings: vec![],
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
}

#[test]
fn gpu_lengths_match_the_cpu_on_an_open_box() {
    let bake = bake(open_box(), 24);
    let flagged = assert_open_gpu_matches_cpu("open box", &bake, 0x5851_f42d_4c95_7f2d);
    // Measured 32.9 %: the mouth spans a whole face, so many pieces pass cells where the CPU
    // asks the exact tree, and the faces lie on quarter-voxel planes (the finer cells'
    // boundaries), which segments between two points of one face run along.
    assert!(flagged <= 0.40, "{flagged}");
}

fn bunny(res: u32) -> Arc<Bake> {
    let options = BakeOptions {
        res,
        lut: vnm_bake::LutMode::Light,
        ..Default::default()
    };
    common::bake_bundled("bunny_in_resin/stanford-bunny.obj", &options)
}

#[test]
fn gpu_lengths_match_the_cpu_on_the_stanford_bunny() {
    let flagged = assert_open_gpu_matches_cpu("bunny", &bunny(24), 0x2545_f491_4f6c_dd1d);
    // Measured 11.0 %: mostly pieces whose midpoint lies in a connected cell that no crossing
    // of the piece decides (the CPU asks the tree there too), then `Ask` cells near the holes.
    assert!(flagged <= 0.15, "{flagged}");
}

#[test]
fn gpu_lengths_match_the_cpu_on_the_bunny_in_resin() {
    let options = BakeOptions {
        res: 20,
        lut: vnm_bake::LutMode::Light,
        ..Default::default()
    };
    let bake = common::bake_bundled("bunny_in_resin/bunny_in_resin.toml", &options);
    let flagged = assert_open_gpu_matches_cpu("bunny in resin", &bake, 0x9e37_79b9_7f4a_7c15);
    // Measured 6.2 % (pairs in the resin around the bunny are decided by the lattice's clear
    // cells).
    assert!(flagged <= 0.10, "{flagged}");
}
