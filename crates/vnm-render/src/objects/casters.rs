//! The coloured shadows between a scene's translucent objects: which caster map layer each
//! object's light writes, and what each object's frame reads of the others'.

use crate::model::caster::CasterSource;
use crate::model::gpu_data::{CasterUniforms, GpuCaster, CASTER_ENTRIES};
use crate::model::limits::MAX_CASTERS;

/// The caster map layer of object `object` of `objects` under light `light`.
pub(crate) fn layer(light: usize, object: usize, objects: usize) -> u32 {
    (light * objects + object) as u32
}

/// What object `here`'s frame reads of the other objects' caster maps: every other object per
/// light, in scene order. `sources[j][k]` is object `j`'s map under light `k`.
pub(crate) fn casters_for(here: usize, sources: &[Vec<CasterSource>]) -> CasterUniforms {
    let mut uniforms = <CasterUniforms as bytemuck::Zeroable>::zeroed();
    let objects = sources.len();
    uniforms.count = objects.saturating_sub(1).min(MAX_CASTERS) as u32;
    let Some(own) = sources.get(here) else {
        return uniforms;
    };
    for (k, own_light) in own.iter().enumerate() {
        let others = (0..objects).filter(|j| *j != here).take(MAX_CASTERS);
        for (i, j) in others.enumerate() {
            let Some(source) = sources[j].get(k) else {
                continue;
            };
            let entry = k * MAX_CASTERS + i;
            if entry >= CASTER_ENTRIES {
                continue;
            }
            let (light_type, light_position, ..) = source.light.uniform_terms();
            uniforms.casters[entry] = GpuCaster {
                caster_from_here: source.placement.object_from_scene()
                    * own_light.placement.scene_from_object(),
                light_from_caster: source.light_from_world,
                light_dir: source.light.towards(glam::Vec3::ZERO),
                layer: layer(k, j, objects),
                light_position,
                light_type,
                side: source.side,
                _pad0: 0,
                _pad1: 0,
                _pad2: 0,
            };
        }
    }
    uniforms
}
