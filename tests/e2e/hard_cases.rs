//! The hard cases of DESIGN §6, end to end through `vnm bake` and `vnm render`: each either works
//! within a stated bound or fails with a clear message; never a NaN or inf pixel, never a panic,
//! never a partial file. (NaN/inf vertices, malformed files and over-budget LUTs are in
//! cli_bake.rs; GPU-vs-CPU bounds in crates/vnm-render/tests.)

use crate::common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::common::{ok, s, vnm};
use glam::DVec3;
use tempfile::TempDir;
use vnm::RenderMethod;
use vnm_bake::shapes::{cube, icosphere};
use vnm_bake::{read_bake, Bake, Mesh};
use vnm_render::Method;

fn write_obj(path: &Path, mesh: &Mesh, material: &str) {
    let mut text = format!("mtllib {material}.mtl\nusemtl {material}\n");
    for p in &mesh.positions {
        writeln!(text, "v {:e} {:e} {:e}", p.x, p.y, p.z).unwrap();
    }
    for t in &mesh.triangles {
        writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
    }
    std::fs::write(path, text).unwrap();
    std::fs::write(
        path.with_file_name(format!("{material}.mtl")),
        format!("newmtl {material}\n"),
    )
    .unwrap();
}

/// A scene TOML of `(name, mesh, sigma_t, ior, void)` media in `dir`; returns its path.
fn scene(dir: &Path, media: &[(&str, &Mesh, [f32; 3], f32, bool)]) -> PathBuf {
    let mut toml = String::from("name = \"hard case\"\n");
    for (name, mesh, sigma, ior, is_void) in media {
        let file = format!("{name}.obj");
        write_obj(&dir.join(&file), mesh, name);
        writeln!(
            toml,
            "[[medium]]\nname = \"{name}\"\nmesh = \"{file}\"\nsigma_t = [{}, {}, {}]\nior = {ior}\nvoid = {is_void}",
            sigma[0], sigma[1], sigma[2]
        )
        .unwrap();
    }
    let path = dir.join("scene.toml");
    std::fs::write(&path, toml).unwrap();
    path
}

fn bake(scene: &Path, res: u32, method: &str) -> (PathBuf, Bake, String) {
    let out = scene.with_extension(format!("{method}{res}.vnm"));
    let err = ok(&vnm(&[
        "bake",
        s(scene),
        "--res",
        &res.to_string(),
        "--method",
        method,
        "-o",
        s(&out),
        "--quiet",
    ]));
    let b = read_bake(&out).expect("the bake reads back");
    for (k, l) in lut_values(&b).iter().enumerate() {
        assert!(l.is_finite() && *l >= 0.0, "LUT entry {k} is {l}");
    }
    (out, b, err)
}

/// The scene of `media` in a new folder, baked with `res` and `method`: the folder (kept while
/// it is in scope), the .vnm file, the bake read back and the bake's standard error.
fn bake_media(
    media: &[(&str, &Mesh, [f32; 3], f32, bool)],
    res: u32,
    method: &str,
) -> (TempDir, PathBuf, Bake, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = scene(dir.path(), media);
    let (file, bake, err) = bake(&path, res, method);
    (dir, file, bake, err)
}

fn lut_values(b: &Bake) -> Vec<f32> {
    let n = b.surface_voxels.len();
    let mut v = Vec::new();
    for j in (0..n).step_by((n / 40).max(1)) {
        for i in 0..=j {
            for c in 0..b.lut.channels {
                v.push(b.lut.length(i, j, c));
            }
        }
    }
    v
}

/// Renders square images and checks that every pixel is finite and non-negative and that the
/// object is seen; returns the pixels.
fn render(input: &Path, method: RenderMethod, extra: &[&str]) -> Vec<[f32; 4]> {
    let png = input.with_extension(format!("{method}.png"));
    let exr = input.with_extension(format!("{method}.exr"));
    let mut args = vec![
        "render",
        s(input),
        "--method",
        method.name(),
        "--size",
        "48x48",
        "--light-map",
        "128",
        "--taps",
        "9",
        "--reference-taps",
        "32",
        "-o",
        s(&png),
        "--exr",
        s(&exr),
    ];
    args.extend_from_slice(extra);
    ok(&vnm(&args));
    let (width, height, px) = common::read_exr(&exr);
    assert_eq!((width, height), (48, 48));
    for (i, p) in px.iter().enumerate() {
        assert!(
            p.iter().all(|c| c.is_finite() && *c >= 0.0),
            "{method} {extra:?}: pixel {i} = {p:?}"
        );
    }
    assert!(
        px.iter().any(|p| p[3] > 0.5),
        "{method} {extra:?}: the object is not in view"
    );
    px
}

