//! The renderer: the bake on the GPU, the passes, the target pool and the pipeline cache.

mod casters;
mod cell_job;
mod frame;
mod lights;
mod output;
mod read_frame;
mod see_through;
pub(crate) mod table_job;
mod tables;
mod traced;
mod worker;

use std::sync::Arc;
use std::time::Duration;

use crate::error::{RenderError, Result};
use crate::graph::{self, GraphRun, Pass, PipelineCache, TargetPool, Timing};
use crate::model::choices::{Method, Processor, TableBuildMode};
use crate::model::display::DisplaySettings;
use crate::model::env_prefilter::PrefilteredEnv;
use crate::model::frame_data::FrameData;
use crate::model::gpu_data::{FrameUniforms, MediaUniforms, SceneUniforms};
use crate::model::params::{FrameParams, RenderSettings};
use crate::passes::display::{CompareImage, DisplayPass};
use crate::passes::environment::EnvPass;
use crate::passes::gather::GatherPass;
use crate::passes::ground::GroundPass;
use crate::passes::reflect::ReflectPass;
use crate::passes::surface::SurfacePass;
use crate::program::slots::{FrameSize, Slot};
use crate::scene_gpu::SceneGpu;

/// Wall-clock time of each pass of the latest frame (after `device.poll`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameTimings {
    /// `(pass name, time)` in execution order; empty when the frame was not timed.
    pub passes: Vec<(&'static str, Duration)>,
    /// How they were measured.
    pub timing: Timing,
    /// The light pass did not run: the light maps of an earlier frame were still valid (the
    /// light, the light-map size and the media's ior had not changed).
    pub light_reused: bool,
    /// A light bake's frame that rebuilt the light-space tau table: the wall-clock time of the
    /// rebuild (pair search, exact tracing, read-back, upload; the first also builds the pair
    /// tracers; [`crate::tables::tau_table::TableBuild`] splits it), also in `passes` as "tau table"
    /// when the frame was timed.
    pub tau_table_build: Option<Duration>,
    /// A [`crate::model::choices::Lookup::Cells`] frame that rebuilt the light cell table: the wall-clock time
    /// of the build and upload (the first also builds the exact tracer), also in `passes` as
    /// "light cells" when the frame was timed.
    pub cell_table_build: Option<Duration>,
    /// A see-through frame that traced the camera's paths anew (the camera, the size, the
    /// placement or an ior changed): the wall-clock time of the trace and upload, also in
    /// `passes` as "view paths" when the frame was timed.
    pub view_paths_trace: Option<Duration>,
    /// A `trace` frame: the wall-clock time of reading the maps back, tracing every tap on the
    /// CPU and uploading, also in `passes` as "traced taps" when the frame was timed.
    pub traced_taps: Option<Duration>,
}

/// Everything the light pass reads that can change between frames: the light camera and
/// the light, the irradiance, the light-map size and every medium's ior (Ft at the surface).
/// sigma_t, the camera, the kernel and the method are not among them.
#[derive(Clone, Debug, PartialEq)]
struct LightInputs {
    light_from_world: glam::Mat4,
    light: crate::model::light::Light,
    irradiance: glam::Vec3,
    light_map: u32,
    ior: Vec<f32>,
    /// The opaque surfaces' shadow map: its camera and side.
    shadow_from_world: glam::Mat4,
    shadow_map: u32,
}

impl LightInputs {
    fn of(params: &FrameParams, media: usize) -> Self {
        Self {
            light_from_world: params.frame.light_from_world,
            light: params.lamp,
            irradiance: params.frame.irradiance,
            light_map: params.frame.light_map_size.x,
            ior: params.media.medium[..media].iter().map(|m| m.ior).collect(),
            shadow_from_world: params.frame.shadow_from_world,
            shadow_map: params.frame.shadow_map_size,
        }
    }
}

