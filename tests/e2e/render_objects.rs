//! `vnm render` of a glTF scene of several translucent objects as a user brings it: a jelly
//! cube and an amber cube three units apart over an opaque floor. Each is baked on its own
//! grid (`--stats`), the `object_id` AOV tells all three apart, the per-medium flags reach the
//! object holding the medium, `--translate` moves one object by name, and what a scene of
//! several objects cannot do is refused with a message and no output.

use crate::common;
use crate::render_scene::{bytemuck_f32, bytemuck_u32, channel, push_box};

use std::path::{Path, PathBuf};

use exr::prelude::*;

/// Writes `objects.gltf` + `objects.bin` into `dir`: the jelly cube (edge 1) at x = -1.5, the
/// amber cube (edge 0.6) at x = 1.5, both above a 12 x 0.1 x 12 floor.
pub(crate) fn write_objects_scene(dir: &Path) -> PathBuf {
    let boxes = [
        ([-2.0, 0.5, -0.5], [-1.0, 1.5, 0.5]),
        ([1.2, 0.5, -0.3], [1.8, 1.1, 0.3]),
        ([-6.0, -0.1, -6.0], [6.0, 0.0, 6.0]),
    ];
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut meshes) = (Vec::new(), Vec::new(), Vec::new());
    for (k, (lo, hi)) in boxes.iter().enumerate() {
        let (mut p, mut i) = (Vec::new(), Vec::new());
        push_box(*lo, *hi, &mut p, &mut i);
        for chunk in [bytemuck_f32(&p), bytemuck_u32(&i)] {
            views.push(
                serde_json::json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": chunk.len()}),
            );
            bin.extend(chunk);
        }
        accessors.push(
            serde_json::json!({"bufferView": 2 * k, "componentType": 5126,
            "count": p.len(), "type": "VEC3", "min": lo, "max": hi}),
        );
        accessors.push(
            serde_json::json!({"bufferView": 2 * k + 1, "componentType": 5125,
            "count": i.len(), "type": "SCALAR"}),
        );
        meshes.push(
            serde_json::json!({"primitives": [{"attributes": {"POSITION": 2 * k},
            "indices": 2 * k + 1, "material": k}]}),
        );
    }
    let volume = |colour: [f32; 3]| {
        serde_json::json!({
            "KHR_materials_transmission": {"transmissionFactor": 0.0},
            "KHR_materials_volume": {"attenuationColor": colour, "attenuationDistance": 0.5}})
    };
    let gltf = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_volume", "KHR_materials_transmission"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [
            {"name": "jelly", "mesh": 0}, {"name": "amber", "mesh": 1}, {"name": "floor", "mesh": 2}
        ],
        "meshes": meshes,
        "materials": [
            {"name": "jelly", "extensions": volume([0.5, 0.3, 0.2])},
            {"name": "amber", "extensions": volume([0.9, 0.5, 0.1])},
            {"name": "wood", "pbrMetallicRoughness": {
                "baseColorFactor": [0.8, 0.7, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}}
        ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"uri": "objects.bin", "byteLength": bin.len()}]
    });
    std::fs::write(dir.join("objects.bin"), &bin).unwrap();
    let path = dir.join("objects.gltf");
    std::fs::write(&path, gltf.to_string()).unwrap();
    path
}

