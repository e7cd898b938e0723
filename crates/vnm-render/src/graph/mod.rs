//! A small render graph: passes declare the slots they read and write, the graph orders them,
//! transient targets come from a pool keyed by their descriptor and pipelines from a cache keyed
//! by theirs, so a resize or a new light-map size needs no special code.

use std::collections::{HashMap, HashSet};
use std::time::{Duration, Instant};

use crate::error::{RenderError, Result};
use crate::program::pipelines::{Pipeline, PipelineKey};
use crate::program::slots::{FrameSize, Slot, TargetDesc};

mod pool;

pub(crate) use pool::TargetPool;

/// Pipelines by descriptor.
#[derive(Default)]
pub(crate) struct PipelineCache {
    pipelines: HashMap<PipelineKey, Pipeline>,
}

/// Everything a pass may use while recording. `S` is what the passes share beyond the graph's
/// targets (the renderer's scene on the GPU); the graph never looks into it.
pub(crate) struct PassContext<'a, S> {
    pub(crate) device: &'a wgpu::Device,
    /// The shared scene resources (group 1).
    pub(crate) scene: &'a S,
    /// Group 0: frame and media uniforms.
    pub(crate) frame: &'a wgpu::BindGroup,
    pub(crate) targets: &'a TargetPool,
    /// A target outside the graph the pass draws into (the display pass's view), if any.
    pub(crate) external: Option<&'a wgpu::TextureView>,
    pub(crate) size: FrameSize,
    /// Where the pass writes its begin and end timestamps, when the frame is timed on the GPU.
    pub(crate) timestamps: Option<(&'a wgpu::QuerySet, u32)>,
}

impl<S> PassContext<'_, S> {
    /// One resource per row of `decl`, in row order: the graph's target for rows that name a
    /// slot, `other(row)` for the rest (uniforms, images from outside the graph).
    pub(crate) fn resources<'r>(
        &'r self,
        decl: &crate::program::bindings::BindGroupDecl,
        other: impl Fn(&crate::program::bindings::Binding) -> Option<wgpu::BindingResource<'r>>,
    ) -> Result<Vec<wgpu::BindingResource<'r>>> {
        use crate::program::bindings::BindingKind;
        decl.bindings
            .iter()
            .map(|b| match b.kind {
                BindingKind::Target(slot) | BindingKind::Output(slot) => Ok(
                    wgpu::BindingResource::TextureView(&self.targets.get(slot)?.view),
                ),
                _ => other(b).ok_or_else(|| {
                    RenderError::Gpu(format!("{}: nothing bound to {}", decl.include, b.name))
                }),
            })
            .collect()
    }

    /// This pass's timestamp query set and its begin and end indices (`2i`, `2i + 1`).
    fn timestamp_indices(&self) -> Option<(&wgpu::QuerySet, Option<u32>, Option<u32>)> {
        self.timestamps
            .map(|(query_set, i)| (query_set, Some(2 * i), Some(2 * i + 1)))
    }

    /// Timestamp writes for a render pass.
    pub(crate) fn render_timestamps(&self) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let (query_set, begin, end) = self.timestamp_indices()?;
        Some(wgpu::RenderPassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: begin,
            end_of_pass_write_index: end,
        })
    }

    /// Timestamp writes for a compute pass.
    pub(crate) fn compute_timestamps(&self) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        let (query_set, begin, end) = self.timestamp_indices()?;
        Some(wgpu::ComputePassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: begin,
            end_of_pass_write_index: end,
        })
    }
}

/// How a frame's passes are timed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Timing {
    /// Not timed: passes are submitted without waiting.
    #[default]
    Off,
    /// Wall clock around each pass's submission and `device.poll` (the only honest clock on
    /// llvmpipe, whose timestamp queries read wrong).
    WallClock,
    /// GPU timestamp queries at the beginning and end of each pass.
    GpuTimestamps,
}

