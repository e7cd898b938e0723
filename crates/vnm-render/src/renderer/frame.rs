//! A frame: the uniforms written, what must run decided (light maps and tables reused while
//! their inputs hold), the graph run.

use super::*;

impl Renderer {
    /// Renders a frame: light pass and coverage pass (unless their maps are reused), camera
    /// pass, gather, and the reflect pass when `settings.reflect`; then each further light's
    /// passes, adding to the first's. Targets follow the settings' sizes.
    pub fn render(&mut self, settings: &RenderSettings) -> Result<FrameTimings> {
        settings.validate(&self.bake)?;
        self.place_for(settings)?;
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
        let size = self.frame_size(settings, &params);
        let timing = self.timing_for(settings);
        let inputs = LightInputs::of(&params, self.bake.media.len());
        let reuse = self.reuse_light_maps || std::mem::take(&mut self.maps_of_this_frame);
        let light_reused = reuse && self.light_inputs.as_ref() == Some(&inputs);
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
        let see_through = settings.sees_through();
        if environment || see_through {
            if !self.environment.has_environment() {
                let studio = PrefilteredEnv::new(&crate::model::env_map::EnvMap::studio());
                self.set_environment(&studio);
            }
            self.environment.prepare(&self.queue, settings, &params);
        }
        // The ground pass shades the ground plane and the opaque surfaces; both take the object's
        // coloured shadow from the light-exit maps.
        let ground = settings.ground || !self.opaque.is_empty();
        let exit_reused = reuse && self.exit_inputs.as_ref() == Some(&inputs);
        let light_exit = ground && !exit_reused;
        if light_exit {
            self.exit_inputs = None;
        }
        if ground {
            let up = params.placement.direction(glam::Vec3::Y);
            let plane = crate::model::ground::GroundPlane::under(&self.bake.mesh.positions, up);
            let (height, centre, radius) = match settings.ground {
                true => (plane.height, plane.centre, plane.radius),
                false => (0.0, glam::Vec3::ZERO, 0.0),
            };
            let ambient = if environment {
                self.ambient * settings.env_intensity
            } else {
                glam::Vec3::ZERO
            };
            self.ground.prepare(
                &self.queue,
                &crate::model::gpu_data::GroundUniforms {
                    world_from_clip: params.frame.clip_from_world.inverse(),
                    albedo: glam::Vec3::from(crate::model::ground::GROUND_ALBEDO),
                    height,
                    centre,
                    radius,
                    ambient,
                    shadow: 1,
                    paths: u32::from(see_through),
                    _pad0: 0,
                    _pad1: 0,
                    _pad2: 0,
                    up,
                    _pad3: 0,
                },
            );
        }
        // The opaque surfaces' shadow map, drawn with the light maps. Without opaque surfaces it
        // is one empty texel, cleared once, that the light pass reads as "no occluder".
        let shadow = !light_reused && (!self.opaque.is_empty() || !self.shadow_map_ready);
        let table_inputs =
            crate::tables::tau_table::TableInputs::of(&params, self.table_margin_voxels);
        let mut times = Vec::new();
        let view_paths_trace = if see_through {
            let trace = self.prepare_view_paths(settings, &params)?;
            if let Some(paths) = self.see_through.paths_buffer() {
                self.ground.set_paths(paths.clone());
            }
            if let (Some(d), true) = (trace, timing != Timing::Off) {
                times.push(("view paths", d));
            }
            trace
        } else {
            None
        };
        let mut tau_table_build = None;
        // Whether the light pass already ran this frame (a table is built from its maps).
        let mut light_ran = false;
        if settings.method == Method::Vnm && self.light_table.is_some() {
            if self.table_build == TableBuildMode::Background {
                tau_table_build = self.take_finished_table()?;
            }
            let state = self.light_table.as_ref().expect("checked above");
            let background = self.table_build == TableBuildMode::Background;
            let wanted = state.stale(&table_inputs)
                && state.building_for() != Some(&table_inputs)
                && !(background && state.building());
            if wanted {
                if !light_reused {
                    let passes: &[FramePass] = if shadow {
                        &[FramePass::Shadow, FramePass::Light]
                    } else {
                        &[FramePass::Light]
                    };
                    times = self.run_graph(passes, size, timing, None)?;
                    self.shadow_map_ready = true;
                    light_ran = true;
                }
                if self.table_build == TableBuildMode::Background {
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
        // The bake of no object (opaque surfaces only) has no pair a cell could hold.
        let wants_cells = settings.method == Method::Vnm
            && settings.lookup == crate::model::choices::Lookup::Cells
            && !self.bake.is_empty();
        let (cells, cell_table_build) =
            self.prepare_cells(wants_cells, &params, timing, &mut times)?;
        // `trace`: the maps its taps read first, then every tap traced on the CPU.
        let traced = settings.method == Method::Trace;
        let mut traced_taps = None;
        if traced {
            let first: Vec<FramePass> = [
                (FramePass::Shadow, shadow && !light_ran),
                (FramePass::Light, !light_reused && !light_ran),
                (FramePass::Coverage, coverage),
                (FramePass::Camera, true),
            ]
            .into_iter()
            .filter_map(|(pass, runs)| runs.then_some(pass))
            .collect();
            times.extend(self.run_graph(&first, size, timing, None)?);
            light_ran = true;
            let build = self.trace_taps(&params)?;
            if timing != Timing::Off {
                times.push(("traced taps", build));
            }
            traced_taps = Some(build);
        }
        // Listed in the order the graph runs independent passes: light first.
        let gather = if cells {
            FramePass::GatherCells
        } else {
            FramePass::Gather
        };
        let passes: Vec<FramePass> = [
            (gather, true),
            (FramePass::Shadow, shadow && !light_ran),
            (FramePass::Light, !light_reused && !light_ran),
            (FramePass::Coverage, coverage && !traced),
            (FramePass::Camera, !traced),
            // With other objects' casters every frame (they move and change); else once, a texel.
            (
                FramePass::Tint,
                size.tint > 1 || self.tint_side != Some(size.tint),
            ),
            (FramePass::Reflect, settings.reflect),
            (FramePass::Environment, environment),
            (FramePass::LightExit, light_exit),
            (FramePass::Ground, ground),
        ]
        .into_iter()
        .filter_map(|(pass, runs)| runs.then_some(pass))
        .collect();
        times.extend(self.run_graph(&passes, size, timing, None)?);
        self.shadow_map_ready = true;
        self.tint_side = Some(size.tint);
        if ground {
            self.exit_inputs = Some(inputs.clone());
        }
        self.light_inputs = Some(inputs);
        self.coverage_level = Some(coverage_level);
        self.render_extra_lights(settings, size, timing, &mut times)?;
        if see_through {
            // After every light: what it sees behind the object is lit by all of them.
            self.see_through
                .prepare(&self.queue, (ground, settings.ground));
            times.extend(self.run_graph(&[FramePass::SeeThrough], size, timing, None)?);
        }
        self.last = Some((settings.clone(), params));
        Ok(FrameTimings {
            passes: times,
            timing,
            light_reused,
            tau_table_build,
            cell_table_build,
            view_paths_trace,
            traced_taps,
        })
    }

    /// The light cell table for a frame that `wants` it: built in the frame, or on its worker
    /// ([`TableBuildMode::Background`]; a finished build is installed by any frame); refused as
    /// too large, with [`Renderer::set_cell_fallback`], it leaves the frame to the smooth lookup.
    /// Whether the frame uses the table, and the build time of a table installed now.
    fn prepare_cells(
        &mut self,
        wants: bool,
        params: &FrameParams,
        timing: Timing,
        times: &mut graph::PassTimes,
    ) -> Result<(bool, Option<Duration>)> {
        if !self.scene.cells_bound() {
            // Never built, or unbound by a new light-space tau table that left it no room.
            self.cells.forget();
        }
        let background = self.table_build == TableBuildMode::Background;
        if !wants {
            if background {
                // Installed whatever this frame's lookup: a finished build would otherwise stay
                // finished (`table_job_finished`) and ask for frames until a cells frame.
                match self.take_finished_cells() {
                    Ok(build) => return Ok((false, build)),
                    Err(e) => tracing::warn!("light cell table: {e}"),
                }
            }
            return Ok((false, None));
        }
        let inputs = crate::tables::cell_table::CellInputs::of(params, self.cell_voxels);
        if self.cells_refused.as_ref() == Some(&inputs) {
            return Ok((false, None));
        }
        self.cells_refused = None;
        let built = if background {
            self.take_finished_cells()
        } else if self.cells.matches(&inputs) {
            Ok(None)
        } else {
            self.rebuild_cells(inputs.clone()).map(|build| {
                if timing != Timing::Off {
                    times.push(("light cells", build));
                }
                Some(build)
            })
        };
        let build = match built {
            Ok(build) => build,
            Err(e) if self.cell_fallback && refused_for_size(&e) => {
                tracing::warn!("{e}: the smooth lookup instead");
                self.cells_refused = Some(inputs);
                return Ok((false, None));
            }
            Err(e) => return Err(e),
        };
        // A build for a light that has moved on is stopped. A light bake's tau table goes
        // first: both builds trace on the same cores, and until the cell table is in, frames
        // take the smooth lookup, which reads the tau table.
        if background && self.cells.abandon_unless(&inputs) {
            tracing::debug!("light cell table: the build for the previous light stopped");
        }
        let tau_building = self.light_table.as_ref().is_some_and(|t| t.building());
        if background && !self.cells.matches(&inputs) && !self.cells.building() && !tau_building {
            // The frame after a running build starts the one for the light then.
            self.start_cell_job(&inputs)?;
        }
        // A table for another light places nothing right: the smooth lookup meanwhile.
        Ok((self.cells.matches(&inputs), build))
    }

    /// How a frame of `settings` is timed.
    pub(super) fn timing_for(&self, settings: &RenderSettings) -> Timing {
        match (settings.timed, self.gpu_timestamps) {
            (false, _) => Timing::Off,
            (true, false) => Timing::WallClock,
            (true, true) => Timing::GpuTimestamps,
        }
    }

    /// Places the opaque surfaces as `settings` asks (see [`Renderer::place_opaque`]).
    pub(super) fn place_for(&mut self, settings: &RenderSettings) -> Result<()> {
        if self.opaque_surfaces.is_empty() {
            return Ok(());
        }
        let surfaces = settings.surface_placements(self.opaque_surfaces.len());
        self.place_opaque((settings.object_offset, settings.object_turn), &surfaces)
    }

    /// Executes `passes` (fields of `self`, so the pool and cache are borrowed apart from them).
    pub(super) fn run_graph(
        &mut self,
        passes: &[FramePass],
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
        let passes: Vec<&dyn Pass<SceneGpu>> = passes
            .iter()
            .map(|pass| -> &dyn Pass<SceneGpu> {
                match pass {
                    FramePass::Shadow => &self.shadow,
                    FramePass::Light => &self.light,
                    FramePass::Coverage => &self.tap_coverage,
                    FramePass::Camera => &self.camera,
                    FramePass::Gather => &self.gather,
                    FramePass::GatherCells => &self.gather_cells,
                    FramePass::Reflect => &self.reflect,
                    FramePass::Environment => &self.environment,
                    FramePass::SeeThrough => &self.see_through,
                    FramePass::LightExit => &self.light_exit,
                    FramePass::Ground => &self.ground,
                    FramePass::Caster => &self.caster,
                    FramePass::Tint => &self.tint,
                    FramePass::Display => &self.display,
                }
            })
            .collect();
        graph::execute(&run, &mut self.targets, &mut self.pipelines, &passes)
    }
}

/// Whether `e` is a table refused for its size that the smooth lookup avoids.
pub(super) fn refused_for_size(e: &RenderError) -> bool {
    matches!(e, RenderError::TooLarge { remedies, .. }
        if remedies.contains(&crate::error::Remedy::SmoothLookup))
}
