//! What the panel reads ([`PanelInput`], with [`SceneInfo`] and [`ReferenceStatus`]) and what
//! it returns ([`PanelActions`]).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use vnm_bake::Bake;

use crate::app::stats::Stats;

/// What the panel shows about the loaded scene.
pub(crate) struct SceneInfo {
    /// The file.
    pub(crate) path: PathBuf,
    /// Its bake (shared with the renderer).
    pub(crate) bake: Arc<Bake>,
    /// Storage bindings the LUT is split across.
    pub(crate) lut_bindings: u32,
    /// Load time.
    pub(crate) load_time: Duration,
    /// The opaque surfaces around the object: name and triangles.
    pub(crate) opaque: Vec<(String, usize)>,
    /// What the panel says about the scene as a whole (a scene of opaque surfaces only).
    pub(crate) note: Option<String>,
}

/// State of the CPU reference.
pub(crate) enum ReferenceStatus {
    /// None computed.
    None,
    /// Being computed for this long.
    Running(Duration),
    /// Ready.
    Ready {
        /// Whether the settings changed since.
        stale: bool,
        /// Computation time.
        elapsed: Duration,
        /// Its size.
        size: (u32, u32),
    },
}

/// Everything read-only the panel shows.
pub(crate) struct PanelInput<'a> {
    /// The loaded scene.
    pub(crate) scene: Option<&'a SceneInfo>,
    /// A load in progress: file, stage, elapsed.
    pub(crate) loading: Option<(&'a std::path::Path, &'static str, Duration, Option<f32>)>,
    /// Frame statistics.
    pub(crate) stats: &'a Stats,
    /// Adapter name and backend.
    pub(crate) adapter: &'a str,
    /// The CPU reference.
    pub(crate) reference: ReferenceStatus,
    /// The latest screenshot message.
    pub(crate) last_shot: Option<&'a str>,
    /// Largest light map the device allows.
    pub(crate) max_light_map: u32,
    /// Size of the rendered frame, pixels.
    pub(crate) frame_size: (u32, u32),
    /// What the latest frame is (`None` before the first) and, while moving, the preview's size.
    pub(crate) frame_state: Option<(crate::app::progressive::FrameState, Option<(u32, u32)>)>,
}

/// What the user asked for this frame.
#[derive(Default)]
pub(crate) struct PanelActions {
    /// Open this file.
    pub(crate) open: Option<PathBuf>,
    /// Reset the camera.
    pub(crate) reset_camera: bool,
    /// Compute the CPU reference now.
    pub(crate) compute_reference: bool,
    /// Save the whole window.
    pub(crate) shot_window: bool,
    /// Save the 3D view only.
    pub(crate) shot_view: bool,
}
