//! Scripted changes for tests and docs: `--set KEY=VALUE`, parsed (and checked) on the command
//! line, then applied to the controls and the camera exactly as the side panel would change them.

use vnm_render::model::tonemap::ToneMap;
use vnm_render::{DisplayMode, Lookup, Method};

use super::controls::{
    debug_views, split_colour, Compare, Controls, MAX_DENSITY, MAX_RENDER_SCALE,
};
use super::orbit::OrbitCamera;

/// The keys `--set` accepts.
pub(crate) fn help() -> String {
    let method = format!("method={}", Method::NAMES.join("|"));
    let lookup = format!("lookup={}", Lookup::NAMES.join("|"));
    let tone_map = format!("tone_map={}", ToneMap::NAMES.join("|"));
    let view: Vec<_> = debug_views().map(DisplayMode::name).collect();
    format!(
        "\
Keys of `vnm view --set KEY=VALUE` (applied before frame --set-frame; past 1, once the
first frame's tables are built):
  medium.NAME.density=F        extinction of the largest channel, per scene unit
  medium.NAME.colour=R,G,B     relative extinction per channel (scaled so the largest is 1)
  medium.NAME.sigma_t=R,G,B    extinction per channel, per scene unit
  medium.NAME.ior=F            index of refraction
  medium.NAME.roughness=F      surface roughness of the reflection, 0..=1
  medium.NAME.scatter=F        how light leaves it, 0..=1 (1 the VNM term, 0 seen through)
  object.NAME.translate=X,Y,Z  move an object (the scene file's stem for the translucent one,
                               an opaque surface's name), scene units; no re-bake
  object.NAME.yaw=DEG          turn an object about its vertical; no re-bake
  object.NAME.turn=X,Y,Z       turn an object: degrees about x, then y, then z; no re-bake
  light.azimuth=DEG  light.elevation=DEG  light.intensity=F  light.colour=R,G,B
  light.type=directional|point|spot  light.position=X,Y,Z  light.aim=DX,DY,DZ (a spot's axis)
  light.cone=INNER,OUTER (a spot's half-angles, degrees)
  camera.azimuth=DEG camera.elevation=DEG camera.zoom=F  camera=orbit|NAME (a scene camera)
  {method:<31}compare={}
  {lookup}
  {tone_map:<31}reflect=on|off  see_through=on|off
  env=FILE|studio  env_rotation=DEG  env_reflect=on|off  background=on|off  ground=on|off
  view={}
  taps=N  tap_coverage=on|off  radius=F (world units)  light_map=N  exposure=EV
  render_scale=F  progressive=on|off",
        Compare::NAMES.join("|"),
        view.join("|")
    )
}

/// One parsed `KEY=VALUE`: the text as given and the change it makes.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Assignment {
    /// The key as given.
    pub(crate) key: String,
    /// The value as given.
    pub(crate) value: String,
    change: Change,
}

/// What an assignment changes, its value checked.
#[derive(Clone, Debug, PartialEq)]
enum Change {
    /// A field of the non-void medium named `name` (checked against the scene when applied).
    Medium {
        name: String,
        field: MediumField,
    },
    /// The translation of the object named `name` (checked when applied).
    ObjectTranslate {
        name: String,
        offset: [f32; 3],
    },
    /// The turn about the vertical of the object named `name` (checked when applied).
    ObjectYaw {
        name: String,
        degrees: f32,
    },
    /// The whole turn of the object named `name`: degrees about x, then y, then z.
    ObjectTurn {
        name: String,
        turn: [f32; 3],
    },
    LightAzimuth(f32),
    LightElevation(f32),
    LightIntensity(f32),
    LightColour([f32; 3]),
    LightType(crate::app::controls::LampKind),
    LightPosition([f32; 3]),
    LightAim([f32; 3]),
    LightCone([f32; 2]),
    CameraAzimuth(f32),
    CameraElevation(f32),
    CameraZoom(f32),
    /// A scene file's camera by name, or `orbit`.
    SceneCamera(String),
    Method(Method),
    Lookup(Lookup),
    Compare(Compare),
    View(DisplayMode),
    Taps(u32),
    TapCoverage(bool),
    Progressive(bool),
    Radius(f32),
    LightMap(u32),
    Exposure(f32),
    ToneMap(ToneMap),
    Reflect(bool),
    SeeThrough(bool),
    EnvReflect(bool),
    Background(bool),
    Ground(bool),
    EnvRotation(f32),
    /// An environment file (`None`: the built-in studio).
    Env(Option<std::path::PathBuf>),
    RenderScale(f32),
}

fn on_off(value: &str) -> Result<bool, String> {
    match value {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("\"{value}\": expected on or off")),
    }
}

/// A field of a medium.
#[derive(Clone, Debug, PartialEq)]
enum MediumField {
    Density(f32),
    Colour([f32; 3]),
    SigmaT([f32; 3]),
    Ior(f32),
    Roughness(f32),
    Scatter(f32),
}

/// Parses and checks `KEY=VALUE` (clap value parser); only a medium's name is checked later,
/// against the scene, by [`apply`].
pub(crate) fn parse_assignment(s: &str) -> Result<Assignment, String> {
    let (key, value) = s
        .split_once('=')
        .ok_or_else(|| format!("{s}: expected KEY=VALUE (see vnm view --help-set)"))?;
    let (key, value) = (key.trim().to_string(), value.trim().to_string());
    let change = change(&key, &value).map_err(|e| format!("{key}: {e}"))?;
    Ok(Assignment { key, value, change })
}

fn number(value: &str) -> Result<f32, String> {
    value
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("\"{value}\" is not a finite number"))
}

