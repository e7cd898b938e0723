//! A real scan: the Stanford bunny (assets/bunny_in_resin/stanford-bunny.obj, 69,451 triangles;
//! see assets/bunny_in_resin/README.md for its source and terms), open where the scanner could not see (holes
//! in its base). Its `exact` LUT against brute-force winding truth (tests/common/winding_truth.rs,
//! every triangle's solid angle at every sample).

use std::path::Path;

use crate::common::winding_truth::{inner_point, triangles, truth_length};
use crate::common::*;
use rayon::prelude::*;
use vnm_bake::{bake, load_scene, LutMethod};

#[test]
fn the_stanford_bunny_matches_winding_truth() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/bunny_in_resin/stanford-bunny.obj");
    let scene = load_scene(&path).unwrap();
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