/// One node of the graph, recording with the shared resources `S`.
pub(crate) trait Pass<S> {
    /// Name used in timings and labels.
    fn name(&self) -> &'static str;
    /// Slots read (written by an earlier pass of the same run, or kept from an earlier run).
    fn reads(&self) -> &[Slot];
    /// Slots written, with their descriptors for this frame.
    fn writes(&self, size: FrameSize) -> Vec<(Slot, TargetDesc)>;
    /// The pipeline this pass needs.
    fn pipeline_key(&self) -> PipelineKey;
    /// Builds the pipeline for `key`.
    fn create_pipeline(&self, device: &wgpu::Device, key: &PipelineKey) -> Result<Pipeline>;
    /// Records the pass.
    fn record(
        &self,
        ctx: &PassContext<'_, S>,
        pipeline: &Pipeline,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()>;
}

/// Orders `passes` so that every read follows its write; a read that no pass of this run writes
/// must be `kept` from an earlier run (e.g. the display pass after a frame). Errors on a read
/// nobody provides, a slot written twice or a cycle.
pub(crate) fn schedule<S>(
    passes: &[&dyn Pass<S>],
    size: FrameSize,
    kept: impl Fn(Slot) -> bool,
) -> Result<Vec<usize>> {
    let mut writer = HashMap::new();
    for (i, p) in passes.iter().enumerate() {
        for (slot, _) in p.writes(size) {
            if writer.insert(slot, i).is_some() {
                return Err(RenderError::Gpu(format!(
                    "{slot:?} is written by two passes"
                )));
            }
        }
    }
    let mut order = Vec::with_capacity(passes.len());
    let mut done = HashSet::new();
    while order.len() < passes.len() {
        let next = (0..passes.len()).find(|i| {
            !done.contains(i)
                && passes[*i].reads().iter().all(|s| match writer.get(s) {
                    Some(w) => done.contains(w),
                    None => kept(*s),
                })
        });
        let Some(i) = next else {
            let stuck: Vec<_> = (0..passes.len())
                .filter(|i| !done.contains(i))
                .map(|i| passes[i].name())
                .collect();
            return Err(RenderError::Gpu(format!(
                "passes {stuck:?} read slots that no earlier pass wrote"
            )));
        };
        done.insert(i);
        order.push(i);
    }
    Ok(order)
}

/// Per-pass wall-clock times of one executed graph.
pub(crate) type PassTimes = Vec<(&'static str, Duration)>;

/// Adds `more` pass times to `times`, summing those of a pass already there.
pub(crate) fn add_times(times: &mut PassTimes, more: PassTimes) {
    for (pass, t) in more {
        match times.iter_mut().find(|(p, _)| *p == pass) {
            Some((_, sum)) => *sum += t,
            None => times.push((pass, t)),
        }
    }
}

/// What one run of the graph records into.
pub(crate) struct GraphRun<'a, S> {
    pub(crate) device: &'a wgpu::Device,
    pub(crate) queue: &'a wgpu::Queue,
    pub(crate) scene: &'a S,
    /// Group 0: frame and media uniforms.
    pub(crate) frame: &'a wgpu::BindGroup,
    /// A target outside the graph (see [`PassContext::external`]).
    pub(crate) external: Option<&'a wgpu::TextureView>,
    pub(crate) size: FrameSize,
    pub(crate) timing: Timing,
}

/// Runs `passes` in dependency order, each in its own submission, and times them as `timing`
/// says: wall clock after `device.poll` per submission, or GPU timestamps resolved at the end.
/// wgpu validation errors of the run are returned as [`RenderError::Gpu`].
pub(crate) fn execute<S>(
    run: &GraphRun<'_, S>,
    pool: &mut TargetPool,
    cache: &mut PipelineCache,
    passes: &[&dyn Pass<S>],
) -> Result<PassTimes> {
    let scope = run.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let times = execute_unscoped(run, pool, cache, passes);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(RenderError::Gpu(e.to_string()));
    }
    times
}

fn execute_unscoped<S>(
    run: &GraphRun<'_, S>,
    pool: &mut TargetPool,
    cache: &mut PipelineCache,
    passes: &[&dyn Pass<S>],
) -> Result<PassTimes> {
    let GraphRun {
        device,
        queue,
        scene,
        frame,
        external,
        size,
        timing,
    } = *run;
    let order = schedule(passes, size, |slot| pool.holds(slot))?;
    for &i in &order {
        for (slot, desc) in passes[i].writes(size) {
            pool.acquire(device, slot, desc);
        }
        let key = passes[i].pipeline_key();
        if let std::collections::hash_map::Entry::Vacant(slot) = cache.pipelines.entry(key) {
            let pipeline = passes[i].create_pipeline(device, slot.key())?;
            slot.insert(pipeline);
        }
    }
    let mut times = Vec::new();
    let timed = timing == Timing::WallClock;
    if timed {
        crate::gpu::util::wait(device)?;
    }
    let query_set = (timing == Timing::GpuTimestamps).then(|| {
        device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("vnm pass timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: 2 * order.len() as u32,
        })
    });
    for (n, &i) in order.iter().enumerate() {
        let pass = passes[i];
        let ctx = PassContext {
            device,
            scene,
            frame,
            targets: pool,
            external,
            size,
            timestamps: query_set.as_ref().map(|q| (q, n as u32)),
        };
        let pipeline = &cache.pipelines[&pass.pipeline_key()];
        let clock = Instant::now();
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some(pass.name()),
        });
        pass.record(&ctx, pipeline, &mut encoder)?;
        queue.submit([encoder.finish()]);
        if timed {
            crate::gpu::util::wait(device)?;
            times.push((pass.name(), clock.elapsed()));
        }
    }
    if let Some(query_set) = &query_set {
        let ticks = read_timestamps(device, queue, query_set, 2 * order.len() as u32)?;
        let period_ns = queue.get_timestamp_period() as f64;
        for (n, &i) in order.iter().enumerate() {
            let ns = ticks[2 * n + 1].saturating_sub(ticks[2 * n]) as f64 * period_ns;
            times.push((passes[i].name(), Duration::from_nanos(ns as u64)));
        }
    }
    Ok(times)
}

/// Resolves `count` timestamps and reads them back (ticks).
fn read_timestamps(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    query_set: &wgpu::QuerySet,
    count: u32,
) -> Result<Vec<u64>> {
    let bytes = count as u64 * 8;
    let resolve = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("vnm timestamp resolve"),
        size: bytes,
        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let raw = crate::gpu::util::read_back(device, queue, "timestamps", bytes, |encoder, out| {
        encoder.resolve_query_set(query_set, 0..count, &resolve, 0);
        encoder.copy_buffer_to_buffer(&resolve, 0, out, 0, bytes);
    })?;
    Ok(bytemuck::pod_collect_to_vec(&raw))
}
