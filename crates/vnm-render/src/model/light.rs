//! The light a frame is lit by: directional, point or spot (the three of KHR_lights_punctual),
//! how much of its intensity reaches a point ([`Light::falloff`]) and its uniforms. Mirrored by
//! `towards_light` and `light_falloff` in shaders/common.wgsl.
//!
//! A directional light's RGB strength ([`crate::RenderSettings::irradiance`]) is the irradiance
//! on a surface facing it; a point or spot light's is its intensity, the irradiance a surface
//! facing it receives at unit distance. The falloff is glTF's: `1/d²`, times
//! `clamp(1 - (d/range)⁴, 0, 1)²` when the light has a range, times a spot's cone,
//! `clamp((cos θ - cos outer) / (cos inner - cos outer), 0, 1)²` with θ the angle from its axis.

use glam::Vec3;

/// `FrameUniforms::light_type` of a directional light.
pub const LIGHT_DIRECTIONAL: u32 = 0;
/// `FrameUniforms::light_type` of a point light.
pub const LIGHT_POINT: u32 = 1;
/// `FrameUniforms::light_type` of a spot light.
pub const LIGHT_SPOT: u32 = 2;

/// The light of a frame, in scene units and the scene's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Parallel light from the unit direction given (from the scene towards the light).
    Directional(Vec3),
    /// Light from one point.
    Point {
        /// Where the light is.
        position: Vec3,
        /// Distance past which it gives no light (glTF `range`); `None`: no cut-off.
        range: Option<f32>,
    },
    /// A cone of light from one point.
    Spot {
        /// Where the light is.
        position: Vec3,
        /// Unit direction the light shines along (the cone's axis).
        axis: Vec3,
        /// Half-angle of full intensity, degrees.
        inner_deg: f32,
        /// Half-angle past which there is no light, degrees (at most 90).
        outer_deg: f32,
        /// Distance past which it gives no light; `None`: no cut-off.
        range: Option<f32>,
    },
}

impl Default for Light {
    /// The renderer's default: directional, from azimuth 200°, elevation 30°.
    fn default() -> Self {
        Self::Directional(crate::model::view::direction_from_az_el(200.0, 30.0))
    }
}

/// The cone of a spot light in the form the shaders use: `clamp(cos θ * scale + offset, 0, 1)²`.
fn cone_terms(inner_deg: f32, outer_deg: f32) -> (f32, f32) {
    let (cos_inner, cos_outer) = (inner_deg.to_radians().cos(), outer_deg.to_radians().cos());
    let scale = 1.0 / (cos_inner - cos_outer).max(1e-3);
    (scale, -cos_outer * scale)
}

