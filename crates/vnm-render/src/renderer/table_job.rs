//! A light bake's tau table as the renderer keeps it: the pair tracers, the latest table and
//! what it was built from, and the build running on a worker thread.

use std::sync::{Arc, Mutex};

use crate::error::Result;
use crate::renderer::worker::Worker;
use crate::tables::build::{BuildOptions, LightMap, Tracers};
use crate::tables::tau_table::{TableInputs, TauTable};

/// The tracers, built by whichever build needs them first (the render thread or a worker).
pub(super) type SharedTracers = Arc<Mutex<Option<Arc<Tracers>>>>;

pub(super) fn shared_tracers(
    slot: &SharedTracers,
    device: &wgpu::Device,
    bake: &vnm_bake::Bake,
) -> Result<Arc<Tracers>> {
    let mut slot = slot.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(t) = slot.as_ref() {
        return Ok(t.clone());
    }
    let t = Arc::new(Tracers::new(device, bake)?);
    *slot = Some(t.clone());
    Ok(t)
}

/// A table being built on a worker thread, for `inputs`.
struct TableJob {
    inputs: TableInputs,
    worker: Worker<TauTable>,
}

/// A light bake's table as the renderer keeps it: the pair tracers (shared with the cell table,
/// built by whichever needs them first) and the latest table with what it was built from; in
/// asynchronous mode also the build running on a worker thread.
pub(crate) struct TableState {
    tracers: SharedTracers,
    built_for: Option<TableInputs>,
    /// Shared with a running build, which carries its pairs over.
    table: Option<Arc<TauTable>>,
    job: Option<TableJob>,
}

impl TableState {
    /// No table yet; the tracers from `tracers`.
    pub(crate) fn new(tracers: SharedTracers) -> Self {
        Self {
            tracers,
            built_for: None,
            table: None,
            job: None,
        }
    }

    /// Whether a frame with `inputs` needs a new table.
    pub(crate) fn stale(&self, inputs: &TableInputs) -> bool {
        self.built_for.as_ref() != Some(inputs)
    }

    /// The latest table.
    pub(crate) fn table(&self) -> Option<&TauTable> {
        self.table.as_deref()
    }

    /// Builds the table for `inputs` from `light_map` on this thread (the first call also
    /// builds the pair tracers; flagged pairs go to the CPU; the latest table's pairs carry
    /// over).
    pub(crate) fn rebuild(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        bake: &vnm_bake::Bake,
        light_map: &LightMap,
        inputs: &TableInputs,
        options: BuildOptions,
    ) -> Result<&TauTable> {
        self.built_for = None;
        let previous = self.table.take();
        let tracers = shared_tracers(&self.tracers, device, bake)?;
        let table = tracers.build(
            (queue, bake),
            light_map,
            inputs,
            previous.as_deref(),
            options,
        )?;
        self.built_for = Some(inputs.clone());
        Ok(self.table.insert(Arc::new(table)))
    }

    /// Whether a worker thread is building a table.
    pub(crate) fn building(&self) -> bool {
        self.job.is_some()
    }

    /// Whether the worker has finished (its table waits for [`Self::poll`]).
    pub(crate) fn finished(&self) -> bool {
        self.job.as_ref().is_some_and(|j| j.worker.finished())
    }

    /// Inputs of the table being built, if any.
    pub(crate) fn building_for(&self) -> Option<&TableInputs> {
        self.job.as_ref().map(|j| &j.inputs)
    }

    /// Starts building the table for `inputs` from `light_map` on a worker thread (the tracers
    /// too, the first time; a texture must be the job's own copy, as later frames redraw the
    /// light map). The latest table stays in use meanwhile, and its pairs carry over: its
    /// entries stay exact (a row's lengths do not depend on the light), and taps it lacks fall
    /// back to the ray-march. Call [`Self::poll`] each frame.
    pub(crate) fn start(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        bake: &Arc<vnm_bake::Bake>,
        light_map: LightMap,
        inputs: &TableInputs,
        options: BuildOptions,
    ) -> Result<()> {
        let (device, queue, bake) = (device.clone(), queue.clone(), bake.clone());
        let (tracers, job_inputs) = (self.tracers.clone(), inputs.clone());
        let previous = self.table.clone();
        let worker = Worker::spawn("tau table", move || {
            shared_tracers(&tracers, &device, &bake).and_then(|t| {
                let previous = previous.as_deref();
                t.build((&queue, &bake), &light_map, &job_inputs, previous, options)
            })
        })?;
        self.job = Some(TableJob {
            inputs: inputs.clone(),
            worker,
        });
        Ok(())
    }

    /// Takes the worker's table when it is ready (then `true`: it is the latest table, to be
    /// uploaded). A failed build is returned as the error (and
    /// the job is dropped). The finished table's `build_time` is the wall time since
    /// [`Self::start`].
    pub(crate) fn poll(&mut self) -> Result<bool> {
        match self.job.as_ref().and_then(|j| j.worker.try_take()) {
            Some(taken) => self.finish(taken),
            None => Ok(false),
        }
    }

    /// Waits for the worker's table, as [`Self::poll`] takes it.
    pub(crate) fn wait(&mut self) -> Result<bool> {
        match self.job.as_ref().map(|j| j.worker.take()) {
            Some(taken) => self.finish(taken),
            None => Ok(false),
        }
    }

    fn finish(&mut self, (built, time): (Result<TauTable>, std::time::Duration)) -> Result<bool> {
        let job = self.job.take().expect("a job to finish");
        let mut table = built?;
        tracing::debug!(
            "tau table built in {time:?} on a worker (search {:?}, trace {:?}, its own work {:?})",
            table.build.search,
            table.build.trace,
            table.build_time
        );
        table.build_time = time;
        self.table = Some(Arc::new(table));
        self.built_for = Some(job.inputs);
        Ok(true)
    }
}
