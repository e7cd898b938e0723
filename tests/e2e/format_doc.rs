//! docs/FORMAT.md stays true: the documented layout read straight from the safetensors bytes of
//! a generated bake (without vnm's reader) agrees with vnm, and the Python example runs as written.

use crate::common;

use std::path::PathBuf;
use std::process::Command;

use safetensors::SafeTensors;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The bundled cube baked by `vnm bake` at a small resolution (once for both tests).
fn bake_cube() -> PathBuf {
    common::baked("cube_cavity.glb", 10)
}

fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

fn u32s(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks_exact(4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

#[test]
fn documented_layout_matches_a_generated_file() {
    let path = bake_cube();
    let bytes = std::fs::read(&path).unwrap();
    let file = SafeTensors::deserialize(&bytes).unwrap();
    let (_, header) = SafeTensors::read_metadata(&bytes).unwrap();
    let meta = header.metadata().as_ref().unwrap();
    assert_eq!(meta["format"], "vnm-bake");
    assert_eq!(meta["version"], "1");
    let scene: serde_json::Value = serde_json::from_str(&meta["scene"]).unwrap();
    let origin: [f64; 3] = serde_json::from_value(scene["grid"]["origin"].clone()).unwrap();
    let size = scene["grid"]["voxel_size"].as_f64().unwrap();
    let dims: [usize; 3] = serde_json::from_value(scene["grid"]["dims"].clone()).unwrap();
    assert_eq!(scene["lut"]["layout"], "upper-triangular-pairs");
    let scale = scene["lut"]["scale"].as_f64().unwrap();

    let labels = file.tensor("labels").unwrap();
    assert_eq!(labels.shape(), &[dims[2], dims[1], dims[0]]);
    let voxels = u32s(file.tensor("surface_voxels").unwrap().data());
    let points = f32s(file.tensor("surface_points").unwrap().data());
    let s = voxels.len();
    // Linear index x + nx*(y + ny*z) and origin = minimum corner of voxel 0: every surface point
    // lies in the box of its voxel.
    for (id, v) in voxels.iter().enumerate() {
        let v = *v as usize;
        let cell = [
            v % dims[0],
            (v / dims[0]) % dims[1],
            v / (dims[0] * dims[1]),
        ];
        for a in 0..3 {
            let lo = origin[a] + cell[a] as f64 * size;
            let p = points[3 * id + a] as f64;
            assert!(
                p >= lo - 1e-6 * size && p <= lo + size + 1e-6 * size,
                "surface point {id} outside its voxel"
            );
        }
    }
    // Pair rows: the documented formula, read from raw bytes, equals vnm's reader.
    let lut = file.tensor("lut").unwrap();
    let channels = lut.shape()[1];
    assert_eq!(lut.shape()[0], s * (s + 1) / 2);
    let raw: Vec<u16> = lut
        .data()
        .chunks_exact(2)
        .map(|b| u16::from_le_bytes([b[0], b[1]]))
        .collect();
    let bake = vnm_bake::read_bake(&path).unwrap();
    for (i, j) in [(0, 0), (0, s - 1), (3, 17), (s / 2, s / 3), (s - 1, s - 1)] {
        let row = i.max(j) * (i.max(j) + 1) / 2 + i.min(j);
        for c in 0..channels {
            let documented = raw[row * channels + c] as f64 * scale;
            // vnm's reader multiplies in f32: equal to f32 precision.
            let read = bake.lut.length(i, j, c) as f64;
            assert!(
                (documented - read).abs() <= 1e-6 * documented.abs() + 1e-12,
                "{documented} vs {read}"
            );
        }
        if i == j {
            assert_eq!(raw[row * channels], 0, "diagonal rows are zero");
        }
    }
}

/// The Python example of docs/FORMAT.md, run as written, prints what `vnm inspect --pair` says.
#[test]
fn python_example_runs_as_written() {
    let doc = std::fs::read_to_string(root().join("docs/FORMAT.md")).unwrap();
    let start = doc
        .find("<!-- example:start -->")
        .expect("example start marker");
    let end = doc
        .find("<!-- example:end -->")
        .expect("example end marker");
    let block = &doc[start..end];
    let code_start = block.find("```python\n").expect("python block") + "```python\n".len();
    let code = &block[code_start..block.rfind("```").unwrap()];
    assert!(code.lines().count() <= 12, "the example should stay short");

    let probe = Command::new("python3")
        .args(["-c", "import numpy, safetensors"])
        .output();
    match probe {
        Ok(o) if o.status.success() => {}
        _ => panic!("python3 with numpy and safetensors is needed: pip install numpy safetensors"),
    }
    let dir = tempfile::tempdir().unwrap();
    let path = bake_cube();
    let script = dir.path().join("example.py");
    std::fs::write(&script, code).unwrap();
    let (i, j) = (4, 150);
    let o = Command::new("python3")
        .arg(&script)
        .arg(&path)
        .args([i.to_string(), j.to_string()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8_lossy(&o.stdout).into_owned();

    let inspect = Command::new(env!("CARGO_BIN_EXE_vnm"))
        .arg("inspect")
        .arg(&path)
        .args(["--json", "--pair", &i.to_string(), &j.to_string()])
        .output()
        .unwrap();
    let pair: serde_json::Value = serde_json::from_slice(&inspect.stdout).unwrap();
    let lines: Vec<&str> = printed.lines().collect();
    let lengths = pair["lengths"].as_array().unwrap();
    assert_eq!(lines.len(), lengths.len(), "{printed}");
    for (line, l) in lines.iter().zip(lengths) {
        let (name, value) = line.rsplit_once(' ').unwrap();
        assert_eq!(name, l["medium"].as_str().unwrap());
        let value: f64 = value.parse().unwrap();
        assert!(
            (value - l["length"].as_f64().unwrap()).abs() <= 1e-6 * (1.0 + value.abs()),
            "{line} vs {l}"
        );
    }
}

/// A `--lut light` file as FORMAT.md documents it: `lut.mode` "light", `lut.layout` "none", every
/// tensor but `lut`; vnm reads it back; `inspect --pair` refuses it.
#[test]
fn light_bake_file_is_as_documented() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cube-light.vnm");
    let scene = root().join("assets/cube_cavity.glb");
    let out = Command::new(env!("CARGO_BIN_EXE_vnm"))
        .arg("bake")
        .arg(&scene)
        .args(["--res", "10", "--lut", "light", "--quiet", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&path).unwrap();
    let file = SafeTensors::deserialize(&bytes).unwrap();
    let (_, header) = SafeTensors::read_metadata(&bytes).unwrap();
    let meta = header.metadata().as_ref().unwrap();
    assert_eq!(meta["version"], "1");
    let scene_json: serde_json::Value = serde_json::from_str(&meta["scene"]).unwrap();
    assert_eq!(scene_json["lut"]["mode"], "light");
    assert_eq!(scene_json["lut"]["layout"], "none");
    assert!(scene_json["lut"]["scale"].as_f64().unwrap() > 0.0);
    assert!(
        file.tensor("lut").is_err(),
        "a light bake has no lut tensor"
    );
    for name in [
        "labels",
        "surface_voxels",
        "surface_points",
        "surface_normals",
        "surface_medium",
        "mesh_positions",
        "mesh_normals",
        "mesh_triangles",
        "triangle_medium",
        "triangle_exterior",
    ] {
        assert!(file.tensor(name).is_ok(), "{name}");
    }
    let bake = vnm_bake::read_bake(&path).unwrap();
    assert_eq!(bake.lut.mode(), vnm_bake::LutMode::Light);
    let full = vnm_bake::read_bake(&bake_cube()).unwrap();
    assert_eq!(bake.surface_voxels, full.surface_voxels);
    assert_eq!(bake.lut.scale, full.lut.scale);
    let pair = Command::new(env!("CARGO_BIN_EXE_vnm"))
        .arg("inspect")
        .arg(&path)
        .args(["--pair", "0", "1"])
        .output()
        .unwrap();
    assert!(!pair.status.success());
    assert!(String::from_utf8_lossy(&pair.stderr).contains("light bake"));
}

/// A version-1 file written before light bakes existed (no `lut.mode`) still reads, as full.
#[test]
fn files_without_a_lut_mode_read_as_full() {
    let bytes = std::fs::read(bake_cube()).unwrap();
    let file = SafeTensors::deserialize(&bytes).unwrap();
    let (_, header) = SafeTensors::read_metadata(&bytes).unwrap();
    let mut meta = header.metadata().clone().unwrap();
    let mut scene: serde_json::Value = serde_json::from_str(&meta["scene"]).unwrap();
    scene["lut"].as_object_mut().unwrap().remove("mode");
    meta.insert("scene".into(), scene.to_string());
    let old = safetensors::serialize(file.tensors(), Some(meta)).unwrap();
    let read = vnm_bake::parse_bake(&old).unwrap();
    let now = vnm_bake::parse_bake(&bytes).unwrap();
    assert_eq!(read.lut.mode(), vnm_bake::LutMode::Full);
    assert_eq!(read.lut, now.lut);
}
