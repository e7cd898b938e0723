//! End-to-end tests of `vnm bake` and `vnm inspect`: real files in, real .vnm out, and every
//! kind of bad input refused with a message naming the file and the problem, a non-zero exit
//! and no output file.

use std::path::{Path, PathBuf};

use crate::common::{ok, s, stderr, vnm};

/// An OBJ cube of edge 2 centred at the origin (with outward faces) plus, optionally, extra
/// lines appended verbatim.
fn cube_obj(extra: &str) -> String {
    let mut s = String::from("mtllib cube.mtl\no cube\nusemtl jelly\n");
    for i in 0..8 {
        let c = |b: i32| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
        s += &format!("v {} {} {}\n", c(0), c(1), c(2));
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        s += &format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    s + extra
}

struct Dir(tempfile::TempDir);

impl Dir {
    fn new() -> Self {
        Dir(tempfile::tempdir().expect("temp dir"))
    }
    fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.0.path().join(name);
        std::fs::write(&p, text).expect("write");
        p
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }
    /// The OBJ cube `cube.obj` with the material `mtl` as `cube.mtl`; returns the OBJ.
    fn cube(&self, mtl: &str) -> PathBuf {
        self.write("cube.mtl", mtl);
        self.write("cube.obj", &cube_obj(""))
    }
    /// The OBJ cube with the material `mtl`, baked at `res` into `cube.vnm`; returns the .vnm
    /// and what the bake printed.
    fn baked_cube(&self, mtl: &str, res: u32) -> (PathBuf, String) {
        let obj = self.cube(mtl);
        let out = self.path("cube.vnm");
        let res = res.to_string();
        let o = vnm(&["bake", s(&obj), "--res", &res, "-o", s(&out), "--quiet"]);
        ok(&o);
        (out, String::from_utf8_lossy(&o.stdout).into_owned())
    }
}

