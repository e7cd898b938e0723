//! A real scan: the Stanford bunny (assets/bunny_in_resin/stanford-bunny.obj, 69,451 triangles;
//! see assets/bunny_in_resin/README.md for its source and terms), open where the scanner could not see (holes
//! in its base). Its `exact` LUT against brute-force winding truth (tests/common/winding_truth.rs,
//! every triangle's solid angle at every sample).

use std::path::Path;

use crate::common::winding_truth::{inner_point, triangles, truth_length};
use crate::common::*;
use rayon::prelude::*;
use vnm_bake::{bake, load_scene, LutMethod};

/// The bundled Stanford bunny, as `vnm bake` imports it.
fn stanford_bunny() -> vnm_bake::Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/bunny_in_resin/stanford-bunny.obj");
    load_scene(&path).unwrap()
}

/// A light bake of the bunny at `res` and its pair tracer.
fn light_bake_and_tracer(res: u32) -> (vnm_bake::Bake, vnm_bake::PairTracer) {
    let mut opts = options(res, LutMethod::Exact);
    opts.lut = vnm_bake::LutMode::Light;
    let b = bake(&stanford_bunny(), &opts).unwrap();
    let tracer = vnm_bake::PairTracer::new(&b).unwrap();
    (b, tracer)
}

#[test]
fn the_stanford_bunny_matches_winding_truth() {
    let scene = stanford_bunny();
    assert_eq!(scene.media.len(), 1);
    assert!(
        scene.warnings.iter().any(|w| w.contains("open")),
        "{:?}",
        scene.warnings
    );
    let tris = triangles(&scene.media[0].mesh);
    assert!(tris.len() > 69_000, "{}", tris.len());
    let b = bake(&scene, &options(12, LutMethod::Exact)).unwrap();
    let pairs = sample_pairs(b.surface_voxels.len(), 200);
    // Samples every half voxel (at most a quarter voxel off per change of side): 69k solid
    // angles per sample keep this test to a few seconds.
    let step = b.grid.voxel_size / 2.0;
    let within = pairs
        .par_iter()
        .filter(|&&(i, j)| {
            let truth = truth_length(&tris, inner_point(&b, i), inner_point(&b, j), step);
            (b.lut.length(i, j, 0) as f64 - truth).abs() <= b.grid.voxel_size
        })
        .count();
    let share = within as f64 / pairs.len() as f64;
    eprintln!(
        "stanford bunny at res 12: {:.2}% of {} pairs within a voxel",
        share * 100.0,
        pairs.len()
    );
    assert!(share >= 0.995, "{share}");
}

/// The pair tracer gives a piece that reaches a segment's end without a crossing, where the
/// winding lattice cannot decide it, that end's medium (the one on the solid side of its surface
/// point) instead of asking the exact tree at its midpoint. On the bunny's short chords along
/// its surface, where that happens most (the light-space table's pairs), the two rules agree:
/// measured 100 % of the pairs' entries equal; asserted at least 99.5 % equal and every entry
/// within a voxel.
#[test]
fn the_end_owner_shortcut_agrees_with_the_exact_tree() {
    let (b, tracer) = light_bake_and_tracer(24);
    let voxel = b.grid.voxel_size;
    let s = b.surface_voxels.len() as u32;
    // Every 5th surface voxel with each one within three voxels of it.
    let baked = &b;
    let pairs: Vec<[u32; 2]> = (0..s)
        .step_by(5)
        .flat_map(|i| {
            let p = baked.surface_point(i as usize);
            (0..s)
                .filter(move |&j| {
                    j != i && baked.surface_point(j as usize).distance(p) < 3.0 * voxel
                })
                .map(move |j| [i, j])
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(pairs.len() > 10_000, "{}", pairs.len());
    let mut shortcut = vec![0u16; pairs.len()];
    tracer.trace(&pairs, &mut shortcut);
    let segments: Vec<[glam::DVec3; 2]> = pairs
        .iter()
        .map(|[i, j]| {
            let (a, b) = tracer.segment(*i, *j);
            [a, b]
        })
        .collect();
    let mut lengths = vec![0.0; pairs.len()];
    tracer.segment_lengths(&segments, &mut lengths);
    let (mut equal, mut worst) = (0, 0.0f64);
    for (k, [i, j]) in pairs.iter().enumerate() {
        let mut tree = [0u16];
        tracer.quantize(*i, *j, &lengths[k..k + 1], &mut tree);
        equal += usize::from(tree[0] == shortcut[k]);
        let step = f64::from(tracer.scale());
        worst = worst.max((f64::from(tree[0]) - f64::from(shortcut[k])).abs() * step / voxel);
    }
    let share = equal as f64 / pairs.len() as f64;
    eprintln!(
        "bunny at res 24: {:.3}% of {} short chords equal by both rules, worst {worst:.3} voxel",
        share * 100.0,
        pairs.len()
    );
    assert!(share >= 0.995, "{share}");
    assert!(worst <= 1.0, "{worst}");
}

/// The distance fields of a light bake built from its pair tracer (the meshes it holds, each open
/// medium's sign from its winding lattice) are those built from the bake alone (the tree asked
/// at every corner). They could differ only at a corner where `|w|` lies within f32 rounding
/// of 1/2; the bunny has none: asserted identical.
#[test]
fn fields_from_the_pair_tracer_equal_fields_from_the_bake() {
    let (b, tracer) = light_bake_and_tracer(20);
    assert!(tracer.winding_lattices().iter().any(Option::is_some));
    let shared = vnm_bake::MediumFields::from_pair_tracer(&b, &tracer);
    let own = vnm_bake::MediumFields::from_bake(&b).unwrap();
    assert_eq!(shared.corner_dims, own.corner_dims);
    let inside = own.distance[0].iter().filter(|d| **d < 0.0).count();
    assert!(inside > 1000, "{inside} corners inside");
    assert_eq!(shared, own);
}
