//! The renderer: the bake on the GPU, the passes, the target pool and the pipeline cache.

use std::sync::Arc;
use std::time::Duration;

use crate::display_pass::{CompareImage, DisplayPass, DisplaySettings};
use crate::env_pass::EnvPass;
use crate::env_prefilter::PrefilteredEnv;
use crate::error::{RenderError, Result};
use crate::gather_pass::GatherPass;
use crate::gpu_data::{FrameUniforms, MediaUniforms, SceneUniforms};
use crate::graph::{self, FrameSize, GraphRun, Pass, PipelineCache, Slot, TargetPool, Timing};
use crate::ground_pass::GroundPass;
use crate::params::FrameParams;
pub use crate::params::{Lookup, Method, RenderSettings};
use crate::readback::FrameData;
use crate::reflect_pass::ReflectPass;
use crate::scene_gpu::SceneGpu;
use crate::surface_pass::SurfacePass;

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
    /// tracers; [`crate::light_table::TableBuild`] splits it), also in `passes` as "tau table"
    /// when the frame was timed.
    pub tau_table_build: Option<Duration>,
    /// A [`crate::Lookup::Cells`] frame that rebuilt the light cell table: the wall-clock time
    /// of the build and upload (the first also builds the exact tracer), also in `passes` as
    /// "light cells" when the frame was timed.
    pub cell_table_build: Option<Duration>,
}

/// Everything the light pass reads that can change between frames: the light camera and
/// direction, the irradiance, the light-map size and every medium's ior (Ft at the surface).
/// sigma_t, the camera, the kernel and the method are not among them.
#[derive(Clone, Debug, PartialEq)]
struct LightInputs {
    light_from_world: glam::Mat4,
    light_dir: glam::Vec3,
    irradiance: glam::Vec3,
    light_map: u32,
    ior: Vec<f32>,
}

impl LightInputs {
    fn of(params: &FrameParams, media: usize) -> Self {
        Self {
            light_from_world: params.frame.light_from_world,
            light_dir: params.frame.light_dir,
            irradiance: params.frame.irradiance,
            light_map: params.frame.light_map_size.x,
            ior: params.media.medium[..media].iter().map(|m| m.ior).collect(),
        }
    }
}

/// Which passes one run of the graph executes.
#[derive(Clone, Copy, Debug)]
enum GraphPasses {
    /// A new frame: camera and gather, the light pass unless its maps are reused, the reflect
    /// pass when the frame has surface reflection, the environment pass when it reflects or
    /// shows the environment.
    Frame {
        light: bool,
        /// The coverage pass, unless the light maps and the block level are those of the
        /// coverage map in the pool.
        coverage: bool,
        reflect: bool,
        environment: bool,
        light_exit: bool,
        ground: bool,
        /// The gather of `vnm` with the light cell table.
        cells: bool,
    },
    /// The light pass alone (a light bake's tau table is built from its maps).
    Light,
    /// The display pass over the latest frame.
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
    tap_coverage: crate::tap_coverage_pass::TapCoveragePass,
    reflect: ReflectPass,
    environment: EnvPass,
    light_exit: SurfacePass,
    ground: GroundPass,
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
    /// What the light-exit maps in the pool were rendered from (`None`: none valid).
    exit_inputs: Option<LightInputs>,
    /// The environment's diffuse radiance straight up (the ground's ambient light).
    ambient: glam::Vec3,
    /// A light bake's light-space tau table (`None` for a full bake).
    light_table: Option<crate::light_table::TableState>,
    /// Margin of the table's rows beyond the kernel radius, voxels.
    table_margin_voxels: f32,
    /// Build the table on a worker thread ([`Renderer::async_tau_table`]).
    async_tau_table: bool,
    /// Search the table's pairs on the GPU ([`Renderer::gpu_table_search`]).
    gpu_table_search: bool,
    /// Trace the table's pairs on the GPU ([`Renderer::gpu_table_trace`]).
    gpu_table_trace: bool,
    /// The light cell table of [`crate::Lookup::Cells`] frames and what it was built from.
    cells: Option<(
        crate::light_cells::CellInputs,
        crate::light_cells::CellTable,
    )>,
    /// The exact tracer the cell table is built with (made by the first build).
    cell_tracer: Option<vnm_bake::PairTracer>,
    /// The cell table's cell side, voxels ([`crate::light_cells::DEFAULT_CELL_VOXELS`]).
    cell_voxels: f32,
}

