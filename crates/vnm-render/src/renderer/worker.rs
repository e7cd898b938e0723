//! One build on a worker thread ([`Worker`]): started, polled each frame or waited for, and
//! taken once. The tau table and the cell table are each built by one.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use crate::error::{RenderError, Result};

/// A value being built on a worker thread.
pub(crate) struct Worker<T> {
    /// What is built, for messages ("the cell table").
    what: &'static str,
    started: Instant,
    /// Set by the worker once its result is sent.
    done: Arc<AtomicBool>,
    result: mpsc::Receiver<Result<T>>,
}

impl<T: Send + 'static> Worker<T> {
    /// Runs `build` on a thread of its own, named after `what`.
    pub(crate) fn spawn(
        what: &'static str,
        build: impl FnOnce() -> Result<T> + Send + 'static,
    ) -> Result<Self> {
        let (send, result) = mpsc::channel();
        let done = Arc::new(AtomicBool::new(false));
        let worker_done = done.clone();
        std::thread::Builder::new()
            .name(format!("vnm {what}"))
            .spawn(move || {
                // The renderer may be gone; then nobody wants the value.
                let _ = send.send(build());
                worker_done.store(true, Ordering::Release);
            })
            .map_err(|e| RenderError::Gpu(format!("cannot start the {what} worker: {e}")))?;
        Ok(Self {
            what,
            started: Instant::now(),
            done,
            result,
        })
    }

    /// Whether the worker has sent its result (the next [`Self::try_take`] returns it).
    pub(crate) fn finished(&self) -> bool {
        self.done.load(Ordering::Acquire)
    }

    /// The result and the wall time since the start, once the worker has sent it; `None`
    /// before.
    pub(crate) fn try_take(&self) -> Option<(Result<T>, Duration)> {
        match self.result.try_recv() {
            Ok(built) => Some((built, self.started.elapsed())),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => Some((Err(self.vanished()), Duration::ZERO)),
        }
    }

    /// Waits for the result, as [`Self::try_take`] gives it.
    pub(crate) fn take(&self) -> (Result<T>, Duration) {
        match self.result.recv() {
            Ok(built) => (built, self.started.elapsed()),
            Err(_) => (Err(self.vanished()), Duration::ZERO),
        }
    }

    fn vanished(&self) -> RenderError {
        RenderError::Gpu(format!("the {} worker stopped without a result", self.what))
    }
}
