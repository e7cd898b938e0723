//! The light cell table as the renderer keeps it: its tracers, the table bound for the gather
//! and what it was built from, and the build running on a worker thread.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Instant;

use crate::error::{RenderError, Result};
use crate::model::choices::Processor;
use crate::renderer::table_job::{shared_tracers, SharedTracers};
use crate::tables::cell_table::{build_cells, CellInputs, CellTable, MAX_TABLE_BYTES};

/// A cell table being built on a worker thread, for `inputs`.
struct CellJob {
    inputs: CellInputs,
    started: Instant,
    /// Set by the worker once its result is sent.
    done: Arc<AtomicBool>,
    result: mpsc::Receiver<Result<CellTable>>,
}

/// The cell table's tracers (made by the first build, on whichever thread runs it), the latest
/// table with its inputs, and the build on a worker thread, if any.
#[derive(Default)]
pub(crate) struct CellState {
    tracers: SharedTracers,
    table: Option<(CellInputs, CellTable)>,
    job: Option<CellJob>,
}

impl CellState {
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
        self.job
            .as_ref()
            .is_some_and(|j| j.done.load(Ordering::Acquire))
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
        let table = build_cells(bake, (&tracers, queue), trace, inputs, MAX_TABLE_BYTES)?;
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
        let (send, result) = mpsc::channel();
        let done = Arc::new(AtomicBool::new(false));
        let worker_done = done.clone();
        let (device, queue, bake) = (device.clone(), queue.clone(), bake.clone());
        let (tracers, job_inputs) = (self.tracers.clone(), inputs.clone());
        std::thread::Builder::new()
            .name("vnm cell table".into())
            .spawn(move || {
                let built = shared_tracers(&tracers, &device, &bake).and_then(|t| {
                    build_cells(&bake, (&t, &queue), trace, &job_inputs, MAX_TABLE_BYTES)
                });
                // The renderer may be gone; then nobody wants the table.
                let _ = send.send(built);
                worker_done.store(true, Ordering::Release);
            })
            .map_err(|e| RenderError::Gpu(format!("cannot start the cell-table worker: {e}")))?;
        self.job = Some(CellJob {
            inputs: inputs.clone(),
            started: Instant::now(),
            done,
            result,
        });
        Ok(())
    }

    /// Takes the worker's table when it is ready: it becomes the latest, to be bound, and is
    /// returned (its `build_time` the wall time since [`Self::start`]). A failed build is
    /// returned as the error (and the job is dropped).
    pub(crate) fn poll(&mut self) -> Result<Option<&CellTable>> {
        let Some(job) = self.job.as_ref() else {
            return Ok(None);
        };
        match job.result.try_recv() {
            Ok(built) => self.finish(Ok(built)),
            Err(mpsc::TryRecvError::Empty) => Ok(None),
            Err(mpsc::TryRecvError::Disconnected) => self.finish(Err(mpsc::RecvError)),
        }
    }

    /// Waits for the worker's table, as [`Self::poll`] takes it.
    pub(crate) fn wait(&mut self) -> Result<Option<&CellTable>> {
        let Some(job) = self.job.as_ref() else {
            return Ok(None);
        };
        let received = job.result.recv();
        self.finish(received)
    }

    fn finish(
        &mut self,
        received: std::result::Result<Result<CellTable>, mpsc::RecvError>,
    ) -> Result<Option<&CellTable>> {
        let job = self.job.take().expect("a job to finish");
        let mut table = received.map_err(|_| {
            RenderError::Gpu("the cell-table worker stopped without a table".into())
        })??;
        table.build_time = job.started.elapsed();
        Ok(Some(&self.table.insert((job.inputs, table)).1))
    }
}
