//! The renderer's per-light tables: a light bake's tau table (built here or on a worker) and
//! the light cell table.

use super::*;

impl Renderer {
    /// Builds the light cell table of `inputs` (its tracers first, at the first build) and
    /// binds it. On failure no table is bound and the error is returned (the frame is not
    /// rendered).
    pub(super) fn rebuild_cells(
        &mut self,
        inputs: crate::tables::cell_table::CellInputs,
    ) -> Result<Duration> {
        let clock = std::time::Instant::now();
        let trace = self.table_trace;
        let built = self
            .cells
            .build((&self.device, &self.queue), &self.bake, &inputs, trace)
            .map(|table| Some((table.pack(), Duration::ZERO)));
        self.bind_cells(built)?;
        Ok(clock.elapsed())
    }

    /// Starts building the light cell table of `inputs` on a worker thread
    /// ([`Self::set_table_build`]); frames use the smooth lookup until it is bound.
    pub(super) fn start_cell_job(
        &mut self,
        inputs: &crate::tables::cell_table::CellInputs,
    ) -> Result<()> {
        let trace = self.table_trace;
        self.cells
            .start((&self.device, &self.queue), &self.bake, inputs, trace)
    }

    /// Binds the worker's cell table if it has finished; its build time (wall clock since it
    /// started) when it has. A failed build unbinds the old table and is returned.
    pub(super) fn take_finished_cells(&mut self) -> Result<Option<Duration>> {
        let taken = self
            .cells
            .poll()
            .map(|t| t.map(|t| (t.pack(), t.build_time)));
        self.bind_cells(taken)
    }

    /// Binds a cell table just built (packed, with its build time), if any; a failed build
    /// unbinds the old table (it was for other inputs) and is returned.
    fn bind_cells(
        &mut self,
        built: Result<Option<(crate::scene_gpu::PackedCells, Duration)>>,
    ) -> Result<Option<Duration>> {
        let bound = built.and_then(|built| match built {
            Some((packed, time)) => {
                self.scene.set_cell_table(&self.device, Some(&packed))?;
                Ok(Some(time))
            }
            None => Ok(None),
        });
        if bound.is_err() {
            self.cells.forget();
            self.scene.set_cell_table(&self.device, None)?;
        }
        bound
    }

    /// With `on`, a `cells` frame whose light cell table would be too large (the table's
    /// [`RenderError::TooLarge`], whose remedies name the smooth lookup) takes the smooth lookup
    /// instead of failing, with a warning; [`Self::cells_refused`] says so. Off by default: the
    /// CLI turns it on where the lookup is its default, the viewer always.
    pub fn set_cell_fallback(&mut self, on: bool) {
        self.cell_fallback = on;
    }

    /// Whether the latest `cells` frame took the smooth lookup because its cell table was
    /// refused as too large ([`Self::set_cell_fallback`]).
    pub fn cells_refused(&self) -> bool {
        self.cells_refused.is_some()
    }

    /// Whether a table built on a worker thread ([`Self::set_table_build`]) is ready for the
    /// next frame to install: a frame rendered now would differ from the one before.
    pub fn table_job_finished(&self) -> bool {
        self.cells.finished() || self.light_table.as_ref().is_some_and(|t| t.finished())
    }

    /// Whether a worker thread is building the light cell table ([`Self::set_table_build`]).
    pub fn cell_table_building(&self) -> bool {
        self.cells.building()
    }

    /// Waits for a light cell table being built on a worker thread and binds it; its build
    /// time, or `None` when none was being built.
    pub fn wait_cell_table(&mut self) -> Result<Option<Duration>> {
        let taken = self
            .cells
            .wait()
            .map(|t| t.map(|t| (t.pack(), t.build_time)));
        self.bind_cells(taken)
    }

    /// The latest light cell table ([`crate::model::choices::Lookup::Cells`]; `None` before the first such
    /// frame).
    pub fn cell_table(&self) -> Option<&crate::tables::cell_table::CellTable> {
        self.cells.table().map(|(_, t)| t)
    }

    /// Sets the cell table's cell side in voxels (default
    /// [`crate::tables::cell_table::DEFAULT_CELL_VOXELS`]); the next cells frame rebuilds it.
    pub fn set_cell_voxels(&mut self, voxels: f32) {
        self.cell_voxels = voxels;
    }

    /// Builds a light bake's tau table from the light maps in the pool and uploads it.
    pub(super) fn rebuild_light_table(
        &mut self,
        inputs: &crate::tables::tau_table::TableInputs,
    ) -> Result<Duration> {
        let clock = std::time::Instant::now();
        let (light_map, options) = self.table_source(false)?;
        let tracers = self.tracers.clone();
        let state = self
            .light_table
            .get_or_insert_with(|| table_job::TableState::new(tracers));
        let table = state.rebuild(
            (&self.device, &self.queue),
            &self.bake,
            &light_map,
            inputs,
            options,
        )?;
        self.scene.set_tau_table(&self.device, &table.pack())?;
        Ok(clock.elapsed())
    }