impl Light {
    /// The light's name for messages and stats: "directional", "point" or "spot".
    pub fn type_name(&self) -> &'static str {
        match self {
            Self::Directional(_) => "directional",
            Self::Point { .. } => "point",
            Self::Spot { .. } => "spot",
        }
    }

    /// `FrameUniforms::light_type`.
    pub fn type_index(&self) -> u32 {
        match self {
            Self::Directional(_) => LIGHT_DIRECTIONAL,
            Self::Point { .. } => LIGHT_POINT,
            Self::Spot { .. } => LIGHT_SPOT,
        }
    }

    /// Where a point or spot light is; `None` for a directional light.
    pub fn position(&self) -> Option<Vec3> {
        match self {
            Self::Directional(_) => None,
            Self::Point { position, .. } | Self::Spot { position, .. } => Some(*position),
        }
    }

    /// A spot's axis (where it shines); `None` for the others.
    pub fn axis(&self) -> Option<Vec3> {
        match self {
            Self::Spot { axis, .. } => Some(*axis),
            _ => None,
        }
    }

    /// A spot's cone half-angles `[inner, outer]`, degrees; `None` for the others.
    pub fn cone_deg(&self) -> Option<[f32; 2]> {
        match self {
            Self::Spot {
                inner_deg,
                outer_deg,
                ..
            } => Some([*inner_deg, *outer_deg]),
            _ => None,
        }
    }

    /// A point or spot light's cut-off distance; `None` for none and for a directional light.
    pub fn range(&self) -> Option<f32> {
        match self {
            Self::Directional(_) => None,
            Self::Point { range, .. } | Self::Spot { range, .. } => *range,
        }
    }

    /// The light with its points mapped by `point` and its directions by `direction` (into
    /// another frame).
    pub fn placed(&self, point: impl Fn(Vec3) -> Vec3, direction: impl Fn(Vec3) -> Vec3) -> Self {
        match *self {
            Self::Directional(d) => Self::Directional(direction(d)),
            Self::Point { position, range } => Self::Point {
                position: point(position),
                range,
            },
            Self::Spot {
                position,
                axis,
                inner_deg,
                outer_deg,
                range,
            } => Self::Spot {
                position: point(position),
                axis: direction(axis),
                inner_deg,
                outer_deg,
                range,
            },
        }
    }

    /// Unit vector from `x` towards the light.
    pub fn towards(&self, x: Vec3) -> Vec3 {
        match *self {
            Self::Directional(d) => d,
            _ => (self.position().unwrap_or_default() - x).normalize_or(Vec3::Y),
        }
    }

    /// The share of the light's strength reaching `x` on a surface facing it: 1 for a
    /// directional light; the inverse square, range window and cone of a point or spot light
    /// (module docs). Mirrors `light_falloff` in shaders/common.wgsl.
    pub fn falloff(&self, x: Vec3) -> f32 {
        let (position, range) = match self {
            Self::Directional(_) => return 1.0,
            Self::Point { position, range }
            | Self::Spot {
                position, range, ..
            } => (*position, *range),
        };
        let d = position - x;
        let d2 = d.length_squared().max(1e-12);
        let mut f = 1.0 / d2;
        if let Some(range) = range {
            let r = d2 / (range * range);
            let w = (1.0 - r * r).clamp(0.0, 1.0);
            f *= w * w;
        }
        if let Self::Spot {
            axis,
            inner_deg,
            outer_deg,
            ..
        } = self
        {
            let (scale, offset) = cone_terms(*inner_deg, *outer_deg);
            let cos = axis.dot(-d / d2.sqrt());
            let a = (cos * scale + offset).clamp(0.0, 1.0);
            f *= a * a;
        }
        f
    }

    /// How high `x` lies towards the light (mirrors `light_height` in shaders/common.wgsl):
    /// its distance along a directional light's direction, minus its distance from a point or
    /// spot light.
    pub fn height(&self, x: Vec3) -> f32 {
        match *self {
            Self::Directional(d) => x.dot(d),
            _ => -x.distance(self.position().unwrap_or_default()),
        }
    }

    /// The shadow map's bias at `x` for `FrameUniforms::shadow_bias` = `bias` (mirrors
    /// `shadow_bias_at`): world units under a directional light, per unit distance from a
    /// point or spot light.
    pub fn shadow_bias_at(&self, bias: f32, x: Vec3) -> f32 {
        match self.position() {
            None => bias,
            Some(p) => bias * x.distance(p),
        }
    }

    /// Checks the light; the message says what is wrong with it.
    pub fn validate(&self) -> Result<(), String> {
        let unit = |what: &str, d: Vec3| {
            if !d.is_finite() || (d.length() - 1.0).abs() > 1e-3 {
                Err(format!("{what} {d} is not a unit vector"))
            } else {
                Ok(())
            }
        };
        let place = |p: Vec3| {
            if p.is_finite() {
                Ok(())
            } else {
                Err(format!("position {p} is not finite"))
            }
        };
        let range = |r: Option<f32>| match r {
            Some(r) if !(r.is_finite() && r > 0.0) => {
                Err(format!("range {r} must be finite and > 0"))
            }
            _ => Ok(()),
        };
        match *self {
            Self::Directional(d) => unit("direction", d),
            Self::Point { position, range: r } => place(position).and(range(r)),
            Self::Spot {
                position,
                axis,
                inner_deg,
                outer_deg,
                range: r,
            } => {
                place(position)?;
                unit("axis", axis)?;
                range(r)?;
                if !(outer_deg.is_finite() && outer_deg > 0.0 && outer_deg <= 90.0) {
                    return Err(format!("outer cone angle {outer_deg}° must be in (0, 90]"));
                }
                if !(inner_deg.is_finite() && inner_deg >= 0.0 && inner_deg <= outer_deg) {
                    return Err(format!(
                        "inner cone angle {inner_deg}° must be in [0, outer {outer_deg}°]"
                    ));
                }
                Ok(())
            }
        }
    }

    /// The light's part of the frame uniforms: `(light_type, position, spot_axis, spot_scale,
    /// spot_offset, range)`, range 0 for none.
    pub(crate) fn uniform_terms(&self) -> (u32, Vec3, Vec3, f32, f32, f32) {
        let (scale, offset) = self
            .cone_deg()
            .map_or((0.0, 0.0), |[inner, outer]| cone_terms(inner, outer));
        (
            self.type_index(),
            self.position().unwrap_or_default(),
            self.axis().unwrap_or_default(),
            scale,
            offset,
            self.range().unwrap_or(0.0),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_light_falls_off_as_the_inverse_square() {
        let light = Light::Point {
            position: Vec3::new(0.0, 2.0, 0.0),
            range: None,
        };
        assert_eq!(light.falloff(Vec3::new(0.0, 1.0, 0.0)), 1.0);
        assert!((light.falloff(Vec3::new(0.0, 0.0, 0.0)) - 0.25).abs() < 1e-7);
        assert!(light.towards(Vec3::ZERO).distance(Vec3::Y) < 1e-7);
    }

    #[test]
    fn a_range_cuts_the_light_off() {
        let light = Light::Point {
            position: Vec3::ZERO,
            range: Some(2.0),
        };
        assert_eq!(light.falloff(Vec3::new(2.0, 0.0, 0.0)), 0.0);
        assert_eq!(light.falloff(Vec3::new(3.0, 0.0, 0.0)), 0.0);
        // (1 - (1/2)^4)^2 at d = 1.
        let w = (1.0f32 - 1.0 / 16.0).powi(2);
        assert!((light.falloff(Vec3::X) - w).abs() < 1e-6);
    }

    #[test]
    fn a_spot_gives_nothing_outside_its_cone_and_all_inside_its_inner_cone() {
        let light = Light::Spot {
            position: Vec3::new(0.0, 1.0, 0.0),
            axis: -Vec3::Y,
            inner_deg: 20.0,
            outer_deg: 30.0,
            range: None,
        };
        let at = |deg: f32| {
            let t = deg.to_radians();
            light.falloff(Vec3::new(t.sin(), 1.0 - t.cos(), 0.0))
        };
        assert!((at(0.0) - 1.0).abs() < 1e-6);
        assert!((at(19.0) - 1.0).abs() < 1e-6);
        assert!(at(25.0) > 0.0 && at(25.0) < 1.0);
        assert_eq!(at(31.0), 0.0);
        assert_eq!(at(80.0), 0.0);
    }

    #[test]
    fn bad_lights_are_named() {
        let spot = |inner_deg, outer_deg| Light::Spot {
            position: Vec3::ZERO,
            axis: Vec3::Y,
            inner_deg,
            outer_deg,
            range: None,
        };
        assert!(spot(40.0, 30.0).validate().unwrap_err().contains("inner"));
        assert!(spot(0.0, 120.0).validate().unwrap_err().contains("outer"));
        assert!(spot(f32::NAN, 30.0).validate().is_err());
        assert!(Light::Directional(Vec3::ZERO).validate().is_err());
        let far = Light::Point {
            position: Vec3::splat(f32::INFINITY),
            range: None,
        };
        assert!(far.validate().unwrap_err().contains("position"));
        let ranged = Light::Point {
            position: Vec3::ZERO,
            range: Some(-1.0),
        };
        assert!(ranged.validate().unwrap_err().contains("range"));
        assert!(Light::default().validate().is_ok());
    }
}