#[test]
fn a_scene_of_two_objects_bakes_each_on_its_own_grid_and_shows_all_three() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_objects_scene(dir.path());
    let render = |extra: &[&str], png: &str| {
        common::vnm_command()
            .arg("render")
            .arg(&scene)
            .args(["--res", "12", "--size", "128x64", "--light-map", "128"])
            .args(["--light", "90,45", "--camera", "0,30"])
            .args(extra)
            .arg("-o")
            .arg(dir.path().join(png))
            .output()
            .expect("run vnm render")
    };
    let (stats, aov) = (dir.path().join("stats.json"), dir.path().join("aov.exr"));
    let err = common::ok(&render(
        &[
            "--stats",
            common::s(&stats),
            "--aov",
            common::s(&aov),
            "--sigma-t",
            "amber=2,3,9",
        ],
        "both.png",
    ));
    assert!(err.contains("2 translucent objects"), "{err}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let objects = j["objects"].as_array().expect("objects");
    let kinds: Vec<_> = objects
        .iter()
        .map(|o| o["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["translucent", "translucent", "opaque"],
        "{objects:?}"
    );
    // Each grid fits its own cube: 12 voxels along its edge (and one of padding).
    for (o, edge) in objects.iter().zip([1.0, 0.6]) {
        let voxel = o["voxel_size"].as_f64().unwrap();
        assert!(
            (voxel - edge / 10.5).abs() < 1e-6,
            "{}: voxel {voxel}",
            o["name"]
        );
        // Its light map sized to its window (128 here, what the run asks for at most) and the
        // window inside the 128x64 image.
        assert_eq!(o["light_map"], 128, "{o}");
        let w: Vec<u64> = o["window"]
            .as_array()
            .expect("window")
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        assert!(
            w[0] + w[2] <= 128 && w[1] + w[3] <= 64 && w[2] > 0 && w[3] > 0,
            "{o}"
        );
    }
    // The first object's frame covers the whole image, the amber's a small window.
    assert_eq!(objects[0]["window"], serde_json::json!([0, 0, 128, 64]));
    let window = |k: usize| objects[1]["window"][k].as_u64().unwrap();
    assert!(window(2) * window(3) < 128 * 64 / 4, "{}", objects[1]);
    let image = read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let (ids, mask) = (channel(&image, "object_id"), channel(&image, "mask"));
    let count = |id: f32| ids.iter().filter(|v| **v == id).count();
    let (jelly, amber, floor) = (count(0.0), count(1.0), count(2.0));
    eprintln!("object_id: jelly {jelly}, amber {amber}, floor {floor} px");
    assert!(
        jelly > 100 && amber > 40 && floor > 500,
        "{jelly} {amber} {floor}"
    );
    for (id, m) in ids.iter().zip(&mask) {
        assert_eq!(
            *m == 1.0,
            *id == 0.0 || *id == 1.0,
            "mask and object_id agree"
        );
    }
    // Each object's pixels lie on its own cube (positions in the scene's frame).
    let x = channel(&image, "P.X");
    for (i, id) in ids.iter().enumerate() {
        if *id == 0.0 {
            assert!(
                (-2.001..=-0.999).contains(&x[i]),
                "jelly pixel at x = {}",
                x[i]
            );
        } else if *id == 1.0 {
            assert!(
                (1.199..=1.801).contains(&x[i]),
                "amber pixel at x = {}",
                x[i]
            );
        }
    }
    // The amber moved by name: its pixels follow, the jelly's stay.
    let moved = dir.path().join("moved.exr");
    common::ok(&render(
        &["--translate", "amber=0,0.5,0", "--aov", common::s(&moved)],
        "moved.png",
    ));
    let image = read_all_flat_layers_from_file(&moved).expect("read AOV EXR");
    let (ids, y) = (channel(&image, "object_id"), channel(&image, "P.Y"));
    let top = |k: f32| {
        ids.iter()
            .zip(&y)
            .filter(|(id, _)| **id == k)
            .map(|(_, y)| *y)
            .fold(f32::MIN, f32::max)
    };
    assert!((top(1.0) - 1.6).abs() < 1e-3, "amber's top at {}", top(1.0));
    assert!((top(0.0) - 1.5).abs() < 1e-3, "jelly's top at {}", top(0.0));
    // The ground plane becomes an opaque floor under both.
    common::ok(&render(&["--ground"], "ground.png"));
    // The CPU reference of the scene: every object, the floor lit with both shadows; the GPU's
    // image within a few 8-bit steps of it on average (12 voxels across each cube).
    common::ok(&render(
        &[
            "--method",
            "reference",
            "--reference-taps",
            "64",
            "--sigma-t",
            "amber=2,3,9",
        ],
        "reference.png",
    ));
    let read = |png: &str| image::open(dir.path().join(png)).unwrap().to_rgb8();
    let (gpu, cpu) = (read("both.png"), read("reference.png"));
    let ids = channel(
        &read_all_flat_layers_from_file(&aov).expect("read AOV EXR"),
        "object_id",
    );
    // Mean |difference| per object (jelly, amber, floor), 8-bit.
    let means: Vec<f64> = common::mean_difference_by_object(&gpu, &cpu, &ids, 3)
        .iter()
        .map(|(m, _)| *m)
        .collect();
    eprintln!("vnm against the reference, mean |difference| of 255: {means:?}");
    // Measured: 0.26, 0.27 and 0.008.
    assert!(means.iter().all(|m| *m < 2.0), "{means:?}");
    // Refused, naming what to do, with no output.
    for (extra, says) in [
        (&["--sigma-t", "glass=1"][..], "jelly/jelly, amber/amber"),
        (&["--turn", "30"][..], "name one"),
        (
            &["--translate", "table=1,2,3"][..],
            "objects: jelly, amber, floor",
        ),
        (
            &["--method", "reference", "--stats", "s.json"][..],
            "GPU method",
        ),
    ] {
        let o = render(extra, "none.png");
        let err = common::stderr(&o);
        assert!(!o.status.success(), "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
        assert!(!dir.path().join("none.png").exists(), "no partial output");
    }
}
