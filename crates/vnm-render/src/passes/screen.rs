//! What the screen-space compute passes (gather, reflect, environment, ground, and the light-map
//! coverage pass) share: one kernel dispatched in 8x8 tiles over its first output (the frame, or
//! the coverage map), with the frame uniforms as group 0, the bake as group
//! 1 for the kernels that read it, and the pass's own targets last (a [`BindGroupDecl`] whose
//! slots the graph schedules). A pass names its kernel in a [`ScreenKernel`] and implements
//! [`ScreenPass`] for what it adds: the resources of its rows that are not graph targets
//! (uniforms, textures from outside the graph) and anything to record before the dispatch. The
//! [`Pass`] methods follow from that.

use crate::error::Result;
use crate::graph::{Pass, PassContext};
use crate::program::bindings::{BindGroupDecl, Binding};
use crate::program::pipelines::{Pipeline, PipelineKey};
use crate::program::slots::TargetDesc;
use crate::program::slots::{FrameSize, Slot};
use crate::scene_gpu::SceneGpu;

/// Side of the square workgroup every screen kernel declares (`@workgroup_size(8, 8)`).
const TILE: u32 = 8;

/// One screen-space compute kernel: its shader, layouts and the slots its targets read and
/// write.
pub(crate) struct ScreenKernel {
    name: &'static str,
    key: PipelineKey,
    /// Group 0 (the frame), then group 1 (the bake) when the kernel reads it.
    leading: Vec<wgpu::BindGroupLayout>,
    targets: BindGroupDecl,
    targets_layout: wgpu::BindGroupLayout,
    reads: Vec<Slot>,
    /// The slot whose extent the dispatch covers: the first the kernel writes.
    extent_of: Option<Slot>,
}

impl ScreenKernel {
    /// The kernel `entry` of `shader`, named `name` in timings and labels, binding the frame
    /// (`frame_layout`), the bake where `scene_layout` is given, and `targets` after them.
    pub(crate) fn new(
        device: &wgpu::Device,
        name: &'static str,
        (shader, entry): (&'static str, &'static [&'static str]),
        frame_layout: &wgpu::BindGroupLayout,
        scene_layout: Option<&wgpu::BindGroupLayout>,
        targets: BindGroupDecl,
    ) -> Self {
        let leading: Vec<_> = std::iter::once(frame_layout)
            .chain(scene_layout)
            .cloned()
            .collect();
        debug_assert_eq!(
            targets.group as usize,
            leading.len(),
            "{name}: its targets' group must follow the frame and bake groups"
        );
        Self {
            name,
            key: PipelineKey::compute(shader, entry),
            leading,
            reads: targets.read_slots(),
            extent_of: targets.written_slots().first().copied(),
            targets_layout: targets.create_layout(device),
            targets,
        }
    }
}

/// A pass that is one [`ScreenKernel`]; [`Pass`] is implemented for every such pass.
pub(crate) trait ScreenPass {
    /// The kernel.
    fn kernel(&self) -> &ScreenKernel;

    /// The resource bound to `binding`, a row of the targets group that is not a graph target;
    /// `None` leaves it unbound (recording then fails, naming the row).
    fn resource<'r>(
        &'r self,
        ctx: &'r PassContext<'_, SceneGpu>,
        binding: &Binding,
    ) -> Option<wgpu::BindingResource<'r>> {
        let _ = (ctx, binding);
        None
    }

    /// Recorded before the kernel's compute pass (e.g. clearing a counter); fails when the
    /// pass cannot run.
    fn before_dispatch(
        &self,
        ctx: &PassContext<'_, SceneGpu>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        let _ = (ctx, encoder);
        Ok(())
    }
}

impl<T: ScreenPass> Pass<SceneGpu> for T {
    fn name(&self) -> &'static str {
        self.kernel().name
    }

    fn reads(&self) -> &[Slot] {
        &self.kernel().reads
    }

    fn writes(&self, size: FrameSize) -> Vec<(Slot, TargetDesc)> {
        self.kernel().targets.output_targets(size)
    }

    fn pipeline_key(&self) -> PipelineKey {
        self.kernel().key.clone()
    }

    fn create_pipeline(&self, device: &wgpu::Device, key: &PipelineKey) -> Result<Pipeline> {
        let kernel = self.kernel();
        let layouts: Vec<_> = kernel
            .leading
            .iter()
            .chain([&kernel.targets_layout])
            .collect();
        crate::program::pipelines::compute_pipeline(device, key, &layouts)
    }

    fn record(
        &self,
        ctx: &PassContext<'_, SceneGpu>,
        pipeline: &Pipeline,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        let kernel = self.kernel();
        let pipeline = pipeline.compute(kernel.name)?;
        self.before_dispatch(ctx, encoder)?;
        let resources = ctx.resources(&kernel.targets, |b| self.resource(ctx, b))?;
        let targets = kernel
            .targets
            .create_group(ctx.device, &kernel.targets_layout, resources);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(kernel.name),
            timestamp_writes: ctx.compute_timestamps(),
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, ctx.frame, &[]);
        if kernel.leading.len() > 1 {
            pass.set_bind_group(1, ctx.scene.bind_group(), &[]);
        }
        pass.set_bind_group(kernel.targets.group, &targets, &[]);
        // Over the first output's extent (the output image, or the coverage map's blocks).
        let (width, height) = kernel
            .extent_of
            .map_or((ctx.size.width, ctx.size.height), |s| {
                s.compute_extent(ctx.size)
            });
        pass.dispatch_workgroups(width.div_ceil(TILE), height.div_ceil(TILE), 1);
        Ok(())
    }
}
