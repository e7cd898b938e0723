//! vnm-render's integration tests, one binary (one link of wgpu instead of one per file): GPU passes against their CPU twins and the reference, the tables, the pinned images.

mod common;
mod gpu_behaviour;
mod gpu_environment;
mod gpu_ground;
mod gpu_scenes;
mod gpu_shading;
mod gpu_trace;
mod gpu_twins;
mod image_pins;
mod light_cells;
mod light_table;
mod lights;
mod objects;
mod opaque_only;
mod opaque_surfaces;
mod raymarch;
mod scene_cameras;
mod see_through;
mod smooth_lookup;
mod table_search;
mod trace_method;