    /// Starts building a light bake's tau table on a worker thread from the light maps in the
    /// pool ([`Self::set_table_build`]).
    pub(super) fn start_table_job(
        &mut self,
        inputs: &crate::tables::tau_table::TableInputs,
    ) -> Result<()> {
        // The job's own copy of the light map: later frames redraw it.
        let (light_map, options) = self.table_source(true)?;
        let tracers = self.tracers.clone();
        let state = self
            .light_table
            .get_or_insert_with(|| table_job::TableState::new(tracers));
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
    pub(super) fn table_source(
        &self,
        own_copy: bool,
    ) -> Result<(
        crate::tables::build::LightMap,
        crate::tables::build::BuildOptions,
    )> {
        use crate::tables::build::LightMap;
        let texture = &self.targets.get(Slot::LightVnm)?.texture;
        let light_map = match (self.table_search, own_copy) {
            (Processor::Gpu, false) => LightMap::Texture(texture.clone()),
            (Processor::Gpu, true) => LightMap::Texture(crate::gpu::util::copy_texture(
                &self.device,
                &self.queue,
                texture,
                "tau table light map",
            )),
            (Processor::Cpu, _) => LightMap::Texels(read_frame::read_u32(
                &self.device,
                &self.queue,
                &self.targets,
                Slot::LightVnm,
            )?),
        };
        let options = crate::tables::build::BuildOptions {
            max_bytes: self.scene.max_lut_bytes(),
            trace: self.table_trace,
        };
        Ok((light_map, options))
    }

    /// Uploads the worker's table if it has finished; its build time (wall clock since it
    /// started) when it has.
    pub(super) fn take_finished_table(&mut self) -> Result<Option<Duration>> {
        let Some(state) = self.light_table.as_mut() else {
            return Ok(None);
        };
        if !state.poll()? {
            return Ok(None);
        }
        self.upload_latest_table().map(Some)
    }

    /// Uploads the table a finished job left as the latest; its build time.
    pub(super) fn upload_latest_table(&mut self) -> Result<Duration> {
        let table = self
            .light_table
            .as_ref()
            .and_then(|t| t.table())
            .expect("a finished job leaves its table");
        self.scene.set_tau_table(&self.device, &table.pack())?;
        Ok(table.build_time)
    }

    /// Builds a light bake's tau table and the light cell table on worker threads instead of
    /// within [`Self::render`] (off by default; the viewer turns it on so that moving the light
    /// does not stop the UI). Until a cell table for the frame's light is in, `cells` frames
    /// take the smooth lookup; a light bake's cell table starts once its tau table is in (the
    /// two would share the cores).
    /// Meanwhile frames use the latest table: its entries stay exact (a row's lengths do not
    /// depend on the light) and taps it lacks take the ray-march, counted in
    /// [`Self::tau_fallbacks`]. A frame installs a finished table (its
    /// [`FrameTimings::tau_table_build`] says so) and starts the next build when the light has
    /// moved on since. Turning it off waits for a running build.
    pub fn set_table_build(&mut self, mode: TableBuildMode) -> Result<()> {
        if mode == TableBuildMode::InFrame {
            self.wait_tau_table()?;
            self.wait_cell_table()?;
        }
        self.table_build = mode;
        Ok(())
    }

    /// Whether a worker thread is building the tau table ([`Self::set_table_build`]).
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
    pub fn tau_table(&self) -> Option<&crate::tables::tau_table::TauTable> {
        self.light_table.as_ref().and_then(|t| t.table())
    }

    /// Whether the latest light-space tau table's pairs were traced on the GPU
    /// ([`crate::trace::gpu_tracer::GpuPairTracer`]) rather than the CPU (false before the first `vnm` frame of a
    /// light bake).
    pub fn tau_table_on_gpu(&self) -> bool {
        self.tau_table().is_some_and(|t| t.build.gpu_trace)
    }

    /// Taps of the latest gather whose pair the light-space tau table lacked (each took the
    /// ray-march's tau instead); 0 for a full bake.
    pub fn tau_fallbacks(&self) -> Result<u32> {
        let fallbacks = self.scene.fallbacks();
        let bytes = crate::gpu::util::read_back(
            &self.device,
            &self.queue,
            "tau fallbacks",
            4,
            |e, out| {
                e.copy_buffer_to_buffer(fallbacks, 0, out, 0, 4);
            },
        )?;
        Ok(u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]))
    }
}
