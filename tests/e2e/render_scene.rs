//! `vnm render` of a glTF scene as a user brings it: a translucent jelly cube (a material with
//! KHR_materials_volume) above a wide opaque floor (a plain metallic-roughness material). The
//! grid fits the cube alone, `--stats` lists both objects, the `object_id` AOV tells them apart,
//! and the floor is drawn with the cube's coloured shadow on it.

use crate::common;

use std::path::Path;

use exr::prelude::*;

/// A box `lo..hi` as 8 positions and 12 triangles (outward), appended to `positions`/`indices`.
pub(crate) fn push_box(
    lo: [f32; 3],
    hi: [f32; 3],
    positions: &mut Vec<[f32; 3]>,
    indices: &mut Vec<u32>,
) {
    let base = positions.len() as u32;
    for i in 0..8 {
        let pick = |k: usize| if i >> k & 1 == 1 { hi[k] } else { lo[k] };
        positions.push([pick(0), pick(1), pick(2)]);
    }
    // Faces by the corner bits (x = 1, y = 2, z = 4), counter-clockwise seen from outside.
    const FACES: [[u32; 4]; 6] = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ];
    for [a, b, c, d] in FACES {
        indices.extend([a, b, c, a, c, d].map(|v| base + v));
    }
}

/// Writes `scene.gltf` + `scene.bin` into `dir`: the jelly cube (edge 1, its base 0.5 above
/// the floor) and the floor slab (12 x 0.1 x 12).
pub(crate) fn write_scene(dir: &Path) -> std::path::PathBuf {
    let (mut cube_p, mut cube_i, mut floor_p, mut floor_i) = (vec![], vec![], vec![], vec![]);
    push_box([-0.5, 0.5, -0.5], [0.5, 1.5, 0.5], &mut cube_p, &mut cube_i);
    push_box(
        [-6.0, -0.1, -6.0],
        [6.0, 0.0, 6.0],
        &mut floor_p,
        &mut floor_i,
    );
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    for chunk in [
        bytemuck_f32(&cube_p),
        bytemuck_u32(&cube_i),
        bytemuck_f32(&floor_p),
        bytemuck_u32(&floor_i),
    ] {
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": chunk.len()}),
        );
        bin.extend(chunk);
    }
    let bounds = |p: &[[f32; 3]]| {
        let lo = (0..3)
            .map(|k| p.iter().map(|v| v[k]).fold(f32::MAX, f32::min))
            .collect::<Vec<_>>();
        let hi = (0..3)
            .map(|k| p.iter().map(|v| v[k]).fold(f32::MIN, f32::max))
            .collect::<Vec<_>>();
        (lo, hi)
    };
    let ((clo, chi), (flo, fhi)) = (bounds(&cube_p), bounds(&floor_p));
    let gltf = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_volume", "KHR_materials_transmission"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"name": "jelly", "mesh": 0}, {"name": "floor", "mesh": 1}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
            {"primitives": [{"attributes": {"POSITION": 2}, "indices": 3, "material": 1}]}
        ],
        "materials": [
            {"name": "jelly", "extensions": {
                "KHR_materials_transmission": {"transmissionFactor": 1.0},
                "KHR_materials_volume": {"attenuationColor": [0.5, 0.3, 0.2], "attenuationDistance": 0.5}}},
            {"name": "wood", "pbrMetallicRoughness": {
                "baseColorFactor": [0.8, 0.7, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": cube_p.len(), "type": "VEC3", "min": clo, "max": chi},
            {"bufferView": 1, "componentType": 5125, "count": cube_i.len(), "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5126, "count": floor_p.len(), "type": "VEC3", "min": flo, "max": fhi},
            {"bufferView": 3, "componentType": 5125, "count": floor_i.len(), "type": "SCALAR"}
        ],
        "bufferViews": views,
        "buffers": [{"uri": "scene.bin", "byteLength": bin.len()}]
    });
    std::fs::write(dir.join("scene.bin"), &bin).unwrap();
    let path = dir.join("scene.gltf");
    std::fs::write(&path, gltf.to_string()).unwrap();
    path
}

/// The f32 channel `name` of an AOV EXR's first layer.
pub(crate) fn channel(image: &FlatImage, name: &str) -> Vec<f32> {
    let c = image.layer_data[0]
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == name)
        .expect(name);
    match &c.sample_data {
        FlatSamples::F32(v) => v.clone(),
        _ => panic!("{name} is not f32"),
    }
}

