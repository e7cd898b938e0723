//! Pure CPU maths and settings: render settings and their uniforms, lights, views, taps, optics,
//! the specular lobe, tone mapping, environment maps, tap coverage, the ray-march's volumes
//! and AOVs. No wgpu device.

pub mod aov;
pub mod caster;
pub mod choices;
pub mod cube_shadow;
pub mod display;
pub mod env_map;
pub mod env_prefilter;
pub mod frame_data;
pub mod gpu_data;
pub mod ground;
pub mod light;
pub mod limits;
pub mod names;
pub mod opaque;
pub mod opaque_textures;
pub mod optics;
pub mod params;
pub mod raymarch_field;
pub mod specular;
pub mod tap_coverage;
pub mod taps;
pub mod tonemap;
pub mod turn;
pub mod view;
pub mod wgsl_struct;
