//! A scene of opaque surfaces and no translucent object (a scene TOML: a floor and a metal box
//! under a light): `vnm render` shows it with a note, the GPU's image against
//! `--method reference` on the floor, `object_id` naming the surfaces from 0 and `--stats`
//! listing them; `vnm bake` refuses it and writes nothing; `vnm inspect` says so.

use crate::common;
use crate::render_scene::channel;

use std::path::{Path, PathBuf};

use exr::prelude::*;

/// Writes `room.toml` (and its OBJ meshes) into `dir`: a 6 x 6 clay floor at y = 0, a metal
/// box of edge 1 on it, a directional light from above and behind.
fn write_room(dir: &Path) -> PathBuf {
    let floor = "v -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 4 3 2\n";
    let mut cube = String::new();
    for i in 0..8 {
        let c = |b: i32, lo: f64, hi: f64| if i >> b & 1 == 1 { hi } else { lo };
        cube += &format!(
            "v {} {} {}\n",
            c(0, -0.5, 0.5),
            c(1, 0.0, 1.0),
            c(2, -0.5, 0.5)
        );
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        cube += &format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    std::fs::write(dir.join("floor.obj"), floor).unwrap();
    std::fs::write(dir.join("box.obj"), cube).unwrap();
    let toml = r#"
[[opaque]]
name = "floor"
mesh = "floor.obj"
base_color = [0.7, 0.6, 0.5]
roughness = 0.8

[[opaque]]
name = "box"
mesh = "box.obj"
base_color = [0.9, 0.7, 0.3]
metallic = 1.0
roughness = 0.4

[[light]]
type = "directional"
direction = [-0.4, -0.7, 0.6]
intensity = 3.0
"#;
    let path = dir.join("room.toml");
    std::fs::write(&path, toml).unwrap();
    path
}

#[test]
fn a_scene_of_opaque_surfaces_only_renders_them_with_a_note_and_is_not_baked() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_room(dir.path());
    let render = |extra: &[&str], png: &str| {
        common::vnm_command()
            .arg("render")
            .arg(&scene)
            .args(["--size", "128x128", "--camera", "20,35"])
            .args(extra)
            .arg("-o")
            .arg(dir.path().join(png))
            .output()
            .expect("run vnm render")
    };
    let (stats, aov) = (dir.path().join("stats.json"), dir.path().join("aov.exr"));
    let err = common::ok(&render(
        &["--stats", common::s(&stats), "--aov", common::s(&aov)],
        "gpu.png",
    ));
    assert!(
        err.contains("note: ") && err.contains("room.toml has no translucent object"),
        "{err}"
    );
    // --stats: the two surfaces, nothing translucent.
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let objects: Vec<(&str, &str)> = j["objects"]
        .as_array()
        .expect("objects")
        .iter()
        .map(|o| (o["name"].as_str().unwrap(), o["kind"].as_str().unwrap()))
        .collect();
    assert_eq!(objects, [("floor", "opaque"), ("box", "opaque")]);
    // object_id: the floor 0, the box 1, the background -1; no object pixel.
    let image = read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let (ids, mask) = (channel(&image, "object_id"), channel(&image, "mask"));
    let count = |id: f32| ids.iter().filter(|v| **v == id).count();
    let (floor, cube, background) = (count(0.0), count(1.0), count(-1.0));
    eprintln!("object_id: floor {floor}, box {cube}, background {background} px");
    assert!(
        floor > 2000 && cube > 100 && background > 1000,
        "{floor} {cube} {background}"
    );
    assert_eq!(floor + cube + background, 128 * 128);
    assert!(mask.iter().all(|m| *m == 0.0), "no translucent pixel");

    // The floor is lit (not the background's colour), and the CPU reference agrees with it.
    common::ok(&render(&["--method", "reference"], "reference.png"));
    let read = |png: &str| image::open(dir.path().join(png)).unwrap().to_rgb8();
    let (gpu, cpu) = (read("gpu.png"), read("reference.png"));
    let corner = gpu.get_pixel(0, 0).0;
    assert_eq!(ids[0], -1.0, "the corner shows the background");
    let mut lit = 0usize;
    for (g, id) in gpu.pixels().zip(&ids) {
        if *id == 0.0 {
            let off = (0..3).map(|k| (g.0[k] as i32 - corner[k] as i32).unsigned_abs());
            lit += (off.max().unwrap_or(0) > 20) as usize;
        }
    }
    let (mean, _) = common::mean_difference_by_object(&gpu, &cpu, &ids, 1)[0];
    eprintln!("floor: {lit} of {floor} px off the background; against the reference, mean |difference| {mean:.3} of 255");
    assert!(lit > floor * 9 / 10, "{lit} of {floor}");
    // Measured: 0.017 (the shadow map's texels at the edge of the box's shadow).
    assert!(mean < 0.5, "mean |difference| {mean} of 255");

    // Nothing to bake: refused, naming why, no file.
    let out = dir.path().join("room.vnm");
    let o = common::vnm(&["bake", common::s(&scene), "--quiet", "-o", common::s(&out)]);
    let err = common::stderr(&o);
    assert!(!o.status.success(), "bake succeeded: {err}");
    assert!(
        err.contains("only opaque surfaces (\"floor\", \"box\")")
            && err.contains("nothing translucent to bake"),
        "{err}"
    );
    assert!(!out.exists(), "bake wrote {}", out.display());
    // inspect lists the surfaces and says there is no translucent object.
    let o = common::vnm(&["inspect", common::s(&scene)]);
    common::ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "translucent objects (each baked on its own grid, --res 25): 0",
        "no translucent object",
        "floor: 2 triangles",
        "box: 12 triangles",
    ] {
        assert!(text.contains(needle), "{needle:?} missing from {text}");
    }
}