/// A number in [0, 1].
fn unit_interval(value: &str) -> Result<f32, String> {
    let v = number(value)?;
    if !(0.0..=1.0).contains(&v) {
        return Err(format!("{v} must be in 0..=1"));
    }
    Ok(v)
}

fn non_negative(value: &str) -> Result<f32, String> {
    let v = number(value)?;
    if v < 0.0 {
        return Err(format!("{v} must be >= 0"));
    }
    Ok(v)
}

fn integer(value: &str, range: std::ops::RangeInclusive<u32>) -> Result<u32, String> {
    value
        .parse::<u32>()
        .ok()
        .filter(|v| range.contains(v))
        .ok_or_else(|| {
            format!(
                "\"{value}\" is not an integer in {}..={}",
                range.start(),
                range.end()
            )
        })
}

fn rgb(value: &str) -> Result<[f32; 3], String> {
    let parts: Vec<f32> = value
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("\"{value}\": {e}"))?;
    match parts[..] {
        [r, g, b] if [r, g, b].iter().all(|c| c.is_finite() && *c >= 0.0) => Ok([r, g, b]),
        _ => Err(format!(
            "\"{value}\" is not three finite numbers >= 0 (R,G,B)"
        )),
    }
}

/// Three finite numbers `X,Y,Z`.
fn finite3(value: &str) -> Result<[f32; 3], String> {
    let v: Vec<f32> = value
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("\"{value}\" is not X,Y,Z"))?;
    match v[..] {
        [x, y, z] if [x, y, z].iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        _ => Err(format!("\"{value}\" is not three finite numbers X,Y,Z")),
    }
}