/// Renders with every GPU method (see [`render`]).
fn render_gpu_methods(input: &Path, extra: &[&str]) {
    for m in Method::ALL {
        render(input, RenderMethod::Gpu(m), extra);
    }
}

fn box_mesh(lo: DVec3, hi: DVec3) -> Mesh {
    let mut m = cube(DVec3::ZERO, 1.0);
    for p in &mut m.positions {
        *p = lo + (*p + 0.5) * (hi - lo);
    }
    m
}

#[test]
fn sigma_t_zero_and_huge() {
    let jelly = cube(DVec3::ZERO, 2.0);
    let (_dir, vnm_file, _, _) =
        bake_media(&[("jelly", &jelly, [1.0, 2.0, 3.0], 1.4, false)], 12, "dda");
    // Lit from behind: the camera sees the +x and +z faces, the light the -x and -z faces.
    // The light through the object is the transmission term: without the reflection of the
    // environment (on by default), which lights every face.
    let view = ["--light", "210,0", "--camera", "30,0", "--no-reflect"];
    for m in RenderMethod::ALL {
        let clear = render(
            &vnm_file,
            m,
            &[&["--sigma-t", "jelly=0"][..], &view].concat(),
        );
        let opaque = render(
            &vnm_file,
            m,
            &[&["--sigma-t", "jelly=1e6"][..], &view].concat(),
        );
        let mean = |px: &[[f32; 4]]| px.iter().map(|p| p[0] as f64).sum::<f64>() / px.len() as f64;
        assert!(mean(&clear) > 0.0, "{m}: no light through sigma_t = 0");
        let dark = opaque.iter().filter(|p| p[0] < 1e-6).count() as f64 / opaque.len() as f64;
        if matches!(m, RenderMethod::Gpu(Method::Vnm | Method::Raymarch)) {
            // Voxel methods: where the lit and the seen face share a voxel (the cube's vertical
            // edges) the path found is zero (vnm: the voxel with itself; raymarch: voxels whose
            // centre is outside), so a little light leaks there, and only there.
            assert!(
                mean(&opaque) < 0.1 * mean(&clear),
                "{m}: too much light through 1e6"
            );
        } else {
            assert_eq!(dark, 1.0, "{m}: light through sigma_t = 1e6");
        }
    }
}

#[test]
fn grazing_and_axis_aligned_light_and_view() {
    let jelly = icosphere(DVec3::ZERO, 1.0, 3);
    let (_dir, vnm_file, _, _) = bake_media(
        &[("jelly", &jelly, [1.0, 1.0, 1.0], 1.5, false)],
        12,
        "exact",
    );
    for (light, camera) in [
        ("0,90", "30,20"),
        ("0,-90", "30,20"),
        ("0,0", "30,20"),
        ("90,0", "90,0"),
        ("200,89.99", "30,89.99"),
        ("30,0.001", "30,-0.001"),
    ] {
        render_gpu_methods(&vnm_file, &["--light", light, "--camera", camera]);
    }
}

#[test]
fn ior_one_and_three() {
    for ior in [1.0, 3.0] {
        let jelly = icosphere(DVec3::ZERO, 1.0, 3);
        let (_dir, vnm_file, _, _) =
            bake_media(&[("jelly", &jelly, [1.0, 1.0, 1.0], ior, false)], 12, "dda");
        for m in RenderMethod::ALL {
            render(&vnm_file, m, &["--light", "10,80"]);
        }
    }
}

