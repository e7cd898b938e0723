//! The arguments of `vnm render` and their value parsers.

use std::path::PathBuf;

use vnm_render::model::tonemap::ToneMap;
use vnm_render::{cpu, DisplaySettings, Lookup, Method};

use crate::args::{parse_size, AzEl};
use crate::method::{lookup_parser, render_method_parser, RenderMethod};

/// Render one frame headless.
#[derive(clap::Args, Debug)]
pub(crate) struct RenderArgs {
    /// Scene (.glb, .gltf, .obj, .toml) or bake (.vnm); the bundled cube_cavity when omitted.
    pub(crate) scene: Option<PathBuf>,
    /// Gather method.
    #[arg(long, value_parser = render_method_parser(), default_value_t = RenderMethod::Gpu(Method::Vnm))]
    pub(crate) method: RenderMethod,
    /// `vnm`'s LUT lookup: `cells` (the default: the light cell table, exact entry and exit
    /// points on a quarter-voxel grid in light space, the smooth lookup where it places nothing;
    /// the smooth lookup with a warning where the table would be too large), `smooth` (the rows
    /// of the surface voxels around each point, blended) or `nearest` (the paper's: the point's
    /// own voxel).
    #[arg(long, value_parser = lookup_parser())]
    pub(crate) lookup: Option<Lookup>,
    /// Image size WxH, pixels.
    #[arg(long, default_value = "512x512", value_parser = parse_image_size)]
    pub(crate) size: (u32, u32),
    /// A directional light from AZ,EL in degrees (azimuth from +z towards +x, elevation above
    /// xz), irradiance pi. Any of --light, --point-light and --spot-light replaces the scene
    /// file's lights; with none of them the scene's lights are used, else the renderer's
    /// default directional light (200,30).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) light: Option<AzEl>,
    /// A point light at X,Y,Z (scene units) of intensity I (irradiance I/d² at distance d),
    /// optionally coloured R,G,B; repeatable (at most 8 lights in all).
    #[arg(long, value_name = "X,Y,Z,I[,R,G,B]", allow_hyphen_values = true)]
    pub(crate) point_light: Vec<String>,
    /// A spot light at X,Y,Z shining along DX,DY,DZ with intensity I, no light past OUTER_DEG
    /// from its axis (at most 90) and all of it within INNER_DEG (default 0); repeatable.
    #[arg(
        long,
        value_name = "X,Y,Z,DX,DY,DZ,I,OUTER_DEG[,INNER_DEG]",
        allow_hyphen_values = true
    )]
    pub(crate) spot_light: Vec<String>,
    /// Camera direction AZ,EL in degrees, looking at the scene centre; the renderer's default
    /// camera when omitted (30,20).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "scene_camera")]
    pub(crate) camera: Option<AzEl>,
    /// Look through the scene file's camera NAME (a glTF perspective camera; `vnm inspect
    /// SCENE` lists them) instead of the camera around the object.
    #[arg(long, value_name = "NAME")]
    pub(crate) scene_camera: Option<String>,
    /// Extinction of a medium per scene unit: NAME=R,G,B (or NAME=S); repeatable.
    #[arg(long = "sigma-t", value_name = "NAME=R,G,B")]
    pub(crate) sigma_t: Vec<String>,
    /// Surface roughness of a medium's reflection, 0..=1: NAME=R; repeatable.
    #[arg(long, value_name = "NAME=R")]
    pub(crate) roughness: Vec<String>,
    /// How light leaves a medium, 0..=1: NAME=S, 1 diffuse translucency (the VNM term), 0 seen
    /// through (clear glass, refracted at every interface), between a mix; repeatable.
    #[arg(long, value_name = "NAME=S")]
    pub(crate) scatter: Vec<String>,
    /// Move an object without a re-bake: NAME=X,Y,Z in scene units, NAME the scene file's stem
    /// for the translucent object or an opaque surface's name (`vnm inspect SCENE` lists them);
    /// repeatable.
    #[arg(long, value_name = "NAME=X,Y,Z", allow_hyphen_values = true)]
    pub(crate) translate: Vec<String>,
    /// Turn an object about its centre without a re-bake: DEG about the vertical (positive
    /// turns +z towards +x), or X,Y,Z degrees about x, then y, then z (as a scene TOML's
    /// `rotate`); DEG or X,Y,Z alone turns the translucent object, NAME=... the object NAME (as
    /// for --translate); the camera and the light stay put. Repeatable.
    #[arg(long, value_name = "[NAME=]DEG|X,Y,Z", allow_hyphen_values = true)]
    pub(crate) turn: Vec<String>,
    /// Voxels along the longest axis when baking a scene.
    #[arg(long, default_value_t = vnm_bake::BakeOptions::default().res)]
    pub(crate) res: u32,
    /// Gather taps (1..=64).
    #[arg(long, default_value_t = vnm_render::DEFAULT_TAPS)]
    pub(crate) taps: u32,
    /// Kernel radius in world units (default: one voxel of the bake).
    #[arg(long)]
    pub(crate) radius: Option<f32>,
    /// Light-map side, texels.
    #[arg(long, default_value_t = vnm_render::DEFAULT_LIGHT_MAP)]
    pub(crate) light_map: u32,
    /// Point taps (the paper's gather): each tap counts its whole kernel cell as on the object
    /// or off it. By default each tap is weighted by the share of its cell on the object, from
    /// the light maps box-filtered per frame (closer to the reference on outlines).
    #[arg(long)]
    pub(crate) point_taps: bool,
    /// `--method raymarch`: N > 0 equal steps along each path, the media's distance fields
    /// sampled at each midpoint; 0 (the default) a DDA over the voxels, exact in the voxels no
    /// surface crosses, the fields sampled 8 times in the others (1..=4096, or 0).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub(crate) raymarch_steps: u32,
    /// Taps of the dense kernel of `--method reference` (with `--taps 1` the reference uses the
    /// centre tap alone: a one-tap kernel is a delta, its own converged limit).
    #[arg(long, default_value_t = cpu::DEFAULT_REFERENCE_TAPS)]
    pub(crate) reference_taps: u32,
    /// Exposure applied before the tone map of the PNG.
    #[arg(long, default_value_t = DisplaySettings::default().exposure)]
    pub(crate) exposure: f32,
    /// Tone-mapping curve of the PNG: `neutral` (Khronos PBR Neutral) or `clip` (exposure, then
    /// clamp to [0, 1], as before the curve existed). The EXRs stay linear.
    #[arg(long, default_value_t = ToneMap::default(), value_parser = parse_tone_map)]
    pub(crate) tone_map: ToneMap,
    /// Leave out the surface reflection of the light and of the environment: the radiance is
    /// the transmission term alone (with --no-background, the image of vnm before reflection
    /// existed).
    #[arg(long)]
    pub(crate) no_reflect: bool,
    /// Leave out the see-through term: every medium shows the VNM term alone, whatever its
    /// scatter (the image of vnm before the see-through term existed).
    #[arg(long)]
    pub(crate) no_see_through: bool,
    /// Equirectangular environment (.hdr or .exr) the surface reflects and the background
    /// shows; the built-in procedural studio when omitted.
    #[arg(long, value_name = "FILE")]
    pub(crate) env: Option<PathBuf>,
    /// Rotation of the environment about the vertical axis, degrees.
    #[arg(
        long,
        default_value_t = 0.0,
        allow_hyphen_values = true,
        value_name = "DEG"
    )]
    pub(crate) env_rotation: f32,
    /// Show the flat background instead of the environment behind the object.
    #[arg(long)]
    pub(crate) no_background: bool,
    /// Add a ground plane under the object receiving its coloured shadow (GPU methods; off by
    /// default, so the image of earlier versions stays the default).
    #[arg(long, overrides_with = "no_ground")]
    pub(crate) ground: bool,
    /// No ground plane (the default).
    #[arg(long, overrides_with = "ground")]
    pub(crate) no_ground: bool,
    /// Output PNG (tone-mapped sRGB).
    #[arg(short, long)]
    pub(crate) output: PathBuf,
    /// Also write the linear HDR radiance as OpenEXR (RGBA f32, alpha = coverage).
    #[arg(long)]
    pub(crate) exr: Option<PathBuf>,
    /// Render N x N samples per pixel and average them (a box filter against aliased edges and
    /// highlights), 1..=4; for the PNG, the EXR and --compare, not with --aov.
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub(crate) supersample: u32,
    /// Compare with a reference image (an RGBA OpenEXR of the same size, e.g. from `vnm render
    /// --method reference --exr REF.exr`): prints the relative RMSE over the pixels both cover.
    #[arg(long, value_name = "REF.exr")]
    pub(crate) compare: Option<PathBuf>,
    /// With --compare: also write a heat map of the per-pixel error (PNG).
    #[arg(long, requires = "compare", value_name = "FILE.png")]
    pub(crate) error_map: Option<PathBuf>,
    /// The relative error at the top of the --error-map scale (0.1 = 10 % of the reference's RMS).
    #[arg(long, default_value_t = 0.1)]
    pub(crate) error_scale: f64,
    /// Also write what the GPU frame cost and holds as JSON: adapter, ms per pass, bytes of
    /// every GPU resource, `gpu_bytes` and `tau_table_bytes` (GPU methods only).
    #[arg(long, value_name = "FILE.json")]
    pub(crate) stats: Option<PathBuf>,
    /// A light bake: where the tau table's pairs are searched: `gpu` (a compute pass over the
    /// light map), `cpu` (the light map read back; the twin) or `auto` (the GPU unless the
    /// adapter is a CPU such as llvmpipe, where the CPU is faster). The table is the same.
    #[arg(long, default_value = "auto", value_parser = ["auto", "gpu", "cpu"])]
    pub(crate) table_search: String,
    /// A light bake: where the tau table's pairs are traced: `gpu` (the WGSL tracer where it
    /// supports the scene, the pairs it flags on the CPU), `cpu` (the exact tracer on every
    /// core) or `auto` (the GPU unless the adapter is a CPU, where the CPU was 1.6 to 7 times
    /// as fast). Entries agree within two quantization steps.
    #[arg(long, default_value = "auto", value_parser = ["auto", "gpu", "cpu"])]
    pub(crate) table_trace: String,
    /// Also write per-pixel AOVs as one multi-channel f32 OpenEXR: R G B, P.X P.Y P.Z,
    /// N.X N.Y N.Z, mask, surface_id, tau.R tau.G tau.B (centre tap), T.R T.G T.B (kernel),
    /// reflect.R reflect.G reflect.B, transmit.R transmit.G transmit.B (docs/AOV.md).
    #[arg(long)]
    pub(crate) aov: Option<PathBuf>,
}

fn parse_tone_map(s: &str) -> Result<ToneMap, String> {
    s.parse()
        .map_err(|e: vnm_render::UnknownName| e.to_string())
}

fn parse_image_size(s: &str) -> Result<(u32, u32), String> {
    let sides = 1..=vnm_render::MAX_SIZE;
    parse_size("--size ", s, sides.clone(), sides)
}
