//! Where an object's caster map lies ([`crate::objects`]): what another object's frame needs to
//! find a point's texel in it.

/// Where one light's caster map of an object lies: what another object's frame needs to find
/// a point's texel in it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CasterSource {
    /// The object's placement in the scene (its bake frame from the scene's).
    pub placement: crate::model::opaque::ObjectPlacement,
    /// The light camera of the map, in the object's bake frame.
    pub light_from_world: glam::Mat4,
    /// The light in the object's bake frame.
    pub light: crate::model::light::Light,
    /// The map's side, texels (from the corner of its layer).
    pub side: u32,
}
