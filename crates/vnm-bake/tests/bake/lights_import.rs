//! Lights, as each importer reads them (DESIGN §9): a glTF's KHR_lights_punctual lamps on
//! translated, rotated, scaled and nested nodes, the scene TOML's `[[light]]` tables of each
//! type (a `direction` is the way light travels), the input they refuse, and scenes without
//! lights.

use std::path::{Path, PathBuf};

use glam::{DVec3, Vec3};
use vnm_bake::shapes::cuboid;
use vnm_bake::{load_scene, LightKind, Scene, SceneLight};

/// The unit cube `0..1` (outward faces): the medium every test scene needs.
fn cube() -> vnm_bake::Mesh {
    cuboid(DVec3::ZERO, DVec3::ONE, 1)
}

/// Writes `name.gltf` and `name.bin` in `dir`: mesh 0 the unit cube (one primitive without a
/// material: a medium), `lights` the items of KHR_lights_punctual's `lights` array, `nodes` as
/// given (JSON items), `scene_nodes` the scene's root nodes.
fn write_gltf(
    dir: &Path,
    name: &str,
    lights: &str,
    nodes: &[&str],
    scene_nodes: &[usize],
) -> PathBuf {
    let mesh = cube();
    let mut bin: Vec<u8> = Vec::new();
    for p in &mesh.positions {
        for c in p.as_vec3().to_array() {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let positions_len = bin.len();
    for i in mesh.triangles.iter().flatten() {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    std::fs::write(dir.join(format!("{name}.bin")), &bin).unwrap();
    let scene_nodes: Vec<String> = scene_nodes.iter().map(|i| i.to_string()).collect();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{lights}]}}}},
  "buffers": [{{"uri": "{name}.bin", "byteLength": {len}}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": {positions_len}}},
                  {{"buffer": 0, "byteOffset": {positions_len}, "byteLength": {indices_len}}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": {vertices}, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]}},
                {{"bufferView": 1, "componentType": 5125, "count": {indices}, "type": "SCALAR"}}],
  "meshes": [{{"name": "cube", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
  "nodes": [{nodes}],
  "scenes": [{{"nodes": [{scene_nodes}]}}], "scene": 0}}"#,
        len = bin.len(),
        indices_len = bin.len() - positions_len,
        vertices = mesh.positions.len(),
        indices = mesh.triangles.len() * 3,
        nodes = nodes.join(",\n  "),
        scene_nodes = scene_nodes.join(", "),
    );
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, json).unwrap();
    path
}

