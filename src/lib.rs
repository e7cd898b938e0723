//! `vnm`: bake, inspect and render heterogeneous translucent objects with a Voxel Number Map.
//!
//! The library behind the `vnm` binary: its subcommands ([`cli`]), the desktop viewer, the bench
//! and the on-disk bake cache. What the end-to-end tests check against is
//! public: the AOV channels ([`aov_exr::CHANNELS`]) and the methods a user names
//! ([`RenderMethod`]).

pub mod aov_exr;
mod app;
mod args;
mod atomic_file;
mod bake_stats;
mod bench;
pub mod cli;
mod commands;
mod compare;
mod lights;
mod method;
mod scene_cache;
mod supersample;

pub use method::RenderMethod;
