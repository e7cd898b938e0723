//! What to bake and how ([`BakeOptions`]), and how a running bake reports its progress.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use crate::table::{LutFormat, LutMethod, LutMode};

/// Default LUT budget: 1 GiB (eight 128 MiB storage bindings on the GPU).
pub const DEFAULT_MAX_LUT_BYTES: u64 = 1 << 30;

/// What to bake and how.
#[derive(Clone, Debug)]
pub struct BakeOptions {
    /// Voxels along the longest axis of the scene.
    pub res: u32,
    /// Which pair table to write: every pair (`full`) or none (`light`, built at run time).
    pub lut: LutMode,
    /// How lengths are computed.
    pub method: LutMethod,
    /// Entry type.
    pub format: LutFormat,
    /// Refuse to bake a LUT larger than this many bytes.
    pub max_lut_bytes: u64,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Report progress here too, for another thread to show (e.g. a window's progress bar).
    pub progress_sink: Option<Arc<BakeProgress>>,
}

/// Progress of a running bake, readable from any thread while the bake runs.
#[derive(Debug, Default)]
pub struct BakeProgress {
    done: AtomicU64,
    total: AtomicU64,
}

impl BakeProgress {
    /// Fraction of the LUT's pairs computed so far, once the LUT has started.
    pub fn fraction(&self) -> Option<f32> {
        let total = self.total.load(Ordering::Relaxed);
        (total > 0).then(|| (self.done.load(Ordering::Relaxed) as f64 / total as f64) as f32)
    }

    pub(crate) fn start(&self, total: u64) {
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
    }

    pub(crate) fn add(&self, pairs: u64) {
        self.done.fetch_add(pairs, Ordering::Relaxed);
    }
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self {
            res: 25,
            lut: LutMode::Full,
            method: LutMethod::Exact,
            format: LutFormat::U16,
            max_lut_bytes: DEFAULT_MAX_LUT_BYTES,
            progress: false,
            progress_sink: None,
        }
    }
}