/// The change `key=value` asks for; the error does not repeat the key.
fn change(key: &str, value: &str) -> Result<Change, String> {
    if let Some(rest) = key.strip_prefix("medium.") {
        let (name, field) = rest
            .rsplit_once('.')
            .ok_or_else(|| "expected medium.NAME.FIELD".to_string())?;
        let field = match field {
            "density" => MediumField::Density(non_negative(value)?.min(MAX_DENSITY)),
            "colour" | "color" => MediumField::Colour(split_colour(rgb(value)?).0),
            "sigma_t" => MediumField::SigmaT(rgb(value)?),
            "ior" => {
                let v = number(value)?;
                if v <= 0.0 {
                    return Err(format!("{v} must be > 0"));
                }
                MediumField::Ior(v)
            }
            "roughness" => MediumField::Roughness(unit_interval(value)?),
            "scatter" => MediumField::Scatter(unit_interval(value)?),
            _ => return Err(format!("unknown medium field \"{field}\"")),
        };
        return Ok(Change::Medium {
            name: name.to_string(),
            field,
        });
    }
    if let Some(rest) = key.strip_prefix("object.") {
        if let Some(name) = rest.strip_suffix(".yaw") {
            return Ok(Change::ObjectYaw {
                name: name.to_string(),
                degrees: number(value)?,
            });
        }
        if let Some(name) = rest.strip_suffix(".turn") {
            return Ok(Change::ObjectTurn {
                name: name.to_string(),
                turn: finite3(value)?,
            });
        }
        let name = rest.strip_suffix(".translate").ok_or_else(|| {
            "expected object.NAME.translate, object.NAME.yaw or object.NAME.turn".to_string()
        })?;
        return Ok(Change::ObjectTranslate {
            name: name.to_string(),
            offset: finite3(value)?,
        });
    }
    let named = |e: vnm_render::UnknownName| e.to_string();
    Ok(match key {
        "light.azimuth" => Change::LightAzimuth(number(value)?),
        "light.elevation" => Change::LightElevation(number(value)?.clamp(-90.0, 90.0)),
        "light.intensity" => Change::LightIntensity(non_negative(value)?),
        "light.colour" | "light.color" => Change::LightColour(rgb(value)?),
        "light.type" => Change::LightType(
            crate::app::controls::LampKind::ALL
                .into_iter()
                .find(|k| k.name() == value)
                .ok_or_else(|| format!("\"{value}\" is not directional, point or spot"))?,
        ),
        "light.position" => Change::LightPosition(finite3(value)?),
        "light.aim" => {
            let v = finite3(value)?;
            if v == [0.0; 3] {
                return Err("the spot's axis must not be zero".to_string());
            }
            Change::LightAim(v)
        }
        "light.cone" => {
            let v: Vec<f32> = value
                .split(',')
                .map(|c| c.trim().parse::<f32>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("\"{value}\" is not INNER,OUTER"))?;
            match v[..] {
                [inner, outer]
                    if (0.0..=outer).contains(&inner) && outer > 0.0 && outer <= 90.0 =>
                {
                    Change::LightCone([inner, outer])
                }
                _ => {
                    return Err(format!(
                        "\"{value}\": INNER,OUTER degrees with 0 <= INNER <= OUTER <= 90"
                    ))
                }
            }
        }
        "camera.azimuth" => Change::CameraAzimuth(number(value)?),
        "camera.elevation" => Change::CameraElevation(number(value)?),
        "camera.zoom" => Change::CameraZoom(number(value)?),
        "camera" => Change::SceneCamera(value.to_string()),
        "method" => Change::Method(value.parse().map_err(named)?),
        "lookup" => Change::Lookup(value.parse().map_err(named)?),
        "compare" => Change::Compare(value.parse().map_err(named)?),
        "view" => match value.parse().map_err(named)? {
            DisplayMode::Difference => {
                return Err("the difference view is turned on by compare=...".to_string())
            }
            v => Change::View(v),
        },
        "taps" => Change::Taps(integer(value, 1..=vnm_render::MAX_TAPS)?),
        "tap_coverage" => Change::TapCoverage(on_off(value)?),
        "progressive" => Change::Progressive(on_off(value)?),
        "radius" => Change::Radius(non_negative(value)?),
        "light_map" => Change::LightMap(integer(value, 16..=vnm_render::MAX_SIZE)?),
        "exposure" => Change::Exposure(number(value)?.clamp(-20.0, 20.0)),
        "tone_map" => Change::ToneMap(value.parse().map_err(named)?),
        "reflect" => Change::Reflect(on_off(value)?),
        "env_reflect" => Change::EnvReflect(on_off(value)?),
        "see_through" => Change::SeeThrough(on_off(value)?),
        "background" => Change::Background(on_off(value)?),
        "ground" => Change::Ground(on_off(value)?),
        "env_rotation" => Change::EnvRotation(number(value)?),
        "env" => Change::Env(match value {
            "studio" => None,
            path => Some(std::path::PathBuf::from(path)),
        }),
        "render_scale" => Change::RenderScale(number(value)?.clamp(0.1, MAX_RENDER_SCALE)),
        _ => return Err("unknown key (see vnm view --help-set)".to_string()),
    })
}

