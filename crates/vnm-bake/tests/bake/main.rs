//! vnm-bake's integration tests, one binary: analytic lengths, closed and open meshes, properties, fuzzed inputs, lights, normals, separate translucent objects, opaque surfaces beside the media, roughness, scatter, a scan.

mod analytic;
mod closed_winding;
mod common;
mod fuzz;
mod lights_import;
mod normals;
mod objects;
mod opaque_import;
mod opaque_textures;
mod open_meshes;
mod properties;
mod roughness;
mod scan;
mod scatter;
