//! Scripted changes for tests and docs: `--set KEY=VALUE`, applied to the controls and the
//! camera exactly as the side panel would change them.

use vnm_render::{DisplayMode, Method};

use super::controls::{Compare, Controls};
use super::orbit::OrbitCamera;

/// The keys `--set` accepts.
pub(crate) const HELP: &str = "\
Keys of `vnm view --set KEY=VALUE` (applied before frame --set-frame):
  medium.NAME.density=F        extinction of the largest channel, per scene unit
  medium.NAME.colour=R,G,B     relative extinction per channel (scaled so the largest is 1)
  medium.NAME.sigma_t=R,G,B    extinction per channel, per scene unit
  medium.NAME.ior=F            index of refraction
  light.azimuth=DEG  light.elevation=DEG  light.intensity=F  light.colour=R,G,B
  camera.azimuth=DEG camera.elevation=DEG camera.zoom=F
  method=vnm|tsm|raymarch      compare=off|raymarch|reference
  view=radiance|irradiance|vnm|ids|tau
  taps=N  radius=F (world units)  light_map=N  exposure=EV  render_scale=F";

/// One parsed `KEY=VALUE`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Assignment {
    /// The key as given.
    pub(crate) key: String,
    /// The value as given.
    pub(crate) value: String,
}

/// Parses `KEY=VALUE` (clap value parser); the key and value are checked by [`apply`].
pub(crate) fn parse_assignment(s: &str) -> Result<Assignment, String> {
    let (key, value) = s
        .split_once('=')
        .ok_or_else(|| format!("{s}: expected KEY=VALUE (see vnm view --help-set)"))?;
    let a = Assignment {
        key: key.trim().to_string(),
        value: value.trim().to_string(),
    };
    // Check everything that does not depend on the scene now.
    let mut controls = dummy_controls();
    match apply(&a, &mut controls, &mut OrbitCamera::default()) {
        Err(e) if !a.key.starts_with("medium.") => Err(e),
        _ => Ok(a),
    }
}

fn dummy_controls() -> Controls {
    Controls {
        media: Vec::new(),
        light_azimuth_deg: 0.0,
        light_elevation_deg: 0.0,
        light_intensity: 1.0,
        light_colour: [1.0; 3],
        method: Method::Vnm,
        compare: Compare::Off,
        taps: 1,
        radius: 0.0,
        light_map: 1,
        exposure_ev: 0.0,
        view: DisplayMode::Radiance,
        difference_scale: 0.1,
        tau_max: 1.0,
        render_scale: 1.0,
        reference_size: 8,
        reference_taps: 1,
        timed: false,
        continuous: false,
    }
}

fn number(a: &Assignment) -> Result<f32, String> {
    a.value
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("{}: \"{}\" is not a finite number", a.key, a.value))
}

fn integer(a: &Assignment, range: std::ops::RangeInclusive<u32>) -> Result<u32, String> {
    a.value
        .parse::<u32>()
        .ok()
        .filter(|v| range.contains(v))
        .ok_or_else(|| {
            format!(
                "{}: \"{}\" is not an integer in {}..={}",
                a.key,
                a.value,
                range.start(),
                range.end()
            )
        })
}

fn rgb(a: &Assignment) -> Result<[f32; 3], String> {
    let parts: Vec<f32> = a
        .value
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{}: \"{}\": {e}", a.key, a.value))?;
    match parts[..] {
        [r, g, b] if [r, g, b].iter().all(|c| c.is_finite() && *c >= 0.0) => Ok([r, g, b]),
        _ => Err(format!(
            "{}: \"{}\" is not three finite numbers >= 0 (R,G,B)",
            a.key, a.value
        )),
    }
}

fn non_negative(a: &Assignment) -> Result<f32, String> {
    let v = number(a)?;
    if v < 0.0 {
        return Err(format!("{}: {v} must be >= 0", a.key));
    }
    Ok(v)
}

