//! Pins the bench scenes' images bit for bit: every method and lookup on the bundled scenes,
//! reflection, the environment and the ground included, hashed and compared with the hashes in
//! `tests/data/image_pins.txt`. A refactor must leave them unchanged; a change that means to
//! alter the images rewrites the file with `VNM_TEST_CREATE=1` and says why in its commit.
//!
//! The hashes hold for one adapter and driver (lavapipe on the CI machine); on another adapter
//! the test reports the mismatch like any other.

use crate::common;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use vnm_bake::{BakeOptions, LutMode};
use vnm_render::{EnvMap, FrameData, Lookup, Method, PrefilteredEnv, RenderSettings, Renderer};

/// Where the pinned hashes live.
fn pins_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/image_pins.txt")
}

/// FNV-1a over bytes: stable across Rust releases and platforms, unlike `DefaultHasher`.
fn fnv1a(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
}

/// One hash over every image a frame reads back.
fn frame_hash(f: &FrameData) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325;
    for img in [
        &f.radiance,
        &f.reflect,
        &f.environment,
        &f.ground,
        &f.ground_shadow,
        &f.camera_position,
        &f.camera_normal,
        &f.light_irradiance,
        &f.light_position,
        &f.centre_tau,
        &f.transmittance,
        &f.see_through,
    ] {
        fnv1a(&mut h, bytemuck::cast_slice(img));
    }
    for ids in [&f.camera_id, &f.light_vnm, &f.light_exit_id] {
        for v in ids.iter() {
            fnv1a(&mut h, &v.to_le_bytes());
        }
    }
    h
}

/// The settings every pinned frame starts from: small, so the test stays quick.
fn small(bake: &vnm_bake::Bake) -> RenderSettings {
    let mut s = common::settings(bake, 64, 256);
    s.timed = false;
    s
}

/// A named change of the small settings.
type Variant<'a> = (&'a str, &'a dyn Fn(&mut RenderSettings));

/// Renders each named variant of `bake` and records its hash under `scene/variant`.
fn pin_scene(
    gpu: &vnm_render::HeadlessDevice,
    scene: &str,
    bake: Arc<vnm_bake::Bake>,
    variants: &[Variant<'_>],
    env: &PrefilteredEnv,
    out: &mut BTreeMap<String, u64>,
) {
    let mut renderer =
        Renderer::new(gpu.device.clone(), gpu.queue.clone(), bake.clone()).expect("renderer");
    renderer.set_environment(env);
    for (name, tweak) in variants {
        let mut s = small(&bake);
        tweak(&mut s);
        let frame = common::render(&mut renderer, &s);
        out.insert(format!("{scene}/{name}"), frame_hash(&frame));
    }
}

#[test]
fn bench_scene_images_are_pinned() {
    let Some(gpu) = common::device() else {
        return;
    };
    let env = PrefilteredEnv::new(&EnvMap::studio());
    let mut hashes = BTreeMap::new();
    let full = |res| BakeOptions {
        res,
        ..Default::default()
    };
    let cube = common::bake_bundled("cube_cavity.glb", &full(25));
    pin_scene(
        &gpu,
        "cube",
        cube,
        &[
            ("vnm-smooth", &|_| {}),
            ("vnm-nearest", &|s| s.lookup = Lookup::Nearest),
            ("vnm-cells", &|s| s.lookup = Lookup::Cells),
            ("vnm-point-taps", &|s| s.tap_coverage = false),
            ("tsm", &|s| s.method = Method::Tsm),
            ("raymarch", &|s| s.method = Method::Raymarch),
            ("raymarch-16", &|s| {
                s.method = Method::Raymarch;
                s.raymarch_steps = Some(16);
            }),
            ("no-reflect", &|s| s.reflect = false),
            ("environment", &|s| {
                s.environment = true;
                s.background = true;
            }),
            ("ground", &|s| s.ground = true),
            ("taps-5-radius-2", &|s| {
                s.taps = 5;
                s.radius *= 2.0;
            }),
        ],
        &env,
        &mut hashes,
    );
    let bottle = common::bake_bundled("bottle_wine.glb", &full(30));
    pin_scene(
        &gpu,
        "bottle",
        bottle,
        &[
            ("vnm-smooth", &|_| {}),
            ("vnm-cells", &|s| s.lookup = Lookup::Cells),
            ("ground-environment", &|s| {
                s.ground = true;
                s.environment = true;
                s.background = true;
            }),
        ],
        &env,
        &mut hashes,
    );
    let bottle_light = common::bake_bundled(
        "bottle_wine.glb",
        &BakeOptions {
            lut: LutMode::Light,
            ..full(30)
        },
    );
    pin_scene(
        &gpu,
        "bottle-light-bake",
        bottle_light,
        &[
            ("vnm-smooth", &|_| {}),
            ("vnm-nearest", &|s| s.lookup = Lookup::Nearest),
        ],
        &env,
        &mut hashes,
    );
    let bunny = common::bake_bundled("bunny_in_resin/bunny_in_resin.toml", &full(25));
    pin_scene(
        &gpu,
        "bunny",
        bunny,
        &[
            ("vnm-smooth", &|_| {}),
            ("tsm", &|s| s.method = Method::Tsm),
        ],
        &env,
        &mut hashes,
    );

    let mut text = String::new();
    for (name, hash) in &hashes {
        writeln!(text, "{name} {hash:016x}").unwrap();
    }
    let path = pins_path();
    if std::env::var("VNM_TEST_CREATE").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &text).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let pinned = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (create it with VNM_TEST_CREATE=1 from a commit whose images are right)",
            path.display()
        )
    });
    let changed: Vec<String> = pinned
        .lines()
        .zip(text.lines())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("pinned {a}, now {b}"))
        .collect();
    assert!(
        changed.is_empty() && pinned.lines().count() == text.lines().count(),
        "images changed:\n{}\n(all now:\n{text})",
        changed.join("\n")
    );
}
