//! `vnm render` lit as scenes are: a glTF's KHR_lights_punctual spot over the jelly cube on its
//! floor, `--point-light` and `--spot-light` replacing it (several at once), and the lights it
//! refuses.

use crate::common;

/// The cube-on-a-floor glTF of `render_scene` with a spot light 3 above the cube, pointing
/// down (a node turned -90° about +x: its -z looks along -y) with a 25° cone, a perspective
/// camera "front" 6 in front of the cube and an orthographic one (not modelled).
fn write_lit_scene(dir: &std::path::Path) -> std::path::PathBuf {
    let path = crate::render_scene::write_scene(dir);
    let mut gltf: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    gltf["extensionsUsed"]
        .as_array_mut()
        .unwrap()
        .push("KHR_lights_punctual".into());
    gltf["extensions"] = serde_json::json!({"KHR_lights_punctual": {"lights": [
        {"name": "lamp", "type": "spot", "intensity": 30.0, "color": [1.0, 0.9, 0.8],
         "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.436}}
    ]}});
    let s = std::f32::consts::FRAC_1_SQRT_2;
    gltf["nodes"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({
            "name": "lamp node", "translation": [0.0, 4.5, 0.0], "rotation": [-s, 0.0, 0.0, s],
            "extensions": {"KHR_lights_punctual": {"light": 0}}
        }));
    // A camera 6 in front of the cube (+z), looking along -z at its height.
    gltf["cameras"] = serde_json::json!([
        {"name": "front", "type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}},
        {"type": "orthographic", "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 0.1, "zfar": 10.0}}
    ]);
    gltf["nodes"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({
            "name": "camera node", "translation": [0.0, 1.0, 6.0], "camera": 0
        }));
    gltf["nodes"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({"camera": 1}));
    gltf["scenes"][0]["nodes"]
        .as_array_mut()
        .unwrap()
        .extend([2.into(), 3.into(), 4.into()]);
    std::fs::write(&path, gltf.to_string()).unwrap();
    path
}

#[test]
fn a_gltf_spot_light_lights_the_frame_and_flags_replace_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_lit_scene(dir.path());
    let render = |extra: &[&str], name: &str| {
        let stats = dir.path().join(format!("{name}.json"));
        let o = common::vnm_command()
            .arg("render")
            .arg(&scene)
            .args(["--res", "16", "--size", "48x48", "--light-map", "128"])
            .args(extra)
            .arg("--stats")
            .arg(&stats)
            .arg("-o")
            .arg(dir.path().join(format!("{name}.png")))
            .output()
            .expect("run vnm render");
        (o, stats)
    };
    let (o, stats) = render(&[], "spot");
    let err = common::ok(&o);
    assert!(err.contains("light \"lamp\": spot"), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let light = &json["lights"][0];
    assert_eq!(light["type"], "spot", "{json}");
    let close = |v: &serde_json::Value, want: [f64; 3]| {
        (0..3).all(|k| (v[k].as_f64().unwrap() - want[k]).abs() < 1e-5)
    };
    assert!(close(&light["position"], [0.0, 4.5, 0.0]), "{light}");
    assert!(close(&light["direction"], [0.0, -1.0, 0.0]), "{light}");
    assert!(close(&light["intensity"], [30.0, 27.0, 24.0]), "{light}");
    assert!(light["light_maps_mib"].as_f64().unwrap() > 0.0, "{light}");
    // The default lookup, the cell table, is built for a spot as for parallel light.
    assert_eq!(json["lookup"], "cells", "{json}");
    // Flags replace the scene's lights, every one of them lighting the frame.
    let (o, stats) = render(
        &["--point-light", "2,3,1,20", "--point-light", "-2,3,1,5"],
        "point",
    );
    let err = common::ok(&o);
    assert!(
        err.contains("light \"--point-light -2,3,1,5\": point"),
        "{err}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    let lights = json["lights"].as_array().unwrap();
    assert_eq!(lights.len(), 2, "{json}");
    assert!(lights.iter().all(|l| l["type"] == "point"), "{json}");
    assert!(close(&lights[1]["position"], [-2.0, 3.0, 1.0]), "{json}");
    let read = |png: &str| {
        image::open(dir.path().join(png))
            .unwrap()
            .to_rgb8()
            .into_raw()
    };
    assert_ne!(read("spot.png"), read("point.png"));
}

#[test]
fn refused_lights_are_named_with_no_output_and_a_light_bake_takes_point_lights() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_lit_scene(dir.path());
    for (extra, says) in [
        (
            vec!["--point-light", "0,1,0,5"],
            "lies within 1.05 radii of the translucent object",
        ),
        (vec!["--point-light", "0,1,0"], "expected X,Y,Z,I"),
        (vec!["--point-light", "2,3,1,-5"], ">= 0"),
        (
            vec!["--spot-light", "0,3,0,0,-1,0,10,30,45"],
            "inner cone angle 45",
        ),
        (
            vec![
                "--point-light",
                "2,3,1,1",
                "--point-light",
                "2,3,2,1",
                "--point-light",
                "2,3,3,1",
                "--point-light",
                "2,3,4,1",
                "--point-light",
                "2,4,1,1",
                "--point-light",
                "2,4,2,1",
                "--point-light",
                "2,4,3,1",
                "--point-light",
                "2,4,4,1",
                "--point-light",
                "2,5,1,1",
            ],
            "9 lights: at most 8 per frame",
        ),
    ] {
        let png = dir.path().join("refused.png");
        let o = common::vnm_command()
            .arg("render")
            .arg(&scene)
            .args(["--res", "16", "--size", "32x32", "--light-map", "64"])
            .args(&extra)
            .arg("-o")
            .arg(&png)
            .output()
            .expect("run vnm render");
        let err = common::stderr(&o);
        assert!(!o.status.success(), "{extra:?} rendered: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
        assert!(!png.exists(), "{extra:?}: no partial output");
    }
    // A light bake traces the tau table each light needs.
    let bake = dir.path().join("light.vnm");
    common::ok(
        &common::vnm_command()
            .arg("bake")
            .arg(&scene)
            .args(["--res", "12", "--lut", "light", "-o"])
            .arg(&bake)
            .output()
            .expect("run vnm bake"),
    );
    let render_bake = |lights: &[&str], png: &std::path::Path| {
        common::vnm_command()
            .arg("render")
            .arg(&bake)
            .args(["--size", "32x32", "--light-map", "64"])
            .args(lights)
            .arg("-o")
            .arg(png)
            .output()
            .expect("run vnm render")
    };
    let lit = dir.path().join("light_bake.png");
    common::ok(&render_bake(&["--point-light", "2,3,1,5"], &lit));
    assert!(lit.is_file());
    let two = dir.path().join("light_bake_two.png");
    common::ok(&render_bake(
        &["--point-light", "2,3,1,5", "--point-light", "-2,3,1,5"],
        &two,
    ));
    assert!(two.is_file());
}

#[test]
fn a_scene_camera_is_looked_through_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write_lit_scene(dir.path());
    let o = common::vnm_command()
        .args(["inspect", "--json"])
        .arg(&scene)
        .output()
        .expect("run vnm inspect");
    common::ok(&o);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let cameras = json["cameras"].as_array().expect("cameras");
    assert_eq!(cameras.len(), 1, "{json}");
    assert_eq!(cameras[0]["name"], "front");
    assert_eq!(cameras[0]["position"], serde_json::json!([0.0, 1.0, 6.0]));
    assert!(
        json["warnings"]
            .to_string()
            .contains("orthographic cameras are not modelled"),
        "{json}"
    );
    let render = |extra: &[&str], out: &str| {
        common::vnm_command()
            .arg("render")
            .arg(&scene)
            .args(["--res", "16", "--size", "48x48", "--light-map", "128"])
            .args(extra)
            .arg("-o")
            .arg(dir.path().join(out))
            .output()
            .expect("run vnm render")
    };
    let aov = dir.path().join("front.exr");
    common::ok(&render(
        &["--scene-camera", "front", "--aov", aov.to_str().unwrap()],
        "front.png",
    ));
    // From straight in front, the cube shows its +z face alone.
    let image = exr::prelude::read_all_flat_layers_from_file(&aov).expect("read AOV EXR");
    let channel = |name| crate::render_scene::channel(&image, name);
    let (nz, mask) = (channel("N.Z"), channel("mask"));
    let seen = mask.iter().filter(|m| **m == 1.0).count();
    let front = nz
        .iter()
        .zip(&mask)
        .filter(|(z, m)| **m == 1.0 && **z > 0.99)
        .count();
    assert!(
        seen > 100 && front == seen,
        "{front} of {seen} cube pixels face +z"
    );
    let o = render(&["--scene-camera", "back"], "none.png");
    let err = common::stderr(&o);
    assert!(
        !o.status.success() && err.contains("cameras: \"front\""),
        "{err}"
    );
    assert!(!dir.path().join("none.png").exists(), "no partial output");
    let o = render(
        &["--scene-camera", "front", "--camera", "10,10"],
        "none.png",
    );
    assert!(!o.status.success(), "--camera with --scene-camera");
}
