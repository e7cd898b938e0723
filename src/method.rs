//! The methods a user names: the GPU gather [`Method`]s and the CPU `reference`, spelled once
//! (by [`Method`]'s names and [`RenderMethod::REFERENCE`]) for every command line, the viewer's
//! `--set` keys and its panel.

use std::str::FromStr;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use vnm_render::{Lookup, Method};

/// What renders a frame: a GPU gather method, or the converged CPU reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RenderMethod {
    /// A gather method of the GPU renderer.
    Gpu(Method),
    /// The converged CPU reference (dense kernel, exact tau from the meshes).
    Reference,
}

/// Number of [`RenderMethod`]s: every [`Method`] and the reference.
const COUNT: usize = Method::ALL.len() + 1;

impl RenderMethod {
    /// The name of [`RenderMethod::Reference`].
    pub const REFERENCE: &'static str = "reference";

    /// Every method: the GPU methods in [`Method::ALL`]'s order, then the reference.
    pub const ALL: [RenderMethod; COUNT] = {
        let mut all = [RenderMethod::Reference; COUNT];
        let mut i = 0;
        while i < Method::ALL.len() {
            all[i] = RenderMethod::Gpu(Method::ALL[i]);
            i += 1;
        }
        all
    };

    /// The name a user types: [`Method::name`], or `reference`.
    pub const fn name(self) -> &'static str {
        match self {
            RenderMethod::Gpu(m) => m.name(),
            RenderMethod::Reference => Self::REFERENCE,
        }
    }

    /// What the method computes, in a line (command-line help, the panel's hover text).
    pub const fn about(self) -> &'static str {
        match self {
            RenderMethod::Gpu(Method::Vnm) => "tau from the LUT (the paper)",
            RenderMethod::Gpu(Method::Tsm) => {
                "Translucent Shadow Maps: sigma_t of the surface medium times the straight distance"
            }
            RenderMethod::Gpu(Method::Raymarch) => {
                "a ray-march (DDA, or fixed steps) through the media's distance fields"
            }
            RenderMethod::Gpu(Method::Trace) => {
                "every tap's tau traced exactly through the meshes each frame, on the CPU (the \
                 gather's kernel; what a ray tracer would do)"
            }
            RenderMethod::Reference => {
                "The converged CPU reference (dense kernel, exact tau from the meshes)"
            }
        }
    }
}

vnm_bake::spelled_by_name!(pub RenderMethod: "method");

/// clap's parser for `T`: accepts exactly the names of `values` (listed in `--help` with each
/// one's [`RenderMethod::about`]) and turns them into `T` by `FromStr`.
fn parser<T>(values: impl IntoIterator<Item = RenderMethod>) -> impl TypedValueParser<Value = T>
where
    T: FromStr + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    PossibleValuesParser::new(
        values
            .into_iter()
            .map(|m| PossibleValue::new(m.name()).help(m.about())),
    )
    .try_map(|s| s.parse::<T>())
}

/// clap's parser of a [`RenderMethod`] (`vnm render --method`).
pub(crate) fn render_method_parser() -> impl TypedValueParser<Value = RenderMethod> {
    parser(RenderMethod::ALL)
}

/// clap's parser of a GPU [`Method`] (`vnm bench --methods`).
pub(crate) fn gpu_method_parser() -> impl TypedValueParser<Value = Method> {
    parser(Method::ALL.map(RenderMethod::Gpu))
}

/// clap's parser of a [`Lookup`] (`--lookup` of `vnm render` and `vnm bench`).
pub(crate) fn lookup_parser() -> impl TypedValueParser<Value = Lookup> {
    PossibleValuesParser::new(Lookup::NAMES).try_map(|s| s.parse::<Lookup>())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_extend_the_gpu_methods() {
        for m in RenderMethod::ALL {
            assert_eq!(m.name().parse::<RenderMethod>(), Ok(m));
            assert_eq!(m.to_string(), m.name());
        }
        assert_eq!(&RenderMethod::NAMES[..Method::NAMES.len()], Method::NAMES);
        assert_eq!(RenderMethod::NAMES.last(), Some(&"reference"));
        let e = "rt".parse::<RenderMethod>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown method \"rt\" (expected one of: vnm, tsm, raymarch, trace, reference)"
        );
    }

    #[test]
    fn clap_accepts_the_names_only() {
        let cmd = clap::Command::new("t").arg(
            clap::Arg::new("m")
                .long("m")
                .value_parser(render_method_parser()),
        );
        let m = cmd
            .clone()
            .try_get_matches_from(["t", "--m", "reference"])
            .unwrap();
        assert_eq!(
            m.get_one::<RenderMethod>("m"),
            Some(&RenderMethod::Reference)
        );
        let e = cmd
            .try_get_matches_from(["t", "--m", "rt"])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("[possible values: vnm, tsm, raymarch, trace, reference]"),
            "{e}"
        );
    }
}
