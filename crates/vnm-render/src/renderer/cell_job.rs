//! The light cell table as the renderer keeps it: its tracers, the table bound for the gather
//! and what it was built from, and the build running on a worker thread.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use crate::error::Result;
use crate::model::choices::Processor;
use crate::renderer::table_job::{shared_tracers, SharedTracers};
use crate::renderer::worker::Worker;
use crate::tables::cell_table::{build_cells, CellInputs, CellTable, MAX_TABLE_BYTES};

/// A cell table being built on a worker thread, for `inputs`.
struct CellJob {
    inputs: CellInputs,
    worker: Worker<CellTable>,
    /// Set to make the worker give up at its next batch of rows.
    stop: Arc<AtomicBool>,
}

/// The cell table's tracers (shared with the tau table, made by whichever needs them first, on
/// whichever thread runs it), the latest table with its inputs, and the build on a worker
/// thread, if any.
pub(crate) struct CellState {
    tracers: SharedTracers,
    table: Option<(CellInputs, CellTable)>,
    job: Option<CellJob>,
}

impl CellState {
    /// No table yet; the tracers from `tracers`.
    pub(crate) fn new(tracers: SharedTracers) -> Self {
        Self {
            tracers,
            table: None,
            job: None,
        }
    }

    /// The latest table and what it was built from.
    pub(crate) fn table(&self) -> Option<&(CellInputs, CellTable)> {
        self.table.as_ref()
    }

    /// Whether the latest table was built for `inputs`.
    pub(crate) fn matches(&self, inputs: &CellInputs) -> bool {
        self.table.as_ref().is_some_and(|(i, _)| i == inputs)
    }

    /// Forgets the latest table (it was unbound).
    pub(crate) fn forget(&mut self) {
        self.table = None;
    }

    /// Whether a worker thread is building a table.
    pub(crate) fn building(&self) -> bool {
        self.job.is_some()
    }

    /// Whether the worker has finished (its table waits for [`Self::poll`]).
    pub(crate) fn finished(&self) -> bool {
        self.job.as_ref().is_some_and(|j| j.worker.finished())
    }

    /// Builds the table for `inputs` on this thread; it becomes the latest.
    pub(crate) fn build(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        bake: &vnm_bake::Bake,
        inputs: &CellInputs,
        trace: Processor,
    ) -> Result<&CellTable> {
        self.table = None;
        let tracers = shared_tracers(&self.tracers, device, bake)?;
        let never = AtomicBool::new(false);
        let table = build_cells(
            bake,
            (&tracers, queue),
            trace,
            inputs,
            MAX_TABLE_BYTES,
            &never,
        )?;
        Ok(&self.table.insert((inputs.clone(), table)).1)
    }

    /// Starts building the table for `inputs` on a worker thread (its tracers too, the first
    /// time). Call [`Self::poll`] each frame.
    pub(crate) fn start(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        bake: &Arc<vnm_bake::Bake>,
        inputs: &CellInputs,
        trace: Processor,
    ) -> Result<()> {
        let (device, queue, bake) = (device.clone(), queue.clone(), bake.clone());
        let (tracers, job_inputs) = (self.tracers.clone(), inputs.clone());
        let stop = Arc::new(AtomicBool::new(false));
        let worker_stop = stop.clone();
        let worker = Worker::spawn("cell table", move || {
            shared_tracers(&tracers, &device, &bake).and_then(|t| {
                let (inputs, stop) = (&job_inputs, worker_stop.as_ref());
                build_cells(&bake, (&t, &queue), trace, inputs, MAX_TABLE_BYTES, stop)
            })
        })?;
        self.job = Some(CellJob {
            inputs: inputs.clone(),
            worker,
            stop,
        });
        Ok(())
    }

    /// Stops a build for other inputs than `inputs` (a light that has moved on): its worker
    /// gives up at its next batch of rows, so that the next build does not share the cores
    /// with it. Whether one was stopped.
    pub(crate) fn abandon_unless(&mut self, inputs: &CellInputs) -> bool {
        let stale = self
            .job
            .take_if(|j| &j.inputs != inputs && !j.worker.finished());
        if let Some(job) = &stale {
            job.stop.store(true, Ordering::Relaxed);
        }
        stale.is_some()
    }

    /// Takes the worker's table when it is ready: it becomes the latest, to be bound, and is
    /// returned (its `build_time` the wall time since [`Self::start`]). A failed build is
    /// returned as the error (and the job is dropped).
    pub(crate) fn poll(&mut self) -> Result<Option<&CellTable>> {
        match self.job.as_ref().and_then(|j| j.worker.try_take()) {
            Some(taken) => self.finish(taken),
            None => Ok(None),
        }
    }

    /// Waits for the worker's table, as [`Self::poll`] takes it.
    pub(crate) fn wait(&mut self) -> Result<Option<&CellTable>> {
        match self.job.as_ref().map(|j| j.worker.take()) {
            Some(taken) => self.finish(taken),
            None => Ok(None),
        }
    }

    fn finish(
        &mut self,
        (built, time): (Result<CellTable>, Duration),
    ) -> Result<Option<&CellTable>> {
        let job = self.job.take().expect("a job to finish");
        let mut table = built?;
        table.build_time = time;
        Ok(Some(&self.table.insert((job.inputs, table)).1))
    }
}