/// A pass of the renderer's graph. A run of the graph is a list of them; the graph orders
/// them by what they read and write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FramePass {
    /// The opaque surfaces' shadow map (the light pass and the ground pass read it).
    Shadow,
    /// The irradiance map and the VNM from the light (a light bake's tau table is built from
    /// them; a frame whose light inputs are unchanged reuses them).
    Light,
    /// The light maps box-filtered for coverage-weighted taps (reused with the light maps while
    /// the block level holds).
    Coverage,
    /// The visible surface from the camera.
    Camera,
    /// The gather of every method (`vnm` through the LUT or the light-space tau table).
    Gather,
    /// The gather of `vnm` with the light cell table ([`crate::model::choices::Lookup::Cells`]).
    GatherCells,
    /// The surface reflection of the light.
    Reflect,
    /// The environment's reflection and the background.
    Environment,
    /// What the camera sees through the media that do not scatter fully.
    SeeThrough,
    /// The farthest surface from the light (the ground's shadow reads it).
    LightExit,
    /// The ground plane and the opaque surfaces, lit, with the object's coloured shadow.
    Ground,
    /// This object's caster map: its coloured shadow for the other objects of a scene.
    Caster,
    /// The other objects' coloured shadows on the light map's surface points.
    Tint,
    /// The latest frame, or a debug view, into a view outside the graph.
    Display,
}

/// Renders one bake; the CLI and the app both use it.
///
/// Owns the frame uniforms (group 0), the scene on the GPU (group 1, built once), the passes,
/// the target pool and the pipeline cache. Per frame only the uniforms and the transient
/// targets change.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    bake: Arc<vnm_bake::Bake>,
    scene: SceneGpu,
    frame_buffer: wgpu::Buffer,
    media_buffer: wgpu::Buffer,
    frame_group: wgpu::BindGroup,
    light: SurfacePass,
    camera: SurfacePass,
    gather: GatherPass,
    /// The gather of `vnm` frames with the light cell table.
    gather_cells: GatherPass,
    tap_coverage: crate::passes::coverage::TapCoveragePass,
    reflect: ReflectPass,
    environment: EnvPass,
    see_through: crate::passes::see_through::SeeThroughPass,
    /// The camera's paths through the media of the latest see-through frame, as traced and as
    /// uploaded, and how many traces this renderer has made.
    view_paths: see_through::ViewPathState,
    /// How many times opaque surfaces have been placed (see-through paths meet the latest).
    opaque_version: u64,
    /// The taps' tau of the latest `trace` frame, as uploaded (empty before one).
    traced_tau: Vec<[f32; 4]>,
    light_exit: SurfacePass,
    shadow: SurfacePass,
    caster: crate::passes::casters::CasterPass,
    tint: crate::passes::casters::TintPass,
    /// The side of the light tint in the pool (`None` before the first frame).
    tint_side: Option<u32>,
    ground: GroundPass,
    /// The opaque surfaces around the object ([`Renderer::set_opaque`]), as given (scene
    /// space) and as uploaded (placed, in the object's bake frame).
    opaque_surfaces: Vec<vnm_bake::OpaqueSurface>,
    opaque: crate::model::opaque::OpaqueGeometry,
    /// The object's offset and yaw and the opaque surfaces' offsets `opaque` was placed with.
    placement: Option<(
        glam::Vec3,
        crate::model::turn::Turn,
        Vec<crate::model::opaque::SurfacePlacement>,
    )>,
    /// The pool holds a shadow map for the current opaque surfaces (without any, the empty
    /// one-texel map is drawn once).
    shadow_map_ready: bool,
    display: DisplayPass,
    targets: TargetPool,
    pipelines: PipelineCache,
    last: Option<(RenderSettings, FrameParams)>,
    gpu_timestamps: bool,
    /// What the light maps in the pool were rendered from (`None`: none valid).
    light_inputs: Option<LightInputs>,
    /// The block level of the coverage map in the pool, made from the light maps in the pool
    /// (`None`: none valid).
    coverage_level: Option<u32>,
    /// Skip the light pass when its inputs have not changed (the default).
    reuse_light_maps: bool,
    /// [`Renderer::render_casters`] drew this frame's light and light-exit maps: the next
    /// [`Renderer::render`] reuses them even without [`Renderer::reuse_light_maps`].
    maps_of_this_frame: bool,
    /// What this object's caster map in the objects' array was drawn from, for a frame of one
    /// light (its light inputs, media, layer and the array): a frame that would draw the same
    /// with [`Renderer::reuse_light_maps`] on draws nothing.
    cast: Option<(LightInputs, MediaUniforms, u32, wgpu::Texture)>,
    /// What the light-exit maps in the pool were rendered from (`None`: none valid).
    exit_inputs: Option<LightInputs>,
    /// The environment's diffuse radiance straight up (the ground's ambient light).
    ambient: glam::Vec3,
    /// A light bake's light-space tau table (`None` for a full bake).
    light_table: Option<crate::renderer::table_job::TableState>,
    /// Margin of the table's rows beyond the kernel radius, voxels.
    table_margin_voxels: f32,
    /// When the table is built ([`Renderer::set_table_build`]).
    table_build: TableBuildMode,
    /// Where the table's pairs are searched ([`Renderer::set_table_search`]).
    table_search: Processor,
    /// Where the table's pairs are traced ([`Renderer::set_table_trace`]).
    table_trace: Processor,
    /// The light cell table of [`crate::model::choices::Lookup::Cells`] frames: the latest
    /// (bound) and what it was built from, its tracers, the build on a worker thread.
    cells: crate::renderer::cell_job::CellState,
    /// The cell table's cell side, voxels ([`crate::tables::cell_table::DEFAULT_CELL_VOXELS`]).
    cell_voxels: f32,
    /// `cells` frames whose table is refused as too large take the smooth lookup
    /// ([`Renderer::set_cell_fallback`]).
    cell_fallback: bool,
    /// The light whose cell table was refused (its frames take the smooth lookup).
    cells_refused: Option<crate::tables::cell_table::CellInputs>,
    /// The pair tracers both tables use, built by the first that needs them.
    tracers: table_job::SharedTracers,
    /// The cell tables of the latest frame's lights after the first, by their inputs; `None`
    /// where the table was refused as too large (that light takes the smooth lookup).
    extra_cells: Vec<(
        crate::tables::cell_table::CellInputs,
        Option<crate::scene_gpu::BoundCells>,
    )>,
    /// A light bake's tau tables of the latest frame's lights after the first, by light: each
    /// its state (carrying pairs over when the light moves) and its upload.
    extra_tables: Vec<(table_job::TableState, Option<crate::scene_gpu::BoundTable>)>,
}

