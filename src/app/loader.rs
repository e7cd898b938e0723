//! Loading a scene in the background: read a .vnm or bake each of a scene's translucent objects
//! (cached on disk by [`crate::scene_cache::load_scene_objects`]), then upload them to the
//! window's device, all on a `std::thread`, so that the current scene stays interactive.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use vnm_render::ObjectsRenderer;

/// Extensions the app opens.
pub(crate) const EXTENSIONS: [&str; 5] = ["gltf", "glb", "obj", "toml", "vnm"];

/// A scene ready to show.
pub(crate) struct Loaded {
    /// Where it came from.
    pub(crate) path: PathBuf,
    /// Its translucent objects' renderers on the window's device (one for most scenes; one
    /// frame over no object for a scene of opaque surfaces only).
    pub(crate) objects: ObjectsRenderer,
    /// Time from the request to the upload.
    pub(crate) elapsed: Duration,
    /// The scene file's lights (none for a .vnm file).
    pub(crate) lights: Vec<vnm_bake::SceneLight>,
    /// The scene file's cameras (none for a .vnm file).
    pub(crate) cameras: Vec<vnm_bake::SceneCamera>,
}

/// A load in progress.
pub(crate) struct LoadJob {
    /// What is being loaded.
    pub(crate) path: PathBuf,
    started: Instant,
    stage: Arc<Mutex<&'static str>>,
    progress: Arc<vnm_bake::BakeProgress>,
    result: Receiver<anyhow::Result<Loaded>>,
}

/// Checks that `path` names a file the app can open (before starting a thread for it).
pub(crate) fn check_path(path: &Path) -> anyhow::Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !EXTENSIONS.contains(&ext.as_str()) {
        anyhow::bail!(
            "{}: not a scene (expected one of .{})",
            path.display(),
            EXTENSIONS.join(", .")
        );
    }
    if !path.is_file() {
        anyhow::bail!("{}: no such file", path.display());
    }
    Ok(())
}

impl LoadJob {
    /// Starts loading `path` on a new thread; `ctx` is repainted when it finishes.
    pub(crate) fn spawn(
        path: PathBuf,
        mut options: vnm_bake::BakeOptions,
        device: wgpu::Device,
        queue: wgpu::Queue,
        ctx: egui::Context,
    ) -> Self {
        let (tx, rx) = mpsc::channel();
        let stage = Arc::new(Mutex::new("starting"));
        let progress = Arc::new(vnm_bake::BakeProgress::default());
        options.progress_sink = Some(Arc::clone(&progress));
        let job = Self {
            path: path.clone(),
            started: Instant::now(),
            stage: Arc::clone(&stage),
            progress,
            result: rx,
        };
        let started = job.started;
        let spawned = std::thread::Builder::new()
            .name("vnm scene loader".into())
            .spawn(move || {
                let set = |s: &'static str| {
                    if let Ok(mut g) = stage.lock() {
                        *g = s;
                    }
                };
                set(if crate::scene_cache::is_bake_file(&path) {
                    "reading the bake"
                } else {
                    "baking (or reading the cached bake)"
                });
                let result =
                    crate::scene_cache::load_scene_objects(&path, &options).and_then(|scene| {
                        set("uploading to the GPU");
                        let mut objects = if scene.objects.is_empty() {
                            // Opaque surfaces only: one frame over the bake of no object.
                            let nothing =
                                vnm_bake::Bake::around(&scene.opaque).ok_or_else(|| {
                                    anyhow::anyhow!("{}: nothing to show", path.display())
                                })?;
                            ObjectsRenderer::opaque_only(device, queue, Arc::new(nothing))?
                        } else {
                            let bakes = scene
                                .objects
                                .into_iter()
                                .map(|(name, bake)| (name, Arc::new(bake)))
                                .collect();
                            ObjectsRenderer::new(device, queue, bakes)?
                        };
                        objects.set_opaque(&scene.opaque)?;
                        for renderer in objects.renderers_mut() {
                            // A light bake's tau table and the cell table are rebuilt when the
                            // light moves: on worker threads, so that the UI keeps going.
                            renderer.set_table_build(vnm_render::TableBuildMode::Background)?;
                            // A cell table too large for the device: the smooth lookup, with a
                            // warning.
                            renderer.set_cell_fallback(true);
                        }
                        Ok(Loaded {
                            path,
                            objects,
                            elapsed: started.elapsed(),
                            lights: scene.lights,
                            cameras: scene.cameras,
                        })
                    });
                let _ = tx.send(result);
                ctx.request_repaint();
            });
        if let Err(e) = spawned {
            tracing::error!("could not start the loader thread: {e}");
        }
        job
    }

    /// The result once the thread is done.
    pub(crate) fn poll(&self) -> Option<anyhow::Result<Loaded>> {
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err(anyhow::anyhow!(
                "loading {} stopped unexpectedly",
                self.path.display()
            ))),
        }
    }

    /// What the thread is doing.
    pub(crate) fn stage(&self) -> &'static str {
        self.stage.lock().map(|s| *s).unwrap_or("working")
    }

    /// Fraction of the bake's LUT done, while a bake runs.
    pub(crate) fn fraction(&self) -> Option<f32> {
        self.progress.fraction()
    }

    /// Time since the request.
    pub(crate) fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }
}