pub(crate) fn bytemuck_f32(v: &[[f32; 3]]) -> Vec<u8> {
    v.iter().flatten().flat_map(|f| f.to_le_bytes()).collect()
}

pub(crate) fn bytemuck_u32(v: &[u32]) -> Vec<u8> {
    v.iter().flat_map(|i| i.to_le_bytes()).collect()
}

#[test]
fn a_gltf_with_an_opaque_floor_bakes_the_cube_alone_and_draws_the_floor() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path());
    let (png, stats, aov) = (
        dir.path().join("scene.png"),
        dir.path().join("stats.json"),
        dir.path().join("aov.exr"),
    );
    let o = common::vnm_command()
        .arg("render")
        .arg(&scene)
        .args(["--res", "16", "--size", "64x64", "--light-map", "256"])
        .args(["--light", "90,45", "--camera", "0,40"])
        // No environment: the floor's shadow holds only the light through the cube.
        .args(["--no-reflect", "--no-background"])
        .arg("--stats")
        .arg(&stats)
        .arg("--aov")
        .arg(&aov)
        .arg("-o")
        .arg(&png)
        .output()
        .expect("run vnm render");
    let err = common::ok(&o);
    assert!(err.contains("1 opaque surfaces"), "{err}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let objects = j["objects"].as_array().expect("objects");
    assert_eq!(objects.len(), 2, "{objects:?}");
    assert_eq!(objects[0]["kind"], "translucent");
    assert_eq!(objects[0]["media"], serde_json::json!(["jelly"]));
    // The grid fits the cube (16 voxels along its edge, one of padding), not the floor.
    let voxel = objects[0]["voxel_size"].as_f64().unwrap();
    assert!((voxel - 1.0 / 14.5).abs() < 1e-6, "voxel size {voxel}");
    assert_eq!(objects[1]["kind"], "opaque");
    assert_eq!(objects[1]["name"], "floor");
    assert_eq!(objects[1]["triangles"], 12);

    let image = read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let (ids, mask) = (channel(&image, "object_id"), channel(&image, "mask"));
    let count = |id: f32| ids.iter().filter(|v| **v == id).count();
    let (cube, floor) = (count(0.0), count(1.0));
    eprintln!(
        "object_id: {cube} cube px, {floor} floor px, {} none",
        count(-1.0)
    );
    assert!(cube > 100 && floor > 500, "{cube} {floor}");
    for (id, m) in ids.iter().zip(&mask) {
        assert_eq!(*m == 1.0, *id == 0.0, "mask and object_id agree");
    }
    // The floor is drawn: lit wood where the light falls, and in the cube's shadow only what
    // the jelly lets through (darker, not black).
    let png = image::open(&png).expect("read PNG").to_rgb8();
    let floor_px: Vec<[u8; 3]> = png
        .pixels()
        .zip(&ids)
        .filter(|(_, id)| **id == 1.0)
        .map(|(p, _)| p.0)
        .collect();
    let luma = |p: &[u8; 3]| p[0] as u32 + p[1] as u32 + p[2] as u32;
    let brightest = floor_px.iter().map(luma).max().unwrap();
    let darkest = floor_px.iter().map(luma).min().unwrap();
    eprintln!("floor luma {darkest}..{brightest}");
    assert!(
        brightest > 3 * darkest.max(1) && brightest > 150 && darkest > 0,
        "{darkest}..{brightest}"
    );
}