impl Renderer {
    /// Uploads `bake` (mesh, LUT split across storage bindings, voxel-to-surface-id map, labels).
    /// The bake is shared, not copied: the app hands the same `Arc` to its reference jobs.
    pub fn new(
        device: wgpu::Device,
        queue: wgpu::Queue,
        bake: Arc<vnm_bake::Bake>,
    ) -> Result<Self> {
        let scene = SceneGpu::new(&device, &queue, &bake)?;
        let bake_is_light = bake.lut.mode() == vnm_bake::LutMode::Light;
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
        let frame_decl = crate::bindings::frame_group();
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
        let on_a_gpu = device.adapter_info().device_type != wgpu::DeviceType::Cpu;
        Ok(Self {
            light: crate::light_pass::light_pass(raster_layouts()),
            camera: crate::camera_pass::camera_pass(raster_layouts()),
            gather: GatherPass::new(&device, &frame_layout, scene.layout(), false),
            gather_cells: GatherPass::new(&device, &frame_layout, scene.layout(), true),
            tap_coverage: crate::tap_coverage_pass::TapCoveragePass::new(&device, &frame_layout),
            reflect: ReflectPass::new(&device, &frame_layout),
            environment: EnvPass::new(&device, &frame_layout),
            light_exit: crate::light_pass::light_exit_pass(raster_layouts()),
            ground: GroundPass::new(&device, &frame_layout, scene.layout()),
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
            exit_inputs: None,
            ambient: glam::Vec3::ZERO,
            light_table: (bake_is_light).then(Default::default),
            table_margin_voxels: crate::light_table::DEFAULT_MARGIN_VOXELS,
            async_tau_table: false,
            gpu_table_search: on_a_gpu,
            gpu_table_trace: on_a_gpu,
            cells: None,
            cell_tracer: None,
            cell_voxels: crate::light_cells::DEFAULT_CELL_VOXELS,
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
    /// ([`crate::EnvMap::studio`]).
    pub fn set_environment(&mut self, env: &PrefilteredEnv) {
        self.environment
            .set_environment(&self.device, &self.queue, env);
        self.ambient = env.diffuse(glam::Vec3::Y);
    }

    /// A light bake's tau-table rows reach this many voxels past the kernel radius
    /// ([`crate::light_table::DEFAULT_MARGIN_VOXELS`] by default, what the lookups read): less
    /// makes a smaller table and more taps that fall back to the label ray-march.
    pub fn set_tau_table_margin(&mut self, voxels: f32) {
        self.table_margin_voxels = voxels.max(0.0);
    }

    /// Whether a light bake's tau table is searched on the GPU, in the light map where it was
    /// rendered ([`crate::table_search`]; the default on a GPU), or on the CPU from the light
    /// map read back ([`crate::light_table::candidate_rows`], the twin; the default on a CPU
    /// adapter such as llvmpipe, where it is faster). Either gives the same table; the next
    /// table built uses the setting.
    pub fn gpu_table_search(&mut self, on: bool) {
        self.gpu_table_search = on;
    }

    /// Whether a light bake's table pairs are traced on the GPU ([`crate::GpuPairTracer`], where
    /// it supports the scene; the pairs it flags on the CPU; the default on a GPU) or all on
    /// the CPU (`vnm_bake::PairTracer` on rayon; the default on a CPU adapter such as
    /// llvmpipe, where it was 1.6 to 7 times as fast). The tables agree within two quantization
    /// steps per entry; the next table built uses the setting.
    pub fn gpu_table_trace(&mut self, on: bool) {
        self.gpu_table_trace = on;
    }

    /// Times frames with GPU timestamp queries instead of the wall clock. Refused when the device
    /// lacks `TIMESTAMP_QUERY`; on llvmpipe the readings are wrong (use the wall clock there, as
    /// [`crate::headless_device`] arranges by enabling timestamps only on real GPUs).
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
    pub fn gpu_resources(&self) -> Vec<crate::GpuResource> {
        let mut all = self.scene.resources().to_vec();
        all.push(crate::GpuResource::buffer("vnm frame", &self.frame_buffer));
        all.push(crate::GpuResource::buffer("vnm media", &self.media_buffer));
        all.extend(self.environment.resources());
        all.extend(self.targets.resources());
        all
    }

    /// The parameters `settings` gives (the uniforms the passes will read).
    pub fn params(&self, settings: &RenderSettings) -> Result<FrameParams> {
        FrameParams::new(&self.bake, settings)
    }

    /// Renders a frame: light pass and coverage pass (unless their maps are reused), camera
    /// pass, gather, and the reflect pass when `settings.reflect`. Targets follow the settings' sizes.
    pub fn render(&mut self, settings: &RenderSettings) -> Result<FrameTimings> {
        let params = self.params(settings)?;
        let limit = self.device.limits().max_texture_dimension_2d;
        if settings.width.max(settings.height).max(settings.light_map) > limit {
            return Err(RenderError::InvalidSettings(format!(
                "a side of {} texels exceeds this device's limit of {limit}",
                settings.width.max(settings.height).max(settings.light_map)
            )));
        }
        self.queue
            .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&params.frame));
        self.queue
            .write_buffer(&self.media_buffer, 0, bytemuck::bytes_of(&params.media));
        let size = FrameSize::of(settings, &params);
        let timing = match (settings.timed, self.gpu_timestamps) {
            (false, _) => Timing::Off,
            (true, false) => Timing::WallClock,
            (true, true) => Timing::GpuTimestamps,
        };
        let inputs = LightInputs::of(&params, self.bake.media.len());
        let light_reused = self.reuse_light_maps && self.light_inputs.as_ref() == Some(&inputs);
        // Until this frame's light pass has run, the maps in the pool match nothing.
        if !light_reused {
            self.light_inputs = None;
        }
        let coverage_level = params.frame.coverage_level;
        let coverage = !light_reused || self.coverage_level != Some(coverage_level);
        if coverage {
            self.coverage_level = None;
        }
        let environment = settings.environment || settings.background;
        if environment {
            if !self.environment.has_environment() {
                let studio = PrefilteredEnv::new(&crate::EnvMap::studio());
                self.set_environment(&studio);
            }
            self.environment
                .prepare(&self.queue, settings, params.frame.clip_from_world);
        }
        let exit_reused = self.reuse_light_maps && self.exit_inputs.as_ref() == Some(&inputs);
        let light_exit = settings.ground && !exit_reused;
        if light_exit {
            self.exit_inputs = None;
        }
        if settings.ground {
            let (height, centre, radius) =
                crate::ground_pass::ground_plane(&self.bake.mesh.positions);
            let ambient = if environment {
                self.ambient * settings.env_intensity
            } else {
                glam::Vec3::ZERO
            };
            self.ground.prepare(
                &self.queue,
                &crate::gpu_data::GroundUniforms {
                    world_from_clip: params.frame.clip_from_world.inverse(),
                    albedo: glam::Vec3::from(crate::ground_pass::GROUND_ALBEDO),
                    height,
                    centre,
                    radius,
                    ambient,
                    shadow: 1,
                },
            );
        }
        let table_inputs = crate::light_table::TableInputs::of(&params, self.table_margin_voxels);
        let mut times = Vec::new();
        let mut tau_table_build = None;
        // Whether the light pass already ran this frame (a table is built from its maps).
        let mut light_ran = false;
        if settings.method == Method::Vnm && self.light_table.is_some() {
            if self.async_tau_table {
                tau_table_build = self.take_finished_table()?;
            }
            let state = self.light_table.as_ref().expect("checked above");
            let wanted = state.stale(&table_inputs)
                && state.building_for() != Some(&table_inputs)
                && !(self.async_tau_table && state.building());
            if wanted {
                if !light_reused {
                    times = self.run_graph(GraphPasses::Light, size, timing, None)?;
                    light_ran = true;
                }
                if self.async_tau_table {
                    self.start_table_job(&table_inputs)?;
                } else {
                    let build = self.rebuild_light_table(&table_inputs)?;
                    if timing != Timing::Off {
                        times.push(("tau table", build));
                    }
                    tau_table_build = Some(build);
                }
            }
        }
        let mut cell_table_build = None;
        if !self.scene.cells_bound() {
            // Never built, or unbound by a new light-space tau table that left it no room.
            self.cells = None;
        }
        let cells = settings.method == Method::Vnm && settings.lookup == crate::Lookup::Cells;
        if cells {
            let inputs = crate::light_cells::CellInputs::of(&params, self.cell_voxels);
            if self.cells.as_ref().map(|(i, _)| i) != Some(&inputs) {
                let build = self.rebuild_cells(inputs)?;
                if timing != Timing::Off {
                    times.push(("light cells", build));
                }
                cell_table_build = Some(build);
            }
        }
        let which = GraphPasses::Frame {
            light: !light_reused && !light_ran,
            coverage,
            reflect: settings.reflect,
            environment,
            light_exit,
            ground: settings.ground,
            cells,
        };
        times.extend(self.run_graph(which, size, timing, None)?);
        if settings.ground {
            self.exit_inputs = Some(inputs.clone());
        }
        self.light_inputs = Some(inputs);
        self.coverage_level = Some(coverage_level);
        self.last = Some((settings.clone(), params));
        Ok(FrameTimings {
            passes: times,
            timing,
            light_reused,
            tau_table_build,
            cell_table_build,
        })
    }

    /// Builds the light cell table of `inputs` (the exact tracer first, at the first build) and
    /// binds it. On failure no table is bound and the error is returned (the frame is not
    /// rendered).
    fn rebuild_cells(&mut self, inputs: crate::light_cells::CellInputs) -> Result<Duration> {
        let clock = std::time::Instant::now();
        self.cells = None;
        let built = self.build_cells(&inputs).and_then(|table| {
            self.scene.set_cell_table(&self.device, Some(&table))?;
            Ok(table)
        });
        match built {
            Ok(table) => {
                self.cells = Some((inputs, table));
                Ok(clock.elapsed())
            }
            Err(e) => {
                // The old table was for other inputs: unbind it.
                self.scene.set_cell_table(&self.device, None)?;
                Err(e)
            }
        }
    }

    /// The light cell table of `inputs` (the exact tracer is made at the first call).
    fn build_cells(
        &mut self,
        inputs: &crate::light_cells::CellInputs,
    ) -> Result<crate::light_cells::CellTable> {
        if self.cell_tracer.is_none() {
            let tracer = vnm_bake::PairTracer::new(&self.bake)
                .map_err(|e| RenderError::InvalidBake(e.to_string()))?;
            self.cell_tracer = Some(tracer);
        }
        let tracer = self.cell_tracer.as_ref().expect("made above");
        crate::light_cells::build_cells(
            &self.bake,
            tracer,
            inputs,
            crate::light_cells::MAX_TABLE_BYTES,
        )
    }

    /// The latest light cell table ([`crate::Lookup::Cells`]; `None` before the first such
    /// frame).
    pub fn cell_table(&self) -> Option<&crate::light_cells::CellTable> {
        self.cells.as_ref().map(|(_, t)| t)
    }

    /// Sets the cell table's cell side in voxels (default
    /// [`crate::light_cells::DEFAULT_CELL_VOXELS`]); the next cells frame rebuilds it.
    pub fn set_cell_voxels(&mut self, voxels: f32) {
        self.cell_voxels = voxels;
    }

    /// Builds a light bake's tau table from the light maps in the pool and uploads it.
    fn rebuild_light_table(
        &mut self,
        inputs: &crate::light_table::TableInputs,
    ) -> Result<Duration> {
        let clock = std::time::Instant::now();
        let (light_map, options) = self.table_source(false)?;
        let state = self.light_table.get_or_insert_with(Default::default);
        let table = state.rebuild(
            (&self.device, &self.queue),
            &self.bake,
            &light_map,
            inputs,
            options,
        )?;
        self.scene.set_tau_table(&self.device, table)?;
        Ok(clock.elapsed())
    }

    /// Starts building a light bake's tau table on a worker thread from the light maps in the
    /// pool ([`Self::async_tau_table`]).
    fn start_table_job(&mut self, inputs: &crate::light_table::TableInputs) -> Result<()> {
        // The job's own copy of the light map: later frames redraw it.
        let (light_map, options) = self.table_source(true)?;
        let state = self.light_table.get_or_insert_with(Default::default);
        state.start(
            (&self.device, &self.queue),
            &self.bake,
            light_map,
            inputs,
            options,
        )
    }

    /// What the next table is built from: the VNM light map (the texture, or a copy of it if
    /// `own_copy`, for the GPU search; its texels read back for the CPU search) and the build
    /// options of the renderer's settings.
    fn table_source(
        &self,
        own_copy: bool,
    ) -> Result<(
        crate::light_table::LightMap,
        crate::light_table::BuildOptions,
    )> {
        use crate::light_table::LightMap;
        let texture = &self.targets.get(Slot::LightVnm)?.texture;
        let light_map = match (self.gpu_table_search, own_copy) {
            (true, false) => LightMap::Texture(texture.clone()),
            (true, true) => LightMap::Texture(crate::gpu_util::copy_texture(
                &self.device,
                &self.queue,
                texture,
                "tau table light map",
            )),
            (false, _) => LightMap::Texels(crate::readback::read_u32(
                &self.device,
                &self.queue,
                &self.targets,
                Slot::LightVnm,
            )?),
        };
        let options = crate::light_table::BuildOptions {
            max_bytes: self.scene.max_lut_bytes(),
            gpu_trace: self.gpu_table_trace,
        };
        Ok((light_map, options))
    }

    /// Uploads the worker's table if it has finished; its build time (wall clock since it
    /// started) when it has.
    fn take_finished_table(&mut self) -> Result<Option<Duration>> {
        let Some(state) = self.light_table.as_mut() else {
            return Ok(None);
        };
        if !state.poll()? {
            return Ok(None);
        }
        self.upload_latest_table().map(Some)
    }

    /// Uploads the table a finished job left as the latest; its build time.
    fn upload_latest_table(&mut self) -> Result<Duration> {
        let table = self
            .light_table
            .as_ref()
            .and_then(|t| t.table())
            .expect("a finished job leaves its table");
        self.scene.set_tau_table(&self.device, table)?;
        Ok(table.build_time)
    }

    /// Builds a light bake's tau table on a worker thread instead of within [`Self::render`]
    /// (off by default; the viewer turns it on so that moving the light does not stop the UI).
    /// Meanwhile frames use the latest table: its entries stay exact (a row's lengths do not
    /// depend on the light) and taps it lacks take the label ray-march, counted in
    /// [`Self::tau_fallbacks`]. A frame installs a finished table (its
    /// [`FrameTimings::tau_table_build`] says so) and starts the next build when the light has
    /// moved on since. Turning it off waits for a running build.
    pub fn async_tau_table(&mut self, on: bool) -> Result<()> {
        if !on {
            self.wait_tau_table()?;
        }
        self.async_tau_table = on;
        Ok(())
    }

    /// Whether a worker thread is building the tau table ([`Self::async_tau_table`]).
    pub fn tau_table_building(&self) -> bool {
        self.light_table.as_ref().is_some_and(|t| t.building())
    }

    /// Waits for a tau table being built on a worker thread and uploads it; its build time, or
    /// `None` when none was being built.
    pub fn wait_tau_table(&mut self) -> Result<Option<Duration>> {
        let Some(state) = self.light_table.as_mut() else {
            return Ok(None);
        };
        if !state.wait()? {
            return Ok(None);
        }
        self.upload_latest_table().map(Some)
    }

    /// A light bake's latest light-space tau table (`None` for a full bake or before the first
    /// `vnm` frame).
    pub fn tau_table(&self) -> Option<&crate::light_table::TauTable> {
        self.light_table.as_ref().and_then(|t| t.table())
    }

    /// Whether the latest light-space tau table's pairs were traced on the GPU
    /// ([`crate::GpuPairTracer`]) rather than the CPU (false before the first `vnm` frame of a
    /// light bake).
    pub fn tau_table_on_gpu(&self) -> bool {
        self.tau_table().is_some_and(|t| t.build.gpu_trace)
    }

    /// Taps of the latest gather whose pair the light-space tau table lacked (each took the
    /// label ray-march's tau instead); 0 for a full bake.
    pub fn tau_fallbacks(&self) -> Result<u32> {
        let fallbacks = self.scene.fallbacks();
        let bytes =
            crate::gpu_util::read_back(&self.device, &self.queue, "tau fallbacks", 4, |e, out| {
                e.copy_buffer_to_buffer(fallbacks, 0, out, 0, 4);
            })?;
        Ok(u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]))
    }

    /// Draws the latest frame, or one of its debug views, into `target` (a [`crate::DISPLAY_FORMAT`]
    /// view of the frame's output size) through the graph's display pass. `compare` is used by
    /// [`crate::DisplayMode::Difference`]; without it that view shows plain radiance.
    pub fn display(
        &mut self,
        settings: &DisplaySettings,
        compare: Option<&CompareImage>,
        target: &wgpu::TextureView,
    ) -> Result<()> {
        let Some((frame, params)) = &self.last else {
            return Err(RenderError::Gpu("nothing has been rendered yet".into()));
        };
        let size = FrameSize::of(frame, params);
        let reflection = if frame.reflect {
            Some(self.targets.get(Slot::Reflect)?.view.clone())
        } else {
            None
        };
        let environment = if frame.environment || frame.background {
            Some(self.targets.get(Slot::Environment)?.view.clone())
        } else {
            None
        };
        let ground = if frame.ground {
            Some(self.targets.get(Slot::Ground)?.view.clone())
        } else {
            None
        };
        self.display.prepare(
            &self.queue,
            frame,
            settings,
            compare,
            reflection,
            (environment, ground),
        );
        self.run_graph(GraphPasses::Display, size, Timing::Off, Some(target))?;
        Ok(())
    }

    /// Executes `passes` (fields of `self`, so the pool and cache are borrowed apart from them).
    fn run_graph(
        &mut self,
        which: GraphPasses,
        size: FrameSize,
        timing: Timing,
        external: Option<&wgpu::TextureView>,
    ) -> Result<graph::PassTimes> {
        let run = GraphRun {
            device: &self.device,
            queue: &self.queue,
            scene: &self.scene,
            frame: &self.frame_group,
            external,
            size,
            timing,
        };
        let passes: Vec<&dyn Pass> = match which {
            GraphPasses::Frame {
                light,
                coverage,
                reflect,
                environment,
                light_exit,
                ground,
                cells,
            } => {
                // Listed in the order the graph runs independent passes: light first.
                let gather = if cells {
                    &self.gather_cells
                } else {
                    &self.gather
                };
                let mut passes: Vec<&dyn Pass> = vec![gather];
                if light {
                    passes.push(&self.light);
                }
                if coverage {
                    passes.push(&self.tap_coverage);
                }
                passes.push(&self.camera);
                if reflect {
                    passes.push(&self.reflect);
                }
                if environment {
                    passes.push(&self.environment);
                }
                if light_exit {
                    passes.push(&self.light_exit);
                }
                if ground {
                    passes.push(&self.ground);
                }
                passes
            }
            GraphPasses::Light => vec![&self.light],
            GraphPasses::Display => vec![&self.display],
        };
        graph::execute(&run, &mut self.targets, &mut self.pipelines, &passes)
    }

    /// The linear HDR radiance of the latest frame's transmission term, the gather's output
    /// (Rgba32Float; alpha = coverage); the reflection is kept apart.
    pub fn radiance_texture(&self) -> Result<&wgpu::Texture> {
        Ok(&self.targets.get(Slot::Radiance)?.texture)
    }

    /// The VNM light map of the latest frame (R32Uint: the surface id seen by each light-map
    /// texel, [`crate::SENTINEL`] where none).
    pub fn light_vnm_texture(&self) -> Result<&wgpu::Texture> {
        Ok(&self.targets.get(Slot::LightVnm)?.texture)
    }

    /// The kernel's mean tau of the latest frame (Rgba16Float: rgb tau, alpha 1 where a tap hit).
    pub fn tau_texture(&self) -> Result<&wgpu::Texture> {
        Ok(&self.targets.get(Slot::Tau)?.texture)
    }

    /// The settings and parameters of the latest frame.
    pub fn last_frame(&self) -> Option<&(RenderSettings, FrameParams)> {
        self.last.as_ref()
    }

    /// Reads every target of the latest frame back to the CPU.
    pub fn read_frame(&self) -> Result<FrameData> {
        let Some((settings, params)) = &self.last else {
            return Err(RenderError::Gpu("nothing has been rendered yet".into()));
        };
        crate::readback::read_frame(&self.device, &self.queue, &self.targets, settings, params)
    }
}
