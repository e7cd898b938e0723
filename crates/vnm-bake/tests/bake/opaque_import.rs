//! Opaque or translucent, as each importer decides (docs/DECISIONS.md, "Opaque or translucent"):
//! a glTF jelly cube with KHR_materials_volume beside a plain metallic-roughness floor, an OBJ
//! with a `vnm_` material and a plain one, a scene TOML with `[[opaque]]` and placements, and the
//! input they refuse. The bake fits the translucent media only.

use std::path::{Path, PathBuf};

use glam::DVec3;
use vnm_bake::shapes::cuboid;
use vnm_bake::{load_scene, roughness_from_phong_exponent, LutMethod, Mesh, Scene};

use crate::common::options;

/// One mesh of a glTF file: its name, the material index of its one primitive (or none), and
/// its triangles.
struct GltfMesh<'a> {
    name: &'a str,
    material: Option<usize>,
    mesh: Mesh,
}

/// Writes `name.gltf` and `name.bin` in `dir`: `meshes` (each one primitive, POSITION and u32
/// indices, no NORMAL), `nodes` and `materials` as given (JSON arrays' items), and one image
/// (`absent.png`, never written: the importer reads no texture) for materials that name texture
/// 0. Every node of `nodes` is in the scene.
fn write_gltf(
    dir: &Path,
    name: &str,
    meshes: &[GltfMesh],
    nodes: &[&str],
    materials: &[&str],
) -> PathBuf {
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut mesh_json) = (Vec::new(), Vec::new(), Vec::new());
    for m in meshes {
        let start = bin.len();
        let (lo, hi) = m.mesh.bounds().expect("a mesh with vertices");
        for p in &m.mesh.positions {
            for c in p.as_vec3().to_array() {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        let positions_len = bin.len() - start;
        for t in &m.mesh.triangles {
            for i in t {
                bin.extend_from_slice(&i.to_le_bytes());
            }
        }
        let v = views.len();
        views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {start}, "byteLength": {positions_len}}}"#
        ));
        views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {}, "byteLength": {}}}"#,
            start + positions_len,
            bin.len() - start - positions_len
        ));
        let a = accessors.len();
        let (lo, hi) = (lo.as_vec3().to_array(), hi.as_vec3().to_array());
        accessors.push(format!(
            r#"{{"bufferView": {v}, "componentType": 5126, "count": {}, "type": "VEC3", "min": {lo:?}, "max": {hi:?}}}"#,
            m.mesh.positions.len()
        ));
        accessors.push(format!(
            r#"{{"bufferView": {}, "componentType": 5125, "count": {}, "type": "SCALAR"}}"#,
            v + 1,
            m.mesh.triangles.len() * 3
        ));
        let material = m
            .material
            .map(|k| format!(r#", "material": {k}"#))
            .unwrap_or_default();
        mesh_json.push(format!(
            r#"{{"name": "{}", "primitives": [{{"attributes": {{"POSITION": {a}}}, "indices": {}{material}}}]}}"#,
            m.name,
            a + 1
        ));
    }
    std::fs::write(dir.join(format!("{name}.bin")), &bin).unwrap();
    let scene_nodes: Vec<String> = (0..nodes.len()).map(|i| i.to_string()).collect();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_materials_volume"],
  "buffers": [{{"uri": "{name}.bin", "byteLength": {len}}}],
  "bufferViews": [{views}],
  "accessors": [{accessors}],
  "meshes": [{meshes}],
  "materials": [{materials}],
  "images": [{{"uri": "absent.png"}}],
  "textures": [{{"source": 0}}],
  "nodes": [{nodes}],
  "scenes": [{{"nodes": [{scene_nodes}]}}], "scene": 0}}"#,
        len = bin.len(),
        views = views.join(", "),
        accessors = accessors.join(",\n  "),
        meshes = mesh_json.join(", "),
        materials = materials.join(",\n  "),
        nodes = nodes.join(", "),
        scene_nodes = scene_nodes.join(", "),
    );
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, json).unwrap();
    path
}

/// The jelly: a translucent material (KHR_materials_volume).
const JELLY: &str = r#"{"name": "jelly", "extensions": {"KHR_materials_volume": {"attenuationColor": [0.5, 0.5, 0.5], "attenuationDistance": 1.0}}}"#;
/// The floor's plain metallic-roughness material.
const PAINTED: &str = r#"{"name": "painted", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0], "metallicFactor": 0.3, "roughnessFactor": 0.7}}"#;

