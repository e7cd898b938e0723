//! The one error type of the bake crate.

use std::path::PathBuf;

/// Everything that can go wrong while importing a scene, baking it or reading a bake file.
///
/// Each variant names the file (where there is one) and what is wrong with it, so that a
/// command-line front end can print it as it is.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file extension is not one of the supported scene or bake formats.
    #[error("{path}: unknown scene format (expected .gltf, .glb, .obj, .toml or .vnm)")]
    UnknownFormat {
        /// The file concerned.
        path: PathBuf,
    },
    /// A scene file could be read but its content is not a valid scene.
    #[error("{path}: {message}")]
    InvalidScene {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong, naming the field or mesh.
        message: String,
    },
    /// The bake options are out of range.
    #[error("{0}")]
    InvalidOptions(String),
    /// The LUT would not fit the size budget or a GPU index: what it would take at `res`, and
    /// the largest resolution that fits, if any. The CLI turns `fits_res` into `--res` advice.
    #[error(
        "at a resolution of {res} the scene has {surface_voxels} surface voxels and the LUT would \
         take {:.1} MiB ({pairs} pairs x {channels} channel(s) x {entry_bytes} byte(s)), {}; {}",
        mib(*lut_bytes),
        over_what(*pairs, *lut_bytes, *budget_bytes),
        fits_text(*fits_res)
    )]
    LutTooLarge {
        /// The resolution asked for (voxels along the longest axis).
        res: u32,
        /// Surface voxels at `res`.
        surface_voxels: usize,
        /// Pairs of surface voxels (rows of the LUT).
        pairs: usize,
        /// LUT channels (non-void media).
        channels: usize,
        /// Bytes per entry.
        entry_bytes: usize,
        /// Bytes the LUT would take.
        lut_bytes: u64,
        /// The size budget (`BakeOptions::max_lut_bytes`).
        budget_bytes: u64,
        /// The largest resolution whose LUT fits, if any.
        fits_res: Option<u32>,
    },
    /// A bake's mesh is inconsistent: triangle attributes that do not match its triangles, or
    /// indices past its vertices.
    #[error("{0}")]
    InvalidMesh(String),
    /// A .vnm file is truncated, foreign, of another version or inconsistent.
    #[error("{path}: not a valid .vnm bake file: {message}")]
    InvalidBakeFile {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl BakeError {
    /// Shorthand for [`BakeError::InvalidScene`].
    pub fn scene(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::InvalidScene {
            path: path.into(),
            message: message.into(),
        }
    }

    /// Shorthand for [`BakeError::InvalidBakeFile`].
    pub fn bake_file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::InvalidBakeFile {
            path: path.into(),
            message: message.into(),
        }
    }

    /// Shorthand for [`BakeError::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

/// Bytes as MiB.
fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

/// Which limit a LUT of `pairs` pairs and `bytes` bytes passes.
fn over_what(pairs: usize, bytes: u64, budget: u64) -> String {
    if pairs > u32::MAX as usize {
        format!(
            "more pairs than the 2^32 a GPU index can address (and {:.1} MiB against a budget of \
             {:.1} MiB)",
            mib(bytes),
            mib(budget)
        )
    } else {
        format!("over the size budget of {:.1} MiB", mib(budget))
    }
}

/// `a resolution of 37 fits`, or that none does.
fn fits_text(fits_res: Option<u32>) -> String {
    match fits_res {
        Some(r) => format!("a resolution of {r} fits"),
        None => "no resolution fits".into(),
    }
}

/// Result with [`BakeError`].
pub type Result<T, E = BakeError> = std::result::Result<T, E>;