#[test]
fn translate_moves_an_object_and_names_the_objects_when_it_cannot() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path());
    let render = |extra: &[&str], png: &str| {
        common::vnm_command()
            .arg("render")
            .arg(&scene)
            .args(["--res", "16", "--size", "48x48", "--light-map", "128"])
            .args(extra)
            .arg("-o")
            .arg(dir.path().join(png))
            .output()
            .expect("run vnm render")
    };
    common::ok(&render(&[], "still.png"));
    // The cube lifted by half a unit: its shadow and the floor around it change.
    let aov = dir.path().join("lifted.exr");
    let aov_arg = aov.to_str().unwrap();
    common::ok(&render(
        &["--translate", "scene=0,0.5,0", "--aov", aov_arg],
        "lifted.png",
    ));
    // The AOV's positions are the scene's: the cube's top face (y = 1.5 baked) now at y = 2.
    let image = read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let (y, mask) = (channel(&image, "P.Y"), channel(&image, "mask"));
    let top = y
        .iter()
        .zip(&mask)
        .filter(|(_, m)| **m == 1.0)
        .map(|(y, _)| *y)
        .fold(f32::MIN, f32::max);
    assert!((top - 2.0).abs() < 1e-3, "top face at y = {top}");
    // Turned by 45° (no re-bake): the side faces' normals in the AOV are the scene's, half way
    // between the axes.
    let turned = dir.path().join("turned.exr");
    common::ok(&render(
        &["--turn", "45", "--aov", turned.to_str().unwrap()],
        "turned.png",
    ));
    let image = read_all_flat_layers_from_file(&turned).expect("read AOV EXR");
    let (nx, nz) = (channel(&image, "N.X"), channel(&image, "N.Z"));
    let diagonal = |v: f32| (v.abs() - std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-2;
    let sides = nx
        .iter()
        .zip(&nz)
        .filter(|(x, z)| diagonal(**x) && diagonal(**z))
        .count();
    assert!(sides > 100, "{sides} side pixels with diagonal normals");
    // Turned 90° about x (no re-bake): the top face's normal in the AOV is the scene's +z.
    let tilted = dir.path().join("tilted.exr");
    common::ok(&render(
        &["--turn", "90,0,0", "--aov", tilted.to_str().unwrap()],
        "tilted.png",
    ));
    let image = read_all_flat_layers_from_file(&tilted).expect("read AOV EXR");
    let (ny, nz) = (channel(&image, "N.Y"), channel(&image, "N.Z"));
    let facing = ny
        .iter()
        .zip(&nz)
        .filter(|(y, z)| y.abs() < 1e-2 && (**z - 1.0).abs() < 1e-2)
        .count();
    assert!(facing > 50, "{facing} pixels of the top face turned to +z");
    let o = render(&["--turn", "10,20"], "none.png");
    assert!(!o.status.success() && common::stderr(&o).contains("DEG or X,Y,Z"));
    let read = |png: &str| {
        image::open(dir.path().join(png))
            .unwrap()
            .to_rgb8()
            .into_raw()
    };
    assert_ne!(read("still.png"), read("lifted.png"));
    let o = render(&["--translate", "table=1,2,3"], "none.png");
    let err = common::stderr(&o);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("objects: scene, floor"), "{err}");
    assert!(!dir.path().join("none.png").exists(), "no partial output");
    let o = render(&["--translate", "floor=1,2"], "none.png");
    assert!(!o.status.success() && common::stderr(&o).contains("X,Y,Z"));
    // Opaque surfaces turn too, by name; an unknown name is named with the objects.
    common::ok(&render(
        &["--turn", "floor=30", "--turn", "10"],
        "floor_turned.png",
    ));
    let o = render(&["--turn", "table=10"], "none.png");
    let err = common::stderr(&o);
    assert!(
        !o.status.success() && err.contains("objects: scene, floor"),
        "{err}"
    );
    assert!(!dir.path().join("none.png").exists(), "no partial output");
}

/// `vnm render SCENE` at `size` with `method` into `png` (and the AOVs into `aov`), lit from
/// the side, at res 16 without the highlight: the image and what it printed on stderr.
fn render_lit(
    scene: &Path,
    size: &str,
    (method, png): (&str, &Path),
    aov: Option<&Path>,
) -> (image::RgbImage, String) {
    let mut c = common::vnm_command();
    c.arg("render")
        .arg(scene)
        .args(["--method", method, "--reference-taps", "64"])
        .args(["--res", "16", "--size", size, "--light-map", "256"])
        .args(["--light", "90,45", "--camera", "0,40", "--no-reflect"])
        .arg("-o")
        .arg(png);
    if let Some(aov) = aov {
        c.arg("--aov").arg(aov);
    }
    let out = c.output().expect("run vnm render");
    common::ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (image::open(png).expect("PNG").to_rgb8(), stderr)
}

#[test]
fn the_reference_shades_the_floor_as_the_gpu_does() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_scene(dir.path());
    let render = |method: &str, png: &str, aov: Option<&Path>| {
        render_lit(&scene, "64x64", (method, &dir.path().join(png)), aov).0
    };
    let aov = dir.path().join("aov.exr");
    let gpu = render("vnm", "gpu.png", Some(&aov));
    let reference = render("reference", "reference.png", None);
    let image = read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let ids = channel(&image, "object_id");
    // The floor: lit, in the cube's coloured shadow and under the environment's light, in
    // both (8-bit sRGB; the GPU's shadow map and VNM shadow against the reference's rays).
    let (mean, n) = common::mean_difference_by_object(&gpu, &reference, &ids, 2)[1];
    eprintln!("floor: {} px, mean |gpu - reference| {mean:.2} of 255", n);
    assert!(n > 500 && mean < 2.0, "{n} {mean}");
}

