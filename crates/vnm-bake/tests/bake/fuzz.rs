//! Mutation fuzzing of the .vnm reader and the scene parsers: damaged input is refused with an
//! error, never a panic, and never makes the reader allocate more than the file holds.
//! Inputs that once broke a parser are kept in tests/corpus/ and replayed here.

use std::path::Path;
use std::sync::OnceLock;

use crate::common::*;
use glam::DVec3;
use proptest::prelude::*;
use vnm_bake::{parse_bake, write_bake, LutMethod};

/// An intact .vnm file of a small cube with a cavity (baked and written once; a fresh copy each
/// call).
fn small_bake_bytes() -> Vec<u8> {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES
        .get_or_init(|| {
            let s = scene(vec![
                medium(
                    "jelly",
                    cuboid(DVec3::splat(-1.0), DVec3::splat(1.0), 2),
                    false,
                ),
                medium("cavity", icosphere(DVec3::ZERO, 0.5, 1), true),
            ]);
            let b = bake_once(&s, &options(6, LutMethod::Exact));
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("small.vnm");
            write_bake(&b, &path).unwrap();
            std::fs::read(path).unwrap()
        })
        .clone()
}

#[test]
fn intact_file_round_trips() {
    let bytes = small_bake_bytes();
    let b = parse_bake(&bytes).expect("intact file parses");
    assert!(b.surface_voxels.len() > 10);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Flipped bytes anywhere (header included) and truncation: an error or a valid bake.
    #[test]
    fn damaged_bake_files_never_panic(
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in proptest::option::of(any::<prop::sample::Index>()),
    ) {
        let mut bytes = small_bake_bytes();
        for (at, value) in flips {
            let i = at.index(bytes.len());
            bytes[i] ^= value | 1;
        }
        if let Some(cut) = cut {
            bytes.truncate(cut.index(bytes.len()));
        }
        if let Ok(b) = parse_bake(&bytes) {
            // Whatever parsed is self-consistent.
            prop_assert_eq!(b.labels.len(), b.grid.voxel_count());
            prop_assert_eq!(b.surface_points.len(), b.surface_voxels.len());
        }
    }

    /// Mutated OBJ and TOML scenes: an error or a valid scene, never a panic.
    #[test]
    fn mutated_scene_text_never_panics(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), "[ -~\n]{0,4}"), 1..6),
        toml in any::<bool>(),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let obj = "mtllib m.mtl\no cube\nusemtl jelly\nv -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\nf 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
        let mtl = "newmtl jelly\nNi 1.4\nvnm_sigma_t 1 2 3\n";
        let scene_toml = "name = \"x\"\n[[medium]]\nname = \"jelly\"\nmesh = \"cube.obj\"\nsigma_t = [1.0, 2.0, 3.0]\nior = 1.4\n";
        let mut text: Vec<char> = if toml { scene_toml } else { obj }.chars().collect();
        for (at, insert) in edits {
            let i = at.index(text.len());
            text.splice(i..(i + 2).min(text.len()), insert.chars());
        }
        let text: String = text.into_iter().collect();
        std::fs::write(dir.path().join("cube.obj"), if toml { obj } else { &text }).unwrap();
        std::fs::write(dir.path().join("m.mtl"), mtl).unwrap();
        let path = if toml {
            std::fs::write(dir.path().join("scene.toml"), &text).unwrap();
            dir.path().join("scene.toml")
        } else {
            dir.path().join("cube.obj")
        };
        let _ = vnm_bake::load_scene(&path);
    }
}

/// A header that claims an enormous tensor is refused before anything that size is allocated.
#[test]
fn huge_claims_do_not_allocate() {
    let header = br#"{"__metadata__":{"format":"vnm-bake","version":"1"},"lut":{"dtype":"U16","shape":[4000000000,3],"data_offsets":[0,24000000000]}}"#;
    let mut bytes = (header.len() as u64).to_le_bytes().to_vec();
    bytes.extend_from_slice(header);
    bytes.extend_from_slice(&[0u8; 64]);
    let err = parse_bake(&bytes).unwrap_err();
    assert!(
        err.contains("truncated") || err.contains("safetensors"),
        "{err}"
    );
    let mut huge_len = u64::MAX.to_le_bytes().to_vec();
    huge_len.extend_from_slice(b"{}");
    assert!(parse_bake(&huge_len).is_err());
}

/// Inputs kept because they once broke a parser: each must be refused or parsed, not panic.
#[test]
fn corpus_regressions() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        match path.extension().and_then(|e| e.to_str()) {
            Some("vnm") => {
                let _ = parse_bake(&std::fs::read(&path).unwrap());
            }
            Some("obj" | "toml" | "gltf" | "glb") => {
                let _ = vnm_bake::load_scene(&path);
            }
            _ => continue,
        }
        count += 1;
    }
    assert!(count > 0, "the corpus in {} is empty", dir.display());
}
