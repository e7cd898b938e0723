//! `vnm render --sigma-t NAME=R,G,B`, `--roughness NAME=R` and `--scatter NAME=S`: per-medium overrides of the
//! bake's settings; `--translate NAME=X,Y,Z` and `--turn [NAME=]DEG`: objects moved and turned
//! without a re-bake.

use anyhow::{bail, Context};
use vnm_render::RenderSettings;

/// Splits a `flag` value `NAME=VALUE` (`form` names the VALUE in the message) into the index of
/// the medium NAME of `bake` and VALUE; an error names the flag and lists the media.
fn medium_spec<'a>(
    bake: &vnm_bake::Bake,
    flag: &str,
    form: &str,
    spec: &'a str,
) -> anyhow::Result<(usize, &'a str)> {
    let (name, value) = spec
        .split_once('=')
        .with_context(|| format!("{flag} {spec}: expected NAME={form}"))?;
    let index = bake
        .media
        .iter()
        .position(|m| m.name == name)
        .with_context(|| {
            let names: Vec<_> = bake.media.iter().map(|m| m.name.as_str()).collect();
            format!(
                "{flag} {spec}: no medium named \"{name}\" (media: {})",
                names.join(", ")
            )
        })?;
    Ok((index, value))
}

/// Applies `--roughness NAME=R` overrides.
pub(super) fn apply_roughness(
    settings: &mut RenderSettings,
    bake: &vnm_bake::Bake,
    specs: &[String],
) -> anyhow::Result<()> {
    apply_unit_interval(&mut settings.roughness, bake, ("--roughness", "R"), specs)
}

/// Applies `--scatter NAME=S` overrides.
pub(super) fn apply_scatter(
    settings: &mut RenderSettings,
    bake: &vnm_bake::Bake,
    specs: &[String],
) -> anyhow::Result<()> {
    apply_unit_interval(&mut settings.scatter, bake, ("--scatter", "S"), specs)
}

/// Applies `flag NAME=V` overrides of a per-medium value in [0, 1] (`what` names V).
fn apply_unit_interval(
    values: &mut [f32],
    bake: &vnm_bake::Bake,
    (flag, what): (&str, &str),
    specs: &[String],
) -> anyhow::Result<()> {
    for spec in specs {
        let (index, value) = medium_spec(bake, flag, what, spec)?;
        let v: f32 = value
            .trim()
            .parse()
            .ok()
            .filter(|v| (0.0..=1.0).contains(v))
            .with_context(|| format!("{flag} {spec}: {what} must be a number in 0..=1"))?;
        values[index] = v;
    }
    Ok(())
}

/// Applies `--sigma-t NAME=R,G,B` overrides.
pub(super) fn apply_sigma_t(
    settings: &mut RenderSettings,
    bake: &vnm_bake::Bake,
    specs: &[String],
) -> anyhow::Result<()> {
    for spec in specs {
        let (index, value) = medium_spec(bake, "--sigma-t", "R,G,B", spec)?;
        let parts: Vec<f32> = value
            .split(',')
            .map(|v| v.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("--sigma-t {spec}: not a number"))?;
        let rgb = match parts[..] {
            [s] => [s; 3],
            [r, g, b] => [r, g, b],
            _ => bail!("--sigma-t {spec}: give one value or R,G,B"),
        };
        if rgb.iter().any(|c| !c.is_finite() || *c < 0.0) {
            bail!("--sigma-t {spec}: values must be finite and >= 0");
        }
        if bake.media[index].channel.is_none() {
            eprintln!(
                "note: --sigma-t {spec}: \"{}\" is void (empty space); its sigma_t is ignored",
                bake.media[index].name
            );
        }
        settings.sigma_t[index] = rgb;
    }
    Ok(())
}

/// Applies `--turn [NAME=]DEG|X,Y,Z` (a yaw, or degrees about x, then y, then z): alone or
/// `object` turns the translucent object, an opaque surface's name that surface (`opaque` in
/// the renderer's order).
pub(super) fn apply_turn(
    settings: &mut RenderSettings,
    (object, opaque): (&str, &[vnm_bake::OpaqueSurface]),
    specs: &[String],
) -> anyhow::Result<()> {
    for spec in specs {
        let (name, value) = spec.split_once('=').unwrap_or((object, spec));
        let turn = parse_turn(value)
            .with_context(|| format!("--turn {spec}: must be DEG or X,Y,Z, finite degrees"))?;
        if name == object {
            settings.object_turn = turn;
        } else if let Some(i) = opaque.iter().position(|o| o.name == name) {
            if settings.opaque_turns.len() <= i {
                settings
                    .opaque_turns
                    .resize(i + 1, vnm_render::model::turn::NO_TURN);
            }
            settings.opaque_turns[i] = turn;
        } else {
            let names: Vec<&str> = std::iter::once(object)
                .chain(opaque.iter().map(|o| o.name.as_str()))
                .collect();
            bail!(
                "--turn {spec}: no object named \"{name}\" (objects: {})",
                names.join(", ")
            );
        }
    }
    Ok(())
}

/// `DEG` (a turn about the vertical) or `X,Y,Z` (degrees about x, then y, then z), finite.
pub(super) fn parse_turn(value: &str) -> Option<vnm_render::model::turn::Turn> {
    let degrees: Vec<f32> = value
        .split(',')
        .map(|d| d.trim().parse().ok().filter(|d: &f32| d.is_finite()))
        .collect::<Option<_>>()?;
    match degrees[..] {
        [yaw] => Some(vnm_render::model::turn::yaw(yaw)),
        [x, y, z] => Some([x, y, z]),
        _ => None,
    }
}

/// Applies `--translate NAME=X,Y,Z`: `object` names the translucent object, `opaque` the opaque
/// surfaces in the renderer's order.
pub(super) fn apply_translate(
    settings: &mut RenderSettings,
    (object, opaque): (&str, &[vnm_bake::OpaqueSurface]),
    specs: &[String],
) -> anyhow::Result<()> {
    for spec in specs {
        let (name, value) = spec
            .split_once('=')
            .with_context(|| format!("--translate {spec}: expected NAME=X,Y,Z"))?;
        let v: Vec<f32> = value
            .split(',')
            .map(|c| c.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("--translate {spec}: {value} is not X,Y,Z"))?;
        let offset = match v[..] {
            [x, y, z] if [x, y, z].iter().all(|c| c.is_finite()) => glam::Vec3::new(x, y, z),
            _ => bail!("--translate {spec}: expected three finite numbers X,Y,Z"),
        };
        if name == object {
            settings.object_offset = offset;
        } else if let Some(i) = opaque.iter().position(|o| o.name == name) {
            if settings.opaque_offsets.len() <= i {
                settings.opaque_offsets.resize(i + 1, glam::Vec3::ZERO);
            }
            settings.opaque_offsets[i] = offset;
        } else {
            let names: Vec<&str> = std::iter::once(object)
                .chain(opaque.iter().map(|o| o.name.as_str()))
                .collect();
            bail!(
                "--translate {spec}: no object named \"{name}\" (objects: {})",
                names.join(", ")
            );
        }
    }
    Ok(())
}