/// The placement of the object `name`; the error names `key` and the scene's objects.
fn placement<'c>(
    controls: &'c mut Controls,
    key: &str,
    name: &str,
) -> Result<&'c mut crate::app::controls::Placement, String> {
    let names: Vec<String> = controls.placements.iter().map(|p| p.name.clone()).collect();
    controls.placement_mut(name).ok_or_else(|| {
        format!(
            "{key}: no object \"{name}\" in this scene (objects: {})",
            names.join(", ")
        )
    })
}

/// Applies `a` to the controls and camera; a medium the scene does not have is an error that
/// names it.
pub(crate) fn apply(
    a: &Assignment,
    controls: &mut Controls,
    camera: &mut OrbitCamera,
) -> Result<(), String> {
    match &a.change {
        Change::Medium { name, field } => {
            let names: Vec<String> = controls.media.iter().map(|m| m.name.clone()).collect();
            let m = controls.medium_mut(name).ok_or_else(|| {
                format!(
                    "{}: no non-void medium \"{name}\" in this scene (media: {})",
                    a.key,
                    names.join(", ")
                )
            })?;
            match *field {
                MediumField::Density(v) => m.density = v,
                MediumField::Colour(c) => m.colour = c,
                MediumField::SigmaT(s) => m.set_sigma_t(s),
                MediumField::Ior(v) => m.ior = v,
                MediumField::Roughness(v) => m.roughness = v,
                MediumField::Scatter(v) => m.scatter = v,
            }
        }
        Change::ObjectTranslate { name, offset } => {
            let p = placement(controls, &a.key, name)?;
            p.offset = *offset;
        }
        Change::ObjectYaw { name, degrees } => {
            let p = placement(controls, &a.key, name)?;
            p.turn[1] = *degrees;
        }
        Change::ObjectTurn { name, turn } => {
            let p = placement(controls, &a.key, name)?;
            p.turn = *turn;
        }
        Change::LightAzimuth(v) => controls.light.azimuth_deg = *v,
        Change::LightElevation(v) => controls.light.elevation_deg = *v,
        Change::LightIntensity(v) => controls.light_intensity = *v,
        Change::LightColour(c) => controls.light_colour = *c,
        Change::LightType(k) => controls.lamp.kind = *k,
        Change::LightPosition(p) => controls.lamp.position = *p,
        Change::LightAim(d) => controls.lamp.axis = *d,
        Change::LightCone(c) => controls.lamp.cone_deg = *c,
        Change::CameraAzimuth(v) => camera.azimuth_deg = *v,
        Change::CameraElevation(v) => camera.elevation_deg = *v,
        Change::CameraZoom(v) => camera.zoom = *v,
        Change::SceneCamera(name) if name == "orbit" => controls.camera_choice = None,
        Change::SceneCamera(name) => {
            let names: Vec<String> = controls.scene_cameras.iter().map(|c| c.0.clone()).collect();
            let i = names.iter().position(|n| n == name).ok_or_else(|| {
                format!(
                    "{}: no camera \"{name}\" in this scene (cameras: orbit{})",
                    a.key,
                    names.iter().map(|n| format!(", {n}")).collect::<String>()
                )
            })?;
            controls.camera_choice = Some(i);
        }
        Change::Method(m) => controls.method = *m,
        Change::Lookup(l) => controls.lookup = *l,
        Change::Compare(c) => controls.compare = *c,
        Change::View(v) => controls.display.mode = *v,
        Change::Taps(n) => controls.taps = *n,
        Change::TapCoverage(on) => controls.tap_coverage = *on,
        Change::Progressive(on) => controls.progressive = *on,
        Change::Radius(v) => controls.radius = *v,
        Change::LightMap(n) => controls.light_map = *n,
        Change::Exposure(v) => controls.set_exposure_ev(*v),
        Change::ToneMap(t) => controls.display.tone_map = *t,
        Change::Reflect(on) => controls.reflect = *on,
        Change::SeeThrough(on) => controls.see_through = *on,
        Change::EnvReflect(on) => controls.environment = *on,
        Change::Background(on) => controls.background = *on,
        Change::Ground(on) => controls.ground = *on,
        Change::EnvRotation(v) => controls.env_rotation = *v,
        Change::Env(path) => {
            controls.env_file = path.clone();
            controls.env_text = path
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default();
        }
        Change::RenderScale(v) => controls.render_scale = *v,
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
        assert!(parse_assignment("medium.jelly.density=-1").is_err());
        assert!(parse_assignment("medium.jelly.density=5").is_ok());
        let e = parse_assignment("method=foo").unwrap_err();
        assert_eq!(
            e,
            "method: unknown method \"foo\" (expected one of: vnm, tsm, raymarch, trace)"
        );
        assert!(parse_assignment("view=difference").is_err());
        let mut c = Controls::for_bake(&super::super::controls::tests::tiny_bake(), None);
        c.media = vec![MediumControl {
            object: 0,
            index: 0,
            name: "jelly".into(),
            colour: [1.0; 3],
            density: 1.0,
            ior: 1.4,
            roughness: 0.2,
            scatter: 1.0,
        }];
        let mut cam = OrbitCamera::default();
        let set = |s: &str, c: &mut Controls, cam: &mut OrbitCamera| {
            apply(&parse_assignment(s).unwrap(), c, cam)
        };
        set("medium.jelly.density=250", &mut c, &mut cam).unwrap();
        assert_eq!(c.media[0].density, 250.0);
        set("medium.jelly.colour=2,1,0", &mut c, &mut cam).unwrap();
        assert_eq!(c.media[0].colour, [1.0, 0.5, 0.0]);
        set("medium.jelly.roughness=0.7", &mut c, &mut cam).unwrap();
        assert_eq!(c.media[0].roughness, 0.7);
        assert!(parse_assignment("medium.jelly.roughness=1.5").is_err());
        set("medium.jelly.scatter=0.25", &mut c, &mut cam).unwrap();
        assert_eq!(c.media[0].scatter, 0.25);
        assert!(parse_assignment("medium.jelly.scatter=-0.1").is_err());
        set("see_through=off", &mut c, &mut cam).unwrap();
        assert!(!c.see_through);
        let bake = super::super::controls::tests::tiny_bake();
        assert!(!c.render_settings(&bake, &cam, 8, 8).see_through);
        assert!(set("medium.wine.density=1", &mut c, &mut cam).is_err());
        set("method=raymarch", &mut c, &mut cam).unwrap();
        assert_eq!(c.method, Method::Raymarch);
        set("lookup=nearest", &mut c, &mut cam).unwrap();
        assert_eq!(c.lookup, Lookup::Nearest);
        assert!(c.tap_coverage);
        set("tap_coverage=off", &mut c, &mut cam).unwrap();
        assert!(!c.tap_coverage);
        assert!(c.progressive);
        set("progressive=off", &mut c, &mut cam).unwrap();
        assert!(!c.progressive);
        set("tone_map=clip", &mut c, &mut cam).unwrap();
        assert_eq!(c.display.tone_map, ToneMap::Clip);
        set("reflect=off", &mut c, &mut cam).unwrap();
        assert!(!c.reflect);
        assert!(parse_assignment("reflect=maybe").is_err());
        set("background=off", &mut c, &mut cam).unwrap();
        set("env_reflect=off", &mut c, &mut cam).unwrap();
        set("env_rotation=-45", &mut c, &mut cam).unwrap();
        assert!(!c.background && !c.environment && c.env_rotation == -45.0);
        set("ground=off", &mut c, &mut cam).unwrap();
        assert!(!c.ground);
        set("env=sky.hdr", &mut c, &mut cam).unwrap();
        assert_eq!(c.env_file.as_deref(), Some(std::path::Path::new("sky.hdr")));
        set("env=studio", &mut c, &mut cam).unwrap();
        assert_eq!(c.env_file, None);
        set("compare=reference", &mut c, &mut cam).unwrap();
        assert_eq!(c.compare, Compare::Reference);
        set("view=tau", &mut c, &mut cam).unwrap();
        assert_eq!(c.display.mode, DisplayMode::TauHeatMap);
        set("camera.elevation=200", &mut c, &mut cam).unwrap();
        assert!(cam.elevation_deg < 90.0);
        let pose = vnm_render::CameraPose {
            position: glam::Vec3::new(0.0, 0.0, 1.0),
            forward: -glam::Vec3::Z,
            up: glam::Vec3::Y,
            yfov_deg: 40.0,
        };
        c.scene_cameras = vec![("front".into(), pose)];
        set("camera=front", &mut c, &mut cam).unwrap();
        assert_eq!(c.camera_choice, Some(0));
        let s = c.render_settings(&super::super::controls::tests::tiny_bake(), &cam, 8, 8);
        assert_eq!(s.camera_pose, Some(pose));
        let e = set("camera=back", &mut c, &mut cam).unwrap_err();
        assert!(e.contains("cameras: orbit, front"), "{e}");
        set("camera=orbit", &mut c, &mut cam).unwrap();
        assert_eq!(c.camera_choice, None);
        // A light by type, place, aim and cone.
        set("light.type=spot", &mut c, &mut cam).unwrap();
        set("light.position=0,2,0", &mut c, &mut cam).unwrap();
        set("light.aim=0,-1,0", &mut c, &mut cam).unwrap();
        set("light.cone=10,20", &mut c, &mut cam).unwrap();
        assert_eq!(c.lamp.cone_deg, [10.0, 20.0]);
        assert!(parse_assignment("light.cone=30,20").is_err());
        assert!(parse_assignment("light.type=laser").is_err());
        assert!(parse_assignment("light.aim=0,0,0").is_err());
        c.placements = ["cube", "floor"]
            .map(|name| crate::app::controls::Placement {
                name: name.into(),
                translucent: name == "cube",
                offset: [0.0; 3],
                turn: [0.0; 3],
            })
            .to_vec();
        set("object.cube.yaw=45", &mut c, &mut cam).unwrap();
        assert_eq!(c.placements[0].turn, [0.0, 45.0, 0.0]);
        set("object.floor.turn=10,30,-5", &mut c, &mut cam).unwrap();
        assert_eq!(c.placements[1].turn, [10.0, 30.0, -5.0]);
        set("object.floor.translate=0,-0.5,2", &mut c, &mut cam).unwrap();
        assert_eq!(c.placements[1].offset, [0.0, -0.5, 2.0]);
        let s = c.render_settings(&super::super::controls::tests::tiny_bake(), &cam, 8, 8);
        assert_eq!(s.opaque_offsets, vec![glam::Vec3::new(0.0, -0.5, 2.0)]);
        assert_eq!(s.object_offset, glam::Vec3::ZERO);
        assert_eq!(s.object_turn, [0.0, 45.0, 0.0]);
        assert_eq!(s.opaque_turns, vec![[10.0, 30.0, -5.0]]);
        let e = set("object.table.translate=1,2,3", &mut c, &mut cam).unwrap_err();
        assert!(e.contains("objects: cube, floor"), "{e}");
        assert!(parse_assignment("object.floor.translate=1,2").is_err());
        assert!(parse_assignment("object.floor.translate=1,nan,2").is_err());
        assert!(parse_assignment("object.floor.scale=2").is_err());
    }

    #[test]
    fn help_lists_every_name() {
        let help = help();
        assert!(help.contains("  method=vnm|tsm|raymarch|trace  compare=off|raymarch|reference\n"));
        assert!(help.contains("  lookup=nearest|smooth|cells\n"));
        assert!(
            help.contains("  tone_map=neutral|clip          reflect=on|off  see_through=on|off\n")
        );
        assert!(
            help.contains("  view=radiance|irradiance|vnm|ids|tau\n"),
            "{help}"
        );
    }
}
