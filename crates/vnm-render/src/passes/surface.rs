//! A raster pass over the exterior mesh with three colour targets and depth: the shared shape of
//! the light pass and the camera pass.

use crate::error::Result;
use crate::graph::{Pass, PassContext};
use crate::model::gpu_data::GpuVertex;
use crate::model::limits::SENTINEL;
use crate::program::pipelines::{Pipeline, PipelineKey};
use crate::program::slots::TargetDesc;
use crate::program::slots::{FrameSize, Slot};
use crate::scene_gpu::SceneGpu;

/// One colour target: its slot (which gives its format) and clear value.
pub(crate) struct ColourTarget {
    pub(crate) slot: Slot,
    pub(crate) clear: f64,
}

/// A raster pass of the exterior triangles.
pub(crate) struct SurfacePass {
    pub(crate) name: &'static str,
    pub(crate) shader: &'static str,
    pub(crate) entries: &'static [&'static str],
    pub(crate) colours: [ColourTarget; 3],
    pub(crate) depth: Slot,
    /// Whether the targets follow the light-map size (else the output size).
    pub(crate) light_sized: bool,
    /// Groups 0 (frame) and 1 (scene).
    pub(crate) layouts: [wgpu::BindGroupLayout; 2],
}

/// Clear value of surface-id targets.
pub(crate) const CLEAR_ID: f64 = SENTINEL as f64;

impl Pass<SceneGpu> for SurfacePass {
    fn name(&self) -> &'static str {
        self.name
    }

    fn reads(&self) -> &[Slot] {
        &[]
    }

    fn writes(&self, size: FrameSize) -> Vec<(Slot, TargetDesc)> {
        let (w, h) = if self.light_sized {
            (size.light_map, size.light_map)
        } else {
            (size.width, size.height)
        };
        self.colours
            .iter()
            .map(|c| c.slot)
            .chain([self.depth])
            .map(|slot| (slot, TargetDesc::attachment(w, h, slot)))
            .collect()
    }

    fn pipeline_key(&self) -> PipelineKey {
        PipelineKey {
            shader: self.shader,
            entries: self.entries,
            color_formats: self.colours.iter().map(|c| c.slot.format()).collect(),
            depth_format: Some(self.depth.format()),
        }
    }

    fn create_pipeline(&self, device: &wgpu::Device, key: &PipelineKey) -> Result<Pipeline> {
        let layouts = [&self.layouts[0], &self.layouts[1]];
        crate::program::pipelines::render_pipeline(
            device,
            key,
            &layouts,
            &[Some(GpuVertex::LAYOUT)],
        )
    }

    fn record(
        &self,
        ctx: &PassContext<'_, SceneGpu>,
        pipeline: &Pipeline,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        let pipeline = pipeline.render(self.name)?;
        let views = [
            &ctx.targets.get(self.colours[0].slot)?.view,
            &ctx.targets.get(self.colours[1].slot)?.view,
            &ctx.targets.get(self.colours[2].slot)?.view,
        ];
        let attachments: Vec<_> = self
            .colours
            .iter()
            .zip(views)
            .map(|(c, view)| {
                Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: c.clear,
                            g: 0.0,
                            b: 0.0,
                            a: 0.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })
            })
            .collect();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(self.name),
            color_attachments: &attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &ctx.targets.get(self.depth)?.view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: ctx.render_timestamps(),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, ctx.frame, &[]);
        pass.set_bind_group(1, ctx.scene.bind_group(), &[]);
        ctx.scene.draw_exterior(&mut pass);
        Ok(())
    }
}
