//! A raster pass over the exterior mesh, the opaque surfaces or both, with colour targets and
//! depth: the shared shape of the light, light-exit, camera and shadow passes.

use crate::error::Result;
use crate::graph::{Pass, PassContext};
use crate::model::gpu_data::GpuVertex;
use crate::model::limits::SENTINEL;
use crate::program::bindings::BindGroupDecl;
use crate::program::pipelines::{Pipeline, PipelineKey};
use crate::program::slots::TargetDesc;
use crate::program::slots::{FrameSize, Slot};
use crate::scene_gpu::SceneGpu;

/// One colour target: its slot (which gives its format) and clear value.
pub(crate) struct ColourTarget {
    pub(crate) slot: Slot,
    pub(crate) clear: f64,
}

/// Which size a raster pass's targets follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Extent {
    /// The output image.
    Output,
    /// The light maps.
    LightMap,
    /// The opaque surfaces' shadow map.
    ShadowMap,
}

/// What a raster pass draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Draws {
    /// The translucent object's exterior triangles.
    pub(crate) exterior: bool,
    /// Instances of the opaque surfaces' triangles: 0 (none), 1, or one per face of a point
    /// light's cube shadow map (`instance_index` picks the face).
    pub(crate) opaque: u32,
}

/// A raster pass of the exterior triangles, the opaque surfaces' or both.
pub(crate) struct SurfacePass {
    pub(crate) name: &'static str,
    pub(crate) shader: &'static str,
    pub(crate) entries: &'static [&'static str],
    pub(crate) colours: Vec<ColourTarget>,
    pub(crate) depth: Slot,
    pub(crate) extent: Extent,
    pub(crate) draws: Draws,
    /// Groups 0 (frame) and 1 (scene).
    pub(crate) layouts: [wgpu::BindGroupLayout; 2],
    /// Group 2 where the pass reads graph targets, with its layout and the slots it reads.
    pub(crate) targets: Option<SurfaceTargets>,
}

/// Group 2 of a raster pass: graph targets it reads.
pub(crate) struct SurfaceTargets {
    decl: BindGroupDecl,
    layout: wgpu::BindGroupLayout,
    reads: Vec<Slot>,
}

impl SurfaceTargets {
    /// The group `decl` (group 2, rows of [`crate::program::bindings::BindingKind::Target`]).
    pub(crate) fn new(device: &wgpu::Device, decl: BindGroupDecl) -> Self {
        debug_assert_eq!(
            decl.group, 2,
            "{}: a raster pass's targets are group 2",
            decl.include
        );
        Self {
            layout: decl.create_layout(device),
            reads: decl.read_slots(),
            decl,
        }
    }
}

/// Clear value of surface-id targets.
pub(crate) const CLEAR_ID: f64 = SENTINEL as f64;

impl Pass<SceneGpu> for SurfacePass {
    fn name(&self) -> &'static str {
        self.name
    }

    fn reads(&self) -> &[Slot] {
        self.targets.as_ref().map_or(&[], |t| &t.reads)
    }

    fn writes(&self, size: FrameSize) -> Vec<(Slot, TargetDesc)> {
        let (w, h) = match self.extent {
            Extent::Output => (size.width, size.height),
            Extent::LightMap => (size.light_map, size.light_map),
            Extent::ShadowMap => (size.shadow_map, size.shadow_map),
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
        let layouts: Vec<_> = self
            .layouts
            .iter()
            .chain(self.targets.as_ref().map(|t| &t.layout))
            .collect();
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
        let views = self
            .colours
            .iter()
            .map(|c| Ok(&ctx.targets.get(c.slot)?.view))
            .collect::<Result<Vec<_>>>()?;
        let targets = match &self.targets {
            Some(t) => {
                let resources = ctx.resources(&t.decl, |_| None)?;
                Some(t.decl.create_group(ctx.device, &t.layout, resources))
            }
            None => None,
        };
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
        if let Some(group) = &targets {
            pass.set_bind_group(2, group, &[]);
        }
        if self.draws.exterior {
            ctx.scene.draw_exterior(&mut pass);
        }
        if self.draws.opaque > 0 {
            ctx.scene.draw_opaque(&mut pass, self.draws.opaque);
        }
        Ok(())
    }
}