/// A unit jelly cube at `0..1` and a 20 x 0.2 x 20 floor slab (top face at y = 0 in its mesh)
/// whose node `floor` moves it by `floor_at`; `floor_material` is the floor's material JSON.
fn jelly_and_floor(dir: &Path, name: &str, floor_material: &str, floor_at: DVec3) -> PathBuf {
    let slab = cuboid(
        DVec3::new(-10.0, -0.2, -10.0),
        DVec3::new(10.0, 0.0, 10.0),
        1,
    );
    write_gltf(
        dir,
        name,
        &[
            GltfMesh {
                name: "cube",
                material: Some(0),
                mesh: cuboid(DVec3::ZERO, DVec3::ONE, 1),
            },
            GltfMesh {
                name: "slab",
                material: Some(1),
                mesh: slab,
            },
        ],
        &[
            r#"{"name": "jelly cube", "mesh": 0}"#,
            &format!(
                r#"{{"name": "floor", "mesh": 1, "translation": [{}, {}, {}]}}"#,
                floor_at.x, floor_at.y, floor_at.z
            ),
        ],
        &[JELLY, floor_material],
    )
}

fn load(path: &Path) -> Scene {
    load_scene(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn assert_close(a: DVec3, b: DVec3, what: &str) {
    assert!((a - b).length() < 1e-5, "{what}: {a} is not {b}");
}

#[test]
fn a_gltf_floor_is_opaque_and_the_grid_fits_the_jelly() {
    let dir = tempfile::tempdir().unwrap();
    // The floor's top three units under the cube's bottom face.
    let path = jelly_and_floor(dir.path(), "scene", PAINTED, DVec3::new(0.0, -3.0, 0.0));
    let scene = load(&path);
    let media: Vec<&str> = scene.media.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(media, ["jelly"]);
    assert_eq!(scene.opaque.len(), 1);
    let floor = &scene.opaque[0];
    assert_eq!(floor.name, "floor", "named after its node");
    assert_eq!(floor.material.base_color, [0.2, 0.4, 0.6]);
    assert_eq!(floor.material.metallic, 0.3);
    assert_eq!(floor.material.roughness, 0.7);
    assert_eq!(floor.mesh.triangles.len(), 12);
    assert_eq!(floor.mesh.normals.len(), floor.mesh.positions.len());
    // The node's translation moved it: its top is at y = -3.
    let (lo, hi) = floor.mesh.bounds().unwrap();
    assert_close(lo, DVec3::new(-10.0, -3.2, -10.0), "floor min");
    assert_close(hi, DVec3::new(10.0, -3.0, 10.0), "floor max");
    assert!(
        scene.warnings.is_empty(),
        "a plain material three units away: {:?}",
        scene.warnings
    );
    // The scene's bounds, and the bake's grid, are the cube's.
    let (lo, hi) = scene.bounds().unwrap();
    assert_close(lo, DVec3::ZERO, "bounds min");
    assert_close(hi, DVec3::ONE, "bounds max");
    let bake = vnm_bake::bake(&scene, &options(20, LutMethod::Exact)).unwrap();
    // 20 voxels along the cube's side, 0.75 voxel of padding each side: 1 / 18.5 each.
    assert_eq!(bake.grid.dims, [20, 20, 20]);
    assert!(
        (bake.grid.voxel_size - 1.0 / 18.5).abs() < 1e-9,
        "voxel size {} (the floor would make it 20 / 18.5)",
        bake.grid.voxel_size
    );
    assert!(
        bake.grid.origin[1] > -0.1,
        "grid origin {:?}",
        bake.grid.origin
    );
    assert_eq!(bake.mesh.triangles.len(), 12, "only the cube is baked");
    // The same as a bake of the jelly alone.
    let mut alone = scene.clone();
    alone.opaque.clear();
    let alone = vnm_bake::bake(&alone, &options(20, LutMethod::Exact)).unwrap();
    assert_eq!(bake.grid, alone.grid);
    assert_eq!(bake.labels, alone.labels);
    assert_eq!(bake.surface_points, alone.surface_points);
}

#[test]
fn a_floor_through_the_jelly_is_named_in_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let cut = load(&jelly_and_floor(
        dir.path(),
        "cut",
        PAINTED,
        DVec3::new(0.0, 0.5, 0.0),
    ));
    let expected = "opaque \"floor\" cuts into medium \"jelly\": the medium is baked whole and \
                    each pixel shows the nearer surface";
    assert!(
        cut.warnings.iter().any(|w| w == expected),
        "{:?}",
        cut.warnings
    );
    // Resting on it (the cube's bottom face on the floor's top) is not cutting.
    let resting = load(&jelly_and_floor(
        dir.path(),
        "resting",
        PAINTED,
        DVec3::ZERO,
    ));
    assert!(resting.warnings.is_empty(), "{:?}", resting.warnings);
    // The cut changes nothing in the bake's input.
    assert_eq!(cut.media, resting.media);
}

#[test]
fn what_a_gltf_material_holds_that_is_not_modelled_is_warned() {
    let dir = tempfile::tempdir().unwrap();
    let textured = r#"{"name": "painted", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0], "baseColorTexture": {"index": 0}}, "alphaMode": "BLEND", "emissiveFactor": [1, 0, 0], "extensions": {"KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 0.5}}}"#;
    let path = jelly_and_floor(dir.path(), "textured", textured, DVec3::new(0.0, -3.0, 0.0));
    let scene = load(&path);
    // Still opaque (diffuse transmission is not KHR_materials_transmission), its factor kept.
    assert_eq!(scene.media.len(), 1);
    assert_eq!(scene.opaque[0].material.base_color, [0.2, 0.4, 0.6]);
    // The texture's image is not there: named, with the reason, in a warning of its own.
    assert_eq!(scene.warnings.len(), 2, "{:?}", scene.warnings);
    assert!(scene.opaque[0].texture.is_none());
    let missing = &scene.warnings[0];
    for needle in [
        "material \"painted\" (opaque): baseColorTexture not read (image 0 (absent.png): ",
        "), its factor was used",
    ] {
        assert!(
            missing.contains(needle),
            "{needle:?} missing from {missing}"
        );
    }
    let w = &scene.warnings[1];
    for needle in [
        "material \"painted\"",
        "alphaMode BLEND not modelled, drawn opaque",
        "emission",
        "KHR_materials_diffuse_transmission not read",
    ] {
        assert!(w.contains(needle), "{needle:?} missing from {w}");
    }
}

#[test]
fn gltf_opaque_surfaces_group_by_node_and_material() {
    let dir = tempfile::tempdir().unwrap();
    // The slab mesh twice (a named node and an unnamed one), and a bare cube: no material, a
    // medium.
    let path = write_gltf(
        dir.path(),
        "grouped",
        &[
            GltfMesh {
                name: "cube",
                material: None,
                mesh: cuboid(DVec3::ZERO, DVec3::ONE, 1),
            },
            GltfMesh {
                name: "slab",
                material: Some(0),
                mesh: cuboid(DVec3::splat(-1.0), DVec3::new(1.0, 0.0, 1.0), 1),
            },
        ],
        &[
            r#"{"mesh": 0}"#,
            r#"{"name": "left", "mesh": 1, "translation": [-5, 0, 0]}"#,
            r#"{"mesh": 1, "translation": [5, 0, 0], "scale": [1, 2, 1]}"#,
        ],
        &[PAINTED],
    );
    let scene = load(&path);
    assert_eq!(
        scene.media.len(),
        1,
        "a primitive without a material is a medium"
    );
    let names: Vec<&str> = scene.opaque.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["left", "slab"], "node name, else mesh name");
    let (lo, hi) = scene.opaque[1].mesh.bounds().unwrap();
    assert_close(lo, DVec3::new(4.0, -2.0, -1.0), "scaled and moved");
    assert_close(hi, DVec3::new(6.0, 0.0, 1.0), "scaled and moved");
}