/// Writes `scene.obj`, `scene.mtl` and `checker.png` into `dir`: the jelly cube of
/// [`write_scene`] (an MTL material with `vnm_sigma_t`) over a floor quad 12 x 12 whose `map_Kd`
/// is a 16 x 16 checker of orange and blue, tiled three times each way by its `vt`.
fn write_textured_obj(dir: &Path) -> std::path::PathBuf {
    let mut pixels = Vec::new();
    for y in 0..16 {
        for x in 0..16 {
            let c = if (x / 4 + y / 4) % 2 == 0 {
                [230, 120, 20]
            } else {
                [20, 60, 200]
            };
            pixels.extend(c);
        }
    }
    image::save_buffer(
        dir.join("checker.png"),
        &pixels,
        16,
        16,
        image::ExtendedColorType::Rgb8,
    )
    .unwrap();
    let (mut cube_p, mut cube_i) = (vec![], vec![]);
    push_box([-0.5, 0.5, -0.5], [0.5, 1.5, 0.5], &mut cube_p, &mut cube_i);
    let mut obj = String::from("mtllib scene.mtl\no jelly\nusemtl jelly\n");
    for p in &cube_p {
        obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for t in cube_i.chunks(3) {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    obj += "o floor\nusemtl checker\n";
    for (x, z) in [(-6.0, -6.0), (6.0, -6.0), (6.0, 6.0), (-6.0, 6.0)] {
        obj += &format!("v {x} 0 {z}\nvt {} {}\n", (x + 6.0) / 4.0, (z + 6.0) / 4.0);
    }
    obj += "vn 0 1 0\nf 9/1/1 12/4/1 11/3/1 10/2/1\n";
    std::fs::write(dir.join("scene.obj"), obj).unwrap();
    std::fs::write(
        dir.join("scene.mtl"),
        "newmtl jelly\nvnm_sigma_t 1.4 2.3 3.5\nNi 1.4\n\nnewmtl checker\nKd 1 1 1\nPr 0.8\nmap_Kd checker.png\n",
    )
    .unwrap();
    dir.join("scene.obj")
}

#[test]
fn a_floors_map_kd_is_drawn_and_the_reference_draws_it_alike() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_textured_obj(dir.path());
    // `vnm inspect` names the texture the floor takes.
    let o = common::vnm(&["inspect", "--json", common::s(&scene)]);
    common::ok(&o);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let texture = &j["opaque"][0]["base_color_texture"];
    assert!(
        texture["source"].as_str().unwrap().ends_with("checker.png")
            && texture["width"] == 16
            && texture["height"] == 16,
        "{j}"
    );
    let render = |method: &str, png: &str, aov: Option<&Path>| {
        let (image, stderr) = render_lit(&scene, "96x96", (method, &dir.path().join(png)), aov);
        assert!(!stderr.contains("map_Kd"), "the texture is read: {stderr}");
        image
    };
    let aov = dir.path().join("aov.exr");
    let gpu = render("vnm", "gpu.png", Some(&aov));
    let reference = render("reference", "reference.png", None);
    let image = read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let ids = channel(&image, "object_id");
    let (mean, n) = common::mean_difference_by_object(&gpu, &reference, &ids, 2)[1];
    let (mut orange, mut blue) = (0, 0);
    for (g, id) in gpu.pixels().zip(&ids) {
        if *id == 1.0 {
            let [r, _, b] = g.0.map(i32::from);
            orange += (r > b + 40) as usize;
            blue += (b > r + 40) as usize;
        }
    }
    eprintln!(
        "textured floor: {} px ({orange} orange, {blue} blue), mean |gpu - reference| {mean:.2} \
         of 255",
        n
    );
    // Both squares of the checker are drawn, by the GPU and the reference alike (8-bit sRGB;
    // the GPU's mip levels where the floor recedes, its shadow map against rays).
    assert!(orange > 500 && blue > 500, "{orange} orange, {blue} blue");
    assert!(n > 1000 && mean < 2.0, "{n} {mean}");
}
