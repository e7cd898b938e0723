//! Bakes once per test binary: a test asks for a scene (built in code, or a bundled one from
//! assets/) baked with some options and shares the bake that the first test asking for the same
//! scene and options made. Used by the test binaries of vnm-bake and of vnm-render (which
//! includes this file from its own `common` module).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

use vnm_bake::{Bake, BakeOptions, LutFormat, LutMethod, LutMode, Scene};

/// Where the scene comes from.
#[derive(PartialEq)]
enum Source {
    /// Built (and validated) by the test.
    Built(Scene),
    /// A file in assets/, by name.
    Bundled(String),
}

/// What makes two bakes the same: the scene and every option that changes the result (the
/// progress options do not).
#[derive(PartialEq)]
struct Key {
    source: Source,
    res: u32,
    lut: LutMode,
    method: LutMethod,
    format: LutFormat,
    max_lut_bytes: u64,
}

/// A bake made at most once: equal keys wait for the first, different keys bake in parallel.
type Slot = Arc<OnceLock<Arc<Bake>>>;

/// Every bake of this test binary.
static BAKES: Mutex<Vec<(Key, Slot)>> = Mutex::new(Vec::new());

fn baked(source: Source, options: &BakeOptions, scene: impl FnOnce() -> Scene) -> Arc<Bake> {
    let key = Key {
        source,
        res: options.res,
        lut: options.lut,
        method: options.method,
        format: options.format,
        max_lut_bytes: options.max_lut_bytes,
    };
    let slot = {
        let mut bakes = BAKES.lock().unwrap_or_else(PoisonError::into_inner);
        match bakes.iter().find(|(k, _)| *k == key) {
            Some((_, slot)) => slot.clone(),
            None => {
                let slot = Slot::default();
                bakes.push((key, slot.clone()));
                slot
            }
        }
    };
    slot.get_or_init(|| Arc::new(vnm_bake::bake(&scene(), options).expect("bake")))
        .clone()
}

/// `scene` (validated) baked with `options`, once per test binary.
pub fn bake_once(scene: &Scene, options: &BakeOptions) -> Arc<Bake> {
    baked(Source::Built(scene.clone()), options, || scene.clone())
}

/// The path of the bundled scene `name` (e.g. "cube_cavity.glb"), whether or not it exists.
pub fn bundled_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name)
}

/// The bundled scene `name`, loaded and validated.
pub fn bundled_scene(name: &str) -> Scene {
    let path = bundled_path(name);
    assert!(
        path.exists(),
        "bundled scene {} is missing (cargo xtask assets)",
        path.display()
    );
    vnm_bake::load_scene(&path).expect("bundled scene loads")
}

/// The bundled scene `name` baked with `options`, once per test binary.
pub fn bake_bundled(name: &str, options: &BakeOptions) -> Arc<Bake> {
    baked(Source::Bundled(name.into()), options, || {
        bundled_scene(name)
    })
}
