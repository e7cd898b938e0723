//! The scene's lights (DESIGN §9): KHR_lights_punctual's directional, point and spot lights,
//! placed in scene space. Lights are not baked: the renderer reads them every frame, so a bake
//! does not depend on them.

/// A light of the scene: not baked, the renderer reads it every frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneLight {
    /// Its name (the glTF light's or node's name, the TOML `name`, else "light N", N from 0).
    pub name: String,
    /// What kind of light and where.
    pub kind: LightKind,
    /// Linear RGB colour, each component finite and >= 0 (glTF `color`, default `[1, 1, 1]`).
    pub color: [f32; 3],
    /// Directional: illuminance in lux; point and spot: luminous intensity in candela (glTF
    /// units). Finite and >= 0.
    pub intensity: f32,
    /// Distance past which the light is cut off (glTF `range`), None: no cut-off. Finite and
    /// positive when given.
    pub range: Option<f32>,
}

/// The kind of a [`SceneLight`], placed in scene space (node transforms applied).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Parallel light.
    Directional {
        /// The unit vector from the scene towards the light (the opposite of the direction
        /// light travels; glTF: the node's +Z).
        towards: [f32; 3],
    },
    /// Light from one point.
    Point {
        /// Where the light is.
        position: [f32; 3],
    },
    /// A cone of light from `position` along `axis`: full intensity within `inner_deg` of the
    /// axis, none past `outer_deg`, `0 <= inner_deg <= outer_deg <= 90`, `outer_deg > 0`
    /// (KHR_lights_punctual's cone, in degrees; equal angles are a hard-edged cone).
    Spot {
        /// Where the light is.
        position: [f32; 3],
        /// The unit vector light travels along (glTF: the node's -Z).
        axis: [f32; 3],
        /// Half-angle of the cone of full intensity, degrees.
        inner_deg: f32,
        /// Half-angle past which no light goes, degrees.
        outer_deg: f32,
    },
}

/// The default name of the `index`th light of a scene (from 0) that has none.
pub(crate) fn default_light_name(index: usize) -> String {
    format!("light {index}")
}

impl SceneLight {
    /// Checks what the renderer relies on: a finite colour and intensity >= 0, a finite positive
    /// range when given, a finite position, a finite non-zero direction or axis, and a spot's
    /// cone with `0 <= inner_deg <= outer_deg <= 90` and `outer_deg > 0`. The message names the
    /// light (`light "lamp": ...`) and the problem.
    pub fn validate(&self) -> Result<(), String> {
        let what = format!("light \"{}\"", self.name);
        let bad = |problem: String| Err(format!("{what}: {problem}"));
        if let Some(c) = self.color.iter().find(|c| !c.is_finite() || **c < 0.0) {
            return bad(format!("color component {c} must be finite and >= 0"));
        }
        if !self.intensity.is_finite() || self.intensity < 0.0 {
            return bad(format!(
                "intensity {} must be finite and >= 0",
                self.intensity
            ));
        }
        if let Some(range) = self.range {
            if !range.is_finite() || range <= 0.0 {
                return bad(format!("range {range} must be finite and > 0"));
            }
        }
        let finite = |v: [f32; 3]| v.iter().all(|c| c.is_finite());
        let direction = |key: &str, v: [f32; 3]| {
            if !finite(v) || v == [0.0; 3] {
                Err(format!("{what}: {key} {v:?} must be finite and non-zero"))
            } else {
                Ok(())
            }
        };
        let position = |v: [f32; 3]| {
            if finite(v) {
                Ok(())
            } else {
                Err(format!("{what}: position {v:?} must be finite"))
            }
        };
        match self.kind {
            // Named as written: the direction light travels (TOML `direction`, glTF -Z).
            LightKind::Directional { towards } => direction("direction", towards.map(|c| 0.0 - c)),
            LightKind::Point { position: p } => position(p),
            LightKind::Spot {
                position: p,
                axis,
                inner_deg,
                outer_deg,
            } => {
                position(p)?;
                direction("axis", axis)?;
                if !outer_deg.is_finite() || outer_deg <= 0.0 || outer_deg > 90.0 {
                    return bad(format!(
                        "spot outer angle {outer_deg} degrees must be in (0, 90]"
                    ));
                }
                if !inner_deg.is_finite() || inner_deg < 0.0 || inner_deg > outer_deg {
                    return bad(format!(
                        "spot inner angle {inner_deg} degrees must be in [0, outer angle \
                         {outer_deg}]"
                    ));
                }
                Ok(())
            }
        }
    }

    /// Scales a valid light's direction or axis (see [`SceneLight::validate`]) to unit length.
    pub(crate) fn normalize(&mut self) {
        match &mut self.kind {
            LightKind::Directional { towards: v } | LightKind::Spot { axis: v, .. } => {
                *v = scaled_unit(*v);
            }
            LightKind::Point { .. } => {}
        }
    }
}

/// `v` over its length, computed in f64 so that tiny or huge (but finite, non-zero) vectors
/// keep their direction; a negative zero (from `-direction`) becomes 0.
fn scaled_unit(v: [f32; 3]) -> [f32; 3] {
    let d = glam::Vec3::from(v).as_dvec3();
    (d / d.length()).as_vec3().to_array().map(|c| c + 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spot(inner_deg: f32, outer_deg: f32) -> SceneLight {
        SceneLight {
            name: "lamp".into(),
            kind: LightKind::Spot {
                position: [0.0; 3],
                axis: [0.0, -2.0, 0.0],
                inner_deg,
                outer_deg,
            },
            color: [1.0; 3],
            intensity: 1.0,
            range: None,
        }
    }

    #[test]
    fn cones_follow_khr_lights_punctual() {
        assert_eq!(spot(0.0, 90.0).validate(), Ok(()));
        assert_eq!(spot(30.0, 30.0).validate(), Ok(()), "a hard edge");
        for (inner, outer, needle) in [
            (0.0, 0.0, "outer angle 0"),
            (0.0, 91.0, "outer angle 91"),
            (40.0, 30.0, "inner angle 40"),
            (-1.0, 30.0, "inner angle -1"),
            (f32::NAN, 30.0, "inner angle NaN"),
        ] {
            let e = spot(inner, outer).validate().unwrap_err();
            assert!(
                e.starts_with("light \"lamp\": ") && e.contains(needle),
                "{e}"
            );
        }
    }

    #[test]
    fn directions_normalise_even_when_tiny() {
        let mut light = spot(0.0, 45.0);
        light.normalize();
        assert!(matches!(light.kind, LightKind::Spot { axis, .. } if axis == [0.0, -1.0, 0.0]));
        light.kind = LightKind::Directional {
            towards: [0.0, 1e-30, -1e-30],
        };
        assert_eq!(light.validate(), Ok(()));
        light.normalize();
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let LightKind::Directional { towards } = light.kind else {
            unreachable!()
        };
        assert!((towards[1] - h).abs() < 1e-6 && (towards[2] + h).abs() < 1e-6);
        light.kind = LightKind::Directional {
            towards: [-0.0, 2.0, -0.0],
        };
        light.normalize();
        let LightKind::Directional { towards } = light.kind else {
            unreachable!()
        };
        let bits = |v: [f32; 3]| v.map(f32::to_bits);
        assert_eq!(bits(towards), bits([0.0, 1.0, 0.0]), "no negative zeros");
        light.kind = LightKind::Directional {
            towards: [0.0, -0.0, 0.0],
        };
        let e = light.validate().unwrap_err();
        assert!(e.contains("direction") && e.contains("non-zero"), "{e}");
    }
}