/// A glass shell a fifth of a voxel thick holding liquid: lengths stay within a tenth of a voxel
/// of the analytic chords (exact method), and it renders.
#[test]
fn wall_thinner_than_a_voxel() {
    let res = 12;
    // Voxel size is 2.02 / (res - 1.5); the wall is 0.2 voxel.
    let voxel = 2.0 / (res as f64 - 1.5);
    let inner = 1.0 - 0.2 * voxel;
    let glass = icosphere(DVec3::ZERO, 1.0, 4);
    let liquid = icosphere(DVec3::ZERO, inner, 4);
    let (_dir, vnm_file, b, _) = bake_media(
        &[
            ("glass", &glass, [0.5; 3], 1.5, false),
            ("liquid", &liquid, [3.0, 1.0, 1.0], 1.33, false),
        ],
        res,
        "exact",
    );
    let n = b.surface_voxels.len();
    let mut worst = 0.0f64;
    for j in (0..n).step_by(7) {
        for i in (0..j).step_by(5) {
            let (a, c) = (b.surface_point(i), b.surface_point(j));
            let d = (c - a).normalize();
            // Chord of the inner sphere along the segment (both endpoints are outside it).
            // Only lines well inside the inner sphere are compared: near-tangent chords amplify
            // the tessellation (faces sit up to 8e-4 inside the ideal spheres) without bound.
            let half_b = a.dot(d);
            let dist2 = a.length_squared() - half_b * half_b;
            let seg = a.distance(c);
            let sum = (b.lut.length(i, j, 0) + b.lut.length(i, j, 1)) as f64;
            assert!(
                (sum - seg).abs() < 0.01 * b.grid.voxel_size,
                "pair ({i},{j}): {sum} vs {seg}"
            );
            if dist2 > (0.9 * inner).powi(2) {
                continue;
            }
            let inside = 2.0 * (inner * inner - dist2).sqrt();
            let glass_len = seg - inside;
            let e0 = (b.lut.length(i, j, 0) as f64 - glass_len).abs() / b.grid.voxel_size;
            let e1 = (b.lut.length(i, j, 1) as f64 - inside).abs() / b.grid.voxel_size;
            worst = worst.max(e0).max(e1);
        }
    }
    // Tessellation error on these chords is below 0.03 voxel.
    assert!(worst < 0.1, "thin shell lengths off by {worst} voxels");
    render_gpu_methods(&vnm_file, &[]);
}

/// Two media sharing a face: the shared face is not surface, and a segment across it is split
/// between the two channels without loss.
#[test]
fn media_sharing_a_face() {
    let a = box_mesh(DVec3::new(-1.0, -1.0, -1.0), DVec3::new(0.0, 1.0, 1.0));
    let b_mesh = box_mesh(DVec3::new(0.0, -1.0, -1.0), DVec3::new(1.0, 1.0, 1.0));
    let (_dir, vnm_file, b, _) = bake_media(
        &[
            ("left", &a, [1.0; 3], 1.4, false),
            ("right", &b_mesh, [4.0; 3], 1.4, false),
        ],
        14,
        "exact",
    );
    assert_eq!(b.lut.channels, 2);
    let exterior_shared = b
        .mesh
        .triangles
        .iter()
        .zip(&b.mesh.triangle_exterior)
        .filter(|(t, e)| **e == 1 && t.iter().all(|v| b.mesh.positions[*v as usize][0] == 0.0))
        .count();
    assert_eq!(
        exterior_shared, 0,
        "triangles of the shared face counted as surface"
    );
    let n = b.surface_voxels.len();
    for j in (0..n).step_by(11) {
        for i in (0..j).step_by(13) {
            let seg = b.surface_point(i).distance(b.surface_point(j));
            let sum = b.lut.length(i, j, 0) + b.lut.length(i, j, 1);
            // Both boxes are convex and together convex: the whole segment is inside one of them.
            assert!(
                (sum as f64 - seg).abs() < 0.01 * b.grid.voxel_size,
                "pair ({i},{j}): {sum} vs {seg}"
            );
        }
    }
    render_gpu_methods(&vnm_file, &[]);
}

/// The grid always pads the scene: no medium touches the grid boundary, whatever the scene.
#[test]
fn objects_never_touch_the_grid_boundary() {
    // A flat slab: the short axes get the least padding.
    let slab = box_mesh(DVec3::new(-1.0, -0.01, -1.0), DVec3::new(1.0, 0.01, 1.0));
    let (_dir, vnm_file, b, _) = bake_media(&[("slab", &slab, [1.0; 3], 1.4, false)], 16, "dda");
    let [nx, ny, nz] = b.grid.dims;
    for (i, l) in b.labels.iter().enumerate() {
        let v = b.grid.coords(i);
        if v[0] == 0 || v[1] == 0 || v[2] == 0 || v[0] == nx - 1 || v[1] == ny - 1 || v[2] == nz - 1
        {
            assert_eq!(*l, 0, "boundary voxel {v:?} labelled");
        }
    }
    render_gpu_methods(&vnm_file, &["--light", "0,80", "--camera", "10,60"]);
}

