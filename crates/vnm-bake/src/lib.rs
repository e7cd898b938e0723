//! vnm-bake: the precompute half of the Voxel Number Map method (paper §2.1, DESIGN §2–3).
//!
//! Scene import ([`load_scene`]), voxel labels, surface numbering and the per-medium path-length
//! LUT ([`bake()`]), and the .vnm bake file ([`write_bake`], [`read_bake`]). No GPU code.
//!
//! The modules form one-way layers, bottom to top; a module imports only from lower rows
//! (docs/ARCHITECTURE.md, checked by `cargo xtask layers`):
//!
//! 1. `error`, `names`, `mesh`: the error type, enums with user-facing names, the triangle mesh.
//! 2. `grid`, `table`, `shapes`: the voxel grid, the LUT as data, analytic test meshes.
//! 3. `mesh_check`, `winding`: welding and closure of meshes, generalized winding numbers.
//! 4. `normals`, `inside`, `scene`: shading normals, each medium's inside rule, the scene model.
//! 5. `bake`, `options`: a bake as data ([`Bake`]) and what to bake ([`BakeOptions`]).
//! 6. `shading`, `trace`: a bake's mesh as the renderers shade it, the mesh ray tracer.
//! 7. `voxelize`, `surface`, `lut`: labels, surface voxels and points, the pair lengths.
//! 8. `fields`: each medium's signed distance at the voxel corners ([`MediumFields`]).
//! 9. `pipeline`: [`bake()`], which runs 7 in order within a size budget.
//! 10. `bakefile`, `import`, `scenes`: the .vnm file, scene files, scenes built in code.

mod bake;
mod bakefile;
mod error;
mod fields;
mod grid;
mod import;
mod inside;
mod lut;
mod mesh;
mod mesh_check;
mod names;
pub mod normals;
mod options;
mod pipeline;
mod scene;
pub mod scenes;
mod shading;
pub mod shapes;
mod surface;
mod table;
mod trace;
mod voxelize;
pub mod winding;

pub use bake::{Bake, BakeTimings, BakedMesh, MediumInfo};
pub use bakefile::{parse_bake, read_bake, write_bake, FORMAT, LAYOUT, LIGHT_LAYOUT, VERSION};
pub use error::{BakeError, Result};
pub use fields::{MediumFields, FIELD_BAND_VOXELS};
pub use grid::{Grid, MAX_RES, MIN_RES};
pub use import::{load_scene, load_scene_with, ImportOptions, SceneFormat};
pub use lut::dda::dda_lengths;
pub use lut::exact::{ExactTracer, Scratch as TraceScratch};
pub use lut::pairs::PairTracer;
pub use mesh::Mesh;
pub use names::UnknownName;
pub use options::{BakeOptions, BakeProgress, DEFAULT_MAX_LUT_BYTES};
pub use pipeline::bake;
pub use scene::{
    ambiguous_share, roughness_from_phong_exponent, srgb_to_linear, LightKind, Medium,
    OpaqueMaterial, OpaqueSurface, Scene, SceneCamera, SceneLight, SurfaceTexture, TextureImage,
    TextureWrap, AMBIGUOUS_WARNING_SHARE, DEFAULT_IOR, DEFAULT_ROUGHNESS, DEFAULT_SCATTER,
};
pub use shading::ShadingVertex;
pub use surface::Surface;
pub use table::{lut_bytes, pair_count, pair_row, Lut, LutData, LutFormat, LutMethod, LutMode};
pub use trace::{Crossing, Hit, MeshTracer};
