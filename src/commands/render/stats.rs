//! `vnm render --stats FILE.json`: what a GPU frame cost and what it holds on the GPU — the
//! adapter, ms per pass, the bytes of every GPU resource and of the tau table.

use std::collections::BTreeMap;

use anyhow::Context;
use serde::Serialize;
use vnm_render::{FrameTimings, Light, RenderSettings, Renderer, Timing};

/// The JSON document.
#[derive(Serialize)]
struct RenderStats<'a> {
    adapter: Adapter<'a>,
    /// What the scene holds: the translucent objects first, then the opaque surfaces (the
    /// `object_id` AOV indexes this list).
    objects: Vec<ObjectStats>,
    /// The lights of the frame, in order.
    lights: Vec<LightStats>,
    method: String,
    lookup: String,
    size: [u32; 2],
    light_map: u32,
    /// How the passes were timed.
    timing: &'static str,
    /// Milliseconds per pass.
    ms: BTreeMap<&'static str, f64>,
    gpu_resources: Vec<Resource>,
    gpu_bytes: u64,
    tau_table_bytes: u64,
    /// A light bake: the latest tau-table rebuild, ms (wall clock; `null` for a full bake).
    tau_table_build_ms: Option<f64>,
    /// A see-through frame: the trace of the camera's paths through the media on the CPU, ms
    /// (wall clock, the first frame's; `null` without a see-through term).
    view_paths_ms: Option<f64>,
    /// A light bake: (row, s_in) pairs of the tau table.
    tau_table_pairs: Option<usize>,
    /// A light bake: the rebuild's pair search, ms (GPU: its passes and the counts' read-back;
    /// CPU: the light map's read-back and the search).
    tau_table_search_ms: Option<f64>,
    /// A light bake: the rebuild's tracing and quantization, ms.
    tau_table_trace_ms: Option<f64>,
    /// A light bake: pairs copied from their reverse pair in the table instead of traced.
    tau_table_mirrored_pairs: Option<usize>,
    /// A light bake: the rebuild's read-back of lengths and ids after a GPU search, ms.
    tau_table_readback_ms: Option<f64>,
    /// A light bake: whether the pairs were searched on the GPU.
    tau_table_gpu_search: Option<bool>,
    /// A light bake: whether the pairs were traced on the GPU.
    tau_table_gpu_trace: Option<bool>,
    /// Taps of the frame whose pair the light-space table lacked (ray-march instead).
    tau_fallbacks: u32,
}

/// One object of the scene.
#[derive(Serialize)]
struct ObjectStats {
    name: String,
    /// `translucent` (baked) or `opaque` (drawn and shaded, not baked).
    kind: &'static str,
    /// The translucent object's voxel grid, voxels along x, y, z.
    grid: Option<[u32; 3]>,
    /// The translucent object's voxel edge, scene units.
    voxel_size: Option<f64>,
    /// The translucent object's bake: its LUT, voxel labels and surface tables, MiB.
    bake_mib: Option<f64>,
    /// The translucent object's media, in painter's order.
    media: Vec<String>,
    triangles: usize,
    /// The translucent object's light-map side in the frame, texels (in a scene of several,
    /// sized to its window on screen).
    light_map: Option<u32>,
    /// The window of the image the translucent object's frame covered: x, y, width, height
    /// (the whole image for the first object and for a scene of one).
    window: Option<[u32; 4]>,
}

/// One light of the frame.
#[derive(Serialize)]
struct LightStats {
    /// `directional`, `point` or `spot`.
    #[serde(rename = "type")]
    kind: &'static str,
    /// A point or spot light's position, scene units.
    position: Option<[f32; 3]>,
    /// A directional light's unit direction towards it; a spot's axis (where it shines).
    direction: Option<[f32; 3]>,
    /// A spot's cone half-angles, degrees: [inner, outer].
    cone_deg: Option<[f32; 2]>,
    /// A point or spot light's range, scene units (`null`: none).
    range: Option<f32>,
    /// RGB irradiance (directional) or intensity (point, spot): colour times intensity.
    intensity: [f32; 3],
    /// Its light maps' side, texels.
    light_map: u32,
    /// Its light maps (irradiance, VNM, positions, exit maps, coverage), MiB: the lights of a
    /// frame take turns in the same textures.
    light_maps_mib: f64,
    /// The opaque surfaces' shadow map from it, MiB (a texel without opaque surfaces).
    shadow_map_mib: f64,
}

impl LightStats {
    fn of(
        (light, strength): (Light, [f32; 3]),
        settings: &RenderSettings,
        resources: &[vnm_render::GpuResource],
    ) -> Self {
        let mib = |prefix: &str| {
            crate::bake_stats::mib(
                resources
                    .iter()
                    .filter(|r| r.name.starts_with(prefix))
                    .map(|r| r.bytes)
                    .sum(),
            )
        };
        Self {
            kind: light.type_name(),
            position: light.position().map(|p| p.to_array()),
            direction: match light {
                Light::Directional(d) => Some(d.to_array()),
                _ => light.axis().map(|a| a.to_array()),
            },
            cone_deg: light.cone_deg(),
            range: light.range(),
            intensity: strength,
            light_map: settings.light_map,
            light_maps_mib: mib("target Light"),
            shadow_map_mib: mib("target Shadow"),
        }
    }
}

#[derive(Serialize)]
struct Adapter<'a> {
    name: &'a str,
    backend: String,
    device_type: String,
    driver: &'a str,
    driver_info: &'a str,
}

#[derive(Serialize)]
struct Resource {
    name: String,
    bytes: u64,
    tau_table: bool,
}

/// How `timing` measured.
pub(crate) fn timing_name(timing: Timing) -> &'static str {
    match timing {
        Timing::GpuTimestamps => "GPU timestamps",
        Timing::WallClock => "wall clock after device.poll",
        Timing::Off => "not timed",
    }
}

