//! Getting a [`Bake`] for any input path: a .vnm is read, a scene is baked, and bakes are cached
//! on disk by the content hash of the scene and the bake options.

use std::path::{Path, PathBuf};

use anyhow::Context;
use sha2::{Digest, Sha256};
use vnm_bake::{Bake, BakeOptions, Scene};

/// A scene shipped in `assets/` and the resolution the paper baked it at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BundledScene {
    /// The file, relative to the workspace root.
    pub(crate) file: &'static str,
    /// Voxels along the longest axis (the paper's resolution; the bench's baseline).
    pub(crate) res: u32,
}

impl BundledScene {
    /// The file beside the sources this binary was built from.
    pub(crate) fn path(self) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(self.file)
    }
}

/// The bundled scenes: the cube with a cavity and the wine bottle.
pub(crate) const BUNDLED_SCENES: [BundledScene; 2] = [
    BundledScene {
        file: "assets/cube_cavity.glb",
        res: 25,
    },
    BundledScene {
        file: "assets/bottle_wine.glb",
        res: 60,
    },
];

/// The default scene: the bundled cube with a cavity, next to the current directory when run
/// from a checkout, or beside the sources this binary was built from.
pub(crate) fn default_scene_path() -> PathBuf {
    let default = BUNDLED_SCENES[0];
    let local = PathBuf::from(default.file);
    if local.is_file() {
        local
    } else {
        default.path()
    }
}

/// A scene ready to render: the bake of its translucent media, and the opaque surfaces and
/// lights around them (never baked; none for a .vnm file).
pub(crate) struct SceneBake {
    /// The translucent media's bake.
    pub(crate) bake: Bake,
    /// The opaque surfaces, in scene space.
    pub(crate) opaque: Vec<vnm_bake::OpaqueSurface>,
    /// The scene's lights, in file order, in scene space; empty for a .vnm file and for a scene
    /// without lights (the renderer's default light). Not in the bake cache's hash.
    pub(crate) lights: Vec<vnm_bake::SceneLight>,
    /// The scene's cameras, in file order, in scene space (none for a .vnm file).
    pub(crate) cameras: Vec<vnm_bake::SceneCamera>,
}

/// Reads `path` if it is a .vnm file; otherwise loads the scene, and bakes it with `options` or
/// reads the bake cached for the same scene content and options.
pub(crate) fn load_bake(path: &Path, options: &BakeOptions) -> anyhow::Result<Bake> {
    Ok(load_scene_bake(path, options)?.bake)
}

/// [`load_bake`] with the scene's opaque surfaces and lights.
pub(crate) fn load_scene_bake(path: &Path, options: &BakeOptions) -> anyhow::Result<SceneBake> {
    if is_bake_file(path) {
        return Ok(SceneBake {
            bake: vnm_bake::read_bake(path)?,
            opaque: Vec::new(),
            lights: Vec::new(),
            cameras: Vec::new(),
        });
    }
    let mut scene = vnm_bake::load_scene(path)?;
    let opaque = std::mem::take(&mut scene.opaque);
    let lights = std::mem::take(&mut scene.lights);
    let cameras = std::mem::take(&mut scene.cameras);
    for w in &scene.warnings {
        tracing::warn!("{}: {w}", path.display());
    }
    let cache = cache_path(&scene, options);
    if let Some(cache) = &cache {
        if let Ok(bake) = vnm_bake::read_bake(cache) {
            tracing::info!("using cached bake {}", cache.display());
            return Ok(SceneBake {
                bake: with_scene_defaults(bake, &scene),
                opaque,
                lights,
                cameras,
            });
        }
    }
    let bake =
        vnm_bake::bake(&scene, options).with_context(|| format!("baking {}", path.display()))?;
    if let Some(cache) = &cache {
        let stored = std::fs::create_dir_all(cache.parent().unwrap_or(Path::new(".")))
            .map_err(anyhow::Error::from)
            .and_then(|_| Ok(vnm_bake::write_bake(&bake, cache)?));
        if let Err(e) = stored {
            tracing::warn!("could not cache the bake: {e:#}");
        }
    }
    Ok(SceneBake {
        bake,
        opaque,
        lights,
        cameras,
    })
}

/// The name of a scene's translucent object, as `vnm render --stats`, `--translate` and the
/// viewer's `object.NAME` call it: its file's stem (`object` for a path without one).
pub(crate) fn object_name(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "object".to_owned(), |s| s.to_string_lossy().into_owned())
}

/// Whether a path names a bake file.
pub(crate) fn is_bake_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("vnm"))
}

/// sigma_t, ior and roughness are not baked: a cached bake takes the scene's current values.
fn with_scene_defaults(mut bake: Bake, scene: &Scene) -> Bake {
    for (info, medium) in bake.media.iter_mut().zip(&scene.media) {
        info.sigma_t = medium.sigma_t;
        info.ior = medium.ior;
        info.roughness = medium.roughness;
        info.name = medium.name.clone();
    }
    bake
}

/// Where the bake of `scene` with `options` is cached: `$VNM_CACHE_DIR`, else
/// `$XDG_CACHE_HOME/vnm`, else `~/.cache/vnm`; `None` when none of them is set.
fn cache_path(scene: &Scene, options: &BakeOptions) -> Option<PathBuf> {
    let dir = std::env::var_os("VNM_CACHE_DIR")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("XDG_CACHE_HOME").map(|d| PathBuf::from(d).join("vnm")))
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/vnm")))?;
    Some(dir.join(format!("{}.vnm", scene_hash(scene, options))))
}

/// Hash of everything a bake depends on: geometry, which media are void, their order, the bake
/// options and this program's version (sigma_t and ior are not baked).
fn scene_hash(scene: &Scene, options: &BakeOptions) -> String {
    let mut h = Sha256::new();
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.update(vnm_bake::VERSION.as_bytes());
    h.update(format!("{}|{}|{:?}|", options.res, options.method, options.format).as_bytes());
    for m in &scene.media {
        h.update([m.is_void as u8]);
        h.update((m.mesh.positions.len() as u64).to_le_bytes());
        for p in &m.mesh.positions {
            for c in p.to_array() {
                h.update(c.to_le_bytes());
            }
        }
        for n in &m.mesh.normals {
            for c in n.to_array() {
                h.update(c.to_le_bytes());
            }
        }
        h.update((m.mesh.triangles.len() as u64).to_le_bytes());
        for t in &m.mesh.triangles {
            for i in t {
                h.update(i.to_le_bytes());
            }
        }
    }
    h.finalize()
        .iter()
        .take(16)
        .map(|b| format!("{b:02x}"))
        .collect()
}
