//! What a sweep measures, as data: how it measured ([`MeasureConfig`]), one row per point
//! ([`Row`]) and per scene ([`SceneResult`]), the rows of `vnm bench lut` ([`LutRow`]) and the
//! methods' names in them. [`super::measure`] and [`super::lut_sweep`] make them;
//! [`super::report`] and [`super::charts`] write them out.

use vnm_bake::LutMode;
use vnm_render::cpu;

use super::metrics::ErrorStats;
use super::plan::Point;
use crate::bake_stats::BakeStats;

/// How to measure: the options of `vnm bench` of the same names.
#[derive(Clone, Debug, clap::Args)]
pub(crate) struct MeasureConfig {
    /// Side of the error images and of the CPU reference, pixels.
    #[arg(long, default_value_t = 160)]
    pub(crate) error_size: u32,
    /// Side of the timed frames, pixels.
    #[arg(long, default_value_t = 256)]
    pub(crate) timing_size: u32,
    /// Timed frames per point (7 with --quick); the median is reported.
    #[arg(long, default_value_t = 15, default_value_if("quick", "true", "7"))]
    pub(crate) frames: u32,
    /// Untimed warm-up frames per point (1 with --quick).
    #[arg(long, default_value_t = 3, default_value_if("quick", "true", "1"))]
    pub(crate) warmup: u32,
    /// Taps of the reference's dense kernel.
    #[arg(long, default_value_t = cpu::DEFAULT_REFERENCE_TAPS)]
    pub(crate) reference_taps: u32,
    /// Skip bakes whose LUT exceeds this many MiB (and report them as such).
    #[arg(long, default_value_t = 256)]
    pub(crate) max_lut_mib: u64,
    /// Gather with point taps (the paper's) instead of coverage-weighted taps (the default,
    /// `RenderSettings::tap_coverage`), for every point.
    #[arg(long)]
    pub(crate) point_taps: bool,
}

/// Median milliseconds per pass of the timed frames.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct PassMs {
    /// Light pass.
    pub(crate) light: f64,
    /// Camera (G-buffer) pass.
    pub(crate) camera: f64,
    /// Gather pass.
    pub(crate) gather: f64,
    /// Median of the per-frame sum of all passes.
    pub(crate) frame: f64,
}

/// One measured point.
#[derive(Clone, Debug)]
pub(crate) struct Row {
    /// The configuration.
    pub(crate) point: Point,
    /// Its bake.
    pub(crate) bake: BakeStats,
    /// Timings (`None` when the point could not be rendered).
    pub(crate) ms: Option<PassMs>,
    /// Error against the reference.
    pub(crate) error: Option<ErrorStats>,
    /// Why a measurement is missing, or empty.
    pub(crate) note: String,
}

/// Everything measured on one scene.
#[derive(Clone, Debug)]
pub(crate) struct SceneResult {
    /// File name of the scene.
    pub(crate) name: String,
    /// Baseline resolution.
    pub(crate) base_res: u32,
    /// Kernel radius (world units) shared by every point and the reference.
    pub(crate) radius: f32,
    /// Seconds the reference took.
    pub(crate) reference_s: f64,
    /// The reference's convergence estimate (its difference from a quarter of its taps).
    pub(crate) reference_convergence: Option<cpu::Convergence>,
    /// Pixels covered in the reference.
    pub(crate) reference_pixels: usize,
    /// Pixels in the object mask (covered in the reference and by the camera pass).
    pub(crate) mask_pixels: usize,
    /// One row per point.
    pub(crate) rows: Vec<Row>,
}

/// The method as the tables and progress messages name it: `vnm nearest` for the paper's
/// lookup, `vnm cells` for the light cell table, the method's name otherwise.
pub(crate) fn method_label(method: vnm_render::Method, lookup: vnm_render::Lookup) -> String {
    match (method, lookup) {
        (vnm_render::Method::Vnm, vnm_render::Lookup::Nearest) => "vnm nearest".into(),
        (vnm_render::Method::Vnm, vnm_render::Lookup::Cells) => "vnm cells".into(),
        (m, _) => m.to_string(),
    }
}

/// One measured (scene, resolution, mode).
#[derive(Clone, Debug)]
pub(crate) struct LutRow {
    pub(crate) scene: String,
    pub(crate) res: u32,
    pub(crate) mode: LutMode,
    pub(crate) surface_voxels: usize,
    pub(crate) bake_s: f64,
    pub(crate) file_mib: f64,
    pub(crate) gpu_mib: f64,
    pub(crate) table_mib: f64,
    pub(crate) table_ms: Option<f64>,
    pub(crate) gather_ms: Option<f64>,
    pub(crate) rel_rmse: Option<f64>,
    pub(crate) fallbacks: u32,
    pub(crate) note: String,
}

impl LutRow {
    /// A row with nothing measured but `note`.
    pub(crate) fn empty(scene: &str, res: u32, mode: LutMode, note: String) -> Self {
        Self {
            scene: scene.into(),
            res,
            mode,
            surface_voxels: 0,
            bake_s: 0.0,
            file_mib: 0.0,
            gpu_mib: 0.0,
            table_mib: 0.0,
            table_ms: None,
            gather_ms: None,
            rel_rmse: None,
            fallbacks: 0,
            note,
        }
    }
}
