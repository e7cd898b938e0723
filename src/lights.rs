//! The lights of a frame: `vnm render`'s `--light AZ,EL`, `--point-light`, `--spot-light`, else
//! the scene file's lights, else the renderer's default directional light; and a scene file's
//! cameras as the renderer takes them.

use anyhow::{bail, Context};
use glam::Vec3;
use vnm_render::Light;

/// A light with its RGB strength and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NamedLight {
    /// The scene file's name for it, or the flag that gave it.
    pub(crate) name: String,
    /// Where and what kind.
    pub(crate) light: Light,
    /// RGB irradiance (directional) or intensity (point, spot): colour times intensity.
    pub(crate) strength: [f32; 3],
}

/// The numbers of a comma-separated `flag` value, `counts` the lengths accepted (`form`
/// spells them in the message).
fn numbers(flag: &str, form: &str, spec: &str, counts: &[usize]) -> anyhow::Result<Vec<f32>> {
    let values = spec
        .split(',')
        .map(|v| v.trim().parse::<f32>())
        .collect::<Result<Vec<_>, _>>()
        .ok()
        .filter(|v| counts.contains(&v.len()))
        .with_context(|| format!("{flag} {spec}: expected {form}"))?;
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        bail!("{flag} {spec}: {v} is not a finite number");
    }
    Ok(values)
}

/// The strength of intensity `i` in colour `rgb` (each >= 0), or an error naming the flag.
fn strength(flag: &str, spec: &str, i: f32, rgb: [f32; 3]) -> anyhow::Result<[f32; 3]> {
    if i < 0.0 || rgb.iter().any(|c| *c < 0.0) {
        bail!("{flag} {spec}: the intensity and colour must be >= 0");
    }
    Ok(rgb.map(|c| c * i))
}

/// Parses `--point-light X,Y,Z,I[,R,G,B]`.
pub(crate) fn parse_point_light(spec: &str) -> anyhow::Result<NamedLight> {
    let flag = "--point-light";
    let v = numbers(flag, "X,Y,Z,I or X,Y,Z,I,R,G,B", spec, &[4, 7])?;
    let rgb = if v.len() == 7 {
        [v[4], v[5], v[6]]
    } else {
        [1.0; 3]
    };
    Ok(NamedLight {
        name: format!("{flag} {spec}"),
        light: Light::Point {
            position: Vec3::new(v[0], v[1], v[2]),
            range: None,
        },
        strength: strength(flag, spec, v[3], rgb)?,
    })
}

/// Parses `--spot-light X,Y,Z,DX,DY,DZ,I,OUTER_DEG[,INNER_DEG]` (the direction it shines; the
/// inner cone 0° when omitted).
pub(crate) fn parse_spot_light(spec: &str) -> anyhow::Result<NamedLight> {
    let flag = "--spot-light";
    let form = "X,Y,Z,DX,DY,DZ,I,OUTER_DEG or X,Y,Z,DX,DY,DZ,I,OUTER_DEG,INNER_DEG";
    let v = numbers(flag, form, spec, &[8, 9])?;
    let axis = Vec3::new(v[3], v[4], v[5])
        .try_normalize()
        .with_context(|| format!("{flag} {spec}: the direction DX,DY,DZ must not be zero"))?;
    let light = Light::Spot {
        position: Vec3::new(v[0], v[1], v[2]),
        axis,
        inner_deg: v.get(8).copied().unwrap_or(0.0),
        outer_deg: v[7],
        range: None,
    };
    light
        .validate()
        .map_err(|e| anyhow::anyhow!("{flag} {spec}: {e}"))?;
    Ok(NamedLight {
        name: format!("{flag} {spec}"),
        light,
        strength: strength(flag, spec, v[6], [1.0; 3])?,
    })
}

/// A scene file's camera as the renderer takes it.
pub(crate) fn camera_pose(camera: &vnm_bake::SceneCamera) -> vnm_render::CameraPose {
    vnm_render::CameraPose {
        position: Vec3::from(camera.position),
        forward: Vec3::from(camera.forward),
        up: Vec3::from(camera.up),
        yfov_deg: camera.yfov_deg,
    }
}

/// A scene file's light as the renderer takes it.
pub(crate) fn from_scene(light: &vnm_bake::SceneLight) -> NamedLight {
    let v = |a: [f32; 3]| Vec3::from(a);
    let kind = match light.kind {
        vnm_bake::LightKind::Directional { towards } => Light::Directional(v(towards)),
        vnm_bake::LightKind::Point { position } => Light::Point {
            position: v(position),
            range: light.range,
        },
        vnm_bake::LightKind::Spot {
            position,
            axis,
            inner_deg,
            outer_deg,
        } => Light::Spot {
            position: v(position),
            axis: v(axis),
            inner_deg,
            outer_deg,
            range: light.range,
        },
    };
    NamedLight {
        name: light.name.clone(),
        light: kind,
        strength: light.color.map(|c| c * light.intensity),
    }
}

/// The lights the flags ask for, in the order given (`--light` first); empty when none is
/// given.
pub(crate) fn from_flags(
    light: Option<crate::args::AzEl>,
    points: &[String],
    spots: &[String],
) -> anyhow::Result<Vec<NamedLight>> {
    let mut lights = Vec::new();
    if let Some(d) = light {
        lights.push(NamedLight {
            name: "--light".to_owned(),
            light: Light::Directional(d.direction()),
            strength: vnm_render::DEFAULT_IRRADIANCE,
        });
    }
    for spec in points {
        lights.push(parse_point_light(spec)?);
    }
    for spec in spots {
        lights.push(parse_spot_light(spec)?);
    }
    Ok(lights)
}

/// Lights `lights` the frame of `settings`: the first as its light, the rest as its other
/// lights; nothing changes when there are none (the renderer's default light).
pub(crate) fn light(settings: &mut vnm_render::RenderSettings, lights: &[NamedLight]) {
    let Some((first, rest)) = lights.split_first() else {
        return;
    };
    settings.light = first.light;
    settings.irradiance = first.strength;
    settings.extra_lights = rest.iter().map(|l| (l.light, l.strength)).collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_and_spot_flags_parse_and_bad_ones_are_named() {
        let p = parse_point_light("1,2,3,40,1,0.5,0").expect("point");
        assert_eq!(p.strength, [40.0, 20.0, 0.0]);
        assert_eq!(p.light.position(), Some(Vec3::new(1.0, 2.0, 3.0)));
        let s = parse_spot_light("0,4,0,0,-2,0,100,30,10").expect("spot");
        let Light::Spot {
            axis,
            inner_deg,
            outer_deg,
            ..
        } = s.light
        else {
            panic!("{s:?}");
        };
        assert_eq!((axis, inner_deg, outer_deg), (-Vec3::Y, 10.0, 30.0));
        for (bad, says) in [
            ("1,2,3", "expected X,Y,Z,I"),
            ("1,2,3,-4", ">= 0"),
            ("1,2,3,nan", "finite"),
        ] {
            let e = parse_point_light(bad).unwrap_err().to_string();
            assert!(e.contains("--point-light") && e.contains(says), "{e}");
        }
        for (bad, says) in [
            ("0,4,0,0,0,0,100,30", "must not be zero"),
            ("0,4,0,0,-1,0,100,120", "outer"),
            ("0,4,0,0,-1,0,100,30,40", "inner"),
        ] {
            let e = parse_spot_light(bad).unwrap_err().to_string();
            assert!(e.contains("--spot-light") && e.contains(says), "{e}");
        }
    }
}