/// The brief's three lamps: a named point light, an unnamed spot and an unnamed directional
/// light.
const LAMPS: &str = r#"{"type": "point", "color": [1, 0.5, 0.25], "intensity": 40, "range": 10, "name": "bulb"},
  {"type": "spot", "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}, "intensity": 100},
  {"type": "directional", "intensity": 3}"#;

/// `cos 45°` and `sin 45°`: the quaternion of a quarter turn is `[axis * S, S]`.
const S: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The cube, the bulb on a translated node, the spot on a node turned a quarter about +X
/// (under a translated parent) and the sun on a node turned a quarter about +Y and scaled.
fn lamps_gltf(dir: &Path, name: &str, lamps: &str) -> PathBuf {
    let spot = format!(
        r#"{{"name": "spot node", "rotation": [{S}, 0, 0, {S}], "translation": [0, -1, 0], "extensions": {{"KHR_lights_punctual": {{"light": 1}}}}}}"#
    );
    let sun = format!(
        r#"{{"rotation": [0, {S}, 0, {S}], "scale": [2, 2, 2], "translation": [5, 5, 5], "extensions": {{"KHR_lights_punctual": {{"light": 2}}}}}}"#
    );
    write_gltf(
        dir,
        name,
        lamps,
        &[
            r#"{"name": "cube", "mesh": 0}"#,
            r#"{"name": "bulb node", "translation": [1, 2, 3], "extensions": {"KHR_lights_punctual": {"light": 0}}}"#,
            &spot,
            r#"{"name": "rig", "translation": [10, 0, 0], "scale": [3, 3, 3], "children": [2]}"#,
            &sun,
        ],
        // Depth first, in order: the bulb, the spot under the rig, the sun.
        &[0, 1, 3, 4],
    )
}

fn load(path: &Path) -> Scene {
    load_scene(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn assert_close(a: [f32; 3], b: [f64; 3], what: &str) {
    let (a, b) = (Vec3::from(a).as_dvec3(), DVec3::from(b));
    assert!((a - b).length() < 1e-5, "{what}: {a} is not {b}");
}

fn assert_near(a: f32, b: f64, what: &str) {
    assert!((a as f64 - b).abs() < 1e-5, "{what}: {a} is not {b}");
}

#[test]
fn gltf_lights_take_their_nodes_transforms() {
    let dir = tempfile::tempdir().unwrap();
    let scene = load(&lamps_gltf(dir.path(), "lamps", LAMPS));
    assert!(
        scene.warnings.is_empty(),
        "KHR_lights_punctual is read: {:?}",
        scene.warnings
    );
    let names: Vec<&str> = scene.lights.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        names,
        ["bulb", "spot node", "light 2"],
        "the light's name, else the node's, else light N"
    );

    let bulb = &scene.lights[0];
    let LightKind::Point { position } = bulb.kind else {
        panic!("{bulb:?}")
    };
    assert_close(position, [1.0, 2.0, 3.0], "bulb position");
    assert_eq!(bulb.color, [1.0, 0.5, 0.25]);
    assert_eq!((bulb.intensity, bulb.range), (40.0, Some(10.0)));

    let spot = &scene.lights[1];
    let LightKind::Spot {
        position,
        axis,
        inner_deg,
        outer_deg,
    } = spot.kind
    else {
        panic!("{spot:?}")
    };
    // The rig moves by (10, 0, 0) and scales by 3, so the node's (0, -1, 0) lands at
    // (10, -3, 0); a quarter turn about +X takes y to z and z to -y, so -Z to +Y.
    assert_close(position, [10.0, -3.0, 0.0], "spot position");
    assert_close(
        axis,
        [0.0, 1.0, 0.0],
        "spot axis (unit length despite the scale)",
    );
    assert_near(inner_deg, 0.2f64.to_degrees(), "inner_deg");
    assert_near(outer_deg, 0.6f64.to_degrees(), "outer_deg");
    assert_eq!(spot.color, [1.0; 3], "glTF's default colour");
    assert_eq!((spot.intensity, spot.range), (100.0, None));

    let sun = &scene.lights[2];
    // A quarter turn about +Y takes z to x: +Z, towards the light, is +X (the sun shines
    // along -X); the scale and translation do not change a direction.
    let LightKind::Directional { towards } = sun.kind else {
        panic!("{sun:?}")
    };
    assert_close(towards, [1.0, 0.0, 0.0], "sun towards");
    assert_eq!((sun.intensity, sun.range, sun.color), (3.0, None, [1.0; 3]));
}

#[test]
fn bad_gltf_lights_are_refused_naming_the_file_and_light() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "negative",
            LAMPS.replace("40", "-40"),
            "light \"bulb\": intensity -40",
        ),
        (
            "range",
            LAMPS.replace("\"range\": 10", "\"range\": 0"),
            "light \"bulb\": range 0 must be finite and > 0",
        ),
        (
            "wide",
            LAMPS.replace("0.6", "2.0"),
            "light \"spot node\": spot outer angle 114.59",
        ),
        (
            "inverted",
            LAMPS.replace("0.2", "0.7"),
            "light \"spot node\": spot inner angle 40.10",
        ),
        (
            "colour",
            LAMPS.replace("[1, 0.5, 0.25]", "[1, -0.5, 0.25]"),
            "light \"bulb\": color component -0.5",
        ),
    ];
    for (name, lamps, needle) in cases {
        let path = lamps_gltf(dir.path(), name, &lamps);
        let e = load_scene(&path).unwrap_err().to_string();
        assert!(
            e.contains(&format!("{name}.gltf")) && e.contains(needle),
            "{needle:?} missing from {e}"
        );
    }
    // A type KHR_lights_punctual does not define: the glTF reader's error, not a panic.
    let path = lamps_gltf(
        dir.path(),
        "area",
        &LAMPS.replace("\"directional\"", "\"area\""),
    );
    let e = load_scene(&path).unwrap_err().to_string();
    assert!(e.contains("area.gltf") && e.contains("glTF"), "{e}");
    // A node whose scale is zero has no direction.
    let path = write_gltf(
        dir.path(),
        "flat",
        r#"{"type": "directional", "name": "sun"}"#,
        &[
            r#"{"mesh": 0}"#,
            r#"{"scale": [1, 1, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}"#,
        ],
        &[0, 1],
    );
    let e = load_scene(&path).unwrap_err().to_string();
    assert!(
        e.contains("flat.gltf") && e.contains("light \"sun\": direction") && e.contains("non-zero"),
        "{e}"
    );
}