/// Runs a bake that must fail: non-zero exit, a message containing every `needles`, no output.
fn assert_refused(dir: &Dir, scene: &Path, extra: &[&str], needles: &[&str]) {
    let out = dir.path("out.vnm");
    let mut args = vec!["bake", s(scene), "-o", s(&out), "--quiet"];
    args.extend_from_slice(extra);
    let o = vnm(&args);
    let err = stderr(&o);
    assert!(
        !o.status.success(),
        "bake of {} should fail; stderr: {err}",
        scene.display()
    );
    for n in needles {
        assert!(err.contains(n), "message lacks {n:?}: {err}");
    }
    assert!(!out.exists(), "a partial output file was left behind");
    let leftovers: Vec<_> = std::fs::read_dir(dir.0.path())
        .expect("list")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn bakes_obj_and_toml_and_inspects() {
    let dir = Dir::new();
    let (out, text) = dir.baked_cube(
        "newmtl jelly\nNi 1.33\nvnm_sigma_t 1 2 3\nvnm_scatter 0.25\n",
        12,
    );
    assert!(text.contains("S = ") && text.contains("[jelly]"), "{text}");

    let o = vnm(&["inspect", s(&out), "--json"]);
    ok(&o);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("inspect --json is JSON");
    assert_eq!(j["format"], "vnm-bake");
    assert_eq!(j["channels"], 1);
    assert_eq!(j["media"][0]["name"], "jelly");
    assert!((j["media"][0]["ior"].as_f64().unwrap() - 1.33).abs() < 1e-6);
    let sigma: Vec<f64> = serde_json::from_value(j["media"][0]["sigma_t"].clone()).unwrap();
    assert_eq!(sigma, vec![1.0, 2.0, 3.0]);
    assert_eq!(
        j["media"][0]["scatter"], 0.25,
        "MTL vnm_scatter, kept by the bake"
    );
    let o = vnm(&["inspect", s(&out)]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("scatter: 0.25"), "{text}");

    let o = vnm(&["inspect", s(&out), "--pair", "0", "5", "--json"]);
    ok(&o);
    let p: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let seg = p["segment_length"].as_f64().unwrap();
    let len = p["lengths"][0]["length"].as_f64().unwrap();
    assert!(len <= seg + 1e-6 && len >= 0.0, "{p}");
    let o = vnm(&["inspect", s(&out), "--pair", "0", "999999"]);
    assert!(!o.status.success() && stderr(&o).contains("--pair"));

    // The same cube through a scene TOML with a void cavity (another cube) inside.
    let inner: String = cube_obj("")
        .lines()
        .map(|l| {
            if let Some(rest) = l.strip_prefix("v ") {
                let v: Vec<f64> = rest
                    .split(' ')
                    .map(|x| x.parse::<f64>().unwrap() * 0.4)
                    .collect();
                format!("v {} {} {}", v[0], v[1], v[2])
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    dir.write("inner.obj", &inner);
    let toml = dir.write(
        "scene.toml",
        "name = \"box with cavity\"\n[[medium]]\nname = \"jelly\"\nmesh = \"cube.obj\"\nsigma_t = [2.0, 3.0, 4.0]\nior = 1.4\nscatter = 0.5\n[[medium]]\nname = \"cavity\"\nmesh = \"inner.obj\"\nvoid = true\n",
    );
    let out2 = dir.path("scene.vnm");
    let o = vnm(&[
        "bake",
        s(&toml),
        "--res",
        "12",
        "--method",
        "exact",
        "-o",
        s(&out2),
        "--quiet",
    ]);
    ok(&o);
    let o = vnm(&["inspect", s(&out2), "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["channels"], 1, "the void gets no channel");
    assert_eq!(j["media"][1]["void"], true);
    assert_eq!(
        (&j["media"][0]["scatter"], &j["media"][1]["scatter"]),
        (&serde_json::json!(0.5), &serde_json::json!(1.0)),
        "TOML scatter, and the default"
    );
    assert_eq!(j["method"], "exact");
}

#[test]
fn inspect_lists_what_a_scene_file_would_bake_and_what_is_opaque() {
    let dir = Dir::new();
    // The cube (a vnm_ material: a medium) and a floor slab under it (a plain material: opaque).
    let floor = "o floor\nusemtl wood\nv -5 -3.2 -5\nv 5 -3.2 -5\nv -5 -3 -5\nv 5 -3 -5\n\
                 v -5 -3.2 5\nv 5 -3.2 5\nv -5 -3 5\nv 5 -3 5\n\
                 f 9 11 12 10\nf 13 14 16 15\nf 9 10 14 13\nf 11 15 16 12\nf 9 13 15 11\nf 10 12 16 14\n";
    dir.write(
        "cube.mtl",
        "newmtl jelly\nvnm_sigma_t 1 2 3\nNi 1.4\nnewmtl wood\nKd 0.2 0.4 0.6\nPm 0.3\nPr 0.7\nmap_Kd wood.png\n",
    );
    let obj = dir.write("scene.obj", &cube_obj(floor));
    let o = vnm(&["inspect", s(&obj), "--json"]);
    ok(&o);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("inspect --json is JSON");
    assert_eq!(j["media"].as_array().unwrap().len(), 1, "{j}");
    assert_eq!(j["media"][0]["name"], "jelly");
    assert_eq!(j["media"][0]["triangles"], 12);
    assert_eq!(j["media"][0]["void"], false);
    assert_eq!(j["media"][0]["scatter"], 1.0, "no vnm_scatter: the default");
    assert_eq!(
        j["bounds"]["min"],
        serde_json::json!([-1.0, -1.0, -1.0]),
        "the cube's only"
    );
    assert_eq!(j["opaque"][0]["name"], "floor");
    assert_eq!(j["opaque"][0]["triangles"], 12);
    let base: Vec<f64> = serde_json::from_value(j["opaque"][0]["base_color"].clone()).unwrap();
    assert!((base[2] - 0.6).abs() < 1e-6, "{base:?}");
    assert!((j["opaque"][0]["metallic"].as_f64().unwrap() - 0.3).abs() < 1e-6);
    assert_eq!(j["lights"], serde_json::json!([]), "an OBJ has no lights");
    let warnings = j["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("map_Kd")),
        "{warnings:?}"
    );
    let o = vnm(&["inspect", s(&obj)]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "jelly: 12 triangles",
        "roughness 0.2, scatter 1",
        "opaque (drawn, not baked): 1",
        "floor: 12 triangles",
        "lights (not baked): none",
        "map_Kd",
    ] {
        assert!(text.contains(needle), "{needle:?} missing from\n{text}");
    }
    let objects = j["objects"].as_array().expect("an objects array");
    assert_eq!(objects.len(), 1, "{j}");
    assert_eq!(objects[0]["name"], "scene", "one object: the file's stem");
    assert_eq!(objects[0]["media"], serde_json::json!(["jelly"]));
    assert_eq!(
        objects[0]["grid"]["dims"],
        serde_json::json!([25, 25, 25]),
        "vnm bake's default --res, over the cube only"
    );
    let o = vnm(&["inspect", s(&obj), "--pair", "0", "1"]);
    assert!(
        !o.status.success() && stderr(&o).contains(".vnm"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn inspect_lists_a_scene_files_lights() {
    let dir = Dir::new();
    dir.cube("newmtl jelly\nvnm_sigma_t 1 2 3\n");
    let jelly = "[[medium]]\nname = \"jelly\"\nmesh = \"cube.obj\"\nsigma_t = [1.0, 2.0, 3.0]\n";
    let lamp = "[[light]]\nname = \"lamp\"\ntype = \"point\"\nposition = [0.0, 2.0, 0.0]\n\
                color = [1.0, 0.9, 0.8]\n";
    let toml = dir.write(
        "lit.toml",
        &format!(
            "{jelly}{lamp}intensity = 40.0\n\
             [[light]]\nname = \"sun\"\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n\
             intensity = 3.0\n\
             [[light]]\ntype = \"spot\"\nposition = [0.0, 3.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\n\
             outer_deg = 30.0\ninner_deg = 10.0\nrange = 8.0\n"
        ),
    );
    let o = vnm(&["inspect", s(&toml), "--json"]);
    ok(&o);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("inspect --json is JSON");
    let lights = j["lights"].as_array().expect("a lights array");
    assert_eq!(lights.len(), 3, "{j}");
    assert_eq!(lights[0]["name"], "lamp");
    assert_eq!(lights[0]["type"], "point");
    assert_eq!(lights[0]["position"], serde_json::json!([0.0, 2.0, 0.0]));
    assert_eq!(lights[0]["intensity"], 40.0);
    assert_eq!(lights[0]["range"], serde_json::json!(null));
    let color: Vec<f64> = serde_json::from_value(lights[0]["color"].clone()).unwrap();
    assert!((color[1] - 0.9).abs() < 1e-6, "{color:?}");
    assert_eq!(lights[1]["type"], "directional");
    assert_eq!(
        lights[1]["towards"],
        serde_json::json!([0.0, 1.0, 0.0]),
        "towards the light: minus the direction it shines"
    );
    assert_eq!(lights[2]["name"], "light 2");
    assert_eq!(lights[2]["axis"], serde_json::json!([0.0, -1.0, 0.0]));
    assert_eq!(
        (&lights[2]["inner_deg"], &lights[2]["outer_deg"]),
        (&serde_json::json!(10.0), &serde_json::json!(30.0))
    );
    assert_eq!(lights[2]["range"], 8.0);
    let o = vnm(&["inspect", s(&toml)]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "lights (not baked): 3",
        "lamp: point at (0, 2, 0), intensity 40 cd, colour (1, 0.9, 0.8), range none",
        "sun: directional towards (0, 1, 0), intensity 3 lx",
        "light 2: spot at (0, 3, 0) along (0, -1, 0), cone 10..30 degrees, intensity 1 cd, \
         colour (1, 1, 1), range 8",
    ] {
        assert!(text.contains(needle), "{needle:?} missing from\n{text}");
    }
    // A bad light: inspect and bake refuse the scene, naming the file and the light.
    let bad = dir.write("bad.toml", &format!("{jelly}{lamp}intensity = -1.0\n"));
    let o = vnm(&["inspect", s(&bad)]);
    let err = stderr(&o);
    assert!(
        !o.status.success()
            && err.contains("bad.toml")
            && err.contains("light \"lamp\": intensity -1"),
        "{err}"
    );
    assert_refused(
        &dir,
        &bad,
        &[],
        &[
            "bad.toml",
            "light \"lamp\": intensity -1 must be finite and >= 0",
        ],
    );
}

/// The `.vnm` files of `dir`, by name.
fn bake_files(dir: &Dir) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir.0.path())
        .expect("list")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".vnm"))
        .collect();
    names.sort();
    names
}

/// The bake file `path` as `vnm inspect --json` reports it.
fn inspect_json(path: &Path) -> serde_json::Value {
    let o = vnm(&["inspect", s(path), "--json"]);
    ok(&o);
    serde_json::from_slice(&o.stdout).expect("inspect --json is JSON")
}

/// A scene of two separate translucent objects (a flat slab, and a small cube 5 units away):
/// `vnm inspect` lists both with the grid each gets, `vnm bake` writes one file per object on
/// that grid, `--object` bakes one into `-o`, and an unknown object or a failing one writes
/// nothing.
#[test]
fn bakes_each_separate_object_into_its_own_file() {
    let dir = Dir::new();
    dir.cube("newmtl jelly\nvnm_sigma_t 1 2 3\n");
    let scene = dir.write(
        "two.toml",
        "[[medium]]\nname = \"flat slab\"\nmesh = \"cube.obj\"\nsigma_t = [1.0, 1.0, 1.0]\n\
         scale = [1.0, 0.1, 1.0]\n\
         [[medium]]\nname = \"jelly cube\"\nmesh = \"cube.obj\"\nsigma_t = [2.0, 2.0, 2.0]\n\
         scale = 0.25\ntranslate = [5.0, 0.0, 0.0]\n",
    );
    let o = vnm(&["inspect", s(&scene), "--json", "--res", "12"]);
    ok(&o);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("inspect --json is JSON");
    let objects = j["objects"].as_array().expect("an objects array");
    let names: Vec<&str> = objects
        .iter()
        .map(|o| o["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["flat slab", "jelly cube"], "{j}");
    assert_eq!(objects[1]["media"], serde_json::json!(["jelly cube"]));
    for (object, size) in objects.iter().zip([2.0, 0.5]) {
        let grid = &object["grid"];
        assert_eq!(grid["res"], 12);
        let dims: [u32; 3] = serde_json::from_value(grid["dims"].clone()).unwrap();
        assert_eq!(
            dims[0], 12,
            "{object}: 12 voxels along its own longest axis"
        );
        let voxel = grid["voxel_size"].as_f64().unwrap();
        assert!((voxel - size / 10.5).abs() < 1e-9, "{object}");
    }
    let o = vnm(&["inspect", s(&scene), "--res", "12"]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "translucent objects (each baked on its own grid, --res 12): 2",
        "jelly cube: media [jelly cube], grid 12x12x12 voxels of 4.7619e-2",
    ] {
        assert!(text.contains(needle), "{needle:?} missing from\n{text}");
    }

    // An unknown --object: refused, naming the objects, nothing written.
    let refused = vnm(&[
        "bake",
        s(&scene),
        "--res",
        "12",
        "--object",
        "nope",
        "-o",
        s(&dir.path("bad.vnm")),
        "--quiet",
    ]);
    let err = stderr(&refused);
    assert!(!refused.status.success(), "an unknown --object was baked");
    for needle in ["--object nope", "two.toml", "\"flat slab\", \"jelly cube\""] {
        assert!(err.contains(needle), "{needle:?} missing from {err}");
    }
    assert_eq!(bake_files(&dir), Vec::<String>::new());

    // Every object, each into its own file, on the grid inspect listed.
    let out = dir.path("out.vnm");
    let o = vnm(&["bake", s(&scene), "--res", "12", "-o", s(&out), "--quiet"]);
    ok(&o);
    assert_eq!(
        bake_files(&dir),
        ["out.flat_slab.vnm", "out.jelly_cube.vnm"]
    );
    let printed = String::from_utf8_lossy(&o.stdout);
    let mut lut_mib = Vec::new();
    for (k, file) in ["out.flat_slab.vnm", "out.jelly_cube.vnm"]
        .iter()
        .enumerate()
    {
        let path = dir.path(file);
        assert!(printed.contains(s(&path)), "{file} not printed: {printed}");
        let bake = inspect_json(&path);
        assert_eq!(bake["res"], 12);
        assert_eq!(bake["grid"]["dims"], objects[k]["grid"]["dims"], "{file}");
        assert_eq!(bake["grid"]["voxel_size"], objects[k]["grid"]["voxel_size"]);
        let media: Vec<&str> = bake["media"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["name"].as_str().unwrap())
            .collect();
        assert_eq!(media, [names[k]], "{file}");
        lut_mib.push(bake["tensors"]["lut"]["bytes"].as_f64().unwrap() / (1024.0 * 1024.0));
    }

    // --object: that one alone, into -o itself.
    let one = dir.path("one.vnm");
    let o = vnm(&[
        "bake",
        s(&scene),
        "--res",
        "12",
        "--object",
        "jelly cube",
        "-o",
        s(&one),
        "--quiet",
    ]);
    ok(&o);
    let bake = inspect_json(&one);
    assert_eq!(bake["media"].as_array().unwrap().len(), 1);
    assert_eq!(bake["media"][0]["name"], "jelly cube");
    assert_eq!(bake["grid"]["dims"], serde_json::json!([12, 12, 12]));
    assert_eq!(
        bake_files(&dir),
        ["one.vnm", "out.flat_slab.vnm", "out.jelly_cube.vnm"]
    );

    // The second object over the LUT budget, the first within it: nothing is written.
    assert!(
        lut_mib[0] < lut_mib[1],
        "the slab's LUT is the smaller: {lut_mib:?}"
    );
    let budget = format!("{}", (lut_mib[0] + lut_mib[1]) / 2.0);
    let partial = dir.path("partial.vnm");
    let o = vnm(&[
        "bake",
        s(&scene),
        "--res",
        "12",
        "--max-lut-mib",
        &budget,
        "-o",
        s(&partial),
        "--quiet",
    ]);
    let err = stderr(&o);
    assert!(!o.status.success(), "a bake over budget succeeded");
    assert!(
        err.contains("object \"jelly cube\"") && err.contains("MiB"),
        "{err}"
    );
    assert_eq!(
        bake_files(&dir),
        ["one.vnm", "out.flat_slab.vnm", "out.jelly_cube.vnm"],
        "nothing written when one object fails"
    );
}

#[test]
fn bad_inputs_are_refused_cleanly() {
    let dir = Dir::new();
    let good = dir.cube("newmtl jelly\nvnm_sigma_t 1 2 3\n");

    assert_refused(&dir, &dir.path("missing.obj"), &[], &["missing.obj"]);
    let stl = dir.write("model.stl", "solid x\nendsolid x\n");
    assert_refused(&dir, &stl, &[], &["model.stl", "unknown scene format"]);
    let gltf = dir.write("broken.gltf", "{ \"asset\": { \"version\": ");
    assert_refused(&dir, &gltf, &[], &["broken.gltf", "glTF"]);
    let glb = dir.write("broken.glb", "glTF\u{2}\u{0}\u{0}\u{0}garbage");
    assert_refused(&dir, &glb, &[], &["broken.glb"]);
    let obj = dir.write("range.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
    assert_refused(&dir, &obj, &[], &["range.obj"]);
    let nan = dir.write("nan.obj", &cube_obj("v nan 0 0\nf 1 2 9\n"));
    assert_refused(&dir, &nan, &[], &["nan.obj", "not finite"]);
    let inf = dir.write("inf.obj", &cube_obj("v inf 0 0\nf 1 2 9\n"));
    assert_refused(&dir, &inf, &[], &["inf.obj", "not finite"]);
    let empty = dir.write("empty.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    assert_refused(&dir, &empty, &[], &["empty.obj"]);
    let toml = dir.write("bad.toml", "[[medium]\nname = 1");
    assert_refused(&dir, &toml, &[], &["bad.toml", "TOML"]);
    let neg = dir.write(
        "neg.toml",
        "[[medium]]\nname = \"jelly\"\nmesh = \"cube.obj\"\nsigma_t = [1.0, -2.0, 0.0]\n",
    );
    assert_refused(&dir, &neg, &[], &["neg.toml", "jelly", "sigma_t"]);
    let nan_sigma = dir.write(
        "nans.toml",
        "[[medium]]\nname = \"jelly\"\nmesh = \"cube.obj\"\nsigma_t = [nan, 1.0, 1.0]\n",
    );
    assert_refused(&dir, &nan_sigma, &[], &["nans.toml", "sigma_t"]);
    let no_mesh = dir.write(
        "nomesh.toml",
        "[[medium]]\nname = \"jelly\"\nmesh = \"nothere.obj\"\nsigma_t = [1.0, 1.0, 1.0]\n",
    );
    assert_refused(&dir, &no_mesh, &[], &["nomesh.toml", "nothere.obj"]);
    let unknown = dir.write(
        "unknown.toml",
        "[[medium]]\nname = \"jelly\"\nmesh = \"cube.obj\"\nsigma = [1.0, 1.0, 1.0]\n",
    );
    assert_refused(&dir, &unknown, &[], &["unknown.toml", "sigma"]);
    let mtl_bad = dir.write("badmtl.obj", &cube_obj("").replace("cube.mtl", "bad.mtl"));
    dir.write("bad.mtl", "newmtl jelly\nvnm_sigma_t 1 x 3\n");
    assert_refused(&dir, &mtl_bad, &[], &["badmtl.obj", "vnm_sigma_t"]);

    assert_refused(&dir, &good, &["--res", "0"], &["--res 0"]);
    assert_refused(&dir, &good, &["--res", "100000"], &["--res 100000"]);
    assert_refused(
        &dir,
        &good,
        &["--res", "30", "--max-lut-mib", "0.5"],
        &["MiB", "--res", "fits"],
    );
    assert_refused(&dir, &good, &["--max-lut-mib", "nan"], &["--max-lut-mib"]);
    assert_refused(
        &dir,
        &good,
        &["--crease-angle", "200"],
        &["crease angle 200"],
    );
}

#[test]
fn damaged_bake_files_are_refused() {
    let dir = Dir::new();
    let (out, _) = dir.baked_cube("newmtl jelly\nvnm_sigma_t 1 2 3\n", 8);
    let bytes = std::fs::read(&out).unwrap();

    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "truncated.vnm",
            bytes[..bytes.len() / 2].to_vec(),
            "truncated",
        ),
        ("tiny.vnm", bytes[..4].to_vec(), "too short"),
        (
            "foreign.vnm",
            b"PK\x03\x04 this is a zip file, not a bake".to_vec(),
            "not a valid .vnm",
        ),
        (
            "version.vnm",
            replace(&bytes, b"\"version\":\"1\"", b"\"version\":\"9\""),
            "version \"9\"",
        ),
        (
            "format.vnm",
            replace(
                &bytes,
                b"\"format\":\"vnm-bake\"",
                b"\"format\":\"vnm-xxxx\"",
            ),
            "format",
        ),
    ];
    for (name, data, needle) in cases {
        let p = dir.0.path().join(name);
        std::fs::write(&p, data).unwrap();
        let o = vnm(&["inspect", s(&p)]);
        let err = stderr(&o);
        assert!(!o.status.success(), "{name} accepted");
        assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
    }
}

fn replace(hay: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    let at = hay
        .windows(from.len())
        .position(|w| w == from)
        .unwrap_or_else(|| panic!("{:?} not in file", String::from_utf8_lossy(from)));
    let mut out = hay[..at].to_vec();
    out.extend_from_slice(to);
    out.extend_from_slice(&hay[at + from.len()..]);
    out
}
