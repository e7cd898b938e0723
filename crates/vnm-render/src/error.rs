//! Errors of the renderer.

/// Everything that can go wrong while setting up or rendering.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter (not even a software one) was found.
    #[error(
        "no GPU adapter found{0}; install a software Vulkan driver (Debian/Ubuntu: `apt-get install \
         mesa-vulkan-drivers`) or run on a machine with a GPU"
    )]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("could not create a device on {adapter}: {source}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// Cause.
        source: wgpu::RequestDeviceError,
    },
    /// A setting is out of range.
    #[error("invalid setting: {0}")]
    InvalidSettings(String),
    /// Something the frame needs does not fit the device or a table's format: what it is, how
    /// much it needs, the limit, and what a user can change to make it fit.
    #[error("{what} needs {needed}, over {limit}{}", remedy_text(remedies))]
    TooLarge {
        /// What does not fit (e.g. "the light-space tau table").
        what: String,
        /// How much it needs.
        needed: Amount,
        /// The limit it passes.
        limit: Amount,
        /// What makes it smaller, most effective first; empty when nothing a user sets does.
        remedies: Vec<Remedy>,
    },
    /// The bake is inconsistent.
    #[error("invalid bake: {0}")]
    InvalidBake(String),
    /// A shader include could not be resolved.
    #[error("shader {shader}: {message}")]
    Shader {
        /// Shader file.
        shader: String,
        /// What is wrong.
        message: String,
    },
    /// An environment map could not be read.
    #[error("environment {path}: {message}")]
    Environment {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// What was asked cannot be done this way on this device or scene (a GPU path whose CPU
    /// fallback the caller did not take).
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A GPU command failed (validation, out of memory, lost device, readback).
    #[error("GPU error: {0}")]
    Gpu(String),
    /// A build on a worker thread was stopped because its result was no longer wanted (the
    /// light moved on): what it was building.
    #[error("{0} abandoned: no longer wanted")]
    Abandoned(&'static str),
}

/// An amount in a [`RenderError::TooLarge`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Amount {
    /// Bytes (shown in MiB).
    Bytes(u64),
    /// A count of things, named (e.g. `(70000, "texels a side")`).
    Count(u64, &'static str),
}

impl std::fmt::Display for Amount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Amount::Bytes(b) => write!(f, "{:.1} MiB", *b as f64 / 1048576.0),
            Amount::Count(n, what) => write!(f, "{n} {what}"),
        }
    }
}

/// A setting that makes what did not fit smaller. The library names it in words; the CLI turns
/// it into its flag.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Remedy {
    /// Bake at a lower resolution (fewer surface voxels).
    LowerResolution,
    /// A smaller light map (fewer texels, so fewer pairs under the kernel).
    SmallerLightMap,
    /// A smaller gather kernel radius.
    SmallerRadius,
    /// The smooth lookup, which needs no light cell table.
    SmoothLookup,
    /// Meshes with fewer triangles.
    SimplerMeshes,
}

impl Remedy {
    /// The remedy in words.
    pub fn describe(self) -> &'static str {
        match self {
            Remedy::LowerResolution => "a lower bake resolution",
            Remedy::SmallerLightMap => "a smaller light map",
            Remedy::SmallerRadius => "a smaller kernel radius",
            Remedy::SmoothLookup => "the smooth lookup",
            Remedy::SimplerMeshes => "simpler meshes",
        }
    }
}

/// `; try a smaller light map or a smaller kernel radius`, or nothing.
fn remedy_text(remedies: &[Remedy]) -> String {
    let words: Vec<&str> = remedies.iter().map(|r| r.describe()).collect();
    match words.as_slice() {
        [] => String::new(),
        [one] => format!("; try {one}"),
        [rest @ .., last] => format!("; try {} or {last}", rest.join(", ")),
    }
}

impl RenderError {
    /// A [`RenderError::TooLarge`].
    pub fn too_large(
        what: impl Into<String>,
        needed: Amount,
        limit: Amount,
        remedies: &[Remedy],
    ) -> Self {
        RenderError::TooLarge {
            what: what.into(),
            needed,
            limit,
            remedies: remedies.to_vec(),
        }
    }

    /// The remedies of a [`RenderError::TooLarge`] (none for any other error).
    pub fn remedies(&self) -> &[Remedy] {
        match self {
            RenderError::TooLarge { remedies, .. } => remedies,
            _ => &[],
        }
    }
}

/// Result of this crate.
pub type Result<T> = std::result::Result<T, RenderError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_large_names_sizes_limit_and_remedies_in_words() {
        let e = RenderError::too_large(
            "the light cell table",
            Amount::Bytes(3 << 20),
            Amount::Bytes(1 << 20),
            &[Remedy::SmallerRadius, Remedy::SmoothLookup],
        );
        assert_eq!(
            e.to_string(),
            "the light cell table needs 3.0 MiB, over 1.0 MiB; try a smaller kernel radius or \
             the smooth lookup"
        );
        assert_eq!(e.remedies(), &[Remedy::SmallerRadius, Remedy::SmoothLookup]);
        assert!(
            !e.to_string().contains("--"),
            "no CLI flag in the library: {e}"
        );
    }

    #[test]
    fn no_adapter_says_how_to_get_one() {
        let msg = super::RenderError::NoAdapter(String::new()).to_string();
        assert!(msg.contains("apt-get install mesa-vulkan-drivers"), "{msg}");
    }
}