/// Writes the unit cube as `cube.obj` in `dir`.
fn write_cube_obj(dir: &Path) {
    let mesh = cube();
    let mut obj = String::new();
    for p in &mesh.positions {
        obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &mesh.triangles {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(dir.join("cube.obj"), obj).unwrap();
}

/// A `[[medium]]` of the unit cube, for scene TOMLs.
const JELLY: &str =
    "[[medium]]\nname = \"jelly\"\nmesh = \"cube.obj\"\nsigma_t = [1.0, 1.0, 1.0]\n";

#[test]
fn toml_lights_of_each_type() {
    let dir = tempfile::tempdir().unwrap();
    write_cube_obj(dir.path());
    let toml = format!(
        r#"{JELLY}
[[light]]
name = "sun"
type = "directional"
direction = [0.0, -2.0, 0.0]  # shining down: towards the light is up
intensity = 3                 # integers are numbers too
[[light]]
type = "point"
position = [1, 2, 3]
intensity = 40.0
color = [1.0, 0.9, 0.8]
range = 10.0
[[light]]
name = "lamp"
type = "spot"
position = [0.0, 3.0, 0.0]
direction = [1.0, -1.0, 0.0]
outer_deg = 30.0
inner_deg = 10.0
[[light]]
type = "spot"
position = [0, 0, 5]
direction = [0, 0, -1]
outer_deg = 45
"#
    );
    let path = dir.path().join("lit.toml");
    std::fs::write(&path, toml).unwrap();
    let scene = load(&path);
    assert_eq!(scene.media.len(), 1, "lights and media only");
    assert!(scene.opaque.is_empty());
    let expected = [
        SceneLight {
            name: "sun".into(),
            kind: LightKind::Directional {
                towards: [0.0, 1.0, 0.0],
            },
            color: [1.0; 3],
            intensity: 3.0,
            range: None,
        },
        SceneLight {
            name: "light 1".into(),
            kind: LightKind::Point {
                position: [1.0, 2.0, 3.0],
            },
            color: [1.0, 0.9, 0.8],
            intensity: 40.0,
            range: Some(10.0),
        },
        SceneLight {
            name: "lamp".into(),
            kind: LightKind::Spot {
                position: [0.0, 3.0, 0.0],
                axis: [S as f32, -S as f32, 0.0],
                inner_deg: 10.0,
                outer_deg: 30.0,
            },
            color: [1.0; 3],
            intensity: 1.0,
            range: None,
        },
        SceneLight {
            name: "light 3".into(),
            kind: LightKind::Spot {
                position: [0.0, 0.0, 5.0],
                axis: [0.0, 0.0, -1.0],
                inner_deg: 0.0,
                outer_deg: 45.0,
            },
            color: [1.0; 3],
            intensity: 1.0,
            range: None,
        },
    ];
    assert_eq!(scene.lights.len(), expected.len(), "{:?}", scene.lights);
    for (got, want) in scene.lights.iter().zip(&expected) {
        let what = &want.name;
        assert_eq!(
            (&got.name, got.color, got.intensity, got.range),
            (&want.name, want.color, want.intensity, want.range)
        );
        match (got.kind, want.kind) {
            (LightKind::Directional { towards: a }, LightKind::Directional { towards: b }) => {
                assert_close(a, b.map(f64::from), &format!("{what} towards"));
            }
            (LightKind::Point { position: a }, LightKind::Point { position: b }) => {
                assert_close(a, b.map(f64::from), &format!("{what} position"));
            }
            (
                LightKind::Spot {
                    position,
                    axis,
                    inner_deg,
                    outer_deg,
                },
                LightKind::Spot {
                    position: p,
                    axis: a,
                    inner_deg: i,
                    outer_deg: o,
                },
            ) => {
                assert_close(position, p.map(f64::from), &format!("{what} position"));
                assert_close(axis, a.map(f64::from), &format!("{what} axis"));
                assert_eq!((inner_deg, outer_deg), (i, o), "{what}");
            }
            (got, want) => panic!("{what}: {got:?} is not {want:?}"),
        }
    }
}

#[test]
fn bad_toml_lights_are_refused_naming_the_file_and_light() {
    let dir = tempfile::tempdir().unwrap();
    write_cube_obj(dir.path());
    let point = "[[light]]\nname = \"bad\"\ntype = \"point\"\nposition = [0.0, 2.0, 0.0]\n";
    let spot = "[[light]]\nname = \"bad\"\ntype = \"spot\"\nposition = [0.0, 2.0, 0.0]\n\
                direction = [0.0, -1.0, 0.0]\n";
    let sun = "[[light]]\nname = \"bad\"\ntype = \"directional\"\n";
    let cases = [
        (
            "negative.toml",
            format!("{point}intensity = -1.0\n"),
            "intensity -1 must be finite and >= 0",
        ),
        (
            "nan.toml",
            format!("{point}intensity = nan\n"),
            "intensity NaN must be finite and >= 0",
        ),
        (
            "nan_colour.toml",
            format!("{point}color = [1.0, nan, 1.0]\n"),
            "color component NaN must be finite and >= 0",
        ),
        (
            "inf.toml",
            "[[light]]\nname = \"bad\"\ntype = \"point\"\nposition = [inf, 0.0, 0.0]\n".into(),
            "position [inf, 0.0, 0.0] must be finite",
        ),
        (
            "range.toml",
            format!("{point}range = 0.0\n"),
            "range 0 must be finite and > 0",
        ),
        (
            "wide.toml",
            format!("{spot}outer_deg = 120.0\n"),
            "spot outer angle 120 degrees must be in (0, 90]",
        ),
        (
            "inverted.toml",
            format!("{spot}outer_deg = 30.0\ninner_deg = 40.0\n"),
            "spot inner angle 40 degrees must be in [0, outer angle 30]",
        ),
        (
            "negative_inner.toml",
            format!("{spot}outer_deg = 30.0\ninner_deg = -5.0\n"),
            "spot inner angle -5 degrees",
        ),
        (
            "no_outer.toml",
            spot.to_owned(),
            "a spot light needs `outer_deg`",
        ),
        (
            "zero.toml",
            format!("{sun}direction = [0.0, 0.0, 0.0]\n"),
            "direction [0.0, 0.0, 0.0] must be finite and non-zero",
        ),
        (
            "zero_axis.toml",
            format!("{spot}outer_deg = 30.0\n").replace("[0.0, -1.0, 0.0]", "[0.0, 0.0, 0.0]"),
            "axis [0.0, 0.0, 0.0] must be finite and non-zero",
        ),
        (
            "no_direction.toml",
            sun.to_owned(),
            "a directional light needs `direction`",
        ),
        (
            "placed_sun.toml",
            format!("{sun}direction = [0.0, -1.0, 0.0]\nposition = [0.0, 1.0, 0.0]\n"),
            "a directional light has no `position`",
        ),
        (
            "cone_point.toml",
            format!("{point}outer_deg = 30.0\n"),
            "`outer_deg` and `inner_deg` are for spot lights",
        ),
        (
            "type.toml",
            "[[light]]\nname = \"bad\"\ntype = \"area\"\nposition = [0.0, 2.0, 0.0]\n".into(),
            "unknown type \"area\" (expected \"directional\", \"point\" or \"spot\")",
        ),
        (
            "key.toml",
            format!("{point}colour = [1.0, 1.0, 1.0]\n"),
            "unknown field `colour`",
        ),
        (
            "untyped.toml",
            "[[light]]\nname = \"bad\"\nposition = [0.0, 2.0, 0.0]\n".into(),
            "missing field `type`",
        ),
    ];
    for (file, text, needle) in cases {
        let path = dir.path().join(file);
        std::fs::write(&path, format!("{JELLY}{text}")).unwrap();
        let e = load_scene(&path).unwrap_err().to_string();
        assert!(
            e.contains(file) && e.contains(&format!("light \"bad\": {needle}")),
            "{file}: {needle:?} missing from {e}"
        );
    }
    // An unnamed light is named by its place among the lights.
    let path = dir.path().join("unnamed.toml");
    std::fs::write(
        &path,
        format!("{JELLY}{point}intensity = 1.0\n[[light]]\ntype = \"point\"\nposition = [0, 0, 0]\nintensity = -2.0\n"),
    )
    .unwrap();
    let e = load_scene(&path).unwrap_err().to_string();
    assert!(
        e.contains("unnamed.toml") && e.contains("light \"light 1\": intensity -2"),
        "{e}"
    );
}

#[test]
fn scenes_without_lights_have_none() {
    let dir = tempfile::tempdir().unwrap();
    write_cube_obj(dir.path());
    let obj = load(&dir.path().join("cube.obj"));
    assert!(obj.lights.is_empty(), "{:?}", obj.lights);
    let path = dir.path().join("unlit.toml");
    std::fs::write(&path, JELLY).unwrap();
    assert!(load(&path).lights.is_empty());
    // A glTF with the extension's empty list and no node lights, and one without the extension.
    let path = write_gltf(dir.path(), "empty", "", &[r#"{"mesh": 0}"#], &[0]);
    let scene = load(&path);
    assert!(
        scene.lights.is_empty() && scene.warnings.is_empty(),
        "{scene:?}"
    );
    let json = std::fs::read_to_string(&path).unwrap();
    let bare = json
        .replace(r#""extensionsUsed": ["KHR_lights_punctual"],"#, "")
        .replace(
            r#""extensions": {"KHR_lights_punctual": {"lights": []}},"#,
            "",
        );
    assert!(!bare.contains("KHR_lights_punctual"), "{bare}");
    let path = dir.path().join("bare.gltf");
    std::fs::write(&path, bare).unwrap();
    assert!(load(&path).lights.is_empty());
    // Lights do not change a bake: they are not baked.
    let lit = load(&lamps_gltf(dir.path(), "lamps", LAMPS));
    let mut unlit = lit.clone();
    unlit.lights.clear();
    let options = crate::common::options(8, vnm_bake::LutMethod::Exact);
    let (a, b) = (
        vnm_bake::bake(&lit, &options).unwrap(),
        vnm_bake::bake(&unlit, &options).unwrap(),
    );
    assert_eq!((a.grid, a.labels), (b.grid, b.labels));
}
