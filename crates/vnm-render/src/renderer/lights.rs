//! The lights of a frame after the first: each renders its own shadow map, light maps,
//! coverage, gather, reflection, light-exit maps and ground, adding its term to the sums of
//! the lights before it (`frame.light_index`, [`crate::gpu::light_sums`]). The camera
//! G-buffer and the environment are the first light's pass's, shared. A `cells` frame gives
//! each its own light cell table, built in the frame that first needs it and kept while the
//! light stays; it is swapped in for that light's gather.

use super::*;

/// The targets summed over lights, in the light sums' order.
const SUMMED: [Slot; 3] = [Slot::Radiance, Slot::Reflect, Slot::Ground];

impl Renderer {
    /// Renders `settings`' lights after the first into the frame the first one's passes left
    /// in the targets, their pass times added to `times` under the same names. Afterwards the
    /// light maps in the pool are the last light's: the next frame renders the first's again.
    /// A light that fails leaves its tables and the first light's as they were.
    pub(super) fn render_extra_lights(
        &mut self,
        settings: &RenderSettings,
        size: FrameSize,
        timing: Timing,
        times: &mut graph::PassTimes,
    ) -> Result<()> {
        let count = settings.lights().count();
        if count == 1 {
            return Ok(());
        }
        // From the first pass on, the light maps in the pool are not the first light's (even
        // where a later light fails): the next frame draws them again.
        self.light_inputs = None;
        self.exit_inputs = None;
        self.coverage_level = None;
        self.scene
            .light_sums_mut()
            .fit(&self.device, (size.width, size.height));
        let ground = settings.ground || !self.opaque.is_empty();
        // A light bake: each light its own tau table (and the smooth lookup past the first).
        let light_bake =
            settings.method == Method::Vnm && self.bake.lut.mode() == vnm_bake::LutMode::Light;
        let cells = settings.method == Method::Vnm
            && settings.lookup == crate::model::choices::Lookup::Cells
            && !light_bake
            && !self.bake.is_empty();
        let mut used = Vec::new();
        for k in 1..count {
            let Some(lit) = settings.lit_by(k) else {
                break;
            };
            let mut params = self.params(&lit)?;
            let table = if cells {
                let inputs = crate::tables::cell_table::CellInputs::of(&params, self.cell_voxels);
                let table = self.extra_cell_table(&inputs, timing, times)?;
                used.push(inputs);
                table
            } else {
                None
            };
            if table.is_none() && lit.lookup == crate::model::choices::Lookup::Cells {
                // Refused as too large, or a light bake's: the smooth lookup.
                params.frame.lookup = crate::model::choices::Lookup::Smooth.index();
            }
            params.frame.light_index = k as u32;
            self.queue
                .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&params.frame));
            self.copy_into_sums(settings.reflect, ground)?;
            let gather = if table.is_some() {
                FramePass::GatherCells
            } else {
                FramePass::Gather
            };
            // A light bake's table is built from the light's maps: they are drawn first.
            let first_table = if light_bake {
                let maps: &[FramePass] = if self.opaque.is_empty() {
                    &[FramePass::Light]
                } else {
                    &[FramePass::Shadow, FramePass::Light]
                };
                graph::add_times(times, self.run_graph(maps, size, timing, None)?);
                let bound = self.extra_tau_table(k - 1, &params, timing, times)?;
                Some(self.scene.swap_tau_table(&self.device, bound))
            } else {
                None
            };
            // This light's cell table in, the first light's out (and back after).
            let first_cells = table.and_then(|i| {
                let bound = self.extra_cells[i].1.take();
                self.scene.swap_cells(&self.device, bound)
            });
            let passes: Vec<FramePass> = [
                (gather, true),
                (FramePass::Shadow, !self.opaque.is_empty() && !light_bake),
                (FramePass::Light, !light_bake),
                (FramePass::Coverage, params.frame.tap_coverage != 0),
                (FramePass::Tint, size.tint > 1),
                (FramePass::Reflect, settings.reflect),
                (FramePass::LightExit, ground),
                (FramePass::Ground, ground),
            ]
            .into_iter()
            .filter_map(|(pass, runs)| runs.then_some(pass))
            .collect();
            let ran = self.run_graph(&passes, size, timing, None);
            if let Some(i) = table {
                self.extra_cells[i].1 = self.scene.swap_cells(&self.device, first_cells);
            }
            if let Some(first) = first_table {
                self.extra_tables[k - 1].1 = Some(self.scene.swap_tau_table(&self.device, first));
            }
            graph::add_times(times, ran?);
        }
        if cells {
            // Kept across frames of other lookups (the viewer's previews).
            self.extra_cells.retain(|(inputs, _)| used.contains(inputs));
        }
        Ok(())
    }

    /// Light `k + 1`'s tau table in a light bake, for the light maps in the pool, taken out of
    /// `extra_tables` to be swapped in: rebuilt (carrying the pairs of its previous table over)
    /// and uploaded when the light has changed since, its time added to `times` as "tau table".
    fn extra_tau_table(
        &mut self,
        k: usize,
        params: &FrameParams,
        timing: Timing,
        times: &mut graph::PassTimes,
    ) -> Result<crate::scene_gpu::BoundTable> {
        let inputs = crate::tables::tau_table::TableInputs::of(params, self.table_margin_voxels);
        while self.extra_tables.len() <= k {
            let state = table_job::TableState::new(self.tracers.clone());
            self.extra_tables.push((state, None));
        }
        let (state, bound) = &self.extra_tables[k];
        if state.stale(&inputs) || bound.is_none() {
            let clock = std::time::Instant::now();
            let (light_map, options) = self.table_source(false)?;
            let table = self.extra_tables[k].0.rebuild(
                (&self.device, &self.queue),
                &self.bake,
                &light_map,
                &inputs,
                options,
            )?;
            let packed = table.pack();
            self.extra_tables[k].1 = Some(self.scene.upload_tau_table(&self.device, &packed)?);
            if timing != Timing::Off {
                graph::add_times(times, vec![("tau table", clock.elapsed())]);
            }
        }
        self.extra_tables[k]
            .1
            .take()
            .ok_or_else(|| RenderError::Gpu("a light's tau table was not uploaded".into()))
    }

    /// The index in `extra_cells` of the cell table for `inputs`, built now when there is none
    /// (its time added to `times` as "light cells"); `None` where it is refused as too large
    /// and [`Renderer::set_cell_fallback`] lets the light take the smooth lookup.
    fn extra_cell_table(
        &mut self,
        inputs: &crate::tables::cell_table::CellInputs,
        timing: Timing,
        times: &mut graph::PassTimes,
    ) -> Result<Option<usize>> {
        if let Some(i) = self.extra_cells.iter().position(|(k, _)| k == inputs) {
            return Ok(self.extra_cells[i].1.is_some().then_some(i));
        }
        let clock = std::time::Instant::now();
        let tracers = table_job::shared_tracers(&self.tracers, &self.device, &self.bake)?;
        let never = std::sync::atomic::AtomicBool::new(false);
        let built = crate::tables::cell_table::build_cells(
            &self.bake,
            (&tracers, &self.queue),
            self.table_trace,
            inputs,
            crate::tables::cell_table::MAX_TABLE_BYTES,
            &never,
        )
        .and_then(|table| self.scene.upload_cells(&self.device, &table.pack()));
        let bound = match built {
            Ok(bound) => Some(bound),
            Err(e) if self.cell_fallback && super::frame::refused_for_size(&e) => {
                tracing::warn!("{e}: the smooth lookup for this light instead");
                None
            }
            Err(e) => return Err(e),
        };
        if timing != Timing::Off {
            graph::add_times(times, vec![("light cells", clock.elapsed())]);
        }
        let found = bound.is_some();
        self.extra_cells.push((inputs.clone(), bound));
        Ok(found.then_some(self.extra_cells.len() - 1))
    }

    /// Copies the summed targets the frame has so far ([`SUMMED`]: the radiance, and the
    /// reflection and the ground where they run) into the light sums.
    fn copy_into_sums(&self, reflect: bool, ground: bool) -> Result<()> {
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("vnm light sums"),
            });
        let sums = self.scene.light_sums();
        for (i, slot) in SUMMED.iter().enumerate() {
            let runs = match slot {
                Slot::Reflect => reflect,
                Slot::Ground => ground,
                _ => true,
            };
            if !runs {
                continue;
            }
            let from = &self.targets.get(*slot)?.texture;
            encoder.copy_texture_to_texture(
                from.as_image_copy(),
                sums.texture(i).as_image_copy(),
                from.size(),
            );
        }
        self.queue.submit([encoder.finish()]);
        Ok(())
    }
}
