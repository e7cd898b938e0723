//! Helpers of the end-to-end tests of the `vnm` binary: running it in a scratch folder of its
//! own, and the bundled scenes baked once per test binary (whatever the number of tests in it
//! and the order they run in).

// Each test binary includes this module and uses a different part of it.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Mutex, OnceLock};

/// This test binary's scratch folder, `target/tmp/<test binary>`, emptied when the binary first
/// uses it (so nothing of an older build is reused) and private (a valid XDG_RUNTIME_DIR).
pub(crate) fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(env!("CARGO_CRATE_NAME"));
        if dir.exists() {
            std::fs::remove_dir_all(&dir).expect("empty the scratch folder");
        }
        std::fs::create_dir_all(&dir).expect("create the scratch folder");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700))
                .expect("chmod the scratch folder");
        }
        dir
    })
}

/// The bake cache (`VNM_CACHE_DIR`) of every `vnm` this test binary runs.
pub(crate) fn cache_dir() -> PathBuf {
    scratch().join("cache")
}

/// `vnm` with the test binary's bake cache, and its scratch folder as XDG_RUNTIME_DIR unless
/// one is set.
pub(crate) fn vnm_command() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_vnm"));
    cmd.env("VNM_CACHE_DIR", cache_dir());
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        cmd.env("XDG_RUNTIME_DIR", scratch());
    }
    cmd
}

/// Runs `vnm args`.
pub(crate) fn vnm(args: &[&str]) -> Output {
    vnm_command().args(args).output().expect("run vnm")
}

/// The standard error of a run, as text.
pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts that a run succeeded without a panic; returns its standard error.
pub(crate) fn ok(o: &Output) -> String {
    let err = stderr(o);
    assert!(o.status.success(), "vnm failed: {err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// A path as an argument.
pub(crate) fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A bundled scene, e.g. `cube_cavity.glb`.
pub(crate) fn bundled(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join(file)
}

/// The bundled scene `file` baked by `vnm bake --res RES` (its defaults otherwise): made by the
/// first test that asks, then shared by every test of this binary.
pub(crate) fn baked(file: &str, res: u32) -> PathBuf {
    static BAKES: OnceLock<Mutex<HashMap<(String, u32), PathBuf>>> = OnceLock::new();
    let mut bakes = BAKES
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    bakes
        .entry((file.to_string(), res))
        .or_insert_with(|| {
            let stem = Path::new(file).file_stem().expect("a file name");
            let out = scratch().join(format!("{}-{res}.vnm", stem.to_string_lossy()));
            let scene = bundled(file);
            ok(&vnm(&[
                "bake",
                s(&scene),
                "--res",
                &res.to_string(),
                "--quiet",
                "-o",
                s(&out),
            ]));
            out
        })
        .clone()
}

/// The size and the linear RGBA pixels (top row first) of an EXR written by `vnm render --exr`.
pub(crate) fn read_exr(path: &Path) -> (usize, usize, Vec<[f32; 4]>) {
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |size, _| {
            (
                size.width(),
                vec![[0.0f32; 4]; size.width() * size.height()],
            )
        },
        |(width, pixels): &mut (usize, Vec<[f32; 4]>), pos, (r, g, b, a): (f32, f32, f32, f32)| {
            pixels[pos.y() * *width + pos.x()] = [r, g, b, a];
        },
    )
    .expect("read EXR");
    let (width, pixels) = image.layer_data.channel_data.pixels;
    (width, pixels.len() / width.max(1), pixels)
}

/// Per object id `0..objects` of the `object_id` AOV `ids`, the mean |difference| of two 8-bit
/// images over its pixels' channels (of 255) and its pixel count; ids -1 and past `objects`
/// are left out.
pub(crate) fn mean_difference_by_object(
    a: &image::RgbImage,
    b: &image::RgbImage,
    ids: &[f32],
    objects: usize,
) -> Vec<(f64, usize)> {
    let mut sums = vec![(0u64, 0usize); objects];
    for ((p, q), id) in a.pixels().zip(b.pixels()).zip(ids) {
        if let Some(s) = sums.get_mut(*id as usize).filter(|_| *id >= 0.0) {
            s.0 += (0..3)
                .map(|k| (p.0[k] as i64 - q.0[k] as i64).unsigned_abs())
                .sum::<u64>();
            s.1 += 1;
        }
    }
    sums.into_iter()
        .map(|(d, n)| (d as f64 / (3 * n).max(1) as f64, n))
        .collect()
}
