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

/// A scene ready to render with each of its translucent objects on its own grid (none for a
/// scene of opaque surfaces only), and the opaque surfaces, lights and cameras around them
/// (none for a .vnm file).
pub(crate) struct SceneObjects {
    /// The translucent objects, each baked on its own grid: (name, bake).
    pub(crate) objects: Vec<(String, Bake)>,
    /// The opaque surfaces, in scene space.
    pub(crate) opaque: Vec<vnm_bake::OpaqueSurface>,
    /// The scene's lights, in file order, in scene space; empty for a .vnm file and for a scene
    /// without lights (the renderer's default light). Not in the bake cache's hash.
    pub(crate) lights: Vec<vnm_bake::SceneLight>,
    /// The scene's cameras, in file order, in scene space.
    pub(crate) cameras: Vec<vnm_bake::SceneCamera>,
}

/// The bake of a scene of one translucent object ([`load_scene_objects`]'s), for the benches of
/// one object; a scene of several is refused, naming them.
pub(crate) fn load_bake(path: &Path, options: &BakeOptions) -> anyhow::Result<Bake> {
    let mut loaded = load_scene_objects(path, options)?;
    if loaded.objects.is_empty() {
        anyhow::bail!(
            "{}: no translucent object (opaque surfaces only); this takes a scene of one",
            path.display()
        );
    }
    if loaded.objects.len() != 1 {
        let names: Vec<&str> = loaded.objects.iter().map(|(n, _)| n.as_str()).collect();
        anyhow::bail!(
            "{}: {} translucent objects ({}); this takes a scene of one",
            path.display(),
            names.len(),
            names.join(", ")
        );
    }
    Ok(loaded.objects.remove(0).1)
}

/// Reads `path` if it is a .vnm file (one object, [`object_name`]); otherwise loads the scene
/// and bakes each of its translucent objects ([`vnm_bake::Scene::translucent_objects`]) on its
/// own grid with `options`, or reads the bake cached for the same object and options.
pub(crate) fn load_scene_objects(
    path: &Path,
    options: &BakeOptions,
) -> anyhow::Result<SceneObjects> {
    load_scene_objects_cached_in(path, options, cache_dir().as_deref())
}

