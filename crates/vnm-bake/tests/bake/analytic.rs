//! LUT lengths against analytic answers: sphere chords, a cube with an off-centre spherical void,
//! nested spheres with three media; both methods at several resolutions. Errors are in voxels.

use crate::common::*;
use glam::DVec3;
use vnm_bake::{bake, LutMethod};

const C: DVec3 = DVec3::new(0.08, -0.05, 0.03);

/// Solid sphere: every chord between two surface points of a convex body lies inside it.
#[test]
fn sphere_chords() {
    let s = scene(vec![medium("ball", icosphere(C, 1.0, 4), false)]);
    for res in [12, 20] {
        for method in [LutMethod::Exact, LutMethod::Dda] {
            let b = bake(&s, &options(res, method)).unwrap();
            let pairs = sample_pairs(b.surface_voxels.len(), 3000);
            let e = lut_errors_voxels(&b, &pairs, |a, b| vec![a.distance(b)]);
            let (p50, p95, max) = (
                percentile(&e[0], 0.5),
                percentile(&e[0], 0.95),
                percentile(&e[0], 1.0),
            );
            eprintln!(
                "sphere res {res} {method}: median {p50:.4} p95 {p95:.4} max {max:.4} voxels"
            );
            match method {
                // Exact: only quantization (1e-4 voxel) and f32 endpoints.
                LutMethod::Exact => assert!(max < 0.01, "exact max error {max} voxels"),
                // DDA: endpoint voxels whose centre is outside lose up to ~1 voxel at each end.
                LutMethod::Dda => assert!(p50 < 0.7 && p95 < 1.6, "dda median {p50} p95 {p95}"),
            }
        }
    }
}

/// A cube with an off-centre spherical void: jelly length = chord in cube minus chord in sphere.
#[test]
fn cube_with_off_centre_void() {
    let (lo, hi) = (DVec3::splat(-1.0), DVec3::splat(1.0));
    let (sc, sr) = (DVec3::new(0.2, 0.1, -0.05), 0.55);
    let s = scene(vec![
        medium("jelly", cuboid(lo, hi, 6), false),
        medium("cavity", icosphere(sc, sr, 4), true),
    ]);
    // Tessellation of the sphere is ~1e-3 of its radius: far below a tenth of a voxel.
    let truth =
        |a: DVec3, b: DVec3| vec![chord_in_box(a, b, lo, hi) - chord_in_sphere(a, b, sc, sr)];
    let mut dda_mean = Vec::new();
    for res in [16, 25, 40] {
        for method in [LutMethod::Exact, LutMethod::Dda] {
            let b = bake(&s, &options(res, method)).unwrap();
            assert_eq!(b.lut.channels, 1, "the void gets no channel");
            let pairs = sample_pairs(b.surface_voxels.len(), 3000);
            let e = lut_errors_voxels(&b, &pairs, truth);
            let (p50, p95) = (percentile(&e[0], 0.5), percentile(&e[0], 0.95));
            eprintln!("cube+void res {res} {method}: median {p50:.4} p95 {p95:.4} voxels");
            match method {
                LutMethod::Exact => assert!(p95 < 0.05, "exact p95 {p95} voxels"),
                LutMethod::Dda => {
                    assert!(p95 < 2.0, "dda p95 {p95} voxels");
                    dda_mean.push(mean(&e[0]) * b.grid.voxel_size);
                }
            }
        }
    }
    // DDA converges: the world-space error shrinks as the resolution grows.
    assert!(
        dda_mean[2] < dda_mean[1] && dda_mean[1] < dda_mean[0],
        "dda mean world error does not shrink: {dda_mean:?}"
    );
}

/// Three nested spheres, three media (painter's order: outer, middle, inner).
#[test]
fn nested_spheres_three_media() {
    let radii = [1.0, 0.65, 0.3];
    let centres = [
        C,
        C + DVec3::new(0.1, 0.0, 0.05),
        C + DVec3::new(0.15, -0.1, 0.05),
    ];
    let s = scene(
        (0..3)
            .map(|k| medium(&format!("m{k}"), icosphere(centres[k], radii[k], 4), false))
            .collect(),
    );
    let truth = |a: DVec3, b: DVec3| {
        let ch: Vec<f64> = (0..3)
            .map(|k| chord_in_sphere(a, b, centres[k], radii[k]))
            .collect();
        vec![ch[0] - ch[1], ch[1] - ch[2], ch[2]]
    };
    for res in [16, 30] {
        for method in [LutMethod::Exact, LutMethod::Dda] {
            let b = bake(&s, &options(res, method)).unwrap();
            assert_eq!(b.lut.channels, 3);
            let pairs = sample_pairs(b.surface_voxels.len(), 2000);
            let e = lut_errors_voxels(&b, &pairs, truth);
            for (ch, err) in e.iter().enumerate() {
                let p95 = percentile(err, 0.95);
                eprintln!("nested res {res} {method} channel {ch}: p95 {p95:.4} voxels");
                match method {
                    LutMethod::Exact => assert!(p95 < 0.05, "exact channel {ch} p95 {p95}"),
                    LutMethod::Dda => assert!(p95 < 2.0, "dda channel {ch} p95 {p95}"),
                }
            }
        }
    }
}
