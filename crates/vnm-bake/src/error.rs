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
    /// The LUT would not fit the size budget or a device limit.
    #[error("{0}")]
    TooLarge(String),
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

/// Result with [`BakeError`].
pub type Result<T, E = BakeError> = std::result::Result<T, E>;
