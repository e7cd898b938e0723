//! The exact coloured shadow of a translucent object: the transmittance of the light's path
//! through it to a point beyond it, Ft where the light ray first meets its exterior, Ft where
//! the ray from the point towards the light does (the exit), and `exp(-tau)` with tau the
//! per-medium lengths between them traced through its meshes (1 where the ray misses it). The
//! ground twin's shadows and the reference of several objects ([`super::reference_objects`])
//! take it.

use glam::{DVec3, Vec3};

use crate::error::{RenderError, Result};
use crate::model::optics::fresnel_transmittance;
use crate::model::params::FrameParams;

/// One object's exact shadow under one light: its tracers, its media and the light, in its
/// bake frame.
pub(crate) struct ExactShadow<'a> {
    tracer: &'a vnm_bake::MeshTracer,
    exact: vnm_bake::ExactTracer<'a>,
    params: &'a FrameParams,
    radius: f64,
    voxel: f64,
    channels: usize,
}

/// The object's mesh tracer and its channel of each medium: what [`ExactShadow`] borrows.
pub(crate) fn shadow_tracer(
    bake: &vnm_bake::Bake,
) -> Result<(vnm_bake::MeshTracer, Vec<Option<u32>>)> {
    let tracer = vnm_bake::MeshTracer::from_bake(bake)
        .map_err(|e| RenderError::InvalidBake(e.to_string()))?;
    Ok((tracer, bake.channel_of_medium()))
}

impl<'a> ExactShadow<'a> {
    /// The shadow of `bake` (through `tracer` and `channel_of_medium`, [`shadow_tracer`])
    /// with the media and the light of `params`.
    pub(crate) fn new(
        bake: &vnm_bake::Bake,
        (tracer, channel_of_medium): (&'a vnm_bake::MeshTracer, &'a [Option<u32>]),
        params: &'a FrameParams,
    ) -> Self {
        Self {
            tracer,
            exact: vnm_bake::ExactTracer::new(tracer, channel_of_medium),
            params,
            radius: crate::model::view::bounding_sphere(&bake.mesh.positions).1 as f64,
            voxel: bake.grid.voxel_size,
            channels: bake.lut.channels,
        }
    }

    /// Per-medium length buffers of the right size for [`Self::transmittance`].
    pub(crate) fn lengths(&self) -> Vec<f64> {
        vec![0.0; self.channels]
    }

    /// Where the object's placement puts it in the scene.
    pub(crate) fn placement(&self) -> crate::model::opaque::ObjectPlacement {
        self.params.placement
    }

    /// The transmittance of the light's path through the object to point `p` (its bake frame).
    pub(crate) fn transmittance(
        &self,
        p: DVec3,
        lengths: &mut [f64],
        scratch: &mut vnm_bake::TraceScratch,
    ) -> DVec3 {
        let lamp = self.params.lamp;
        let media = &self.params.media;
        let w_l = lamp.towards(p.as_vec3()).as_dvec3();
        let inset = w_l * (1e-4 * self.voxel);
        // A point or spot light: the object must lie between it and the point.
        let reach = lamp.position().map(|l| p.distance(l.as_dvec3()));
        let Some(exit) = self
            .tracer
            .first_hit(p, w_l)
            .filter(|hit| reach.is_none_or(|r| hit.t < r))
        else {
            return DVec3::ONE;
        };
        let above = match reach {
            Some(r) => p + w_l * r,
            None => p + w_l * (exit.t + 4.0 * self.radius),
        };
        let Some(entry) = self.tracer.first_hit(above, -w_l) else {
            return DVec3::ONE;
        };
        let ft = |hit: &vnm_bake::Hit| {
            fresnel_transmittance(
                media.medium[hit.medium as usize].ior,
                hit.normal.dot(w_l) as f32,
            ) as f64
        };
        lengths.iter_mut().for_each(|l| *l = 0.0);
        self.exact
            .lengths(entry.point - inset, exit.point + inset, lengths, scratch);
        let mut tau = DVec3::ZERO;
        for (c, l) in lengths.iter().enumerate() {
            tau += media.channel_sigma_t[c].truncate().as_dvec3() * *l;
        }
        ft(&entry) * ft(&exit) * (-tau).exp()
    }
}

/// The exact transmittance of the light's path through `bake` (under `params`' light and
/// media) to each of `points`: Ft at the light ray's first exterior crossing, Ft where the ray
/// from the point towards the light leaves the object, and `exp(-tau)` between them (1 where
/// the ray misses the object).
pub fn exact_shadows(
    bake: &vnm_bake::Bake,
    params: &FrameParams,
    points: &[Vec3],
) -> Result<Vec<Vec3>> {
    let (tracer, channels) = shadow_tracer(bake)?;
    let shadow = ExactShadow::new(bake, (&tracer, &channels), params);
    let mut lengths = shadow.lengths();
    let mut scratch = vnm_bake::TraceScratch::default();
    Ok(points
        .iter()
        .map(|p| {
            shadow
                .transmittance(p.as_dvec3(), &mut lengths, &mut scratch)
                .as_vec3()
        })
        .collect())
}