/// The same scene at 1e-4 and 1e4 scale, sigma_t scaled inversely, renders the same image.
#[test]
fn scale_invariance_of_images() {
    let mut images = Vec::new();
    for k in [1.0, 1e-4, 1e4] {
        let mut jelly = cube(DVec3::ZERO, 2.0);
        let mut cavity = icosphere(DVec3::new(0.2, 0.1, 0.0), 0.5, 3);
        for p in jelly
            .positions
            .iter_mut()
            .chain(cavity.positions.iter_mut())
        {
            *p *= k;
        }
        let sigma = [(1.0 / k) as f32, (2.0 / k) as f32, (3.0 / k) as f32];
        let (_dir, vnm_file, _, _) = bake_media(
            &[
                ("jelly", &jelly, sigma, 1.4, false),
                ("cavity", &cavity, [0.0; 3], 1.0, true),
            ],
            14,
            "dda",
        );
        images.push(render(
            &vnm_file,
            RenderMethod::Gpu(Method::Vnm),
            &["--light", "200,20"],
        ));
    }
    for (k, img) in [1e-4, 1e4].iter().zip(&images[1..]) {
        let (mut diff, mut total) = (0.0f64, 0.0f64);
        for (a, b) in images[0].iter().zip(img) {
            for c in 0..3 {
                diff += (a[c] - b[c]).abs() as f64;
                total += a[c] as f64;
            }
        }
        // Identical up to f32 rounding of positions: mean relative difference under 1e-3.
        assert!(
            diff / total < 1e-3,
            "scale {k}: images differ by {} (relative)",
            diff / total
        );
    }
}

/// A medium smaller than a voxel next to a large one, on the large one's grid, still gets a
/// surface voxel and renders. (It sits in a corner of the ball's bounds, outside the ball: media
/// whose bounds do not meet would be separate objects, each baked on its own grid.)
#[test]
fn single_voxel_object() {
    let big = icosphere(DVec3::ZERO, 1.0, 3);
    let tiny = cube(DVec3::splat(0.8), 0.05);
    let (_dir, vnm_file, b, _) = bake_media(
        &[
            ("big", &big, [1.0; 3], 1.4, false),
            ("tiny", &tiny, [2.0; 3], 1.4, false),
        ],
        14,
        "exact",
    );
    assert!(
        b.surface_medium.contains(&1),
        "the tiny object has no surface voxel"
    );
    render_gpu_methods(&vnm_file, &[]);
}

/// Zero-area triangles are dropped with a warning; the bake is the same as without them.
#[test]
fn degenerate_triangles() {
    let clean = cube(DVec3::ZERO, 2.0);
    let mut dirty = clean.clone();
    dirty.triangles.push([0, 0, 1]);
    dirty.positions.push(DVec3::new(0.3, 0.3, 0.3));
    let v = dirty.positions.len() as u32 - 1;
    dirty.triangles.push([v, v, v]);
    let (_clean_dir, _, clean_bake, _) =
        bake_media(&[("jelly", &clean, [1.0; 3], 1.4, false)], 12, "dda");
    let (_dir, vnm_file, dirty_bake, warnings) =
        bake_media(&[("jelly", &dirty, [1.0; 3], 1.4, false)], 12, "dda");
    assert!(warnings.contains("zero-area"), "no warning: {warnings}");
    assert_eq!(clean_bake.labels, dirty_bake.labels);
    assert_eq!(clean_bake.surface_voxels, dirty_bake.surface_voxels);
    render(&vnm_file, RenderMethod::Gpu(Method::Vnm), &[]);
}

/// An open mesh (one face's triangles removed) is repaired by the three-axis vote, with a warning.
#[test]
fn open_mesh_is_repaired_with_a_warning() {
    let closed = icosphere(DVec3::ZERO, 1.0, 3);
    let mut open = closed.clone();
    open.triangles.truncate(open.triangles.len() - 3);
    let (_closed_dir, _, closed_bake, _) =
        bake_media(&[("jelly", &closed, [1.0; 3], 1.4, false)], 14, "dda");
    let (_dir, vnm_file, open_bake, warnings) =
        bake_media(&[("jelly", &open, [1.0; 3], 1.4, false)], 14, "dda");
    assert!(warnings.contains("open"), "no warning: {warnings}");
    let differ = closed_bake
        .labels
        .iter()
        .zip(&open_bake.labels)
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(differ, 0, "{differ} labels changed by a small hole");
    render_gpu_methods(&vnm_file, &[]);
}

/// More surface voxels than the LUT index can address on the GPU: a clear error, no file.
#[test]
fn surface_count_past_the_index_limit() {
    let dir = tempfile::tempdir().unwrap();
    let jelly = cube(DVec3::ZERO, 2.0);
    let path = scene(dir.path(), &[("jelly", &jelly, [1.0; 3], 1.4, false)]);
    let out = dir.path().join("huge.vnm");
    let o = vnm(&[
        "bake",
        s(&path),
        "--res",
        "140",
        "--max-lut-mib",
        "1000000",
        "-o",
        s(&out),
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success(),
        "bake with ~100k surface voxels succeeded"
    );
    assert!(
        err.contains("pairs") && err.contains("--res") && err.contains("fits"),
        "{err}"
    );
    assert!(!out.exists());
}