impl Renderer {
    /// Uploads `bake` (mesh, LUT split across storage bindings, voxel-to-surface-id map, labels).
    /// The bake is shared, not copied: the app hands the same `Arc` to its reference jobs.
    pub fn new(
        device: wgpu::Device,
        queue: wgpu::Queue,
        bake: Arc<vnm_bake::Bake>,
    ) -> Result<Self> {
        let bake_is_light = bake.lut.mode() == vnm_bake::LutMode::Light;
        // One set of pair tracers for the tau table and the cell table. A light bake builds
        // them now: its first frame needs them, and the ray-march's fields take the meshes and
        // the open media's winding lattices from them instead of building their own.
        let tracers = table_job::SharedTracers::default();
        let scene = SceneGpu::new(&device, &queue, &bake, || {
            if bake_is_light {
                let t = table_job::shared_tracers(&tracers, &device, &bake)?;
                Ok(vnm_bake::MediumFields::from_pair_tracer(&bake, t.cpu()))
            } else {
                vnm_bake::MediumFields::from_bake(&bake)
                    .map_err(|e| RenderError::InvalidBake(e.to_string()))
            }
        })?;
        let uniform = |label: &str, size: usize| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let frame_buffer = uniform("vnm frame", std::mem::size_of::<FrameUniforms>());
        let media_buffer = uniform("vnm media", std::mem::size_of::<MediaUniforms>());
        let frame_decl = crate::program::bindings::frame_group();
        let frame_layout = frame_decl.create_layout(&device);
        let frame_group = frame_decl.create_group(
            &device,
            &frame_layout,
            vec![
                frame_buffer.as_entire_binding(),
                media_buffer.as_entire_binding(),
            ],
        );
        let raster_layouts = || [frame_layout.clone(), scene.layout().clone()];
        // On a CPU adapter (llvmpipe) the native search and tracer are faster than the emulated
        // compute passes (docs/DECISIONS.md, "pair search on the GPU", "tracer by adapter").
        let on_a_gpu = if device.adapter_info().device_type == wgpu::DeviceType::Cpu {
            Processor::Cpu
        } else {
            Processor::Gpu
        };
        Ok(Self {
            light: crate::passes::light::light_pass(&device, raster_layouts()),
            shadow: crate::passes::light::shadow_pass(raster_layouts()),
            opaque_surfaces: Vec::new(),
            opaque: crate::model::opaque::OpaqueGeometry::default(),
            placement: None,
            shadow_map_ready: false,
            camera: crate::passes::camera::camera_pass(raster_layouts()),
            gather: GatherPass::new(&device, &frame_layout, scene.layout(), false),
            gather_cells: GatherPass::new(&device, &frame_layout, scene.layout(), true),
            tap_coverage: crate::passes::coverage::TapCoveragePass::new(&device, &frame_layout),
            reflect: ReflectPass::new(&device, &frame_layout),
            environment: EnvPass::new(&device, &frame_layout),
            see_through: crate::passes::see_through::SeeThroughPass::new(&device, &frame_layout),
            view_paths: see_through::ViewPathState::default(),
            traced_tau: Vec::new(),
            opaque_version: 0,
            light_exit: crate::passes::light::light_exit_pass(raster_layouts()),
            ground: GroundPass::new(&device, &frame_layout, scene.layout()),
            caster: crate::passes::casters::CasterPass::new(&device, &frame_layout, scene.layout()),
            tint: crate::passes::casters::TintPass::new(&device, &frame_layout),
            tint_side: None,
            display: DisplayPass::new(&device, &queue)?,
            device,
            queue,
            bake,
            scene,
            frame_buffer,
            media_buffer,
            frame_group,
            targets: TargetPool::default(),
            pipelines: PipelineCache::default(),
            last: None,
            gpu_timestamps: false,
            light_inputs: None,
            coverage_level: None,
            reuse_light_maps: true,
            maps_of_this_frame: false,
            cast: None,
            exit_inputs: None,
            ambient: glam::Vec3::ZERO,
            light_table: (bake_is_light).then(|| table_job::TableState::new(tracers.clone())),
            table_margin_voxels: crate::tables::tau_table::DEFAULT_MARGIN_VOXELS,
            table_build: TableBuildMode::InFrame,
            table_search: on_a_gpu,
            table_trace: on_a_gpu,
            cells: cell_job::CellState::new(tracers.clone()),
            tracers,
            cell_voxels: crate::tables::cell_table::DEFAULT_CELL_VOXELS,
            cell_fallback: false,
            cells_refused: None,
            extra_cells: Vec::new(),
            extra_tables: Vec::new(),
        })
    }

