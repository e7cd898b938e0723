//! The scene TOML's `[[light]]` tables (see the example in [`super`]): `type`, `name`, `color`,
//! `intensity` (default 1.0), `range`, and by type `direction` (the way light travels),
//! `position`, `outer_deg` and `inner_deg` (default 0). Values are checked with the rest of the
//! scene ([`crate::scene::SceneLight::validate`]); here, the keys.

use serde::Deserialize;

use crate::scene::{default_light_name, LightKind, SceneLight};

/// What a light's `intensity` is when the table does not say: 1 lux for a directional light,
/// 1 candela for a point or spot light (glTF's default).
const DEFAULT_INTENSITY: f32 = 1.0;

/// One `[[light]]` table as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LightToml {
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    color: Option<[f32; 3]>,
    #[serde(default)]
    intensity: Option<f32>,
    #[serde(default)]
    range: Option<f32>,
    #[serde(default)]
    direction: Option<[f32; 3]>,
    #[serde(default)]
    position: Option<[f32; 3]>,
    #[serde(default)]
    outer_deg: Option<f32>,
    #[serde(default)]
    inner_deg: Option<f32>,
}

impl LightToml {
    /// The `index`th `[[light]]` table (from 0) as a [`SceneLight`]: a directional light's
    /// `towards` is minus its `direction`. Refuses a missing, unknown or misplaced key with a
    /// message naming the light.
    pub(super) fn read(table: toml::Table, index: usize) -> Result<SceneLight, String> {
        let name_of = |name: Option<&str>| match name {
            Some(n) if !n.is_empty() => n.to_owned(),
            _ => default_light_name(index),
        };
        // Named before the table is read, so that its own errors name it too.
        let what = format!(
            "light \"{}\"",
            name_of(table.get("name").and_then(toml::Value::as_str))
        );
        let light: LightToml = table
            .try_into()
            .map_err(|e: toml::de::Error| format!("{what}: {}", e.to_string().trim_end()))?;
        let name = name_of(light.name.as_deref());
        let needs = |key: &str, value: Option<[f32; 3]>| {
            value.ok_or_else(|| format!("{what}: a {} light needs `{key}`", light.kind))
        };
        let cone = light.outer_deg.is_some() || light.inner_deg.is_some();
        let unread = match light.kind.as_str() {
            "directional" if light.position.is_some() => {
                Some("a directional light has no `position` (it reads `direction`)")
            }
            "point" if light.direction.is_some() => {
                Some("a point light has no `direction` (it shines every way from `position`)")
            }
            "directional" | "point" if cone => {
                Some("`outer_deg` and `inner_deg` are for spot lights")
            }
            _ => None,
        };
        if let Some(problem) = unread {
            return Err(format!("{what}: {problem}"));
        }
        let kind = match light.kind.as_str() {
            "directional" => LightKind::Directional {
                towards: needs("direction", light.direction)?.map(|c| -c),
            },
            "point" => LightKind::Point {
                position: needs("position", light.position)?,
            },
            "spot" => LightKind::Spot {
                position: needs("position", light.position)?,
                axis: needs("direction", light.direction)?,
                inner_deg: light.inner_deg.unwrap_or(0.0),
                outer_deg: light
                    .outer_deg
                    .ok_or_else(|| format!("{what}: a spot light needs `outer_deg`"))?,
            },
            other => {
                return Err(format!(
                    "{what}: unknown type \"{other}\" (expected \"directional\", \"point\" or \
                     \"spot\")"
                ))
            }
        };
        Ok(SceneLight {
            name,
            kind,
            color: light.color.unwrap_or([1.0; 3]),
            intensity: light.intensity.unwrap_or(DEFAULT_INTENSITY),
            range: light.range,
        })
    }
}
