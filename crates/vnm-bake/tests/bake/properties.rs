//! Properties of path lengths: non-negative, symmetric, never more than the segment, and
//! invariant under scaling the scene (lengths scale, nothing else changes).

use crate::common::*;
use glam::DVec3;
use proptest::prelude::*;
use vnm_bake::{bake, dda_lengths, BakeOptions, ExactTracer, LutMethod, TraceScratch};

fn nested() -> vnm_bake::Scene {
    scene(vec![
        medium(
            "outer",
            cuboid(DVec3::splat(-1.0), DVec3::splat(1.0), 3),
            false,
        ),
        medium("void", icosphere(DVec3::new(0.2, 0.0, 0.1), 0.6, 3), true),
        medium(
            "core",
            icosphere(DVec3::new(0.25, 0.05, 0.1), 0.3, 3),
            false,
        ),
    ])
}

fn point() -> impl Strategy<Value = DVec3> {
    (-1.3f64..1.3, -1.3f64..1.3, -1.3f64..1.3).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Exact lengths: >= 0, sum <= segment length, symmetric in the endpoints.
    #[test]
    fn exact_lengths_are_physical(a in point(), b in point()) {
        let s = nested();
        let set = vnm_bake::MeshTracer::from_scene(&s);
        let channels = s.channels();
        let tracer = ExactTracer::new(&set, &channels);
        let mut scratch = TraceScratch::default();
        let (mut ab, mut ba) = (vec![0.0; 2], vec![0.0; 2]);
        tracer.lengths(a, b, &mut ab, &mut scratch);
        tracer.lengths(b, a, &mut ba, &mut scratch);
        let len = a.distance(b);
        prop_assert!(ab.iter().all(|l| *l >= 0.0), "{ab:?}");
        prop_assert!(ab.iter().sum::<f64>() <= len * (1.0 + 1e-12) + 1e-12, "{ab:?} > {len}");
        for c in 0..2 {
            prop_assert!((ab[c] - ba[c]).abs() <= 1e-9 * (1.0 + len), "{ab:?} vs {ba:?}");
        }
    }
}

/// DDA lengths on a real bake's labels have the same properties.
#[test]
fn dda_lengths_are_physical() {
    let b = bake_once(&nested(), &options(16, LutMethod::Exact));
    let label_channel = b.label_channel();
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(300));
    runner
        .run(&(point(), point()), |(a, c)| {
            let (mut ac, mut ca) = (vec![0.0; 2], vec![0.0; 2]);
            dda_lengths(&b.grid, &b.labels, &label_channel, a, c, &mut ac);
            dda_lengths(&b.grid, &b.labels, &label_channel, c, a, &mut ca);
            let len = a.distance(c);
            prop_assert!(ac.iter().all(|l| *l >= 0.0));
            prop_assert!(ac.iter().sum::<f64>() <= len * (1.0 + 1e-9) + 1e-12);
            for k in 0..2 {
                prop_assert!(
                    (ac[k] - ca[k]).abs() <= 1e-9 * (1.0 + len),
                    "{ac:?} vs {ca:?}"
                );
            }
            Ok(())
        })
        .unwrap();
}

/// Every stored LUT entry: the channels' sum never exceeds the segment between the stored points.
#[test]
fn quantized_lut_never_exceeds_segment() {
    let s = nested();
    for method in [LutMethod::Dda, LutMethod::Exact] {
        let b = bake_once(&s, &options(12, method));
        let n = b.surface_voxels.len();
        for j in 0..n {
            for i in 0..=j {
                let seg = b.surface_point(i).distance(b.surface_point(j));
                let sum: f64 = (0..b.lut.channels)
                    .map(|c| b.lut.length(i, j, c) as f64)
                    .sum();
                assert!(
                    sum <= seg * (1.0 + 1e-6) + 1e-9,
                    "{method} pair ({i},{j}): {sum} > {seg}"
                );
                assert_eq!(b.lut.length(i, j, 0), b.lut.length(j, i, 0));
            }
        }
    }
}

/// Scaling the scene by 1e-4 or 1e4 scales every length and changes nothing else.
#[test]
fn scale_invariance() {
    let s = nested();
    for method in [LutMethod::Dda, LutMethod::Exact] {
        let options = options(14, method);
        let base = bake_once(&s, &options);
        for k in [1e-4, 1e4] {
            let scaled = bake_once(&s.scaled(k), &options);
            assert_eq!(scaled.grid.dims, base.grid.dims);
            assert_eq!(scaled.labels, base.labels, "{method} x{k}: labels differ");
            assert_eq!(
                scaled.surface_voxels, base.surface_voxels,
                "{method} x{k}: surface differs"
            );
            assert!((scaled.grid.voxel_size / base.grid.voxel_size / k - 1.0).abs() < 1e-9);
            // Identical up to one quantization step (rounding ties may fall either way).
            let step = base.lut.scale as f64;
            let n = base.surface_voxels.len();
            let mut worst = 0.0f64;
            for (i, j) in sample_pairs(n, 4000) {
                for c in 0..base.lut.channels {
                    let (a, b) = (
                        base.lut.length(i, j, c) as f64,
                        scaled.lut.length(i, j, c) as f64 / k,
                    );
                    worst = worst.max((a - b).abs() / step);
                }
            }
            assert!(
                worst <= 1.001,
                "{method} x{k}: lengths differ by {worst} quantization steps"
            );
        }
    }
}

/// Quantization: every U16 and U8 entry is within one step (`scale`) of the unquantized exact
/// length between the same (nudged) endpoints; one U16 step is under 0.001 voxel at res 14.
#[test]
fn quantization_error_is_at_most_one_step() {
    let s = nested();
    let set = vnm_bake::MeshTracer::from_scene(&s);
    let channels = s.channels();
    let tracer = ExactTracer::new(&set, &channels);
    let mut scratch = TraceScratch::default();
    for format in [vnm_bake::LutFormat::U16, vnm_bake::LutFormat::U8] {
        let options = BakeOptions {
            format,
            ..options(14, LutMethod::Exact)
        };
        let b = bake_once(&s, &options);
        let step = b.lut.scale as f64;
        assert!((step - b.grid.diagonal() / format.max_value() as f64).abs() < 1e-6 * step);
        let nudged = |i: usize| {
            b.surface_point(i)
                - glam::Vec3::from(b.surface_normals[i]).as_dvec3() * (b.grid.voxel_size * 1e-4)
        };
        let mut worst = 0.0f64;
        for (i, j) in sample_pairs(b.surface_voxels.len(), 3000) {
            let mut exact = vec![0.0; 2];
            tracer.lengths(nudged(i), nudged(j), &mut exact, &mut scratch);
            for (c, e) in exact.iter().enumerate() {
                worst = worst.max((b.lut.length(i, j, c) as f64 - e).abs() / step);
            }
        }
        eprintln!(
            "{format:?}: worst error {worst:.3} steps of {:.2e} voxels",
            step / b.grid.voxel_size
        );
        assert!(
            worst <= 1.0 + 1e-3,
            "{format:?}: an entry is {worst} steps off"
        );
    }
}

/// A progress sink reports nothing before the LUT starts and every pair once it is done.
#[test]
fn progress_sink_counts_every_pair() {
    let sink = std::sync::Arc::new(vnm_bake::BakeProgress::default());
    assert_eq!(sink.fraction(), None);
    let options = BakeOptions {
        res: 10,
        progress_sink: Some(sink.clone()),
        ..Default::default()
    };
    bake(&nested(), &options).unwrap();
    assert_eq!(sink.fraction(), Some(1.0));
}