    /// Whether a frame whose light inputs (light, light-map size, ior) equal the previous
    /// frame's reuses its light maps instead of re-running the light pass (on by default). Turn
    /// it off to time the light pass in every frame (the bench, `vnm render`).
    pub fn reuse_light_maps(&mut self, on: bool) {
        self.reuse_light_maps = on;
    }

    /// The environment the frames reflect and show (see [`RenderSettings::environment`]):
    /// replaces the previous one. Until one is set, frames that need one get the built-in studio
    /// ([`crate::model::env_map::EnvMap::studio`]).
    pub fn set_environment(&mut self, env: &PrefilteredEnv) {
        self.environment
            .set_environment(&self.device, &self.queue, env);
        if let Some(shared) = self.environment.shared() {
            self.see_through.set_environment(shared);
        }
        self.ambient = env.diffuse(glam::Vec3::Y);
    }

    /// A light bake's tau-table rows reach this many voxels past the kernel radius
    /// ([`crate::tables::tau_table::DEFAULT_MARGIN_VOXELS`] by default, what the lookups read): less
    /// makes a smaller table and more taps that fall back to the ray-march.
    pub fn set_tau_table_margin(&mut self, voxels: f32) {
        self.table_margin_voxels = voxels.max(0.0);
    }

    /// Where a light bake's tau table is searched: on the GPU, in the light map where it was
    /// rendered ([`crate::tables::gpu_search`]; the default on a GPU), or on the CPU from the
    /// light map read back ([`crate::tables::cpu_search::candidate_rows`], the twin; the default
    /// on a CPU adapter such as llvmpipe, where it is faster). Either gives the same table; the
    /// next table built uses the setting.
    pub fn set_table_search(&mut self, on: Processor) {
        self.table_search = on;
    }

    /// Where a light bake's table pairs are traced: on the GPU
    /// ([`crate::trace::gpu_tracer::GpuPairTracer`], where it supports the scene; the pairs it
    /// flags on the CPU; the default on a GPU) or all on the CPU (`vnm_bake::PairTracer` on
    /// rayon; the default on a CPU adapter such as llvmpipe, where it was 1.6 to 7 times as
    /// fast). The tables agree within two quantization steps per entry; the next table built
    /// uses the setting.
    pub fn set_table_trace(&mut self, on: Processor) {
        self.table_trace = on;
    }

