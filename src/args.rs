//! Value parsers shared by the subcommands' arguments: sizes `WxH` and directions `AZ,EL`.

use std::fmt;
use std::ops::RangeInclusive;
use std::path::PathBuf;
use std::str::FromStr;

use glam::Vec3;

/// Parses the arguments `argv` (the first one names the command) into one subcommand's
/// arguments `T`, with clap's defaults for every argument not given.
pub(crate) fn parse_args<T: clap::Args + clap::FromArgMatches>(
    argv: &[&'static str],
) -> Result<T, clap::Error> {
    let name = argv.first().copied().unwrap_or("vnm");
    let command = T::augment_args(clap::Command::new(name));
    T::from_arg_matches(&command.try_get_matches_from(argv)?)
}

/// Parses `WxH` (or `WXH`) with each side in its range; errors start with `what` and the text.
pub(crate) fn parse_size(
    what: &str,
    s: &str,
    widths: RangeInclusive<u32>,
    heights: RangeInclusive<u32>,
) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{what}{s}: expected WxH, e.g. 512x512"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|e| format!("{what}{s}: {e}"))
    };
    let (w, h) = (parse(w)?, parse(h)?);
    if !widths.contains(&w) || !heights.contains(&h) {
        return Err(if widths == heights {
            format!(
                "{what}{s}: each side must be in {}..={}",
                widths.start(),
                widths.end()
            )
        } else {
            format!(
                "{what}{s}: must be at least {}x{} and at most {}x{}",
                widths.start(),
                heights.start(),
                widths.end(),
                heights.end()
            )
        });
    }
    Ok((w, h))
}

/// Parses a `--scene PATH=RES` (or `PATH` alone when there is a `default_res`).
pub(crate) fn parse_scene_res(s: &str, default_res: Option<u32>) -> anyhow::Result<(PathBuf, u32)> {
    let (path, res) = match (s.rsplit_once('='), default_res) {
        (Some((p, r)), _) => {
            let res = r
                .parse()
                .map_err(|_| anyhow::anyhow!("--scene {s}: RES must be a positive integer"))?;
            (p, res)
        }
        (None, Some(res)) => (s, res),
        (None, None) => anyhow::bail!("--scene {s}: expected PATH=RES"),
    };
    anyhow::ensure!(res >= 2, "--scene {s}: RES must be at least 2");
    Ok((PathBuf::from(path), res))
}

/// A direction as azimuth and elevation in degrees (DESIGN §4: azimuth in the xz-plane from +z
/// towards +x, elevation above that plane); written and parsed as `AZ,EL`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AzEl {
    /// Degrees from +z towards +x.
    pub(crate) azimuth_deg: f32,
    /// Degrees above the xz-plane, -90..=90.
    pub(crate) elevation_deg: f32,
}

impl AzEl {
    /// The unit direction ([`vnm_render::direction_from_az_el`]).
    pub(crate) fn direction(self) -> Vec3 {
        vnm_render::direction_from_az_el(self.azimuth_deg, self.elevation_deg)
    }

    /// The angles of a unit direction, azimuth in 0..360, both rounded to a thousandth of a
    /// degree (so that the renderer's default direction reads back as the angles it came from).
    pub(crate) fn from_direction(d: Vec3) -> Self {
        let round = |deg: f32| (deg * 1000.0).round() / 1000.0;
        Self {
            azimuth_deg: round(d.x.atan2(d.z).to_degrees().rem_euclid(360.0)) % 360.0,
            elevation_deg: round(d.y.clamp(-1.0, 1.0).asin().to_degrees()),
        }
    }
}

impl fmt::Display for AzEl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{}", self.azimuth_deg, self.elevation_deg)
    }
}

impl FromStr for AzEl {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (a, e) = s
            .split_once(',')
            .ok_or_else(|| format!("{s}: expected AZ,EL in degrees, e.g. 200,30"))?;
        let parse = |v: &str| v.trim().parse::<f32>().map_err(|e| format!("{s}: {e}"));
        let (a, e) = (parse(a)?, parse(e)?);
        if !a.is_finite() || !e.is_finite() || !(-90.0..=90.0).contains(&e) {
            return Err(format!(
                "{s}: azimuth must be finite and elevation in -90..=90"
            ));
        }
        Ok(Self {
            azimuth_deg: a,
            elevation_deg: e,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_within_their_ranges() {
        let size = |s| parse_size("--size ", s, 1..=4096, 1..=4096);
        assert_eq!(size("512x256"), Ok((512, 256)));
        assert_eq!(size(" 3 X 4 "), Ok((3, 4)));
        assert_eq!(
            size("5"),
            Err("--size 5: expected WxH, e.g. 512x512".into())
        );
        assert!(size("ax4").unwrap_err().starts_with("--size ax4: "));
        assert_eq!(
            size("0x4"),
            Err("--size 0x4: each side must be in 1..=4096".into())
        );
        let window = parse_size("", "100x800", 200..=16384, 150..=16384);
        assert_eq!(
            window,
            Err("100x800: must be at least 200x150 and at most 16384x16384".into())
        );
    }

    #[test]
    fn directions_round_trip_through_angles() {
        let d: AzEl = "200,30".parse().unwrap();
        assert_eq!(AzEl::from_direction(d.direction()), d);
        assert_eq!(d.to_string(), "200,30");
        assert_eq!("-30, 0".parse::<AzEl>().unwrap().azimuth_deg, -30.0);
        assert!("1,91".parse::<AzEl>().is_err());
        assert!("inf,0".parse::<AzEl>().is_err());
        assert!("1".parse::<AzEl>().unwrap_err().contains("AZ,EL"));
    }
}
