//! `vnm` on a public glTF sample it was not made for: Khronos's AttenuationTest
//! (tests/data/samples/attenuation_test/README.md), rows of blue glass cubes
//! (KHR_materials_transmission + KHR_materials_volume) before a textured backdrop and labels.
//! The file imports with its media, objects and opaque surfaces; its thin-walled quads (flat
//! sheets, enclosing no volume) are left out with a warning each; it renders, the see-through paths
//! give each cube the optical thickness the sample's answer key asks for (one shade per column,
//! whatever the cube's size, node scale or attenuation distance), and the GPU image agrees with
//! `--method reference` per object.

use crate::common;
use crate::render_scene::channel;

use std::path::{Path, PathBuf};

use exr::prelude::*;

/// The sample's folder.
fn sample_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/samples/attenuation_test")
}

/// The cubes' column values (each column's thickness, or inverse attenuation distance in row
/// R5), their centres' x, and the rows' centres' y (R2, R3, R4, R5).
const COLUMNS: [(f32, f32); 5] = [
    (0.25, -3.5),
    (0.5, -2.0),
    (1.0, 0.0),
    (1.5, 2.5),
    (2.0, 6.0),
];
const ROWS: [f32; 4] = [3.0, 0.0, -3.0, -6.0];

/// The optical thickness per unit of column value: `-ln(attenuationColor)`, the colour
/// (0.1, 0.5, 0.9) at attenuation distance 1.
fn tau_per_unit() -> [f32; 3] {
    [0.1f32, 0.5, 0.9].map(|c| -c.ln())
}

/// Which cube (row, column) a pixel at `(x, y, z)` shows through its front face, well inside it
/// (within 30 % of its edge of the face's centre, so its refracted path leaves through the back
/// face): the cube of column value `v` has edge `v` (R5: 1) and its front face at `z = edge`.
fn cube_at(x: f32, y: f32, z: f32) -> Option<(usize, usize)> {
    (0..ROWS.len()).find_map(|row| {
        COLUMNS.iter().enumerate().find_map(|(col, &(v, cx))| {
            let edge = if row == 3 { 1.0 } else { v };
            let inside = (x - cx).abs() < 0.3 * edge
                && (y - ROWS[row]).abs() < 0.3 * edge
                && (z - edge).abs() < 1e-3 * edge.max(1.0);
            inside.then_some((row, col))
        })
    })
}