/// Applies `a` to the controls and camera; an unknown key, medium or value is an error that
/// names it.
pub(crate) fn apply(
    a: &Assignment,
    controls: &mut Controls,
    camera: &mut OrbitCamera,
) -> Result<(), String> {
    if let Some(rest) = a.key.strip_prefix("medium.") {
        let (name, field) = rest
            .rsplit_once('.')
            .ok_or_else(|| format!("{}: expected medium.NAME.FIELD", a.key))?;
        let names: Vec<String> = controls.media.iter().map(|m| m.name.clone()).collect();
        let m = controls.medium_mut(name).ok_or_else(|| {
            format!(
                "{}: no non-void medium \"{name}\" in this scene (media: {})",
                a.key,
                names.join(", ")
            )
        })?;
        match field {
            "density" => m.density = non_negative(a)?.min(super::controls::MAX_DENSITY),
            "colour" | "color" => {
                let c = rgb(a)?;
                let top = c.iter().copied().fold(0.0f32, f32::max);
                m.colour = if top > 0.0 {
                    c.map(|v| v / top)
                } else {
                    [1.0; 3]
                };
            }
            "sigma_t" => m.set_sigma_t(rgb(a)?),
            "ior" => {
                let v = number(a)?;
                if v <= 0.0 {
                    return Err(format!("{}: {v} must be > 0", a.key));
                }
                m.ior = v;
            }
            _ => return Err(format!("{}: unknown medium field \"{field}\"", a.key)),
        }
        return Ok(());
    }
    match a.key.as_str() {
        "light.azimuth" => controls.light_azimuth_deg = number(a)?,
        "light.elevation" => controls.light_elevation_deg = number(a)?.clamp(-90.0, 90.0),
        "light.intensity" => controls.light_intensity = non_negative(a)?,
        "light.colour" | "light.color" => controls.light_colour = rgb(a)?,
        "camera.azimuth" => camera.azimuth_deg = number(a)?,
        "camera.elevation" => camera.elevation_deg = number(a)?,
        "camera.zoom" => camera.zoom = number(a)?,
        "method" => {
            controls.method = match a.value.as_str() {
                "vnm" => Method::Vnm,
                "tsm" => Method::Tsm,
                "raymarch" => Method::Raymarch,
                v => return Err(format!("method: unknown \"{v}\" (vnm, tsm, raymarch)")),
            }
        }
        "compare" => {
            controls.compare = match a.value.as_str() {
                "off" => Compare::Off,
                "raymarch" => Compare::Raymarch,
                "reference" => Compare::Reference,
                v => {
                    return Err(format!(
                        "compare: unknown \"{v}\" (off, raymarch, reference)"
                    ))
                }
            }
        }
        "view" => {
            controls.view = match a.value.as_str() {
                "radiance" => DisplayMode::Radiance,
                "irradiance" => DisplayMode::IrradianceMap,
                "vnm" => DisplayMode::Vnm,
                "ids" => DisplayMode::SurfaceIds,
                "tau" => DisplayMode::TauHeatMap,
                v => {
                    return Err(format!(
                        "view: unknown \"{v}\" (radiance, irradiance, vnm, ids, tau)"
                    ))
                }
            }
        }
        "taps" => controls.taps = integer(a, 1..=vnm_render::MAX_TAPS)?,
        "radius" => controls.radius = non_negative(a)?,
        "light_map" => controls.light_map = integer(a, 16..=vnm_render::MAX_SIZE)?,
        "exposure" => controls.exposure_ev = number(a)?.clamp(-20.0, 20.0),
        "render_scale" => controls.render_scale = number(a)?.clamp(0.1, 1.0),
        k => return Err(format!("unknown key \"{k}\" (see vnm view --help-set)")),
    }
    camera.clamp();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::controls::MediumControl;

    #[test]
    fn parses_and_applies_keys() {
        assert!(parse_assignment("nonsense").is_err());
        assert!(parse_assignment("taps=0").is_err());
        assert!(parse_assignment("method=foo").is_err());
        assert!(parse_assignment("medium.jelly.density=5").is_ok());
        let mut c = dummy_controls();
        c.media.push(MediumControl {
            index: 0,
            name: "jelly".into(),
            colour: [1.0; 3],
            density: 1.0,
            ior: 1.4,
        });
        let mut cam = OrbitCamera::default();
        let set = |s: &str, c: &mut Controls, cam: &mut OrbitCamera| {
            apply(&parse_assignment(s).unwrap(), c, cam)
        };
        set("medium.jelly.density=250", &mut c, &mut cam).unwrap();
        assert_eq!(c.media[0].density, 250.0);
        set("medium.jelly.colour=2,1,0", &mut c, &mut cam).unwrap();
        assert_eq!(c.media[0].colour, [1.0, 0.5, 0.0]);
        assert!(set("medium.wine.density=1", &mut c, &mut cam).is_err());
        assert!(set("medium.jelly.density=-1", &mut c, &mut cam).is_err());
        set("method=raymarch", &mut c, &mut cam).unwrap();
        assert_eq!(c.method, Method::Raymarch);
        set("camera.elevation=200", &mut c, &mut cam).unwrap();
        assert!(cam.elevation_deg < 90.0);
    }
}
