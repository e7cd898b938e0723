//! Scatter per medium (how light leaves it, DESIGN §9) from every input format (scene TOML
//! `scatter`, MTL `vnm_scatter`, glTF `1 - transmissionFactor` and `extras.vnm.scatter`), what
//! is refused, and the bake file: written and read back, and read as 1 from a file written
//! before the key existed.

use std::path::Path;

use crate::common::*;
use glam::DVec3;
use vnm_bake::{
    load_scene, parse_bake, read_bake, write_bake, LutMethod, MediumInfo, Scene, DEFAULT_SCATTER,
};

fn loaded(path: &Path) -> Scene {
    load_scene(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn scatter_of(path: &Path) -> Vec<f32> {
    loaded(path).media.iter().map(|m| m.scatter).collect()
}

/// The scene TOML `s.toml` of one medium "jelly" (the tetrahedron) with `extra` lines, loaded.
fn toml_scene(dir: &Path, extra: &str) -> vnm_bake::Result<Scene> {
    write(dir, "t.obj", &TETRA_OBJ.replace("mtllib t.mtl\n", ""));
    let text = format!(
        "[[medium]]\nname = \"jelly\"\nmesh = \"t.obj\"\nsigma_t = [1.0, 1.0, 1.0]\n{extra}"
    );
    load_scene(&write(dir, "s.toml", &text))
}

#[test]
fn toml_scatter_is_read_and_defaults_to_1() {
    let dir = tempfile::tempdir().unwrap();
    let scatter = |extra: &str| toml_scene(dir.path(), extra).unwrap().media[0].scatter;
    assert_eq!(scatter("scatter = 0.3\n"), 0.3);
    assert_eq!(scatter("scatter = 0.0\n"), 0.0);
    assert_eq!(scatter("scatter = 1\n"), 1.0, "an integer is a number too");
    assert_eq!(scatter(""), DEFAULT_SCATTER);
    assert_eq!(DEFAULT_SCATTER, 1.0);
}

#[test]
fn toml_scatter_outside_0_1_or_nan_is_refused_naming_file_and_medium() {
    let dir = tempfile::tempdir().unwrap();
    for (value, shown) in [("1.5", "1.5"), ("-0.1", "-0.1"), ("nan", "NaN")] {
        let e = toml_scene(dir.path(), &format!("scatter = {value}\n"))
            .expect_err(value)
            .to_string();
        assert!(
            e.contains("s.toml")
                && e.contains(&format!(
                    "medium \"jelly\": scatter {shown} must be in [0, 1]"
                )),
            "{value}: {e}"
        );
    }
    let e = toml_scene(dir.path(), "scatter = \"high\"\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("s.toml") && e.contains("scatter"), "{e}");
}

#[test]
fn mtl_vnm_scatter_is_read_and_makes_a_medium() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write(dir.path(), "t.obj", TETRA_OBJ);
    let with = |mtl: &str| {
        write(dir.path(), "t.mtl", &format!("newmtl m\n{mtl}"));
        load_scene(&obj)
    };
    let scene = with("vnm_sigma_t 1 1 1\nvnm_scatter 0.25\n").unwrap();
    assert_eq!(scene.media[0].scatter, 0.25);
    assert!(
        scene.warnings.iter().all(|w| !w.contains("unknown key")),
        "vnm_scatter is a known key: {:?}",
        scene.warnings
    );
    assert_eq!(
        with("vnm_sigma_t 1 1 1\n").unwrap().media[0].scatter,
        DEFAULT_SCATTER
    );
    // Any vnm_ key makes a medium: vnm_scatter alone too (sigma_t 0, clear glass).
    let alone = with("vnm_scatter 0\n").unwrap();
    assert_eq!((alone.media.len(), alone.opaque.len()), (1, 0));
    assert_eq!(
        (alone.media[0].scatter, alone.media[0].sigma_t),
        (0.0, [0.0; 3])
    );
    for bad in ["1.5", "-0.1", "nan", "lots"] {
        let e = with(&format!("vnm_sigma_t 1 1 1\nvnm_scatter {bad}\n"))
            .expect_err(bad)
            .to_string();
        assert!(
            e.contains("t.obj") && e.contains(&format!("material \"m\": vnm_scatter \"{bad}\"")),
            "{bad}: {e}"
        );
    }
}

/// A translucent glTF material named "glass" with `body` (JSON members after the name).
fn glass(body: &str) -> String {
    tetra_gltf(Some(&format!(r#"{{"name":"glass",{body}}}"#)))
}

#[test]
fn gltf_scatter_is_1_minus_transmission_factor() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "a.gltf",
        &glass(r#""extensions":{"KHR_materials_transmission":{"transmissionFactor":0.8}}"#),
    );
    let scene = loaded(&path);
    assert!(
        (scene.media[0].scatter - 0.2).abs() < 1e-6,
        "{}",
        scene.media[0].scatter
    );
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    // The extension without a factor: glTF's default 0, all diffuse.
    let path = write(
        dir.path(),
        "b.gltf",
        &glass(r#""extensions":{"KHR_materials_transmission":{}}"#),
    );
    assert_eq!(scatter_of(&path), [1.0]);
    let path = write(
        dir.path(),
        "c.gltf",
        &glass(r#""extensions":{"KHR_materials_transmission":{"transmissionFactor":1}}"#),
    );
    assert_eq!(scatter_of(&path), [0.0]);
    // No transmission: the default, whatever else makes it a medium.
    let volume = glass(r#""extensions":{"KHR_materials_volume":{"thicknessFactor":1}}"#);
    assert_eq!(
        scatter_of(&write(dir.path(), "d.gltf", &volume)),
        [DEFAULT_SCATTER]
    );
    let extras = glass(r#""extras":{"vnm":{"sigma_t":[1,1,1]}}"#);
    assert_eq!(
        scatter_of(&write(dir.path(), "e.gltf", &extras)),
        [DEFAULT_SCATTER]
    );
    assert_eq!(
        scatter_of(&write(dir.path(), "f.gltf", &tetra_gltf(None))),
        [DEFAULT_SCATTER]
    );
}

#[test]
fn gltf_diffuse_transmission_leaves_scatter_to_transmission_without_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let both = glass(
        r#""extensions":{"KHR_materials_transmission":{"transmissionFactor":0.8},
"KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":1}}"#,
    );
    let scene = loaded(&write(dir.path(), "a.gltf", &both));
    assert!(
        (scene.media[0].scatter - 0.2).abs() < 1e-6,
        "{}",
        scene.media[0].scatter
    );
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let diffuse = glass(
        r#""extensions":{"KHR_materials_volume":{},
"KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":0.5}}"#,
    );
    let scene = loaded(&write(dir.path(), "b.gltf", &diffuse));
    assert_eq!(scene.media[0].scatter, DEFAULT_SCATTER);
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
}

#[test]
fn gltf_transmission_texture_is_warned_about_and_only_the_factor_used() {
    let dir = tempfile::tempdir().unwrap();
    let textured = glass(
        r#""extensions":{"KHR_materials_transmission":{"transmissionFactor":0.5,"transmissionTexture":{"index":0}}}"#,
    )
    .replacen(
        r#""asset""#,
        r#""textures":[{"source":0}],"images":[{"uri":"glass.png"}],"asset""#,
        1,
    );
    let scene = loaded(&write(dir.path(), "a.gltf", &textured));
    assert_eq!(scene.media[0].scatter, 0.5);
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("material \"glass\"")
                && w.contains("transmissionTexture not read")
                && w.contains("transmissionFactor was used")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn gltf_extras_vnm_scatter_overrides_the_extensions() {
    let dir = tempfile::tempdir().unwrap();
    let over = glass(
        r#""extensions":{"KHR_materials_transmission":{"transmissionFactor":0.8}},"extras":{"vnm":{"scatter":0.6}}"#,
    );
    assert_eq!(scatter_of(&write(dir.path(), "a.gltf", &over)), [0.6]);
    let alone = glass(r#""extras":{"vnm":{"scatter":0}}"#);
    assert_eq!(scatter_of(&write(dir.path(), "b.gltf", &alone)), [0.0]);
    // Refused: out of range (by the scene's validation, naming the medium), not a number, a
    // transmissionFactor out of glTF's range.
    let high = glass(r#""extras":{"vnm":{"scatter":1.5}}"#);
    let e = load_scene(&write(dir.path(), "c.gltf", &high))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("c.gltf") && e.contains("medium \"glass\": scatter 1.5 must be in [0, 1]"),
        "{e}"
    );
    let text = glass(r#""extras":{"vnm":{"scatter":"clear"}}"#);
    let e = load_scene(&write(dir.path(), "d.gltf", &text))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("d.gltf") && e.contains("material \"glass\": extras.vnm"),
        "{e}"
    );
    let factor = glass(r#""extensions":{"KHR_materials_transmission":{"transmissionFactor":1.5}}"#);
    let e = load_scene(&write(dir.path(), "e.gltf", &factor))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("e.gltf")
            && e.contains(
                "material \"glass\": KHR_materials_transmission.transmissionFactor 1.5 must be in [0, 1]"
            ),
        "{e}"
    );
}

#[test]
fn a_bake_keeps_scatter_and_an_older_file_without_it_reads_as_1() {
    let mut jelly = medium(
        "jelly",
        cuboid(DVec3::splat(-1.0), DVec3::splat(1.0), 2),
        false,
    );
    jelly.scatter = 0.3;
    let mut cavity = medium("cavity", icosphere(DVec3::ZERO, 0.5, 1), true);
    cavity.scatter = 0.0;
    let bake = bake_once(&scene(vec![jelly, cavity]), &options(6, LutMethod::Exact));
    let scatters = |media: &[MediumInfo]| media.iter().map(|m| m.scatter).collect::<Vec<_>>();
    assert_eq!(scatters(&bake.media), [0.3, 0.0]);

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scatter.vnm");
    write_bake(&bake, &path).unwrap();
    let read = read_bake(&path).unwrap();
    assert_eq!(scatters(&read.media), [0.3, 0.0]);
    assert_eq!(read.media, bake.media);

    // The same file as it was written before the key existed: no `scatter` in its media.
    let bytes = std::fs::read(&path).unwrap();
    let file = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let (_, header) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
    let mut meta = header.metadata().clone().unwrap();
    let mut scene_json: serde_json::Value = serde_json::from_str(&meta["scene"]).unwrap();
    for m in scene_json["media"].as_array_mut().unwrap() {
        assert!(
            m.as_object_mut().unwrap().remove("scatter").is_some(),
            "{m}"
        );
    }
    meta.insert("scene".into(), scene_json.to_string());
    let old = safetensors::serialize(file.tensors(), Some(meta)).unwrap();
    let read = parse_bake(&old).unwrap();
    assert_eq!(scatters(&read.media), [DEFAULT_SCATTER; 2]);
    assert_eq!(read.media[0].roughness, bake.media[0].roughness);
    assert_eq!(read.lut, bake.lut);
}

#[test]
fn bake_metadata_without_scatter_reads_with_the_default() {
    let old =
        r#"{"name": "jelly", "sigma_t": [2, 3, 4], "ior": 1.4, "roughness": 0.4, "channel": 0}"#;
    let m: MediumInfo = serde_json::from_str(old).unwrap();
    assert_eq!(m.scatter, DEFAULT_SCATTER);
    let new = r#"{"name": "jelly", "sigma_t": [2, 3, 4], "ior": 1.4, "roughness": 0.4, "scatter": 0.25, "channel": 0}"#;
    let m: MediumInfo = serde_json::from_str(new).unwrap();
    assert_eq!(m.scatter, 0.25);
}