    /// Times frames with GPU timestamp queries instead of the wall clock. Refused when the device
    /// lacks `TIMESTAMP_QUERY`; on llvmpipe the readings are wrong (use the wall clock there, as
    /// [`crate::gpu::device::headless_device`] arranges by enabling timestamps only on real GPUs).
    pub fn use_gpu_timestamps(&mut self, on: bool) -> Result<()> {
        if on
            && !self
                .device
                .features()
                .contains(wgpu::Features::TIMESTAMP_QUERY)
        {
            return Err(RenderError::InvalidSettings(
                "this device was created without TIMESTAMP_QUERY".into(),
            ));
        }
        self.gpu_timestamps = on;
        Ok(())
    }

    /// The bake being rendered.
    pub fn bake(&self) -> &Arc<vnm_bake::Bake> {
        &self.bake
    }

    /// The device.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// Number of storage bindings the LUT occupies.
    pub fn lut_bindings(&self) -> u32 {
        self.scene.uniforms().lut.chunk_count
    }

    /// What the shaders read as `scene` (grid and LUT packing on this device).
    pub fn scene_uniforms(&self) -> &SceneUniforms {
        self.scene.uniforms()
    }

    /// Every buffer and texture this renderer holds on the GPU: the bake (the tau table among
    /// them), the uniforms and the targets of the latest frame.
    pub fn gpu_resources(&self) -> Vec<crate::gpu::resources::GpuResource> {
        let mut all = self.scene.resources().to_vec();
        all.extend(self.scene.opaque_resources());
        all.push(crate::gpu::resources::GpuResource::buffer(
            "vnm frame",
            &self.frame_buffer,
        ));
        all.push(crate::gpu::resources::GpuResource::buffer(
            "vnm media",
            &self.media_buffer,
        ));
        all.extend(self.environment.resources());
        all.extend(self.see_through.resources());
        all.extend(self.scene.light_sums().resources());
        all.extend(self.scene.casters().resources());
        all.extend(self.targets.resources());
        all
    }

    /// The parameters `settings` gives (the uniforms the passes will read).
    pub fn params(&self, settings: &RenderSettings) -> Result<FrameParams> {
        FrameParams::new(&self.bake, settings)?.with_opaque(&self.opaque, settings)
    }

    /// The opaque surfaces around the object (a floor, a table, walls): drawn and shaded beside
    /// it, shadowing it and each other, and receiving its coloured shadow. Replaces any before;
    /// an empty list removes them. They are not baked: the object's bake is unchanged.
    pub fn set_opaque(&mut self, surfaces: &[vnm_bake::OpaqueSurface]) -> Result<()> {
        self.opaque_surfaces = surfaces.to_vec();
        self.placement = None;
        self.place_opaque((glam::Vec3::ZERO, crate::model::turn::NO_TURN), &[])
    }

    /// Uploads the opaque surfaces placed by `surfaces` into the frame of the translucent object
    /// moved by `object_offset` and turned by `object_turn` (what [`RenderSettings::object_offset`],
    /// [`RenderSettings::object_turn`], [`RenderSettings::opaque_offsets`] and
    /// [`RenderSettings::opaque_turns`] ask for), unless they are already placed so.
    pub(crate) fn place_opaque(
        &mut self,
        (object_offset, object_turn): (glam::Vec3, crate::model::turn::Turn),
        surfaces: &[crate::model::opaque::SurfacePlacement],
    ) -> Result<()> {
        let placement = (object_offset, object_turn, surfaces.to_vec());
        if self.placement.as_ref() == Some(&placement) {
            return Ok(());
        }
        let object = crate::model::opaque::ObjectPlacement::new(
            object_offset,
            object_turn,
            crate::model::view::bounding_sphere(&self.bake.mesh.positions).0,
        );
        let geometry = crate::model::opaque::OpaqueGeometry::placed(
            &self.opaque_surfaces,
            &self.bake.mesh.positions,
            surfaces,
            &object,
        )?;
        self.scene.set_opaque(&self.device, &self.queue, &geometry);
        self.opaque = geometry;
        self.opaque_version += 1;
        self.placement = Some(placement);
        self.shadow_map_ready = false;
        self.light_inputs = None;
        self.exit_inputs = None;
        Ok(())
    }

    /// The opaque surfaces around the object, as given to [`Renderer::set_opaque`].
    pub fn opaque_surfaces(&self) -> &[vnm_bake::OpaqueSurface] {
        &self.opaque_surfaces
    }

    /// The opaque surfaces around the object, as uploaded.
    pub fn opaque(&self) -> &crate::model::opaque::OpaqueGeometry {
        &self.opaque
    }
}