/// [`load_scene_objects`] with bakes cached in `cache_dir` (none: not cached).
fn load_scene_objects_cached_in(
    path: &Path,
    options: &BakeOptions,
    cache_dir: Option<&Path>,
) -> anyhow::Result<SceneObjects> {
    if is_bake_file(path) {
        return Ok(SceneObjects {
            objects: vec![(object_name(path), vnm_bake::read_bake(path)?)],
            opaque: Vec::new(),
            lights: Vec::new(),
            cameras: Vec::new(),
        });
    }
    let loaded = load_scene_parts(path)?;
    let objects = named_objects(path, &loaded.media)
        .into_iter()
        .map(|(name, object)| {
            let bake = cached_bake(&object, options, cache_dir)
                .with_context(|| format!("baking {} (object \"{name}\")", path.display()))?;
            Ok((name, bake))
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(SceneObjects {
        objects,
        opaque: loaded.opaque,
        lights: loaded.lights,
        cameras: loaded.cameras,
    })
}

/// The translucent objects of `scene`, read from `path`, as the commands name them: one object
/// is named [`object_name`] (the file's stem, as `vnm render --translate` and the viewer call
/// it); several are named by [`vnm_bake::Scene::translucent_objects`].
pub(crate) fn named_objects(path: &Path, scene: &Scene) -> Vec<(String, Scene)> {
    let objects = scene.translucent_objects();
    let single = objects.len() == 1;
    objects
        .into_iter()
        .map(|o| {
            let name = if single {
                object_name(path)
            } else {
                o.name.clone()
            };
            (name, o)
        })
        .collect()
}

/// A scene file's media (as a scene of its own, warnings logged) and what is kept beside them.
struct SceneParts {
    /// The scene with its media only (and its name).
    media: Scene,
    opaque: Vec<vnm_bake::OpaqueSurface>,
    lights: Vec<vnm_bake::SceneLight>,
    cameras: Vec<vnm_bake::SceneCamera>,
}

/// Loads the scene file `path`, logs its warnings and takes out what is never baked.
fn load_scene_parts(path: &Path) -> anyhow::Result<SceneParts> {
    let mut scene = vnm_bake::load_scene(path)?;
    for w in &scene.warnings {
        tracing::warn!("{}: {w}", path.display());
    }
    Ok(SceneParts {
        opaque: std::mem::take(&mut scene.opaque),
        lights: std::mem::take(&mut scene.lights),
        cameras: std::mem::take(&mut scene.cameras),
        media: scene,
    })
}

/// The bake of `scene` with `options`: read from `cache_dir` when it holds one for the same
/// content and options (with the scene's current unbaked values), else baked and cached there.
fn cached_bake(
    scene: &Scene,
    options: &BakeOptions,
    cache_dir: Option<&Path>,
) -> anyhow::Result<Bake> {
    let cache = cache_dir.map(|dir| cache_path(dir, scene, options));
    if let Some(cache) = &cache {
        if let Ok(bake) = vnm_bake::read_bake(cache) {
            tracing::info!("using cached bake {}", cache.display());
            return Ok(with_scene_defaults(bake, scene));
        }
    }
    let bake = vnm_bake::bake(scene, options)?;
    if let Some(cache) = &cache {
        let stored = std::fs::create_dir_all(cache.parent().unwrap_or(Path::new(".")))
            .map_err(anyhow::Error::from)
            .and_then(|_| Ok(vnm_bake::write_bake(&bake, cache)?));
        if let Err(e) = stored {
            tracing::warn!("could not cache the bake: {e:#}");
        }
    }
    Ok(bake)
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

/// sigma_t, ior, roughness, scatter and names are not baked: a cached bake takes the scene's
/// current values.
fn with_scene_defaults(mut bake: Bake, scene: &Scene) -> Bake {
    for (info, medium) in bake.media.iter_mut().zip(&scene.media) {
        info.sigma_t = medium.sigma_t;
        info.ior = medium.ior;
        info.roughness = medium.roughness;
        info.scatter = medium.scatter;
        info.name = medium.name.clone();
    }
    bake
}

/// Where bakes are cached: `$VNM_CACHE_DIR`, else `$XDG_CACHE_HOME/vnm`, else `~/.cache/vnm`;
/// `None` when none of them is set.
fn cache_dir() -> Option<PathBuf> {
    std::env::var_os("VNM_CACHE_DIR")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("XDG_CACHE_HOME").map(|d| PathBuf::from(d).join("vnm")))
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/vnm")))
}

/// Where the bake of `scene` with `options` is cached in `dir`: by its content hash.
fn cache_path(dir: &Path, scene: &Scene, options: &BakeOptions) -> PathBuf {
    dir.join(format!("{}.vnm", scene_hash(scene, options)))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// An OBJ cube `[lo, hi]^3`, faces outward.
    fn cube_obj(lo: f64, hi: f64) -> String {
        let mut s = String::new();
        for i in 0..8 {
            let c = |b: i32| if i >> b & 1 == 1 { hi } else { lo };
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
        s
    }

    /// The cached `.vnm` files in `dir`.
    fn cached(dir: &Path) -> usize {
        std::fs::read_dir(dir).map_or(0, |d| d.count())
    }

    /// Two objects, each baked on its own grid and cached by its own hash; one object keeps the
    /// file's stem as its name and the cache entry of the scene's one-grid bake.
    #[test]
    fn each_object_is_baked_on_its_own_grid_and_cached() {
        let dir = tempfile::tempdir().unwrap();
        let cache = dir.path().join("cache");
        std::fs::write(dir.path().join("big.obj"), cube_obj(-1.0, 1.0)).unwrap();
        std::fs::write(dir.path().join("small.obj"), cube_obj(4.0, 4.5)).unwrap();
        let medium = |name: &str, mesh: &str| {
            format!("[[medium]]\nname = \"{name}\"\nmesh = \"{mesh}\"\nsigma_t = [1.0, 1.0, 1.0]\n")
        };
        let two = dir.path().join("two.toml");
        let text = medium("big", "big.obj") + &medium("small", "small.obj");
        std::fs::write(&two, text).unwrap();
        let options = BakeOptions {
            res: 8,
            ..BakeOptions::default()
        };
        let loaded = load_scene_objects_cached_in(&two, &options, Some(&cache)).unwrap();
        let names: Vec<&str> = loaded.objects.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["big", "small"]);
        for (name, bake) in &loaded.objects {
            assert_eq!(
                bake.grid.dims, [8; 3],
                "{name}: 8 voxels along its own axes"
            );
            assert_eq!(bake.media.len(), 1);
            assert_eq!(bake.media[0].name, *name);
        }
        assert_eq!(cached(&cache), 2, "one cache entry per object");
        let again = load_scene_objects_cached_in(&two, &options, Some(&cache)).unwrap();
        assert_eq!(cached(&cache), 2, "read back from the cache");
        for ((_, a), (_, b)) in loaded.objects.iter().zip(&again.objects) {
            // The origin as the file's JSON reads back: within a rounding of f64.
            let close = (0..3).all(|k| (a.grid.origin[k] - b.grid.origin[k]).abs() < 1e-12);
            assert!(close, "{:?} vs {:?}", a.grid, b.grid);
            assert_eq!((a.grid.dims, &a.labels), (b.grid.dims, &b.labels));
        }

        let one = dir.path().join("one.toml");
        std::fs::write(&one, medium("big", "big.obj")).unwrap();
        let loaded = load_scene_objects_cached_in(&one, &options, Some(&cache)).unwrap();
        assert_eq!(loaded.objects.len(), 1);
        assert_eq!(loaded.objects[0].0, object_name(&one));
        assert_eq!(
            cached(&cache),
            2,
            "the scene of one object is the object: its bake was cached"
        );
    }
}
