//! Roughness per medium from every input format (glTF `roughnessFactor`, scene TOML
//! `roughness`, MTL `Pr` or `Ns`), and bake-file metadata written before the key existed.

use std::path::Path;

use crate::common::{tetra_gltf, write, TETRA_OBJ};
use vnm_bake::{load_scene, roughness_from_phong_exponent, MediumInfo, DEFAULT_ROUGHNESS};

fn roughness_of(path: &Path) -> Vec<f32> {
    load_scene(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .media
        .iter()
        .map(|m| m.roughness)
        .collect()
}

#[test]
fn gltf_roughness_factor_its_default_and_no_material() {
    let dir = tempfile::tempdir().unwrap();
    let bundled = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/cube_cavity.glb");
    // jelly 0.1, cavity 0.0 as the asset generator writes them.
    assert_eq!(roughness_of(&bundled), [0.1, 0.0]);
    // Translucent materials (KHR_materials_transmission; a plain material would be opaque).
    let given = r#"{"name":"a","pbrMetallicRoughness":{"roughnessFactor":0.35},"extensions":{"KHR_materials_transmission":{"transmissionFactor":1}}}"#;
    assert_eq!(
        roughness_of(&write(dir.path(), "a.gltf", &tetra_gltf(Some(given)))),
        [0.35]
    );
    // A material without roughnessFactor: glTF's default, 1.
    let silent = r#"{"name":"b","extensions":{"KHR_materials_volume":{}}}"#;
    assert_eq!(
        roughness_of(&write(dir.path(), "b.gltf", &tetra_gltf(Some(silent)))),
        [1.0]
    );
    // extras.vnm overrides.
    let extras = r#"{"name":"c","pbrMetallicRoughness":{"roughnessFactor":0.9},"extras":{"vnm":{"roughness":0.05}}}"#;
    assert_eq!(
        roughness_of(&write(dir.path(), "c.gltf", &tetra_gltf(Some(extras)))),
        [0.05]
    );
    // No material at all: vnm's default.
    assert_eq!(
        roughness_of(&write(dir.path(), "d.gltf", &tetra_gltf(None))),
        [DEFAULT_ROUGHNESS]
    );
}

#[test]
fn mtl_pr_then_ns_then_the_default() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write(dir.path(), "t.obj", TETRA_OBJ);
    // `vnm_sigma_t` makes the material a medium's (without a vnm_ key it would be opaque).
    let with = |mtl: &str| {
        write(
            dir.path(),
            "t.mtl",
            &format!("newmtl m\nvnm_sigma_t 1 1 1\n{mtl}"),
        );
        load_scene(&obj).map(|s| s.media[0].roughness)
    };
    assert_eq!(with("Pr 0.3\nNs 10\n").unwrap(), 0.3);
    assert_eq!(
        with("Ns 1000\n").unwrap(),
        roughness_from_phong_exponent(1000.0)
    );
    assert_eq!(with("Ni 1.4\n").unwrap(), DEFAULT_ROUGHNESS);
    let e = with("Pr 2\n").unwrap_err().to_string();
    assert!(e.contains("Pr") && e.contains("t.obj"), "{e}");
}

#[test]
fn phong_exponent_mapping_is_walters_equivalence() {
    // alpha = sqrt(2 / (Ns + 2)), roughness = sqrt(alpha).
    assert_eq!(roughness_from_phong_exponent(0.0), 1.0);
    assert!((roughness_from_phong_exponent(1000.0) - 0.211_3).abs() < 1e-4);
    assert!((roughness_from_phong_exponent(98.0) - 0.02f32.sqrt().sqrt()).abs() < 1e-6);
    for ns in [f32::NAN, -5.0, f32::INFINITY, 1e30] {
        let r = roughness_from_phong_exponent(ns);
        assert!((0.0..=1.0).contains(&r), "Ns {ns}: {r}");
    }
}

#[test]
fn toml_roughness_with_default_and_range_check() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "t.obj",
        &TETRA_OBJ.replace("mtllib t.mtl\n", ""),
    );
    let scene = |extra: &str| {
        let text = format!(
            "[[medium]]\nname = \"jelly\"\nmesh = \"t.obj\"\nsigma_t = [1.0, 1.0, 1.0]\n{extra}"
        );
        load_scene(&write(dir.path(), "s.toml", &text)).map(|s| s.media[0].roughness)
    };
    assert_eq!(scene("roughness = 0.6\n").unwrap(), 0.6);
    assert_eq!(scene("").unwrap(), DEFAULT_ROUGHNESS);
    let e = scene("roughness = -0.1\n").unwrap_err().to_string();
    assert!(e.contains("roughness -0.1 must be in [0, 1]"), "{e}");
}

#[test]
fn bake_metadata_without_roughness_reads_with_the_default() {
    let old = r#"{"name": "jelly", "sigma_t": [2, 3, 4], "ior": 1.4, "channel": 0}"#;
    let m: MediumInfo = serde_json::from_str(old).unwrap();
    assert_eq!(m.roughness, DEFAULT_ROUGHNESS);
    let new =
        r#"{"name": "jelly", "sigma_t": [2, 3, 4], "ior": 1.4, "roughness": 0.4, "channel": 0}"#;
    let m: MediumInfo = serde_json::from_str(new).unwrap();
    assert_eq!(m.roughness, 0.4);
}