#[test]
fn khronos_attenuation_test_imports_renders_its_answer_key_and_agrees_with_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = sample_dir().join("AttenuationTest.gltf");
    // What the shipped file holds: 18 media, the cubes' 11 materials and 7 thin-walled quads,
    // which are flat and left out; 20 objects, a cube each (a material shared by cubes of rows
    // R2 and R4, or by row R3's, is one medium in pieces far apart, an object a piece), and 2
    // opaque surfaces.
    let o = common::vnm(&["inspect", "--json", common::s(&shipped)]);
    common::ok(&o);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names = |key: &str| -> Vec<String> {
        j[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["name"].as_str().unwrap().to_owned())
            .collect()
    };
    assert_eq!(names("media").len(), 11, "{j}");
    assert_eq!(names("objects").len(), 20, "{j}");
    assert_eq!(names("objects")[0], "R2_and_R4_ThicknessFac_1.0");
    assert_eq!(names("opaque"), ["Labels", "MeterGrid"]);
    // As shipped it renders, naming each flat sheet it leaves out.
    let png = dir.path().join("shipped.png");
    let o = common::vnm(&[
        "render",
        common::s(&shipped),
        "--res",
        "8",
        "--size",
        "32x32",
        "-o",
        common::s(&png),
    ]);
    common::ok(&o);
    let err = common::stderr(&o);
    assert_eq!(err.matches("is a flat sheet").count(), 7, "{err}");
    assert!(
        err.contains("medium \"R1_Sample_1.0\": its mesh is a flat sheet"),
        "{err}"
    );
    assert!(png.exists());

    let scene = shipped.clone();
    let render = |extra: &[&str], png: &str| {
        common::ok(
            &common::vnm_command()
                .arg("render")
                .arg(&scene)
                .args(["--res", "12", "--size", "128x128", "--light-map", "256"])
                .args(["--camera", "0,0"])
                .args(extra)
                .arg("-o")
                .arg(dir.path().join(png))
                .output()
                .expect("run vnm render"),
        )
    };
    // Seen through (the media's scatter is 0, as glTF's transmission asks): each cube's front
    // face pixels carry the optical thickness of the sample's answer key, the column's value
    // times -ln(attenuationColor), in every row.
    let (stats, aov) = (dir.path().join("stats.json"), dir.path().join("aov.exr"));
    render(
        &["--stats", common::s(&stats), "--aov", common::s(&aov)],
        "seen.png",
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let kinds: Vec<&str> = j["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        [["translucent"; 20].as_slice(), &["opaque"; 2]].concat()
    );
    let image = read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let ids = channel(&image, "object_id");
    let p = ["P.X", "P.Y", "P.Z"].map(|c| channel(&image, c));
    let tau = ["view_tau.R", "view_tau.G", "view_tau.B"].map(|c| channel(&image, c));
    let per_unit = tau_per_unit();
    let (mut worst, mut cubes, mut seen) = (0.0f32, 0, [[0usize; 5]; 4]);
    for i in (0..ids.len()).filter(|&i| (0.0..20.0).contains(&ids[i])) {
        let Some((row, col)) = cube_at(p[0][i], p[1][i], p[2][i]) else {
            continue;
        };
        seen[row][col] += 1;
        for c in 0..3 {
            let want = per_unit[c] * COLUMNS[col].0;
            worst = worst.max((tau[c][i] - want).abs() / want);
        }
    }
    for (row, counts) in seen.iter().enumerate() {
        for (col, n) in counts.iter().enumerate() {
            cubes += usize::from(*n > 0);
            // Every cube of edge 1 or more shows pixels well inside its front face.
            let edge = if row == 3 { 1.0 } else { COLUMNS[col].0 };
            assert!(edge < 1.0 || *n > 0, "row {row} column {col}: no pixel");
        }
    }
    eprintln!("view_tau against the answer key: {cubes} cubes {seen:?} px, worst {worst:.4}");
    // Measured: 0.0134 over 20 cubes (the refracted paths off the axis are a little longer
    // than an edge).
    assert!(worst < 0.03, "worst relative view_tau error {worst}");

    // The VNM term alone, lit from the front (the backdrop shadows a light from behind), against
    // the CPU reference: mean |gpu - reference| of 255 over each object's pixels.
    let lit = ["--no-see-through", "--light", "20,40"];
    let aov = dir.path().join("lit_aov.exr");
    render(&[&lit[..], &["--aov", common::s(&aov)]].concat(), "gpu.png");
    render(
        &[
            &lit[..],
            &["--method", "reference", "--reference-taps", "64"],
        ]
        .concat(),
        "reference.png",
    );
    let read = |png: &str| image::open(dir.path().join(png)).unwrap().to_rgb8();
    let (gpu, cpu) = (read("gpu.png"), read("reference.png"));
    let ids = channel(
        &read_all_flat_layers_from_file(&aov).expect("read AOV EXR"),
        "object_id",
    );
    let by_object = common::mean_difference_by_object(&gpu, &cpu, &ids, 22);
    let means: Vec<f64> = by_object.iter().map(|(m, _)| *m).collect();
    let seen: Vec<usize> = by_object.iter().map(|(_, n)| *n).collect();
    eprintln!("vnm against the reference per object, mean |difference| of 255: {means:.2?} over {seen:?} px");
    assert!(
        seen[20] > 0 && seen[21] > 0 && seen[..20].iter().filter(|n| **n > 0).count() >= 15,
        "the labels, the backdrop and most cubes are seen: {seen:?}"
    );
    // Measured: 0.00-0.50 for the cubes, each an object on its own grid (before a medium in
    // pieces was split, rows R2 to R4 were one object whose voxels, 1.01 at `--res 12`, were
    // four times the smallest cubes' edge: 1.87); 19.7 for the labels and 7.2 for the
    // backdrop, whose text and grid lines the GPU samples from mip levels (trilinear) and the
    // reference at the finest level, so that at 128 px the reference's thin lines alias (hit or
    // missed) where the GPU's blur.
    let tolerance: Vec<f64> = (0..22)
        .map(|k| match k {
            20 => 25.0,
            21 => 11.0,
            _ => 1.5,
        })
        .collect();
    for (k, (m, t)) in means.iter().zip(tolerance).enumerate() {
        assert!(m < &t, "object {k}: {m:.2} of 255 (tolerance {t})");
    }
}