/// The stats of the frame `timings` measured, as pretty JSON.
pub(crate) fn stats_json(
    object_name: &str,
    adapter: &wgpu::AdapterInfo,
    settings: &RenderSettings,
    renderer: &Renderer,
    timings: &FrameTimings,
) -> anyhow::Result<String> {
    document(
        adapter,
        settings,
        (renderer, &[(object_name, renderer)]),
        &[renderer],
        timings,
    )
}

/// The stats of a frame of several translucent objects, or of none (opaque surfaces only,
/// [`vnm_render::ObjectsRenderer::opaque_only`]): `timings` summed over the frames, the GPU
/// resources every frame's, the tables' fields the first frame's.
pub(crate) fn objects_stats_json(
    adapter: &wgpu::AdapterInfo,
    settings: &RenderSettings,
    renderer: &vnm_render::ObjectsRenderer,
    timings: &FrameTimings,
) -> anyhow::Result<String> {
    let translucent: Vec<(&str, &Renderer)> = renderer
        .names()
        .enumerate()
        .filter_map(|(k, name)| Some((name, renderer.renderer(k)?)))
        .collect();
    let first = renderer
        .renderer(0)
        .context("internal error: a scene of no frame")?;
    let frames: Vec<&Renderer> = (0..renderer.len())
        .filter_map(|k| renderer.renderer(k))
        .collect();
    document(adapter, settings, (first, &translucent), &frames, timings)
}

/// The JSON of a frame of the `translucent` objects, each `(name, its renderer)`: `renderer`
/// the frame holding the opaque surfaces and the tables reported (the first object's), the
/// GPU resources those of every one of `frames`.
fn document(
    adapter: &wgpu::AdapterInfo,
    settings: &RenderSettings,
    (renderer, translucent): (&Renderer, &[(&str, &Renderer)]),
    frames: &[&Renderer],
    timings: &FrameTimings,
) -> anyhow::Result<String> {
    let resources: Vec<_> = frames.iter().flat_map(|r| r.gpu_resources()).collect();
    let opaque = renderer.opaque();
    let mut objects: Vec<ObjectStats> = translucent
        .iter()
        .map(|(name, r)| {
            let bake = r.bake();
            ObjectStats {
                name: (*name).to_owned(),
                kind: "translucent",
                grid: Some(bake.grid.dims),
                voxel_size: Some(bake.grid.voxel_size),
                bake_mib: Some(crate::bake_stats::mib(crate::bake_stats::bake_bytes(bake))),
                media: bake.media.iter().map(|m| m.name.clone()).collect(),
                triangles: bake.mesh.triangles.len(),
                light_map: r.last_frame().map(|(s, _)| s.light_map),
                window: r.last_frame().map(|(s, _)| {
                    let (x, y) = s.crop.map_or((0, 0), |c| (c.x, c.y));
                    [x, y, s.width, s.height]
                }),
            }
        })
        .collect();
    objects.extend(
        opaque
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| ObjectStats {
                name: name.clone(),
                kind: "opaque",
                grid: None,
                voxel_size: None,
                bake_mib: None,
                media: Vec::new(),
                triangles: opaque.triangle_counts[i],
                light_map: None,
                window: None,
            }),
    );
    let stats = RenderStats {
        objects,
        lights: settings
            .lights()
            .map(|(light, strength)| LightStats::of((light, strength), settings, &resources))
            .collect(),
        adapter: Adapter {
            name: &adapter.name,
            backend: format!("{:?}", adapter.backend),
            device_type: format!("{:?}", adapter.device_type),
            driver: &adapter.driver,
            driver_info: &adapter.driver_info,
        },
        method: settings.method.to_string(),
        lookup: if settings.lookup == vnm_render::Lookup::Cells && renderer.cells_refused() {
            format!("{} (its table too large: smooth)", settings.lookup)
        } else {
            settings.lookup.to_string()
        },
        size: [settings.width, settings.height],
        light_map: settings.light_map,
        timing: timing_name(timings.timing),
        ms: timings
            .passes
            .iter()
            .map(|(pass, t)| (*pass, t.as_secs_f64() * 1e3))
            .collect(),
        gpu_bytes: resources.iter().map(|r| r.bytes).sum(),
        tau_table_build_ms: timings.tau_table_build.map(|t| t.as_secs_f64() * 1e3),
        view_paths_ms: timings.view_paths_trace.map(|t| t.as_secs_f64() * 1e3),
        tau_table_pairs: renderer.tau_table().map(|t| t.pair_count()),
        tau_table_search_ms: renderer.tau_table().map(|t| ms(t.build.search)),
        tau_table_trace_ms: renderer.tau_table().map(|t| ms(t.build.trace)),
        tau_table_mirrored_pairs: renderer.tau_table().map(|t| t.build.mirrored_pairs),
        tau_table_readback_ms: renderer.tau_table().map(|t| ms(t.build.readback)),
        tau_table_gpu_search: renderer.tau_table().map(|t| t.build.gpu_search),
        tau_table_gpu_trace: renderer.tau_table().map(|t| t.build.gpu_trace),
        tau_fallbacks: renderer.tau_fallbacks()?,
        tau_table_bytes: resources
            .iter()
            .filter(|r| r.tau_table)
            .map(|r| r.bytes)
            .sum(),
        gpu_resources: resources
            .into_iter()
            .map(|r| Resource {
                name: r.name,
                bytes: r.bytes,
                tau_table: r.tau_table,
            })
            .collect(),
    };
    Ok(serde_json::to_string_pretty(&stats).context("encoding the stats")? + "\n")
}

fn ms(t: std::time::Duration) -> f64 {
    t.as_secs_f64() * 1e3
}