#[test]
fn obj_plain_materials_are_opaque_vnm_materials_media() {
    let dir = tempfile::tempdir().unwrap();
    let mut obj = String::from("mtllib scene.mtl\no cube\nusemtl jelly\n");
    let cube = cuboid(DVec3::ZERO, DVec3::ONE, 1);
    let floor = cuboid(DVec3::new(-5.0, -3.2, -5.0), DVec3::new(5.0, -3.0, 5.0), 1);
    for p in cube.positions.iter().chain(&floor.positions) {
        obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &cube.triangles {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    obj += "o floor\nusemtl wood\n";
    let base = cube.positions.len() as u32 + 1;
    for t in &floor.triangles {
        obj += &format!("f {} {} {}\n", t[0] + base, t[1] + base, t[2] + base);
    }
    std::fs::write(dir.path().join("scene.obj"), obj).unwrap();
    std::fs::write(
        dir.path().join("scene.mtl"),
        "newmtl jelly\nNi 1.4\nvnm_sigma_t 1 2 3\n\nnewmtl wood\nKd 0.5 0.3 0.1\nNs 100\nPm 0.2\nNi 1.45\nd 1\nmap_Kd wood.png\n",
    )
    .unwrap();
    let scene = load(&dir.path().join("scene.obj"));
    assert_eq!(scene.media.len(), 1);
    assert_eq!(scene.media[0].name, "jelly");
    assert_eq!(scene.media[0].sigma_t, [1.0, 2.0, 3.0]);
    assert_eq!(scene.opaque.len(), 1);
    let wood = &scene.opaque[0];
    assert_eq!(wood.name, "floor", "named after the group");
    assert_eq!(wood.material.base_color, [0.5, 0.3, 0.1]);
    assert_eq!(wood.material.metallic, 0.2);
    assert_eq!(
        wood.material.roughness,
        roughness_from_phong_exponent(100.0)
    );
    assert_eq!(wood.mesh.triangles.len(), 12);
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(
        scene.warnings[0].contains("material \"wood\"")
            && scene.warnings[0].contains("map_Kd not read (")
            && scene.warnings[0].contains("wood.png")
            && scene.warnings[0].contains("), Kd was used"),
        "{}",
        scene.warnings[0]
    );
    assert_close(
        scene.bounds().unwrap().0,
        DVec3::ZERO,
        "bounds of the jelly",
    );

    // Without any vnm_ key nothing is translucent: a scene of opaque surfaces (it renders),
    // whose bake is refused, naming the surfaces.
    std::fs::write(
        dir.path().join("scene.mtl"),
        "newmtl jelly\nNi 1.4\n\nnewmtl wood\nKd 0.5 0.3 0.1\n",
    )
    .unwrap();
    let opaque = load(&dir.path().join("scene.obj"));
    assert!(opaque.media.is_empty() && opaque.opaque.len() == 2);
    let e = vnm_bake::bake(&opaque, &vnm_bake::BakeOptions::default())
        .unwrap_err()
        .to_string();
    assert_eq!(Some(e.clone()), opaque.nothing_to_bake());
    for needle in ["only opaque surfaces", "\"cube\"", "\"floor\""] {
        assert!(e.contains(needle), "{needle:?} missing from {e}");
    }
    // A misspelt vnm_ key still makes a medium, and is named.
    std::fs::write(
        dir.path().join("scene.mtl"),
        "newmtl jelly\nvnm_sigmat 1 2 3\n\nnewmtl wood\nKd 0.5 0.3 0.1\n",
    )
    .unwrap();
    let misspelt = load(&dir.path().join("scene.obj"));
    assert_eq!(misspelt.media[0].name, "jelly");
    assert!(
        misspelt
            .warnings
            .iter()
            .any(|w| w.contains("material \"jelly\"") && w.contains("vnm_sigmat")),
        "{:?}",
        misspelt.warnings
    );
    // Without the MTL every group is a medium, as before.
    std::fs::remove_file(dir.path().join("scene.mtl")).unwrap();
    let bare = load(&dir.path().join("scene.obj"));
    assert_eq!(bare.media.len(), 1);
    assert!(bare.opaque.is_empty());
}

/// A signed volume: positive for a closed mesh whose faces point out.
fn signed_volume(mesh: &Mesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

fn write_obj(path: &Path, mesh: &Mesh) {
    let mut text = String::new();
    for p in &mesh.positions {
        text += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &mesh.triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn toml_opaque_tables_and_placements() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(
        &dir.path().join("cube.obj"),
        &cuboid(DVec3::ZERO, DVec3::ONE, 1),
    );
    // One triangle with its corners on the axes (an open sheet).
    std::fs::write(
        dir.path().join("sheet.obj"),
        "v 1 0 0\nv 0 0 1\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let toml = r#"
name = "placed"
[[medium]]
name = "jelly"
mesh = "cube.obj"
sigma_t = [1.0, 1.0, 1.0]
translate = [5, 0, 0]  # integers are numbers too
[[medium]]
name = "mirrored"
mesh = "cube.obj"
sigma_t = [1.0, 1.0, 1.0]
scale = [-2.0, 1.0, 1.0]
[[opaque]]
name = "sheet"
mesh = "sheet.obj"
base_color = [0.1, 0.2, 0.3]
metallic = 1.0
roughness = 0.25
scale = 2.0
rotate = [90.0, 90.0, 0.0]
translate = [0.0, 0.0, -2.0]
[[opaque]]
name = "plain"
mesh = "sheet.obj"
translate = [0.0, -10.0, 0.0]
"#;
    std::fs::write(dir.path().join("scene.toml"), toml).unwrap();
    let scene = load(&dir.path().join("scene.toml"));
    let (lo, hi) = scene.media[0].mesh.bounds().unwrap();
    assert_close(lo, DVec3::new(5.0, 0.0, 0.0), "translated min");
    assert_close(hi, DVec3::new(6.0, 1.0, 1.0), "translated max");
    // A mirror keeps the faces pointing out (the winding flips with it).
    let mirrored = &scene.media[1].mesh;
    assert_close(
        mirrored.bounds().unwrap().0,
        DVec3::new(-2.0, 0.0, 0.0),
        "mirrored min",
    );
    assert!(
        (signed_volume(mirrored) - 2.0).abs() < 1e-9,
        "{}",
        signed_volume(mirrored)
    );
    assert!(
        !scene
            .warnings
            .iter()
            .any(|w| w.contains("mirrored") && w.contains("flipped")),
        "{:?}",
        scene.warnings
    );

    let sheet = &scene.opaque[0];
    assert_eq!(sheet.material.base_color, [0.1, 0.2, 0.3]);
    assert_eq!(
        (sheet.material.metallic, sheet.material.roughness),
        (1.0, 0.25)
    );
    // Scaled by 2, turned 90 degrees about x (y -> z), then about y (z -> x), then moved:
    // (0, 1, 0) lands at (2, 0, -2); about y first, then x, it would land at (0, 0, 0).
    let p = sheet.mesh.positions[2];
    assert_close(p, DVec3::new(2.0, 0.0, -2.0), "placed vertex");
    // (1, 0, 0) -> (2, 0, 0) -> (2, 0, 0) -> (0, 0, -2) -> (0, 0, -4).
    assert_close(
        sheet.mesh.positions[0],
        DVec3::new(0.0, 0.0, -4.0),
        "placed vertex",
    );
    // Its normal turned with it: the face normal of the placed triangle.
    let [a, b, c] = sheet.mesh.triangles[0].map(|i| sheet.mesh.positions[i as usize]);
    let face = (b - a).cross(c - a).normalize();
    for i in sheet.mesh.triangles[0] {
        let n = sheet.mesh.normals[i as usize].as_dvec3();
        assert!(n.distance(face) < 1e-5, "normal {n}, face {face}");
    }
    let plain = &scene.opaque[1];
    assert_eq!(plain.material, vnm_bake::OpaqueMaterial::PLAIN);
    assert_eq!(plain.material.base_color, [0.8; 3]);
    assert_eq!(
        (plain.material.metallic, plain.material.roughness),
        (0.0, 0.5)
    );
    // The bounds are the media's.
    let (lo, hi) = scene.bounds().unwrap();
    assert_close(lo, DVec3::new(-2.0, 0.0, 0.0), "bounds min");
    assert_close(hi, DVec3::new(6.0, 1.0, 1.0), "bounds max");
}

#[test]
fn a_toml_table_takes_every_mesh_of_its_file_whatever_its_materials() {
    let dir = tempfile::tempdir().unwrap();
    // An OBJ whose material has no vnm_ key (opaque on its own), and a glTF of an opaque floor.
    let mut obj = String::from("mtllib plain.mtl\nusemtl plain\n");
    let cube = cuboid(DVec3::ZERO, DVec3::ONE, 1);
    for p in &cube.positions {
        obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &cube.triangles {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(dir.path().join("plain.obj"), obj).unwrap();
    std::fs::write(dir.path().join("plain.mtl"), "newmtl plain\nKd 1 0 0\n").unwrap();
    write_gltf(
        dir.path(),
        "floor",
        &[GltfMesh {
            name: "slab",
            material: Some(0),
            mesh: cuboid(DVec3::new(-5.0, -1.0, -5.0), DVec3::new(5.0, -0.5, 5.0), 1),
        }],
        &[r#"{"name": "floor", "mesh": 0}"#],
        &[PAINTED],
    );
    let toml = "[[medium]]\nname = \"jelly\"\nmesh = \"plain.obj\"\nsigma_t = [1.0, 1.0, 1.0]\n\
                [[opaque]]\nname = \"ground\"\nmesh = \"floor.gltf\"\nbase_color = [0.1, 0.1, 0.1]\n\
                [[opaque]]\nname = \"block\"\nmesh = \"plain.obj\"\ntranslate = [3.0, 0.0, 0.0]\n";
    std::fs::write(dir.path().join("scene.toml"), toml).unwrap();
    let scene = load(&dir.path().join("scene.toml"));
    assert_eq!(scene.media.len(), 1);
    assert_eq!(scene.media[0].mesh.triangles.len(), 12);
    let names: Vec<&str> = scene.opaque.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["ground", "block"]);
    assert_eq!(scene.opaque[0].mesh.triangles.len(), 12);
    assert_eq!(
        scene.opaque[0].material.base_color, [0.1; 3],
        "the table's, not the file's"
    );
    assert_close(
        scene.opaque[1].mesh.bounds().unwrap().0,
        DVec3::new(3.0, 0.0, 0.0),
        "block",
    );
}

#[test]
fn bad_opaque_input_is_refused_naming_the_file_and_surface() {
    let dir = tempfile::tempdir().unwrap();
    write_obj(
        &dir.path().join("cube.obj"),
        &cuboid(DVec3::ZERO, DVec3::ONE, 1),
    );
    let jelly = "[[medium]]\nname = \"jelly\"\nmesh = \"cube.obj\"\nsigma_t = [1.0, 1.0, 1.0]\n";
    let refused = |file: &str, text: &str| {
        let path = dir.path().join(file);
        std::fs::write(&path, text).unwrap();
        load_scene(&path).unwrap_err().to_string()
    };
    let floor = "[[opaque]]\nname = \"floor\"\nmesh = \"cube.obj\"\ntranslate = [0.0, -3.0, 0.0]\n";
    let cases = [
        (
            "metallic.toml",
            format!("{jelly}{floor}metallic = 1.5\n"),
            "metallic 1.5 must be finite and in [0, 1]",
        ),
        (
            "nan.toml",
            format!("{jelly}{floor}base_color = [nan, 0.5, 0.5]\n"),
            "base_color component NaN",
        ),
        (
            "rough.toml",
            format!("{jelly}{floor}roughness = -0.5\n"),
            "roughness -0.5",
        ),
        (
            "scale.toml",
            format!("{jelly}{floor}scale = [1.0, 0.0, 1.0]\n"),
            "scale [1.0, 0.0, 1.0] must be finite and non-zero",
        ),
        (
            "unknown.toml",
            format!("{jelly}{floor}colour = [1.0, 1.0, 1.0]\n"),
            "colour",
        ),
    ];
    for (file, text, needle) in cases {
        let e = refused(file, &text);
        assert!(e.contains(file) && e.contains(needle), "{file}: {e}");
        if file != "unknown.toml" {
            assert!(e.contains("floor"), "{file}: {e}");
        }
    }
    // A glTF metallicFactor over 1, and a glTF of the floor alone.
    let over = PAINTED.replace("0.3", "1.5");
    let path = jelly_and_floor(dir.path(), "over", &over, DVec3::new(0.0, -3.0, 0.0));
    let e = load_scene(&path).unwrap_err().to_string();
    assert!(
        e.contains("over.gltf") && e.contains("opaque \"floor\": metallic 1.5"),
        "{e}"
    );
    let path = write_gltf(
        dir.path(),
        "floor_only",
        &[GltfMesh {
            name: "slab",
            material: Some(0),
            mesh: cuboid(DVec3::splat(-1.0), DVec3::ONE, 1),
        }],
        &[r#"{"name": "floor", "mesh": 0}"#],
        &[PAINTED],
    );
    let e = load(&path).nothing_to_bake().expect("nothing to bake");
    for needle in ["only opaque surfaces (\"floor\")", "KHR_materials_volume"] {
        assert!(e.contains(needle), "{needle:?} missing from {e}");
    }
    // A scene TOML of the floor alone: the same.
    let path = dir.path().join("only.toml");
    std::fs::write(&path, floor).unwrap();
    let e = load(&path).nothing_to_bake().expect("nothing to bake");
    assert!(
        e.contains("only opaque surfaces (\"floor\"): nothing translucent to bake"),
        "{e}"
    );
}
